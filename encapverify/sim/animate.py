"""An episode drawn frame by frame: robots, strongest sensors, targets, annuli, trails. Sec. VI.

Builds a matplotlib animation from a trace; saving it is the caller's business.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from encapverify.params import Params
from encapverify.sim import numpy_path as NP
from encapverify.sim.result import Trace
from encapverify.sim.setup import build

MAX_FRAMES = 100
TRAIL = 60


def animation(params: Params, trace: Trace, episode: int = 0, max_frames: int = MAX_FRAMES) -> Any:
    """A ``FuncAnimation`` of one traced episode (row ``episode`` of the trace)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation
    from matplotlib.patches import Circle, Polygon

    setup = build(params)
    P = trace.positions[episode]
    H = trace.headings[episode]
    end = int(trace.end_step[episode])
    stride = max(1, math.ceil((end + 1) / max_frames))
    frames = list(range(0, end + 1, stride))
    if frames[-1] != end:
        frames.append(end)
    enc = trace.encapsulated_at[episode]

    fig, ax = plt.subplots(figsize=(5, 5), dpi=80)
    env = params.environment
    if env.shape == "disk":
        R = float(env.radius or 0)
        ax.add_patch(Circle((0, 0), R, fill=False, lw=1.5, color="black"))
        ax.set_xlim(-R - 0.5, R + 0.5)
        ax.set_ylim(-R - 0.5, R + 0.5)
    else:
        vs = np.array([[float(x), float(y)] for x, y in env.polygon()])
        ax.add_patch(Polygon(vs, closed=True, fill=False, lw=1.5, color="black"))
        ax.set_xlim(vs[:, 0].min() - 0.5, vs[:, 0].max() + 0.5)
        ax.set_ylim(vs[:, 1].min() - 0.5, vs[:, 1].max() + 0.5)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    target_patches = []
    for t in params.targets:
        c = (float(t.center[0]), float(t.center[1]))
        body = Circle(c, float(t.radius), color="tab:red", alpha=0.6)
        ax.add_patch(body)
        ax.add_patch(Circle(c, float(t.r_safe), fill=False, ls="--", color="tab:red", lw=0.8))
        ax.add_patch(Circle(c, float(t.r_encap), fill=False, ls="-", color="tab:red", lw=0.8))
        target_patches.append(body)
    r = setup.r
    robots = [Circle((0, 0), r, color="tab:blue", alpha=0.7) for _ in range(setup.n)]
    for patch in robots:
        ax.add_patch(patch)
    trails = [ax.plot([], [], lw=0.6, color="tab:blue", alpha=0.4)[0] for _ in range(setup.n)]
    strong = ax.scatter([], [], s=12, c="tab:orange", zorder=5, label="strongest robot-signal sensor")
    heads = ax.quiver(np.zeros(setup.n), np.zeros(setup.n), np.ones(setup.n), np.zeros(setup.n), scale=1, scale_units="xy",
                      angles="xy", width=0.004, color="navy")
    title = ax.set_title("")
    ax.legend(loc="upper right", fontsize=7)

    def draw(t: int) -> list[Any]:
        pos = P[t]
        for i, patch in enumerate(robots):
            patch.center = (pos[i, 0], pos[i, 1])
            lo = max(0, t - TRAIL)
            trails[i].set_data(P[lo: t + 1, i, 0], P[lo: t + 1, i, 1])
        e = np.zeros(setup.n, dtype=np.int64)
        idx = np.arange(setup.n)
        sx, sy = NP.sensor_points(setup, pos[:, 0], pos[:, 1], H[t])
        zr = NP.robot_readings(setup, pos[None], e, idx, sx, sy)
        k = np.argmax(zr, axis=1)
        sensed = zr[idx, k] > 0
        strong.set_offsets(np.c_[sx[idx, k], sy[idx, k]][sensed] if sensed.any() else np.zeros((0, 2)))
        heads.set_offsets(pos)
        heads.set_UVC(r * np.cos(H[t]), r * np.sin(H[t]))
        for g, body in enumerate(target_patches):
            body.set_alpha(0.15 if 0 <= enc[g] <= t else 0.6)
        done = sum(1 for g in range(setup.m) if 0 <= enc[g] <= t)
        title.set_text(f"{params.name}: step {t}, encapsulated {done}/{setup.m}")
        return [*robots, *trails, strong, heads, title]

    return FuncAnimation(fig, draw, frames=frames, interval=80, blit=False)
