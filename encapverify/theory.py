"""The two theories a verdict can certify: the paper's premises, and the corrected theory.

``paper``: the premises of Lemmas V.2, V.3 and V.5 as the paper states them (the checks of
:mod:`encapverify.checker` without a ``corrected.`` or ``audit.`` id). A ``holds`` under it says
the file meets the paper's premises, not that the paper's conclusions follow: several links of
the paper's chain are refuted (docs/audit.md, docs/theory.md).

``corrected``: the premises under which the ``corrected`` controller's conclusions are proved
as a chain of obligations in ``proofs/`` (docs/theory.md). Each conclusion is declared once
here with the links it rests on; a conclusion whose chain still has an open link is decided
``unknown`` under the corrected theory, with the open link named, so that no ``holds`` is given
for what is not proved.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

from encapverify.premises import OPEN_PREFIX

THEORIES = ("paper", "corrected")

SAFETY_KINDS = ("robot", "target", "boundary")
"""The source kinds whose clearance Lemma V.2 promises (T1, T4, T3); a campaign may attack a subset."""


@dataclass(frozen=True)
class Conclusion:
    """One conclusion of the corrected theory: what it says, the obligations it rests on, and
    the open link (empty when the chain is complete)."""

    id: str
    what: str
    links: tuple[str, ...]
    premises: tuple[str, ...]
    """Its premises: those it declares and, in :data:`CONCLUSIONS`, those of every conclusion in
    ``rests_on`` (added by :func:`_composed`)."""
    open: str = ""
    rests_on: tuple[str, ...] = ()
    """The conclusions (declared before it) whose theorems its proved part is: an open conclusion
    asks their premises too, since a file that fails one is outside that part of its chain."""


EVERY_CONCLUSION = ("corrected.model", "corrected.signal.float_reach", "corrected.arena.float_extent")
"""The premises every conclusion declares: the file runs the corrected controller with noise-free
readings, and the simulator's doubles evaluate it as the theorems take for granted."""
SAFE_STATE = (*EVERY_CONCLUSION, "model.geometry", "assumption3.monotone.robot", "assumption3.monotone.boundary",
              "assumption3.monotone.target", "safety.initial_clearance")
"""Those and the premises of the safety invariants (T1, T3, T4) that the theorems about motion and
liveness start from: a state in which every clearance holds."""


def _composed(conclusions: tuple[Conclusion, ...]) -> tuple[Conclusion, ...]:
    """``conclusions`` with each one's premises joined by those of the conclusions it rests on."""
    done: dict[str, Conclusion] = {}
    for c in conclusions:
        inherited = (p for r in c.rests_on for p in done[r].premises)
        done[c.id] = replace(c, premises=tuple(dict.fromkeys((*c.premises, *inherited))))
    return tuple(done.values())


CONCLUSIONS: tuple[Conclusion, ...] = _composed((
    Conclusion(
        "robot_safety",
        "every pair of robots stays at least r_r^safe apart at every step, synchronous or asynchronous "
        "(noise-free readings; docs/theory.md T1)",
        ("v1.reading", "cert.arc", "cert.reciprocal"),
        (*EVERY_CONCLUSION, "assumption3.monotone.robot", "safety.initial_clearance"),
    ),
    Conclusion(
        "robot_free_step",
        "a robot whose sensors hear no robot has a certified step of d_max in every direction "
        "(docs/theory.md T2)",
        ("cert.free_step",),
        (*EVERY_CONCLUSION, "corrected.certificate.free_step"),
    ),
    Conclusion(
        "boundary_safety",
        "every robot stays at least r_e^safe from the boundary of the convex arena at every step "
        "(noise-free readings; docs/theory.md T3)",
        ("wall.chord",),
        (*EVERY_CONCLUSION, "assumption3.monotone.boundary", "safety.initial_clearance", "corrected.boundary.reading",
         "model.geometry"),
    ),
    Conclusion(
        "boundary_free_step",
        "a robot whose sensors read no boundary has every step of d_max boundary-certified (docs/theory.md T3)",
        ("wall.free_step",),
        (*EVERY_CONCLUSION, "model.geometry", "assumption3.monotone.boundary",
         "corrected.boundary.reading", "corrected.boundary.free_step"),
    ),
    Conclusion(
        "target_safety",
        "every robot stays at least r_g^safe from every emitting target centre at every step (an encapsulated "
        "target falls silent, Assumption 2; noise-free readings; docs/theory.md T4)",
        ("v1.reading", "cert.arc"),
        (*EVERY_CONCLUSION, "assumption3.monotone.target", "safety.initial_clearance"),
    ),
    Conclusion(
        "pair_deadlock",
        "a robot not stopped by Assumption 2 whose sensors hear one other robot and nothing else (no boundary, no "
        "target) moves whenever it is scheduled: it has d_max certified along its sensor direction nearest the way "
        "straight away from that robot, and the fall-back tries every sensor direction; so two such robots never stand "
        "still together (noise-free readings; docs/theory.md T6)",
        ("v1.reading", "cert.free_step", "dead.pair", "wall.free_step", "target.free_step"),
        (*SAFE_STATE, "corrected.certificate.free_step",
         "corrected.boundary.reading", "corrected.boundary.free_step", "corrected.target.free_step", "corrected.deadlock.sensors",
         "corrected.deadlock.step", "corrected.deadlock.step_floor", "corrected.deadlock.sensor_margin"),
    ),
    Conclusion(
        "crowd_deadlock",
        "in open space a swarm whose hull has at most m = min(n, H) <= 63 vertices (H from the arena's perimeter), "
        "none stopped by Assumption 2 and none hearing a boundary or a "
        "target, has a robot that moves whenever it is scheduled: the hull robot with the widest exterior angle, whose "
        "heard robots all lie e = pi/m - pi/64 behind the perpendicular to a heading of the certificate fall-back, has "
        "d_max / 8 certified along it (the half-plane lemma); so with synchronous updates such a swarm never stands "
        "still (noise-free readings; docs/theory.md T7)",
        ("v1.reading", "hp.behind", "hp.nearest", "hp.window", "hp.sector", "cert.arc", "wall.free_step", "target.free_step"),
        (*SAFE_STATE, "corrected.boundary.reading", "corrected.boundary.free_step", "corrected.target.free_step",
         "corrected.deadlock.halfplane"),
    ),
    Conclusion(
        "hull_deadlock",
        "in a swarm whose hull has at most m = min(n, H) <= 63 vertices, every vertex of the robots' convex hull "
        "whose exterior angle is at least 2 pi / m (there is always one) that is not stopped by Assumption 2 and whose boundary and target readings "
        "are below I_e^safe and I_g^safe (Algorithm 1's attraction or random-walk branch) moves whenever it is "
        "scheduled: its heard robots all lie e = pi/m - pi/64 behind the perpendicular to a heading of the "
        "certificate fall-back, which has d_max / 8 robot-certified (the half-plane lemma), and below those "
        "thresholds the boundary and target certificates pass every step of d_max; so a synchronous step without "
        "motion needs every such vertex stopped or on the static-avoidance branch; the same holds for the hull of "
        "each hearing group (robots linked by centres less than beta_r + r_r apart), which hears no robot outside "
        "it (noise-free readings; docs/theory.md T8)",
        ("v1.reading", "hp.behind", "hp.nearest", "hp.window", "hp.sector", "cert.arc", "wall.chord", "wall.below", "wall.free_step",
         "target.below", "target.free_step"),
        (*SAFE_STATE, "corrected.boundary.reading",
         "corrected.deadlock.halfplane", "corrected.boundary.below_threshold", "corrected.target.below_threshold"),
    ),
    Conclusion(
        "hull_motion",
        "for every m = min(n, H) (no bound of 63), every vertex of the robots' convex hull, or of a hearing group's, whose "
        "exterior angle is at least 2 pi / m, that is not stopped by Assumption 2, hears no target and reads the boundary "
        "below I_e^safe (Algorithm 1's random-walk branch) moves whenever its random-walk heading lies e = (63/64) pi/m "
        "inside its outward normal cone: its heard robots then all lie e behind the perpendicular to that heading, which "
        "has d_max / 8 robot-certified (the half-plane lemma at e), and the boundary and target certificates pass every "
        "step of d_max there; a fresh uniform heading does so with probability at least 1 / (64 m) at each of its "
        "decisions, whatever happened before, so a robot stays still at k of its decisions at which it is such a vertex "
        "with probability at most (1 - 1 / (64 m))^k (noise-free readings; docs/theory.md T13)",
        ("v1.reading", "hp.behind", "hp.nearest", "hp.window", "hp.sector", "cert.arc", "wall.chord", "wall.below", "wall.free_step",
         "target.free_step"),
        (*SAFE_STATE, "corrected.boundary.reading",
         "corrected.deadlock.halfplane_random", "corrected.boundary.below_threshold", "corrected.target.free_step"),
    ),
    Conclusion(
        "attract_motion",
        "for every m = min(n, H) (no bound of 63), every vertex of the robots' convex hull, or of a hearing group's, whose "
        "exterior angle is at least 2 pi / m, that is not stopped by Assumption 2, hears a target and reads both boundary "
        "and targets below I_e^safe and I_g^safe (Algorithm 1's attraction branch) moves whenever its random-walk heading "
        "lies e = (63/64) pi/m inside its outward normal cone: the fall-back's last heading, after the sensor directions "
        "and the grid, is that heading, along which the half-plane lemma at e certifies d_max / 8 for the robot "
        "certificate and, below those thresholds, the boundary and target certificates pass every step of d_max; a fresh "
        "uniform draw does so with probability at least 1 / (64 m) at each decision, whatever happened before, so a robot "
        "stays still at k of its decisions at which it is such a vertex with probability at most (1 - 1 / (64 m))^k "
        "(noise-free readings; docs/theory.md T14)",
        ("v1.reading", "hp.behind", "hp.nearest", "hp.window", "hp.sector", "cert.arc", "wall.chord", "wall.below", "wall.free_step",
         "target.below", "target.free_step"),
        (*SAFE_STATE, "corrected.boundary.reading",
         "corrected.deadlock.halfplane_random", "corrected.boundary.below_threshold", "corrected.target.below_threshold"),
    ),
    Conclusion(
        "deadlock",
        "no two or more robots are stuck with d = 0 for good",
        ("cert.free_step", "cert.reciprocal.contact", "dead.pair", "wall.below", "target.below", "dead.corridor",
         "dead.diameter", "dead.corner"),
        (*EVERY_CONCLUSION, "deadlock.placement", "corrected.deadlock.sensors", "corrected.deadlock.step",
         "corrected.deadlock.step_floor", "corrected.deadlock.sensor_margin", "corrected.deadlock.halfplane_random",
         "corrected.boundary.below_threshold", "corrected.target.below_threshold", "corrected.deadlock.corridor"),
        open="proved for two robots that hear only each other (dead.pair, docs/theory.md T6), in open space for a "
             "swarm whose hull has at most m = min(n, H) <= 63 vertices, none of them stopped (crowd_deadlock, docs/theory.md T7, under "
             "corrected.deadlock.halfplane), and for every such swarm in which a hull vertex whose "
             "exterior angle is at least 2 pi / m is neither stopped nor on the static-avoidance branch "
             "(hull_deadlock, docs/theory.md T8: that vertex moves), and for every m, where T8 needs m <= 63 (H = floor(P / "
             "r_r^safe), P the perimeter of the arena inset by r_e^safe), for a robot that is a wide vertex, not stopped and below "
             "both thresholds: that it stays still at infinitely many of the decisions at which it is one has probability 0 (under "
             "corrected.deadlock.halfplane_random: hull_motion, docs/theory.md T13, on the random walk; attract_motion, "
             "docs/theory.md T14, on the attraction branch); refuted beside a boundary for a chain of robots at contact across two "
             "parallel walls exactly 2 r_e^safe + (k - 1) r_r^safe apart, which can step only along the walls and never "
             "moves unless a robot's heading is aligned with them (dead.corridor, docs/theory.md R1), along a disk's "
             "diameter that long and between two corners of the inset arena that far apart, whose end robots have no "
             "step at all (dead.diameter, dead.corner); premise corrected.deadlock.corridor rejects such arenas; open "
             "when every hull vertex with an exterior angle of at least 2 pi / m is stopped or on the static-avoidance "
             "branch (a boundary or target reading at or above its threshold), and for a group "
             "stuck for good while other robots move within hearing range of it (beta_r + r_r; at a step with none in range, "
             "T8's corollary for hearing groups needs every wide vertex of the group's own hull stopped or on the "
             "static-avoidance branch), where points of F that no robot occupies but the readings do not rule out can "
             "block every heading of every robot, as in the falsifier's jams of four to six robots with p = 3 sensors (designs outside "
             "corrected.deadlock.sensors, docs/theory.md Evidence)",
        rests_on=("robot_safety", "boundary_safety", "target_safety", "pair_deadlock", "hull_motion", "attract_motion"),
    ),
    Conclusion(
        "target_approach",
        "a robot not stopped by Assumption 2 that hears no robot, reads the boundary below I_e^safe and hears one "
        "emitting target alone, below its I_g^safe, is on the attraction branch and never moves farther from that "
        "target; at each such decision it steps d_max along the centre of Theta_g^att with probability at least "
        "1 / (19 + p), which brings its squared distance to the target down by at least 2 r_r d_max cos(alpha)^2; "
        "so, with probability 1, no robot stays in that state at all its decisions for good, and it leaves it "
        "after at most (19 + p) ceil(((beta_g + r_r)^2 - (r_g^safe)^2) / (2 r_r d_max cos(alpha)^2)) such decisions "
        "on average; and a decision at which that target's threshold fires, the boundary's does not and no robot "
        "is heard leaves the robot within r_g^encap, in the annulus (noise-free readings; docs/theory.md T9)",
        ("v1.reading", "v1.estimate.outside", "eq8.step.worst", "cert.free_step", "wall.chord", "wall.below",
         "wall.free_step", "target.below", "target.free_step", "approach.progress", "v5.annulus.exact"),
        (*SAFE_STATE, "corrected.certificate.free_step",
         "corrected.boundary.reading", "corrected.boundary.below_threshold", "corrected.target.below_threshold",
         "corrected.target.threshold_scale", "corrected.deadlock.sensors", "corrected.sensors.float_gap",
         "audit.liveness.annulus"),
    ),
    Conclusion(
        "target_search",
        "a robot not stopped by Assumption 2 that hears nothing (no robot, boundary or target reading) while a target "
        "emits is on the random-walk branch and steps d_max in a direction uniform on the circle; with probability 1/3 "
        "that direction is within 60 degrees of a given emitting target, and while the robot is at least beta_g from "
        "it such a step lowers its squared distance by at least d_max (beta_g - d_max); within beta_g it hears the "
        "target; so a robot that hears nothing stops hearing nothing within N + 1 decisions, N = ceil((D^2 - "
        "beta_g^2) / (d_max (beta_g - d_max))) (D the arena's diameter), with probability at least 3^-N while that "
        "target emits, and with probability 1 no robot hears nothing for good while some target emits (noise-free "
        "readings; docs/theory.md T10)",
        ("cert.free_step", "wall.free_step", "target.free_step", "walk.progress"),
        (*SAFE_STATE, "corrected.certificate.free_step",
         "corrected.boundary.reading", "corrected.boundary.free_step", "corrected.target.free_step", "corrected.deadlock.sensors"),
    ),
    Conclusion(
        "quiet_search",
        "a robot not stopped by Assumption 2 that hears no robot and no target and reads the boundary below I_e^safe "
        "(or not at all) while a target emits is on the random-walk branch and steps d_max in a direction uniform on "
        "the circle, its boundary certificate passing every step of d_max below that threshold (wall.below); so, as "
        "in T10 with that state in place of hearing nothing, it leaves that state (hears a robot or a target, or reads "
        "the boundary at or above I_e^safe) within N + 1 decisions with probability at least 3^-N while that target "
        "emits, and with probability 1 no robot stays in it for good while some target emits (noise-free readings; "
        "docs/theory.md T11)",
        ("cert.free_step", "wall.chord", "wall.below", "wall.free_step", "target.free_step", "walk.progress"),
        (*SAFE_STATE, "corrected.certificate.free_step",
         "corrected.boundary.reading", "corrected.boundary.below_threshold", "corrected.target.free_step",
         "corrected.deadlock.sensors"),
    ),
    Conclusion(
        "annulus_keep",
        "a robot not stopped by Assumption 2 that is in the annulus A_g of the one emitting target it hears and reads "
        "the boundary below I_e^safe ends each of its decisions that is not a fall-back within r_g^encap of that target "
        "(and at least r_g^safe from it, T4), whatever robots it hears: on the attraction branch its step never takes "
        "it farther from the target, and on the static branch for that target it ends within r_g^encap; so at a step at "
        "which every robot in A_g meets these conditions and none falls back, the number of robots in A_g does not fall "
        "(noise-free readings; the fall-back can take a robot out, and so can a decision beside the boundary: "
        "docs/theory.md T12 and R3)",
        ("v1.reading", "v1.estimate.outside", "eq8.step.worst", "v5.annulus.exact", "annulus.keep", "cert.arc"),
        (*EVERY_CONCLUSION, "model.geometry", "assumption3.monotone.target", "safety.initial_clearance",
         "corrected.target.threshold_scale", "corrected.sensors.float_gap", "audit.liveness.annulus"),
    ),
    Conclusion(
        "crowd_approach",
        "a robot not stopped by Assumption 2 that hears one emitting target and no other, with neither static threshold "
        "firing (so on the attraction branch), ends each of its decisions that is not a fall-back no farther from that "
        "target, wherever it is and whatever robots it hears (the certificates only shorten the worst-case attraction "
        "step); the fall-back can take it farther (noise-free readings; docs/theory.md T15)",
        ("v1.reading", "v1.estimate.outside", "eq8.step.worst", "cert.arc"),
        (*EVERY_CONCLUSION, "model.geometry", "assumption3.monotone.target", "safety.initial_clearance",
         "corrected.sensors.float_gap"),
    ),
    Conclusion(
        "liveness",
        "every target is eventually encapsulated by n_g robots (Assumption 2)",
        ("v5.annulus.exact", "eq18.inner", "approach.progress", "walk.progress", "annulus.keep"),
        (*EVERY_CONCLUSION, "model.geometry", "assumption1.target_separation", "problem.robot_count", "audit.liveness.annulus",
         "audit.liveness.capacity", "corrected.liveness.room", "corrected.liveness.ring"),
        open="proved for a robot alone with one target, which reaches the annulus with probability 1 and stays in it "
             "while alone (target_approach, docs/theory.md T9), so with probability 1 no target with n_g = 1 stays "
             "unencapsulated while a robot stays alone with it; and for a robot that hears nothing, which with probability 1 "
             "comes to hear something: a robot, the boundary or a target (target_search, docs/theory.md T10), and for one "
             "that hears no robot or target and reads the boundary below I_e^safe, which with probability 1 comes to hear a "
             "robot or a target or to read the boundary at or above that threshold (quiet_search, docs/theory.md T11); refuted "
             "in the tip of a sharp corner, where the boundary certificate passes no step in any orientation and a lone "
             "robot never moves (measured for corners from 8 to 16 degrees at examples/sharp-corner.toml's parameters, "
             "docs/theory.md R2), and for every controller that keeps Lemma V.2's clearances beside a corner where the band r_e^safe wide along the "
             "boundary cuts into the annulus and leaves room for fewer than n_g robots (live.room, docs/theory.md R4; "
             "premise corrected.liveness.room rejects such files), and, with noise-free synchronous updates, for every "
             "deterministic rule that keeps the clearances in a disk centred on a lone target, from an evenly spaced ring of "
             "more robots than the circle of radius r_g^encap holds r_r^safe apart, which stays symmetric and so never enters "
             "the annulus (live.ring, docs/theory.md R5; the corrected controller draws its argmax ties, which broke rings of "
             "12 and 13, but its ring of 14 robots of examples/corrected.toml meets no tie and repeated a three-step cycle over "
             "3000 steps, and none of 100 starts drawn within 3e-5 of it came in over 1000 steps; premise "
             "corrected.liveness.ring rejects such swarms); open: "
             "that robots reach a target's influence region from beside a boundary (reading it at or above I_e^safe) or "
             "among other robots (the paper "
             "cites a random-walk lemma for one robot, not for a swarm whose members block each other), that they "
             "approach it while they hear other robots or read a boundary at or above its threshold (where the "
             "certificates may shorten or refuse the centre step; on the attraction branch a robot that hears one "
             "target never moves farther from it but at a fall-back, whatever robots it hears: crowd_approach, "
             "docs/theory.md T15), and that n_g of them are in the annulus at one "
             "step: a robot in the annulus that hears that target alone and reads the boundary below I_e^safe stays there "
             "at every decision but a fall-back (annulus_keep, docs/theory.md T12), the fall-back does take robots out of "
             "it (docs/theory.md R3), and robots reading the boundary at or above its threshold leave it at other "
             "decisions too; these rest on deadlock freedom, "
             "proved only in part (see deadlock)",
        rests_on=("target_approach", "target_search", "quiet_search", "annulus_keep", "crowd_approach", "deadlock"),
    ),
))


def open_conclusions() -> tuple[Conclusion, ...]:
    """The corrected theory's conclusions that are not proved yet."""
    return tuple(c for c in CONCLUSIONS if c.open)


SCOPES: dict[str, tuple[str, ...]] = {
    "safety": ("robot_safety", "boundary_safety", "target_safety"),
    "proved": tuple(c.id for c in CONCLUSIONS if not c.open),
}
"""Names that stand for several conclusions in :func:`resolve`: ``safety`` (``check --conclusions
safety``) and ``proved``, every conclusion whose chain has no open link."""

ATTACKS: dict[str, tuple[str, ...]] = {
    "safety": SCOPES["safety"],
    "deadlock": ("pair_deadlock", "crowd_deadlock", "hull_deadlock", "hull_motion", "attract_motion", "deadlock"),
    "liveness": tuple(c.id for c in CONCLUSIONS),
}
"""The conclusions a falsifier lemma attacks (``falsify --lemma``): under the corrected preset a
drawn case must meet their premises, and only theirs, so that a counterexample is one to a
theorem whose premises hold (liveness rests on every other conclusion)."""


STEP_CHECKED: dict[str, tuple[str, ...]] = {
    "deadlock": ("hull_deadlock", "hull_motion", "attract_motion"),
    "liveness": ("target_approach", "target_search", "quiet_search", "annulus_keep", "crowd_approach"),
}
"""The theorems of each falsifier lemma that its monitor checks step by step on a campaign's
episodes (T8, T13 and T14; T9 to T12 and T15), the ones ``falsify --conclusions`` can narrow a campaign to."""


def step_checked_ids() -> tuple[str, ...]:
    """Every theorem of :data:`STEP_CHECKED`, lemma by lemma: what ``falsify --conclusions`` takes."""
    return tuple(c for ids in STEP_CHECKED.values() for c in ids)


def step_checked(named: Iterable[str]) -> None:
    """``ValueError`` naming every one of ``named`` that is not a theorem of :data:`STEP_CHECKED`, with
    the valid names: what ``falsify --conclusions`` and a counterexample's record take."""
    valid = step_checked_ids()
    bad = [n for n in named if n not in valid]
    if bad:
        raise ValueError(f"{', '.join(bad)}: not a theorem the falsifier's monitors check step by step; valid: {', '.join(valid)}")


def narrowed(named: Iterable[str]) -> tuple[str, ...]:
    """The theorems of :data:`STEP_CHECKED` that ``named`` (names of :func:`resolve`, as ``falsify
    --conclusions`` takes them) selects, in declaration order. ``ValueError`` when it selects a
    conclusion that no monitor checks step by step, or names an unknown one."""
    checked = set(step_checked_ids())
    chosen = [c.id for c in resolve(named)]
    other = [c for c in chosen if c not in checked]
    if other:
        raise ValueError(f"{', '.join(other)}: not a theorem a monitor checks step by step; a campaign narrows to "
                         + "; ".join(f"{lemma} {', '.join(ids)}" for lemma, ids in STEP_CHECKED.items()))
    return tuple(chosen)


def attacks(lemma: str, named: Iterable[str] = ()) -> tuple[str, ...]:
    """The conclusions a falsifier ``lemma`` attacks (:data:`ATTACKS`), or with ``named`` only the
    theorems it checks step by step that ``named`` selects (:func:`narrowed`), in declaration order.
    ``ValueError`` when ``named`` selects one no monitor checks, or none of the lemma's."""
    named = tuple(named)
    if not named:
        return ATTACKS[lemma]
    chosen = narrowed(named)
    out = tuple(c for c in STEP_CHECKED.get(lemma, ()) if c in chosen)
    if not out:
        mine = STEP_CHECKED.get(lemma)
        raise ValueError(f"{','.join(named)} names no theorem that the {lemma} lemma checks step by step; "
                         + (f"it checks {', '.join(mine)}" if mine else "it checks none (narrow a safety campaign's "
                                                                        "clearances with --kind)"))
    return out


def valid_names() -> tuple[str, ...]:
    """What ``--conclusions`` accepts: the names of :data:`SCOPES`, then every conclusion id."""
    return (*SCOPES, *(c.id for c in CONCLUSIONS))


def resolve(names: Iterable[str]) -> tuple[Conclusion, ...]:
    """The conclusions that ``names`` (conclusion ids, or a name of :data:`SCOPES`) select, in
    the order of :data:`CONCLUSIONS`. ``ValueError`` names what is valid."""
    by_id = {c.id: c for c in CONCLUSIONS}
    wanted: set[str] = set()
    for name in names:
        if not isinstance(name, str):
            raise ValueError(f"conclusions must be names (strings), got {name!r}")
        if name in SCOPES:
            wanted.update(SCOPES[name])
        elif name in by_id:
            wanted.add(name)
        else:
            raise ValueError(f"unknown conclusion {name!r}; valid: {', '.join(valid_names())}")
    if not wanted:
        raise ValueError("no conclusion named; valid: " + ", ".join(valid_names()))
    return tuple(c for c in CONCLUSIONS if c.id in wanted)


def premises_met(conclusion: str, failing: Iterable[str]) -> bool:
    """Whether a case whose failing checks are ``failing`` meets every premise of ``conclusion``
    (a conclusion id), so that its conclusion may be checked on it (the falsifier does so for T8,
    ``hull_deadlock``)."""
    chosen = resolve((conclusion,))
    return not any(covers(chosen, f) for f in failing)


def covers(conclusions: Iterable[Conclusion], check_id: str) -> bool:
    """Whether ``check_id`` is a premise of one of ``conclusions`` (a premise declared per target,
    like ``corrected.target.free_step``, covers each target's check) or the open link of one."""
    for c in conclusions:
        if c.open and check_id == f"{OPEN_PREFIX}.{c.id}":
            return True
        if any(check_id == p or check_id.startswith(p + ".") for p in c.premises):
            return True
    return False
