"""The exact checker against an independent 50-digit computation, on both sides of every bound."""

from __future__ import annotations

from decimal import Decimal
from typing import Any

import mpmath
import pytest
from hypothesis import assume, given

from encapverify import params
from encapverify.checker import check_params
from encapverify.verdict import Verdict
from tests.conftest import EXAMPLES
from tests.strategies import parameter_texts


@pytest.fixture(autouse=True)
def _digits():
    with mpmath.workdps(50):
        yield


def M(x) -> mpmath.mpf:
    return mpmath.mpf(str(x))


def oracle(v: dict) -> dict[str, tuple[bool, mpmath.mpf]]:
    """Each premise's truth and signed slack, straight from the paper's formulas (mpmath)."""
    c = mpmath.cos(mpmath.pi * M(v["half_gap"]) / 180)
    r_r, d = M(v["r_r"]), M(v["d_max"])

    def thr(r_s):
        return d + mpmath.sqrt(r_s**2 + r_r**2 - 2 * r_r * r_s * c)

    r_s, beta_r = M(v["r_s"]), M(v["beta_r"])
    out = {
        "safety.influence.robot": M(v["beta_r"]) - thr(r_s),
        "safety.influence.target": M(v["beta_g"]) - thr(M(v["r_gs"])),
        "safety.influence.boundary": M(v["beta_e"]) - thr(M(v["r_es"])),
        "deadlock.beta_r_lower": beta_r - (thr(r_s) + d),
        "deadlock.beta_r_upper": r_s + r_r * c - beta_r,
        "deadlock.d_max": (r_s + r_r * c - mpmath.sqrt(r_s**2 + r_r**2 - 2 * r_r * r_s * c)) / 2 - d,
        "liveness.annulus.t1": M(v["r_encap"]) - (M(v["r_gs"]) + 2 * d),
    }
    res = {k: (m > 0, m) for k, m in out.items()}
    res["liveness.annulus.t1"] = (out["liveness.annulus.t1"] >= 0, out["liveness.annulus.t1"])
    X = 1 - (beta_r + r_r) ** 2 / (2 * M(v["r_encap"]) ** 2)
    n_g = v["n_g"]
    if n_g == 1:
        res["liveness.capacity.t1"] = (True, mpmath.mpf(1))
    elif X < -1:
        res["liveness.capacity.t1"] = (False, mpmath.mpf(-1))
    else:
        n0 = 2 * mpmath.pi / mpmath.acos(X)
        res["liveness.capacity.t1"] = (n0 >= n_g, n0 - n_g)
    return res


@given(parameter_texts())
def test_verdicts_match_independent_computation(case) -> None:
    text, values = case
    truth = oracle(values)
    assume(all(abs(m) > mpmath.mpf(10) ** -40 for _, m in truth.values()))
    res = check_params(params.loads(text, "gen.toml"))
    for cid, (ok, m) in truth.items():
        c = res.by_id(cid)
        assert c.verdict == (Verdict.HOLDS if ok else Verdict.VIOLATED), (cid, c, m)
        if c.margin is not None and cid != "liveness.capacity.t1":
            assert c.margin == pytest.approx(float(m), rel=1e-9, abs=1e-12), cid
    sensors_ok = values["half_gap"] <= 60  # p >= 3 when symmetric
    if "sensors =" in text:
        assert (res.by_id("deadlock.sensor_count").verdict == Verdict.HOLDS) == sensors_ok


@given(parameter_texts())
def test_derived_values_match(case) -> None:
    text, v = case
    res = check_params(params.loads(text, "gen.toml"))
    c = mpmath.cos(mpmath.pi * M(v["half_gap"]) / 180)
    r_r, r_s, d = M(v["r_r"]), M(v["r_s"]), M(v["d_max"])
    sq = mpmath.sqrt(r_s**2 + r_r**2 - 2 * r_r * r_s * c)
    assert res.derived.d_max_bound == pytest.approx(float((r_s + r_r * c - sq) / 2), rel=1e-12, abs=1e-15)
    assert res.derived.beta_r_min == pytest.approx(float(2 * d + sq), rel=1e-12)
    assert res.derived.beta_r_max == pytest.approx(float(r_s + r_r * c), rel=1e-12)
    rob = 1 / (d + sq) ** 2 - 1 / M(v["beta_r"]) ** 2 if d + sq < M(v["beta_r"]) else 0
    assert res.derived.I_safe["robot"] == pytest.approx(float(rob), rel=1e-9, abs=1e-12)


def test_reference_file_values() -> None:
    res = check_params(params.load(EXAMPLES / "reference.toml"))
    assert res.verdict == Verdict.HOLDS
    d = res.derived.to_json()
    assert {k: round(v, 5) for k, v in d["I_safe"].items()} == {"robot": 0.63203, "target": 0.36545, "boundary": 2.93534}
    assert round(d["d_max_bound"], 5) == 0.45116 and round(d["beta_r_min"], 5) == 0.99963 and round(d["beta_r_max"], 5) == 1.76194
    assert round(d["n0"]["t1"], 5) == 6.90815 and d["r_encap_min"] == {"t1": 2.14}
    assert round(res.by_id("deadlock.d_max").to_json()["margin"], 5) == 0.38116
    # the annulus bound is a tie (2.14 = 2 + 2 * 0.07), and a tie on a non-strict bound holds
    ann = res.by_id("liveness.annulus.t1")
    assert ann.verdict == Verdict.HOLDS and ann.margin == 0 and "tie" in ann.method


def _exact_bound(expr: mpmath.mpf, digits: int = 45) -> Decimal:
    return Decimal(mpmath.nstr(expr, digits + 5, strip_zeros=False))


def _ref_bounds() -> dict[str, mpmath.mpf]:
    mpmath.mp.dps = 80
    c = mpmath.cos(mpmath.pi / 8)
    r_r, r_s, d = M("0.5"), M("1.3"), M("0.07")
    sq = lambda rs: mpmath.sqrt(rs**2 + r_r**2 - 2 * r_r * rs * c)  # noqa: E731
    out = {
        "deadlock.d_max": ("d_max = 0.07 ", (r_s + r_r * c - sq(r_s)) / 2, "upper"),
        "deadlock.beta_r_upper": ("beta = 1.38 ", r_s + r_r * c, "upper"),
        "deadlock.beta_r_lower": ("beta = 1.38 ", 2 * d + sq(r_s), "lower"),
        "safety.influence.robot": ("beta = 1.38 ", d + sq(r_s), "lower"),
        "safety.influence.target": ("beta = 8.0 ", d + sq(M(2)), "lower"),
        "safety.influence.boundary": ("beta = 2.0 ", d + sq(M(1)), "lower"),
    }
    mpmath.mp.dps = 50
    return out


@pytest.mark.parametrize("cid", list(_ref_bounds()))
@pytest.mark.parametrize("side", ["inside", "outside"])
def test_strict_bounds_at_1e_30(reference_text: str, cid: str, side: str) -> None:
    key, bound, kind = _ref_bounds()[cid]
    mpmath.mp.dps = 80
    eps = mpmath.mpf(10) ** -30
    inside = (bound - eps) if kind == "upper" else (bound + eps)
    outside = (bound + eps) if kind == "upper" else (bound - eps)
    value = mpmath.nstr(inside if side == "inside" else outside, 60)
    mpmath.mp.dps = 50
    name = key.split(" = ")[0]
    text = reference_text.replace(key, f"{name} = {value} ", 1)
    res = check_params(params.loads(text, "edge.toml"))
    want = Verdict.HOLDS if side == "inside" else Verdict.VIOLATED
    assert res.by_id(cid).verdict == want, res.by_id(cid)


@pytest.mark.parametrize("r_encap,verdict", [("1.88", Verdict.HOLDS), ("1.879999999999999999999999999999", Verdict.VIOLATED),
                                             ("1.880000000000000000000000000001", Verdict.HOLDS)])
def test_capacity_tie_holds(reference_text: str, r_encap: str, verdict: Verdict) -> None:
    # n_g = 6: cos(2 pi / 6) = 1/2 = 1 - L^2 / (2 R^2) exactly when R = L = beta_r + r_r = 1.88
    text = reference_text.replace("r_encap = 2.14", f"r_encap = {r_encap}")
    assert check_params(params.loads(text, "tie.toml")).by_id("liveness.capacity.t1").verdict == verdict


def test_annulus_just_below(reference_text: str) -> None:
    text = reference_text.replace("r_encap = 2.14", "r_encap = 2.139999999999999999999999999999")
    assert check_params(params.loads(text, "a.toml")).by_id("liveness.annulus.t1").verdict == Verdict.VIOLATED


P3_TIE = """
[robot]
radius = 0.3
sensors = 3
d_max = {d_max}
r_safe = 0.8
beta = {beta}
[swarm]
count = 3
[environment]
shape = "disk"
radius = 30
r_safe = 0.5
beta = 2.0
[[targets]]
center = [0, 0]
radius = 1.0
r_safe = 1.5
r_encap = 4.0
beta = 8.0
required = 2
"""


def test_strict_ties_at_p3_are_violated() -> None:
    # p = 3: cos(pi/3) = 1/2 and sqrt(0.8^2 + 0.3^2 - 0.3 * 0.8) = 0.7, so every bound is rational
    res = check_params(params.loads(P3_TIE.format(d_max="0.125", beta="0.95"), "p3.toml"))
    for cid in ("deadlock.d_max", "deadlock.beta_r_upper"):
        c = res.by_id(cid)
        assert c.verdict == Verdict.VIOLATED and c.margin == 0 and "tie" in c.method, c
    res = check_params(params.loads(P3_TIE.format(d_max="0.1", beta="0.9"), "p3.toml"))
    c = res.by_id("deadlock.beta_r_lower")  # 2 * 0.1 + 0.7 = 0.9
    assert c.verdict == Verdict.VIOLATED and "tie" in c.method


def test_repair_message_names_the_bound(reference_text: str) -> None:
    text = reference_text.replace("d_max = 0.07", "d_max = 0.5").replace("r_encap = 2.14", "r_encap = 3.0")
    c = check_params(params.loads(text, "r.toml")).by_id("deadlock.d_max")
    assert c.verdict == Verdict.VIOLATED
    assert c.repair.startswith("d_max = 0.5 must be < 0.45116")
    assert "Eq. 17, p = 8, r_r = 0.5, r_r^safe = 1.3" in c.repair
    assert c.to_json()["margin"] == pytest.approx(0.45116 - 0.5, abs=1e-5)


def _declared(path) -> list[str]:
    for line in path.read_text().splitlines():
        if line.startswith("# violates:"):
            return line.split(":", 1)[1].split()
    raise AssertionError(f"{path} does not declare what it violates")


@pytest.mark.parametrize("path", sorted((EXAMPLES / "broken").glob("*.toml")), ids=lambda p: p.stem)
def test_broken_examples_violate_exactly_what_they_declare(path) -> None:
    res = check_params(params.load(path))
    got = sorted(c.id for c in res.checks if c.verdict != Verdict.HOLDS)
    assert got == sorted(_declared(path))
    for c in res.checks:
        if c.verdict == Verdict.VIOLATED:
            assert c.repair, c.id


@pytest.mark.parametrize("name", ["reference", "asymmetric", "three-targets"])
def test_good_examples_hold(name: str) -> None:
    res = check_params(params.load(EXAMPLES / f"{name}.toml"))
    assert res.verdict == Verdict.HOLDS, [c for c in res.checks if c.verdict != Verdict.HOLDS]


def test_placement_witness_is_valid() -> None:
    p = params.load(EXAMPLES / "three-targets.toml")
    c = check_params(p).by_id("deadlock.placement")
    pts = c.witness
    s = p.robot.beta + p.robot.radius
    assert len(pts) >= p.swarm.count
    for i in range(len(pts)):
        for j in range(i + 1, len(pts)):
            assert (pts[i][0] - pts[j][0]) ** 2 + (pts[i][1] - pts[j][1]) ** 2 >= s * s


def test_audit_premises_reported_beside_the_paper(reference_text: str) -> None:
    res = check_params(params.loads(reference_text, "ref.toml"))
    assert res.verdict == Verdict.HOLDS  # the paper's premises
    ann = {c.id: c for c in res.audit}["audit.liveness.annulus.t1"]
    with mpmath.workdps(50):
        c = mpmath.cos(mpmath.pi / 8)
        need = mpmath.mpf("0.5") + 2 * mpmath.mpf("0.07") + mpmath.sqrt(4 + mpmath.mpf("0.25") - 2 * c)
    assert ann.verdict == Verdict.VIOLATED and ann.margin == pytest.approx(float(mpmath.mpf("2.14") - need), rel=1e-9)
    assert check_params(params.loads(reference_text, "ref.toml"), audit=True).verdict == Verdict.VIOLATED
    wide = reference_text.replace("r_encap = 2.14", "r_encap = 2.19")
    res = check_params(params.loads(wide, "w.toml"), audit=True)
    assert res.verdict == Verdict.HOLDS, [c for c in res.audit if c.verdict != Verdict.HOLDS]


def test_audit_capacity_at_the_inner_circle(reference_text: str) -> None:
    # n_0 at r_g^safe = 2 is 2 pi / acos(1 - 1.88^2 / 8) = 6.4207: 6 fit, 7 do not
    text = reference_text.replace("required = 6", "required = 7").replace("r_encap = 2.14", "r_encap = 2.3")
    res = check_params(params.loads(text, "c.toml"))
    assert res.by_id("liveness.capacity.t1").verdict == Verdict.HOLDS
    cap = {c.id: c for c in res.audit}["audit.liveness.capacity.t1"]
    assert cap.verdict == Verdict.VIOLATED and cap.margin == pytest.approx(6.42071 - 7, abs=1e-5)


def test_each_section_holds_only_its_own_theorys_ids() -> None:
    """What the text formats count (commands.check.counted) tells the sections apart by id: every
    audit check's id begins ``audit.``, every corrected one's ``corrected.``, and no paper check's
    either, for every example file."""
    from encapverify.commands.check import counted

    for path in sorted(EXAMPLES.rglob("*.toml")):
        r = check_params(params.load(path))
        assert all(c.id.startswith("audit.") for c in r.audit), path
        assert all(c.id.startswith("corrected.") for c in r.corrected), path
        assert not any(c.id.startswith(("audit.", "corrected.")) for c in r.checks), path
        assert all(counted(r, c, False) for c in r.checks) and not any(counted(r, c, False) for c in (*r.audit, *r.corrected))
        assert all(counted(r, c, True) for c in r.audit)


def test_a_target_outside_the_environment_is_told_so() -> None:
    text = (EXAMPLES / "reference.toml").read_text()
    assert "center = [10.0, 10.0]" in text
    res = check_params(params.loads(text.replace("center = [10.0, 10.0]", "center = [100.0, 10.0]"), "out.toml"))
    g = res.by_id("model.geometry")
    assert g.verdict == Verdict.VIOLATED and "its centre lies outside the environment" in g.message
    assert g.repair is not None and "inside the environment" in g.repair
    near = check_params(params.loads(text.replace("center = [10.0, 10.0]", "center = [19.0, 10.0]"), "near.toml"))
    assert "is not inside the environment" in near.by_id("model.geometry").message


@pytest.mark.parametrize(("tree", "direction", "shown"), [
    (("rat", 1, 3 * 10**12), "upper", "0.00000000000033333"),
    (("rat", 1, 3 * 10**12), "lower", "0.00000000000033333 (0.00000000000033334 holds)"),
    (("sqrt", ("rat", 2, 10**24)), "upper", "0.0000000000014142"),
    (("sqrt", ("rat", 2, 10**24)), "lower", "0.0000000000014142 (0.0000000000014143 holds)"),
    (("rat", 1, 3000), "lower", "0.00033333 (0.00033334 holds)"),
    (("rat", 1, 300), "upper", "0.00333"), (("rat", 7, 100), "upper", "0.07"), (("rat", 1, 10**12), "upper", "1e-12"),
    (("rat", 2140000000000000000000000002, 10**27), "lower", "2.140000000000000000000000002"),
    # a rational bound whose decimal terminates is printed exactly, every digit kept
    (("rat", 366362002154437609, 5000000), "upper", "73272400430.8875218"),
    (("rat", 366362002154437609, 5000000), "lower", "73272400430.8875218"),
    # beyond a double's integers at five decimals, the decimal and its neighbour are placed exactly
    (("rat", 3 * 366362002154437609 + 1, 15000000), "upper", "73272400430.88752"),
    (("rat", 3 * 366362002154437609 + 1, 15000000), "lower", "73272400430.88752 (73272400430.88753 holds)"),
    (("sqrt", ("rat", 2 * 10**22, 1)), "lower", "141421356237.30950 (141421356237.30951 holds)"),
    (("rat", -1, 3 * 10**12), "upper", "-0.00000000000033333 (-0.00000000000033334 holds)"),
    # near a half-way point the float position cannot tell the nearest decimal: sqrt(N) = 1196755983.527825024...
    (("sqrt", ("rat", 1432224884109651800, 1)), "upper", "1196755983.52783 (1196755983.52782 holds)"),
    (("sqrt", ("rat", 706176504636351371, 1)), "upper", "840343087.45675"),          # .456754993
    # an exact 0 whose float evaluation is noise: the exact value, not the noise's, as a rational 0 is printed
    (("sqrt", ("add", ("sym", "a"), ("mul", ("rat", -1, 1), ("sym", "a")))), "lower", "0"),
    # a rational bound reached through roots is printed exactly too, with no feasible-side note (which read
    # "0.50000 (0.49999 holds)" for sqrt(1/4), though 0.5 meets a bound of at most 1/2)
    (("sqrt", ("rat", 1, 4)), "upper", "0.5"), (("sqrt", ("rat", 1, 4)), "lower", "0.5"),
    (("add", ("sqrt", ("add", ("rat", 3, 1), ("mul", ("rat", 2, 1), ("sqrt", ("rat", 2, 1))))),
      ("mul", ("rat", -1, 1), ("sqrt", ("rat", 2, 1)))), "upper", "1"),
    # within 10^-70 of a decimal, beyond the 160-bit enclosure, the side is decided exactly
    (("sqrt", ("add", ("rat", 1, 4), ("rat", 1, 10**70))), "upper", "0.50000"),
    (("sqrt", ("add", ("rat", 1, 4), ("rat", 1, 10**70))), "lower", "0.50000 (0.50001 holds)"),
    (("sqrt", ("add", ("rat", 1, 4), ("rat", -1, 10**70))), "upper", "0.50000 (0.49999 holds)"),
    (("sqrt", ("add", ("rat", 1, 4), ("rat", -1, 10**70))), "lower", "0.50000")])
def test_a_small_bound_keeps_five_significant_digits(tree: Any, direction: str, shown: str) -> None:
    """Five decimals would show a bound below 10^-3 with fewer than three significant digits (1e-12 models read
    "must be < 0.00000"): it gets the decimals that show five, and the feasible neighbour at that precision; a bound
    of 7e10 is printed from its exact value, not a double's (which read 73272400430.88753, above the bound); a
    rational bound whose decimal terminates is printed exactly (r_g^safe + 2 d_max read 2.14000 for
    2.140000000000000000000000002)."""
    from fractions import Fraction

    from encapverify.checker import bound_text

    assert bound_text(tree, {"a": Fraction(7, 3)}, direction) == shown


def test_a_displayed_number_shows_no_more_digits_than_a_double_holds() -> None:
    from encapverify.checker import _shown

    assert _shown(246193776625.5643378, 7) == "246193776625.564"      # 15 significant digits, not 19
    assert _shown(1234.5678912345, 7) == "1234.5678912" and _shown(0.5, 7) == "0.5000000"
    assert _shown(1e-10, 7) == "0.0000000001000000"


def _scaled_reference(factor: str, required: int) -> str:
    """examples/reference.toml with every length times ``factor`` and ``required`` robots per target."""
    text = (EXAMPLES / "reference.toml").read_text()
    for key, value in (("radius = 0.5 ", "0.5"), ("d_max = 0.07 ", "0.07"), ("r_safe = 1.3 ", "1.3"), ("beta = 1.38 ", "1.38"),
                       ("width = 20.0", "20"), ("height = 20.0", "20"), ("r_safe = 1.0 ", "1"), ("beta = 2.0 ", "2"),
                       ("radius = 1.0 ", "1"), ("r_safe = 2.0 ", "2"), ("r_encap = 2.14 ", "2.14"), ("beta = 8.0 ", "8"),
                       ("center = [10.0, 10.0]", "10")):
        scaled = format(Decimal(value) * Decimal(factor), "f")
        new = f"center = [{scaled}, {scaled}]" if key.startswith("center") else key.split("=")[0] + f"= {scaled} "
        assert key in text, key
        text = text.replace(key, new, 1)
    return text.replace("required = 6 ", f"required = {required} ", 1)


def test_a_small_designs_capacity_repair_names_a_radius_of_five_significant_digits_that_holds() -> None:
    """At 10^-10 times the reference's lengths the least r_encap for n_g = 8 is 2.4564e-10: named on a grid of five
    significant digits (a grid of 10^-5 named 0.00001, 40,000 times too large), holding exactly, one step below not."""
    import re

    def capacity(text: str) -> Any:
        return check_params(params.loads(text, "small.toml")).by_id("liveness.capacity.t1")

    text = _scaled_reference("1e-10", 8)
    got = capacity(text)
    assert got.verdict == Verdict.VIOLATED
    at = re.search(r"must be >= ([0-9.]+) = \(beta_r", got.repair or "")
    assert at is not None and at.group(1) == "0.00000000024564", got.repair
    step = Decimal(1).scaleb(-len(at.group(1).split(".")[1]))
    for radius, verdict in ((Decimal(at.group(1)), Verdict.HOLDS), (Decimal(at.group(1)) - step, Verdict.VIOLATED)):
        moved = text.replace("r_encap = 0.000000000214 ", f"r_encap = {format(radius, 'f')} ", 1)
        assert moved != text and capacity(moved).verdict == verdict, radius


def test_a_small_designs_messages_show_their_numbers() -> None:
    """The corrected threshold premises print their sides with seven significant digits at 10^-10 scale, not
    "0.0000000 > 0.0000000001070002" (a true inequality read as a false one)."""
    res = check_params(params.loads(_scaled_reference("1e-10", 6), "small.toml"))
    got = next(c for c in res.corrected if c.id == "corrected.boundary.below_threshold")
    assert "= 0.0000000001103009 > " in got.message and "0.0000000 " not in got.message, got.message


def test_the_sensor_margin_at_30_degrees_reads_exactly_0() -> None:
    """At p = 6 (alpha = 30 degrees) r_r cos(alpha) (1 - 2 sin(alpha)) is exactly 0; doubles read -1.20185e-16."""
    text = (EXAMPLES / "corrected.toml").read_text().replace("sensors = 8 ", "sensors = 6 ", 1)
    got = next(c for c in check_params(params.loads(text, "p6.toml")).corrected if c.id == "corrected.deadlock.sensor_margin")
    assert got.verdict == Verdict.VIOLATED and "(1 - 2 sin(alpha)) = 0 < 10^-3 r_r^safe" in got.message
    assert dict(got.values)["sensor_margin"] == "0"


@pytest.mark.parametrize("value", ["0.5", "0.001"])
def test_a_to_x_or_less_repair_names_a_value_that_holds(value: str) -> None:
    """``corrected.deadlock.step``'s repair says "lower robot.d_max to X or less": X must itself hold.
    Its bound r_r cos(2 alpha) / 2 = sqrt(2) / 8 = 0.176776... rounds up to 0.17678, which fails
    (the repair named it); applied, the value it names now holds, and so does every value below,
    while one unit above it does not. The step floor's "to X or more" is checked the same way."""
    import re

    text = (EXAMPLES / "broken" / "deadlock-d-max.toml").read_text()
    assert "\nd_max = 0.5 " in text
    cid = {"0.5": "corrected.deadlock.step", "0.001": "corrected.deadlock.step_floor"}[value]

    def step(d: str) -> Any:
        res = check_params(params.loads(text.replace("\nd_max = 0.5 ", f"\nd_max = {d} ", 1), "d.toml"))
        return next(c for c in res.corrected if c.id == cid)

    got = step(value)
    assert got.verdict == Verdict.VIOLATED
    named = re.search(r"d_max to ([0-9.]+) or (less|more)", got.repair or "")
    assert named is not None, got.repair
    x, unit = Decimal(named.group(1)), Decimal(1).scaleb(-len(named.group(1).split(".")[1]))
    away = unit if named.group(2) == "less" else -unit
    assert step(str(x)).verdict == Verdict.HOLDS, (x, got.repair)
    assert step(str(x + away)).verdict == Verdict.VIOLATED, x


@pytest.mark.parametrize("second,shown", [("[2.0, 3.2999999999, 0.0]", "1.2999999999"),      # rational: exactly
                                          ("[3.0, 3.0, 0.0]", "1.4142"),                      # sqrt(2): five digits
                                          ("[2.919238815542512, 2.9192388155425, 0.0]", None),
                                          # beyond a double's digits: 1.29999999999999999999... apart
                                          ("[3.29999999999999999999, 2.000000000001, 0.0]", "1.29999999999999999999"),
                                          # 1.12724084... rounds to 1.1272 (a quotient rounded before its root read 1.1273)
                                          ("[3.076, 2.336, 0.0]", "1.1272")])
def test_an_initial_clearance_message_shows_a_distance_below_the_bound(second: str, shown: str | None) -> None:
    """Two robots 1.2999999999 apart read "1.3 apart, closer than r_r^safe = 1.3": a distance is
    shown exactly when it is rational, else with as many digits as keep it visibly below the bound
    (the third pair is 1.29999999999999 apart), and its decimal must read as less than r_r^safe."""
    import re

    text = (EXAMPLES / "reference.toml").read_text().replace(
        "count = 10 ", f"count = 2\ninitial = [[2.0, 2.0, 0.0], {second}]\n#", 1)
    r_safe = {"[3.0, 3.0, 0.0]": "1.5"}.get(second, "1.3")
    text = text.replace("r_safe = 1.3 ", f"r_safe = {r_safe} ", 1)
    c = check_params(params.loads(text, "close.toml")).by_id("safety.initial_clearance")
    assert c.verdict == Verdict.VIOLATED
    got = re.search(r"robots 0 and 1 are ([0-9.e-]+) apart, closer than r_r\^safe = ([0-9.]+)", c.message)
    assert got is not None, c.message
    assert Decimal(got.group(1)) < Decimal(got.group(2)), c.message
    if shown is not None:
        assert got.group(1) == shown, c.message


def test_a_square_root_is_rounded_once_to_its_digits() -> None:
    """``_sqrt_rounded`` against mpmath at 80 digits, for 2,000 random rationals and 5 to 40 digits."""
    import random
    from fractions import Fraction

    from encapverify.checker import _sqrt_rounded

    rng = random.Random(3)
    with mpmath.workdps(80):
        for _ in range(2000):
            q = Fraction(rng.randint(1, 10**15), rng.randint(1, 10**15)) * Fraction(10) ** rng.randint(-30, 30)
            digits = rng.choice((5, 6, 9, 17, 40))
            root = mpmath.sqrt(mpmath.mpf(q.numerator) / q.denominator)
            want = Fraction(mpmath.nstr(root, digits, strip_zeros=False, min_fixed=-mpmath.inf, max_fixed=mpmath.inf))
            assert _sqrt_rounded(q, digits) == want, (q, digits)
