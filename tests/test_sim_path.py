"""Which path a simulation takes (numpy or the compiled kernel), the compile notice, and the
timing that leaves compilation out. docs/interface.md section 4."""

from __future__ import annotations

import importlib.util
import io
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from encapverify.cli import main
from encapverify.params import loads
from encapverify.sim import engine, simulate
from encapverify.sim import kernel as K
from encapverify.sim.setup import build

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
REF_PATH = EXAMPLES / "reference.toml"
REF = REF_PATH.read_text()


@pytest.fixture
def cold(monkeypatch: pytest.MonkeyPatch) -> None:
    """The compiled kernel not compiled on this machine, and no numpy work done yet."""
    monkeypatch.setattr(K, "ready", lambda *a, **k: False)
    monkeypatch.setattr(engine, "_numpy_work", 0)


@pytest.fixture
def warm(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(K, "ready", lambda *a, **k: True)
    monkeypatch.setattr(engine, "_numpy_work", 0)


def run(*args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = main(list(args), out, err)
    return code, out.getvalue(), err.getvalue()


def test_auto_takes_numpy_for_small_jobs_while_the_kernel_is_not_compiled(cold: None) -> None:
    su = build(loads(REF, "ref.toml"))
    up_to = engine.NUMPY_UP_TO
    assert up_to == 50_000
    assert engine.choose_kernel(su, None, 2 * 500 * 10, [2]) == "numpy"
    assert engine.choose_kernel(su, None, up_to, [2]) == "numpy"
    assert engine.choose_kernel(su, None, up_to + 1, [2]) == "numba"
    # explicit choices win, from the call or from the file
    assert engine.choose_kernel(su, "numba", 10, [1]) == "numba"
    assert engine.choose_kernel(su, "numpy", 10**9, [128]) == "numpy"
    assert engine.choose_kernel(build(loads(REF + '\n[controller]\nkernel = "numba"\n', "k.toml")), None, 10, [1]) == "numba"
    assert engine.choose_kernel(build(loads(REF + '\n[controller]\nkernel = "numpy"\n', "k.toml")), None, 10**9, [1]) == "numpy"


def test_auto_takes_the_kernel_when_it_is_compiled(warm: None) -> None:
    su = build(loads(REF, "ref.toml"))
    assert engine.choose_kernel(su, None, 10, [1]) == "numba"
    assert engine.choose_kernel(su, "numpy", 10, [1]) == "numpy"


def test_numpy_runs_of_a_process_add_up_to_the_threshold(cold: None, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(engine, "NUMPY_UP_TO", 1000)
    p = loads(REF, "ref.toml")
    su = build(p)
    first = simulate(p, episodes=2, steps=30, seed=1)
    assert first.kernel == "numpy" and engine._numpy_work == 2 * 30 * 10
    # explicit numpy runs do not count towards compiling
    simulate(p, episodes=2, steps=30, seed=1, kernel="numpy")
    assert engine._numpy_work == 600
    assert engine.choose_kernel(su, None, 400, [2]) == "numpy"
    assert engine.choose_kernel(su, None, 401, [2]) == "numba"


def test_a_small_cold_run_equals_the_compiled_kernel(cold: None) -> None:
    for controller, episodes, steps in (("", [0, 3], 100), ('\n[controller]\npreset = "corrected"\n', [3], 40)):
        p = loads(REF + controller, "ref.toml")
        auto = simulate(p, episodes=episodes, steps=steps, seed=2, trace=True)
        compiled = simulate(p, episodes=episodes, steps=steps, seed=2, trace=True, kernel="numba")
        assert (auto.kernel, compiled.kernel) == ("numpy", "numba")
        assert auto.summary()["kernel"] == "numpy" and auto.compile_seconds == 0.0
        assert [e.to_json() for e in auto.episodes] == [e.to_json() for e in compiled.episodes]
        assert auto.trace is not None and compiled.trace is not None
        assert np.array_equal(auto.trace.positions, compiled.trace.positions)
        assert np.array_equal(auto.trace.headings, compiled.trace.headings)


def test_the_cli_says_on_stderr_when_it_compiles(cold: None) -> None:
    code, out, err = run("simulate", str(REF_PATH), "--episodes", "1", "--steps", "5", "--kernel", "numba", "--format", "json")
    assert code == 0
    assert err.splitlines() == [engine.COMPILE_MESSAGE]
    assert json.loads(out)["summary"]["kernel"] == "numba"
    # a small run under auto takes numpy and compiles nothing
    code, out, err = run("simulate", str(REF_PATH), "--episodes", "2", "--steps", "60")
    assert code == 0 and err == "" and "kernel numpy" in out


def test_the_cli_is_quiet_when_the_kernel_is_cached(warm: None) -> None:
    code, out, err = run("simulate", str(REF_PATH), "--episodes", "1", "--steps", "5", "--format", "json")
    assert code == 0 and err == ""
    s = json.loads(out)["summary"]
    assert s["kernel"] == "numba" and s["compile_seconds"] >= 0.0


def test_compile_time_is_left_out_of_the_rate(monkeypatch: pytest.MonkeyPatch) -> None:
    import time

    clock = {"offset": 0.0}
    real_prepare, real_clock = K.prepare, time.perf_counter

    def slow_prepare(*a: Any, **k: Any) -> None:
        real_prepare(*a, **k)
        clock["offset"] += 1000.0   # as if compiling took 1000 s

    monkeypatch.setattr(K, "prepare", slow_prepare)
    monkeypatch.setattr(engine.time, "perf_counter", lambda: real_clock() + clock["offset"])
    r = simulate(loads(REF, "ref.toml"), episodes=2, steps=50, seed=1, kernel="numba")
    s = r.summary()
    assert s["compile_seconds"] >= 1000.0 and s["seconds"] < 1000.0
    robot_steps = sum(e.steps_run for e in r.episodes) * r.n
    assert s["robot_steps_per_second"] == robot_steps / s["seconds"]


def test_kernel_help_states_the_threshold(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run("simulate", "--help")
    assert code == 0
    text = " ".join((out + capsys.readouterr().out).split())
    assert f"numpy up to {engine.NUMPY_UP_TO} robot-steps" in text


def test_has_code_reads_memory_and_the_disk_cache(tmp_path: Path) -> None:
    src = tmp_path / "tiny_kernel.py"
    src.write_text("import numba\n\n\n@numba.njit(cache=True)\ndef twice(x):\n    return 2.0 * x\n")

    def fresh(name: str) -> Any:
        spec = importlib.util.spec_from_file_location(name, src)
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
        return mod.twice

    try:
        f = fresh("tiny_kernel_a")
        assert not K._has_code(f, (1.0,))
        assert f(1.5) == 3.0
        assert K._has_code(f, (1.0,))        # compiled in this process
        assert not K._has_code(f, (1,))      # another specialisation
        g = fresh("tiny_kernel_b")           # a new dispatcher: only the disk cache knows
        assert not g.overloads and K._has_code(g, (1.0,))
    finally:
        sys.modules.pop("tiny_kernel_a", None)
        sys.modules.pop("tiny_kernel_b", None)


def test_a_missing_cache_is_seen_without_numba(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import hashlib

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert not engine._kernel_cache_exists()
    here = Path(engine.NP.__file__).resolve().parent
    sub = tmp_path / f"sim_{hashlib.sha1(str(here).encode()).hexdigest()}"
    sub.mkdir()
    (sub / "kernel.observe_all-1480.py311.nbi").write_bytes(b"")
    assert engine._kernel_cache_exists()
    # with no cache and the kernel not imported, auto decides on numpy without asking numba
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "empty"))
    monkeypatch.delitem(sys.modules, "encapverify.sim.kernel")
    monkeypatch.setattr(engine, "_numpy_work", 0)

    def no_numba(*_: Any, **__: Any) -> bool:
        raise AssertionError("numba was asked")

    monkeypatch.setattr(K, "ready", no_numba)
    su = build(loads(REF, "ref.toml"))
    assert engine.choose_kernel(su, None, 10_000, [2]) == "numpy"
    assert "encapverify.sim.kernel" not in sys.modules


def test_commands_other_than_simulate_are_told_before_a_compile(monkeypatch) -> None:
    """A falsification shard, a replay or an experiment's point that compiles says so once."""
    import io

    from encapverify.commands import _args
    from encapverify.params import load
    from encapverify.sim import engine, kernel
    from encapverify.sim.setup import build
    from tests.conftest import EXAMPLES

    setup = build(load(EXAMPLES / "reference.toml"))
    err = io.StringIO()
    monkeypatch.setattr(engine, "COMPILE_LISTENERS", [])
    _args.tell_compiles(err)
    for cached, told in ((True, ""), (False, engine.COMPILE_MESSAGE + "\n")):
        monkeypatch.setattr(engine, "_kernel_seen", False)
        monkeypatch.setattr(kernel, "ready", lambda *a, cached=cached: cached)
        engine._tell_compile(setup, 2, False)
        engine._tell_compile(setup, 2, False)  # once per process
        assert err.getvalue() == told
