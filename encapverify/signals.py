"""Numeric signal laws: point sources ``B_s``, the boundary line source ``L_e`` and inverses.

Floats for simulation only; the exact checker lives elsewhere. Paper Sec. II (Eq. 2),
Assumption 3, and docs/interface.md section 1 (the laws and the line-source reading).

Every transcendental function here is the C library's (through :mod:`math`), not numpy's
SIMD variant, so the numpy simulator path and the compiled kernel round identically.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import lru_cache
from typing import Any

import numpy as np

from encapverify import readings
from encapverify.params import SignalLaw

LAW_CODES = {"inverse_square": 0, "linear": 1, "exponential": 2, "expression": 3}
"""Integer code of each law, as the compiled simulator kernel sees it."""

QUAD_PANELS = 8
QUAD_NODES = 12


def _ufunc(f: Callable[[float], float]) -> Callable[[Any], np.ndarray]:
    def call(x: Any) -> np.ndarray:
        a = np.asarray(x, dtype=float)
        # ``f`` on each element as a Python float: faster than ``np.frompyfunc`` (no object array)
        return np.fromiter(map(f, a.ravel().tolist()), float, a.size).reshape(a.shape)

    return call


exp = _ufunc(math.exp)
log = _ufunc(math.log)
cos = _ufunc(math.cos)
sin = _ufunc(math.sin)
atan = _ufunc(math.atan)
acos = _ufunc(math.acos)
asinh = _ufunc(math.asinh)


def law_numbers(law: SignalLaw) -> tuple[int, float, float]:
    """``(code, strength, scale)`` of a law as floats (scale 1 when it has none)."""
    return LAW_CODES[law.law], float(law.strength), float(law.scale) if law.scale is not None else 1.0


@lru_cache(maxsize=64)
def _expression_fn(law: SignalLaw) -> Callable[..., Any]:
    from encapverify import expression

    return expression.compile_numpy(law.expression)


def _raw(law: SignalLaw, beta: float, d: np.ndarray) -> np.ndarray:
    """``B(d)`` by the law's formula, without the cutoff."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        value = readings.point_law(law, beta, d, exp)
        if value is not None:
            return value
        out = _expression_fn(law)(d, beta, float(law.strength))
        return np.broadcast_to(np.asarray(out, dtype=float), d.shape).copy()


def B(law: SignalLaw, beta: float, d: Any) -> np.ndarray:
    """Signal strength at distance ``d`` from a point source; 0 for ``d >= beta``. Sec. II, Eq. 2."""
    d = np.asarray(d, dtype=float)
    beta = float(beta)
    inside = d < beta
    out = np.zeros(d.shape)
    if np.any(inside):
        out[inside] = _raw(law, beta, d[inside])
    return out


def B_inverse(law: SignalLaw, beta: float, z: Any) -> np.ndarray:
    """Distance at which a point source reads ``z`` (``z <= 0`` gives ``beta``). Assumption 3."""
    z = np.asarray(z, dtype=float)
    beta = float(beta)
    out = np.full(z.shape, beta)
    pos = z > 0
    if not np.any(pos):
        return out
    zp = z[pos]
    s = float(law.strength)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if law.law == "inverse_square":
            d = 1.0 / np.sqrt(zp / s + 1.0 / (beta * beta))
        elif law.law == "linear":
            d = beta * (1.0 - zp / s)
        elif law.law == "exponential":
            sc = float(law.scale or 1)
            d = -sc * log(np.maximum(zp / s + math.exp(-beta / sc), 5e-324))
        else:
            d = _bisect_decreasing(lambda x: B(law, beta, x), zp, 0.0, beta)
    out[pos] = np.clip(d, 0.0, beta)
    return out


def _bisect_decreasing(f: Callable[[np.ndarray], np.ndarray], z: np.ndarray, lo: float, hi: float, iters: int = 80) -> np.ndarray:
    """Largest ``x`` in ``[lo, hi]`` with ``f(x) >= z`` for a decreasing ``f``, vectorised."""
    a = np.full(z.shape, lo)
    b = np.full(z.shape, hi)
    for _ in range(iters):
        m = 0.5 * (a + b)
        above = f(m) >= z
        a = np.where(above, m, a)
        b = np.where(above, b, m)
    return 0.5 * (a + b)


# ------------------------------------------------------------------------------------
# Line source


def _gauss_legendre() -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(QUAD_NODES)
    return x, w


_GL_X, _GL_W = _gauss_legendre()


def quadrature_rule() -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre nodes on ``[0, 1]`` and their weights (panels x nodes, flat)."""
    k = np.arange(QUAD_PANELS)[:, None]
    x = (k + 0.5 * (_GL_X[None, :] + 1.0)) / QUAD_PANELS
    w = np.broadcast_to(0.5 * _GL_W[None, :] / QUAD_PANELS, x.shape)
    return x.ravel().copy(), w.ravel().copy()


_QX, _QW = quadrature_rule()


def _antiderivative(law: SignalLaw, beta: float, h: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``G(t) = integral_0^t B(sqrt(h^2 + u^2)) du`` in closed form (inverse square, linear)."""
    s = float(law.strength)
    with np.errstate(divide="ignore", invalid="ignore"):
        if law.law == "inverse_square":
            return s * (atan(t / h) / h - t / (beta * beta))
        r = np.sqrt(h * h + t * t)
        tail = np.where(h > 0, h * h * asinh(t / np.where(h > 0, h, 1.0)), 0.0)
        return s * (t - (t * r + tail) / (2.0 * beta))


def segment_integral(law: SignalLaw, beta: float, h: Any, t0: Any, t1: Any) -> np.ndarray:
    """Integral of ``B(sqrt(h^2 + t^2))`` over ``t0 <= t <= t1`` (already within ``beta``). Eq. 2."""
    h, t0, t1 = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (h, t0, t1)))
    beta = float(beta)
    if law.law in ("inverse_square", "linear"):
        return _antiderivative(law, beta, h, t1) - _antiderivative(law, beta, h, t0)
    # t = h sinh(u): the integrand B(h cosh u) h cosh u is smooth in u.
    hh = np.maximum(h, 1e-12 * beta)
    u0 = asinh(t0 / hh)
    u1 = asinh(t1 / hh)
    span = u1 - u0
    out = np.zeros(h.shape)
    for xq, wq in zip(_QX, _QW, strict=True):
        u = u0 + xq * span
        rho = hh * (0.5 * (exp(u) + exp(-u)))
        out = out + wq * (B(law, beta, rho) * rho)
    return out * span


def line_source(law: SignalLaw, beta: float, h: Any) -> np.ndarray:
    """``L_e(h)``: a straight edge's reading at perpendicular distance ``h``. docs/interface.md section 1."""
    h = np.abs(np.asarray(h, dtype=float))
    beta = float(beta)
    inside = h < beta
    out = np.zeros(h.shape)
    if np.any(inside):
        hi = h[inside]
        T = np.sqrt(beta * beta - hi * hi)
        out[inside] = segment_integral(law, beta, hi, -T, T)
    return out


def line_source_inverse(law: SignalLaw, beta: float, z: Any) -> np.ndarray:
    """Perpendicular distance at which one straight edge reads ``z`` (``z <= 0`` gives ``beta``)."""
    z = np.asarray(z, dtype=float)
    beta = float(beta)
    out = np.full(z.shape, beta)
    pos = z > 0
    if np.any(pos):
        out[pos] = _bisect_decreasing(lambda x: line_source(law, beta, x), z[pos], 0.0, beta)
    return out


def polygon_reading(law: SignalLaw, beta: float, points: Any, vertices: Any) -> np.ndarray:
    """Boundary reading at ``points`` (..., 2) from a polygon's edges, each clipped to ``beta``. Eq. 2."""
    P = np.asarray(points, dtype=float)
    V = np.asarray(vertices, dtype=float)
    out = np.zeros(P.shape[:-1])
    beta = float(beta)
    for a, b in zip(V, np.roll(V, -1, axis=0), strict=True):
        out = out + _edge_reading(law, beta, P, a, b)
    return out


def _edge_reading(law: SignalLaw, beta: float, P: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ex, ey = b[0] - a[0], b[1] - a[1]
    ln = math.sqrt(ex * ex + ey * ey)
    ux, uy = ex / ln, ey / ln
    ax = a[0] - P[..., 0]
    ay = a[1] - P[..., 1]
    ta = ax * ux + ay * uy
    tb = ta + ln
    h = np.abs(ax * uy - ay * ux)
    out = np.zeros(P.shape[:-1])
    near = h < beta
    if not np.any(near):
        return out
    T = np.sqrt(beta * beta - h[near] * h[near])
    lo = np.maximum(ta[near], -T)
    hi = np.minimum(tb[near], T)
    ok = lo < hi
    val = np.zeros(lo.shape)
    if np.any(ok):
        val[ok] = segment_integral(law, beta, h[near][ok], lo[ok], hi[ok])
    out[near] = val
    return out


def disk_reading(law: SignalLaw, beta: float, radius: float, points: Any) -> np.ndarray:
    """Boundary reading at ``points`` (..., 2) from a circle of ``radius`` about (0, 0). Eq. 2.

    The arc within ``beta`` is integrated by composite Gauss-Legendre: near the sensor in the
    variable ``u`` with ``2 sqrt(R rho) sin(phi/2) = h sinh(u)``, beyond ``phi = pi/2`` in ``phi``.
    """
    P = np.asarray(points, dtype=float)
    R = float(radius)
    beta = float(beta)
    rho = np.sqrt(P[..., 0] * P[..., 0] + P[..., 1] * P[..., 1])
    h = np.abs(R - rho)
    out = np.zeros(P.shape[:-1])
    near = h < beta
    if not np.any(near):
        return out
    out[near] = _arc_integral(law, beta, R, rho[near], h[near])
    return out


def _arc_integral(law: SignalLaw, beta: float, R: float, rho: np.ndarray, h: np.ndarray) -> np.ndarray:
    rho = np.maximum(rho, 1e-9 * R)
    hh = np.maximum(h, 1e-12 * beta)
    four = 4.0 * R * rho
    sm = np.minimum(np.sqrt((beta * beta - h * h) / four), 1.0)   # sin(phi_max / 2)
    half_pi_s = math.sqrt(0.5)                                    # sin(pi/4)
    s1 = np.minimum(sm, half_pi_s)
    root = np.sqrt(four)
    # piece 1: phi in [0, min(phi_max, pi/2)], variable u
    u1 = asinh(root * s1 / hh)
    total = np.zeros(h.shape)
    for xq, wq in zip(_QX, _QW, strict=True):
        u = xq * u1
        eu = exp(u)
        sh = 0.5 * (eu - 1.0 / eu)
        ch = 0.5 * (eu + 1.0 / eu)
        dist = hh * ch
        sn = hh * sh / root                      # sin(phi/2)
        cs = np.sqrt(np.maximum(1.0 - sn * sn, 0.0))
        jac = 2.0 * hh * ch / (root * cs)        # dphi/du
        total = total + wq * (B(law, beta, dist) * jac)
    total = total * u1
    # piece 2: phi in [pi/2, phi_max] when the arc reaches that far
    far = sm > half_pi_s
    if np.any(far):
        phim = 2.0 * _asin(sm[far])
        span = phim - 0.5 * math.pi
        acc = np.zeros(span.shape)
        for xq, wq in zip(_QX, _QW, strict=True):
            phi = 0.5 * math.pi + xq * span
            sn = sin(0.5 * phi)
            dist = np.sqrt(h[far] * h[far] + four[far] * sn * sn)
            acc = acc + wq * B(law, beta, dist)
        total[far] = total[far] + acc * span
    return 2.0 * R * total


_asin = _ufunc(math.asin)


def safe_threshold(law: SignalLaw, beta: float, r_safe: float, r_r: float, d_max: float, half_gap: float, line: bool = False) -> float:
    """``I_s^safe = B_s(d_max + sqrt(r_s^2 + r_r^2 - 2 r_r r_s cos a))`` (``L_e`` for the boundary). Eq. 10."""
    arg = d_max + math.sqrt(r_safe * r_safe + r_r * r_r - 2.0 * r_r * r_safe * math.cos(half_gap))
    f = line_source if line else B
    return float(f(law, beta, np.array([arg]))[0])
