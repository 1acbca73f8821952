"""Counterexample files and their exact replay. docs/interface.md section 5; Lemmas V.2, V.3, V.5.

A counterexample is a complete parameter file (``swarm.initial`` fixed, every number an exact
decimal) plus a ``[counterexample]`` table naming the lemma, seed, episode, step, robots, source
and margin, and a fingerprint (:func:`fingerprint`) of every parameter the run depends on.
Episode ``k`` of seed ``S`` is the same whatever batch it runs in, so replaying the file
reruns exactly the recorded trajectory and the monitors of :mod:`encapverify.falsifier.monitors`
find the same violation at the same step. A replay is *exact* only when the fingerprint of the
file matches the recorded one and the violation agrees with the record (docs/interface.md
section 5.3).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import Any

import numpy as np

from encapverify import params as params_mod
from encapverify import tomlwrite
from encapverify.errors import UsageError
from encapverify.falsifier import monitors
from encapverify.falsifier.monitors import PAPER, EpisodeCheck, Finding
from encapverify.params import Params, fmt
from encapverify.theory import attacks


@dataclass(frozen=True)
class Counterexample:
    """A saved counterexample: its file text and what it shows."""

    lemma: str
    name: str
    text: str
    finding: Finding
    premises_hold: bool
    failing_premises: tuple[str, ...]
    description: str
    replayed: bool

    @property
    def refutes(self) -> bool:
        """Whether it counts as falsifying its lemma: it replayed exactly and, for liveness, breaks
        theorem T9, T10 or T11 (a missed target is evidence, not a counterexample)."""
        return self.replayed and (self.lemma != "liveness" or self.finding.what.startswith(monitors.APPROACH_WHAT))

    def to_json(self) -> dict[str, Any]:
        f = self.finding
        return {"lemma": self.lemma, "name": self.name, "episode": f.episode, "step": f.step, "robots": list(f.robots),
                "what": f.what, "margin": f.margin, "premises_hold": self.premises_hold,
                "failing_premises": list(self.failing_premises), "case": self.description, "replayed": self.replayed}


@dataclass(frozen=True)
class ReplayResult:
    """What a replay of a counterexample file found."""

    path: str
    lemma: str
    recorded: dict[str, Any]
    check: EpisodeCheck
    finding: Finding | None
    recurs: bool
    exact: bool
    narrative: tuple[str, ...]
    trace: Any = field(repr=False, compare=False)
    """The replayed episode's :class:`encapverify.sim.Trace` (for animation)."""
    status: str = ""
    """``"exact"``, ``"differs"`` (recurs, not as recorded), ``"unconfirmed"`` (recurs as recorded,
    but the file has no fingerprint to confirm its parameters by) or ``"absent"`` (does not recur)."""
    differences: tuple[str, ...] = ()
    """What differs from the record, in words (empty when nothing does)."""
    fingerprint: str = ""
    """:func:`fingerprint` of the replayed file."""

    def to_json(self) -> dict[str, Any]:
        f = self.finding
        return {"path": self.path, "lemma": self.lemma, "paper": PAPER[self.lemma], "recorded": self.recorded,
                "recurs": self.recurs, "exact": self.exact, "status": self.status,
                "differences": list(self.differences), "params_sha256": self.fingerprint,
                "found": None if f is None else {"episode": f.episode, "step": f.step, "robots": list(f.robots),
                                                  "source": f.source, "what": f.what, "margin": f.margin},
                "margins": self.check.margins, "narrative": list(self.narrative)}


MARGIN_REL = 1e-12
"""Relative agreement of a replayed margin with the recorded one for an exact replay."""
MARGIN_FLOOR = 1e-12
"""Margins smaller than this in magnitude are written as 0 (a parameter file reads no smaller
number) and agree with any margin below it."""
LEGACY_MARGIN_ABS = 5e-10
"""Files without ``params_sha256`` (written before it existed) rounded the margin to 9 decimals."""
FINGERPRINT_FORMAT = "encapverify counterexample fingerprint 1"
IMPLEMENTATION_KEYS = ("kernel", "grid", "preset")
"""Controller keys left out of the fingerprint: the implementation and the neighbour search give
identical trajectories, and a preset is only its options' values, which are in it."""


def _margin_value(x: float) -> Fraction:
    """A margin as the shortest decimal that reads back as the same float (0 below :data:`MARGIN_FLOOR`)."""
    if not math.isfinite(x) or abs(x) < MARGIN_FLOOR:
        return Fraction(0)
    return Fraction(repr(float(x)))


def _q(x: Fraction | int) -> str:
    f = Fraction(x)
    return f"{f.numerator}/{f.denominator}"


def _law(s: params_mod.SignalLaw) -> dict[str, Any]:
    return {"law": s.law, "strength": _q(s.strength), "scale": None if s.scale is None else _q(s.scale), "expr": s.expr}


def fingerprint(params: Params, seed: int, episode: int, conclusions: Sequence[str] = ()) -> str:
    """SHA-256 of a canonical form of everything the replayed episode depends on, and of the
    ``conclusions`` recorded (``falsify --conclusions``: they choose the premises a replay decides;
    left out when there are none, so that other files keep their fingerprints).

    The parameters of the robots, swarm (with ``swarm.initial``), environment, targets, noise,
    schedule and step budget, the effective value of every controller option that changes a
    decision, and the run's seed and episode; exact values as ``p/q`` in sorted JSON. Left out:
    the name, comments and layout, ``simulation.episodes`` and ``simulation.seed`` (the replay
    runs episode ``episode`` of ``seed`` alone), and :data:`IMPLEMENTATION_KEYS`.
    """
    from encapverify.params import CONTROLLER_KEYS

    r, sw, e, n, sim = params.robot, params.swarm, params.environment, params.noise, params.simulation
    doc = {
        "format": FINGERPRINT_FORMAT,
        "robot": {"radius": _q(r.radius), "sensor_angles_deg": [_q(a) for a in r.sensor_angles_deg], "d_max": _q(r.d_max),
                  "r_safe": _q(r.r_safe), "beta": _q(r.beta), "signal": _law(r.signal)},
        "swarm": {"count": sw.count, "initial": None if sw.initial is None else [[_q(v) for v in row] for row in sw.initial]},
        "environment": {"shape": e.shape, "r_safe": _q(e.r_safe), "beta": _q(e.beta), "signal": _law(e.signal),
                        "width": None if e.width is None else _q(e.width), "height": None if e.height is None else _q(e.height),
                        "radius": None if e.radius is None else _q(e.radius), "vertices": [[_q(x), _q(y)] for x, y in e.vertices]},
        "targets": [{"name": t.name, "center": [_q(t.center[0]), _q(t.center[1])], "radius": _q(t.radius),
                     "r_safe": _q(t.r_safe), "r_encap": _q(t.r_encap), "beta": _q(t.beta), "required": t.required,
                     "signal": _law(t.signal)} for t in params.targets],
        "noise": {"level": _q(n.level), "mode": n.mode, "truncate": _q(n.truncate), "truncate_static": _q(n.truncate_static),
                  "static_threshold_scale": _q(n.static_threshold_scale)},
        "simulation": {"steps": sim.steps, "update_period": list(sim.update_period), "start_offset": list(sim.start_offset)},
        "controller": {k: (_q(v) if isinstance(v, Fraction) else v)
                       for k in sorted(CONTROLLER_KEYS) if k not in IMPLEMENTATION_KEYS
                       for v in (params.controller.effective(k),)},
        "run": {"seed": int(seed), "episode": int(episode)},
    }
    if conclusions:
        doc["conclusions"] = sorted(set(conclusions))   # the same names in any order
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def header(lemma: str, source: str, premises_hold: bool, failing: tuple[str, ...], finding: Finding,
           corrected: bool = False, named: Sequence[str] = ()) -> str:
    """The comment block at the top of a counterexample file; ``corrected``: found by a campaign of
    the corrected preset, whose cases meet the premises of the corrected conclusions the lemma
    attacks too (:func:`encapverify.theory.attacks`, narrowed by ``named``: ``falsify --conclusions``)."""
    lines = [f"Counterexample to {PAPER[lemma]} ({lemma}) found by `encapverify falsify {source}`.",
             finding.what + "."]
    if lemma == "liveness" and finding.what.startswith(monitors.APPROACH_WHAT):
        lines.append("It breaks a proved theorem about single decisions, which a finite run can refute.")
    elif lemma == "liveness":
        lines.append("A finite run cannot refute liveness: this is evidence, not proof.")
    against = "the corrected theory (docs/theory.md)" if corrected else "the paper"
    if premises_hold and corrected:
        lines.append("Every premise of the paper, and of the corrected theory's " + ", ".join(attacks(lemma, named))
                     + ", holds for this file: the violation")
        lines.append("is a finding against the corrected theory (or against the simulator's corrected controller; see docs/theory.md).")
    elif premises_hold:
        lines.append("Every premise `encapverify check` decides holds for this file: the violation is a finding against the paper")
        lines.append("(or against the simulator's reading of Algorithm 1; see docs/algorithm.md).")
    else:
        lines.append("Premises that fail for this file: " + ", ".join(failing) + ".")
        lines.append(f"A counterexample is expected here; it is not a finding against {against}.")
    lines.append("Replay it exactly with: encapverify replay THIS_FILE")
    return "\n".join(lines)


def build(case_params: Params, finding: Finding, *, source: str, name: str, premises_hold: bool,
          failing: tuple[str, ...], description: str, found_by: str, corrected: bool = False,
          named: Sequence[str] = ()) -> Counterexample:
    """A counterexample file for ``finding`` on ``case_params``, verified by replaying it
    (``named``: the conclusion names of ``falsify --conclusions``, recorded in the file so that a
    replay decides the premises of the same conclusions).

    For safety and deadlock the step budget is cut to the violation step (the trajectory up to
    it is unchanged: every random stream is drawn step by step); if the cut file did not
    reproduce the finding, the uncut one is used.
    """
    sim = case_params.simulation
    base = replace(case_params, name=name, counterexample=None, source_text="", path=name + ".toml")
    candidates = []
    if finding.lemma != "liveness":
        candidates.append(max(1, finding.step))
    candidates.append(sim.steps)
    table: dict[str, Any] = {"lemma": finding.lemma, "seed": sim.seed, "episode": finding.episode, "step": finding.step,
                             "robots": list(finding.robots)}
    if finding.source:
        table["source"] = finding.source
    table.update({"what": finding.what, "margin": _margin_value(finding.margin), "found_by": found_by})
    if named:
        table["conclusions"] = list(named)
    head = header(finding.lemma, source, premises_hold, failing, finding, corrected, named)
    text = ""
    for steps in candidates:
        prm = replace(base, simulation=replace(sim, steps=steps, episodes=finding.episode + 1))
        table["params_sha256"] = fingerprint(prm, sim.seed, finding.episode, named)
        text = tomlwrite.dumps(prm, header=head, extra={"counterexample": table})
        result = replay(params_mod.loads(text, prm.path))
        if result.exact:
            return Counterexample(finding.lemma, name, text, finding, premises_hold, failing, description, True)
    return Counterexample(finding.lemma, name, text, finding, premises_hold, failing, description, False)


def recorded(params: Params) -> dict[str, Any]:
    """The ``[counterexample]`` table of a file (a :class:`UsageError` if it has none)."""
    if params.counterexample is None:
        raise UsageError(f"{params.path}: not a counterexample file: it has no [counterexample] table "
                         "(write one with `encapverify falsify`)")
    rec = dict(params.counterexample)
    if params.swarm.initial is None:
        raise UsageError(f"{params.path}: a counterexample needs a fixed swarm.initial; this file draws its start at random")
    return rec


def replay(params: Params, *, kernel: str | None = None) -> ReplayResult:
    """Rerun the recorded episode of a counterexample file and look for the recorded violation."""
    from encapverify.sim import simulate

    rec = recorded(params)
    lemma = str(rec["lemma"])
    seed, episode = int(rec["seed"]), int(rec["episode"])
    steps = params.simulation.steps
    res = simulate(params, episodes=[episode], steps=steps, seed=seed, trace=True, kernel=kernel)
    tr = res.trace
    assert tr is not None
    ep = res.episodes[0]
    end = int(tr.end_step[0])
    named = monitors.theorems_named(str(rec.get("what", "")))  # recorded by a T8 to T14 check: that check alone
    chk = monitors.check_episode(params, tr.positions[0], end, tr.encapsulated_at[0], ep.update_period,
                                 ep.start_offset, steps, episode, headings=tr.headings[0] if named else None, theorems=named,
                                 seed=seed)
    found = chk.findings[lemma]
    mine = fingerprint(params, seed, episode, tuple(rec.get("conclusions", ())))
    status, diffs = compare(rec, found, mine)
    story = narrate(params, lemma, found, tr.positions[0], tr.headings[0], end, tr.encapsulated_at[0])
    rec_json = {k: (float(v) if isinstance(v, Fraction) else list(v) if isinstance(v, tuple) else v) for k, v in rec.items()}
    return ReplayResult(params.path, lemma, rec_json, chk, found, found is not None, status == "exact", story, tr,
                        status, tuple(diffs), mine)


def _margins_agree(found: float, recorded: float, legacy: bool) -> bool:
    if legacy:
        return abs(found - recorded) <= LEGACY_MARGIN_ABS + 1e-15
    if abs(found) < MARGIN_FLOOR and abs(recorded) < MARGIN_FLOOR:
        return True
    return abs(found - recorded) <= MARGIN_REL * max(abs(found), abs(recorded))


def compare(rec: dict[str, Any], found: Finding | None, mine: str) -> tuple[str, list[str]]:
    """How a replay's finding and fingerprint compare with the record: a status (see
    :attr:`ReplayResult.status`) and what differs, in words.

    Exact means the file's fingerprint is the recorded ``params_sha256`` and the violation has the
    recorded step, robots and source, and its margin agrees to :data:`MARGIN_REL` relative.
    """
    diffs: list[str] = []
    recorded_hash = rec.get("params_sha256")
    legacy = recorded_hash is None
    if not legacy and recorded_hash != mine:
        diffs.append("the parameters, start, seed or episode are not those the record was made with "
                     f"(fingerprint {mine[:12]}..., recorded params_sha256 {str(recorded_hash)[:12]}...)")
    if found is None:
        return "absent", diffs
    step = int(rec["step"])
    if found.step != step:
        diffs.append(f"step {found.step} (recorded {step})")
    robots = tuple(int(r) for r in rec.get("robots", ()))
    if sorted(found.robots) != sorted(robots):   # the same robots, in any order
        diffs.append(f"robots {list(found.robots)} (recorded {list(robots)})")
    src = rec.get("source")
    if src is not None and found.source != src:
        diffs.append(f"source {found.source or '-'} (recorded {src})")
    if "margin" in rec and not _margins_agree(found.margin, float(rec["margin"]), legacy):
        diffs.append(f"margin {found.margin!r} (recorded {float(rec['margin'])!r})")
    if diffs:
        return "differs", diffs
    return ("unconfirmed" if legacy else "exact"), diffs


def _xy(p: np.ndarray) -> str:
    return f"({p[0]:.4f}, {p[1]:.4f})"


def narrate(params: Params, lemma: str, found: Finding | None, pos: np.ndarray, head: np.ndarray, end: int,
            enc_at: np.ndarray) -> tuple[str, ...]:
    """What happened where: the run around the violation, in a few lines."""
    out: list[str] = []
    for g, tg in enumerate(params.targets):
        at = int(enc_at[g])
        out.append(f"target {tg.name} at ({fmt(tg.center[0])}, {fmt(tg.center[1])}): "
                   + (f"encapsulated at step {at}" if at >= 0 else "not encapsulated") + f"; run ends at step {end}")
    if found is None:
        out.append(f"no {lemma} violation in this run")
        return tuple(out)
    out.append(found.what)
    t = found.step
    if lemma == "safety" and len(found.robots) == 2:
        i, j = found.robots
        reach = float(params.robot.beta + params.robot.radius)
        d = np.sqrt(((pos[: t + 1, i] - pos[: t + 1, j]) ** 2).sum(axis=1))
        within = np.flatnonzero(d < reach)
        if within.size:
            first = int(within[0])
            out.append(f"they came within beta_r + r_r = {reach:g} (where a sensor can first read the other) at step {first}")
        else:
            out.append(f"they never came within beta_r + r_r = {reach:g}: neither could sense the other")
    for s in range(max(0, t - 4), t + 1):
        parts = []
        for i in found.robots[:6]:
            step = float(np.hypot(*(pos[s, i] - pos[s - 1, i]))) if s > 0 else 0.0
            parts.append(f"robot {i} at {_xy(pos[s, i])} heading {math.degrees(head[s, i]):.1f} deg, moved {step:.5f}")
        if len(found.robots) == 2:
            i, j = found.robots
            parts.append(f"distance {float(np.hypot(*(pos[s, i] - pos[s, j]))):.6f}")
        if parts:
            out.append(f"step {s}: " + "; ".join(parts))
    if t > 0:
        for i in found.robots[:4]:
            out.append(sensing(params, pos, head, enc_at, t, i, [j for j in found.robots if j != i]))
    if lemma == "deadlock" and found.robots:
        idx = list(found.robots)
        P = pos[t, idx]
        if len(idx) > 1:
            dd = np.sqrt(((P[:, None] - P[None, :]) ** 2).sum(axis=-1))
            dd[np.arange(len(idx)), np.arange(len(idx))] = np.inf
            out.append(f"closest pair of stuck robots: {float(dd.min()):.6f} apart (r_r^safe = {fmt(params.robot.r_safe)}, "
                       f"beta_r + r_r = {fmt(params.robot.beta + params.robot.radius)})")
    return tuple(out)


ON_SENSOR_TOL = 1e-12
"""Largest angle (rad) between a replayed heading and a sensor direction still read as that direction.

Smaller than the simulator's ``1e-9`` rad argmax candidates beside each sensor, which lie strictly
inside a sector; larger than the rounding of ``heading_after - heading_before``.
"""


def on_sensor_rule(params: Params, j: int, zr: Sequence[float]) -> str:
    """How ``DistAvoDynObs`` bounds a step whose heading is sensor ``j``'s own direction. Eq. 14.

    The paper's bracket ``phi^k < theta < phi^l`` has no solution there; the rule in force is the
    file's ``controller.on_sensor``: both bracketing pairs (``"both_sides"``) or sensor ``j`` alone.
    """
    p = len(zr)
    if params.controller.effective("on_sensor") == "sensor":
        return (f"the new heading is sensor {j + 1}'s own direction, so that sensor's robot reading {zr[j]:.4g} "
                "alone bounds its step (on_sensor = \"sensor\"; Eq. 14's phi^k < theta < phi^l has no solution there)")
    jm, j1 = (j - 1) % p, (j + 1) % p
    return (f"the new heading is sensor {j + 1}'s own direction, so the smaller of the bounds of both bracketing "
            f"pairs, sensors {jm + 1} and {j + 1} (robot readings {zr[jm]:.4g} and {zr[j]:.4g}) and sensors {j + 1} "
            f"and {j1 + 1} ({zr[j]:.4g} and {zr[j1]:.4g}), bounds its step (on_sensor = \"both_sides\", the limit of "
            "Eq. 14 from either side; its phi^k < theta < phi^l has no solution there)")


def sensing(params: Params, pos: np.ndarray, head: np.ndarray, enc_at: np.ndarray, t: int, i: int,
            others: Sequence[int] = ()) -> str:
    """What robot ``i`` read before its move into step ``t`` and which branch of Algorithm 1 that selects.

    Readings are recomputed noiselessly from the trace with the simulator's sensor model
    (Eq. 2); the branch follows Algorithm 1's tests against ``I_s^safe`` (Eq. 10).
    """
    from encapverify.sim import numpy_path as NP
    from encapverify.sim.setup import build

    setup = build(params)
    s = t - 1
    x, y, g = pos[s, i, 0:1], pos[s, i, 1:2], head[s, i: i + 1]
    sx, sy = NP.sensor_points(setup, x, y, g)
    zr = NP.robot_readings(setup, pos[s][None], np.zeros(1, dtype=np.int64), np.array([i]), sx, sy)[0]
    # emitting when step t is decided: not encapsulated at a step before t (hull.emitting_before)
    active = np.array([[not (0 <= enc_at[k] < t) for k in range(setup.m)]], dtype=bool)
    zg, gdom = NP.target_readings(setup, active, sx, sy)
    ze = NP.boundary_readings(setup, sx, sy)[0]
    zg = zg[0]
    ke, kg, kr = int(np.argmax(ze)), int(np.argmax(zg)), int(np.argmax(zr))
    Ie = setup.env_I_safe
    Ig = float(setup.target_I_safe[int(gdom[0, kg])]) if setup.m else math.inf
    turn_to = math.degrees(head[t, i]) % 360

    def arc(start: float, width: float) -> str:
        a = math.degrees(start + head[s, i]) % 360
        return f"[{a:.1f}, {(a + math.degrees(width)) % 360:.1f}] deg"

    parts = [f"before step {t}, robot {i} read: boundary {ze[ke]:.4g} at sensor {ke + 1} (I_e^safe = {Ie:.4g}), "
             f"target {zg[kg]:.4g} at sensor {kg + 1} (I_g^safe = {Ig:.4g}), robots {zr[kr]:.4g} at sensor {kr + 1}"]
    trig_e = ze[ke] >= Ie and ze[ke] > 0
    trig_g = zg[kg] >= Ig and zg[kg] > 0
    if trig_e or trig_g:
        use_e = trig_e and (not trig_g or ze[ke] / Ie >= zg[kg] / Ig)
        k, what = (ke, "boundary") if use_e else (kg, "target")
        parts.append(f"so it avoided the {what} (Algorithm 1 lines 1-3) and turned to {turn_to:.1f} deg; "
                     f"Theta_s^avo of sensor {k + 1} (Eq. 12) is {arc(float(setup.avo_start[k]), float(setup.width[k]))}")
    elif zg[kg] > 0:
        parts.append(f"so it was attracted (lines 4-10) and turned to {turn_to:.1f} deg; Theta_g^att of sensor {kg + 1} "
                     f"(Eq. 9) is {arc(float(setup.att_start[kg]), float(setup.width[kg]))}")
    else:
        parts.append(f"so it walked at random (lines 11-17) and turned to {turn_to:.1f} deg")
    if setup.uses_certificates:
        # SafeStep: the largest cap m / 8 that every certificate in force passes (docs/algorithm.md section 15)
        which = [f"the {'reciprocal' if setup.reciprocal else 'worst-case'} robot certificate"
                 if setup.certifies("robot_avoidance") else "DistAvoDynObs (Eq. 14) for robots"]
        which += [f"the {src} certificate" for src, key in (("boundary", "boundary_avoidance"), ("target", "target_avoidance"))
                  if setup.certifies(key)]
        parts.append(f"its step was the longest of cap m / 8 (m = 8 .. 1) that {', '.join(which[:-1])} and {which[-1]} "
                     "passed (SafeStep, docs/algorithm.md section 15)" if len(which) > 1 else
                     f"its step was the longest of cap m / 8 (m = 8 .. 1) that {which[0]} passed (SafeStep)")
        _others(parts, pos, s, i, others, turn_to)
        return "; ".join(parts)
    # the sensors around the new heading bound the step (DistAvoDynObs, Eq. 14)
    rel = (float(head[t, i]) - float(head[s, i])) % (2 * math.pi)
    phi = setup.phi
    j = int(np.searchsorted(phi, rel, side="right") - 1) % setup.p
    j1 = (j + 1) % setup.p
    gaps = [abs((rel - phi[k] + math.pi) % (2 * math.pi) - math.pi) for k in (j, j1)]
    if min(gaps) < ON_SENSOR_TOL:
        parts.append(on_sensor_rule(params, j if gaps[0] <= gaps[1] else j1, zr))
    else:
        parts.append(f"the new heading lies between sensors {j + 1} and {j1 + 1}, whose robot readings {zr[j]:.4g} and "
                     f"{zr[j1]:.4g} bound its step (Eq. 14)")
    _others(parts, pos, s, i, others, turn_to)
    return "; ".join(parts)


def _others(parts: list[str], pos: np.ndarray, s: int, i: int, others: Sequence[int], turn_to: float) -> None:
    """Where each of ``others`` was, seen from robot ``i`` at step ``s``, against its new heading."""
    for o in others:
        dx, dy = pos[s, o] - pos[s, i]
        bearing = math.degrees(math.atan2(dy, dx)) % 360
        off = abs((bearing - turn_to + 180) % 360 - 180)
        parts.append(f"robot {o} was at bearing {bearing:.1f} deg, {off:.1f} deg off that heading "
                     f"({'towards' if off < 90 else 'away from'} it)")
