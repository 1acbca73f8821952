"""The Python API: the same results as the command line, documented examples that run, light imports."""

from __future__ import annotations

import doctest
import io
import json
import re
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import encapverify as ev
from encapverify import api, extras
from encapverify.cli import main
from encapverify.errors import UsageError

ROOT = Path(__file__).resolve().parent.parent
REF = ROOT / "examples" / "reference.toml"


@pytest.fixture
def at_root(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)


def test_the_documented_examples_run(at_root: None) -> None:
    """Every example in docs/api.md and in the module's docstrings gives the output shown."""
    res = doctest.testfile(str(ROOT / "docs" / "api.md"), module_relative=False, raise_on_error=False)
    assert res.attempted >= 20 and res.failed == 0
    res = doctest.testmod(api, raise_on_error=False)
    assert res.attempted >= 8 and res.failed == 0


def test_check_equals_the_command_line_json() -> None:
    out = io.StringIO()
    assert main(["check", str(REF), "--format", "json"], out, io.StringIO()) == 0
    cli = json.loads(out.getvalue())
    mine = ev.check(str(REF)).to_json()
    assert [mine] == cli["files"]


class _BytesPath:
    """A path-like object whose path is bytes, which the API takes only as text."""

    def __fspath__(self) -> bytes:
        return b"reference.toml"


def test_check_accepts_loaded_params_and_selects_the_theory() -> None:
    prm = ev.load(REF)
    paper, corrected = ev.check(prm), ev.check(prm, theory="corrected")
    assert str(paper.verdict) == "holds" and str(corrected.verdict) == "violated"
    assert paper.verdicts == corrected.verdicts
    with pytest.raises(ev.UsageError, match="theory must be one of paper, corrected"):
        ev.check(prm, theory="mine")
    for bad in (42, None, b"reference.toml", [str(REF)]):
        with pytest.raises(ev.UsageError, match="path or Params"):
            ev.check(bad)
    with pytest.raises(ev.UsageError, match="path or Params"):
        ev.bounds(42)
    with pytest.raises(ev.UsageError, match="source must be a str or a path"):
        ev.check(_BytesPath())
    with pytest.raises(ev.UsageError, match="out must be a str or a path, got None"):
        ev.report(REF, None)
    with pytest.raises(ev.UsageError, match="theory must be one of paper, corrected"):
        paper.theory_verdict("bogus")


def test_check_scopes_the_corrected_verdict_as_the_command_line_does() -> None:
    out = io.StringIO()
    cor = ROOT / "examples" / "corrected.toml"
    args = ["check", str(cor), "--format", "json", "--theory", "corrected", "--conclusions", "safety"]
    assert main(args, out, io.StringIO()) == 0
    mine = ev.check(str(cor), theory="corrected", conclusions=["safety"])
    assert [mine.to_json()] == json.loads(out.getvalue())["files"] and str(mine.verdict) == "holds"
    assert str(ev.check(str(REF), theory="corrected", conclusions=["safety"]).verdict) == "violated"   # corrected.model
    with pytest.raises(ev.UsageError, match="give theory='corrected'"):
        ev.check(str(REF), conclusions=["safety"])
    with pytest.raises(ev.UsageError, match="unknown conclusion 'safe'"):
        ev.check(str(REF), theory="corrected", conclusions=["safe"])
    with pytest.raises(ev.UsageError, match="sequence of names"):
        ev.check(str(REF), theory="corrected", conclusions="safety")
    with pytest.raises(ev.UsageError, match="sequence of names"):
        ev.check(str(REF), theory="corrected", conclusions=5)  # type: ignore[arg-type]
    with pytest.raises(ev.UsageError, match="names \\(strings\\)"):
        ev.check(str(REF), theory="corrected", conclusions=[["safety"]])  # type: ignore[list-item]
    once = ev.check(str(cor), theory="corrected", conclusions=iter(["deadlock"]))   # a one-shot iterable
    assert once.scope == ("deadlock",) and str(once.verdict) == "unknown"
    html = mine._repr_html_()
    assert "robot_safety" in html and "not counted: outside the conclusions" in html


def test_every_compared_check_has_its_exact_relation() -> None:
    r = ev.check(REF)
    d = r.by_id("deadlock.d_max")
    assert d.exact is not None and d.exact.startswith("(7/100) < ")
    assert r.to_json()["checks"][[c.id for c in r.checks].index("deadlock.d_max")]["exact"] == d.exact
    assert all(c.exact for c in r.checks if c.method.startswith("interval"))


def test_bad_files_raise_param_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(REF.read_text().replace("d_max = 0.07", "d_max = -0.07"))
    with pytest.raises(ev.ParamError) as info:
        ev.check(bad)
    assert info.value.key == "robot.d_max" and info.value.line == 8 and str(bad) in str(info.value)


def test_results_display_as_escaped_html_tables(tmp_path: Path) -> None:
    named = tmp_path / "<b>.toml"
    named.write_text(REF.read_text())
    html = ev.check(named)._repr_html_()
    assert "&lt;b&gt;.toml" in html and "<b>.toml" not in html
    assert html.count("<tr>") == 1 + len(ev.check(named).checks) + len(ev.check(named).audit) + len(ev.check(named).corrected)
    assert "0.38115695645642456" in html  # margins in full, never rounded
    c = ev.check(REF).by_id("deadlock.d_max")
    assert "deadlock.d_max" in c._repr_html_()
    assert "d_max_bound" not in ev.bounds(REF)._repr_html_() or "<table>" in ev.bounds(REF)._repr_html_()


def test_simulation_and_its_trace_in_the_file_layout(tmp_path: Path) -> None:
    sim = ev.simulate(REF, episodes=[3, 4], steps=30, seed=2, kernel="numpy", trace=True)
    assert [e.index for e in sim.episodes] == [3, 4]
    assert sim.trace is not None and sim.trace["positions"].shape == (2, 31, 10, 2)
    out = tmp_path / "t.npz"
    assert main(["simulate", str(REF), "--first", "3", "--episodes", "2", "--steps", "30", "--seed", "2",
                 "--kernel", "numpy", "--trace", str(out), "--format", "json"], io.StringIO(), io.StringIO()) == 0
    import numpy as np

    saved = np.load(out)
    for k, v in sim.trace.items():
        assert np.array_equal(saved[k], v), k
    assert "success_rate" in sim._repr_html_()
    with pytest.raises(ev.UsageError, match="controller must be one of"):
        ev.simulate(REF, episodes=1, steps=5, controller="fast")


def test_import_is_light() -> None:
    """``import encapverify`` and a check load neither numpy nor the simulator."""
    code = ("import sys, encapverify as ev; r = ev.check(sys.argv[1]); "
            "print(str(r.verdict), sorted(m for m in ('numpy', 'numba', 'matplotlib', 'dask', 'typst', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code, str(REF)], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.split() == ["holds", "[]"]


def test_exports_are_the_api() -> None:
    for name in ("load", "loads", "check", "bounds", "simulate", "falsify", "report"):
        assert callable(getattr(ev, name)) and getattr(ev, name) is getattr(api, name)
    assert (ROOT / "encapverify" / "py.typed").is_file()
    with pytest.raises(AttributeError):
        ev.nonexistent  # noqa: B018


# --- the light gate: extras declared once, refused clearly when missing ---------------------

def _pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_extras_match_the_package_metadata() -> None:
    opt = _pyproject()["project"]["optional-dependencies"]
    for name, e in extras.EXTRAS.items():
        assert sorted(opt[name]) == sorted(e.distributions), name
    assert opt["all"] == ["encapverify[" + ",".join(extras.EXTRAS) + "]"]
    assert "encapverify[all]" in opt["test"]
    core = " ".join(_pyproject()["project"]["dependencies"])
    for e in extras.EXTRAS.values():
        for m in e.modules:
            assert m not in core, f"{m} is in the plain install"


@pytest.mark.parametrize(("argv", "extra", "what"), [
    (["simulate", str(REF)], "sim", "this command"),
    (["falsify", str(REF)], "sim", "this command"),
    (["report", str(REF), "-o", "x.md"], "report", "this command"),
    (["bounds", str(REF), "--plot", "d"], "report", "--plot"),
    (["check", str(REF)], None, None),
])
def test_a_missing_extra_is_refused_before_any_work(monkeypatch: pytest.MonkeyPatch, argv: list[str], extra: str | None,
                                                     what: str | None) -> None:
    import importlib.util

    real = importlib.util.find_spec
    gone = set(extras.EXTRAS[extra].modules) if extra else {"numpy", "numba", "matplotlib"}
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name in gone else real(name, *a))
    err = io.StringIO()
    rc = main(argv, io.StringIO(), err)
    if extra is None:
        assert rc == 0
        return
    assert rc == 2
    assert f"{what} needs " in err.getvalue() and f"pip install 'encapverify[{extra}]'" in err.getvalue()


def test_an_optional_import_failing_late_is_a_refusal_too(monkeypatch: pytest.MonkeyPatch) -> None:
    from encapverify.commands import bounds as cmd

    def boom(*a: object, **k: object) -> int:
        raise ModuleNotFoundError("No module named 'matplotlib'", name="matplotlib")

    monkeypatch.setattr(cmd, "run", boom)
    err = io.StringIO()
    assert main(["bounds", str(REF)], io.StringIO(), err) == 2
    assert "needs matplotlib" in err.getvalue() and "encapverify[report]" in err.getvalue()

    def other(*a: object, **k: object) -> int:
        raise ModuleNotFoundError("No module named 'nothing_of_ours'", name="nothing_of_ours")

    monkeypatch.setattr(cmd, "run", other)
    assert main(["bounds", str(REF)], io.StringIO(), io.StringIO()) == 70


def test_all_names_every_export() -> None:
    assert set(ev.__all__) == set(ev._EXPORTS) | {"__version__"}
    assert set(dir(ev)) >= set(ev.__all__)


def test_readme_extras_table_is_the_declaration() -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## Installing", 1)[1].split("\n## ", 1)[0]
    rows = {r.split("|")[1].strip(" `"): r.split("|")[2].strip() for r in section.splitlines() if r.startswith("| `")}
    for name, e in extras.EXTRAS.items():
        listed = {m.strip() for m in rows[name].split(",")}
        assert listed == set(e.modules), name


def test_debug_shows_the_traceback_of_an_internal_error(monkeypatch: pytest.MonkeyPatch) -> None:
    from encapverify.commands import bounds as cmd

    def boom(*a: object, **k: object) -> int:
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(cmd, "run", boom)
    monkeypatch.delenv("ENCAPVERIFY_DEBUG", raising=False)
    for extra, shown in (([], False), (["--debug"], True)):
        err = io.StringIO()
        assert main(["bounds", str(REF), *extra], io.StringIO(), err) == 70
        assert ("Traceback (most recent call last)" in err.getvalue()) is shown
        assert "internal error (ZeroDivisionError: a bug)" in err.getvalue()


_REF = str(Path(__file__).resolve().parent.parent / "examples" / "reference.toml")


@pytest.mark.parametrize(("call", "said"), [
    (lambda: ev.falsify(_REF, workers=0, examples=1), "workers: expected at least 1 worker process"),
    (lambda: ev.falsify(_REF, workers=10**6, examples=1), "worker processes is more than"),
    (lambda: ev.falsify(_REF, kernel="cuda", examples=1), "kernel must be numba, numpy or auto"),
    (lambda: ev.falsify(_REF, examples=0), "examples: must be at least 1"),
    (lambda: ev.falsify(_REF, seed=-1), "seed: must be 0 or more"),
    (lambda: ev.falsify(_REF, budget=float("nan")), "budget: must be a positive finite number of seconds"),
    (lambda: ev.falsify(_REF, steps=0), "steps: must be at least 1"),
    (lambda: ev.falsify(_REF, examples=1.5), "examples must be a whole number"),
    (lambda: ev.falsify(_REF, scheduler="nope"), "scheduler: expected a Dask scheduler address"),
    (lambda: ev.falsify(_REF, kinds="robot", examples=1), "kinds must be a sequence of names, got 'robot'"),
    (lambda: ev.falsify(_REF, kinds=["robots"], examples=1), "kinds: 'robots': choose one or more of robot, target, boundary"),
    (lambda: ev.falsify(_REF, kinds=[], examples=1), "kinds: "),
    (lambda: ev.falsify(_REF, explore="yes", examples=1), "explore must be True or False, got 'yes'"),
    (lambda: ev.check(_REF, audit="no"), "audit must be True or False, got 'no'"),
    (lambda: ev.falsify(_REF, controller="corrected", conclusions=[["a"]], examples=1), "conclusions must be a sequence of names (strings)"),
    (lambda: ev.falsify(_REF, controller="corrected", conclusions=b"safety", examples=1), "conclusions must be a sequence of names, got b'safety'"),
    (lambda: ev.check(_REF, theory="corrected", conclusions=[1]), "conclusions must be a sequence of names (strings), got [1]"),
    (lambda: ev.check(_REF, audit=1), "audit must be True or False, got 1"),
    (lambda: ev.simulate(_REF, episodes=1, steps=2, trace="no"), "trace must be True or False"),
    (lambda: ev.simulate(_REF, seed=2**64, episodes=1, steps=2), "seed: must be at most 2^63 - 1"),
    (lambda: ev.simulate(_REF, episodes=[2**70], steps=2), "an episode index: must be at most 2^63 - 1"),
    (lambda: ev.simulate(_REF, episodes="12", steps=2), "episodes must be a count or a sequence"),
    (lambda: ev.simulate(_REF, episodes=[1.9], steps=2), "an episode index must be a whole number"),
    (lambda: ev.simulate(_REF, seed=0.7, episodes=1, steps=2), "seed must be a whole number"),
    (lambda: ev.simulate(_REF, steps=float("nan"), episodes=1), "steps must be a whole number"),
    (lambda: ev.check(_REF, timeout=float("inf")), "timeout: must be a positive finite number of seconds"),
    (lambda: ev.check(_REF, timeout="5"), "timeout must be a number"),
    (lambda: ev.bounds(_REF, timeout=-1), "timeout: must be a positive finite number of seconds"),
    (lambda: ev.loads(None), "loads takes the TOML text and its name as str, got NoneType"),
    (lambda: ev.loads(b"name = 'x'"), "got bytes"),
    (lambda: ev.load(_REF.encode()), "path must be a str or a path"),
])
def test_the_api_refuses_what_the_command_line_refuses(call: Any, said: str) -> None:
    """docs/api.md: where the command would exit 2, a call raises UsageError, before any work (the bounds are the
    options' own, encapverify.commands._args); numpy integers are taken as integers."""
    with pytest.raises(UsageError, match=re.escape(said)):
        call()


def test_the_api_refuses_an_unreachable_scheduler_as_the_command_line_does(monkeypatch: pytest.MonkeyPatch) -> None:
    from encapverify import cluster

    monkeypatch.setattr(cluster, "SCHEDULER_TIMEOUT", 1)
    with pytest.raises(UsageError, match=re.escape("--scheduler tcp://127.0.0.1:1: cannot connect to a Dask scheduler "
                                                   "there within 1 s")):
        ev.falsify(_REF, scheduler="tcp://127.0.0.1:1", examples=1, steps=5)


def test_the_report_api_refuses_its_options_before_writing(tmp_path: Path) -> None:
    for kw, said in ((dict(simulate=0), "simulate: expected at least 1 episode"),
                     (dict(falsify=float("nan")), "falsify: must be a positive finite number of seconds")):
        with pytest.raises(UsageError, match=re.escape(said)):
            ev.report(_REF, tmp_path / "r.md", **kw)
    assert list(tmp_path.iterdir()) == []
    sim = ev.simulate(_REF, episodes=np.int64(1), steps=np.int64(2), seed=np.int64(3), kernel="numpy", trace=np.True_)
    assert sim.summary["episodes"] == 1
