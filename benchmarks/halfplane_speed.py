"""Speed of the half-plane premise (docs/theory.md T7): one exact branch and bound per design.

Prints, for designs around ``examples/corrected.toml`` (``r_r = 0.5``, ``r_r^safe = 1.3``,
``d_max = 0.07``) and several swarm sizes, the verdict, the boxes and sensor-box comparisons the
search used, and the median seconds over ``--repeat`` fresh runs (the decision's cache cleared).
Run with ``python benchmarks/halfplane_speed.py [--repeat K]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from fractions import Fraction

from encapverify import halfplane as H

DESIGNS = ((8, "1.38"), (7, "1.03"), (7, "1.05"), (10, "1.0"), (8, "1.7"))
SWARMS = (10, 24, 40, 63)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    print(f"{'p':>3} {'beta_r':>6} {'n':>3} {'verdict':>8} {'boxes':>7} {'work':>8} {'median s':>9} {'spread s':>9}")
    for p, beta in DESIGNS:
        for n in SWARMS:
            dsg = H.design(Fraction(1, 2), Fraction(13, 10), Fraction(beta), Fraction(7, 100), p, n)
            times = []
            for _ in range(args.repeat):
                problem = H.Problem(dsg)
                t0 = time.perf_counter()
                res = problem.decide()
                times.append(time.perf_counter() - t0)
            print(f"{p:>3} {beta:>6} {n:>3} {res.verdict!s:>8} {res.boxes:>7} {problem.work:>8} "
                  f"{statistics.median(times):>9.3f} {max(times) - min(times):>9.3f}")


if __name__ == "__main__":
    main()
