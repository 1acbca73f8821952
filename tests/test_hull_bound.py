"""T7's step 1 (docs/theory.md): a hull of robot centres at least ``r_r^safe`` apart, inside the
arena inset by ``r_e^safe``, has at most ``H = floor(P / r_r^safe)`` vertices, ``P`` the inset
arena's perimeter (the arena's own for a polygon). ``geometry.hull_vertex_bound`` is checked
against independent float computations, at an exact tie, on the densest hulls (rings of robots
at contact spacing) and on random packings; a deliberately wrong bound (the perimeter over the
robots' spacing doubled) is refuted by the rings. Premise ``corrected.deadlock.halfplane`` then
uses ``m = min(n, H)``."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from encapverify import geometry
from encapverify import params as P
from encapverify.checker import check_params
from encapverify.sim import simulate
from encapverify.sim.hull import check_trace
from encapverify.verdict import Verdict
from tests.conftest import EXAMPLES

CORRECTED = (EXAMPLES / "corrected.toml").read_text()
DISK = (EXAMPLES / "corrected-disk.toml").read_text()
HEXAGON = (EXAMPLES / "corrected-hexagon.toml").read_text()


def _room_text(width: str, height: str | None = None, count: int = 10, base: str = CORRECTED) -> str:
    """``base`` in a ``width`` x ``height`` room with ``count`` robots and its target at the centre."""
    h = height or width
    return (base.replace("width = 20.0", f"width = {width}").replace("height = 20.0", f"height = {h}")
            .replace("count = 10 ", f"count = {count} ").replace("center = [10.0, 10.0]", f"center = [{float(width) / 2}, {float(h) / 2}]"))


def _room(width: str, height: str | None = None) -> P.Params:
    return P.loads(_room_text(width, height), "room.toml")


def _bound(prm: P.Params) -> int:
    return geometry.hull_vertex_bound(prm.environment, prm.robot.r_safe)


def test_the_bound_matches_an_independent_computation() -> None:
    ref = _room("20.0")
    assert _bound(ref) == math.floor(4 * 18 / 1.3) == 55
    disk = P.loads(DISK, "disk.toml")
    rho = float(disk.environment.radius - disk.environment.r_safe)
    assert _bound(disk) == math.floor(2 * math.pi * rho / float(disk.robot.r_safe))
    hexagon = P.loads(HEXAGON, "hexagon.toml")
    vs = [(float(x), float(y)) for x, y in hexagon.environment.vertices]
    per = sum(math.dist(vs[i], vs[(i + 1) % len(vs)]) for i in range(len(vs)))
    assert _bound(hexagon) == math.floor(per / float(hexagon.robot.r_safe))
    triangle = P.loads(HEXAGON.replace(
        HEXAGON[HEXAGON.index("vertices = "):HEXAGON.index("\n", HEXAGON.index("vertices = "))],
        "vertices = [[0.0, 0.0], [30.0, 0.0], [0.0, 40.0]]").replace("r_safe = 1.3", "r_safe = 1.2", 1), "tri.toml")
    assert triangle.robot.r_safe == Fraction(6, 5) and _bound(triangle) == 100     # 120 / 1.2, exact


def test_a_rectangle_at_an_exact_tie() -> None:
    """Inset 13 x 13: ``P / r_r^safe = 52 / 1.3 = 40`` exactly, which a hull can reach only in the
    limit; a hair narrower gives 39."""
    assert _bound(_room("15.0")) == 40
    assert _bound(_room("14.99999999", "15.0")) == 39
    assert _bound(_room("2.0")) == 0                  # no room inside: the inset is a point


def _ring(rho: float, spacing: float) -> np.ndarray:
    k = math.floor(math.pi / math.asin(spacing / (2 * rho)))
    a = 2 * math.pi * np.arange(k) / k
    return np.column_stack([rho * np.cos(a), rho * np.sin(a)])


@pytest.mark.parametrize("wrong", [False, True])
def test_rings_at_contact_spacing_are_the_densest_hulls(wrong: bool) -> None:
    """A ring of robots ``r_r^safe`` apart on the inset disk's circle has every robot on its hull,
    and as many as the bound allows, less at most one; the wrong bound, ``P / (2 r_r^safe)``,
    is exceeded by every ring."""
    for radius, r_s in [("11", "1.3"), ("5", "1"), ("40", "1.3"), ("3.2", "1.25")]:
        disk = P.loads(DISK.replace("radius = 11.0", f"radius = {radius}", 1).replace("r_safe = 1.3", f"r_safe = {r_s}", 1), "d.toml")
        assert disk.environment.radius == Fraction(radius) and disk.robot.r_safe == Fraction(r_s)
        rho = float(disk.environment.radius - disk.environment.r_safe)
        ring = _ring(rho, float(r_s))
        d = np.sqrt(((ring[:, None] - ring[None]) ** 2).sum(-1)) + np.eye(len(ring)) * 1e9
        assert d.min() >= float(r_s) * (1 - 1e-12)
        vertices = len(ConvexHull(ring).vertices)
        assert vertices == len(ring)
        bound = _bound(disk) // 2 if wrong else _bound(disk)
        if wrong:
            assert vertices > bound, (radius, vertices, bound)
        else:
            assert bound - 1 <= vertices <= bound, (radius, vertices, bound)


def test_random_packings_stay_within_the_bound() -> None:
    rng = np.random.default_rng(11)
    for width, r_e, r_s in [(20.0, 1.0, 1.3), (8.0, 1.0, 1.3), (30.0, 2.5, 0.9)]:
        text = _room_text(str(width)).replace("r_safe = 1.0 ", f"r_safe = {r_e} ", 1).replace("r_safe = 1.3", f"r_safe = {r_s}", 1)
        prm = P.loads(text, "r.toml")
        assert float(prm.environment.r_safe) == r_e and float(prm.robot.r_safe) == r_s
        bound, inset = _bound(prm), width - 2 * r_e
        for _ in range(20):
            pts: list[tuple[float, float]] = []
            for _ in range(4000):       # points near the inset boundary first: they make hulls with many vertices
                t = rng.uniform(0, 4 * inset)
                side, s = divmod(t, inset)
                q = [(s, 0.0), (inset, s), (inset - s, inset), (0.0, inset - s)][int(side) % 4]
                q = (q[0] + r_e + rng.uniform(-0.3, 0.3), q[1] + r_e + rng.uniform(-0.3, 0.3))
                q = (min(max(q[0], r_e), width - r_e), min(max(q[1], r_e), width - r_e))
                if all(math.dist(q, o) >= r_s for o in pts):
                    pts.append(q)
            hull = ConvexHull(np.array(pts))
            assert len(hull.vertices) <= bound
            assert hull.area <= 4 * inset + 1e-9        # scipy's ``area`` of a 2-d hull is its perimeter


def test_the_premise_counts_hull_vertices_not_robots() -> None:
    """With ``beta_r = 1.05`` the premise holds up to ``m = 63``: 80 robots in a 22 x 22 room
    (``H = 61``) are covered; past 63 possible vertices the premise fails whatever the design."""
    def premise(prm: P.Params):
        res = check_params(prm, theory="corrected")
        return next(c for c in res.corrected if c.id == "corrected.deadlock.halfplane")

    text = CORRECTED.replace("beta = 1.38 ", "beta = 1.05 ")
    small = P.loads(_room_text("22.0", count=80, base=text), "s.toml")
    ok = premise(small)
    assert ok.verdict == Verdict.HOLDS and dict(ok.values)["m"] == "61" and dict(ok.values)["n"] == "80"
    assert "at most m = 61 vertices" in ok.message
    bad = premise(P.loads(_room_text("30.0", count=64), "l.toml"))        # beta_r = 1.38: up to m = 24
    assert bad.verdict == Verdict.VIOLATED and "n = 64 robots: T7 needs at most 63 hull vertices" in bad.message
    assert "lower swarm.count to 24 or fewer, or make the arena smaller" in (bad.repair or "")
    assert _bound(P.loads(_room_text("24.0", count=80, base=text), "l.toml")) == 67
    # T8 on a trace of the 80 robots: the vertices with exterior angle >= 2 pi / 61 are covered, and move
    run = P.loads(_room_text("22.0", count=80, base=text).replace('preset = "corrected"', 'preset = "corrected"\nrun_after_success = true', 1),
                  "run.toml")
    res = simulate(run, 1, 200, 5, trace=True, kernel="numpy")
    got = check_trace(run, res.trace, 0)
    assert got.steps == 200 and got.guaranteed == 200 and got.covered > 200 and got.violations == ()


def test_one_robot_in_a_room_too_small_for_two_is_a_hull_of_one_vertex() -> None:
    """``H`` counts hulls of two robots and more: in a 2 x 2 room (an inset of one point) it is 0,
    yet one robot is a hull of one vertex, and the premise says so."""
    text = _room_text("2.0", count=1).replace("required = 6", "required = 1")
    prm = P.loads(text, "tiny.toml")
    assert _bound(prm) == 0 and geometry.hull_vertices_at_most(prm) == 1
    res = check_params(prm, theory="corrected")
    c = next(c for c in res.corrected if c.id == "corrected.deadlock.halfplane")
    assert dict(c.values)["m"] == "1" and "m = 0" not in c.message
