"""check --evidence: quick episodes beside the verdict, never changing it."""

from __future__ import annotations

import io
import json

import pytest

from encapverify.cli import main
from encapverify.evidence import PROMISE, Evidence, gather
from encapverify.params import load
from encapverify.stats import wilson
from tests.conftest import EXAMPLES

REF = EXAMPLES / "reference.toml"


def _ev(k: int, n: int) -> Evidence:
    return Evidence(n, 100, 1, k, 50.0 if k else None, "paper", False)


def test_shortfall_only_when_the_premises_hold_and_the_interval_is_below_the_promise() -> None:
    assert _ev(0, 5).shortfall(True) is not None          # 0-43 %: all below 90 %
    assert _ev(0, 5).shortfall(False) is None             # nothing was promised
    assert _ev(4, 5).shortfall(True) is None              # 37.6-96.4 %: reaches 90 %
    k = next(k for k in range(20, -1, -1) if wilson(k, 20)[1] < PROMISE)
    assert _ev(k, 20).shortfall(True) is not None and _ev(k + 1, 20).shortfall(True) is None
    line = _ev(0, 5).shortfall(True)
    assert line is not None and "0 of 5 episodes" in line and "within 100 steps" in line and "\n" not in line


def test_gather_counts_what_the_simulator_saw() -> None:
    prm = load(REF)
    ev = gather(prm, 3, steps=40, seed=2, kernel="numpy")
    from encapverify.sim import engine

    res = engine.simulate(prm, 3, 40, 2, kernel="numpy")
    assert ev.successes == sum(e.success for e in res.episodes) and ev.episodes == 3 and ev.steps == 40
    assert ev.to_json()["ci95"] == list(wilson(ev.successes, 3))


@pytest.mark.parametrize("fmt", ["text", "json"])
def test_check_evidence_never_changes_the_exit_status(fmt: str) -> None:
    bad = EXAMPLES / "broken" / "deadlock-d-max.toml"
    for path, code in ((REF, 0), (bad, 1)):
        out = io.StringIO()
        assert main(["check", str(path), "--evidence", "2", "--format", fmt], out, io.StringIO()) == code
        if fmt == "json":
            rec = json.loads(out.getvalue())["files"][0]
            assert rec["evidence"]["episodes"] == 2 and 0 <= rec["evidence"]["successes"] <= 2
        else:
            assert "evidence: 2 episodes x 3000 steps" in out.getvalue() and "encapsulated every target" in out.getvalue()


def test_a_shortfall_is_said_in_every_text_format(monkeypatch: pytest.MonkeyPatch) -> None:
    """A file whose premises hold but whose episodes fail gets the one line, as a GitHub notice too."""
    from encapverify import evidence

    monkeypatch.setattr(evidence, "gather", lambda prm, n, **k: Evidence(n, 100, 1, 0, None, "paper", False))
    for fmt, mark in (("text", "far below the promise"), ("github", "::notice file=")):
        out = io.StringIO()
        assert main(["check", str(REF), "--evidence", "5", "--format", fmt], out, io.StringIO()) == 0
        assert mark in out.getvalue() and "0 of 5 episodes" in out.getvalue()


def test_the_evidence_record_follows_the_check_schema(tmp_path) -> None:
    import jsonschema

    from tests.conftest import ROOT

    short = tmp_path / "short.toml"
    short.write_text(REF.read_text().replace("steps = 3000", "steps = 100"))
    out = io.StringIO()
    assert main(["check", str(short), "--evidence", "2", "--format", "json"], out, io.StringIO()) == 0
    doc = json.loads(out.getvalue())
    schema = json.loads((ROOT / "docs" / "schemas" / "check.schema.json").read_text())
    jsonschema.Draft202012Validator(schema).validate(doc)
    assert doc["files"][0]["evidence"]["steps"] == 100
