"""The first `simulate` on a machine: cold and warm times, and where compiling pays off.

    python benchmarks/cold_start.py [--quick] [--no-compile]

For each controller preset (paper, corrected), each in a fresh numba cache (``NUMBA_CACHE_DIR``
set to an empty directory, as on a machine that never ran the kernel):

1. ``encapverify simulate examples/reference.toml --episodes 2 --steps 500`` cold, with the
   default ``--kernel auto`` (the numpy path, since the kernel is not compiled);
2. the same with ``--kernel numba`` (compiling the kernel; skipped with ``--no-compile``);
3. the same again, warm (the kernel loads from the cache), with ``--kernel numba`` and ``auto``;
4. throughput of both paths in robot-steps/s over the stepping alone (every step simulated,
   ``run_after_success = true``) for 2 and 32 episodes of 10 robots, and the work above which
   compiling pays off, ``compile / (1/numpy - 1/kernel)``.

Wall and CPU times are the whole process's (interpreter start and imports included). The load
average is printed beside them: on a shared machine a wall time can be several times the idle
one, the CPU time much less so.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REF = ROOT / "examples" / "reference.toml"

RATES = """
import json, sys
from encapverify.params import loads
from encapverify.sim import simulate
text = open(sys.argv[1]).read() + '\\n[controller]\\npreset = "' + sys.argv[2] + '"\\nrun_after_success = true\\n'
p = loads(text, "reference.toml")
out = {}
for kernel in ("numba", "numpy"):
    for episodes in (2, 32):
        steps = int(sys.argv[3]) if kernel == "numpy" else 300
        r = simulate(p, episodes=episodes, steps=steps, seed=1, kernel=kernel)
        out[kernel + "/" + str(episodes)] = r.summary()["robot_steps_per_second"]
print(json.dumps(out))
"""


def load() -> str:
    try:
        return f"load {os.getloadavg()[0]:.1f}"
    except OSError:
        return "load ?"


def cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def simulate(cache: str, controller: str, kernel: str) -> tuple[float, float, dict, list[str]]:
    """Wall and CPU seconds of one ``encapverify simulate`` process, its JSON summary and stderr."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "encapverify", "simulate", str(REF), "--episodes", "2", "--steps", "500",
           "--controller", controller, "--kernel", kernel, "--format", "json"]
    c, t = cpu(), time.perf_counter()
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    dt, dc = time.perf_counter() - t, cpu() - c
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} exited {r.returncode}: {r.stderr[-800:]}")
    return dt, dc, json.loads(r.stdout)["summary"], r.stderr.splitlines()


def show(label: str, dt: float, dc: float, s: dict, err: list[str]) -> None:
    rate = s["robot_steps_per_second"]
    said = "; stderr: " + " | ".join(err) if err else ""
    print(f"  {label:<22} {dt:7.2f} s wall {dc:7.2f} s CPU  path {s['kernel']:<5}  stepping {s['seconds']:6.2f} s  "
          f"compile/load {s['compile_seconds']:6.2f} s  {rate:9.0f} robot-steps/s  ({load()}){said}", flush=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer numpy steps in the throughput runs")
    ap.add_argument("--no-compile", action="store_true", help="skip compiling (the cold auto run only; minutes faster)")
    args = ap.parse_args()
    print(f"reference.toml, 2 episodes x 500 steps, 10 robots; {os.cpu_count()} cores, {load()}")
    for controller in ("paper", "corrected"):
        print(f"--controller {controller}")
        with tempfile.TemporaryDirectory(prefix="numba-cold-") as cache:
            show("cold, --kernel auto", *simulate(cache, controller, "auto"))
            if args.no_compile:
                continue
            dt, dc, s, err = simulate(cache, controller, "numba")
            show("cold, --kernel numba", dt, dc, s, err)
            compile_s = s["compile_seconds"]
            show("warm, --kernel numba", *simulate(cache, controller, "numba"))
            show("warm, --kernel auto", *simulate(cache, controller, "auto"))
            env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT))
            steps = "40" if args.quick else "150"
            r = subprocess.run([sys.executable, "-c", RATES, str(REF), controller, steps], cwd=ROOT, env=env,
                               capture_output=True, text=True, check=True)
            rates = json.loads(r.stdout)
            for episodes in (2, 32):
                fast, slow = rates[f"numba/{episodes}"], rates[f"numpy/{episodes}"]
                pays = compile_s / (1 / slow - 1 / fast)
                print(f"  {episodes:>2} episodes: numpy {slow:9.0f}, kernel {fast:9.0f} robot-steps/s; "
                      f"compiling ({compile_s:.0f} s) pays off above {pays:10.0f} robot-steps  ({load()})", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
