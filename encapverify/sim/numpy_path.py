"""Algorithm 1 vectorised with numpy over episodes, robots and sensors. Algorithm 1, Eqs. 1-14.

The reference path: it runs every signal law (``expression`` included) and gives results
identical, bit for bit, to the compiled kernel in :mod:`encapverify.sim.kernel` for the
built-in laws. To that end it sums sources in index order and takes every transcendental
function from the C library (:mod:`encapverify.signals`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from encapverify import signals as S
from encapverify.params import SignalLaw
from encapverify.sim.setup import (
    BND_BISECT,
    BND_SHRINK,
    CERT_INTERIOR,
    CERT_LEVELS,
    COLLISION_TOLERANCE,
    FALLBACK_HEADINGS,
    TWO_PI,
    Setup,
    wrap,
)

INF = math.inf
HALF_PI = 0.5 * math.pi
CAP_SHRINK = 1e-9
BESIDE = 1e-9
"""Offset of the argmax candidates beside each sensor angle (``on_sensor = "both_sides"``): small
enough that its cosine rounds to 1, so a pair's bound there equals its limit at the sensor."""


@dataclass
class State:
    """The mutable state of a batch of episodes (arrays over episodes first)."""

    pos: np.ndarray        # (E, n, 2)
    gam: np.ndarray        # (E, n) heading, radians in [0, 2 pi)
    stopped: np.ndarray    # (E, n) bool: Assumption 2
    active: np.ndarray     # (E, m) bool: target still emitting
    last_d: np.ndarray     # (E, n) last step length (for hold = "repeat")
    enc_at: np.ndarray     # (E, m) int, -1 when not (yet) encapsulated
    done: np.ndarray       # (E,) bool
    end_step: np.ndarray   # (E,) int
    period: np.ndarray     # (E, n) int
    offset: np.ndarray     # (E, n) int
    path: np.ndarray       # (E,) summed step lengths
    deadlock: np.ndarray   # (E,) int
    coll: np.ndarray       # (E, 3) int robot-steps below r_safe: robot, target, boundary
    minclr: np.ndarray     # (E, 3) smallest raw clearance seen
    first: np.ndarray      # (E, 4) int: step, kind, robot, other (-1 when none)
    first_margin: np.ndarray  # (E,) margin of the first violation
    branch_count: np.ndarray  # (E, 5) int: avoidance, attraction, random walk, fallback, zero step


def new_state(setup: Setup, pos: np.ndarray, gam: np.ndarray, period: np.ndarray, offset: np.ndarray) -> State:
    E, n = gam.shape
    return State(
        pos=pos.astype(float).copy(), gam=gam.astype(float).copy(),
        stopped=np.zeros((E, n), dtype=bool), active=np.ones((E, setup.m), dtype=bool),
        last_d=np.zeros((E, n)), enc_at=np.full((E, setup.m), -1, dtype=np.int64),
        done=np.zeros(E, dtype=bool), end_step=np.full(E, -1, dtype=np.int64),
        period=period.astype(np.int64), offset=offset.astype(np.int64),
        path=np.zeros(E), deadlock=np.zeros(E, dtype=np.int64), coll=np.zeros((E, 3), dtype=np.int64),
        minclr=np.full((E, 3), INF), first=np.full((E, 4), -1, dtype=np.int64), first_margin=np.zeros(E),
        branch_count=np.zeros((E, 5), dtype=np.int64),
    )


# ------------------------------------------------------------------------------------
# Sensing (Eq. 2, Eq. 3)


def sensor_points(setup: Setup, x: np.ndarray, y: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sensor positions ``c + r_r (cos(gamma + phi_k), sin(gamma + phi_k))``, shape (R, p). Eq. 1 frame."""
    cg = S.cos(g)[:, None]
    sg = S.sin(g)[:, None]
    dx = cg * setup.cos_phi[None, :] - sg * setup.sin_phi[None, :]
    dy = sg * setup.cos_phi[None, :] + cg * setup.sin_phi[None, :]
    return x[:, None] + setup.r * dx, y[:, None] + setup.r * dy


def robot_readings(setup: Setup, pos: np.ndarray, e: np.ndarray, i: np.ndarray, sx: np.ndarray, sy: np.ndarray) -> np.ndarray:
    """``z_r^k``: every other robot's signal summed in robot order. Eq. 2."""
    z = np.zeros(sx.shape)
    beta = setup.beta_r
    for j in range(setup.n):
        qx = pos[e, j, 0][:, None]
        qy = pos[e, j, 1][:, None]
        dx = sx - qx
        dy = sy - qy
        d = np.sqrt(dx * dx + dy * dy)
        d = np.where((i == j)[:, None], INF, d)
        z = z + S.B(setup.robot_law, beta, d)
    return z


def target_readings(setup: Setup, active: np.ndarray, sx: np.ndarray, sy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``z_g^k`` over emitting targets, and the target contributing most at each sensor. Eq. 2."""
    z = np.zeros(sx.shape)
    best = np.zeros(sx.shape)
    dom = np.zeros(sx.shape, dtype=np.int64)
    for g in range(setup.m):
        dx = sx - setup.target_center[g, 0]
        dy = sy - setup.target_center[g, 1]
        d = np.sqrt(dx * dx + dy * dy)
        d = np.where(active[:, g][:, None], d, INF)
        v = S.B(setup.target_laws[g], float(setup.target_beta[g]), d)
        z = z + v
        dom = np.where(v > best, g, dom)
        best = np.maximum(best, v)
    return z, dom


def boundary_readings(setup: Setup, sx: np.ndarray, sy: np.ndarray) -> np.ndarray:
    """``z_e^k``: the boundary within ``beta_e`` as a line source. Eq. 2, docs/interface.md section 1."""
    law, beta = setup.env_law, setup.env_beta
    if setup.env_shape == 1:
        rho = np.sqrt(sx * sx + sy * sy)
        h = np.abs(setup.disk_radius - rho)
        out = np.zeros(sx.shape)
        near = h < beta
        if np.any(near):
            out[near] = S._arc_integral(law, beta, setup.disk_radius, rho[near], h[near])
        return out
    z = np.zeros(sx.shape)
    for ax, ay, ux, uy, ln in setup.edges:
        px = ax - sx
        py = ay - sy
        ta = px * ux + py * uy
        tb = ta + ln
        h = np.abs(px * uy - py * ux)
        v = np.zeros(sx.shape)
        near = h < beta
        if np.any(near):
            hn = h[near]
            T = np.sqrt(beta * beta - hn * hn)
            lo = np.maximum(ta[near], -T)
            hi = np.minimum(tb[near], T)
            ok = lo < hi
            val = np.zeros(hn.shape)
            if np.any(ok):
                val[ok] = S.segment_integral(law, beta, hn[ok], lo[ok], hi[ok])
            v[near] = val
        z = z + v
    return z


# ------------------------------------------------------------------------------------
# DistAvoDynObs (Eq. 14) and its exact argmax


def clearance_K(setup: Setup, zr: np.ndarray) -> np.ndarray:
    """``K = d_r^k - r_r^safe - d_max`` per sensor (``inf``: no robot read). Eq. 13."""
    d = S.B_inverse(setup.robot_law, setup.beta_r, zr)
    K = d - setup.r_safe_robot - setup.d_max
    if setup.options["zero_reading"] == "no_source":
        K = np.where(zr > 0, K, INF)
    return K


def step_bound(setup: Setup, K: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Largest ``d <= d_max`` with Eq. 13 for one sensor, ``c = cos(phi^l - theta)`` (0: none). Eq. 14."""
    r, dm = setup.r, setup.d_max
    with np.errstate(invalid="ignore"):
        disc = K * K - r * r * (1.0 - c * c)
        sq = np.sqrt(np.maximum(disc, 0.0))
        hi = r * c + sq
        ok = (K >= 0) & (disc >= 0) & (hi > 0)
        if setup.options["lower_root"] == "respect":
            ok &= (r * c - sq) <= dm
        out = np.where(ok, np.minimum(hi, dm), 0.0)
    return np.where(K == INF, dm, out)


def _pair_bound(setup: Setup, za: np.ndarray, zb: np.ndarray, Fa: np.ndarray, Fb: np.ndarray) -> np.ndarray:
    """The bound of one bracketing pair: the stronger sensor's (``bracket = "stronger"``) or the smaller. Eq. 14."""
    both = np.minimum(Fa, Fb)
    if setup.options["bracket"] == "stronger":
        return np.where(za > zb, Fa, np.where(zb > za, Fb, both))
    return both


def dist_avo_dyn_obs(setup: Setup, zr: np.ndarray, K: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``DistAvoDynObs`` at headings ``theta`` (R, C), capped at ``d_max``. Eq. 14, Fig. 8.

    Between sensors ``j`` and ``j + 1`` the pair ``(j, j + 1)`` bounds the step. On a sensor
    direction ``phi^j`` the smaller of the bounds of the pairs ``(j - 1, j)`` and ``(j, j + 1)``
    (``on_sensor = "both_sides"``, the limit from either side) or sensor ``j`` alone (``"sensor"``).
    """
    p = setup.p
    phi = setup.phi
    j = np.searchsorted(phi, theta, side="right") - 1
    j = np.where(j < 0, p - 1, j)
    j1 = (j + 1) % p
    exact = phi[j] == theta
    rows = np.arange(theta.shape[0])[:, None]
    Kj, Kj1 = K[rows, j], K[rows, j1]
    zj, zj1 = zr[rows, j], zr[rows, j1]
    Fj = step_bound(setup, Kj, S.cos(theta - phi[j]))
    Fj1 = step_bound(setup, Kj1, S.cos(theta - phi[j1]))
    val = _pair_bound(setup, zj, zj1, Fj, Fj1)
    if setup.options["on_sensor"] == "sensor":
        return np.where(exact, Fj, val)
    if not np.any(exact):
        return val
    jm = (j - 1) % p
    Fjm = step_bound(setup, K[rows, jm], S.cos(theta - phi[jm]))
    left = _pair_bound(setup, zr[rows, jm], zj, Fjm, Fj)
    return np.where(exact, np.minimum(left, val), val)


def cap_halfwidth(setup: Setup, K: np.ndarray) -> np.ndarray:
    """Half-width of the headings around sensor ``l`` where Eq. 14 allows ``d_max`` (-1: none)."""
    r, dm = setup.r, setup.d_max
    with np.errstate(divide="ignore", invalid="ignore"):
        c1 = (dm * dm + r * r - K * K) / (2.0 * dm * r)
        if setup.options["lower_root"] == "ignore":
            c2 = np.sqrt(np.maximum(1.0 - (K * K) / (r * r), 0.0))
            cs = np.minimum(c1, np.maximum(dm / r, c2))
        else:
            cs = c1
        w = S.acos(np.clip(cs, -1.0, 1.0)) - CAP_SHRINK
    w = np.where(cs <= -1.0, math.pi, np.maximum(w, 0.0))
    return np.where((K >= 0) & (K < INF) & (cs <= 1.0), w, -1.0)


def argmax_heading(setup: Setup, zr: np.ndarray, K: np.ndarray, start: np.ndarray, width: np.ndarray, center: np.ndarray, u_arg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact ``argmax`` of ``DistAvoDynObs`` over the arc ``[start, start + width]``. Alg. 1 lines 2, 5.

    ``DistAvoDynObs`` depends on the heading only through the two sensors around it and is
    non-increasing in the angle from the stronger one, so the maximum lies at an end of the arc,
    at a sensor angle, or (for ties at ``d_max``) at an edge of a sensor's ``d_max`` range; the
    centre is a candidate too. With ``on_sensor = "both_sides"`` the value on a sensor angle is
    the smaller of its two one-sided limits, so the larger one is taken ``BESIDE`` the angle. Between consecutive candidates the value is either all at the
    maximum or all below it, so the set of maximisers is known exactly. Ties: uniform over that
    set (``argmax_ties = "random"``), the maximiser nearest the centre (``"center"``) or the first
    counter-clockwise from ``start`` (``"first"``).
    """
    R = zr.shape[0]
    rows = np.arange(R)
    w = cap_halfwidth(setup, K)
    p = setup.p
    phi = setup.phi[None, :]
    parts = [center[:, None], start[:, None], wrap(start + width)[:, None],
             np.broadcast_to(phi, (R, p)), wrap(phi - w), wrap(phi + w)]
    if setup.options["on_sensor"] == "both_sides":
        parts += [np.broadcast_to(wrap(phi - BESIDE), (R, p)), np.broadcast_to(wrap(phi + BESIDE), (R, p))]
    cand = np.concatenate(parts, axis=1)
    u = wrap(cand - start[:, None])
    u[:, 1] = 0.0
    u[:, 2] = width
    valid = u <= width[:, None]
    valid[:, 3 + p:3 + 3 * p] &= np.concatenate([w, w], axis=1) >= 0
    val = dist_avo_dyn_obs(setup, zr, K, cand)
    val = np.where(valid, val, -1.0)
    best = val.max(axis=1)
    is_max = val == best[:, None]
    mode = setup.options["argmax_ties"]
    if mode != "random":
        if mode == "center":
            key = np.abs(wrap(cand - center[:, None] + math.pi) - math.pi)
        else:
            key = u
        key = np.where(is_max, key, INF)
        pick = np.argmin(key, axis=1)
        return cand[rows, pick], best
    # uniform over the maximisers
    us = np.sort(np.where(valid, u, 0.0), axis=1)
    length = us[:, 1:] - us[:, :-1]
    mid = wrap(start[:, None] + 0.5 * (us[:, 1:] + us[:, :-1]))
    mval = dist_avo_dyn_obs(setup, zr, K, mid)
    inm = (mval == best[:, None]) & (length > 0)
    seg = np.where(inm, length, 0.0)
    cum = _ordered_cumsum(seg)
    total = cum[:, -1]
    target = u_arg * total
    k = np.minimum(np.sum(cum <= target[:, None], axis=1), seg.shape[1] - 1)
    k = _first_positive_at_or_after(seg, k)
    before = np.where(k > 0, cum[rows, np.maximum(k - 1, 0)], 0.0)
    theta_int = wrap(start + us[rows, k] + np.minimum(target - before, seg[rows, k]))
    # isolated maximisers: pick among distinct candidate points, in order along the arc
    us_m = np.sort(np.where(is_max, u, INF), axis=1)
    distinct = np.isfinite(us_m) & np.concatenate([np.ones((R, 1), dtype=bool), us_m[:, 1:] != us_m[:, :-1]], axis=1)
    count = distinct.sum(axis=1)
    pick = np.minimum(np.floor(u_arg * count).astype(np.int64), count - 1)
    order = np.cumsum(distinct, axis=1) - 1
    j = np.argmax(distinct & (order == pick[:, None]), axis=1)
    theta_pt = wrap(start + us_m[rows, j])
    theta = np.where(total > 0, theta_int, theta_pt)
    zero = best <= 0
    theta = np.where(zero, wrap(start + u_arg * width), theta)
    return theta, _at_heading(setup, zr, K, theta, best)


def _at_heading(setup: Setup, zr: np.ndarray, K: np.ndarray, theta: np.ndarray, best: np.ndarray) -> np.ndarray:
    """``best``, lowered to ``DistAvoDynObs(theta)`` should the chosen heading fall off a maximiser.

    A heading rebuilt from its offset along the arc can land an ulp beside a sensor angle, or
    (``on_sensor = "both_sides"``) exactly on one where the bound dips; the step must keep Eq. 13
    at the heading actually taken.
    """
    return np.minimum(best, dist_avo_dyn_obs(setup, zr, K, theta[:, None])[:, 0])


def _ordered_cumsum(a: np.ndarray) -> np.ndarray:
    out = np.empty(a.shape)
    acc = np.zeros(a.shape[0])
    for j in range(a.shape[1]):
        acc = acc + a[:, j]
        out[:, j] = acc
    return out


def _first_positive_at_or_after(seg: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Index of the first segment of positive length at or after ``k`` (else the last positive one)."""
    C = seg.shape[1]
    idx = np.arange(C)[None, :]
    after = (seg > 0) & (idx >= k[:, None])
    has = after.any(axis=1)
    first_after = np.argmax(after, axis=1)
    last_pos = C - 1 - np.argmax((seg > 0)[:, ::-1], axis=1)
    return np.where(has, first_after, last_pos)


def fallback(setup: Setup, zr: np.ndarray, K: np.ndarray, u_tie: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lines 7-10 and 14-17: turn to the sensor with the weakest robot signal and bound the step."""
    if setup.options["fallback_ties"] == "first":
        k = np.argmin(zr, axis=1)
    else:
        lowest = zr == zr.min(axis=1)[:, None]
        count = lowest.sum(axis=1)
        pick = np.minimum(np.floor(u_tie * count).astype(np.int64), count - 1)
        order = np.cumsum(lowest, axis=1) - 1
        k = np.argmax(lowest & (order == pick[:, None]), axis=1)
    theta = setup.phi[k]
    return theta, dist_avo_dyn_obs(setup, zr, K, theta[:, None])[:, 0]


def angdist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Unsigned angle between two directions, in ``[0, pi]``."""
    return np.abs(wrap(a - b + math.pi) - math.pi)


def virtual_source_distance(setup: Setup, dk: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Closest virtual source ``d_s = r_r cos a + sqrt(d_s^k^2 - r_r^2 sin^2 a)`` for sensor ``k``. Eq. 6."""
    ca, sa = setup.cos_alpha[k], setup.sin_alpha[k]
    r = setup.r
    return r * ca + np.sqrt(np.maximum(dk * dk - r * r * (sa * sa), 0.0))


def dist_attract_target(setup: Setup, dg: np.ndarray, kg: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``DistAttractTarget``: ``min(2 d_g cos(gamma_g), d_max)`` over the target's sector. Eq. 8."""
    if setup.options["attract_angle"] == "worst_case":
        worst = np.maximum(angdist(theta, setup.att_lo[kg]), angdist(theta, setup.att_hi[kg]))
        c = S.cos(worst)
        v = np.where(worst >= HALF_PI, 0.0, np.minimum(2.0 * dg * c, setup.d_max))
    else:
        c = S.cos(theta - setup.phi[kg])
        v = np.minimum(2.0 * dg * c, setup.d_max)
    return np.maximum(v, 0.0)


def intersect_arcs(a1: np.ndarray, w1: np.ndarray, a2: np.ndarray, w2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Intersection of two arcs of widths below pi each (width -1 when empty)."""
    u2 = wrap(a2 - a1)
    u1 = wrap(a1 - a2)
    in1 = u2 <= w1
    in2 = u1 <= w2
    start = np.where(in1, a2, a1)
    width = np.where(in1, np.minimum(w2, w1 - u2), np.where(in2, np.minimum(w1, w2 - u1), -1.0))
    return start, width


# ------------------------------------------------------------------------------------
# The certificate (robot_avoidance = "certificate"): docs/algorithm.md, "The corrected controller"


@dataclass(frozen=True)
class CertGeometry:
    """The open disks whose union ``U`` holds no other robot centre, in each robot's own frame
    (centre at the origin, heading along x), and the corners of ``F``, the complement of ``U``.

    Disk 0 is ``D(c, r_r^safe)`` (the induction invariant); disk ``k + 1`` is ``D(A_k, delta_k)``
    with ``delta_k = B_r^-1(z_k)``, ``beta_r`` for a zero reading (Assumption 3). The corners are
    the pairwise intersection points of the circles that lie on or outside every other open disk.
    """

    ox: np.ndarray    # (R, p + 1) disk centres
    oy: np.ndarray
    rad: np.ndarray   # (R, p + 1) radii
    cx: np.ndarray    # (R, (p + 1) p) corner points (pairs in order, two points each)
    cy: np.ndarray
    cok: np.ndarray   # (R, (p + 1) p) whether the corner exists and lies in F


def cert_geometry(setup: Setup, zr: np.ndarray) -> CertGeometry:
    """The disks of Assumption 3 and the induction invariant, and the corners of ``F``."""
    return _sensor_disks(setup, setup.r_safe_robot, S.B_inverse(setup.robot_law, setup.beta_r, zr))


def _sensor_disks(setup: Setup, own: float, radii: np.ndarray, tol: float | None = None) -> CertGeometry:
    """Disk 0 about the centre with radius ``own``, disk ``k + 1`` about sensor ``k`` with radius
    ``radii[:, k]``, in each robot's own frame, and the corners of their complement."""
    R, p = radii.shape
    M = p + 1
    ox = np.zeros((R, M))
    oy = np.zeros((R, M))
    rad = np.empty((R, M))
    ox[:, 1:] = setup.r * setup.cos_phi[None, :]
    oy[:, 1:] = setup.r * setup.sin_phi[None, :]
    rad[:, 0] = own
    rad[:, 1:] = radii
    return cert_corners(setup, ox, oy, rad, tol)


BLOCK_TERMS = 4_000_000
"""How many (robot, pair, side, disk) tests :func:`cert_corners`, and (robot, direction, disk)
terms :func:`_support`, hold at once."""


def cert_corners(setup: Setup, ox: np.ndarray, oy: np.ndarray, rad: np.ndarray, tol: float | None = None) -> CertGeometry:
    """The geometry of the open disks ``D((ox, oy), rad)`` (rows: robots) with the corners of ``F``;
    ``tol`` is the boundary tolerance (``setup.cert_tol`` unless given)."""
    R, M = ox.shape
    tol = setup.cert_tol if tol is None else tol
    first, second = np.triu_indices(M, 1)
    x1, y1, r1 = ox[:, first], oy[:, first], rad[:, first]
    dx = ox[:, second] - x1
    dy = oy[:, second] - y1
    r2 = rad[:, second]
    D2 = dx * dx + dy * dy
    D = np.sqrt(D2)
    meet = (D > 0) & (D <= r1 + r2 + tol) & (D >= np.abs(r1 - r2) - tol)
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (r1 * r1 - r2 * r2 + D2) / (2.0 * D)
        h = np.sqrt(np.maximum(r1 * r1 - a * a, 0.0))
        ux = dx / D
        uy = dy / D
        bx = x1 + a * ux
        by = y1 + a * uy
        cx = np.stack([bx - h * uy, bx + h * uy], axis=2)
        cy = np.stack([by + h * ux, by - h * ux], axis=2)
    # a corner counts when it is inside no disk but its own two: (robot, pair, side, disk), in
    # blocks of pairs so that memory stays bounded however many sensors there are
    disk = np.arange(M)
    ok = np.zeros(cx.shape, dtype=bool)
    pairs = first.size
    block = max(1, BLOCK_TERMS // max(1, R * 2 * M))
    for a0 in range(0, pairs, block):
        a1 = min(pairs, a0 + block)
        ex = cx[:, a0:a1, :, None] - ox[:, None, None, :]
        ey = cy[:, a0:a1, :, None] - oy[:, None, None, :]
        with np.errstate(invalid="ignore"):
            inside = np.sqrt(ex * ex + ey * ey) < (rad - tol)[:, None, None, :]
        own = ((first[a0:a1, None] == disk[None, :]) | (second[a0:a1, None] == disk[None, :]))[None, :, None, :]
        ok[:, a0:a1] = meet[:, a0:a1, None] & ~(inside & ~own).any(axis=3)
    return CertGeometry(ox, oy, rad, cx.reshape(R, -1), cy.reshape(R, -1), ok.reshape(R, -1))


def cert_distance(setup: Setup, geo: CertGeometry, ri: np.ndarray, px: np.ndarray, py: np.ndarray, tol: float | None = None) -> np.ndarray:
    """``dist(c', F)`` for the points ``(px, py)`` of robots ``ri`` (flat arrays, robot frame).

    0 when ``c'`` lies outside ``U``; otherwise the nearest point of ``F`` is on the boundary of
    ``U``: the point of some circle nearest to ``c'`` that is outside every other open disk, or
    a corner. A point within ``cert_tol`` of a disk's boundary counts as outside it (safer).
    """
    out = np.zeros(px.shape)
    M = geo.ox.shape[1]
    tol = setup.cert_tol if tol is None else tol
    eye = np.eye(M, dtype=bool)[None, :, :]
    rows = max(1, 2_000_000 // (M * M))
    for a in range(0, px.size, rows):
        b = min(px.size, a + rows)
        r = ri[a:b]
        X, Y, Rr = geo.ox[r], geo.oy[r], geo.rad[r]
        qx0, qy0 = px[a:b, None], py[a:b, None]
        dx = qx0 - X
        dy = qy0 - Y
        L = np.sqrt(dx * dx + dy * dy)
        covered = (L < Rr).any(axis=1)
        ex = geo.cx[r] - qx0
        ey = geo.cy[r] - qy0
        with np.errstate(invalid="ignore"):
            dc = np.where(geo.cok[r], np.sqrt(ex * ex + ey * ey), INF)
        best = dc.min(axis=1) if dc.shape[1] else np.full(b - a, INF)
        with np.errstate(divide="ignore", invalid="ignore"):
            sc = Rr / L
            qx = np.where(L > 0, X + sc * dx, X + Rr)
            qy = np.where(L > 0, Y + sc * dy, Y)
        fx = qx[:, :, None] - X[:, None, :]
        fy = qy[:, :, None] - Y[:, None, :]
        inside = np.sqrt(fx * fx + fy * fy) < (Rr - tol)[:, None, :]
        inside &= ~eye
        dn = np.where(inside.any(axis=2), INF, np.abs(Rr - L))
        best = np.minimum(best, dn.min(axis=1))
        out[a:b] = np.where(covered & (best < INF), best, 0.0)
    return out


def target_radii(setup: Setup, zg: np.ndarray) -> np.ndarray:
    """``delta^g_k``: the smallest ``B_g^-1(z_g^k)`` over the targets' laws (the smallest ``beta_g``
    for a zero reading), a lower bound of every target centre's distance from sensor ``k``."""
    out = np.full(zg.shape, INF)
    for g in range(setup.m):
        out = np.minimum(out, S.B_inverse(setup.target_laws[g], float(setup.target_beta[g]), zg))
    return out


def target_geometry(setup: Setup, zg: np.ndarray) -> CertGeometry:
    """The target certificate's disks: ``D(c, min r_g^safe)`` and ``D(A_k, delta^g_k)``, with the
    corners of their complement ``F_g`` (which holds every target centre)."""
    return _sensor_disks(setup, setup.target_clear_radius, target_radii(setup, zg), setup.target_cert_tol)


@dataclass(frozen=True)
class BoundaryGeometry:
    """The boundary certificate's disks in each robot's frame and the directions its hull test
    evaluates independently of the step.

    Disk 0 is ``D(c, r_e^safe)`` (the induction invariant); disk ``k + 1`` is ``D(A_k, eta_k)``
    with ``eta_k`` the shrunk ``L_e^-1(z_e^k)`` (``beta_e`` shrunk for a zero reading). Their
    convex hull ``H`` lies in the arena. The directions are the crossings of every pair of the
    disks' support functions and the four axes; ``sup`` is the support function of ``H`` there
    (``inf`` where a pair has no crossing, so that it never counts).
    """

    bx: np.ndarray    # (R, p + 1)
    by: np.ndarray
    be: np.ndarray
    ux: np.ndarray    # (R, (p + 1) p + 4)
    uy: np.ndarray
    sup: np.ndarray


def boundary_radii(setup: Setup, ze: np.ndarray) -> np.ndarray:
    """``eta_k``: the low end of a ``BND_BISECT``-step bisection of ``L_e(h) >= z_e^k`` on
    ``(0, beta_e)`` (``beta_e`` for a zero reading), shrunk by ``1 - 1e-9``.

    The same bisection as the compiled kernel's, in fewer operations: for a closed-form law its
    first :data:`TREE_LEVELS` steps are read from :func:`bisection_tree`, and it stops once every
    ``mid`` equals its ``lo`` or ``hi``, after which ``lo`` cannot change (``L_e(lo) >= z`` and
    ``L_e(hi) < z`` were decided by the same arithmetic)."""
    law, beta = setup.env_law, float(setup.env_beta)
    out = np.full(ze.shape, beta)
    pos = ze > 0
    if np.any(pos):
        z = ze[pos]
        closed = law.law in ("inverse_square", "linear")
        done = 0
        if closed:
            readings, leaf_lo, leaf_hi = bisection_tree(law, beta)
            node = np.zeros(z.shape, dtype=np.int64)
            for level in readings:
                node = 2 * node + (level[node] >= z)
            lo, hi = leaf_lo[node], leaf_hi[node]
            done = len(readings)
        else:
            lo = np.zeros(z.shape)
            hi = np.full(z.shape, beta)
        for k in range(done, BND_BISECT):
            mid = 0.5 * (lo + hi)
            if k >= CONVERGED_AFTER and np.all((mid == lo) | (mid == hi)):
                break
            ok = (_bisection_reading(law, beta, mid) if closed else S.line_source(law, beta, mid)) >= z
            lo = np.where(ok, mid, lo)
            hi = np.where(ok, hi, mid)
        out[pos] = lo
    return out * (1.0 - BND_SHRINK)


TREE_LEVELS = 16
"""Steps of the boundary bisection read from a table (``2^16 - 1`` readings, computed once)."""

CONVERGED_AFTER = 48
"""Bisection step from which :func:`boundary_radii` checks whether every interval has closed."""


@lru_cache(maxsize=16)
def bisection_tree(law: SignalLaw, beta: float) -> tuple[tuple[np.ndarray, ...], np.ndarray, np.ndarray]:
    """The first :data:`TREE_LEVELS` steps of the bisection on ``(0, beta)`` for every outcome:
    level ``j``'s ``2^j`` readings ``L_e(mid)`` (node ``i`` leads to ``2i`` when the reading is
    below ``z``, ``hi = mid``, and to ``2i + 1`` otherwise, ``lo = mid``), then each leaf's
    ``lo`` and ``hi``, every value by the arithmetic of the step by step bisection."""
    lo = np.zeros(1)
    hi = np.full(1, beta)
    levels = []
    for _ in range(TREE_LEVELS):
        mid = 0.5 * (lo + hi)
        levels.append(_bisection_reading(law, beta, mid))
        lo = np.stack([lo, mid], axis=1).ravel()
        hi = np.stack([mid, hi], axis=1).ravel()
    for a in (*levels, lo, hi):
        a.flags.writeable = False
    return tuple(levels), lo, hi


def _bisection_reading(law: SignalLaw, beta: float, h: np.ndarray) -> np.ndarray:
    """``L_e(h)`` for a closed-form law at ``0 <= h <= beta`` as :func:`signals.line_source`
    computes it (``G(T) - G(-T)``, ``T = sqrt(beta^2 - h^2)``, both ends in one pass); at
    ``h = beta`` it is ``+-0`` where ``line_source`` gives ``0``, the same against a reading ``z > 0``."""
    T = np.sqrt(beta * beta - h * h)
    G = S._antiderivative(law, beta, np.concatenate([h, h]), np.concatenate([T, -T]))
    return G[: h.size] - G[h.size:]


def _support(bx: np.ndarray, by: np.ndarray, be: np.ndarray, ux: np.ndarray, uy: np.ndarray) -> np.ndarray:
    """``max_i (P_i . u + e_i)`` for rows of disks (N, M) and directions (N, D): shape (N, D), in
    blocks of directions so that memory stays bounded however many sensors there are."""
    N, D = ux.shape
    M = bx.shape[1]
    out = np.empty((N, D))
    block = max(1, BLOCK_TERMS // max(1, N * M))
    for a in range(0, D, block):
        b = min(D, a + block)
        out[:, a:b] = np.max(bx[:, None, :] * ux[:, a:b, None] + by[:, None, :] * uy[:, a:b, None] + be[:, None, :], axis=2)
    return out


def boundary_geometry(setup: Setup, ze: np.ndarray) -> BoundaryGeometry:
    """The disks of the boundary certificate and the step-independent directions of its hull test."""
    R, p = ze.shape
    M = p + 1
    bx = np.zeros((R, M))
    by = np.zeros((R, M))
    be = np.full((R, M), setup.env_r_safe)
    if setup.boundary_sensor_disks:
        bx[:, 1:] = setup.r * setup.cos_phi[None, :]
        by[:, 1:] = setup.r * setup.sin_phi[None, :]
        be[:, 1:] = boundary_radii(setup, ze)
    return boundary_hull(bx, by, be)


def boundary_hull(bx: np.ndarray, by: np.ndarray, be: np.ndarray) -> BoundaryGeometry:
    """The hull test's step-independent directions for the disks ``D((bx, by), be)`` (rows: robots)."""
    R, M = bx.shape
    first, second = np.triu_indices(M, 1)
    wx = bx[:, first] - bx[:, second]
    wy = by[:, first] - by[:, second]
    L = np.sqrt(wx * wx + wy * wy)
    with np.errstate(divide="ignore", invalid="ignore"):
        c = (be[:, second] - be[:, first]) / L
        ok = (L > 0) & (np.abs(c) <= 1.0 + 1e-12)
        c = np.minimum(np.maximum(c, -1.0), 1.0)
        sn = np.sqrt(np.maximum(1.0 - c * c, 0.0))
        hx = wx / L
        hy = wy / L
    ux = np.stack([c * hx - sn * hy, c * hx + sn * hy], axis=2)
    uy = np.stack([c * hy + sn * hx, c * hy - sn * hx], axis=2)
    ok2 = np.repeat(ok[:, :, None], 2, axis=2).reshape(R, -1)
    ux = np.where(ok2, ux.reshape(R, -1), 0.0)
    uy = np.where(ok2, uy.reshape(R, -1), 0.0)
    ax = np.broadcast_to(np.array([1.0, 0.0, -1.0, 0.0])[None, :], (R, 4))
    ay = np.broadcast_to(np.array([0.0, 1.0, 0.0, -1.0])[None, :], (R, 4))
    ux = np.concatenate([ux, ax], axis=1)
    uy = np.concatenate([uy, ay], axis=1)
    valid = np.concatenate([ok2, np.ones((R, 4), dtype=bool)], axis=1)
    sup = np.where(valid, _support(bx, by, be, ux, uy), INF)
    return BoundaryGeometry(bx, by, be, ux, uy, sup)


def boundary_margin(setup: Setup, bg: BoundaryGeometry, ri: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """``min_u g(u)``, ``g(u) = h_H(u) - (c' . u + r_e^safe)``, for the points ``(px, py)`` of robots
    ``ri`` (robot frame): exact over the circle of directions, from the crossings of the disks'
    support functions, the four axes and, for each disk ``i``, the direction opposite ``P_i - c'``
    (the minimum of that disk's term alone)."""
    out = np.zeros(px.shape)
    rs = setup.env_r_safe
    M = bg.bx.shape[1]
    rows = max(1, 1_000_000 // (M * M + bg.ux.shape[1]))
    for a in range(0, px.size, rows):
        b = min(px.size, a + rows)
        r = ri[a:b]
        qx, qy = px[a:b, None], py[a:b, None]
        ux, uy = bg.ux[r], bg.uy[r]
        best = np.min(bg.sup[r] - (qx * ux + qy * uy + rs), axis=1)
        X, Y, E = bg.bx[r], bg.by[r], bg.be[r]
        vx = X - qx
        vy = Y - qy
        L = np.sqrt(vx * vx + vy * vy)
        with np.errstate(divide="ignore", invalid="ignore"):
            wx = -vx / L
            wy = -vy / L
        wx = np.where(L > 0, wx, 0.0)
        wy = np.where(L > 0, wy, 0.0)
        g = _support(X, Y, E, wx, wy) - (qx * wx + qy * wy + rs)
        best = np.minimum(best, np.min(np.where(L > 0, g, INF), axis=1))
        out[a:b] = best
    return out


@dataclass(frozen=True)
class StepCertificates:
    """What ``SafeStep`` checks a step against: the robot certificate's geometry (``None``: the
    step is bounded by Eq. 14 instead, ``robot_avoidance = "eq14"``), the target and boundary
    certificates' (``None``: not checked), and the readings Eq. 14 needs."""

    robot: CertGeometry | None
    target: CertGeometry | None
    boundary: BoundaryGeometry | None
    zr: np.ndarray
    K: np.ndarray


def step_certificates(setup: Setup, zr: np.ndarray, zg: np.ndarray, ze: np.ndarray, K: np.ndarray) -> StepCertificates:
    """The certificates the controller options ask for, from one decision's readings."""
    return StepCertificates(
        robot=cert_geometry(setup, zr) if setup.certifies("robot_avoidance") else None,
        target=target_geometry(setup, zg) if setup.certifies("target_avoidance") and setup.m else None,
        boundary=boundary_geometry(setup, ze) if setup.certifies("boundary_avoidance") else None,
        zr=zr, K=K)


def safe_step(setup: Setup, geo: CertGeometry | StepCertificates, ri: np.ndarray, theta: np.ndarray, cap: np.ndarray) -> np.ndarray:
    """``SafeStep(theta, cap)``: the largest ``cap m / 8`` (``m = 8 .. 1``) that is certified, else 0.

    A step ``(theta, d)`` is certified when ``d = 0`` or it passes every certificate asked for:
    ``dist(c + 2 s, F) >= sqrt((r_r^safe)^2 + 4 d^2) (1 + 1e-9)`` (robots, ``robot_avoidance =
    "reciprocal"``), ``dist(c', F) >= rho (1 + 1e-9)`` (robots, ``"certificate"``, ``rho = r_r^safe +
    d_max``; with ``"eq14"`` instead ``d <= DistAvoDynObs(theta)``), ``dist(c', F_g) >=
    rho_g (1 + 1e-9)`` (targets) and ``D(c', r_e^safe)`` inside the hull ``H`` (boundary), with
    ``c' = d (cos theta, sin theta)`` in the robot's frame. A bare :class:`CertGeometry` is the
    robot certificate alone.
    """
    certs = geo if isinstance(geo, StepCertificates) else StepCertificates(geo, None, None, np.zeros((0, 0)), np.zeros((0, 0)))
    ct = S.cos(theta)
    st = S.sin(theta)
    out = np.zeros(theta.shape)
    todo = cap > 0
    thr = setup.cert_threshold
    bound = None
    if certs.robot is None:
        bound = dist_avo_dyn_obs(setup, certs.zr[ri], certs.K[ri], theta[:, None])[:, 0]
    for m in range(CERT_LEVELS, 0, -1):
        idx = np.flatnonzero(todo)
        if idx.size == 0:
            break
        d = cap[idx] * m / CERT_LEVELS
        px, py = d * ct[idx], d * st[idx]
        if certs.robot is not None and setup.reciprocal:
            ok = cert_distance(setup, certs.robot, ri[idx], 2.0 * px, 2.0 * py) >= setup.reciprocal_threshold(d)
        elif certs.robot is not None:
            ok = cert_distance(setup, certs.robot, ri[idx], px, py) >= thr
        else:
            assert bound is not None
            ok = d <= bound[idx]
        if certs.target is not None:
            k = np.flatnonzero(ok)
            ok[k] = cert_distance(setup, certs.target, ri[idx[k]], px[k], py[k], setup.target_cert_tol) >= setup.target_cert_threshold
        if certs.boundary is not None:
            k = np.flatnonzero(ok)
            ok[k] = boundary_margin(setup, certs.boundary, ri[idx[k]], px[k], py[k]) >= setup.boundary_eps
        out[idx[ok]] = d[ok]
        todo[idx[ok]] = False
    return out


def cert_argmax(setup: Setup, geo: CertGeometry | StepCertificates, ri: np.ndarray, start: np.ndarray, width: np.ndarray, center: np.ndarray,
                u_arg: np.ndarray, attract: np.ndarray, kg: np.ndarray, dg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The certificate's heading in the arc ``[start, start + width]``. Alg. 1 lines 2, 5.

    Candidates: the centre, both ends, ``CERT_INTERIOR`` equally spaced interior headings and
    every sensor angle in the arc. Each is worth ``SafeStep(theta, cap)`` with ``cap = d_max``
    (static avoidance) or ``DistAttractTarget(theta)`` (attraction, Eq. 8); the largest wins.
    Ties follow ``argmax_ties``: uniform over the distinct tied headings (``"random"``, from the
    episode's argmax stream), nearest the centre (``"center"``), first counter-clockwise (``"first"``).
    """
    R = ri.size
    rows = np.arange(R)
    p = setup.p
    frac = np.arange(1, CERT_INTERIOR + 1) / (CERT_INTERIOR + 1.0)
    cand = np.concatenate([center[:, None], start[:, None], wrap(start + width)[:, None],
                           wrap(start[:, None] + width[:, None] * frac[None, :]),
                           np.broadcast_to(setup.phi[None, :], (R, p))], axis=1)
    C = cand.shape[1]
    u = wrap(cand - start[:, None])
    u[:, 1] = 0.0
    u[:, 2] = width
    valid = u <= width[:, None]
    cap = np.full((R, C), setup.d_max)
    if np.any(attract):
        att = dist_attract_target(setup, np.broadcast_to(dg[:, None], (R, C)), np.broadcast_to(kg[:, None], (R, C)), cand)
        cap = np.where(attract[:, None], att, cap)
    flat = np.flatnonzero(valid)
    val = np.full(R * C, -1.0)
    val[flat] = safe_step(setup, geo, np.repeat(ri, C)[flat], cand.reshape(-1)[flat], cap.reshape(-1)[flat])
    val = val.reshape(R, C)
    best = val.max(axis=1)
    is_max = val == best[:, None]
    mode = setup.options["argmax_ties"]
    if mode != "random":
        key = np.abs(wrap(cand - center[:, None] + math.pi) - math.pi) if mode == "center" else u
        pick = np.argmin(np.where(is_max, key, INF), axis=1)
        return cand[rows, pick], best
    idx = np.broadcast_to(np.arange(C)[None, :], (R, C))
    um = np.where(is_max, u, INF)
    order = np.lexsort((idx, um), axis=-1)
    us = um[rows[:, None], order]
    distinct = np.isfinite(us) & np.concatenate([np.ones((R, 1), dtype=bool), us[:, 1:] != us[:, :-1]], axis=1)
    count = distinct.sum(axis=1)
    pick = np.minimum(np.floor(u_arg * count).astype(np.int64), count - 1)
    seen = np.cumsum(distinct, axis=1) - 1
    pos = np.argmax(distinct & (seen == pick[:, None]), axis=1)
    c = order[rows, pos]
    return cand[rows, c], val[rows, c]


def cert_fallback(setup: Setup, geo: CertGeometry | StepCertificates, ri: np.ndarray, zr: np.ndarray, u_tie: np.ndarray,
                  u_theta: np.ndarray | None = None, attract: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Lines 7-10 and 14-17 under the certificate: the sensor directions by increasing robot
    reading (ties: ``fallback_ties``), the first with ``SafeStep(phi^k, d_max) > 0``; else the
    headings ``phi^b + 2 pi j / 64`` (``j = 1 .. 63``, ``b`` the weakest), the first with a positive
    ``SafeStep``; else, for a robot on the attraction branch (``attract``), the decision's random-walk
    heading ``2 pi u_theta`` if its ``SafeStep`` is positive (a random-walk robot's fall-back leaves it
    out: that heading was its first); else the weakest direction with ``d = 0``."""
    R, p = zr.shape
    rows = np.arange(R)
    if setup.options["fallback_ties"] == "first":
        k0 = np.zeros(R, dtype=np.int64)
    else:
        lowest = zr == zr.min(axis=1)[:, None]
        count = lowest.sum(axis=1)
        pick = np.minimum(np.floor(u_tie * count).astype(np.int64), count - 1)
        k0 = np.argmax(lowest & ((np.cumsum(lowest, axis=1) - 1) == pick[:, None]), axis=1)
    rot = (np.arange(p)[None, :] - k0[:, None]) % p
    order = np.lexsort((rot, zr), axis=-1)
    th = setup.phi[order]
    ss = safe_step(setup, geo, np.repeat(ri, p), th.reshape(-1), np.full(R * p, setup.d_max)).reshape(R, p)
    pos = ss > 0
    found = pos.any(axis=1)
    first = np.where(found, np.argmax(pos, axis=1), 0)
    out_th, out_d = th[rows, first], ss[rows, first]
    rest = np.flatnonzero(~found)
    if rest.size:  # no sensor direction: the other headings on from the weakest sensor's, in order
        H = FALLBACK_HEADINGS - 1
        extra = wrap(th[rest, 0][:, None] + TWO_PI * np.arange(1, FALLBACK_HEADINGS) / FALLBACK_HEADINGS)
        es = safe_step(setup, geo, np.repeat(ri[rest], H), extra.reshape(-1), np.full(rest.size * H, setup.d_max)).reshape(-1, H)
        epos = es > 0
        hit = epos.any(axis=1)
        k = np.argmax(epos, axis=1)
        sel = rest[hit]
        out_th[sel] = extra[hit, k[hit]]
        out_d[sel] = es[hit, k[hit]]
        if u_theta is not None and attract is not None:  # the last resort: the random-walk heading
            last = rest[~hit & attract[rest]]
            if last.size:
                th_r = u_theta[last] * TWO_PI
                ds = safe_step(setup, geo, ri[last], th_r, np.full(last.size, setup.d_max))
                moved = ds > 0
                out_th[last[moved]] = th_r[moved]
                out_d[last[moved]] = ds[moved]
    return out_th, out_d


def _attract_dg(setup: Setup, a: np.ndarray, gstar: np.ndarray, Zg: np.ndarray, kg: np.ndarray) -> np.ndarray:
    """``d_g`` of Eq. 6 for the attracting robots ``a``."""
    dk = np.zeros(a.size)
    for g in np.unique(gstar[a]):
        sel = gstar[a] == g
        dk[sel] = S.B_inverse(setup.target_laws[g], float(setup.target_beta[g]), Zg[a][sel])
    return virtual_source_distance(setup, dk, kg[a])


@dataclass(frozen=True)
class Triggers:
    """Algorithm 1's static thresholds for R robots: the strongest boundary and target sensors
    ``ke``, ``kg`` (the first on a tie), their readings ``Ze``, ``Zg``, the target ``gstar``
    contributing most at ``kg`` and its threshold ``Ig``, and whether each threshold fires (a
    positive reading at or above it: static avoidance, lines 1-3)."""

    ke: np.ndarray
    Ze: np.ndarray
    trig_e: np.ndarray
    kg: np.ndarray
    Zg: np.ndarray
    gstar: np.ndarray
    Ig: np.ndarray
    trig_g: np.ndarray

    @property
    def static(self) -> np.ndarray:
        """The robots on the static-avoidance branch."""
        return self.trig_e | self.trig_g


def triggers(setup: Setup, zg: np.ndarray, gdom: np.ndarray, ze: np.ndarray) -> Triggers:
    """Which static threshold fires for each robot, from its target and boundary readings."""
    rows = np.arange(ze.shape[0])
    ke = np.argmax(ze, axis=1)
    Ze = ze[rows, ke]
    kg = np.argmax(zg, axis=1)
    Zg = zg[rows, kg]
    gstar = gdom[rows, kg]
    Ig = setup.target_I_safe[gstar]
    return Triggers(ke, Ze, (Ze >= setup.env_I_safe) & (Ze > 0), kg, Zg, gstar, Ig, (Zg >= Ig) & (Zg > 0))


def decide(setup: Setup, zr: np.ndarray, zg: np.ndarray, gdom: np.ndarray, ze: np.ndarray, u_theta: np.ndarray, u_tie: np.ndarray, u_arg: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Algorithm 1 for R robots at once: ``(theta, d, branch)`` (branch 0/1/2, +3 after fall-back)."""
    R = zr.shape[0]
    K = clearance_K(setup, zr)
    tr = triggers(setup, zg, gdom, ze)
    ke, Ze, trig_e, kg, Zg, gstar, Ig, trig_g = tr.ke, tr.Ze, tr.trig_e, tr.kg, tr.Zg, tr.gstar, tr.Ig, tr.trig_g
    Ie = setup.env_I_safe
    avoid = tr.static
    attract = ~avoid & (Zg > 0)
    walk = ~avoid & ~attract

    theta = np.zeros(R)
    d = np.zeros(R)
    branch = np.where(avoid, 0, np.where(attract, 1, 2))

    # Lines 1-3: static avoidance in Theta_s^avo (Eq. 12).
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio_e = Ze / Ie
        ratio_g = Zg / Ig
    use_e = trig_e & (~trig_g | (ratio_e >= ratio_g))
    start = np.where(use_e, setup.avo_start[ke], setup.avo_start[kg])
    width = np.where(use_e, setup.width[ke], setup.width[kg])
    center = np.where(use_e, setup.avo_center[ke], setup.avo_center[kg])
    both = trig_e & trig_g
    if setup.options["static_conflict"] == "intersect" and np.any(both):
        s2, w2 = intersect_arcs(setup.avo_start[ke], setup.width[ke], setup.avo_start[kg], setup.width[kg])
        ok = both & (w2 >= 0)
        start = np.where(ok, s2, start)
        width = np.where(ok, w2, width)
        center = np.where(ok, wrap(s2 + 0.5 * w2), center)
    # Lines 4-6: attraction in Theta_g^att (Eq. 9).
    start = np.where(attract, setup.att_start[kg], start)
    width = np.where(attract, setup.width[kg], width)
    center = np.where(attract, setup.att_center[kg], center)

    if setup.uses_certificates:
        geo = step_certificates(setup, zr, zg, ze, K)
        return _decide_certificate(setup, geo, zr, u_theta, u_tie, u_arg, attract, walk, branch, start, width, center, kg, gstar, Zg)

    arc = (avoid | attract) & (width >= 0)
    if np.any(arc):
        th, best = argmax_heading(setup, zr[arc], K[arc], start[arc], width[arc], center[arc], u_arg[arc])
        theta[arc] = th
        d[arc] = best
    empty = (avoid | attract) & (width < 0)
    theta[empty] = center[empty]

    if np.any(attract):
        a = np.flatnonzero(attract)
        dg = _attract_dg(setup, a, gstar, Zg, kg)
        att = dist_attract_target(setup, dg, kg[a], theta[a])
        d[a] = np.minimum(d[a], att)

    # Lines 11-13: random walk.
    if np.any(walk):
        th = u_theta[walk] * TWO_PI
        theta[walk] = th
        d[walk] = dist_avo_dyn_obs(setup, zr[walk], K[walk], th[:, None])[:, 0]

    # Lines 7-10 and 14-17: fall back to the weakest robot-signal sensor.
    fb = (attract | walk) & (d <= setup.min_step)
    if np.any(fb):
        th, dd = fallback(setup, zr[fb], K[fb], u_tie[fb])
        theta[fb] = th
        d[fb] = dd
        branch = np.where(fb, branch + 3, branch)
    return theta, d, branch


def _decide_certificate(setup: Setup, geo: StepCertificates, zr: np.ndarray, u_theta: np.ndarray, u_tie: np.ndarray, u_arg: np.ndarray,
                        attract: np.ndarray, walk: np.ndarray, branch: np.ndarray, start: np.ndarray, width: np.ndarray,
                        center: np.ndarray, kg: np.ndarray, gstar: np.ndarray, Zg: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Algorithm 1's branches with every ``DistAvoDynObs`` replaced by the certificates' ``SafeStep``."""
    R = zr.shape[0]
    theta = np.zeros(R)
    d = np.zeros(R)
    dg = np.zeros(R)
    if np.any(attract):
        a = np.flatnonzero(attract)
        dg[a] = _attract_dg(setup, a, gstar, Zg, kg)
    arcs = ~walk
    arc = arcs & (width >= 0)
    if np.any(arc):
        ri = np.flatnonzero(arc)
        th, best = cert_argmax(setup, geo, ri, start[arc], width[arc], center[arc], u_arg[arc], attract[arc], kg[arc], dg[arc])
        theta[arc] = th
        d[arc] = best
    empty = arcs & (width < 0)
    theta[empty] = center[empty]
    if np.any(walk):
        ri = np.flatnonzero(walk)
        th = u_theta[walk] * TWO_PI
        theta[walk] = th
        d[walk] = safe_step(setup, geo, ri, th, np.full(ri.size, setup.d_max))
    fb = (attract | walk) & (d <= setup.min_step)
    if np.any(fb):
        ri = np.flatnonzero(fb)
        th, dd = cert_fallback(setup, geo, ri, zr[fb], u_tie[fb], u_theta[fb], attract[fb])
        theta[fb] = th
        d[fb] = dd
        branch = np.where(fb, branch + 3, branch)
    return theta, d, branch


# ------------------------------------------------------------------------------------
# One step of a batch


def step(setup: Setup, st: State, t: int, u_theta: np.ndarray, u_tie: np.ndarray, u_arg: np.ndarray, mult: np.ndarray | None) -> np.ndarray:
    """Advance every unfinished episode from step ``t - 1`` to ``t``; returns per-episode margins (E, 3)."""
    E, n = st.gam.shape
    live = ~st.done[:, None] & ~st.stopped
    sched = live & (t - 1 >= st.offset) & ((t - 1 - st.offset) % st.period == 0)
    e, i = np.nonzero(sched)
    d_all = np.zeros((E, n))
    theta_all = np.zeros((E, n))
    if e.size:
        x = st.pos[e, i, 0]
        y = st.pos[e, i, 1]
        sx, sy = sensor_points(setup, x, y, st.gam[e, i])
        zr = robot_readings(setup, st.pos, e, i, sx, sy)
        zg, gdom = target_readings(setup, st.active[e], sx, sy)
        ze = boundary_readings(setup, sx, sy)
        if mult is not None:
            zr = zr * mult[e, i, :, 0]
            zg = zg * mult[e, i, :, 1]
            ze = ze * mult[e, i, :, 2]
        theta, d, branch = decide(setup, zr, zg, gdom, ze, u_theta[e, i], u_tie[e, i], u_arg[e, i])
        d_all[e, i] = d
        theta_all[e, i] = theta
        for b in range(3):
            np.add.at(st.branch_count[:, b], e, (branch % 3 == b))
        np.add.at(st.branch_count[:, 3], e, branch >= 3)
        np.add.at(st.branch_count[:, 4], e, d <= 0)
    repeat = live & ~sched
    if setup.options["hold"] == "repeat":
        d_all = np.where(repeat, st.last_d, d_all)
    st.last_d = np.where(sched, d_all, st.last_d)
    gam = np.where(sched, wrap(st.gam + theta_all), st.gam)
    st.gam = gam
    cg = S.cos(gam)
    sg = S.sin(gam)
    st.pos[:, :, 0] = st.pos[:, :, 0] + d_all * cg
    st.pos[:, :, 1] = st.pos[:, :, 1] + d_all * sg
    st.path = st.path + _ordered_sum(d_all)
    any_sched = sched.any(axis=1)
    moved = (d_all > 0).any(axis=1)
    st.deadlock = st.deadlock + (any_sched & ~moved)
    return observe(setup, st, t)


def observe(setup: Setup, st: State, t: int) -> np.ndarray:
    """Encapsulation (Eq. 4), monitors and the end of successful episodes at step ``t``."""
    running = ~st.done
    encapsulation(setup, st, t, running)
    margins = monitor(setup, st, t, running)
    finished = running & ~st.active.any(axis=1)
    if not setup.run_after_success:
        st.end_step = np.where(finished, t, st.end_step)
        st.done = st.done | finished
    return margins


def _ordered_sum(a: np.ndarray) -> np.ndarray:
    """Row sums added left to right (numpy's pairwise sum would round differently)."""
    out = np.zeros(a.shape[0])
    for j in range(a.shape[1]):
        out = out + a[:, j]
    return out


def encapsulation(setup: Setup, st: State, t: int, running: np.ndarray) -> None:
    """Eq. 4 and Assumption 2: count robots in each annulus; shut a full target off."""
    x = st.pos[:, :, 0]
    y = st.pos[:, :, 1]
    for g in range(setup.m):
        dx = x - setup.target_center[g, 0]
        dy = y - setup.target_center[g, 1]
        dist = np.sqrt(dx * dx + dy * dy)
        inside = (dist > setup.target_r_safe[g]) & (dist <= setup.target_r_encap[g])
        cnt = inside.sum(axis=1)
        req = setup.target_required[g]
        hit = cnt == req if setup.options["encapsulation"] == "exactly" else cnt >= req
        hit &= running & st.active[:, g]
        if np.any(hit):
            st.active[hit, g] = False
            st.enc_at[hit, g] = t
            st.stopped[hit] |= inside[hit]


def boundary_clearance(setup: Setup, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Signed distance from robot centres to the boundary (negative outside)."""
    if setup.env_shape == 1:
        return setup.disk_radius - np.sqrt(x * x + y * y)
    out = np.full(x.shape, INF)
    for ax, ay, ux, uy, _ in setup.edges:
        out = np.minimum(out, ux * (y - ay) - uy * (x - ax))
    return out


def monitor(setup: Setup, st: State, t: int, running: np.ndarray) -> np.ndarray:
    """Clearance monitors of Lemma V.2 at step ``t``: counts, minima, the first violation."""
    E, n = st.gam.shape
    x = st.pos[:, :, 0]
    y = st.pos[:, :, 1]
    margins = np.full((E, 3), INF)
    # robots
    near = np.full((E, n), INF)
    who = np.zeros((E, n), dtype=np.int64)
    if n > 1:
        rows = max(1, 4_000_000 // (n * E))   # bound the (E, rows, n) block in memory
        for a in range(0, n, rows):
            b = min(n, a + rows)
            dx = x[:, a:b, None] - x[:, None, :]
            dy = y[:, a:b, None] - y[:, None, :]
            dd = np.sqrt(dx * dx + dy * dy)
            idx = np.arange(a, b)
            dd[:, idx - a, idx] = INF
            near[:, a:b] = np.min(dd, axis=2)
            who[:, a:b] = np.argmin(dd, axis=2)
    rs = setup.r_safe_robot
    bad_r = near < rs * (1.0 - COLLISION_TOLERANCE)
    # targets
    dx = x[:, :, None] - setup.target_center[None, None, :, 0]
    dy = y[:, :, None] - setup.target_center[None, None, :, 1]
    td = np.sqrt(dx * dx + dy * dy)
    td = np.where(st.active[:, None, :], td, INF)   # a silent target is no source (Assumption 2)
    tm = td - setup.target_r_safe[None, None, :]
    tmin = np.min(tm, axis=2)
    twho = np.argmin(tm, axis=2)
    bad_t = tmin < -COLLISION_TOLERANCE * setup.target_r_safe[twho] if setup.target_r_safe.size else tmin < 0
    # boundary
    bc = boundary_clearance(setup, x, y)
    bad_b = bc < setup.env_r_safe * (1.0 - COLLISION_TOLERANCE)

    for k, bad, raw, marg in ((0, bad_r, near, near.min(axis=1) - rs), (1, bad_t, td.min(axis=2), tmin.min(axis=1)),
                              (2, bad_b, bc, bc.min(axis=1) - setup.env_r_safe)):
        st.coll[:, k] += np.where(running, bad.sum(axis=1), 0)
        st.minclr[:, k] = np.where(running, np.minimum(st.minclr[:, k], raw.min(axis=1)), st.minclr[:, k])
        margins[:, k] = np.where(running, marg, INF)
    rows = np.arange(E)
    for k, bad, other, marg in ((0, bad_r, who, near - rs), (1, bad_t, twho, tmin), (2, bad_b, np.full((E, n), -1), bc - setup.env_r_safe)):
        new = running & (st.first[:, 0] < 0) & bad.any(axis=1)
        if np.any(new):
            i = np.argmax(bad, axis=1)
            st.first[new, 0] = t
            st.first[new, 1] = k
            st.first[new, 2] = i[new]
            st.first[new, 3] = other[rows, i][new]
            st.first_margin[new] = marg[rows, i][new]
    return margins
