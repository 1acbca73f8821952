"""The premises are declared once (encapverify.premises): the checker decides each with the
declared relation, the report typesets it, the README's tables are its rendering, and every
premise with a bound is exact at a tie (a strict one violated, a non-strict one holds)."""

from __future__ import annotations

import dataclasses
import re
from decimal import Decimal
from pathlib import Path

import pytest

from encapverify import checker as check
from encapverify import params, premises, theory
from encapverify._formulas import FORMULAS
from encapverify.checker import check_params
from encapverify.premises import BY_ID, CONVERSE, PREMISES, RELATIONS, TREES, premise
from encapverify.reporting import model
from encapverify.verdict import Verdict
from tests.conftest import EXAMPLES, ROOT

README = ROOT / "README.md"
EXAMPLE_FILES = sorted(EXAMPLES.rglob("*.toml"))


def _all_checks(path: Path) -> list[check.CheckResult]:
    res = check_params(params.load(path))
    return [*res.checks, *res.audit, *res.corrected]


# --------------------------------------------------------------------------------------
# The declarations


def test_declarations_are_well_formed() -> None:
    assert len(BY_ID) == len(PREMISES)
    for p in PREMISES:
        assert p.theory in premises.THEORIES, p.id
        assert p.scope in ("", "kind", "target"), p.id
        assert p.relation is None or p.relation in RELATIONS, p.id
        if p.bound != "n/a":
            assert p.relation is not None, p.id
            assert (p.bound in FORMULAS) != (p.bound in TREES), p.id  # one bound, not ambiguous
            assert p.tree() is not None
        if p.relation is None:  # a compound condition has no single bound and no relation to print
            assert p.bound == "n/a" and "$rel" not in p.readme + p.latex and "$rev" not in p.readme + p.latex, p.id
        else:  # the README and the report print the declared relation
            assert re.search(r"\$(rel|rev|words)\b", p.readme), p.id
            assert re.search(r"\$(rel|rev)\b", p.latex), p.id
        assert p.id.startswith(p.theory + ".") == (p.theory != "paper"), p.id
        if p.theory == "paper":
            assert check.PAPER[p.id] == p.paper


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=lambda p: str(p.relative_to(EXAMPLES)))
def test_every_check_is_declared_with_its_reference(path: Path) -> None:
    for c in _all_checks(path):
        if c.id.startswith(premises.OPEN_PREFIX + "."):
            assert c.id.split(".", 2)[2] in {x.id for x in theory.open_conclusions()}
            continue
        p = premise(c.id)
        assert c.paper == p.paper, c.id
        assert c.id in p.ids(tuple(t.name for t in params.load(path).targets)), c.id


def test_every_declaration_is_checked() -> None:
    seen = {premise(c.id).id for c in _all_checks(EXAMPLES / "reference.toml")
            if not c.id.startswith(premises.OPEN_PREFIX + ".")}
    assert seen == set(BY_ID)


def test_report_conditions_come_from_the_declarations() -> None:
    for p in PREMISES:
        for cid in p.ids(("t1",)):
            spec = model.spec_for(cid)
            assert spec is not None and spec.chain == p.chain, cid
            if p.relation is not None:
                rels = {premises.LATEX[p.rel], premises.LATEX[CONVERSE[p.rel]]}
                assert any(f" {r} " in spec.condition({}) for r in rels), cid
    assert model.AUDIT_OBLIGATIONS == {"audit.liveness.annulus": ("v5.annulus", "v5.annulus.exact"),
                                       "audit.liveness.capacity": ("eq18.anywhere", "eq18.inner")}


# --------------------------------------------------------------------------------------
# The README's tables


def _readme_table(heading: str) -> list[list[str]]:
    text = README.read_text(encoding="utf-8")
    lines = text[text.index(heading):].splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("|"))
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        rows.append([cell.strip() for cell in line.strip().strip("|").split(" | ")])
    return rows


def _row_ids(cell: str) -> list[str]:
    """``a.b.robot` / `.target`` -> ``a.b.robot``, ``a.b.target``."""
    names = re.findall(r"`([^`]+)`", cell)
    first = names[0]
    return [first] + [first.rsplit(".", 1)[0] + n for n in names[1:]]


def _declared_ids(theories: tuple[str, ...]) -> set[str]:
    out: set[str] = set()
    for p in PREMISES:
        if p.theory in theories:
            out |= set(p.ids(("<target>",)))
    return out


@pytest.mark.parametrize("heading,theories", [("## The checks", ("paper",)),
                                              ("## Two theories", ("audit", "corrected"))])
def test_readme_tables_list_every_declared_premise(heading: str, theories: tuple[str, ...]) -> None:
    rows = _readme_table(heading)
    seen: set[str] = set()
    for ident, ref, cond in rows:
        for cid in _row_ids(ident):
            seen.add(cid)
            if cid == f"{premises.OPEN_PREFIX}.<conclusion>":  # declared in encapverify.theory
                assert theories != ("paper",) and theory.open_conclusions()
                continue
            p = premise(cid)
            assert p.theory in theories, cid
            assert ref == p.paper, cid
            if p.relation is not None:  # the first comparison shown is the declared relation
                first = next((x for x in re.findall(r"`([^`]+)`", cond) if re.search("[<>]", x)), "")
                shown = set(re.findall(r"<=|>=|<|>", first))
                assert shown == {p.rel} or shown == {CONVERSE[p.rel]} or (
                    not shown and cond.startswith(f"every pair of targets {premises.WORDS[p.rel]} ")), cid
    want = _declared_ids(theories)
    if "corrected" in theories:
        want.add(f"{premises.OPEN_PREFIX}.<conclusion>")
    assert seen == want  # every declared premise, and no undeclared id


@pytest.mark.parametrize("heading,theory_name", [("## The checks", "paper"), ("## Two theories", "corrected")])
def test_readme_tables_are_the_rendered_declarations(heading: str, theory_name: str) -> None:
    text = README.read_text(encoding="utf-8")
    section = text[text.index(heading):]
    assert premises.readme_table(theory_name) in section, (
        f"the README's table under {heading!r} differs from the declarations; "
        "python -m encapverify.premises prints both tables")


# --------------------------------------------------------------------------------------
# Strictness at an exact tie
#
# A tie needs every bound rational: cos(pi/p) is rational for p = 3 (1/2) among equally spaced
# placements with p >= 3 (cos(pi/4) and cos(pi/6) are irrational), and with c = 1/2 the square
# root sqrt(r_s^2 + r_r^2 - r_r r_s) is rational at Eisenstein triples: r_r = 0.5 with r_s = 0.8
# gives 0.7 (5, 8, 7) and with r_s = 2.1 gives 1.9 (5, 21, 19). The capacity needs cos(2 pi/n_g)
# rational with (beta_r + r_r)/R rational: n_g = 6 (R = beta_r + r_r) or n_g = 2; n_g = 3 and 4
# would need sqrt(3) and sqrt(2). Every premise with a formula bound has a tie here.

BASE = dict(r_r="0.5", d_max="0.1", r_rs="0.8", beta_r="1.0", count="5", r_es="0.8", beta_e="2",
            r_gs="2.1", r_encap="3", beta_g="8", n_g="2", sensors="3", x2="", disk="100", gap="")

TEXT = """
[robot]
radius = {r_r}
sensors = {sensors}
d_max = {d_max}
r_safe = {r_rs}
beta = {beta_r}
[swarm]
count = {count}
[environment]
shape = "disk"
radius = {disk}
r_safe = {r_es}
beta = {beta_e}
[[targets]]
name = "t1"
center = [0, 0]
radius = 0.5
r_safe = {r_gs}
r_encap = {r_encap}
beta = {beta_g}
required = {n_g}
"""

SECOND_TARGET = """
[[targets]]
name = "t2"
center = [{x2}, 0]
radius = 0.5
r_safe = {r_gs}
r_encap = {r_encap}
beta = {beta_g}
required = 1
"""


@dataclasses.dataclass(frozen=True)
class Tie:
    cid: str
    values: dict[str, str]
    key: str             # the value moved off the tie
    toward: int          # +1: increasing ``key`` moves towards holds
    guard: bool = False  # the tie is on the premise's guard, not its bound
    step: str = "1e-20"


TIES = [
    # beta_s = d_max + sqrt(...): 0.1 + 0.7, 0.1 + 1.9, 0.1 + 0.7
    Tie("safety.influence.robot", {"beta_r": "0.8"}, "beta_r", +1),
    Tie("safety.influence.target", {"beta_g": "2.0"}, "beta_g", +1),
    Tie("safety.influence.boundary", {"beta_e": "0.8"}, "beta_e", +1),
    Tie("deadlock.beta_r_lower", {"beta_r": "0.9"}, "beta_r", +1),           # 2 * 0.1 + 0.7
    Tie("deadlock.beta_r_upper", {"beta_r": "1.05"}, "beta_r", -1),          # 0.8 + 0.5 / 2
    Tie("deadlock.d_max", {"d_max": "0.175"}, "d_max", -1),                  # (0.8 + 0.25 - 0.7) / 2
    Tie("liveness.capacity.t1", {"n_g": "6", "r_encap": "1.5"}, "r_encap", +1),  # cos(pi/3) = 1 - 1.5^2/(2 1.5^2)
    Tie("liveness.annulus.t1", {"r_encap": "2.3"}, "r_encap", +1),           # 2.1 + 2 * 0.1
    Tie("audit.liveness.annulus.t1", {"r_encap": "2.6"}, "r_encap", +1),     # 0.5 + 2 * 0.1 + 1.9
    Tie("audit.liveness.capacity.t1", {"n_g": "6", "beta_r": "1.6"}, "beta_r", -1),  # beta_r + r_r = r_g^safe
    # (beta_r (1 - 10^-6))^2 = T^2 + r_r^2 - r_r T with T = 2 d_max + sqrt(r_r^safe^2 + 4 d_max^2): the Pythagorean
    # 0.175 + 0.625 = 0.8 and the Eisenstein (5, 8, 7) both scaled by k = 1 - 10^-6, so beta_r = 0.7
    Tie("corrected.certificate.free_step", {"r_r": "0.4999995", "r_rs": "0.5999994", "d_max": "0.0874999125", "beta_r": "0.7"},
        "beta_r", +1),
    # the guard beta_r > r_r, where the bound holds (T = 0.2 + sqrt(0.08) < 0.4829: 0.25 > T^2 + 0.25 - T/2)
    Tie("corrected.certificate.free_step", {"r_rs": "0.2", "beta_r": "0.5"}, "beta_r", +1, guard=True),
    # beta_e (1 - 10^-6) + r_r cos(pi/3) = r_e^safe + d_max + 10^-6 (r_e^safe + r_r):
    # 0.64999935 + 0.25 = 0.8 + 0.09999805 + 0.0000013 (as T8's boundary tie below)
    Tie("corrected.boundary.free_step", {"beta_e": "0.65", "d_max": "0.09999805"}, "beta_e", +1),
    # (beta_g (1 - 10^-6))^2 = T^2 + r_r^2 with two opposite sensors and T = (1 + 10^-6) 0.8 + d_max: the values of
    # T8's target tie below
    Tie("corrected.target.free_step.t1", {"sensors": "2", "r_r": "0.4999995", "beta_g": "1.0625", "r_gs": "0.8",
                                          "d_max": "0.1374982625"}, "beta_g", +1),
    # T8: r_r cos(pi/3) + beta_e (1 - 10^-6) = r_e^safe + d_max + 10^-6 (r_e^safe + r_r), with beta_e below
    # l_e = d_max + 0.7: 0.25 + 0.64999935 = 0.8 + 0.09999805 + 0.0000013
    Tie("corrected.boundary.below_threshold", {"beta_e": "0.65", "d_max": "0.09999805"}, "beta_e", +1),
    # T8 with two opposite sensors (cos(pi/2) = 0, where the bound is Pythagorean): (beta_g (1 - 10^-6))^2 =
    # T^2 + r_r^2 with T = (1 + 10^-6) 0.8 + d_max = 0.9375 k and r_r = 0.5 k, k = 1 - 10^-6, beta_g = 1.0625
    # (the triple 8, 15, 17 scaled by k / 16) and beta_g below l_g = d_max + sqrt(0.64 + r_r^2)
    Tie("corrected.target.below_threshold.t1", {"sensors": "2", "r_r": "0.4999995", "beta_g": "1.0625", "r_gs": "0.8",
                                                "d_max": "0.1374982625"}, "beta_g", +1),
    # cos(pi/6) = sqrt(3)/2 exactly: six equally spaced sensors are the tie
    Tie("corrected.deadlock.sensors", {"sensors": "6"}, "sensors", +1, step="1"),
    # d_max = r_r cos(2 pi/6) / 2 = 0.5 * 0.5 / 2
    Tie("corrected.deadlock.step", {"sensors": "6", "d_max": "0.125"}, "d_max", -1),
    # d_max = 10^-3 r_r^safe = 0.0008
    Tie("corrected.deadlock.step_floor", {"d_max": "0.0008"}, "d_max", +1),
    # the disk's radius = 10^5 d_max = 10^4
    Tie("corrected.arena.float_extent", {"disk": "10000"}, "disk", -1),
    # two sensors exactly 10^-4 degrees apart
    Tie("corrected.sensors.float_gap", {"gap": "0.0001"}, "gap", +1),
    # 2 beta_e = the disk's diameter, 200
    Tie("corrected.boundary.reading", {"beta_e": "100"}, "beta_e", -1),
    # cos(2 pi/6) = 1/2 = 1 - r_r^safe^2 / (2 r_g^encap^2) at r_r^safe = r_g^encap: six robots on the outer circle,
    # neighbours exactly r_r^safe apart
    Tie("corrected.liveness.ring.t1", {"count": "6", "r_rs": "3"}, "r_rs", -1),
    # integers: no 1e-20 either side, the next integer instead
    Tie("deadlock.sensor_count", {"sensors": "3"}, "sensors", +1, step="1"),
    Tie("problem.robot_count", {"count": "2"}, "count", +1, step="1"),
    # two targets exactly beta_g + beta_g' + 2 r_r = 8 + 8 + 1 apart
    Tie("assumption1.target_separation", {"x2": "17"}, "x2", +1),
]


def _text(values: dict[str, str]) -> str:
    v = {**BASE, **values}
    text = TEXT.format(**v) + (SECOND_TARGET.format(**v) if v["x2"] else "")
    if v["gap"]:  # four sensors, the last two ``gap`` degrees apart
        text = text.replace(f"sensors = {v['sensors']}\n", f"sensor_angles_deg = [0, 120, 240, {Decimal(240) + Decimal(v['gap'])}]\n")
    return text


def _verdict(tie: Tie, shift: int = 0) -> check.CheckResult:
    values = dict(tie.values)
    if shift:
        x = Decimal(values.get(tie.key, BASE[tie.key])) + shift * Decimal(tie.step)
        values[tie.key] = format(x, "f")
    res = check_params(params.loads(_text(values), "tie.toml"))
    return {c.id: c for c in (*res.checks, *res.audit, *res.corrected)}[tie.cid]


def _strict(tie: Tie) -> bool:
    p = premise(tie.cid)
    if tie.guard:
        assert p.guard is not None
        return p.guard[1] in ("<", ">")
    return p.strict


def _tie_id(t: Tie) -> str:
    return t.cid + (" guard" if t.guard else "")


NO_TIE = {
    "corrected.deadlock.sensor_margin": "r_r cos(alpha) (1 - 2 sin(alpha)) = r_r (cos(alpha) - sin(2 alpha)) is 0 at "
                                        "alpha = 30 and 90 degrees, where cos and sin are rational, and irrational at every "
                                        "other angle tried, while 10^-3 r_r^safe is a positive decimal: no file gives a tie",
}
"""Premises with a formula bound that no parameter file can meet with equality, and why."""


def test_every_formula_bound_has_a_tie() -> None:
    assert {premise(t.cid).id for t in TIES if not t.guard} >= {p.id for p in PREMISES if p.bound != "n/a"} - set(NO_TIE)
    assert not {premise(t.cid).id for t in TIES} & set(NO_TIE)
    assert {premise(t.cid).id for t in TIES if t.guard} == {p.id for p in PREMISES if p.guard is not None}


@pytest.mark.parametrize("tie", TIES, ids=_tie_id)
def test_tie_is_decided_by_the_declared_strictness(tie: Tie) -> None:
    at = _verdict(tie)
    assert at.verdict == (Verdict.VIOLATED if _strict(tie) else Verdict.HOLDS), at
    if not tie.guard and tie.step != "1" and premise(tie.cid).bound != "n/a":
        assert "tie" in at.method, at  # decided exactly, not by a near miss
    assert _verdict(tie, tie.toward).verdict == Verdict.HOLDS
    assert _verdict(tie, -tie.toward).verdict == Verdict.VIOLATED


_FLIP = {"<": "<=", "<=": "<", ">": ">=", ">=": ">"}
"""The other strictness, the same direction."""


@pytest.mark.parametrize("tie", TIES, ids=_tie_id)
def test_flipping_the_declared_strictness_flips_the_tie(tie: Tie, monkeypatch: pytest.MonkeyPatch) -> None:
    before = _verdict(tie)
    p = premise(tie.cid)
    if tie.guard:
        assert p.guard is not None
        flipped = dataclasses.replace(p, guard=(p.guard[0], _FLIP[p.guard[1]], p.guard[2]))
    else:
        flipped = dataclasses.replace(p, relation=_FLIP[p.rel])
    monkeypatch.setitem(BY_ID, p.id, flipped)
    after = _verdict(tie)
    assert {before.verdict, after.verdict} == {Verdict.HOLDS, Verdict.VIOLATED}, (before, after)
    assert after.message != before.message
    ok = after.verdict == Verdict.HOLDS
    if not tie.guard and (tie.cid, ok) not in _IN_WORDS:  # the message prints the declared relation
        assert any(f" {flipped.shown(ok, reverse=r)} " in after.message for r in (False, True)) \
            or premises.WORDS[flipped.rel] in after.message, after.message


_IN_WORDS = {("safety.influence.robot", False), ("safety.influence.target", False),
             ("safety.influence.boundary", False), ("assumption1.target_separation", True)}
"""Messages that say the relation in other words: "does not exceed the Eq. 10 threshold
distance" (its wording follows the declaration too), "closest pair is 0 beyond"."""


@pytest.mark.parametrize(("values", "verdict", "room", "repair", "spacing", "fewer"), [
    ({"count": "6", "r_rs": "3", "r_encap": "2.9"}, Verdict.VIOLATED, "5.77898", "3", "2.9", "at most 5 robots"),
    ({"count": "7", "r_rs": "3", "r_encap": "3"}, Verdict.VIOLATED, "6.00000", "3.45715", "2.6033", "at most 6 robots"),
    ({"count": "2", "r_rs": "4.5", "r_encap": "2.2"}, Verdict.VIOLATED, "1", "2.25", "4.4", "the targets need 2"),
    ({"count": "2", "r_rs": "4.4", "r_encap": "2.2"}, Verdict.HOLDS, "2.00000", None, None, None),   # two on a diameter, a tie
    ({"count": "3", "r_rs": "4.5", "r_encap": "2.2"}, Verdict.VIOLATED, "1", "2.59808", "3.81051", "the targets need 2"),
    ({"count": "1", "r_rs": "4.5", "r_encap": "2.2"}, Verdict.HOLDS, None, None, None, None),
])
def test_the_ring_premise_counts_the_room_and_repairs_to_values_that_hold(
        values: dict[str, str], verdict: Verdict, room: str | None, repair: str | None, spacing: str | None,
        fewer: str | None) -> None:
    """``corrected.liveness.ring``'s room (one robot beyond a diameter, two on it, six at the n = 6 tie, which the
    float room 5.999... would miss) and its repairs: the r_encap it names, rounded up to 5 decimals, and the
    r_r^safe, rounded down, hold exactly (a tie included) and 10^-5 beyond them does not; fewer robots are offered
    only when the targets' n_g leave room for them (n_g = 2 here)."""
    cid = "corrected.liveness.ring.t1"
    got = _verdict(Tie(cid, values, "r_encap", +1))
    assert got.verdict == verdict, got
    if room is not None:
        assert f"(room for {room}:" in got.message and dict(got.values)["ring"] == room
    if repair is None:
        assert got.repair is None
        return
    assert spacing is not None and fewer is not None and got.repair is not None
    assert f"raise r_encap to at least {repair} (" in got.repair and f"lower robot.r_safe to at most {spacing} (" in got.repair
    assert fewer in got.repair
    step = Decimal("0.00001")
    for key, at, off in (("r_encap", repair, -step), ("r_rs", spacing, step)):
        assert _verdict(Tie(cid, {**values, key: at}, key, +1)).verdict == Verdict.HOLDS, (key, at)
        assert _verdict(Tie(cid, {**values, key: format(Decimal(at) + off, "f")}, key, +1)).verdict == Verdict.VIOLATED, key


@pytest.mark.parametrize("values", [{"n_g": "6", "r_encap": "1.4"},     # the tie r_encap = beta_r + r_r = 1.5 itself
                                    {"n_g": "7", "r_encap": "1.5"}, {"n_g": "9", "r_encap": "1.5"},
                                    {"n_g": "5", "r_encap": "1.2", "beta_r": "1.37"}])
def test_the_capacity_repair_names_the_least_radius_that_holds(values: dict[str, str]) -> None:
    """``liveness.capacity``'s repair names the least r_encap of five decimals at which Eq. 18 holds, decided exactly:
    it holds there and 10^-5 below it does not (at n_g = 6 the bound is the decimal beta_r + r_r itself)."""
    cid = "liveness.capacity.t1"
    got = _verdict(Tie(cid, values, "r_encap", +1))
    assert got.verdict == Verdict.VIOLATED and got.repair is not None
    at = re.search(r"must be >= ([0-9.]+) = \(beta_r \+ r_r\)", got.repair)
    assert at is not None, got.repair
    radius = Decimal(at.group(1))
    assert _verdict(Tie(cid, {**values, "r_encap": format(radius, "f")}, "r_encap", +1)).verdict == Verdict.HOLDS
    below = format(radius - Decimal("0.00001"), "f")
    assert _verdict(Tie(cid, {**values, "r_encap": below}, "r_encap", +1)).verdict == Verdict.VIOLATED
    if values["n_g"] == "6":
        assert at.group(1) == "1.50000"


def test_the_ring_repair_offers_no_spacing_that_model_geometry_refuses() -> None:
    """In ``examples/three-targets.toml`` 20 robots fit on no circle of radius 2.14 r_r^safe = 1.3 apart;
    the spacing that would fit them, 2 r_encap sin(pi/20) = 0.66953, is below 2 r_r = 1, which
    ``model.geometry`` asks of r_r^safe. The repair named it all the same ("or lower robot.r_safe to at
    most 0.66953"), and applied it broke the geometry; it now says why that change will not do, and
    the radius it names holds."""
    text = (EXAMPLES / "three-targets.toml").read_text()
    got = next(c for c in check_params(params.loads(text, "t.toml"), theory="corrected").corrected
               if c.id == "corrected.liveness.ring.t1")
    assert got.verdict == Verdict.VIOLATED and got.repair is not None
    assert "lower robot.r_safe to at most" not in got.repair
    assert "lowering robot.r_safe will not do: 2 r_encap sin(pi/20) = 0.66953 is below 2 r_r = 1" in got.repair
    wider = re.search(r"raise r_encap to at least ([0-9.]+) ", got.repair)
    assert wider is not None and wider.group(1) == "4.1551"
    moved = text.replace("r_encap = 2.14", f"r_encap = {wider.group(1)}")
    assert moved != text
    res = check_params(params.loads(moved, "t.toml"), theory="corrected")
    assert res.by_id("model.geometry").verdict == Verdict.HOLDS
    assert next(c for c in res.corrected if c.id == "corrected.liveness.ring.t1").verdict == Verdict.HOLDS
