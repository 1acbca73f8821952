"""Intervals for rates measured by simulation: a success rate is reported with its run count
and its 95 % Wilson score interval, never alone."""

from __future__ import annotations

import math


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval for ``k`` successes in ``n`` trials (95 % by default)."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, mid - half), min(1.0, mid + half)


def rate_text(k: int, n: int) -> str:
    """``k/n`` as a percentage with its 95 % interval: ``97.0 % (97/100; 95 % interval 91.5-99.0 %)``."""
    lo, hi = wilson(k, n)
    pct = 100 * k / n if n else 0.0
    return f"{pct:.1f} % ({k}/{n}; 95 % interval {100 * lo:.1f}-{100 * hi:.1f} %)"
