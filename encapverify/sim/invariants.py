"""Monitors recomputed from a trace alone, independently of the simulator. Lemma V.2, Eq. 4.

A reader with only ``positions``, ``encapsulated_at`` and ``end_step`` of a trace (and the
parameter file) gets back every count the simulator reported: collisions per kind, smallest
clearances, path length, deadlock steps of a synchronous run and the encapsulation steps.
The formulas differ on purpose from the simulator's (point-to-segment distances, ``hypot``),
so agreement is evidence rather than repetition.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from encapverify.params import Params


@dataclass(frozen=True)
class Recomputed:
    """Invariants of one episode recomputed from its trace."""

    collisions: dict[str, int]
    min_clearance: dict[str, float]
    path_length: float
    deadlock_steps: int
    encapsulated_at: dict[str, int | None]


def _segment_distance(px: np.ndarray, py: np.ndarray, a: tuple[float, float], b: tuple[float, float]) -> np.ndarray:
    ex, ey = b[0] - a[0], b[1] - a[1]
    t = np.clip(((px - a[0]) * ex + (py - a[1]) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
    return np.hypot(px - (a[0] + t * ex), py - (a[1] + t * ey))


def boundary_distance(params: Params, xy: np.ndarray) -> np.ndarray:
    """Signed distance of points to the workspace boundary (positive inside)."""
    env = params.environment
    px, py = xy[..., 0], xy[..., 1]
    if env.shape == "disk":
        return float(env.radius or 0) - np.hypot(px, py)
    vs = [(float(x), float(y)) for x, y in env.polygon()]
    dist = np.full(px.shape, math.inf)
    inside = np.ones(px.shape, dtype=bool)
    for a, b in zip(vs, vs[1:] + vs[:1], strict=True):
        dist = np.minimum(dist, _segment_distance(px, py, a, b))
        inside &= (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0]) >= 0
    return np.where(inside, dist, -dist)


def recompute(params: Params, positions: np.ndarray, encapsulated_at: np.ndarray, end_step: int) -> Recomputed:
    """Every monitor of one episode from its positions ``(steps + 1, n, 2)``. docs/interface.md section 4."""
    P = np.asarray(positions, dtype=float)[: end_step + 1]
    T1, n, _ = P.shape
    rs_r = float(params.robot.r_safe)
    rs_e = float(params.environment.r_safe)
    targets = params.targets
    # robots
    diff = P[:, :, None, :] - P[:, None, :, :]
    dd = np.hypot(diff[..., 0], diff[..., 1])
    dd[:, np.arange(n), np.arange(n)] = math.inf
    near = dd.min(axis=2)
    coll_r = int((near < rs_r).sum())
    min_r = float(near.min()) if n > 1 else math.inf
    # targets: a target is a source until the step it is encapsulated
    coll_t = np.zeros((T1, n), dtype=bool)
    min_t = math.inf
    frames = np.arange(T1)
    for g, tg in enumerate(targets):
        c = np.array([float(tg.center[0]), float(tg.center[1])])
        dist = np.hypot(P[..., 0] - c[0], P[..., 1] - c[1])
        e = int(encapsulated_at[g])
        emitting = frames < e if e >= 0 else np.ones(T1, dtype=bool)
        coll_t |= (dist < float(tg.r_safe)) & emitting[:, None]
        if emitting.any():
            min_t = min(min_t, float(dist[emitting].min()))
    # boundary
    bd = boundary_distance(params, P)
    coll_b = int((bd < rs_e).sum())
    # path length and deadlock steps (synchronous: every robot not stopped updates)
    steps = np.hypot(*(P[1:] - P[:-1]).transpose(2, 0, 1))
    path = float(steps.sum())
    stopped = np.zeros((T1, n), dtype=bool)
    enc: dict[str, int | None] = {}
    for tg in targets:
        c = np.array([float(tg.center[0]), float(tg.center[1])])
        dist = np.hypot(P[..., 0] - c[0], P[..., 1] - c[1])
        inside = (dist > float(tg.r_safe)) & (dist <= float(tg.r_encap))
        hit = np.nonzero(inside.sum(axis=1) >= tg.required)[0]
        first = int(hit[0]) if hit.size else None
        enc[tg.name] = first
        if first is not None:
            stopped[first:] |= inside[first][None, :]
    dead = 0
    for t in range(1, T1):
        free = ~stopped[t - 1]
        if free.any() and not (steps[t - 1] > 0).any():
            dead += 1
    return Recomputed({"robot": coll_r, "target": int(coll_t.sum()), "boundary": coll_b},
                      {"robot": min_r, "target": min_t, "boundary": float(bd.min())}, path, dead, enc)
