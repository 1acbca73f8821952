"""Progress bars: drawn on a terminal's stderr, never into a pipe or a log."""

from __future__ import annotations

import io

import pytest

from encapverify.cli import main
from encapverify.commands import _progress


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_bar_draws_on_a_terminal_only(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ENCAPVERIFY_PROGRESS", raising=False)
    term, pipe = Terminal(), io.StringIO()
    for stream in (term, pipe):
        with _progress.bar(stream, "working", 3, "items") as b:
            for k in range(3):
                b.advance(1, f"best margin {k}")
        assert b.done == 3
    assert "working" in term.getvalue() and "items" in term.getvalue()
    assert pipe.getvalue() == ""
    monkeypatch.setenv("ENCAPVERIFY_PROGRESS", "0")
    quiet = Terminal()
    with _progress.bar(quiet, "working", 1) as b:
        b.advance()
    assert quiet.getvalue() == "" and not b.shown


@pytest.mark.parametrize("argv", [["prove", "--obligation", "eq13.infeasible"], ["derive"]])
def test_long_commands_show_progress_on_a_terminal(argv: list[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ENCAPVERIFY_PROGRESS", raising=False)
    term, pipe = Terminal(), io.StringIO()
    assert main(argv, io.StringIO(), term) == 0
    assert ("proving" if argv[0] == "prove" else "deriving") in term.getvalue()
    assert main(argv, io.StringIO(), pipe) == 0
    assert pipe.getvalue() == ""


def test_falsify_and_experiment_show_progress_on_a_terminal(monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    from tests.conftest import EXAMPLES

    monkeypatch.delenv("ENCAPVERIFY_PROGRESS", raising=False)
    term = Terminal()
    rc = main(["falsify", str(EXAMPLES / "reference.toml"), "--lemma", "deadlock", "--examples", "1", "--shards", "2",
               "--episodes", "1", "--steps", "1000", "--fixed", "--kernel", "numpy", "--out", str(tmp_path / "ce")],
              io.StringIO(), term)
    assert rc in (0, 1) and "falsifying" in term.getvalue() and "best margin so far: deadlock" in term.getvalue()
    term = Terminal()
    rc = main(["experiment", "sensors", str(EXAMPLES / "reference.toml"), "--runs", "1", "--steps", "20", "--kernel", "numpy",
               "--out", str(tmp_path / "x")], io.StringIO(), term)
    assert rc == 0 and "experiment sensors" in term.getvalue() and "data points" in term.getvalue()


def test_report_shows_its_parts_on_a_terminal(monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    from tests.conftest import EXAMPLES

    monkeypatch.delenv("ENCAPVERIFY_PROGRESS", raising=False)
    term = Terminal()
    assert main(["report", str(EXAMPLES / "reference.toml"), "-o", str(tmp_path / "r.md")], io.StringIO(), term) == 0
    assert "report" in term.getvalue() and "parts" in term.getvalue()
    from encapverify.reporting.model import Options, stages

    assert stages(Options(simulate=2, falsify=1.0)) == ("checks", "derived quantities", "figures", "simulation", "falsification")
