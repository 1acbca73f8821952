"""The lemmas' conclusions as monitors over a recorded trajectory. Lemmas V.2, V.3 and V.5.

Each monitor reads only the trace (positions of every step), the schedule and the parameter
file, never the simulator's own counters, so a finding is recomputed independently of the
code that produced the trajectory. Floats find candidate steps; a safety violation is then
confirmed with exact rationals on the recorded float positions, and only a shortfall larger
than :data:`TOLERANCE` (relative to ``r_s^safe``) counts: the simulated trajectory carries
float rounding, and no verdict may rest on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING

import numpy as np

from encapverify import geometry, theory
from encapverify.params import Params, fmt
from encapverify.sim.setup import COLLISION_TOLERANCE, scheduled
from encapverify.theory import SAFETY_KINDS

if TYPE_CHECKING:
    from encapverify.sim.result import Trace

LEMMAS = ("safety", "deadlock", "liveness")
PAPER = {"safety": "Lemma V.2", "deadlock": "Lemma V.3", "liveness": "Lemma V.5"}

TOLERANCE = Fraction(str(COLLISION_TOLERANCE))
"""A clearance short of ``r_s^safe`` by less than ``TOLERANCE * r_s^safe`` is a near miss."""

MARGIN_CLAMP = 1e9
DEADLOCK_HOLD = 1000
"""Steps a stall must last to count as a deadlock. A memoryless robot that could not move draws a
new random heading at its next update, so one step without motion is no deadlock ("a
configuration where none of them can move", Sec. V): a stall is a deadlock only when no
unfinished robot moves for this many consecutive steps."""


def deadlock_too_short(steps: int) -> str:
    """Why a deadlock hunt of ``steps`` steps (fewer than :data:`DEADLOCK_HOLD`) cannot succeed."""
    return (f"a deadlock is a stall of {DEADLOCK_HOLD} consecutive steps (docs/algorithm.md section 7), "
            f"so runs of {steps} steps can never show one")
_BLOCK = 2_000_000
_MAX_CANDIDATES = 100_000


@dataclass(frozen=True)
class Finding:
    """Where and how one episode breaks a lemma's conclusion."""

    lemma: str
    episode: int
    step: int
    robots: tuple[int, ...]
    what: str
    margin: float
    source: str = ""
    """For safety, the source whose clearance fell short: ``"robot"``, ``"target NAME"`` or ``"boundary"``."""


@dataclass(frozen=True)
class EpisodeCheck:
    """The three conclusions on one episode: margins (negative: broken) and findings."""

    episode: int
    margins: dict[str, float]
    findings: dict[str, Finding | None]
    success: bool
    time: int | None
    t8: bool = False
    """Whether the deadlock monitor also checked theorem T8, T13 or T14 on this episode (:func:`hull`)."""
    t9_t10: bool = False
    """Whether the liveness monitor also checked theorems T9 to T12 and T15 on this episode (:func:`approach`)."""


def _clamp(x: float) -> float:
    if math.isnan(x):
        return -MARGIN_CLAMP
    return max(-MARGIN_CLAMP, min(MARGIN_CLAMP, x))


def stop_steps(params: Params, positions: np.ndarray, enc_at: np.ndarray) -> np.ndarray:
    """Step from which each robot is stopped by Assumption 2 (``len(positions)`` if never).

    A robot inside a target's annulus (Eq. 4) at the step the target is encapsulated sets
    ``u = 0`` from the next step on.
    """
    T1, n = positions.shape[0], positions.shape[1]
    stop = np.full(n, T1, dtype=np.int64)
    for g, t in enumerate(params.targets):
        at = int(enc_at[g])
        if at < 0 or at >= T1:
            continue
        c = np.array([float(t.center[0]), float(t.center[1])])
        d = np.sqrt(((positions[at] - c) ** 2).sum(axis=1))
        inside = (d > float(t.r_safe)) & (d <= float(t.r_encap))
        stop = np.where(inside, np.minimum(stop, at + 1), stop)
    return stop


def _boundary_clearance(params: Params, xy: np.ndarray) -> np.ndarray:
    """Signed distance of points (..., 2) to the workspace boundary (negative outside)."""
    env = params.environment
    if env.shape == "disk":
        assert env.radius is not None
        return float(env.radius) - np.sqrt((xy ** 2).sum(axis=-1))
    vs = [(float(x), float(y)) for x, y in env.polygon()]
    out = np.full(xy.shape[:-1], math.inf)
    for i, a in enumerate(vs):
        b = vs[(i + 1) % len(vs)]
        ex, ey = b[0] - a[0], b[1] - a[1]
        ln = math.hypot(ex, ey)
        out = np.minimum(out, (ex * (xy[..., 1] - a[1]) - ey * (xy[..., 0] - a[0])) / ln)
    return out


def _exact_point(xy: np.ndarray) -> tuple[Fraction, Fraction]:
    return Fraction(float(xy[0])), Fraction(float(xy[1]))


def safety(params: Params, positions: np.ndarray, end: int, enc_at: np.ndarray, episode: int = 0,
           kinds: tuple[str, ...] = SAFETY_KINDS) -> tuple[float, Finding | None]:
    """Smallest clearance minus ``r_s^safe`` over the run, and the first confirmed violation. Lemma V.2.

    Robots keep ``r_r^safe`` centre to centre, ``r_g^safe`` from the centre of every target
    that still emits (Assumption 2: an encapsulated target stops being a source) and
    ``r_e^safe`` from the boundary, from step 0 to ``end``. Only the clearances of ``kinds``
    are monitored.
    """
    pos = positions[: end + 1]
    T1, n = pos.shape[0], pos.shape[1]
    rs_r = params.robot.r_safe
    rs_e = params.environment.r_safe
    margin = math.inf
    candidates: list[tuple[int, str, int, int]] = []   # (step, kind, robot, other)
    block = max(1, _BLOCK // max(1, n * n))
    shrink = 1 - float(TOLERANCE) / 2
    for t0 in range(0, T1, block):
        P = pos[t0: t0 + block]
        if n > 1 and "robot" in kinds:
            diff = P[:, :, None, :] - P[:, None, :, :]
            dd = np.sqrt((diff ** 2).sum(axis=-1))
            iu = np.triu_indices(n, 1)
            pair = dd[:, iu[0], iu[1]]
            margin = min(margin, float(pair.min()) - float(rs_r))
            for s, k in zip(*np.nonzero(pair < float(rs_r) * shrink), strict=True):
                candidates.append((t0 + int(s), "robot", int(iu[0][k]), int(iu[1][k])))
        for g, tg in enumerate(params.targets if "target" in kinds else ()):
            off = int(enc_at[g])
            quiet = off if off >= 0 else T1           # a target is a source until it is encapsulated
            if t0 >= quiet:
                continue
            c = np.array([float(tg.center[0]), float(tg.center[1])])
            d = np.sqrt(((P[: quiet - t0] - c) ** 2).sum(axis=-1))
            margin = min(margin, float(d.min()) - float(tg.r_safe))
            for s, i in zip(*np.nonzero(d < float(tg.r_safe) * shrink), strict=True):
                candidates.append((t0 + int(s), "target", int(i), g))
        if "boundary" in kinds:
            bc = _boundary_clearance(params, P)
            margin = min(margin, float(bc.min()) - float(rs_e))
            for s, i in zip(*np.nonzero(bc < float(rs_e) * shrink), strict=True):
                candidates.append((t0 + int(s), "boundary", int(i), -1))
        del candidates[_MAX_CANDIDATES:]
    candidates.sort()
    for step, kind, i, j in candidates:
        f = _confirm(params, pos, step, kind, i, j, episode)
        if f is not None:
            return _clamp(margin), f
    return _clamp(margin), None


def _confirm(params: Params, pos: np.ndarray, step: int, kind: str, i: int, j: int, episode: int) -> Finding | None:
    """Exact check, on the recorded float positions, that the shortfall exceeds the tolerance."""
    a = _exact_point(pos[step, i])
    if kind == "robot":
        rs = params.robot.r_safe
        b = _exact_point(pos[step, j])
        d2 = geometry.dist2(a, b)
        limit = rs * (1 - TOLERANCE)
        if d2 >= limit * limit:
            return None
        d = math.sqrt(float(d2))
        return Finding("safety", episode, step, (i, j),
                       f"robots {i} and {j} are {d:.6f} apart at step {step}, closer than r_r^safe = {fmt(rs)} "
                       f"(short by {float(rs) - d:.6f})", d - float(rs), "robot")
    if kind == "target":
        tg = params.targets[j]
        c = (tg.center[0], tg.center[1])
        d2 = geometry.dist2(a, c)
        limit = tg.r_safe * (1 - TOLERANCE)
        if d2 >= limit * limit:
            return None
        d = math.sqrt(float(d2))
        return Finding("safety", episode, step, (i,),
                       f"robot {i} is {d:.6f} from the centre of target {tg.name} at step {step}, closer than "
                       f"r_g^safe = {fmt(tg.r_safe)} (short by {float(tg.r_safe) - d:.6f})", d - float(tg.r_safe), f"target {tg.name}")
    env = params.environment
    limit = env.r_safe * (1 - TOLERANCE)
    if geometry.clearance_at_least(env, a, limit):
        return None
    d = float(_boundary_clearance(params, pos[step, i][None, :])[0])
    return Finding("safety", episode, step, (i,),
                   f"robot {i} is {d:.6f} from the boundary at step {step}, closer than r_e^safe = {fmt(env.r_safe)} "
                   f"(short by {float(env.r_safe) - d:.6f})", d - float(env.r_safe), "boundary")


def deadlock(params: Params, positions: np.ndarray, end: int, enc_at: np.ndarray, period: tuple[int, ...],
             offset: tuple[int, ...], episode: int = 0, hold: int = DEADLOCK_HOLD) -> tuple[float, Finding | None]:
    """Smallest share of unfinished robots whose latest step moved them, and the first deadlock. Lemma V.3.

    At step ``t`` a robot is unfinished unless Assumption 2 stopped it; its latest move is the
    step length of its most recent update (every step when synchronous). A deadlock is a step
    at which every unfinished robot has started and its latest move was exactly zero: no
    robot of the swarm has ``u != 0``. Zero is exact in floats (a position plus ``0 * cos``).
    A deadlock is such a stall lasting ``hold`` consecutive steps (:data:`DEADLOCK_HOLD`); the
    finding's step is the last of them. A shorter stall leaves the margin at 0 without a finding.
    """
    pos = positions[: end + 1]
    T1, n = pos.shape[0], pos.shape[1]
    if T1 < 2:
        return 1.0, None
    stop = stop_steps(params, pos, enc_at)
    sched = scheduled(period, offset, T1 - 1)
    moved = np.zeros((T1, n), dtype=bool)
    moved[1:] = np.any(pos[1:] != pos[:-1], axis=-1)
    disp = np.zeros((T1, n))
    disp[1:] = np.sqrt(((pos[1:] - pos[:-1]) ** 2).sum(axis=-1))
    disp = np.where(moved, np.maximum(disp, np.finfo(float).tiny), 0.0)
    steps = np.arange(T1)
    # the latest update of each robot at or before step t (0: not started yet)
    latest = np.maximum.accumulate(np.where(sched, steps[:, None], 0), axis=0)
    cols = np.arange(n)[None, :]
    last = disp[latest, cols]
    started = latest > 0
    unfinished = stop[None, :] > steps[:, None]
    active = unfinished.any(axis=1) & np.all(started | ~unfinished, axis=1)
    active[0] = False
    free = np.where(unfinished, last, -np.inf).max(axis=1)
    stuck = active & (free <= 0)
    share = (unfinished & (last > 0)).sum(axis=1) / np.maximum(unfinished.sum(axis=1), 1)
    margin = float(share[active].min()) if active.any() else 1.0
    # the length of the stall ending at each step: consecutive stuck steps with the same robots
    # unfinished, counted from the step where it began (stuck[0] is always False)
    goes_on = np.zeros(T1, dtype=bool)
    goes_on[1:] = stuck[1:] & stuck[:-1] & np.all(unfinished[1:] == unfinished[:-1], axis=1)
    began = np.maximum.accumulate(np.where(stuck & ~goes_on, steps, 0))
    run = np.where(stuck, steps - began + 1, 0)
    hits = np.flatnonzero(run >= hold)
    if hits.size == 0:
        return _clamp(margin), None
    end_t = int(hits[0])
    t = end_t - hold + 1
    who = tuple(int(i) for i in np.flatnonzero(unfinished[t]))
    moves = np.where(moved[: t + 1] & unfinished[t][None, :], steps[: t + 1, None], 0).max()
    return 0.0, Finding("deadlock", episode, end_t, who,
                        f"from step {t} to step {end_t} none of the {len(who)} unfinished robots moves ({hold} steps; "
                        f"all stuck since step {int(moves) + 1})", 0.0)


def liveness(params: Params, positions: np.ndarray, end: int, enc_at: np.ndarray, steps: int, episode: int = 0) -> tuple[float, Finding | None]:
    """Share of the step budget left when the last target was encapsulated (negative: not). Lemma V.5.

    A target counts as encapsulated when the simulator shut it off (Assumption 2); the
    monitor re-counts the robots in its annulus (Eq. 4) at that step and rejects the claim
    if fewer than ``n_g`` were there.
    """
    m = len(params.targets)
    missing: list[str] = []
    last = 0
    for g, tg in enumerate(params.targets):
        at = int(enc_at[g])
        if at < 0:
            missing.append(tg.name)
            continue
        c = np.array([float(tg.center[0]), float(tg.center[1])])
        d = np.sqrt(((positions[at] - c) ** 2).sum(axis=1))
        count = int(((d > float(tg.r_safe)) & (d <= float(tg.r_encap))).sum())
        if count < tg.required:
            missing.append(tg.name)
            continue
        last = max(last, at)
    if not missing:
        return (steps - last) / steps, None
    best = []
    for tg in params.targets:
        if tg.name not in missing:
            continue
        c = np.array([float(tg.center[0]), float(tg.center[1])])
        d = np.sqrt(((positions[: end + 1] - c) ** 2).sum(axis=-1))
        count = ((d > float(tg.r_safe)) & (d <= float(tg.r_encap))).sum(axis=1)
        best.append(f"{tg.name}: at most {int(count.max())} of n_g = {tg.required} robots in its annulus (step {int(count.argmax())})")
    what = (f"{len(missing)} of {m} targets not encapsulated within {steps} steps (" + "; ".join(best)
            + "); a finite run is evidence, not proof, against eventual encapsulation")
    return -len(missing) / m, Finding("liveness", episode, steps, (), what, -len(missing) / m)


HULL_WHAT = "T8 (docs/theory.md):"
T13_WHAT = "T13 (docs/theory.md):"
T14_WHAT = "T14 (docs/theory.md):"
"""How a deadlock finding of the hull check (:func:`hull`) begins, for T8, T13 and T14, so that a
replay knows which monitor recorded it."""
HULL_THEOREMS = theory.STEP_CHECKED["deadlock"]
"""The conclusions (docs/theory.md T8, T13, T14) whose violations :func:`hull` reports."""
RANK = {"T8": 0, "T13": 1, "T14": 2}
"""Which theorem a decision that breaks several is recorded against: T8's check needs no draws."""
DRAWN = ("hull_motion", "attract_motion")
"""The conclusions of :data:`HULL_THEOREMS` about the random-walk draws (T13, T14), checked only given
the run's seed."""


def _one_episode(params: Params, positions: np.ndarray, headings: np.ndarray, end: int, enc_at: np.ndarray,
                 episode: int, seed: int = 0) -> Trace:
    """One recorded episode (of run ``seed``) as the one-row :class:`~encapverify.sim.result.Trace`
    the trace checks read."""
    from encapverify.sim.result import Trace

    centres = np.array([[float(t.center[0]), float(t.center[1])] for t in params.targets]).reshape(-1, 2)
    return Trace(positions[None], headings[None], centres, np.asarray(enc_at)[None], np.array([end]), np.array([episode]), seed)


def hull(params: Params, positions: np.ndarray, headings: np.ndarray, end: int, enc_at: np.ndarray,
         period: tuple[int, ...], offset: tuple[int, ...], episode: int = 0,
         theorems: tuple[str, ...] = ("hull_deadlock",), seed: int | None = None) -> Finding | None:
    """The first step of an episode (update periods ``period``, start offsets ``offset``) at which a
    robot that theorem T8, T13 or T14 (docs/theory.md) says moves did not: a scheduled vertex of the
    swarm's hull, or of a hearing group's, with an exterior angle of at least ``2 pi / m``, not
    stopped, and below both static thresholds (T8), or, with its random-walk heading, recomputed from
    the run's ``seed``, pointing ``e = (63/64) pi/m`` inside its outward cone, hearing no target and
    below the boundary's threshold (T13) or hearing a target below both thresholds (T14)
    (:func:`encapverify.sim.hull.check_trace`); only those of ``theorems`` (:data:`HULL_THEOREMS`),
    T13 and T14 only given the ``seed``."""
    from encapverify.sim.hull import check_trace

    drawn = seed is not None and any(c in theorems for c in DRAWN)
    tr = _one_episode(params, positions, headings, end, enc_at, episode, 0 if seed is None else seed)
    out = check_trace(params, tr, 0, count=False, schedule=(period, offset), draws=drawn)
    bad = [(t, r, "T8") for t, r in out.violations] if "hull_deadlock" in theorems else []
    bad += [(t, r, "T13") for t, r in out.drawn_violations] if drawn and "hull_motion" in theorems else []
    bad += [(t, r, "T14") for t, r in out.attract_violations] if drawn and "attract_motion" in theorems else []
    if not bad:
        return None
    t, r, kind = min(bad, key=lambda v: (v[0], v[1], RANK[v[2]]))  # at one decision, T8's (no draw needed) first
    vertex = f"robot {r}, a vertex of the swarm's hull or of a hearing group's with an exterior angle of at least 2 pi / m, not stopped, "
    drawn_heading = f"whose random-walk heading pointed e = (63/64) pi/m inside its outward cone, did not move at step {t}"
    what = {"T8": f"{HULL_WHAT} robot {r}, a vertex of the swarm's hull with an exterior angle of at least 2 pi / m, "
                  f"not stopped and below both static thresholds, did not move at step {t}",
            "T13": f"{T13_WHAT} {vertex}hearing no target and below the boundary's threshold, {drawn_heading}",
            "T14": f"{T14_WHAT} {vertex}hearing a target below both static thresholds, {drawn_heading}"}[kind]
    return Finding("deadlock", episode, t, (r,), what, 0.0)


T9_WHAT = "T9 (docs/theory.md):"
T10_WHAT = "T10 (docs/theory.md):"
T11_WHAT = "T11 (docs/theory.md):"
T12_WHAT = "T12 (docs/theory.md):"
T15_WHAT = "T15 (docs/theory.md):"
APPROACH_WHAT = (T9_WHAT, T10_WHAT, T11_WHAT, T12_WHAT, T15_WHAT)
"""How a liveness finding of the approach check (:func:`approach`) begins: a counterexample to a
proved theorem, unlike a run that merely missed a target (``str.startswith`` takes the tuple)."""
SILENT = "hearing nothing while a target emitted"
QUIET = "hearing no robot or target and reading the boundary below I_e^safe while a target emitted"
TURN = "did not turn by 2 pi u, its random-walk draw"
"""How T10's and T11's findings name the robot's state and a wrong turn."""


LIVENESS_THEOREMS = theory.STEP_CHECKED["liveness"]
"""The conclusions (docs/theory.md T9 to T12, T15) whose violations :func:`approach` reports."""
THEOREM_CHECKS = (*HULL_THEOREMS, *LIVENESS_THEOREMS)
"""Every theorem a monitor can check step by step (T8, T13 and T14 by :func:`hull`, T9 to T12 and T15 by
:func:`approach`)."""


WHAT_OF = {"hull_deadlock": HULL_WHAT, "hull_motion": T13_WHAT, "attract_motion": T14_WHAT, "target_approach": T9_WHAT, "target_search": T10_WHAT, "quiet_search": T11_WHAT,
           "annulus_keep": T12_WHAT, "crowd_approach": T15_WHAT}
"""How the finding of each theorem's check begins (its ``what``)."""


def theorems_named(what: str) -> tuple[str, ...]:
    """The theorem whose check recorded a finding that reads ``what`` (its prefix), or ``()``."""
    return tuple(c for c, prefix in WHAT_OF.items() if what.startswith(prefix))[:1]


def approach(params: Params, positions: np.ndarray, headings: np.ndarray, end: int, enc_at: np.ndarray,
             period: tuple[int, ...], offset: tuple[int, ...], episode: int = 0,
             theorems: tuple[str, ...] = LIVENESS_THEOREMS, seed: int | None = None) -> Finding | None:
    """The first decision of an episode that breaks theorem T9, T10, T11, T12 or T15 (docs/theory.md): a robot
    alone with one target, below every threshold, that moved farther from it or stepped along the
    centre of ``Theta_g^att`` without lowering its squared distance by ``kappa``, or one avoiding
    that target alone that ended beyond ``r_g^encap`` (T9); a robot that heard nothing while a target
    emitted and did not step ``d_max``, or, given the run's ``seed``, did not turn by ``2 pi u`` (T10),
    and the same for one that heard no robot or target and read the boundary below ``I_e^safe`` (T11),
    and a robot in the annulus of the one target it hears, below the boundary's threshold, that left the
    annulus at a decision that was not a fall-back (T12), and a robot on the attraction branch hearing one
    target that moved farther from it at a decision that was not a fall-back (T15)
    (:func:`encapverify.sim.approach.check_trace`); only those of ``theorems`` (conclusion ids of
    :data:`LIVENESS_THEOREMS`), the ones whose premises the case meets."""
    from encapverify.sim.approach import check_trace

    tr = _one_episode(params, positions, headings, end, enc_at, episode, 0 if seed is None else seed)
    out = check_trace(params, tr, 0, schedule=(period, offset), draws=seed is not None, fallbacks=False)
    bad: list[tuple[int, int, str]] = []
    if "target_approach" in theorems:
        bad += [(t, r, "farther") for t, r in out.farther] + [(t, r, "outside") for t, r in out.outside]
        bad += [(t, r, "slow") for t, r in out.slow]
    if "target_search" in theorems:
        bad += [(t, r, "short") for t, r in out.short] + [(t, r, "turn") for t, r in out.misturned]
    if "quiet_search" in theorems:
        bad += [(t, r, "quiet_short") for t, r in out.quiet_short] + [(t, r, "quiet_turn") for t, r in out.quiet_misturned]
    if "annulus_keep" in theorems:
        bad += [(t, r, "left") for t, r in out.left]
    if "crowd_approach" in theorems:
        bad += [(t, r, "receded") for t, r in out.receded]
    bad.sort()
    if not bad:
        return None
    t, r, kind = bad[0]
    what = {"farther": f"{T9_WHAT} robot {r}, alone with one target and below every static threshold, moved farther from it",
            "outside": f"{T9_WHAT} robot {r}, alone with one target and avoiding it, ended beyond r_g^encap, out of the annulus",
            "slow": f"{T9_WHAT} robot {r}, alone with one target and below every static threshold, stepped along the centre of "
                    "Theta_g^att but lowered its squared distance by less than kappa",
            "short": f"{T10_WHAT} robot {r}, {SILENT}, did not step d_max",
            "turn": f"{T10_WHAT} robot {r}, {SILENT}, {TURN}",
            "quiet_short": f"{T11_WHAT} robot {r}, {QUIET}, did not step d_max",
            "quiet_turn": f"{T11_WHAT} robot {r}, {QUIET}, {TURN}",
            "left": f"{T12_WHAT} robot {r}, in the annulus of the one target it hears and below the boundary's threshold, "
                    "left the annulus at a decision that was not a fall-back",
            "receded": f"{T15_WHAT} robot {r}, on the attraction branch hearing one target, moved farther from it at a "
                       "decision that was not a fall-back"}[kind]
    return Finding("liveness", episode, t, (r,), f"{what} at step {t}", -1.0)


def check_episode(params: Params, positions: np.ndarray, end: int, enc_at: np.ndarray, period: tuple[int, ...],
                  offset: tuple[int, ...], steps: int, episode: int, lemmas: tuple[str, ...] = LEMMAS,
                  kinds: tuple[str, ...] = SAFETY_KINDS, headings: np.ndarray | None = None,
                  theorems: tuple[str, ...] = THEOREM_CHECKS, seed: int | None = None) -> EpisodeCheck:
    """The conclusions of ``lemmas`` on one recorded episode (safety for the source ``kinds``).
    With ``headings`` (the episode's, from its trace), every episode is also checked against those
    of T8, T13 and T14 named in ``theorems`` (:func:`hull`; T13 and T14 given the run's ``seed``), whose violation
    is the deadlock finding (before a stall), and against those of T9 to T12 and T15 named in ``theorems``
    (:func:`approach`), whose violation is the liveness finding (before a missed target)."""
    margins: dict[str, float] = {}
    findings: dict[str, Finding | None] = {}
    t8 = False
    if "safety" in lemmas:
        margins["safety"], findings["safety"] = safety(params, positions, end, enc_at, episode, kinds)
    if "deadlock" in lemmas:
        margins["deadlock"], findings["deadlock"] = deadlock(params, positions, end, enc_at, period, offset, episode)
        mine_hull = tuple(c for c in theorems if c in HULL_THEOREMS)
        if headings is not None and mine_hull:
            # checked in a stalled episode too: a theorem's counterexample outranks the stall
            t8 = True
            theorem = hull(params, positions, headings, end, enc_at, period, offset, episode, mine_hull, seed)
            if theorem is not None:
                margins["deadlock"], findings["deadlock"] = 0.0, theorem
    ml, fl = liveness(params, positions, end, enc_at, steps, episode)
    t9_t10 = False
    if "liveness" in lemmas:
        margins["liveness"], findings["liveness"] = ml, fl
        mine = tuple(c for c in theorems if c in LIVENESS_THEOREMS)
        if headings is not None and mine:
            t9_t10 = True
            theorem = approach(params, positions, headings, end, enc_at, period, offset, episode, mine, seed)
            if theorem is not None:
                margins["liveness"], findings["liveness"] = theorem.margin, theorem
    times = [int(v) for v in enc_at if v >= 0]
    success = fl is None
    return EpisodeCheck(episode, margins, findings, success, max(times) if success and times else None, t8, t9_t10)
