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


Z95 = 1.959963984540054


def median_interval(xs: list[float] | tuple[float, ...], z: float = Z95) -> tuple[float, float] | None:
    """A distribution-free 95 % interval for the median of the population ``xs`` is drawn from:
    the order statistics at ranks ``n/2 -+ z sqrt(n)/2`` (the normal approximation of the
    binomial(n, 1/2) rank of the median). ``None`` for fewer than 6 values, where no such interval
    reaches 95 %."""
    n = len(xs)
    if n < 6:
        return None
    s = sorted(xs)
    half = z * math.sqrt(n) / 2
    lo = max(0, math.floor(n / 2 - half))
    hi = min(n - 1, math.ceil(n / 2 + half) - 1)
    return s[lo], s[hi]


def order(a: tuple[float, float] | None, b: tuple[float, float] | None) -> str:
    """How two 95 % intervals compare: ``"below"`` (``a`` entirely below ``b``), ``"above"``, or
    ``"undecided"`` (they overlap, or one is missing). Two disjoint 95 % intervals separate the
    two quantities at well under 5 % error."""
    if a is None or b is None:
        return "undecided"
    if a[1] < b[0]:
        return "below"
    if a[0] > b[1]:
        return "above"
    return "undecided"


def compare_rate(k: int, n: int, paper_rate: float, paper_runs: int) -> str:
    """A measured rate ``k/n`` against a published rate from ``paper_runs`` runs: ``"agrees"`` when
    this run's 95 % interval lies inside the paper's, ``"differs"`` when the two intervals are
    disjoint, ``"undecided"`` otherwise (more runs would decide)."""
    ours = wilson(k, n)
    pk = round(paper_rate * paper_runs)
    theirs = wilson(pk, paper_runs)
    if ours[1] < theirs[0] or ours[0] > theirs[1]:
        return "differs"
    if theirs[0] <= ours[0] and ours[1] <= theirs[1]:
        return "agrees"
    return "undecided"
