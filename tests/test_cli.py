"""The command line, run in-process: exit codes, formats, messages, golden output."""

from __future__ import annotations

import io
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import mpmath
import pytest

from encapverify.cli import main
from encapverify.reporting import meaning
from tests.conftest import EXAMPLES, ROOT

GOLDEN = Path(__file__).parent / "golden"


def run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = main(list(argv), out=out, err=err)
    return code, out.getvalue(), err.getvalue()


def test_check_reference_text() -> None:
    code, out, _ = run("check", str(EXAMPLES / "reference.toml"))
    assert code == 0
    assert "reference.toml: holds" in out
    for cid in ("deadlock.d_max", "liveness.capacity.t1", "safety.influence.boundary"):
        assert cid in out


def test_check_json_schema() -> None:
    code, out, _ = run("check", str(EXAMPLES / "reference.toml"), "--format", "json")
    assert code == 0
    data = json.loads(out)
    f = data["files"][0]
    assert f["verdict"] == "holds"
    ids = [c["id"] for c in f["checks"]]
    assert len(ids) == len(set(ids)) == 17
    for c in f["checks"]:
        assert set(c) >= {"id", "paper", "verdict", "margin", "message"}
    assert set(f["derived"]) >= {"I_safe", "d_max_bound", "beta_r_min", "beta_r_max", "n0", "r_encap_min"}


def test_check_violated_exit_1_and_repair() -> None:
    code, out, _ = run("check", str(EXAMPLES / "broken" / "liveness-capacity.toml"))
    assert code == 1
    assert "What to change" in out and "required = 7 must be <= 6" in out


def test_directory_and_glob() -> None:
    code, out, _ = run("check", str(EXAMPLES / "broken"), "--format", "json")
    data = json.loads(out)
    assert code == 1 and len(data["files"]) == len(list((EXAMPLES / "broken").glob("*.toml")))
    code, out, _ = run("check", str(EXAMPLES / "*.toml"), "--format", "json")
    assert code == 0 and len(json.loads(out)["files"]) == len(list(EXAMPLES.glob("*.toml"))) >= 4
    code, _, err = run("check", str(EXAMPLES / "*.nothing"), "--format", "json")
    assert code == 2 and "pattern matches no files" in err


def test_junit() -> None:
    code, out, _ = run("check", str(EXAMPLES / "reference.toml"), str(EXAMPLES / "broken" / "liveness-annulus.toml"), "--format", "junit")
    assert code == 1
    root = ET.fromstring(out)
    suites = root.findall("testsuite")
    assert len(suites) == 2
    assert len(suites[0].findall("testcase")) == 17
    failures = [tc.get("name") for tc in root.iter("testcase") if tc.find("failure") is not None]
    assert failures == ["liveness.annulus.t1"]


def test_github_annotations() -> None:
    path = str(EXAMPLES / "broken" / "deadlock-beta-r-upper.toml")
    code, out, _ = run("check", path, "--format", "github")
    assert code == 1
    errors = [line for line in out.splitlines() if line.startswith("::error ")]
    assert len(errors) == 1
    assert f"file={path}" in errors[0] and "deadlock.beta_r_upper" in errors[0]
    assert "beta_r = 1.8 must be < 1.76194 (Lemma V.3 (2), p = 8, r_r = 0.5, r_r^safe = 1.3; 1.76193 holds)" in errors[0]


BAD_CASES = [
    ("d_max = 0.07", "d_max = -1", "robot.d_max: is -1; it must be > 0"),
    ("[noise]", "[noize]", "unknown key 'noize' (did you mean 'noise'?)"),
    ("d_max = 0.07", "d_max = 0.07 0.08", "TOML syntax error"),
]


def test_github_gives_every_file_its_verdict_line_bad_input_included(tmp_path, reference_text: str) -> None:
    """docs/interface.md 3.1: the annotations, then a line ``PATH: VERDICT`` per file, in the order given."""
    bad = tmp_path / "bad.toml"
    bad.write_text(reference_text.replace("d_max = 0.07", "d_max = nan", 1))
    ref = str(EXAMPLES / "reference.toml")
    code, out, _ = run("check", str(bad), ref, "--format", "github")
    assert code == 2
    verdicts = [ln for ln in out.splitlines() if not ln.startswith("::")]
    assert verdicts == [f"{bad}: error", f"{ref}: holds"]
    assert out.splitlines()[0].startswith(f"::error file={bad},line=") and "title=encapverify bad input" in out


@pytest.mark.parametrize("old,new,fragment", BAD_CASES)
def test_bad_input_exit_2_no_traceback(tmp_path, reference_text: str, old: str, new: str, fragment: str) -> None:
    f = tmp_path / "bad.toml"
    f.write_text(reference_text.replace(old, new, 1))
    for fmt in ("text", "json", "github", "junit"):
        code, out, err = run("check", str(f), "--format", fmt)
        assert code == 2
        assert "Traceback" not in out + err
        assert fragment in out + err
        assert str(f) in out + err


def test_bad_input_wins_over_violation(tmp_path) -> None:
    f = tmp_path / "bad.toml"
    f.write_text("[robot]\nradius = 0\n")
    code, out, _ = run("check", str(f), str(EXAMPLES / "broken" / "liveness-annulus.toml"), "--format", "json")
    assert code == 2
    data = json.loads(out)
    assert data["files"][0]["verdict"] == "error" and "robot.radius" in data["files"][0]["error"]


def test_missing_file_and_bad_flag() -> None:
    code, out, err = run("check", "no/such/file.toml")
    assert code == 2 and "no such file" in out + err
    code, _, _ = run("check", str(EXAMPLES / "reference.toml"), "--timeout", "-1")
    assert code == 2


@pytest.mark.parametrize("value", ["2147484", "1e10", "1e308", "inf", "nan", "0", "-5"])
@pytest.mark.parametrize("command", [("check", str(EXAMPLES / "reference.toml")), ("bounds", str(EXAMPLES / "reference.toml")),
                                     ("prove", "--obligation", "v1.reading"),
                                     ("synth", str(EXAMPLES / "reference.toml"), "--free", "robot.d_max", "--maximize", "robot.d_max")])
def test_every_time_limit_outside_the_valid_range_is_bad_usage(command: tuple[str, ...], value: str,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    """A time limit must be positive, finite and at most 10^6 seconds: beyond that the operating
    system's timers overflow (an internal error before), and synth reported it as infeasibility."""
    code, out, err = run(*command, "--timeout", value)
    said = out + err + capsys.readouterr().err
    assert code == 2 and "--timeout" in said and value in said, (code, said)
    assert "Traceback" not in said


def test_a_seed_beyond_2_63_is_bad_usage(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run("simulate", str(EXAMPLES / "reference.toml"), "--seed", str(2**63), "--episodes", "1")
    said = out + err + capsys.readouterr().err
    assert code == 2 and "2^63 - 1" in said and str(2**63) in said


def test_unknown_exit_3_when_the_solver_runs_out_of_time(tmp_path, reference_text: str) -> None:
    # beta_r 1e-200 below r_r^safe + r_r cos(pi/8): beyond 512-bit intervals, so z3 decides it
    mpmath.mp.dps = 300
    bound = mpmath.mpf("1.3") + mpmath.mpf("0.5") * mpmath.cos(mpmath.pi / 8)
    value = mpmath.nstr(bound - mpmath.mpf(10) ** -200, 260)
    mpmath.mp.dps = 50
    f = tmp_path / "near.toml"
    f.write_text(reference_text.replace("beta = 1.38", f"beta = {value}").replace("r_encap = 2.14", "r_encap = 3.0"))

    def upper(argv: list[str]) -> tuple[int, dict]:
        code, out, _ = run("check", str(f), "--format", "json", *argv)
        checks = json.loads(out)["files"][0]["checks"]
        return code, [c for c in checks if c["id"] == "deadlock.beta_r_upper"][0]

    # z3's work bound follows --timeout: a tiny one leaves the tie undecided
    from encapverify import params
    from encapverify.checker import check_params
    from encapverify.verdict import Verdict

    near = params.load(str(f))
    assert check_params(near, timeout=0.000001).by_id("deadlock.beta_r_upper").verdict == Verdict.UNKNOWN
    # and on the command line it bounds the whole file: nothing can hold
    code, out, _ = run("check", str(f), "--format", "json", "--timeout", "0.000001")
    entry = json.loads(out)["files"][0]
    assert code == 3 and entry["verdict"] == "unknown"
    assert all(c["verdict"] == "unknown" for c in entry["checks"] if c["id"] == "deadlock.beta_r_upper")
    code, c = upper([])
    assert c["verdict"] == "holds" and c["method"].startswith("z3") and code == 0


def test_python_dash_m(tmp_path) -> None:
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "encapverify", "check", str(EXAMPLES / "reference.toml"), "--format", "json"],
                       capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0 and json.loads(r.stdout)["files"][0]["verdict"] == "holds"


GOLDEN_FILES = sorted([*EXAMPLES.glob("*.toml"), *(EXAMPLES / "broken").glob("*.toml")])


@pytest.mark.parametrize("path", GOLDEN_FILES, ids=lambda p: p.stem)
def test_golden_json(path: Path, update_golden: bool) -> None:
    rel = path.relative_to(ROOT)
    import os

    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        code, out, _ = run("check", str(rel), "--format", "json")
    finally:
        os.chdir(cwd)
    golden = GOLDEN / f"{path.stem}.json"
    if update_golden:
        golden.write_text(out)
    assert golden.exists(), f"{golden} is missing; create it with python -m encapverify.reporting --regenerate"
    # compared by meaning: the same values, whatever the JSON library's spelling of them
    changes = meaning.differences(json.loads(golden.read_text()), json.loads(out))
    assert changes == [], f"{golden} is stale; review, then run python -m encapverify.reporting --regenerate: {changes}"
    assert code == (0 if "broken" not in str(rel) else 1)


def test_golden_comparison_sees_a_changed_verdict_but_not_spelling() -> None:
    text = (GOLDEN / "reference.json").read_text()
    doc = json.loads(text)
    assert meaning.differences(doc, json.loads(json.dumps(doc, indent=None, separators=(",", ":")))) == []
    doc["files"][0]["checks"][0]["verdict"] = "violated"
    assert meaning.differences(json.loads(text), doc) == ['files[0].checks[0].verdict: "holds" -> "violated"']
    del doc["files"][0]["checks"][1]
    assert 'files[0].checks[assumption1.target_separation]: removed' in meaning.differences(json.loads(text), doc)


@pytest.mark.parametrize("expr", ["(" * 100000 + "d" + ")" * 100000, "d^" * 5000 + "d", "__import__('os').system('true')",
                                  "d" + "+d" * 100000, "sin(d)", "d^99999999"])
def test_hostile_expressions_exit_2_fast(tmp_path, reference_text: str, expr: str) -> None:
    import time

    f = tmp_path / "hostile.toml"
    f.write_text(reference_text.replace('signal = { law = "inverse_square", strength = 1.0 }',
                                        f"signal = {{ law = \"expression\", expr = \"{expr}\" }}"))
    t = time.perf_counter()
    code, out, err = run("check", str(f))
    assert time.perf_counter() - t < 2.0
    assert code == 2 and "robot.signal.expr" in out + err and "Traceback" not in out + err


def test_audit_flag_counts_corrected_premises() -> None:
    ref = str(EXAMPLES / "reference.toml")
    code, out, _ = run("check", ref)
    assert code == 0 and "audit.liveness.annulus.t1" in out and "not counted without --audit" in out
    code, out, _ = run("check", ref, "--audit")
    assert code == 1
    code, out, _ = run("check", ref, "--format", "github")
    assert "::warning file=" in out and "::error" not in out
    code, out, _ = run("check", ref, "--format", "github", "--audit")
    assert "::error file=" in out and "audit.liveness.annulus.t1" in out


def _batch(tmp_path: Path, reference_text: str, n: int) -> Path:
    """``n`` variants of the reference file (some violated) and one bad file."""
    for i in range(n):
        (tmp_path / f"p{i:03d}.toml").write_text(reference_text.replace("d_max = 0.07", f"d_max = {0.05 + 0.01 * (i % 50):.2f}"))
    (tmp_path / "zz-bad.toml").write_text(reference_text.replace("sensors = 8", "sensors = 8.5"))
    return tmp_path


@pytest.mark.parametrize("fmt", ["json", "junit", "github", "text", "brief"])
def test_a_batch_checked_in_workers_equals_one_by_one(tmp_path, reference_text: str, fmt: str, monkeypatch) -> None:
    from encapverify.commands import check as check_cmd

    d = _batch(tmp_path, reference_text, check_cmd.PARALLEL_FROM + 6)
    how = ["--brief"] if fmt == "brief" else ["--format", fmt]
    code, pooled, err = run("check", str(d), *how)
    monkeypatch.setattr(check_cmd, "PARALLEL_FROM", 10**9)
    code1, serial, err1 = run("check", str(d), *how)
    assert (code, pooled, err) == (code1, serial, err1)
    assert code == 2 and "robot.sensors" in err + pooled


def test_json_joined_entry_by_entry_is_the_whole_document(tmp_path, reference_text: str) -> None:
    from encapverify import params
    from encapverify.checker import FileResult, check_params
    from encapverify.commands.check import _json_record, join_json

    def dumps_json(payload: object) -> str:
        """The whole document at once, as orjson writes it."""
        import orjson

        return orjson.dumps(payload, option=orjson.OPT_INDENT_2).decode() + "\n"

    results = [check_params(params.loads(reference_text, "a.toml")), FileResult("b.toml", None, error="b.toml: bad"),
               check_params(params.loads(reference_text.replace("d_max = 0.07", "d_max = 0.5"), "c.toml"))]
    for subset in ([], results[:1], results):
        for sugg in (None, {}, {"c.toml": ["robot.d_max = 0.45115", "ünïcode ≥"]}):
            whole: dict[str, object] = {"files": [r.to_json() for r in subset]}
            if sugg is not None:
                whole["suggestions"] = sugg
            assert join_json([_json_record(r) for r in subset], sugg).decode() == dumps_json(whole)


def test_json_to_a_stream_that_is_not_utf8(reference_text: str, tmp_path) -> None:
    from encapverify.commands.check import _write_bytes

    class Latin1(io.StringIO):
        encoding = "latin-1"

    out = Latin1()
    _write_bytes(out, '{"message": "n ≥ 3, é 😀"}\n'.encode())
    assert out.getvalue().isascii() and json.loads(out.getvalue()) == {"message": "n ≥ 3, é 😀"}
    out = io.StringIO()
    _write_bytes(out, '{"m": "≥"}'.encode())
    assert out.getvalue() == '{"m": "≥"}'


def test_brief_is_a_line_per_file_and_what_to_change(tmp_path, reference_text: str) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(reference_text.replace("d_max = 0.07", "d_max = 0.5"))
    code, out, _ = run("check", str(EXAMPLES / "reference.toml"), str(bad), "--brief")
    lines = out.splitlines()
    assert code == 1
    assert lines[0] == f"{EXAMPLES / 'reference.toml'}: holds (17 holds)"
    assert any(ln.startswith(f"{bad}: violated (") and ln.endswith(" violated)") for ln in lines)
    assert any(ln.startswith("  violated deadlock.d_max (Lemma V.3 (3), Eq. 17): d_max = 0.5 must be < 0.45116") for ln in lines)
    assert any("audit.liveness.annulus.t1" in ln and "not counted without --audit" in ln for ln in lines)
    assert lines[-1] == "2 files: holds 1, violated 1"
    assert "\u2503" not in out and "\u2501" not in out  # no table
    code, out, _ = run("check", str(bad), "--brief", "--suggest")
    assert code == 1 and "  suggestion: " in out


def test_a_closed_pipe_ends_quietly() -> None:
    """``encapverify check examples/ | head -1``: no internal error, no traceback, exit 141."""
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "encapverify", "check", str(EXAMPLES), str(EXAMPLES / "broken")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT)
    assert proc.stdout is not None and proc.stderr is not None
    first = proc.stdout.readline()
    proc.stdout.close()  # the reader goes away, as head does
    err = proc.stderr.read().decode()
    proc.stderr.close()
    code = proc.wait(timeout=120)
    assert first.strip()
    assert code in (0, 1, 141) and "internal error" not in err and "Traceback" not in err and "BrokenPipe" not in err


def test_debug_shows_the_traceback_of_an_internal_error(monkeypatch: pytest.MonkeyPatch) -> None:
    from encapverify.commands import bounds as bounds_cmd

    def boom(*_a: object, **_k: object) -> int:
        raise RuntimeError("planted")

    monkeypatch.setattr(bounds_cmd, "run", boom)
    code, _, err = run("bounds", str(EXAMPLES / "reference.toml"))
    assert code == 70 and "planted" in err and "Traceback" not in err and "ENCAPVERIFY_DEBUG=1" in err
    monkeypatch.setenv("ENCAPVERIFY_DEBUG", "1")
    code, _, err = run("bounds", str(EXAMPLES / "reference.toml"))
    assert code == 70 and "Traceback (most recent call last)" in err and "RuntimeError: planted" in err


@pytest.mark.parametrize("fmt", ["text", "github", "junit", "brief"])
def test_control_characters_in_a_file_name_are_escaped(tmp_path: Path, fmt: str) -> None:
    name = "a\n::error file=x::injected\x1b[31m.toml"
    f = tmp_path / name
    f.write_text((EXAMPLES / "reference.toml").read_text())
    argv = ["check", str(f)] + (["--brief"] if fmt == "brief" else ["--format", fmt])
    code, out, err = run(*argv)
    assert code == 0
    assert "\x1b" not in out + err
    assert not any(line.startswith("::error file=x") for line in out.splitlines())
    assert "\\n::error file=x::injected\\x1b[31m.toml" in out.replace("%3A", ":").replace("%2C", ",")
    if fmt == "junit":
        ET.fromstring(out)  # still well-formed XML


@pytest.mark.parametrize("name", ["reference.toml", "asymmetric.toml", "three-targets.toml"])
def test_json_numbers_are_exact_and_round_trip(name: str) -> None:
    """Every float in the JSON reads back as the same float, and every exact closed form of a
    derived bound evaluates (independently, with sympy at 50 digits) to its float."""
    import sympy as sp

    code, out, _ = run("check", str(EXAMPLES / name), "--format", "json")
    doc = json.loads(out)
    d = doc["files"][0]["derived"]
    assert json.loads(json.dumps(doc)) == doc
    for key, text in [(k, v) for k, v in d["exact"].items() if k != "n0"] + [(f"n0.{t}", v) for t, v in d["exact"]["n0"].items()]:
        value = sp.N(sp.sympify(text.replace("^", "**")), 50)
        got = d[key] if "." not in key else d["n0"][key.split(".")[1]]
        assert abs(float(value) - got) <= 1e-13 * abs(got), (key, text, value, got)
    # the margin is the float the checker computed, not a rounded one
    margins = [c["margin"] for c in doc["files"][0]["checks"] if c["margin"] is not None]
    assert margins and any(len(repr(m)) > 8 for m in margins)


@pytest.mark.parametrize(("status", "smt2", "said"), [
    ('"str"', None, "must be a JSON object"),
    ("[]", None, "must be a JSON object"),
    ("{}", None, "an empty one"),
    ('{"x": "maybe"}', "(check-sat)\n", "recorded as 'maybe'"),
    ('{"../elsewhere/x": "proved"}', None, "not a plain file name"),
    ('{"x": "proved"}', "garbage ((((", "not an SMT-LIB script"),
    ('{"x": "proved"}', b"\xff\xfe\x00garbage", "not UTF-8"),
])
def test_a_malformed_proofs_directory_is_bad_input(tmp_path: Path, status: str, smt2: str | bytes | None, said: str) -> None:
    """prove --dir refuses a status.json that is not an object of obligation ids (plain file names,
    never a path out of the directory) to "proved" or "refuted", and an obligation file that is not
    a UTF-8 SMT-LIB script, with exit 2 and the file named (an internal error, exit 70, before)."""
    (tmp_path / "status.json").write_text(status)
    if isinstance(smt2, bytes):
        (tmp_path / "x.smt2").write_bytes(smt2)
    elif smt2 is not None:
        (tmp_path / "x.smt2").write_text(smt2)
    code, out, err = run("prove", "--dir", str(tmp_path))
    assert code == 2 and said in err and str(tmp_path) in err, (code, out, err)


def test_a_falsify_budget_too_short_for_any_case_exits_3_and_says_so(tmp_path: Path) -> None:
    code, out, _ = run("falsify", str(EXAMPLES / "corrected.toml"), "--budget", "0.001", "--lemma", "safety",
                       "--kernel", "numpy", "--shards", "1", "--out", str(tmp_path / "cx"))
    assert code == 3 and "the budget ran out before any case of safety was checked" in out, out
    assert "no evidence for it" in out


@pytest.mark.parametrize(("argv", "said"), [
    (("synth", str(EXAMPLES / "reference.toml"), "--free", "robot.d_max,", "--maximize", "robot.d_max"), "an empty name"),
    (("synth", str(EXAMPLES / "reference.toml"), "--free", ",robot.d_max", "--maximize", "robot.d_max"), "an empty name"),
    (("synth", str(EXAMPLES / "reference.toml"), "--free", "robot.d_max", "--maximize", "robot.d_max", "-o", ""), "-o/--output"),
    (("check", "--brief", "--format", "json", str(EXAMPLES / "reference.toml")), "--brief shapes the text format only"),
    (("falsify", str(EXAMPLES / "reference.toml"), "--kind", ",robot", "--examples", "1"), "an empty name in ',robot'"),
    (("falsify", str(EXAMPLES / "reference.toml"), "--kind", "robot,,target", "--examples", "1"), "an empty name"),
    (("falsify", str(EXAMPLES / "reference.toml"), "--kind", "", "--examples", "1"), "choose one or more of robot"),
])
def test_options_that_say_nothing_are_bad_usage(argv: tuple[str, ...], said: str) -> None:
    """An empty --free or --kind name (as --conclusions refuses), an empty -o (taken as no -o before) and
    --brief with another format (ignored before) are bad usage."""
    code, out, err = run(*argv)
    assert code == 2 and said in err, (code, out, err)


def test_prove_does_not_call_undecided_obligations_as_recorded() -> None:
    """With too short a time limit the summary says nothing was decided, not that all is as recorded."""
    code, out, _ = run("prove", "--obligation", "v5.annulus.exact", "--timeout", "0.001")
    assert code == 3 and out.splitlines()[-1] == "1 obligation: 0 proved, 0 refuted, 1 unknown; none decided within the time limit"
    code, out, _ = run("prove", "--obligation", "live.ring", "--obligation", "eq12.corner")
    assert code == 0 and out.splitlines()[-1].endswith("0 unknown; all as recorded in proofs/status.json")
