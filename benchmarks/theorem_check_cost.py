"""What the theorem checks cost the falsifier's monitors: T8, T13 and T14 for deadlock, T9 to T12 and T15 for
liveness (docs/theory.md).

Evaluates the same cases of ``examples/corrected.toml`` (the corrected preset, 2 episodes each,
simulation seeds 1 to ``--cases``) with and without the theorem check, as a corrected campaign does
(``encapverify.falsifier.search.evaluate``), and prints the median seconds per case of each and
their ratio. Deadlock cases run up to 1000 steps from two starts: random, and ten robots pressed into
a corner (two rows of five, ``r_e^safe (1 + 1e-6)`` from the walls and ``r_r^safe (1 + 1e-6)``
apart), where robots often stand still and the T8, T13 and T14 check examines more steps. Liveness cases run up to
3000 steps from random starts and end when the target is encapsulated. A warm-up evaluation compiles
or loads the kernel first. Run with
``python benchmarks/theorem_check_cost.py [--cases K] [--kernel numba|numpy]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace
from pathlib import Path

from encapverify import params as P
from encapverify.falsifier.search import by_theorem, evaluate
from encapverify.falsifier.strategies import Case

FILE = Path(__file__).resolve().parent.parent / "examples" / "corrected.toml"


def _cost(cases: list[Case], lemma: str, kernel: str | None) -> tuple[int, float, float]:
    """Episodes checked against the lemma's theorems, and median seconds per case without and with the check."""
    evaluate(cases[0], lemma, kernel, theorem=True)   # warm-up: compile or load the kernel
    times: dict[bool, list[float]] = {False: [], True: []}
    checked = 0
    for case in cases:
        for theorem in (False, True):
            t0 = time.perf_counter()
            ev = evaluate(case, lemma, kernel, theorem=theorem)
            times[theorem].append(time.perf_counter() - t0)
            if theorem:
                checked += sum(c.t8 or c.t9_t10 for c in ev.checks)
            # no deadlock at all (as the T8 runs were measured); no T9 to T12 or T15 violation (a missed target may happen)
            assert (ev.finding is None) if lemma == "deadlock" else not by_theorem(ev.finding), ev.finding
    return checked, statistics.median(times[False]), statistics.median(times[True])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=8)
    ap.add_argument("--kernel", default=None, help="simulator path (default: the simulator's choice)")
    args = ap.parse_args()
    text = FILE.read_text()
    prm = P.load(FILE)
    g, w = float(prm.robot.r_safe) * (1 + 1e-6), float(prm.environment.r_safe) * (1 + 1e-6)
    corner = [[w + g * i, w + g * j, 0.7 * (i + 5 * j) + 0.1] for j in range(2) for i in range(5)]
    runs = [("T8,T13,T14", "deadlock", "random", text, 1000),
            ("T8,T13,T14", "deadlock", "corner", text.replace("[swarm]\n", f"[swarm]\ninitial = {corner}\n", 1), 1000),
            ("T9-T12,T15", "liveness", "random", text, 3000)]
    print(f"{'check':<10} {'start':<7} {'cases':>5} {'episodes':>8} {'without s':>9} {'with s':>7} {'ratio':>6}")
    for check, lemma, start, body, steps in runs:
        base = P.with_controller_preset(P.loads(body, str(FILE)), "corrected")
        cases = [Case(replace(base, simulation=replace(base.simulation, steps=steps, episodes=2, seed=s)), (), (), ())
                 for s in range(1, args.cases + 1)]
        checked, plain, with_check = _cost(cases, lemma, args.kernel)
        print(f"{check:<10} {start:<7} {len(cases):>5} {checked:>8} {plain:>9.3f} {with_check:>7.3f} {with_check / plain:>6.2f}")


if __name__ == "__main__":
    main()
