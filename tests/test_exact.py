"""Rigorous intervals, algebraic cosines and the z3 fallback."""

from fractions import Fraction as F

import mpmath
import pytest
from hypothesis import given
from hypothesis import strategies as st

from encapverify import exact
from encapverify.exact import CosPi, Interval, decide
from encapverify.verdict import Verdict


@pytest.fixture(autouse=True)
def _digits():
    with mpmath.workdps(200):
        yield


def mp(f: F) -> mpmath.mpf:
    return mpmath.mpf(f.numerator) / f.denominator


def test_pi_enclosure() -> None:
    for prec in (64, 160, 512):
        iv = exact.pi_interval(prec)
        assert mp(iv.lo) < mpmath.pi < mp(iv.hi)
        assert iv.hi - iv.lo < F(1, 2 ** (prec - 2))


@given(st.fractions(min_value=-4, max_value=4, max_denominator=720), st.sampled_from([64, 160, 320]))
def test_cos_pi_encloses(q: F, prec: int) -> None:
    iv = exact.cos_pi(q, prec)
    true = mpmath.cos(mpmath.pi * mp(q))
    slack = mpmath.mpf(10) ** -190  # mpmath's own rounding at 120 digits
    assert mp(iv.lo) - slack <= true <= mp(iv.hi) + slack
    assert iv.hi - iv.lo < F(1, 2 ** (prec - 8))


def test_niven_cosines_are_exact() -> None:
    for q, v in [(F(1, 3), F(1, 2)), (F(2, 3), F(-1, 2)), (F(1, 2), 0), (F(0), 1), (F(1), -1), (F(5, 3), F(1, 2))]:
        iv = exact.cos_pi(q, 64)
        assert iv.is_point and iv.lo == v


@given(st.fractions(min_value=0, max_value=10**6, max_denominator=10**6))
def test_sqrt_encloses(x: F) -> None:
    iv = Interval.point(x, 96).sqrt()
    assert iv.lo * iv.lo <= x <= iv.hi * iv.hi
    if iv.is_point:
        assert iv.lo * iv.lo == x


def test_interval_rounding_is_outward() -> None:
    third = Interval.point(1, 64) / Interval.point(3, 64)
    assert third.lo <= F(1, 3) <= third.hi
    assert (third * Interval.point(3, 64)).lo <= 1 <= (third * Interval.point(3, 64)).hi


S = lambda n: ("sym", n)  # noqa: E731


def test_decide_strict_and_ties_rational() -> None:
    env = {"a": F(1, 3), "b": F(1, 3)}
    assert decide(S("a"), "<", S("b"), env).verdict == Verdict.VIOLATED
    assert decide(S("a"), "<=", S("b"), env).verdict == Verdict.HOLDS
    assert decide(S("a"), "<=", S("b"), env).method == "exact (a tie)"


@pytest.mark.parametrize("eps_exp", [30, 40])
def test_decide_tiny_margins(eps_exp: int) -> None:
    c8 = CosPi(F(1, 8))
    # cos(pi/8) to 60 digits, then nudged by 10^-eps_exp either way
    true = mpmath.cos(mpmath.pi / 8)
    approx = F(int(mpmath.floor(true * 10**60)), 10**60)
    eps = F(1, 10**eps_exp)
    below, above = approx - eps, approx + eps
    assert decide(S("x"), "<", S("c"), {"x": below, "c": c8}).verdict == Verdict.HOLDS
    assert decide(S("x"), "<", S("c"), {"x": above, "c": c8}).verdict == Verdict.VIOLATED


def test_irrational_tie_goes_to_z3() -> None:
    # sqrt(2) * sqrt(2) = 2: intervals never decide a tie behind square roots
    two = ("rat", 2, 1)
    prod = ("mul", ("sqrt", two), ("sqrt", two))
    d = decide(prod, "<=", two, {})
    assert d.verdict == Verdict.HOLDS and d.method.startswith("z3")
    assert decide(prod, "<", two, {}).verdict == Verdict.VIOLATED


def test_algebraic_tie_goes_to_z3() -> None:
    # 2 cos(pi/4)^2 = 1, decided from the minimal polynomial of cos(pi/4)
    c4 = CosPi(F(1, 4))
    lhs = ("mul", ("rat", 2, 1), S("c"), S("c"))
    one = ("rat", 1, 1)
    d = decide(lhs, "<=", one, {"c": c4})
    assert d.verdict == Verdict.HOLDS and d.method.startswith("z3")
    assert decide(lhs, "<", one, {"c": c4}).verdict == Verdict.VIOLATED
    # cos(pi/5) = (1 + sqrt 5)/4, a degree-2 algebraic tie with a square root
    phi = ("mul", ("rat", 1, 4), ("add", ("rat", 1, 1), ("sqrt", ("rat", 5, 1))))
    assert decide(S("c"), ">=", phi, {"c": CosPi(F(1, 5))}).verdict == Verdict.HOLDS
    assert decide(S("c"), ">", phi, {"c": CosPi(F(1, 5))}).verdict == Verdict.VIOLATED


def test_z3_timeout_is_unknown_never_holds() -> None:
    two = ("rat", 2, 1)
    prod = ("mul", ("sqrt", two), ("sqrt", two))
    d = decide(prod, "<=", two, {}, timeout=1e-9)
    assert d.verdict == Verdict.UNKNOWN


def test_domain_error_is_violation() -> None:
    d = decide(("sqrt", ("rat", -1, 1)), "<", ("rat", 1, 1), {})
    assert d.verdict == Verdict.VIOLATED
