"""Exact planar geometry of the workspace: clearances decided with rationals only.

Distances to a line involve the square root of an edge's squared length; every comparison
here is rearranged so that both sides are rational (``cross >= r |e|`` becomes
``cross >= 0 and cross^2 >= r^2 |e|^2``). Paper Sec. II (workspace, targets).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable
from fractions import Fraction
from typing import Any

from encapverify.params import Environment, Params

Point = tuple[Fraction, Fraction]


def cross(o: Point, a: Point, b: Point) -> Fraction:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def dist2(a: Point, b: Point) -> Fraction:
    return (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2


CLOCKWISE = "the vertices are listed clockwise; list them counter-clockwise (the same vertices in reverse order)"
"""What :func:`polygon_problem` says of a convex polygon given clockwise."""


def _by_identity(fn: Callable[[Any], Any]) -> Callable[[Any], Any]:
    """``fn`` remembered per argument object (a vertex tuple is the file's own, reused by every
    check; hashing thousands of fractions would cost more than the work remembered)."""
    memo: dict[int, tuple[Any, Any]] = {}

    @functools.wraps(fn)
    def remembered(arg: Any) -> Any:
        hit = memo.get(id(arg))
        if hit is not None and hit[0] is arg:
            return hit[1]
        value = fn(arg)
        if len(memo) >= 64:
            memo.clear()
        memo[id(arg)] = (arg, value)  # the argument is kept alive, so its id is not reused
        return value

    return remembered


@_by_identity
def polygon_problem(vertices: tuple[Point, ...]) -> str | None:
    """Why a vertex list is not a convex counter-clockwise polygon, or ``None``.

    Every vertex must lie strictly left of every edge it is not on: this gives convexity,
    simplicity and counter-clockwise order at once, and rules out repeated or collinear vertices.
    It is decided in linear time: every vertex turns strictly left (the next vertex lies strictly
    left of the edge into it), and the edges turn once around in all, not more (a closed path
    that only turns left and turns once around bounds a strictly convex region).
    """
    n = len(vertices)
    if n < 3:
        return f"a polygon needs at least 3 vertices, got {n}"
    i = _repeated(vertices)
    if i is not None:
        return f"vertices {i} and {(i + 1) % n} coincide"
    vs, _ = scaled(vertices)
    for i in range(n):
        turn, _ahead = _turn(vs, i)
        if turn <= 0:
            if _turns(vs[::-1]) == 1:
                return CLOCKWISE
            what = "on the line of" if turn == 0 else "right of"
            return (f"vertex {(i + 1) % n} lies {what} edge {(i - 1) % n}->{i}; vertices must be listed "
                    "counter-clockwise and form a strictly convex polygon")
    k = _turns(vs)
    if k != 1:
        return (f"the edges turn around {k} times, so the polygon crosses itself; vertices must be listed "
                "counter-clockwise and form a strictly convex polygon")
    return None


def polygon_repair(vertices: tuple[Point, ...]) -> str:
    """What to change in a vertex list that :func:`polygon_problem` refuses: drop a vertex that repeats
    its predecessor or lies on the segment between its neighbours (the polygon is the same without it),
    reverse a clockwise list, else list a convex polygon counter-clockwise."""
    n = len(vertices)
    if n >= 3:
        vs, _ = scaled(vertices)
        distinct = [v for k, v in enumerate(vs) if v != vs[k - 1]] or vs[:1]   # repeats dropped, as the repair below would
        if len(distinct) < 3 or all(_turn(distinct, i)[0] == 0 for i in range(len(distinct))):
            return ("the vertices of environment.vertices all lie on one line, so they enclose no area: list the "
                    "vertices of a convex polygon counter-clockwise, three of them not on one line")
        i = _repeated(vertices)
        if i is not None:
            return f"remove vertex {(i + 1) % n} of environment.vertices: it repeats vertex {i}"
        for i in range(n):
            if _turn(vs, i) == (0, True):
                return (f"remove vertex {i} of environment.vertices: it lies on the segment from vertex {(i - 1) % n} "
                        f"to vertex {(i + 1) % n}, so the polygon is the same without it")
    if polygon_problem(vertices) == CLOCKWISE:
        return "reverse the order of environment.vertices: they are listed clockwise"
    return "list the vertices of a convex polygon counter-clockwise"


def _repeated(vertices: tuple[Point, ...]) -> int | None:
    """The first ``i`` whose vertex the next one repeats, or ``None``."""
    n = len(vertices)
    return next((i for i in range(n) if vertices[i] == vertices[(i + 1) % n]), None)


def _turn(vs: list[tuple[int, int]], i: int) -> tuple[int, bool]:
    """At vertex ``i`` of the integer path ``vs``: the cross product of the edge into it and the next
    vertex (positive: a left turn), and whether the edge out of it goes on forward (a positive dot
    product), as it does where vertex ``i`` lies between its neighbours."""
    a, b, c = vs[i - 1], vs[i], vs[(i + 1) % len(vs)]
    turn = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return turn, (b[0] - a[0]) * (c[0] - b[0]) + (b[1] - a[1]) * (c[1] - b[1]) > 0


def scaled(points: tuple[Point, ...] | list[Point]) -> tuple[list[tuple[int, int]], int]:
    """The points as integers ``(X, Y) = D (x, y)`` with ``D`` the least common denominator of
    their coordinates (a power of ten for decimals), for fast exact arithmetic."""
    D = math.lcm(*(c.denominator for p in points for c in p)) if points else 1
    return [(x.numerator * (D // x.denominator), y.numerator * (D // y.denominator)) for x, y in points], D


def _turns(vertices: list[tuple[int, int]]) -> int | None:
    """How many times the edge directions of a closed path turn around, when every vertex turns
    strictly left (``None`` otherwise): the number of edges whose direction passes the positive
    x axis, counter-clockwise, into the next edge's (each left turn is less than a half turn)."""
    n = len(vertices)
    count = 0
    for i in range(n):
        a, b, c = vertices[i - 1], vertices[i], vertices[(i + 1) % n]
        if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) <= 0:
            return None
        u = (b[0] - a[0], b[1] - a[1])
        v = (c[0] - b[0], c[1] - b[1])
        if not _upper(u) and _upper(v):
            count += 1
    return count


def _upper(w: tuple[int, int]) -> bool:
    """Whether a non-zero direction's angle lies in ``[0, pi)``."""
    return w[1] > 0 or (w[1] == 0 and w[0] > 0)


def clearance_at_least(env: Environment, point: Point, r: Fraction) -> bool:
    """Whether ``point`` is inside ``env`` at distance ``>= r`` from its boundary (exact)."""
    x, y = point
    if env.shape == "rectangle":
        assert env.width is not None and env.height is not None
        return r <= x <= env.width - r and r <= y <= env.height - r
    if env.shape == "disk":
        assert env.radius is not None
        room = env.radius - r
        return room >= 0 and x * x + y * y <= room * room
    D, edges = polygon_edges(env.vertices)
    if len(edges) >= SCREEN_EDGES:
        near = _screen(env.vertices, point, r)
        if near is None:
            return False
        edges = tuple(edges[i] for i in near)
    # in integers: the point is (X, Y) / (q D), the edge a -> a + e is (A, B) + (EX, EY), over D
    q = math.lcm(x.denominator, y.denominator)
    X, Y = x.numerator * (q // x.denominator) * D, y.numerator * (q // y.denominator) * D
    rn, rd = r.numerator, r.denominator
    scale = (q * rn * D) ** 2
    for A, B, EX, EY, L2 in edges:
        c = EX * (Y - B * q) - EY * (X - A * q)  # q D^2 times the cross product
        if c < 0:
            return False
        c *= rd
        if c * c < scale * L2:
            return False
    return True


SCREEN_EDGES = 32
"""A polygon with at least this many edges is screened in doubles before the exact test (:func:`_screen`)."""
SCREEN_TOLERANCE = 1e-12
"""The screen's allowance, relative to the magnitudes it combines: far above a double's rounding
(a few parts in 10^16 of them), so an edge it decides is decided as exactly."""


@_by_identity
def _edge_floats(vertices: tuple[Point, ...]) -> tuple[Any, ...]:
    """Each edge ``a -> b`` of the polygon as doubles (numpy arrays): ``a``, ``b - a`` and ``|b - a|``."""
    import numpy as np

    a = np.array([(float(x), float(y)) for x, y in vertices])
    e = np.roll(a, -1, axis=0) - a
    return a[:, 0], a[:, 1], e[:, 0], e[:, 1], np.hypot(e[:, 0], e[:, 1])


def _screen(vertices: tuple[Point, ...], point: Point, r: Fraction) -> list[int] | None:
    """The edges of a convex polygon whose line ``point`` may lie within ``r`` of (the rest it
    clears by more than the screen's allowance), or None when it lies nearer than ``r`` to one,
    or outside, by more than the allowance. Signed distances in doubles, each with an allowance of
    :data:`SCREEN_TOLERANCE` times the magnitudes it is computed from."""
    import numpy as np

    ax, ay, ex, ey, length = _edge_floats(vertices)
    x, y, rf = float(point[0]), float(point[1]), float(r)
    dist = (ex * (y - ay) - ey * (x - ax)) / length
    allow = SCREEN_TOLERANCE * ((np.abs(ex) * (abs(y) + np.abs(ay)) + np.abs(ey) * (abs(x) + np.abs(ax))) / length + abs(rf)) + 1e-300
    slack = dist - rf
    if bool(np.any(slack < -allow)):
        return None
    return [int(i) for i in np.flatnonzero(slack <= allow)]


def keeps_clear(env: Environment, centres: Iterable[Point], q: Point, r_e: Fraction, r_s: Fraction,
                targets: Iterable[tuple[Point, Fraction]]) -> bool:
    """Whether a robot at ``q`` keeps ``r_e`` from the boundary, each target's ``r_g^safe`` from its
    centre (``targets``: pairs of centre and ``r_g^safe``) and ``r_s`` from every centre of
    ``centres``, ties allowed (exact)."""
    if not clearance_at_least(env, q, r_e):
        return False
    if any(dist2(q, c) < r * r for c, r in targets):
        return False
    return all(dist2(q, p) >= r_s * r_s for p in centres)


@_by_identity
def polygon_edges(vertices: tuple[Point, ...]) -> tuple[int, tuple[tuple[int, int, int, int, int], ...]]:
    """``D`` and, for each edge ``a -> b`` of the polygon, ``(A, B, EX, EY, L2)``: ``D a`` and
    ``D (b - a)`` in integers and the squared length of the latter."""
    vs, D = scaled(vertices)
    n = len(vs)
    return D, tuple((a[0], a[1], b[0] - a[0], b[1] - a[1], (b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2)
                    for a, b in ((vs[i], vs[(i + 1) % n]) for i in range(n)))


def bounding_box(env: Environment) -> tuple[Fraction, Fraction, Fraction, Fraction]:
    """``(xmin, ymin, xmax, ymax)`` of the workspace."""
    if env.shape == "disk":
        assert env.radius is not None
        return -env.radius, -env.radius, env.radius, env.radius
    vs = env.polygon()
    xs, ys = [v[0] for v in vs], [v[1] for v in vs]
    return min(xs), min(ys), max(xs), max(ys)


def polygon_area(vertices: tuple[Point, ...]) -> Fraction:
    """Area of a counter-clockwise polygon (shoelace formula), exact."""
    n = len(vertices)
    return sum((cross((Fraction(0), Fraction(0)), vertices[i], vertices[(i + 1) % n]) for i in range(n)), Fraction(0)) / 2


def boundary_distance(env: Environment, point: tuple[float | Fraction, float | Fraction]) -> float:
    """Signed distance (float) of ``point`` to the boundary of ``env``: positive inside, negative outside.

    For margins only; every verdict uses :func:`clearance_at_least`."""
    x, y = float(point[0]), float(point[1])
    if env.shape == "rectangle":
        assert env.width is not None and env.height is not None
        w, h = float(env.width), float(env.height)
        inside = min(x, w - x, y, h - y)
        if inside >= 0:
            return inside
        return -math.hypot(max(-x, 0.0, x - w), max(-y, 0.0, y - h))
    if env.shape == "disk":
        assert env.radius is not None
        return float(env.radius) - math.hypot(x, y)
    vs = [(float(a), float(b)) for a, b in env.vertices]
    out = math.inf
    for i, (ax, ay) in enumerate(vs):
        bx, by = vs[(i + 1) % len(vs)]
        ln = math.hypot(bx - ax, by - ay)
        if ln > 0:
            out = min(out, ((bx - ax) * (y - ay) - (by - ay) * (x - ax)) / ln)
    return out


def diameter2(vertices: tuple[Point, ...]) -> Fraction:
    """The squared diameter of a strictly convex counter-clockwise polygon (the largest squared
    distance between two vertices), exact, in linear time by rotating calipers: for each edge,
    the vertex farthest from its line advances monotonically around the polygon."""
    n = len(vertices)
    if n <= 3:
        return max(dist2(a, b) for a in vertices for b in vertices)
    vs, D = scaled(vertices)

    def area(a: tuple[int, int], b: tuple[int, int], c: tuple[int, int]) -> int:
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    def d2(a: tuple[int, int], b: tuple[int, int]) -> int:
        return (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2

    best = 0
    j = 1
    for i in range(n):
        a, b = vs[i], vs[(i + 1) % n]
        while area(a, b, vs[(j + 1) % n]) > area(a, b, vs[j]):
            j = (j + 1) % n
        best = max(best, d2(a, vs[j]), d2(b, vs[j]))
    return Fraction(best, D * D)


def hull_vertex_bound(env: Environment, r_s: Fraction) -> int:
    """At most how many vertices the convex hull of the robots' centres has, in a state in which
    every two centres are at least ``r_s`` apart (T1's invariant) and every centre is at least
    ``env.r_safe`` inside the arena (T3's invariant): ``floor(P / r_s)``, ``P`` the perimeter of
    the region of such centres, or of the arena for a polygon (docs/theory.md T7).

    The hull lies in that region, which is convex, and a convex set inside another has the
    smaller perimeter; each hull edge joins two centres, so it is at least ``r_s`` long. ``P`` is
    exact for a rectangle (``2 (w + h - 4 r_e^safe)``); for a disk (``2 pi (R - r_e^safe)``) and
    the edges of a polygon it is enclosed in rational intervals, refined until the floor is
    decided (an integer ratio is exact for rational edges; otherwise the upper end is taken,
    which can only overcount)."""
    re_ = env.r_safe
    if env.shape == "rectangle":
        assert env.width is not None and env.height is not None
        per = 2 * (max(env.width - 2 * re_, Fraction(0)) + max(env.height - 2 * re_, Fraction(0)))
        return math.floor(per / r_s)
    from encapverify.exact import _sqrt_bound, pi_interval

    def bounds(prec: int) -> tuple[Fraction, Fraction]:
        if env.shape == "disk":
            assert env.radius is not None
            pi, rad = pi_interval(prec), max(env.radius - re_, Fraction(0))
            return 2 * pi.lo * rad, 2 * pi.hi * rad
        vs = env.vertices
        edges = [dist2(vs[i], vs[(i + 1) % len(vs)]) for i in range(len(vs))]
        return (sum((_sqrt_bound(e, prec, False) for e in edges), Fraction(0)),
                sum((_sqrt_bound(e, prec, True) for e in edges), Fraction(0)))

    for prec in (64, 128, 256):
        lo, hi = bounds(prec)
        if math.floor(lo / r_s) == math.floor(hi / r_s):
            break
    return math.floor(hi / r_s)


def hull_vertices_at_most(params: Params) -> int:
    """``min(n, max(H, 2))``: at most how many vertices the robots' convex hull has in a state that
    meets T1's and T3's invariants, ``H`` being :func:`hull_vertex_bound` (docs/theory.md T7, step 1).
    The perimeter bound speaks of hulls of two robots and more; one robot is a hull of one vertex, and
    two robots never have fewer than two."""
    return min(params.swarm.count, max(hull_vertex_bound(params.environment, params.robot.r_safe), 2))


def cell_of(x: Fraction, size: Fraction) -> int:
    """``floor(x / size)`` for ``size > 0``, exactly, in integer arithmetic."""
    return (x.numerator * size.denominator) // (x.denominator * size.numerator)


def pairs_within(points: list[Point] | tuple[Point, ...], radius: Fraction, most: int = 200_000) -> tuple[list[tuple[int, int, Fraction]], bool]:
    """Every pair ``(i, j, dist2)``, ``i < j``, of points at most ``radius > 0`` apart (exact), in
    order of ``i`` then ``j``, found through a grid of cells of side ``radius`` (each pair lies in
    one cell or two adjacent ones); and whether the list is complete: it stops after ``most``
    pairs were compared (a crowd of points in one cell would make the work quadratic)."""
    ints, D = scaled(list(points) + [(radius, radius)])
    R = ints.pop()[0]  # the radius in the same units
    cells: dict[tuple[int, int], list[int]] = {}
    for i, (X, Y) in enumerate(ints):
        cells.setdefault((X // R, Y // R), []).append(i)
    r2 = R * R
    out: list[tuple[int, int, Fraction]] = []
    compared = 0
    for (cx, cy), members in cells.items():
        near = [j for dx in (-1, 0, 1) for dy in (-1, 0, 1) for j in cells.get((cx + dx, cy + dy), ())]
        for i in members:
            ax, ay = ints[i]
            for j in near:
                if j <= i:
                    continue
                compared += 1
                if compared > most:
                    out.sort()
                    return out, False
                bx, by = ints[j]
                d2 = (ax - bx) * (ax - bx) + (ay - by) * (ay - by)
                if d2 <= r2:
                    out.append((i, j, Fraction(d2, D * D)))
    out.sort()
    return out, True


def closest_pair2(points: list[Point] | tuple[Point, ...], start: Fraction) -> Fraction | None:
    """The smallest squared distance between two of the points (exact), or ``None`` for fewer
    than two points or when the search is cut short: pairs within a radius doubled from
    ``start > 0`` until one is found, so that every closer pair is among those compared."""
    if len(points) < 2:
        return None
    radius = start
    for _ in range(200):
        pairs, complete = pairs_within(points, radius)
        if pairs:
            return min(d2 for _, _, d2 in pairs) if complete else None
        if not complete:
            return None
        radius *= 2
    return None
