"""The signal-law expression language: grammar, errors, limits, sympy and numpy forms."""

from __future__ import annotations

import time
from fractions import Fraction

import numpy as np
import pytest
import sympy
from hypothesis import given
from hypothesis import strategies as st

from encapverify import expression as ex
from encapverify.errors import ExpressionError
from encapverify.expression import Binary, Call, Num, Unary, Var

D, BETA, S = Var("d"), Var("beta"), Var("strength")


def n(x: int | str) -> Num:
    return Num(Fraction(x))


# --------------------------------------------------------------------------------------
# Grammar

GRAMMAR = [
    ("d", D),
    ("  d \t+\n1 ", Binary("+", D, n(1))),
    ("1+2*3", Binary("+", n(1), Binary("*", n(2), n(3)))),
    ("(1+2)*3", Binary("*", Binary("+", n(1), n(2)), n(3))),
    ("d-1-2", Binary("-", Binary("-", D, n(1)), n(2))),
    ("d/2/3", Binary("/", Binary("/", D, n(2)), n(3))),
    ("d/2*3", Binary("*", Binary("/", D, n(2)), n(3))),
    ("2^3^2", Binary("^", n(2), Binary("^", n(3), n(2)))),
    ("2**3**2", Binary("^", n(2), Binary("^", n(3), n(2)))),
    ("2**3^2", Binary("^", n(2), Binary("^", n(3), n(2)))),
    ("-d^2", Unary("-", Binary("^", D, n(2)))),
    ("-d**2", Unary("-", Binary("^", D, n(2)))),
    ("(-d)^2", Binary("^", Unary("-", D), n(2))),
    ("d**-2", Binary("^", D, Unary("-", n(2)))),
    ("d^-beta^2", Binary("^", D, Unary("-", Binary("^", BETA, n(2))))),
    ("2*-d", Binary("*", n(2), Unary("-", D))),
    ("--d", Unary("-", Unary("-", D))),
    ("+d", Unary("+", D)),
    ("-2*d", Binary("*", Unary("-", n(2)), D)),
    ("-d + 1", Binary("+", Unary("-", D), n(1))),
    ("exp(-d/2)", Call("exp", Binary("/", Unary("-", D), n(2)))),
    ("sqrt(beta - d)*log(strength)", Binary("*", Call("sqrt", Binary("-", BETA, D)), Call("log", S))),
    ("exp(d)^2", Binary("^", Call("exp", D), n(2))),
    ("strength*(beta-d)^3", Binary("*", S, Binary("^", Binary("-", BETA, D), n(3)))),
]


@pytest.mark.parametrize(("text", "tree"), GRAMMAR, ids=[t for t, _ in GRAMMAR])
def test_grammar(text: str, tree: ex.Node) -> None:
    assert ex.parse(text) == tree


@pytest.mark.parametrize(("text", "value"), [
    ("-2^2", -4), ("2^-1^2", Fraction(1, 2)), ("2^3^2", 512), ("(2^3)^2", 64), ("-2**-2", Fraction(-1, 4)),
    ("7 - 2 - 1", 4), ("12/2/3", 2), ("2*3^2", 18), ("--3", 3), ("1/3*3", 1),
])
def test_values_follow_python_precedence(text: str, value: Fraction) -> None:
    got = ex.to_sympy(ex.parse(text), {})
    assert got == sympy.Rational(value)


@pytest.mark.parametrize(("text", "value"), [
    ("0.1", Fraction(1, 10)), ("0.07", Fraction(7, 100)), ("1e-3", Fraction(1, 1000)), (".5", Fraction(1, 2)),
    ("5.", Fraction(5)), ("1.5E2", Fraction(150)), ("2.5e+1", Fraction(25)), ("123456789012345678901234567890", Fraction(123456789012345678901234567890)),
    ("1e-300", Fraction(1, 10**300)),
])
def test_numbers_are_exact(text: str, value: Fraction) -> None:
    tree = ex.parse(text)
    assert tree == Num(value)
    assert isinstance(tree, Num) and isinstance(tree.value, Fraction)
    assert ex.to_sympy(tree, {}) == sympy.Rational(value.numerator, value.denominator)


# --------------------------------------------------------------------------------------
# Errors

ERRORS = [
    ("", "empty expression", 0),
    ("   ", "empty expression", 0),
    ("sin(d)", "unknown function 'sin'", 0),
    ("d + cos(d)", "unknown function 'cos'", 4),
    ("bta*d", "did you mean 'beta'?", 0),
    ("strenght*d", "did you mean 'strength'?", 0),
    ("Beta - d", "did you mean 'beta'? (names are case-sensitive)", 0),
    ("x^2", "the distance variable is 'd'", 0),
    ("ln(d)", "did you mean 'log'?", 0),
    ("e^d", "exp(1)", 0),
    ("pi*d", "unknown name 'pi'", 0),
    ("(d", "unbalanced parenthesis: '(' is never closed", 0),
    ("((d)", "unbalanced parenthesis: '(' is never closed", 0),
    ("d)", "unbalanced parenthesis: ')' without a matching '('", 1),
    ("exp(d))", "unbalanced parenthesis: ')' without a matching '('", 6),
    ("()", "empty parentheses", 1),
    ("d +", "unexpected end of expression after '+'", 3),
    ("d ^", "unexpected end of expression after '^'", 3),
    ("d + * 2", "unexpected '*'", 4),
    ("2d", "unexpected 'd' after '2'; write '*' for a product", 1),
    ("d 2", "unexpected '2' after 'd'", 2),
    ("(d)(d)", "write '*' for a product", 3),
    ("d(2)", "'d' is a variable, not a function", 1),
    ("exp d", "function 'exp' needs its argument in parentheses", 4),
    ("exp", "function 'exp' needs its argument in parentheses", 3),
    ("exp(d, 2)", "functions take exactly one argument", 5),
    ("d $ 2", "unexpected character '$'", 2),
    ("d; 1", "unexpected character ';'", 1),
    ("β - d", "write 'beta'", 0),
    ("d == 1", "unexpected character '='", 2),
    ("d***2", "unexpected '*'", 3),
    ("1e400", "decimal exponent must be at most 300", 0),
    ("d^65", "exponent 65 is too large", 2),
    ("d^-65", "exponent -65 is too large", 2),
    ("d^(100-30)", "exponent 70 is too large", 2),
    ("__import__('os')", "unknown function '__import__'", 0),
    ("os.system('ls')", "unknown name 'os'", 0),
    ("d.real", "unexpected character '.'", 1),
    ("lambda: 0", "unknown name 'lambda'", 0),
    ("'d'", "unexpected character", 0),
]


@pytest.mark.parametrize(("text", "fragment", "position"), ERRORS, ids=[t or "<empty>" for t, _, _ in ERRORS])
def test_error_messages(text: str, fragment: str, position: int) -> None:
    with pytest.raises(ExpressionError) as info:
        ex.parse(text)
    assert fragment in str(info.value)
    assert info.value.position == position
    assert f"(at character {position + 1})" in str(info.value)


def test_error_lists_the_allowed_names() -> None:
    with pytest.raises(ExpressionError, match="allowed names: d, beta, strength, exp, log, sqrt"):
        ex.parse("q")
    with pytest.raises(ExpressionError, match="allowed functions: exp, log, sqrt"):
        ex.parse("tan(d)")


def test_non_string_input() -> None:
    with pytest.raises(ExpressionError, match="must be a string"):
        ex.parse(3)  # type: ignore[arg-type]


# --------------------------------------------------------------------------------------
# Hostile input: every case fails (or passes) fast, never with a crash

HOSTILE = [
    ("(" * 1000 + "d" + ")" * 999, "nests deeper than 64"),
    ("(" * 100_000 + "d" + ")" * 100_000, "at most 2000"),
    ("d" + "+d" * 50_000, "at most 2000"),
    ("d" * 100_000, "at most 2000"),
    ("-" * 1999 + "d", "nests deeper than 64"),
    ("exp(" * 300 + "d" + ")" * 300, "nests deeper than 64"),
    ("^".join(["d"] * 500), "nests deeper than 64"),
    ("+".join(["d"] * 999), "chain of more than 200"),
    ("*".join(["(" + "+".join(["d"] * 100) + ")"] * 6), "more than 1000"),
    ("*".join(["d"] * 400), "chain of more than 200"),
    ("d^999999", "exponent 999999 is too large"),
    ("d^99999999999999999999999999", "too large"),
    ("d^-999999", "too large"),
    ("2^2^2^2^2", "exponent 65536 is too large"),
    ("((d+1)^64)^64", "degree could reach 4096"),
    ("(((d+1)^8)^8)^16", "degree could reach 1024"),
    ("((10^300)^64)^64", "exponent 300 is too large"),
    ("((1e300)^64)^64", "grows beyond"),
    ("1e999999999", "decimal exponent"),
    ("__import__('os').system('rm -rf /')", "unknown function '__import__'"),
    ("os.system('ls')", "unknown name 'os'"),
    ("().__class__.__bases__[0]", "unexpected character '.'"),
    ("()", "empty parentheses"),
    ("d\x00", "unexpected character"),
    ("exp(log(" * 40 + "d" + "))" * 40, "nests deeper than 64"),
]


@pytest.mark.parametrize(("text", "fragment"), HOSTILE, ids=[f"hostile{i}" for i in range(len(HOSTILE))])
def test_hostile_input_fails_fast(text: str, fragment: str) -> None:
    elapsed = []
    for _ in range(3):  # the best of three, so that a busy machine does not decide
        start = time.perf_counter()
        with pytest.raises(ExpressionError) as info:
            ex.parse(text)
        elapsed.append(time.perf_counter() - start)
        assert fragment in str(info.value)
    assert min(elapsed) < 0.05, f"{min(elapsed) * 1000:.1f} ms"


@pytest.mark.parametrize("text", [
    "9" * 1999,
    "(" * 64 + "d" + ")" * 64,
    "+".join(["d"] * 200),
    "-" * 63 + "d",
    "(d+1)^64*(d+2)^64*(d+3)^64*(d+4)^64*(d+5)^64*(d+6)^64*(d+7)^64*(d+8)^64",
    "exp(" * 63 + "-d" + ")" * 63,
])
def test_large_but_legal_input_is_fast(text: str) -> None:
    elapsed = []
    for _ in range(3):
        start = time.perf_counter()
        tree = ex.parse(text)
        ex.to_text(tree)
        ex.free_variables(tree)
        elapsed.append(time.perf_counter() - start)
    assert min(elapsed) < 0.05


def test_height_and_node_limits_keep_traversals_shallow() -> None:
    # The tallest accepted tree still converts to sympy and numpy without deep recursion.
    text = "+".join(["d"] * (ex.MAX_HEIGHT))
    tree = ex.parse(text)
    assert ex.node_count(tree) == 2 * ex.MAX_HEIGHT - 1
    assert ex.to_sympy(tree, {"d": sympy.Symbol("d")}) == ex.MAX_HEIGHT * sympy.Symbol("d")
    assert float(ex.evaluate(tree, {"d": 0.5})) == pytest.approx(ex.MAX_HEIGHT * 0.5)


# --------------------------------------------------------------------------------------
# sympy

d_, b_, s_ = sympy.symbols("d beta strength", positive=True)
SYMPY_CASES = [
    ("strength*(1/d^2 - 1/beta^2)", s_ * (1 / d_**2 - 1 / b_**2)),
    ("strength*(beta-d)^3", s_ * (b_ - d_) ** 3),
    ("exp(-d/0.5) - exp(-beta/0.5)", sympy.exp(-2 * d_) - sympy.exp(-2 * b_)),
    ("sqrt(beta - d)*log(d)", sympy.sqrt(b_ - d_) * sympy.log(d_)),
    ("d^0.5", sympy.sqrt(d_)),
    ("d**(1/3)", d_ ** sympy.Rational(1, 3)),
    ("0.07*d - 1e-3", sympy.Rational(7, 100) * d_ - sympy.Rational(1, 1000)),
    ("-d^2", -(d_**2)),
    ("2^d", 2**d_),
]


@pytest.mark.parametrize(("text", "expected"), SYMPY_CASES, ids=[t for t, _ in SYMPY_CASES])
def test_to_sympy_matches_sympy_built_by_hand(text: str, expected: sympy.Expr) -> None:
    got = ex.to_sympy(ex.parse(text), {"d": d_, "beta": b_, "strength": s_})
    assert sympy.simplify(got - expected) == 0
    assert not got.atoms(sympy.Float), "numbers must stay exact"


def test_to_sympy_substitutes_exact_values() -> None:
    tree = ex.parse("strength*(beta - d)^2")
    got = ex.to_sympy(tree, {"d": d_, "beta": Fraction(138, 100), "strength": sympy.Rational(1, 3)})
    assert sympy.expand(got - sympy.Rational(1, 3) * (sympy.Rational(69, 50) - d_) ** 2) == 0


def test_to_sympy_memo_records_every_subtree() -> None:
    tree = ex.parse("exp(-d) + d^2")
    memo: dict[int, object] = {}
    ex.to_sympy(tree, {"d": d_}, memo)
    assert isinstance(tree, Binary)
    assert memo[id(tree.left)] == sympy.exp(-d_)
    assert memo[id(tree.right)] == d_**2
    assert len(memo) == ex.node_count(tree)


def test_to_sympy_needs_every_variable() -> None:
    with pytest.raises(ExpressionError, match="no value given for beta"):
        ex.to_sympy(ex.parse("beta - d"), {"d": d_})


# --------------------------------------------------------------------------------------
# numpy


@pytest.mark.parametrize("text", [t for t, _ in SYMPY_CASES] + ["d^d", "1/(d + 1)^3 - beta/strength", "exp(-d^2)*sqrt(d)"])
def test_evaluate_matches_lambdify(text: str) -> None:
    tree = ex.parse(text)
    rng = np.random.default_rng(7)
    dv, bv, sv = rng.uniform(0.05, 3.0, 200), rng.uniform(0.5, 4.0, 200), rng.uniform(0.1, 2.0, 200)
    expected_fn = sympy.lambdify((d_, b_, s_), ex.to_sympy(tree, {"d": d_, "beta": b_, "strength": s_}), modules="numpy")
    with np.errstate(all="ignore"):
        expected = np.broadcast_to(expected_fn(dv, bv, sv), dv.shape)
    got = ex.evaluate(tree, {"d": dv, "beta": bv, "strength": sv})
    assert got.shape == dv.shape and got.dtype == np.float64
    np.testing.assert_allclose(got, expected, rtol=1e-10, equal_nan=True)


def test_evaluate_broadcasts_and_accepts_scalars() -> None:
    tree = ex.parse("strength*(beta - d)")
    dv = np.linspace(0, 1, 12).reshape(3, 4)
    got = ex.evaluate(tree, {"d": dv, "beta": 2.0, "strength": 3})
    np.testing.assert_allclose(got, 3 * (2.0 - dv))
    assert got.shape == (3, 4)
    assert float(ex.evaluate(ex.parse("2*3"), {})) == 6.0
    const = ex.evaluate(ex.parse("beta"), {"d": dv, "beta": 2.0})
    assert const.shape == (3, 4) and np.all(const == 2.0)
    const.flags.writeable = True  # a fresh array, not a read-only broadcast view


def test_evaluate_gives_inf_and_nan_without_warnings() -> None:
    d = {"d": np.array([0.0, 0.5, 2.0])}
    assert np.isinf(ex.evaluate(ex.parse("1/d"), d)[0])
    assert np.isnan(ex.evaluate(ex.parse("sqrt(d - 1)"), d)[1])
    assert np.isinf(ex.evaluate(ex.parse("exp(1000*d)"), d)[2])
    assert np.isnan(ex.evaluate(ex.parse("(d - 1)^0.5"), d)[1])


def test_evaluate_needs_every_variable() -> None:
    with pytest.raises(ExpressionError, match="no value given for strength"):
        ex.evaluate(ex.parse("strength*d"), {"d": 1.0})


def test_compiled_is_cached_per_tree() -> None:
    tree = ex.parse("strength/d")
    assert ex.compiled(tree) is ex.compiled(tree)
    f = ex.compile_numpy(tree)
    np.testing.assert_allclose(f(np.array([1.0, 4.0]), 1.0, 2.0), [2.0, 0.5])


def test_constant_subtrees_are_folded_once() -> None:
    f = ex.compile_numpy(ex.parse("d * exp(2) * sqrt(4)"))
    np.testing.assert_allclose(f(np.array([1.0, 2.0]), 0, 0), np.exp(2) * 2 * np.array([1.0, 2.0]))


# --------------------------------------------------------------------------------------
# Text, variables, substitution


def test_to_text_is_canonical() -> None:
    assert ex.to_text(ex.parse("strength*(beta-d)**3")) == "strength*(beta - d)^3"
    assert ex.to_text(ex.parse("d**-2")) == "d^(-2)"
    assert ex.to_text(ex.parse("((d))")) == "d"
    assert ex.to_text(ex.parse("(-d)^2")) == "(-d)^2"
    assert ex.to_text(ex.parse("-(d^2)")) == "-d^2"
    assert ex.to_text(ex.parse("1e-3 + 1.50")) == "0.001 + 1.5"
    assert ex.to_text(ex.parse("1e30")) == "1e30"
    assert ex.to_text(ex.parse("d - (1 - d)")) == "d - (1 - d)"
    assert ex.to_text(ex.parse("d + (1 + d)")) == "d + (1 + d)"
    assert ex.to_text(ex.parse("d/(2*d)")) == "d/(2*d)"


def test_free_variables() -> None:
    assert ex.free_variables(ex.parse("strength*exp(-d)")) == {"strength", "d"}
    assert ex.free_variables(ex.parse("2 + 3")) == frozenset()


def test_substitute_exact() -> None:
    tree = ex.substitute_exact(ex.parse("strength*(beta - d)"), Fraction(1, 3), Fraction(-2))
    assert ex.free_variables(tree) == {"d"}
    assert ex.to_text(tree) == "-2*(1/3 - d)"
    assert ex.to_sympy(tree, {"d": d_}) == -2 * (sympy.Rational(1, 3) - d_)
    again = ex.parse(ex.to_text(tree))
    assert sympy.expand(ex.to_sympy(again, {"d": d_}) - ex.to_sympy(tree, {"d": d_})) == 0


# --------------------------------------------------------------------------------------
# Round trips (hypothesis)

numbers = st.one_of(
    st.integers(min_value=0, max_value=1000).map(Fraction),
    st.tuples(st.integers(0, 10**6), st.integers(0, 8)).map(lambda t: Fraction(t[0], 10 ** t[1])),
    st.tuples(st.integers(1, 99), st.integers(20, 60)).map(lambda t: Fraction(t[0] * 10 ** t[1])),
)
leaves = st.one_of(numbers.map(Num), st.sampled_from(["d", "beta", "strength"]).map(Var))
small_exponents = st.one_of(st.sampled_from(["0", "1", "2", "0.5"]).map(lambda s: Num(Fraction(s))),
                            st.sampled_from(["d", "beta"]).map(Var))


def _extend(children: st.SearchStrategy[ex.Node]) -> st.SearchStrategy[ex.Node]:
    return st.one_of(
        st.builds(Unary, st.sampled_from("+-"), children),
        st.builds(Binary, st.sampled_from("+-*/"), children, children),
        st.builds(lambda b, e, neg: Binary("^", b, Unary("-", e) if neg else e), children, small_exponents, st.booleans()),
        st.builds(Call, st.sampled_from(["exp", "log", "sqrt"]), children),
    )


trees = st.recursive(leaves, _extend, max_leaves=8)


@given(trees)
def test_to_text_round_trips(tree: ex.Node) -> None:
    text = ex.to_text(tree)
    assert ex.parse(text) == tree
    assert ex.to_text(ex.parse(text)) == text


@st.composite
def texts(draw: st.DrawFn, depth: int = 0) -> str:
    """Well-formed expression text with free spacing, redundant parentheses and both power signs."""
    sp = draw(st.sampled_from(["", " ", "  "]))
    if depth >= 3 or draw(st.integers(0, 3)) == 0:
        atom = draw(st.one_of(st.sampled_from(["d", "beta", "strength", "0.5", "2", "1e-3", "3.25", ".5"]),
                              st.integers(0, 99).map(str)))
        return f"({atom})" if draw(st.booleans()) and draw(st.booleans()) else atom
    kind = draw(st.integers(0, 4))
    a = draw(texts(depth + 1))
    if kind == 0:
        return f"{draw(st.sampled_from('+-'))}{sp}{a}"
    if kind == 1:
        return f"{draw(st.sampled_from(['exp', 'log', 'sqrt']))}({sp}{a}{sp})"
    if kind == 2:
        return f"({a})"
    if kind == 3:
        return f"({a}){sp}{draw(st.sampled_from(['^', '**']))}{sp}{draw(st.sampled_from(['2', '-1', '0.5', 'd', '(-3)']))}"
    b = draw(texts(depth + 1))
    return f"{a}{sp}{draw(st.sampled_from('+-*/'))}{sp}{b}"


@given(texts())
def test_random_text_parses_and_round_trips(text: str) -> None:
    tree = ex.parse(text)
    canonical = ex.to_text(tree)
    assert ex.parse(canonical) == tree
    # The same text, read by sympy's own reader only here in the test, means the same thing.
    symbols = {"d": d_, "beta": b_, "strength": s_}
    theirs = sympy.sympify(text.replace("^", "**"), locals=dict(symbols, exp=sympy.exp, log=sympy.log, sqrt=sympy.sqrt), rational=True)
    ours = ex.to_sympy(tree, symbols)
    assert ours == theirs or sympy.simplify(ours - theirs) == 0
