"""What the T9 check (docs/theory.md T9) costs the falsifier's liveness monitor.

Evaluates the same liveness cases of ``examples/corrected.toml`` (the corrected preset, 2 episodes
of up to 3000 steps each, ending when the target is encapsulated; simulation seeds 1 to
``--cases``) with and without the T9 check, as a corrected campaign does
(``encapverify.falsifier.search.evaluate``), and prints the median seconds per case of each and
their ratio. A warm-up evaluation compiles or loads the kernel first. Run with
``python benchmarks/t9_check_cost.py [--cases K] [--kernel numba|numpy]``.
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
    base = P.load(FILE)
    cases = [Case(replace(base, simulation=replace(base.simulation, steps=3000, episodes=2, seed=s)), (), (), ())
             for s in range(1, args.cases + 1)]
    evaluate(cases[0], "liveness", args.kernel, theorem=True)   # warm-up: compile or load the kernel
    times: dict[bool, list[float]] = {False: [], True: []}
    checked = 0
    for case in cases:
        for theorem in (False, True):
            t0 = time.perf_counter()
            ev = evaluate(case, "liveness", args.kernel, theorem=theorem)
            times[theorem].append(time.perf_counter() - t0)
            if theorem:
                checked += sum(c.t9_t10 for c in ev.checks)
                assert ev.finding is None or not ev.finding.what.startswith("T9"), ev.finding
    plain, with_t9 = statistics.median(times[False]), statistics.median(times[True])
    print(f"{'cases':>5} {'T9 episodes':>11} {'without s':>9} {'with s':>7} {'ratio':>6}")
    print(f"{len(cases):>5} {checked:>11} {plain:>9.3f} {with_t9:>7.3f} {with_t9 / plain:>6.2f}")


if __name__ == "__main__":
    main()
