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
