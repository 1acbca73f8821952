"""The JSON Schemas of docs/schemas/: valid schemas, one for every command with JSON output,
their enums equal to the code's constants, and the real output of every command valid against
its schema (docs/interface.md, the paragraph before section 1)."""

from __future__ import annotations

import argparse
import functools
import importlib
import io
import json
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from jsonschema import Draft202012Validator

from encapverify import cli, derivations, params, premises, proofs, synth, theory
from encapverify.falsifier import counterexample as cx
from encapverify.falsifier import monitors
from encapverify.sim import result as sim_result
from encapverify.verdict import Verdict

ROOT = Path(__file__).resolve().parent.parent
SCHEMAS = ROOT / "docs" / "schemas"
EXAMPLES = ROOT / "examples"
REF = EXAMPLES / "reference.toml"
SIM = ("--kernel", "numpy")


def run(*argv: Any) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = cli.main([str(a) for a in argv], out, err)
    return code, out.getvalue(), err.getvalue()


def strict_json(text: str) -> Any:
    """``text`` read as standard JSON: ``NaN`` and ``Infinity``, which Python's reader accepts,
    are refused."""

    def refuse(word: str) -> Any:
        raise ValueError(f"not standard JSON: {word}")

    return json.loads(text, parse_constant=refuse)


def schema(command: str) -> dict[str, Any]:
    return json.loads((SCHEMAS / f"{command}.schema.json").read_text(encoding="utf-8"))


def assert_valid(command: str, document: Any) -> None:
    """``document`` valid against the schema of ``command``, with every error listed."""
    errors = sorted(Draft202012Validator(schema(command)).iter_errors(document), key=lambda e: [str(p) for p in e.absolute_path])
    assert not errors, "\n".join(f"{'/'.join(map(str, e.absolute_path)) or '(top)'}: {e.message}" for e in errors)


def output(command: str, *argv: Any, codes: tuple[int, ...] = (0,)) -> Any:
    """The JSON printed by ``encapverify COMMAND ARGV... --format json``, checked against its schema."""
    code, out, err = run(command, *argv, "--format", "json")
    assert code in codes, (code, err)
    doc = strict_json(out)
    assert_valid(command, doc)
    return doc


def json_commands() -> dict[str, tuple[str, ...]]:
    """Every command of :data:`encapverify.cli.COMMANDS` with its ``--format`` choices."""
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    formats = {}
    for name in cli.COMMANDS:
        if name not in sub.choices:
            continue
        option = next((a for a in sub.choices[name]._actions if "--format" in a.option_strings), None)
        formats[name] = tuple(option.choices) if option is not None and option.choices else ()
    return formats


def walk(node: Any, where: str = "") -> Iterator[tuple[str, dict[str, Any]]]:
    if isinstance(node, dict):
        yield where, node
        for k, v in node.items():
            yield from walk(v, f"{where}/{k}")
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from walk(v, f"{where}/{i}")


def id_pattern(theory_name: str) -> str:
    """The pattern of the check ids of one theory, from :data:`encapverify.premises.PREMISES`."""
    name = "[A-Za-z0-9_-]+"
    alts = []
    for p in premises.PREMISES:
        if p.theory != theory_name:
            continue
        alt = re.escape(p.id)
        if p.scope == "kind":
            alt += r"\.(" + "|".join(premises.KINDS) + ")"
        elif p.scope == "target":
            alt += r"\." + name
        alts.append(alt)
    if theory_name == "corrected":
        alts.append(re.escape(premises.OPEN_PREFIX) + r"\.(" + "|".join(c.id for c in theory.open_conclusions()) + ")")
    return "^(" + "|".join(alts) + ")$"


# ---------------------------------------------------------------------------------- the schemas


def test_every_command_with_json_output_has_a_schema_and_no_other() -> None:
    formats = json_commands()
    assert set(formats) == set(cli.COMMANDS)
    with_json = {name for name, choices in formats.items() if "json" in choices}
    assert {"check", "bounds", "derive", "prove", "synth", "simulate", "falsify", "replay"} <= with_json
    assert {p.name.removesuffix(".schema.json") for p in SCHEMAS.glob("*.schema.json")} == with_json
    assert sorted(p.name for p in SCHEMAS.iterdir()) == sorted(f"{n}.schema.json" for n in with_json)


@pytest.mark.parametrize("path", sorted(SCHEMAS.glob("*.schema.json")), ids=lambda p: p.name)
def test_every_schema_is_a_valid_draft_2020_12_schema(path: Path) -> None:
    s = json.loads(path.read_text(encoding="utf-8"))
    Draft202012Validator.check_schema(s)
    command = path.name.removesuffix(".schema.json")
    assert s["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert s["$id"] == f"urn:encapverify:schema:{command}"
    assert s["title"] == f"encapverify {command} --format json"
    assert f"encapverify {command}" in s["description"] and "docs/interface.md section" in s["description"]
    # every object whose keys are fixed is closed: a new field must be described here first
    for where, node in walk(s):
        if node.get("type") == "object" and "properties" in node:
            assert node.get("additionalProperties") is False, f"{path.name}{where}: additionalProperties is not false"
            assert set(node.get("required", ())) <= set(node["properties"]), f"{path.name}{where}: required names an unknown key"
        if node.get("type") == "object" and "properties" not in node:
            assert "additionalProperties" in node, f"{path.name}{where}: an open object without a value schema"


def test_a_closed_schema_refuses_an_undocumented_field() -> None:
    doc = {"obligations": [{"id": "x", "paper": "", "category": None, "status": "proved", "counterexample": None,
                            "seconds": 0.0}]}
    assert_valid("prove", doc)
    doc["obligations"][0]["evidence"] = 1
    assert not Draft202012Validator(schema("prove")).is_valid(doc)
    doc["obligations"][0].pop("evidence")
    doc["obligations"][0]["status"] = "maybe"
    assert not Draft202012Validator(schema("prove")).is_valid(doc)


def premise_pattern() -> str:
    """The ids a campaign's region may be bound by: every premise of both theories, the corrected
    theory's open links (never premises) left out."""
    alts = [id_pattern(t)[2:-2] for t in ("paper", "audit", "corrected")]
    alts[2] = alts[2].rsplit("|" + re.escape(premises.OPEN_PREFIX), 1)[0]
    return "^(" + "|".join(alts) + ")$"


def test_the_enums_are_the_code_constants() -> None:
    check = schema("check")["$defs"]
    assert set(check["verdict"]["enum"]) == {str(v) for v in Verdict}
    file_props = check["file"]["properties"]
    assert tuple(file_props["theory"]["enum"]) == theory.THEORIES
    assert tuple(file_props["verdicts"]["properties"]) == theory.THEORIES
    assert file_props["scope"]["oneOf"][1]["properties"]["conclusions"]["items"]["enum"] == [c.id for c in theory.CONCLUSIONS]
    assert check["paper_id"]["pattern"] == id_pattern("paper")
    assert check["audit_id"]["pattern"] == id_pattern("audit")
    assert check["corrected_id"]["pattern"] == id_pattern("corrected")
    assert set(check["derived"]["properties"]["I_safe"]["properties"]) == set(premises.KINDS)

    obligation = schema("prove")["$defs"]["obligation"]["properties"]
    assert obligation["category"]["enum"] == [*proofs.CATEGORIES, None]
    assert tuple(obligation["status"]["enum"]) == proofs.STATUSES

    derive = schema("derive")["$defs"]["derivation"]["properties"]
    assert derive["id"]["enum"] == list(derivations._PAPER_REF)
    assert len(derive["id"]["enum"]) == derivations.DERIVATION_COUNT

    key = schema("synth")["$defs"]["key"]["pattern"]
    assert key == ("^(robot\\.(" + "|".join((*synth.ROBOT_KEYS, "sensors")) + ")|swarm\\.count|environment\\.("
                   + "|".join(synth.ENV_KEYS) + ")|target_defaults\\.(" + "|".join(synth.TARGET_KEYS)
                   + ")|targets\\.[A-Za-z0-9_-]+\\.(" + "|".join(synth.TARGET_KEYS) + "))$")

    sim = schema("simulate")["$defs"]
    for part in ("episode", "summary"):
        for field in ("collisions", "min_clearance"):
            assert tuple(sim[part]["properties"][field]["properties"]) == sim_result.KINDS
    kernels = next(a for a in _subparser("simulate")._actions if "--kernel" in a.option_strings).choices
    assert set(sim["summary"]["properties"]["kernel"]["enum"]) == set(kernels) - {"auto"}
    assert sim["episode"]["properties"]["first_violation"]["oneOf"][1]["properties"]["kind"]["enum"] == list(sim_result.KINDS)

    fal = schema("falsify")["properties"]
    assert tuple(fal["lemmas"]["properties"]) == monitors.LEMMAS
    assert {k: v["properties"]["paper"]["const"] for k, v in fal["lemmas"]["properties"].items()} == monitors.PAPER
    assert tuple(fal["safety_kinds"]["items"]["enum"]) == monitors.SAFETY_KINDS
    assert schema("falsify")["$defs"]["premise_id"]["pattern"] == premise_pattern()
    attacks = fal["space"]["properties"]["conclusions"]
    assert tuple(attacks["propertyNames"]["enum"]) == monitors.LEMMAS == tuple(theory.ATTACKS)
    assert attacks["additionalProperties"]["items"]["enum"] == [c.id for c in theory.CONCLUSIONS]
    from encapverify.falsifier.strategies import FORMATIONS

    assert {tuple(v["properties"]["starts"]["required"]) for v in fal["lemmas"]["properties"].values()} == {FORMATIONS}

    rep = schema("replay")
    assert tuple(rep["$defs"]["lemma"]["enum"]) == monitors.LEMMAS
    assert rep["properties"]["paper"]["enum"] == list(monitors.PAPER.values())
    assert tuple(rep["properties"]["recorded"]["properties"]) == params._COUNTEREXAMPLE
    assert tuple(rep["properties"]["margins"]["properties"]) == monitors.LEMMAS
    assert rep["$defs"]["premise_id"]["pattern"] == premise_pattern()
    # the four results of a replay, as cx.compare gives them
    seen = monitors.Finding("safety", 0, 5, (0, 1), "too close", -0.1, "robot")
    rec = {"step": 5, "robots": (0, 1), "source": "robot", "margin": -0.1, "params_sha256": "a" * 64}
    legacy = {k: v for k, v in rec.items() if k != "params_sha256"}
    statuses = [cx.compare(rec, seen, "a" * 64)[0], cx.compare(rec, seen, "b" * 64)[0],
                cx.compare(legacy, seen, "b" * 64)[0], cx.compare(rec, None, "a" * 64)[0]]
    assert statuses == rep["properties"]["status"]["enum"] == ["exact", "differs", "unconfirmed", "absent"]


def _subparser(name: str) -> argparse.ArgumentParser:
    parser = cli.build_parser(name)
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[name]


# ---------------------------------------------------------------------------------- real output


def test_check_of_one_file() -> None:
    doc = output("check", REF)
    (entry,) = doc["files"]
    assert entry["path"] == str(REF) and entry["verdict"] == "holds" and "suggestions" not in doc
    assert any("exact" in c for c in entry["checks"])


def test_check_of_a_batch_with_bad_input_and_suggestions(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot\nradius = 1\n")
    empty = tmp_path / "empty"
    empty.mkdir()
    d_max, sensors = EXAMPLES / "broken" / "deadlock-d-max.toml", EXAMPLES / "broken" / "deadlock-sensor-count.toml"
    batch = [REF, d_max, sensors, EXAMPLES / "three-targets.toml", EXAMPLES / "corrected-hexagon.toml",
             EXAMPLES / "corrected-disk.toml", EXAMPLES / "asymmetric.toml", bad, tmp_path / "missing.toml", empty]
    with pytest.MonkeyPatch.context() as mp:  # suggestions for one key (all of them take ten seconds a file)
        mp.setattr(synth, "numeric_keys", lambda prm: ["robot.sensors"])
        doc = output("check", *batch, "--suggest", codes=(2,))
    assert [f["verdict"] for f in doc["files"]] == ["holds", "violated", "violated"] + ["holds"] * 4 + ["error"] * 3
    assert doc["suggestions"] == {str(d_max): [], str(sensors): [
        "raise robot.sensors from 2 to 4; then every check holds, fixing deadlock.beta_r_upper, deadlock.d_max, "
        "deadlock.sensor_count"]}
    three = doc["files"][3]
    assert sorted(three["derived"]["n0"]) == sorted(three["derived"]["exact"]["n0"]) == ["t1", "t2", "t3"]


def test_check_of_every_broken_example_under_both_theories() -> None:
    doc = output("check", EXAMPLES / "broken", "--audit", codes=(1,))
    assert len(doc["files"]) == len(list((EXAMPLES / "broken").glob("*.toml")))
    assert all(f["verdict"] == "violated" for f in doc["files"])
    doc = output("check", EXAMPLES / "corrected.toml", REF, "--theory", "corrected", codes=(1, 3))
    assert {f["theory"] for f in doc["files"]} == {"corrected"} and {f["scope"] is None for f in doc["files"]} == {True}
    doc = output("check", EXAMPLES / "corrected.toml", REF, "--theory", "corrected", "--conclusions", "safety", codes=(1,))
    ids = ["robot_safety", "boundary_safety", "target_safety"]
    assert [f["scope"] for f in doc["files"]] == [{"conclusions": ids, "verdict": "holds"}, {"conclusions": ids, "verdict": "violated"}]
    assert [f["verdicts"]["corrected"] for f in doc["files"]] == ["unknown", "violated"]   # the whole theory, unchanged
    assert [f["controller"] for f in doc["files"]] == ["corrected", "paper"]
    doc = output("check", REF, "--suggest")
    assert doc["suggestions"] == {}


def test_check_stopped_at_its_time_bound_and_an_internal_error(monkeypatch: pytest.MonkeyPatch) -> None:
    # a paper premise that takes longer than the bound, so that the stop always comes while the
    # paper's checks are undecided (a bound of 1 ms alone races the scheduler: a worker can decide
    # them all before the stop signal reaches it); the forked worker inherits the patch
    import time

    from encapverify import checker

    real = checker._Context.influence

    def slow(self: Any, kind: str) -> Any:
        time.sleep(60)
        return real(self, kind)

    monkeypatch.setattr(checker._Context, "influence", slow)
    doc = output("check", REF, "--timeout", "0.3", codes=(3,))
    (entry,) = doc["files"]
    assert entry["verdict"] == "unknown" and any(c["verdict"] == "unknown" for c in entry["checks"])
    (scoped,) = output("check", EXAMPLES / "corrected.toml", "--timeout", "0.3", "--theory", "corrected", "--conclusions", "safety",
                       codes=(3,))["files"]
    assert scoped["scope"]["verdict"] == "unknown" == scoped["verdict"]   # what was not decided stays unknown under a scope
    from encapverify.checker import FileResult

    record = FileResult("x.toml", None, error="x.toml: internal error (ZeroDivisionError)", internal=True).to_json()
    assert_valid("check", {"files": [record]})
    assert record["internal"] is True


@pytest.mark.parametrize("name", ["three-targets.toml", "broken/deadlock-d-max.toml"])
def test_bounds(name: str) -> None:
    doc = output("bounds", EXAMPLES / name)
    keys = {q["key"] for q in doc["quantities"]}
    assert {"d_max_bound", "beta_r_min", "beta_r_max", "p_min"} <= keys
    if name == "broken/deadlock-d-max.toml":  # no p satisfies V.3: p_min has no decimal (null, not NaN)
        assert next(q for q in doc["quantities"] if q["key"] == "p_min")["decimal"] is None


def test_derive() -> None:
    """The command's own output, on two of the nine derivations (all nine take half a minute)
    that between them use each verification method: sympy, z3 and z3 over an uninterpreted law."""
    few = (derivations.derive_eq18(), derivations.derive_v2_influence())

    def derive_few(progress: Any = None) -> tuple[derivations.Derivation, ...]:
        for d in few:
            if progress:
                progress(d.equation)
        return few

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(derivations, "derive_all", derive_few)
        doc = output("derive")
    assert [d["id"] for d in doc["derivations"]] == ["eq18", "v2_influence"] and doc["verified"] is True
    assert {s["method"] for d in doc["derivations"] for s in d["steps"]} == {"sympy", "z3", "z3 (uninterpreted B)"}


def test_prove(tmp_path: Path) -> None:
    doc = output("prove", "--obligation", "eq10.point", "--obligation", "v1.reading.signed")
    assert [(o["id"], o["status"]) for o in doc["obligations"]] == [("v1.reading.signed", "refuted"), ("eq10.point", "proved")]
    # an obligation file the package does not know: category null
    (tmp_path / "status.json").write_text('{"extra.one": "proved"}')
    (tmp_path / "extra.one.smt2").write_text("; paper: a test statement\n(declare-const x Real)\n(assert (> x x))\n(check-sat)\n")
    doc = output("prove", "--dir", tmp_path)
    assert doc["obligations"][0]["category"] is None and doc["obligations"][0]["status"] == "proved"


def test_synth(tmp_path: Path) -> None:
    doc = output("synth", REF, "--free", "robot.d_max", "--maximize", "robot.d_max")
    assert doc["attained"] is True and doc["output"] is None
    out = tmp_path / "out.toml"
    doc = output("synth", REF, "--free", "robot.sensors", "--minimize", "robot.sensors", "-o", out)
    assert doc["output"] == str(out) and out.exists()


@pytest.fixture(scope="module")
def campaign(tmp_path_factory: pytest.TempPathFactory) -> tuple[Any, Path]:
    """Every lemma, one case each, on the reference with beta_r = 0.5 (below Eq. 10's threshold
    distance: robots come too close), a found violation kept as found (shrinking takes a minute):
    safety saves a counterexample. The file asks for the numpy path, which the counterexample and
    its replay keep."""
    # the package by its module name: ``encapverify.falsifier`` is also the name of an API function
    falsify = importlib.import_module("encapverify.falsifier")
    tmp = tmp_path_factory.mktemp("falsify")
    crowded = tmp / "crowded.toml"
    text, n = re.subn(r"(?m)^beta = 1\.38 .*$", "beta = 0.5", REF.read_text())
    assert n == 1
    crowded.write_text(text + '\n[controller]\nkernel = "numpy"\n')
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(falsify, "Config", functools.partial(falsify.Config, shrink_limit=0))
        doc = output("falsify", crowded, "--examples", "1", "--shards", "1", "--episodes", "1", "--steps", "50",
                     "--out", tmp / "ce", *SIM, codes=(1,))
    (path,) = doc["lemmas"]["safety"]["counterexamples"]
    return doc, Path(path)


def test_falsify(campaign: tuple[Any, Path], tmp_path: Path) -> None:
    doc, path = campaign
    # 50 steps cannot show a deadlock (a stall of DEADLOCK_HOLD steps): "all" leaves it out
    assert list(doc["lemmas"]) == ["safety", "liveness"] and doc["examples"] == 1 and doc["budget"] is None
    assert doc["failing_premises"] == ["deadlock.beta_r_lower", "safety.influence.robot"]
    safety, live = doc["lemmas"]["safety"], doc["lemmas"]["liveness"]
    assert safety["falsified"] is True and safety["simulations_to_first"] == 1 and path.exists()
    assert live["runs"] == 1 and live["failure_rate"] == live["failures"] and len(live["ci95"]) == 2
    doc = output("falsify", REF, "--lemma", "deadlock", "--examples", "1", "--shards", "1", "--episodes", "1",
                 "--steps", str(monitors.DEADLOCK_HOLD), "--fixed", "--out", tmp_path / "ce", *SIM)
    deadlock = doc["lemmas"]["deadlock"]
    assert list(doc["lemmas"]) == ["deadlock"] and deadlock["falsified"] is False and deadlock["counterexamples"] == []


def test_replay(campaign: tuple[Any, Path], tmp_path: Path) -> None:
    _, path = campaign
    doc = output("replay", path, *SIM, codes=(1,))
    assert doc["status"] == "exact" and doc["params_sha256"] == doc["recorded"]["params_sha256"]
    other = tmp_path / "other.toml"
    text = path.read_text()
    other.write_text(text.replace(doc["params_sha256"], "0" * 64))
    doc = output("replay", other, *SIM, codes=(1,))
    assert doc["status"] == "differs" and doc["exact"] is False and doc["differences"]


def test_simulate(campaign: tuple[Any, Path]) -> None:
    doc = output("simulate", REF, "--episodes", "2", "--steps", "30", *SIM)
    assert [e["index"] for e in doc["episodes"]] == [0, 1] and doc["summary"]["kernel"] == "numpy"
    # the counterexample's recorded episode: a clearance falls short
    _, path = campaign
    rec = dict(params.load(path).counterexample or ())
    doc = output("simulate", path, "--first", str(rec["episode"]), "--episodes", "1", *SIM)
    assert doc["episodes"][0]["first_violation"] is not None


def test_evidence_for_a_file_the_simulator_refuses_is_its_reason_and_the_batch_goes_on(tmp_path: Path) -> None:
    """check --evidence on a batch with a file the simulator cannot run (vertices listed clockwise):
    every file keeps its own record and verdict, that file's evidence is the simulator's reason, and
    the exit status is the verdicts' (an exit 2 for the whole batch, with no record, before)."""
    ref = (EXAMPLES / "reference.toml").read_text()
    assert 'shape = "rectangle"' in ref and "width = 20.0" in ref and "height = 20.0" in ref
    cw = ref.replace('shape = "rectangle"', 'shape = "polygon"\nvertices = [[0, 0], [0, 20], [20, 20], [20, 0]]')
    cw = cw.replace("width = 20.0", "").replace("height = 20.0", "")
    bad = tmp_path / "clockwise.toml"
    bad.write_text(cw)
    doc = output("check", EXAMPLES / "reference.toml", bad, "--evidence", "1", codes=(1,))
    files = {Path(f["path"]).name: f for f in doc["files"]}
    assert files["reference.toml"]["verdict"] == "holds" and files["reference.toml"]["evidence"]["episodes"] == 1
    assert files["clockwise.toml"]["verdict"] == "violated"
    assert "clockwise" in files["clockwise.toml"]["evidence"]["refused"]
