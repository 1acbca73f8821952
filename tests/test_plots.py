"""Design plots: the three PNG files, byte-for-byte reproducible, and the curves' numbers."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from encapverify import plots
from encapverify.params import load

REF = Path(__file__).resolve().parent.parent / "examples" / "reference.toml"


def test_three_reproducible_pngs(tmp_path):
    prm = load(REF)
    a = plots.design_plots(prm, tmp_path / "a")
    b = plots.design_plots(prm, tmp_path / "b")
    assert [p.name for p in a] == list(plots.FILES)
    for x, y in zip(a, b, strict=True):
        data = x.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        assert data == y.read_bytes()
        assert b"Software" not in data and b"matplotlib" not in data.lower()


def test_plots_differ_between_files(tmp_path):
    prm = load(REF)
    text = REF.read_text().replace("d_max = 0.07 ", "d_max = 0.2 ")
    from encapverify.params import loads

    other = loads(text, "other.toml")
    a = plots.design_plots(prm, tmp_path / "a")
    b = plots.design_plots(other, tmp_path / "b")
    assert a[2].read_bytes() != b[2].read_bytes()


def test_curves_match_the_exact_values():
    c = math.cos(math.pi / 8)
    paper, exact, both = plots.dmax_bounds(1.3, 0.5, c)
    assert paper == pytest.approx(0.45116, abs=1e-5)  # the reference file's derived d_max_bound
    assert exact == pytest.approx(0.45634, abs=1e-5)
    assert both == pytest.approx(0.5 * c)
    assert plots.n0(2.14, 1.88) == pytest.approx(6.90815, abs=1e-5)  # the reference file's n0
    assert plots.n0(1.0, 3.0) == 1.0
    # n_0 grows with R: more robots fit on a larger circle
    assert plots.n0(3.0, 1.88) > plots.n0(2.14, 1.88)


def test_targets_of_one_design_draw_as_one_and_at_most_max_designs_are_drawn():
    """Past MAX_DESIGNS targets, targets sharing r_g^safe, r_g^encap and n_g draw as one legend entry
    naming them, and past MAX_DESIGNS designs the rest are left out and counted in the titles (a file of
    many targets gives readable plots in bounded time); a few targets are each drawn on their own."""
    from encapverify.params import loads

    text = REF.read_text()
    start = text.index("[[targets]]")
    end = text.index("\n[", start + 5)
    block = text[start:end]
    many = [block.replace('name = "t1"', f'name = "s{k}"').replace("center = [10.0, 10.0]", f"center = [{2 + k}.0, 10.0]")
            for k in range(12)]
    assert all('name = "s' in b for b in many)
    other = [b.rstrip("\n") + f"\nr_encap = {2.2 + k / 10:.1f}\n" for k, b in enumerate(many)]
    same = loads(text[:start] + "\n".join(many) + text[end:], "same.toml")
    designs, left = plots.target_designs(same.targets)
    assert left == 0 and len(designs) == 1 and designs[0][1] == "s0, s1, s2, ... (12 targets)"
    few = loads(text[:start] + "\n".join(many[:3]) + text[end:], "few.toml")
    assert plots.target_designs(few.targets) == ([(t, t.name) for t in few.targets], 0)
    mixed = loads(text[:start] + "\n".join(other) + text[end:], "mixed.toml")
    designs, left = plots.target_designs(mixed.targets)
    assert len(designs) == plots.MAX_DESIGNS and left == 12 - plots.MAX_DESIGNS
    assert [t.name for t, _ in designs] == [f"s{k}" for k in range(plots.MAX_DESIGNS)]
    figs = dict(plots.design_figures(mixed))
    import matplotlib.pyplot as plt

    try:
        for name in ("n0_vs_r_encap.png", "feasible_dmax_beta.png"):
            ax = figs[name].axes[0]
            assert ax.get_title().endswith(f"\n({12 - plots.MAX_DESIGNS} targets of other designs not drawn)")
        labels = figs["n0_vs_r_encap.png"].axes[0].get_legend_handles_labels()[1]
        assert sum("$n_g$ =" in lab for lab in labels) == plots.MAX_DESIGNS
    finally:
        for f in figs.values():
            plt.close(f)
