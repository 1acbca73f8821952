"""Simulator throughput in robot-steps per second, and the growth of per-step cost with n.

    python benchmarks/sim_throughput.py [--quick]

1. the paper's data point (Sec. VI): reference.toml, 100 episodes x 3000 steps x 10 robots
   (every step simulated: ``run_after_success = true``), and the same run ending each
   episode at encapsulation as ``encapverify simulate`` does;
2. the scalability demo: 25 targets and 200 robots;
3. 1,000 and 10,000 robots at the reference density (one episode, cell grid), with the
   fitted exponent of per-step cost against n.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from encapverify.params import loads  # noqa: E402
from encapverify.sim import simulate  # noqa: E402

REF = (ROOT / "examples" / "reference.toml").read_text()


def arena(n: int, side: float, targets: list[tuple[float, float]], required: int = 6) -> str:
    text = REF.replace("count = 10", f"count = {n}").replace("width = 20.0", f"width = {side}").replace("height = 20.0", f"height = {side}")
    text = text.replace("required = 6 ", f"required = {required} ")
    head, _, _ = text.partition("[[targets]]")
    rest = text.split("[[targets]]", 1)[1]
    tail = rest[rest.index("[noise]"):]
    tables = "".join(f'[[targets]]\nname = "t{i + 1}"\ncenter = [{x}, {y}]\n\n' for i, (x, y) in enumerate(targets))
    return head + tables + tail


def run(label: str, text: str, episodes: int, steps: int, controller: str = "") -> tuple[float, float]:
    p = loads(text + ("\n[controller]\n" + controller + "\n" if controller else ""), f"{label}.toml")
    simulate(p, episodes=min(episodes, 2), steps=5, seed=1, kernel="numba")  # compile / load the cache
    t0 = time.perf_counter()
    r = simulate(p, episodes=episodes, steps=steps, seed=1, kernel="numba")
    dt = time.perf_counter() - t0
    robot_steps = sum(e.steps_run for e in r.episodes) * r.n
    s = r.summary()
    print(f"{label:<38} {episodes:>4} x {steps:>5} x {r.n:>6}  {dt:8.2f} s  {robot_steps / dt:12.3e} robot-steps/s"
          f"  success {100 * s['success_rate']:5.1f} %  collisions {sum(s['collisions'].values())}")
    return dt, robot_steps / dt


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer steps (a smoke run, not the reported figures)")
    args = ap.parse_args()
    q = args.quick
    print(f"{'case':<38} {'eps':>4}   {'steps':>5}   {'robots':>6}  {'time':>10}  {'rate':>26}")
    run("paper data point, all 3000 steps", REF, 100, 300 if q else 3000, "run_after_success = true")
    run("paper data point, ending at success", REF, 100, 300 if q else 3000)
    lattice = [(10.0 + 17.5 * i, 10.0 + 17.5 * j) for i in range(5) for j in range(5)]
    run("25 targets, 200 robots", arena(200, 90.0, lattice, 6), 4, 300 if q else 3000, "run_after_success = true")
    per_step = {}
    for n in (1000, 10000):
        side = round(math.sqrt(40.0 * n), 1)
        s1, s2 = (20, 60) if q else (100, 400)
        text = arena(n, side, [(side / 2, side / 2)], 6)
        t1, _ = run(f"{n} robots, side {side}", text, 1, s1, "run_after_success = true")
        t2, _ = run(f"{n} robots, side {side}", text, 1, s2, "run_after_success = true")
        per_step[n] = (t2 - t1) / (s2 - s1)   # placement and set-up cancel out
    k = math.log(per_step[10000] / per_step[1000]) / math.log(10)
    print(f"per-step cost (difference of a {s2}- and a {s1}-step run): {1e3 * per_step[1000]:.3f} ms at n = 1000, "
          f"{1e3 * per_step[10000]:.3f} ms at n = 10000, i.e. {1e6 * per_step[1000] / 1000:.3f} and "
          f"{1e6 * per_step[10000] / 10000:.3f} us per robot-step; fitted growth exponent {k:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
