"""Lemma V.3 (1) by lattice witness: the row-by-row screen against a point-by-point one."""

from __future__ import annotations

import math
from decimal import Decimal
from fractions import Fraction as F

import pytest
from hypothesis import given
from hypothesis import strategies as st

from encapverify import geometry, params, placement
from encapverify.verdict import Verdict
from tests.conftest import RECTANGLE, edited


def _text(shape: str, size: str, r_e: str, beta: str, targets: list[tuple[str, str, str]]) -> str:
    half, quarter = str(Decimal(size) / 2), str(Decimal(size) / 4)
    env = {"rectangle": f'shape = "rectangle"\nwidth = {size}\nheight = {size}',
           "disk": f'shape = "disk"\nradius = {size}',
           # a convex hexagon: the square with two opposite corners cut off (slanted edges on
           # both sides, so both kinds of half-line bound a row)
           "polygon": f'shape = "polygon"\nvertices = [[{quarter}, 0], [{size}, 0], [{size}, {half}], [{half}, {size}], [0, {size}], [0, {half}]]'}[shape]
    tg = "".join(f'\n[[targets]]\nname = "t{i}"\ncenter = [{x}, {y}]\nr_safe = {r}\nr_encap = {Decimal(r) + 1}\n'
                 for i, (x, y, r) in enumerate(targets))
    return f"""
[robot]
radius = 0.5
sensors = 8
d_max = 0.07
r_safe = 1.3
beta = {beta}
signal = {{ law = "inverse_square" }}
[swarm]
count = 10
[environment]
{env}
r_safe = {r_e}
beta = 2.0
signal = {{ law = "inverse_square" }}
[target_defaults]
radius = 0.1
beta = 1.0
required = 1
signal = {{ law = "inverse_square" }}
{tg}"""


def _pointwise_room(p: params.Params, s: F, row: F, shifted: bool) -> int:
    """How many lattice points pass the float screen, testing every point."""
    env, r = p.environment, float(p.environment.r_safe)
    xmin, ymin, xmax, ymax = geometry.bounding_box(env)
    h = s * row
    ny = math.floor((ymax - ymin - 2 * env.r_safe) / h) + 1 if ymax - ymin >= 2 * env.r_safe else 0
    nx = math.floor((xmax - xmin - 2 * env.r_safe) / s) + 1 if xmax - xmin >= 2 * env.r_safe else 0
    fx0, fy0, fs, fh = float(xmin + env.r_safe), float(ymin + env.r_safe), float(s), float(h)
    tol, count = 1e-9, 0
    for j in range(ny):
        for i in range(nx):
            x, y = fx0 + (i + (0.5 if shifted and j % 2 else 0)) * fs, fy0 + j * fh
            if env.shape == "rectangle":
                ok = r - tol <= x <= float(env.width) - r + tol and r - tol <= y <= float(env.height) - r + tol
            elif env.shape == "disk":
                room = float(env.radius) - r + tol
                ok = x * x + y * y <= room * room
            else:
                vs = [(float(a), float(b)) for a, b in env.vertices]
                ok = all((bx - ax) * (y - ay) - (by - ay) * (x - ax) >= (r - tol) * math.hypot(bx - ax, by - ay)
                         for (ax, ay), (bx, by) in zip(vs, vs[1:] + vs[:1], strict=True))
            ok = ok and all((x - float(t.center[0])) ** 2 + (y - float(t.center[1])) ** 2 >= float(t.r_safe) ** 2 * (1 - 1e-12)
                            for t in p.targets)
            count += ok
    return count


_NUM = st.decimals("0.5", "3", places=2).map(str)


@given(st.sampled_from(["rectangle", "disk", "polygon"]), st.decimals("6", "30", places=1).map(str), _NUM,
       st.decimals("0.6", "4", places=2).map(str),
       st.lists(st.tuples(st.decimals("3", "20", places=1).map(str), st.decimals("3", "20", places=1).map(str), _NUM),
                min_size=1, max_size=3),
       st.booleans())
def test_row_screen_counts_what_the_point_screen_counts(shape: str, size: str, r_e: str, beta: str,
                                                        targets: list, shifted: bool) -> None:
    if shape == "disk":  # centred at the origin
        targets = [(str(Decimal(x) / 4), str(Decimal(y) / 4), r) for x, y, r in targets]
    p = params.loads(_text(shape, size, r_e, beta, targets), "lattice.toml")
    s = p.robot.beta + p.robot.radius
    row = placement.HEX_ROW if shifted else F(1)
    found = placement._lattice(p, s, row, shifted, p.swarm.count)
    assert found is not None
    pts, room, clipped = found
    assert not clipped and room == _pointwise_room(p, s, row, shifted)
    for k, a in enumerate(pts):  # the witness, exactly
        assert geometry.clearance_at_least(p.environment, a, p.environment.r_safe)
        assert all(geometry.dist2(a, t.center) >= t.r_safe**2 for t in p.targets)
        assert all(geometry.dist2(a, b) >= s * s for b in pts[k + 1:])
    assert len(pts) == min(p.swarm.count, room) or len(pts) < p.swarm.count


@pytest.mark.parametrize("side", ["3000", "1000000", "1000000000000"])
def test_a_room_too_large_to_screen_whole_is_placed_in_a_window(side: str) -> None:
    """Lemma V.3 (1) in a room whose lattice has more than MAX_CANDIDATES points: a window of it
    gives the witness, checked exactly (the check was unknown there before, with the advice to
    enlarge the room)."""
    from tests.conftest import EXAMPLES

    text = (EXAMPLES / "reference.toml").read_text()
    assert "width = 20.0" in text and "height = 20.0" in text
    p = params.loads(text.replace("width = 20.0", f"width = {side}").replace("height = 20.0", f"height = {side}"), "big.toml")
    got = placement.place(p)
    assert got.verdict == Verdict.HOLDS and "room for at least" in got.message, got
    s = p.robot.beta + p.robot.radius
    pts = got.points
    assert len(pts) >= p.swarm.count
    for k, a in enumerate(pts):
        assert geometry.clearance_at_least(p.environment, a, p.environment.r_safe)
        assert all(geometry.dist2(a, t.center) >= t.r_safe**2 for t in p.targets)
        assert all(geometry.dist2(a, b) >= s * s for b in pts[k + 1:])


def _reference(name: str, edits: list[tuple[str, str]]) -> params.Params:
    """``examples/reference.toml`` with each ``(old, new)`` of ``edits`` replaced, every ``old`` present."""
    return params.loads(edited("reference.toml", edits), name)


def _witness_is_exact(p: params.Params, pts) -> None:
    """Every point of a witness at least ``r_e^safe`` from the boundary and ``r_g^safe`` from every
    target, and (for a sample of ``pts``) every pair at least ``beta_r + r_r`` apart, exactly."""
    s = p.robot.beta + p.robot.radius
    step = max(1, len(pts) // 400)
    sample = list(pts)[::step]
    for k, a in enumerate(sample):
        assert geometry.clearance_at_least(p.environment, a, p.environment.r_safe)
        assert all(geometry.dist2(a, t.center) >= t.r_safe**2 for t in p.targets)
        assert all(geometry.dist2(a, b) >= s * s for b in sample[k + 1:])


@pytest.mark.parametrize("shape,size", [("disk", "9062"), ("disk", "100000000"), ("polygon", "10000"), ("polygon", "1000000000")])
def test_a_large_disk_or_polygon_is_placed_in_a_window_about_its_centre(shape: str, size: str) -> None:
    """A window at the bounding box's corner lies outside a large disk or diamond: Lemma V.3 (1)
    was unknown from a disk radius of 9062 on at the reference's spacing ("enlarge the environment"),
    and synth's largest disk stopped there. The window is centred on the region."""
    env = (f'shape = "disk"\nradius = {size}' if shape == "disk"
           else f'shape = "polygon"\nvertices = [[0, -{size}], [{size}, 0], [0, {size}], [-{size}, 0]]')
    p = _reference("big.toml", [(RECTANGLE, env), ("center = [10.0, 10.0]", "center = [0.0, 0.0]")])
    got = placement.place(p)
    assert got.verdict == Verdict.HOLDS and "room for at least" in got.message, got
    assert len(got.points) >= p.swarm.count
    _witness_is_exact(p, got.points)


def test_a_long_thin_room_gets_a_window_as_long_as_it_needs() -> None:
    """A room of 10^8 x 3.5 has one or two lattice rows: a square window of MAX_CANDIDATES points
    gave it 1,414 columns, and 100,000 robots were unknown; the window now takes the columns the
    rows leave room for."""
    p = _reference("thin.toml", [("width = 20.0\nheight = 20.0", "width = 100000000.0\nheight = 3.5"),
                                 ("center = [10.0, 10.0]", "center = [10.0, 1.75]"), ("count = 10 ", "count = 100000 "),
                                 ("r_safe = 2.0 ", "r_safe = 0.76 "), ("radius = 1.0 ", "radius = 0.2 "), ("r_encap = 2.14", "r_encap = 0.9")])
    got = placement.place(p)
    assert got.verdict == Verdict.HOLDS, got
    assert len(got.points) == p.swarm.count
    _witness_is_exact(p, got.points)


def test_a_window_about_the_centre_that_a_target_fills_gives_way_to_the_next() -> None:
    """A 3000 x 3000 room whose target at the centre keeps r_g^safe = 1900: the window about the centre lies
    inside the target's disk and places nobody (the check was unknown there), so the next windows, half-way to
    the corners, are searched."""
    p = _reference("held.toml", [("width = 20.0\nheight = 20.0", "width = 3000.0\nheight = 3000.0"),
                                 ("center = [10.0, 10.0]", "center = [1500.0, 1500.0]"), ("r_safe = 2.0 ", "r_safe = 1900.0 "),
                                 ("r_encap = 2.14", "r_encap = 1901.0")])
    got = placement.place(p)
    assert got.verdict == Verdict.HOLDS, got
    _witness_is_exact(p, got.points)


def test_the_centre_of_a_polygon_is_its_areas_centroid() -> None:
    """A thin triangle with 400 extra vertices on a tiny arc at its tip: the vertices' mean lies at the tip,
    where a window finds little room; the area's centroid is a third of the way from the base's midpoint."""
    tip = [(F(10**6) + F(k, 10**4), F(k * k, 10**8)) for k in range(400)]
    corners = [(F(0), F(0)), *tip, (F(0), F(1000))]
    cx, cy = placement._centre("polygon", corners, lambda q: int(q * 10**8), (0, 0, 0, 0))
    assert abs(F(cx, 10**8) - F(10**6, 3)) < 1 and abs(F(cy, 10**8) - F(1000, 3)) < 1


def test_a_large_target_at_a_large_disks_centre_leaves_the_annulus_to_search() -> None:
    """A disk of radius 10^8 with a target at its centre keeping r_g^safe = 9 10^7: the windows about the centre
    and half-way to the box lie inside the target's disk, and the box's corner outside the arena; a window
    nearer the rim holds the swarm (the check was unknown, advising to enlarge the environment)."""
    p = _reference("rim.toml", [(RECTANGLE, 'shape = "disk"\nradius = 100000000'), ("center = [10.0, 10.0]", "center = [0.0, 0.0]"),
                                ("r_safe = 2.0 ", "r_safe = 90000000.0 "), ("r_encap = 2.14", "r_encap = 90000001.0")])
    got = placement.place(p)
    assert got.verdict == Verdict.HOLDS, got
    _witness_is_exact(p, got.points)


def test_a_lattice_search_past_the_work_bound_is_said_to_be_skipped() -> None:
    """45,000 robots in a 1000-vertex polygon would take more than MAX_LATTICE_WORK edge tests, so no lattice is
    searched and the area bound does not decide: the message said "a lattice placed 0 of 45000 robots"."""
    vs = ", ".join(f"[{round(1000 * math.cos(2 * math.pi * k / 1000), 9)}, {round(1000 * math.sin(2 * math.pi * k / 1000), 9)}]"
                   for k in range(1000))
    got = placement.place(_reference("many.toml", [(RECTANGLE, f'shape = "polygon"\nvertices = [{vs}]'),
                                                   ("center = [10.0, 10.0]", "center = [0.0, 0.0]"), ("count = 10 ", "count = 45000 ")]))
    assert got.verdict == Verdict.UNKNOWN
    assert got.message.startswith("no lattice was searched (placing 45000 robots would take more than 40,000,000 "
                                  "boundary and target tests) and the area bound allows up to "), got.message


@given(st.sampled_from(["rectangle", "disk", "polygon"]), st.decimals("6", "30", places=1).map(str), _NUM,
       st.decimals("0.6", "4", places=2).map(str),
       st.lists(st.tuples(st.decimals("3", "20", places=1).map(str), st.decimals("3", "20", places=1).map(str),
                          st.decimals("0.5", "9", places=2).map(str)), min_size=1, max_size=3),
       st.booleans())
def test_the_bound_outside_the_targets_is_never_below_a_placement(shape: str, size: str, r_e: str, beta: str,
                                                                  targets: list, shifted: bool) -> None:
    """Every lattice placement has at most as many points as the area bound outside the targets' exclusion disks
    allows (large targets included, which that bound takes out); the witness's exactness is tested above."""
    if shape == "disk":  # centred at the origin
        targets = [(str(Decimal(x) / 4), str(Decimal(y) / 4), r) for x, y, r in targets]
    p = params.loads(_text(shape, size, r_e, beta, targets), "lattice.toml")
    s = p.robot.beta + p.robot.radius
    found = placement._lattice(p, s, placement.HEX_ROW if shifted else F(1), shifted, 10**6)
    assert found is not None
    pts, _, _ = found
    assert len(pts) <= placement.outside_targets_bound(p, s).hi


def test_a_room_a_target_covers_is_refuted_by_the_area_outside_it() -> None:
    """A 2000 x 2000 room whose centred target has r_g^safe = 998 cannot hold 10^6 robots 1.88 apart: Oler's inequality
    (which ignores the target) allows 1.3 10^6, the area of K + s/2 outside D(t, r_g^safe - s/2) over pi (s/2)^2
    (computed here in floats) allows 315,706; it was unknown."""
    text = _text("rectangle", "2000", "1.0", "1.38", [("1000", "1000", "998")]).replace("count = 10", "count = 1000000")
    p = params.loads(text, "room.toml")
    s = p.robot.beta + p.robot.radius
    half, w = float(s) / 2, 1998.0
    expect = (w * w + 4 * w * half + math.pi * half**2 - math.pi * (998 - half) ** 2) / (math.pi * half**2)
    bound = placement.outside_targets_bound(p, s)
    assert float(bound.hi) == pytest.approx(expect, rel=1e-12) and float(bound.hi - bound.lo) < 1e-9
    assert float(placement.oler_bound(p, s).lo) > 10**6
    res = placement.place(p)
    assert res.verdict == Verdict.VIOLATED and "at most 315706 points" in res.message
    assert "outside the targets' exclusion disks" in res.method
    # a target partly outside K, or two that overlap, is not taken out (their areas would not add up)
    near_wall = params.loads(text.replace("center = [1000, 1000]", "center = [500, 1000]").replace("r_safe = 998", "r_safe = 600"),
                             "wall.toml")
    whole = (w * w + 4 * w * half + math.pi * half**2) / (math.pi * half**2)
    assert float(placement.outside_targets_bound(near_wall, s).hi) == pytest.approx(whole, rel=1e-12)
    two = params.loads(_text("rectangle", "2000", "1.0", "1.38", [("1000", "1000", "998"), ("1000", "1500", "400")]), "two.toml")
    assert float(placement.outside_targets_bound(two, s).hi) == pytest.approx(expect, rel=1e-12)


def test_the_bound_outside_the_targets_allows_a_ring_about_a_target() -> None:
    """A disk of radius 20 with r_e^safe = 1 and a centred target of r_g^safe = 19 leaves one circle, of radius 19,
    to the robots: floor(pi / asin(s / 38)) = 63 of them fit on it 1.88 apart, evenly spaced. The bound, 8 * 19 / s
    = 80.9, allows them; taking out D(t, r_g^safe) instead of D(t, r_g^safe - s/2), whose disks of radius s/2 the
    ring's robots reach into, would allow 4 * 19 / s + 1 = 41.4."""
    p = params.loads(_text("disk", "20", "1.0", "1.38", [("0", "0", "19")]), "ring.toml")
    s = p.robot.beta + p.robot.radius
    ring = math.floor(math.pi / math.asin(float(s) / 38))
    assert ring == 63
    bound = placement.outside_targets_bound(p, s)
    assert float(bound.hi) == pytest.approx(8 * 19 / float(s), rel=1e-12) and ring <= bound.hi


def _greedy_reference(p: params.Params, s: F) -> float:
    """outside_targets_bound in floats with the quadratic greedy: each target inside K is taken out when its disk
    misses every one taken before it."""
    env, half = p.environment, float(s) / 2
    w, h = float(env.width) - 2 * float(env.r_safe), float(env.height) - 2 * float(env.r_safe)
    area, taken = w * h + 2 * (w + h) * half + math.pi * half**2, []
    for t in p.targets:
        rho = float(t.r_safe) - half
        x, y = float(t.center[0]), float(t.center[1])
        lo, hi_x, hi_y = float(env.r_safe) + rho, float(env.width) - float(env.r_safe) - rho, float(env.height) - float(env.r_safe) - rho
        if rho <= 0 or not (lo <= x <= hi_x and lo <= y <= hi_y):
            continue
        if any((x - a) ** 2 + (y - b) ** 2 < (rho + r) ** 2 for a, b, r in taken):
            continue
        taken.append((x, y, rho))
        area -= math.pi * rho**2
    return area / (math.pi * half**2)


@given(st.one_of(st.lists(st.tuples(st.integers(0, 400), st.integers(0, 400), st.integers(1, 40)), min_size=1, max_size=300),
                 # one radius, crowded: many pairs between one and two radii apart, in cells two apart
                 st.integers(5, 20).flatmap(lambda r: st.lists(st.tuples(st.integers(100, 200), st.integers(100, 200), st.just(r)),
                                                               min_size=2, max_size=60))))
def test_the_targets_taken_out_are_those_a_quadratic_greedy_takes(targets: list) -> None:
    """The bound finds overlapping disks through a grid of cells (2000 targets took 15.9 s with the quadratic scan,
    0.1 s with the grid): it takes out the same disks as the quadratic greedy, here recomputed in floats."""
    p = params.loads(_text("rectangle", "400", "1.0", "1.38", [(str(x), str(y), str(r)) for x, y, r in targets]), "t.toml")
    s = p.robot.beta + p.robot.radius
    assert float(placement.outside_targets_bound(p, s).hi) == pytest.approx(_greedy_reference(p, s), rel=1e-9)
