"""Every premise the checker decides, declared once. Lemmas V.2, V.3, V.5, Assumptions 1 and 3.

A :class:`Premise` says what a check decides and how it is read: its id (or the prefix of a
per-kind or per-target id), the theory it belongs to, the paper reference and so the lemma,
the relation between the quantity and its bound (and so whether a tie holds), which bound it
is (a formula of :mod:`encapverify._formulas`, a tree of :data:`TREES`, or ``n/a``), the
condition in plain notation for the README and in LaTeX for a report, and the derivations the
bound comes from. :mod:`encapverify.checker` decides each premise with the relation declared
here and prints it in its messages, :mod:`encapverify.reporting.model` typesets the condition
from it, and the README's tables of checks are :func:`readme_table` (the tests compare them).

The relation reads ``quantity <relation> bound``: ``deadlock.d_max`` is ``d_max < bound``, so
``strict`` and a tie is violated; ``liveness.annulus`` is ``r_g^encap >= bound``, a tie holds.
The open links of the corrected theory (``corrected.open.*``) are declared in
:mod:`encapverify.theory`, not here: they are ``unknown`` whatever the parameters.
"""

from __future__ import annotations

import operator
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from string import Template

from encapverify._formulas import FORMULAS
from encapverify.exact import Tree

RELATIONS = ("<", "<=", ">=", ">")
THEORIES = ("paper", "audit", "corrected")
KINDS = ("robot", "target", "boundary")

CONVERSE = {"<": ">", "<=": ">=", ">=": "<=", ">": "<"}
"""``a R b`` is ``b CONVERSE[R] a``."""
NEGATION = {"<": ">=", "<=": ">", ">=": "<", ">": "<="}
"""``not (a R b)`` is ``a NEGATION[R] b``."""
LATEX = {"<": "<", "<=": r"\leq", ">=": r"\geq", ">": ">"}
WORDS = {"<": "less than", "<=": "at most", ">=": "at least", ">": "more than"}
_COMPARE: dict[str, Callable[[Fraction, Fraction], bool]] = {
    "<": operator.lt, "<=": operator.le, ">=": operator.ge, ">": operator.gt}

_FREE_REACH: Tree = ("add", ("mul", ("rat", 2, 1), ("sym", "d_max")),
                     ("sqrt", ("add", ("pow", ("sym", "r_s"), 2), ("mul", ("rat", 4, 1), ("pow", ("sym", "d_max"), 2)))))
"""``2 d_max + sqrt(r_s^2 + 4 d_max^2)``: how far from the centre a point of the reciprocal certificate's
disk ``D(c + 2 s, sqrt(r_s^2 + 4 |s|^2))`` can lie for a step ``|s| <= d_max``."""

FLOAT_ALLOWANCE = Fraction(1, 10**6)
"""The relative allowance T8's premises keep for the simulator's floats (docs/theory.md T8): its
known radii are shrunk by 1e-9 and its certificates ask 1e-9 more than the exact bound, and the
thresholds and inverses are computed in floats; the premises ask a thousand times that."""


SENSOR_GAP_DEG = Fraction(1, 10**4)
"""T9's least gap between adjacent sensors, in degrees (premise corrected.sensors.float_gap)."""
PAIR_FLOOR = Fraction(1, 1000)
"""T6's floor on the step: ``d_max >= PAIR_FLOOR r_r^safe`` (premise corrected.deadlock.step_floor, obligation dead.pair)."""
PAIR_SENSOR_MARGIN = Fraction(1, 1000)
"""T6's sensor margin: ``r_r cos(alpha) (1 - 2 sin(alpha)) >= PAIR_SENSOR_MARGIN r_r^safe`` (premise
corrected.deadlock.sensor_margin, obligation dead.pair), room below 30 degrees for the widened disk."""


def _rat(q: Fraction) -> Tree:
    return ("rat", q.numerator, q.denominator)


FLOAT_ALLOWANCE_TREE: Tree = _rat(FLOAT_ALLOWANCE)
SHRUNK: Tree = _rat(1 - FLOAT_ALLOWANCE)
"""``1 - FLOAT_ALLOWANCE``: the factor T8's premises shrink a known radius by."""

_BELOW_REACH: Tree = ("add", ("mul", _rat(1 + FLOAT_ALLOWANCE), ("sym", "R")), ("sym", "d_max"))
"""``R (1 + FLOAT_ALLOWANCE) + d_max``, ``R`` the largest ``r_g^safe``: how far from the centre a
point the target certificate must keep clear of can lie for a step of at most ``d_max``."""

_BOUNDARY_FREE: Tree = ("add", ("sym", "r_s"), ("sym", "d_max"), ("mul", FLOAT_ALLOWANCE_TREE, ("add", ("sym", "r_s"), ("sym", "r_r"))))
"""``r_s + d_max + FLOAT_ALLOWANCE (r_s + r_r)``: what ``wall.free_step``'s side must exceed (T3 and T8)."""
_TARGET_FREE: Tree = ("add", ("pow", _BELOW_REACH, 2), ("pow", ("sym", "r_r"), 2),
                      ("mul", ("rat", -2, 1), ("sym", "r_r"), _BELOW_REACH, ("sym", "c")))
"""``T^2 + r_r^2 - 2 r_r T c``, ``T = R (1 + FLOAT_ALLOWANCE) + d_max``: what ``target.free_step``'s side must
exceed, squared (T6 and T8)."""

TREES: dict[str, Tree] = {
    # docs/theory.md T2, obligation cert.free_step: beta_r^2 must exceed it (with beta_r > r_r) for a
    # robot whose sensors hear no robot to have every step of d_max certified; r_s = r_r^safe, T = _FREE_REACH
    "free_step": ("add", ("pow", _FREE_REACH, 2), ("pow", ("sym", "r_r"), 2),
                  ("mul", ("rat", -2, 1), ("sym", "r_r"), _FREE_REACH, ("sym", "c"))),
    # the corrected V.5 (2) bound, obligation v5.annulus.exact: the trigger fires up to r_r beyond
    # Eq. 10's distance, and one step of d_max more takes the robot out; r_s = r_g^safe
    "audit_annulus": ("add", ("sym", "r_r"), ("sym", "d_max"), FORMULAS["threshold_distance"]),
    # docs/theory.md T3, obligation wall.free_step: beta_e (1 - FLOAT_ALLOWANCE) + r_r cos(alpha) must exceed it for
    # a robot whose sensors read no boundary to have every step of d_max boundary-certified, with the simulator's
    # floats allowed for as in T8; r_s = r_e^safe
    "boundary_free_step": _BOUNDARY_FREE,
    # docs/theory.md T6, obligation dead.pair: cos(alpha) must exceed sqrt(3)/2 (alpha < pi/6) for the
    # sensor nearest a point ahead of a robot to lie farther from its one neighbour than that point
    "pair_sensors": ("sqrt", ("rat", 3, 4)),
    # docs/theory.md T6, obligation dead.pair: d_max at most r_r cos(2 alpha) / 2 = r_r (2 c^2 - 1) / 2
    "pair_step": ("mul", ("rat", 1, 2), ("sym", "r_r"), ("add", ("mul", ("rat", 2, 1), ("pow", ("sym", "c"), 2)), ("rat", -1, 1))),
    # docs/theory.md T6, obligation dead.pair: d_max at least 10^-3 r_r^safe, so that the full step clears the
    # certificate's float margin at contact; r_s = r_r^safe
    "pair_floor": ("mul", _rat(PAIR_FLOOR), ("sym", "r_s")),
    # docs/theory.md T6, obligation dead.pair: r_r cos(alpha) (1 - 2 sin(alpha)) at least 10^-3 r_r^safe, room below
    # 30 degrees for the float margin; r_s = r_r^safe
    "pair_sensor_margin": ("mul", _rat(PAIR_SENSOR_MARGIN), ("sym", "r_s")),
    # docs/theory.md T6, obligation target.free_step: (beta_g (1 - FLOAT_ALLOWANCE))^2 must exceed it for a robot whose
    # sensors hear no target to have every step of d_max target-certified, with the simulator's floats allowed for as
    # in T8; R = the largest r_g^safe, T = R (1 + FLOAT_ALLOWANCE) + d_max
    "target_free_step": _TARGET_FREE,
    # docs/theory.md T8, obligations wall.below and wall.free_step: r_r cos(alpha) + min(beta_e, l_e) (1 - FLOAT_ALLOWANCE)
    # must exceed it (T3's bound, with min(beta_e, l_e) for beta_e) for a robot below the boundary threshold to have every
    # step of d_max boundary-certified; r_s = r_e^safe
    "boundary_below": _BOUNDARY_FREE,
    # docs/theory.md T8, obligations target.below and target.free_step: (min(beta_g, l_g) (1 - FLOAT_ALLOWANCE))^2 must
    # exceed it (T6's bound, with min(beta_g, l_g) for beta_g) for a robot below the target threshold to have every step
    # of d_max target-certified
    "target_below": _TARGET_FREE,
    # docs/theory.md R5, obligation live.ring: cos(2 pi / k) must be at most it for k robots evenly spaced on the
    # circle of radius R = r_g^encap about a target to keep r_s = r_r^safe from their neighbours
    "ring_cos": ("add", ("rat", 1, 1), ("mul", ("rat", -1, 2), ("pow", ("sym", "r_s"), 2), ("pow", ("sym", "R"), -2))),
}
"""Bounds of the audit and of the corrected theory that are not formulas of the paper."""


def holds(a: Fraction | int, relation: str, b: Fraction | int) -> bool:
    """``a <relation> b`` for exact numbers."""
    return _COMPARE[relation](Fraction(a), Fraction(b))


def shown(relation: str, ok: bool) -> str:
    """The relation a message prints: ``relation`` when it holds, its negation otherwise."""
    return relation if ok else NEGATION[relation]


_LEMMA = re.compile(r"Lemma V\.\d|Assumption \d|Asm\. \d|Sec\. [IVX]+")


def lemma_keys(paper: str) -> tuple[str, ...]:
    """The lemmas and assumptions a paper reference names, normalised (``Asm. 3`` is ``Assumption 3``)."""
    keys = []
    for m in _LEMMA.findall(paper):
        keys.append(m.replace("Asm.", "Assumption"))
    return tuple(dict.fromkeys(keys))


class _Text(Template):
    """``$rel`` (the relation), ``$rev`` (its converse, for a condition written bound first),
    ``$guard``, ``$words``, per kind ``$beta``, ``$s`` and ``$rs``, and in LaTeX
    ``${eq16.beta_r_upper}``: the result ``beta_r_upper`` of derivation ``eq16``."""

    braceidpattern = r"[a-z_][a-z0-9_]*(?:\.[a-z0-9_]+)?"


_KIND_LATEX = {
    "robot": {"beta": r"\beta_r", "s": "r", "rs": r"r_s = r_r^{\text{safe}}"},
    "target": {"beta": r"\beta_g", "s": "g", "rs": r"r_s = r_g^{\text{safe}}"},
    "boundary": {"beta": r"\beta_e", "s": "e", "rs": r"r_s = r_e^{\text{safe}}"},
}


@dataclass(frozen=True)
class Instance:
    """How a report shows the premise with a file's numbers: the check's values ``left`` and
    ``right`` (keys of ``CheckResult.values``), optionally named by a LaTeX symbol. ``reverse``:
    written bound first, so the relation shown is the converse of the premise's."""

    left: str
    right: str
    left_sym: str = ""
    right_sym: str = ""
    reverse: bool = False


@dataclass(frozen=True)
class Premise:
    """One premise: what it compares, with which relation, where the paper states it."""

    id: str
    """The check id, or for ``scope`` ``kind`` or ``target`` the prefix before ``.<kind>`` or ``.<target>``."""
    theory: str
    """``paper``, ``audit`` (a premise as corrected by docs/audit.md) or ``corrected`` (docs/theory.md)."""
    paper: str
    """The reference every check of this premise reports (``CheckResult.paper``)."""
    relation: str | None
    """``quantity <relation> bound``, one of :data:`RELATIONS`; ``None`` for a compound condition
    decided by its own code (geometry, Assumption 3, placement, initial clearance)."""
    quantity: str
    """What is compared with the bound, in plain notation (``n/a`` for a compound condition)."""
    bound: str
    """A key of ``FORMULAS``, a key of :data:`TREES`, or ``n/a`` (a constant or no single bound)."""
    readme: str
    """The README's condition column, a template (``$rel``, ``$rev``, ``$guard``, ``$words``)."""
    latex: str
    """The report's condition in LaTeX, a template (also ``${derivation.result}`` and, per kind,
    ``$beta``, ``$s``, ``$rs``)."""
    where: str = ""
    """The report's LaTeX legend for the condition's symbols, a template."""
    chain: tuple[str, ...] = ()
    """The derivations behind the bound, premises first."""
    instance: Instance | None = None
    scope: str = ""
    """``""`` (one check), ``kind`` (one per kind of source) or ``target`` (one per target)."""
    guard: tuple[str, str, str] | None = None
    """A relation decided before the bound (``("beta_r", ">", "r_r")``): it fails, the premise fails."""
    obligations: tuple[str, str] | None = None
    """An audit premise's obligations: the paper's claim refuted by z3, the corrected one proved."""

    @property
    def lemma(self) -> str:
        """The lemma (or assumption, or section) the reference names first; ``""`` if none."""
        keys = lemma_keys(self.paper)
        return keys[0] if keys else ""

    @property
    def strict(self) -> bool:
        """Whether a tie violates the premise."""
        return self.relation in ("<", ">")

    @property
    def direction(self) -> str:
        """``lower`` when the bound is one the quantity must exceed, ``upper`` when it must stay below."""
        return "lower" if self.relation in (">", ">=") else "upper"

    @property
    def rel(self) -> str:
        """The relation, for a premise that has one."""
        if self.relation is None:
            raise ValueError(f"{self.id} is a compound condition without a single relation")
        return self.relation

    def shown(self, ok: bool, *, reverse: bool = False) -> str:
        """The relation a message prints: as declared (or its converse, for a message written
        bound first) when the premise holds, the negation otherwise."""
        return shown(CONVERSE[self.rel] if reverse else self.rel, ok)

    def ids(self, names: tuple[str, ...] = ()) -> tuple[str, ...]:
        """The check ids of this premise; ``names`` are the targets of a per-target premise."""
        if self.scope == "kind":
            return tuple(f"{self.id}.{k}" for k in KINDS)
        if self.scope == "target":
            return tuple(f"{self.id}.{n}" for n in names)
        return (self.id,)

    def tree(self) -> Tree:
        """The bound as a tree."""
        if self.bound in FORMULAS:
            return FORMULAS[self.bound]
        return TREES[self.bound]

    def _fill(self, template: str, values: Mapping[str, str], latex: bool,
              result: Callable[[str, str], str] | None = None) -> str:
        rel = LATEX if latex else {r: r for r in RELATIONS}
        subs: dict[str, str] = dict(values)
        if self.relation is not None:
            subs.update(rel=rel[self.relation], rev=rel[CONVERSE[self.relation]], words=WORDS[self.relation])
        if self.guard is not None:
            subs["guard"] = rel[self.guard[1]]
        text = _Text(template)
        for name in text.get_identifiers():
            if "." in name:
                deriv, res = name.split(".", 1)
                subs[name] = result(deriv, res) if result is not None else ""
        return text.substitute(subs)

    def readme_text(self) -> str:
        """The README's condition column."""
        return self._fill(self.readme, {}, latex=False)

    def latex_text(self, kind: str = "", result: Callable[[str, str], str] | None = None) -> str:
        """The report's condition; ``result(derivation, name)`` gives a derivation's LaTeX result."""
        return self._fill(self.latex, _KIND_LATEX.get(kind, {}), latex=True, result=result)

    def where_text(self, kind: str = "") -> str:
        return self._fill(self.where, _KIND_LATEX.get(kind, {}), latex=True)

    def instance_symbols(self, kind: str = "") -> tuple[str, str]:
        assert self.instance is not None
        return (self._fill(self.instance.left_sym, _KIND_LATEX.get(kind, {}), latex=True),
                self._fill(self.instance.right_sym, _KIND_LATEX.get(kind, {}), latex=True))

    def instance_relation(self) -> str:
        """The LaTeX relation of :attr:`instance` when the premise holds."""
        assert self.instance is not None
        return LATEX[CONVERSE[self.rel] if self.instance.reverse else self.rel]


_SENSOR = ("eq5", "eq6", "eq10")
_RS_ROBOT = r"r_s = r_r^{\text{safe}}"
_SQRT = "sqrt(r_{s}^safe^2 + r_r^2 - 2 r_r r_{s}^safe cos(pi/p))"

PREMISES: tuple[Premise, ...] = (
    # -- Sec. II, Assumptions 1 and 3, Sec. III
    Premise(
        "model.geometry", "paper", "Sec. II", None, "n/a", "n/a",
        "environment convex and well formed; every target's annulus inside it; `r_r^safe >= 2 r_r`, "
        "`r_g^safe >= r_g + r_r`, `r_e^safe >= r_r`, `r_g^encap > r_g^safe`",
        r"r_r^{\text{safe}} \geq 2 r_r,\quad r_g^{\text{safe}} \geq r_g + r_r,\quad "
        r"r_e^{\text{safe}} \geq r_r,\quad r_g^{\text{encap}} > r_g^{\text{safe}},\quad "
        r"\text{annulus of every } g \subset E"),
    Premise(
        "assumption1.target_separation", "paper", "Assumption 1", ">", "distance between two targets", "n/a",
        "every pair of targets $words `beta_g + beta_g' + 2 r_r` apart",
        r"\lVert c_g - c_{g'} \rVert $rel \beta_g + \beta_{g'} + 2 r_r"),
    Premise(
        "assumption3.monotone", "paper", "Assumption 3", None, "n/a", "n/a",
        "`B_s` positive and strictly decreasing on `(0, beta_s)`, proved for each law (user expressions included)",
        r"B_s(d) > 0 \text{ and } B_s \text{ strictly decreasing on } (0, \beta_s)",
        chain=("v2_influence",), scope="kind"),
    Premise(
        "problem.robot_count", "paper", "Sec. III", ">=", "n", "n/a",
        "`n $rel sum of n_g`", r"n $rel \sum_g n_g"),
    # -- Lemma V.2
    Premise(
        "safety.influence", "paper", "Lemma V.2 (1), Eq. 10", ">", "beta_s", "threshold_distance",
        "`beta_s $rel d_max + " + _SQRT.format(s="s") + "`: the paper's `beta_s >= B_s^-1(I_s^safe)` with Eq. 10",
        r"$beta \geq B_$s^{-1}(I_$s^{\text{safe}}) \iff ${eq10.threshold_distance} $rev $beta",
        "$rs", (*_SENSOR, "v2_influence"), Instance("threshold_distance", "beta", right_sym="$beta", reverse=True),
        scope="kind"),
    Premise(
        "safety.initial_clearance", "paper", "Lemma V.2 (2)", None, "n/a", "n/a",
        "a given `swarm.initial` keeps `r_s^safe` from every source",
        r"\lVert c_i - c_j \rVert \geq r_r^{\text{safe}},\quad \lVert c_i - c_g \rVert "
        r"\geq r_g^{\text{safe}},\quad \operatorname{dist}(c_i, \partial E) \geq r_e^{\text{safe}}"),
    # -- Lemma V.3
    Premise(
        "deadlock.placement", "paper", "Lemma V.3 (1)", None, "n/a", "n/a",
        "`n` robots fit pairwise `>= beta_r + r_r` apart",
        r"n \text{ robots in } E \text{ pairwise at least } \beta_r + r_r \text{ apart}"),
    Premise(
        "deadlock.beta_r_lower", "paper", "Lemma V.3 (2), Eqs. 10, 15", ">", "beta_r", "beta_r_lower",
        "`B_r^-1(I_r^safe) + d_max $rev beta_r`, that is `2 d_max + " + _SQRT.format(s="r") + " $rev beta_r`",
        r"B_r^{-1}(I_r^{\text{safe}}) + d_{\max} = ${eq16.beta_r_lower} $rev \beta_r",
        _RS_ROBOT, (*_SENSOR, "eq16"), Instance("beta_r_min", "beta_r", right_sym=r"\beta_r", reverse=True)),
    Premise(
        "deadlock.beta_r_upper", "paper", "Lemma V.3 (2)", "<", "beta_r", "beta_r_upper",
        "`beta_r $rel r_r^safe + r_r cos(pi/p)`",
        r"\beta_r $rel ${eq16.beta_r_upper}",
        _RS_ROBOT, (*_SENSOR, "eq16"), Instance("beta_r", "beta_r_max", left_sym=r"\beta_r")),
    Premise(
        "deadlock.d_max", "paper", "Lemma V.3 (3), Eq. 17", "<", "d_max", "d_max_bound",
        "`d_max $rel (r_r^safe + r_r cos(pi/p) - " + _SQRT.format(s="r") + ")/2`, the step bound",
        r"d_{\max} $rel ${eq17.d_max_bound}",
        _RS_ROBOT, (*_SENSOR, "eq16", "eq17"), Instance("d_max", "d_max_bound", left_sym=r"d_{\max}")),
    Premise(
        "deadlock.sensor_count", "paper", "Lemma V.3 (4)", ">=", "p", "n/a",
        "`p $rel 3`", r"p $rel 3", chain=("eq17",)),
    # -- Lemma V.5
    Premise(
        "liveness.capacity", "paper", "Lemma V.5 (1), Eq. 18", "<=", "n_g (decided as cos(2 pi/n_g))", "capacity_cos",
        "`n_g $rel n_0`, decided as `cos(2 pi/n_g) $rel 1 - (beta_r + r_r)^2/(2 r_g^encap^2)`",
        r"n_g $rel n_0 = ${eq18.n0} \iff \cos\frac{2\pi}{n_g} $rel ${eq18.capacity_cos}",
        r"R = r_g^{\text{encap}}", ("eq18",), Instance("required", "n0", "n_g", "n_0"), scope="target"),
    Premise(
        "liveness.annulus", "paper", "Lemma V.5 (2)", ">=", "r_g^encap", "annulus_min",
        "`r_g^encap $rel r_g^safe + 2 d_max`",
        r"r_g^{\text{encap}} $rel ${eq18.annulus_min}",
        r"r_s = r_g^{\text{safe}}", ("eq18",),
        Instance("r_encap_min", "r_encap", right_sym=r"r_g^{\text{encap}}", reverse=True), scope="target"),
    # -- the audit (docs/audit.md) and the corrected theory (docs/theory.md)
    Premise(
        "audit.liveness.annulus", "audit", "Lemma V.5 (2), corrected (audit: v5.annulus)", ">=", "r_g^encap",
        "audit_annulus",
        "`r_g^encap $rel r_r + 2 d_max + " + _SQRT.format(s="g") + "` (proved: `v5.annulus.exact`)",
        r"r_g^{\text{encap}} $rel r_r + 2 d_{\max} + \sqrt{(r_g^{\text{safe}})^2 + r_r^2 "
        r"- 2 r_r r_g^{\text{safe}} c}",
        instance=Instance("r_encap_min", "r_encap", right_sym=r"r_g^{\text{encap}}", reverse=True), scope="target",
        obligations=("v5.annulus", "v5.annulus.exact")),
    Premise(
        "audit.liveness.capacity", "audit", "Eq. 18 at r_g^safe (audit: eq18.anywhere)", "<=",
        "n_g (decided as cos(2 pi/n_g))", "capacity_cos",
        "`n_g $rel n_0` at `R = r_g^safe`: `n_g` robots fit on the inner circle of the annulus (proved: `eq18.inner`)",
        r"n_g $rel n_0(r_g^{\text{safe}}) \iff \cos\frac{2\pi}{n_g} $rel ${eq18.capacity_cos}",
        r"R = r_g^{\text{safe}}", ("eq18",), Instance("required", "n0_inner", "n_g", r"n_0(r_g^{\text{safe}})"),
        scope="target", obligations=("eq18.anywhere", "eq18.inner")),
    Premise(
        "corrected.model", "corrected", "corrected controller, docs/theory.md (every theorem)", None, "n/a", "n/a",
        "the file runs the corrected preset (`[controller] preset = \"corrected\"`, no decision option moved away "
        "from it) with noise-free readings (`noise.level = 0`): what every theorem of the corrected theory is about",
        r"\text{controller} = \text{the corrected preset},\quad \text{noise level} = 0"),
    Premise(
        "corrected.signal.float_reach", "corrected",
        "corrected controller, docs/theory.md (every theorem, as the simulator computes it)", None, "n/a", "n/a",
        "every law of the kind (every target's for `target`) reads positive in doubles wherever the exact law is "
        "positive below `beta_s (1 - 10^-6)`, and is inverted to within rounding, as the certificates take for "
        "granted: inverse-square and linear laws always; an exponential law when `10^-5 <= beta_s / scale <= 600`; a "
        "linear or exponential boundary law when `r_e^safe - r_r >= beta_e / 100` (nearer the wall its inversion overshoots); "
        "an expression law is not decided (`unknown`); and `beta_s <= 10^3 r_s^safe` (`10 r_s^safe` for an exponential law, "
        "whose inversion is accurate to about `6e-12 beta_s`; for `target`, every `beta_g` against the smallest `r_g^safe`), so "
        "that the certificates' tolerances, `10^-12` of the lengths they compare, `beta_s` among them, and the inversion stay "
        "far inside the theorems' float allowances",
        r"10^{-5} \leq \beta_$s / \text{scale} \leq 600,\ \beta_$s \leq 10\, r_$s^{\text{safe}} \text{ (exponential law)},\quad "
        r"\beta_$s \leq 10^3 r_$s^{\text{safe}},\quad r_e^{\text{safe}} - r_r \geq \beta_e / 100 \text{ (linear or exponential boundary law)}",
        scope="kind"),
    Premise(
        "corrected.arena.float_extent", "corrected",
        "corrected controller, docs/theory.md (every theorem, as the simulator computes it)", "<=", "the arena's extent", "n/a",
        "the largest `|x|` or `|y|` of the arena (its vertices, a disk's radius), of every target centre and of every "
        "`swarm.initial` position `$rel 10^5 l`, `l` the smallest of `d_max`, `r_r^safe`, `r_e^safe` and the `r_g^safe`: the "
        "simulator's doubles then resolve a position to about `2.2e-11 l`, far inside the certificates' `1e-9` margins "
        "and the step checks",
        r"\max(|x|, |y|) $rel 10^5 \min(d_{\max}, r_r^{\text{safe}}, r_e^{\text{safe}}, r_g^{\text{safe}})"),
    Premise(
        "corrected.certificate.free_step", "corrected", "corrected controller, docs/theory.md T2 (obligation cert.free_step)",
        ">", "(beta_r (1 - 10^-6))^2", "free_step",
        "`beta_r $guard r_r` and `beta_r (1 - 10^-6) $rel sqrt(T^2 + r_r^2 - 2 r_r T cos(pi/p))` with `T = 2 d_max + sqrt((r_r^safe)^2 + 4 d_max^2)` "
        "(`10^-6`: the simulator's floats allowed for, as in T8)",
        r"\beta_r $guard r_r,\quad \beta_r^2 (1 - 10^{-6})^2 $rel T^2 + r_r^2 - 2 r_r T c,\quad "
        r"T = 2 d_{\max} + \sqrt{(r_r^{\text{safe}})^2 + 4 d_{\max}^2}",
        _RS_ROBOT, guard=("beta_r", ">", "r_r")),
    Premise(
        "corrected.target.free_step", "corrected", "corrected controller, docs/theory.md T6 (obligation target.free_step)",
        ">", "(beta_g (1 - 10^-6))^2", "target_free_step",
        "`beta_g (1 - 10^-6) $rel sqrt(T^2 + r_r^2 - 2 r_r T cos(pi/p))` with `T = (1 + 10^-6) max r_g^safe + d_max`, the largest `r_g^safe` of all targets (a robot hearing no target can step `d_max` any way; `10^-6`: the simulator's floats allowed for, as in T8)",
        r"\beta_g^2 (1 - 10^{-6})^2 $rel T^2 + r_r^2 - 2 r_r T c,\quad T = (1 + 10^{-6}) \max_{g'} r_{g'}^{\text{safe}} + d_{\max}",
        r"r_s = \max_{g'} r_{g'}^{\text{safe}}", scope="target"),
    Premise(
        "corrected.deadlock.sensors", "corrected", "corrected controller, docs/theory.md T6 (obligation dead.pair)",
        ">", "cos(pi/p)", "pair_sensors",
        "`cos(pi/p) $rel sqrt(3)/2`: half the largest sensor gap below 30 degrees (at least 7 equally spaced sensors)",
        r"c $rel \tfrac{\sqrt{3}}{2}"),
    Premise(
        "corrected.deadlock.step", "corrected", "corrected controller, docs/theory.md T6 (obligation dead.pair)",
        "<=", "d_max", "pair_step",
        "`d_max $rel r_r cos(2 pi/p) / 2`",
        r"d_{\max} $rel \tfrac{1}{2} r_r (2 c^2 - 1)"),
    Premise(
        "corrected.deadlock.step_floor", "corrected", "corrected controller, docs/theory.md T6 (obligation dead.pair)",
        ">=", "d_max", "pair_floor",
        "`d_max $rel 10^-3 r_r^safe` (the simulator's floats allowed for: below about `5e-10 r_r^safe` the certificate's "
        "`1e-9` margin refuses every step of a robot at contact)",
        r"d_{\max} $rel 10^{-3} r_r^{\text{safe}}", _RS_ROBOT),
    Premise(
        "corrected.deadlock.sensor_margin", "corrected", "corrected controller, docs/theory.md T6 (obligation dead.pair)",
        ">=", "r_r cos(pi/p) (1 - 2 sin(pi/p))", "pair_sensor_margin",
        "`r_r cos(pi/p) (1 - 2 sin(pi/p)) $rel 10^-3 r_r^safe`: half the largest sensor gap far enough below 30 degrees "
        "for the simulator's floats",
        r"r_r c (1 - 2 \sqrt{1 - c^2}) $rel 10^{-3} r_r^{\text{safe}}", _RS_ROBOT),
    Premise(
        "corrected.deadlock.halfplane", "corrected",
        "corrected controller, docs/theory.md T7 (obligations hp.nearest, hp.window, hp.sector)", None, "n/a", "n/a",
        "`m <= 63` for `m = min(n, H)`, `H = floor(P / r_r^safe)` the most vertices the robots' hull can have, `P` "
        "the perimeter of the arena inset by `r_e^safe` (of the arena for a polygon); and with every other robot "
        "`e = pi/m - pi/64` behind the perpendicular to a heading `h`, the "
        "points a step of `d_max / 8` along `h` must keep clear of all lie within the known-free disks the readings "
        "give at least, for every orientation of the sensors (the half-plane lemma; decided exactly by branch and bound)",
        r"m = \min(n, \lfloor P / r_r^{\text{safe}} \rfloor) \leq 63,\quad D_{d_{\max}/8} \subseteq \cup_k B(A_k, m(\phi_k)) "
        r"\text{ for every orientation},\quad e = \frac{\pi}{m} - \frac{\pi}{64}"),
    Premise(
        "corrected.deadlock.halfplane_random", "corrected",
        "corrected controller, docs/theory.md T13, T14 (obligations hp.nearest, hp.window, hp.sector)", None, "n/a", "n/a",
        "the half-plane condition of `corrected.deadlock.halfplane` at `e = (63/64) pi/m`, for every `m = min(n, H)` "
        "(no bound on `m`): a hull vertex whose random-walk heading lies `e` inside its outward cone has a certified "
        "step along it, which a uniform heading does with probability at least `1 / (64 m)` (decided exactly by branch and bound)",
        r"D_{d_{\max}/8} \subseteq \cup_k B(A_k, m(\phi_k)) \text{ for every orientation},\quad e = \frac{63 \pi}{64 m}"),
    Premise(
        "corrected.boundary.below_threshold", "corrected",
        "corrected controller, docs/theory.md T8 (obligations wall.below, wall.free_step)",
        ">", "r_r cos(pi/p) + min(beta_e, l_e) (1 - 10^-6)", "boundary_below",
        "`r_r cos(pi/p) + min(beta_e, l_e) (1 - 10^-6) $rel r_e^safe + d_max + 10^-6 (r_e^safe + r_r)` with `l_e = d_max + "
        "sqrt((r_e^safe)^2 + r_r^2 - 2 r_r r_e^safe cos(pi/p))` (Eq. 10), and `noise.static_threshold_scale <= 1` (a robot "
        "below the boundary threshold can step `d_max` any way)",
        r"r_r c + \min(\beta_e, l_e)(1 - 10^{-6}) $rel r_e^{\text{safe}} + d_{\max} + 10^{-6}(r_e^{\text{safe}} + r_r),\quad "
        r"l_e = d_{\max} + \sqrt{(r_e^{\text{safe}})^2 + r_r^2 - 2 r_r r_e^{\text{safe}} c}", r"r_s = r_e^{\text{safe}}"),
    Premise(
        "corrected.target.below_threshold", "corrected",
        "corrected controller, docs/theory.md T8 (obligations target.below, target.free_step)",
        ">", "(min(beta_g, l_g) (1 - 10^-6))^2", "target_below",
        "every target has the same signal law and `beta_g`; `min(beta_g, l_g) (1 - 10^-6) $rel sqrt(T^2 + r_r^2 - 2 r_r T "
        "cos(pi/p))` with `l_g = d_max + sqrt((r_g^safe)^2 + r_r^2 - 2 r_r r_g^safe cos(pi/p))` (Eq. 10) and `T = (1 + "
        "10^-6) max r_g^safe + d_max`; and `noise.static_threshold_scale <= 1` (a robot below the target threshold can "
        "step `d_max` any way)",
        r"\min(\beta_g, l_g)^2 (1 - 10^{-6})^2 $rel T^2 + r_r^2 - 2 r_r T c,\quad l_g = d_{\max} + \sqrt{(r_g^{\text{safe}})^2 + "
        r"r_r^2 - 2 r_r r_g^{\text{safe}} c},\quad T = (1 + 10^{-6}) \max_{g'} r_{g'}^{\text{safe}} + d_{\max}",
        r"r_s = r_g^{\text{safe}}", scope="target"),
    Premise(
        "corrected.sensors.float_gap", "corrected",
        "corrected controller, docs/theory.md T9 (as the simulator computes it)", ">=", "the smallest sensor gap", "n/a",
        "every gap between adjacent sensors (the last to the first included) `$rel 10^-4` degrees: the simulator's "
        "doubles then place the sensors apart, and a reading order that rounding spoils leaves the target's direction "
        "only a tiny angle outside the strongest sensor's wedge, which the attraction cap's slack absorbed in every "
        "measured case (closer, two sensors can share a double position and the wedge can miss the target)",
        r"\min_k (\varphi^{k+1} - \varphi^k) $rel 10^{-4}\ \text{degrees}"),
    Premise(
        "corrected.target.threshold_scale", "corrected",
        "corrected controller, docs/theory.md T9 (obligations v5.annulus.exact, approach.progress)", None, "n/a", "n/a",
        "`noise.static_threshold_scale = 1`: the static thresholds at Eq. 10's values, so a robot whose target threshold "
        "fires has a sensor within Eq. 10's distance `l_g` of the target (scaled down, the threshold fires farther out, "
        "where a robot avoiding the target can step out of the annulus)",
        r"\text{noise.static\_threshold\_scale} = 1"),
    Premise(
        "corrected.liveness.room", "corrected",
        "corrected controller, docs/theory.md R4 (Lemma V.5; Sec. II asks only that targets lie in E)", ">=",
        "the target centre's distance to the boundary", "n/a",
        "the target centre's distance to the boundary `$rel r_g^encap + r_e^safe`: the whole annulus then lies where robot "
        "centres may stand (at least `r_e^safe` from the boundary); nearer, the boundary can leave room in the annulus for "
        "fewer than `n_g` robots `r_r^safe` apart, and then no controller that keeps Lemma V.2's clearances encapsulates "
        "the target",
        r"\operatorname{dist}(c_g, \partial C) $rel r_g^{\text{encap}} + r_e^{\text{safe}}", scope="target"),
    Premise(
        "corrected.liveness.ring", "corrected",
        "corrected controller, docs/theory.md R5 (obligation live.ring; Lemma V.5 bounds n_g, not n)", "<=",
        "n (decided as cos(2 pi/n))", "ring_cos",
        "`n $rel` the robots an evenly spaced ring on the target's outer circle holds, decided as `cos(2 pi/n) $rel 1 - "
        "(r_r^safe)^2/(2 (r_g^encap)^2)`: else the swarm, started evenly spaced on a wider circle about the target, can stay "
        "out of its annulus for good (shown for deterministic rules in a disk centred on a lone target, a choice elsewhere: "
        "docs/theory.md R5, obligation `live.ring`)",
        r"n $rel \frac{2\pi}{\arccos\left(1 - \frac{(r_r^{\text{safe}})^2}{2 (r_g^{\text{encap}})^2}\right)} \iff "
        r"\cos\frac{2\pi}{n} $rel 1 - \frac{(r_r^{\text{safe}})^2}{2 (r_g^{\text{encap}})^2}",
        scope="target"),
    Premise(
        "corrected.deadlock.corridor", "corrected",
        "corrected controller, docs/theory.md R1 (obligations dead.corridor, dead.diameter, dead.corner)",
        None, "n/a", "n/a",
        "no two parallel walls exactly `2 r_e^safe + (k - 1) r_r^safe` apart (`2 <= k <= n`), no disk with a diameter "
        "that long, and no two corners of the inset arena (points `r_e^safe` or more from every wall) exactly `(k - 1) "
        "r_r^safe` apart, with `k` robots at contact across them in a state that meets the invariants: such a chain "
        "never moves",
        r"w \neq 2 r_e^{\text{safe}} + (k - 1) r_r^{\text{safe}} \text{ for every pair of parallel walls } w \text{ apart "
        r"and for } w = 2 R \text{ on a disk},\quad \lVert a' - b' \rVert \neq (k - 1) r_r^{\text{safe}} "
        r"\text{ for inset corners } a', b',\quad 2 \leq k \leq n"),
    Premise(
        "corrected.boundary.reading", "corrected", "corrected controller, docs/theory.md T3 (obligation wall.chord)",
        "<", "2 beta_e", "n/a",
        "`2 beta_e $rel` the arena's diameter (a convex boundary then reads at least the straight wall's `L_e` at each sensor)",
        r"2 \beta_e $rel \operatorname{diam}(C)"),
    Premise(
        "corrected.boundary.free_step", "corrected", "corrected controller, docs/theory.md T3 (obligation wall.free_step)",
        ">", "beta_e (1 - 10^-6) + r_r cos(pi/p)", "boundary_free_step",
        "`beta_e (1 - 10^-6) + r_r cos(pi/p) $rel r_e^safe + d_max + 10^-6 (r_e^safe + r_r)` (`10^-6`: the simulator's floats allowed for, as in T8)",
        r"\beta_e (1 - 10^{-6}) + r_r c $rel r_e^{\text{safe}} + d_{\max} + 10^{-6}(r_e^{\text{safe}} + r_r)", r"r_s = r_e^{\text{safe}}"),
)

BY_ID: dict[str, Premise] = {p.id: p for p in PREMISES}
"""The declarations by id (or id prefix); the checker looks each decision up here when it decides."""

OPEN_PREFIX = "corrected.open"
"""The corrected theory's open links, declared in :mod:`encapverify.theory`."""


def premise(check_id: str) -> Premise:
    """The declaration of a check id (per-kind and per-target ids by their prefix)."""
    parts = check_id.split(".")
    for n in range(len(parts), 0, -1):
        p = BY_ID.get(".".join(parts[:n]))
        if p is not None:
            return p
    raise KeyError(check_id)


def _readme_id(p: Premise) -> str:
    if p.scope == "kind":
        return f"`{p.id}.{KINDS[0]}` / " + " / ".join(f"`.{k}`" for k in KINDS[1:])
    if p.scope == "target":
        return f"`{p.id}.<target>`"
    return f"`{p.id}`"


def readme_table(theory: str) -> str:
    """The README's table of checks: ``paper`` (section "The checks"), or ``corrected`` (the
    audit's and the corrected theory's checks, section "Two theories")."""
    if theory == "paper":
        lines = ["| id | paper | condition |", "|---|---|---|"]
        chosen = [p for p in PREMISES if p.theory == "paper"]
    elif theory == "corrected":
        lines = ["| check id | reference | condition |", "|---|---|---|"]
        chosen = [p for p in PREMISES if p.theory in ("audit", "corrected")]
    else:
        raise ValueError(f"theory must be paper or corrected, got {theory!r}")
    lines += [f"| {_readme_id(p)} | {p.paper} | {p.readme_text()} |" for p in chosen]
    if theory == "corrected":
        lines.append(f"| `{OPEN_PREFIX}.<conclusion>` | docs/theory.md | always `unknown`: a conclusion whose chain "
                     "is not yet proved (declared in `encapverify/theory.py`) |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # pragma: no cover - prints the README's tables
    import sys

    sys.stdout.write(readme_table("paper") + "\n" + readme_table("corrected"))
