"""Synthesis and repairs: results pass check, and fail it when nudged past the optimum; the
optima agree with independent float formulas."""

from __future__ import annotations

import io
import json
import math
from fractions import Fraction
from pathlib import Path

import pytest

from encapverify import synth
from encapverify.checker import check_params
from encapverify.cli import main
from encapverify.errors import UsageError
from encapverify.params import fmt, load, loads
from encapverify.verdict import Verdict
from tests.conftest import RECTANGLE, edited

ROOT = Path(__file__).resolve().parent.parent
REF = ROOT / "examples" / "reference.toml"
C8 = math.cos(math.pi / 8)


def holds(p) -> bool:
    return check_params(p).verdict == Verdict.HOLDS


def g(x: float, r: float = 0.5, c: float = C8) -> float:
    return math.sqrt(x * x + r * r - 2 * r * x * c)


@pytest.fixture(scope="module")
def ref():
    return load(REF)


def test_max_d_max_alone_is_attained_at_the_annulus_limit(ref):
    res = synth.synthesize(ref, ["robot.d_max"], "robot.d_max", "maximize")
    assert res.attained is True and res.value == Fraction(7, 100)
    assert res.binding == ("liveness.annulus.t1",)
    assert holds(res.params)
    k = synth.key(ref, "robot.d_max")
    assert not holds(k.set(res.params, res.value + Fraction(1, 10**9)))


def test_max_beta_is_attained_at_the_capacity_limit(ref):
    res = synth.synthesize(ref, ["robot.beta"], "robot.beta", "maximize")
    # n_g = 6: 1 - (beta + r)^2 / (2 R^2) >= cos(60 deg) <=> beta <= R - r_r
    assert res.attained is True and res.value == Fraction(214, 100) - Fraction(1, 2)
    assert holds(res.params)
    assert not holds(synth.key(ref, "robot.beta").set(res.params, res.value + Fraction(1, 10**9)))


def test_min_beta_is_an_infimum_not_attained(ref):
    res = synth.synthesize(ref, ["robot.beta"], "robot.beta", "minimize")
    expect = 2 * 0.07 + g(1.3)  # V.3 (2): beta_r > B_r^-1(I_r^safe) + d_max
    assert res.attained is False
    assert res.optimum_float == pytest.approx(expect, abs=1e-12)
    assert res.binding[0] in ("deadlock.beta_r_lower", "safety.influence.robot")
    assert holds(res.params)
    assert float(res.value) > expect and float(res.value) - expect < 1e-8
    past = Fraction(math.floor(expect * 10**12), 10**12)  # just below the supremum
    assert not holds(synth.key(ref, "robot.beta").set(res.params, past))


def test_max_d_max_with_r_encap_free(ref):
    res = synth.synthesize(ref, ["robot.d_max", "target_defaults.r_encap"], "robot.d_max", "maximize")
    expect = (1.38 - g(1.3)) / 2  # beta_r > 2 d_max + g binds once r_encap may grow
    assert res.optimum_float == pytest.approx(expect, abs=1e-12)
    assert res.attained is False
    assert holds(res.params)
    free = dict(res.free_values)
    assert free["target_defaults.r_encap"] > Fraction(214, 100)
    past = Fraction(math.ceil(expect * 10**12), 10**12)
    assert not holds(synth.key(ref, "robot.d_max").set(res.params, past))


def test_integer_optimum(ref):
    res = synth.synthesize(ref, ["target_defaults.required"], "target_defaults.required", "maximize")
    assert res.value == 6 and res.attained
    assert not holds(synth.key(ref, "target_defaults.required").set(res.params, Fraction(7)))
    res = synth.synthesize(ref, ["robot.sensors"], "robot.sensors", "minimize")
    assert res.params.robot.p == 3 and holds(res.params)
    assert not holds(synth.key(ref, "robot.sensors").set(res.params, Fraction(2)))


def test_cli_writes_a_file_that_passes_and_round_trips(tmp_path):
    out_file = tmp_path / "out.toml"
    out, err = io.StringIO(), io.StringIO()
    rc = main(["synth", str(REF), "--free", "target_defaults.r_encap", "--minimize", "target_defaults.r_encap",
               "-o", str(out_file), "--format", "json"], out, err)
    assert rc == 0, err.getvalue()
    data = json.loads(out.getvalue())
    assert data["value"] == "2.14" and data["attained"] is True
    assert data["binding"] == ["liveness.annulus.t1"]
    p = loads(out_file.read_text(), str(out_file))
    assert p.targets[0].r_encap == Fraction(214, 100)
    assert holds(p)
    assert main(["check", str(out_file)], io.StringIO(), io.StringIO()) == 0


def test_cli_rejects_bad_requests():
    err = io.StringIO()
    assert main(["synth", str(REF), "--free", "robot.beta", "--maximize", "robot.d_max"], io.StringIO(), err) == 2
    assert "must be one of the --free keys" in err.getvalue()
    err = io.StringIO()
    assert main(["synth", str(REF), "--free", "robot.colour", "--maximize", "robot.colour"], io.StringIO(), err) == 2
    assert "cannot be searched" in err.getvalue()
    err = io.StringIO()
    assert main(["synth", str(REF), "--free", "robot.d_max,robot.beta,robot.d_max", "--maximize", "robot.d_max"], io.StringIO(), err) == 2
    assert "--free lists robot.d_max twice; give each key once" in err.getvalue()


def test_cli_names_an_unattained_minimum_an_infimum_and_a_maximum_a_supremum() -> None:
    out = io.StringIO()
    assert main(["synth", str(REF), "--free", "robot.beta", "--minimize", "robot.beta"], out, io.StringIO()) == 0
    assert "(an infimum, not attained)" in out.getvalue()
    out = io.StringIO()
    assert main(["synth", str(REF), "--free", "robot.r_safe", "--maximize", "robot.r_safe"], out, io.StringIO()) == 0
    assert "(a supremum, not attained)" in out.getvalue()


def test_suggest_is_empty_for_a_passing_file(ref):
    assert synth.suggest(ref) == []


@pytest.mark.parametrize("name", ["liveness-annulus", "problem-robot-count", "deadlock-d-max"])
def test_suggestions_repair_and_are_smallest(name):
    prm = load(ROOT / "examples" / "broken" / f"{name}.toml")
    assert not holds(prm)
    sugg = synth.suggest(prm)
    assert sugg
    for s in sugg:
        k = synth.key(prm, s.key)
        fixed = k.set(prm, s.suggested)
        assert holds(fixed), s
        # half the change is not enough
        half = s.current + (s.suggested - s.current) / 2
        if k.integer:
            half = Fraction(round(half)) if round(half) not in (s.current, s.suggested) else None
        if half is not None:
            assert not holds(k.set(prm, half)), s
    if name == "liveness-annulus":
        by = {s.key: s for s in sugg}
        assert by["target_defaults.r_encap"].suggested == Fraction(214, 100)
        k = synth.key(prm, "target_defaults.r_encap")
        assert not holds(k.set(prm, Fraction(214, 100) - Fraction(1, 10**9)))


def test_cli_output_keeps_the_input_layout(tmp_path):
    """``synth -o`` changes only the synthesised keys: every other line of the input is kept."""
    out_file = tmp_path / "out.toml"
    rc = main(["synth", str(REF), "--free", "robot.d_max,target_defaults.r_encap", "--maximize", "robot.d_max",
               "-o", str(out_file)], io.StringIO(), io.StringIO())
    assert rc == 0
    src, got = REF.read_text().splitlines(), out_file.read_text().splitlines()
    assert got[0].startswith("# Synthesised by `encapverify synth") and got[1].startswith("# robot.d_max = ")
    changed = [(a, b) for a, b in zip(src, got[2:], strict=True) if a != b]
    assert [a.split("=")[0].strip() for a, _ in changed] == ["d_max", "r_encap"]
    assert all(a.split("#")[1] == b.split("#")[1] for a, b in changed)  # each line keeps its comment
    p = loads(out_file.read_text(), str(out_file))
    assert p.robot.d_max > Fraction(7, 100) and holds(p)


def test_cli_refuses_to_overwrite_its_input(tmp_path):
    src = tmp_path / "in.toml"
    src.write_text(REF.read_text())
    err = io.StringIO()
    rc = main(["synth", str(src), "--free", "robot.d_max", "--maximize", "robot.d_max", "-o", str(src)], io.StringIO(), err)
    assert rc == 2 and "is the input file" in err.getvalue()
    assert src.read_text() == REF.read_text()


def test_an_unbounded_search_stops_at_the_largest_number_a_file_takes(ref):
    res = synth.synthesize(ref, ["environment.beta"], "environment.beta", "maximize")
    assert res.unbounded and res.value == Fraction(10**12)
    out = io.StringIO()
    assert main(["synth", str(REF), "--free", "environment.beta", "--maximize", "environment.beta"], out, io.StringIO()) == 0
    assert "no premise binds up to 1000000000000" in out.getvalue()


@pytest.mark.parametrize("path", ["robot.d_max", "target_defaults.radius"])
def test_an_unbounded_minimum_stops_at_the_smallest_number_a_file_takes(ref, path: str, tmp_path) -> None:
    """Minimising a length no premise bounds below stops at 1e-12, the smallest number a file takes,
    and the file written is one the parser reads and whose checks hold (the search went on to about
    8e-15 before, and the written file was refused as out of range)."""
    from encapverify import params
    from encapverify.checker import check_params
    from encapverify.verdict import Verdict

    res = synth.synthesize(ref, [path], path, "minimize")
    assert res.unbounded and res.value == Fraction(1, 10**12)
    dest = tmp_path / "min.toml"
    out = io.StringIO()
    assert main(["synth", str(REF), "--free", path, "--minimize", path, "-o", str(dest)], out, io.StringIO()) == 0
    assert "no premise binds down to 1e-12" in out.getvalue()
    assert check_params(params.load(dest)).verdict == Verdict.HOLDS


def test_a_file_that_places_its_robots_keeps_their_count() -> None:
    """With swarm.initial the count is fixed by the positions: synth refuses to search it (it wrote
    a count of 116 and dropped the user's positions without a word), and --suggest no longer
    proposes a count that the positions contradict (raise swarm.count from 10 to 11, which the
    parser then refuses)."""
    from encapverify import params
    from encapverify.errors import UsageError

    placed = params.load(REF.parent / "broken" / "safety-initial-clearance.toml")
    assert placed.swarm.initial is not None and len(placed.swarm.initial) == placed.swarm.count
    with pytest.raises(UsageError, match="swarm.initial"):
        synth.key(placed, "swarm.count")
    assert "swarm.count" not in synth.numeric_keys(placed)
    assert not any(s.key == "swarm.count" for s in synth.suggest(placed))
    assert "swarm.count" in synth.numeric_keys(params.load(REF))


def test_suggest_decides_a_number_of_variants_set_by_the_time_limit() -> None:
    """--suggest decides at most 100 variants of the file per second of --timeout, a count and not
    the clock: with 0.03 s it stops after 3 and says so, the same way on every run;
    with the default it finds the change the file needs (it ignored --timeout before, and a slow
    file took minutes)."""
    from encapverify import params

    prm = params.load(REF.parent / "broken" / "liveness-annulus.toml")
    short = synth.suggest(prm, timeout=0.03)
    assert short == synth.suggest(prm, timeout=0.03)
    assert short and short[-1].key == "" and "stopped after deciding 3 variants" in short[-1].text()
    assert len(short) - 1 <= 3
    full = synth.suggest(prm)
    assert full and all(s.key for s in full) and any(s.key == "target_defaults.r_encap" for s in full)


def test_the_search_is_bounded_by_its_checks_and_stops_with_exit_3(tmp_path):
    """Each free key multiplies the checks the others need; the search decides at most ``--checks`` files
    (a count: the same limit gives the same outcome, and ``--timeout``, each check's solver limit, leaves it
    alone) and then stops with exit 3, writing nothing. The API raises ``SearchStopped``."""
    ref = load(REF)
    limit = 50
    with pytest.raises(synth.SearchStopped) as info:
        synth.synthesize(ref, ["robot.d_max", "target_defaults.r_encap"], "robot.d_max", "maximize", checks=limit)
    assert info.value.checks == limit
    one = synth.synthesize(ref, ["robot.d_max"], "robot.d_max", "maximize", checks=limit)   # 39 checks: within 50
    assert one.evaluations <= limit and one.optimum == synth.synthesize(ref, ["robot.d_max"], "robot.d_max", "maximize").optimum
    assert synth.synthesize(ref, ["robot.d_max"], "robot.d_max", "maximize", checks=limit, timeout=0.05).optimum == one.optimum
    with pytest.raises(synth.SearchStopped):
        synth.synthesize(ref, ["robot.d_max"], "robot.d_max", "maximize", checks=one.evaluations - 1)
    out_file = tmp_path / "out.toml"
    err = io.StringIO()
    rc = main(["synth", str(REF), "--free", "robot.d_max,target_defaults.r_encap", "--maximize", "robot.d_max",
               "--checks", str(limit), "-o", str(out_file)], io.StringIO(), err)
    assert rc == 3 and f"stopped after deciding {limit} files (--checks {limit})" in err.getvalue()
    assert "raise --checks" in err.getvalue()
    assert not out_file.exists()
    for bad in ("0", "1.5", "many"):
        err = io.StringIO()
        assert main(["synth", str(REF), "--free", "robot.d_max", "--maximize", "robot.d_max", "--checks", bad],
                    io.StringIO(), err) == 2
        assert "argument --checks" in err.getvalue()
    with pytest.raises(UsageError, match="checks: expected a whole number of at least 1"):
        synth.synthesize(ref, ["robot.d_max"], "robot.d_max", "maximize", checks=0)
    for timeout in (0, -1, math.nan, math.inf, "5", True):
        with pytest.raises(UsageError, match="timeout: must be a positive finite number of seconds"):
            synth.synthesize(ref, ["robot.d_max"], "robot.d_max", "maximize", timeout=timeout)


def test_counts_are_searched_up_to_the_files_own_limit() -> None:
    """swarm.count and required reach the parser's MAX_ROBOTS (10^6): a file of 100,001 robots minimises to the 6
    robots problem.robot_count needs, and maximising stops at 10^6, which no paper premise binds."""
    from encapverify.params import MAX_ROBOTS

    text = REF.read_text().replace("count = 10 ", "count = 100001 ", 1).replace("width = 20.0", "width = 2000.0", 1)
    prm = loads(text.replace("height = 20.0", "height = 2000.0", 1), "big.toml")
    least = synth.synthesize(prm, ["swarm.count"], "swarm.count", "minimize")
    assert least.value == 6 and least.binding == ("problem.robot_count",)
    for key in ("swarm.count", "target_defaults.required"):
        assert synth.key(prm, key).maximum == MAX_ROBOTS


def test_suggest_starts_no_variant_once_its_clock_bound_has_run_out(monkeypatch: pytest.MonkeyPatch) -> None:
    """A backstop for files whose every check outlasts its limit: past 100 x timeout^2 + 2 s no variant is
    started (here the bound is made to have run out before the first), and the note says which bound stopped it."""
    from encapverify import params

    monkeypatch.setattr(synth, "SUGGEST_CLOCK_SLACK", -10**6)
    got = synth.suggest(params.load(REF.parent / "broken" / "liveness-annulus.toml"), timeout=1)
    assert [s.key for s in got] == [""]
    assert "stopped after deciding 0 variants of the file, when their clock bound of 100 x 1^2 + -1e+06 s ran out" in got[0].text()


class _Above(synth.Oracle):
    """Holds exactly when one key is at least ``bound``: a premise with an irrational limit,
    placed at any scale without the rest of a design."""

    def __init__(self, path: str, bound: Fraction) -> None:
        super().__init__()
        self.path, self.bound = path, bound

    def holds(self, p) -> bool:
        self.calls += 1
        return synth.key(p, self.path).get(p) >= self.bound

    def failing(self, p) -> list[str]:
        return [] if self.holds(p) else ["above"]


@pytest.mark.parametrize("scale", [Fraction(1), Fraction(1, 10**10), Fraction(10**10)])
def test_suggest_and_synth_search_alike_at_every_scale(ref, scale) -> None:
    """The searches' tolerances and first steps are relative to the values searched: a design
    written in other units gets the same digits. At ``10^-10`` the suggestion read ``3e-10`` for a
    limit of ``2.19e-10`` (absolute floors of ``10^-6`` and ``10^-3``), and suggestions below
    ``10^-9`` were ordered by absolute change."""
    import sympy as sp

    path = "target_defaults.r_encap"
    k = synth.key(ref, path)
    p = k.set(ref, Fraction(214, 100) * scale)
    limit = sp.sqrt(sp.Rational(24, 5)) * sp.Rational(scale.numerator, scale.denominator)   # 2.19089...
    bound = Fraction(str(sp.N(limit, 40)))
    oracle = _Above(path, bound)
    inside, outside = synth.nearest_feasible(oracle, k, p, 1)
    assert inside >= bound > outside and inside - outside <= Fraction(1, 10**9) * inside
    out: list[synth.Suggestion] = []
    synth._suggest_keys(oracle, p, [path], ["above"], "paper", out)
    assert [s.suggested / scale for s in out] == [Fraction(21909, 10**4)]
    best, _ = synth._just_inside(oracle, k, p, limit, -1)
    assert best >= bound and (best - bound) / bound <= Fraction(1, 10**9)
    assert best / scale == synth._just_inside(_Above(path, bound / scale), k, k.set(ref, Fraction(214, 100)),
                                              limit / sp.Rational(scale.numerator, scale.denominator), -1)[0]
    near = synth.Suggestion("a", scale, scale * Fraction(11, 10), "")
    far = synth.Suggestion("b", 1000 * scale, 1000 * scale * Fraction(2), "")
    assert sorted([far, near], key=lambda s: abs(s.suggested - s.current) / synth._size(s.current)) == [near, far]


def test_places_is_the_coarsest_decimal_unit_within_a_tolerance() -> None:
    for tol, n in [(Fraction(219, 100) * 10**6, -6), (Fraction(1), 0), (Fraction(99, 100), 1), (Fraction(1, 10**16), 16),
                   (Fraction(10**8), -8), (Fraction(10**8 - 1), -7)]:
        assert synth._places(tol) == n
        assert Fraction(10) ** -n <= tol < Fraction(10) ** (1 - n)


def test_an_optimum_without_a_closed_form_is_written_as_the_shortest_decimal_that_holds() -> None:
    """A polygon's annulus-inside condition is decided by its own code (no comparison of formulas records it), so
    the largest r_g^encap of examples/sharp-corner.toml is bracketed by bisection; the value written is the decimal
    with the fewest places in the bracket that holds, 4.79, not the bracket's end 4.789999999996143742464482784271240234375."""
    sharp = load(ROOT / "examples" / "sharp-corner.toml")
    path = "target_defaults.r_encap"
    res = synth.synthesize(sharp, [path], path, "maximize", timeout=1.0)
    assert res.value == Fraction(479, 100) and res.attained is None and "no closed form" in res.optimum
    assert res.binding == ("model.geometry",) and holds(res.params)
    assert not holds(synth.key(sharp, path).set(res.params, res.value + Fraction(1, 10**6)))


def test_a_rectangles_annulus_inside_binds_with_its_closed_form(ref) -> None:
    """model.geometry records the comparisons that keep an annulus inside a rectangle: the least width of the
    reference's room is x + r_g^encap = 10 + 2.14 = 607/50, attained (it was bracketed, and written 12.14 from the
    bracket, before)."""
    res = synth.synthesize(ref, ["environment.width"], "environment.width", "minimize", timeout=1.0)
    assert (res.value, res.attained, res.binding) == (Fraction(607, 50), True, ("model.geometry",))
    assert "environment.width >= 607/50" in res.condition and holds(res.params)
    assert not holds(synth.key(ref, "environment.width").set(res.params, res.value - Fraction(1, 10**9)))


@pytest.mark.parametrize("good,bad,short", [("12.1400000000085", "12.1399999999994", "12.14"), ("12.2", "12.13", "12.2"),
                                            ("2.18991642838502", "2.18991642838510", "2.18991642838509"), ("-5", "-7", "-6"),
                                            ("3", "3.000000000001", "3"), ("0.000000000001", "0.000000000002", "0.000000000001")])
def test_the_shortest_decimal_of_a_bracket(good: str, bad: str, short: str) -> None:
    g, b = Fraction(good), Fraction(bad)
    got = synth._shortest_decimal(g, b)
    assert got == Fraction(short)
    assert min(g, b) <= got <= max(g, b) and got != b


class _AtMost(_Above):
    """Holds exactly when the key is at most ``bound`` (strictly below it when ``strict``)."""

    def __init__(self, path: str, bound: Fraction, strict: bool = False) -> None:
        super().__init__(path, bound)
        self.strict = strict

    def holds(self, p) -> bool:
        self.calls += 1
        v = synth.key(p, self.path).get(p)
        return v < self.bound if self.strict else v <= self.bound


def test_a_search_from_the_smallest_number_a_file_takes_reaches_a_far_optimum(ref) -> None:
    """The first step is relative to the start, so from 1e-12 the doubling must reach 10^12: 60 doublings
    reached 1.4e5 and reported a bound of 7e5 as unbounded."""
    path = "target_defaults.r_encap"
    k = synth.key(ref, path)
    start = k.set(ref, Fraction(1, 10**12))
    res = synth._synthesize(_AtMost(path, Fraction(7 * 10**5)), start, [path], path, "maximize", Fraction(1, 10**9))
    assert not res.unbounded and res.value == Fraction(7 * 10**5), res.optimum


def test_just_inside_a_large_strict_optimum_steps_by_a_whole_unit(ref) -> None:
    """At 1.55e10 the tolerance rounds to tens; a value that rounds onto a strict optimum steps inside by 10
    (Fraction(1, 10**-1) raised TypeError, an internal error of synth)."""
    import sympy as sp

    path = "robot.beta"
    k = synth.key(ref, path)
    bound = Fraction(155 * 10**8)
    best, q = synth._just_inside(_AtMost(path, bound, strict=True), k, ref, sp.Integer(155 * 10**8), 1)
    assert best == bound - 10 and k.get(q) == best


def test_an_unknown_beyond_the_last_value_that_holds_is_not_an_optimum(ref) -> None:
    """The reference's lattice places 116 robots and Lemma V.3 (1) is unknown at 117 (neither the lattice nor the
    area bound decides it): the search stops with exit 3 saying so, where it reported "optimum 116 (attained)"."""
    from encapverify.checker import check_params as check

    k = synth.key(ref, "swarm.count")
    assert check(k.set(ref, Fraction(116))).by_id("deadlock.placement").verdict == Verdict.HOLDS
    assert check(k.set(ref, Fraction(117))).by_id("deadlock.placement").verdict == Verdict.UNKNOWN
    with pytest.raises(synth.SearchStopped, match="every check holds at swarm.count = 116, but at 117 "
                                                  "deadlock.placement is unknown, not violated"):
        synth.synthesize(ref, ["swarm.count"], "swarm.count", "maximize", timeout=1.0)
    out, err = io.StringIO(), io.StringIO()
    assert main(["synth", str(REF), "--free", "swarm.count", "--maximize", "swarm.count", "--timeout", "1"], out, err) == 3
    assert out.getvalue() == "" and "unknown, not violated" in err.getvalue()


def test_a_corrected_premise_binds_with_its_closed_form() -> None:
    """The closed form is read from what the binding check compared (its premise's declared trees), so the
    corrected and audit premises have one too. Under the corrected theory the least r_g^encap of
    examples/corrected.toml is the audit's Lemma V.5 (2) bound r_r + 2 d_max + sqrt(r_gs^2 + r_r^2 - 2 r_r r_gs
    cos(pi/8)), computed here independently; it was only bracketed ("no closed form for the binding premise")."""
    cor = load(ROOT / "examples" / "corrected.toml")
    path = "target_defaults.r_encap"
    res = synth.synthesize(cor, [path], path, "minimize", theory="corrected")
    expect = 0.5 + 2 * 0.07 + g(2.0)
    assert res.binding == ("audit.liveness.annulus.t1",) and "no closed form" not in res.optimum
    assert res.optimum_float == pytest.approx(expect, abs=1e-14)
    assert res.attained is False and "Lemma V.5 (2)" in res.condition and path in res.condition
    oracle = synth.Oracle(theory="corrected")
    k = synth.key(cor, path)
    assert oracle.holds(res.params) and 0 < float(res.value) - expect < 1e-8
    assert not oracle.holds(k.set(res.params, Fraction(math.floor(expect * 10**12), 10**12)))


def test_a_geometry_comparison_binds_with_its_closed_form(ref) -> None:
    """model.geometry's comparisons are recorded too: the largest r_r of the reference is r_r^safe / 2 = 13/20."""
    res = synth.synthesize(ref, ["robot.radius"], "robot.radius", "maximize")
    assert res.value == Fraction(13, 20) and res.attained is True and res.binding == ("model.geometry",)
    assert "2*robot.radius" in res.condition
    k = synth.key(ref, "robot.radius")
    assert holds(res.params) and not holds(k.set(res.params, res.value + Fraction(1, 10**9)))


class _Compares(synth.Oracle):
    """One check, deadlock.beta_r_lower, that compares ``beta_r >= 3/2`` with ``beta_r`` the key's value times
    ``scale`` (1: the key itself; 2: a function of it), and compares ``other`` in place of 3/2 beyond ``switch``."""

    limit = Fraction(3, 2)

    def __init__(self, scale: Fraction, switch: Fraction | None = None, other: bool = False) -> None:
        super().__init__()
        self.scale, self.switch, self.other = scale, switch, other

    def checked(self, p):
        from encapverify.checker import CheckResult, Compared

        v = synth.key(p, "robot.beta").get(p) * self.scale
        lim = self.limit
        bound = ("rat", lim.numerator, lim.denominator) if self.switch is None or v >= self.switch else ("rat", 7, 5)
        ok = v >= lim
        c = Compared(("sym", "beta_r"), ">=", bound, {"beta_r": v})
        out = {"deadlock.beta_r_lower": CheckResult("deadlock.beta_r_lower", "", Verdict.HOLDS if ok else Verdict.VIOLATED,
                                                    None, "", compared=(c,))}
        if self.other:  # a check decided by its own code that fails with it
            out["deadlock.placement"] = CheckResult("deadlock.placement", "", out["deadlock.beta_r_lower"].verdict, None, "")
        return out


def test_a_closed_form_needs_the_key_itself_in_the_same_comparison(ref) -> None:
    """The closed form is taken only when every symbol the key moves is the key at both ends of the bracket, in
    the same trees: a symbol that is twice the key, or a check that compares another bound past the bracket,
    gives none (the optimum is then bracketed), where the key itself gives 3/2 exactly."""
    import sympy as sp

    k = synth.key(ref, "robot.beta")
    good = k.set(ref, Fraction(151, 100))
    root, cond = synth._exact_boundary(_Compares(Fraction(1)), k, good, Fraction(149, 100))
    assert root == sp.Rational(3, 2) and cond.check == "deadlock.beta_r_lower" and not cond.strict
    assert synth._exact_boundary(_Compares(Fraction(2)), k, k.set(ref, Fraction(76, 100)), Fraction(74, 100)) is None
    assert synth.binding_conditions(_Compares(Fraction(1), switch=Fraction(3, 2)), k, good, Fraction(149, 100)) == []
    # a check failing with it that no comparison records may turn false first: no closed form
    assert synth._exact_boundary(_Compares(Fraction(1), other=True), k, good, Fraction(149, 100)) is None


def test_a_check_combined_over_targets_keeps_each_targets_comparison() -> None:
    """safety.influence.target of examples/three-targets.toml is combined over its three targets: the least
    beta_g is still the closed form beta_g > d_max + sqrt(r_gs^2 + r_r^2 - 2 r_r r_gs cos(pi/8)) (computed here),
    not a bracket."""
    three = load(ROOT / "examples" / "three-targets.toml")
    res = synth.synthesize(three, ["target_defaults.beta"], "target_defaults.beta", "minimize", timeout=1.0)
    assert res.binding == ("safety.influence.target",) and "no closed form" not in res.optimum
    assert res.optimum_float == pytest.approx(0.07 + g(2.0), abs=1e-14) and res.attained is False
    assert len(fmt(res.value)) <= 12


def test_a_comparison_at_a_tie_does_not_hide_the_binding_one(ref) -> None:
    """With r_e^safe = r_r (a tie that holds), the least r_r^safe is still 2 r_r = 1 and the least r_g^safe still
    r_g + r_r = 3/2: the comparison taken is the one that turns false across the bracket, decided exactly, not the
    one nearest to failing at the good end."""
    tie = loads(edited("reference.toml", [("r_safe = 1.0 ", "r_safe = 0.5 ")]), "tie.toml")
    assert tie.environment.r_safe == tie.robot.radius and holds(tie)
    for path, best in (("robot.r_safe", Fraction(1)), ("target_defaults.r_safe", Fraction(3, 2))):
        res = synth.synthesize(tie, [path], path, "minimize", timeout=1.0)
        assert (res.value, res.attained, res.binding) == (best, True, ("model.geometry",)), res.optimum


def _band_file() -> str:
    """examples/broken/safety-initial-clearance.toml with robot 1 at [4.1, 3.0]: r_r^safe may lie in [1, 1.1] only
    (model.geometry below, the initial clearance of 1.1 above)."""
    return edited("broken/safety-initial-clearance.toml", [("[4.0, 3.0, 90.0]", "[4.1, 3.0, 90.0]")])


def test_a_narrow_feasible_band_between_two_failures_is_found() -> None:
    """Stepping down from 1.3, the search passed from 1.1336 (the initial clearance fails) to 0.967 (model.geometry
    fails) and said no value of robot.r_safe near 1.3 makes every check hold; the two values fail disjoint
    checks, so the band between them is searched. Robots 0 and 1 are 1.1 apart: the largest r_r^safe is 11/10."""
    p = loads(_band_file(), "band.toml")
    k = synth.key(p, "robot.r_safe")
    inside, outside = synth.nearest_feasible(synth.Oracle(timeout=1.0), k, p, -1, rel=Fraction(1, 1000))
    assert Fraction(1) <= inside <= Fraction(11, 10) < outside and outside - inside < Fraction(2, 1000)
    # the initial clearance records its nearest pair's comparison, so the limit is exact and, a tie holding, taken
    (s,) = synth.suggest(p, timeout=1.0, keys=["robot.r_safe"])
    assert s.suggested == Fraction(11, 10) and "the limit is 11/10" in s.note and holds(k.set(p, s.suggested))
    assert not holds(k.set(p, Fraction(11, 10) + Fraction(1, 10**9)))


class _Fails(synth.Oracle):
    """Checks ``a`` below ``lo`` and ``b`` above ``hi`` (``robot.r_safe``): every check holds in between when ``lo <=
    hi``; when ``lo > hi`` the two failures overlap and nothing holds."""

    def __init__(self, lo: Fraction, hi: Fraction) -> None:
        super().__init__()
        self.lo, self.hi = lo, hi

    def failing(self, p) -> list[str]:
        v = synth.key(p, "robot.r_safe").get(p)
        return [name for name, bad in (("a", v < self.lo), ("b", v > self.hi)) if bad]

    def holds(self, p) -> bool:
        return not self.failing(p)


def test_a_band_is_searched_only_between_disjoint_failures(ref) -> None:
    """A band of width 10^-6 between the geometric steps is found; with the failures overlapping there is none, and
    the search says so rather than reporting one."""
    k = synth.key(ref, "robot.r_safe")
    p = k.set(ref, Fraction(13, 10))
    inside, outside = synth.nearest_feasible(_Fails(Fraction(1), Fraction(1) + Fraction(1, 10**6)), k, p, -1)
    assert Fraction(1) <= inside <= Fraction(1) + Fraction(1, 10**6) < outside
    assert synth.nearest_feasible(_Fails(Fraction(1) + Fraction(1, 10**6), Fraction(1)), k, p, -1) is None


def test_a_disks_annulus_inside_binds_with_its_closed_form() -> None:
    """In a disk centred at the origin the annulus of a target at (3, 4) is inside while radius - r_g^encap >= 5: the
    least radius is 5 + 2.14 = 357/50, attained."""
    disk = loads(edited("reference.toml", [(RECTANGLE, 'shape = "disk"\nradius = 20.0'), ("center = [10.0, 10.0]", "center = [3.0, 4.0]"),
                                           ("count = 10 ", "count = 6 ")]), "disk.toml")
    assert disk.environment.shape == "disk" and disk.swarm.count == 6 and holds(disk)
    res = synth.synthesize(disk, ["environment.radius"], "environment.radius", "minimize", timeout=1.0)
    assert (res.value, res.attained, res.binding) == (Fraction(357, 50), True, ("model.geometry",)), res.optimum
    assert not holds(synth.key(disk, "environment.radius").set(res.params, res.value - Fraction(1, 10**9)))


def _two_targets() -> str:
    """examples/broken/safety-initial-clearance.toml in a 40 x 40 room with targets t1 at (10, 10) and t2 at (30, 10)
    (r_g^safe = 2.05, r_encap = 2.5, n_g = 4), robot 8 exactly 2 from t1 and robot 9 1.9999999999999 from t2."""
    initial = ("initial = [[3.0, 3.0, 0.0], [4.5, 3.0, 90.0], [3.0, 6.0, 0.0], [6.0, 6.0, 0.0], [3.0, 17.0, 0.0], "
               "[6.0, 17.0, 45.0], [17.0, 3.0, 0.0], [17.0, 6.0, 0.0], [12.0, 10.0, 0.0], [31.9999999999999, 10.0, 180.0]]")
    text = edited("broken/safety-initial-clearance.toml",
                  [("width = 20.0", "width = 40.0"), ("height = 20.0", "height = 40.0"), ("r_safe = 2.0 ", "r_safe = 2.05 "),
                   ("r_encap = 2.14 ", "r_encap = 2.5 "), ("required = 6 ", "required = 4 "),
                   ("center = [10.0, 10.0]", 'center = [10.0, 10.0]\n\n[[targets]]\nname = "t2"\ncenter = [30.0, 10.0]')])
    line = next(x for x in text.splitlines() if x.startswith("initial = "))
    return text.replace(line, initial)


def test_of_two_comparisons_that_turn_false_in_one_bracket_the_nearer_binds() -> None:
    """Robot 8 is 2 from target t1 and robot 9 is 1.9999999999999 from t2: both comparisons of the initial clearance
    turn false within the final bracket, and t1's, listed first, gave the optimum 2 ("a supremum, not attained"),
    where 2 fails; the root nearest the feasible end is 19999999999999/10^13, attained."""
    p = loads(_two_targets(), "two.toml")
    path = "target_defaults.r_safe"
    res = synth.synthesize(p, [path], path, "maximize", timeout=1.0)
    best = Fraction(19999999999999, 10**13)
    assert (res.value, res.attained) == (best, True), res.optimum
    k = synth.key(p, path)
    assert holds(res.params) and not holds(k.set(p, best + Fraction(1, 10**20))) and not holds(k.set(p, Fraction(2)))
    (s,) = synth.suggest(p, timeout=1.0, keys=[path])
    assert s.suggested == best and "the limit is 19999999999999/10000000000000 = 1.9999999999999 (allowed" in s.note


class _Excludes(_Compares):
    """The comparison says ``beta_r >= 1.4013`` while the checks hold only above it: a limit that its condition allows
    but a check refuses (a check without a comparison failing exactly there). 1.4013 is no bisection midpoint."""

    limit = Fraction(14013, 10000)

    def holds(self, p) -> bool:
        return synth.key(p, "robot.beta").get(p) > self.limit

    def failing(self, p) -> list[str]:
        return [] if self.holds(p) else ["deadlock.beta_r_lower"]

    def violated(self, p) -> bool:
        return not self.holds(p)


def test_a_rational_limit_that_a_check_refuses_is_not_given(ref) -> None:
    """Where the condition allows its rational root but the checks fail there, the root is not the optimum: synth
    brackets it and --suggest names no limit (both named it, as allowed or as a supremum not attained)."""
    k = synth.key(ref, "robot.beta")
    p = k.set(ref, Fraction(2))
    res = synth._synthesize(_Excludes(Fraction(1)), p, ["robot.beta"], "robot.beta", "minimize", Fraction(1, 10**9))
    assert res.attained is None and "no closed form" in res.optimum and res.value > Fraction(14013, 10000)
    out: list[synth.Suggestion] = []
    synth._suggest_keys(_Excludes(Fraction(1)), k.set(ref, Fraction(1)), ["robot.beta"], ["deadlock.beta_r_lower"], "paper", out)
    (s,) = out
    assert s.suggested > Fraction(14013, 10000) and "the limit" not in s.note


def test_the_room_premise_binds_with_its_closed_form() -> None:
    """corrected.liveness.room (R4) records the clearance it compares: under the corrected theory the largest r_g^encap
    of examples/corrected.toml, whose target is 10 from every wall with r_e^safe = 1, is 9, attained (it was bracketed)."""
    cor = load(ROOT / "examples" / "corrected.toml")
    path = "target_defaults.r_encap"
    res = synth.synthesize(cor, [path], path, "maximize", timeout=1.0, theory="corrected")
    assert (res.value, res.attained, res.binding) == (Fraction(9), True, ("corrected.liveness.room.t1",)), res.optimum
    oracle = synth.Oracle(theory="corrected")
    assert oracle.holds(res.params) and not oracle.holds(synth.key(cor, path).set(res.params, Fraction(9) + Fraction(1, 10**9)))
