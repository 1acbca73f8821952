"""Symbolic derivations of the paper's Eqs. 5-18, each step verified, and the formula cache.

Every equation the checker relies on is rebuilt with sympy from the premises the paper states
(the triangle of Eq. 5, the kinematics of Eq. 1, the triangle inequality of Eq. 13, Eq. 15 and
the chord of Eq. 18). Each step carries a claim that is verified exactly: an identity by
``sympy`` simplification to zero, an inequality or an equivalence by z3 on its polynomial form
(a square root is a fresh variable ``s >= 0, s*s = e``; every radicand is first shown
non-negative and every denominator non-zero under the step's hypotheses). Floats never decide.

The checker consumes :func:`checker_formulas` through the generated module
:mod:`encapverify._formulas`, so ``encapverify check`` never imports sympy. Regenerate it with
``python -m encapverify.derivations --write``; ``--check`` exits 1 when it is stale.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import sympy as sp
import z3

__all__ = [
    "Derivation",
    "Step",
    "Verification",
    "verify_identity",
    "verify_implication",
    "verify_fact",
    "derive_eq5",
    "derive_eq6",
    "derive_eq10",
    "derive_eq9_eq12",
    "derive_eq14",
    "derive_eq16",
    "derive_eq17",
    "derive_eq18",
    "derive_v2_influence",
    "derive_all",
    "render_text",
    "render_latex",
    "to_json",
    "checker_formulas",
    "tree_from_sympy",
    "sympy_from_tree",
    "canonical_text",
    "formulas_digest",
    "render_formulas_module",
    "SYMBOLS",
    "CHECKER_SYMBOLS",
    "FORMULA_NAMES",
]

# ---------------------------------------------------------------------------------------------
# Symbols (positive reals unless noted)

r_r = sp.Symbol("r_r", positive=True)  # robot radius
r_s = sp.Symbol("r_s", positive=True)  # a source's r^safe (r_r^safe in Eqs. 14-17)
c = sp.Symbol("c", real=True)  # cos(half the sensor gap): cos(pi/p) when symmetric
d_max = sp.Symbol("d_max", positive=True)
beta_r = sp.Symbol("beta_r", positive=True)
R = sp.Symbol("R", positive=True)  # r_g^encap
alpha = sp.Symbol("alpha", real=True)  # angle SRA
d_k = sp.Symbol("d_k", positive=True)  # sensor-to-virtual-source distance
a = sp.Symbol("a", positive=True)  # half the sensor gap, pi/p when symmetric
p = sp.Symbol("p", positive=True, integer=True)  # number of sensors
x = sp.Symbol("x", real=True)  # |RS| in Eq. 5
d = sp.Symbol("d", real=True)  # step length
theta = sp.Symbol("theta", real=True)  # heading of the step
phi = sp.Symbol("phi", real=True)  # angle of sensor k (or l)
psi = sp.Symbol("psi", real=True)  # direction of the source seen from the robot centre
delta = sp.Symbol("delta", real=True)  # phi^l - theta in Eqs. 13-14
dist = sp.Symbol("D", positive=True)  # ||c_o - c_r||, distance to a static source
d_l = sp.Symbol("d_l", positive=True)  # d_r^l of Eq. 13
beta_s = sp.Symbol("beta_s", positive=True)
L = sp.Symbol("L", positive=True)  # chord length beta_r + r_r in Eq. 18
t = sp.Symbol("t", real=True)  # a generic angle
n_g = sp.Symbol("n_g", positive=True)  # robots required at a target
C = sp.Symbol("C", real=True)  # cos of an angle, for the polynomial forms
S = sp.Symbol("S", real=True)  # sin of that angle
Sa = sp.Symbol("S_a", real=True)  # sin(a)
P = sp.Symbol("P", positive=True)  # pi, for linear reasoning (z3 knows only its bounds)
k = sp.Symbol("k", positive=True)  # a signal law's strength
sigma = sp.Symbol("sigma", positive=True)  # the exponential law's scale
y = sp.Symbol("y", positive=True)  # a signal reading

SYMBOLS: dict[str, sp.Symbol] = {
    s.name: s
    for s in (r_r, r_s, c, d_max, beta_r, R, alpha, d_k, a, p, x, d, theta, phi, psi, delta,
              dist, d_l, beta_s, L, t, n_g, C, S, Sa, P, k, sigma, y)
}
"""Every symbol the derivations use, by name."""

CHECKER_SYMBOLS = ("r_r", "r_s", "c", "d_max", "beta_r", "R")
"""The symbols the cached formulas may contain."""

FORMULA_NAMES = ("sensor_distance", "threshold_distance", "beta_r_lower", "beta_r_upper",
                 "d_max_bound", "capacity_cos", "annulus_min", "n0")
"""The formulas the checker reads from :mod:`encapverify._formulas`, in order."""

_PI_BOUNDS = (sp.Rational(314159, 100000), sp.Rational(314160, 100000))

# The paper's printed formulas, typed from the LaTeX source, used only for comparison with
# what the derivations produce (never as a result).
_pp = sp.pi / p
_PAPER: dict[str, Any] = {
    "eq5": r_r * sp.cos(alpha) + sp.sqrt(d_k**2 - r_r**2 * sp.sin(alpha) ** 2),
    "eq6": r_r * sp.cos(_pp) + sp.sqrt(d_k**2 - r_r**2 * sp.sin(_pp) ** 2),
    "eq10_arg": d_max + sp.sqrt(r_s**2 + r_r**2 - 2 * r_r * r_s * sp.cos(_pp)),
    "eq9": (phi + a + 3 * sp.pi / 2, phi - a + sp.pi / 2),
    "eq12": (phi + a + sp.pi / 2, phi - a + 3 * sp.pi / 2),
    "gamma": (theta - (phi - a), theta - (phi + a)),
    "eq14_upper": r_r * sp.cos(delta) + sp.sqrt((d_l - r_s - d_max) ** 2 - r_r**2 * sp.sin(delta) ** 2),
    "eq16": (2 * d_max + sp.sqrt(r_s**2 + r_r**2 - 2 * r_r * r_s * sp.cos(_pp)), r_s + r_r * sp.cos(_pp)),
    "eq17": (r_s + r_r * sp.cos(_pp)) / 2 - sp.sqrt(r_s**2 + r_r**2 - 2 * r_r * r_s * sp.cos(_pp)) / 2,
    "eq18": 2 * sp.pi / sp.acos(1 - (beta_r + r_r) ** 2 / (2 * R**2)),
}


# ---------------------------------------------------------------------------------------------
# Results


@dataclass(frozen=True)
class Verification:
    """The outcome of verifying one claim: whether it holds, how it was shown, and details."""

    verified: bool
    method: str
    detail: str


@dataclass(frozen=True)
class Step:
    """One verified step of a derivation: what it says, its formula, and how it was checked."""

    text: str
    latex: str
    claim: str
    method: str
    verified: bool
    detail: str


@dataclass(frozen=True)
class Derivation:
    """An equation of the paper rebuilt from its premises, step by step.

    ``result`` maps names to the sympy expressions (or relations) the derivation produces;
    ``notes`` are remarks on the paper's text that the steps establish.
    """

    id: str
    equation: str
    title: str
    premises: tuple[str, ...]
    steps: tuple[Step, ...]
    result: Mapping[str, Any]
    notes: tuple[str, ...] = ()
    equations: tuple[int, ...] = field(default=())

    @property
    def verified(self) -> bool:
        """True when every step verified."""
        return all(s.verified for s in self.steps)

    @property
    def unverified(self) -> tuple[Step, ...]:
        """The steps that failed to verify."""
        return tuple(s for s in self.steps if not s.verified)


# ---------------------------------------------------------------------------------------------
# Verification: sympy for identities, z3 for inequalities


def verify_identity(lhs: Any, rhs: Any) -> Verification:
    """Verify ``lhs == rhs`` identically: ``expand`` then ``simplify`` of ``lhs - rhs`` to 0."""
    diff = sp.expand(sp.sympify(lhs) - sp.sympify(rhs))
    if diff == 0:
        return Verification(True, "sympy", "expand(lhs - rhs) = 0")
    simplified = sp.simplify(diff)
    if simplified == 0:
        return Verification(True, "sympy", "simplify(lhs - rhs) = 0")
    factored = sp.simplify(simplified.replace(
        lambda e: e.is_Pow and e.exp.is_Rational and e.exp.q == 2, lambda e: sp.Pow(sp.factor(e.base), e.exp)))
    if factored == 0:
        return Verification(True, "sympy", "simplify(lhs - rhs) = 0 after factoring radicands")
    return Verification(False, "sympy", f"lhs - rhs simplifies to {simplified}, not 0")


def verify_fact(holds: bool, method: str, detail: str) -> Verification:
    """Wrap a fact decided exactly by a sympy routine (for example ``is_strictly_decreasing``)."""
    return Verification(bool(holds), method, detail)


class _Unsupported(TypeError):
    """An expression outside the polynomial-with-square-roots fragment z3 is given."""


class _Z3Translation:
    """Translate sympy relations to z3 real arithmetic with fresh variables for roots.

    ``sqrt(e)`` becomes ``s`` with ``s >= 0, s*s = e`` and the side condition ``e >= 0``;
    ``1/e`` becomes ``v`` with ``v*e = 1`` and the side condition ``e != 0``. Each side
    condition must follow from the hypotheses and the definitions made before it.
    """

    def __init__(self) -> None:
        self.vars: dict[str, z3.ArithRef] = {}
        self.domain: list[z3.BoolRef] = []  # declared signs of symbols, bounds of pi
        self.defs: list[z3.BoolRef] = []  # definitions of fresh variables
        self.side: list[tuple[z3.BoolRef, int, str]] = []  # (condition, defs before it, what)
        self._cache: dict[Any, z3.ArithRef] = {}
        self._fresh = 0

    def symbol(self, name: str, sym: sp.Symbol | None = None) -> z3.ArithRef:
        if name not in self.vars:
            v = z3.Real(name)
            self.vars[name] = v
            if sym is not None and sym.is_positive:
                self.domain.append(v > 0)
            elif sym is not None and sym.is_nonnegative:
                self.domain.append(v >= 0)
            if name == "pi":
                lo, hi = _PI_BOUNDS
                self.domain += [v > z3.Q(int(lo.p), int(lo.q)), v < z3.Q(int(hi.p), int(hi.q))]
        return self.vars[name]

    def fresh(self, prefix: str) -> z3.ArithRef:
        self._fresh += 1
        return z3.Real(f"{prefix}!{self._fresh}")

    def term(self, e: Any) -> z3.ArithRef:
        e = sp.sympify(e)
        if e in self._cache:
            return self._cache[e]
        out = self._term(e)
        self._cache[e] = out
        return out

    def _term(self, e: Any) -> z3.ArithRef:
        if e.is_Symbol:
            return self.symbol(e.name, e)
        if e is sp.pi:
            return self.symbol("pi")
        if e.is_Rational:
            return z3.RealVal(f"{e.p}/{e.q}") if e.q != 1 else z3.RealVal(int(e.p))
        if e.is_Add:
            return z3.Sum([self.term(t) for t in e.args])
        if e.is_Mul:
            return z3.Product([self.term(t) for t in e.args])
        if e.is_Pow:
            base, ex = e.args
            if ex.is_Integer:
                n = int(ex)
                b = self.term(base) if n > 0 else self.reciprocal(base)
                return z3.Product([b] * abs(n)) if abs(n) > 1 else b
            if ex.is_Rational and ex.q == 2:
                root = self.sqrt(base)
                n = int(ex.p)
                b = root if n > 0 else self.reciprocal(sp.sqrt(base))
                return z3.Product([b] * abs(n)) if abs(n) > 1 else b
        raise _Unsupported(f"z3 translation does not cover {e} ({type(e).__name__})")

    def sqrt(self, base: Any) -> z3.ArithRef:
        key = ("sqrt", base)
        if key in self._cache:
            return self._cache[key]
        inner = self.term(base)
        self.side.append((inner >= 0, len(self.defs), f"radicand {base} >= 0"))
        s = self.fresh("sqrt")
        self.defs += [s >= 0, s * s == inner]
        self._cache[key] = s
        return s

    def reciprocal(self, base: Any) -> z3.ArithRef:
        key = ("inv", base)
        if key in self._cache:
            return self._cache[key]
        inner = self.term(base)
        self.side.append((inner != 0, len(self.defs), f"denominator {base} != 0"))
        v = self.fresh("inv")
        self.defs.append(v * inner == 1)
        self._cache[key] = v
        return v

    def formula(self, f: Any) -> z3.BoolRef:
        if f is sp.true or f is True:
            return z3.BoolVal(True)
        if f is sp.false or f is False:
            return z3.BoolVal(False)
        if isinstance(f, sp.And):
            return z3.And([self.formula(g) for g in f.args])
        if isinstance(f, sp.Or):
            return z3.Or([self.formula(g) for g in f.args])
        if isinstance(f, sp.Not):
            return z3.Not(self.formula(f.args[0]))
        if isinstance(f, sp.Implies):
            return z3.Implies(self.formula(f.args[0]), self.formula(f.args[1]))
        if isinstance(f, sp.Equivalent):
            parts = [self.formula(g) for g in f.args]
            return z3.And([parts[0] == q for q in parts[1:]])
        if isinstance(f, sp.core.relational.Relational):
            lhs, rhs = self.term(f.lhs), self.term(f.rhs)
            ops: dict[str, Callable[[Any, Any], z3.BoolRef]] = {
                "<": lambda u, v: u < v, "<=": lambda u, v: u <= v,
                ">": lambda u, v: u > v, ">=": lambda u, v: u >= v,
                "==": lambda u, v: u == v, "!=": lambda u, v: u != v,
            }
            return ops[f.rel_op](lhs, rhs)
        raise _Unsupported(f"z3 translation does not cover the formula {f}")


def _z3_check(assertions: Sequence[z3.BoolRef], timeout_ms: int) -> tuple[str, str]:
    solver = z3.SolverFor("QF_NRA")
    solver.set(timeout=timeout_ms)
    solver.add(*assertions)
    status = solver.check()
    if status == z3.unsat:
        return "unsat", ""
    if status == z3.sat:
        model = solver.model()
        shown = ", ".join(f"{d.name()} = {model[d]}" for d in model.decls() if "!" not in d.name())
        return "sat", shown
    return "unknown", solver.reason_unknown()


def verify_implication(hypotheses: Iterable[Any], goal: Any, *, timeout_ms: int = 10_000) -> Verification:
    """Prove ``hypotheses => goal`` over the reals with z3 (nlsat), roots as fresh variables.

    Symbols declared positive in sympy are positive here. ``pi`` is known to z3 only through
    rational bounds, so a claim that needs its exact value does not verify. Each radicand must be
    non-negative and each denominator non-zero under the hypotheses; otherwise the claim does not
    verify. The result is verified only on ``unsat`` of ``hypotheses and not goal``.
    """
    start = time.perf_counter()
    hyps = list(hypotheses)
    if goal is sp.true or goal is True:
        return Verification(True, "sympy", "the claim evaluated to True from the symbols' declared signs")
    tr = _Z3Translation()
    try:
        hs = [tr.formula(h) for h in hyps]
        g = tr.formula(goal)
    except _Unsupported as exc:
        return Verification(False, "z3", str(exc))
    for cond, n_defs, what in tr.side:
        status, info = _z3_check([*tr.domain, *hs, *tr.defs[:n_defs], z3.Not(cond)], timeout_ms)
        if status != "unsat":
            reason = f"counterexample {info}" if status == "sat" else f"z3 unknown ({info})"
            return Verification(False, "z3", f"side condition {what} not shown: {reason}")
    status, info = _z3_check([*tr.domain, *hs, *tr.defs, z3.Not(g)], timeout_ms)
    seconds = time.perf_counter() - start
    n_side = len(tr.side)
    if status == "unsat":
        extra = f"; {n_side} side condition{'s' if n_side != 1 else ''} shown" if n_side else ""
        return Verification(True, "z3", f"hypotheses and negated claim unsat ({seconds:.2f} s{extra})")
    if status == "sat":
        return Verification(False, "z3", f"refuted: counterexample {info}")
    return Verification(False, "z3", f"z3 unknown: {info}")


# ---------------------------------------------------------------------------------------------
# Step builders


def _latex_implication(hyps: Sequence[Any], goal: Any) -> str:
    body = sp.latex(goal)
    if not hyps:
        return body
    return r"\left(" + r" \;\wedge\; ".join(sp.latex(h) for h in hyps) + r"\right) \Rightarrow " + body


def _text_implication(hyps: Sequence[Any], goal: Any) -> str:
    if not hyps:
        return str(goal)
    return " and ".join(f"({h})" for h in hyps) + f"  =>  {goal}"


def _identity(text: str, lhs: Any, rhs: Any, shown: str | None = None) -> Step:
    v = verify_identity(lhs, rhs)
    claim = shown if shown is not None else f"{lhs} == {rhs}"
    return Step(text, sp.latex(sp.Eq(lhs, rhs, evaluate=False)), claim, v.method, v.verified, v.detail)


def _implication(text: str, hyps: Sequence[Any], goal: Any) -> Step:
    v = verify_implication(hyps, goal)
    return Step(text, _latex_implication(hyps, goal), _text_implication(hyps, goal), v.method,
                v.verified, v.detail)


def _fact(text: str, claim: str, latex: str, v: Verification) -> Step:
    return Step(text, latex, claim, v.method, v.verified, v.detail)


def _cos_sin(e: Any, angle: Any) -> Any:
    """Replace cos(angle), sin(angle) by the symbols C, S (with C^2 + S^2 = 1 as hypothesis)."""
    return e.subs({sp.cos(angle): C, sp.sin(angle): S})


_UNIT = sp.Eq(C**2 + S**2, 1)


# ---------------------------------------------------------------------------------------------
# The derivations


def derive_eq5() -> Derivation:
    """Eq. 5 from the triangle SRA: a quadratic in |RS| by the law of cosines. Sec. IV-A, Eq. 5."""
    steps: list[Step] = []
    # R at the origin, sensor A on the rim at (r_r, 0), S at distance x along angle alpha.
    as_sq = sp.expand((x * sp.cos(alpha) - r_r) ** 2 + (x * sp.sin(alpha)) ** 2)
    cosine_law = r_r**2 + x**2 - 2 * r_r * x * sp.cos(alpha)
    steps.append(_identity(
        "With R = (0, 0), A = (r_r, 0) and S = x (cos alpha, sin alpha), |AS|^2 is the law of "
        "cosines in triangle SRA", as_sq, cosine_law))
    quadratic = sp.expand(cosine_law - d_k**2)
    roots = sp.solve(sp.Eq(quadratic, 0), x)
    plus = [r for r in roots if verify_identity(r - r_r * sp.cos(alpha), sp.sqrt(d_k**2 - r_r**2 * sp.sin(alpha) ** 2)).verified]
    minus = [r for r in roots if r not in plus]
    ok = len(roots) == 2 and len(plus) == 1 and len(minus) == 1
    steps.append(_fact(
        "|AS| = d_k gives the quadratic x^2 - 2 r_r cos(alpha) x + r_r^2 - d_k^2 = 0; sympy.solve "
        "gives the two roots r_r cos(alpha) +- sqrt(d_k^2 - r_r^2 sin^2(alpha))",
        f"solve({quadratic} = 0, x) = {roots}",
        sp.latex(sp.Eq(quadratic, 0)) + r",\quad x \in " + sp.latex(sp.FiniteSet(*roots)),
        verify_fact(ok, "sympy", "sympy.solve returned two roots, told apart by the sign of the root term")))
    x_plus = plus[0] if plus else sp.nan
    x_minus = minus[0] if minus else sp.nan
    for name, root in (("+", x_plus), ("-", x_minus)):
        steps.append(_identity(f"The {name} root satisfies the quadratic", quadratic.subs(x, root), 0))
    steps.append(_identity("Eq. 5 as printed is the + root", _PAPER["eq5"], x_plus))
    minus_cs = _cos_sin(x_minus, alpha)
    real = d_k**2 - r_r**2 * S**2 >= 0
    steps.append(_implication(
        "The dropped - root is positive exactly when d_k < r_r (|alpha| <= pi/2, root real)",
        [_UNIT, C >= 0, real], sp.Equivalent(minus_cs > 0, d_k < r_r)))
    steps.append(_implication(
        "and non-negative exactly when d_k <= r_r (zero at d_k = r_r: S coincides with R)",
        [_UNIT, C >= 0, real], sp.Equivalent(minus_cs >= 0, d_k <= r_r)))
    notes = (
        "Eq. 5 keeps only the + root of the quadratic in |RS|. When d_k < r_r the - root "
        "r_r cos(SRA) - sqrt(d_k^2 - r_r^2 sin^2(SRA)) is positive too: the ray from R meets the "
        "circle of radius d_k around the sensor twice, and the virtual source may be the nearer "
        "point, closer to R than Eq. 5 says. Lemma V.1's minimality needs d_k >= r_r; at the "
        "Eq. 10 threshold this holds whenever r_s^safe >= 2 r_r (see Eq. 10).",
    )
    return Derivation(
        "eq5", "Eq. 5", "Distance to the virtual source from the triangle SRA",
        ("R: robot centre; A: sensor k on the rim, |RA| = r_r; S: the virtual source, |AS| = d_k "
         "(Asm. 3); alpha = angle SRA (Sec. IV-A)",),
        tuple(steps), {"virtual_source": x_plus, "dropped_root": x_minus}, notes, (5,))


def derive_eq6(virtual_source: Any | None = None) -> Derivation:
    """Eq. 6 from Eq. 5: |RS| decreases in |alpha|, so the closest source is at alpha = +-a. Eq. 6."""
    rs = derive_eq5().result["virtual_source"] if virtual_source is None else virtual_source
    steps: list[Step] = []
    steps.append(_identity("|RS|(alpha) is even in alpha", rs.subs(alpha, -alpha), rs))
    drs = sp.diff(rs, alpha)
    root = sp.sqrt(d_k**2 - r_r**2 * sp.sin(alpha) ** 2)
    factored = -r_r * sp.sin(alpha) * (1 + r_r * sp.cos(alpha) / root)
    steps.append(_identity("Its derivative factors as -r_r sin(alpha) (1 + r_r cos(alpha) / sqrt(d_k^2 - r_r^2 sin^2(alpha)))", drs, factored))
    drs_cs = _cos_sin(drs, alpha)
    steps.append(_fact(
        "sin is strictly increasing on (0, pi/2), and continuous, so sin(alpha) < sin(a) for 0 <= alpha < a <= pi/2",
        "is_strictly_increasing(sin, (0, pi/2))", r"\sin \nearrow \text{ on } (0, \pi/2)",
        verify_fact(bool(sp.is_strictly_increasing(sp.sin(t), sp.Interval.open(0, sp.pi / 2), t)), "sympy",
                    "sympy.is_strictly_increasing on the open interval")))
    steps.append(_implication(
        "Domain: the root is real on [0, a] iff d_k >= r_r sin(a) (the radicand is smallest at alpha = a)",
        [0 <= Sa, Sa <= 1], sp.Equivalent(d_k**2 - r_r**2 * Sa**2 >= 0, d_k >= r_r * Sa)))
    steps.append(_implication(
        "With a <= pi/2 and d_k >= r_r sin(a): the derivative is negative on 0 < alpha < a",
        [_UNIT, S > 0, C >= 0, S < Sa, Sa <= 1, d_k >= r_r * Sa], drs_cs < 0))
    steps.append(_implication(
        "With d_k > r_r the derivative is negative on all of 0 < alpha < pi, whatever the gap",
        [_UNIT, S > 0, d_k > r_r], drs_cs < 0))
    at_a = rs.subs(alpha, a)
    closest = at_a.subs(sp.sin(a) ** 2, 1 - sp.cos(a) ** 2).subs(sp.cos(a), c)
    steps.append(_identity("So the minimum over |alpha| <= a is at alpha = +-a; with c = cos(a), sin^2(a) = 1 - c^2",
                           at_a, closest.subs(c, sp.cos(a))))
    steps.append(_identity("At a = pi/p it is Eq. 6 as printed", at_a.subs(a, _pp), _PAPER["eq6"]))
    notes = (
        "Eq. 6 needs the root real at alpha = pi/p: d_k >= r_r sin(pi/p). For d_k >= r_r it is "
        "always real, and the monotonicity holds for any gap, including asymmetric placements "
        "whose half gap exceeds pi/2.",
        "Asymmetric placement: a is half the larger of the two gaps next to sensor k; the checker "
        "uses half the largest gap of the robot, c = cos(a).",
    )
    return Derivation(
        "eq6", "Eq. 6", "The closest virtual source",
        ("Eq. 5: |RS| = r_r cos(alpha) + sqrt(d_k^2 - r_r^2 sin^2(alpha))",
         "Sensor k reads the strongest signal, so |alpha| <= a = pi/p (Sec. IV-A)"),
        tuple(steps), {"closest_source": closest, "derivative": drs}, notes, (6,))


def derive_eq10(closest_source: Any | None = None) -> Derivation:
    """Eq. 10 from Eq. 6: the sensor distance at d_s = r_s^safe and the threshold I_s^safe. Eq. 10."""
    ds = derive_eq6().result["closest_source"] if closest_source is None else closest_source
    steps: list[Step] = []
    domain = [c >= -1, c <= 1, d_k**2 - r_r**2 * (1 - c**2) >= 0]
    steps.append(_implication(
        "Setting d_s = r_s in Eq. 6 forces r_s >= r_r c (the root is non-negative)",
        [*domain, sp.Eq(ds, r_s)], r_s >= r_r * c))
    root = ds - r_r * c
    squared = sp.Eq(sp.expand(root**2), sp.expand((r_s - r_r * c) ** 2))
    sols = [s for s in sp.solve(squared, d_k) if s.is_positive is not False]
    ok = len(sols) == 1
    sensor = sols[0] if ok else sp.nan
    steps.append(_fact(
        "Isolating the root and squaring gives d_k^2 = r_s^2 + r_r^2 - 2 r_r r_s c; sympy.solve keeps the positive d_k",
        f"solve({squared}, d_k) = {sols}", sp.latex(squared),
        verify_fact(ok, "sympy", "sympy.solve for positive d_k returned one root")))
    steps.append(_implication(
        "Given r_s >= r_r c the squaring is an equivalence: d_s = r_s iff d_k is that root",
        [*domain, r_s >= r_r * c], sp.Equivalent(sp.Eq(ds, r_s), sp.Eq(d_k, sensor))))
    steps.append(_identity("The radicand is a sum of squares: (r_s - r_r c)^2 + r_r^2 (1 - c^2)",
                           sensor**2, (r_s - r_r * c) ** 2 + r_r**2 * (1 - c**2)))
    steps.append(_implication("r_s^safe >= 2 r_r (model.geometry) gives r_s >= r_r c", [r_s >= 2 * r_r, c <= 1], r_s >= r_r * c))
    steps.append(_implication(
        "and d_k >= r_r at the threshold, so Eq. 5's dropped root plays no part (Eq. 5 note)",
        [r_s >= 2 * r_r, c >= -1, c <= 1], sensor >= r_r))
    dsd = sp.diff(ds, d_k)
    steps.append(_implication("d_s (Eq. 6) is strictly increasing in d_k", [c >= -1, c <= 1, d_k**2 - r_r**2 * (1 - c**2) > 0], dsd > 0))
    threshold = d_max + sensor
    after = sp.Symbol("d_after", positive=True)
    steps.append(_implication(
        "Threshold I_s^safe = B_s(d_max + d_k): a reading below it (d_k > d_max + d_k^*, Asm. 3) "
        "keeps every virtual source at sensor distance d_after >= d_k - d_max (after a step) farther than r_s from the centre",
        [c >= -1, c <= 1, r_s >= r_r * c, after + d_max > threshold], ds.subs(d_k, after) > r_s))
    steps.append(_identity("The argument of B_s is Eq. 10 as printed (c = cos(pi/p))", threshold.subs(c, sp.cos(_pp)), _PAPER["eq10_arg"]))
    notes = (
        "Squaring r_s - r_r c = sqrt(d_k^2 - r_r^2 sin^2(pi/p)) is valid only when r_s^safe >= r_r "
        "cos(pi/p); the paper does not say so. It holds under r_s^safe >= 2 r_r.",
    )
    return Derivation(
        "eq10", "Eq. 10", "Sensor distance and threshold at the safe distance",
        ("Eq. 6 with d_s = r_s^safe (Sec. IV-C)",
         "The robot may move d_max before the next reading: add d_max to d_k (Sec. IV-C)"),
        tuple(steps), {"sensor_distance": sensor, "threshold_distance": threshold}, notes, (10,))


def derive_eq9_eq12() -> Derivation:
    """Eqs. 9 and 12 from Eqs. 8 and 11: headings with cos(gamma) >= 0 (<= 0) for every source direction. Eqs. 8-12."""
    steps: list[Step] = []
    lyap = sp.expand((dist * sp.cos(psi) - d * sp.cos(theta)) ** 2 + (dist * sp.sin(psi) - d * sp.sin(theta)) ** 2 - dist**2)
    steps.append(_identity(
        "Eq. 8 (and 11): with c_g - c_r = D (cos psi, sin psi) and u = d (cos theta, sin theta), "
        "V_{T+1} - V_T = d^2 - 2 d D cos(gamma), gamma = theta - psi",
        lyap, d**2 - 2 * d * dist * sp.cos(theta - psi)))
    eq8 = d**2 - 2 * d * dist * C <= 0
    steps.append(_implication("For d > 0, Eq. 8 requires cos(gamma) > 0 and then reads d <= 2 D cos(gamma) (DistAttractTarget)",
                              [d > 0], sp.Equivalent(eq8, sp.And(C > 0, d <= 2 * dist * C))))
    steps.append(_implication("If cos(gamma) <= 0, Eq. 11 holds for every d >= 0",
                              [C <= 0, d >= 0], d**2 - 2 * d * dist * C >= 0))
    pi = sp.pi
    lo_g, hi_g = theta - phi - a, theta - phi + a
    steps.append(_identity("As psi ranges over [phi - a, phi + a], gamma = theta - psi ranges over [theta - phi - a, theta - phi + a]; "
                           "the paper's [theta - (phi - a), theta - (phi + a)] lists the upper end first (it exceeds the lower by 2a)",
                           _PAPER["gamma"][0] - _PAPER["gamma"][1], 2 * a,
                           shown="(theta - (phi - a)) - (theta - (phi + a)) == 2*a"))
    result: dict[str, Any] = {}
    for label, (cos_lo, cos_hi), sign, paper, eq in (
        ("att", (-pi / 2, pi / 2), ">=", _PAPER["eq9"], 9),
        ("avo", (pi / 2, 3 * pi / 2), "<=", _PAPER["eq12"], 12),
    ):
        solved = sp.reduce_inequalities([lo_g >= cos_lo, hi_g <= cos_hi], theta)
        bounds = _interval_of(solved, theta)
        ok = bounds is not None
        lo, hi = bounds if bounds is not None else (sp.nan, sp.nan)
        steps.append(_fact(
            f"Eq. {eq}: cos(gamma) {sign} 0 on the whole gamma range when it lies in [{cos_lo}, {cos_hi}]: "
            f"sympy.reduce_inequalities gives theta in [{lo}, {hi}]",
            f"reduce_inequalities([{lo_g} >= {cos_lo}, {hi_g} <= {cos_hi}], theta) = {solved}", sp.latex(solved),
            verify_fact(ok, "sympy", "sympy.reduce_inequalities: a closed interval in theta")))
        forbidden = sp.cos(t) < 0 if sign == ">=" else sp.cos(t) > 0
        steps.append(_fact(
            f"cos {sign} 0 on [{cos_lo}, {cos_hi}]", f"solveset({forbidden}, t, [{cos_lo}, {cos_hi}]) = EmptySet",
            sp.latex(forbidden) + r" \text{ nowhere on } " + sp.latex(sp.Interval(cos_lo, cos_hi)),
            verify_fact(sp.solveset(forbidden, t, sp.Interval(cos_lo, cos_hi)) == sp.EmptySet, "sympy", "sympy.solveset is empty")))
        lo_z, hi_z = lo.subs(pi, P), hi.subs(pi, P)
        steps.append(_implication(
            f"Every heading in [{lo}, {hi}] and every source direction give gamma in [{cos_lo}, {cos_hi}]",
            [lo_z <= theta, theta <= hi_z, phi - a <= psi, psi <= phi + a],
            sp.And(theta - psi >= cos_lo.subs(pi, P), theta - psi <= cos_hi.subs(pi, P))))
        # Maximality: outside the interval (one period around it), an end of the source range
        # gives cos(gamma) of the wrong strict sign.
        off = theta - phi
        if label == "att":
            period = [off >= -P, off <= P]
            beyond_hi = sp.And(off + a > P / 2, off + a < 3 * P / 2)  # psi = phi - a
            below_lo = sp.And(off - a < -P / 2, off - a > -3 * P / 2)  # psi = phi + a
            wrong = [(sp.Interval.open(pi / 2, 3 * pi / 2), sp.cos(t) >= 0), (sp.Interval.open(-3 * pi / 2, -pi / 2), sp.cos(t) >= 0)]
        else:
            period = [off >= 0, off <= 2 * P]
            beyond_hi = sp.And(off + a > 3 * P / 2, off + a < 5 * P / 2)
            below_lo = sp.And(off - a > -P / 2, off - a < P / 2)
            wrong = [(sp.Interval.open(3 * pi / 2, 5 * pi / 2), sp.cos(t) <= 0), (sp.Interval.open(-pi / 2, pi / 2), sp.cos(t) <= 0)]
        steps.append(_implication(
            "No heading outside it works (a < pi/2): past the upper end, psi = phi - a puts gamma where cos has the wrong strict sign",
            [*period, a < P / 2, theta > hi_z], beyond_hi))
        steps.append(_implication(
            "and below the lower end, psi = phi + a does",
            [*period, a < P / 2, theta < lo_z], below_lo))
        empty = all(sp.solveset(cond, t, iv) == sp.EmptySet for iv, cond in wrong)
        steps.append(_fact(
            "cos has that strict sign on those open intervals",
            "; ".join(f"solveset({cond}, t, {iv}) = EmptySet" for iv, cond in wrong),
            r" \text{ and } ".join(sp.latex(cond) + r" \text{ nowhere on } " + sp.latex(iv) for iv, cond in wrong),
            verify_fact(empty, "sympy", "sympy.solveset is empty on each interval")))
        k_lo = sp.simplify((lo - paper[0]) / (2 * pi))
        k_hi = sp.simplify((hi - paper[1]) / (2 * pi))
        steps.append(_fact(
            f"Eq. {eq} as printed, [{paper[0]}, {paper[1]}], has the same ends modulo 2 pi "
            f"(differences {k_lo} and {k_hi} turns)",
            f"({lo} - ({paper[0]}))/(2 pi) = {k_lo}, ({hi} - ({paper[1]}))/(2 pi) = {k_hi}",
            sp.latex(sp.Tuple(lo, hi)) + r" \equiv " + sp.latex(sp.Tuple(*paper)) + r" \pmod{2\pi}",
            verify_fact(bool(k_lo.is_integer and k_hi.is_integer), "sympy", "simplify((derived - printed)/(2 pi)) is an integer")))
        nonempty = sp.solve(lo <= hi, a)
        steps.append(_fact(
            f"Eq. {eq} is non-empty iff a <= pi/2", f"solve({lo} <= {hi}, a) = {nonempty}", sp.latex(nonempty),
            verify_fact(nonempty == (a <= pi / 2), "sympy", f"sympy.solve gives {nonempty}")))
        result[f"theta_{label}_lower"] = lo
        result[f"theta_{label}_upper"] = hi
    notes = (
        "The paper writes the range of gamma as [theta - (phi^k - pi/p), theta - (phi^k + pi/p)], upper end first.",
        "Eq. 9 is printed as [phi^k + pi/p + 3 pi/2, phi^k - pi/p + pi/2]: an arc read counter-clockwise "
        "from phi^k + pi/p - pi/2 (the same angle modulo 2 pi); as a real interval its ends are reversed.",
        "Eqs. 9 and 12 are non-empty only when pi/p <= pi/2 (p >= 2; asymmetric: each half gap at most 90 degrees), "
        "and a single heading when pi/p = pi/2.",
    )
    return Derivation(
        "eq9_eq12", "Eqs. 9, 12", "Heading ranges for attraction and static-obstacle avoidance",
        ("Eq. 1 (turn then move), V = ||c_g - c_r||^2 (Sec. IV-B)",
         "The source lies in [phi^k - a, phi^k + a] seen from the robot, a = pi/p (Sec. IV-A)"),
        tuple(steps), result, notes, (8, 9, 11, 12))


def _interval_of(solved: Any, var: sp.Symbol) -> tuple[Any, Any] | None:
    """The ends of ``lo <= var <= hi`` as reduce_inequalities returns it, or None."""
    if not isinstance(solved, sp.And):
        return None
    lo = hi = None
    for rel in solved.args:
        if not isinstance(rel, sp.core.relational.Relational) or rel.rel_op not in ("<=", ">="):
            return None
        if rel.lhs == var:
            side, bound = rel.rel_op, rel.rhs
        elif rel.rhs == var:
            side, bound = ("<=" if rel.rel_op == ">=" else ">="), rel.lhs
        else:
            return None
        if side == ">=":
            lo = bound
        else:
            hi = bound
    return (lo, hi) if lo is not None and hi is not None else None


def derive_eq14() -> Derivation:
    """Eq. 14 from Eq. 13: the steps d that keep r_r^safe + d_max from the virtual source. Eqs. 13-14."""
    steps: list[Step] = []
    phil = sp.Symbol("phi_l", real=True)
    moved = sp.expand((r_r * sp.cos(phil) - d * sp.cos(theta)) ** 2 + (r_r * sp.sin(phil) - d * sp.sin(theta)) ** 2)
    q = d**2 + r_r**2 - 2 * d * r_r * sp.cos(delta)
    steps.append(_identity(
        "Triangle c_{r,T} A c_{r,T+1}: sensor l at r_r (cos phi^l, sin phi^l), new centre at d (cos theta, sin theta)",
        moved, q.subs(delta, phil - theta)))
    m = d_l - r_s - d_max
    q_cs = _cos_sin(q, delta)
    eq13 = d_l - sp.sqrt(q_cs) >= r_s + d_max
    steps.append(_implication("Eq. 13 requires d_l >= r_r^safe + d_max (the root is non-negative)", [_UNIT], sp.Implies(eq13, m >= 0)))
    steps.append(_implication("Given that, squaring is an equivalence: Eq. 13 iff q(d) <= (d_l - r_r^safe - d_max)^2",
                              [_UNIT, m >= 0], sp.Equivalent(eq13, q_cs <= m**2)))
    roots = sp.solve(sp.Eq(q, m**2), d)
    disc = m**2 - r_r**2 * sp.sin(delta) ** 2
    up = [r for r in roots if verify_identity(r, r_r * sp.cos(delta) + sp.sqrt(disc)).verified]
    low = [r for r in roots if verify_identity(r, r_r * sp.cos(delta) - sp.sqrt(disc)).verified]
    ok = len(roots) == 2 and len(up) == 1 and len(low) == 1
    upper = up[0] if up else sp.nan
    lower = low[0] if low else sp.nan
    steps.append(_fact(
        "q(d) = m^2 has the roots r_r cos(delta) +- sqrt(D), D = (d_l - r_r^safe - d_max)^2 - r_r^2 sin^2(delta)",
        f"solve({q} = {m**2}, d) = {roots}", sp.latex(sp.Eq(q, m**2)) + r",\quad d \in " + sp.latex(sp.FiniteSet(*roots)),
        verify_fact(ok, "sympy", "sympy.solve gave two roots, each matched to r_r cos(delta) +- sqrt(D) by simplification")))
    steps.append(_identity("q(d) - m^2 = (d - lower)(d - upper)", sp.expand(q - m**2), (d - lower) * (d - upper)))
    D_cs = _cos_sin(disc, delta)
    lo_cs, up_cs = _cos_sin(lower, delta), _cos_sin(upper, delta)
    steps.append(_implication("If D >= 0, the solution set of q(d) <= m^2 is [lower, upper]",
                              [_UNIT, m >= 0, D_cs >= 0], sp.Equivalent(q_cs <= m**2, sp.And(lo_cs <= d, d <= up_cs))))
    steps.append(_implication("If D < 0, no step satisfies Eq. 13", [_UNIT, m >= 0, D_cs < 0], q_cs > m**2))
    steps.append(_implication("D >= 0 whenever d_l - r_r^safe - d_max >= r_r", [_UNIT, m >= r_r], D_cs >= 0))
    steps.append(_identity("The upper root is Eq. 14's bound as printed (delta = phi^l - theta)", upper, _PAPER["eq14_upper"]))
    steps.append(_implication(
        "The lower root is positive exactly when d_l - r_r^safe - d_max < r_r and cos(delta) > 0: then small d violate Eq. 13",
        [_UNIT, m >= 0, D_cs >= 0], sp.Equivalent(lo_cs > 0, sp.And(m < r_r, C > 0))))
    steps.append(_implication("At d = 0 the distance in Eq. 13 is r_r, so d = 0 satisfies Eq. 13 iff d_l - r_r^safe - d_max >= r_r",
                              [_UNIT], sp.Equivalent(eq13.subs(d, 0), m >= r_r)))
    notes = (
        "Eq. 14 states 0 <= d <= r_r cos(phi^l - theta) + sqrt(D). Solving Eq. 13 exactly gives "
        "max(0, r_r cos(phi^l - theta) - sqrt(D)) <= d <= r_r cos(phi^l - theta) + sqrt(D), with "
        "d_r^l >= r_r^safe + d_max and D >= 0. When d_r^l - r_r^safe - d_max < r_r and cos(phi^l - theta) > 0 "
        "the lower root is positive, and the steps below it, d = 0 included, violate Eq. 13: an imprecision of Eq. 14.",
        "When D < 0 (possible only if d_r^l - r_r^safe - d_max < r_r) no step in direction theta satisfies Eq. 13.",
    )
    return Derivation(
        "eq14", "Eq. 14", "Safe step length among moving robots",
        ("Eq. 13: d_r^l - sqrt(d^2 + r_r^2 - 2 d r_r cos(phi^l - theta)) >= r_r^safe + d_max (Sec. IV-C)",
         "r_s stands for r_r^safe; delta = phi^l - theta"),
        tuple(steps), {"step_lower": lower, "step_upper": upper}, notes, (13, 14))


def _law_inverses() -> list[tuple[str, Any, Any]]:
    """The built-in signal laws B(x) on (0, beta) and their inverses solved by sympy. Asm. 3."""
    xx = sp.Symbol("x", positive=True)
    laws = [
        ("inverse_square", k * (1 / xx**2 - 1 / beta_s**2)),
        ("linear", k * (1 - xx / beta_s)),
        ("exponential", k * (sp.exp(-xx / sigma) - sp.exp(-beta_s / sigma))),
    ]
    out = []
    for name, law in laws:
        inverses = [s for s in sp.solve(sp.Eq(law, y), xx) if s.is_negative is not True]
        out.append((name, law, inverses))
    return out


def derive_eq16(sensor_distance: Any | None = None) -> Derivation:
    """Eq. 16 from Eqs. 15 and 10: B_r^-1(I_r^safe) = d_max + d_k under Asm. 3. Lemma V.3 (2), Eqs. 15-16."""
    sensor = derive_eq10().result["sensor_distance"] if sensor_distance is None else sensor_distance
    steps: list[Step] = []
    xx = sp.Symbol("x", positive=True)
    for name, law, inverses in _law_inverses():
        ok = len(inverses) == 1 and verify_identity(inverses[0].subs(y, law), xx).verified
        shown = inverses[0] if inverses else "none"
        steps.append(_fact(
            f"Asm. 3 for the {name} law: sympy.solve inverts B, and B^-1(B(x)) = x on (0, beta)",
            f"B^-1(y) = {shown}", r"B^{-1}(y) = " + (sp.latex(inverses[0]) if inverses else r"\varnothing"),
            verify_fact(ok, "sympy", "one inverse; simplify(B^-1(B(x)) - x) = 0")))
    B = sp.Function("B_r")
    Binv = sp.Function("B_r^{-1}")
    threshold = d_max + sensor
    eq15_lhs = Binv(B(threshold)) + d_max
    rewritten = eq15_lhs.replace(lambda e: isinstance(e, Binv) and isinstance(e.args[0], B), lambda e: e.args[0].args[0])
    lower = rewritten
    upper = r_s + r_r * c
    steps.append(_identity("Eq. 15 with I_r^safe = B_r(d_max + d_k) (Eq. 10) and B_r^-1(B_r(x)) = x is Eq. 16 as printed (c = cos(pi/p))",
                           (lower - upper).subs(c, sp.cos(_pp)), _PAPER["eq16"][0] - _PAPER["eq16"][1]))
    steps.append(_implication("The substitution needs d_max + d_k < beta_r, which the lower bound of V.3 (2) itself implies",
                              [c >= -1, c <= 1, lower < beta_r], threshold < beta_r))
    steps.append(_implication(
        "The upper bound of V.3 (2) is safe: the sensor nearest the far side of a robot r_r^safe away is at "
        "distance sqrt(r_s^2 + r_r^2 + 2 r_r r_s c) >= r_s + r_r c from its centre",
        [c >= -1, c <= 1], sp.sqrt(r_s**2 + r_r**2 + 2 * r_r * r_s * c) >= upper))
    notes = (
        "The substitution B_r^-1(B_r(x)) = x holds only while x = d_max + d_k < beta_r (Asm. 3; B_r is 0 beyond beta_r).",
        "beta_r < r_r^safe + r_r cos(pi/p) bounds the projection of the far sensor on the line of centres; the exact "
        "distance sqrt((r_r^safe)^2 + r_r^2 + 2 r_r r_r^safe cos(pi/p)) is larger, so the paper's bound is sufficient.",
    )
    return Derivation(
        "eq16", "Eq. 16", "The bound on beta_r with Eq. 10 substituted",
        ("Eq. 15: B_r^-1(I_r^safe) + d_max < r_r^safe + r_r cos(pi/p) (Lemma V.3 (2))",
         "Eq. 10: I_r^safe = B_r(d_max + d_k), d_k = sqrt(r_s^2 + r_r^2 - 2 r_r r_s c), r_s = r_r^safe",
         "Asm. 3: B_r strictly decreasing, so invertible on (0, beta_r)"),
        tuple(steps), {"beta_r_lower": lower, "beta_r_upper": upper, "eq16": sp.StrictLessThan(lower, upper)}, notes, (15, 16))


def derive_eq17(eq16: Any | None = None) -> Derivation:
    """Eq. 17 from Eq. 16: the step bound, and when it is positive. Lemma V.3 (3)-(4), Eq. 17."""
    rel = derive_eq16().result["eq16"] if eq16 is None else eq16
    steps: list[Step] = []
    solved = sp.solve(rel, d_max)
    bound = solved.rhs if isinstance(solved, sp.StrictLessThan) and solved.lhs == d_max else sp.nan
    steps.append(_fact("Eq. 16 is linear in d_max with coefficient 2 > 0: sympy.solve isolates it",
                       f"solve({rel}, d_max) = {solved}", sp.latex(solved),
                       verify_fact(bound is not sp.nan, "sympy", "sympy.solve: d_max < bound")))
    steps.append(_implication("Eq. 16 iff d_max < bound", [c >= -1, c <= 1], sp.Equivalent(rel, d_max < bound)))
    steps.append(_identity("The bound is Eq. 17 as printed (c = cos(pi/p))", bound.subs(c, sp.cos(_pp)), _PAPER["eq17"]))
    sensor = sp.sqrt(r_s**2 + r_r**2 - 2 * r_r * r_s * c)
    gap = sp.expand((r_s + r_r * c) ** 2 - sensor**2)
    steps.append(_identity("Positivity: with r_s + r_r c > 0, bound > 0 iff (r_s + r_r c)^2 - d_k^2 = r_r (r_r c^2 + 4 r_s c - r_r) > 0",
                           gap, r_r * (r_r * c**2 + 4 * r_s * c - r_r)))
    c_roots = sp.solve(r_r * c**2 + 4 * r_s * c - r_r, c)
    pos = [r for r in c_roots if verify_implication([], r > 0).verified]
    below = [r for r in c_roots if verify_implication([], r < -1).verified]
    c_star = sp.radsimp(pos[0]) if len(pos) == 1 else sp.nan
    rationalised = r_r / (2 * r_s + sp.sqrt(4 * r_s**2 + r_r**2))
    steps.append(_fact("Its roots in c: one positive, c^*, and one below -1",
                       f"solve(r_r c^2 + 4 r_s c - r_r, c) = {c_roots}", r"c \in " + sp.latex(sp.FiniteSet(*c_roots)),
                       verify_fact(len(c_roots) == 2 and len(pos) == 1 and len(below) == 1, "z3",
                                   "one root shown positive and the other below -1 by z3")))
    steps.append(_identity("c^* = r_r / (2 r_s + sqrt(4 r_s^2 + r_r^2))", c_star, rationalised))
    steps.append(_implication("So, for |c| <= 1 and r_s + r_r c > 0, the bound is positive iff c > c^*",
                              [c >= -1, c <= 1, r_s + r_r * c > 0], sp.Equivalent(bound > 0, c > rationalised)))
    steps.append(_implication("Under r_r^safe >= 2 r_r, c^* <= 1/(4 + sqrt(17)) (about 0.123)",
                              [r_s >= 2 * r_r], rationalised <= 1 / (4 + sp.sqrt(17))))
    at_p2 = bound.subs(c, sp.cos(sp.pi / 2))
    steps.append(_implication("p = 2 (c = cos(pi/2) = 0): the bound (r_s - sqrt(r_s^2 + r_r^2))/2 is negative for every r_s",
                              [], at_p2 < 0))
    steps.append(_identity("p = 1 (c = -1): the bound is -r_r", bound.subs(c, sp.cos(sp.pi)), -r_r))
    steps.append(_fact("cos is strictly decreasing on (0, pi) (continuous on [0, pi]), so p >= 3 gives c = cos(pi/p) >= cos(pi/3) = 1/2",
                       "is_strictly_decreasing(cos, (0, pi)) and cos(pi/3) = 1/2", r"\cos(\pi/3) = 1/2",
                       verify_fact(bool(sp.is_strictly_decreasing(sp.cos(t), sp.Interval.open(0, sp.pi), t)) and sp.cos(sp.pi / 3) == sp.Rational(1, 2),
                                   "sympy", "sympy.is_strictly_decreasing; cos(pi/3) evaluates to 1/2")))
    steps.append(_implication("p >= 3 (c >= 1/2) and r_r^safe >= 2 r_r: the bound is positive", [c >= sp.Rational(1, 2), c <= 1, r_s >= 2 * r_r], bound > 0))
    e = sp.Symbol("e", nonnegative=True)
    steps.append(_identity("As p grows (c -> 1) the bound tends to r_r when r_s >= r_r (r_s = r_r + e)",
                           bound.subs(c, 1).subs(r_s, r_r + e), r_r))
    notes = (
        "p >= 3 is necessary: at p = 2 the bound is (r_r^safe - sqrt((r_r^safe)^2 + r_r^2))/2 < 0 for every r_r^safe, "
        "and at p = 1 it is -r_r. With r_r^safe >= 2 r_r it is also sufficient (c >= 1/2 > c^*).",
        "In general the bound is positive iff cos(pi/p) > r_r / (2 r_r^safe + sqrt(4 (r_r^safe)^2 + r_r^2)) (given "
        "r_r^safe + r_r cos(pi/p) > 0); for r_r^safe well below 2 r_r, p = 3 need not suffice.",
        "As p grows the bound tends to r_r (for r_r^safe >= r_r), as the paper says.",
    )
    return Derivation(
        "eq17", "Eq. 17", "The step bound d_max",
        ("Eq. 16: 2 d_max + sqrt(r_s^2 + r_r^2 - 2 r_r r_s c) < r_s + r_r c, r_s = r_r^safe",),
        tuple(steps), {"d_max_bound": bound, "positivity_threshold": rationalised}, notes, (17,))


def derive_eq18() -> Derivation:
    """Eq. 18: the chord argument for n_0 and the acos-free form the checker decides. Lemma V.5 (1), Eq. 18."""
    steps: list[Step] = []
    chord = sp.expand((R - R * sp.cos(t)) ** 2 + (R * sp.sin(t)) ** 2)
    steps.append(_identity("Two robots on the circle of radius R at angle t apart: chord^2 = 2 R^2 (1 - cos t)", chord, 2 * R**2 * (1 - sp.cos(t))))
    sols = sp.solve(sp.Eq(L**2, 2 * R**2 * (1 - C)), C)
    ok = len(sols) == 1 and verify_identity(2 * R**2 * (1 - sols[0]), L**2).verified
    arg = sols[0] if ok else sp.nan
    steps.append(_fact("Chord L = beta_r + r_r: sympy.solve gives cos t = 1 - L^2/(2 R^2)", f"solve(L^2 = 2 R^2 (1 - C), C) = {sols}",
                       sp.latex(sp.Eq(C, arg)), verify_fact(ok, "sympy", "one solution; it satisfies the chord equation")))
    steps.append(_implication("acos is defined iff 1 - L^2/(2R^2) >= -1 iff L <= 2R", [], sp.Equivalent(arg >= -1, L <= 2 * R)))
    steps.append(_implication("and the argument is always below 1, so the angle is in (0, pi]", [], sp.Lt(arg, 1, evaluate=False)))
    steps.append(_implication("Beyond, L > 2R: two points of the circle are at most 2R apart, so a second robot never fits",
                              [C >= -1, C <= 1, L > 2 * R], 2 * R**2 * (1 - C) < L**2))
    cap = arg.subs(L, beta_r + r_r)
    n0 = 2 * sp.pi / sp.acos(cap)
    steps.append(_identity("n_0 = 2 pi / acos(1 - (beta_r + r_r)^2 / (2 R^2)) is Eq. 18 as printed", n0, _PAPER["eq18"]))
    steps.append(_implication("With the angle t > 0: n_g <= 2 pi / t iff t <= 2 pi / n_g",
                              [t > 0], sp.Equivalent(n_g <= 2 * P / t, t <= 2 * P / n_g)))
    steps.append(_fact("cos is strictly decreasing on (0, pi) and acos on (-1, 1) (both continuous on the closed intervals); "
                       "for n_g >= 2, 2 pi / n_g is in (0, pi], so t <= 2 pi / n_g iff cos t >= cos(2 pi / n_g): "
                       "n_g <= n_0 iff 1 - L^2/(2R^2) >= cos(2 pi / n_g)",
                       "is_strictly_decreasing(cos, (0, pi)) and is_strictly_decreasing(acos, (-1, 1))",
                       r"n_g \le n_0 \iff 1 - \frac{L^2}{2R^2} \ge \cos\frac{2\pi}{n_g}",
                       verify_fact(bool(sp.is_strictly_decreasing(sp.cos(t), sp.Interval.open(0, sp.pi), t))
                                   and bool(sp.is_strictly_decreasing(sp.acos(t), sp.Interval.open(-1, 1), t)),
                                   "sympy", "sympy.is_strictly_decreasing on both")))
    steps.append(_implication("n_g = 1 <= n_0 always: t <= pi gives n_0 >= 2", [t > 0, t <= P], 2 * P / t >= 2))
    annulus = r_s + 2 * d_max
    notes = (
        "Eq. 18 is undefined when beta_r + r_r > 2 r_g^encap (acos of a number below -1): then only one robot fits "
        "on the circle, so n_g = 1 holds and n_g >= 2 is violated.",
        "Lemma V.5 (2), r_g^encap >= r_g^safe + 2 d_max, is a premise of the paper and is not derived here.",
    )
    return Derivation(
        "eq18", "Eq. 18", "Capacity of the annulus",
        ("Robots in the annulus are at least beta_r + r_r apart (Lemma V.5 proof); the bound places them on the outer circle, radius R = r_g^encap",
         "Lemma V.5 (2): r_g^encap >= r_g^safe + 2 d_max (premise), r_s = r_g^safe"),
        tuple(steps), {"capacity_cos": cap, "n0": n0, "annulus_min": annulus}, notes, (18,))


def derive_v2_influence() -> Derivation:
    """Lemma V.2 (1) under Asm. 3: beta_s >= B_s^-1(I_s^safe) iff d_max + d_k < beta_s. Lemma V.2 (1), Eq. 10."""
    steps: list[Step] = []
    start = time.perf_counter()
    B = z3.Function("B", z3.RealSort(), z3.RealSort())
    u, v, yy, xx, beta = z3.Reals("u v y x beta")
    axioms = [
        beta > 0,
        z3.ForAll([u, v], z3.Implies(z3.And(0 < u, u < v, v < beta), B(u) > B(v))),
        z3.ForAll([u], z3.Implies(z3.And(0 < u, u < beta), B(u) > 0)),
        z3.ForAll([u], z3.Implies(u >= beta, B(u) == 0)),
    ]
    inverse_exists = z3.Exists([yy], z3.And(0 < yy, yy < beta, B(yy) == B(xx)))
    claims = [
        ("Asm. 3 (B_s > 0 and strictly decreasing on (0, beta_s), 0 beyond): I = B_s(x) has a preimage in "
         "(0, beta_s) iff x < beta_s", z3.Implies(xx > 0, inverse_exists == (xx < beta))),
        ("and then it is unique: B_s^-1(I) = x", z3.ForAll([yy], z3.Implies(z3.And(0 < xx, xx < beta, 0 < yy, yy < beta, B(yy) == B(xx)), yy == xx))),
        ("At x >= beta_s the threshold is I_s^safe = 0, which every reading meets", z3.Implies(xx >= beta, B(xx) == 0)),
    ]
    for text, claim in claims:
        solver = z3.Solver()
        solver.set(timeout=10_000)
        solver.add(*axioms, z3.Not(claim))
        status = solver.check()
        ok = status == z3.unsat
        detail = (f"axioms and negated claim unsat ({time.perf_counter() - start:.2f} s)" if ok
                  else f"z3 {status}: {solver.reason_unknown() if status == z3.unknown else solver.model()}")
        steps.append(Step(text, r"\text{" + text.replace("_", r"\_") + "}", " ".join(str(claim).split()),
                          "z3 (uninterpreted B)", ok, detail))
        start = time.perf_counter()
    x_thr = d_max + d_k
    notes = (
        "With Asm. 3, condition (1) of Lemma V.2, beta_s >= B_s^-1(I_s^safe), is equivalent to d_max + d_k < beta_s "
        "with d_k from Eq. 10: when the argument of Eq. 10 reaches beta_s, I_s^safe = 0, a threshold every reading "
        "meets, which carries no distance and cannot trigger avoidance at r_s^safe; the checker reports it violated.",
    )
    return Derivation(
        "v2_influence", "Lemma V.2 (1)", "Influence distance of a source",
        ("Asm. 3: B_s > 0 and strictly decreasing on (0, beta_s); B_s = 0 for d >= beta_s (Sec. II)",
         "Eq. 10: I_s^safe = B_s(d_max + d_k)"),
        tuple(steps), {"influence_condition": sp.StrictLessThan(x_thr, beta_s)}, notes, ())


DERIVATION_COUNT = 9
"""How many derivations :func:`derive_all` builds (its progress callback is called once per each)."""


def derive_all(progress: Callable[[str], None] | None = None) -> tuple[Derivation, ...]:
    """Every derivation in paper order, each feeding the next. Eqs. 5-18, Lemmas V.2, V.3, V.5.

    ``progress`` is called with each derivation's equation once it is built (the result is
    remembered: a second call returns at once, and calls ``progress`` for every derivation)."""
    if _derived:
        ds = _derived[0]
        for d in ds:
            if progress:
                progress(d.equation)
        return ds

    def done(d: Derivation) -> Derivation:
        if progress:
            progress(d.equation)
        return d

    eq5 = done(derive_eq5())
    eq6 = done(derive_eq6(eq5.result["virtual_source"]))
    eq10 = done(derive_eq10(eq6.result["closest_source"]))
    eq9_12 = done(derive_eq9_eq12())
    eq14 = done(derive_eq14())
    eq16 = done(derive_eq16(eq10.result["sensor_distance"]))
    eq17 = done(derive_eq17(eq16.result["eq16"]))
    eq18 = done(derive_eq18())
    v2 = done(derive_v2_influence())
    ds = (eq5, eq6, eq9_12, eq10, eq14, eq16, eq17, eq18, v2)
    assert len(ds) == DERIVATION_COUNT
    _derived.append(ds)
    return ds


_derived: list[tuple[Derivation, ...]] = []


def _by_id(ds: Iterable[Derivation]) -> dict[str, Derivation]:
    return {dv.id: dv for dv in ds}


def checker_formulas(ds: Sequence[Derivation] | None = None) -> dict[str, Any]:
    """The formulas the checker evaluates, taken from the derivation results. Eqs. 10, 15-18, V.5 (2)."""
    by = _by_id(derive_all() if ds is None else ds)
    out = {
        "sensor_distance": by["eq10"].result["sensor_distance"],
        "threshold_distance": by["eq10"].result["threshold_distance"],
        "beta_r_lower": by["eq16"].result["beta_r_lower"],
        "beta_r_upper": by["eq16"].result["beta_r_upper"],
        "d_max_bound": by["eq17"].result["d_max_bound"],
        "capacity_cos": by["eq18"].result["capacity_cos"],
        "annulus_min": by["eq18"].result["annulus_min"],
        "n0": by["eq18"].result["n0"],
    }
    for name, e in out.items():
        extra = {s.name for s in e.free_symbols} - set(CHECKER_SYMBOLS)
        if extra:
            raise ValueError(f"formula {name} has symbols {sorted(extra)} outside {CHECKER_SYMBOLS}")
    return out


# ---------------------------------------------------------------------------------------------
# Rendering


_PAPER_REF = {
    "eq5": "Sec. IV-A, Eq. 5",
    "eq6": "Sec. IV-A, Eq. 6",
    "eq9_eq12": "Sec. IV-B/C, Eqs. 8, 9, 11, 12",
    "eq10": "Sec. IV-C, Eq. 10",
    "eq14": "Sec. IV-C, Eqs. 13, 14",
    "eq16": "Lemma V.3 (2), Eqs. 15, 16",
    "eq17": "Lemma V.3 (3), (4), Eq. 17",
    "eq18": "Lemma V.5, Eq. 18",
    "v2_influence": "Lemma V.2 (1), Asm. 3",
}


def render_text(ds: Sequence[Derivation]) -> str:
    """Plain-text account of every derivation: steps, methods, results and notes on the paper."""
    lines: list[str] = []
    total = sum(len(dv.steps) for dv in ds)
    bad = sum(len(dv.unverified) for dv in ds)
    for dv in ds:
        state = "verified" if dv.verified else f"{len(dv.unverified)} step(s) NOT verified"
        lines.append(f"{dv.equation}: {dv.title}  [{state}]  ({_PAPER_REF.get(dv.id, dv.equation)})")
        lines.append("  premises:")
        lines += [f"    - {pr}" for pr in dv.premises]
        lines.append("  steps:")
        for i, st in enumerate(dv.steps, 1):
            mark = "ok " if st.verified else "FAIL"
            lines.append(f"    {i:2d}. [{mark}] {st.text}")
            lines.append(f"          claim:  {st.claim}")
            lines.append(f"          method: {st.method}: {st.detail}")
        lines.append("  result:")
        for name, e in dv.result.items():
            lines.append(f"    {name} = {e}")
        if dv.notes:
            lines.append("  notes on the paper:")
            lines += [f"    - {n}" for n in dv.notes]
        lines.append("")
    lines.append(f"{total - bad} of {total} steps verified" + ("" if bad == 0 else f"; {bad} NOT verified"))
    return "\n".join(lines) + "\n"


_TEX_SPECIAL = {"_": r"\_", "^": r"\^{}", "&": r"\&", "%": r"\%", "#": r"\#", "{": r"\{", "}": r"\}",
                "$": r"\$", "~": r"\~{}", "\\": r"\textbackslash{}"}


def _tex_escape(s: str) -> str:
    """Plain text made safe for LaTeX text mode."""
    return "".join(_TEX_SPECIAL.get(ch, ch) for ch in s)


def render_latex(ds: Sequence[Derivation]) -> str:
    """A LaTeX document with every derivation, its steps as formulas, and the notes on the paper."""
    parts = [
        r"\documentclass{article}",
        r"\usepackage[T1]{fontenc}",
        r"\usepackage{amsmath,amssymb}",
        r"\usepackage[margin=2cm]{geometry}",
        r"\begin{document}",
        r"\section*{Derivations of Eqs.~5--18}",
    ]
    for dv in ds:
        state = "verified" if dv.verified else r"\textbf{not verified}"
        parts.append(rf"\subsection*{{{_tex_escape(dv.equation)}: {_tex_escape(dv.title)} ({state})}}")
        parts.append(r"\paragraph{Premises.}")
        parts.append(r"\begin{itemize}")
        parts += [rf"\item {_tex_escape(pr)}" for pr in dv.premises]
        parts.append(r"\end{itemize}")
        parts.append(r"\begin{enumerate}")
        for st in dv.steps:
            mark = "" if st.verified else r"\textbf{NOT VERIFIED} "
            parts.append(rf"\item {mark}{_tex_escape(st.text)}\\")
            parts.append(rf"$\displaystyle {st.latex}$\\")
            parts.append(rf"\emph{{{_tex_escape(st.method)}: {_tex_escape(st.detail)}}}")
        parts.append(r"\end{enumerate}")
        parts.append(r"\paragraph{Result.}")
        parts.append(r"\begin{align*}")
        parts += [rf"\text{{{_tex_escape(name)}}} &= {sp.latex(e)}\\" for name, e in dv.result.items()]
        parts.append(r"\end{align*}")
        if dv.notes:
            parts.append(r"\paragraph{Notes on the paper.}")
            parts.append(r"\begin{itemize}")
            parts += [rf"\item {_tex_escape(n)}" for n in dv.notes]
            parts.append(r"\end{itemize}")
    parts.append(r"\end{document}")
    return "\n".join(parts) + "\n"


def to_json(ds: Sequence[Derivation]) -> dict[str, Any]:
    """Every derivation as JSON-ready data: steps with their ``verified`` flags, results, notes."""
    return {
        "verified": all(dv.verified for dv in ds),
        "derivations": [
            {
                "id": dv.id,
                "equation": dv.equation,
                "equations": list(dv.equations),
                "paper": _PAPER_REF.get(dv.id, dv.equation),
                "title": dv.title,
                "verified": dv.verified,
                "premises": list(dv.premises),
                "steps": [
                    {"text": st.text, "claim": st.claim, "latex": st.latex, "method": st.method,
                     "verified": st.verified, "detail": st.detail}
                    for st in dv.steps
                ],
                "result": {name: {"text": str(e), "latex": sp.latex(e)} for name, e in dv.result.items()},
                "notes": list(dv.notes),
            }
            for dv in ds
        ],
    }


# ---------------------------------------------------------------------------------------------
# The formula cache


def tree_from_sympy(expr: Any) -> tuple:
    """Convert a sympy expression to the cache's nested-tuple tree. Sec. 2 of the cache format.

    Children of sums and products are in a canonical order (rationals first, then by ``repr``),
    so the tree does not depend on sympy's internal argument order.
    """
    e = sp.sympify(expr)
    if e.is_Symbol:
        return ("sym", e.name)
    if e is sp.pi:
        return ("pi",)
    if e.is_Rational:
        return ("rat", int(e.p), int(e.q))
    if e.is_Add or e.is_Mul:
        kids = sorted((tree_from_sympy(arg) for arg in e.args), key=lambda kid: (kid[0] != "rat", repr(kid)))
        return ("add" if e.is_Add else "mul", *kids)
    if e.is_Pow:
        base, ex = e.args
        if ex.is_Integer:
            return ("pow", tree_from_sympy(base), int(ex))
        if ex == sp.Rational(1, 2):
            return ("sqrt", tree_from_sympy(base))
        if ex == sp.Rational(-1, 2):
            return ("pow", ("sqrt", tree_from_sympy(base)), -1)
        raise ValueError(f"exponent {ex} in {e} is not an integer or +-1/2")
    if isinstance(e, sp.acos):
        return ("acos", tree_from_sympy(e.args[0]))
    raise ValueError(f"{e} ({type(e).__name__}) has no form in the formula cache")


def sympy_value(v: Any) -> Any:
    """An exact value of :mod:`encapverify.exact` (a rational, or ``cos(q pi)``) as a sympy number."""
    from encapverify.exact import CosPi

    if isinstance(v, CosPi):
        return sp.cos(sp.pi * sp.Rational(v.q.numerator, v.q.denominator))
    return sp.Rational(v.numerator, v.denominator)


def sympy_from_tree(tree: tuple, values: Mapping[str, Any] | None = None) -> Any:
    """Convert a cache tree back to sympy, with the derivations' symbols (and their assumptions).

    ``values`` maps symbol names to what replaces them (numbers, sympy expressions), matched by
    name, so callers need not rebuild the symbols with the same assumptions.
    """
    tag = tree[0]
    if tag == "sym":
        if values is not None and tree[1] in values:
            return sp.sympify(values[tree[1]])
        return SYMBOLS[tree[1]] if tree[1] in SYMBOLS else sp.Symbol(tree[1])
    if tag == "rat":
        return sp.Rational(tree[1], tree[2])
    if tag == "pi":
        return sp.pi
    kids = [sympy_from_tree(kid, values) for kid in tree[1:] if isinstance(kid, tuple)]
    if tag == "add":
        return sp.Add(*kids)
    if tag == "mul":
        return sp.Mul(*kids)
    if tag == "pow":
        return sp.Pow(kids[0], sp.Integer(tree[2]))
    if tag == "sqrt":
        return sp.sqrt(kids[0])
    if tag == "acos":
        return sp.acos(kids[0])
    raise ValueError(f"unknown tree node {tag!r}")


def canonical_text(formulas: Mapping[str, tuple]) -> str:
    """The text the cache's SOURCE_DIGEST hashes: one ``name=repr(tree)`` line per formula, sorted."""
    return "".join(f"{name}={formulas[name]!r}\n" for name in sorted(formulas))


def formulas_digest(formulas: Mapping[str, tuple]) -> str:
    """sha256 (hex) of :func:`canonical_text`."""
    return hashlib.sha256(canonical_text(formulas).encode("utf-8")).hexdigest()


_FORMULA_REFS = {
    "sensor_distance": "Eq. 10: d_k at d_s = r_s",
    "threshold_distance": "Eq. 10: argument of B_s in I_s^safe",
    "beta_r_lower": "Lemma V.3 (2), Eq. 16: B_r^-1(I_r^safe) + d_max, r_s = r_r^safe",
    "beta_r_upper": "Lemma V.3 (2), Eq. 15: r_r^safe + r_r c",
    "d_max_bound": "Lemma V.3 (3), Eq. 17, r_s = r_r^safe",
    "capacity_cos": "Lemma V.5 (1), Eq. 18: argument of acos; n_g <= n_0 iff capacity_cos >= cos(2 pi / n_g) (n_g >= 2)",
    "annulus_min": "Lemma V.5 (2): r_g^safe + 2 d_max, r_s = r_g^safe (a premise)",
    "n0": "Lemma V.5 (1), Eq. 18 (display only)",
}


def render_formulas_module(ds: Sequence[Derivation] | None = None) -> str:
    """Python source of :mod:`encapverify._formulas` from verified derivations. Eqs. 10, 15-18."""
    ds = derive_all() if ds is None else ds
    unverified = [f"{dv.equation} step {i}" for dv in ds for i, st in enumerate(dv.steps, 1) if not st.verified]
    if unverified:
        raise ValueError("refusing to cache formulas from unverified steps: " + ", ".join(unverified))
    exprs = checker_formulas(ds)
    trees = {name: tree_from_sympy(exprs[name]) for name in FORMULA_NAMES}
    lines = [
        "# This file is produced from encapverify/derivations.py; do not edit it by hand.",
        "# Regenerate: python -m encapverify.derivations --write",
        "# CI compares its formulas with a fresh derivation (tests/test_derivations.py).",
        '"""Formulas the checker evaluates, each the result of a verified derivation. Eqs. 10, 15-18.',
        "",
        "Trees: (\"sym\", name), (\"rat\", num, den), (\"add\", t, ...), (\"mul\", t, ...),",
        "(\"pow\", t, k) with integer k, (\"sqrt\", t), (\"acos\", t), (\"pi\",).",
        "Symbols: " + ", ".join(CHECKER_SYMBOLS) + ".",
        "SOURCE_DIGEST is the sha256 of encapverify.derivations.canonical_text(FORMULAS).",
        '"""',
        "",
        f'SOURCE_DIGEST = "{formulas_digest(trees)}"',
        "",
        "FORMULAS: dict[str, tuple] = {",
    ]
    for name in FORMULA_NAMES:
        lines.append(f"    # {_FORMULA_REFS[name]}")
        lines.append(f"    # {name} = {exprs[name]}")
        lines += _format_tree(trees[name], f'    "{name}": ', "    ", ",")
    lines.append("}")
    return "\n".join(lines) + "\n"


def formulas_differences(committed: Mapping[str, tuple], ds: Sequence[Derivation] | None = None) -> list[str]:
    """How the cached trees differ in meaning from a fresh derivation (empty when fresh).

    A sympy release may order the terms of a sum or product differently, which changes the
    bytes of :mod:`encapverify._formulas` but not what it computes, so the trees are compared
    as formulas: the same names, each pair equal (``simplify(committed - fresh) == 0``). Eqs. 10, 15-18.
    """
    exprs = checker_formulas(derive_all() if ds is None else ds)
    out = [f"{n}: no longer derived" for n in committed if n not in exprs]
    for name in FORMULA_NAMES:
        if name not in committed:
            out.append(f"{name}: missing from the cache")
            continue
        old = sympy_from_tree(committed[name])
        if old != exprs[name] and sp.simplify(old - exprs[name]) != 0:
            out.append(f"{name}: cached {old}, derived {exprs[name]}")
    return out


def _format_tree(tree: tuple, head: str, indent: str, tail: str, width: int = 99) -> list[str]:
    """Lines of ``head + repr(tree) + tail``, breaking a node's children one per line when long."""
    flat = head + _tree_repr(tree) + tail
    if len(flat) <= width or tree[0] in ("sym", "rat", "pi"):
        return [flat]
    inner = indent + "    "
    out = [f'{head}("{tree[0]}",']
    for kid in tree[1:]:
        if isinstance(kid, tuple):
            out += _format_tree(kid, inner, inner, ",", width)
        else:
            out.append(f"{inner}{kid!r},")
    out.append(f"{indent}){tail}")
    return out


def _tree_repr(tree: Any) -> str:
    """``repr`` of a tree with double-quoted strings."""
    if isinstance(tree, tuple):
        inner = ", ".join(_tree_repr(kid) for kid in tree)
        return f"({inner},)" if len(tree) == 1 else f"({inner})"
    if isinstance(tree, str):
        return '"' + tree + '"'
    return repr(tree)


def _main(argv: Sequence[str] | None = None) -> int:
    """Write (``--write``) or compare (``--check``) :mod:`encapverify._formulas`."""
    import argparse
    import sys
    from pathlib import Path

    parser = argparse.ArgumentParser(prog="python -m encapverify.derivations",
                                     description="Write or check the formula cache encapverify/_formulas.py.")
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--write", action="store_true", help="write encapverify/_formulas.py")
    group.add_argument("--check", action="store_true", help="exit 1 if encapverify/_formulas.py is stale")
    args = parser.parse_args(argv)
    target = Path(__file__).with_name("_formulas.py")
    try:
        text = render_formulas_module()
    except ValueError as exc:
        print(f"encapverify.derivations: {exc}", file=sys.stderr)  # noqa: T201 - module entry point
        return 1
    if args.write:
        target.write_text(text, encoding="utf-8")
        return 0
    from encapverify import _formulas

    changes = formulas_differences(_formulas.FORMULAS)
    if changes:
        print(f"encapverify.derivations: {target} means something else now; review, then run "  # noqa: T201
              "python -m encapverify.reporting --regenerate:\n  " + "\n  ".join(changes), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
