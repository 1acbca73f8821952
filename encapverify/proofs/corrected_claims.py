"""Encodings of the corrected controller's obligations (docs/theory.md T1-T6): the certificates
and the free-step and pair lemmas, each with the deliberately wrong variant its ``nudge`` selects."""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction
from typing import Any

from encapverify.premises import PAIR_FLOOR, PAIR_SENSOR_MARGIN
from encapverify.proofs.terms import And, Block, Iff, Or, Term, eq, num

_WHO_MOVES = {(True, True): "both-move", (True, False): "only-i-moves", (False, True): "only-j-moves",
              (False, False): "neither-moves"}
"""The four cases of a step of robots i and j (whether each moves), by block label."""


def _whoever_moves(pair: Callable[[bool, bool, bool | str], Block], nudge: bool | str) -> list[Block]:
    """A pair-separation claim in all four cases. Its wrong variant (``nudge=True``) nudges the rule
    in the first case (both move); ``nudge=<a case's label>`` builds that case alone with the moving
    robots' certificates dropped (with neither moving, the invariant that the pair starts r_r^safe apart)."""
    cases = list(_WHO_MOVES)
    if nudge is True:
        return [pair(*cases[0], True)]
    if nudge:
        return [pair(i, j, "uncertified") for i, j in cases if _WHO_MOVES[(i, j)] == nudge]
    return [pair(i, j, False) for i, j in cases]


def _cert_pair(moves_i: bool, moves_j: bool, nudge: bool | str = False) -> Block:
    """One case of a step of two robots i and j under the certificate, in the frame with j's centre
    at step t at the origin and i's centre at step t + 1 on the positive x axis (a rotation).
    ``nudge``: True certifies against r_r^safe alone; ``"uncertified"`` drops the movers'
    certificates (with neither moving, the invariant)."""
    b = Block(label=_WHO_MOVES[(moves_i, moves_j)])
    rs, dm, X, u, v = b.reals("rs dm X u v")
    b.assume(And(rs > 0, dm > 0, X >= 0), "rs = r_r^safe > 0, dm = d_max > 0; i's next centre is (X, 0), j's centre at t is (0, 0)")
    rho = rs if nudge is True else rs + dm  # the wrong variant certifies against r_r^safe alone
    keep = nudge != "uncertified"
    if moves_i:
        if keep:
            b.assume(X >= rho, "i moves: the certificate puts its next centre at least r_r^safe + d_max from j's centre at t")
    elif keep or moves_j:
        b.assume(X >= rs, "i stays (d = 0, always certified); the pair was at least r_r^safe apart at t")
    if moves_j:
        b.assume(u * u + v * v <= dm * dm, "j moves at most d_max (Eq. 1) to (u, v)")
        if not moves_i and keep:
            b.assume((X - u) * (X - u) + v * v >= rho * rho,
                     "j's certificate: (u, v) at least r_r^safe + d_max from i's centre at t, which i keeps")
    else:
        b.assume(And(eq(u, 0), eq(v, 0)), "j stays (d = 0)")
    b.claim((X - u) * (X - u) + v * v >= rs * rs)
    return b


def _cert_step(nudge: bool | str = False) -> list[Block]:
    return _whoever_moves(_cert_pair, nudge)


def _cert_arc(nudge: bool = False) -> list[Block]:
    b = Block(label="arc")
    R, px, py = b.reals("R px py")
    b.assume(R > 0, "a circle of radius R about the origin; p = the next centre minus the circle's centre")
    u1, v1 = b.unit("u1", "v1", "a point of the circle in direction (u1, v1)")
    u2, v2 = b.unit("u2", "v2", "another point in direction (u2, v2)")
    closer = px * u1 + py * v1 >= px * u2 + py * v2
    b.assume(closer if not nudge else px * u1 + py * v1 <= px * u2 + py * v2,
             "direction 1 is at least as close in angle to p as direction 2" if not nudge else
             "the wrong variant takes the direction farther in angle")
    b.claim((px - R * u1) ** 2 + (py - R * v1) ** 2 <= (px - R * u2) ** 2 + (py - R * v2) ** 2)
    return [b]


def _cert_free(nudge: bool = False) -> list[Block]:
    def radius(b: Block, T: Term, dm: Term) -> None:
        b.assume(And(T >= 2 * dm, eq((T - 2 * dm) * (T - 2 * dm), Term("rs") * Term("rs") + 4 * dm * dm)),
                 "T = 2 d_max + sqrt(rs^2 + 4 d_max^2): every point of D(c + 2 s, sqrt(rs^2 + 4 |s|^2)), |s| <= d_max, is within T of c")
    b = _silent("silent-sensors", radius, "the premise corrected.certificate.free_step", nudge,
                t_text="t = |q - c| <= T: q in the reciprocal certificate's disk of a step of at most d_max")
    reach = Block(label="reach")
    rs2, dm2, d, T2, w = reach.reals("rs dm d T w")
    reach.assume(And(rs2 > 0, dm2 > 0, d >= 0, d <= dm2), "a step of length 0 <= d <= d_max")
    if nudge:  # the worst-case rule's reach, which the reciprocal disk exceeds
        reach.assume(eq(T2, rs2 + 2 * dm2), "the wrong variant: T = r_r^safe + 2 d_max")
    else:
        reach.assume(And(T2 >= 2 * dm2, eq((T2 - 2 * dm2) * (T2 - 2 * dm2), rs2 * rs2 + 4 * dm2 * dm2)),
                     "T = 2 d_max + sqrt(rs^2 + 4 d_max^2)")
    reach.assume(And(w >= 0, eq(w * w, rs2 * rs2 + 4 * d * d)), "w = sqrt(rs^2 + 4 d^2), the certificate disk's radius")
    reach.claim(2 * d + w <= T2)  # the disk about c + 2 s lies within 2 d + w of c
    return [b, reach]


def _wall_chord(nudge: bool = False) -> list[Block]:
    b = Block(label="chord")
    h, t, yx, yy = b.reals("h t yx yy")
    b.assume(And(h > 0, t >= h), "a = (0, 0) the sensor, x0 = (h, 0) its nearest boundary point, t in [h, beta_e]")
    b.assume(eq(yx * yx + yy * yy, t * t), "y on the circle of radius t about a")
    b.assume(yx <= h if not nudge else yx >= h,
             "y on a's side of the tangent line x = h at x0, where the convex arena lies" if not nudge else
             "the wrong variant puts y beyond the tangent line")
    b.claim((yx - h) * (yx - h) + yy * yy >= t * t - h * h)
    return [b]


def _wall_free(nudge: bool = False) -> list[Block]:
    b = Block(label="silent-sensors")
    r, re, dm, beta, ca, C, s = b.reals("r re dm beta ca C s")
    b.assume(And(r > 0, re > 0, dm > 0, beta > 0, ca > 0, ca <= 1), "r = r_r, re = r_e^safe, dm = d_max, beta = beta_e, ca = cos(alpha)")
    if not nudge:
        b.assume(beta + r * ca > re + dm, "the premise corrected.boundary.free_step")
    b.assume(And(C >= ca, C <= 1), "C = u . v: the sensor nearest in angle to the direction u is within alpha of it")
    b.assume(And(s >= -dm, s <= dm), "s = u . (c' - c): a step of at most d_max")
    b.claim(r * C + beta >= s + re)  # support of D(A_k, beta_e) in direction u >= support of D(c', r_e^safe), frame of c
    return [b]


def _cert_reciprocal_pair(moves_i: bool, moves_j: bool, nudge: bool | str) -> Block:
    b = Block(label=_WHO_MOVES[(moves_i, moves_j)])
    rs, D, a, bb, u, v = b.reals("rs D a b u v")
    keep = nudge != "uncertified"   # that wrong variant drops the movers' certificates (with neither moving, the invariant)
    b.assume(And(rs > 0, D >= rs) if keep or moves_i or moves_j else And(rs > 0, D >= 0),
             "rs = r_r^safe > 0; i's centre at t is (0, 0), j's is (D, 0), at least r_r^safe apart (the invariant)")
    # the wrong variant certifies |x - s| >= sqrt(rs^2 + |s|^2), i.e. s . x <= (|x|^2 - rs^2) / 2: each robot
    # takes half the slack instead of a quarter
    k, w = (1, 1) if nudge is True else (4, 2)

    def certified(x: Any, y: Any, p: Any, q: Any) -> Any:
        # the step (p, q) of a robot whose neighbour's centre, a point of its F, is (x, y) from it
        return (x - w * p) ** 2 + (y - w * q) ** 2 >= rs * rs + k * (p * p + q * q)

    if moves_i and keep:
        b.assume(certified(D, num(0), a, bb),
                 "i steps by (a, b): its certificate puts j's centre, a point of F_i (v1.reading and the invariant), at "
                 "least sqrt(rs^2 + 4 |s_i|^2) from c_i + 2 s_i")
    elif not moves_i:
        b.assume(And(eq(a, 0), eq(bb, 0)), "i stays (d = 0, always certified)")
    if moves_j and keep:
        b.assume(certified(-D, num(0), u, v),
                 "j steps by (u, v): its certificate puts i's centre, a point of F_j, at least sqrt(rs^2 + 4 |s_j|^2) "
                 "from c_j + 2 s_j")
    elif not moves_j:
        b.assume(And(eq(u, 0), eq(v, 0)), "j stays (d = 0)")
    b.claim((D + u - a) * (D + u - a) + (v - bb) * (v - bb) >= rs * rs)
    return b


def _cert_reciprocal(nudge: bool | str = False) -> list[Block]:
    return _whoever_moves(_cert_reciprocal_pair, nudge)


def _cert_reciprocal_contact(nudge: bool = False) -> list[Block]:
    b = Block(label="contact")
    rs, d = b.reals("rs d")
    b.assume(And(rs > 0, d > 0), "rs = r_r^safe; the robot at the origin, a neighbour's centre at (rs, 0), at contact")
    cx, sx = b.unit("cx", "sx", "the heading of a step of length d > 0")
    px, py = d * cx, d * sx
    if nudge:  # the wrong variant: the worst-case rule, the next centre at least r_r^safe + d from the neighbour
        passes = (px - rs) ** 2 + py ** 2 >= (rs + d) ** 2
    else:  # the reciprocal certificate at the neighbour's centre x: |x - 2 s|^2 >= rs^2 + 4 |s|^2
        passes = (rs - 2 * px) ** 2 + (2 * py) ** 2 >= rs * rs + 4 * d * d
    b.claim(Iff(passes, cx <= 0))
    return [b]


def _cert_contact(nudge: bool = False) -> list[Block]:
    b = Block(label="contact")
    rs, dm, d = b.reals("rs dm d")
    b.assume(And(rs > 0, dm > 0), "rs = r_r^safe, dm = d_max; the robot at the origin, a neighbour at (D, 0)")
    D = rs + dm / 2 if nudge else rs
    cx, sx = b.unit("cx", "sx", "the heading of the step")
    b.assume(And(d > 0, d <= dm), "a step 0 < d <= d_max")
    b.assume((d * cx - D) ** 2 + (d * sx) ** 2 >= (rs + dm) ** 2,
             "the neighbour's true centre, a point of F, is at least r_r^safe + d_max from the next centre (certified)")
    b.claim(And(eq(d, dm), eq(cx, -1)))
    return [b]


PAIR_EPS = Fraction(1, 10**7)
"""T6's room for the simulator's floats: the certificate's disk widened, and the robot's own disk
narrowed, by this relative amount, a hundred times the certificate's margin ``1e-9``."""
PAIR_NU = 2 * PAIR_EPS / PAIR_FLOOR
"""How far behind the perpendicular to ``h`` a point of the widened disk can lie (``cos(xi) > -PAIR_NU``)."""
PAIR_KAPPA = 7 * PAIR_EPS
"""What the widening costs block cover-far, in units of ``(r_r^safe)^2``."""
PAIR_THETA = Fraction(1, 10**6)
"""The relative room T6 leaves between a covered point and the neighbour, for the inverted readings:
``|x - A_e|^2 < (1 - PAIR_THETA) |q - A_e|^2``."""


def _pair_alpha(b: Block, nudge: bool) -> tuple[Term, Term]:
    """``ca = cos(alpha)``, ``sa = sin(alpha)`` under the premise corrected.deadlock.sensors (the
    wrong variant: alpha < pi/4 only)."""
    ca, sa = b.reals("ca sa")
    b.assume(And(ca > 0, sa >= 0, eq(ca * ca + sa * sa, 1)), "ca = cos(alpha), sa = sin(alpha), alpha half the largest sensor gap")
    if nudge:
        b.assume(2 * ca * ca > 1, "the wrong variant: alpha < pi/4 only")
    else:
        b.assume(4 * ca * ca > 3, "the premise corrected.deadlock.sensors: alpha < pi/6 (cos(alpha) > sqrt(3)/2)")
    return ca, sa


def _dead_pair(nudge: bool = False) -> list[Block]:
    """docs/theory.md T6: the robot at the origin steps d along h = (1, 0), the direction of its sensor
    nearest in angle to the way straight away from its only neighbour q; x = R (cx, sx) is a point of
    the certificate's disk outside D(0, r_r^safe), e the direction of the sensor nearest x."""
    ang = Block(label="angle")
    ca, sa = _pair_alpha(ang, nudge)
    ct, st = ang.unit("ct", "st", "tau: the bearing of e from x's direction")
    ang.assume(ct >= ca, "|tau| <= alpha: e is the sensor nearest x in angle")
    cw, sw = ang.unit("cw", "sw", "omega: the bearing of w = -q / |q| (straight away from q) from h")
    ang.assume(cw >= ca, "|omega| <= alpha: h is the sensor direction nearest w in angle")
    cd, sd = ct * cw + st * sw, st * cw - ct * sw  # cos and sin of tau - omega
    ang.claim(And(cd >= 2 * ca * ca - 1, sd <= 2 * ca * sa, sd >= -(2 * ca * sa)))

    brg = Block(label="bearing")
    ca, sa = _pair_alpha(brg, nudge)
    cx, sx, cd, sd = brg.reals("cx sx cd sd")
    brg.assume(And(eq(cx * cx + sx * sx, 1), cx > -num(PAIR_NU)), "x's direction; x lies at most 2 10^-4 behind the perpendicular (block cover-far)")
    ax = brg.sqrt("ax", sx * sx, "ax = |sin(xi)|")
    brg.assume(And(cd >= 2 * ca * ca - 1, cd <= 1, sd <= 2 * ca * sa, sd >= -(2 * ca * sa)), "cd, sd = cos, sin of tau - omega (block angle)")
    brg.claim(cx * cd - sx * sd >= cx * (2 * ca * ca - 1) - ax * (2 * ca * sa) - 2 * num(PAIR_NU))  # = e . w by block distances

    mono = Block(label="farther")
    r, rs, D, C = mono.reals("r rs D C")
    mono.assume(And(r > 0, rs > r), "r = r_r, rs = r_r^safe > r_r")
    mono.assume(D >= rs, "D = |q| >= r_r^safe (T1's invariant)")
    mono.assume(And(C >= -1, C <= 1), "C = e . w")
    mono.claim(D * D + 2 * r * D * C >= rs * rs + 2 * r * rs * C)  # |q - r e|^2 - r^2 is least at D = r_r^safe

    dist = Block(label="distances")
    r, D, R = dist.reals("r D R")
    cx, sx = dist.unit("cx", "sx", "x / |x|, at bearing xi from h = (1, 0)")
    ct, st = dist.unit("ct", "st", "tau: e is x's direction turned by tau")
    cw, sw = dist.unit("cw", "sw", "omega: w = -q / |q| = (cw, sw)")
    ex, ey = cx * ct - sx * st, sx * ct + cx * st  # e
    qa = (-D * cw - r * ex) ** 2 + (-D * sw - r * ey) ** 2
    xa = (R * cx - r * ex) ** 2 + (R * sx - r * ey) ** 2
    cd, sd = ct * cw + st * sw, st * cw - ct * sw  # cos and sin of tau - omega
    C = cx * cd - sx * sd  # e . w = cos(xi + tau - omega)
    dist.claim(eq(qa - xa, D * D + 2 * r * D * C - R * R + 2 * r * R * ct))  # |q - A|^2 - |x - A|^2, A = r_r e

    eps, lam, nu, kap = num(PAIR_EPS), num(PAIR_FLOOR), num(PAIR_NU), num(PAIR_KAPPA)

    def widened(blk: Block) -> tuple[Term, ...]:
        """The step and a point x = R (cx, sx) of the certificate's disk widened for the floats."""
        r, rs, dm, d, R, ca = blk.reals("r rs dm d R ca")
        blk.assume(And(ca > 0, ca <= 1), "ca = cos(alpha)")
        blk.assume(And(r > 0, rs > r), "r = r_r, rs = r_r^safe > r_r")
        blk.assume(And(dm > 0, 2 * dm <= r * (2 * ca * ca - 1)), "the premise corrected.deadlock.step: 2 d_max <= r_r cos(2 alpha)")
        blk.assume(And(d >= lam * rs, d <= dm), "the full step d = d_max, at least 10^-3 r_r^safe (premise corrected.deadlock.step_floor)")
        cx, sx = blk.unit("cx", "sx", "x / |x|")
        blk.assume(And(R >= rs * (1 - eps), R * R - 4 * d * R * cx + 4 * d * d < (rs * rs + 4 * d * d) * (1 + eps) * (1 + eps)),
                   "x = R (cx, sx) outside D(0, r_r^safe (1 - 10^-7)) and inside the certificate's disk widened by 10^-7: "
                   "|x - 2 d h| < sqrt(r_r^safe^2 + 4 d^2) (1 + 10^-7), room for the simulator's floats")
        return r, rs, d, R, ca, cx

    behind = Block(label="cover-behind")
    r, rs, d, R, ca, cx = widened(behind)
    behind.claim(cx > -nu)

    mu = (1 + eps) * (1 + eps) - 1
    slack = Block(label="cover-slack")
    r, rs, d, R, ca, cx = widened(slack)
    slack.claim(rs * rs - R * R > -4 * d * R * cx - mu * (rs * rs + 4 * d * d))

    prod = Block(label="cover-product")
    r, rs, dm, d, R, E, ca, cx = prod.reals("r rs dm d R E ca cx")
    prod.assume(And(ca > 0, ca <= 1, r > 0, rs > r), "ca = cos(alpha), r = r_r, rs = r_r^safe > r_r")
    prod.assume(And(dm > 0, 2 * dm <= r * (2 * ca * ca - 1), d > 0, d <= dm), "the premise corrected.deadlock.step; 0 < d <= d_max")
    prod.assume(cx <= 1, "cx = cos(xi)")
    prod.assume(R >= rs * (1 - eps), "x outside D(0, r_r^safe (1 - 10^-7))")
    prod.assume(And(E >= ca, E <= 1), "E = e . x / |x| = cos(tau) >= cos(alpha)")
    prod.claim(R * (2 * r * E - 4 * d * cx) >= rs * (1 - eps) * (2 * r * E - 4 * d * cx))

    far = Block(label="cover-far")
    r, rs, dm, d, R, E, ca, cx = far.reals("r rs dm d R E ca cx")
    far.assume(And(ca > 0, ca <= 1, r > 0, rs > r), "ca = cos(alpha), r = r_r, rs = r_r^safe > r_r")
    far.assume(And(dm > 0, 2 * dm <= r * (2 * ca * ca - 1), d > 0, d <= dm), "the premise corrected.deadlock.step; 0 < d <= d_max")
    far.assume(And(cx > -nu, cx <= 1), "block cover-behind; cx = cos(xi)")
    far.assume(rs * rs - R * R > -4 * d * R * cx - mu * (rs * rs + 4 * d * d), "block cover-slack")
    far.assume(R * (2 * r * E - 4 * d * cx) >= rs * (1 - eps) * (2 * r * E - 4 * d * cx), "block cover-product")
    far.assume(And(E >= ca, E <= 1), "E = e . x / |x| = cos(tau) >= cos(alpha)")
    far.assume(2 * d < rs, "2 d <= r_r cos(2 alpha) < r_r^safe")
    far.claim(rs * rs - R * R + 2 * r * R * E > rs * (2 * r * ca - 4 * d * cx) - kap * rs * rs)

    lean = Block(label="cover-lean")
    ca, sa = _pair_alpha(lean, nudge)
    r, dm, d, C, cx, ax = lean.reals("r dm d C cx ax")
    lean.assume(And(r > 0, dm > 0, 2 * dm <= r * (2 * ca * ca - 1)), "the premise corrected.deadlock.step")
    lean.assume(And(d > 0, d <= dm), "0 < d <= d_max")
    lean.assume(And(cx > -nu, cx <= 1, ax >= 0, ax <= 1), "cx = cos(xi) (block cover-behind), ax = |sin(xi)|")
    lean.assume(C >= cx * (2 * ca * ca - 1) - ax * (2 * ca * sa) - 2 * nu, "C = e . w (block bearing)")
    lean.claim(r * C + r * ca - 2 * d * cx >= r * ca * (1 - 2 * sa) - 3 * nu * r)

    ahead = Block(label="cover-bearing")
    ca, sa = _pair_alpha(ahead, nudge)
    r, rs, X = ahead.reals("r rs X")
    ahead.assume(And(r > 0, rs > r), "r = r_r, rs = r_r^safe > r_r")
    ahead.assume(X >= r * ca * (1 - 2 * sa) - 3 * nu * r, "X = r_r C + r_r cos(alpha) - 2 d cos(xi) (block cover-lean)")
    if nudge:
        ahead.assume(r * ca * (1 - 2 * sa) >= 0, "the wrong variant: the sensor margin at 0 (alpha up to 30 degrees, no room for the floats)")
    else:
        ahead.assume(r * ca * (1 - 2 * sa) >= num(PAIR_SENSOR_MARGIN) * rs,
                     "the premise corrected.deadlock.sensor_margin: r_r cos(alpha) (1 - 2 sin(alpha)) >= 10^-3 r_r^safe")
    ahead.claim(2 * rs * X > kap * rs * rs + num(PAIR_THETA) * (rs + r) * (rs + r))

    cov = Block(label="cover")
    r, rs, R, C, E, ca, d, cx, L = cov.reals("r rs R C E ca d cx L")
    cov.assume(rs > 0, "rs = r_r^safe")
    cov.assume(eq(L, rs * rs - R * R + 2 * r * R * E), "L = r_r^safe^2 - R^2 + 2 r_r R E")
    cov.assume(L > rs * (2 * r * ca - 4 * d * cx) - kap * rs * rs, "block cover-far")
    cov.assume(2 * rs * (r * C + r * ca - 2 * d * cx) > kap * rs * rs + num(PAIR_THETA) * (rs + r) * (rs + r), "block cover-bearing")
    cov.claim(L + 2 * r * rs * C > num(PAIR_THETA) * (rs + r) * (rs + r))  # with farther, distances: |q - r_r e|^2 (1 - 10^-6) > |x - r_r e|^2
    return [ang, brg, mono, dist, behind, slack, prod, far, lean, ahead, cov]


def _silent(label: str, reach: Callable[[Block, Term, Term], None], premise_text: str, nudge: bool,
            rs_name: str = "rs", t_text: str = "t = |q - c| <= T", nearest: bool = False) -> Block:
    """Every point within ``T`` of the centre is closer than ``beta`` to the sensor nearest its
    direction, under ``beta^2 > T^2 + r_r^2 - 2 r_r T cos(alpha)`` (the wrong variant drops it);
    ``reach(block, T, d_max)`` says what ``T`` is. With ``nearest`` false the points run from the
    centre out and the premise also needs ``beta > r_r``; with ``nearest`` true they run from the
    smallest ``r_g^safe`` (> r_r) out, the certificate's own disk ``D(c, min r_g^safe)`` holding the
    rest, and the first premise alone suffices: the squared distance is convex in ``t``, and at
    ``t = min r_g^safe`` it is below its value at ``T``."""
    b = Block(label=label)
    r, rs, dm, beta, ca, t = b.reals(f"r {rs_name} dm beta ca t")
    b.assume(And(r > 0, rs > 0, dm > 0, ca > 0, ca <= 1),
             f"r = r_r, {rs_name} = r_{'r' if rs_name == 'rs' else 'g'}^safe, dm = d_max, ca = cos(alpha), alpha < pi/2")
    T = b.real("T")
    reach(b, T, dm)
    if nudge:
        b.assume(beta > r, "the wrong variant drops the premise")
    elif nearest:
        b.assume(beta * beta > T * T + r * r - 2 * r * T * ca, premise_text)
    else:
        b.assume(And(beta > r, beta * beta > T * T + r * r - 2 * r * T * ca), premise_text)
    C = b.real("C")
    b.assume(And(C >= ca, C <= 1), "C = cos of the angle between q's direction and the nearest sensor's, within alpha")
    if nearest:
        lo = b.real("rl")
        b.assume(And(lo > r, lo <= rs), f"rl = the smallest r_g^safe, > r_r (model.geometry: r_g^safe >= r_g + r_r, r_g > 0); {rs_name} the largest")
        b.assume(And(t >= lo, t <= T), t_text)
    else:
        b.assume(And(t >= 0, t <= T), t_text)
    b.claim(t * t + r * r - 2 * t * r * C < beta * beta)  # |q - A_k|^2 by the cosine rule
    return b


def _target_free(nudge: bool = False) -> list[Block]:
    def reach(b: Block, T: Term, dm: Term) -> None:
        b.assume(eq(T, Term("rg") + dm), "T = max r_g^safe + d_max: every point within max r_g^safe (the certificate's "
                 "threshold) of a next centre c', |c' - c| <= d_max, is within T of c")
    b = _silent("silent-sensors", reach, "the premise corrected.target.free_step (beta = beta_g)", nudge, rs_name="rg",
                t_text="t = |x - c| in [min r_g^safe, T]: x a point of F_g (outside D(c, min r_g^safe)) within T",
                nearest=True)
    return [b]


def _hp_nearest(nudge: bool = False) -> list[Block]:
    """docs/theory.md T7: the distance from a sensor at ``r_r u`` to a robot ``q`` of ``Q_e`` is at
    least ``dmin = sqrt(r_s^2 + r_r^2 - 2 r_s r_r cos(Delta))``, ``Delta`` the least angle between
    ``u`` and a bearing of ``Q_e``."""
    b = Block(label="nearest")
    r, rs, rho, C, c = b.reals("r rs rho C c")
    b.assume(And(r > 0, rs > r), "r = r_r, rs = r_r^safe > r_r (model.geometry: r_r^safe >= 2 r_r)")
    b.assume(rho >= rs, "q at distance rho >= r_r^safe from the centre (T1's invariant)")
    b.assume(And(c >= -1, c <= 1, C >= -1, C <= 1), "c = cos of the angle between q and u, C = cos(Delta)")
    b.assume(c <= C if not nudge else c >= C,
             "Delta is the least angle between u and a bearing of Q_e, so c <= C" if not nudge else
             "the wrong variant takes Delta as the largest such angle")
    b.claim(rho * rho + r * r - 2 * rho * r * c >= rs * rs + r * r - 2 * rs * r * C)
    return [b]


def _hp_window(nudge: bool = False) -> list[Block]:
    """docs/theory.md T7: a robot a sensor at ``r_r u`` hears (closer than ``beta_r``, at least
    ``r_r^safe`` from the centre) lies within ``lambda`` of ``u`` in angle, ``cos(lambda) =
    (r_s^2 + r_r^2 - beta_r^2) / (2 r_s r_r)``."""
    b = Block(label="window")
    r, rs, rho, beta, c = b.reals("r rs rho beta c")
    b.assume(And(r > 0, rs > r, beta > 0), "r = r_r, rs = r_r^safe > r_r, beta = beta_r")
    if nudge:
        b.assume(rho > r, "the wrong variant: q anywhere outside the robot's body, rho > r_r, not only beyond r_r^safe")
    else:
        b.assume(rho >= rs, "q at distance rho >= r_r^safe from the centre")
    b.assume(And(c >= -1, c <= 1), "c = cos of the angle between q and u")
    b.assume(rho * rho + r * r - 2 * rho * r * c < beta * beta, "|q - r_r u| < beta_r: the sensor hears q")
    b.claim(2 * rs * r * c > rs * rs + r * r - beta * beta)
    return [b]


def _hp_sector(nudge: bool = False) -> list[Block]:
    """docs/theory.md T7: two points of the annular sector of radii ``rs .. R`` and angular width
    ``w <= pi`` are at most ``S(w)`` apart, ``S^2 = max(2 R^2 (1 - cos w), R^2 + rs^2 - 2 R rs cos w)``."""
    b = Block(label="sector")
    R, rs, r1, r2, cw, cp = b.reals("R rs r1 r2 cw cp")
    b.assume(And(rs > 0, rs <= r1, r1 <= R, rs <= r2, r2 <= R), "radii r1, r2 in [rs, R]")
    b.assume(And(cw >= -1, cw <= cp, cp <= 1),
             "cp = cos of the angle between the two points, at most w <= pi apart in bearing: cp >= cw = cos(w)")
    lhs = r1 * r1 + r2 * r2 - 2 * r1 * r2 * cp
    outer = lhs <= 2 * R * R * (1 - cw)
    b.claim(outer if nudge else Or(outer, lhs <= R * R + rs * rs - 2 * R * rs * cw))
    return [b]


def _hp_behind(nudge: bool | str = False) -> list[Block]:
    """docs/theory.md T7, step 2: at a hull vertex whose edges leave along u1 and u2, a direction v
    at least e beyond the perpendicular to both edges has every robot q at least e behind it. With
    q - c = l1 u1 + l2 u2: block edges bounds (q - c) . v by -sin(e) (l1 + l2), block triangle bounds
    |q - c| by l1 + l2, and block chain joins them."""
    edges = Block(label="edges")
    l1, l2, s, a1, a2 = edges.reals("l1 l2 s a1 a2")
    edges.assume(And(l1 >= 0, l2 >= 0), "q - c = l1 u1 + l2 u2: the hull lies in the cone of its two edges at c")
    edges.assume(And(s >= 0, s <= 1), "s = sin(e)")
    edges.assume(a1 <= -s, "a1 = v . u1 <= -sin(e): v is at least e beyond the perpendicular to edge 1")
    if nudge is not True:
        edges.assume(a2 <= -s, "a2 = v . u2 <= -sin(e): the same for edge 2")
    else:
        edges.assume(a2 <= 0, "the wrong variant asks only v . u2 <= 0 of edge 2")
    edges.claim(l1 * a1 + l2 * a2 <= -s * (l1 + l2))  # (q - c) . v = l1 a1 + l2 a2

    tri = Block(label="triangle")
    l1, l2, c12, n = tri.reals("l1 l2 c12 n")
    if nudge == "triangle":
        tri.assume(And(l1 >= 0, l2 >= 0, c12 >= -1), "the wrong variant: c12 = u1 . u2 without c12 <= 1")
    else:
        tri.assume(And(l1 >= 0, l2 >= 0, c12 >= -1, c12 <= 1), "c12 = u1 . u2")
    tri.assume(And(n >= 0, eq(n * n, l1 * l1 + l2 * l2 + 2 * l1 * l2 * c12)), "n = |l1 u1 + l2 u2| = |q - c|")
    tri.claim(n <= l1 + l2)

    chain = Block(label="chain")
    P, L, n, s = chain.reals("P L n s")
    chain.assume(And(s >= 0, P <= -s * L, n <= L) if nudge != "chain" else And(P <= -s * L, n <= L),
                 "P = (q - c) . v <= -sin(e) L (block edges), n = |q - c| <= L (block triangle)" if nudge != "chain" else
                 "the wrong variant: as block chain, without s = sin(e) >= 0")
    chain.claim(P <= -s * n)
    return [edges, tri, chain]


def _behind(b: Block, rs: Term, d: Term, g: Term, nudge: bool, where: str = "") -> tuple[Term, Term]:
    """A step s = d (cx, sx) and a neighbour at (-(rs + g), 0), at contact (g = 0) or, in the wrong
    variant, g > 0 farther, whose centre (a point of F) the reciprocal certificate passes:
    |x - 2 s|^2 >= rs^2 + 4 d^2. Returns (cx, sx)."""
    cx, sx = b.unit("cx", "sx", "the step's heading, s = d (cx, sx)")
    if nudge:
        b.assume(g > 0, f"the wrong variant: the neighbour{where} is rs + g away, g > 0")
    else:
        b.assume(eq(g, 0), f"the neighbour{where} is at contact, rs away")
    b.assume((-(rs + g) - 2 * d * cx) ** 2 + (2 * d * sx) ** 2 >= rs * rs + 4 * d * d,
             "the reciprocal certificate passes s at the neighbour's centre (-(rs + g), 0), a point of F")
    return cx, sx


def _dead_corridor(nudge: bool = False) -> list[Block]:
    """docs/theory.md R1: robots at contact in a straight chain across two parallel walls, the end
    robots exactly r_e^safe from their wall. In the frame of one robot (at the origin) the chain
    runs along the x axis. Block end: the wall is the line x = r_e^safe (the arena on x <= r_e^safe)
    and the neighbour's centre is at (-r_r^safe, 0); block middle: neighbours at (r_r^safe, 0) and
    (-r_r^safe, 0). Every step s = d (cx, sx), d > 0, that the corrected controller may take is
    parallel to the walls (cx = 0): the boundary certificate passes only steps that keep r_e^safe
    from the boundary (T3), and the reciprocal certificate, at a neighbour's centre x (a point of F),
    only steps with s . x <= (|x|^2 - (r_r^safe)^2) / 4 = 0. The wrong variant puts one neighbour
    g > 0 farther (a chain with slack), and then a step that is not parallel passes."""
    blocks = []
    for label in ("end", "middle"):
        b = Block(label=label)
        rs, d, g = b.reals("rs d g")
        b.assume(And(rs > 0, d > 0), "rs = r_r^safe > 0; a step of length d > 0")
        cx, sx = _behind(b, rs, d, g, nudge, " behind")
        if label == "end":
            b.assume(d * cx <= 0, "the next centre keeps r_e^safe from the wall x = r_e^safe (T3: the boundary "
                                  "certificate passes no other step)")
        else:
            b.assume((rs - 2 * d * cx) ** 2 + (2 * d * sx) ** 2 >= rs * rs + 4 * d * d,
                     "the reciprocal certificate passes s at the other neighbour's centre (rs, 0)")
        b.claim(eq(cx, 0))
        blocks.append(b)
    return blocks


def _dead_diameter(nudge: bool = False) -> list[Block]:
    """docs/theory.md R1 on a disk: the end robot of a chain at contact along a diameter, exactly
    r_e^safe from the circle, has no step at all. In its frame (at the origin) the disk's centre
    is at (-rho, 0), rho = R - r_e^safe > 0, so the boundary certificate (T3) passes only steps
    with |s - (-rho, 0)| <= rho, and the neighbour's centre (-r_r^safe, 0), a point of F, lets the
    reciprocal certificate pass only steps with s . x <= (|x|^2 - (r_r^safe)^2) / 4 = 0. The first
    asks s_x <= -d^2 / (2 rho) < 0 for d > 0, the second s_x >= 0: only d = 0 is left. The wrong
    variant puts the neighbour g > 0 farther, and then a step of some d > 0 passes both."""
    b = Block(label="end on the circle")
    rs, rho, d, g = b.reals("rs rho d g")
    b.assume(And(rs > 0, rho > 0, d >= 0), "rs = r_r^safe > 0; rho = R - r_e^safe > 0; a step of length d >= 0")
    cx, sx = _behind(b, rs, d, g, nudge)
    b.assume((d * cx + rho) ** 2 + (d * sx) ** 2 <= rho * rho,
             "the next centre keeps r_e^safe from the circle: it lies within rho of the disk's centre (-rho, 0) "
             "(T3: the boundary certificate passes no other step)")
    b.claim(eq(d, 0))
    return [b]


def _dead_corner(nudge: bool = False) -> list[Block]:
    """docs/theory.md R1 at a corner: a robot exactly r_e^safe from both walls of a corner, with a
    neighbour at contact in a direction strictly inside the corner's inward cone, has no step at
    all. In its frame (at the origin) the walls' outward unit normals are a = (1, 0) and
    b = (b1, b2) with b2 != 0 (not parallel), so the boundary certificate (T3) passes only steps
    with s . a <= 0 and s . b <= 0, and the neighbour's centre x = -(l a + m b), l, m > 0,
    |x| = r_r^safe (a point of F) lets the reciprocal certificate pass only steps with s . x <= 0.
    Then l (s . a) + m (s . b) >= 0 with both terms <= 0, so s . a = s . b = 0 and s = 0. The
    wrong variant puts the neighbour g > 0 farther, and then a step of some d > 0 passes."""
    b = Block(label="corner")
    rs, d, g, b1, b2, lam, mu, x1, x2 = b.reals("rs d g b1 b2 l m x1 x2")
    b.assume(And(rs > 0, d >= 0), "rs = r_r^safe > 0; a step of length d >= 0")
    b.assume(And(eq(b1 * b1 + b2 * b2, 1), b2 * b2 > 0), "the second wall's outward unit normal b, not parallel to a = (1, 0)")
    b.assume(And(lam > 0, mu > 0, eq(x1, -lam - mu * b1), eq(x2, -mu * b2)),
             "the neighbour's direction x = -(l a + m b) lies strictly inside the corner's inward cone")
    if nudge:
        b.assume(And(g > 0, eq(x1 * x1 + x2 * x2, (rs + g) * (rs + g))), "the wrong variant: the neighbour is rs + g away, g > 0")
    else:
        b.assume(And(eq(g, 0), eq(x1 * x1 + x2 * x2, rs * rs)), "the neighbour is at contact, rs away")
    cx, sx = b.unit("cx", "sx", "the step's heading, s = d (cx, sx)")
    b.assume((x1 - 2 * d * cx) ** 2 + (x2 - 2 * d * sx) ** 2 >= rs * rs + 4 * d * d,
             "the reciprocal certificate passes s at the neighbour's centre x, a point of F")
    b.assume(And(d * cx <= 0, d * (cx * b1 + sx * b2) <= 0),
             "the next centre keeps r_e^safe from both walls (T3: the boundary certificate passes no other step)")
    b.claim(eq(d, 0))
    return [b]


def _wall_below(nudge: bool = False) -> list[Block]:
    """docs/theory.md T8: Eq. 10's boundary distance ``l_e = d_max + S``, ``S = sqrt(r_e^2 + r_r^2 -
    2 r_r r_e cos(alpha))``, is a known-inside radius wide enough for ``wall.free_step``:
    ``l_e + r_r cos(alpha) > r_e + d_max``, that is ``r_r cos(alpha) + S > r_e``."""
    b = Block(label="below-threshold")
    r, re, ca, S = b.reals("r re ca S")
    b.assume(And(r > 0, re > 0, ca > -1), "r = r_r, re = r_e^safe, ca = cos(alpha) with alpha, half the largest sensor gap, below pi")
    b.assume(ca <= 1 if nudge else ca < 1,
             "the wrong variant admits alpha = 0 (a sensor in every direction)" if nudge else
             "alpha > 0: p sensors leave gaps, so cos(alpha) < 1")
    b.assume(And(S >= 0, eq(S * S, re * re + r * r - 2 * r * re * ca)), "S = sqrt(r_e^2 + r_r^2 - 2 r_r r_e cos(alpha)), Eq. 10's term")
    b.claim(r * ca + S > re)
    return [b]


def _target_below(nudge: bool = False) -> list[Block]:
    """docs/theory.md T8: ``f(T) = sqrt(T^2 + r_r^2 - 2 r_r T cos(alpha))`` grows more slowly than
    ``T``: ``f(R + d) < f(R) + d`` for ``d > 0``. With ``R = r_g^safe`` and ``d = d_max``, Eq. 10's
    target distance ``l_g = d_max + f(r_g^safe)`` exceeds ``f(r_g^safe + d_max)``, the radius
    ``target.free_step`` asks of every sensor's known-free disk."""
    b = Block(label="lipschitz")
    r, R, d, ca, F1, F2 = b.reals("r R d ca F1 F2")
    b.assume(And(r > 0, R > 0, d > 0, ca > -1), "r = r_r, R = r_g^safe, d = d_max, ca = cos(alpha) with alpha below pi")
    b.assume(ca <= 1 if nudge else ca < 1,
             "the wrong variant admits alpha = 0" if nudge else "alpha > 0: p sensors leave gaps, so cos(alpha) < 1")
    b.assume(And(F1 >= 0, eq(F1 * F1, R * R + r * r - 2 * r * R * ca)), "F1 = f(R)")
    b.assume(And(F2 >= 0, eq(F2 * F2, (R + d) * (R + d) + r * r - 2 * r * (R + d) * ca)), "F2 = f(R + d)")
    b.claim(F2 < F1 + d)
    return [b]


def _approach_progress(nudge: bool | str = False) -> list[Block]:
    """docs/theory.md T9: a robot below the target threshold that steps ``d_max`` along the centre of
    ``Theta_g^att`` brings its squared distance to the target down by at least
    ``kappa = 2 r_r d_max cos(alpha)^2``. Blocks root and estimate: below the threshold the strongest
    sensor is farther than Eq. 10's ``l_g = d_max + f(r_g^safe)`` from the target and ``f(r_g^safe) >=
    r_r sin(alpha)``, so Eq. 6's root ``G = sqrt(d_k^2 - r_r^2 sin^2(alpha_k))`` is at least ``d_max``.
    Block cap: at the centre (worst wedge angle at most ``alpha_k``) ``2 d_g cos(worst) - d_max >=
    2 r_r cos(alpha)^2``, so the attraction cap there is ``d_max``. Block decrease: ``|c + s - g|^2 =
    D^2 - 2 d D cos(gamma) + d^2`` with ``D >= d_g`` and ``cos(gamma) >= cos(worst)`` gives
    ``D^2 - |c + s - g|^2 >= d (2 d_g cos(worst) - d)``. The wrong variant takes any heading whose
    attraction cap is ``d_max`` instead of the centre, and drops ``D >= d_g``."""
    out = []
    if nudge is not True:
        b = Block(label="root")
        r, R, c, s_, f = b.reals("r R c s f")
        b.assume(And(r > 0, R > 0, s_ >= 0, eq(c * c + s_ * s_, 1)), "r = r_r, R = r_g^safe, (c, s) = (cos alpha, sin alpha)")
        b.assume(And(f >= 0, eq(f * f, R * R + r * r - 2 * r * R * c)) if nudge != "root" else eq(f * f, R * R + r * r - 2 * r * R * c),
                 "f = f(r_g^safe), Eq. 10's root: l_g = d_max + f" if nudge != "root" else "the wrong variant: either root")
        b.claim(f >= r * s_)
        b1 = Block(label="estimate")
        r, d, s_, sk, f, dk, G = b1.reals("r d s sk f dk G")
        b1.assume(And(r > 0, d > 0, sk >= 0, s_ >= sk) if nudge != "estimate" else And(r > 0, d > 0, sk >= 0, s_ >= 0),
                  "r = r_r, d = d_max, sk = sin(alpha_k) <= s = sin(alpha), alpha_k <= alpha <= pi/2" if nudge != "estimate" else
                  "the wrong variant: sk = sin(alpha_k) not bounded by s = sin(alpha)")
        b1.assume(f >= r * s_, "f = f(r_g^safe) >= r_r sin(alpha) (block root)")
        b1.assume(dk >= d + f, "below the threshold: the strongest sensor reads less than B_g(l_g), so it is farther than "
                               "l_g = d_max + f (Assumption 3, one target heard)")
        b1.assume(And(G >= 0, eq(G * G, dk * dk - r * r * sk * sk)), "Eq. 6: d_g = r_r cos(alpha_k) + G, G = sqrt(dk^2 - r_r^2 sin^2(alpha_k))")
        b1.claim(G >= d)
        out += [b, b1]
    b2 = Block(label="cap")
    r, d, c, ck, G, m = b2.reals("r d c ck G m")
    b2.assume(And(r > 0, d > 0, c * 2 >= 1, ck >= c, ck <= 1),
              "r = r_r, d = d_max, c = cos(alpha) >= 1/2 (alpha at most 60 degrees; corrected.deadlock.sensors asks below 30), "
              "ck = cos(alpha_k) >= c")
    b2.assume(G >= d, "Eq. 6's root G >= d_max (block estimate); d_g = r_r ck + G")
    dg = r * ck + G
    if nudge is True:
        b2.assume(And(m >= 0, m <= 1, 2 * m * dg >= d),
                  "the wrong variant takes any heading whose attraction cap is d_max (2 d_g cos(worst) >= d_max), not the centre")
    else:
        b2.assume(And(m >= ck, m <= 1), "m = cos(worst) at the centre of Theta_g^att: its worst wedge angle (a1 + a2) / 2 <= alpha_k")
    b2.claim(2 * m * dg - d >= 2 * r * c * c)
    b3 = Block(label="decrease")
    D, dg3, d3, k, m3 = b3.reals("D dg d k m")
    b3.assume(And(dg3 >= 0, D >= 0, d3 >= 0, m3 >= 0, k >= m3, k <= 1),
              "d_g >= 0, D = the distance to the target, d = the step, k = cos(gamma) of the true target direction >= "
              "m = cos(worst) (eq8.step.worst, block edge)")
    if nudge is not True:
        b3.assume(D >= dg3, "D >= d_g: Eq. 6 never overestimates a target outside the robot (v1.estimate.outside)")
    b3.claim(D * D - (D * D - 2 * d3 * D * k + d3 * d3) >= d3 * (2 * dg3 * m3 - d3))
    return [*out, b2, b3]


def _annulus_keep(nudge: bool | str = False) -> list[Block]:
    """docs/theory.md T12: a robot in the annulus ``A_g`` (``D <= r_g^encap``) that hears ``g`` alone and
    reads the boundary below its threshold is still within ``r_g^encap`` after a decision that is not
    a fall-back, whatever robots it hears (their certificate only shortens a step). Block attract: on
    the attraction branch the step ``d`` is at most the worst-case cap ``2 d_g cos(worst)``
    (eq8.step.worst), with ``D >= d_g`` and the true direction's ``cos(gamma) >= cos(worst)``, so
    ``|c + s - g|^2 <= D^2 <= (r_g^encap)^2``. Block avoid: when ``g``'s threshold fires some sensor is
    within ``l_g = d_max + f(r_g^safe)`` of ``g``, so ``D <= r_r + l_g``, and a step of at most
    ``d_max`` in any direction stays within ``r_r + 2 d_max + f(r_g^safe) <= r_g^encap``
    (``audit.liveness.annulus``, v5.annulus.exact). The wrong variant also admits the fall-back: a step
    of at most ``d_max`` in any direction from anywhere in the annulus."""
    b = Block(label="attract")
    D, E, dg, d, k, m = b.reals("D E dg d k m")
    b.assume(And(D > 0, D <= E), "D = the distance to g, positive and in the annulus: D <= E = r_g^encap")
    if nudge is True:
        dm = b.real("dm")
        b.assume(And(dm > 0, k >= -1, k <= 1, d >= 0, d <= dm),
                 "the wrong variant: the fall-back's step, at most d_max = dm along any heading (k = cos(gamma))")
    else:
        b.assume(And(dg >= 0, D >= dg), "D >= d_g: Eq. 6 never overestimates a target outside the robot (v1.estimate.outside)")
        b.assume(And(m >= 0, k >= m, k <= 1),
                 "k = cos(gamma) of the true target direction >= m = cos(worst) >= 0 (eq8.step.worst, block edge)")
        b.assume(And(d >= 0, d <= 2 * dg * m),
                 "0 <= d <= 2 d_g cos(worst): the attraction cap, which the certificates' SafeStep only shortens")
    b.claim(D * D - 2 * d * D * k + d * d <= E * E)
    if nudge is True:
        return [b]
    b2 = Block(label="avoid")
    D, E, r, dm, f, d, k = b2.reals("D E r dm f d k")
    b2.assume(And(r > 0, dm > 0, f >= 0, D >= 0), "r = r_r, dm = d_max, f = f(r_g^safe) (Eq. 10's root)")
    b2.assume(D <= r + dm + f, "the threshold fires: some sensor is within l_g = d_max + f of g, so D <= r_r + l_g")
    if nudge == "avoid":
        b2.assume(E >= r + dm + f, "the wrong variant: r_g^encap >= r_r + d_max + f(r_g^safe), one d_max short")
    else:
        b2.assume(E >= r + 2 * dm + f, "audit.liveness.annulus: r_g^encap >= r_r + 2 d_max + f(r_g^safe) (v5.annulus.exact)")
    b2.assume(And(d >= 0, d <= dm, k >= -1, k <= 1), "a step of at most d_max along any heading (k = cos(gamma))")
    b2.claim(D * D - 2 * d * D * k + d * d <= E * E)
    return [b, b2]


def _live_room(nudge: bool | str = False) -> list[Block]:
    """docs/theory.md R4: where the boundary's band cuts into an annulus, the annulus holds few robots.
    With the target at the origin and the inset arena's two walls at ``x = -a`` and ``y = -a``: block
    span, every robot centre more than ``R1 = r_g^safe`` from the target has its direction ``u`` with
    ``R1 u_x >= -a`` and ``R1 u_y >= -a``; block separation, two centres in the annulus ``(R1, R2]``
    (``R2 = r_g^encap``) at least ``s = r_r^safe`` apart have directions whose cosine ``k = u . v <= 1 - s^2 / (2
    R2^2)``, when the annulus is narrow, ``R2 - R1 <= s^2 / R2``. The wrong variant drops that
    condition: in a wide annulus two robots at different radii can stand on nearly one bearing."""
    out = []
    if nudge is not True:
        b = Block(label="span")
        ux, uy, rho, a, R1 = b.reals("ux uy rho a R1")
        b.assume(And(eq(ux * ux + uy * uy, 1), R1 > 0, rho > R1 if nudge != "span" else rho > 0, a >= 0),
                 "u = the direction of a robot centre at distance rho > R1 = r_g^safe from the target; a >= 0" if nudge != "span" else
                 "the wrong variant: the centre at any distance rho > 0, inside r_g^safe too")
        b.assume(And(rho * ux >= -a, rho * uy >= -a), "the centre is in the inset arena: x >= -a, y >= -a")
        b.claim(And(R1 * ux >= -a, R1 * uy >= -a))
        out.append(b)
    b2 = Block(label="separation")
    p, q, R1, R2, s_, k = b2.reals("p q R1 R2 s k")
    b2.assume(And(k >= -1, k <= 1), "k = u . v, the cosine of the angle between the directions of two robot centres")
    b2.assume(And(R1 > 0, R2 > R1, s_ > 0, p > R1, p <= R2, q > R1, q <= R2, p <= q),
              "their distances p <= q to the target lie in the annulus (R1, R2], R1 = r_g^safe, R2 = r_g^encap; s = r_r^safe")
    if nudge is not True:
        b2.assume((R2 - R1) * R2 <= s_ * s_, "a narrow annulus: R2 - R1 <= s^2 / R2")
    b2.assume(p * p + q * q - 2 * p * q * k >= s_ * s_,
              "the two centres are at least r_r^safe apart (T1's invariant): |p u - q v|^2 = p^2 + q^2 - 2 p q k")
    b2.claim(2 * R2 * R2 * k <= 2 * R2 * R2 - s_ * s_)
    return [*out, b2]


def _live_ring(nudge: bool | str = False) -> list[Block]:
    """docs/theory.md R5: a state that a rotation about the target maps onto itself stays so under any
    deterministic controller, and a ring of ``k`` robots that does not fit in the annulus never enters it.

    In the frame with the target at the origin, robot B is robot A turned by the rotation ``Q = (w, v)``
    (centre ``Q a``, heading ``Q h``), and a source ``y`` is the image ``Q x`` of a source ``x``, as every
    source is when the whole state is invariant. Block distance: B's sensor ``k`` lies as far from ``y`` as
    A's sensor ``k`` from ``x`` (rotations keep distances and commute in the plane), so every reading of B
    equals A's. Block step: given equal readings, whatever functions ``T``, ``U`` (the turn, as cos and sin)
    and ``D`` (the step) of them the robots apply, B's next centre and heading are the images of A's.
    Block spacing: ``k >= 2`` robots evenly spaced at radius ``R`` about the target, neighbours at least
    ``s = r_r^safe`` apart (``2 R^2 (1 - c) >= s^2``, ``c = cos(2 pi / k)``), all stand beyond ``E =
    r_g^encap`` when the premise fails (``c > 1 - s^2 / (2 E^2)``): none is in the annulus. The wrong
    variant takes a mirror for ``Q``: a mirror reverses the order of the sensors and the sense of a turn, so
    the mirror image of a robot neither reads nor does what the robot does."""
    def turn(c: Any, s: Any, px: Any, py: Any) -> tuple[Any, Any]:
        return c * px - s * py, s * px + c * py

    def frame(blk: Block) -> tuple[Callable[[Any, Any], tuple[Any, Any]], tuple[Any, ...]]:
        w, v = blk.unit("w", "v", "(w, v): the rotation Q about the target (at the origin), as cos and sin")
        ax, ay = blk.reals("ax ay")
        hx, hy = blk.unit("hx", "hy", "(hx, hy): robot A's heading; A's centre is (ax, ay)")

        def image(px: Any, py: Any) -> tuple[Any, Any]:
            return (w * px + v * py, v * px - w * py) if nudge is True else turn(w, v, px, py)

        return image, (ax, ay, hx, hy, *image(ax, ay), *image(hx, hy))

    b = Block(label="distance")
    image, (ax, ay, hx, hy, bx, by, gx, gy) = frame(b)
    x1, x2, r = b.reals("x1 x2 r")
    ck, sk = b.unit("ck", "sk", "(ck, sk): the direction of sensor k in the body frame, every robot alike; r = r_r")
    y1, y2 = image(x1, x2)
    ux, uy = turn(ck, sk, hx, hy)
    qx, qy = turn(ck, sk, gx, gy)
    b.claim(eq((bx + r * qx - y1) ** 2 + (by + r * qy - y2) ** 2, (ax + r * ux - x1) ** 2 + (ay + r * uy - x2) ** 2))
    b2 = Block(label="step", logic="QF_UFNRA")
    image, (ax, ay, hx, hy, bx, by, gx, gy) = frame(b2)
    za, zb = b2.reals("za zb")
    b2.assume(eq(za, zb), "B's sensor reads what A's does (block distance; a reading is a function of the distances "
              "to the sources, which Q permutes)")
    T, U, D = (b2.fun(n, 1) for n in ("T", "U", "D"))
    # each robot turns by (T, U) of its readings and steps D of them along its new heading: any deterministic rule
    nax, nay = turn(T(za), U(za), hx, hy)
    nbx, nby = turn(T(zb), U(zb), gx, gy)
    ix, iy = image(ax + D(za) * nax, ay + D(za) * nay)
    jx, jy = image(nax, nay)
    b2.claim(And(eq(bx + D(zb) * nbx, ix), eq(by + D(zb) * nby, iy), eq(nbx, jx), eq(nby, jy)))
    if nudge is True:
        return [b, b2]
    b3 = Block(label="spacing")
    R, c, s_, E = b3.reals("R c s E")
    b3.assume(And(R > 0, s_ > 0, E > 0, c >= -1, c < 1), "R: the ring's radius; s = r_r^safe; E = r_g^encap; c = cos(2 pi / k), k >= 2")
    if nudge != "spacing":
        b3.assume(2 * R * R * (1 - c) >= s_ * s_, "neighbours on the ring, 2 R sin(pi / k) apart, keep r_r^safe (T1's invariant)")
    b3.assume(2 * E * E * c > 2 * E * E - s_ * s_, "the premise fails: c > 1 - s^2 / (2 E^2)")
    b3.claim(R > E)
    return [b, b2, b3]


def _walk_progress(nudge: bool | str = False) -> list[Block]:
    """docs/theory.md T10: a robot alone and deep inside the arena walks: its random heading is
    uniform, and its step is ``d_max``. Block reach: ``corrected.target.free_step`` (with
    ``r_g^safe >= r_r``) gives ``beta_g > d_max``. Block approach: a step of ``d_max`` within 60
    degrees of the direction to a target at least ``beta_g`` away lowers the squared distance by at
    least ``d_max (beta_g - d_max)``. Block hear: within ``beta_g`` of the target (and at least
    ``r_g^safe >= r_r`` from it, T4), the sensor nearest the target's direction in angle is within
    ``beta_g`` of it when ``alpha <= 60`` degrees, so the robot hears it. The wrong variant lets the
    heading deviate up to 90 degrees and alpha exceed 60 degrees."""
    b = Block(label="reach")
    r, R, d, c, beta = b.reals("r R d c beta")
    b.assume(And(r > 0, R >= r if nudge != "reach" else R >= 0, d > 0, c <= 1, beta > 0),
             "r = r_r, R = the largest r_g^safe >= r_r (model.geometry), d = d_max, c = cos(alpha)" if nudge != "reach" else
             "the wrong variant: R = r_g^safe >= 0, not >= r_r")
    b.assume(beta * beta > (R + d) * (R + d) + r * r - 2 * r * (R + d) * c,
             "corrected.target.free_step: beta_g^2 > T^2 + r_r^2 - 2 r_r T cos(alpha), T = R + d_max")
    b.claim(beta > d)
    b2 = Block(label="approach")
    D, beta2, d2, k = b2.reals("D beta d k")
    b2.assume(And(d2 > 0, beta2 > d2, D >= beta2), "d = d_max < beta = beta_g (block reach), D = the distance to the target >= beta_g")
    if nudge is True:
        b2.assume(And(k >= 0, k <= 1), "the wrong variant: the heading within 90 degrees of the target's direction, k = cos >= 0")
    else:
        b2.assume(And(k * 2 >= 1, k <= 1), "the heading within 60 degrees of the target's direction: k = cos >= 1/2")
    b2.claim(D * D - (D * D - 2 * d2 * D * k + d2 * d2) >= d2 * (beta2 - d2))
    b3 = Block(label="hear")
    r3, R3, D3, beta3, c3, ct = b3.reals("r R D beta c ct")
    b3.assume(And(r3 > 0, R3 >= r3, D3 >= R3, D3 < beta3), "r = r_r, D = the distance to the target, r_g^safe = R >= r_r (T4, model.geometry), D < beta_g")
    if nudge is True:
        b3.assume(And(c3 >= 0, ct >= c3, ct <= 1), "the wrong variant: alpha up to 90 degrees, cos(tau) >= cos(alpha) >= 0")
    else:
        b3.assume(And(c3 * 2 >= 1, ct >= c3, ct <= 1),
                  "alpha <= 60 degrees (corrected.deadlock.sensors asks below 30); the nearest sensor in angle is tau <= alpha off")
    b3.claim(D3 * D3 + r3 * r3 - 2 * r3 * D3 * ct < beta3 * beta3)
    return [b, b2, b3]
