"""Algorithm 1 compiled with numba: the same arithmetic as :mod:`numpy_path`, robot by robot. Alg. 1.

Every formula here is written in the operation order of the numpy path and every
transcendental function is the C library's, so both paths give bit-identical trajectories.
Robots are sensed and decided in parallel (one task per robot of every episode), then moved
and monitored per episode. Above ``GRID_ABOVE`` robots neighbours come from a cell grid of
side ``max(beta_r + r_r, r_r^safe)``; contributions are still summed in robot order.
"""

from __future__ import annotations

import math
import os
import pickle
from collections.abc import Iterable
from typing import Any

# Idle OpenMP threads sleep instead of spinning: on a shared machine spinning waits cost more
# than they save (measured 16 us instead of 2 us per robot-step at n = 1000). Set before the
# thread pool starts; a user's own setting wins.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import numba as nb  # noqa: E402
import numpy as np  # noqa: E402

from encapverify.sim.setup import (  # noqa: E402
    BND_BISECT,
    BND_SHRINK,
    CERT_INTERIOR,
    CERT_LEVELS,
    CERT_MARGIN,
    COLLISION_TOLERANCE,
    FALLBACK_HEADINGS,
    GRID_ABOVE,
    OPTIONS,
    Setup,
)

INF = math.inf
PI = math.pi
TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi
CAP_SHRINK = 1e-9
BESIDE = 1e-9
MAXNB = 48

# float parameters
(F_R, F_DM, F_RS, F_BR, F_SR, F_SCR, F_EB, F_ES, F_ESC, F_EI, F_ERS, F_DR, F_MIN, F_CELL, F_GX, F_GY,
 F_CTOL, F_CERT, F_TRS, F_TTOL, F_TCERT, F_BEPS) = range(22)
# int parameters
(I_LR, I_EL, I_SHAPE, I_ZERO, I_LOWER, I_BRACKET, I_TIES, I_FBTIES, I_CONFLICT, I_ATTRACT,
 I_ENCAP, I_HOLD, I_GRID, I_NOISE, I_AFTER, I_NX, I_NY, I_TRACE, I_ONSENSOR, I_ROBOT, I_BOUND, I_TARGET,
 I_BSENS) = range(23)
# sensor table rows
(S_PHI, S_CPHI, S_SPHI, S_HM, S_HP, S_CA, S_SA, S_W, S_ATS, S_ATC, S_AVS, S_AVC, S_ALO, S_AHI) = range(14)
# target table columns
T_BETA, T_LAW, T_STR, T_SC, T_RS, T_RE, T_REQ, T_I = range(8)

jit = nb.njit(cache=True, error_model="numpy", nogil=True)


@jit
def wrap(x):
    y = x - TWO_PI * math.floor(x / TWO_PI)
    if y >= TWO_PI:
        y = y - TWO_PI
    return y


@jit
def law_B(law, s, sc, beta, d):
    if not d < beta:
        return 0.0
    if law == 0:
        return s * (1.0 / (d * d) - 1.0 / (beta * beta))
    if law == 1:
        return s * (1.0 - d / beta)
    return s * (math.exp(-d / sc) - math.exp(-beta / sc))


@jit
def law_B_inverse(law, s, sc, beta, z):
    if not z > 0:
        return beta
    if law == 0:
        d = 1.0 / math.sqrt(z / s + 1.0 / (beta * beta))
    elif law == 1:
        d = beta * (1.0 - z / s)
    else:
        d = -sc * math.log(max(z / s + math.exp(-beta / sc), 5e-324))
    if d < 0.0:
        d = 0.0
    if d > beta:
        d = beta
    return d


@jit
def antiderivative(law, s, beta, h, t):
    if law == 0:
        return s * (math.atan(t / h) / h - t / (beta * beta))
    r = math.sqrt(h * h + t * t)
    tail = h * h * math.asinh(t / h) if h > 0 else 0.0
    return s * (t - (t * r + tail) / (2.0 * beta))


@jit
def segment_integral(law, s, sc, beta, h, t0, t1, qx, qw):
    if law == 0 or law == 1:
        return antiderivative(law, s, beta, h, t1) - antiderivative(law, s, beta, h, t0)
    hh = max(h, 1e-12 * beta)
    u0 = math.asinh(t0 / hh)
    u1 = math.asinh(t1 / hh)
    span = u1 - u0
    out = 0.0
    for q in range(qx.size):
        u = u0 + qx[q] * span
        rho = hh * (0.5 * (math.exp(u) + math.exp(-u)))
        out = out + qw[q] * (law_B(law, s, sc, beta, rho) * rho)
    return out * span


@jit
def arc_integral(law, s, sc, beta, R, rho, h, qx, qw):
    rho = max(rho, 1e-9 * R)
    hh = max(h, 1e-12 * beta)
    four = 4.0 * R * rho
    sm = min(math.sqrt((beta * beta - h * h) / four), 1.0)
    half = math.sqrt(0.5)
    s1 = min(sm, half)
    root = math.sqrt(four)
    u1 = math.asinh(root * s1 / hh)
    total = 0.0
    for q in range(qx.size):
        u = qx[q] * u1
        eu = math.exp(u)
        sh = 0.5 * (eu - 1.0 / eu)
        ch = 0.5 * (eu + 1.0 / eu)
        dist = hh * ch
        sn = hh * sh / root
        cs = math.sqrt(max(1.0 - sn * sn, 0.0))
        jac = 2.0 * hh * ch / (root * cs)
        total = total + qw[q] * (law_B(law, s, sc, beta, dist) * jac)
    total = total * u1
    if sm > half:
        phim = 2.0 * math.asin(sm)
        span = phim - 0.5 * PI
        acc = 0.0
        for q in range(qx.size):
            phi = 0.5 * PI + qx[q] * span
            sn = math.sin(0.5 * phi)
            dist = math.sqrt(h * h + four * sn * sn)
            acc = acc + qw[q] * law_B(law, s, sc, beta, dist)
        total = total + acc * span
    return 2.0 * R * total


@jit
def boundary_reading(fp, ip, edges, qx, qw, sx, sy):
    beta = fp[F_EB]
    law = ip[I_EL]
    s = fp[F_ES]
    sc = fp[F_ESC]
    if ip[I_SHAPE] == 1:
        rho = math.sqrt(sx * sx + sy * sy)
        h = abs(fp[F_DR] - rho)
        if h < beta:
            return arc_integral(law, s, sc, beta, fp[F_DR], rho, h, qx, qw)
        return 0.0
    z = 0.0
    for k in range(edges.shape[0]):
        px = edges[k, 0] - sx
        py = edges[k, 1] - sy
        ux = edges[k, 2]
        uy = edges[k, 3]
        ta = px * ux + py * uy
        tb = ta + edges[k, 4]
        h = abs(px * uy - py * ux)
        v = 0.0
        if h < beta:
            T = math.sqrt(beta * beta - h * h)
            lo = max(ta, -T)
            hi = min(tb, T)
            if lo < hi:
                v = segment_integral(law, s, sc, beta, h, lo, hi, qx, qw)
        z = z + v
    return z


@jit
def step_bound(fp, ip, K, c):
    r = fp[F_R]
    dm = fp[F_DM]
    if K == INF:
        return dm
    disc = K * K - r * r * (1.0 - c * c)
    sq = math.sqrt(max(disc, 0.0))
    hi = r * c + sq
    ok = K >= 0 and disc >= 0 and hi > 0
    if ip[I_LOWER] == 1:
        ok = ok and (r * c - sq) <= dm
    if ok:
        return min(hi, dm)
    return 0.0


@jit
def pair_bound(ip, za, zb, Fa, Fb):
    if ip[I_BRACKET] == 0:
        if za > zb:
            return Fa
        if zb > za:
            return Fb
    return min(Fa, Fb)


@jit
def dist_avo(fp, ip, sens, zr, K, theta):
    p = zr.size
    phi = sens[S_PHI]
    # searchsorted(phi, theta, side="right") - 1
    j = -1
    for k in range(p):
        if phi[k] <= theta:
            j = k
    if j < 0:
        j = p - 1
    j1 = (j + 1) % p
    Fj = step_bound(fp, ip, K[j], math.cos(theta - phi[j]))
    if phi[j] == theta and ip[I_ONSENSOR] == 1:
        return Fj
    Fj1 = step_bound(fp, ip, K[j1], math.cos(theta - phi[j1]))
    val = pair_bound(ip, zr[j], zr[j1], Fj, Fj1)
    if phi[j] == theta:
        jm = j - 1 if j > 0 else p - 1
        Fjm = step_bound(fp, ip, K[jm], math.cos(theta - phi[jm]))
        return min(pair_bound(ip, zr[jm], zr[j], Fjm, Fj), val)
    return val


@jit
def cap_halfwidth(fp, ip, K):
    r = fp[F_R]
    dm = fp[F_DM]
    if not (K >= 0 and K < INF):
        return -1.0
    c1 = (dm * dm + r * r - K * K) / (2.0 * dm * r)
    if ip[I_LOWER] == 0:
        c2 = math.sqrt(max(1.0 - (K * K) / (r * r), 0.0))
        cs = min(c1, max(dm / r, c2))
    else:
        cs = c1
    if cs > 1.0:
        return -1.0
    if cs <= -1.0:
        return PI
    w = math.acos(min(max(cs, -1.0), 1.0)) - CAP_SHRINK
    return max(w, 0.0)


@jit
def insertion_sort(a, n):
    for i in range(1, n):
        v = a[i]
        j = i - 1
        while j >= 0 and a[j] > v:
            a[j + 1] = a[j]
            j -= 1
        a[j + 1] = v


@jit
def pick_tie(mode, C, val, best, cand, center, uu):
    """The candidate a deterministic tie rule takes among those of value ``best``: ``center``
    (mode 1) the one nearest the arc's centre, ``first`` (mode 2) the first counter-clockwise."""
    pick = 0
    bk = INF
    for c in range(C):
        if val[c] == best:
            if mode == 1:
                key = abs(wrap(cand[c] - center + PI) - PI)
            else:
                key = uu[c]
            if key < bk:
                bk = key
                pick = c
    return pick


@jit
def argmax_heading(fp, ip, sens, zr, K, start, width, center, u_arg, cand, uu, val, us, w):
    p = zr.size
    C = n_candidates(ip, p)
    for k in range(p):
        w[k] = cap_halfwidth(fp, ip, K[k])
    phi = sens[S_PHI]
    cand[0] = center
    cand[1] = start
    cand[2] = wrap(start + width)
    for k in range(p):
        cand[3 + k] = phi[k]
        cand[3 + p + k] = wrap(phi[k] - w[k])
        cand[3 + 2 * p + k] = wrap(phi[k] + w[k])
        if C > 3 + 3 * p:
            cand[3 + 3 * p + k] = wrap(phi[k] - BESIDE)
            cand[3 + 4 * p + k] = wrap(phi[k] + BESIDE)
    best = -1.0
    for c in range(C):
        u = wrap(cand[c] - start)
        if c == 1:
            u = 0.0
        elif c == 2:
            u = width
        uu[c] = u
        ok = u <= width
        if c >= 3 + p and c < 3 + 3 * p:
            ok = ok and w[(c - 3 - p) % p] >= 0
        if ok:
            v = dist_avo(fp, ip, sens, zr, K, cand[c])
        else:
            v = -1.0
        val[c] = v
        if v > best:
            best = v
    mode = ip[I_TIES]
    if mode != 0:
        return cand[pick_tie(mode, C, val, best, cand, center, uu)], best
    if best <= 0:
        return wrap(start + u_arg * width), best
    # uniform over the maximisers: segments between sorted candidates
    for c in range(C):
        us[c] = uu[c] if val[c] >= 0 else 0.0
    insertion_sort(us, C)
    total = 0.0
    for c in range(C - 1):
        ln = us[c + 1] - us[c]
        seg = 0.0
        if ln > 0:
            mid = wrap(start + 0.5 * (us[c + 1] + us[c]))
            if dist_avo(fp, ip, sens, zr, K, mid) == best:
                seg = ln
        total = total + seg
        val[c] = seg
    if total > 0:
        target = u_arg * total
        cum = 0.0
        k = -1
        count = 0
        for c in range(C - 1):
            cum = cum + val[c]
            if cum <= target:
                count += 1
        k = min(count, C - 2)
        kk = -1
        for c in range(k, C - 1):
            if val[c] > 0:
                kk = c
                break
        if kk < 0:
            for c in range(C - 2, -1, -1):
                if val[c] > 0:
                    kk = c
                    break
        before = 0.0
        cum = 0.0
        for c in range(kk):
            cum = cum + val[c]
        if kk > 0:
            before = cum
        theta = wrap(start + us[kk] + min(target - before, val[kk]))
        return theta, min(best, dist_avo(fp, ip, sens, zr, K, theta))
    # isolated maximisers: recompute which candidates attain best
    n_m = 0
    for c in range(C):
        u = wrap(cand[c] - start)
        if c == 1:
            u = 0.0
        elif c == 2:
            u = width
        ok = u <= width
        if c >= 3 + p and c < 3 + 3 * p:
            ok = ok and w_valid(fp, ip, K[(c - 3 - p) % p])
        v = dist_avo(fp, ip, sens, zr, K, cand[c]) if ok else -1.0
        if v == best:
            us[n_m] = u
            n_m += 1
    insertion_sort(us, n_m)
    distinct = 0
    for c in range(n_m):
        if c == 0 or us[c] != us[c - 1]:
            distinct += 1
    pick = min(int(math.floor(u_arg * distinct)), distinct - 1)
    seen = -1
    for c in range(n_m):
        if c == 0 or us[c] != us[c - 1]:
            seen += 1
            if seen == pick:
                theta = wrap(start + us[c])
                return theta, min(best, dist_avo(fp, ip, sens, zr, K, theta))
    theta = wrap(start + us[0])
    return theta, min(best, dist_avo(fp, ip, sens, zr, K, theta))


@jit
def n_candidates(ip, p):
    """Argmax candidates: centre, both ends, sensors, d_max-range edges (and beside each sensor)."""
    return 3 + 5 * p if ip[I_ONSENSOR] == 0 else 3 + 3 * p


@jit
def w_valid(fp, ip, K):
    return cap_halfwidth(fp, ip, K) >= 0


@jit
def angdist(a, b):
    return abs(wrap(a - b + PI) - PI)


@jit
def select_branch(fp, ip, sens, tpar, zg, gdom, ze):
    """Algorithm 1's branch and its arc ``Theta`` (Eq. 12 or Eq. 9) from the static readings."""
    p = zg.size
    ke = 0
    kg = 0
    for k in range(1, p):
        if ze[k] > ze[ke]:
            ke = k
        if zg[k] > zg[kg]:
            kg = k
    Ze = ze[ke]
    Zg = zg[kg]
    gstar = gdom[kg]
    Ig = tpar[gstar, T_I]
    Ie = fp[F_EI]
    trig_e = Ze >= Ie and Ze > 0
    trig_g = Zg >= Ig and Zg > 0
    avoid = trig_e or trig_g
    attract = (not avoid) and Zg > 0
    walk = (not avoid) and (not attract)
    branch = 0 if avoid else (1 if attract else 2)
    ratio_e = Ze / Ie
    ratio_g = Zg / Ig
    use_e = trig_e and ((not trig_g) or ratio_e >= ratio_g)
    kk = ke if use_e else kg
    start = sens[S_AVS, kk]
    width = sens[S_W, kk]
    center = sens[S_AVC, kk]
    if ip[I_CONFLICT] == 0 and trig_e and trig_g:
        a1 = sens[S_AVS, ke]
        w1 = sens[S_W, ke]
        a2 = sens[S_AVS, kg]
        w2 = sens[S_W, kg]
        u2 = wrap(a2 - a1)
        u1 = wrap(a1 - a2)
        if u2 <= w1:
            s2 = a2
            ww = min(w2, w1 - u2)
        elif u1 <= w2:
            s2 = a1
            ww = min(w1, w2 - u1)
        else:
            s2 = a1
            ww = -1.0
        if ww >= 0:
            start = s2
            width = ww
            center = wrap(s2 + 0.5 * ww)
    if attract:
        start = sens[S_ATS, kg]
        width = sens[S_W, kg]
        center = sens[S_ATC, kg]
    return avoid, attract, walk, branch, start, width, center, kg, gstar, Zg


@jit
def attract_dg(fp, sens, tpar, kg, gstar, Zg):
    """``d_g``, the closest virtual source of Eq. 6 from the strongest target sensor."""
    r = fp[F_R]
    dk = law_B_inverse(int(tpar[gstar, T_LAW]), tpar[gstar, T_STR], tpar[gstar, T_SC], tpar[gstar, T_BETA], Zg)
    ca = sens[S_CA, kg]
    sa = sens[S_SA, kg]
    return r * ca + math.sqrt(max(dk * dk - r * r * (sa * sa), 0.0))


@jit
def attract_step(fp, ip, sens, kg, dg, theta):
    """``DistAttractTarget(theta)``, Eq. 8 (the arithmetic of ``numpy_path.dist_attract_target``)."""
    dm = fp[F_DM]
    if ip[I_ATTRACT] == 0:
        worst = max(angdist(theta, sens[S_ALO, kg]), angdist(theta, sens[S_AHI, kg]))
        c = math.cos(worst)
        v = 0.0 if worst >= HALF_PI else min(2.0 * dg * c, dm)
    else:
        c = math.cos(theta - sens[S_PHI, kg])
        v = min(2.0 * dg * c, dm)
    return max(v, 0.0)


@jit
def decide(fp, ip, sens, tpar, zr, zg, gdom, ze, K, u_theta, u_tie, u_arg, cand, uu, val, us, w):
    p = zr.size
    dm = fp[F_DM]
    zero_no_source = ip[I_ZERO] == 0
    for k in range(p):
        d = law_B_inverse(ip[I_LR], fp[F_SR], fp[F_SCR], fp[F_BR], zr[k])
        Kk = d - fp[F_RS] - dm
        if zero_no_source and not zr[k] > 0:
            Kk = INF
        K[k] = Kk
    avoid, attract, walk, branch, start, width, center, kg, gstar, Zg = select_branch(fp, ip, sens, tpar, zg, gdom, ze)
    theta = 0.0
    d = 0.0
    if avoid or attract:
        if width >= 0:
            theta, d = argmax_heading(fp, ip, sens, zr, K, start, width, center, u_arg, cand, uu, val, us, w)
        else:
            theta = center
            d = 0.0
    if attract:
        dg = attract_dg(fp, sens, tpar, kg, gstar, Zg)
        d = min(d, attract_step(fp, ip, sens, kg, dg, theta))
    if walk:
        theta = u_theta * TWO_PI
        d = dist_avo(fp, ip, sens, zr, K, theta)
    if (attract or walk) and d <= fp[F_MIN]:
        k = fallback_first(ip, zr, u_tie)
        theta = sens[S_PHI, k]
        d = dist_avo(fp, ip, sens, zr, K, theta)
        branch += 3
    return theta, d, branch


@jit
def fallback_first(ip, zr, u_tie):
    """The weakest robot-signal sensor: the first (``fallback_ties = "first"``) or a uniform one."""
    p = zr.size
    if ip[I_FBTIES] == 0:
        k = 0
        for q in range(1, p):
            if zr[q] < zr[k]:
                k = q
        return k
    lo = zr[0]
    for q in range(1, p):
        if zr[q] < lo:
            lo = zr[q]
    count = 0
    for q in range(p):
        if zr[q] == lo:
            count += 1
    pick = min(int(math.floor(u_tie * count)), count - 1)
    seen = -1
    for q in range(p):
        if zr[q] == lo:
            seen += 1
            if seen == pick:
                return q
    return 0


# ------------------------------------------------------------------------------------
# The certificates (robot_avoidance = "reciprocal" or "certificate"): docs/algorithm.md, "The corrected controller".
# The arithmetic of numpy_path.cert_geometry, cert_distance, safe_step, cert_argmax, cert_fallback.


@jit
def cert_geometry(fp, ip, sens, zr, ox, oy, rad, cx, cy):
    """The disks ``D(c, r_r^safe)`` and ``D(A_k, delta_k)`` in the robot's frame, and the corners
    of ``F`` (pairwise circle intersections outside every other open disk); returns their number."""
    p = zr.size
    r = fp[F_R]
    ox[0] = 0.0
    oy[0] = 0.0
    rad[0] = fp[F_RS]
    for k in range(p):
        ox[k + 1] = r * sens[S_CPHI, k]
        oy[k + 1] = r * sens[S_SPHI, k]
        rad[k + 1] = law_B_inverse(ip[I_LR], fp[F_SR], fp[F_SCR], fp[F_BR], zr[k])
    return cert_corners(ox, oy, rad, fp[F_CTOL], cx, cy)


@jit
def cert_corners(ox, oy, rad, tol, cx, cy):
    """The corners of ``F`` for the open disks ``D((ox, oy), rad)``; returns their number."""
    M = ox.size
    n = 0
    for i in range(M):
        for j in range(i + 1, M):
            x1 = ox[i]
            y1 = oy[i]
            r1 = rad[i]
            dx = ox[j] - x1
            dy = oy[j] - y1
            r2 = rad[j]
            D2 = dx * dx + dy * dy
            D = math.sqrt(D2)
            if not (D > 0 and D <= r1 + r2 + tol and D >= abs(r1 - r2) - tol):
                continue
            a = (r1 * r1 - r2 * r2 + D2) / (2.0 * D)
            h = math.sqrt(max(r1 * r1 - a * a, 0.0))
            ux = dx / D
            uy = dy / D
            bx = x1 + a * ux
            by = y1 + a * uy
            for side in range(2):
                if side == 0:
                    qx = bx - h * uy
                    qy = by + h * ux
                else:
                    qx = bx + h * uy
                    qy = by - h * ux
                ok = True
                for m in range(M):
                    if m == i or m == j:
                        continue
                    ex = qx - ox[m]
                    ey = qy - oy[m]
                    if math.sqrt(ex * ex + ey * ey) < rad[m] - tol:
                        ok = False
                        break
                if ok:
                    cx[n] = qx
                    cy[n] = qy
                    n += 1
    return n


@jit
def cert_distance(fp, ox, oy, rad, cx, cy, n, px, py):
    """``dist(c', F)`` for ``c' = (px, py)`` in the robot's frame (0 outside ``U``)."""
    return cert_distance_tol(ox, oy, rad, cx, cy, n, px, py, fp[F_CTOL])


@jit
def cert_distance_tol(ox, oy, rad, cx, cy, n, px, py, tol):
    """``dist(c', F)`` with boundary tolerance ``tol``."""
    M = ox.size
    covered = False
    for m in range(M):
        dx = px - ox[m]
        dy = py - oy[m]
        if math.sqrt(dx * dx + dy * dy) < rad[m]:
            covered = True
            break
    if not covered:
        return 0.0
    best = INF
    for q in range(n):
        ex = cx[q] - px
        ey = cy[q] - py
        dd = math.sqrt(ex * ex + ey * ey)
        if dd < best:
            best = dd
    for i in range(M):
        dx = px - ox[i]
        dy = py - oy[i]
        L = math.sqrt(dx * dx + dy * dy)
        dn = abs(rad[i] - L)
        if not dn < best:
            continue
        if L > 0:
            sc = rad[i] / L
            qx = ox[i] + sc * dx
            qy = oy[i] + sc * dy
        else:
            qx = ox[i] + rad[i]
            qy = oy[i]
        ok = True
        for m in range(M):
            if m == i:
                continue
            ex = qx - ox[m]
            ey = qy - oy[m]
            if math.sqrt(ex * ex + ey * ey) < rad[m] - tol:
                ok = False
                break
        if ok:
            best = dn
    if best == INF:
        return 0.0
    return best


@jit
def target_geometry(fp, sens, tpar, zg, ox, oy, rad, cx, cy):
    """The target certificate's disks ``D(c, min r_g^safe)``, ``D(A_k, delta^g_k)`` and the corners
    of ``F_g``; returns their number (numpy_path.target_geometry)."""
    p = zg.size
    r = fp[F_R]
    ox[0] = 0.0
    oy[0] = 0.0
    rad[0] = fp[F_TRS]
    for k in range(p):
        ox[k + 1] = r * sens[S_CPHI, k]
        oy[k + 1] = r * sens[S_SPHI, k]
        v = INF
        for g in range(tpar.shape[0]):
            v = min(v, law_B_inverse(int(tpar[g, T_LAW]), tpar[g, T_STR], tpar[g, T_SC], tpar[g, T_BETA], zg[k]))
        rad[k + 1] = v
    return cert_corners(ox, oy, rad, fp[F_TTOL], cx, cy)


@jit
def line_source(law, s, sc, beta, h, qx, qw):
    """``L_e(h)``, one infinite straight edge at perpendicular distance ``h >= 0`` (signals.line_source)."""
    if not h < beta:
        return 0.0
    T = math.sqrt(beta * beta - h * h)
    return segment_integral(law, s, sc, beta, h, -T, T, qx, qw)


@jit
def support(bx, by, be, ux, uy):
    """``max_i (P_i . u + e_i)``: the support function of the hull of the disks at ``u``."""
    s = -INF
    for m in range(bx.size):
        v = bx[m] * ux + by[m] * uy + be[m]
        if v > s:
            s = v
    return s


@jit
def boundary_geometry(fp, ip, sens, ze, qx, qw, bx, by, be, ux, uy, sup):
    """The boundary certificate's disks and the step-independent directions of its hull test
    (numpy_path.boundary_geometry); returns the number of directions."""
    p = ze.size
    M = p + 1
    r = fp[F_R]
    beta = fp[F_EB]
    rs = fp[F_ERS]
    bx[0] = 0.0
    by[0] = 0.0
    be[0] = rs
    for k in range(p):
        if ip[I_BSENS] == 1:
            bx[k + 1] = r * sens[S_CPHI, k]
            by[k + 1] = r * sens[S_SPHI, k]
            lo = beta
            if ze[k] > 0:
                lo = 0.0
                hi = beta
                for _ in range(BND_BISECT):
                    mid = 0.5 * (lo + hi)
                    if line_source(ip[I_EL], fp[F_ES], fp[F_ESC], beta, mid, qx, qw) >= ze[k]:
                        lo = mid
                    else:
                        hi = mid
            be[k + 1] = lo * (1.0 - BND_SHRINK)
        else:
            bx[k + 1] = 0.0
            by[k + 1] = 0.0
            be[k + 1] = rs
    nd = 0
    for i in range(M):
        for j in range(i + 1, M):
            wx = bx[i] - bx[j]
            wy = by[i] - by[j]
            L = math.sqrt(wx * wx + wy * wy)
            if not L > 0:
                continue
            c = (be[j] - be[i]) / L
            if not abs(c) <= 1.0 + 1e-12:
                continue
            c = min(max(c, -1.0), 1.0)
            sn = math.sqrt(max(1.0 - c * c, 0.0))
            hx = wx / L
            hy = wy / L
            ux[nd] = c * hx - sn * hy
            uy[nd] = c * hy + sn * hx
            ux[nd + 1] = c * hx + sn * hy
            uy[nd + 1] = c * hy - sn * hx
            nd += 2
    for q in range(4):
        ux[nd + q] = (1.0, 0.0, -1.0, 0.0)[q]
        uy[nd + q] = (0.0, 1.0, 0.0, -1.0)[q]
    nd += 4
    for q in range(nd):
        sup[q] = support(bx, by, be, ux[q], uy[q])
    return nd


@jit
def boundary_margin(fp, bx, by, be, ux, uy, sup, nd, px, py):
    """``min_u g(u)`` of the hull test for ``c' = (px, py)`` (numpy_path.boundary_margin)."""
    rs = fp[F_ERS]
    best = INF
    for q in range(nd):
        g = sup[q] - (px * ux[q] + py * uy[q] + rs)
        if g < best:
            best = g
    for i in range(bx.size):
        vx = bx[i] - px
        vy = by[i] - py
        L = math.sqrt(vx * vx + vy * vy)
        if not L > 0:
            continue
        wx = -vx / L
        wy = -vy / L
        g = support(bx, by, be, wx, wy) - (px * wx + py * wy + rs)
        if g < best:
            best = g
    return best


@jit
def make_certs(fp, ip, sens, tpar, zr, zg, ze, qx, qw):
    """The certificates ``SafeStep`` checks (only those the options ask for are computed)."""
    p = zr.size
    M = p + 1
    ox = np.zeros(M)
    oy = np.zeros(M)
    rad = np.zeros(M)
    cx = np.empty(M * p)
    cy = np.empty(M * p)
    n = 0
    if ip[I_ROBOT] >= 1:
        n = cert_geometry(fp, ip, sens, zr, ox, oy, rad, cx, cy)
    tox = np.zeros(M)
    toy = np.zeros(M)
    trad = np.zeros(M)
    tcx = np.empty(M * p)
    tcy = np.empty(M * p)
    tn = 0
    if ip[I_TARGET] == 1:
        tn = target_geometry(fp, sens, tpar, zg, tox, toy, trad, tcx, tcy)
    bx = np.zeros(M)
    by = np.zeros(M)
    be = np.zeros(M)
    bux = np.empty(M * p + 4)
    buy = np.empty(M * p + 4)
    bsup = np.empty(M * p + 4)
    nd = 0
    if ip[I_BOUND] == 1:
        nd = boundary_geometry(fp, ip, sens, ze, qx, qw, bx, by, be, bux, buy, bsup)
    return (ox, oy, rad, cx, cy, n, tox, toy, trad, tcx, tcy, tn, bx, by, be, bux, buy, bsup, nd)


@jit
def safe_step(fp, ip, sens, zr, K, geo, theta, cap):
    """``SafeStep(theta, cap)``: the largest ``cap m / 8``, ``m = 8 .. 1``, passing every certificate
    asked for (robots: reciprocal, worst-case, or Eq. 14 with ``robot_avoidance = "eq14"``; targets;
    boundary), else 0."""
    ox, oy, rad, cx, cy, n, tox, toy, trad, tcx, tcy, tn, bx, by, be, bux, buy, bsup, nd = geo
    if not cap > 0:
        return 0.0
    ct = math.cos(theta)
    st = math.sin(theta)
    bound = INF
    if ip[I_ROBOT] == 0:
        bound = dist_avo(fp, ip, sens, zr, K, theta)
    for m in range(CERT_LEVELS, 0, -1):
        d = cap * m / CERT_LEVELS
        px = d * ct
        py = d * st
        if ip[I_ROBOT] == 1:
            if not cert_distance_tol(ox, oy, rad, cx, cy, n, px, py, fp[F_CTOL]) >= fp[F_CERT]:
                continue
        elif ip[I_ROBOT] == 2:
            # the reciprocal certificate: dist(c + 2 s, F) >= sqrt((r_r^safe)^2 + 4 |s|^2)
            need = math.sqrt(fp[F_RS] * fp[F_RS] + 4.0 * d * d) * (1.0 + CERT_MARGIN)
            if not cert_distance_tol(ox, oy, rad, cx, cy, n, 2.0 * px, 2.0 * py, fp[F_CTOL]) >= need:
                continue
        elif not d <= bound:
            continue
        if ip[I_TARGET] == 1:
            if not cert_distance_tol(tox, toy, trad, tcx, tcy, tn, px, py, fp[F_TTOL]) >= fp[F_TCERT]:
                continue
        if ip[I_BOUND] == 1:
            if not boundary_margin(fp, bx, by, be, bux, buy, bsup, nd, px, py) >= fp[F_BEPS]:
                continue
        return d
    return 0.0


@jit
def cert_argmax(fp, ip, sens, zr, K, geo, start, width, center, u_arg, attract, kg, dg):
    """The certificate's heading in ``[start, start + width]`` and its ``SafeStep``. Alg. 1 lines 2, 5."""
    p = sens.shape[1]
    C = 3 + CERT_INTERIOR + p
    cand = np.empty(C)
    uu = np.empty(C)
    val = np.empty(C)
    cand[0] = center
    cand[1] = start
    cand[2] = wrap(start + width)
    for q in range(CERT_INTERIOR):
        cand[3 + q] = wrap(start + width * ((q + 1) / (CERT_INTERIOR + 1.0)))
    for k in range(p):
        cand[3 + CERT_INTERIOR + k] = sens[S_PHI, k]
    best = -1.0
    for c in range(C):
        u = wrap(cand[c] - start)
        if c == 1:
            u = 0.0
        elif c == 2:
            u = width
        uu[c] = u
        v = -1.0
        if u <= width:
            cap = attract_step(fp, ip, sens, kg, dg, cand[c]) if attract else fp[F_DM]
            v = safe_step(fp, ip, sens, zr, K, geo, cand[c], cap)
        val[c] = v
        if v > best:
            best = v
    mode = ip[I_TIES]
    if mode != 0:
        return cand[pick_tie(mode, C, val, best, cand, center, uu)], best
    # uniform over the distinct tied headings, ordered by offset along the arc (then index)
    idx = np.empty(C, dtype=np.int64)
    cnt = 0
    for c in range(C):
        if val[c] == best:
            j = cnt
            while j > 0 and uu[idx[j - 1]] > uu[c]:
                idx[j] = idx[j - 1]
                j -= 1
            idx[j] = c
            cnt += 1
    distinct = 0
    for q in range(cnt):
        if q == 0 or uu[idx[q]] != uu[idx[q - 1]]:
            distinct += 1
    pick = min(int(math.floor(u_arg * distinct)), distinct - 1)
    seen = -1
    for q in range(cnt):
        if q == 0 or uu[idx[q]] != uu[idx[q - 1]]:
            seen += 1
            if seen == pick:
                return cand[idx[q]], val[idx[q]]
    return cand[idx[0]], val[idx[0]]


@jit
def cert_fallback(fp, ip, sens, zr, K, geo, u_tie, u_theta, attract):
    """Sensor directions by increasing reading (ties ``fallback_ties``): the first with a positive
    ``SafeStep``; else the ``FALLBACK_HEADINGS - 1`` headings on from the weakest, the first with a
    positive ``SafeStep``; else, on the attraction branch, the random-walk heading ``2 pi u_theta``
    if its ``SafeStep`` is positive; else the weakest with ``d = 0``. Lines 7-10, 14-17."""
    p = zr.size
    k0 = 0 if ip[I_FBTIES] == 0 else fallback_first(ip, zr, u_tie)
    used = np.zeros(p, dtype=np.bool_)
    first = -1
    for _ in range(p):
        b = -1
        for k in range(p):
            if used[k]:
                continue
            if b < 0 or zr[k] < zr[b] or (zr[k] == zr[b] and (k - k0) % p < (b - k0) % p):
                b = k
        used[b] = True
        if first < 0:
            first = b
        dd = safe_step(fp, ip, sens, zr, K, geo, sens[S_PHI, b], fp[F_DM])
        if dd > 0:
            return sens[S_PHI, b], dd
    base = sens[S_PHI, first]
    for j in range(1, FALLBACK_HEADINGS):
        th = wrap(base + TWO_PI * j / FALLBACK_HEADINGS)
        dd = safe_step(fp, ip, sens, zr, K, geo, th, fp[F_DM])
        if dd > 0:
            return th, dd
    if attract:
        th = u_theta * TWO_PI
        dd = safe_step(fp, ip, sens, zr, K, geo, th, fp[F_DM])
        if dd > 0:
            return th, dd
    return sens[S_PHI, first], 0.0


@jit
def decide_cert(fp, ip, sens, tpar, zr, zg, gdom, ze, u_theta, u_tie, u_arg, qx, qw):
    """Algorithm 1 with every ``DistAvoDynObs`` replaced by the certificates' ``SafeStep``."""
    p = zr.size
    K = np.empty(p)
    for k in range(p):
        dk = law_B_inverse(ip[I_LR], fp[F_SR], fp[F_SCR], fp[F_BR], zr[k])
        Kk = dk - fp[F_RS] - fp[F_DM]
        if ip[I_ZERO] == 0 and not zr[k] > 0:
            Kk = INF
        K[k] = Kk
    geo = make_certs(fp, ip, sens, tpar, zr, zg, ze, qx, qw)
    avoid, attract, walk, branch, start, width, center, kg, gstar, Zg = select_branch(fp, ip, sens, tpar, zg, gdom, ze)
    theta = 0.0
    d = 0.0
    dg = 0.0
    if attract:
        dg = attract_dg(fp, sens, tpar, kg, gstar, Zg)
    if avoid or attract:
        if width >= 0:
            theta, d = cert_argmax(fp, ip, sens, zr, K, geo, start, width, center, u_arg, attract, kg, dg)
        else:
            theta = center
    if walk:
        theta = u_theta * TWO_PI
        d = safe_step(fp, ip, sens, zr, K, geo, theta, fp[F_DM])
    if (attract or walk) and d <= fp[F_MIN]:
        theta, d = cert_fallback(fp, ip, sens, zr, K, geo, u_tie, u_theta, attract)
        branch += 3
    return theta, d, branch


@jit
def gather(cell_start, cell_items, e, cx, cy, nx, ny, skip, out):
    """Robots in the 3x3 cells around (cx, cy), ascending; -1 when more than ``out`` holds."""
    cnt = 0
    for ax in range(max(cx - 1, 0), min(cx + 2, nx)):
        for ay in range(max(cy - 1, 0), min(cy + 2, ny)):
            c = ax * ny + ay
            for q in range(cell_start[e, c], cell_start[e, c + 1]):
                j = cell_items[e, q]
                if j == skip:
                    continue
                if cnt >= out.size:
                    return -1
                out[cnt] = j
                cnt += 1
    for i in range(1, cnt):
        v = out[i]
        j = i - 1
        while j >= 0 and out[j] > v:
            out[j + 1] = out[j]
            j -= 1
        out[j + 1] = v
    return cnt


@jit
def cell_of(fp, ip, x, y):
    cx = int(math.floor((x - fp[F_GX]) / fp[F_CELL])) + 1
    cy = int(math.floor((y - fp[F_GY]) / fp[F_CELL])) + 1
    cx = min(max(cx, 0), ip[I_NX] - 1)
    cy = min(max(cy, 0), ip[I_NY] - 1)
    return cx, cy


@jit
def build_grid(fp, ip, pos, e, cell_start, cell_items, cell_fill):
    n = pos.shape[1]
    nc = ip[I_NX] * ip[I_NY]
    for c in range(nc + 1):
        cell_start[e, c] = 0
    for i in range(n):
        cx, cy = cell_of(fp, ip, pos[e, i, 0], pos[e, i, 1])
        cell_start[e, cx * ip[I_NY] + cy + 1] += 1
    for c in range(nc):
        cell_start[e, c + 1] += cell_start[e, c]
    for c in range(nc):
        cell_fill[e, c] = cell_start[e, c]
    for i in range(n):
        cx, cy = cell_of(fp, ip, pos[e, i, 0], pos[e, i, 1])
        c = cx * ip[I_NY] + cy
        cell_items[e, cell_fill[e, c]] = i
        cell_fill[e, c] += 1


@jit
def robot_phase(qq, s, t, fp, ip, sens, tpar, tc, edges, qx, qw,
              pos, gam, stopped, active, last_d, enc_at, done, end_step, period, offset,
              path, deadlock, coll, minclr, first, first_margin, branch_count,
              u_theta, u_tie, u_arg, mult, margins, positions, headings,
              cell_start, cell_items, cell_fill, nbr,
              zr_s, zg_s, gd_s, ze_s, K_s, cand_s, uu_s, val_s, us_s, w_s, theta_s, d_s, br_s, sched_s):
    """Sense (Eq. 2, 3) and decide (Alg. 1) for robot ``qq`` of the flattened batch."""
    n = pos.shape[1]
    p = sens.shape[1]
    m = tc.shape[0]
    r = fp[F_R]
    use_grid = ip[I_GRID] == 1
    tid = nb.get_thread_id()
    e = qq // n
    i = qq % n
    live = (not done[e]) and (not stopped[e, i])
    sch = live and (t - 1 >= offset[e, i]) and ((t - 1 - offset[e, i]) % period[e, i] == 0)
    sched_s[qq] = sch
    theta_s[qq] = 0.0
    d_s[qq] = 0.0
    if not sch:
        return
    x = pos[e, i, 0]
    y = pos[e, i, 1]
    cg = math.cos(gam[e, i])
    sg = math.sin(gam[e, i])
    # Sources that cannot reach any sensor (centre farther than beta + r_r, with a margin far
    # above rounding) contribute exactly 0 and are skipped; the sums keep source order.
    slack = 1e-7 * (1.0 + abs(x) + abs(y))
    reach = fp[F_BR] + r + slack
    reach2 = reach * reach
    row = nbr[tid]
    cnt = -1
    if use_grid:
        cx, cy = cell_of(fp, ip, x, y)
        cnt = gather(cell_start, cell_items, e, cx, cy, ip[I_NX], ip[I_NY], i, row)
    near = 0
    if cnt >= 0:
        for a in range(cnt):
            j = row[a]
            ddx = x - pos[e, j, 0]
            ddy = y - pos[e, j, 1]
            if ddx * ddx + ddy * ddy <= reach2:
                row[near] = j
                near += 1
    else:
        for j in range(n):
            if j == i:
                continue
            ddx = x - pos[e, j, 0]
            ddy = y - pos[e, j, 1]
            if ddx * ddx + ddy * ddy <= reach2:
                if near < row.size:
                    row[near] = j
                near += 1
    full = near > row.size
    zr = zr_s[tid]
    zg = zg_s[tid]
    gd = gd_s[tid]
    ze = ze_s[tid]
    sx_a = cand_s[tid]
    sy_a = uu_s[tid]
    for k in range(p):
        dx = cg * sens[S_CPHI, k] - sg * sens[S_SPHI, k]
        dy = sg * sens[S_CPHI, k] + cg * sens[S_SPHI, k]
        sx_a[k] = x + r * dx
        sy_a[k] = y + r * dy
        zr[k] = 0.0
        zg[k] = 0.0
        gd[k] = 0
        ze[k] = 0.0
        val_s[tid, k] = 0.0
    # robots, in index order
    if full:
        for j in range(n):
            if j == i:
                continue
            for k in range(p):
                ddx = sx_a[k] - pos[e, j, 0]
                ddy = sy_a[k] - pos[e, j, 1]
                dd = math.sqrt(ddx * ddx + ddy * ddy)
                if dd < fp[F_BR]:
                    zr[k] = zr[k] + law_B(ip[I_LR], fp[F_SR], fp[F_SCR], fp[F_BR], dd)
    else:
        for a in range(near):
            j = row[a]
            for k in range(p):
                ddx = sx_a[k] - pos[e, j, 0]
                ddy = sy_a[k] - pos[e, j, 1]
                dd = math.sqrt(ddx * ddx + ddy * ddy)
                if dd < fp[F_BR]:
                    zr[k] = zr[k] + law_B(ip[I_LR], fp[F_SR], fp[F_SCR], fp[F_BR], dd)
    # targets, in index order; val_s holds the best single contribution per sensor
    for g in range(m):
        if not active[e, g]:
            continue
        ddx = x - tc[g, 0]
        ddy = y - tc[g, 1]
        tr = tpar[g, T_BETA] + r + slack
        if ddx * ddx + ddy * ddy > tr * tr:
            continue
        for k in range(p):
            ddx = sx_a[k] - tc[g, 0]
            ddy = sy_a[k] - tc[g, 1]
            dd = math.sqrt(ddx * ddx + ddy * ddy)
            v = law_B(int(tpar[g, T_LAW]), tpar[g, T_STR], tpar[g, T_SC], tpar[g, T_BETA], dd)
            zg[k] = zg[k] + v
            if v > val_s[tid, k]:
                gd[k] = g
                val_s[tid, k] = v
    # boundary
    er = fp[F_EB] + r + slack
    if ip[I_SHAPE] == 1:
        hc = abs(fp[F_DR] - math.sqrt(x * x + y * y))
    else:
        hc = INF
        for q in range(edges.shape[0]):
            px = edges[q, 0] - x
            py = edges[q, 1] - y
            hc = min(hc, abs(px * edges[q, 3] - py * edges[q, 2]))
    if hc <= er:
        for k in range(p):
            ze[k] = boundary_reading(fp, ip, edges, qx, qw, sx_a[k], sy_a[k])
    if ip[I_NOISE] == 1:
        for k in range(p):
            zr[k] = zr[k] * mult[s, e, i, k, 0]
            zg[k] = zg[k] * mult[s, e, i, k, 1]
            ze[k] = ze[k] * mult[s, e, i, k, 2]
    if ip[I_ROBOT] >= 1 or ip[I_BOUND] == 1 or ip[I_TARGET] == 1:
        th, dd, br = decide_cert(fp, ip, sens, tpar, zr_s[tid], zg_s[tid], gd_s[tid], ze_s[tid],
                                 u_theta[s, e, i], u_tie[s, e, i], u_arg[s, e, i], qx, qw)
    else:
        th, dd, br = decide(fp, ip, sens, tpar, zr_s[tid], zg_s[tid], gd_s[tid], ze_s[tid], K_s[tid],
                            u_theta[s, e, i], u_tie[s, e, i], u_arg[s, e, i],
                            cand_s[tid], uu_s[tid], val_s[tid], us_s[tid], w_s[tid])
    theta_s[qq] = th
    d_s[qq] = dd
    br_s[qq] = br


@jit
def episode_phase(e, s, t, fp, ip, sens, tpar, tc, edges, qx, qw,
              pos, gam, stopped, active, last_d, enc_at, done, end_step, period, offset,
              path, deadlock, coll, minclr, first, first_margin, branch_count,
              u_theta, u_tie, u_arg, mult, margins, positions, headings,
              cell_start, cell_items, cell_fill, nbr,
              zr_s, zg_s, gd_s, ze_s, K_s, cand_s, uu_s, val_s, us_s, w_s, theta_s, d_s, br_s, sched_s):
    """Move (Eq. 1), then encapsulation (Eq. 4) and monitors for episode ``e`` at step ``t``."""
    n = pos.shape[1]
    use_grid = ip[I_GRID] == 1
    running = not done[e]
    any_sched = False
    moved = False
    acc = 0.0
    for i in range(n):
        qq = e * n + i
        live = running and not stopped[e, i]
        di = 0.0
        if sched_s[qq]:
            di = d_s[qq]
            any_sched = True
            br = br_s[qq]
            branch_count[e, br % 3] += 1
            if br >= 3:
                branch_count[e, 3] += 1
            if di <= 0:
                branch_count[e, 4] += 1
        elif live and ip[I_HOLD] == 1:
            di = last_d[e, i]
        if sched_s[qq]:
            last_d[e, i] = di
            gam[e, i] = wrap(gam[e, i] + theta_s[qq])
        c = math.cos(gam[e, i])
        sn = math.sin(gam[e, i])
        pos[e, i, 0] = pos[e, i, 0] + di * c
        pos[e, i, 1] = pos[e, i, 1] + di * sn
        acc = acc + di
        if di > 0:
            moved = True
    path[e] = path[e] + acc
    if any_sched and not moved:
        deadlock[e] += 1
    if use_grid:
        build_grid(fp, ip, pos, e, cell_start, cell_items, cell_fill)
    observe(fp, ip, tpar, tc, edges, pos, stopped, active, enc_at, done, end_step, coll, minclr,
            first, first_margin, margins, e, t, cell_start, cell_items, nbr[nb.get_thread_id()])
    if ip[I_TRACE] == 1:
        for i in range(n):
            positions[e, t, i, 0] = pos[e, i, 0]
            positions[e, t, i, 1] = pos[e, i, 1]
            headings[e, t, i] = gam[e, i]




@nb.njit(cache=True, error_model="numpy", parallel=True)
def run_episodes(t0, nsteps, fp, ip, sens, tpar, tc, edges, qx, qw,
              pos, gam, stopped, active, last_d, enc_at, done, end_step, period, offset,
              path, deadlock, coll, minclr, first, first_margin, branch_count,
              u_theta, u_tie, u_arg, mult, margins, positions, headings,
              cell_start, cell_items, cell_fill, nbr,
              zr_s, zg_s, gd_s, ze_s, K_s, cand_s, uu_s, val_s, us_s, w_s, theta_s, d_s, br_s, sched_s):
    """Steps ``t0+1 .. t0+nsteps``, one parallel task per episode (no barrier per step)."""
    E = pos.shape[0]
    n = pos.shape[1]
    for e in nb.prange(E):
        for s in range(nsteps):
            t = t0 + s + 1
            for i in range(n):
                robot_phase(e * n + i, s, t, fp, ip, sens, tpar, tc, edges, qx, qw,
              pos, gam, stopped, active, last_d, enc_at, done, end_step, period, offset,
              path, deadlock, coll, minclr, first, first_margin, branch_count,
              u_theta, u_tie, u_arg, mult, margins, positions, headings,
              cell_start, cell_items, cell_fill, nbr,
              zr_s, zg_s, gd_s, ze_s, K_s, cand_s, uu_s, val_s, us_s, w_s, theta_s, d_s, br_s, sched_s)
            episode_phase(e, s, t, fp, ip, sens, tpar, tc, edges, qx, qw,
              pos, gam, stopped, active, last_d, enc_at, done, end_step, period, offset,
              path, deadlock, coll, minclr, first, first_margin, branch_count,
              u_theta, u_tie, u_arg, mult, margins, positions, headings,
              cell_start, cell_items, cell_fill, nbr,
              zr_s, zg_s, gd_s, ze_s, K_s, cand_s, uu_s, val_s, us_s, w_s, theta_s, d_s, br_s, sched_s)


@nb.njit(cache=True, error_model="numpy", parallel=True)
def run_robots(t0, nsteps, fp, ip, sens, tpar, tc, edges, qx, qw,
              pos, gam, stopped, active, last_d, enc_at, done, end_step, period, offset,
              path, deadlock, coll, minclr, first, first_margin, branch_count,
              u_theta, u_tie, u_arg, mult, margins, positions, headings,
              cell_start, cell_items, cell_fill, nbr,
              zr_s, zg_s, gd_s, ze_s, K_s, cand_s, uu_s, val_s, us_s, w_s, theta_s, d_s, br_s, sched_s):
    """Steps ``t0+1 .. t0+nsteps``, robots in parallel within each step (for few, large episodes)."""
    E = pos.shape[0]
    n = pos.shape[1]
    for s in range(nsteps):
        t = t0 + s + 1
        for qq in nb.prange(E * n):
            robot_phase(qq, s, t, fp, ip, sens, tpar, tc, edges, qx, qw,
              pos, gam, stopped, active, last_d, enc_at, done, end_step, period, offset,
              path, deadlock, coll, minclr, first, first_margin, branch_count,
              u_theta, u_tie, u_arg, mult, margins, positions, headings,
              cell_start, cell_items, cell_fill, nbr,
              zr_s, zg_s, gd_s, ze_s, K_s, cand_s, uu_s, val_s, us_s, w_s, theta_s, d_s, br_s, sched_s)
        for e in nb.prange(E):
            episode_phase(e, s, t, fp, ip, sens, tpar, tc, edges, qx, qw,
              pos, gam, stopped, active, last_d, enc_at, done, end_step, period, offset,
              path, deadlock, coll, minclr, first, first_margin, branch_count,
              u_theta, u_tie, u_arg, mult, margins, positions, headings,
              cell_start, cell_items, cell_fill, nbr,
              zr_s, zg_s, gd_s, ze_s, K_s, cand_s, uu_s, val_s, us_s, w_s, theta_s, d_s, br_s, sched_s)


@jit
def closest_pair(fp, ip, pos, e, cell_start, cell_items):
    """Smallest centre distance when no pair is within one cell: rings of cells out to the best so far."""
    n = pos.shape[1]
    nx = ip[I_NX]
    ny = ip[I_NY]
    dx = pos[e, 0, 0] - pos[e, 1, 0]
    dy = pos[e, 0, 1] - pos[e, 1, 1]
    best = math.sqrt(dx * dx + dy * dy)
    for i in range(n):
        x = pos[e, i, 0]
        y = pos[e, i, 1]
        cx, cy = cell_of(fp, ip, x, y)
        R = min(int(math.ceil(best / fp[F_CELL])), max(nx, ny))
        for ax in range(max(cx - R, 0), min(cx + R + 1, nx)):
            for ay in range(max(cy - R, 0), min(cy + R + 1, ny)):
                c = ax * ny + ay
                for q in range(cell_start[e, c], cell_start[e, c + 1]):
                    j = cell_items[e, q]
                    if j == i:
                        continue
                    ddx = x - pos[e, j, 0]
                    ddy = y - pos[e, j, 1]
                    dd = math.sqrt(ddx * ddx + ddy * ddy)
                    if dd < best:
                        best = dd
    return best


@jit
def observe(fp, ip, tpar, tc, edges, pos, stopped, active, enc_at, done, end_step, coll, minclr,
            first, first_margin, margins, e, t, cell_start, cell_items, nbr):
    n = pos.shape[1]
    m = tc.shape[0]
    running = not done[e]
    if not running:
        margins[e, t, 0] = INF
        margins[e, t, 1] = INF
        margins[e, t, 2] = INF
        return
    # encapsulation, Eq. 4 and Assumption 2
    for g in range(m):
        if not active[e, g]:
            continue
        cnt = 0
        for i in range(n):
            dx = pos[e, i, 0] - tc[g, 0]
            dy = pos[e, i, 1] - tc[g, 1]
            dist = math.sqrt(dx * dx + dy * dy)
            if dist > tpar[g, T_RS] and dist <= tpar[g, T_RE]:
                cnt += 1
        req = int(tpar[g, T_REQ])
        hit = (cnt == req) if ip[I_ENCAP] == 1 else (cnt >= req)
        if hit:
            active[e, g] = False
            enc_at[e, g] = t
            for i in range(n):
                dx = pos[e, i, 0] - tc[g, 0]
                dy = pos[e, i, 1] - tc[g, 1]
                dist = math.sqrt(dx * dx + dy * dy)
                if dist > tpar[g, T_RS] and dist <= tpar[g, T_RE]:
                    stopped[e, i] = True
    rs = fp[F_RS]
    re = fp[F_ERS]
    rmin = INF
    tmin_all = INF
    traw = INF
    bmin = INF
    nbad_r = 0
    nbad_t = 0
    nbad_b = 0
    fr_i = -1
    fr_o = -1
    fr_m = 0.0
    ft_i = -1
    ft_o = -1
    ft_m = 0.0
    fb_i = -1
    fb_m = 0.0
    use_grid = ip[I_GRID] == 1
    found_close = False
    for i in range(n):
        x = pos[e, i, 0]
        y = pos[e, i, 1]
        near = INF
        who = 0
        if n > 1:
            cnt = -1
            if use_grid:
                cx, cy = cell_of(fp, ip, x, y)
                cnt = gather(cell_start, cell_items, e, cx, cy, ip[I_NX], ip[I_NY], i, nbr)
            if cnt >= 0:
                for a in range(cnt):
                    j = nbr[a]
                    dx = x - pos[e, j, 0]
                    dy = y - pos[e, j, 1]
                    dd = math.sqrt(dx * dx + dy * dy)
                    if dd < near:
                        near = dd
                        who = j
            else:
                for j in range(n):
                    if j == i:
                        continue
                    dx = x - pos[e, j, 0]
                    dy = y - pos[e, j, 1]
                    dd = math.sqrt(dx * dx + dy * dy)
                    if dd < near:
                        near = dd
                        who = j
        if near <= fp[F_CELL]:
            found_close = True
        if near < rmin:
            rmin = near
        if near < rs * (1.0 - COLLISION_TOLERANCE):
            nbad_r += 1
            if fr_i < 0:
                fr_i = i
                fr_o = who
                fr_m = near - rs
        tm_i = INF
        tw = 0
        for g in range(m):
            if not active[e, g]:
                continue
            dx = x - tc[g, 0]
            dy = y - tc[g, 1]
            td = math.sqrt(dx * dx + dy * dy)
            if td < traw:
                traw = td
            tm = td - tpar[g, T_RS]
            if tm < tm_i:
                tm_i = tm
                tw = g
        if tm_i < tmin_all:
            tmin_all = tm_i
        if tm_i < 0 and tm_i < -COLLISION_TOLERANCE * tpar[tw, T_RS]:
            nbad_t += 1
            if ft_i < 0:
                ft_i = i
                ft_o = tw
                ft_m = tm_i
        if ip[I_SHAPE] == 1:
            bc = fp[F_DR] - math.sqrt(x * x + y * y)
        else:
            bc = INF
            for k in range(edges.shape[0]):
                v = edges[k, 2] * (y - edges[k, 1]) - edges[k, 3] * (x - edges[k, 0])
                bc = min(bc, v)
        if bc < bmin:
            bmin = bc
        if bc < re * (1.0 - COLLISION_TOLERANCE):
            nbad_b += 1
            if fb_i < 0:
                fb_i = i
                fb_m = bc - re
    if use_grid and n > 1 and not found_close:
        rmin = closest_pair(fp, ip, pos, e, cell_start, cell_items)
    coll[e, 0] += nbad_r
    coll[e, 1] += nbad_t
    coll[e, 2] += nbad_b
    minclr[e, 0] = min(minclr[e, 0], rmin)
    minclr[e, 1] = min(minclr[e, 1], traw)
    minclr[e, 2] = min(minclr[e, 2], bmin)
    margins[e, t, 0] = rmin - rs
    margins[e, t, 1] = tmin_all
    margins[e, t, 2] = bmin - re
    if first[e, 0] < 0:
        if fr_i >= 0:
            first[e, 0] = t
            first[e, 1] = 0
            first[e, 2] = fr_i
            first[e, 3] = fr_o
            first_margin[e] = fr_m
        elif ft_i >= 0:
            first[e, 0] = t
            first[e, 1] = 1
            first[e, 2] = ft_i
            first[e, 3] = ft_o
            first_margin[e] = ft_m
        elif fb_i >= 0:
            first[e, 0] = t
            first[e, 1] = 2
            first[e, 2] = fb_i
            first[e, 3] = -1
            first_margin[e] = fb_m
    finished = True
    for g in range(m):
        if active[e, g]:
            finished = False
    if finished and ip[I_AFTER] == 0:
        end_step[e] = t
        done[e] = True


@nb.njit(cache=True, error_model="numpy", parallel=True)
def observe_all(fp, ip, tpar, tc, edges, pos, stopped, active, enc_at, done, end_step, coll, minclr,
                first, first_margin, margins, t, cell_start, cell_items, nbr):
    """Encapsulation and monitors of every episode at step ``t`` (the initial state)."""
    E = pos.shape[0]
    for e in nb.prange(E):
        observe(fp, ip, tpar, tc, edges, pos, stopped, active, enc_at, done, end_step, coll, minclr,
                first, first_margin, margins, e, t, cell_start, cell_items, nbr[nb.get_thread_id()])


class Runner:
    """The compiled kernel bound to one batch's state (shared with the numpy path's arrays)."""

    def __init__(self, setup: Setup, st) -> None:
        self.setup = setup
        self.st = st
        E, n = st.gam.shape
        p, m = setup.p, setup.m
        from encapverify import signals

        lr, sr, scr = signals.law_numbers(setup.robot_law)
        el, es, esc = signals.law_numbers(setup.env_law)
        cell = setup.cell
        x0, y0, x1, y1 = setup.bbox
        nx = int(math.ceil((x1 - x0) / cell)) + 3
        ny = int(math.ceil((y1 - y0) / cell)) + 3
        self.fp = np.array([setup.r, setup.d_max, setup.r_safe_robot, setup.beta_r, sr, scr, setup.env_beta, es, esc,
                            setup.env_I_safe, setup.env_r_safe, setup.disk_radius, setup.min_step, cell, x0, y0,
                            setup.cert_tol, setup.cert_threshold, setup.target_clear_radius, setup.target_cert_tol,
                            setup.target_cert_threshold, setup.boundary_eps])
        opt = setup.option
        self.ip = np.array([lr, el, setup.env_shape, opt("zero_reading"), opt("lower_root"), opt("bracket"),
                            opt("argmax_ties"), opt("fallback_ties"), opt("static_conflict"), opt("attract_angle"),
                            opt("encapsulation"), opt("hold"), int(setup.use_grid), 0, int(setup.run_after_success),
                            nx, ny, 0, opt("on_sensor"), opt("robot_avoidance"), opt("boundary_avoidance"),
                            int(setup.certifies("target_avoidance") and m > 0), int(setup.boundary_sensor_disks)],
                           dtype=np.int64)
        self.sens = np.stack([setup.phi, setup.cos_phi, setup.sin_phi, setup.h_minus, setup.h_plus, setup.cos_alpha,
                              setup.sin_alpha, setup.width, setup.att_start, setup.att_center, setup.avo_start,
                              setup.avo_center, setup.att_lo, setup.att_hi]).astype(float)
        self.tpar = np.stack([setup.target_beta, setup.target_law.astype(float), setup.target_strength, setup.target_scale,
                              setup.target_r_safe, setup.target_r_encap, setup.target_required.astype(float),
                              setup.target_I_safe], axis=1).reshape(m, 8)
        self.edges = setup.edges.reshape(-1, 5) if setup.edges.size else np.zeros((0, 5))
        Q = E * n
        C = 3 + 5 * p
        nc = nx * ny if setup.use_grid else 1
        self.cell_start = np.zeros((E, nc + 1), dtype=np.int64)
        self.cell_items = np.zeros((E, n if setup.use_grid else 1), dtype=np.int64)
        self.cell_fill = np.zeros((E, nc), dtype=np.int64)
        T = int(getattr(nb.config, "NUMBA_NUM_THREADS"))  # noqa: B009  (scratch rows: one per thread id)
        self.nbr = np.zeros((T, MAXNB), dtype=np.int64)
        self.scratch = (np.zeros((T, p)), np.zeros((T, p)), np.zeros((T, p), dtype=np.int64), np.zeros((T, p)), np.zeros((T, p)),
                        np.zeros((T, C)), np.zeros((T, C)), np.zeros((T, C)), np.zeros((T, C)), np.zeros((T, max(p, C))),
                        np.zeros(Q), np.zeros(Q), np.zeros(Q, dtype=np.int64), np.zeros(Q, dtype=np.bool_))
        if setup.use_grid:
            for e in range(E):
                build_grid(self.fp, self.ip, st.pos, e, self.cell_start, self.cell_items, self.cell_fill)

    def observe(self, t: int, margins) -> None:
        """Encapsulation and monitors at step ``t`` without moving (the initial state)."""
        observe_all(*self.observe_args(t, margins))

    def observe_args(self, t: int, margins) -> tuple:
        st = self.st
        return (self.fp, self.ip, self.tpar, self.setup.target_center, self.edges, st.pos, st.stopped, st.active,
                st.enc_at, st.done, st.end_step, st.coll, st.minclr, st.first, st.first_margin, margins, t,
                self.cell_start, self.cell_items, self.nbr)

    def run(self, t0: int, c: int, u_theta, u_tie, u_arg, mult, margins, positions, headings) -> None:
        """Steps ``t0+1 .. t0+c`` of every episode of the batch."""
        E, n = self.st.gam.shape
        driver(E, n)(*self.run_args(t0, c, u_theta, u_tie, u_arg, mult, margins, positions, headings))

    def run_args(self, t0: int, c: int, u_theta, u_tie, u_arg, mult, margins, positions, headings) -> tuple:
        st = self.st
        ip = self.ip.copy()
        ip[I_NOISE] = 0 if mult is None else 1
        ip[I_TRACE] = 0 if positions is None else 1
        if mult is None:
            mult = np.ones((1, 1, 1, 1, 3))
        else:
            mult = np.ascontiguousarray(mult)
        if positions is None:
            positions = np.zeros((1, 1, 1, 2))
            headings = np.zeros((1, 1, 1))
        return (t0, c, self.fp, ip, self.sens, self.tpar, self.setup.target_center, self.edges, self.setup.quad_x, self.setup.quad_w,
                st.pos, st.gam, st.stopped, st.active, st.last_d, st.enc_at, st.done, st.end_step, st.period, st.offset,
                st.path, st.deadlock, st.coll, st.minclr, st.first, st.first_margin, st.branch_count,
                np.ascontiguousarray(u_theta), np.ascontiguousarray(u_tie), np.ascontiguousarray(u_arg), mult,
                margins, positions, headings, self.cell_start, self.cell_items, self.cell_fill, self.nbr, *self.scratch)


def driver(episodes: int, n: int):
    """The stepping driver of a batch: robots in parallel for one large episode, else episodes."""
    return run_robots if (episodes == 1 and n > GRID_ABOVE) else run_episodes


def _probe_calls(setup: Setup, widths: Iterable[int], trace: bool, noise: bool) -> list[tuple[Any, tuple]]:
    """The compiled functions batches of ``widths`` episodes call, each with arguments of the types
    those calls pass (arrays with no episode, so calling them computes nothing)."""
    from encapverify.sim import numpy_path as NP

    n, p = setup.n, setup.p
    none = np.zeros((0, n))
    st = NP.new_state(setup, np.zeros((0, n, 2)), none, none.astype(np.int64), none.astype(np.int64))
    runner = Runner(setup, st)
    margins = np.zeros((0, 1, 3))
    u = np.zeros((0, 0, n))
    mult = np.ones((0, 0, n, p, 3)) if noise else None
    positions = np.zeros((0, 1, n, 2)) if trace else None
    headings = np.zeros((0, 1, n)) if trace else None
    calls: list[tuple[Any, tuple]] = [(observe_all, runner.observe_args(0, margins))]
    for d in dict.fromkeys(driver(w, n) for w in widths):
        calls.append((d, runner.run_args(0, 0, u, u, u, mult, margins, positions, headings)))
    return calls


def _has_code(dispatcher: Any, args: tuple) -> bool:
    """Machine code for ``args``'s types exists, in this process or in numba's on-disk cache."""
    sig = tuple(dispatcher.typeof_pyval(a) for a in args)
    if sig in dispatcher.overloads:
        return True
    try:   # numba's cache index (numba.core.caching): the key it would load
        cache = dispatcher._cache
        key = cache._index_key(sig, dispatcher.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except (AttributeError, OSError, EOFError, ValueError, TypeError, pickle.UnpicklingError):
        return False


def ready(setup: Setup, widths: Iterable[int], trace: bool = False, noise: bool = False) -> bool:
    """Whether batches of ``widths`` episodes run without compiling: every function they call is
    compiled in this process or in numba's cache (``__pycache__`` beside this module, or
    ``NUMBA_CACHE_DIR``). Compiles nothing."""
    return all(_has_code(d, a) for d, a in _probe_calls(setup, widths, trace, noise))


def prepare(setup: Setup, widths: Iterable[int], trace: bool = False, noise: bool = False) -> None:
    """Compile (or load from the cache) every function batches of ``widths`` episodes call."""
    for d, a in _probe_calls(setup, widths, trace, noise):
        d(*a)


assert OPTIONS["argmax_ties"][0] == "random" and OPTIONS["zero_reading"][0] == "no_source"
