"""Theorem T8 checked on a trace (docs/theory.md T8): every vertex of the robots' convex hull
whose exterior angle is at least ``2 pi / m`` (``m = min(n, H)``, at most how many vertices the
hull can have in the arena: :func:`encapverify.geometry.hull_vertices_at_most`), that is not stopped (Assumption 2) and whose
readings are below both static thresholds, moves at every step it is scheduled to decide; and so
does every such vertex of the hull of each hearing group (robots linked by centres within ``beta_r +
r_r``, the reach of hearing), which hears no robot outside its group (T8's corollary for groups).

The check recomputes what the theorem's hypotheses need from the trace alone: the hull and its
exterior angles from the positions, which robots are stopped from the encapsulation steps, and
each robot's readings and static thresholds from positions, headings and the targets still
emitting (with the numpy path's reading functions and :func:`numpy_path.triggers`, the rule the
controller itself applies). A covered robot whose position did not change is a violation.

Theorem T13 (docs/theory.md T13) is checked at the same vertices: one that is not stopped, hears no
target and reads the boundary below ``I_e^safe`` is on the random-walk branch, and when its heading
turned by ``2 pi u`` (the draw recomputed from the trace's seed) points ``e = (63/64) pi/m`` inside its
outward normal cone, it must turn to that heading and step at least ``d_max / 8``. Theorem T14
(docs/theory.md T14) at the same vertices, on the attraction branch (below both static thresholds,
hearing a target): when that heading points ``e`` inside the cone, the vertex must move, and by at
least ``d_max / 8`` if it turned to that heading, the fall-back's last.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from encapverify import geometry
from encapverify.halfplane import margin_random
from encapverify.params import Params
from encapverify.sim import numpy_path as NP
from encapverify.sim.result import Trace
from encapverify.sim.setup import TWO_PI, Setup, build, trace_schedule, wrap

HEARING_SLACK = 1e-9
"""Two robots are in one hearing group when their centres are at most ``(beta_r + r_r) (1 +
HEARING_SLACK)`` apart: a robot hears another only when one of its sensors is within ``beta_r`` of
it, so its centre within ``beta_r + r_r`` (the slack makes the groups, if anything, larger)."""
STEP_SLACK = 1e-9
"""Relative slack on a step's length recomputed from two float positions (T13: at least ``d_max / 8``)."""
ANGLE_SLACK = 1e-9
"""A vertex counts when its exterior angle is at least ``2 pi / m (1 + ANGLE_SLACK)``, so that a
float angle a hair above the exact bound never brings in a vertex the theorem does not cover."""


@dataclass(frozen=True)
class HullCheck:
    """T8 on one episode: how many (step, robot) decisions the theorem covered, how many of those
    were of robots hearing a boundary or a target (beyond T7's open space), and the covered
    decisions after which the robot had not moved."""

    covered: int
    near: int
    violations: tuple[tuple[int, int], ...]
    steps: int = 0
    """The steps examined (every step of the episode with ``count``)."""
    guaranteed: int = 0
    """Of those, the steps at which T8 covered at least one robot, so that some robot had to move."""
    grouped: int = 0
    """Of ``covered``, the decisions covered through a hearing group only (a wide vertex of the group's
    hull that is not one of the whole swarm's): T8's corollary for groups (docs/theory.md T8)."""
    drawn: int = 0
    """T13: decisions of wide vertices (of the swarm's hull or a hearing group's) that were not stopped,
    heard no target and read the boundary below ``I_e^safe``, whose random-walk heading (the old
    heading turned by ``2 pi u``, ``u`` recomputed from the trace's seed) lay ``e = (63/64) pi/m``
    inside the vertex's outward cone (0 when the check ran without the draws)."""
    drawn_violations: tuple[tuple[int, int], ...] = ()
    """Of those, the decisions after which the robot had not turned to that heading and stepped at
    least ``d_max / 8`` along it: violations of T13."""
    attract_drawn: int = 0
    """T14: decisions of such wide vertices that were not stopped and were on the attraction branch (both
    static thresholds below, a target heard), whose random-walk heading lay ``e`` inside the outward cone."""
    attract_violations: tuple[tuple[int, int], ...] = ()
    """Of those, the decisions after which the robot had not moved, or had turned to that heading and stepped
    less than ``d_max / 8`` along it: violations of T14."""


def wide_vertices(points: np.ndarray, n: int) -> np.ndarray:
    """The indices of the hull vertices of ``points`` (shape ``(k, 2)``, distinct) whose exterior
    angle is at least ``2 pi / n`` (with :data:`ANGLE_SLACK`), ``n >= 2``. One point has
    exterior angle ``2 pi``, the two ends of a segment ``pi`` each (both always count); points
    inside an edge are not vertices."""
    return wide_cones(points, n)[0]


def wide_cones(points: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`wide_vertices` with each vertex's outward normal cone: the direction (radians) at which
    it starts, the outward normal of the edge into the vertex, and its width counter-clockwise from
    there, the exterior angle (``2 pi`` for a single point, ``pi`` for a segment's ends)."""
    k = len(points)
    if k == 0:
        return np.zeros(0, dtype=int), np.zeros(0), np.zeros(0)
    order = sorted(range(k), key=lambda j: (float(points[j, 0]), float(points[j, 1])))

    def cross(o: int, a: int, b: int) -> float:
        return float((points[a, 0] - points[o, 0]) * (points[b, 1] - points[o, 1])
                     - (points[a, 1] - points[o, 1]) * (points[b, 0] - points[o, 0]))

    def chain(idx: list[int]) -> list[int]:
        out: list[int] = []
        for j in idx:
            while len(out) >= 2 and cross(out[-2], out[-1], j) <= 0:
                out.pop()
            out.append(j)
        return out

    lower, upper = chain(order), chain(order[::-1])
    hull = lower[:-1] + upper[:-1] if k > 1 else order
    if len(hull) == 1:
        return np.array(hull, dtype=int), np.zeros(1), np.full(1, 2 * math.pi)
    if len(hull) == 2:  # exterior angles pi, exactly, and n >= 2: each end's cone faces away from the other
        a, b = hull
        ab = math.atan2(float(points[b, 1] - points[a, 1]), float(points[b, 0] - points[a, 0]))
        return np.array(hull, dtype=int), np.array([ab + math.pi / 2, ab - math.pi / 2]), np.full(2, math.pi)
    bound = 2 * math.pi / n * (1 + ANGLE_SLACK)
    wide, start, width = [], [], []
    for a, v in enumerate(hull):  # counter-clockwise: an edge's outward normal is its direction turned by -pi/2
        prev, nxt = points[hull[a - 1]], points[hull[(a + 1) % len(hull)]]
        e1, e2 = points[v] - prev, nxt - points[v]
        ext = math.atan2(float(e1[0] * e2[1] - e1[1] * e2[0]), float(e1 @ e2))
        if ext >= bound:
            wide.append(v)
            start.append(math.atan2(float(e1[1]), float(e1[0])) - math.pi / 2)
            width.append(ext)
    return np.array(wide, dtype=int), np.array(start), np.array(width)


def inside_cone(direction: np.ndarray, start: np.ndarray, width: np.ndarray, margin: float) -> np.ndarray:
    """Whether each ``direction`` (radians) lies at least ``margin`` inside both ends of its cone
    (``start``, ``width`` as :func:`wide_cones` gives them), with :data:`ANGLE_SLACK` taken off the
    room so that a float angle at the very edge does not count."""
    off = np.mod(direction - start, 2 * math.pi)
    room = margin + ANGLE_SLACK
    return (off >= room) & (off <= width - room)


def hearing_groups(points: np.ndarray, reach: float) -> list[np.ndarray]:
    """The robots of ``points`` split into hearing groups: the connected components of the graph
    whose edges join centres at most ``reach (1 + HEARING_SLACK)`` apart. No robot hears one
    outside its group."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    k = len(points)
    pairs = cKDTree(points).query_pairs(reach * (1 + HEARING_SLACK), output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(k, k))
    _count, label = connected_components(graph, directed=False)
    order = np.argsort(label, kind="stable")
    return np.split(order, np.flatnonzero(np.diff(label[order])) + 1)


def wide_group_vertices(points: np.ndarray, reach: float, m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The vertices of every hearing group's hull whose exterior angle is at least ``2 pi / m``
    (:func:`wide_cones`), which of them are wide vertices of the whole swarm's hull too, and each
    one's outward cone in its group's hull (start and width)."""
    whole = set(wide_vertices(points, m).tolist())
    groups = hearing_groups(points, reach)
    if not groups:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=bool), np.zeros(0), np.zeros(0)
    cones = [wide_cones(points[g], m) for g in groups]
    wide = np.concatenate([g[w] for g, (w, _s, _c) in zip(groups, cones, strict=True)])
    return (wide, np.array([int(v) in whole for v in wide], dtype=bool),
            np.concatenate([s for _w, s, _c in cones]), np.concatenate([c for _w, _s, c in cones]))


def stopped_before(setup: Setup, trace: Trace, episode: int, t: int) -> np.ndarray:
    """The robots stopped before step ``t``: inside the annulus of a target encapsulated at a step
    before ``t``, at that step (Assumption 2)."""
    out = np.zeros(setup.n, dtype=bool)
    for g, s in enumerate(trace.encapsulated_at[episode]):
        if 0 <= s < t:
            dx = trace.positions[episode, s, :, 0] - setup.target_center[g, 0]
            dy = trace.positions[episode, s, :, 1] - setup.target_center[g, 1]
            dist = np.sqrt(dx * dx + dy * dy)  # as the simulator's encapsulation test computes it
            out |= (dist > setup.target_r_safe[g]) & (dist <= setup.target_r_encap[g])
    return out


def emitting_before(trace: Trace, episode: int, t: int | np.ndarray) -> np.ndarray:
    """The targets still emitting when step ``t`` is decided: not encapsulated at a step before ``t``
    (``(m,)``; for an array of steps, one row per step)."""
    enc = np.asarray(trace.encapsulated_at[episode])
    return ~((enc >= 0) & (enc < np.asarray(t)[..., None]))


def _quiet(setup: Setup, trace: Trace, episode: int, robots: np.ndarray) -> np.ndarray:
    """Which decisions of ``robots`` (a mask over the steps and robots of ``episode``, row ``t`` the decision
    of step ``t``) hear no target and read the boundary below its threshold at the state before their step:
    T13's hypotheses on the branch (docs/algorithm.md section 3). One reading of every such decision at once."""
    out = np.zeros_like(robots)
    t, r = np.nonzero(robots)
    if t.size:
        pos, gam = trace.positions[episode, t - 1, r], trace.headings[episode, t - 1, r]
        sx, sy = NP.sensor_points(setup, pos[:, 0], pos[:, 1], gam)
        zg, gdom = NP.target_readings(setup, emitting_before(trace, episode, t), sx, sy)
        tr = NP.triggers(setup, zg, gdom, NP.boundary_readings(setup, sx, sy))
        out[t, r] = ~tr.trig_e & (tr.Zg == 0)
    return out


def _open_ahead(setup: Setup, pos: np.ndarray, heading: np.ndarray, robots: np.ndarray, chunk: int = 4096) -> np.ndarray:
    """Which decisions of ``robots`` (a mask, row ``t`` the decision of step ``t``) have no other robot
    whose centre is within ``beta_r + r_r`` of theirs strictly ahead of the perpendicular to their heading
    ``heading[t - 1]``: a heading inside a hull vertex's outward cone leaves every other robot of the hull
    at another point strictly behind (``hp.behind``), and robots that near are of the vertex's hearing
    group, so of every hull T13 and T14 take. (A robot at the vertex's own point is neither, so it is not
    counted against the vertex.)"""
    out = np.zeros_like(robots)
    t_all, r_all = np.nonzero(robots)
    reach = setup.beta_r + setup.r
    for lo in range(0, t_all.size, chunk):
        t, r = t_all[lo:lo + chunk], r_all[lo:lo + chunk]
        rel = pos[t - 1] - pos[t - 1, r][:, None]                       # (decisions, robots, 2)
        h = heading[t - 1, r]
        ahead = rel[..., 0] * np.cos(h)[:, None] + rel[..., 1] * np.sin(h)[:, None] > 0
        near = np.hypot(rel[..., 0], rel[..., 1]) < reach
        near[np.arange(t.size), r] = False
        out[t, r] = ~np.any(ahead & near, axis=1)
    return out


def check_trace(params: Params, trace: Trace, episode: int = 0, *, count: bool = True,
                schedule: tuple[tuple[int, ...], tuple[int, ...]] | None = None, draws: bool = True) -> HullCheck:
    """T8's conclusion at every step of ``episode`` (a row of ``trace``), for the robots scheduled to
    decide at that step: ``schedule`` is the episode's update periods and start offsets
    (``EpisodeResult.update_period``, ``start_offset``). Without it the run must be synchronous
    (the file's ``update_period = [1]`` and ``start_offset = [0]``); otherwise ``ValueError``,
    since the file draws each episode's schedule. With ``draws``, T13's too: the random-walk draws
    of the episode are recomputed from the trace's seed and episode index (docs/algorithm.md section 9).

    With ``count = False`` only the robots that could break a theorem checked are examined: those that
    moved less than ``d_max / 8`` (standing still among them) and, with ``draws``, those that hear no
    target, read the boundary below its threshold, have no robot within ``beta_r + r_r`` ahead of their
    random-walk heading and did not turn to it; only the steps with one of them are. A robot that moved
    ``d_max / 8`` or more breaks neither T8 nor T14, and breaks T13 only by turning elsewhere while on the
    random walk below the boundary's threshold with that heading inside its outward cone (so every robot
    it can hear behind it). So the violations are those of ``count = True``, found faster, with
    ``covered``, ``near``, ``drawn`` and ``attract_drawn`` counting only what was examined."""
    setup = build(params)
    n = setup.n
    m = geometry.hull_vertices_at_most(params)
    pos, gam = trace.positions[episode], trace.headings[episode]
    decides = trace_schedule(params, schedule, len(pos) - 1)
    end = int(trace.end_step[episode])
    covered = near = examined = guaranteed = grouped = drawn = attract_drawn = 0
    bad: list[tuple[int, int]] = []
    drawn_bad: list[tuple[int, int]] = []
    attract_bad: list[tuple[int, int]] = []
    heading = None
    if draws:
        from encapverify.sim.engine import walk_draws

        u = walk_draws(trace, episode)
        heading = gam[:-1] + u * TWO_PI       # the random-walk heading each robot would take at step t = row + 1
    e_random = float(margin_random(max(m, 2))) * math.pi
    still = np.zeros((len(pos), n), dtype=bool)
    still[1:] = np.all(pos[1:] == pos[:-1], axis=2)
    short = np.zeros((len(pos), n), dtype=bool)  # moved less than d_max / 8 (standing still among them)
    short[1:] = np.hypot(*(pos[1:] - pos[:-1]).transpose(2, 0, 1)) < setup.d_max / 8 * (1 - STEP_SLACK)
    took = np.zeros((len(pos), n), dtype=bool)   # turned to its random-walk heading
    if heading is not None:
        took[1:] = gam[1:] == wrap(heading)
    if not count:  # the decisions that could break T8, T13 or T14
        suspect = short.copy()
        if heading is not None:
            turned = ~took & ~short & decides
            turned[end + 1:] = False
            suspect |= _quiet(setup, trace, episode, _open_ahead(setup, pos, heading, turned))
    for t in range(1, end + 1):
        if not count and not suspect[t].any():
            continue
        examined += 1
        stopped = stopped_before(setup, trace, episode, t)
        wide, of_swarm, start, width = wide_group_vertices(pos[t - 1], setup.beta_r + setup.r, max(m, 2))
        keep = ~stopped[wide] & decides[t, wide]
        if not count:
            keep &= suspect[t, wide]
        wide, of_swarm, start, width = wide[keep], of_swarm[keep], start[keep], width[keep]
        if wide.size == 0:
            continue
        x, y = pos[t - 1, wide, 0], pos[t - 1, wide, 1]
        sx, sy = NP.sensor_points(setup, x, y, gam[t - 1, wide])
        active = emitting_before(trace, episode, t)
        zg, gdom = NP.target_readings(setup, np.repeat(active[None], wide.size, axis=0), sx, sy)
        ze = NP.boundary_readings(setup, sx, sy)
        tr = NP.triggers(setup, zg, gdom, ze)
        ok = ~tr.static
        covered += int(ok.sum())
        grouped += int((ok & ~of_swarm).sum())
        guaranteed += int(ok.any())
        near += int((ok & ((tr.Ze > 0) | (tr.Zg > 0))).sum())
        bad += [(t, int(r)) for r in wide[ok & still[t, wide]]]
        if heading is not None:  # T13 and T14: a vertex whose random-walk heading points e inside its outward cone
            out = inside_cone(heading[t - 1, wide], start, width, e_random)
            walk = ~tr.trig_e & (tr.Zg == 0) & out
            drawn += int(walk.sum())
            drawn_bad += [(t, int(r)) for r in wide[walk & (~took[t, wide] | short[t, wide])]]
            attract = ok & (tr.Zg > 0) & out                      # T14: along that heading (the fall-back's last), d_max / 8
            attract_drawn += int(attract.sum())
            attract_bad += [(t, int(r)) for r in wide[attract & (still[t, wide] | (took[t, wide] & short[t, wide]))]]
    return HullCheck(covered, near, tuple(bad), examined, guaranteed, grouped, drawn, tuple(drawn_bad), attract_drawn,
                     tuple(attract_bad))
