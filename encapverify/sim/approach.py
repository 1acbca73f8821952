"""Theorems T9 to T12 and T15 checked on a trace (docs/theory.md): a robot alone with one target
approaches it, and one that hears no robot and no target walks at random with full steps.

A decision is *covered* when the robot deciding it is not stopped (Assumption 2), hears no robot,
reads the boundary below ``I_e^safe``, and hears exactly one emitting target, below that target's
``I_g^safe``: Algorithm 1 puts it on the attraction branch. T9 says that such a decision never
takes the robot farther from the target, and that a step along the centre of ``Theta_g^att``
(taken with probability at least ``1 / (19 + p)``) brings its squared distance down by at least
``kappa = 2 r_r d_max cos(alpha)^2``. A decision at which the same robot is on the static branch
for that target alone (the target's threshold fires, the boundary's does not) must leave it within
``r_g^encap`` (the annulus bound, ``audit.liveness.annulus``).

T10 and T11 are checked at the decisions of robots that hear no robot and no target while a target
emits, and read the boundary not at all (T10) or below ``I_e^safe`` (T11): each must step ``d_max``
at its random-walk heading, the old heading turned by ``2 pi u``.

T12 is checked at the decisions of robots in the annulus of the one emitting target they hear,
reading the boundary below ``I_e^safe`` (robots may be heard): a decision that is not a fall-back must
leave the robot in the annulus; the fall-backs, and those of them that leave it, are counted.

T15 is checked at the decisions of robots that hear one emitting target and no other, with neither static
threshold firing (robots may be heard): a decision that is not a fall-back must not leave the robot
farther from that target; the fall-backs that do are listed.

Everything is recomputed from positions, headings and encapsulation steps, with the numpy path's
reading functions and :func:`numpy_path.triggers`, the rule the controller itself applies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from encapverify.params import Params
from encapverify.sim import numpy_path as NP
from encapverify.sim.hull import stopped_before
from encapverify.sim.result import Trace
from encapverify.sim.setup import CERT_INTERIOR, TWO_PI, Setup, build, trace_schedule, wrap

DISTANCE_SLACK = 1e-12
"""Relative slack on distances compared across a step (positions are floats)."""
TURN_SLACK = 1e-12
"""A decision turned to the centre of ``Theta_g^att`` when the cosine of the difference is within
this of 1 (about 1.4e-6 radians; the candidate headings are at least 1/17 of the arc apart)."""
STEP_SLACK = 1e-9
"""Relative slack on a step's length recomputed from two float positions (T10: ``d_max``)."""


def kappa(setup: Setup) -> float:
    """T9's least decrease of the squared distance at a centre step: ``2 r_r d_max cos(alpha)^2``,
    ``alpha`` half the largest sensor gap (obligation approach.progress)."""
    c = float(np.min(setup.cos_alpha))
    return 2.0 * setup.r * setup.d_max * c * c


def candidates(setup: Setup) -> int:
    """At most how many distinct headings the attraction branch chooses among (its centre, both
    ends, the interior headings and the sensor directions), so that a uniform tie-break takes the
    centre with probability at least ``1 / candidates``."""
    return 3 + CERT_INTERIOR + setup.p


@dataclass(frozen=True)
class ApproachCheck:
    """T9 on one episode."""

    covered: int
    """Decisions covered by T9's attraction part."""
    progress: int
    """Of those, the decisions whose step brought the squared distance down by at least ``kappa``."""
    farther: tuple[tuple[int, int], ...]
    """Covered decisions (step, robot) after which the robot was farther from its target: violations."""
    avoiding: int
    """Decisions on the static branch for one heard target alone (no robot heard, boundary below its threshold)."""
    outside: tuple[tuple[int, int], ...]
    """Of those, the decisions after which the robot was beyond ``r_g^encap``: violations."""
    runs: tuple[int, ...]
    """Lengths of the maximal runs of one robot's consecutive covered decisions (its decisions in
    between all covered), the run still open at the episode's end included."""
    centre: int = 0
    """Of the covered decisions, those that turned to the centre of ``Theta_g^att`` (T9 (2))."""
    slow: tuple[tuple[int, int], ...] = ()
    """Of those, the decisions whose step lowered the squared distance by less than ``kappa``: violations."""
    silent: int = 0
    """T10: decisions of robots that heard nothing (no robot, boundary or target reading) while a
    target emitted."""
    short: tuple[tuple[int, int], ...] = ()
    """Of those, the decisions whose step was not ``d_max``: violations of T10."""
    toward: int = 0
    """Of those, the decisions that stepped within 60 degrees of the direction to the nearest emitting
    target (T10: probability 1/3 each)."""
    bearings: tuple[float, ...] = ()
    """The direction of each silent decision's step, in radians in ``[0, 2 pi)`` (T10: uniform)."""
    misturned: tuple[tuple[int, int], ...] = ()
    """Of the silent decisions, those whose new heading is not the old one turned by ``2 pi u``, ``u``
    the random-walk draw the episode's stream gave that robot at that step, recomputed from the trace's
    seed (violations of T10; empty when the check ran without the draws)."""
    turns_checked: bool = False
    """Whether the silent and quiet decisions' turns were checked against the recomputed draws."""
    quiet: int = 0
    """T11: decisions of robots that heard no robot and no target and read the boundary, below
    ``I_e^safe``, while a target emitted (T11's state less T10's silent decisions)."""
    quiet_short: tuple[tuple[int, int], ...] = ()
    """Of those, the decisions whose step was not ``d_max``: violations of T11."""
    quiet_misturned: tuple[tuple[int, int], ...] = ()
    """Of those, the decisions whose new heading is not the old one turned by ``2 pi u`` (violations of
    T11; empty when the check ran without the draws)."""
    annulus: int = 0
    """T12: decisions of robots in the annulus ``A_g`` of the one emitting target they hear, reading the
    boundary below ``I_e^safe`` (robots may be heard)."""
    left: tuple[tuple[int, int], ...] = ()
    """Of those, the decisions that are not fall-backs after which the robot was out of ``A_g``:
    violations of T12."""
    fallbacks: int = 0
    """Of the annulus decisions, the fall-backs (the attraction branch found no step), which T12 does not cover."""
    exits: tuple[tuple[int, int], ...] = ()
    """Of those fall-backs, the decisions after which the robot was out of ``A_g`` (docs/theory.md R3)."""
    crowd: int = 0
    """T15: decisions of robots that hear one emitting target and no other, with neither static threshold
    firing (the attraction branch), robots heard or not."""
    receded: tuple[tuple[int, int], ...] = ()
    """Of those, the decisions that are not fall-backs after which the robot was farther from that target:
    violations of T15."""
    crowd_fallbacks: tuple[tuple[int, int], ...] = ()
    """Of those decisions, the fall-backs after which the robot was farther from the target, which T15 does
    not cover."""


def _alone(setup: Setup, active: np.ndarray, sx: np.ndarray, sy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each decision (rows of ``sx``; ``active``, its emitting targets): how many emitting
    targets it hears, and the last one heard."""
    heard = np.zeros(sx.shape[0], dtype=np.int64)
    which = np.full(sx.shape[0], -1, dtype=np.int64)
    for g in range(setup.m):
        only = np.zeros((sx.shape[0], setup.m), dtype=bool)
        only[:, g] = active[:, g]
        z, _ = NP.target_readings(setup, only, sx, sy)
        hit = (z > 0).any(axis=1)
        heard += hit
        which = np.where(hit, g, which)
    return heard, which


def _stopped_and_emitting(setup: Setup, trace: Trace, episode: int, end: int) -> tuple[np.ndarray, np.ndarray]:
    """For every step ``t`` (rows ``0 .. end``): the robots stopped before it and the targets still
    emitting when it is decided (as :func:`encapverify.sim.hull.stopped_before` and
    :func:`~encapverify.sim.hull.emitting_before` say for one step)."""
    stopped = np.zeros((end + 1, setup.n), dtype=bool)
    emitting = np.ones((end + 1, setup.m), dtype=bool)
    for g, s in enumerate(trace.encapsulated_at[episode]):
        if 0 <= s < end:
            stopped[s + 1:] |= stopped_before(setup, trace, episode, s + 1)
            emitting[s + 1:, g] = False
    return stopped, emitting


def check_trace(params: Params, trace: Trace, episode: int = 0, *,
                schedule: tuple[tuple[int, ...], tuple[int, ...]] | None = None, draws: bool = True,
                fallbacks: bool = True) -> ApproachCheck:
    """T9's conclusions at every decision of ``episode`` (a row of ``trace``) that meets its
    hypotheses, T10's at every silent decision and T11's at every quiet one (no robot or target heard,
    the boundary read below ``I_e^safe``). ``schedule`` is the episode's update periods and
    start offsets, as for :func:`encapverify.sim.hull.check_trace` (``ValueError`` when the file draws
    them and none is given). With ``draws``, the random-walk draws ``u`` of the episode are recomputed
    from the trace's seed and episode index (docs/algorithm.md section 9), and each silent or quiet
    decision's turn is checked to be exactly ``2 pi u``. Every decision of the episode is recomputed at once.
    Without ``fallbacks``, T12's fall-back test runs only at the annulus decisions after which the
    robot was out of the annulus (and, for T15, at the decisions after which it was farther from its
    target, which are always classified): the same violations and exits, found faster, with
    ``fallbacks`` counting only those."""
    setup = build(params)
    n = setup.n
    pos, gam = trace.positions[episode], trace.headings[episode]
    end = int(trace.end_step[episode])
    decides = trace_schedule(params, schedule, len(pos) - 1)[: end + 1]
    stopped, emitting = _stopped_and_emitting(setup, trace, episode, end)
    mask = decides & ~stopped
    mask[0] = False                                    # step 0 is the initial state: nothing is decided
    tt, who = np.nonzero(mask)                         # in step order, then robot order
    if tt.size == 0:
        return ApproachCheck(0, 0, (), 0, (), (), turns_checked=draws)
    x, y = pos[tt - 1, who, 0], pos[tt - 1, who, 1]
    sx, sy = NP.sensor_points(setup, x, y, gam[tt - 1, who])
    zr = NP.robot_readings(setup, pos, tt - 1, who, sx, sy)
    active = emitting[tt]
    zg, gdom = NP.target_readings(setup, active, sx, sy)
    ze = NP.boundary_readings(setup, sx, sy)
    tr = NP.triggers(setup, zg, gdom, ze)
    heard, g = _alone(setup, active, sx, sy)
    base = ~(zr > 0).any(axis=1) & ~tr.trig_e & (heard == 1)
    attract = base & ~tr.trig_g
    avoid = base & tr.trig_g
    gi = np.maximum(g, 0)
    centre = setup.target_center[gi]
    before = np.hypot(x - centre[:, 0], y - centre[:, 1])
    after = np.hypot(pos[tt, who, 0] - centre[:, 0], pos[tt, who, 1] - centre[:, 1])
    kap = kappa(setup) * (1 - 1e-9)
    farther = attract & (after > before * (1 + DISTANCE_SLACK))
    turn = gam[tt, who] - gam[tt - 1, who]
    centred = attract & (np.cos(turn - setup.att_center[tr.kg]) >= 1 - TURN_SLACK)
    slow = centred & (before * before - after * after < kap)
    outside = avoid & (after > setup.target_r_encap[gi] * (1 + DISTANCE_SLACK))
    # T10: a robot that hears nothing while a target emits takes a step of d_max in a uniform direction
    silent = ~(zr > 0).any(axis=1) & ~(ze > 0).any(axis=1) & ~(zg > 0).any(axis=1) & active.any(axis=1)
    # T11: so does one that hears no robot and no target and reads the boundary below its threshold
    quiet = ~(zr > 0).any(axis=1) & (ze > 0).any(axis=1) & ~tr.trig_e & ~(zg > 0).any(axis=1) & active.any(axis=1)
    dx, dy = pos[tt, who, 0] - x, pos[tt, who, 1] - y
    step = np.hypot(dx, dy)
    off = np.abs(step - setup.d_max) > setup.d_max * STEP_SLACK
    short, quiet_short = silent & off, quiet & off
    bearing = np.mod(np.arctan2(dy, dx), 2 * np.pi)
    gx = np.where(active, setup.target_center[None, :, 0], np.inf)
    gy = np.where(active, setup.target_center[None, :, 1], np.inf)
    near = np.argmin(np.hypot(gx - x[:, None], gy - y[:, None]), axis=1)
    to_g = np.arctan2(setup.target_center[near, 1] - y, setup.target_center[near, 0] - x)
    toward = silent & (np.cos(bearing - to_g) >= 0.5)
    turned = np.ones(silent.shape, dtype=bool)
    if draws:
        from encapverify.sim.engine import walk_draws

        u = walk_draws(trace, episode)
        turned = gam[tt, who] == wrap(gam[tt - 1, who] + u[tt - 1, who] * TWO_PI)
    misturned, quiet_misturned = silent & ~turned, quiet & ~turned
    # T12: in the annulus, hearing that target alone and the boundary below its threshold, a decision
    # that is not a fall-back keeps the robot in the annulus; whether it is a fall-back is the
    # controller's own decision on the recomputed readings (it does not depend on the draws there)
    r_in, r_out = setup.target_r_safe[gi], setup.target_r_encap[gi]
    ring = (heard == 1) & ~tr.trig_e & (before > r_in) & (before <= r_out)
    out_after = (after <= r_in) | (after > r_out * (1 + DISTANCE_SLACK))
    # T15: on the attraction branch, hearing that target alone, a decision that is not a fall-back never
    # takes the robot farther from it, whatever robots it hears
    crowd = (heard == 1) & ~tr.static
    away = crowd & (after > before * (1 + DISTANCE_SLACK))
    in_ring = ring if fallbacks else ring & out_after
    classify = in_ring | away
    fell = np.zeros(ring.shape, dtype=bool)
    if classify.any():
        zero = np.zeros(int(classify.sum()))
        fell[classify] = NP.decide(setup, zr[classify], zg[classify], gdom[classify], ze[classify], zero, zero, zero)[2] >= 3

    def pairs(mask: np.ndarray) -> tuple[tuple[int, int], ...]:
        """The (step, robot) of every decision in ``mask``."""
        return tuple((int(t), int(r)) for t, r in zip(tt[mask], who[mask], strict=True))

    runs: list[int] = []
    for r in range(n):
        on = attract[who == r].astype(np.int8)
        edges = np.flatnonzero(np.diff(np.concatenate([[0], on, [0]])))
        runs += [int(b - a) for a, b in zip(edges[::2], edges[1::2], strict=True)]
    return ApproachCheck(int(attract.sum()), int((attract & (before * before - after * after >= kap)).sum()),
                         pairs(farther), int(avoid.sum()), pairs(outside), tuple(runs),
                         int(centred.sum()), pairs(slow), int(silent.sum()), pairs(short),
                         int(toward.sum()), tuple(float(v) for v in bearing[silent]),
                         pairs(misturned), draws, int(quiet.sum()), pairs(quiet_short), pairs(quiet_misturned),
                         int(ring.sum()), pairs(ring & ~fell & out_after), int((in_ring & fell).sum()), pairs(ring & fell & out_after),
                         int(crowd.sum()), pairs(away & ~fell), pairs(away & fell))
