"""The certificate fall-back's last heading on the attraction branch, after the sensor directions and
the grid of 64, is the decision's random-walk heading: a hull vertex whose outward cone falls between
two grid headings then moves when that heading points out of the hull (both paths)."""

from __future__ import annotations

import math

import numpy as np

from encapverify import params as P
from encapverify.checker import check_params
from encapverify.sim import numpy_path as NP
from encapverify.sim.setup import FALLBACK_HEADINGS, TWO_PI, build
from encapverify.verdict import Verdict
from tests.conftest import EXAMPLES

CORRECTED = EXAMPLES / "corrected.toml"
M = 100                                   # hull vertices the narrow corner stands for: exterior angle 2 pi / M
HOME = np.array([60.0, 60.0])


def _design() -> str:
    """``examples/corrected.toml`` with ``beta_r = 1.05`` (the half-plane lemma at T13's margin holds far
    past 63 robots there) in a 120 x 120 room, with its target 6 behind ``HOME`` and 12 robots."""
    text = CORRECTED.read_text()
    for old, new in (("width = 20.0", "width = 120.0"), ("height = 20.0", "height = 120.0"), ("beta = 1.38 ", "beta = 1.05 "),
                     ("center = [10.0, 10.0]", "center = [54.0, 60.0]"), ("count = 10 ", "count = 12 ")):
        assert old in text
        text = text.replace(old, new)
    return text


def _corner(su, gam: float) -> tuple[np.ndarray, ...]:
    """Robot 0 at ``HOME`` with heading ``gam``, a vertex of exterior angle ``2 pi / M`` whose outward
    cone is centred on the world's x axis: the two hull edges leave it at ``+-(pi/2 + pi/M)``, each
    with robots at contact spacing ``r_r^safe`` along it. Robot 0's readings (robot, target,
    target owner, boundary), one row each."""
    rs = su.r_safe_robot
    rays = [np.array([math.cos(a), math.sin(a)]) for a in (math.pi / 2 + math.pi / M, -math.pi / 2 - math.pi / M)]
    others = [HOME + k * rs * ray for ray in rays for k in range(1, 6)]
    others.append(np.array([110.0, 110.0]))       # the twelfth robot, far away
    pos = np.array([HOME, *others])
    gams = np.zeros(su.n)
    gams[0] = gam
    st = NP.new_state(su, pos[None].copy(), gams[None].copy(), np.ones((1, su.n)), np.zeros((1, su.n)))
    sx, sy = NP.sensor_points(su, pos[:1, 0], pos[:1, 1], gams[:1])
    zr = NP.robot_readings(su, st.pos, np.zeros(1, dtype=int), np.zeros(1, dtype=int), sx, sy)
    zg, gdom = NP.target_readings(su, np.ones((1, su.m), dtype=bool), sx, sy)
    ze = NP.boundary_readings(su, sx, sy)
    return zr, zg, gdom, ze


def test_past_the_grid_an_attracted_corner_moves_along_its_random_heading_on_both_paths() -> None:
    """A corner of exterior angle 3.6 degrees (``m = 100``), its outward cone between two headings of the
    fall-back's grid, hearing the target behind it below its threshold: attraction and the grid find no
    certified step, and the random-walk heading at the middle of the cone is certified (at least
    ``d_max / 8``) and taken, by both paths alike. Without that last heading (the grid alone) the robot
    stays; a random heading outside the cone is not certified either."""
    from encapverify.sim.kernel import decide_cert
    from tests.test_certificate import kernel_tables

    prm = P.loads(_design(), "t14.toml")
    su = build(prm)
    K, fp, ip, sens, tpar = kernel_tables(su)
    step = TWO_PI / FALLBACK_HEADINGS
    gam = -0.5 * step                     # the cone's middle (world angle 0) lies half a grid step from two grid headings
    zr, zg, gdom, ze = _corner(su, gam)
    tr = NP.triggers(su, zg, gdom, ze)
    assert not tr.static[0] and tr.Zg[0] > 0 and not np.any(ze)       # the attraction branch, no boundary heard
    middle = (-gam) % TWO_PI / TWO_PI                                  # u whose heading 2 pi u points along the world's x axis
    outside = middle + 4.0 / 360                                       # 4 degrees off: outside the 3.6-degree cone
    for u, moves in ((middle, True), (outside, False)):
        args = (np.array([u]), np.array([0.5]), np.array([0.5]))
        th, d, br = NP.decide(su, zr, zg, gdom, ze, *args)
        kt, kd, kb = decide_cert(fp, ip, sens, tpar, zr[0].copy(), zg[0].copy(), gdom[0].copy(), ze[0].copy(), u, 0.5, 0.5,
                                 su.quad_x, su.quad_w)
        assert (kt, kd, kb) == (th[0], d[0], br[0])
        assert br[0] == 4                                              # attraction, then the fall-back
        if moves:
            assert th[0] == u * TWO_PI and d[0] >= su.d_max / 8
        else:
            assert d[0] == 0.0
    # the grid and the sensor directions alone: nothing certified
    geo = NP.step_certificates(su, zr, zg, ze, NP.clearance_K(su, zr))
    th, d = NP.cert_fallback(su, geo, np.zeros(1, dtype=int), zr, np.array([0.5]))
    assert d[0] == 0.0
    grid = (su.phi[0] + step * np.arange(FALLBACK_HEADINGS)) % TWO_PI
    assert np.all(NP.safe_step(su, geo, np.zeros(grid.size, dtype=int), grid, np.full(grid.size, su.d_max)) == 0.0)
    # and the half-plane premise at T13's margin holds for this design at m = 100
    assert _premise(prm, M) == Verdict.HOLDS


def _premise(prm: P.Params, n: int) -> Verdict:
    """``corrected.deadlock.halfplane_random`` for ``prm`` with ``n`` robots."""
    from dataclasses import replace

    swarm = replace(prm.swarm, count=n)
    res = check_params(replace(prm, swarm=swarm), theory="corrected")
    return next(c.verdict for c in res.corrected if c.id == "corrected.deadlock.halfplane_random")

