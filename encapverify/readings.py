"""Signal readings at one distance, for the checker's derived values (no arrays, no numpy).

The same formulas as :mod:`encapverify.signals` (tests check the results are identical); the
laws without a closed form fall back to it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from encapverify.params import SignalLaw


def point_law(law: SignalLaw, beta: float, d: Any, exp: Callable[[Any], Any] = math.exp) -> Any:
    """``B(d)`` of a built-in law by its formula, without the cutoff, or None for an
    ``expression`` law. ``d`` is a float, or an array with an array ``exp``: the one formula
    serves this module and :mod:`encapverify.signals`."""
    s = float(law.strength)
    if law.law == "inverse_square":
        return s * (1.0 / (d * d) - 1.0 / (beta * beta))
    if law.law == "linear":
        return s * (1.0 - d / beta)
    if law.law == "exponential":
        sc = float(law.scale or 1)
        return s * (exp(-d / sc) - math.exp(-beta / sc))
    return None


def reading(law: SignalLaw, beta: float, d: float) -> float:
    """:func:`encapverify.signals.B` at one distance: the same formulas on floats."""
    if not d < beta:
        return 0.0
    value = point_law(law, beta, d)
    if value is not None:
        return float(value)
    from encapverify import signals

    return float(signals.B(law, beta, d))


def line_reading(law: SignalLaw, beta: float, h: float) -> float:
    """:func:`encapverify.signals.line_source` at one distance (closed forms where there are)."""
    h = abs(h)
    if not h < beta:
        return 0.0
    if law.law not in ("inverse_square", "linear") or h == 0:
        from encapverify import signals

        return float(signals.line_source(law, beta, h))
    s = float(law.strength)
    t = math.sqrt(beta * beta - h * h)
    if law.law == "inverse_square":
        g = s * (math.atan(t / h) / h - t / (beta * beta))
    else:
        r = math.sqrt(h * h + t * t)
        g = s * (t - (t * r + h * h * math.asinh(t / h)) / (2.0 * beta))
    return g - -g  # G(t) - G(-t); G is odd
