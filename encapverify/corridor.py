"""Chains at contact across two parallel walls (docs/theory.md R1, obligation ``dead.corridor``).

When two parallel walls of the arena are exactly ``2 r_e^safe + (k - 1) r_r^safe`` apart, ``k``
robots can stand in a straight chain across them with every neighbour at exactly ``r_r^safe`` and
the two end robots at exactly ``r_e^safe`` from their wall. Then every step the corrected
controller may take is parallel to the walls (``dead.corridor``). The random walk draws such a
step with probability 0 and the fall-back tries one only when a robot's heading is aligned with
the walls to a multiple of ``2 pi / 64``, so a chain none of whose robots is so aligned never
moves. The same holds for a straight chain between two corners of the arena inset by
``r_e^safe`` exactly ``(k - 1) r_r^safe`` apart, whose corner robots have no step at all
(``dead.corner``). This module decides, exactly (to 60 digits, ``unknown`` near a tie, for
corners that are irrational points), whether a file's arena admits such a chain with
``2 <= k <= n`` in a state that meets
the invariants (every robot at least ``r_e^safe`` from the boundary, ``r_r^safe`` from every
other robot and ``r_g^safe`` from every target centre), with no robot of the chain hearing a
target: premise ``corrected.deadlock.corridor``.

A chain runs along the walls' common normal. The distance between two parallel edges is a
rational cross product over the edge's length, so it can equal the rational
``2 r_e^safe + (k - 1) r_r^safe`` only when that length, and with it the unit normal, is
rational: every centre of a chain is then rational and decided exactly. The decision is
``unknown`` only when a chain fits but no state with it is found.

A disk has no parallel walls, but a diameter is normal to the circle at both ends, and a chain of
``k`` robots along a diameter ``2 R = 2 r_e^safe + (k - 1) r_r^safe`` long never moves either: its
end robots have no step at all (obligation ``dead.diameter``) and its middle robots can step only
perpendicular to it (``dead.corridor``, block middle). Such a chain is tried along the diameters
of :data:`DIRECTIONS`, whose unit vectors are rational, so its centres are rational too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import mpmath

from encapverify import geometry
from encapverify.params import Environment, Target, fmt

Point = tuple[Fraction, Fraction]

SPOTS = (Fraction(1, 2), Fraction(1, 3), Fraction(2, 3), Fraction(1, 4), Fraction(3, 4), Fraction(1, 8), Fraction(7, 8),
         Fraction(1, 16), Fraction(15, 16))
"""Where along the shorter wall's overlap with the other a chain is tried (fractions of the overlap)."""

DIRECTIONS: tuple[Point, ...] = tuple(
    (Fraction(a, c) * sx, Fraction(b, c)) for a, b, c in ((1, 0, 1), (0, 1, 1), (3, 4, 5), (4, 3, 5), (5, 12, 13),
                                                           (12, 5, 13), (8, 15, 17), (15, 8, 17)) for sx in (1, -1)
    if sx == 1 or (a != 0 and b != 0))
"""Diameters a chain is tried along on a disk: rational unit vectors (Pythagorean triples), both
slopes, so that every centre of the chain is rational."""

GENERAL_EDGES = 64
"""The most edges for which the inset arena's corners are computed pair by pair (only when an edge
vanishes under the inset)."""

DIGITS = 60
"""Working digits (plus those of the coordinates' size) for the corners of a polygon with an
irrational edge length."""

CANDIDATES = 40_000
"""The most lattice points tried for the robots outside the chain (beyond it: ``unknown``)."""


@dataclass(frozen=True)
class Fit:
    """A pair of parallel walls whose distance fits a chain of ``k`` robots exactly."""

    k: int
    walls: str
    """Which walls, for messages (``x = 0 and x = 20``, ``edges 1 and 4``)."""
    chain: tuple[Point, ...] | None
    """The chain's centres (exact), when placed in a state that meets the invariants."""
    others: tuple[Point, ...] | None
    """Centres for the other ``n - k`` robots that complete that state, when found."""
    why: str = ""
    """When ``chain`` or ``others`` is ``None``: why the decision could not place them."""


@dataclass(frozen=True)
class Corridor:
    """The decision: every pair of parallel walls with its slack, and the fits."""

    pairs: tuple[tuple[str, Fraction | None], ...]
    """Each pair of parallel walls with ``(w - 2 r_e^safe) / r_r^safe`` (``None`` when irrational)."""
    fits: tuple[Fit, ...]
    corners: tuple[tuple[str, float], ...] = ()
    """Each pair of non-adjacent corners of the arena inset by ``r_e^safe``, with their distance
    over ``r_r^safe`` (for messages; the decision itself is exact)."""
    undecided: str = ""
    """Why the corner chains were not decided at all (the premise is then ``unknown``); empty when they were."""

    @property
    def violated(self) -> Fit | None:
        """A fit placed in full (chain and the other robots): the premise fails."""
        return next((f for f in self.fits if f.chain is not None and f.others is not None), None)


def _square_root(q: Fraction) -> Fraction | None:
    """``sqrt(q)`` when it is rational, else ``None``."""
    if q < 0:
        return None
    a, b = math.isqrt(q.numerator), math.isqrt(q.denominator)
    return Fraction(a, b) if a * a == q.numerator and b * b == q.denominator else None


def _edges(env: Environment) -> list[tuple[Point, Point]]:
    vs = env.polygon()
    return [(vs[i], vs[(i + 1) % len(vs)]) for i in range(len(vs))]


def _wall_name(env: Environment, i: int, j: int) -> str:
    if env.shape == "rectangle":
        assert env.width is not None and env.height is not None
        return {(0, 2): f"y = 0 and y = {fmt(env.height)}",
                (1, 3): f"x = {fmt(env.width)} and x = 0"}[(i, j)]
    return f"edges {i + 1} and {j + 1} of environment.vertices"


def _clear(env: Environment, targets: tuple[Target, ...], pts: list[Point], q: Point, r_e: Fraction, r_s: Fraction) -> bool:
    """Whether ``q`` keeps every invariant with the points already placed (exact)."""
    return geometry.keeps_clear(env, pts, q, r_e, r_s, ((t.center, t.r_safe) for t in targets))


def _others(env: Environment, targets: tuple[Target, ...], chain: list[Point], r_e: Fraction, r_s: Fraction,
            count: int) -> tuple[Point, ...] | None:
    """``count`` more centres on the lattice of spacing ``r_r^safe`` that keep every invariant with
    the chain, first fit in lattice order; ``None`` when the lattice (within :data:`CANDIDATES`)
    has no room."""
    if count == 0:
        return ()
    x0, y0, x1, y1 = geometry.bounding_box(env)
    cols = int((x1 - x0 - 2 * r_e) / r_s) + 1
    rows = int((y1 - y0 - 2 * r_e) / r_s) + 1
    if cols <= 0 or rows <= 0 or cols * rows > CANDIDATES:
        return None
    pts = list(chain)
    out: list[Point] = []
    for j in range(rows):
        for i in range(cols):
            q = (x0 + r_e + i * r_s, y0 + r_e + j * r_s)
            if _clear(env, targets, pts, q, r_e, r_s):
                pts.append(q)
                out.append(q)
                if len(out) == count:
                    return tuple(out)
    return None


def _placed(env: Environment, targets: tuple[Target, ...], k: int, name: str, chain: list[Point], r_e: Fraction,
            r_s: Fraction, n: int) -> Fit:
    """The fit of a placed chain, with the other ``n - k`` robots when the lattice has room."""
    others = _others(env, targets, chain, r_e, r_s, n - k)
    return Fit(k, name, tuple(chain), others,
               "" if others is not None else f"the lattice search found no room for the other {n - k} robots")


def _chain_clear(env: Environment, targets: tuple[Target, ...], cand: list[Point], r_e: Fraction, r_s: Fraction,
                 r_r: Fraction) -> bool:
    """Whether the chain ``cand`` keeps every invariant and none of its robots hears a target."""
    placed: list[Point] = []
    for q in cand:
        if not _clear(env, targets, placed, q, r_e, r_s) or any(
                geometry.dist2(q, t.center) < (t.beta + r_r) ** 2 for t in targets):
            return False
        placed.append(q)
    return True


def _diameter(env: Environment, r_e: Fraction, r_s: Fraction, r_r: Fraction, n: int, targets: tuple[Target, ...]) -> Corridor:
    """A disk (centre at the origin): a chain along a diameter when ``2 R - 2 r_e^safe`` is
    ``k - 1`` spacings, ``2 <= k <= n``."""
    assert env.radius is not None
    name = "a diameter of the disk"
    slack = (2 * env.radius - 2 * r_e) / r_s
    if slack.denominator != 1 or not 1 <= slack <= n - 1:
        return Corridor(((name, slack),), ())
    k = int(slack) + 1
    rho = env.radius - r_e
    for ux, uy in DIRECTIONS:
        cand = [((m * r_s - rho) * ux, (m * r_s - rho) * uy) for m in range(k)]
        if _chain_clear(env, targets, cand, r_e, r_s, r_r):
            return Corridor(((name, slack),), (_placed(env, targets, k, name, cand, r_e, r_s, n),))
    return Corridor(((name, slack),), (Fit(k, name, None, None, f"no chain along the {len(DIRECTIONS)} diameters tried "
                                                               "keeps r_g^safe from every target and out of every "
                                                               "target's hearing (beta_g + r_r)"),))


def _mp(x: Fraction) -> mpmath.mpf:
    return mpmath.mpf(x.numerator) / x.denominator


def _inset_corners(env: Environment, r_e: Fraction, exact: bool, nrm: list[tuple[float, float]],
                   off: list[float]) -> tuple[list[tuple[int, int]], str | None]:
    """The inset arena's corners as pairs of edges whose inward offset lines meet there (``nrm``,
    ``off``: those lines in floats, :func:`_float_lines`). When no
    edge vanishes under the inset (checked in floats with a margin), each vertex's two edges; else,
    for at most :data:`GENERAL_EDGES` edges, every pair whose lines meet at a point that keeps
    ``r_e^safe`` from every edge (exactly, or to :data:`DIGITS` digits keeping near ones); beyond
    that, a reason the corners are not decided."""
    m = len(nrm)
    scale = float(_scale(env))
    clear = True
    for k in range(m):
        p = _float_meet(nrm, off, k - 1 if k else m - 1, k)
        if p is None or any(nrm[j][0] * p[0] + nrm[j][1] * p[1] - off[j] <= 1e-9 * scale
                            for j in range(m) if j not in (k, (k - 1) % m)):
            clear = False
            break
    if clear:
        return [((k - 1) % m, k) for k in range(m)], None
    if m > GENERAL_EDGES:
        return [], (f"an edge vanishes, or nearly, under the inset by r_e^safe, and with {m} > {GENERAL_EDGES} edges "
                    "the inset arena's corners are not computed")
    out: list[tuple[int, int]] = []
    seen: list[Point] = []
    with mpmath.workdps(DIGITS + len(str(int(_scale(env) / r_e) + 1))):
        lines = [] if exact else [_line_mp(env, k, r_e) for k in range(m)]
        tol = _tol(env, r_e)
        for a in range(m):
            for b in range(a + 1, m):
                if exact:
                    pt = _meet_exact(env, a, b, r_e)
                    if pt is not None and pt not in seen and geometry.clearance_at_least(env, pt, r_e):
                        seen.append(pt)
                        out.append((a, b))
                else:
                    q = _meet_mp(lines[a], lines[b], tol)
                    if q is not None and min(nx * q[0] + ny * q[1] - o for nx, ny, o in lines) > -tol:
                        out.append((a, b))   # near ones kept: a superset of the corners
    return out, None


def _float_lines(env: Environment, r_e: Fraction) -> tuple[list[tuple[float, float]], list[float]]:
    """Each edge's inward unit normal and its offset line's constant, in floats (screening only)."""
    nrm: list[tuple[float, float]] = []
    off: list[float] = []
    for a, b in _edges(env):
        ex, ey = float(b[0] - a[0]), float(b[1] - a[1])
        ln = math.hypot(ex, ey)
        nrm.append((-ey / ln, ex / ln))
        off.append(nrm[-1][0] * float(a[0]) + nrm[-1][1] * float(a[1]) + float(r_e))
    return nrm, off


def _float_meet(nrm: list[tuple[float, float]], off: list[float], a: int, b: int) -> tuple[float, float] | None:
    det = nrm[a][0] * nrm[b][1] - nrm[a][1] * nrm[b][0]
    if det == 0:
        return None
    return ((off[a] * nrm[b][1] - nrm[a][1] * off[b]) / det, (nrm[a][0] * off[b] - off[a] * nrm[b][0]) / det)


def _normal_exact(env: Environment, k: int) -> Point:
    (a, b) = _edges(env)[k]
    L = _square_root((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2)
    assert L is not None
    return (-(b[1] - a[1]) / L, (b[0] - a[0]) / L)


def _meet_exact(env: Environment, i: int, j: int, r_e: Fraction) -> Point | None:
    """Where the inward offsets of edges ``i`` and ``j`` meet (rational edge lengths)."""
    edges = _edges(env)
    (p1, q1), (p2, q2) = _normal_exact(env, i), _normal_exact(env, j)
    o1 = p1 * edges[i][0][0] + q1 * edges[i][0][1] + r_e
    o2 = p2 * edges[j][0][0] + q2 * edges[j][0][1] + r_e
    det = p1 * q2 - q1 * p2
    if det == 0:
        return None
    return ((o1 * q2 - q1 * o2) / det, (p1 * o2 - o1 * p2) / det)


def _line_mp(env: Environment, k: int, r_e: Fraction) -> tuple[mpmath.mpf, mpmath.mpf, mpmath.mpf]:
    (a, b) = _edges(env)[k]
    L = mpmath.sqrt(_mp((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2))
    nx, ny = -_mp(b[1] - a[1]) / L, _mp(b[0] - a[0]) / L
    return nx, ny, nx * _mp(a[0]) + ny * _mp(a[1]) + _mp(r_e)


def _meet_mp(l1: tuple[mpmath.mpf, mpmath.mpf, mpmath.mpf], l2: tuple[mpmath.mpf, mpmath.mpf, mpmath.mpf],
             tol: mpmath.mpf) -> tuple[mpmath.mpf, mpmath.mpf] | None:
    """Where two offset lines (:func:`_line_mp`) meet; ``None`` when they are parallel within ``tol``."""
    (p1, q1, o1), (p2, q2, o2) = l1, l2
    det = p1 * q2 - q1 * p2
    if abs(det) <= tol:
        return None
    return ((o1 * q2 - q1 * o2) / det, (p1 * o2 - o1 * p2) / det)


def _scale(env: Environment) -> Fraction:
    return max([abs(c) for v in env.polygon() for c in v] + [Fraction(1)])


def _tol(env: Environment, r_s: Fraction) -> mpmath.mpf:
    """The near-tie band: a relative ``10^-(DIGITS - 10)`` of the coordinates' size over ``r_s``."""
    return mpmath.mpf(10) ** -(DIGITS - 10) * (1 + _mp(_scale(env)) / _mp(r_s))


def _corner_chains(env: Environment, r_e: Fraction, r_s: Fraction, r_r: Fraction, n: int,
                   targets: tuple[Target, ...]) -> tuple[list[tuple[str, float]], list[Fit], str]:
    """Chains at contact between two corners of the inset arena (the points ``r_e^safe`` or more
    from every edge), each where two edges' inward offset lines meet (:func:`_inset_corners`). A
    pair of corners exactly ``(k - 1) r_r^safe`` apart, ``2 <= k <= n``, whose chain direction lies
    strictly inside the cone of the inward normals of the two lines at each end (obligation
    ``dead.corner``), is a fit.

    Exact when every edge has a rational length (so every normal, corner and centre is rational;
    always for a rectangle). Otherwise the corners are computed to :data:`DIGITS` digits plus those
    of the coordinates' size, the cone is not tested, and a pair whose distance lies within
    :func:`_tol` of a whole number of spacings is a fit that is not placed (``unknown``): the
    decision never says ``holds`` for a tie it cannot rule out. Pairs are screened in floats first
    (a band of ``1e-6`` plus the floats' error); the messages name the few pairs nearest a tie."""
    edges = _edges(env)
    exact = all(_square_root((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2) is not None for a, b in edges)
    nrm, off = _float_lines(env, r_e)
    corners, why = _inset_corners(env, r_e, exact, nrm, off)
    fits: list[Fit] = []
    if why is not None:
        return [], [], why
    # floats: every corner and every pair's distance in spacings, screened for near ties
    P = [_float_meet(nrm, off, a, b) or (math.nan, math.nan) for a, b in corners]
    band = 1e-6 + 1e-12 * float(_scale(env)) / float(r_s)
    rs = float(r_s)
    scored: list[tuple[float, int, int, float]] = []
    for x in range(len(P)):
        for y in range(x + 1, len(P)):
            q = math.hypot(P[x][0] - P[y][0], P[x][1] - P[y][1]) / rs
            scored.append((abs(q - round(q)), x, y, q))
    scored.sort()
    named = [(f"corners ({P[x][0]:.6g}, {P[x][1]:.6g}) and ({P[y][0]:.6g}, {P[y][1]:.6g})", q)
             for _, x, y, q in (scored if len(P) <= 6 else scored[:3])]
    near = [(x, y) for d, x, y, q in scored if d <= band and 1 <= round(q) <= n - 1]
    for x, y in near:
        (a1, b1), (a2, b2) = corners[x], corners[y]
        if exact:
            Pt, Qt = _meet_exact(env, a1, b1, r_e), _meet_exact(env, a2, b2, r_e)
            assert Pt is not None and Qt is not None
            name = f"corners ({fmt(Pt[0])}, {fmt(Pt[1])}) and ({fmt(Qt[0])}, {fmt(Qt[1])})"
            spacings = _square_root(geometry.dist2(Pt, Qt) / (r_s * r_s))
            u = (Qt[0] - Pt[0], Qt[1] - Pt[1])
            if spacings is None or spacings.denominator != 1 or not 1 <= spacings <= n - 1:
                continue
            if not (_inside(env, u, (a1, b1)) and _inside(env, (-u[0], -u[1]), (a2, b2))):
                continue    # an end robot keeps a step (dead.corner needs the normals' cone)
            k = int(spacings) + 1
            cand = [(Pt[0] + u[0] * t / (k - 1), Pt[1] + u[1] * t / (k - 1)) for t in range(k)]
            if not _chain_clear(env, targets, cand, r_e, r_s, r_r):
                fits.append(Fit(k, name, None, None, "the chain between them comes within r_g^safe of a target or "
                                                    "within its hearing (beta_g + r_r)"))
                continue
            fits.append(_placed(env, targets, k, name, cand, r_e, r_s, n))
        else:
            digits = DIGITS + len(str(int(_scale(env) / r_s) + 1))
            with mpmath.workdps(digits):
                tol = _tol(env, r_e)
                Pm = _meet_mp(_line_mp(env, a1, r_e), _line_mp(env, b1, r_e), tol)
                Qm = _meet_mp(_line_mp(env, a2, r_e), _line_mp(env, b2, r_e), tol)
                if Pm is None or Qm is None:
                    continue
                rm = mpmath.sqrt((Pm[0] - Qm[0]) ** 2 + (Pm[1] - Qm[1]) ** 2) / _mp(r_s)
                whole = int(mpmath.nint(rm))
                if abs(rm - whole) <= _tol(env, r_s) and 1 <= whole <= n - 1:
                    name = f"corners ({mpmath.nstr(Pm[0], 12)}, {mpmath.nstr(Pm[1], 12)}) and ({mpmath.nstr(Qm[0], 12)}, {mpmath.nstr(Qm[1], 12)})"
                    fits.append(Fit(whole + 1, name, None, None, f"their distance is within a relative 1e-{DIGITS - 10} "
                                                                 f"of {whole} spacings and is not decided exactly (an edge's "
                                                                 "length is irrational)"))
    return named, fits, ""


def _inside(env: Environment, u: Point, lines: tuple[int, int]) -> bool:
    """``u`` strictly inside the cone of the inward normals of the two edges (exact)."""
    na, nb = _normal_exact(env, lines[0]), _normal_exact(env, lines[1])
    if na[0] * nb[1] - na[1] * nb[0] < 0:
        na, nb = nb, na
    return na[0] * u[1] - na[1] * u[0] > 0 and u[0] * nb[1] - u[1] * nb[0] > 0


def decide(env: Environment, r_e: Fraction, r_s: Fraction, r_r: Fraction, n: int, targets: tuple[Target, ...]) -> Corridor:
    """Every pair of parallel walls of ``env``, and each that fits a chain of ``2 <= k <= n``
    robots exactly, with a state that meets the invariants when one is found (exact arithmetic).
    The chain's robots are placed at least ``beta_g + r_r`` from every target centre, so that none
    hears a target: a robot that does takes its heading from the target's direction, which the
    argument of R1 (headings drawn at random) does not cover."""
    if env.shape == "disk":
        return _diameter(env, r_e, r_s, r_r, n, targets)
    edges = _edges(env)
    pairs: list[tuple[str, Fraction | None]] = []
    fits: list[Fit] = []
    for i in range(len(edges)):
        for j in range(i + 1, len(edges)):
            (a1, b1), (a2, b2) = edges[i], edges[j]
            e1 = (b1[0] - a1[0], b1[1] - a1[1])
            e2 = (b2[0] - a2[0], b2[1] - a2[1])
            if e1[0] * e2[1] - e1[1] * e2[0] != 0 or e1[0] * e2[0] + e1[1] * e2[1] >= 0:
                continue    # not opposite walls of a convex polygon (they run in opposite directions)
            l2 = e1[0] ** 2 + e1[1] ** 2
            cross = e1[0] * (a2[1] - a1[1]) - e1[1] * (a2[0] - a1[0])   # |e1| times the distance, > 0 (inside on the left)
            name = _wall_name(env, i, j)
            w = _square_root(cross * cross / l2)
            slack = None if w is None else (w - 2 * r_e) / r_s
            pairs.append((name, slack))
            if slack is None or slack.denominator != 1 or not 1 <= slack <= n - 1:
                continue
            k = int(slack) + 1
            length = _square_root(Fraction(l2))
            # w = |cross| / |e1| with a rational cross product: w is rational only when |e1| is, so the
            # walls' unit normal, and with it every centre of the chain, is rational
            assert length is not None and w is not None
            nx, ny = -e1[1] / length, e1[0] / length       # the inward unit normal of edge i
            ux, uy = e1[0] / length, e1[1] / length
            # the overlap of the two walls along edge i's direction, in its coordinate from a1
            s1 = [Fraction(0), length]
            s2 = sorted(((p[0] - a1[0]) * ux + (p[1] - a1[1]) * uy) for p in (a2, b2))
            lo, hi = max(s1[0], s2[0]), min(s1[1], s2[1])
            chain: list[Point] | None = None
            for f in SPOTS if hi > lo else ():
                s = lo + f * (hi - lo)
                foot = (a1[0] + s * ux, a1[1] + s * uy)
                cand = [(foot[0] + (r_e + m * r_s) * nx, foot[1] + (r_e + m * r_s) * ny) for m in range(k)]
                if _chain_clear(env, targets, cand, r_e, r_s, r_r):
                    chain = cand
                    break
            if chain is None:
                fits.append(Fit(k, name, None, None, "no chain tried across these walls keeps r_e^safe from the other "
                                                    "walls and out of every target's hearing (beta_g + r_r)"))
                continue
            fits.append(_placed(env, targets, k, name, chain, r_e, r_s, n))
    named, corner_fits, undecided = _corner_chains(env, r_e, r_s, r_r, n, targets)
    return Corridor(tuple(pairs), tuple(fits) + tuple(corner_fits), tuple(named), undecided)
