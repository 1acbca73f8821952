"""Speed of the gate: cold `encapverify check` beside `import sympy`, and files per second.

Prints its figures; run with `python benchmarks/check_speed.py [--files N] [--repeat K]`.

The package's modules are byte-compiled first (`compileall`), as `pip install` does, so that a
checkout measures what an installed copy runs. Each figure is the median of `--repeat` runs,
with the spread; a fixed pure-Python loop is timed before and after as a yardstick of how
fast the machine was at the time (shared machines vary by tens of per cent).
"""

from __future__ import annotations

import argparse
import compileall
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def wall(cmd: list[str], repeat: int, ok: tuple[int, ...] = (0, 1)) -> tuple[list[float], str]:
    times, out = [], ""
    for _ in range(repeat):
        t = time.perf_counter()
        r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        times.append(time.perf_counter() - t)
        if r.returncode not in ok:
            raise SystemExit(f"{' '.join(cmd)} exited {r.returncode}: {r.stderr[-500:]}")
        out = r.stdout
    return times, out


def yardstick() -> float:
    """Seconds for a fixed pure-Python loop (10 million additions), best of three."""
    code = "import time\nt = time.perf_counter()\nx = 0\nfor i in range(10_000_000):\n    x += i\nprint(time.perf_counter() - t)"
    return min(float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout) for _ in range(3))


def generate(n: int, where: Path, seed: int = 7) -> None:
    """``n`` variants of the reference file with random radii, steps and sensor counts."""
    rng = random.Random(seed)
    base = (ROOT / "examples" / "reference.toml").read_text()
    for i in range(n):
        text = (base.replace("d_max = 0.07", f"d_max = {rng.uniform(0.01, 0.5):.4f}")
                .replace("sensors = 8", f"sensors = {rng.randint(2, 32)}")
                .replace("beta = 1.38", f"beta = {rng.uniform(0.9, 1.9):.4f}")
                .replace("r_encap = 2.14", f"r_encap = {rng.uniform(2.0, 3.0):.4f}")
                .replace("required = 6", f"required = {rng.randint(1, 9)}"))
        (where / f"p{i:05d}.toml").write_text(text)


def spread(times: list[float]) -> str:
    return f"median {statistics.median(times) * 1000:.0f} ms (min {min(times) * 1000:.0f}, max {max(times) * 1000:.0f})"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--files", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    py = sys.executable
    compileall.compile_dir(str(ROOT / "encapverify"), quiet=1)
    print(f"machine: {os.cpu_count()} cores; a 10M-step Python loop takes {yardstick():.2f} s (before)")
    check, _ = wall([py, "-m", "encapverify", "check", "examples/reference.toml"], a.repeat)
    sympy, _ = wall([py, "-c", "import sympy"], a.repeat)
    bare, _ = wall([py, "-c", "pass"], a.repeat)
    print(f"cold `encapverify check examples/reference.toml`: {spread(check)} over {a.repeat} runs")
    print(f"`python -c 'import sympy'`:                      {spread(sympy)}")
    print(f"`python -c pass` (interpreter start):           {spread(bare)}")
    ratio = statistics.median(check) / statistics.median(sympy)
    print(f"check / import sympy: {ratio:.2f} ({'within' if ratio <= 1 else 'over'} the target of 1.0)")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        generate(a.files, d)
        times, out = wall([py, "-m", "encapverify", "check", str(d), "--format", "json"], a.repeat, ok=(0, 1, 3))
        files = json.loads(out)["files"]
        verdicts: dict[str, int] = {}
        for f in files:
            verdicts[f["verdict"]] = verdicts.get(f["verdict"], 0) + 1
        med = statistics.median(times)
        print(f"{len(files)} generated files in one invocation (--format json): {spread(times)}; "
              f"{len(files) / med:.0f} files/s at the median, {len(files) / min(times):.0f} at best "
              f"(target >= 1000); verdicts {verdicts}")
    print(f"machine: the same loop takes {yardstick():.2f} s (after)")


if __name__ == "__main__":
    main()
