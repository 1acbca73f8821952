"""Exact planar geometry of the workspace: clearances decided with rationals only.

Distances to a line involve the square root of an edge's squared length; every comparison
here is rearranged so that both sides are rational (``cross >= r |e|`` becomes
``cross >= 0 and cross^2 >= r^2 |e|^2``). Paper Sec. II (workspace, targets).
"""

from __future__ import annotations

from fractions import Fraction

from encapverify.params import Environment

Point = tuple[Fraction, Fraction]


def cross(o: Point, a: Point, b: Point) -> Fraction:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def dist2(a: Point, b: Point) -> Fraction:
    return (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2


def polygon_problem(vertices: tuple[Point, ...]) -> str | None:
    """Why a vertex list is not a convex counter-clockwise polygon, or ``None``.

    Every vertex must lie strictly left of every edge it is not on: this gives convexity,
    simplicity and counter-clockwise order at once, and rules out repeated or collinear vertices.
    """
    n = len(vertices)
    if n < 3:
        return f"a polygon needs at least 3 vertices, got {n}"
    for i in range(n):
        a, b = vertices[i], vertices[(i + 1) % n]
        if a == b:
            return f"vertices {i} and {(i + 1) % n} coincide"
        for j in range(n):
            if j in (i, (i + 1) % n):
                continue
            c = cross(a, b, vertices[j])
            if c <= 0:
                what = "on the line of" if c == 0 else "right of"
                return (f"vertex {j} lies {what} edge {i}->{(i + 1) % n}; vertices must be listed "
                        "counter-clockwise and form a strictly convex polygon")
    return None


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
    vs = env.vertices
    for i in range(len(vs)):
        a, b = vs[i], vs[(i + 1) % len(vs)]
        c = cross(a, b, point)
        if c < 0 or c * c < r * r * dist2(a, b):
            return False
    return True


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
