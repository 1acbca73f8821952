"""``encapverify simulate FILE``: run Algorithm 1 and report success, times, paths, collisions.

docs/interface.md section 4. Exit 0 on a completed simulation, 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
from typing import Any, TextIO

from encapverify.commands import _args
from encapverify.errors import UsageError

PROGRESS_ABOVE = 2_000_000
"""Robot-steps above which a progress bar is shown (when stderr is a terminal)."""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help="parameter file (TOML)")
    p.add_argument("--episodes", type=_args.count, metavar="N", help="number of episodes (default: simulation.episodes)")
    p.add_argument("--first", type=_args.seed, default=0, metavar="K", help="index of the first episode (default: 0); episode K is the same in any run")
    p.add_argument("--steps", type=_args.count, metavar="T", help="time steps per episode (default: simulation.steps)")
    p.add_argument("--seed", type=_args.seed, metavar="S", help="seed of the run (default: simulation.seed)")
    p.add_argument("--trace", metavar="OUT.npz", help="write positions, headings, target centres and encapsulation steps")
    p.add_argument("--animate", metavar="OUT.gif", help="write an animation of the first episode")
    p.add_argument("--format", choices=("text", "json"), default="text", help="output format (default: text)")
    p.add_argument("--kernel", choices=("auto", "numba", "numpy"), default=None,
                   help="implementation: compiled (numba) or numpy; both give identical results. auto takes numba when it is "
                        "compiled on this machine, else numpy up to 50000 robot-steps (episodes x steps x robots) and numba, "
                        "compiling it once, above (default: controller.kernel, else auto)")
    _args.add_controller(p)
    _args.add_cluster(p, "the episodes")


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    import numpy as np

    from encapverify.outputs import atomic_path, check_output
    from encapverify.params import load

    for opt, suffix, kind in (("trace", ".npz", "trace"), ("animate", ".gif", "animation")):
        val = getattr(args, opt)
        if val is not None:
            if not val.endswith(suffix):
                raise UsageError(f"--{opt} {val}: the file name must end in {suffix}")
            check_output(val, kind=kind, inputs=(args.file,), option=f"--{opt}")
    params = _args.controller_params(load(args.file), args, err)
    count = args.episodes or params.simulation.episodes
    steps = args.steps or params.simulation.steps
    want_trace = bool(args.trace or args.animate)
    from encapverify.sim.engine import check_size

    check_size(params.swarm.count, count, steps, trace=want_trace)
    episodes = list(range(args.first, args.first + count))
    seed = params.simulation.seed if args.seed is None else args.seed
    kernel = None if args.kernel in (None, "auto") else args.kernel
    if args.workers or args.scheduler:
        result = _run_dask(args, params, episodes, steps, seed, want_trace, kernel)
    else:
        result = _run_local(params, episodes, steps, seed, want_trace, kernel, err)
    if args.trace and result.trace is not None:
        with atomic_path(args.trace) as tmp:
            np.savez_compressed(tmp, **result.trace.arrays())
    if args.animate and result.trace is not None:
        _args.save_gif(params, result.trace, 0, args.animate)
    if args.format == "json":
        json.dump(result.to_json(), out, indent=1, allow_nan=False, default=_json_default)
        out.write("\n")
    else:
        out.write(render_text(result, params))
    return 0


def _json_default(o: Any) -> Any:
    import numpy as np

    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.floating):
        return float(o)
    raise TypeError(type(o).__name__)


def _run_local(params: Any, episodes: list[int], steps: int, seed: int, trace: bool, kernel: str | None, err: TextIO) -> Any:
    from encapverify.sim import engine

    total = len(episodes) * steps
    work = total * params.swarm.count
    if work >= PROGRESS_ABOVE and getattr(err, "isatty", lambda: False)():
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        with Progress(TextColumn("simulating"), BarColumn(), TextColumn("{task.completed}/{task.total} episode-steps"),
                      TimeRemainingColumn(), console=Console(file=err), transient=True,
                      redirect_stdout=False, redirect_stderr=False) as bar:
            task = bar.add_task("sim", total=total)

            def advance(n: int) -> None:
                bar.advance(task, n)

            return engine.simulate(params, episodes, steps, seed, trace=trace, kernel=kernel, progress=advance,
                                   notice=lambda msg: bar.console.print(msg, markup=False, highlight=False))
    return engine.simulate(params, episodes, steps, seed, trace=trace, kernel=kernel, notice=lambda msg: _say(err, msg))


def _say(err: TextIO, msg: str) -> None:
    """One line on stderr, at once (it comes before a long wait)."""
    err.write(msg + "\n")
    err.flush()


def _run_dask(args: argparse.Namespace, params: Any, episodes: list[int], steps: int, seed: int, trace: bool, kernel: str | None) -> Any:
    from encapverify.sim import engine

    with _args.dask_client(args) as client:
        return engine.simulate_dask(params, episodes, steps, seed, client=client, trace=trace, kernel=kernel)


def render_text(result: Any, params: Any) -> str:
    """The short text summary of a simulation run."""
    from encapverify.stats import rate_text

    s = result.summary()
    ok = sum(e.success for e in result.episodes)
    rate = s["robot_steps_per_second"]
    lines = [
        f"{result.name}: {s['episodes']} episodes x {s['steps']} steps, {s['robots']} robots, {len(result.targets)} target(s); "
        f"kernel {s['kernel']}, {s['seconds']:.2f} s" + (f" ({rate:.3g} robot-steps/s)" if rate else "")
        + (f" after {s['compile_seconds']:.2f} s compiling or loading the kernel" if s["compile_seconds"] >= 0.005 else ""),
        f"controller        {params.controller.describe()}",
        f"success rate      {rate_text(ok, s['episodes'])}: episodes that encapsulate every target",
    ]
    if s["median_time"] is not None:
        lines.append(f"time to encapsulate  median {s['median_time']:g}, mean {s['mean_time']:.1f} steps (successful episodes)")
    else:
        lines.append("time to encapsulate  none within the step limit")
    lines.append(f"path length       median {s['median_path_length']:.2f}, mean {s['mean_path_length']:.2f} (summed over robots)")
    c = s["collisions"]
    lines.append(f"collisions        robot {c['robot']}, target {c['target']}, boundary {c['boundary']} robot-steps below r_safe "
                 f"({s['episodes_with_collisions']} episodes)")
    mc = s["min_clearance"]
    rs = {"robot": float(params.robot.r_safe), "boundary": float(params.environment.r_safe),
          "target": min(float(t.r_safe) for t in params.targets)}
    parts = [f"{k} {_num(mc[k])} (r_safe {rs[k]:g})" for k in ("robot", "target", "boundary")]
    lines.append("min clearance     " + ", ".join(parts))
    lines.append(f"deadlock steps    {s['deadlock_steps']}")
    firsts = [e for e in result.episodes if e.first_violation is not None]
    if firsts:
        e = firsts[0]
        v = e.first_violation
        lines.append(f"first violation   episode {e.index}, step {v.step}: {v.kind} clearance {v.margin:+.4f} below r_safe, "
                     f"robots {list(v.robots())}" + (f", {v.other_name}" if v.kind != "robot" else ""))
    return "\n".join(lines) + "\n"


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.4f}"
