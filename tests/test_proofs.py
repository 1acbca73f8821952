"""The proof obligations: re-decided from their SMT-LIB files alone, wrong variants refuted,
counterexamples checked exactly, hypotheses not vacuous, the prove command's contract."""

from __future__ import annotations

import io
import json
import math
import shutil
from concurrent.futures import ThreadPoolExecutor
from fractions import Fraction
from pathlib import Path

import mpmath
import pytest
import sympy as sp

from encapverify import proofs
from encapverify.cli import main

PROOFS = Path(__file__).resolve().parent.parent / "proofs"
RECORD = json.loads((PROOFS / "status.json").read_text())


def test_committed_files_are_fresh():
    files = proofs.artefacts()
    stale = proofs.stale_files(PROOFS)
    assert stale == [], f"review, then regenerate with `python -m encapverify.reporting --regenerate`: {stale}"
    extra = {p.name for p in PROOFS.iterdir()} - set(files)
    assert extra == set()


def test_comparison_ignores_only_sympy_closed_forms():
    row = "| `c` | 0.92387953 (= sqrt(sqrt(2) + 2)/2) |"
    assert proofs.comparable(row) == "| `c` | 0.92387953 |"
    assert proofs.comparable(row) == proofs.comparable("| `c` | 0.92387953 (= sqrt(2 + sqrt(2))/2) |")
    assert proofs.comparable(row) != proofs.comparable("| `c` | 0.92387954 (= sqrt(2 + sqrt(2))/2) |")
    root = "| `x` | 1.3247180 (root of x**3 - x - 1) |"
    assert proofs.comparable(root) == "| `x` | 1.3247180 |"
    assert proofs.comparable("the claim (= what it says) holds") == "the claim (= what it says) holds"


def test_every_claim_of_the_brief_is_covered():
    ids = set(RECORD)
    for need in ("v1.reading", "v1.estimate", "eq9.attraction", "eq12.avoidance", "eq14.solution_set",
                 "eq10.point", "eq10.line", "eq16.substitution", "eq17.nonempty", "eq17.p_le_2",
                 "eq17.positive", "v3.upper", "eq18.outer", "eq18.anywhere", "eq17.family", "eq14.sign",
                 "eq13.feasible"):
        assert need in ids
    assert RECORD == {o.id: o.expected for o in proofs.OBLIGATIONS}


def _decide_file(name: str) -> tuple[str, proofs.Result]:
    text = (PROOFS / f"{name}.smt2").read_text()
    status, cx, blocks, detail = proofs.decide_text(text, timeout=60)
    return name, proofs.Result(name, "", status, cx, 0.0, blocks, detail)


def test_every_obligation_redecided_from_its_file_alone():
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = dict(pool.map(_decide_file, RECORD))
    wrong = {k: (r.status, r.detail) for k, r in results.items() if r.status != RECORD[k]}
    assert wrong == {}
    for k, r in results.items():
        if r.status == "refuted":
            assert r.counterexample, k


@pytest.mark.parametrize("ob", [o for o in proofs.OBLIGATIONS if o.wrong is not None], ids=lambda o: o.id)
def test_wrong_variant_is_refuted(ob):
    """Every block of a wrong variant is refuted, not only one: each nudges its own step."""
    text = proofs.script([f"{ob.id} wrong variant"], ob.wrong())
    status, cx, blocks, detail = proofs.decide_text(text, timeout=60)
    assert status == "refuted", detail
    assert cx
    assert [(b.label, b.status) for b in blocks if b.status != "refuted"] == []


@pytest.mark.parametrize("ob", [o for o in proofs.OBLIGATIONS if o.expected == "proved" and len(o.build()) > 1],
                         ids=lambda o: o.id)
def test_every_block_of_a_proved_claim_has_a_wrong_variant(ob):
    """A proved obligation of several blocks has a wrong variant for each block (by label), so that no
    link of a chain that names a block (eq8.step.worst's edge, annulus.keep's avoid) goes untested:
    before, eq8.step.worst's nudged only its step block, and dead.pair's one block of eleven."""
    wrong = {b.label for b in ob.wrong()}
    assert [b.label for b in ob.build() if b.label not in wrong] == []


def test_every_proved_claim_has_a_wrong_variant_and_every_refuted_one_a_witness():
    for o in proofs.OBLIGATIONS:
        if o.expected == "proved":
            assert o.wrong is not None, o.id
        else:
            assert o.witness is not None, o.id


@pytest.mark.parametrize("ob", [o for o in proofs.OBLIGATIONS if o.witness is not None], ids=lambda o: o.id)
def test_witness_is_an_exact_counterexample(ob):
    ok, why = proofs.check_witness(ob)
    assert ok, why


@pytest.mark.parametrize("ob", [o for o in proofs.OBLIGATIONS if o.expected == "proved"], ids=lambda o: o.id)
def test_hypotheses_are_satisfiable(ob):
    blocks = ob.blocks()
    for b in blocks[:3] + blocks[-1:]:
        answers, _ = proofs.run_z3(b.vacuity_text(), 30)
        assert answers and answers[0].status == "sat", f"{ob.id} {b.label}: hypotheses contradictory"


def test_witness_with_claim_true_is_rejected():
    # the reference file's robot 2.0 from the target: not triggered, so the v5.annulus witness breaks
    ob = proofs.BY_ID["v5.annulus"]
    blk = proofs.split_script(ob.smt2())[0]
    values = ob.witness()
    values["D"] = sp.Rational(209, 100)
    values["t"] = sp.Rational(159, 100)
    values["d"] = sp.Rational(1, 100)
    ok, why = proofs.holds_at(blk, values)
    assert not ok and "false" in why


def test_recheck_rejects_a_wrong_model():
    text = proofs.script([], [_square_block()])
    blk = proofs.split_script(text)[0]
    good = proofs.parse_sexprs("((define-fun x () Real (root-obj (+ (^ x 2) (- 2)) 2)) (define-fun y () Real 1.0))")[0]
    bad = proofs.parse_sexprs("((define-fun x () Real (/ 141421.0 100000.0)) (define-fun y () Real 1.0))")[0]
    assert proofs.recheck(blk, good)[0]
    ok, _shown, why = proofs.recheck(blk, bad)
    assert not ok and why


def _square_block() -> proofs.Block:
    b = proofs.Block()
    x, y = b.reals("x y")
    b.assume(proofs.eq(x * x, 2))
    b.assume(x > 0)
    b.claim(x * y <= 1)
    return b


def test_decide_text_finds_sat_and_unsat():
    status, cx, _, _ = proofs.decide_text(proofs.script([], [_square_block()]))
    assert status == "refuted"
    assert cx is not None and cx["x"].startswith("1.414213")


def test_sign_of_algebraic_numbers():
    s2 = sp.sqrt(2)
    assert proofs.sign(s2 * s2 - 2) == 0
    assert proofs.sign(sp.CRootOf(sp.Poly(sp.Symbol("x") ** 2 - 2), 1) - s2) == 0
    assert proofs.sign(sp.sqrt(2) + sp.sqrt(3) - sp.sqrt(10)) == -1  # 3.1462... < 3.1623...
    assert proofs.sign(sp.Rational(1, 10**40)) == 1


@pytest.mark.parametrize("p", [3, 4, 5, 7, 8, 12, 31, 64])
def test_cos_pi_over_p_is_isolated(p):
    coeffs, lo, hi = proofs.cos_pi_over(p)
    with mpmath.workdps(60):
        c = mpmath.cos(mpmath.pi / p)
        tol = mpmath.mpf(10) ** -50
        assert mpmath.mpf(lo.numerator) / lo.denominator - tol <= c <= mpmath.mpf(hi.numerator) / hi.denominator + tol
        value = sum(k * c ** (len(coeffs) - 1 - i) for i, k in enumerate(coeffs))
        assert abs(value) < mpmath.mpf(10) ** -40
    assert hi - lo < Fraction(1, 10**8)
    x = sp.Symbol("x")
    P = sp.Poly(coeffs, x)
    assert P.count_roots(sp.Rational(lo.numerator, lo.denominator), sp.Rational(hi.numerator, hi.denominator)) == 1
    assert len(sp.factor_list(P.as_expr())[1]) == 1  # irreducible
    assert P.degree() == (sp.totient(2 * p) // 2)


def test_families_cover_p_3_to_64():
    blocks = proofs.BY_ID["eq17.family"].blocks()
    assert [b.label for b in blocks] == [f"p={p}" for p in range(3, 65)]


def test_prove_json_contract():
    out, err = io.StringIO(), io.StringIO()
    rc = main(["prove", "--obligation", "eq17.p3", "--obligation", "eq14.solution_set", "--format", "json"], out, err)
    assert rc == 0, err.getvalue()
    data = json.loads(out.getvalue())
    rows = {r["id"]: r for r in data["obligations"]}
    assert set(rows) == {"eq17.p3", "eq14.solution_set"}
    assert rows["eq17.p3"]["status"] == "proved" and rows["eq17.p3"]["counterexample"] is None
    assert rows["eq14.solution_set"]["status"] == "refuted" and rows["eq14.solution_set"]["counterexample"]
    assert set(rows["eq17.p3"]) == {"id", "paper", "category", "status", "counterexample", "seconds"}
    assert rows["eq17.p3"]["paper"].startswith("Lemma V.3")
    assert rows["eq17.p3"]["category"] == "proof" and rows["eq14.solution_set"]["category"] == "stated"


def test_prove_exits_1_when_a_status_changes(tmp_path):
    d = tmp_path / "proofs"
    shutil.copytree(PROOFS, d)
    record = json.loads((d / "status.json").read_text())
    record["eq14.solution_set"] = "proved"
    (d / "status.json").write_text(json.dumps(record))
    out, err = io.StringIO(), io.StringIO()
    rc = main(["prove", "--dir", str(d), "--obligation", "eq14.solution_set"], out, err)
    assert rc == 1
    assert "eq14.solution_set is refuted, recorded as proved" in err.getvalue()


def test_prove_exits_3_on_unknown_and_notes_edited_files(tmp_path):
    d = tmp_path / "proofs"
    shutil.copytree(PROOFS, d)
    # an obligation the solver cannot answer in a millisecond
    (d / "eq17.family.smt2").write_text((d / "eq17.family.smt2").read_text() + "\n")
    out, err = io.StringIO(), io.StringIO()
    rc = main(["prove", "--dir", str(d), "--obligation", "eq17.family", "--timeout", "0.001"], out, err)
    assert rc == 3, out.getvalue()
    assert "unknown" in out.getvalue()
    assert "differs from the generator" in err.getvalue()


def test_prove_rejects_unknown_obligation():
    out, err = io.StringIO(), io.StringIO()
    assert main(["prove", "--obligation", "no.such"], out, err) == 2
    assert "no such obligation" in err.getvalue()


def test_v5_witness_is_the_reference_design():
    """The v5.annulus counterexample uses examples/reference.toml's numbers, recomputed in floats."""
    from encapverify.params import load

    prm = load(Path(__file__).resolve().parent.parent / "examples" / "reference.toml")
    r, t = prm.robot, prm.targets[0]
    alpha = math.radians(float(prm.robot.half_max_gap_deg()))
    g = math.sqrt(float(t.r_safe) ** 2 + float(r.radius) ** 2 - 2 * float(r.radius) * float(t.r_safe) * math.cos(alpha))
    trigger = float(r.d_max) + g
    D = 2.1
    assert D - float(r.radius) <= trigger  # a sensor pointing at the target triggers avoidance
    assert float(t.r_safe) < D <= float(t.r_encap)
    assert D + float(r.d_max) > float(t.r_encap)  # one step straight out leaves the annulus
    w = proofs.BY_ID["v5.annulus"].witness()
    assert w["R"] == sp.Rational(str(t.r_encap)) and w["dm"] == sp.Rational(str(r.d_max))


def test_audit_is_fresh():
    from encapverify import audit

    text = audit.render()
    assert proofs.comparable(audit.AUDIT.read_text()) == proofs.comparable(text), \
        "review, then regenerate with `python -m encapverify.reporting --regenerate`"


def test_audit_states_every_failure_with_its_counterexample():
    from encapverify import audit

    text = audit.render()
    for o in proofs.OBLIGATIONS:
        assert f"`{o.id}`" in text
        if o.expected == "refuted":
            assert f"### `{o.id}`" in text
            assert f"> {o.quote}" in text and f"**Severity: {o.severity}.** {o.severity_note}" in text
            for f in audit.CORRECTIONS[o.id]:
                assert proofs.BY_ID[f].expected == "proved"
    claims, remarks = text.split("## Stronger readings kept as remarks")
    for o in proofs.OBLIGATIONS:
        if o.expected == "refuted":
            assert (f"### `{o.id}`" in remarks) == (o.category == "not_claimed"), o.id
    assert "Lemma V.5 (2)'s bound is too small" in text


def test_every_obligation_has_a_category_and_every_refuted_one_its_words_and_severity():
    for o in proofs.OBLIGATIONS:
        assert o.category in proofs.CATEGORIES, o.id
        assert o.kind == o.category
        if o.expected == "refuted":
            assert o.category not in ("corrected", "tightness"), o.id
            assert o.quote.strip() and o.section.startswith("Sec. "), o.id
            assert "$" not in o.quote and "\\" not in o.quote, o.id  # LaTeX markup cleaned
            assert o.severity in proofs.SEVERITIES and o.severity_note.strip(), o.id
            md = proofs.markdown(o)
            assert f"`{o.category}`" in md and f"> {o.quote}" in md and f"**{o.severity}**" in md
        else:
            assert not o.severity, o.id
    assert set(proofs.SEVERITIES) == {"collision", "deadlock", "missed encapsulation", "nothing"}
    assert set(proofs.CATEGORIES) == {"stated", "proof", "implicit", "not_claimed", "corrected", "tightness"}


def test_headline_counts_failures_per_category_and_not_the_remarks():
    from encapverify import audit

    obs = proofs.OBLIGATIONS
    n = {c: sum(o.category == c for o in obs) for c in proofs.CATEGORIES}
    bad = {c: sum(o.category == c and o.expected == "refuted" for o in obs) for c in proofs.CATEGORIES}
    assert bad["not_claimed"] > 0 and bad["corrected"] == bad["tightness"] == 0
    against = [o for o in obs if o.expected == "refuted" and o.category in ("stated", "proof", "implicit")]
    assert len(against) == bad["stated"] + bad["proof"] + bad["implicit"]

    def fail(k: int) -> str:
        return f"{k} {'fails' if k == 1 else 'fail'}"

    head = audit.headline()
    assert head.startswith(f"Of {n['stated']} claims the paper states, {fail(bad['stated'])}; of {n['proof']} steps its "
                           f"proofs rely on, {fail(bad['proof'])}; of {n['implicit']} conditions the algorithm needs "
                           f"and the paper leaves implicit, {fail(bad['implicit'])}; {bad['not_claimed']} stronger")
    assert f"Of those {len(against)} failures, " in head
    assert f"{sum(o.severity == 'collision' for o in against)} can let robots collide" in head
    assert "**In short.** " + head in audit.render()
    # a remark refuted or not changes no count against the paper
    flipped = {o.id: ("proved" if o.category == "not_claimed" else o.expected) for o in obs}
    assert {c: v for c, v in audit.counts(flipped).items() if c != "not_claimed"} == \
        {c: v for c, v in audit.counts().items() if c != "not_claimed"}
    assert audit.severity_counts(flipped) == audit.severity_counts()


def test_eq14_sign_witness_approaches_the_neighbour():
    """The eq14.sign counterexample, recomputed in floats: Eq. 14 admits the step, which ends inside r_r^safe."""
    r, rs, dm, a = 0.5, 1.3, 0.07, math.pi / 8
    x, y = 1.3, 0.001
    dl = math.hypot(x - r * math.cos(a), y - r * math.sin(a))
    dk = math.hypot(x - r * math.cos(a), y + r * math.sin(a))
    assert dl < dk and math.hypot(x, y) >= rs
    upper = r * math.cos(a) + math.sqrt((dl - rs - dm) ** 2 - r**2 * math.sin(a) ** 2)
    assert upper == pytest.approx(0.935, abs=5e-4) and dm <= upper
    after = math.hypot(x - dm, y)
    assert after == pytest.approx(1.230, abs=5e-4) and after < rs
    assert dl - math.hypot(dm - r * math.cos(a), r * math.sin(a)) < rs + dm  # Eq. 13 itself fails
    w = proofs.BY_ID["eq14.sign"].witness()
    assert (w["x"], w["y"], w["d"]) == (sp.Rational(13, 10), sp.Rational(1, 1000), sp.Rational(7, 100))
    assert float(w["L"]) == pytest.approx(dl, abs=1e-12)


def test_audit_bounds_agree_with_float_geometry():
    """Independent float recomputation of the reference design's exact bounds."""
    from encapverify import audit
    from encapverify.params import load

    prm = load(audit.REFERENCE)
    r, rs, dm = 0.5, 1.3, 0.07
    a = math.pi / 8
    rows = {b.name: b for b in audit.bounds(prm)}
    U = math.sqrt(rs**2 + r**2 + 2 * rs * r * math.cos(a))
    assert float(rows["beta_r upper limit"].exact_value) == pytest.approx(U, abs=1e-12)
    # brute force: the farthest sensor over orientations at distance rs, minimised
    worst = min(max(math.hypot(rs - r * math.cos(t + k * math.pi / 4), r * math.sin(t + k * math.pi / 4))
                    for k in range(8)) for t in [i * math.pi / 4000 for i in range(1000)])
    assert worst == pytest.approx(U, abs=1e-6)
    g = lambda x: math.sqrt(x * x + r * r - 2 * r * x * math.cos(a))  # noqa: E731
    assert float(rows["d_max (Eq. 17)"].exact_value) == pytest.approx((U - g(rs)) / 2, abs=1e-12)
    # the threshold distance needed: the nearest sensor's largest distance over D in [rs, rs + dm]
    need = max(min(math.hypot(D - r * math.cos(t + k * math.pi / 4), r * math.sin(t + k * math.pi / 4))
                   for k in range(8)) for D in (rs + dm * i / 50 for i in range(51))
               for t in [i * math.pi / 2000 for i in range(500)])
    assert float(rows["Eq. 10 threshold distance, robots"].exact_value) == pytest.approx(need, abs=1e-6)


# --------------------------------------------------------------------------------------
# A weakened claim is caught: every claim can fail without its hypotheses, and a claim that is
# a single comparison is attained (or approached, for a strict one) under them, so slack added
# to it (``a <= b + 1`` for ``a <= b``) makes its attainment unsatisfiable


def _top(s: str) -> tuple[str, list[str]]:
    inner, parts, depth, cur = s[1:-1], [], 0, ""
    for ch in inner:
        depth += (ch == "(") - (ch == ")")
        if ch == " " and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    return parts[0], parts[1:] + [cur]


def _script(b: proofs.Block, extra: str, hyps: bool = True) -> str:
    out = ["(set-option :produce-models true)", f"(set-logic {b.logic})"]
    out += [f"(declare-fun {n} () Real)" for n in b.decls]
    out += [f"(declare-fun {n} ({' '.join(['Real'] * a)}) Real)" for n, a in b.funs]
    out += [f"(assert {t.s})" for t, _ in b.hyps] if hyps else []
    return "\n".join(out + [f"(assert {extra})", "(check-sat)"]) + "\n"


def _attainment(b: proofs.Block) -> str:
    """z3's answer to: the hypotheses, and the claim's comparison met with equality (within 1e-6
    for a strict one); ``compound`` when the claim is not a single comparison."""
    assert b.claim_term is not None
    op, args = _top(b.claim_term.s)
    if op not in ("<=", ">=", "<", ">") or len(args) != 2:
        return "compound"
    lo, hi = (args[0], args[1]) if op in ("<", "<=") else (args[1], args[0])
    tight = f"(= {lo} {hi})" if op in ("<=", ">=") else f"(< (- {hi} {lo}) (/ 1 1000000))"
    answers, timed_out = proofs.run_z3(_script(b, tight), 60)
    return "timeout" if timed_out or not answers else answers[0].status


def test_a_weakened_claim_is_caught() -> None:
    """v1.reading's claim e <= dl, weakened to e <= dl + 1, is still proved, but no longer attained."""
    import copy

    b = proofs.BY_ID["v1.reading"].blocks()[0]
    assert b.claim_term is not None and b.claim_term.s == "(<= e dl)"
    assert _attainment(b) == "sat"
    weak = copy.deepcopy(b)
    weak.claim(proofs.Term("(<= e (+ dl 1))"))
    status, *_ = proofs.decide_text(proofs.script(["weakened"], [weak]), timeout=60)
    assert status == "proved"  # the weakening passes the proof and every test of its status...
    assert _attainment(weak) == "unsat"  # ...but not this one


SLACK = {  # proved comparisons that are not attained under their hypotheses, and why
    ("v3.upper", ""): "the sensor is strictly outside the other robot's influence: a strict margin by construction",
    ("zero.unseen", ""): "an unseen robot is at least beta_r away, strictly more than the claimed distance",
    ("cert.step", "only-i-moves"): "a moving robot keeps r_r^safe + d_max, d_max more than the claim",
    ("cert.step", "only-j-moves"): "as only-i-moves, for j",
    ("wall.free_step", "silent-sensors"): "the premise is strict, and the step's projection is at most d_max",
    ("dead.pair", "bearing"): "the float allowance 2 nu (nu = 2 10^-4) is charged whole, though a point behind the "
                              "perpendicular costs at most nu (1 - cos(2 alpha)), and a point ahead nothing",
    ("dead.pair", "cover-behind"): "nu = 2 10^-4 rounds up the widened disk's reach behind the perpendicular, about "
                                   "10^-7 / 10^-3 = 10^-4 at the floor",
    ("dead.pair", "cover-lean"): "3 nu r_r charges block bearing's 2 nu and a point behind's nu whole, and |sin(xi)| <= 1",
}

IDENTITIES = {  # claims that are algebraic equivalences, valid for every real value by design
    "eq16.substitution": "Eq. 15 with Eq. 10 substituted is Eq. 16, which is Eq. 17: a chain of equivalent inequalities",
    "eq17.nonempty": "V.3 (2)'s interval is non-empty exactly when Eq. 17 holds: an equivalence of inequalities",
    "eq17.tight": "the same equivalence with the exact upper limit",
}

_BLOCKS = [(o.id, i, b) for o in proofs.OBLIGATIONS if o.expected == "proved" for i, b in enumerate(o.blocks())]


@pytest.mark.parametrize(("oid", "i", "b"), _BLOCKS, ids=[f"{o}[{i}]" for o, i, _ in _BLOCKS])
def test_a_claim_is_neither_trivial_nor_weaker_than_its_hypotheses_give(oid: str, i: int, b: proofs.Block) -> None:
    assert b.claim_term is not None
    answers, _ = proofs.run_z3(_script(b, f"(not {b.claim_term.s})", hyps=False), 30)
    status = answers[0].status if answers else "timeout"
    assert status == ("unsat" if oid in IDENTITIES else "sat"), f"{oid}: without hypotheses the negated claim is {status}"
    status = _attainment(b)
    if status == "compound":
        return  # a compound claim: its wrong variant and the first assertion above guard it
    op = _top(b.claim_term.s)[0]
    if (oid, b.label) in SLACK:
        assert status == "unsat", f"{oid} {b.label}: recorded as slack but attained ({status})"
    else:
        assert status == "sat", f"{oid} {b.label}: the claim {op} is not attained under its hypotheses ({status})"
