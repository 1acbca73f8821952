"""Bounds of `check`: every file is decided or refused within its time bound, the same way on
every run, and a batch keeps a record for every file whatever one of them does."""

from __future__ import annotations

import io
import json
import math
import os
import signal
import time
from fractions import Fraction
from pathlib import Path

import pytest

from encapverify import exact, geometry, params
from encapverify.checker import _Context, check_params
from encapverify.cli import main
from encapverify.commands import check as check_cmd
from encapverify.verdict import Verdict

SLACK = 15.0
"""Seconds allowed beyond a time bound for starting the worker and reporting, on a loaded machine."""


def run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = main(list(argv), out=out, err=err)
    return code, out.getvalue(), err.getvalue()


def entry(out: str, k: int = 0) -> dict:
    return json.loads(out)["files"][k]


def checks_of(e: dict) -> dict[str, dict]:
    return {c["id"]: c for c in e["checks"] + e.get("audit", []) + e.get("corrected", [])}


def _polygon(reference_text: str, vertices: str) -> str:
    return reference_text.replace('shape = "rectangle"                # corner at (0, 0)\nwidth = 20.0\nheight = 20.0',
                                  f'shape = "polygon"\nvertices = {vertices}')


def _circle(n: int, r: float = 10.0, c: float = 10.0) -> str:
    return "[" + ", ".join(f"[{c + r * math.cos(2 * math.pi * k / n):.12f}, {c + r * math.sin(2 * math.pi * k / n):.12f}]"
                           for k in range(n)) + "]"


def _expression(reference_text: str, expr: str) -> str:
    return reference_text.replace('signal = { law = "inverse_square", strength = 1.0 }', f'signal = {{ law = "expression", expr = "{expr}" }}', 1)


# ------------------------------------------------------------------ the hard time bound


def test_a_check_that_never_finishes_is_stopped_at_the_bound(tmp_path: Path, reference_text: str, monkeypatch: pytest.MonkeyPatch) -> None:
    from encapverify import checker as check_mod

    whole = check_params(params.loads(reference_text, "whole.toml"))

    def forever(self: object) -> None:
        time.sleep(120)

    monkeypatch.setattr(check_mod._Context, "placement", forever)
    f = tmp_path / "slow.toml"
    f.write_text(reference_text)
    start = time.monotonic()
    code, out, _ = run("check", str(f), "--format", "json", "--timeout", "1")
    assert time.monotonic() - start < 1 + SLACK
    e = entry(out)
    assert code == 3 and e["verdict"] == "unknown"
    c = checks_of(e)
    assert c["model.geometry"]["verdict"] == "holds"  # decided before the bound: kept
    assert c["deadlock.placement"]["verdict"] == "unknown"
    assert c["deadlock.placement"]["message"] == "not decided: the time bound of 1 s (--timeout) was reached while this premise was being decided"
    assert c["deadlock.d_max"]["message"].endswith("was reached before this premise was reached")
    assert c["deadlock.d_max"]["method"] == "not decided (bound reached)"
    assert c["deadlock.d_max"]["repair"] == "allow more time with --timeout (now 1 s), or simplify the file"
    assert list(c) == [x.id for x in (*whole.checks, *whole.audit, *whole.corrected)]  # every check has its entry


def test_a_decision_that_ignores_the_stop_is_killed(tmp_path: Path, reference_text: str, monkeypatch: pytest.MonkeyPatch) -> None:
    from encapverify import checker as check_mod

    def deaf(self: object) -> None:
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGUSR1})
        time.sleep(120)

    monkeypatch.setattr(check_mod._Context, "placement", deaf)
    f = tmp_path / "deaf.toml"
    f.write_text(reference_text)
    start = time.monotonic()
    code, out, _ = run("check", str(f), "--format", "json", "--timeout", "1")
    assert time.monotonic() - start < 1 + check_cmd.STOP_GRACE + SLACK
    e = entry(out)
    assert code == 3 and e["verdict"] == "unknown" and [c["id"] for c in e["checks"]] == ["parameters"]
    assert e["checks"][0]["message"] == ("not decided: the time bound of 1 s (--timeout) was reached; the decision did not stop "
                                         "within 1 s of it and was ended, so nothing it decided is known")


def test_a_polygon_of_5000_vertices_is_decided_or_stopped_within_the_bound(tmp_path: Path, reference_text: str) -> None:
    f = tmp_path / "p5000.toml"
    f.write_text(_polygon(reference_text, _circle(5000)))
    start = time.monotonic()
    code, out, _ = run("check", str(f), "--format", "json", "--timeout", "2")
    assert time.monotonic() - start < 2 + SLACK
    assert code in (0, 3)  # holds, or (on a slow machine) some check was stopped
    assert entry(out)["verdict"] in ("holds", "unknown")


def test_memory_beyond_the_bound_is_unknown(tmp_path: Path, reference_text: str, monkeypatch: pytest.MonkeyPatch) -> None:
    from encapverify import checker as check_mod

    def hungry(self: object) -> None:
        hoard = []
        while True:
            hoard.append(bytearray(50 * 2**20))

    monkeypatch.setattr(check_mod._Context, "placement", hungry)
    monkeypatch.setattr(check_cmd, "MEMORY_LIMIT", 300 * 2**20)
    f = tmp_path / "hungry.toml"
    f.write_text(reference_text)
    code, out, _ = run("check", str(f), "--format", "json", "--timeout", "30")
    c = checks_of(entry(out))
    assert code == 3
    assert c["deadlock.placement"]["message"].startswith("not decided: the memory bound (300 MiB) was reached while")
    assert c["model.geometry"]["verdict"] == "holds"


# ------------------------------------------------------------------ the same verdict every run


def test_a_hard_expression_gives_the_same_verdict_on_every_run(tmp_path: Path, reference_text: str) -> None:
    import mpmath.ctx_iv  # noqa: F401 - loaded once here, inherited by the workers
    import sympy  # noqa: F401

    f = tmp_path / "exp64.toml"
    f.write_text(_expression(reference_text, "exp((beta-d)^64)"))
    seen = set()
    for _ in range(3):
        code, out, _ = run("check", str(f), "--format", "json", "--timeout", "2")
        c = checks_of(entry(out))["assumption3.monotone.robot"]
        seen.add((code, c["verdict"], c["message"]))
    assert len(seen) == 1
    code, verdict, message = seen.pop()
    assert (code, verdict) == (3, "unknown")
    assert "not decided within the work allowed by the time limit of 2 s (8,000 units; every run stops at the same point)" in message


def test_assumption3_stops_at_the_same_count_whatever_the_machine_speed() -> None:
    from encapverify import expression
    from encapverify.assumption3 import monotone

    law = params.SignalLaw("expression", Fraction(1), None, "exp((beta-d)^64)", expression.parse("exp((beta-d)^64)"))
    import mpmath.ctx_iv  # noqa: F401 - loaded before: the in-process clock backstop counts loading
    import sympy  # noqa: F401
    first = monotone(law, Fraction(138, 100), timeout=1)
    assert first.verdict == "unknown" and "(4,000 units;" in first.reason
    assert monotone(law, Fraction(138, 100), timeout=1) == first


def test_z3_is_bounded_by_its_resource_count_not_the_clock() -> None:
    S = ("sym", "c")
    q = Fraction(1, 17)
    lhs = ("add", ("mul", ("rat", 2, 1), S, S), ("rat", -1, 1))  # 2 cos^2 - 1 = cos(2 q pi): a tie
    env = {"c": exact.cos_of(q), "c2": exact.cos_of(2 * q)}
    big = exact.decide(lhs, "<=", ("sym", "c2"), env, timeout=10)
    assert big.verdict == Verdict.HOLDS and big.method.startswith("z3")
    small = [exact.decide(lhs, "<=", ("sym", "c2"), env, timeout=0.5) for _ in range(2)]
    assert small[0] == small[1] and small[0].verdict == Verdict.UNKNOWN
    assert "work bound for a time limit of 0.5 s" in small[0].method
    budget = exact.Z3Budget(10)
    exact.decide(lhs, "<=", ("sym", "c2"), env, budget=budget)
    assert 0 < budget.rlimit < exact.Z3_RLIMIT_PER_SECOND * 10  # the file's pool is drawn down


def test_cosine_minimal_polynomials_are_exact_and_fast() -> None:
    import sympy

    x = sympy.Symbol("x")
    start = time.perf_counter()
    for q in (Fraction(1, 17), Fraction(2, 45), Fraction(7, 3), Fraction(-5, 12), Fraction(1, 2), Fraction(3, 8)):
        coeffs, lo, hi = exact._minpoly_isolated(q)
        ours = sympy.Poly(list(reversed(coeffs)), x).monic()
        theirs = sympy.Poly(sympy.minimal_polynomial(sympy.cos(sympy.pi * sympy.Rational(q.numerator, q.denominator)), x), x).monic()
        assert ours == theirs
        enc = exact.cos_pi(q, 64)
        assert lo <= hi and max(lo, enc.lo) <= min(hi, enc.hi)  # both enclose cos(q pi)
    exact._minpoly_isolated.cache_clear()
    t = time.perf_counter()
    coeffs, lo, hi = exact._minpoly_isolated(Fraction(1, 60))
    assert time.perf_counter() - t < 0.5  # sympy's minimal_polynomial took seconds for this one
    assert len(coeffs) == 17 and 0 <= hi - lo < Fraction(1, 2**50) and abs(float(lo) - math.cos(math.pi / 60)) < 1e-15
    assert time.perf_counter() - start < 10
    with pytest.raises(exact._NoEncoding, match="degree 320; the exact solver takes degrees up to 64"):
        exact._minpoly_isolated(Fraction(1, 1200))


# ------------------------------------------------------------------ batches: a record for every file


def test_a_file_that_fails_does_not_take_the_batch_with_it(tmp_path: Path, reference_text: str, monkeypatch: pytest.MonkeyPatch) -> None:
    from encapverify import checker as check_mod

    original = check_mod.check_params

    def failing(prm: params.Params, **kw: object) -> object:
        if prm.path.endswith("b.toml"):
            raise ZeroDivisionError("float division by zero")
        return original(prm, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(check_mod, "check_params", failing)
    monkeypatch.setattr(check_cmd, "PARALLEL_FROM", 3)  # the batch path, with a worker per core
    for name in "abcd":
        (tmp_path / f"{name}.toml").write_text(reference_text)
    code, out, err = run("check", str(tmp_path), "--format", "json")
    files = json.loads(out)["files"]
    assert code == 70
    assert [Path(f["path"]).name for f in files] == ["a.toml", "b.toml", "c.toml", "d.toml"]
    bad = files[1]
    assert bad["verdict"] == "error" and bad["internal"] is True
    assert bad["error"] == f"{tmp_path / 'b.toml'}: internal error (ZeroDivisionError: float division by zero); please report it with this file (ENCAPVERIFY_DEBUG=1 shows the traceback)"
    assert [f["verdict"] for f in files[::2]] == ["holds", "holds"] and files[3]["verdict"] == "holds"
    assert "b.toml: internal error" in err
    code, out, _ = run("check", str(tmp_path), "--brief")
    assert code == 70 and "4 files: error 1, holds 3" in out


def test_an_internal_error_wins_over_bad_input() -> None:
    from encapverify.commands.check import Rendered, exit_status

    bad = Rendered("a", None, "a: bad", "")
    crashed = Rendered("b", None, "b: internal error", "", internal=True)
    assert exit_status([bad]) == 2 and exit_status([bad, crashed]) == 70


# ------------------------------------------------------------------ special files and link loops


def test_special_files_are_refused_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    start = time.monotonic()
    for path in (str(fifo), "/dev/zero"):
        code, out, err = run("check", path, "--format", "json")
        assert code == 2
        assert entry(out)["error"] == f"{path}: is not a regular file (a pipe, device or socket); give a TOML parameter file"
    assert time.monotonic() - start < SLACK


def test_a_recursive_walk_never_follows_a_link_loop(tmp_path: Path, reference_text: str) -> None:
    sub = tmp_path / "d" / "sub"
    sub.mkdir(parents=True)
    (sub / "a.toml").write_text(reference_text)
    for k in range(4):  # four loops: following them would multiply the paths without end
        (sub / f"up{k}").symlink_to("..")
    start = time.monotonic()
    for arg in (str(tmp_path / "d"), str(tmp_path / "d" / "**" / "*.toml"), str(tmp_path / "d" / "**")):
        code, out, _ = run("check", arg, "--format", "json")
        assert code == 0 and [f["path"] for f in json.loads(out)["files"]] == [str(sub / "a.toml")]
    assert time.monotonic() - start < SLACK
    assert check_cmd._glob(str(tmp_path / "d" / "*" / "*.toml")) == [str(sub / "a.toml")]


# ------------------------------------------------------------------ large and degenerate inputs


def test_polygon_checks_are_linear_in_the_vertices() -> None:
    vs = tuple((Fraction(f"{10 + 10 * math.cos(2 * math.pi * k / 5000):.12f}"), Fraction(f"{10 + 10 * math.sin(2 * math.pi * k / 5000):.12f}"))
               for k in range(5000))
    start = time.perf_counter()
    assert geometry.polygon_problem(vs) is None
    d2 = geometry.diameter2(vs)
    assert d2 >= geometry.dist2(vs[0], vs[2500]) and abs(float(d2) - 400) < 1e-9
    assert time.perf_counter() - start < 5  # the quadratic test took over a minute
    assert geometry.polygon_problem(tuple(reversed(vs))) == geometry.CLOCKWISE
    star = tuple((Fraction(round(10 * math.cos(4 * math.pi * k / 5), 3)), Fraction(round(10 * math.sin(4 * math.pi * k / 5), 3))) for k in range(5))
    assert geometry.polygon_problem(star) == ("the edges turn around 2 times, so the polygon crosses itself; vertices must be listed "
                                              "counter-clockwise and form a strictly convex polygon")


def test_the_linear_polygon_test_agrees_with_every_vertex_against_every_edge() -> None:
    import random

    def quadratic(vs: tuple[geometry.Point, ...]) -> bool:
        n = len(vs)
        return all(vs[i] != vs[(i + 1) % n] for i in range(n)) and all(
            geometry.cross(vs[i], vs[(i + 1) % n], vs[j]) > 0 for i in range(n) for j in range(n) if j not in (i, (i + 1) % n))

    rng = random.Random(7)
    valid = 0
    for _ in range(1500):
        vs = tuple((Fraction(rng.randint(0, 6), rng.choice((1, 2))), Fraction(rng.randint(0, 6))) for _ in range(rng.randint(3, 7)))
        ok = quadratic(vs)
        valid += ok
        assert (geometry.polygon_problem(vs) is None) == ok, vs
        if ok:
            assert geometry.diameter2(vs) == max(geometry.dist2(a, b) for a in vs for b in vs)
    assert valid > 50


def test_a_1000_vertex_polygon_and_3000_robots_are_decided(reference_text: str) -> None:
    prm = params.loads(_polygon(reference_text, _circle(1000)), "p1000.toml")
    start = time.perf_counter()
    res = check_params(prm)
    assert res.verdict == Verdict.HOLDS and "convex polygon with 1000 vertices" in res.by_id("model.geometry").message
    side = 55
    init = ", ".join(f"[{3 + 2 * (k % side)}.0, {3 + 2 * (k // side)}.0, 0.0]" for k in range(3000))
    text = (reference_text.replace("count = 10 ", f"count = 3000\ninitial = [{init}]\n#", 1)
            .replace("width = 20.0", "width = 130.0").replace("height = 20.0", "height = 130.0")
            .replace("center = [10.0, 10.0]", "center = [125.0, 125.0]"))
    prm = params.loads(text, "r3000.toml")
    c = check_params(prm).by_id("safety.initial_clearance")
    assert c.verdict == Verdict.HOLDS and c.margin == pytest.approx(0.7)  # robots 2 apart, r_r^safe 1.3
    crowd = text.replace("[5.0, 3.0, 0.0]", "[3.5, 3.0, 0.0]", 1)
    c = check_params(params.loads(crowd, "crowd.toml")).by_id("safety.initial_clearance")
    assert c.verdict == Verdict.VIOLATED and c.message == "robots 0 and 1 are 0.5 apart, closer than r_r^safe = 1.3"
    # quadratic in the robots, this took minutes; about 10 s now, so the bound leaves room for a loaded machine
    assert time.perf_counter() - start < 60


def test_many_targets_are_separated_in_near_linear_time(reference_text: str) -> None:
    from dataclasses import replace

    prm = params.loads(reference_text, "t.toml")
    t0 = prm.targets[0]
    ts = tuple(replace(t0, name=f"t{k}", center=(Fraction(20 * (k % 40)), Fraction(20 * (k // 40))), beta=Fraction(8)) for k in range(1200))
    ctx_check = _Context(replace(prm, targets=ts), 10.0)
    start = time.perf_counter()
    c = ctx_check.target_separation()
    assert time.perf_counter() - start < 10
    assert c.verdict == Verdict.HOLDS and c.margin == pytest.approx(20 - 17)
    assert c.message == "closest pair t0, t1 is 3 beyond beta_g + beta_g' + 2 r_r"
    close = ts[:1] + (replace(ts[1], center=(Fraction(5), Fraction(0))),) + ts[2:]
    c = _Context(replace(prm, targets=close), 10.0).target_separation()
    assert c.verdict == Verdict.VIOLATED and c.message.startswith("t0 and t1 are 5 apart; they must be")


@pytest.mark.parametrize("vertices,fragment", [
    ("[[1.0, 1.0], [1.0, 1.0], [1.0, 1.0]]", "environment.vertices: vertices 0 and 1 coincide"),
    ("[[0.0, 0.0], [1e-12, 0.0], [0.0, 1e-12]]", "target t1 at (10, 10): its centre lies outside the environment"),
])
def test_degenerate_polygons_are_refused_or_decided_never_a_crash(tmp_path: Path, reference_text: str, vertices: str, fragment: str) -> None:
    f = tmp_path / "deg.toml"
    f.write_text(_polygon(reference_text, vertices))
    code, out, _ = run("check", str(f), "--format", "json")
    geo = checks_of(entry(out))["model.geometry"]
    assert code == 1 and geo["verdict"] == "violated" and fragment in geo["message"]


def test_the_simulator_refuses_a_polygon_that_is_not_convex(tmp_path: Path, reference_text: str) -> None:
    from encapverify.errors import ParamError
    from encapverify.sim.setup import build

    prm = params.loads(_polygon(reference_text, "[[1.0, 1.0], [1.0, 1.0], [1.0, 1.0]]"), "deg.toml")
    with pytest.raises(ParamError, match=r"environment.vertices: vertices 0 and 1 coincide; the simulator needs a strictly convex polygon"):
        build(prm)


def test_the_simulators_refusals_name_the_line_of_their_key(tmp_path: Path, reference_text: str) -> None:
    """A refusal found on the parameters after reading (a polygon the simulator cannot run, a
    swarm that does not fit) still gets its key's line in the file."""
    bad = tmp_path / "deg.toml"
    bad.write_text(_polygon(reference_text, "[[1.0, 1.0],\n  [1.0, 1.0], [1.0, 1.0]]"))
    line = bad.read_text().split("\n").index("vertices = [[1.0, 1.0],") + 1
    code, _, err = run("simulate", str(bad), "--episodes", "1", "--steps", "5")
    assert code == 2 and f"deg.toml:{line}: environment.vertices: vertices 0 and 1 coincide" in err, err
    crowd = tmp_path / "crowd.toml"
    crowd.write_text(reference_text.replace("count = 10 ", "count = 20000 "))
    line = next(k for k, t in enumerate(crowd.read_text().split("\n"), 1) if t.startswith("count = 20000"))
    code, _, err = run("simulate", str(crowd), "--episodes", "1", "--steps", "5")
    assert code == 2 and f"crowd.toml:{line}: swarm.count: is 20000, but at most 250 robots fit" in err, err


@pytest.mark.parametrize("change,verdict", [
    (("beta = 1.38", "beta = 1e12"), Verdict.VIOLATED),
    # a room of 10^12 x 10^12: decided by a window of the lattice (placement.MAX_CANDIDATES)
    (("width = 20.0\nheight = 20.0", "width = 1e12\nheight = 1e12"), Verdict.HOLDS),
    (("count = 10 ", "count = 1\ninitial = [[1e12, 1e12, 0.0]]\n#"), Verdict.VIOLATED),
])
def test_the_largest_numbers_allowed_are_decided(reference_text: str, change: tuple[str, str], verdict: Verdict) -> None:
    res = check_params(params.loads(reference_text.replace(*change, 1), "big.toml"))
    assert res.verdict == verdict
    json.dumps(res.to_json())  # every margin and derived value is a number or null


def test_values_beyond_the_float_range_are_decided_exactly() -> None:
    huge = Fraction(10**400)
    assert exact.enclosure(huge) == (1.7976931348623157e308, math.inf)
    d = exact.decide(("sym", "x"), "<", ("sym", "y"), {"x": huge, "y": huge + 1})
    assert d.verdict == Verdict.HOLDS and d.method == "interval arithmetic (64 bits)"
    assert exact.Interval.point(-huge).mid() == -math.inf


def test_numbers_beyond_the_stated_range_are_refused(tmp_path: Path, reference_text: str) -> None:
    for old, new in (("beta = 1.38", "beta = 1e308"), ("width = 20.0", "width = 1e308"), ("d_max = 0.07", "d_max = 0." + "1" * 10_000)):
        f = tmp_path / "far.toml"
        f.write_text(reference_text.replace(old, new, 1))
        for command in ("check", "bounds"):
            code, out, err = run(command, str(f))
            assert code == 2 and ("out of range" in out + err or "significant digits" in out + err), (command, new[:20])


@pytest.mark.parametrize(("text", "decided_at"), [
    # an exponential of an exponential whose values no interval encloses: sympy's own numeric
    # evaluation of it (in its assumptions and simplify) ran without bound, past every time limit
    ("exp(exp(exp(exp(2*beta-d))))", None),
    ("exp(exp(exp(exp(exp(beta-d)))))-exp(exp(exp(exp(exp(0)))))", None),
    # sqrt nested 60 deep, which sympy merges into one root of degree 2^60: evaluating it at a
    # rational point searched for perfect powers without bound
    ("sqrt(" * 60 + "beta-d" + ")" * 60, 40),
])
def test_hostile_laws_stop_by_the_work_count_not_the_clock(text: str, decided_at: int | None) -> None:
    """Each law is decided, or left unknown, within its work count, the same at every time limit
    up to the one that decides it: never by the clock backstop, so the verdict does not depend on
    the machine's speed."""
    from encapverify import expression
    from encapverify.assumption3 import monotone

    law = params.SignalLaw("expression", Fraction(1), None, text, expression.parse(text))
    import mpmath.ctx_iv  # noqa: F401 - loaded before: the in-process clock backstop counts loading
    import sympy  # noqa: F401
    for timeout in (2, 10, 40):
        got = monotone(law, Fraction(138, 100), timeout=timeout)
        assert "time limit of" not in got.reason or "work allowed" in got.reason, got.reason
        if decided_at is not None and timeout >= decided_at:
            assert got.verdict == "holds", got
        else:
            assert got.verdict == "unknown", got
            if decided_at is None:
                assert "too large to enclose" in got.reason, got.reason
