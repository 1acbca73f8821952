"""Speed of the gate: cold `encapverify check` beside `import sympy`, and files per second.

Prints its figures; run with `python benchmarks/check_speed.py [--files N] [--repeat K]`.
"""

from __future__ import annotations

import argparse
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def wall(cmd: list[str], repeat: int) -> list[float]:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        times.append(time.perf_counter() - t)
        if r.returncode not in (0, 1):
            raise SystemExit(f"{' '.join(cmd)} exited {r.returncode}: {r.stderr[-500:]}")
    return times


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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--files", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    py = sys.executable
    check = wall([py, "-m", "encapverify", "check", "examples/reference.toml"], a.repeat)
    sympy = wall([py, "-c", "import sympy"], a.repeat)
    bare = wall([py, "-c", "pass"], a.repeat)
    print(f"cold `encapverify check examples/reference.toml`: median {statistics.median(check) * 1000:.0f} ms "
          f"(min {min(check) * 1000:.0f} ms) over {a.repeat} runs")
    print(f"`python -c 'import sympy'`:                      median {statistics.median(sympy) * 1000:.0f} ms "
          f"(min {min(sympy) * 1000:.0f} ms)")
    print(f"`python -c pass` (interpreter start):           median {statistics.median(bare) * 1000:.0f} ms")
    ratio = statistics.median(check) / statistics.median(sympy)
    print(f"check / import sympy: {ratio:.2f} ({'within' if ratio <= 1 else 'over'} the target of 1.0)")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        generate(a.files, d)
        t = time.perf_counter()
        r = subprocess.run([py, "-m", "encapverify", "check", str(d), "--format", "json"], cwd=ROOT, capture_output=True, text=True)
        dt = time.perf_counter() - t
        if r.returncode not in (0, 1, 3):
            raise SystemExit(r.stderr[-1000:])
        import json

        files = json.loads(r.stdout)["files"]
        verdicts: dict[str, int] = {}
        for f in files:
            verdicts[f["verdict"]] = verdicts.get(f["verdict"], 0) + 1
        print(f"{len(files)} generated files in one invocation: {dt:.2f} s wall, {len(files) / dt:.0f} files/s "
              f"(target >= 1000); verdicts {verdicts}")


if __name__ == "__main__":
    main()
