"""Report figures drawn here: the trajectory of a simulated episode. Sec. VI.

PNG files are written with fixed metadata (no software tag, no date) so that the same inputs
give the same bytes. Each target has the colour it has in the design plots
(:func:`encapverify.plots.target_styles`); labels are matplotlib mathtext.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from encapverify.params import Params
from encapverify.plots import target_styles

PNG_METADATA: dict[str, Any] = {"Software": None}
DPI = 110


def _environment_outline(params: Params) -> tuple[list[float], list[float]]:
    env = params.environment
    if env.shape == "disk":
        assert env.radius is not None
        r = float(env.radius)
        ts = [2 * math.pi * k / 240 for k in range(241)]
        return [r * math.cos(t) for t in ts], [r * math.sin(t) for t in ts]
    pts = [(float(x), float(y)) for x, y in env.polygon()]
    pts.append(pts[0])
    return [p[0] for p in pts], [p[1] for p in pts]


def trajectory(params: Params, trace: Any, out: Path, episode: int = 0, option: str | None = None) -> str:
    """Draw the robots' paths of one traced episode into ``out``, a file of a directory of outputs
    (:func:`encapverify.outputs.output_in`); returns the file name."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    pos = trace.positions[episode]          # (steps + 1, n, 2)
    end = int(trace.end_step[episode])
    fig, ax = plt.subplots(figsize=(6.0, 6.0))
    try:
        xs, ys = _environment_outline(params)
        ax.plot(xs, ys, color="black", linewidth=1.0)
        for t, (colour, _, _) in zip(params.targets, target_styles(len(params.targets)), strict=True):
            cx, cy = float(t.center[0]), float(t.center[1])
            ax.add_patch(Circle((cx, cy), float(t.radius), color=colour, alpha=0.35, linewidth=0))
            ax.add_patch(Circle((cx, cy), float(t.r_safe), fill=False, linestyle="--", color=colour, linewidth=0.8))
            ax.add_patch(Circle((cx, cy), float(t.r_encap), fill=False, color=colour, linewidth=0.8))
            ax.annotate(t.name, (cx, cy), ha="center", va="center", fontsize=8)
        n = pos.shape[1]
        cmap = plt.get_cmap("viridis")
        for i in range(n):
            col = cmap(i / max(1, n - 1))
            ax.plot(pos[: end + 1, i, 0], pos[: end + 1, i, 1], color=col, linewidth=0.7)
            ax.plot(pos[0, i, 0], pos[0, i, 1], marker="o", markersize=4, fillstyle="none", color=col)
            ax.add_patch(Circle((float(pos[end, i, 0]), float(pos[end, i, 1])), float(params.robot.radius), color=col, alpha=0.8))
        ax.set_aspect("equal")
        ax.set_xlabel("$x$")
        ax.set_ylabel("$y$")
        ax.set_title(f"{params.name or Path(params.path).stem}: episode {int(trace.episodes[episode])}, {end} steps")
        fig.tight_layout()
        from encapverify.outputs import output_in

        with output_in(out.parent, out.name, option=option) as tmp:
            fig.savefig(tmp, format="png", dpi=DPI, metadata=PNG_METADATA)
    finally:
        plt.close(fig)
    return out.name
