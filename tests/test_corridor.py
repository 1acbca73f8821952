"""docs/theory.md R1: a chain of robots at contact across two parallel walls never moves. The
exact decision of premise ``corrected.deadlock.corridor`` (its witness recomputed independently,
its tie, its messages) and the simulator on the chain, both paths, against a chain with slack."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from encapverify import corridor
from encapverify import params as P
from encapverify.checker import check_params
from encapverify.verdict import Verdict
from tests.conftest import EXAMPLES

CID = "corrected.deadlock.corridor"


def chain_text(width: str = "20.0", count: int = 13, beta_g: str = "8.0", gap: float | None = None) -> str:
    """``examples/corrected.toml`` with ``r_r^safe = 1.5`` (so 20 = 2 r_e^safe + 12 r_r^safe), the
    target at (10, 4) and ``count`` robots; with ``gap``, a start on ``y = 17`` whose neighbours are
    ``1.5 (1 + gap)`` apart across an arena ``2 + 12 x 1.5 (1 + gap)`` wide."""
    text = (EXAMPLES / "corrected.toml").read_text()
    for old, new in (("r_safe = 1.3 ", "r_safe = 1.5 "), ("count = 10 ", f"count = {count} "),
                     ("center = [10.0, 10.0]", "center = [10.0, 4.0]"), ("beta = 8.0 ", f"beta = {beta_g} ")):
        assert old in text
        text = text.replace(old, new)
    if gap is not None:
        s = 1.5 * (1 + gap)
        width = repr(2.0 + 12 * s)
        rows = ", ".join(f"[{1.0 + s * j!r}, 17.0, {(37 * j) % 360 + 1}.0]" for j in range(count))
        text = text.replace("[environment]", f"initial = [{rows}]\n\n[environment]")
    return text.replace("width = 20.0", f"width = {width}")


def result(text: str):
    res = check_params(P.loads(text, "chain.toml"))
    return next(c for c in res.corrected if c.id == CID)


def test_an_exact_fit_is_violated_with_a_witness_that_meets_every_invariant() -> None:
    prm = P.loads(chain_text(), "chain.toml")
    env, r = prm.environment, prm.robot
    dec = corridor.decide(env, env.r_safe, r.r_safe, r.radius, prm.swarm.count, prm.targets)
    assert [(name, q) for name, q in dec.pairs] == [("y = 0 and y = 20", 12), ("x = 20 and x = 0", 12)]
    fit = dec.violated
    assert fit is not None and fit.k == 13 and fit.others == ()
    assert fit.chain is not None
    chain = fit.chain
    (t,) = prm.targets
    for x, y in chain:                                   # recomputed here, apart from the decision
        assert min(x, y, 20 - x, 20 - y) >= env.r_safe
        assert (x - t.center[0]) ** 2 + (y - t.center[1]) ** 2 >= (t.beta + r.radius) ** 2
    # on one line along a wall's normal, consecutive robots exactly r_r^safe apart, the ends at r_e^safe
    assert len({x for x, _ in chain}) == 1 or len({y for _, y in chain}) == 1
    gaps = {(b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2 for a, b in zip(chain, chain[1:], strict=False)}
    assert gaps == {r.r_safe ** 2}
    ends = sorted(y for _, y in chain) if len({x for x, _ in chain}) == 1 else sorted(x for x, _ in chain)
    assert ends[0] == env.r_safe and ends[-1] == 20 - env.r_safe

    c = result(chain_text())
    assert c.verdict == Verdict.VIOLATED
    assert "exactly 2 r_e^safe + 12 r_r^safe apart: 13 robots" in c.message
    assert c.repair is not None and "environment.height to 20.75 and environment.width to 20.75" in c.repair
    assert dict(c.values)["k"] == "13"


@pytest.mark.parametrize(("width", "count", "verdict"), [
    ("20.0", 13, Verdict.VIOLATED),          # the exact fit, both axes
    ("20.000001", 13, Verdict.VIOLATED),     # one axis still fits exactly (the height is 20)
    ("20.0", 12, Verdict.HOLDS),             # 13 robots would fit, but there are only 12
])
def test_the_tie(width: str, count: int, verdict: Verdict) -> None:
    assert result(chain_text(width, count)).verdict == verdict


def test_off_the_tie_it_holds_and_names_the_slack() -> None:
    text = chain_text("20.000001").replace("height = 20.0", "height = 20.000001")
    c = result(text)
    assert c.verdict == Verdict.HOLDS and c.repair is None
    assert dict(c.values)["slack y = 0 and y = 20.000001"] == str(Fraction("18.000001") / Fraction("1.5"))
    assert "2 <= k <= n = 13" in c.message
    assert result((EXAMPLES / "corrected.toml").read_text()).verdict == Verdict.HOLDS
    disk = result((EXAMPLES / "corrected-disk.toml").read_text())
    assert disk.verdict == Verdict.HOLDS and "the disk's diameter is not 2 r_e^safe + (k - 1) r_r^safe long" in disk.message
    assert dict(disk.values)["slack a diameter of the disk"] == str(Fraction(20) / Fraction("1.3"))


@pytest.mark.parametrize(("center", "verdict"), [("[10.0, 10.0]", Verdict.UNKNOWN), ("[18.0, 10.0]", Verdict.VIOLATED)])
def test_a_hexagon_with_a_fitting_pair_of_walls(center: str, verdict: Verdict) -> None:
    """The hexagon's horizontal edges are 20 apart; its slanted pairs are irrational distances
    apart. With the target at the centre every chain across the horizontal edges hears it (beta_g = 8
    reaches every x in [4, 16] at y = 10): unknown. Moved to (18, 10), a chain at x = 8 is out of its
    hearing and keeps r_e^safe from the slanted edges."""
    text = (EXAMPLES / "corrected-hexagon.toml").read_text()
    for old, new in (("r_safe = 1.3 ", "r_safe = 1.5 "), ("count = 10 ", "count = 13 "),
                     ("center = [10.0, 10.0]", f"center = {center}")):
        assert old in text
        text = text.replace(old, new)
    prm = P.loads(text, "hex.toml")
    env, r = prm.environment, prm.robot
    dec = corridor.decide(env, env.r_safe, r.r_safe, r.radius, 13, prm.targets)
    assert [q for _, q in dec.pairs] == [12, None, None]
    c = result(text)
    assert c.verdict == verdict
    if verdict == Verdict.VIOLATED:
        assert dec.violated is not None and dec.violated.chain is not None
        assert {x for x, _ in dec.violated.chain} == {8} and "edges 1 and 4" in c.message
        assert c.repair is not None and c.repair.startswith("move a wall")
    else:
        assert "no state with it was placed" in c.message


def test_a_fit_whose_chain_cannot_be_placed_is_unknown() -> None:
    """With beta_g = 30 every point of the arena hears the target, so no chain is out of its hearing."""
    c = result(chain_text(beta_g="30.0"))
    assert c.verdict == Verdict.UNKNOWN
    assert "out of every target's hearing" in c.message and c.repair is not None


def _first_motion(text: str, kernel: str, steps: int) -> tuple[int | None, float, int]:
    from encapverify.sim import simulate

    res = simulate(P.loads(text, "chain.toml"), 1, steps, seed=1, trace=True, kernel=kernel)
    assert res.trace is not None
    pos = res.trace.positions[0]
    moved = (np.abs(np.diff(pos, axis=0)).sum(axis=-1) > 0).any(axis=1)
    ep = res.episodes[0]
    assert ep.collision_total == 0
    return (int(np.argmax(moved)) + 1 if moved.any() else None), ep.path_length, ep.deadlock_steps


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
def test_the_simulator_chain_at_contact_never_moves_and_one_with_slack_moves_at_once(kernel: str) -> None:
    """The exact fit: no robot of the 13 moves in 120 steps, every step a deadlock step; with a gap
    of 1e-2 (the deliberately slack chain) robots move at the first step."""
    first, length, still = _first_motion(chain_text(gap=0.0), kernel, 120)
    assert first is None and length == 0.0 and still == 120
    first, length, still = _first_motion(chain_text(gap=1e-2), kernel, 20)
    assert first == 1 and length > 0 and still == 0


def test_the_corridor_example_is_this_design_and_the_cli_names_the_premise() -> None:
    """examples/corridor.toml is the exact fit above (the same parameters as ``chain_text()``);
    ``check`` holds under the paper's premises (exit 0) and ``--theory corrected`` exits 1 naming
    corrected.deadlock.corridor and its repair."""
    import io
    import json

    from encapverify.cli import main

    path = EXAMPLES / "corridor.toml"
    ours, theirs = P.load(path), P.loads(chain_text(), "chain.toml")
    assert (ours.robot, ours.environment, ours.targets, ours.swarm) == (theirs.robot, theirs.environment, theirs.targets, theirs.swarm)
    out = io.StringIO()
    assert main(["check", str(path)], out, io.StringIO()) == 0
    out = io.StringIO()
    assert main(["check", "--theory", "corrected", str(path), "--format", "json"], out, io.StringIO()) == 1
    (f,) = json.loads(out.getvalue())["files"]
    assert f["verdicts"] == {"paper": "holds", "corrected": "violated"}
    bad = [c for c in f["corrected"] if c["verdict"] == "violated"]
    # its 13 robots also fail R5's ring premise (room for 10.47 on the outer circle)
    assert [c["id"] for c in bad] == [CID, "corrected.liveness.ring.t1"] and "environment.width to 20.75" in bad[0]["repair"]


def disk_text(radius: str = "10.0", center: str = "[0.0, -6.0]", gap: float | None = None) -> str:
    """``examples/corrected-disk.toml`` with ``r_r^safe = 1.5``, 13 robots and the target at
    ``center`` with ``beta_g = 4``: a radius of 10 makes the diameter 2 r_e^safe + 12 r_r^safe long;
    with ``gap``, a start on the x axis with neighbours ``1.5 (1 + gap)`` apart and a radius
    ``1 + 6 x 1.5 (1 + gap)``."""
    text = (EXAMPLES / "corrected-disk.toml").read_text()
    for old, new in (("r_safe = 1.3 ", "r_safe = 1.5 "), ("count = 10 ", "count = 13 "), ("radius = 11.0", f"radius = {radius}"),
                     ("center = [0.0, 0.0]", f"center = {center}"), ("beta = 8.0 ", "beta = 4.0 ")):
        assert old in text, old
        text = text.replace(old, new)
    if gap is not None:
        s = 1.5 * (1 + gap)
        text = text.replace(f"radius = {radius}", f"radius = {1.0 + 6 * s!r}")
        rows = ", ".join(f"[{s * (j - 6)!r}, 0.0, {(37 * j) % 360 + 1}.0]" for j in range(13))
        text = text.replace("[environment]", f"initial = [{rows}]\n\n[environment]")
    return text


def test_a_disk_whose_diameter_fits_a_chain_is_violated_with_the_chain_on_a_diameter() -> None:
    """2 R = 2 r_e^safe + 12 r_r^safe: the chain of 13 lies on a diameter (recomputed here: on a line
    through the centre, consecutive robots exactly r_r^safe apart, both ends exactly r_e^safe from the
    circle, none within beta_g + r_r of the target), the verdict is violated naming dead.diameter,
    and the repair adds a quarter spacing to the radius. With the target at the centre every diameter
    hears it: unknown. A radius 1e-6 longer holds."""
    prm = P.loads(disk_text(), "disk.toml")
    env, r = prm.environment, prm.robot
    assert env.radius is not None
    dec = corridor.decide(env, env.r_safe, r.r_safe, r.radius, 13, prm.targets)
    fit = dec.violated
    assert dec.pairs == (("a diameter of the disk", Fraction(12)),) and fit is not None and fit.chain is not None
    chain, (t,) = fit.chain, prm.targets
    assert all(x * chain[-1][1] == y * chain[-1][0] for x, y in chain)           # collinear with the centre
    assert {(b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2 for a, b in zip(chain, chain[1:], strict=False)} == {r.r_safe ** 2}
    assert {x * x + y * y for x, y in (chain[0], chain[-1])} == {(env.radius - env.r_safe) ** 2}
    assert all((x - t.center[0]) ** 2 + (y - t.center[1]) ** 2 >= (t.beta + r.radius) ** 2 for x, y in chain)
    c = result(disk_text())
    assert c.verdict == Verdict.VIOLATED and "dead.diameter" in c.message and "have no step at all" in c.message
    assert c.repair is not None and c.repair.startswith("set environment.radius to 10.375")
    centred = result(disk_text(center="[0.0, 0.0]"))
    assert centred.verdict == Verdict.UNKNOWN and "along a diameter of the disk" in centred.message
    assert result(disk_text(radius="10.000001")).verdict == Verdict.HOLDS


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
def test_the_simulator_chain_on_a_diameter_never_moves_and_one_with_slack_moves(kernel: str) -> None:
    """The exact fit on the disk: no robot of the 13 moves in 120 steps; with a gap of 1e-2 robots
    move at the first step."""
    first, length, still = _first_motion(disk_text(gap=0.0), kernel, 120)
    assert first is None and length == 0.0 and still == 120
    first, length, still = _first_motion(disk_text(gap=1e-2), kernel, 20)
    assert first == 1 and length > 0 and still == 0


def diagonal_text(gap: float | None = None) -> str:
    """``examples/corrected.toml`` at 11.36 x 14.48 with 13 robots and the target at (8.5, 3.5),
    ``beta_g = 3.5``: the arena inset by r_e^safe has corners (1, 1) and (10.36, 13.48), exactly
    12 r_r^safe apart (9.36, 12.48 = 12 x (0.78, 1.04)); with ``gap``, a start on that diagonal
    with neighbours ``1.3 (1 + gap)`` apart in an arena stretched to match."""
    f = 1.0 if gap is None else 1 + gap
    text = (EXAMPLES / "corrected.toml").read_text()
    for old, new in (("width = 20.0", f"width = {2 + 9.36 * f!r}"), ("height = 20.0", f"height = {2 + 12.48 * f!r}"),
                     ("count = 10 ", "count = 13 "), ("center = [10.0, 10.0]", "center = [8.5, 3.5]"),
                     ("beta = 8.0 ", "beta = 3.5 ")):
        assert old in text, old
        text = text.replace(old, new)
    if gap is not None:
        rows = ", ".join(f"[{1 + 0.78 * f * j!r}, {1 + 1.04 * f * j!r}, {(37 * j) % 360 + 1}.0]" for j in range(13))
        text = text.replace("[environment]", f"initial = [{rows}]\n\n[environment]")
    return text


def test_a_chain_between_two_corners_is_violated_with_the_chain_recomputed() -> None:
    """Two corners of the inset arena exactly 12 r_r^safe apart: violated naming dead.corner, the
    chain from one corner to the other (recomputed: consecutive robots exactly r_r^safe apart, each
    end exactly r_e^safe from two walls, none within beta_g + r_r of the target), and the repair,
    decided again, clears it. The parallel walls alone would hold (slacks 7.2 and 9.6)."""
    prm = P.loads(diagonal_text(), "diag.toml")
    env, r = prm.environment, prm.robot
    dec = corridor.decide(env, env.r_safe, r.r_safe, r.radius, 13, prm.targets)
    assert [q for _, q in dec.pairs] == [Fraction(48, 5), Fraction(36, 5)]   # y walls 14.48 apart, x walls 11.36
    fit = dec.violated
    assert fit is not None and fit.chain is not None and fit.walls == "corners (1, 1) and (10.36, 13.48)" and fit.k == 13
    chain, (t,) = fit.chain, prm.targets
    assert {(b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2 for a, b in zip(chain, chain[1:], strict=False)} == {r.r_safe ** 2}
    assert chain[0] == (1, 1) and chain[-1] == (env.width - 1, env.height - 1)
    assert all((x - t.center[0]) ** 2 + (y - t.center[1]) ** 2 >= (t.beta + r.radius) ** 2 for x, y in chain)
    c = result(diagonal_text())
    assert c.verdict == Verdict.VIOLATED and "dead.corner" in c.message
    assert c.repair is not None and c.repair.startswith("set environment.height to 15.13 and environment.width to 12.01")
    fixed = diagonal_text().replace("width = 11.36", "width = 12.01").replace("height = 14.48", "height = 15.13")
    assert result(fixed).verdict == Verdict.HOLDS


def test_a_repair_that_names_one_pair_of_walls_clears_every_fit() -> None:
    """The corridor design 18.5 high with the target at (10, 9.25): 12 robots fit across the y walls
    and 13 across the x walls. The repair names both sides, and applied it holds."""
    text = chain_text().replace("height = 20.0", "height = 18.5").replace("center = [10.0, 4.0]", "center = [10.0, 9.25]")
    c = result(text)
    assert c.verdict == Verdict.VIOLATED and c.repair is not None
    assert c.repair.startswith("set environment.height to 19.25 and environment.width to 20.75")
    assert result(text.replace("height = 18.5", "height = 19.25").replace("width = 20.0", "width = 20.75")).verdict == Verdict.HOLDS


def test_corners_of_a_hexagon_are_decided_and_a_clockwise_one_is_not() -> None:
    """The hexagon's inset corners are irrational points: their distances are decided to 60 digits,
    none near an integer number of spacings, and named in the message (one recomputed here); the
    same vertices listed clockwise are not decided (model.geometry rejects them)."""
    import math

    hexagon = (EXAMPLES / "corrected-hexagon.toml").read_text()
    c = result(hexagon)
    # the inset hexagon's six corners, all 15 pairs; its left and right corners lie on y = 10, at
    # x = -2 + 1 / sin(h) and 22 - 1 / sin(h), h = atan(10 / 6) half the angle at (-2, 10) and (22, 10)
    assert c.verdict == Verdict.HOLDS and c.message.count("of the inset arena: distance") == 15
    inset = 1 / math.sin(math.atan2(10, 6))
    width = (24 - 2 * inset) / 1.3
    assert f"corners ({22 - inset:.6g}, 10) and ({-2 + inset:.6g}, 10) of the inset arena: distance / r_r^safe = {width:.9g}" in c.message
    prm = P.loads(hexagon, "hex.toml")
    cw = list(reversed(prm.environment.vertices))
    flipped = hexagon.split("vertices = ")[0] + "vertices = [" + ", ".join(f"[{x}, {y}]" for x, y in
                                                                        ((float(a), float(b)) for a, b in cw)) + "]\n" + \
        hexagon.split("vertices = ")[1].split("\n", 1)[1]
    bad = result(flipped)
    assert bad.verdict == Verdict.UNKNOWN and "convex counter-clockwise" in bad.message


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
def test_the_simulator_chain_between_corners_never_moves_and_one_with_slack_moves(kernel: str) -> None:
    """The corner-to-corner chain at contact (headings off the fall-back's lattice): no robot moves
    in 120 steps. Its float clearances fall about 1e-15 below r_r^safe, within the collision
    tolerance: the trace never goes below r_r^safe (1 - 1e-12) and no collision is counted. With a
    gap of 1e-2 robots move at the first step."""
    from encapverify.sim import simulate

    for gap, steps in ((0.0, 120), (1e-2, 20)):
        prm = P.loads(diagonal_text(gap), "diag.toml")
        res = simulate(prm, 1, steps, seed=1, trace=True, kernel=kernel)
        assert res.trace is not None
        pos = res.trace.positions[0]
        moved = (np.abs(np.diff(pos, axis=0)).sum(axis=-1) > 0).any(axis=1)
        d = np.sqrt(((pos[:, :, None] - pos[:, None]) ** 2).sum(-1)) + np.eye(13) * 1e9
        assert d.min() >= float(prm.robot.r_safe) * (1 - 1e-12)
        assert res.episodes[0].collision_total == 0
        if gap == 0.0:
            assert not moved.any() and res.episodes[0].deadlock_steps == steps
        else:
            assert moved[0]


def polygon_text(vertices: list[tuple[float, float]], center: str = "[8.5, 3.5]", extra: tuple[tuple[str, str], ...] = ()) -> str:
    """``diagonal_text()``'s design (13 robots, ``beta_g = 3.5``) in a polygon arena."""
    text = diagonal_text()
    start = text.index('shape = "rectangle"')
    end = text.index("height = ", start)
    end = text.index("\n", end)
    text = text[:start] + 'shape = "polygon"\nvertices = [' + ", ".join(f"[{x!r}, {y!r}]" for x, y in vertices) + "]" + text[end:]
    for old, new in (("center = [8.5, 3.5]", f"center = {center}"), *extra):
        assert old in text, old
        text = text.replace(old, new)
    return text


def test_an_inset_corner_made_by_a_vanishing_edge_is_a_corner() -> None:
    """A short edge at (11.36, 14.08)-(11.06, 14.48) vanishes under the inset by r_e^safe: the inset
    arena's corner (10.36, 13.48) is where the offsets of x = 11.36 and y = 14.48 meet, not the
    offset of any one vertex. The chain from (1, 1) to it is 12 r_r^safe long: violated. A corner
    that the same cut takes away (the cut moved inward, so (10.36, 13.48) is only 0.8 from y =
    14.28) gives no fit at all."""
    c = result(polygon_text([(0.0, 0.0), (8.36, 0.0), (11.36, 4.0), (11.36, 14.08), (11.06, 14.48), (0.0, 14.48)]))
    assert c.verdict == Verdict.VIOLATED and "corners (1, 1) and (10.36, 13.48)" in c.message and "dead.corner" in c.message
    cut = result(polygon_text([(0.0, 0.0), (11.36, 0.0), (11.36, 13.98), (10.96, 14.28), (0.0, 14.28)]))
    assert cut.verdict == Verdict.HOLDS


def test_a_chain_outside_the_cone_of_the_normals_is_no_fit_and_moves() -> None:
    """A trapezoid whose top corners are obtuse: two of its inset corners are a whole number of
    spacings apart, but the chain between them leaves the cone of the inward normals at an end
    (dead.corner needs it inside), where the corner robot keeps a certified step: no fit, and the
    premise holds."""
    prm = P.loads(polygon_text([(0.0, 0.0), (22.9, 0.0), (16.9, 8.0), (6.0, 8.0)], "[4.0, 2.0]"), "trap.toml")
    env, r = prm.environment, prm.robot
    named, fits, undecided = corridor._corner_chains(env, env.r_safe, r.r_safe, r.radius, 13, prm.targets)
    tie = [name for name, q in named if abs(q - round(q)) < 1e-12 and 1 <= round(q) <= 12]
    assert tie and fits == [] and undecided == ""   # a pair is a whole number of spacings apart, yet no fit
    assert result(polygon_text([(0.0, 0.0), (22.9, 0.0), (16.9, 8.0), (6.0, 8.0)], "[4.0, 2.0]")).verdict == Verdict.HOLDS


def test_a_near_tie_far_from_the_origin_is_unknown() -> None:
    """A polygon with irrational edge lengths whose inset corners are 6 spacings apart, translated
    by about 1e12: the decision works at a precision scaled to the coordinates, so the tie is still
    seen (unknown), as it is at the origin."""
    base = [(0.0, 3.0), (0.0, 0.0), (4.75, 0.0), (9.75, 5.0), (9.75, 12.0), (9.0, 12.0)]
    for shift in (0.0, 999999999987.0):
        text = polygon_text([(x + shift, y + shift) for x, y in base], f"[{8.0 + shift!r}, {10.0 + shift!r}]",
                            (("beta = 3.5 ", "beta = 1.0 "), ("r_safe = 1.3 ", "r_safe = 1.375 "), ("count = 13 ", "count = 7 ")))
        c = result(text)
        assert c.verdict == Verdict.UNKNOWN and "within a relative 1e-50 of 6 spacings" in c.message, shift


def test_a_large_polygon_is_decided_quickly_and_a_vanishing_edge_in_one_is_not_decided() -> None:
    """A 100-gon on a circle: no edge vanishes under the inset, so its 100 corners are the offset
    vertices and the premise holds, naming the three pairs nearest a tie. With one more vertex
    1e-4 radians from the first, that tiny edge vanishes, and with 101 > GENERAL_EDGES edges the
    corners are not computed: unknown, saying why."""
    import math
    import time

    def ring(extra: bool) -> list[tuple[float, float]]:
        angles = [2 * math.pi * k / 100 for k in range(100)]
        if extra:
            angles.insert(1, 1e-4)
        return [(round(10 + 9.5 * math.cos(a), 9), round(10 + 9.5 * math.sin(a), 9)) for a in angles]

    start = time.perf_counter()
    c = result(polygon_text(ring(False), "[10.0, 10.0]"))
    assert c.verdict == Verdict.HOLDS and "these 3 pairs of corners are the nearest to a whole number of spacings" in c.message
    bad = result(polygon_text(ring(True), "[10.0, 10.0]"))
    assert bad.verdict == Verdict.UNKNOWN and f"101 > {corridor.GENERAL_EDGES} edges" in bad.message
    # not a claim that a chain fits: the corners were not looked at
    assert bad.message.startswith("not decided: ") and "fits exactly" not in bad.message
    assert bad.repair is not None and f"at most {corridor.GENERAL_EDGES} edges" in bad.repair
    assert time.perf_counter() - start < 20
