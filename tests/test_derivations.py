"""Tests of the derivations of Eqs. 5-18, the formula cache and ``encapverify derive``."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import mpmath
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from encapverify import _formulas, cli, derivations
from encapverify.derivations import (
    CHECKER_SYMBOLS,
    FORMULA_NAMES,
    checker_formulas,
    derive_all,
    sympy_from_tree,
    tree_from_sympy,
    verify_identity,
    verify_implication,
)
from tests.oracle import mp_eval

ROOT = Path(__file__).resolve().parent.parent
mpmath.mp.dps = 50

# The reference design (examples/reference.toml): r_r = 1/2, r_r^safe = 13/10, p = 8,
# d_max = 7/100, beta_r = 138/100, r_g^encap = 214/100.
REF = {
    "r_r": mpmath.mpf(1) / 2,
    "r_s": mpmath.mpf(13) / 10,
    "c": mpmath.cos(mpmath.pi / 8),
    "d_max": mpmath.mpf(7) / 100,
    "beta_r": mpmath.mpf(138) / 100,
    "R": mpmath.mpf(214) / 100,
}


def walk(tree: tuple):
    yield tree
    if tree[0] in ("add", "mul"):
        for kid in tree[1:]:
            yield from walk(kid)
    elif tree[0] in ("pow", "sqrt", "acos"):
        yield from walk(tree[1])


# --------------------------------------------------------------------------------------------
# The derivations


def test_every_derivation_verifies():
    ds = derive_all()
    assert [dv.id for dv in ds] == ["eq5", "eq6", "eq9_eq12", "eq10", "eq14", "eq16", "eq17", "eq18", "v2_influence"]
    for dv in ds:
        assert dv.steps, dv.id
        for step in dv.steps:
            assert step.verified, (dv.id, step.text, step.detail)
            assert step.method in ("sympy", "z3", "z3 (uninterpreted B)")
            assert step.claim not in ("True", "False"), (dv.id, step.text)
        assert dv.verified and not dv.unverified


def test_results_feed_the_next_derivation():
    by = {dv.id: dv for dv in derive_all()}
    assert by["eq6"].result["closest_source"] == r_r_c_plus_root()
    assert by["eq16"].result["beta_r_lower"] == 2 * derivations.d_max + by["eq10"].result["sensor_distance"]
    f = checker_formulas()
    assert f["sensor_distance"] is by["eq10"].result["sensor_distance"]
    assert f["d_max_bound"] is by["eq17"].result["d_max_bound"]
    assert f["capacity_cos"] is by["eq18"].result["capacity_cos"]


def r_r_c_plus_root():
    r_r, c, d_k = derivations.r_r, derivations.c, derivations.d_k
    return r_r * c + sp.sqrt(d_k**2 - r_r**2 * (1 - c**2))


def test_notes_on_the_paper():
    by = {dv.id: dv for dv in derive_all()}
    assert any("d_k < r_r" in n for n in by["eq5"].notes)
    assert any("r_s^safe >= r_r cos(pi/p)" in n for n in by["eq10"].notes)
    assert any("upper end first" in n for n in by["eq9_eq12"].notes)
    assert any("imprecision" in n for n in by["eq14"].notes)
    assert any("p >= 3 is necessary" in n for n in by["eq17"].notes)
    assert any("undefined" in n for n in by["eq18"].notes)


def test_checker_formulas_symbols():
    f = checker_formulas()
    assert tuple(f) == FORMULA_NAMES
    for name, e in f.items():
        assert {s.name for s in e.free_symbols} <= set(CHECKER_SYMBOLS), name


# --------------------------------------------------------------------------------------------
# Independent numbers: the paper's formulas typed afresh and evaluated with mpmath


def paper_values(v: dict[str, mpmath.mpf]) -> dict[str, mpmath.mpf]:
    root = mpmath.sqrt(v["r_s"] ** 2 + v["r_r"] ** 2 - 2 * v["r_r"] * v["r_s"] * v["c"])
    cap = 1 - (v["beta_r"] + v["r_r"]) ** 2 / (2 * v["R"] ** 2)
    return {
        "sensor_distance": root,
        "threshold_distance": v["d_max"] + root,
        "beta_r_lower": (v["d_max"] + root) + v["d_max"],
        "beta_r_upper": v["r_s"] + v["r_r"] * v["c"],
        "d_max_bound": (v["r_s"] + v["r_r"] * v["c"]) / 2 - root / 2,
        "capacity_cos": cap,
        "annulus_min": v["r_s"] + 2 * v["d_max"],
        "n0": 2 * mpmath.pi / mpmath.acos(cap),
    }


def test_cached_formulas_at_reference_values():
    got = {name: mp_eval(_formulas.FORMULAS[name], REF) for name in FORMULA_NAMES}
    want = paper_values(REF)
    for name in FORMULA_NAMES:
        assert abs(got[name] - want[name]) < mpmath.mpf(10) ** -45, name
    assert str(got["d_max_bound"]).startswith("0.451156956")
    assert str(got["beta_r_lower"]).startswith("0.999625853")
    assert str(got["beta_r_upper"]).startswith("1.761939766")
    assert str(got["n0"]).startswith("6.908")


@given(
    st.fractions(min_value=Fraction(1, 10), max_value=3),
    st.fractions(min_value=2, max_value=10),
    st.integers(min_value=3, max_value=40),
    st.fractions(min_value=0, max_value=1),
    st.fractions(min_value=1, max_value=4),
)
def test_cached_formulas_match_the_paper_anywhere(r_r, ratio, p_, dm, rr):
    v = {"r_r": mpmath.mpf(r_r.numerator) / r_r.denominator}
    v["r_s"] = v["r_r"] * (mpmath.mpf(ratio.numerator) / ratio.denominator)
    v["c"] = mpmath.cos(mpmath.pi / p_)
    v["d_max"] = mpmath.mpf(dm.numerator) / dm.denominator
    v["beta_r"] = v["r_r"] * 2
    v["R"] = (v["beta_r"] + v["r_r"]) * (mpmath.mpf(rr.numerator) / rr.denominator)
    want = paper_values(v)
    for name in FORMULA_NAMES:
        got = mp_eval(_formulas.FORMULAS[name], v)
        assert abs(got - want[name]) <= mpmath.mpf(10) ** -40 * (1 + abs(want[name])), name


@given(st.fractions(min_value=Fraction(1, 20), max_value=2), st.fractions(min_value=Fraction(1, 20), max_value=10),
       st.fractions(min_value=-1, max_value=1))
def test_positivity_threshold_of_eq17(r_r, r_s, c):
    """Eq. 17's bound is positive iff c > c^* (derived), checked on the bound itself."""
    by = {dv.id: dv for dv in derive_all()}
    v = {"r_r": mpmath.mpf(r_r.numerator) / r_r.denominator, "r_s": mpmath.mpf(r_s.numerator) / r_s.denominator,
         "c": mpmath.mpf(c.numerator) / c.denominator}
    if v["r_s"] + v["r_r"] * v["c"] <= 0:
        return
    bound = paper_values({**v, "d_max": 0, "beta_r": 1, "R": 1})["d_max_bound"]
    c_star = mp_eval(tree_from_sympy(by["eq17"].result["positivity_threshold"]), v)
    if abs(v["c"] - c_star) < mpmath.mpf(10) ** -30:
        return
    assert (bound > 0) == (v["c"] > c_star)


def test_eq14_solution_set_against_eq13():
    """The derived [lower, upper] is exactly where Eq. 13 holds; d = 0 can violate it."""
    by = {dv.id: dv for dv in derive_all()}
    lower, upper = by["eq14"].result["step_lower"], by["eq14"].result["step_upper"]
    names = ("r_r", "r_s", "d_max", "d_l", "delta")
    f_lo = sp.lambdify([derivations.SYMBOLS[n] for n in names], lower, "mpmath")
    f_up = sp.lambdify([derivations.SYMBOLS[n] for n in names], upper, "mpmath")

    def eq13(d, r_r, r_s, d_max, d_l, delta):
        return d_l - mpmath.sqrt(d**2 + r_r**2 - 2 * d * r_r * mpmath.cos(delta)) - (r_s + d_max)

    args = (mpmath.mpf("0.5"), mpmath.mpf("1.3"), mpmath.mpf("0.07"), mpmath.mpf("1.6"), mpmath.mpf("0.3"))
    lo, up = f_lo(*args), f_up(*args)
    assert 0 < lo < up  # m = 1.6 - 1.37 = 0.23 < r_r and cos(0.3) > 0: the paper's imprecision
    assert eq13(0, *args) < 0
    for w in (0, mpmath.mpf(1) / 3, mpmath.mpf(1) / 2, 1):
        assert eq13(lo + w * (up - lo), *args) >= -mpmath.mpf(10) ** -40
    for d in (lo - mpmath.mpf("0.001"), up + mpmath.mpf("0.001")):
        assert eq13(d, *args) < 0


def test_eq9_eq12_ranges_numerically():
    by = {dv.id: dv for dv in derive_all()}
    res = by["eq9_eq12"].result
    a_, phi_ = sp.pi / 5, sp.Rational(7, 10)
    for key, sign in (("att", 1), ("avo", -1)):
        lo = res[f"theta_{key}_lower"].subs({derivations.a: a_, derivations.phi: phi_})
        hi = res[f"theta_{key}_upper"].subs({derivations.a: a_, derivations.phi: phi_})
        for i in range(5):
            th = lo + (hi - lo) * sp.Rational(i, 4)
            for j in range(5):
                ps = phi_ - a_ + 2 * a_ * sp.Rational(j, 4)
                assert sign * sp.N(sp.cos(th - ps), 30) >= -1e-25


# --------------------------------------------------------------------------------------------
# Verification catches wrong steps


def test_wrong_identity_is_not_verified():
    rs = checker_formulas()["sensor_distance"]
    r_r, r_s, c = derivations.r_r, derivations.r_s, derivations.c
    assert verify_identity(rs**2, r_s**2 + r_r**2 - 2 * r_r * r_s * c).verified
    wrong = verify_identity(rs**2, r_s**2 + r_r**2 - r_r * r_s * c)
    assert not wrong.verified and "not 0" in wrong.detail


def test_false_inequality_is_refuted_with_a_counterexample():
    r_r, r_s, c = derivations.r_r, derivations.r_s, derivations.c
    bound = checker_formulas()["d_max_bound"]
    assert verify_implication([c >= sp.Rational(1, 2), c <= 1, r_s >= 2 * r_r], bound > 0).verified
    wrong = verify_implication([c >= 0, c <= 1, r_s >= 2 * r_r], bound > 0)  # fails at p = 2
    assert not wrong.verified and "counterexample" in wrong.detail


def test_unjustified_square_root_is_not_verified():
    x = sp.Symbol("x", real=True)
    out = verify_implication([], sp.sqrt(x) >= 0)
    assert not out.verified and "side condition" in out.detail
    assert verify_implication([x >= 0], sp.sqrt(x) >= 0).verified


def test_perturbed_eq16_fails_the_eq17_derivation():
    by = {dv.id: dv for dv in derive_all()}
    eq16 = by["eq16"].result["eq16"]
    wrong = sp.StrictLessThan(eq16.lhs + derivations.d_max, eq16.rhs)  # 3 d_max instead of 2 d_max
    dv = derivations.derive_eq17(wrong)
    assert not dv.verified
    assert any("as printed" in s.text for s in dv.unverified)


def test_perturbed_eq6_fails_the_eq10_derivation():
    r_r, c, d_k = derivations.r_r, derivations.c, derivations.d_k
    wrong = r_r * c + sp.sqrt(d_k**2 - r_r**2 * (1 - c))  # sin^2 replaced by 1 - c
    dv = derivations.derive_eq10(wrong)
    assert not dv.verified


def test_perturbed_eq5_fails_the_eq6_derivation():
    r_r, d_k, alpha = derivations.r_r, derivations.d_k, derivations.alpha
    wrong = r_r * sp.cos(alpha) + sp.sqrt(d_k**2 - r_r**2 * sp.sin(alpha))
    assert not derivations.derive_eq6(wrong).verified


def test_cache_refuses_unverified_derivations():
    by = {dv.id: dv for dv in derive_all()}
    eq16 = by["eq16"].result["eq16"]
    bad = derivations.derive_eq17(sp.StrictLessThan(eq16.lhs + derivations.d_max, eq16.rhs))
    ds = tuple(bad if dv.id == "eq17" else dv for dv in derive_all())
    with pytest.raises(ValueError, match="unverified"):
        derivations.render_formulas_module(ds)


# --------------------------------------------------------------------------------------------
# The cache


def test_cache_is_fresh():
    """CI gate: the committed encapverify/_formulas.py computes what a fresh derivation derives."""
    assert derivations.formulas_differences(_formulas.FORMULAS) == [], "run: python -m encapverify.reporting --regenerate"
    assert derivations.formulas_digest(_formulas.FORMULAS) == _formulas.SOURCE_DIGEST


def test_a_changed_formula_is_stale_and_a_reordered_one_is_not():
    reordered = dict(_formulas.FORMULAS)
    tree = reordered["beta_r_upper"]
    assert tree[0] == "add"
    reordered["beta_r_upper"] = (tree[0], *reversed(tree[1:]))
    assert derivations.formulas_differences(reordered) == []
    changed = dict(_formulas.FORMULAS)
    changed["beta_r_upper"] = ("add", tree, ("rat", 1, 1000))
    assert derivations.formulas_differences(changed) == [
        f"beta_r_upper: cached {derivations.sympy_from_tree(changed['beta_r_upper'])}, "
        f"derived {derivations.sympy_from_tree(tree)}"]


def test_cached_formulas_equal_the_derivation_results():
    f = checker_formulas()
    assert tuple(_formulas.FORMULAS) == FORMULA_NAMES
    for name in FORMULA_NAMES:
        back = sympy_from_tree(_formulas.FORMULAS[name])
        assert back == f[name], name
        assert sp.simplify(back - f[name]) == 0


def test_cache_trees_use_only_the_documented_nodes():
    for name, tree in _formulas.FORMULAS.items():
        for node in walk(tree):
            tag = node[0]
            assert tag in ("sym", "rat", "add", "mul", "pow", "sqrt", "acos", "pi"), (name, tag)
            if tag == "sym":
                assert node[1] in CHECKER_SYMBOLS and len(node) == 2
            elif tag == "rat":
                assert isinstance(node[1], int) and isinstance(node[2], int) and node[2] > 0 and len(node) == 3
            elif tag == "pow":
                assert isinstance(node[2], int) and len(node) == 3
            elif tag in ("add", "mul"):
                assert len(node) >= 3
            elif tag == "acos":
                assert name == "n0"
            elif tag == "pi":
                assert node == ("pi",)


def test_tree_round_trip_and_errors():
    r_r, r_s, c = derivations.r_r, derivations.r_s, derivations.c
    samples = [
        1 / sp.sqrt(r_s**2 + r_r),
        sp.Rational(-3, 7) * r_r**-2 + c,
        2 * sp.pi / sp.acos(1 - r_r / r_s),
        sp.sqrt(r_s) ** 3,
    ]
    for e in samples[:3]:
        assert sympy_from_tree(tree_from_sympy(e)) == e
    assert tree_from_sympy(1 / sp.sqrt(r_s)) == ("pow", ("sqrt", ("sym", "r_s")), -1)
    assert tree_from_sympy(sp.Rational(5, 3)) == ("rat", 5, 3)
    with pytest.raises(ValueError, match="exponent"):
        tree_from_sympy(samples[3])
    with pytest.raises(ValueError):
        tree_from_sympy(sp.Float("0.5") * r_r)
    with pytest.raises(ValueError):
        tree_from_sympy(sp.cos(r_r))
    values = {"r_r": sp.Rational(1, 2), "r_s": sp.Rational(13, 10), "c": sp.cos(sp.pi / 8)}
    assert sympy_from_tree(tree_from_sympy(r_s + r_r * c), values) == sp.Rational(13, 10) + sp.cos(sp.pi / 8) / 2


@pytest.mark.slow
def test_cache_does_not_depend_on_the_hash_seed():
    """The whole pipeline, rerun under another hash seed, still gives the committed cache."""
    env = {"PYTHONHASHSEED": "1", "PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-m", "encapverify.derivations", "--check"], capture_output=True,
                         text=True, cwd=ROOT, env=env)
    assert out.returncode == 0, out.stderr


def test_cache_imports_without_sympy():
    code = "import sys, encapverify._formulas; print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "False"


# --------------------------------------------------------------------------------------------
# The command


def run_cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = cli.main(list(argv), out, err)
    return code, out.getvalue(), err.getvalue()


def test_derive_json():
    code, out, _ = run_cli("derive", "--format", "json")
    assert code == 0
    data = json.loads(out)
    assert data["verified"] is True
    eqs = {n for dv in data["derivations"] for n in dv["equations"]}
    assert {6, 9, 10, 12, 14, 16, 17, 18} <= eqs
    for dv in data["derivations"]:
        assert dv["steps"] and all(s["verified"] is True for s in dv["steps"])
        assert all(isinstance(s["method"], str) and s["method"] for s in dv["steps"])
        assert isinstance(dv["notes"], list)
    eq17 = next(dv for dv in data["derivations"] if dv["id"] == "eq17")
    assert "d_max_bound" in eq17["result"] and eq17["notes"]


def test_derive_text_and_latex():
    code, out, _ = run_cli("derive")
    assert code == 0
    for label in ("Eq. 6:", "Eqs. 9, 12:", "Eq. 10:", "Eq. 14:", "Eq. 16:", "Eq. 17:", "Eq. 18:", "notes on the paper"):
        assert label in out
    n_steps = sum(len(dv.steps) for dv in derive_all())
    assert f"{n_steps} of {n_steps} steps verified" in out
    code, tex, _ = run_cli("derive", "--format", "latex")
    assert code == 0
    assert tex.startswith(r"\documentclass") and tex.rstrip().endswith(r"\end{document}")
    assert tex.count(r"\begin{enumerate}") == tex.count(r"\end{enumerate}") == len(derive_all())


def test_derive_exits_1_on_an_unverified_step(monkeypatch):
    by = {dv.id: dv for dv in derive_all()}
    eq16 = by["eq16"].result["eq16"]
    bad = derivations.derive_eq17(sp.StrictLessThan(eq16.lhs + derivations.d_max, eq16.rhs))
    monkeypatch.setattr(derivations, "derive_all", lambda progress=None: (bad,))
    code, out, err = run_cli("derive", "--format", "json")
    assert code == 1
    assert json.loads(out)["verified"] is False
    assert "not verified" in err
