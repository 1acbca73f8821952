"""Lemma V.3 (1): can ``n`` robots be placed pairwise at least ``beta_r + r_r`` apart?

Decided constructively or by an area bound:

- a witness: a hexagonal or square lattice of spacing ``s = beta_r + r_r`` (rows of a
  hexagonal lattice ``h >= s sqrt(3)/2`` apart, with ``h`` rational) clipped to the safe region:
  centres at least ``r_e^safe`` from the boundary and ``r_g^safe`` from every target centre. All
  coordinates are rational, so the witness is checked exactly;
- a refutation: Oler's inequality for points at mutual distance ``>= s`` in a compact convex
  set ``K``: ``N <= 2 A(K) / (sqrt(3) s^2) + P(K) / (2 s) + 1``, with ``K`` the region of
  centres at least ``r_e^safe`` from the boundary (or, for a polygon, the polygon itself, whose
  area and perimeter bound those of ``K``), evaluated with rigorous intervals.

When neither decides, the verdict is unknown.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from encapverify import exact, geometry
from encapverify.exact import Interval
from encapverify.params import Params, fmt
from encapverify.verdict import Verdict

HEX_ROW = Fraction(866026, 1000000)
"""Rational row factor of the hexagonal lattice: HEX_ROW^2 >= 3/4."""
assert HEX_ROW * HEX_ROW >= Fraction(3, 4)

MAX_CANDIDATES = 2_000_000


@dataclass(frozen=True)
class Placement:
    verdict: Verdict
    message: str
    repair: str | None
    method: str
    margin: float | None
    points: tuple[tuple[Fraction, Fraction], ...] = ()


def _lattice(params: Params, s: Fraction, row: Fraction, shifted: bool, need: int) -> list[tuple[Fraction, Fraction]] | None:
    env = params.environment
    r_e = env.r_safe
    xmin, ymin, xmax, ymax = geometry.bounding_box(env)
    h = s * row
    out: list[tuple[Fraction, Fraction]] = []
    y = ymin + r_e
    j = 0
    seen = 0
    while y <= ymax - r_e:
        x = xmin + r_e + (s / 2 if shifted and j % 2 else 0)
        while x <= xmax - r_e:
            seen += 1
            if seen > MAX_CANDIDATES:
                return None
            pt = (x, y)
            if geometry.clearance_at_least(env, pt, r_e) and all(
                geometry.dist2(pt, t.center) >= t.r_safe**2 for t in params.targets
            ):
                out.append(pt)
                if len(out) >= need:
                    return out
            x += s
        y += h
        j += 1
    return out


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
        area = P(geometry.polygon_area(vs))
        perim = P(0)
        for i in range(len(vs)):
            perim = perim + P(geometry.dist2(vs[i], vs[(i + 1) % len(vs)])).sqrt()
    sqrt3 = P(3).sqrt()
    return P(2) * area / (sqrt3 * P(s * s)) + perim / P(2 * s) + P(1)


def place(params: Params) -> Placement:
    """Decide Lemma V.3 (1) for ``params``."""
    n = params.swarm.count
    r = params.robot
    s = r.beta + r.radius
    best: list[tuple[Fraction, Fraction]] = []
    for row, shifted in ((HEX_ROW, True), (Fraction(1), False)):
        pts = _lattice(params, s, row, shifted, max(2 * n, n + 10))
        if pts is None:
            continue
        if len(pts) >= n:
            kind = "hexagonal" if shifted else "square"
            return Placement(Verdict.HOLDS,
                             f"{n} robots placed (room for at least {len(pts)}) on a {kind} lattice of spacing beta_r + r_r = {fmt(s)}, each >= r_e^safe from the boundary and r_g^safe from every target (witness checked exactly)",
                             None, f"constructive ({kind} lattice witness)", float(len(pts) - n), tuple(pts))
        if len(pts) > len(best):
            best = pts
    bound = oler_bound(params, s)
    if bound.hi < n:
        most = math.floor(bound.hi)
        return Placement(Verdict.VIOLATED,
                         f"at most {most} points fit pairwise >= beta_r + r_r = {fmt(s)} apart in the safe region (Oler's inequality), fewer than n = {n}",
                         f"swarm.count = {n} must be <= {most}, or enlarge the environment, or lower beta_r + r_r = {fmt(s)}",
                         "area bound (Oler's inequality)", float(bound.hi) - n)
    return Placement(Verdict.UNKNOWN,
                     f"a lattice placed {len(best)} of {n} robots and the area bound allows up to {float(bound.hi):.1f}: undecided",
                     "give swarm.initial with a placement, or enlarge the environment", "lattice and area bound", None)
