"""Design plots: Eq. 17 against p (Fig. 5), n_0 against r_g^encap (Eq. 18) and the feasible
(d_max, beta_r) region of Lemma V.3 (2)-(3) for one parameter file, its point marked.

Floats for drawing only; the verdicts are :mod:`encapverify.checker`'s. Labels are typeset by
matplotlib's mathtext (no TeX installation needed) in the notation of the reports, and every
target (past :data:`MAX_DESIGNS` targets, every target design: :func:`target_designs`) has a colour and
a marker of its own (:func:`target_styles`). The PNG files are
byte-for-byte reproducible (Agg backend, fixed size and dpi, no software or date metadata).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from encapverify.params import Params

FILES = ("dmax_vs_p.png", "n0_vs_r_encap.png", "feasible_dmax_beta.png")

# mathtext spellings of the reports' symbols
D_MAX = r"d_{\max}"
R_R = "r_r"
BETA_R = r"\beta_r"
R_SAFE_R = r"r_r^{\mathrm{safe}}"
R_SAFE_G = r"r_g^{\mathrm{safe}}"
R_ENCAP = r"r_g^{\mathrm{encap}}"

TARGET_COLOURS = ("#d62728", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f")
"""One colour per target, in the order of the file: matplotlib's tab10 without the blue and green
of the curves. More targets than colours take evenly spaced hues."""
TARGET_MARKERS = ("*", "D", "s", "^", "v", "P", "X", "o")

STYLE: dict[str, Any] = {"font.size": 9, "axes.grid": True, "grid.alpha": 0.3, "svg.hashsalt": "encapverify",
                         "text.usetex": False, "mathtext.fontset": "dejavusans"}
"""matplotlib settings of every design plot (mathtext, never a TeX installation)."""


def target_styles(n: int) -> list[tuple[Any, str, float]]:
    """``(colour, marker, marker size)`` of each of ``n`` targets: every colour distinct, and sizes
    that shrink along the file so that targets drawn at the same point all stay visible."""
    if n <= len(TARGET_COLOURS):
        colours: list[Any] = list(TARGET_COLOURS[:n])
    else:
        import colorsys

        colours = [colorsys.hsv_to_rgb(i / n, 0.85, 0.8) for i in range(n)]
    return [(colours[i], TARGET_MARKERS[i % len(TARGET_MARKERS)], max(12.0 - 1.5 * i, 5.0)) for i in range(n)]


MAX_DESIGNS = len(TARGET_COLOURS)
"""At most this many targets are drawn one by one in a design plot, each with its own colour and legend
entry; past that, targets sharing ``r_g^safe``, ``r_g^encap`` and ``n_g`` draw as one design, at most this
many designs, and the title says how many targets are left out."""


def target_designs(targets: Any) -> tuple[list[tuple[Any, str]], int]:
    """What the design plots draw of the targets, with a label each, and how many targets they leave out:
    every target on its own when there are at most :data:`MAX_DESIGNS`; otherwise the targets grouped by
    what the plots draw of them (``r_g^safe``, ``r_g^encap``, ``n_g``), in the order of the file, one
    representative and a label naming the group's targets for each of the first :data:`MAX_DESIGNS`
    groups."""
    if len(targets) <= MAX_DESIGNS:
        return [(t, t.name) for t in targets], 0
    groups: dict[tuple[Any, Any, int], list[Any]] = {}
    for t in targets:
        groups.setdefault((t.r_safe, t.r_encap, t.required), []).append(t)
    shown = list(groups.values())[:MAX_DESIGNS]
    left = sum(len(g) for g in list(groups.values())[MAX_DESIGNS:])
    out = []
    for g in shown:
        names = ", ".join(t.name for t in g[:3]) + (f", ... ({len(g)} targets)" if len(g) > 3 else "")
        out.append((g[0], names))
    return out, left


def _left_out(left: int) -> str:
    """The title's second line when targets are left out."""
    return f"\n({left} target{'s' if left > 1 else ''} of other designs not drawn)" if left else ""


def _g(rs: float, r: float, c: float, d: float = 0.0) -> float:
    """sqrt((rs + d)^2 + r^2 - 2 (rs + d) r cos a): a sensor's distance to a source (Eq. 10)."""
    x = rs + d
    return math.sqrt(max(x * x + r * r - 2 * x * r * c, 0.0))


def dmax_bounds(rs: float, r: float, c: float) -> tuple[float, float, float]:
    """Eq. 17's bound, the exact one with Eq. 10 kept (eq17.tight) and with both beta_r limits
    exact (eq17.exact_both). Lemma V.3 (3), Eq. 17."""
    g = _g(rs, r, c)
    U = math.sqrt(rs * rs + r * r + 2 * rs * r * c)
    return (rs + r * c - g) / 2, (U - g) / 2, r * c


def n0(R: float, ell: float) -> float:
    """Eq. 18: 2 pi / acos(1 - ell^2 / (2 R^2)), infinite only at ell = 0; 1 when ell > 2R."""
    if ell > 2 * R:
        return 1.0
    return 2 * math.pi / math.acos(1 - ell * ell / (2 * R * R))


def _save(fig: Any, path: Path, option: str | None = None) -> Path:
    import matplotlib.pyplot as plt

    from encapverify.outputs import output_in

    try:
        with output_in(path.parent, path.name, option=option) as tmp:
            fig.savefig(tmp, format="png", dpi=100, metadata={"Software": None})
    finally:
        plt.close(fig)
    return path


def design_figures(params: Params) -> list[tuple[str, Any]]:
    """The three design plots of ``params`` as open matplotlib figures, each with its file name
    (:data:`FILES`); the caller saves and closes them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with plt.rc_context(STYLE):  # type: ignore[arg-type]
        return [(FILES[0], _dmax_figure(params)), (FILES[1], _n0_figure(params)), (FILES[2], _region_figure(params))]


def design_plots(params: Params, outdir: Path, option: str | None = None) -> list[Path]:
    """Write the three design plots as PNG files into the directory of outputs ``outdir``
    (:func:`encapverify.outputs.output_in`: atomically, listed in its manifest, never over a file
    encapverify did not write; ``option`` names it in a refusal); returns their paths."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    figs = design_figures(params)
    try:
        return [_save(fig, outdir / name, option) for name, fig in figs]
    finally:
        import matplotlib.pyplot as plt

        for _, fig in figs:
            plt.close(fig)


def _robot(params: Params) -> tuple[float, float, float, float, float]:
    """``r_r, r_r^safe, d_max, beta_r`` and the cosine of half the largest sensor gap, as floats."""
    rob = params.robot
    alpha = math.radians(float(rob.half_max_gap_deg()))
    return float(rob.radius), float(rob.r_safe), float(rob.d_max), float(rob.beta), math.cos(alpha)


def _dmax_figure(params: Params) -> Any:
    """Eq. 17 against p (the paper's Fig. 5), in units of r_r."""
    import matplotlib.pyplot as plt

    rob = params.robot
    r, rs, dm, _beta, c = _robot(params)
    ps = list(range(2, 33))
    rows = [dmax_bounds(rs, r, math.cos(math.pi / p)) for p in ps]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(ps, [a / r for a, _, _ in rows], "o-", ms=3, label="Eq. 17 (paper)")
    ax.plot(ps, [b / r for _, b, _ in rows], "s--", ms=3, label="exact, Eq. 10 kept")
    ax.plot(ps, [k / r for _, _, k in rows], "^:", ms=3, label=r"exact, both limits: $\cos(\pi/p)$")
    ax.axhline(0, color="black", lw=0.8)
    ax.axhline(1, color="gray", lw=0.8, ls="--")
    a_file = dmax_bounds(rs, r, c)[0]
    which = f"$p$ = {rob.p}" + ("" if rob.symmetric else ", largest gap")
    ax.plot([rob.p], [dm / r], "k*", ms=12, label=f"this file ({which}): ${D_MAX} / {R_R}$ = {dm / r:.4g}")
    ax.plot([rob.p], [a_file / r], "kx", ms=8)
    ax.set_xlabel("number of sensors $p$")
    ax.set_ylabel(f"${D_MAX}$ bound / ${R_R}$")
    ax.set_title(f"Step bound against $p$ (${R_SAFE_R}$ = {rs / r:.4g} ${R_R}$)")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return fig


def _n0_figure(params: Params) -> Any:
    """n_0 against r_g^encap (Eq. 18), every target in its own colour and marker."""
    import matplotlib.pyplot as plt

    r, _rs, dm, beta, c = _robot(params)
    ell = beta + r
    targets = params.targets
    Rmax = max(max(float(t.r_encap) for t in targets) * 1.6, ell)
    Rmin = ell / 2
    xs = [Rmin + (Rmax - Rmin) * i / 400 for i in range(401)]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(xs, [n0(x, ell) for x in xs], "-", color="tab:blue",
            label=rf"$n_0 = 2\pi / \arccos(1 - ({BETA_R} + {R_R})^2 / (2 R^2))$")
    designs, left = target_designs(targets)
    for (t, names), (colour, marker, size) in zip(designs, target_styles(len(designs)), strict=True):
        ax.plot([float(t.r_encap)], [t.required], marker=marker, ms=size, color=colour, ls="none",
                label=f"{names}: ${R_ENCAP}$ = {float(t.r_encap):.4g}, $n_g$ = {t.required}")
        ax.axvline(float(t.r_safe) + 2 * dm, color=colour, ls="--", lw=0.8)
        ax.axvline(r + 2 * dm + _g(float(t.r_safe), r, c), color=colour, ls=":", lw=1.0)
        ax.plot([float(t.r_safe)], [n0(float(t.r_safe), ell)], "x", color=colour, ms=7)
    ax.plot([], [], color="gray", ls="--", lw=0.8, label=f"V.5 (2): ${R_SAFE_G} + 2 {D_MAX}$")
    ax.plot([], [], color="gray", ls=":", label="corrected V.5 (2) (v5.annulus.exact)")
    ax.plot([], [], "x", color="gray", label=f"$n_0$ at ${R_SAFE_G}$ (eq18.inner)")
    ax.set_xlabel(f"${R_ENCAP}$")
    ax.set_ylabel("$n_0$")
    ax.set_ylim(0, max(n0(Rmax, ell), max(t.required for t in targets)) * 1.1)
    ax.set_title(f"Capacity against the annulus radius (${BETA_R} + {R_R}$ = {ell:.4g}){_left_out(left)}")
    ax.legend(loc="upper left", fontsize=7)
    fig.tight_layout()
    return fig


def _region_figure(params: Params) -> Any:
    """The feasible (d_max, beta_r) region of V.3 (2)-(3), with every target's V.5 limits in its colour."""
    import matplotlib.pyplot as plt

    r, rs, dm, beta, c = _robot(params)
    targets = params.targets
    g0 = _g(rs, r, c)
    upper = rs + r * c
    U = math.sqrt(rs * rs + r * r + 2 * rs * r * c)
    dtop = max(dmax_bounds(rs, r, c)[1], dm) * 1.15
    ds = [dtop * i / 300 for i in range(301)]
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    lo = [2 * d + g0 for d in ds]
    ax.fill_between(ds, lo, [upper] * len(ds), where=[x < upper for x in lo], color="tab:green",
                    alpha=0.25, label="V.3 (2)-(3) as in the paper")
    ax.plot(ds, lo, color="tab:green", lw=1)
    ax.axhline(upper, color="tab:green", lw=1)
    ax.plot(ds, [_g(rs, r, c, 2 * d) for d in ds], color="tab:blue", ls="--", lw=1,
            label="exact limits (zero.unseen.tight, v3.upper.tight)")
    ax.axhline(U, color="tab:blue", ls="--", lw=1)
    designs, left = target_designs(targets)
    for (t, names), (colour, _marker, _size) in zip(designs, target_styles(len(designs)), strict=True):
        ax.axvline((float(t.r_encap) - float(t.r_safe)) / 2, color=colour, ls="-.", lw=1,
                   label=f"V.5 (2) for {names}: ${D_MAX} \\leq ({R_ENCAP} - {R_SAFE_G})/2$")
        if t.required >= 2:
            cap = math.sqrt(2 * float(t.r_encap) ** 2 * (1 - math.cos(2 * math.pi / t.required))) - r
            ax.axhline(cap, color=colour, ls=":", lw=1, label=f"V.5 (1) for {names}: $n_g \\leq n_0$")
    ax.plot([dm], [beta], "k*", ms=12, label=f"this file: ${D_MAX}$ = {dm:.4g}, ${BETA_R}$ = {beta:.4g}")
    ax.set_xlim(0, dtop)
    ax.set_ylim(min(g0, beta) * 0.9, max(U, beta) * 1.05)
    ax.set_xlabel(f"${D_MAX}$")
    ax.set_ylabel(f"${BETA_R}$")
    ax.set_title(f"Feasible $({D_MAX}, {BETA_R})${_left_out(left)}")
    ax.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    return fig
