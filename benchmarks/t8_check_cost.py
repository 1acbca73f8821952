"""What the T8 check (docs/theory.md T8) costs the falsifier's deadlock monitor.

Evaluates the same deadlock cases of ``examples/corrected.toml`` (the corrected preset, 2
episodes of up to 1000 steps each, simulation seeds 1 to ``--cases``) with and without the T8
check, as a corrected campaign does (``encapverify.falsifier.search.evaluate``), and prints the
median seconds per case of each and their ratio. Two starts: random, and ten robots pressed into
a corner (two rows of five, ``r_e^safe (1 + 1e-6)`` from the walls and ``r_r^safe (1 + 1e-6)``
apart), where robots often stand still and the check examines more steps. A warm-up evaluation
compiles or loads the kernel first. Run with
``python benchmarks/t8_check_cost.py [--cases K] [--kernel numba|numpy]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace
from pathlib import Path

from encapverify import params as P
from encapverify.falsifier.search import evaluate
from encapverify.falsifier.strategies import Case

FILE = Path(__file__).resolve().parent.parent / "examples" / "corrected.toml"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=8)
    ap.add_argument("--kernel", default=None, help="simulator path (default: the simulator's choice)")
    args = ap.parse_args()
    text = FILE.read_text()
    prm = P.load(FILE)
    g, w = float(prm.robot.r_safe) * (1 + 1e-6), float(prm.environment.r_safe) * (1 + 1e-6)
    corner = [[w + g * i, w + g * j, 0.7 * (i + 5 * j) + 0.1] for j in range(2) for i in range(5)]
    starts = {"random": text, "corner": text.replace("[swarm]\n", f"[swarm]\ninitial = {corner}\n", 1)}
    print(f"{'start':<7} {'cases':>5} {'T8 episodes':>11} {'without s':>9} {'with s':>7} {'ratio':>6}")
    for name, body in starts.items():
        base = P.with_controller_preset(P.loads(body, str(FILE)), "corrected")
        cases = [Case(replace(base, simulation=replace(base.simulation, steps=1000, episodes=2, seed=s)), (), (), ())
                 for s in range(1, args.cases + 1)]
        evaluate(cases[0], "deadlock", args.kernel, theorem=True)   # warm-up: compile or load the kernel
        times: dict[bool, list[float]] = {False: [], True: []}
        checked = 0
        for case in cases:
            for hull in (False, True):
                t0 = time.perf_counter()
                ev = evaluate(case, "deadlock", args.kernel, theorem=hull)
                times[hull].append(time.perf_counter() - t0)
                if hull:
                    checked += sum(c.t8 for c in ev.checks)
                assert ev.finding is None, ev.finding
        plain, with_t8 = statistics.median(times[False]), statistics.median(times[True])
        print(f"{name:<7} {len(cases):>5} {checked:>11} {plain:>9.3f} {with_t8:>7.3f} {with_t8 / plain:>6.2f}")


if __name__ == "__main__":
    main()
