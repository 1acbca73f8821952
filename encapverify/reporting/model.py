"""The content of a proof report as frozen values, gathered from the checker and its neighbours.

:func:`build` collects everything a report shows: the parameters with units, the derived
quantities (:func:`encapverify.quantities.quantities`), every check (:func:`encapverify.checker.
check_params`) with the derivation chain behind its bound (:mod:`.derivcache`), the proof
obligations of ``proofs/status.json``, the design plots (:mod:`encapverify.plots`), and, when
asked, a simulation (:mod:`encapverify.sim`) and a falsification campaign
(:mod:`encapverify.falsifier`). The renderers (:mod:`.markdown`, :mod:`.typstdoc`) only format
a :class:`Report`; nothing is computed while rendering. Lemmas V.2, V.3, V.5.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import json
import math
import platform
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

from encapverify import __version__, premises
from encapverify.params import Params, SignalLaw, fmt
from encapverify.premises import lemma_keys
from encapverify.reporting import derivcache
from encapverify.reporting.texmath import split_math
from encapverify.verdict import Verdict

# --------------------------------------------------------------------------------------
# The report's values


@dataclass(frozen=True)
class ParamRow:
    """One parameter as written in the file, with its symbol and unit."""

    group: str
    key: str
    symbol: str          # LaTeX, "" when the parameter has no symbol in the paper
    value: str
    unit: str
    meaning: str         # prose with $...$ inline LaTeX
    default: bool = False
    """The file does not set the key: the value is encapverify's default."""


@dataclass(frozen=True)
class QuantityRow:
    """A derived quantity: closed form (LaTeX) and decimal. Eqs. 10, 17, 18."""

    key: str
    name: str
    symbol: str
    paper: str
    closed: str          # LaTeX
    decimal: str
    note: str
    closed_text: str = ""  # the same in sympy's plain notation
    shown_note: str = ""
    """``note`` as the report prints it: prose with ``$...$`` inline LaTeX for its formulas."""


@dataclass(frozen=True)
class Obligation:
    """A proof obligation of ``proofs/``: id, paper reference and status."""

    id: str
    paper: str
    status: str
    statement: str = ""
    kind: str = ""          # paper | corrected | implicit | tightness


@dataclass(frozen=True)
class CheckEntry:
    """One check as the report shows it: verdict, margin, condition and derivation chain."""

    id: str
    paper: str
    verdict: str
    margin: str
    message: str
    repair: str | None
    method: str
    condition: str                 # LaTeX of the premise
    where: str                     # LaTeX legend for the symbols of ``condition``
    instance: str                  # LaTeX of the premise with this file's numbers, "" if none
    chain: tuple[str, ...]         # derivation ids, premises first
    lemma: str                     # "Lemma V.3", "Assumption 3", "Sec. II", ...
    result: tuple[tuple[bool, str], ...] = ()
    """What the report prints as the result, as ``(is_math, text)`` parts (LaTeX where ``is_math``):
    the message where no typeset instance shows the comparison, else only what the instance does
    not say (empty when it says everything)."""
    instance_of: str = ""
    """Whose numbers ``instance`` shows when the check covers several targets (``target t2``)."""


@dataclass(frozen=True)
class AuditEntry:
    """A premise as corrected by the project's audit (docs/audit.md), with the paper's refuted claim
    and the proved correction it rests on. Lemma V.5 (2), Eq. 18."""

    check: CheckEntry
    refuted: Obligation | None     # the paper's claim, refuted by z3
    corrected: Obligation | None   # the corrected statement, proved


@dataclass(frozen=True)
class Figure:
    """A figure file written for the report."""

    key: str
    filename: str
    title: str           # prose with $...$ inline LaTeX, as the caption
    caption: str


@dataclass(frozen=True)
class SimulationSummary:
    """What the simulator saw: success, times, collisions by kind. Sec. VI, Lemmas V.2, V.5."""

    episodes: int
    steps: int
    seed: int
    robots: int
    kernel: str
    success_rate: float
    median_time: float | None
    mean_time: float | None
    median_path_length: float | None
    collisions: tuple[tuple[str, int], ...]
    episodes_with_collisions: int
    min_clearance: tuple[tuple[str, float | None, str], ...]   # kind, clearance, r_safe
    deadlock_steps: int
    first_violations: tuple[tuple[int, int, str, str, float], ...]  # episode, step, kind, robots, margin
    rows: tuple[tuple[int, bool, str, str, str], ...]   # episode, success, time, collisions, min clearance
    trajectory: Figure | None


@dataclass(frozen=True)
class FalsifySummary:
    """A falsification campaign: per lemma, falsified or not, and any counterexample. Sec. V."""

    budget: float
    seed: int
    lemmas: tuple[tuple[str, bool, int, int | None, float | None], ...]  # lemma, falsified, examples, to first, best margin
    counterexamples: tuple[tuple[str, str, str, str], ...]   # lemma, name, what, parameter file text
    premises_hold: bool
    failing_premises: tuple[str, ...] = ()
    left_out: tuple[tuple[str, str], ...] = ()   # lemma (and its reference), why the campaign does not attack it


@dataclass(frozen=True)
class Report:
    """Everything one proof report shows, in order. Lemmas V.2, V.3, V.5."""

    title: str
    name: str
    path: str
    verdict: str
    counts: tuple[tuple[str, int], ...]
    repairs: tuple[tuple[str, str], ...]        # check id, what to change (violated, then unknown)
    params: tuple[ParamRow, ...]
    quantities: tuple[QuantityRow, ...]
    quantities_note: str
    checks: tuple[CheckEntry, ...]
    audit: tuple[AuditEntry, ...]               # corrected premises; not counted in ``verdict``
    derivations: tuple[derivcache.DerivationEntry, ...]
    symbols: tuple[tuple[str, str], ...]        # LaTeX symbol, meaning (the derivations' symbols)
    obligations: tuple[Obligation, ...]
    obligation_groups: tuple[tuple[str, tuple[Obligation, ...]], ...]
    obligations_note: str
    figures: tuple[Figure, ...]
    figures_note: str
    simulation: SimulationSummary | None
    simulation_note: str
    falsification: FalsifySummary | None
    falsification_note: str
    footer: tuple[tuple[str, str], ...]
    versions: tuple[tuple[str, str], ...]
    theories: tuple[tuple[str, str], ...] = ()
    """The verdict under each theory (docs/theory.md): ``paper`` and ``corrected``."""
    corrected: tuple[tuple[str, str, str], ...] = ()
    """The corrected theory's own checks: id, verdict, message (docs/theory.md)."""
    corrected_checks: tuple[CheckEntry, ...] = ()
    """The same checks with margin, method and repair, as the summary shows them."""
    defaults_known: bool = False
    """Whether the parameter table knows which keys the file set (``ParamRow.default``)."""

    def check(self, check_id: str) -> CheckEntry:
        for c in self.checks:
            if c.id == check_id:
                return c
        raise KeyError(check_id)

    def audit_check(self, check_id: str) -> AuditEntry:
        for a in self.audit:
            if a.check.id == check_id:
                return a
        raise KeyError(check_id)

    def evidence_lines(self) -> tuple[str, ...]:
        """The simulation's evidence beside the verdicts, for the summary (``--simulate``): the
        success rate with its 95 % interval and the median time, and one line more when the
        premises hold but the rate is far below their promise (:mod:`encapverify.evidence`)."""
        s = self.simulation
        if s is None:
            return ()
        from encapverify.evidence import Evidence

        ev = Evidence(s.episodes, s.steps, s.seed, round(s.success_rate * s.episodes), s.median_time, "", False)
        short = ev.shortfall(self.verdict == str(Verdict.HOLDS))
        return (f"simulation of {s.episodes} episodes x {s.steps} steps: {ev.rate()}.",) + ((short[0].upper() + short[1:] + ".",) if short else ())

    def corrected_theory_checks(self) -> tuple[CheckEntry, ...]:
        """Every check the corrected theory adds to the paper's: the audit's corrected premises, then
        its own checks and open links (docs/theory.md)."""
        return tuple(a.check for a in self.audit) + self.corrected_checks

    def corrected_attention(self) -> tuple[CheckEntry, ...]:
        """The checks of :meth:`corrected_theory_checks` that are violated or undecided."""
        return tuple(c for c in self.corrected_theory_checks() if c.verdict != str(Verdict.HOLDS))

    def obligations_for(self, lemma: str) -> tuple[Obligation, ...]:
        """The obligations ``lemma`` (e.g. ``Lemma V.3``) rests on, by their paper references."""
        return tuple(o for o in self.obligations if rests_on(lemma, o.paper))


INTRO = ("Checked against the guarantees of Sinhmar and Kress-Gazit, Decentralized Control of Minimalistic Robotic "
         "Swarms For Guaranteed Target Encapsulation: safety (Lemma V.2), no deadlock (Lemma V.3) and liveness "
         "(Lemma V.5). Each premise of those lemmas, and Assumptions 1 and 3, is decided exactly for this file (unknown when a solver runs out of time); "
         "margins and decimals are for reading only. Assumption 2 (robots in the annulus stop but keep emitting) "
         "is a property of the controller, not of the parameters, and is not checked here.")

AUDIT_INTRO = ("These premises are not the paper's: they come from the project's audit of its claims (docs/audit.md). "
               "Where z3 refutes a premise of the paper as stated, the audit proves a corrected one, and the checker "
               "decides the corrected premise for this file exactly as it decides the checks above. They do not count "
               "towards the verdict of this report, which is the verdict on the paper's premises; "
               "encapverify check --audit counts them.")

THEORY_TEXT = ("Every file is decided under two theories (docs/theory.md): the paper's premises, which this report's "
               "verdict follows, and the corrected theory, whose conclusions are proved for the corrected controller "
               "(preset = \"corrected\"); a conclusion not yet proved is unknown under it.")

AUDIT_OBLIGATIONS: dict[str, tuple[str, str]] = {
    p.id: p.obligations for p in premises.PREMISES if p.theory == "audit" and p.obligations is not None}
"""Check id prefix: (the paper's claim refuted by z3, the corrected statement proved)."""

# --------------------------------------------------------------------------------------
# Parameters


UNIT_LEN = "length"


def _law_text(law: SignalLaw) -> str:
    return law.describe()


def _law_formula(law: SignalLaw) -> str:
    """LaTeX of ``B(d)`` for ``0 < d < beta`` (docs/interface.md section 1)."""
    k = fmt(law.strength)
    if law.law == "inverse_square":
        return rf"{k}\left(\frac{{1}}{{d^2}} - \frac{{1}}{{\beta^2}}\right)"
    if law.law == "linear":
        return rf"{k}\left(1 - \frac{{d}}{{\beta}}\right)"
    if law.law == "exponential":
        s = fmt(law.scale or 0)
        return rf"{k}\left(e^{{-d/{s}}} - e^{{-\beta/{s}}}\right)"
    return ""


def file_sets(params: Params, key: str) -> bool:
    """Whether the file of ``params`` sets the parameter ``key`` of the parameter table (a target's
    key ``targets.<name>.<k>`` is set by its ``[[targets]]`` entry or by ``[target_defaults]``).
    True when the file's keys were not recorded."""
    given = params.given
    if given is None:
        return True
    parts = key.split(".")
    if parts[0] == "targets" and len(parts) >= 3:
        names = [t.name for t in params.targets]
        i = names.index(parts[1])
        rest = ".".join(parts[2:])
        return f"targets[{i}].{rest}" in given or f"target_defaults.{rest}" in given
    if key == "environment.shape":
        return True  # required, with the dimensions it takes
    return key in given


def parameter_rows(params: Params) -> tuple[ParamRow, ...]:
    """The parameter table: every parameter with its value, symbol and unit, and whether the file
    sets it or it took its default. Sec. II."""
    r, env, sw = params.robot, params.environment, params.swarm
    rows: list[ParamRow] = []

    def add(group: str, key: str, symbol: str, value: str, unit: str, meaning: str) -> None:
        rows.append(ParamRow(group, key, symbol, value, unit, meaning, default=not file_sets(params, key)))

    add("robot", "robot.radius", "r_r", fmt(r.radius), UNIT_LEN, "robot radius")
    if r.symmetric:
        add("robot", "robot.sensors", "p", str(r.p), "sensors", "equally spaced, sensor 1 on the heading")
    else:
        add("robot", "robot.sensor_angles_deg", "p", f"{r.p}: " + ", ".join(fmt(a) for a in r.sensor_angles_deg),
            "deg", "asymmetric placement, counter-clockwise from the heading")
    add("robot", "robot.d_max", r"d_{\max}", fmt(r.d_max), "length per step", "largest step per time step")
    add("robot", "robot.r_safe", r"r_r^{\text{safe}}", fmt(r.r_safe), UNIT_LEN, "centre-to-centre distance kept from other robots")
    add("robot", "robot.beta", r"\beta_r", fmt(r.beta), UNIT_LEN, "influence distance of a robot's emitter")
    add("robot", "robot.signal", "B_r", _law_text(r.signal), "signal", "robot emitter law")
    add("swarm", "swarm.count", "n", str(sw.count), "robots", "swarm size")
    add("swarm", "swarm.initial", "", "drawn at random, safely" if sw.initial is None else f"{len(sw.initial)} fixed positions",
        "", "initial state")
    shape = env.shape
    if shape == "rectangle":
        assert env.width is not None and env.height is not None
        add("environment", "environment.shape", "E", f"rectangle {fmt(env.width)} x {fmt(env.height)}, corner at (0, 0)", UNIT_LEN, "workspace")
    elif shape == "disk":
        assert env.radius is not None
        add("environment", "environment.shape", "E", f"disk of radius {fmt(env.radius)}, centre (0, 0)", UNIT_LEN, "workspace")
    else:
        pts = "; ".join(f"({fmt(x)}, {fmt(y)})" for x, y in env.vertices)
        add("environment", "environment.shape", "E", f"convex polygon {pts}", UNIT_LEN, "workspace, counter-clockwise")
    add("environment", "environment.r_safe", r"r_e^{\text{safe}}", fmt(env.r_safe), UNIT_LEN, "robot centre to boundary")
    add("environment", "environment.beta", r"\beta_e", fmt(env.beta), UNIT_LEN, "influence distance of the boundary")
    add("environment", "environment.signal", "B_e", _law_text(env.signal), "signal", "boundary law (a line source)")
    for t in params.targets:
        g = f"target {t.name}"
        key = f"targets.{t.name}"
        add(g, f"{key}.center", "c_g", f"({fmt(t.center[0])}, {fmt(t.center[1])})", UNIT_LEN, "target centre")
        add(g, f"{key}.radius", "r_g", fmt(t.radius), UNIT_LEN, "target radius")
        add(g, f"{key}.r_safe", r"r_g^{\text{safe}}", fmt(t.r_safe), UNIT_LEN, "robot centre to target centre")
        add(g, f"{key}.r_encap", r"r_g^{\text{encap}}", fmt(t.r_encap), UNIT_LEN, "outer radius of the annulus")
        add(g, f"{key}.beta", r"\beta_g", fmt(t.beta), UNIT_LEN, "influence distance of the target")
        add(g, f"{key}.required", "n_g", str(t.required), "robots", "robots required in the annulus")
        add(g, f"{key}.signal", "B_g", _law_text(t.signal), "signal", "target emitter law")
    nz, sim = params.noise, params.simulation
    add("noise", "noise.level", r"\sigma", fmt(nz.level), "1", "standard deviation of the Eq. 3 noise")
    add("noise", "noise.mode", "", nz.mode, "", "noise granularity")
    add("noise", "noise.truncate", "", fmt(nz.truncate), "1", "bound on every noise sample")
    add("noise", "noise.truncate_static", "", fmt(nz.truncate_static), "1", "bound for target and boundary signals")
    add("noise", "noise.static_threshold_scale", "", fmt(nz.static_threshold_scale), "1", r"scales $I_g^{\text{safe}}$ and $I_e^{\text{safe}}$")
    add("simulation", "simulation.steps", "T", str(sim.steps), "steps", "steps per episode")
    add("simulation", "simulation.episodes", "", str(sim.episodes), "episodes", "episodes per run")
    add("simulation", "simulation.seed", "", str(sim.seed), "", "random seed")
    add("simulation", "simulation.update_period", "", ", ".join(map(str, sim.update_period)), "steps", "sensing and control period, drawn per robot")
    add("simulation", "simulation.start_offset", "", ", ".join(map(str, sim.start_offset)), "steps", "first update step, drawn per robot")
    for k, v in params.controller.values:
        add("controller", f"controller.{k}", "", _show(v), "", "controller option")
    return tuple(rows)


def _show(v: Any) -> str:
    if isinstance(v, Fraction):
        return fmt(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return ", ".join(_show(x) for x in v)
    return str(v)


# --------------------------------------------------------------------------------------
# Derived quantities

_Q_SYMBOL = {
    "I_safe.robot": r"I_r^{\text{safe}}",
    "I_safe.boundary": r"I_e^{\text{safe}}",
    "I_safe.target": r"I_g^{\text{safe}}",
    "threshold_distance.robot": r"B_r^{-1}(I_r^{\text{safe}})",
    "threshold_distance.boundary": r"B_e^{-1}(I_e^{\text{safe}})",
    "threshold_distance.target": r"B_g^{-1}(I_g^{\text{safe}})",
    "d_max_bound": r"\overline{d}_{\max}",
    "beta_r_min": r"\underline{\beta}_r",
    "beta_r_max": r"\overline{\beta}_r",
    "n0": r"n_0",
    "required_max": r"\overline{n}_g",
    "r_encap_min": r"\underline{r}_g^{\text{encap}}",
    "p_min": r"\underline{p}",
}


_Q_NAME = {
    "I_safe": "safety threshold",
    "threshold_distance": "threshold distance",
    "d_max_bound": "step bound",
    "beta_r_min": r"lower bound on $\beta_r$",
    "beta_r_max": r"upper bound on $\beta_r$",
    "n0": "capacity of the annulus",
    "required_max": "largest $n_g$ that fits",
    "r_encap_min": r"smallest $r_g^{\text{encap}}$",
    "p_min": "fewest equally spaced sensors",
}
"""A reader's name of each derived quantity: prose with ``$...$`` inline LaTeX."""

_NOTE_MATH: tuple[tuple[str, str], ...] = (
    (r"B_([rge]) at d_max \+ sqrt\(r_\1\^safe\^2 \+ r_r\^2 - 2 r_r r_\1\^safe c\)",
     r"$B_\1$ at $d_{\\max} + \\sqrt{(r_\1^{\\text{safe}})^2 + r_r^2 - 2 r_r r_\1^{\\text{safe}} c}$"),
    (r"^p = (\d+)", r"$p = \1$"),
    (r"\((\d+(?:\.\d+)?) deg\)", r"($\1^\\circ$)"),
    (r"needs beta_([rge]) above it", r"needs $\\beta_\1$ above it"),
    (r"^d_max must be below it$", r"$d_{\\max}$ must be below it"),
    (r"^beta_r must (exceed it|be below it)$", r"$\\beta_r$ must \1"),
    (r"decided exactly: 1 - \(beta_r \+ r_r\)\^2/\(2 R\^2\) >= cos\(2 pi/n_g\)",
     r"decided exactly: $1 - (\\beta_r + r_r)^2/(2 R^2) \\geq \\cos(2\\pi/n_g)$"),
    (r"^max of r_g\^safe \+ 2 d_max and \(beta_r \+ r_r\) / \(2 sin\(pi/n_g\)\)$",
     r"the larger of $r_g^{\\text{safe}} + 2 d_{\\max}$ and $(\\beta_r + r_r)/(2 \\sin(\\pi/n_g))$"),
    (r"for these radii, beta_r and d_max", r"for these radii, $\\beta_r$ and $d_{\\max}$"),
    (r"^pi/p for equally spaced sensors$", r"$\\pi/p$ for equally spaced sensors"),
    (r"at distance h$", r"at distance $h$"),
    (r"^no p up to", r"no $p$ up to"),
)
"""The formulas of the derived quantities' notes (:func:`encapverify.quantities.quantities`), each
spelled in LaTeX: a note the patterns do not cover is printed as it is."""


def shown_paper(paper: str) -> str:
    """A paper reference with the symbols it names as ``$...$`` inline LaTeX (``Eq. 18 at r_g^safe``)."""
    return re.sub(r"\br_([rge])\^(safe|encap)\b", r"$r_\1^{\\text{\2}}$", paper.replace("$", "\\$"))


def shown_note(note: str) -> str:
    """A quantity's note with its formulas as ``$...$`` inline LaTeX (:data:`_NOTE_MATH`)."""
    if "$" in note:  # not a formula: kept literal
        return note.replace("$", "\\$")
    out = []
    for part in note.split("; "):
        for pattern, latex in _NOTE_MATH:
            part = re.sub(pattern, latex, part)
        out.append(part)
    return "; ".join(out)


def _q_name(key: str, fallback: str) -> str:
    """A reader's name for a derived quantity: what it is, and of which source or target."""
    parts = key.split(".")
    base = _Q_NAME.get(parts[0])
    if base is None:
        return fallback
    if parts[0] in ("I_safe", "threshold_distance"):
        who = f"target {parts[2]}" if parts[1] == "target" and len(parts) > 2 else parts[1]
        return f"{base}, {who}"
    return f"{base}, target {parts[1]}" if len(parts) > 1 else base


def _q_symbol(key: str) -> str:
    parts = key.split(".")
    for n in (2, 1):
        if ".".join(parts[:n]) in _Q_SYMBOL:
            return _Q_SYMBOL[".".join(parts[:n])]
    return ""


def _num(x: float | None) -> str:
    if x is None or not math.isfinite(x):
        return "undefined"
    return format(x, ".6g")


def _fallback_decimal(key: str, derived: Any) -> float | None:
    """The checker's float for a quantity whose closed form sympy left symbolic."""
    if derived is None:
        return None
    parts = key.split(".")
    if parts[0] == "I_safe":
        if parts[1] == "target" and len(parts) > 2:
            return derived.I_safe_targets.get(parts[2])
        return derived.I_safe.get(parts[1])
    if key in ("d_max_bound", "beta_r_min", "beta_r_max"):
        return float(getattr(derived, key))
    if parts[0] == "n0" and len(parts) > 1:
        return derived.n0.get(parts[1])
    if parts[0] == "r_encap_min" and len(parts) > 1:
        return derived.r_encap_min.get(parts[1])
    return None


def cos_legend(params: Params) -> tuple[str, str]:
    """``c`` of the derivations for this file: LaTeX and decimal. Eqs. 6, 10, 17."""
    from encapverify.checker import half_gap

    r = params.robot
    if r.symmetric:
        latex = rf"c = \cos\frac{{\pi}}{{{r.p}}}"
    else:
        latex = rf"c = \cos {fmt(r.half_max_gap_deg())}^\circ"
    return latex, _num(float(half_gap(params)))


def quantity_rows(params: Params, derived: Any, timeout: float) -> tuple[tuple[QuantityRow, ...], str]:
    """The derived quantities of :func:`encapverify.quantities.quantities` as report rows."""
    from encapverify.quantities import quantities

    rows: list[QuantityRow] = []
    uses_c = False
    for q in quantities(params, timeout=timeout):
        dec = q.decimal
        if dec is None or (isinstance(dec, float) and math.isnan(dec)):
            dec = _fallback_decimal(q.key, derived)
        if re.search(r"(?<![A-Za-z_\\])c(?![A-Za-z_])", q.closed_form):
            uses_c = True
        rows.append(QuantityRow(q.key, _q_name(q.key, q.name), _q_symbol(q.key), q.paper, q.latex, _num(dec), q.note,
                                q.closed_form, shown_note(q.note)))
    c_latex, c_dec = cos_legend(params)
    c_note = "pi/p for equally spaced sensors" if params.robot.symmetric else "half the largest gap between adjacent sensors"
    rows.insert(0, QuantityRow("c", "cos of half the largest sensor gap", c_latex.split(" = ")[0], "Eqs. 6, 10, 17",
                               c_latex.split(" = ", 1)[1], c_dec, c_note, shown_note=shown_note(c_note)))
    note = ("Closed forms are exact; where they contain c, it stands for " + c_latex.split(" = ", 1)[1].replace("\\", "")
            + ", kept symbolic.") if uses_c else ""
    return tuple(rows), note


# --------------------------------------------------------------------------------------
# Checks: conditions and derivation chains


@dataclass(frozen=True)
class _Spec:
    condition: Callable[[dict[str, derivcache.DerivationEntry]], str]
    where: str
    chain: tuple[str, ...]
    instance: Callable[[Mapping[str, str], bool], str] | None = None


def _rel(ok: bool, rel: str) -> str:
    neg = {"<": r"\geq", r"\leq": ">", r"\geq": "<", ">": r"\leq"}
    return rel if ok else neg[rel]


def _numeric(s: str) -> bool:
    return re.fullmatch(r"-?\d+(\.\d+)?(/\d+)?", s) is not None


def _inst(lhs_key: str, rel: str, rhs_key: str, lhs_sym: str = "", rhs_sym: str = "") -> Callable[[Mapping[str, str], bool], str]:
    def f(v: Mapping[str, str], ok: bool) -> str:
        a, b = v.get(lhs_key, ""), v.get(rhs_key, "")
        if not (_numeric(a) and _numeric(b)):
            return ""
        left = f"{lhs_sym} = {a}" if lhs_sym else a
        right = f"{b} = {rhs_sym}" if rhs_sym else b
        return f"{left} {_rel(ok, rel)} {right}"
    return f


def _spec(p: premises.Premise, kind: str = "") -> _Spec:
    """The report's condition of a declared premise (:mod:`encapverify.premises`), for one kind of source."""

    def cond(d: dict[str, derivcache.DerivationEntry]) -> str:
        return p.latex_text(kind, lambda deriv, name: d[deriv].result(name) if deriv in d else "")

    inst = None
    if p.instance is not None:
        lsym, rsym = p.instance_symbols(kind)
        inst = _inst(p.instance.left, p.instance_relation(), p.instance.right, lsym, rsym)
    return _Spec(cond, p.where_text(kind), p.chain, inst)


SPECS: dict[str, _Spec] = {
    (f"{p.id}.{kind}" if kind else p.id): _spec(p, kind)
    for p in premises.PREMISES for kind in (premises.KINDS if p.scope == "kind" else ("",))
}
"""The condition of every declared premise by check id (per-target ids by their prefix)."""


def spec_for(check_id: str) -> _Spec | None:
    """The condition template of a check id (per-target ids by their prefix)."""
    parts = check_id.split(".")
    for n in (len(parts), 3, 2):
        spec = SPECS.get(".".join(parts[:n]))
        if spec is not None:
            return spec
    return None


def _margin_text(m: float | None) -> str:
    if m is None or not math.isfinite(m):
        return "n/a"
    return format(m, "+.6g")


_METHODS: tuple[tuple[str, str], ...] = (
    (r"exact \(rational arithmetic\)", "Decided by exact rational arithmetic."),
    (r"exact \(a tie\)", "Decided exactly: the two sides are equal, a tie (which holds a non-strict bound "
                          "and violates a strict one)."),
    (r"exact", "Decided exactly."),
    (r"interval arithmetic \(floats, outward rounding\)",
     "Decided by interval arithmetic in floating point, rounding outward: each interval encloses the exact value."),
    (r"interval arithmetic \((\d+) bits\)",
     r"Decided by interval arithmetic over rationals at \1 bits, rounding outward."),
    (r"z3 \(nlsat, both polarities\)",
     "Decided by z3 (nonlinear real arithmetic), asked both the condition and its negation: exactly one "
     "is satisfiable."),
    (r"z3 gave no answer within (.+)", r"Undecided: z3 gave no answer within \1."),
    (r"z3 answered (\w+)/(\w+) within (.+)",
     r"Undecided: z3 answered \1 for the condition and \2 for its negation within \3."),
    (r"outside the formula's domain: (.+)", r"Decided exactly: the bound is outside its formula's domain (\1)."),
    (r"constructive \((\w+) lattice witness\)",
     r"Decided by construction: a \1 lattice placement, checked exactly, is a witness."),
    (r"area bound \(Oler's inequality\)", "Decided by an area bound (Oler's inequality), evaluated exactly."),
    (r"lattice and area bound", "Undecided by a lattice placement and by the area bound (Oler's inequality)."),
    (r"theory", "Not a question of the parameters: an open link of the corrected theory (docs/theory.md)."),
)
"""How each method of :func:`encapverify.exact.decide`, :mod:`encapverify.placement` and the checker
reads as a sentence."""


def decided_by(method: str, check_id: str = "") -> str:
    """The sentence that says how check ``check_id`` was decided (``exact (rational arithmetic)``:
    ``Decided by exact rational arithmetic.``)."""
    if method == "exact" and check_id.startswith("assumption3."):
        return ("Decided exactly, by a proof for each signal law: a closed form, real-root isolation, or "
                "interval bounds on the law and its derivative.")
    for pattern, sentence in _METHODS:
        m = re.fullmatch(pattern, method)
        if m:
            return m.expand(sentence)
    return f"Decided by {method}." if method else ""


_CONSEQUENCES: dict[tuple[str, str], str] = {
    ("safety.influence", "violated"): r"So $I_{s}^{\text{safe}} = 0$: avoidance never triggers.",
    ("audit.liveness.annulus", "holds"): "A robot avoiding the target stays in the annulus.",
    ("audit.liveness.annulus", "violated"): "A robot avoiding the target can step out of the annulus.",
}
"""What follows from a verdict beyond the comparison a typeset instance shows (``{s}`` is the
source's index), by premise and verdict."""

_KIND_INDEX = {"robot": "r", "target": "g", "boundary": "e"}


def _simple_instance(check_id: str, params: Params, ok: bool) -> str:
    """The typeset comparison of a check whose message is one with this file's numbers: the robot
    count (Sec. III) and the sensor count (Lemma V.3 (4))."""
    if check_id == "problem.robot_count":
        need = sum(t.required for t in params.targets)
        return rf"n = {params.swarm.count} {_rel(ok, premises.LATEX[premises.premise(check_id).rel])} {need} = \sum_g n_g"
    if check_id == "deadlock.sensor_count":
        return rf"p = {params.robot.p} {_rel(ok, premises.LATEX[premises.premise(check_id).rel])} 3"
    return ""


def _instance_of(message: str, values: Sequence[tuple[str, str]]) -> str:
    """The targets whose part of a several-target message (``target t1: ...; target t2: ...``) holds
    exactly the values the instance shows: ``target t2``, ``targets t1 and t3``; "" when the message
    is not by target."""
    names = []
    for part in message.split("; "):
        m = re.match(r"target ([A-Za-z0-9_\-]+): ", part)
        if m and all(v in part for _, v in values):
            names.append(m.group(1))
    if not names:
        return ""
    if len(names) == 1:
        return f"target {names[0]}"
    return "targets " + ", ".join(names[:-1]) + " and " + names[-1]


def _result(check_id: str, verdict: str, message: str, instance: str) -> tuple[tuple[bool, str], ...]:
    """What the report prints as a check's result: the message, unless a typeset instance shows its
    comparison; then only what follows from the verdict (:data:`_CONSEQUENCES`)."""
    if not instance:
        if check_id == "model.geometry" and verdict == str(Verdict.HOLDS):
            shape = message.split(";", 1)[0]
            return ((False, f"The environment is a {shape}; every condition above holds."),)
        return ((False, message),)
    parts = check_id.split(".")
    for n in (3, 2):
        text = _CONSEQUENCES.get((".".join(parts[:n]), verdict))
        if text is not None:
            kind = parts[2] if len(parts) > 2 else ""
            return tuple(split_math(text.replace("{s}", _KIND_INDEX.get(kind, "s"))))
    return ()


def check_entries(result: Any, params: Params, checks: Sequence[Any] | None = None) -> tuple[CheckEntry, ...]:
    """Every check of ``result`` (or ``checks``) with its condition, legend, instance, derivation chain
    and the result the report prints."""
    ds = derivcache.by_id()
    c_latex, _ = cos_legend(params)
    out = []
    for c in (result.checks if checks is None else checks):
        spec = spec_for(c.id)
        ok = c.verdict == Verdict.HOLDS
        chain: tuple[str, ...] = ()
        who = ""
        if spec is None:
            cond, where, inst = "", "", ""
        else:
            cond = spec.condition(ds)
            uses_c = bool(re.search(r"(?<![A-Za-z\\])c(?![A-Za-z_])", cond))
            where = ",\\quad ".join(x for x in (spec.where, c_latex if uses_c else "") if x)
            chain = tuple(x for x in spec.chain if x in ds)
            inst = ""
            if c.verdict != Verdict.UNKNOWN:
                inst = spec.instance(dict(c.values), ok) if spec.instance else _simple_instance(c.id, params, ok)
            if inst and c.values:
                who = _instance_of(c.message, c.values)
        try:
            lemma = premises.premise(c.id).lemma
        except KeyError:  # an open link of the corrected theory: declared in encapverify.theory
            keys = lemma_keys(c.paper)
            lemma = keys[0] if keys else ""
        out.append(CheckEntry(c.id, c.paper, str(c.verdict), _margin_text(c.margin), c.message, c.repair,
                              c.method, cond, where, inst, chain, lemma,
                              _result(c.id, str(c.verdict), c.message, inst), who))
    return tuple(out)


def audit_obligation_ids(check_id: str, paper: str) -> tuple[str | None, str | None]:
    """The refuted and the corrected obligation behind an ``audit.*`` check (docs/audit.md)."""
    prefix = ".".join(check_id.split(".")[:3])
    if prefix in AUDIT_OBLIGATIONS:
        return AUDIT_OBLIGATIONS[prefix]
    m = re.search(r"audit: ([\w.]+)", paper)
    return (m.group(1) if m else None), None


def audit_entries(result: Any, params: Params, obligations: Sequence[Obligation]) -> tuple[AuditEntry, ...]:
    """The corrected premises of ``result.audit`` with the obligations they rest on. Lemma V.5, Eq. 18."""
    by = {o.id: o for o in obligations}

    def find(oid: str | None) -> Obligation | None:
        if oid is None:
            return None
        return by.get(oid, Obligation(oid, "", "not available"))

    out = []
    for entry in check_entries(result, params, getattr(result, "audit", ())):
        refuted, corrected = audit_obligation_ids(entry.id, entry.paper)
        out.append(AuditEntry(entry, find(refuted), find(corrected)))
    return tuple(out)


SYMBOLS = (
    ("r_r", "robot radius"),
    ("r_s", r"the $r^{\text{safe}}$ of the source in question ($r_r^{\text{safe}}$ in Eqs. 14-17)"),
    ("c", r"cosine of half the largest sensor gap: $\cos(\pi/p)$ for equally spaced sensors"),
    ("a", "half the sensor gap, $\\pi/p$ when equally spaced"),
    ("d_k", "sensor-to-virtual-source distance"),
    ("R", r"$r_g^{\text{encap}}$"),
    ("L", r"chord $\beta_r + r_r$ (Eq. 18)"),
    ("C,\\ S", "cosine and sine of an angle, with $C^2 + S^2 = 1$"),
    ("P", r"$\pi$ where only its bounds are used (linear reasoning in z3)"),
)


# --------------------------------------------------------------------------------------
# Proof obligations, plots, simulation, falsification


def proofs_dir() -> Path:
    """``proofs/`` of the source tree this package runs from."""
    return Path(__file__).resolve().parents[2] / "proofs"


_EQS = re.compile(r"Eqs?\. ((?:\d+(?:\s*[-,]\s*|\s+and\s+)?)+)")

LEMMA_REFS: dict[str, tuple[frozenset[str], frozenset[int]]] = {
    # a lemma rests on its own obligations and on those of the equations its proof uses
    "Lemma V.2": (frozenset({"V.1", "V.2"}), frozenset({5, 6, 10, 11, 12, 13, 14})),
    "Lemma V.3": (frozenset({"V.3"}), frozenset({15, 16, 17})),
    "Lemma V.5": (frozenset({"V.5"}), frozenset({8, 9, 18})),
}


def paper_refs(paper: str) -> tuple[frozenset[str], frozenset[int]]:
    """The lemmas (``V.3``) and equation numbers a paper reference names."""
    lemmas = frozenset(re.findall(r"V\.\d", paper))
    eqs: set[int] = set()
    for m in _EQS.finditer(paper):
        for part in re.split(r"\s*,\s*|\s+and\s+", m.group(1).strip(" ,")):
            if "-" in part:
                a, b = (int(x) for x in part.split("-", 1))
                eqs.update(range(a, b + 1))
            elif part.strip().isdigit():
                eqs.add(int(part))
    return lemmas, frozenset(eqs)


def rests_on(lemma: str, paper: str) -> bool:
    """Whether an obligation with reference ``paper`` is one that ``lemma`` rests on."""
    if lemma not in LEMMA_REFS:
        return False
    want_l, want_e = LEMMA_REFS[lemma]
    got_l, got_e = paper_refs(paper)
    return bool(want_l & got_l or want_e & got_e)


def load_obligations(path: Path | None = None) -> tuple[tuple[Obligation, ...], str]:
    """The obligations of :mod:`encapverify.proofs` with the statuses of ``proofs/status.json``."""
    p = path or proofs_dir() / "status.json"
    recorded: dict[str, str] = {}
    note = ""
    if p.is_file():
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except ValueError as exc:
            return (), f"Proof obligations not available: proofs/{p.name} is not valid JSON ({exc})."
        items = data.get("obligations", data) if isinstance(data, dict) else data
        if isinstance(items, dict):
            recorded = {str(k): str(v.get("status", "unknown") if isinstance(v, dict) else v) for k, v in items.items()}
        elif isinstance(items, list):
            recorded = {str(o["id"]): str(o.get("status", "unknown")) for o in items if isinstance(o, dict) and "id" in o}
    else:
        note = "proofs/status.json is absent: each status is the one its obligation declares."
    if importlib.util.find_spec("encapverify.proofs") is None:
        if not recorded:
            return (), "Proof obligations not available: this version of encapverify has no proofs/ obligations."
        return tuple(Obligation(k, "", v) for k, v in sorted(recorded.items())), note
    proofs = importlib.import_module("encapverify.proofs")
    out = []
    for o in proofs.OBLIGATIONS:
        status = recorded.get(o.id, o.expected)
        out.append(Obligation(o.id, o.paper, status, o.title, getattr(o, "kind", "")))
    return tuple(out), note


_FIGURE_TITLES = (
    (("region", "feasible"), r"Feasible $(d_{\max}, \beta_r)$ region",
     r"The region of $(d_{\max}, \beta_r)$ where the premises of Lemma V.3 (2)-(3) hold, with this design "
     "marked and the limits of Lemma V.5 for each target in its colour."),
    (("n0", "capacity"), r"Capacity $n_0$ against $r_g^{\text{encap}}$",
     r"Eq. 18: the number of robots $n_0$ the annulus holds as $r_g^{\text{encap}}$ varies, with each target's "
     r"$n_g$ marked in its colour."),
    (("dmax", "d_max", "eq17"), "The Eq. 17 step bound against $p$",
     r"The bound on $d_{\max}$ of Eq. 17 as a function of the number of sensors $p$, with this design marked."),
)
"""Title and caption of each design figure (prose with ``$...$`` inline LaTeX), by words of its file name."""


def _figure_for(path: Path) -> Figure:
    stem = path.stem.lower()
    for words, title, caption in _FIGURE_TITLES:
        if any(w in stem for w in words):
            return Figure(path.stem, path.name, title, caption)
    return Figure(path.stem, path.name, path.stem.replace("_", " "), "")


_NO_PLOTS = ("Design plots not available: this version of encapverify has no plotting module "
             "(encapverify.plots), so the Eq. 17, n_0 and feasible-region plots are omitted.")


def design_figures(params: Params, figdir: Path) -> tuple[tuple[Figure, ...], str]:
    """The design plots of :mod:`encapverify.plots` written into ``figdir``, or why there are none."""
    if importlib.util.find_spec("encapverify.plots") is None:
        return (), _NO_PLOTS
    plots = importlib.import_module("encapverify.plots")
    figdir.mkdir(parents=True, exist_ok=True)
    paths = [Path(p) for p in plots.design_plots(params, figdir)]
    return tuple(_figure_for(p) for p in paths), ""


def _plot_child(params: Params, figdir: Path, conn: Any) -> None:
    try:
        figs, note = design_figures(params, figdir)
        conn.send(("ok", [f.filename for f in figs], note))
    except BaseException as exc:  # reported to the parent, which raises it there
        conn.send(("error", f"{type(exc).__name__}: {exc}", ""))
    finally:
        conn.close()


def design_figures_async(params: Params, figdir: Path) -> Callable[[], tuple[tuple[Figure, ...], str]]:
    """Start :func:`design_figures` in a forked process (matplotlib runs beside sympy); call the result to wait.

    Where ``fork`` is unavailable, or other threads run, the plots are drawn when the result is called.
    """
    import multiprocessing
    import threading

    if importlib.util.find_spec("encapverify.plots") is None:
        return lambda: ((), _NO_PLOTS)
    try:
        ctx = multiprocessing.get_context("fork")
    except ValueError:
        return lambda: design_figures(params, figdir)
    if threading.active_count() > 1:  # forking a threaded process is unsafe: draw in turn
        return lambda: design_figures(params, figdir)
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_plot_child, args=(params, figdir, child), daemon=True)
    proc.start()
    child.close()

    def finish() -> tuple[tuple[Figure, ...], str]:
        try:
            status, payload, note = parent.recv()
        except EOFError:
            status, payload, note = "error", f"the plotting process ended with status {proc.exitcode}", ""
        proc.join()
        parent.close()
        if status != "ok":
            raise RuntimeError(f"design plots failed: {payload}")
        return tuple(_figure_for(figdir / name) for name in payload), note

    return finish


def simulation_summary(params: Params, episodes: int, figdir: Path) -> SimulationSummary:
    """Run ``episodes`` episodes of Algorithm 1 and summarise them, with a trajectory of episode 0."""
    from encapverify import sim
    from encapverify.reporting import figures

    res = sim.simulate(params, episodes)
    s = res.summary()
    tr = sim.simulate(params, [0], trace=True).trace
    fig = None
    if tr is not None:
        figdir.mkdir(parents=True, exist_ok=True)
        name = figures.trajectory(params, tr, figdir / "trajectory.png")
        fig = Figure("trajectory", name, "Trajectories of episode 0",
                     f"Robot paths of episode 0 (seed {res.seed}), start as circles, end as filled disks; targets with "
                     "their annuli, each in its colour.")
    r_safe = {"robot": fmt(params.robot.r_safe), "boundary": fmt(params.environment.r_safe),
              "target": ", ".join(sorted({fmt(t.r_safe) for t in params.targets}))}
    kinds = ("robot", "target", "boundary")
    fv = []
    rows = []
    for e in res.episodes:
        if e.first_violation is not None:
            v = e.first_violation
            fv.append((e.index, v.step, v.kind, ", ".join(map(str, v.robots())), float(v.margin)))
        clr = min((x for x in e.min_clearance.values() if math.isfinite(x)), default=math.inf)
        rows.append((e.index, e.success, "-" if e.time is None else str(e.time),
                     str(e.collision_total), _num(clr if math.isfinite(clr) else None)))
    mc = s["min_clearance"]
    return SimulationSummary(
        episodes=int(s["episodes"]), steps=int(s["steps"]), seed=res.seed, robots=int(s["robots"]), kernel=str(s["kernel"]),
        success_rate=float(s["success_rate"]), median_time=s["median_time"], mean_time=s["mean_time"],
        median_path_length=s["median_path_length"],
        collisions=tuple((k, int(s["collisions"][k])) for k in kinds),
        episodes_with_collisions=int(s["episodes_with_collisions"]),
        min_clearance=tuple((k, mc.get(k), r_safe[k]) for k in kinds),
        deadlock_steps=int(s["deadlock_steps"]), first_violations=tuple(fv[:20]), rows=tuple(rows[:50]), trajectory=fig)


def falsify_summary(params: Params, budget: float) -> tuple[FalsifySummary | None, str]:
    """Run a falsification campaign of ``budget`` seconds, or say why it cannot run. Sec. V."""
    if importlib.util.find_spec("encapverify.falsifier") is None:
        return None, "Falsification not available: this version of encapverify has no falsifier (encapverify.falsifier)."
    falsify = importlib.import_module("encapverify.falsifier")
    from encapverify.api import falsify_config
    from encapverify.errors import UsageError
    from encapverify.falsifier.monitors import PAPER, deadlock_too_short

    try:   # the campaign `encapverify falsify FILE --budget B` runs: the file's seed, its theory's premises
        config = falsify_config(params, examples=None, budget=budget)
    except UsageError as exc:
        return None, f"Falsification not run: {exc}"
    camp = falsify.campaign(params, config)
    # falsify_config leaves deadlock out of runs shorter than a stall, and only then
    left_out = () if "deadlock" in config.lemmas else ((f"deadlock ({PAPER['deadlock']})", deadlock_too_short(config.space.steps)),)
    lemmas = []
    for name, summ in camp.lemmas.items():
        bm = summ.best_margin
        lemmas.append((name, bool(summ.falsified), int(summ.examples), summ.simulations_to_first,
                       None if bm is None or not math.isfinite(bm) else float(bm)))
    cex = []
    for shard in camp.shards:
        ce = shard.counterexample
        if ce is None:
            continue
        f = ce.finding
        what = (f"{f.what} (episode {f.episode}, step {f.step}, robots {', '.join(map(str, f.robots))}, margin {f.margin:.4g}). "
                + ("Every premise the checker decides holds for this counterexample: it is a finding against the lemma "
                   "(or against the simulator's reading of Algorithm 1)." if ce.premises_hold
                   else f"Premises violated in this counterexample: {', '.join(ce.failing_premises)}; it does not contradict the paper."))
        cex.append((ce.lemma, ce.name, what, ce.text))
    return FalsifySummary(budget, camp.config.seed, tuple(lemmas), tuple(cex[:5]), bool(camp.premises_hold),
                          tuple(camp.failing_premises), left_out), ""


# --------------------------------------------------------------------------------------
# Reproducibility


VERSIONED = ("sympy", "z3-solver", "numpy", "scipy", "matplotlib", "typst", "numba")


def versions() -> tuple[tuple[str, str], ...]:
    """Versions of encapverify, Python and every package that shapes a report's bytes."""
    from importlib import metadata

    out = [("encapverify", __version__), ("python", platform.python_version())]
    for name in VERSIONED:
        try:
            out.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            out.append((name, "not installed"))
    return tuple(out)


def file_digest(source: bytes) -> str:
    return hashlib.sha256(source).hexdigest()


# --------------------------------------------------------------------------------------
# Building


@dataclass(frozen=True)
class Options:
    """What to include beyond the checks: simulation episodes and a falsification budget."""

    simulate: int | None = None
    falsify: float | None = None
    timeout: float = 10.0
    figures: bool = True
    parallel: bool = True
    command: str = ""
    extra: tuple[tuple[str, str], ...] = field(default=())
    progress: Callable[[str], None] | None = field(default=None, compare=False)
    """Told the name of each part of the report once it is built (:func:`stages` lists them)."""


def stages(options: Options) -> tuple[str, ...]:
    """The parts :func:`build` reports to ``options.progress``, in order."""
    return ("checks", "derived quantities", "figures") + (("simulation",) if options.simulate else ()) + (
        ("falsification",) if options.falsify else ())


def build(params: Params, source: bytes, figdir: Path, options: Options | None = None) -> Report:
    """Gather every part of the report for ``params`` (file bytes ``source``); figures go to ``figdir``."""
    options = options or Options()
    from encapverify.checker import check_params

    figures_done = None
    if options.figures:
        figures_done = design_figures_async(params, figdir) if options.parallel else (lambda: design_figures(params, figdir))
    done = options.progress or (lambda part: None)
    result = check_params(params, timeout=options.timeout)
    done("checks")
    verdict = result.verdict if result.verdict is not None else Verdict.UNKNOWN
    checks = check_entries(result, params)
    counts = tuple((str(v), sum(1 for c in result.checks if c.verdict == v)) for v in (Verdict.HOLDS, Verdict.VIOLATED, Verdict.UNKNOWN))
    repairs = tuple((c.id, c.repair or c.message) for v in (Verdict.VIOLATED, Verdict.UNKNOWN)
                    for c in result.checks if c.verdict == v)
    quantities, qnote = quantity_rows(params, result.derived, options.timeout)
    obligations, onote = load_obligations()
    audit = audit_entries(result, params, obligations)
    done("derived quantities")
    if figures_done is not None:
        figs, fnote = figures_done()
    else:
        figs, fnote = (), "Design plots omitted."
    done("figures")
    simulation, snote = None, ""
    if options.simulate:
        simulation = simulation_summary(params, options.simulate, figdir)
        done("simulation")
    else:
        snote = "No simulation in this report (run with --simulate EPISODES to add one)."
    falsification, xnote = None, ""
    if options.falsify:
        falsification, xnote = falsify_summary(params, options.falsify)
        done("falsification")
    else:
        xnote = "No falsification campaign in this report (run with --falsify SECONDS to add one)."
    vers = versions()
    footer = [("parameter file", params.path), ("sha256 of the parameter file", file_digest(source)),
              ("simulation seed", str(params.simulation.seed))]
    if options.simulate:
        footer.append(("simulated episodes", f"{options.simulate} (episodes 0 to {options.simulate - 1}, seed {params.simulation.seed})"))
    if options.falsify:
        seed = f", seed {falsification.seed}" if falsification is not None else ""
        footer.append(("falsification budget", f"{options.falsify:g} s{seed} (a time budget: the number of examples "
                                                "depends on the machine; each counterexample replays exactly)"))
    footer.append(("solver time limit", f"{options.timeout:g} s per call"))
    if options.command:
        footer.append(("command", options.command))
    footer.extend(options.extra)
    title = f"Proof report: {params.name}" if params.name else f"Proof report: {Path(params.path).stem}"
    return Report(
        title=title, name=params.name, path=params.path, verdict=str(verdict), counts=counts, repairs=repairs,
        params=parameter_rows(params), quantities=quantities, quantities_note=qnote, checks=checks, audit=audit,
        derivations=derivcache.load(), symbols=SYMBOLS, obligations=obligations, obligations_note=onote,
        obligation_groups=tuple((lm, tuple(o for o in obligations if rests_on(lm, o.paper))) for lm in LEMMA_REFS),
        figures=figs, figures_note=fnote, simulation=simulation, simulation_note=snote,
        falsification=falsification, falsification_note=xnote, footer=tuple(footer), versions=vers,
        theories=tuple((k, str(v)) for k, v in result.verdicts),
        corrected=tuple((c.id, str(c.verdict), c.message) for c in result.corrected),
        corrected_checks=check_entries(result, params, result.corrected), defaults_known=params.given is not None)


def chain_text(chain: Sequence[str], derivations: Sequence[derivcache.DerivationEntry]) -> list[derivcache.DerivationEntry]:
    """The derivations of ``chain`` in order."""
    by = {d.id: d for d in derivations}
    return [by[c] for c in chain if c in by]
