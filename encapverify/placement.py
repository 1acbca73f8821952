"""Lemma V.3 (1): can ``n`` robots be placed pairwise at least ``beta_r + r_r`` apart?

Decided constructively or by an area bound:

- a witness: a hexagonal or square lattice of spacing ``s = beta_r + r_r`` (rows of a
  hexagonal lattice ``h >= s sqrt(3)/2`` apart, with ``h`` rational) clipped to the safe region:
  centres at least ``r_e^safe`` from the boundary and ``r_g^safe`` from every target centre. All
  coordinates are rational, so the witness is checked exactly;
- a refutation: Oler's inequality for points at mutual distance ``>= s`` in a compact convex
  set ``K``: ``N <= 2 A(K) / (sqrt(3) s^2) + P(K) / (2 s) + 1``, with ``K`` the region of
  centres at least ``r_e^safe`` from the boundary (or, for a polygon, the polygon itself, whose
  area and perimeter bound those of ``K``), evaluated with rigorous intervals; where that allows
  ``n``, the area of ``K + s/2`` outside the targets' exclusion disks over that of one disk of
  radius ``s/2`` (:func:`outside_targets_bound`), which counts the room a target takes.

When neither decides, the verdict is unknown.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, overload

from encapverify import exact, geometry
from encapverify.exact import Interval
from encapverify.params import Environment, Params, fmt
from encapverify.verdict import Verdict

HEX_ROW = Fraction(866026, 1000000)
"""Rational row factor of the hexagonal lattice: HEX_ROW^2 >= 3/4."""
assert HEX_ROW * HEX_ROW >= Fraction(3, 4)

MAX_CANDIDATES = 2_000_000
MAX_WINDOWS = 6
"""The most windows of :data:`MAX_CANDIDATES` points a room too large to screen whole is searched in."""
MAX_LATTICE_WORK = 40_000_000
"""The most edge and target tests a lattice search may make, over all its windows (rows times edges
and targets, and points tested exactly times the same): a polygon of many vertices with a large
swarm is decided by the area bound alone, in bounded time."""


@dataclass(frozen=True)
class Placement:
    verdict: Verdict
    message: str
    repair: str | None
    method: str
    margin: float | None
    points: Sequence[tuple[Fraction, Fraction]] = ()


class LatticePoints(Sequence[tuple[Fraction, Fraction]]):
    """Points ``(X / D, Y / D)`` of integers ``X, Y``: the witness, made rational only when read."""

    def __init__(self, coords: list[tuple[int, int]], D: int):
        self.coords, self.D = coords, D

    @functools.cached_property
    def _points(self) -> tuple[tuple[Fraction, Fraction], ...]:
        return tuple((Fraction(X, self.D), Fraction(Y, self.D)) for X, Y in self.coords)

    def __len__(self) -> int:
        return len(self.coords)

    @overload
    def __getitem__(self, i: int) -> tuple[Fraction, Fraction]: ...
    @overload
    def __getitem__(self, i: slice) -> Sequence[tuple[Fraction, Fraction]]: ...

    def __getitem__(self, i: int | slice) -> Any:
        return self._points[i]

    def __repr__(self) -> str:
        return f"LatticePoints({list(self._points)!r})"


def _lattice(params: Params, s: Fraction, row: Fraction, shifted: bool, need: int) -> tuple[LatticePoints, int, bool] | None:
    """Up to ``need`` lattice points in the safe region, each checked exactly, how many points
    pass the float screen in all (an estimate of the room, for the margin only), and whether the
    lattice was clipped to windows of :data:`MAX_CANDIDATES` points (a room too large to screen
    whole: the room counted, the best window's, is then a lower bound).

    Exact arithmetic is done in integers: every length involved is a multiple of ``1/D``."""
    env = params.environment
    r_e = env.r_safe
    h = s * row
    half = s / 2
    box = (-env.radius,) * 2 + (env.radius,) * 2 if env.radius is not None else None
    corners = env.polygon()
    lengths = [r_e, half, h, *(c for v in corners for c in v), *(box or ()),
               *(c for t in params.targets for c in (*t.center, t.r_safe))]
    D = math.lcm(*(q.denominator for q in lengths))

    def I(q: Fraction) -> int:  # noqa: E743 - q * D, exactly an integer
        return q.numerator * (D // q.denominator)

    RE, S2, H = I(r_e), I(half), I(h)
    if box is not None:
        XMIN, YMIN, XMAX, YMAX = (I(b) for b in box)
    else:
        XMIN, YMIN = min(I(v[0]) for v in corners), min(I(v[1]) for v in corners)
        XMAX, YMAX = max(I(v[0]) for v in corners), max(I(v[1]) for v in corners)
    ny = (YMAX - YMIN - 2 * RE) // H + 1 if YMAX - YMIN >= 2 * RE else 0
    nx = (XMAX - XMIN - 2 * RE) // (2 * S2) + 1 if XMAX - XMIN >= 2 * RE else 0
    X0, Y0 = XMIN + RE, YMIN + RE
    clipped = nx * ny > MAX_CANDIDATES
    wx, wy = nx, ny
    if clipped:   # a window of the lattice suffices for a witness: its points are checked exactly all the same
        wx = min(nx, max(math.isqrt(MAX_CANDIDATES), MAX_CANDIDATES // ny))
        wy = min(ny, MAX_CANDIDATES // wx)
    per_test = (len(corners) if env.shape == "polygon" else 1) + len(params.targets)
    if (wy + min(need, wx * wy)) * per_test > MAX_LATTICE_WORK:
        return None
    # correctly rounded, as float() of the fractions would be
    fs, fh, fr, fx0, fy0 = 2 * S2 / D, H / D, RE / D, X0 / D, Y0 / D
    exact_targets = [(I(t.center[0]), I(t.center[1]), I(t.r_safe) ** 2) for t in params.targets]
    if env.shape == "rectangle":
        assert env.width is not None and env.height is not None
        HX, HY = I(env.width) - RE, I(env.height) - RE

        def inside(X: int, Y: int) -> bool:
            return RE <= X <= HX and RE <= Y <= HY
    else:

        def inside(X: int, Y: int) -> bool:
            return geometry.clearance_at_least(env, (Fraction(X, D), Fraction(Y, D)), r_e)

    row_span = _row_screen(env, fr)
    floats = [(cx / D, cy / D, float(t.r_safe) ** 2 * (1 - 1e-12)) for (cx, cy, _), t in zip(exact_targets, params.targets, strict=True)]

    def scan(i0: int, j0: int, budget: int, exact: bool = True) -> tuple[list[tuple[int, int]], int, int]:
        """Up to ``need`` points of the window's columns ``i0 ..`` and rows ``j0 ..``, how many pass the
        float screen, and the work done (rows and exact tests, times ``per_test``), within ``budget``:
        the safe region cuts each row to an interval of columns and each target removes an open interval
        from it; only the points that pass are tested exactly, and none when ``exact`` is false."""
        out: list[tuple[int, int]] = []
        screened = used = 0
        for j in range(j0, j0 + wy):
            if used > budget:
                break
            used += per_test
            fy = fy0 + j * fh
            span = row_span(fy)
            if span is None:
                continue
            o = 0.5 if shifted and j % 2 else 0.0
            first = max(i0, math.ceil((span[0] - fx0) / fs - o))
            last = min(i0 + wx - 1, math.floor((span[1] - fx0) / fs - o))
            if first > last:
                continue
            cuts = []
            for cx, cy, r2 in floats:
                dy2 = (fy - cy) ** 2
                if dy2 < r2:
                    w = math.sqrt(r2 - dy2)
                    a = math.floor((cx - w - fx0) / fs - o) + 1
                    b = math.ceil((cx + w - fx0) / fs - o) - 1
                    if a <= b and b >= first and a <= last:
                        cuts.append((max(a, first), min(b, last)))
            runs = _subtract(first, last, cuts)
            screened += sum(b - a + 1 for a, b in runs)
            for a, b in runs if exact else ():
                for i in range(a, b + 1):
                    if len(out) >= need or used > budget:
                        break
                    used += per_test
                    X, Y = X0 + (2 * i + (1 if o else 0)) * S2, Y0 + j * H
                    if inside(X, Y) and all((X - cx) ** 2 + (Y - cy) ** 2 >= r2 for cx, cy, r2 in exact_targets):
                        out.append((X, Y))
        return out, screened, used

    def free(x: float, y: float) -> bool:
        """Whether the point passes the float screens: inside the safe region, outside every target's disk."""
        span = row_span(y)
        return span is not None and span[0] <= x <= span[1] and all((x - cx) ** 2 + (y - cy) ** 2 >= r2 for cx, cy, r2 in floats)

    windows = [(0, 0)]
    if clipped:
        # windows about points of the region that a target leaves free: its centre (a polygon's area
        # centroid), then points from there towards the bounding box's corners and edges, then the
        # box's lower left. A window at the corner alone misses a large disk; one at the centre, a
        # large target there.
        PX, PY = _centre(env.shape, corners, I, (XMIN, YMIN, XMAX, YMAX))
        towards = [(bx, by) for bx in (XMIN, (XMIN + XMAX) // 2, XMAX) for by in (YMIN, (YMIN + YMAX) // 2, YMAX)]
        points = [(PX, PY), *((PX + (bx - PX) * f // 16, PY + (by - PY) * f // 16) for f in (4, 8, 12, 14, 15)
                              for bx, by in towards if (bx, by) != (PX, PY))]
        about = dict.fromkeys((min(max(0, (X - X0) // (2 * S2) - wx // 2), nx - wx), min(max(0, (Y - Y0) // H - wy // 2), ny - wy))
                              for X, Y in points if free(X / D, Y / D))
        windows = list(dict.fromkeys([*list(about)[:MAX_WINDOWS - 1], (0, 0)]))
    work = 0
    best: tuple[list[tuple[int, int]], int] | None = None
    short: list[tuple[int, tuple[int, int]]] = []   # windows whose float room is below the swarm: tested exactly last
    for k, at in enumerate(windows):
        if work + wy * per_test > MAX_LATTICE_WORK:
            break
        if k:   # a later window's float room first: one that cannot hold the swarm is not tested exactly now
            _, room, used = scan(*at, MAX_LATTICE_WORK - work, exact=False)
            work += used
            if room < need:
                short.append((room, at))
                continue
        out, screened, used = scan(*at, MAX_LATTICE_WORK - work)
        work += used
        if best is None or len(out) > len(best[0]):
            best = out, screened
        if len(out) >= need:
            break
    if short and (best is None or len(best[0]) < need) and work + wy * per_test <= MAX_LATTICE_WORK:
        # none holds the swarm: the roomiest window, tested exactly, for how many it places
        out, screened, used = scan(*max(short)[1], MAX_LATTICE_WORK - work)
        if best is None or len(out) > len(best[0]):
            best = out, screened
    if best is None:
        return None
    return LatticePoints(best[0], D), best[1], clipped


def _centre(shape: str, corners: Sequence[tuple[Fraction, Fraction]], units: Callable[[Fraction], int],
            box: tuple[int, int, int, int]) -> tuple[int, int]:
    """A point inside the region, in the lattice's integer units: a convex polygon's centroid (its
    area's, which a cluster of vertices does not pull aside), else the bounding box's centre."""
    if shape != "polygon":
        return (box[0] + box[2]) // 2, (box[1] + box[3]) // 2
    vs = [(units(x), units(y)) for x, y in corners]
    cross = [vs[k][0] * vs[(k + 1) % len(vs)][1] - vs[(k + 1) % len(vs)][0] * vs[k][1] for k in range(len(vs))]
    area6 = 3 * sum(cross)
    cx = sum((vs[k][0] + vs[(k + 1) % len(vs)][0]) * cross[k] for k in range(len(vs)))
    cy = sum((vs[k][1] + vs[(k + 1) % len(vs)][1]) * cross[k] for k in range(len(vs)))
    return cx // area6, cy // area6


def _subtract(first: int, last: int, cuts: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """The runs of ``first..last`` (inclusive) left after removing the inclusive ``cuts``."""
    runs = []
    at = first
    for a, b in sorted(cuts):
        if a > at:
            runs.append((at, a - 1))
        at = max(at, b + 1)
    if at <= last:
        runs.append((at, last))
    return runs


def _row_screen(env: Environment, r: float) -> Callable[[float], tuple[float, float] | None]:
    """For a row at height ``y``, the closed interval of ``x`` that passes a generous float
    test for ``clearance_at_least`` (false negatives only by 1e-9), or None."""
    tol = 1e-9
    if env.shape == "rectangle":
        assert env.width is not None and env.height is not None
        w, h = float(env.width), float(env.height)
        span = (r - tol, w - r + tol)
        return lambda y: span if r - tol <= y <= h - r + tol else None
    if env.shape == "disk":
        assert env.radius is not None
        room = float(env.radius) - r + tol

        def disk(y: float) -> tuple[float, float] | None:
            if room < 0 or y * y > room * room:
                return None
            half = math.sqrt(room * room - y * y)
            return -half, half
        return disk
    edges = []
    vs = env.vertices
    for k in range(len(vs)):
        (ax, ay), (bx, by) = vs[k], vs[(k + 1) % len(vs)]
        ax_, ay_, bx_, by_ = float(ax), float(ay), float(bx), float(by)
        edges.append((ax_, ay_, bx_ - ax_, by_ - ay_, math.hypot(bx_ - ax_, by_ - ay_)))

    def polygon(y: float) -> tuple[float, float] | None:
        # edge k keeps ex (y - ay) - ey (x - ax) >= (r - tol) |e|: a half-line in x
        lo, hi = -math.inf, math.inf
        for ax_, ay_, ex, ey, ln in edges:
            c = (r - tol) * ln - ex * (y - ay_)
            if ey == 0:
                if c > 0:
                    return None
            elif ey < 0:
                lo = max(lo, ax_ + c / -ey)
            else:
                hi = min(hi, ax_ - c / ey)
        return (lo, hi) if lo <= hi else None
    return polygon


def _perimeter(vs: tuple[tuple[Fraction, Fraction], ...], prec: int) -> Interval:
    """A polygon's perimeter, enclosed in rational intervals."""
    perim = Interval.point(0, prec)
    for i in range(len(vs)):
        perim = perim + Interval.point(geometry.dist2(vs[i], vs[(i + 1) % len(vs)]), prec).sqrt()
    return perim


def oler_bound(params: Params, s: Fraction, prec: int = 96) -> Interval:
    """Upper bound on how many points ``s`` apart fit in the safe region (Oler's inequality)."""
    env = params.environment
    r_e = env.r_safe
    P = lambda x: Interval.point(x, prec)  # noqa: E731
    if env.shape == "rectangle":
        assert env.width is not None and env.height is not None
        w, h = env.width - 2 * r_e, env.height - 2 * r_e
        if w < 0 or h < 0:
            return P(0)
        area, perim = P(w * h), P(2 * (w + h))
    elif env.shape == "disk":
        assert env.radius is not None
        rad = env.radius - r_e
        if rad < 0:
            return P(0)
        pi = exact.pi_interval(prec)
        area, perim = pi * P(rad * rad), pi * P(2 * rad)
    else:
        vs = env.vertices
        area, perim = P(geometry.polygon_area(vs)), _perimeter(vs, prec)
    sqrt3 = P(3).sqrt()
    return P(2) * area / (sqrt3 * P(s * s)) + perim / P(2 * s) + P(1)


def outside_targets_bound(params: Params, s: Fraction, prec: int = 96) -> Interval:
    """Upper bound on how many points ``s`` apart fit in the safe region, from area alone with the
    targets' exclusion disks taken out. The disks of radius ``s / 2`` about the points are disjoint,
    lie in ``K + s / 2`` (``K`` as for :func:`oler_bound`; area by Steiner's formula) and miss the
    disk ``D(t, r_g^safe - s / 2)`` of every target ``t``. The target disks taken out are those inside
    ``K`` and apart from the ones taken before them (decided exactly), so their areas add up."""
    env = params.environment
    half = s / 2
    P = lambda x: Interval.point(x, prec)  # noqa: E731
    pi = exact.pi_interval(prec)
    if env.shape == "rectangle":
        assert env.width is not None and env.height is not None
        w, h = env.width - 2 * env.r_safe, env.height - 2 * env.r_safe
        if w < 0 or h < 0:
            return P(0)
        area, inset = P(w * h) + P(2 * (w + h) * half) + pi * P(half * half), env.r_safe
    elif env.shape == "disk":
        assert env.radius is not None
        rad = env.radius - env.r_safe
        if rad < 0:
            return P(0)
        area, inset = pi * P((rad + half) ** 2), env.r_safe
    else:
        vs = env.vertices
        area, inset = P(geometry.polygon_area(vs)) + _perimeter(vs, prec) * P(half) + pi * P(half * half), Fraction(0)
    # the disks taken so far, by cells of the largest diameter: a disk can meet only those in its cell's neighbours
    cell = 2 * max((t.r_safe - half for t in params.targets), default=Fraction(0))
    taken: dict[tuple[int, int], list[tuple[tuple[Fraction, Fraction], Fraction]]] = {}
    for t in params.targets:
        rho = t.r_safe - half
        if rho <= 0 or not geometry.clearance_at_least(env, t.center, rho + inset):
            continue
        i, j = math.floor(t.center[0] / cell), math.floor(t.center[1] / cell)
        near = (d for a in (i - 1, i, i + 1) for b in (j - 1, j, j + 1) for d in taken.get((a, b), ()))
        if any(geometry.dist2(t.center, c) < (rho + r) ** 2 for c, r in near):
            continue
        taken.setdefault((i, j), []).append((t.center, rho))
        area = area - pi * P(rho * rho)
    return area / (pi * P(half * half))


def place(params: Params) -> Placement:
    """Decide Lemma V.3 (1) for ``params``."""
    n = params.swarm.count
    r = params.robot
    s = r.beta + r.radius
    env = params.environment
    if env.shape == "polygon":
        why = geometry.polygon_problem(env.vertices)
        if why:
            return Placement(Verdict.UNKNOWN, f"not decided: environment.vertices: {why} (see model.geometry)",
                             "fix environment.vertices first (see model.geometry)", "not decided (ill-formed environment)", None)
    best: Sequence[tuple[Fraction, Fraction]] = ()
    searched = False
    for row, shifted in ((HEX_ROW, True), (Fraction(1), False)):
        found = _lattice(params, s, row, shifted, n)
        if found is None:
            continue
        searched = True
        pts, room, clipped = found
        if len(pts) >= n:
            kind = "hexagonal" if shifted else "square"
            return Placement(Verdict.HOLDS,
                             f"{n} robots placed (the lattice has room for {'at least' if clipped else 'about'} {room}) on a {kind} lattice of spacing beta_r + r_r = {fmt(s)}, each >= r_e^safe from the boundary and r_g^safe from every target (witness checked exactly)",
                             None, f"constructive ({kind} lattice witness)", float(room - n), pts)
        if len(pts) > len(best):
            best = pts
    bound, how = oler_bound(params, s), "Oler's inequality"
    if bound.hi >= n:  # Oler's inequality ignores the targets: a room they cover much of may still be refuted
        outside = outside_targets_bound(params, s)
        if outside.hi < bound.hi:
            bound, how = outside, "the area outside the targets' exclusion disks"
    if bound.hi < n:
        most = math.floor(bound.hi)
        return Placement(Verdict.VIOLATED,
                         f"at most {most} points fit pairwise >= beta_r + r_r = {fmt(s)} apart in the safe region ({how}), fewer than n = {n}",
                         f"swarm.count = {n} must be <= {most}, or enlarge the environment, or lower beta_r + r_r = {fmt(s)}",
                         f"area bound ({how})", float(bound.hi) - n)
    tried = (f"a lattice placed {len(best)} of {n} robots" if searched else
             f"no lattice was searched (placing {n} robots would take more than {MAX_LATTICE_WORK:,} boundary and target tests)")
    return Placement(Verdict.UNKNOWN,
                     f"{tried} and the area bound allows up to {float(bound.hi):.1f}: undecided",
                     "give swarm.initial with a placement, or enlarge the environment", "lattice and area bound", None)
