"""Wall-clock time of `encapverify report FILE -o OUT` without simulation (target: at most 3 s).

Each run is a fresh interpreter, as a user's command is: imports, checks, sympy closed forms,
design plots, Typst. Usage: python benchmarks/report_speed.py [FILE] [RUNS]
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    path = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "examples" / "reference.toml")
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    with tempfile.TemporaryDirectory() as tmp:
        for suffix in (".pdf", ".md"):
            times, cpu = [], []
            for _ in range(runs):
                out = Path(tmp) / f"r{suffix}"
                before = resource.getrusage(resource.RUSAGE_CHILDREN)
                t0 = time.perf_counter()
                subprocess.run([sys.executable, "-m", "encapverify", "report", path, "-o", str(out)],
                               check=True, env=env, stdout=subprocess.DEVNULL)
                times.append(time.perf_counter() - t0)
                after = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu.append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
            print(f"report {suffix}: wall median {statistics.median(times):.2f} s (min {min(times):.2f}, "
                  f"max {max(times):.2f}), CPU median {statistics.median(cpu):.2f} s, over {runs} runs "
                  f"(load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
