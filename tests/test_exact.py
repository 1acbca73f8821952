"""Rigorous intervals, algebraic cosines and the z3 fallback."""

from fractions import Fraction as F

import mpmath
import pytest
from hypothesis import given
from hypothesis import strategies as st

from encapverify import exact
from encapverify.exact import CosPi, Interval, decide
from encapverify.verdict import Verdict
from tests.oracle import mp_eval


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


# the compiled float pass: random trees over every node it supports, checked for the inclusion
# property (the enclosure over a box of inputs contains the value at every point of the box)

_LEAF = st.one_of(
    st.sampled_from([S("a"), S("b"), S("c"), ("pi",)]),
    st.builds(lambda n, d: ("rat", n, d), st.integers(-50, 50), st.integers(1, 12)),
    st.just(("rat", 0, 1)),
    st.builds(lambda n: ("rat", n, 10**400), st.integers(-3, 3)),  # below the smallest float
)


def _trees() -> st.SearchStrategy:
    return st.recursive(_LEAF, lambda sub: st.one_of(
        st.builds(lambda xs: ("add", *xs), st.lists(sub, min_size=2, max_size=3)),
        st.builds(lambda xs: ("mul", *xs), st.lists(sub, min_size=2, max_size=3)),
        st.builds(lambda t, k: ("pow", t, k), sub, st.sampled_from([-3, -2, -1, 0, 1, 2, 3, 4])),
        st.builds(lambda t: ("sqrt", t), sub),
    ), max_leaves=8)


def _mp_eval(t: tuple, env: dict) -> mpmath.mpf:
    """The tree's value at a point; ValueError when a square root of a negative is met."""
    v = mp_eval(t, {k: mpmath.mpf(x) for k, x in env.items()})
    if isinstance(v, mpmath.mpc):
        raise ValueError("outside the domain")
    return v


_BOUND = st.floats(-20, 20, allow_nan=False) | st.sampled_from([0.0, -0.0, 1.0, -1.0, 5e-324])
_BOX = st.tuples(_BOUND, _BOUND).map(sorted).map(tuple)


@given(_trees(), st.fixed_dictionaries({"a": _BOX, "b": _BOX, "c": _BOX}),
       st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=4))
def test_compiled_float_pass_encloses(tree: tuple, box: dict, where: list) -> None:
    try:
        lo, hi = exact.compile_fast(tree)(box)
    except (exact.DomainError, OverflowError):
        return  # the exact pass decides these
    corners = [(0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 1.0)]
    for fa, fb, fc in corners + where:
        point = {k: box[k][0] + f * (box[k][1] - box[k][0]) for k, f in zip("abc", (fa, fb, fc), strict=True)}
        point = {k: min(max(v, box[k][0]), box[k][1]) for k, v in point.items()}
        try:
            true = _mp_eval(tree, point)
        except (ValueError, ZeroDivisionError):
            continue  # outside the domain at this point
        assert mpmath.mpf(lo) <= true <= mpmath.mpf(hi), (tree, box, point, lo, hi, true)


def test_compiled_float_pass_on_every_sign_case() -> None:
    boxes = [(-3.0, -1.0), (-2.0, 0.0), (-1.5, 2.5), (-4.0, 1.0), (0.0, 0.0), (0.0, 3.0), (0.5, 4.0)]
    consts = [("rat", -2, 1), ("rat", -1, 3), ("rat", 0, 1), ("rat", 3, 1), ("rat", 1, 7), ("pi",)]
    shapes = [("mul", k, S("a")) for k in consts] + [("mul", k, S("a"), S("b")) for k in consts]
    shapes += [("mul", S("a"), S("b")), ("mul", S("a"), S("b"), S("a"))]
    shapes += [("pow", S("a"), n) for n in (-3, -2, -1, 1, 2, 3, 4)]
    for tree in shapes:
        for ba in boxes:
            for bb in boxes:
                box = {"a": ba, "b": bb}
                try:
                    lo, hi = exact.compile_fast(tree)(box)
                except exact.DomainError:
                    assert ba[0] <= 0 <= ba[1]
                    continue
                for x in (ba[0], ba[1], (ba[0] + ba[1]) / 2):
                    for y in (bb[0], bb[1], (bb[0] + bb[1]) / 2):
                        true = _mp_eval(tree, {"a": x, "b": y})
                        assert lo <= true <= hi, (tree, box, x, y, lo, hi)


def test_compiled_float_pass_refuses_overflow() -> None:
    big = {"a": F(10**200), "b": F(0)}
    with pytest.raises(OverflowError):
        exact.evaluate_fast(("mul", S("a"), S("a")), big)
    with pytest.raises(OverflowError):  # inf * 0 would be NaN, which min/max drop silently
        exact.evaluate_fast(("mul", ("add", ("mul", S("a"), S("a")), ("rat", -1, 1)), ("add", S("b"), ("rat", -1, 1)), S("b")), big)
    with pytest.raises(ValueError, match="acos"):
        exact.evaluate_fast(("acos", S("b")), big)


def test_env_remembers_each_formula_and_forgets_on_a_changed_value() -> None:
    tree = ("add", S("a"), ("sqrt", S("b")))
    env = exact.Env({"a": F(1), "b": F(4)})
    assert env.fast(tree) == exact.evaluate_fast(tree, {"a": F(1), "b": F(4)})
    assert env.fast(tree) is env.fast(tree)  # computed once
    more = env.with_values(c=F(9))  # a new symbol: what is known stays known
    assert more.fast(tree) is env.fast(tree)
    changed = env.with_values(b=F(9))  # a changed value: evaluated again
    lo, hi = changed.fast(tree)
    assert lo <= 4 <= hi and changed.values["b"] == 9 and env.values["b"] == 4
    bad = exact.Env({"a": F(1), "b": F(-4)})
    for _ in range(2):  # the failure is remembered and raised afresh each time
        with pytest.raises(exact.DomainError, match="negative"):
            bad.fast(tree)
    assert decide(tree, "<", ("rat", 4, 1), env).verdict == Verdict.HOLDS  # an Env is accepted
