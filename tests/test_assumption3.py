"""Assumption 3: every law positive and strictly decreasing on (0, beta), decided exactly."""

from __future__ import annotations

import time
from collections import Counter
from fractions import Fraction

import numpy as np
import pytest
import sympy
from hypothesis import given
from hypothesis import strategies as st

from encapverify import expression as ex
from encapverify.assumption3 import Monotonicity, law_sympy, monotone
from encapverify.errors import ParamError
from encapverify.params import SignalLaw, loads

d = sympy.Symbol("d", positive=True)


def law(kind: str, strength: str | int = 1, scale: str | int | None = None) -> SignalLaw:
    return SignalLaw(kind, Fraction(strength), None if scale is None else Fraction(scale))


def expr_law(text: str, strength: str | int = 1) -> SignalLaw:
    return SignalLaw("expression", Fraction(strength), None, text, ex.parse(text))


def value(signal: SignalLaw, beta: Fraction, x: Fraction) -> sympy.Expr:
    return law_sympy(signal, beta, d).subs(d, sympy.Rational(x.numerator, x.denominator))


def undefined(v: sympy.Expr) -> bool:
    return bool(v.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo) or v.is_real is False)


def undefined_as_written(signal: SignalLaw, beta: Fraction, x: Fraction) -> bool:
    """The formula as written (before sympy's simplification) has no real value at ``x``."""
    if signal.expression is None:
        return False
    got = ex.evaluate(signal.expression, {"d": float(x), "beta": float(beta), "strength": float(signal.strength)})
    return not bool(np.isfinite(got))


def assert_witness(signal: SignalLaw, beta: Fraction, m: Monotonicity) -> None:
    """Check a violation's witness independently: sympy's exact value, read at 60 digits."""
    assert m.verdict == "violated"
    assert m.witness is not None and 0 < m.witness < beta
    if m.witness2 is None:
        v = value(signal, beta, m.witness)
        assert undefined(v) or undefined_as_written(signal, beta, m.witness) or sympy.N(v, 60) <= 0, (m, v)
    else:
        assert m.witness < m.witness2 < beta
        v1, v2 = value(signal, beta, m.witness), value(signal, beta, m.witness2)
        assert sympy.N(v2 - v1, 60) >= 0, (m, v1, v2)


# --------------------------------------------------------------------------------------
# Built-in laws

BUILTIN = [
    ("inverse_square", 1, None, "holds"),
    ("inverse_square", "0.01", None, "holds"),
    ("inverse_square", 0, None, "violated"),
    ("inverse_square", -1, None, "violated"),
    ("linear", 2, None, "holds"),
    ("linear", 0, None, "violated"),
    ("linear", "-0.5", None, "violated"),
    ("exponential", 1, 2, "holds"),
    ("exponential", 1, "-2", "violated"),  # examples/broken/assumption3-boundary-increasing.toml
    ("exponential", 0, 2, "violated"),
    ("exponential", -1, 2, "violated"),
    # strength < 0 and scale < 0: B = |s| (exp(beta/|c|) - exp(d/|c|)) is positive and decreasing.
    ("exponential", -1, -2, "holds"),
]


@pytest.mark.parametrize(("kind", "strength", "scale", "verdict"), BUILTIN)
@pytest.mark.parametrize("beta", ["1.38", "8"])
def test_builtin_laws(kind: str, strength: str | int, scale: str | int | None, verdict: str, beta: str) -> None:
    signal = law(kind, strength, scale)
    b = Fraction(beta)
    m = monotone(signal, b)
    assert m.verdict == verdict, m
    assert m.method == "closed form"
    if verdict == "holds":
        assert "B'(d) =" in m.reason
        # Independent evidence: B > 0 and B' < 0 at sample points, B(beta) = 0 from sympy.
        B = law_sympy(signal, b, d)
        assert sympy.simplify(B.subs(d, sympy.Rational(b))) == 0
        for k in range(1, 20):
            x = sympy.Rational(k, 20) * sympy.Rational(b)
            assert sympy.N(B.subs(d, x), 30) > 0
            assert sympy.N(sympy.diff(B, d).subs(d, x), 30) < 0
    else:
        assert_witness(signal, b, m)


def test_builtin_reasons_state_the_derivative() -> None:
    assert "B'(d) = -2 strength/d^3 < 0" in monotone(law("inverse_square"), Fraction(2)).reason
    assert "B'(d) = -strength/beta < 0" in monotone(law("linear"), Fraction(2)).reason
    assert "exp(-d/scale)" in monotone(law("exponential", 1, 3), Fraction(2)).reason
    assert "strength = -1 <= 0" in monotone(law("linear", -1), Fraction(2)).reason
    # a negative scale: the witness's exponents are written with one sign, exp(0.5), never exp(--0.5)
    why = monotone(law("exponential", 1, -2), Fraction(2)).reason
    assert "strength*(exp(0.5) - exp(1))" in why and "--" not in why


def test_law_sympy_matches_interface_formulas() -> None:
    b, s, c = sympy.Rational(138, 100), sympy.Rational(3, 2), sympy.Rational(-2)
    assert law_sympy(law("inverse_square", "1.5"), Fraction("1.38"), d) == s * (1 / d**2 - 1 / b**2)
    assert law_sympy(law("linear", "1.5"), Fraction("1.38"), d) == s * (1 - d / b)
    assert law_sympy(law("exponential", "1.5", -2), Fraction("1.38"), d) == s * (sympy.exp(-d / c) - sympy.exp(-b / c))
    got = law_sympy(expr_law("strength*(beta-d)^3", "1.5"), Fraction("1.38"), d)
    assert sympy.expand(got - s * (b - d) ** 3) == 0
    beta = sympy.Symbol("beta", positive=True)
    assert law_sympy(law("linear"), beta, d) == 1 - d / beta


def test_law_sympy_parses_expr_text_when_no_tree_is_given() -> None:
    signal = SignalLaw("expression", Fraction(1), None, "beta - d")
    assert law_sympy(signal, Fraction(2), d) == 2 - d


def test_empty_interval_is_violated() -> None:
    assert monotone(law("linear"), Fraction(0)).verdict == "violated"


# --------------------------------------------------------------------------------------
# Expressions

EXPRESSIONS = [
    # text, strength, beta, verdict, method
    ("strength*(beta-d)^3", 1, "1.38", "holds", "real-root isolation"),
    ("strength*(beta-d)^2", 1, "1.38", "holds", "real-root isolation"),
    ("strength*(beta-d)^2", "2.5", "8", "holds", "real-root isolation"),
    ("(d-1)^2", 1, 3, "violated", "real-root isolation"),
    ("strength/d - strength/beta", 1, 2, "holds", "real-root isolation"),
    ("strength*(1/d^2 - 1/beta^2)", 1, "1.38", "holds", "real-root isolation"),
    ("strength*exp(-d) - strength*exp(-beta)", 1, 2, "holds", "intervals"),
    ("strength*d", 1, 2, "violated", "real-root isolation"),
    ("strength*(beta-d)^3", -1, 2, "violated", "real-root isolation"),
    ("(beta-d)^2*(1 + d)^(-1)", 1, 2, "holds", "real-root isolation"),
    ("(beta - d)^2*(d - 0.5)^2 + (beta - d)", 1, 2, "holds", "real-root isolation"),
    ("beta - d + 0.3*(beta - d)^2*d", 1, 2, "violated", "real-root isolation"),
    ("(beta - d)^3*(1 + 0.5*d)", 1, 2, "holds", "real-root isolation"),
    ("sqrt(beta - d)", 1, 2, "holds", "intervals"),
    ("log(beta/d)", 1, 2, "holds", "intervals"),
    ("-log(d/beta)*strength", 2, 3, "holds", "intervals"),
    ("(beta - d)*exp(-d)", 1, 2, "holds", "intervals"),
    ("(beta - d)^3*exp(d)", 1, 2, "holds", "intervals"),
    ("exp(-d^2) - exp(-beta^2)", 1, 2, "holds", "intervals"),
    ("(2 - d)^(3/2)", 1, 2, "holds", "intervals"),
    ("beta^0.5 - d^0.5", 1, 2, "holds", "intervals"),
    ("1/log(1 + d) - 1/log(1 + beta)", 1, 2, "holds", "intervals"),
    ("exp(-d)*(1 + sqrt(beta - d)) - exp(-beta)", 1, 2, "holds", "intervals"),
    ("exp(-d) - exp(-beta) + 2", 1, 2, "holds", "intervals"),
    ("exp(-d) - 2*exp(-beta)", 1, 2, "violated", "intervals"),
    ("sqrt(d)", 1, 1, "violated", "intervals"),
    ("d^d", 1, 2, "violated", "intervals"),
    ("log(d)", 1, 2, "violated", "intervals"),
    ("exp(exp(exp(exp(-d))))", 1, 2, "holds", "intervals"),
    # Essential singularity at 0: B' = -exp(1/d)/d^2 is bounded by [-inf, -exp(1/eps)/eps^2].
    ("exp(1/d) - exp(1/beta)", 1, 2, "holds", "intervals"),
    ("log(beta/d)^2", 1, 2, "holds", "intervals"),
]


@pytest.mark.parametrize(("text", "strength", "beta", "verdict", "method"), EXPRESSIONS, ids=[c[0] for c in EXPRESSIONS])
def test_expressions(text: str, strength: str | int, beta: str | int, verdict: str, method: str) -> None:
    signal, b = expr_law(text, strength), Fraction(beta)
    m = monotone(signal, b)
    assert (m.verdict, m.method) == (verdict, method), m
    if verdict == "violated":
        assert_witness(signal, b, m)
        assert "B(" in m.reason
    else:
        assert m.witness is None


def test_square_with_a_zero_inside_gives_that_zero() -> None:
    m = monotone(expr_law("(d-1)^2"), Fraction(3))
    assert m.witness == 1 and m.witness2 is None
    assert "B(1) = 0" in m.reason


def test_increasing_law_gives_two_points() -> None:
    m = monotone(expr_law("strength*d"), Fraction(2))
    assert m.witness is not None and m.witness2 is not None
    assert m.witness < m.witness2
    assert "increases" in m.reason


def test_rational_reason_shows_the_derivative_numerator() -> None:
    m = monotone(expr_law("strength*(beta-d)^3"), Fraction(2))
    assert "B'(d) has numerator" in m.reason and "B(beta) = 0 >= 0" in m.reason


def test_exp_reason_states_the_interval_proof() -> None:
    m = monotone(expr_law("strength*exp(-d) - strength*exp(-beta)"), Fraction(2))
    assert m.verdict == "holds"
    assert "B'(d) = -exp(-d) < 0" in m.reason and "interval arithmetic" in m.reason


# Violations far below float resolution: a float check would call these "holds".
TINY = [
    ("(beta - d)^2 + 1e-40*(d - 1)^2", 2),        # B' = 2e-40 (d - 1) > 0 just below beta
    ("(beta - d)^3 - 1e-30*d", 2),                # B(beta) = -2e-30 < 0
    ("(beta - d)^2*exp(d) + 1e-30*d", 2),         # B' > 0 within 5e-31 of 0 and of beta
    ("exp(-d) - exp(-beta) - 1e-25", 2),          # B < 0 just below beta
]


@pytest.mark.parametrize(("text", "beta"), TINY, ids=[t for t, _ in TINY])
def test_violations_below_float_resolution(text: str, beta: int) -> None:
    signal, b = expr_law(text), Fraction(beta)
    m = monotone(signal, b)
    assert m.verdict == "violated", m
    assert_witness(signal, b, m)


@pytest.mark.parametrize(("text", "beta"), [
    ("(beta - d)^2 + 1e-40*(beta - d)", 2),
    ("(beta - d)^2*exp(-d) + 1e-30*(beta - d)", 2),
    ("(beta - d)^3 + 1e-30*(beta - d)", 2),
])
def test_near_misses_that_hold(text: str, beta: int) -> None:
    # a generous wall-clock limit: the verdict is under test here, not the speed of a loaded machine
    assert monotone(expr_law(text), Fraction(beta), timeout=120).verdict == "holds"


UNDEFINED = [
    ("1/(d - 1)", 3, Fraction(1)),
    ("2 - d + 0*log(d - 1)", 2, Fraction(1)),
    ("sqrt(1 - d)", 2, None),
    ("(1 - d)^0.5 + 3 - d", 2, None),
    ("1/(exp(d) - 2)", 2, None),
    ("log(log(log(beta + 1 - d)))", 2, None),
]


@pytest.mark.parametrize(("text", "beta", "point"), UNDEFINED, ids=[t for t, _, _ in UNDEFINED])
def test_formula_undefined_inside_is_violated(text: str, beta: int, point: Fraction | None) -> None:
    signal, b = expr_law(text), Fraction(beta)
    m = monotone(signal, b)
    assert m.verdict == "violated", m
    assert_witness(signal, b, m)
    if point is not None:
        assert m.witness == point
    assert "undefined" in m.reason or "<= 0" in m.reason


def test_removable_singularity_at_an_irrational_point() -> None:
    # (d^2 - 2)/(d^2 - 2) is undefined at sqrt(2) only; no rational point shows it.
    m = monotone(expr_law("(beta - d)*(d^2 - 2)/(d^2 - 2)"), Fraction(3))
    assert m.verdict == "violated" and m.witness is None
    assert "irrational" in m.reason and "no rational point" in m.reason


def test_division_by_constant_zero() -> None:
    m = monotone(expr_law("(beta - d)/(beta - beta)"), Fraction(2))
    assert m.verdict == "violated"


def test_constant_law_is_not_strictly_decreasing() -> None:
    m = monotone(expr_law("beta + strength"), Fraction(2))
    assert (m.verdict, m.witness, m.witness2) == ("violated", Fraction(2, 3), Fraction(4, 3))
    m = monotone(expr_law("exp(beta) + 0*d"), Fraction(2))
    assert m.verdict == "violated" and m.witness2 is not None


UNKNOWN = [
    # Strictly decreasing, but B' = 0 at d = 1: the interval method cannot separate B' from 0.
    ("exp(-(d - 1)^3)", 2, "not resolved near d ~ 1"),
    # B = 3 - d - |d - 1|/2 is positive and decreasing but not differentiable at d = 1, where
    # B' = -1 - sign(d - 1)/2 jumps; the interval evaluator takes no sign() or Abs().
    ("3 - d - 0.5*sqrt((d - 1)^2)", 2, "cannot prove B'(d) = -sign(d - 1)/2 - 1 < 0"),
]


@pytest.mark.parametrize(("text", "beta", "fragment"), UNKNOWN, ids=[t for t, _, _ in UNKNOWN])
def test_unknown_with_a_reason(text: str, beta: int, fragment: str) -> None:
    m = monotone(expr_law(text), Fraction(beta))
    assert m.verdict == "unknown" and m.method == "intervals"
    assert fragment in m.reason


def test_timeout_is_enforced() -> None:
    signal = expr_law("+".join(f"exp(-{k}*d)" for k in range(1, 40)))
    start = time.perf_counter()
    m = monotone(signal, Fraction(2), timeout=0.1)
    assert time.perf_counter() - start < 2.0
    assert (m.verdict, m.method) == ("unknown", "timeout")
    assert "time limit of 0.1 s" in m.reason
    assert monotone(expr_law("strength*(beta-d)^3"), Fraction(2), timeout=0).verdict == "unknown"


def test_hostile_but_legal_expressions_finish() -> None:
    cases = [
        "*".join(f"(d+{k})^64" for k in range(1, 9)),
        "1/(" + "*".join(f"(d+{k})^64" for k in range(1, 9)) + ")",
        "1/(" * 60 + "d" + ")+1" * 60,
        "sqrt(" * 60 + "beta - d" + ")" * 60,
        "(beta - d)^beta",
    ]
    for text in cases:
        start = time.perf_counter()
        m = monotone(expr_law(text), Fraction(2), timeout=3)
        assert time.perf_counter() - start < 6  # the time limit plus one bounded step
        assert m.method != "error", m


# --------------------------------------------------------------------------------------
# Exact decisions against an independent criterion


@given(a=st.integers(-4, 4), b=st.integers(-4, 4), c=st.integers(-4, 4), e=st.integers(-4, 4),
       beta=st.sampled_from([Fraction(1), Fraction(3, 2), Fraction(2)]))
def test_cubics_against_a_hand_criterion(a: int, b: int, c: int, e: int, beta: Fraction) -> None:
    """B = a d^3 + b d^2 + c d + e: decreasing iff the quadratic B' <= 0 on [0, beta]; then B(beta) >= 0."""

    def dB(x: Fraction) -> Fraction:
        return 3 * a * x**2 + 2 * b * x + c

    candidates = [Fraction(0), beta]
    if a != 0 and 0 < Fraction(-b, 3 * a) < beta:
        candidates.append(Fraction(-b, 3 * a))  # vertex of B'
    decreasing = max(dB(x) for x in candidates) <= 0 and (a, b, c) != (0, 0, 0)
    B_beta = a * beta**3 + b * beta**2 + c * beta + e
    expected = "holds" if decreasing and B_beta >= 0 else "violated"
    signal = expr_law(f"{a}*d^3 + {b}*d^2 + {c}*d + {e}")
    m = monotone(signal, beta)
    assert m.verdict == expected, m
    if expected == "violated":
        assert_witness(signal, beta, m)


@given(roots=st.lists(st.fractions(min_value=Fraction(-3), max_value=Fraction(5), max_denominator=8), min_size=1, max_size=4),
       beta=st.sampled_from([Fraction(1), Fraction(2), Fraction(7, 2)]))
def test_products_of_linear_factors(roots: list[Fraction], beta: Fraction) -> None:
    """B = prod (r_i - d), against sympy's own real roots (CRootOf) and an exact grid."""
    factors = "*".join(f"({r.numerator}/{r.denominator} - d)" for r in roots)
    signal = expr_law(factors)
    m = monotone(signal, beta)
    B = law_sympy(signal, beta, d)
    P, dP = sympy.Poly(B, d), sympy.Poly(sympy.diff(B, d), d)
    b = sympy.Rational(beta)
    zero_inside = any(0 < r < b for r in P.real_roots())
    inner = Counter(r for r in dP.real_roots() if 0 < r < b)
    sign_change = any(k % 2 for k in inner.values())
    grid = [sympy.Rational(beta * k / 64) for k in range(1, 64)]
    increasing = any(dP.eval(x) > 0 for x in grid)
    end = P.eval(b)
    expected = "violated" if zero_inside or sign_change or increasing or end < 0 else "holds"
    assert m.verdict == expected, (m, roots)
    if expected == "violated":
        assert_witness(signal, beta, m)


# --------------------------------------------------------------------------------------
# Through the parameter file


def with_robot_signal(text: str, signal: str) -> str:
    return text.replace('signal = { law = "inverse_square", strength = 1.0 }', f"signal = {signal}", 1)


def test_parameter_file_expression(reference_text: str) -> None:
    params = loads(with_robot_signal(reference_text, '{ law = "expression", expr = "strength*(beta - d)^3", strength = 2.0 }'))
    m = monotone(params.robot.signal, params.robot.beta)
    assert m.verdict == "holds"


def test_parameter_file_rejects_unknown_function(reference_text: str) -> None:
    with pytest.raises(ParamError) as info:
        loads(with_robot_signal(reference_text, '{ law = "expression", expr = "sin(d)" }'), "p.toml")
    assert "unknown function 'sin'" in str(info.value)
    assert "robot.signal.expr" in str(info.value)
