"""Encodings of the paper's claims (Sec. IV-V, Eqs. 2-18, Lemmas V.1-V.5) and of the exact
bounds the audit derives from them: each function returns the blocks of one obligation."""

from __future__ import annotations

import functools
import re
from collections.abc import Iterable
from fractions import Fraction
from typing import Any

from encapverify.proofs.terms import And, Block, Iff, Implies, Not, Or, Term, eq, lift, num, poly

# ======================================================================================
# The obligations


def _alpha(b: Block, sine: bool = True) -> tuple[Term, Term | None]:
    """alpha in (0, pi]: its cosine, and its sine when the claim needs it."""
    why = ("alpha = half the largest gap between adjacent sensors (pi/p when symmetric); "
           "(c, s) = (cos alpha, sin alpha), 0 < alpha <= pi")
    if not sine:
        c = b.real("c")
        b.assume(And(c >= -1, c < 1), why.replace("(c, s) = (cos alpha, sin alpha)", "c = cos alpha"))
        return c, None
    c, s = b.unit("c", "s", why)
    b.assume(And(s >= 0, c < 1), "0 < alpha <= pi")
    return c, s


def _offset(b: Block, c: Term, what: str, at_least: bool = True) -> Term:
    """The cosine of an angle delta between a sensor and a direction: |delta| <= alpha
    (``at_least``: cos delta >= cos alpha) or |delta| >= pi - alpha (cos delta <= -cos alpha)."""
    cd = b.real("cd")
    if at_least:
        b.assume(And(cd >= c, cd <= 1), f"cd = cos delta, delta = {what}; |delta| <= alpha")
    else:
        b.assume(And(cd >= -1, cd <= -c), f"cd = cos delta, delta = {what}; |delta| >= pi - alpha")
    return cd


def _half_gaps(b: Block, strict: bool = False) -> tuple[Term, Term, Term, Term]:
    c1, s1 = b.unit("c1", "s1", "a1 = half the gap to sensor k-1: (c1, s1) = (cos a1, sin a1)")
    c2, s2 = b.unit("c2", "s2", "a2 = half the gap to sensor k+1: (c2, s2) = (cos a2, sin a2)")
    b.assume(And(s1 >= 0, s2 >= 0), "0 <= a1, a2 <= pi")
    if strict:
        b.assume(c1 + c2 > 0, "a1 + a2 < pi (two adjacent gaps of p >= 3 sensors)")
    else:
        b.assume(c1 + c2 >= 0, "a1 + a2 <= pi (two adjacent gaps never exceed a full turn)")
    return c1, s1, c2, s2


def _in_arc(start: tuple[Any, Any], end: tuple[Any, Any], u: tuple[Term, Term]) -> Term:
    """Unit vector ``u`` lies on the counter-clockwise arc from ``start`` to ``end`` (length <= pi)."""
    sx, sy = start
    ex, ey = end
    ux, uy = u
    return And(lift(sx * uy - sy * ux) >= 0, lift(ux * ey - uy * ex) >= 0,
               lift(ux * (sx + ex) + uy * (sy + ey)) >= 0)


def _g(b: Block, name: str, rs: Term, r: Term, c: Term) -> Term:
    """sqrt(rs^2 + r^2 - 2 r rs cos alpha): the distance from a sensor at the edge of its
    wedge to a source ``rs`` from the robot's centre (Eq. 10's root)."""
    rn = rs.s if re.fullmatch(r"\w+", rs.s) else "r_s"
    return b.sqrt(name, rs * rs + r * r - 2 * r * rs * c,
                  f"{name} = sqrt({rn}^2 + r^2 - 2 r {rn} cos alpha) (Eq. 10's root)")


# -- Lemma V.1 ---------------------------------------------------------------------------


def _v1_reading(signed: bool = False, nudge: bool = False) -> list[Block]:
    b = Block(logic="QF_UFLRA")
    beta = b.real("beta")
    B = b.fun("B", 1)
    e, dl, zk, zl = b.reals("e dl zk zl")
    b.assume(And(beta > 0, dl > 0), "beta_s > 0; dl = distance from sensor l to a source q")
    pts = [e, dl]
    if signed:
        d2 = b.real("d2")
        b.assume(And(d2 > 0, d2 < beta), "a second source within beta_s of sensor l")
        pts.append(d2)
    for x in pts:
        b.assume(Implies(x >= beta, eq(B(x), 0)), "B_s vanishes at and beyond beta_s (Sec. II)")
        if not signed:
            b.assume(Implies(And(x > 0, x < beta), B(x) > 0), "B_s positive on (0, beta_s)")
    for x in pts:
        for y in pts:
            if x is not y:
                b.assume(Implies(And(x > 0, x < y, y < beta), B(x) > B(y)),
                         "B_s strictly decreasing on (0, beta_s) (Asm. 3)")
    if signed:
        b.assume(eq(zl, B(dl) + B(d2)), "Eq. 2: sensor l reads the sum of both sources")
    else:
        rest = b.real("rest")
        b.assume(rest >= (num(0) if not nudge else -b.real("eps")),
                 "the other sources' terms at sensor l, any number of them, each B_s >= 0")
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant lets the other terms sum below zero")
        b.assume(eq(zl, B(dl) + rest), "Eq. 2: sensor l reads the sum over all sources")
    b.assume(zk >= zl, "sensor k has the strongest reading")
    b.assume(Implies(zk > 0, And(e > 0, e < beta, eq(B(e), zk))), "e = B_s^-1(z_k) (Asm. 3)")
    b.assume(Implies(zk <= 0, eq(e, beta)), "a zero reading is read as the influence distance beta_s")
    b.claim(e <= dl)
    return [b]


def _v1_estimate(corrected: bool = False, nudge: bool = False, defined_only: bool = False) -> list[Block]:
    b = Block()
    r, D = b.reals("r D")
    b.assume(And(r > 0, D >= 0), "r = r_r; D = distance from the robot's centre to the nearest source")
    c, s = _alpha(b)
    assert s is not None
    cd = _offset(b, c, "the angle between that source and the sensor nearest to it")
    e = b.real("e")
    b.assume(And(e >= 0, e * e <= D * D + r * r - 2 * D * r * cd),
             "e = B_s^-1(strongest reading) is at most that sensor's distance to the source (v1.reading)")
    if defined_only:
        b.assume(D >= r, "the source is outside the robot's disk")
        b.claim(e * e >= r * r * s * s)
        return [b]
    b.assume(e * e >= r * r * s * s, "Eq. 6's root is real")
    q = b.sqrt("q", e * e - r * r * s * s, "q = sqrt(e^2 - r^2 sin^2 alpha) (Eq. 6)")
    if corrected:
        lo = r * c - b.real("eps") if nudge else r * c
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant lowers the premise by eps > 0")
        b.assume(D >= lo, "the nearest source is at least r_r cos alpha from the centre")
    b.claim(r * c + q <= D)
    return [b]


def _eq6_closest(far: bool = False, nudge: bool = False) -> list[Block]:
    b = Block()
    r, e = b.reals("r e")
    b.assume(And(r > 0, e >= 0), "r = r_r; e = the reading's distance d_s^k from sensor A = (r, 0)")
    c, s = _alpha(b)
    assert s is not None
    b.assume(e * e >= r * r * s * s, "Eq. 6's root is real")
    q = b.sqrt("q", e * e - r * r * s * s, "q = sqrt(e^2 - r^2 sin^2 alpha) (Eq. 6)")
    if far:
        lo = r - b.real("eps") if nudge else r
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant lowers the premise by eps > 0")
        b.assume(e > lo, "the reading's distance exceeds r_r")
    x, y = b.reals("x y")
    b.assume(eq((x - r) * (x - r) + y * y, e * e), "S = (x, y) is e from the sensor (Eq. 5's circle)")
    n = b.sqrt("n", x * x + y * y, "n = |RS|")
    b.assume(x >= c * n, "angle SRA within [-alpha, alpha]")
    b.claim(n >= r * c + q)
    return [b]


# -- Eqs. 8, 9, 11, 12 ------------------------------------------------------------------


def _wedge(b: Block, c1: Term, s1: Term, c2: Term, s2: Term, name: str = "w",
           first: tuple[Any, Any] | None = None) -> tuple[Term, Term]:
    w = b.unit(f"{name}x", f"{name}y", f"{name} = direction of the source, seen from the robot")
    b.assume(_in_arc(first or (c1, -s1), (c2, s2), w),
             "it lies in sensor k's wedge [phi^k - a1, phi^k + a2] (phi^k = 0)")
    return w


def _turn(b: Block, v: tuple[Any, Any], ccw: bool) -> tuple[Any, Any]:
    """``v`` turned by a small angle t (cos t = 1 - eps): the wrong variants' nudge."""
    eps = b.real("eps")
    b.assume(And(eps > 0, eps < num(Fraction(1, 100))), "the wrong variant turns one edge by t, cos t = 1 - eps")
    ct = 1 - eps
    st = b.sqrt("st", 1 - ct * ct, "st = sin t")
    x, y = v
    return (x * ct - y * st, x * st + y * ct) if ccw else (x * ct + y * st, -x * st + y * ct)


def _range_claim(kind: str, maximal: bool, nudge: bool) -> list[Block]:
    """Eq. 9 (``att``) or Eq. 12 (``avo``): the heading range and its maximality."""
    b = Block(label="" if (maximal or kind == "att") else "cos")
    c1, s1, c2, s2 = _half_gaps(b, strict=maximal)
    if nudge:
        b.assume(c1 + c2 >= num(Fraction(1, 2)), "a1 + a2 well below pi, so the nudged arcs stay short")
    u = b.unit("ux", "uy", "u = the heading theta")
    if kind == "att":
        start, end = (s2, -c2), (s1, c1)
        name = "Theta_g^att = [phi^k + a2 + 3pi/2, phi^k - a1 + pi/2] (Eq. 9)"
    else:
        start, end = (-s2, c2), (-s1, -c1)
        name = "Theta_s^avo = [phi^k + a2 + pi/2, phi^k - a1 + 3pi/2] (Eq. 12)"
    e1: tuple[Any, Any] = (c1, -s1)
    if maximal:
        b.assume(Not(_in_arc(start, end, u)), "theta outside " + name)
        if nudge:
            e1 = _turn(b, e1, ccw=True)  # a narrower wedge in the claim
        d1 = u[0] * e1[0] + u[1] * e1[1]
        d2 = u[0] * c2 + u[1] * s2
        b.claim(Or(d1 < 0, d2 < 0) if kind == "att" else Or(d1 > 0, d2 > 0))
        return [b]
    b.assume(_in_arc(start, end, u), "theta in " + name)
    w = _wedge(b, c1, s1, c2, s2, first=_turn(b, e1, ccw=False) if nudge else None)
    cos_g = u[0] * w[0] + u[1] * w[1]
    if kind == "att":
        b.claim(cos_g >= 0)
        return [b]
    b.claim(cos_g <= 0)
    b2 = Block(label="eq11")
    k, D, d = b2.reals("k D d")
    b2.assume(k <= 0, "k = cos(gamma_o) <= 0 (block cos)")
    b2.assume(And(D >= 0, d >= 0), "D = distance to the static obstacle, d = step length")
    b2.claim(d * d - 2 * d * D * k >= 0)
    return [b, b2]


def _eq9(maximal: bool = False, nudge: bool = False) -> list[Block]:
    return _range_claim("att", maximal, nudge)


def _eq12(maximal: bool = False, nudge: bool = False) -> list[Block]:
    return _range_claim("avo", maximal, nudge)


def _eq12_corner(obtuse: bool = False, nudge: bool = False) -> list[Block]:
    b = Block()
    c, s = _alpha(b)
    assert s is not None
    b.assume(c > 0, "alpha < pi/2")
    ce, se = b.unit("ce", "se", "the corner's exterior angle e: edge normals n1 = (1, 0), n2 = (cos e, sin e)")
    b.assume(se > 0, "0 < e < pi (a convex corner)")
    if obtuse:
        if nudge:
            eps = b.real("eps")
            b.assume(eps > 0, "the wrong variant admits corners slightly sharper")
            b.assume(ce >= c - eps, "e <= alpha, nudged")
        else:
            b.assume(ce >= c, "e <= alpha: the exterior angle is at most half the sensor gap")
    f = b.unit("fx", "fy", "f = the strongest sensor's direction")
    b.assume(_in_arc((1, 0), (ce, se), f), "f lies between the two edge normals")
    # Theta_avo(f): from f + alpha + pi/2 to f - alpha + 3pi/2
    start = (f[0] * (-s) - f[1] * c, f[1] * (-s) + f[0] * c)
    end = (f[0] * (-s) - f[1] * (-c), f[1] * (-s) + f[0] * (-c))
    u = b.unit("ux", "uy", "u = the heading")
    b.assume(_in_arc(start, end, u), "u in Theta_e^avo of the strongest sensor (Eq. 12)")
    b.claim(And(u[0] <= 0, u[0] * ce + u[1] * se <= 0))
    return [b]


def _eq8_step(worst_case: bool = True, nudge: bool | str = False) -> list[Block]:
    if not worst_case:
        b = Block()
        c1, s1, c2, s2 = _half_gaps(b)
        u = b.unit("ux", "uy", "u = the heading theta")
        b.assume(_in_arc((s2, -c2), (s1, c1), u), "theta in Theta_g^att (Eq. 9)")
        w = _wedge(b, c1, s1, c2, s2)
        D, dg, d = b.reals("D dg d")
        b.assume(And(dg >= 0, dg <= D), "d_g = the estimate of ||c_g - c_r||, never above it (Lemma V.1)")
        b.assume(d >= 0, "d = the step")
        b.assume(d <= 2 * dg * u[0], "d <= 2 d_g cos(theta - phi^k): gamma measured from the strongest sensor")
        b.claim(d * d - 2 * d * D * (u[0] * w[0] + u[1] * w[1]) <= 0)
        return [b]
    b = Block(label="edge")
    p1, q1 = b.unit("p1", "q1", "in the heading's frame (theta = 0), e1 = the wedge's edge phi^k - a1")
    p2, q2 = b.unit("p2", "q2", "and e2 = the edge phi^k + a2")
    b.assume(And(p1 >= 0, p2 >= 0, q1 <= q2),
             "theta in Theta_g^att: both edges within pi/2 of the heading, e1 clockwise of e2 (eq9.attraction, eq9.maximal)")
    w = b.unit("wx", "wy", "w = the target's direction")
    if nudge == "edge":   # the arc's first two conditions alone also hold on the opposite arc
        b.assume(And(p1 * w[1] - q1 * w[0] >= 0, w[0] * q2 - w[1] * p2 >= 0),
                 "the wrong variant: w counter-clockwise of e1 and clockwise of e2, without w . (e1 + e2) >= 0")
    else:
        b.assume(_in_arc((p1, q1), (p2, q2), w), "w in the wedge")
    b.claim(Or(w[0] >= p1, w[0] >= p2))
    b2 = Block(label="step")
    k, m, D, dg, d = b2.reals("k m D dg d")
    b2.assume(And(m >= 0, k >= m), "k = cos(gamma_g) >= m = the smaller edge cosine >= 0 (block edge)")
    b2.assume(And(dg >= 0, dg <= D), "d_g = the estimate of ||c_g - c_r||, never above it (Lemma V.1)")
    kk = 2 + b2.real("eps") if nudge is True else num(2)
    if nudge is True:
        b2.assume(Term("eps") > 0, "the wrong variant allows (2 + eps) d_g m")
    b2.assume(And(d >= 0, d <= kk * dg * m), "0 <= d <= 2 d_g m: the worst case over the wedge")
    b2.claim(d * d - 2 * d * D * k <= 0)
    return [b, b2]




# -- Eq. 10 -------------------------------------------------------------------------------


def _eq10_point(tight: bool = False, nudge: bool = False) -> list[Block]:
    blocks = []
    for part in ("bound", "attained") if tight else ("bound",):
        b = Block(label=part if tight else "")
        r, rs, dm, D = b.reals("r rs dm D")
        b.assume(And(r > 0, rs >= r, dm > 0), "r = r_r, rs = r_s^safe >= r_r (model.geometry), dm = d_max")
        c, _s = _alpha(b, sine=False)
        if part == "attained":
            cd = c
            b.assume(eq(D, rs + dm), "the extreme configuration: D = r_s^safe + d_max, delta = alpha")
        else:
            cd = _offset(b, c, "the offset of the sensor nearest to the source")
            b.assume(And(D >= rs, D <= rs + dm), "the robot is safe now but one step could bring it within r_s^safe")
        t = b.sqrt("t", D * D + r * r - 2 * D * r * cd, "t = that sensor's distance to the source")
        if tight:
            ts = b.sqrt("ts", (rs + dm) * (rs + dm) + r * r - 2 * (rs + dm) * r * c,
                        "ts = sqrt((rs + dm)^2 + r^2 - 2 (rs + dm) r cos alpha), the tight threshold distance")
            if part == "attained":
                b.claim(eq(t, ts))
            elif nudge:
                eps = b.real("eps")
                b.assume(eps > 0, "the wrong variant lowers the tight threshold by eps")
                b.claim(t <= ts - eps)
            else:
                b.claim(t <= ts)
        else:
            g = _g(b, "g", rs, r, c)
            b.claim(t <= dm + g)
        blocks.append(b)
    return blocks


def _eq10_line(tight: bool = False, nudge: bool = False) -> list[Block]:
    blocks = []
    for part in ("bound", "attained") if tight else ("bound",):
        b = Block(label=part if tight else "")
        r, re_, dm, H = b.reals("r re dm H")
        b.assume(And(r > 0, re_ >= r, dm > 0), "r = r_r, re = r_e^safe >= r_r (model.geometry), dm = d_max")
        c, _s = _alpha(b, sine=False)
        if part == "attained":
            cd = c
            b.assume(eq(H, re_ + dm), "the extreme configuration: H = r_e^safe + d_max, delta = alpha")
        else:
            cd = _offset(b, c, "the offset of the sensor nearest to the edge's normal")
            b.assume(And(H >= re_, H <= re_ + dm), "the centre is H from the edge's line, within one step of r_e^safe")
        h = H - r * cd
        if tight:
            hs = re_ + dm - r * c
            if part == "attained":
                b.claim(eq(h, hs))
            elif nudge:
                eps = b.real("eps")
                b.assume(eps > 0, "the wrong variant lowers the tight threshold by eps")
                b.claim(h <= hs - eps)
            else:
                b.claim(h <= hs)
        else:
            g = _g(b, "g", re_, r, c)
            b.claim(h <= dm + g)
        blocks.append(b)
    return blocks


# -- Eqs. 13 and 14 --------------------------------------------------------------------------


def _eq13_triangle(nudge: bool = False) -> list[Block]:
    b = Block(label="cosine-rule")
    r, d = b.reals("r d")
    b.assume(And(r > 0, d >= 0), "r = r_r, d = the step")
    ct, st = b.unit("ct", "st", "the heading theta relative to sensor l: (cos, sin)(theta - phi^l)")
    px, py = d * ct - r, d * st  # c_{T+1} with sensor l at the origin and c_T = (-r, 0)
    m = b.sqrt("m", d * d + r * r - 2 * d * r * ct, "m = Eq. 13's root")
    b.claim(eq(px * px + py * py, m * m))
    b2 = Block(label="triangle")
    K, L, m2 = b2.reals("K L m")
    b2.assume(And(K > 0, L >= 0, m2 >= 0), "K = r_r^safe + d_max, L = d_r^l, m = |c_{T+1} - A_l| (block cosine-rule)")
    b2.assume(L - m2 >= K, "Eq. 13")
    x, y = b2.reals("x y")
    b2.assume((x - m2) * (x - m2) + y * y >= L * L,
              "S = (x, y) in the frame of c_{T+1} with A_l = (m, 0): at least d_r^l from sensor l (Lemma V.1)")
    k = K + b2.real("eps") if nudge else K
    if nudge:
        b2.assume(Term("eps") > 0, "the wrong variant asks for eps more")
    b2.claim(x * x + y * y >= k * k)
    return [b, b2]




def _eq14_common(b: Block) -> tuple[Term, ...]:
    r, K, L, C, d = b.reals("r K L C d")
    b.assume(And(r > 0, K > 0, L >= 0, C >= -1, C <= 1, d >= 0),
             "r = r_r, K = r_r^safe + d_max, L = d_r^l, C = cos(phi^l - theta), d = the step")
    m = b.sqrt("m", d * d + r * r - 2 * d * r * C, "m = |c_{T+1} - A_l|")
    delta = (L - K) * (L - K) - r * r * (1 - C * C)
    q = b.real("q")
    b.assume(And(q >= 0, Implies(delta >= 0, eq(q * q, delta))), "q = sqrt(Delta) where Delta >= 0 (Eq. 14's root)")
    eq13 = L - m >= K
    eq14 = And(delta >= 0, d <= r * C + q)
    return r, K, L, C, d, m, delta, q, eq13, eq14


def _eq14(variant: str, nudge: bool = False) -> list[Block]:
    b = Block()
    r, K, L, C, d, m, delta, q, eq13, eq14 = _eq14_common(b)
    if variant == "solution_set":
        b.claim(Iff(eq13, eq14))
    elif variant == "exact":
        lo = r * C - q + b.real("eps") if nudge else r * C - q
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant raises the lower root by eps")
        b.claim(Iff(eq13, And(L >= K, delta >= 0, lo <= d, d <= r * C + q)))
    elif variant == "far":
        lo = r - b.real("eps") if nudge else r
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant lowers the premise by eps")
        b.assume(L - K >= lo, "d_r^l - r_r^safe - d_max >= r_r")
        b.claim(Iff(eq13, eq14))
    elif variant == "step":
        rs, dm = b.reals("rs dm")
        b.assume(And(rs >= 2 * r, dm > 0, eq(K, rs + dm)), "K = r_r^safe + d_max, r_r^safe >= 2 r_r")
        b.assume(delta >= 0, "Eq. 14's root is real")
        b.assume(And(d <= dm, d <= r * C + q, Or(eq(d, dm), eq(d, r * C + q))),
                 "d = min(d_max, Eq. 14's upper end): the step DistAvoDynObs returns")
        b.claim(eq13)
    return [b]


def _eq13_flanking() -> list[Block]:
    b = Block()
    r, rs, dm = num(Fraction(1, 2)), num(Fraction(13, 10)), num(Fraction(7, 100))
    c, sn = b.unit("c", "s", "alpha = half the gap: (c, s) = (cos alpha, sin alpha)")
    b.assume(And(sn > 0, c >= num(Fraction(1, 2))), "0 < alpha <= pi/3 (p >= 3)")
    beta = b.real("beta")
    g = _g(b, "g", rs, r, c)
    b.assume(And(2 * dm + g < beta, beta < rs + r * c),
             "the reference robot (r_r = 1/2, r_r^safe = 13/10, d_max = 7/100) and any beta_r allowed by V.3 (2) with Eq. 10")
    x, y = b.reals("x y")
    b.assume(x * x + y * y >= rs * rs, "a neighbour S = (x, y) at least r_r^safe away now")
    d = dm
    b.assume((x - d) * (x - d) + y * y < x * x + y * y,
             "a step of d_max along the heading (1, 0), midway between sensors k and l at -alpha and +alpha, approaches S")
    b.assume((x - d) * (x - d) + y * y < (rs + dm) * (rs + dm), "and leaves less than r_r^safe + d_max to it")
    seen_k = (x - r * c) * (x - r * c) + (y + r * sn) * (y + r * sn) < beta * beta
    seen_l = (x - r * c) * (x - r * c) + (y - r * sn) * (y - r * sn) < beta * beta
    b.claim(Or(seen_k, seen_l))
    return [b]


def _zero_unseen(tight: bool = False, nudge: bool = False) -> list[Block]:
    blocks = []
    for part in ("bound", "attained") if tight else ("bound",):
        b = Block(label=part if tight else "")
        r, rs, dm, beta, D = b.reals("r rs dm beta D")
        b.assume(And(r > 0, rs >= 2 * r, dm > 0, beta > 0, D >= 0),
                 "r = r_r, rs = r_r^safe >= 2 r_r, dm = d_max; D = distance to a neighbour S")
        c, _s = _alpha(b, sine=False)
        cd = c if (tight and part == "attained") else _offset(b, c, "the offset of the sensor nearest to S")
        t = b.sqrt("t", D * D + r * r - 2 * D * r * cd, "t = that sensor's distance to S")
        if tight:
            gt = b.sqrt("gt", (rs + 2 * dm) * (rs + 2 * dm) + r * r - 2 * (rs + 2 * dm) * r * c,
                        "gt = sqrt((rs + 2dm)^2 + r^2 - 2 (rs + 2dm) r cos alpha)")
            if part == "attained":
                b.assume(And(eq(D, rs + 2 * dm), eq(beta, gt)), "the extreme configuration: D = r_s + 2 d_max, delta = alpha")
                b.claim(eq(t, beta))
            else:
                b.assume(t >= beta, "that sensor reads zero")
                lo = gt - b.real("eps") if nudge else gt
                if nudge:
                    b.assume(Term("eps") > 0, "the wrong variant lowers the tight bound by eps")
                b.assume(beta >= lo, "beta_r >= gt")
                b.claim(D >= rs + 2 * dm)
        else:
            b.assume(t >= beta, "that sensor reads zero")
            g = _g(b, "g", rs, r, c)
            b.assume(beta > 2 * dm + g, "V.3 (2) lower bound with Eq. 10: beta_r > B_r^-1(I_r^safe) + d_max")
            b.claim(D >= rs + 2 * dm)
        blocks.append(b)
    return blocks


# -- Lemma V.2 (1), Lemma V.3 (2)-(4), Eqs. 15-17 ---------------------------------------------


def _v2_influence() -> list[Block]:
    b = Block()
    r, rs, dm, beta = b.reals("r rs dm beta")
    b.assume(And(r > 0, rs >= r, dm > 0), "r = r_r, rs = r_s^safe >= r_r, dm = d_max")
    c, _s = _alpha(b, sine=False)
    g = _g(b, "g", rs, r, c)
    b.assume(beta >= dm + g, "V.2 (1): beta_s >= B_s^-1(I_s^safe) = d_max + g (Eq. 10)")
    b.claim(beta >= rs)
    return [b]


def _bound_vars(b: Block) -> tuple[Term, ...]:
    r, rs, dm = b.reals("r rs dm")
    b.assume(And(r > 0, rs > 0), "r = r_r, rs = r_r^safe")
    c, s = _alpha(b)
    assert s is not None
    g = _g(b, "g", rs, r, c)
    return r, rs, dm, c, s, g


def _eq16(nudge: bool = False) -> list[Block]:
    b = Block()
    r, rs, dm, c, s, g = _bound_vars(b)
    b.assume(dm > 0, "dm = d_max")
    T = dm + g  # B_r^-1(I_r^safe) by Eq. 10
    eq15 = T + dm < rs + r * c
    eq16 = 2 * dm + g < rs + r * c
    eq17 = (dm < rs + r * c - g) if nudge else (2 * dm < rs + r * c - g)
    b.claim(And(Iff(eq15, eq16), Iff(eq16, eq17)))
    return [b]


def _eq17_nonempty(nudge: bool = False) -> list[Block]:
    b = Block()
    r, rs, dm, c, s, g = _bound_vars(b)
    b.assume(dm > 0, "dm = d_max")
    beta = b.real("beta")
    T = dm + g
    eq17 = 2 * dm < rs + r * c - g + (b.real("eps") if nudge else 0)
    if nudge:
        b.assume(Term("eps") > 0, "the wrong variant relaxes Eq. 17 by eps")
    mid = (T + dm + rs + r * c) / 2
    b.claim(And(Implies(And(T + dm < beta, beta < rs + r * c), eq17),
                Implies(eq17, And(T + dm < mid, mid < rs + r * c))))
    return [b]


def _eq17_sign(variant: str, nudge: bool = False) -> list[Block]:
    b = Block()
    r, rs, dm, c, s, g = _bound_vars(b)
    bound2 = rs + r * c - g  # twice Eq. 17's bound
    if variant == "p_le_2":
        hi = b.real("eps") if nudge else num(0)
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant admits cos alpha up to eps > 0")
        b.assume(c <= hi, "alpha >= pi/2: p <= 2, or a gap of at least 180 degrees")
        b.assume(dm > 0, "dm = d_max > 0")
        b.claim(Not(2 * dm < bound2))
    elif variant == "positive":
        extra = b.real("eps") if nudge else num(0)
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant asks for eps more")
        b.claim(Iff(bound2 > 0, 4 * rs * c > r * s * s + extra))
    elif variant == "p3":
        lo = num(0) if nudge else num(Fraction(1, 2))
        b.assume(c >= lo, "alpha <= pi/3: p >= 3 equally spaced, or every gap at most 120 degrees"
                 if not nudge else "the wrong variant: alpha <= pi/2 (p >= 2)")
        b.assume(rs >= 2 * r, "r_r^safe >= 2 r_r (model.geometry)")
        b.claim(And(bound2 > 0, bound2 < 2 * r))
    elif variant == "asymmetric":
        b.assume(And(c <= num(Fraction(1, 2)), s > 0), "pi/3 <= alpha < pi: the largest gap of p >= 3 sensors")
        b.assume(rs >= 2 * r, "r_r^safe >= 2 r_r (model.geometry)")
        b.claim(bound2 > 0)
    return [b]


def _eq17_tight(nudge: bool = False) -> list[Block]:
    b = Block()
    r, rs, dm, c, s, g = _bound_vars(b)
    U = b.sqrt("U", rs * rs + r * r + 2 * rs * r * c, "U = sqrt(rs^2 + r^2 + 2 rs r cos alpha) (v3.upper.tight)")
    b.assume(dm > 0, "dm = d_max")
    beta = b.real("beta")
    T = dm + g
    cond = 2 * dm < U - g + (b.real("eps") if nudge else 0)
    if nudge:
        b.assume(Term("eps") > 0, "the wrong variant relaxes the bound by eps")
    mid = (T + dm + U) / 2
    b.claim(And(Implies(And(T + dm < beta, beta <= U), cond), Implies(cond, And(T + dm < mid, mid <= U))))
    return [b]


def _eq17_both(nudge: bool = False) -> list[Block]:
    b = Block()
    r, rs, dm = b.reals("r rs dm")
    b.assume(And(r > 0, rs >= 2 * r, dm > 0), "r = r_r, rs = r_r^safe >= 2 r_r, dm = d_max")
    c, _s = _alpha(b, sine=False)
    b.assume(c > 0, "alpha < pi/2")
    gt2 = (rs + 2 * dm) * (rs + 2 * dm) + r * r - 2 * (rs + 2 * dm) * r * c  # zero.unseen.tight's limit, squared
    U2 = rs * rs + r * r + 2 * rs * r * c  # v3.upper.tight's limit, squared
    hi = r * c + (b.real("eps") if nudge else 0)
    if nudge:
        b.assume(Term("eps") > 0, "the wrong variant relaxes the bound by eps")
    b.claim(Iff(gt2 <= U2, dm <= hi))
    return [b]


@functools.cache
def cos_pi_over(p: int) -> tuple[tuple[int, ...], Fraction, Fraction]:
    """cos(pi/p) as its minimal polynomial (integer coefficients, highest degree first) and a
    rational interval isolating it: the largest real root. Lemma V.3 (3), Eq. 17."""
    import sympy as sp

    X = sp.Symbol("x")
    mp = sp.Poly(sp.minimal_polynomial(sp.cos(sp.pi / p), X), X)
    coeffs = tuple(int(k) for k in mp.all_coeffs())
    (lo, hi), _mult = mp.intervals()[-1]
    lo, hi = mp.refine_root(lo, hi, eps=sp.Rational(1, 10**9))
    if mp.count_roots(lo, hi) != 1:  # pragma: no cover - sympy guarantees isolation
        raise ArithmeticError(f"interval for cos(pi/{p}) does not isolate one root")
    return coeffs, Fraction(int(lo.p), int(lo.q)), Fraction(int(hi.p), int(hi.q))


def _exact_cos(b: Block, p: int, name: str = "c") -> Term:
    coeffs, lo, hi = cos_pi_over(p)
    c = b.real(name)
    b.assume(And(eq(poly(coeffs, c), 0), c >= num(lo), c <= num(hi)),
             f"{name} = cos(pi/{p}): a root of its minimal polynomial, isolated in [{lo}, {hi}]")
    return c


def _eq17_family(nudge: bool = False, ps: Iterable[int] = range(3, 65)) -> list[Block]:
    blocks = []
    for p in ps:
        coeffs, lo, hi = cos_pi_over(p)
        b = Block(label=f"p={p}")
        r, rs = b.reals("r rs")
        b.assume(And(r > 0, rs >= 2 * r), "r = r_r, rs = r_r^safe >= 2 r_r (model.geometry)")
        c = b.real("c")
        b.assume(And(c >= num(lo), c <= num(hi)),
                 f"c in [{lo}, {hi}], which isolates cos(pi/{p}), the largest root of "
                 + " ".join(f"{k:+d}x^{len(coeffs) - 1 - i}" for i, k in enumerate(coeffs) if k))
        g = _g(b, "g", rs, r, c)
        U = b.sqrt("U", rs * rs + r * r + 2 * rs * r * c, "U = the exact upper limit of beta_r (v3.upper.tight)")
        paper2 = rs + r * c - g  # twice Eq. 17's bound
        exact2 = U - g  # twice the exact bound (eq17.tight)
        if nudge:
            b.claim(exact2 <= paper2)
        else:
            b.claim(And(paper2 > 0, paper2 < exact2, exact2 < 2 * r))
        blocks.append(b)
    return blocks




def _v3_upper(tight: bool = False, nudge: bool = False) -> list[Block]:
    blocks = []
    for part in ("bound", "attained") if tight else ("bound",):
        b = Block(label=part if tight else "")
        r, rs, D = b.reals("r rs D")
        b.assume(And(r > 0, rs >= 2 * r), "r = r_r, rs = r_r^safe >= 2 r_r (model.geometry)")
        c, _s = _alpha(b, sine=False)
        if part == "attained":
            cd = b.real("cd")
            b.assume(And(cd >= -c, cd <= 1), "cd = cos delta, delta = the angle of any sensor of robot 1 from the "
                     "direction of robot 2; the worst orientation puts every sensor within pi - alpha of it")
        else:
            cd = _offset(b, c, "the angle from the direction of robot 2 of robot 1's sensor nearest the "
                         "opposite direction", at_least=False)
        t = b.sqrt("t", D * D + r * r - 2 * D * r * cd, "t = that sensor's distance to robot 2's centre")
        beta = b.real("beta")
        if part == "attained":
            U = b.sqrt("U", rs * rs + r * r + 2 * rs * r * c, "U = sqrt(rs^2 + r^2 + 2 rs r cos alpha)")
            b.assume(eq(D, rs), "the robots are r_r^safe apart")
            b.claim(t <= U)
        else:
            b.assume(D >= rs, "the robots are at least r_r^safe apart")
            if tight:
                U = b.sqrt("U", rs * rs + r * r + 2 * rs * r * c, "U = sqrt(rs^2 + r^2 + 2 rs r cos alpha)")
                hi = U + b.real("eps") if nudge else U
                if nudge:
                    b.assume(Term("eps") > 0, "the wrong variant allows eps more")
                b.assume(And(beta > 0, beta <= hi), "beta_r <= U")
            else:
                b.assume(And(beta > 0, beta < rs + r * c), "V.3 (2): beta_r < r_r^safe + r_r cos alpha")
            b.claim(t >= beta)
        blocks.append(b)
    return blocks


# -- Eq. 18 and Lemma V.5 (2) ----------------------------------------------------------------


def _eq18(variant: str, nudge: bool = False) -> list[Block]:
    b = Block()
    R, ell, w, rho = b.reals("R ell w rho")
    b.assume(And(R > 0, ell > 0, ell <= 2 * R), "R = r_g^encap, ell = beta_r + r_r <= 2 R")
    b.assume(And(w >= -1, w < 1), "w = cos(2 pi / n) for n >= 2 robots")
    chord2 = 2 * rho * rho * (1 - w)  # squared distance of neighbours, n equally spaced at radius rho
    if variant == "outer":
        b.assume(2 * R * R * w <= 2 * R * R - ell * ell, "n <= n_0 (Eq. 18), i.e. w <= 1 - ell^2 / (2 R^2)")
        b.assume(eq(rho, R), "the robots on the outer circle")
        extra = b.real("eps") if nudge else num(0)
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant asks for eps more")
        b.claim(chord2 >= ell * ell + extra)
    elif variant == "anywhere":
        rgs = b.real("rgs")
        b.assume(And(rgs > 0, rgs < R), "rgs = r_g^safe < r_g^encap")
        b.assume(2 * R * R * w <= 2 * R * R - ell * ell, "n <= n_0 (Eq. 18)")
        b.assume(And(rho > rgs, rho <= R), "the robots rest on a circle of the annulus (Eq. 4)")
        b.claim(chord2 >= ell * ell)
    elif variant == "inner":
        rgs = b.real("rgs")
        b.assume(And(rgs > 0, rgs < R), "rgs = r_g^safe < r_g^encap")
        b.assume(2 * rgs * rgs * w <= 2 * rgs * rgs - ell * ell, "n <= n_0 evaluated at r_g^safe")
        lo = rgs - b.real("eps") if nudge else rgs
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant admits circles slightly inside r_g^safe")
        b.assume(And(rho >= lo, rho <= R), "the robots rest on a circle of the annulus")
        b.claim(chord2 >= ell * ell)
    return [b]


def _v5_annulus(exact: bool = False, nudge: bool = False) -> list[Block]:
    blocks = []
    for part in ("bound", "attained") if exact else ("bound",):
        b = Block(label=part if exact else "")
        r, rgs, dm, R, D = b.reals("r rgs dm R D")
        b.assume(And(r > 0, rgs > r, dm > 0), "r = r_r, rgs = r_g^safe > r_r, dm = d_max")
        c, _s = _alpha(b, sine=False)
        g = _g(b, "g", rgs, r, c)
        if exact:
            lo = r + 2 * dm + g - (b.real("eps") if nudge else 0)
            if nudge:
                b.assume(Term("eps") > 0, "the wrong variant lowers the corrected bound by eps")
            b.assume(R >= lo, "R = r_g^encap >= r_r + 2 d_max + g (the corrected condition)")
        else:
            b.assume(R >= rgs + 2 * dm, "V.5 (2): r_g^encap >= r_g^safe + 2 d_max")
        cd = b.real("cd")
        t = b.sqrt("t", D * D + r * r - 2 * D * r * cd, "t = that sensor's distance to the target's centre")
        ux, uy = b.unit("ux", "uy", "the step's direction; the robot is at (D, 0), the target at the origin")
        d = b.real("d")
        newd2 = (D + d * ux) * (D + d * ux) + (d * uy) * (d * uy)
        if part == "attained":
            b.assume(And(eq(D, r + dm + g), eq(cd, 1), eq(ux, 1), eq(d, dm)),
                     "a sensor points at the target from D = r_r + d_max + g; the robot steps d_max straight out")
            b.claim(And(t <= dm + g, D <= R, D > rgs, eq(newd2, (r + 2 * dm + g) * (r + 2 * dm + g))))
        else:
            b.assume(And(D > rgs, D <= R), "the robot is in the annulus (Eq. 4)")
            b.assume(And(cd >= c, cd <= 1), "cd = cos delta, delta = the offset of the sensor nearest to the target; |delta| <= alpha")
            b.assume(t <= dm + g, "the target's signal triggers avoidance: max(Z_g) >= I_g^safe (Eq. 10)")
            b.assume(ux >= 0, "the step does not approach the target (Eq. 11)")
            b.assume(And(d >= 0, d <= dm), "0 <= d <= d_max")
            b.claim(newd2 <= R * R)
        blocks.append(b)
    return blocks


# --------------------------------------------------------------------------------------
# Registry


# --------------------------------------------------------------------------------------
# The corrected controller's robot-avoidance certificate (docs/theory.md)


def _eq13_infeasible(nudge: bool = False) -> list[Block]:
    b = Block(label="under-V.3-(2)")
    r, rs, dm, beta, ca, L, d, m = b.reals("r rs dm beta ca L d m")
    b.assume(And(r > 0, rs > 0, dm > 0, ca > 0, ca <= 1), "r = r_r, rs = r_r^safe, dm = d_max, ca = cos(alpha)")
    if not nudge:
        b.assume(beta < rs + r * ca, "Lemma V.3 (2), upper bound: beta_r < r_r^safe + r_r cos(pi/p)")
    else:
        b.assume(beta > 0, "the wrong variant drops V.3 (2)'s upper bound on beta_r")
    b.assume(And(L >= 0, L < beta), "sensor l reads a robot: d_r^l = B_r^-1(z_r^l) < beta_r")
    b.assume(And(d >= 0, d <= dm), "a step 0 <= d <= d_max")
    b.assume(And(m >= 0, m >= r - d), "m = |c_{T+1} - A_l| >= r_r - d (the sensor sits r_r from c_T)")
    b.claim(L - m < rs + dm)
    return [b]


def _eq13_feasible() -> list[Block]:
    b = Block(label="best-step")
    r, rs, dm, ca = b.reals("r rs dm ca")
    b.assume(And(r > 0, rs >= 2 * r, dm > 0, ca > 0, ca <= 1),
             "r = r_r, rs = r_r^safe >= 2 r_r, dm = d_max, ca = cos(alpha), alpha < pi/2")
    g = _g(b, "g", rs, r, ca)
    beta = b.real("beta")
    b.assume(And(2 * dm + g < beta, beta < rs + r * ca),
             "Lemma V.3 (2) with Eq. 10: B_r^-1(I_r^safe) + d_max = 2 d_max + g < beta_r < r_r^safe + r_r cos(alpha)")
    L = b.real("L")
    b.assume(And(L >= rs - r, L < beta),
             "sensor l reads a neighbour at least r_r^safe from the centre: r_r^safe - r_r <= d_r^l < beta_r")
    C, d = b.reals("C d")
    b.assume(And(eq(C, 1), Or(And(dm <= r, eq(d, dm)), And(dm > r, eq(d, r)))),
             "the heading at sensor l (C = cos(phi^l - theta) = 1) and the step d = min(d_max, r_r): of all "
             "headings and steps 0 <= d <= d_max they minimise |c_{T+1} - A_l| (it is at least |r_r - d|), so "
             "Eq. 13 holds for some step iff it holds for this one")
    m = b.sqrt("m", d * d + r * r - 2 * d * r * C, "m = |c_{T+1} - A_l| (Eq. 13's root)")
    b.claim(L - m >= rs + dm)
    return [b]


def _eq14_sign() -> list[Block]:
    b = Block(label="reference-robot")
    r, rs, dm = num(Fraction(1, 2)), num(Fraction(13, 10)), num(Fraction(7, 100))
    K = rs + dm
    c, s = b.unit("c", "s", "alpha = pi/p, half the gap between adjacent sensors: (c, s) = (cos alpha, sin alpha)")
    b.assume(And(s > 0, c >= num(Fraction(1, 2))), "0 < alpha <= pi/3 (p >= 3)")
    g = _g(b, "g", rs, r, c)
    beta = b.real("beta")
    b.assume(And(2 * dm + g < beta, beta < rs + r * c),
             "the reference robot (r_r = 1/2, r_r^safe = 13/10, d_max = 7/100) and any beta_r allowed by "
             "V.3 (2) with Eq. 10")
    x, y = b.reals("x y")
    b.assume(x * x + y * y >= rs * rs,
             "the robot at the origin heading (1, 0), midway between sensors k at -alpha and l at +alpha; "
             "a neighbour S = (x, y) at least r_r^safe away now")
    dl2 = (x - r * c) * (x - r * c) + (y - r * s) * (y - r * s)
    dk2 = (x - r * c) * (x - r * c) + (y + r * s) * (y + r * s)
    b.assume(dl2 < dk2, "d_r^l < d_r^k: l is the flanking sensor nearer S, the one Eq. 13 uses")
    L = b.real("L")
    b.assume(And(L >= 0, eq(L * L, dl2), L < beta),
             "L = d_r^l = |S - A_l| < beta_r: S is the only robot sensor l reads, so its reading distance is exact")
    d = b.real("d")
    b.assume(And(d >= 0, d <= dm), "a step 0 <= d <= d_max along the heading")
    delta = (L - K) * (L - K) - r * r * s * s
    b.assume(And(delta >= 0, Or(d <= r * c, (d - r * c) * (d - r * c) <= delta)),
             "Eq. 14 as printed admits d: Delta = (d_r^l - r_r^safe - d_max)^2 - r_r^2 sin^2(phi^l - theta) >= 0 and "
             "d <= r_r cos(phi^l - theta) + sqrt(Delta) (phi^l - theta = alpha)")
    b.claim((x - d) * (x - d) + y * y >= rs * rs)
    return [b]
