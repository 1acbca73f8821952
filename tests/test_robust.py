"""Edges that must end in a verdict or a clear refusal: a tampered replay, scheduler errors, size
limits, and the messages and annotations of docs/interface.md sections 3, 4 and 5."""

from __future__ import annotations

import io
import json
import re
import time
from dataclasses import replace
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from encapverify import cluster, params, synth, tomlwrite
from encapverify.checker import check_params
from encapverify.cli import main
from encapverify.commands import _args
from encapverify.errors import UsageError
from encapverify.falsifier import counterexample as cx
from encapverify.falsifier import replay
from encapverify.params import fmt
from encapverify.sim import engine
from encapverify.sim.setup import build
from encapverify.verdict import Verdict
from tests.conftest import EXAMPLES

REF = EXAMPLES / "reference.toml"


def run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = main(list(argv), out, err)
    return code, out.getvalue(), err.getvalue()


# ------------------------------------------------------------------ a tampered replay


@pytest.fixture(scope="module")
def record() -> str:
    """A safety counterexample written by :func:`encapverify.falsifier.counterexample.build`: two
    robots start 1 apart (r_r^safe = 1.3), so the violation is at step 0 whatever the seed."""
    base = params.load(REF)
    prm = replace(base, name="pair", swarm=params.Swarm(2, ((Fraction(5), Fraction(5), Fraction(0)),
                                                            (Fraction(6), Fraction(5), Fraction(180)))),
                  simulation=replace(base.simulation, steps=3, episodes=1, seed=7),
                  controller=params.Controller((("kernel", "numpy"),)), source_text="")
    draft = params.loads(tomlwrite.dumps(prm, extra={"counterexample": {"lemma": "safety", "seed": 7, "episode": 0, "step": 0}}),
                         "draft.toml")
    finding = replay(draft).finding
    assert finding is not None and finding.step == 0 and finding.robots == (0, 1) and finding.source == "robot"
    ce = cx.build(prm, finding, source="pair.toml", name="pair", premises_hold=False, failing=("safety.initial_clearance",),
                  description="two robots 1 apart", found_by="tests/test_robust.py")
    assert ce.replayed
    return ce.text


def _replay_file(tmp_path: Path, text: str, *extra: str) -> tuple[int, str, str]:
    path = tmp_path / "ce.toml"
    path.write_text(text)
    return run("replay", str(path), *extra)


def _in_table(text: str, key: str, value: str) -> str:
    head, table = text.split("[counterexample]\n")
    new, n = re.subn(rf"^{key} = .*$", f"{key} = {value}", table, count=1, flags=re.M)
    assert n == 1
    return head + "[counterexample]\n" + new


def test_the_record_holds_its_fingerprint_source_and_full_margin(record: str) -> None:
    rec = dict(params.loads(record, "ce.toml").counterexample or ())
    p = params.loads(record, "ce.toml")
    assert rec["params_sha256"] == cx.fingerprint(p, 7, 0)
    assert rec["source"] == "robot"
    assert float(rec["margin"]) == 1.0 - 1.3         # the float itself, not 9 decimals of it
    assert re.search(r"^margin = -0\.30000000000000004$", record, re.M)


def test_an_untouched_record_recurs_exactly(record: str, tmp_path: Path) -> None:
    code, out, _ = _replay_file(tmp_path, record)
    assert code == 1 and "result: the violation recurs exactly" in out
    code, out, _ = _replay_file(tmp_path, record, "--format", "json")
    data = json.loads(out)
    assert (data["status"], data["exact"], data["differences"]) == ("exact", True, [])
    assert data["found"]["source"] == "robot" and data["params_sha256"] == data["recorded"]["params_sha256"]


def test_layout_comments_name_and_spelling_keep_the_fingerprint(record: str, tmp_path: Path) -> None:
    text = record.replace('name = "pair"', 'name = "renamed"   # another name').replace("radius = 0.5\n", "radius = 0.50\n", 1)
    text = text.replace("# Replay it exactly", "# edited: replay it exactly")
    assert text != record
    code, out, _ = _replay_file(tmp_path, text)
    assert code == 1 and "recurs exactly" in out


def test_the_robots_recorded_in_another_order_are_the_same_robots(record: str, tmp_path: Path) -> None:
    robots = dict(params.loads(record, "ce.toml").counterexample or ())["robots"]
    assert len(robots) == 2
    code, out, _ = _replay_file(tmp_path, _in_table(record, "robots", str(list(reversed(robots)))))
    assert code == 1 and "recurs exactly" in out
    code, out, _ = _replay_file(tmp_path, _in_table(record, "robots", str([robots[0]])))
    assert "differs" in out and f"robots {list(robots)} (recorded [{robots[0]}])" in out


def test_a_start_moved_by_a_thousandth_differs_from_the_record(record: str, tmp_path: Path) -> None:
    text = record.replace("initial = [[5.0, 5.0, 0.0]", "initial = [[5.001, 5.0, 0.0]")
    assert text != record
    code, out, _ = _replay_file(tmp_path, text, "--format", "json")
    data = json.loads(out)
    assert code == 1 and data["recurs"] and not data["exact"] and data["status"] == "differs"
    assert data["differences"][0].startswith("the parameters, start, seed or episode are not those the record was made with")
    assert data["differences"][1] == f"margin {data['found']['margin']!r} (recorded {1.0 - 1.3!r})"
    assert data["found"]["margin"] == pytest.approx(0.999 - 1.3, abs=1e-12)   # robot 0 moved towards robot 1
    code, out, _ = _replay_file(tmp_path, text)
    assert "result: a safety violation recurs, differs from the record: the parameters, start" in out
    assert "recurs exactly" not in out


def test_a_changed_seed_differs_although_the_violation_is_the_same(record: str, tmp_path: Path) -> None:
    code, out, _ = _replay_file(tmp_path, _in_table(record, "seed", "8"), "--format", "json")
    data = json.loads(out)
    assert code == 1 and data["status"] == "differs" and len(data["differences"]) == 1
    assert "seed or episode" in data["differences"][0]
    assert data["found"]["step"] == 0 and data["found"]["margin"] == 1.0 - 1.3


def test_a_changed_margin_differs(record: str, tmp_path: Path) -> None:
    # -0.3 is the recorded -0.30000000000000004 to 1e-12 relative: still exact
    code, out, _ = _replay_file(tmp_path, _in_table(record, "margin", "-0.3"), "--format", "json")
    assert json.loads(out)["status"] == "exact"
    code, out, _ = _replay_file(tmp_path, _in_table(record, "margin", "-0.3000001"), "--format", "json")
    data = json.loads(out)
    assert code == 1 and data["status"] == "differs"
    assert data["differences"] == [f"margin {1.0 - 1.3!r} (recorded -0.3000001)"]


def test_a_record_without_fingerprint_cannot_be_confirmed(record: str, tmp_path: Path) -> None:
    legacy = re.sub(r"^params_sha256 = .*\n", "", record, flags=re.M)
    legacy = re.sub(r"^source = .*\n", "", legacy, flags=re.M)
    legacy = _in_table(legacy, "margin", "-0.3")         # older files wrote 9 decimals
    code, out, _ = _replay_file(tmp_path, legacy)
    assert code == 1 and "the record cannot be confirmed exactly" in out and "recurs exactly" not in out
    code, out, _ = _replay_file(tmp_path, legacy, "--format", "json")
    assert (json.loads(out)["status"], json.loads(out)["exact"]) == ("unconfirmed", False)


@pytest.mark.parametrize("key,value,fragment", [
    ("robots", "[99]", "counterexample.robots[0]: is 99; robots are numbered 0 to 1 (swarm.count = 2)"),
    ("robots", "[1, 1]", "counterexample.robots: lists a robot twice ([1, 1])"),
    ("seed", str(10**23), "counterexample.seed: is 100000000000000000000000; it must be a whole number between 0 and 9223372036854775807"),
    ("step", "2", "counterexample.step: is 2; it must be at most simulation.steps = 1 (the recorded run ends there)"),
    ("episode", "-1", "counterexample.episode: is -1; it must be a whole number between 0 and 9999999"),
    ("source", '"target t9"', 'counterexample.source: is "target t9", but the file has no target named "t9"'),
    ("source", '"wall"', 'counterexample.source: is "wall"; valid values: "robot", "boundary" or "target NAME"'),
    ("params_sha256", '"abc"', "counterexample.params_sha256: is \"abc\"; it must be 64 lowercase hexadecimal digits"),
    ("margin", '"small"', "counterexample.margin: must be a number"),
    ("what", "3", "counterexample.what: must be a string"),
])
def test_the_counterexample_table_is_validated(record: str, tmp_path: Path, key: str, value: str, fragment: str) -> None:
    text = _in_table(record, key, value)
    code, out, err = _replay_file(tmp_path, text)
    assert code == 2 and out == "" and "Traceback" not in err
    line = next(i for i, ln in enumerate(text.splitlines(), start=1) if ln.startswith(f"{key} = {value}"))
    assert f"ce.toml:{line}: {fragment}" in err


def test_an_unknown_counterexample_key_is_refused_with_its_line(record: str, tmp_path: Path) -> None:
    code, _, err = _replay_file(tmp_path, record.replace("\nlemma = ", "\nstpe = 3\nlemma = "))
    assert code == 2 and "counterexample.stpe: unknown key 'stpe' (did you mean 'step'?)" in err
    assert re.search(r"ce\.toml:\d+: counterexample\.stpe", err)


# ------------------------------------------------------------------ scheduler and workers


@pytest.mark.parametrize("command", [["simulate", str(REF)], ["falsify", str(REF)], ["experiment", "noise", str(REF)]])
def test_a_scheduler_that_is_not_an_address_is_bad_usage(command: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(*command, "--scheduler", "notaurl")
    assert code == 2 and not out
    assert "argument --scheduler: expected a Dask scheduler address PROTOCOL://HOST:PORT" in err
    assert capsys.readouterr() == ("", "")    # main's own err, not the process's


def test_an_unreachable_scheduler_is_refused_quickly(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(cluster, "SCHEDULER_TIMEOUT", 1)
    t0 = time.perf_counter()
    code, _, err = run("experiment", "noise", str(REF), "--runs", "1", "--steps", "5", "--out", str(tmp_path / "exp"),
                       "--scheduler", "tcp://127.0.0.1:1")
    assert code == 2 and time.perf_counter() - t0 < 20
    assert "--scheduler tcp://127.0.0.1:1: cannot connect to a Dask scheduler there within 1 s" in err
    assert not (tmp_path / "exp").exists()


def test_workers_are_bounded() -> None:
    most = _args.max_workers()
    assert most == 8 * (most // 8) >= 8
    code, _, err = run("simulate", str(REF), "--workers", "1000000")
    assert code == 2
    assert f"1000000 worker processes is more than {most}, the most allowed (8 per core" in err
    assert _args.workers(str(most)) == most


# ------------------------------------------------------------------ sizes


def test_the_memory_bound_is_stated_and_exact() -> None:
    per_step = engine.RECORD_BYTES
    fits = engine.MEMORY_LIMIT // per_step - 1            # episode-steps that fit, steps + 1 per episode
    engine.check_size(10, 1, fits, trace=False)
    with pytest.raises(Exception, match=r"episodes x steps x robots = 1 x \d+ x 10 is too large") as info:
        engine.check_size(10, 1, fits + 1, trace=False)
    assert "the limit is 3 GiB" in str(info.value)
    with pytest.raises(Exception, match="for the trace, 24 per robot-step"):
        engine.check_size(1000, 100, 3000, trace=True)     # 7.2 GB of positions and headings


@pytest.mark.parametrize("argv,product", [
    (["--steps", str(10**12), "--episodes", "1"], "1 x 1000000000000 x 10"),
    (["--episodes", str(10**11), "--steps", "10"], "100000000000 x 10 x 10"),
])
def test_simulate_refuses_runs_beyond_memory(argv: list[str], product: str) -> None:
    t0 = time.perf_counter()
    code, out, err = run("simulate", str(REF), *argv)
    assert code == 2 and out == "" and time.perf_counter() - t0 < 5
    assert f"episodes x steps x robots = {product} is too large" in err and "the limit is 3 GiB" in err


def test_the_documented_largest_steps_with_100_episodes_is_refused_everywhere(tmp_path: Path, reference_text: str) -> None:
    big = tmp_path / "big.toml"
    big.write_text(reference_text.replace("steps = 3000", "steps = 10000000"))
    for argv in (["simulate", str(big)], ["report", str(big), "-o", str(tmp_path / "r.md"), "--simulate", "100"],
                 ["falsify", str(big), "--episodes", "100", "--out", str(tmp_path / "ce")],
                 ["experiment", "noise", str(REF), "--runs", "100", "--steps", "10000000", "--out", str(tmp_path / "exp")]):
        code, _, err = run(*argv)
        assert code == 2, argv
        assert "x 10000000 x 10 is too large" in err and "GiB" in err, (argv, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.toml"]


def test_a_swarm_that_cannot_fit_is_refused_before_placement(tmp_path: Path, reference_text: str) -> None:
    prm = params.loads(reference_text.replace("count = 10 ", "count = 20000 "), "crowd.toml")
    setup = build(prm)
    assert engine.fit_bound(setup) == 250          # Oler over the 18 x 18 box, points 1.3 apart
    t0 = time.perf_counter()
    with pytest.raises(params.ParamError, match=r"swarm.count: is 20000, but at most 250 robots fit pairwise r_r\^safe = 1.3 apart"):
        engine.place(setup, np.random.default_rng(0))
    assert time.perf_counter() - t0 < 1


def test_an_arena_narrower_than_twice_the_boundary_clearance_is_named_so(reference_text: str) -> None:
    """A thin triangle: no point is r_e^safe from its boundary, and the message says why instead of
    giving a box of negative size."""
    text = reference_text.replace('shape = "rectangle"', 'shape = "polygon"\nvertices = [[0.0, 0.0], [1000000.0, 0.0], [0.0, 0.5]]')
    text = text.replace("width = 20.0\n", "").replace("height = 20.0\n", "")
    setup = build(params.loads(text, "thin.toml"))
    assert engine.fit_bound(setup) == 0
    with pytest.raises(params.ParamError) as exc:
        engine.place(setup, np.random.default_rng(0))
    msg = str(exc.value)
    assert "bounding box is 1e+06 x 0.5, narrower than 2 r_e^safe = 2" in msg and " x -" not in msg


def test_placement_gives_up_after_a_stall(monkeypatch: pytest.MonkeyPatch, reference_text: str) -> None:
    monkeypatch.setattr(engine, "PLACEMENT_STALL", 2000)
    prm = params.loads(reference_text.replace("count = 10 ", "count = 240 "), "dense.toml")   # under the bound, beyond a random fill
    with pytest.raises(params.ParamError, match=r"cannot place 240 robots at random .*the last 4800 draws found no room"):
        engine.place(build(prm), np.random.default_rng(0))


# ------------------------------------------------------------------ messages


def _polygon(reference_text: str, vertices: str) -> str:
    return reference_text.replace('shape = "rectangle"                # corner at (0, 0)\nwidth = 20.0\nheight = 20.0',
                                  f'shape = "polygon"\nvertices = {vertices}')


_NO_AREA = ("the vertices of environment.vertices all lie on one line, so they enclose no area: list the "
            "vertices of a convex polygon counter-clockwise, three of them not on one line")


@pytest.mark.parametrize(("vertices", "repair", "fixed"), [
    ("[[0.0, 0.0], [10.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]]",
     "remove vertex 1 of environment.vertices: it lies on the segment from vertex 0 to vertex 2, so the polygon is the same without it",
     "[[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]]"),
    ("[[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [20.0, 20.0], [0.0, 20.0]]",
     "remove vertex 3 of environment.vertices: it repeats vertex 2", "[[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]]"),
    ("[[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0], [0.0, 0.0]]",
     "remove vertex 0 of environment.vertices: it repeats vertex 4", "[[20.0, 0.0], [20.0, 20.0], [0.0, 20.0], [0.0, 0.0]]"),
    ("[[0.0, 0.0], [20.0, 0.0], [10.0, 10.0], [20.0, 20.0], [0.0, 20.0]]",
     "list the vertices of a convex polygon counter-clockwise", None),
    # no vertex to remove: what is left would be refused too (it was "remove vertex 1", then "has 2 entries")
    ("[[0.0, 0.0], [20.0, 0.0], [40.0, 0.0]]", _NO_AREA, None),
    ("[[0.0, 0.0], [20.0, 0.0], [20.0, 0.0]]", _NO_AREA, None),
    ("[[0.0, 0.0], [10.0, 0.0], [20.0, 0.0], [30.0, 0.0]]", _NO_AREA, None),
    # every vertex doubled: every turn is 0, but the polygon has area, and the repeats are what to remove
    ("[[0.0, 0.0], [0.0, 0.0], [20.0, 0.0], [20.0, 0.0], [0.0, 20.0], [0.0, 20.0]]",
     "remove vertex 1 of environment.vertices: it repeats vertex 0", None),
], ids=["collinear", "repeated", "closed", "concave", "flat", "flat-repeated", "flat-four", "doubled"])
def test_a_polygon_repair_names_the_vertex_to_remove(reference_text: str, vertices: str, repair: str, fixed: str | None) -> None:
    """A vertex on the segment between its neighbours, or one repeating its predecessor, is named in the
    repair, and the list without it holds; a concave list gets the general repair."""
    res = check_params(params.loads(_polygon(reference_text, vertices), "poly.toml"))
    assert res.by_id("model.geometry").verdict == Verdict.VIOLATED and res.by_id("model.geometry").repair == repair
    if fixed is not None:
        assert check_params(params.loads(_polygon(reference_text, fixed), "fixed.toml")).by_id("model.geometry").verdict == Verdict.HOLDS


def test_a_clockwise_polygon_is_called_clockwise(reference_text: str) -> None:
    text = _polygon(reference_text, "[[0.0, 0.0], [0.0, 20.0], [20.0, 20.0], [20.0, 0.0]]")
    assert "polygon" in text
    res = check_params(params.loads(text, "cw.toml"))
    geo, place = res.by_id("model.geometry"), res.by_id("deadlock.placement")
    assert geo.verdict == Verdict.VIOLATED
    assert "environment.vertices: the vertices are listed clockwise" in geo.message
    assert geo.repair == "reverse the order of environment.vertices: they are listed clockwise"
    assert place.verdict == Verdict.UNKNOWN and place.margin is None
    assert place.repair == "fix environment.vertices first (see model.geometry)"
    assert not any("must be <= -" in (c.repair or "") for c in res.checks)
    ccw = check_params(params.loads(_polygon(reference_text, "[[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]]"), "ccw.toml"))
    assert ccw.by_id("model.geometry").verdict == Verdict.HOLDS and ccw.by_id("deadlock.placement").verdict == Verdict.HOLDS
    bowtie = check_params(params.loads(_polygon(reference_text, "[[0.0, 0.0], [20.0, 20.0], [20.0, 0.0], [0.0, 20.0]]"), "x.toml"))
    assert "clockwise" not in bowtie.by_id("model.geometry").message.split(";")[0]


def test_a_robot_outside_the_arena_is_said_to_be_outside(reference_text: str) -> None:
    rows = [[-5, -5], [3, 3], [3, 6], [3, 9], [3, 12], [3, 15], [6, 3], [6, 17], [9, 3], [17, 17]]
    init = "initial = [" + ", ".join(f"[{x}.0, {y}.0, 0.0]" for x, y in rows) + "]"
    text = reference_text.replace("count = 10 ", f"count = 10\n{init}\n#", 1)
    c = check_params(params.loads(text, "out.toml")).by_id("safety.initial_clearance")
    assert c.verdict == Verdict.VIOLATED
    assert c.message == "robot 0 at (-5, -5) is outside the environment"
    assert c.margin == pytest.approx(-(50 ** 0.5) - 1.0)
    near = text.replace("[-5.0, -5.0, 0.0]", "[0.5, 5.0, 0.0]")
    c = check_params(params.loads(near, "near.toml")).by_id("safety.initial_clearance")
    assert c.message == "robot 0 at (0.5, 5) is closer than r_e^safe = 1 to the boundary" and c.margin == pytest.approx(-0.5)


@pytest.mark.parametrize("value,text", [
    (Fraction(1, 10**12), "1e-12"), (Fraction(3, 2 * 10**9), "1.5e-9"), (Fraction(10**20), "1e20"),
    (Fraction(-1234567890123456789), "-1.234567890123456789e18"), (Fraction(1, 10**6), "0.000001"),
    (Fraction(7, 100), "0.07"), (Fraction(10**12), "1000000000000"), (Fraction(1, 3), "1/3"), (Fraction(0), "0"),
    (Fraction(10**30 + 123, 10**30), "1.000000000000000000000000000123"),
])
def test_exact_values_are_printed_exactly_and_briefly(value: Fraction, text: str) -> None:
    assert fmt(value) == text
    if "/" not in text:
        assert Fraction(text) == value


def test_a_tiny_value_is_shown_in_scientific_form_in_messages_and_json(reference_text: str) -> None:
    prm = params.loads(reference_text.replace("d_max = 0.07", "d_max = 1e-12"), "tiny.toml")
    c = check_params(prm).by_id("deadlock.d_max")
    assert "d_max = 1e-12 <" in c.message and "0.000000000001" not in c.message
    assert Fraction(dict(c.values)["d_max"]) == Fraction(1, 10**12)


def test_a_suggestion_names_what_it_fixes() -> None:
    prm = params.load(EXAMPLES / "broken" / "problem-robot-count.toml")
    [s] = synth.suggest(prm, keys=["swarm.count"])
    assert s.text() == "raise swarm.count from 5 to 6; then every check holds, fixing problem.robot_count"


def test_the_summary_counts_the_checks_that_count(reference_text: str) -> None:
    code, out, _ = run("check", str(REF), "--brief")
    assert code == 0 and out.splitlines()[0] == f"{REF}: holds (17 holds)"
    code, out, _ = run("check", str(REF), "--brief", "--audit")
    assert code == 1 and out.splitlines()[0] == f"{REF}: violated (18 holds, 1 violated)"
    code, out, _ = run("check", str(REF), "--audit")
    assert f"{REF}: violated (18 holds, 1 violated)" in out


# ------------------------------------------------------------------ terminal and CI hygiene


def _line_of(path: Path, prefix: str, after: str = "") -> int:
    lines = path.read_text().splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith(after)) if after else 0
    return next(i for i, ln in enumerate(lines) if i >= start and ln.startswith(prefix)) + 1


@pytest.mark.parametrize("name,check,prefix,after", [
    ("deadlock-beta-r-upper.toml", "deadlock.beta_r_upper", "beta = ", "[robot]"),
    ("liveness-annulus.toml", "liveness.annulus.t1", "r_encap = ", "[target_defaults]"),
    ("deadlock-d-max.toml", "deadlock.d_max", "d_max = ", "[robot]"),
])
def test_github_annotations_carry_the_line_of_the_key(name: str, check: str, prefix: str, after: str) -> None:
    path = EXAMPLES / "broken" / name
    code, out, _ = run("check", str(path), "--format", "github")
    assert code == 1
    [ann] = [ln for ln in out.splitlines() if f"title={check} " in ln]
    assert ann.startswith(f"::error file={path},line={_line_of(path, prefix, after)},title={check} ")


def test_the_key_of_a_target_check_is_where_the_target_sets_it() -> None:
    prm = params.load(EXAMPLES / "three-targets.toml")
    from encapverify.commands.check import check_key

    assert check_key(prm, "liveness.capacity.t3") == "targets[2].required"
    assert check_key(prm, "liveness.annulus.t3") == "targets[2].r_encap"
    assert check_key(prm, "liveness.annulus.t1") == "target_defaults.r_encap"
    assert check_key(prm, "corrected.open.deadlock") is None
    text = prm.source_text
    assert params.key_line(text, "targets[2].required") == _line_of(EXAMPLES / "three-targets.toml", "required = 7")


@pytest.mark.parametrize("first,key", [
    ("foo.bar = 1", "foo"), ("'foo' = 1", "foo"), ('"foo" = { a = 1 }', "foo"), ("  Foo   = 1", "Foo"),
])
def test_an_unknown_top_level_key_has_its_line(tmp_path: Path, reference_text: str, first: str, key: str) -> None:
    f = tmp_path / "unknown.toml"
    f.write_text(first + "\n" + reference_text)
    code, out, err = run("check", str(f), "--format", "github")
    assert code == 2
    assert out.startswith(f"::error file={f},line=1,title=encapverify bad input::{f}:1: {key}: unknown key '{key}'")


def test_text_mode_errors_go_to_standard_error(tmp_path: Path, reference_text: str) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(reference_text.replace("d_max = 0.07", "d_max = -1"))
    for extra in ([], ["--brief"]):
        code, out, err = run("check", str(REF), str(bad), *extra)
        assert code == 2
        assert f"{bad}:" not in out and out.splitlines()[-1] == "2 files: error 1, holds 1"
        assert err == f"{bad}:8: robot.d_max: is -1; it must be > 0\n"


def test_prove_jobs_is_bounded() -> None:
    import io

    from encapverify.cli import main
    from encapverify.commands._args import max_workers

    for jobs in ("0", str(max_workers() + 1), "1000000"):
        err = io.StringIO()
        assert main(["prove", "--obligation", "eq13.infeasible", "--jobs", jobs], io.StringIO(), err) == 2
        assert f"must be from 1 to {max_workers()}" in err.getvalue()


def test_a_local_cluster_whose_client_fails_to_start_is_closed(monkeypatch: pytest.MonkeyPatch) -> None:
    import distributed

    closed = []

    class Cluster:
        def __init__(self, **kwargs: object) -> None:
            pass

        def close(self) -> None:
            closed.append(True)

    def no_client(_cluster: object) -> None:
        raise OSError("the client could not start")

    monkeypatch.setattr(distributed, "LocalCluster", Cluster)
    monkeypatch.setattr(distributed, "Client", no_client)
    with pytest.raises(OSError, match="could not start"):
        cluster.local(1)
    assert closed == [True]


@pytest.mark.parametrize("reply", [b"", b"HTTP/1.1 426 Upgrade Required\r\nserver: not-dask\r\n\r\n"])
def test_a_server_that_is_not_a_dask_scheduler_is_refused_in_bounded_time(monkeypatch: pytest.MonkeyPatch,
                                                                          reply: bytes) -> None:
    """A port that accepts but never speaks Dask (silent, or an HTTP server's reply, which read as a Dask frame asks
    for exabytes) is refused like a closed port, from the command line and from the API, within the timeout and a
    second."""
    import socket
    import threading

    from encapverify import api

    listener = socket.create_server(("127.0.0.1", 0))
    port = listener.getsockname()[1]
    held: list[socket.socket] = []

    def serve() -> None:
        while True:
            try:
                conn, _ = listener.accept()
            except OSError:
                return
            held.append(conn)
            if reply:
                conn.sendall(reply)

    threading.Thread(target=serve, daemon=True).start()
    monkeypatch.setattr(cluster, "SCHEDULER_TIMEOUT", 1)
    try:
        address = f"tcp://127.0.0.1:{port}"
        t0 = time.perf_counter()
        code, _, err = run("simulate", str(REF), "--episodes", "1", "--steps", "5", "--scheduler", address)
        assert code == 2 and f"--scheduler {address}: cannot connect to a Dask scheduler there within 1 s" in err
        with pytest.raises(UsageError, match="cannot connect to a Dask scheduler there"):
            api.falsify(str(REF), scheduler=address, examples=1, steps=5)
        assert time.perf_counter() - t0 < 10
    finally:
        listener.close()
        for conn in held:
            conn.close()


def test_a_client_that_arrives_after_the_refusal_is_closed_and_none_is_made_the_default(
        monkeypatch: pytest.MonkeyPatch) -> None:
    import distributed

    made: list[dict[str, object]] = []
    closed: list[bool] = []

    class Slow:
        def __init__(self, address: str, **kwargs: object) -> None:
            made.append(kwargs)
            time.sleep(1.5)

        def close(self) -> None:
            closed.append(True)

    monkeypatch.setattr(distributed, "Client", Slow)
    monkeypatch.setattr(cluster, "SCHEDULER_TIMEOUT", 0)
    with pytest.raises(UsageError, match="within 0 s \\(no answer\\)"):
        cluster.connect("tcp://127.0.0.1:1")
    for _ in range(50):
        if closed:
            break
        time.sleep(0.1)
    assert closed == [True] and made[0]["set_as_default"] is False


def test_an_interrupted_connect_closes_the_client_that_arrives_after_it(monkeypatch: pytest.MonkeyPatch) -> None:
    import threading

    import distributed

    closed: list[bool] = []

    class Slow:
        def __init__(self, address: str, **kwargs: object) -> None:
            time.sleep(0.5)

        def close(self) -> None:
            closed.append(True)

    class Interrupted(threading.Thread):
        def join(self, timeout: float | None = None) -> None:
            raise KeyboardInterrupt

    monkeypatch.setattr(distributed, "Client", Slow)
    monkeypatch.setattr(cluster.threading, "Thread", Interrupted)
    with pytest.raises(KeyboardInterrupt):
        cluster.connect("tcp://127.0.0.1:1")
    for _ in range(50):
        if closed:
            break
        time.sleep(0.1)
    assert closed == [True]
