"""The study that chooses the ``paper`` preset: its readings are the declared options, its choice
follows the scores with ties to the literal reading, its CSV reads back, and the committed
evidence (docs/reproduction/readings.csv) chooses exactly the preset the simulator runs."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest

from encapverify import experiments as X
from encapverify import params
from encapverify import preset_study as S
from encapverify.cli import main

ROOT = Path(__file__).resolve().parent.parent
EVIDENCE = ROOT / "docs" / "reproduction" / "readings.csv"


def _reading(label: str, option: str | None, value: object, words: dict[str, tuple[str, int]]) -> S.Reading:
    found = {k: {"word": w, "agree": a, "parts": 10} for k, (w, a) in words.items()}
    return S.Reading(label, option, value, (), found, 1.0)


def test_literal_readings_are_valid_options() -> None:
    for key, (value, why) in params.LITERAL_READINGS.items():
        spec = params.CONTROLLER_KEYS[key]
        if isinstance(spec, tuple):
            assert value in spec, key
        else:
            assert isinstance(value, spec), key
        assert why, key
        for alt in params.STUDY_ALTERNATIVES[key]:
            assert alt != value and (alt in spec if isinstance(spec, tuple) else isinstance(alt, spec))
    # every decision option of the paper's controller is studied, and nothing else
    corrected_only = {"robot_avoidance", "boundary_avoidance", "target_avoidance"}
    studied = set(params.CONTROLLER_KEYS) - {"kernel", "grid", "preset"} - corrected_only
    assert set(params.LITERAL_READINGS) == studied == set(params.STUDY_ALTERNATIVES)


def test_configurations_change_one_option_at_a_time() -> None:
    cfgs = S.configurations()
    lit = S.literal()
    assert cfgs[0] == ("literal", None, None, lit)
    assert len(cfgs) == 1 + sum(len(v) for v in params.STUDY_ALTERNATIVES.values())
    for _label, key, value, vals in cfgs[1:]:
        assert {k for k in vals if vals[k] != lit[k]} == {key} and vals[key] == value
    with pytest.raises(ValueError, match="unknown study option"):
        S.configurations(["nope"])


def test_a_reading_runs_exactly_its_values() -> None:
    base = params.load(ROOT / "examples" / "reference.toml")
    prm = S.with_controller(base, {**S.literal(), "on_sensor": "both_sides"})
    assert prm.controller.effective("on_sensor") == "both_sides"
    assert prm.controller.effective("encapsulation") == "exactly"
    assert prm.controller.effective("robot_avoidance") == "eq14"


def test_choose_takes_the_best_score_and_the_literal_reading_on_ties() -> None:
    lit = _reading("literal", None, None, {"a": ("agrees", 5), "b": ("undecided", 3)})
    better = _reading("on_sensor = both_sides", "on_sensor", "both_sides", {"a": ("agrees", 5), "b": ("agrees", 9)})
    tie = _reading("hold = repeat", "hold", "repeat", {"a": ("agrees", 5), "b": ("undecided", 3)})
    more_parts = _reading("bracket = both", "bracket", "both", {"a": ("agrees", 6), "b": ("undecided", 3)})
    worse = _reading("zero_reading = beta", "zero_reading", "beta", {"a": ("disagrees", 9), "b": ("undecided", 9)})
    chosen = S.choose([lit, better, tie, more_parts, worse])
    assert chosen["on_sensor"] == "both_sides"      # one more finding reproduced
    assert chosen["hold"] == "stay"                 # a tie keeps the literal reading
    assert chosen["bracket"] == "both"              # same findings, more single comparisons
    assert chosen["zero_reading"] == "no_source"    # more comparisons never outweigh a finding
    # a wrong rule that preferred alternatives on ties would move hold
    assert {k for k, v in chosen.items() if v != S.literal()[k]} == {"on_sensor", "bracket"}
    # as many findings and more comparisons, but one more finding contradicted: the literal reading stays
    contra = _reading("lower_root = respect", "lower_root", "respect",
                      {"a": ("agrees", 5), "b": ("disagrees", 9), "c": ("agrees", 9)})
    lit3 = _reading("literal", None, None, {"a": ("agrees", 5), "b": ("undecided", 3), "c": ("agrees", 9)})
    assert contra.score[0] == lit3.score[0] and contra.comparisons > lit3.comparisons
    assert S.choose([lit3, contra])["lower_root"] == "ignore"


def test_the_study_runs_and_its_csv_reads_back() -> None:
    base = params.load(ROOT / "examples" / "reference.toml")
    s = S.study(base, runs=2, steps=40, options=["hold", "min_step"], names=("sensors",))
    assert [r.label for r in s.readings] == ["literal", "hold = repeat", "min_step = 0.007"]
    assert all(set(r.findings) == {"sensors.path_falls"} for r in s.readings)
    back = S.read_csv(S.csv_text(s))
    assert [(r.label, r.option, r.value, r.findings) for r in back] == [
        (r.label, r.option, r.value, r.findings) for r in s.readings]
    assert back[2].value == Fraction(7, 1000)
    assert S.choose(back) == s.chosen
    assert "chosen: the literal reading" in S.render(s)


def test_the_paper_preset_is_the_one_the_committed_evidence_chooses() -> None:
    readings = S.read_csv(EVIDENCE.read_text(encoding="utf-8"))
    labels = [r.label for r in readings]
    assert labels[: len(S.configurations())] == [c[0] for c in S.configurations()]
    assert {k for r in readings for k in r.findings} == {f.id for f in X.FINDINGS}
    chosen = S.choose([r for r in readings if r.label != "chosen"])
    preset = params.PRESETS["paper"]
    running = {k: preset.get(k, params.controller_default(k)) for k in chosen}
    assert running == chosen


def test_a_file_without_a_controller_table_runs_the_paper_preset() -> None:
    base = params.load(ROOT / "examples" / "reference.toml")
    assert "[controller]" not in base.source_text
    assert base.controller.preset == "paper" and base.controller.covered_by_preset
    for key, value in params.PRESETS["paper"].items():
        assert base.controller.effective(key) == value


def test_the_readings_command_refuses_a_controller_and_writes_its_csv(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    ref = str(ROOT / "examples" / "reference.toml")
    assert main(["experiment", "readings", ref, "--controller", "paper", "--out", str(tmp_path)]) == 2
    assert "drop --controller" in capsys.readouterr().err
    assert not (tmp_path / "readings.csv").exists()


def _table_rows(text: str, heading: str) -> dict[str, list[str]]:
    part = text.split(heading, 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in part.splitlines():
        if line.startswith("| `"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            rows[cells[0].strip("`")] = cells[1:]
    return rows


def _shown(v: object) -> str:
    return f"`{S._value(v)}`"


def test_the_options_table_shows_the_declared_readings_and_presets() -> None:
    """docs/algorithm.md section 13 lists, for every option, the literal reading and what each
    preset runs, as declared in encapverify.params."""
    rows = _table_rows((ROOT / "docs" / "algorithm.md").read_text(encoding="utf-8"), "## 13. Options")
    for key in params.CONTROLLER_KEYS:
        if key == "preset":
            continue
        assert key in rows, key
        _values, literal, paper, corrected, _section = rows[key]
        lit = params.LITERAL_READINGS.get(key)
        assert literal == (_shown(lit[0]) if lit else "-"), key
        for name, cell in (("paper", paper), ("corrected", corrected)):
            want = params.PRESETS[name].get(key, params.controller_default(key))
            assert cell == _shown(want), (key, name)


def test_simulate_says_which_controller_ran(capsys: pytest.CaptureFixture[str]) -> None:
    ref = ROOT / "examples" / "reference.toml"
    base = params.load(ref)
    assert base.controller.describe() == "the paper preset (Algorithm 1 read literally)"
    moved = params.loads(ref.read_text() + '\n[controller]\non_sensor = "both_sides"\nhold = "stay"\nkernel = "numpy"\n', "m.toml")
    # hold = "stay" is the preset's own value and kernel changes no decision: neither is reported
    assert moved.controller.describe() == "the paper preset (Algorithm 1 read literally), with on_sensor = both_sides"
    corr = params.with_controller_preset(base, "corrected")
    assert corr.controller.describe() == "the corrected preset (certified steps)"
    assert main(["simulate", str(ref), "--episodes", "1", "--steps", "20", "--kernel", "numpy"]) == 0
    out = capsys.readouterr().out
    assert "controller        the paper preset (Algorithm 1 read literally)\n" in out


def test_the_readings_command_runs_every_reading_end_to_end(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    ref = str(ROOT / "examples" / "reference.toml")
    assert main(["experiment", "readings", ref, "--runs", "1", "--steps", "5", "--kernel", "numpy", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    back = S.read_csv((tmp_path / "readings.csv").read_text(encoding="utf-8"))
    assert [r.label for r in back] == [c[0] for c in S.configurations()]
    assert all(set(r.findings) == {f.id for f in X.FINDINGS} for r in back)
    # five steps encapsulate nothing: n_g = 1 fails in its one run, which the paper's 100 % excludes
    assert all(r.findings["required.success"]["word"] == "disagrees" for r in back)
    assert "\nchosen: the literal reading" in out
    assert f"wrote {tmp_path / 'readings.csv'}" in out
