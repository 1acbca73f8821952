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

DIGITS = 60
"""Working digits for corners that are not rational points (polygons with irrational edge lengths)."""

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
    if not geometry.clearance_at_least(env, q, r_e):
        return False
    if any(geometry.dist2(q, t.center) < t.r_safe * t.r_safe for t in targets):
        return False
    return all(geometry.dist2(q, p) >= r_s * r_s for p in pts)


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
            others = _others(env, targets, cand, r_e, r_s, n - k)
            fit = Fit(k, name, tuple(cand), others,
                      "" if others is not None else f"the lattice search found no room for the other {n - k} robots")
            return Corridor(((name, slack),), (fit,))
    return Corridor(((name, slack),), (Fit(k, name, None, None, f"no chain along the {len(DIRECTIONS)} diameters tried "
                                                               "keeps r_g^safe from every target and out of every "
                                                               "target's hearing (beta_g + r_r)"),))


def _inset_corners(env: Environment, r_e: Fraction) -> list[tuple[Point | None, tuple[mpmath.mpf, mpmath.mpf]]]:
    """Each vertex of the arena moved inward to the point ``r_e^safe`` from both of its edges'
    lines: exact when both edges have rational lengths (always for a rectangle), and to
    :data:`DIGITS` digits in any case."""
    vs = env.polygon()
    out: list[tuple[Point | None, tuple[mpmath.mpf, mpmath.mpf]]] = []
    with mpmath.workdps(DIGITS):
        for i, v in enumerate(vs):
            p, q = vs[i - 1], vs[(i + 1) % len(vs)]
            e1, e2 = (v[0] - p[0], v[1] - p[1]), (q[0] - v[0], q[1] - v[1])
            l1, l2 = _square_root(e1[0] ** 2 + e1[1] ** 2), _square_root(e2[0] ** 2 + e2[1] ** 2)
            exact: Point | None = None
            if l1 is not None and l2 is not None:
                n1, n2 = (-e1[1] / l1, e1[0] / l1), (-e2[1] / l2, e2[0] / l2)    # inward unit normals
                f = r_e / (1 + n1[0] * n2[0] + n1[1] * n2[1])
                exact = (v[0] + f * (n1[0] + n2[0]), v[1] + f * (n1[1] + n2[1]))
                approx = (mpmath.mpf(exact[0].numerator) / exact[0].denominator,
                          mpmath.mpf(exact[1].numerator) / exact[1].denominator)
            else:
                def m(x: Fraction) -> mpmath.mpf:
                    return mpmath.mpf(x.numerator) / x.denominator
                L1, L2 = mpmath.sqrt(m(e1[0] ** 2 + e1[1] ** 2)), mpmath.sqrt(m(e2[0] ** 2 + e2[1] ** 2))
                a1, a2 = (-m(e1[1]) / L1, m(e1[0]) / L1), (-m(e2[1]) / L2, m(e2[0]) / L2)
                f2 = m(r_e) / (1 + a1[0] * a2[0] + a1[1] * a2[1])
                approx = (m(v[0]) + f2 * (a1[0] + a2[0]), m(v[1]) + f2 * (a1[1] + a2[1]))
            out.append((exact, approx))
    return out


def _corner_chains(env: Environment, r_e: Fraction, r_s: Fraction, r_r: Fraction, n: int,
                   targets: tuple[Target, ...]) -> tuple[list[tuple[str, float]], list[Fit]]:
    """Chains at contact between two non-adjacent corners of the arena inset by ``r_e^safe``
    (obligation ``dead.corner`` at each end): every such pair with its distance over
    ``r_r^safe``, and a fit wherever that is an integer ``k - 1``, ``2 <= k <= n``. A distance
    known only to :data:`DIGITS` digits that lies within ``10^-(DIGITS - 10)`` of an integer is a
    fit that cannot be placed (``unknown``); farther from every integer it is decided."""
    corners = _inset_corners(env, r_e)
    named: list[tuple[str, float]] = []
    fits: list[Fit] = []
    m = len(corners)
    for i in range(m):
        for j in range(i + 2, m):
            if i == 0 and j == m - 1:
                continue    # adjacent: a chain along one wall (the parallel-walls case, or open)
            (pi, ai), (pj, aj) = corners[i], corners[j]
            name = f"corners {i + 1} and {j + 1}"
            with mpmath.workdps(DIGITS):
                ratio = mpmath.sqrt((ai[0] - aj[0]) ** 2 + (ai[1] - aj[1]) ** 2) / (mpmath.mpf(r_s.numerator) / r_s.denominator)
                named.append((name, float(ratio)))
                near = int(mpmath.nint(ratio))
                close = abs(ratio - near) < mpmath.mpf(10) ** -(DIGITS - 10)
            if pi is not None and pj is not None:
                q = _square_root(geometry.dist2(pi, pj) / (r_s * r_s))
                if q is None or q.denominator != 1 or not 1 <= q <= n - 1:
                    continue
                k = int(q) + 1
                cand = [(pi[0] + (pj[0] - pi[0]) * t / (k - 1), pi[1] + (pj[1] - pi[1]) * t / (k - 1)) for t in range(k)]
                if not _chain_clear(env, targets, cand, r_e, r_s, r_r):
                    fits.append(Fit(k, name, None, None, "the chain between them comes within r_g^safe of a target or "
                                                        "within its hearing (beta_g + r_r)"))
                    continue
                others = _others(env, targets, cand, r_e, r_s, n - k)
                fits.append(Fit(k, name, tuple(cand), others,
                                "" if others is not None else f"the lattice search found no room for the other {n - k} robots"))
            elif close and 1 <= near <= n - 1:
                fits.append(Fit(near + 1, name, None, None, f"their distance is within 1e-{DIGITS - 10} of {near} spacings "
                                                            "and is not decided exactly (an edge's length is irrational)"))
    return named, fits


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
            others = _others(env, targets, chain, r_e, r_s, n - k)
            fits.append(Fit(k, name, tuple(chain), others,
                            "" if others is not None else f"the lattice search found no room for the other {n - k} robots"))
    named, corner_fits = _corner_chains(env, r_e, r_s, r_r, n, targets)
    return Corridor(tuple(pairs), tuple(fits) + tuple(corner_fits), tuple(named))
