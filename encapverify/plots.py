"""Design plots: Eq. 17 against p (Fig. 5), n_0 against r_g^encap (Eq. 18) and the feasible
(d_max, beta_r) region of Lemma V.3 (2)-(3) for one parameter file, its point marked.

Floats for drawing only; the verdicts are :mod:`encapverify.check`'s. The PNG files are
byte-for-byte reproducible (Agg backend, fixed size and dpi, no software or date metadata).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from encapverify.params import Params

FILES = ("dmax_vs_p.png", "n0_vs_r_encap.png", "feasible_dmax_beta.png")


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


def _save(fig: Any, path: Path) -> Path:
    fig.savefig(path, dpi=100, metadata={"Software": None})
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def design_plots(params: Params, outdir: Path) -> list[Path]:
    """Write the three design plots as PNG files into ``outdir``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    rob = params.robot
    r, rs, dm, beta = float(rob.radius), float(rob.r_safe), float(rob.d_max), float(rob.beta)
    alpha = math.radians(float(rob.half_max_gap_deg()))
    c = math.cos(alpha)
    style: dict[str, Any] = {"font.size": 9, "axes.grid": True, "grid.alpha": 0.3, "svg.hashsalt": "encapverify"}
    paths: list[Path] = []
    with plt.rc_context(style):  # type: ignore[arg-type]
        # 1. Eq. 17 against p (the paper's Fig. 5), in units of r_r
        ps = list(range(2, 33))
        rows = [dmax_bounds(rs, r, math.cos(math.pi / p)) for p in ps]
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        ax.plot(ps, [a / r for a, _, _ in rows], "o-", ms=3, label="Eq. 17 (paper)")
        ax.plot(ps, [b / r for _, b, _ in rows], "s--", ms=3, label="exact, Eq. 10 kept")
        ax.plot(ps, [k / r for _, _, k in rows], "^:", ms=3, label="exact, both limits: cos(pi/p)")
        ax.axhline(0, color="black", lw=0.8)
        ax.axhline(1, color="gray", lw=0.8, ls="--")
        a_file = dmax_bounds(rs, r, c)[0]
        label = f"this file (p = {rob.p}{'' if rob.symmetric else ', largest gap'})"
        ax.plot([rob.p], [dm / r], "r*", ms=12, label=f"{label}: d_max / r_r = {dm / r:.4g}")
        ax.plot([rob.p], [a_file / r], "rx", ms=8)
        ax.set_xlabel("number of sensors p")
        ax.set_ylabel("d_max bound / r_r")
        ax.set_title(f"Step bound against p (r_r^safe = {rs / r:.4g} r_r)")
        ax.legend(loc="lower right", fontsize=8)
        fig.tight_layout()
        paths.append(_save(fig, outdir / FILES[0]))

        # 2. n_0 against r_g^encap (Eq. 18)
        ell = beta + r
        targets = params.targets
        Rmax = max(max(float(t.r_encap) for t in targets) * 1.6, ell)
        Rmin = ell / 2
        xs = [Rmin + (Rmax - Rmin) * i / 400 for i in range(401)]
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        ax.plot(xs, [n0(x, ell) for x in xs], "-", label="n_0 = 2 pi / acos(1 - (beta_r + r_r)^2 / (2 R^2))")
        seen: set[tuple[float, int]] = set()
        for t in targets:
            key = (float(t.r_encap), t.required)
            if key in seen:
                continue
            seen.add(key)
            ax.plot([float(t.r_encap)], [t.required], "r*", ms=11, label=f"{t.name}: r_encap = {float(t.r_encap):.4g}, n_g = {t.required}")
            ax.axvline(float(t.r_safe) + 2 * dm, color="gray", ls="--", lw=0.8)
            need = r + 2 * dm + _g(float(t.r_safe), r, c)
            ax.axvline(need, color="purple", ls=":", lw=1.0)
            ax.plot([float(t.r_safe)], [n0(float(t.r_safe), ell)], "kx", ms=7)
        ax.plot([], [], color="gray", ls="--", lw=0.8, label="V.5 (2): r_gsafe + 2 d_max")
        ax.plot([], [], color="purple", ls=":", label="corrected V.5 (2) (v5.annulus.exact)")
        ax.plot([], [], "kx", label="n_0 at r_g^safe (eq18.inner)")
        ax.set_xlabel("r_g^encap")
        ax.set_ylabel("n_0")
        ax.set_ylim(0, max(n0(Rmax, ell), max(t.required for t in targets)) * 1.1)
        ax.set_title(f"Capacity against the annulus radius (beta_r + r_r = {ell:.4g})")
        ax.legend(loc="upper left", fontsize=7)
        fig.tight_layout()
        paths.append(_save(fig, outdir / FILES[1]))

        # 3. the feasible (d_max, beta_r) region of V.3 (2)-(3), with V.5's limits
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
        for t in targets[:1]:
            ax.axvline((float(t.r_encap) - float(t.r_safe)) / 2, color="gray", ls="-.", lw=1,
                       label=f"V.5 (2) for {t.name}: d_max <= (r_encap - r_gsafe)/2")
            cap = math.sqrt(2 * float(t.r_encap) ** 2 * (1 - math.cos(2 * math.pi / t.required))) - r \
                if t.required >= 2 else None
            if cap is not None:
                ax.axhline(cap, color="tab:red", ls=":", lw=1, label=f"V.5 (1) for {t.name}: n_g <= n_0")
        ax.plot([dm], [beta], "r*", ms=12, label=f"this file: d_max = {dm:.4g}, beta_r = {beta:.4g}")
        ax.set_xlim(0, dtop)
        ax.set_ylim(min(g0, beta) * 0.9, max(U, beta) * 1.05)
        ax.set_xlabel("d_max")
        ax.set_ylabel("beta_r")
        ax.set_title("Feasible (d_max, beta_r)")
        ax.legend(loc="lower right", fontsize=7)
        fig.tight_layout()
        paths.append(_save(fig, outdir / FILES[2]))
    return paths
