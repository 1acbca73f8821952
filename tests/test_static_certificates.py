"""The corrected controller's boundary and target certificates (docs/algorithm.md, "The corrected controller").

Boundary: ``D(c', r_e^safe)`` must lie in the convex hull ``H`` of ``D(c, r_e^safe)`` and the disks
``D(A_k, eta_k)``, ``eta_k`` the shrunk ``L_e^-1(z_e^k)``. Target: ``dist(c', F_g) >= rho_g (1 + 1e-9)``.
Here: the reading lemma in the simulator's geometry, the hull test against brute force, both paths
on the same inputs, wrong variants caught at a corner, and whole runs checked from their traces.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from encapverify import signals
from encapverify.params import loads
from encapverify.sim import numpy_path as NP
from encapverify.sim import simulate
from encapverify.sim.setup import TWO_PI, build

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
REF = (EXAMPLES / "reference.toml").read_text()
RECT = 'shape = "rectangle"                # corner at (0, 0)\nwidth = 20.0\nheight = 20.0'
assert RECT in REF
HEXAGON = REF.replace(RECT, 'shape = "polygon"\nvertices = [[4, 0], [16, 0], [21, 10], [16, 20], [4, 20], [-1, 10]]')
DISK = REF.replace(RECT, 'shape = "disk"\nradius = 11.0').replace("center = [10.0, 10.0]", "center = [0.0, 0.0]")
CORRECTED = '\n[controller]\npreset = "corrected"\n'
ARENAS = {"rectangle": REF, "hexagon": HEXAGON, "disk": DISK}


def setup_of(text: str, extra: str = "") -> object:
    return build(loads(text + CORRECTED + extra, "cert.toml"))


def kernel_tables(su):
    from encapverify.sim import kernel as K

    n = su.n
    st = NP.new_state(su, np.zeros((1, n, 2)), np.zeros((1, n)), np.ones((1, n)), np.zeros((1, n)))
    run = K.Runner(su, st)
    return K, run.fp, run.ip, run.sens, run.tpar


def distance_to_boundary(su, x, y):
    """Exact distance of points inside the arena to its boundary."""
    return NP.boundary_clearance(su, np.asarray(x, dtype=float), np.asarray(y, dtype=float))


def points_near_boundary(su, rng, N):
    """Points of the arena within ``beta_e`` of its boundary, a quarter of them near a vertex."""
    x0, y0, x1, y1 = su.bbox
    out = np.empty((0, 2))
    while out.shape[0] < N:
        P = np.column_stack([rng.uniform(x0, x1, 4 * N), rng.uniform(y0, y1, 4 * N)])
        if su.env_shape == 0:
            vs = su.edges[:, :2]
            k = rng.integers(0, vs.shape[0], N)
            P[:N] = vs[k] + rng.normal(0.0, 0.4, (N, 2))
        h = distance_to_boundary(su, P[:, 0], P[:, 1])
        out = np.concatenate([out, P[(h > 1e-6) & (h < su.env_beta)]])
    return out[:N]


# ------------------------------------------------------------------------------------
# The reading lemma: z_e(a) >= L_e(h) with h the distance of a to the boundary


@pytest.mark.parametrize("arena", list(ARENAS))
@pytest.mark.parametrize("law", ['{ law = "inverse_square" }', '{ law = "linear", strength = 2.0 }',
                                 '{ law = "exponential", strength = 1.0, scale = 0.7 }'], ids=["inverse_square", "linear", "exponential"])
def test_boundary_reading_is_at_least_the_straight_wall(arena: str, law: str) -> None:
    text = ARENAS[arena].replace('beta = 2.0                         # beta_e\nsignal = { law = "inverse_square" }',
                                 f"beta = 2.0\nsignal = {law}")
    su = setup_of(text)
    assert su.boundary_sensor_disks          # 2 beta_e < diam(C) and r_r <= r_e^safe, decided exactly
    rng = np.random.default_rng(5)
    # the exponential law's line source is a quadrature, inverted by bisection: fewer points
    P = points_near_boundary(su, rng, 1000 if "exponential" in law else 4000)
    h = distance_to_boundary(su, P[:, 0], P[:, 1])
    z = NP.boundary_readings(su, P[:, 0], P[:, 1])
    wall = signals.line_source(su.env_law, su.env_beta, h)
    assert np.all(z >= wall * (1 - 1e-12)), float(np.min(z / wall))
    # a straight edge away from corners reads exactly the wall; near a corner the reading is larger
    if arena == "rectangle":
        y = np.linspace(0.05, 1.9, 50)
        zz = NP.boundary_readings(su, np.full(50, 10.0), y)
        assert np.allclose(zz, signals.line_source(su.env_law, su.env_beta, y), rtol=1e-13)
        assert NP.boundary_readings(su, np.array([1.0]), np.array([1.0]))[0] > 1.5 * signals.line_source(su.env_law, su.env_beta, np.array([1.0]))[0]
    # hence eta_k <= the true distance
    eta = NP.boundary_radii(su, z[None, :])[0]
    assert np.all(eta <= h)
    assert np.all(eta >= 0)


def test_eta_inverts_the_wall_and_zero_reads_beta() -> None:
    su = setup_of(REF)
    h = np.array([0.01, 0.3, 1.0, 1.7, 1.999])
    z = signals.line_source(su.env_law, su.env_beta, h)
    eta = NP.boundary_radii(su, np.concatenate([z, [0.0]])[None, :])[0]
    assert np.all(eta[:-1] <= h) and np.allclose(eta[:-1], h, rtol=1e-8)
    assert eta[-1] == su.env_beta * (1 - 1e-9)


# ------------------------------------------------------------------------------------
# The hull test against brute force, both paths alike


def robot_scene(su, rng, R, near=0.6):
    """Robots with boundary clearance in ``[r_e^safe, r_e^safe + near]`` (many near corners), random
    headings; exact Eq. 2 boundary readings at their sensors."""
    P = np.empty((0, 2))
    x0, y0, x1, y1 = su.bbox
    rs = su.env_r_safe
    while P.shape[0] < R:
        Q = np.column_stack([rng.uniform(x0, x1, 8 * R), rng.uniform(y0, y1, 8 * R)])
        if su.env_shape == 0:
            vs = su.edges[:, :2]
            k = rng.integers(0, vs.shape[0], 3 * R)
            Q[:3 * R] = vs[k] + rng.normal(0.0, 1.5, (3 * R, 2))
        h = distance_to_boundary(su, Q[:, 0], Q[:, 1])
        P = np.concatenate([P, Q[(h >= rs) & (h <= rs + near)]])
    P = P[:R]
    gam = rng.uniform(0, TWO_PI, R)
    sx, sy = NP.sensor_points(su, P[:, 0], P[:, 1], gam)
    ze = NP.boundary_readings(su, sx, sy)
    return P, gam, ze


def brute_margin(bx, by, be, px, py, rs, n=20000):
    t = np.linspace(0.0, TWO_PI, n, endpoint=False)
    ux, uy = np.cos(t), np.sin(t)
    h = np.max(bx[:, None] * ux[None, :] + by[:, None] * uy[None, :] + be[:, None], axis=0)
    return float(np.min(h - (px * ux + py * uy + rs)))


def disk_in_hull(bx, by, be, px, py, rs, slack, n_pts=720, n_dir=4000) -> bool:
    """Points of the circle of ``D(c', rs)`` all within the hull, by support functions (``slack`` allowed)."""
    a = np.linspace(0.0, TWO_PI, n_pts, endpoint=False)
    qx, qy = px + rs * np.cos(a), py + rs * np.sin(a)
    t = np.linspace(0.0, TWO_PI, n_dir, endpoint=False)
    ux, uy = np.cos(t), np.sin(t)
    h = np.max(bx[:, None] * ux[None, :] + by[:, None] * uy[None, :] + be[:, None], axis=0)
    return bool(np.all(qx[:, None] * ux[None, :] + qy[:, None] * uy[None, :] <= h[None, :] + slack))


@pytest.mark.parametrize("arena", list(ARENAS))
def test_hull_margin_against_brute_force_on_both_paths(arena: str) -> None:
    su = setup_of(ARENAS[arena])
    K, fp, ip, sens, _ = kernel_tables(su)
    rng = np.random.default_rng(12)
    R = 80
    _, _, ze = robot_scene(su, rng, R)
    bg = NP.boundary_geometry(su, ze)
    ang = rng.uniform(0, TWO_PI, R)
    dist = np.where(np.arange(R) % 2 == 0, rng.uniform(0.0, 0.2, R), rng.uniform(0.3, 1.0, R))
    px, py = dist * np.cos(ang), dist * np.sin(ang)
    got = NP.boundary_margin(su, bg, np.arange(R), px, py)
    M, p = su.p + 1, su.p
    inside = outside = 0
    for q in range(R):
        bx, by, be = np.empty(M), np.empty(M), np.empty(M)
        ux, uy, sup = np.empty(M * p + 4), np.empty(M * p + 4), np.empty(M * p + 4)
        nd = K.boundary_geometry(fp, ip, sens, ze[q].copy(), su.quad_x, su.quad_w, bx, by, be, ux, uy, sup)
        assert np.array_equal(bx, bg.bx[q]) and np.array_equal(by, bg.by[q]) and np.array_equal(be, bg.be[q])
        assert nd == int(np.isfinite(bg.sup[q]).sum())
        assert K.boundary_margin(fp, bx, by, be, ux, uy, sup, nd, px[q], py[q]) == got[q]
        brute = brute_margin(bx, by, be, px[q], py[q], su.env_r_safe)
        # never above a direction's value (all candidates are real directions), never below by more
        # than the samples can miss at a kink: slope (at most max |P_i - c'|) times half a spacing
        slope = float(np.hypot(bx - px[q], by - py[q]).max())
        assert got[q] <= brute + 1e-12
        assert got[q] >= brute - slope * TWO_PI / 20000
        if got[q] >= su.boundary_eps:
            inside += 1
            assert disk_in_hull(bx, by, be, px[q], py[q], su.env_r_safe, 1e-12)
        elif got[q] < -1e-3:
            outside += 1
            assert not disk_in_hull(bx, by, be, px[q], py[q], su.env_r_safe, 0.0)
    assert inside >= 10 and outside >= 5


def test_target_geometry_on_both_paths() -> None:
    su = setup_of(REF.replace("[[targets]]", "[[targets]]\nsignal = { law = \"linear\", strength = 3.0 }", 1))
    K, fp, ip, sens, tpar = kernel_tables(su)
    rng = np.random.default_rng(3)
    R, M, p = 40, su.p + 1, su.p
    zg = np.where(rng.random((R, p)) < 0.3, 0.0, rng.uniform(0.01, 2.0, (R, p)))
    geo = NP.target_geometry(su, zg)
    ang = rng.uniform(0, TWO_PI, R)
    px, py = 0.07 * np.cos(ang), 0.07 * np.sin(ang)
    got = NP.cert_distance(su, geo, np.arange(R), px, py, su.target_cert_tol)
    for q in range(R):
        ox, oy, rad = np.empty(M), np.empty(M), np.empty(M)
        cx, cy = np.empty(M * p), np.empty(M * p)
        n = K.target_geometry(fp, sens, tpar, zg[q].copy(), ox, oy, rad, cx, cy)
        assert np.array_equal(rad, geo.rad[q]) and n == int(geo.cok[q].sum())
        assert K.cert_distance_tol(ox, oy, rad, cx, cy, n, px[q], py[q], su.target_cert_tol) == got[q]
    assert np.all(geo.rad[:, 1:][zg == 0] == 8.0)


# ------------------------------------------------------------------------------------
# Wrong variants are caught at a corner


def boundary_steps(su, bg, P, gam, theta, cap=None):
    """SafeStep under the boundary certificate alone and the end points' boundary clearance."""
    R = theta.size
    certs = NP.StepCertificates(None, None, bg, np.zeros((R, su.p)), np.full((R, su.p), math.inf))
    d = NP.safe_step(su, certs, np.arange(R), theta, np.full(R, su.d_max if cap is None else cap))
    ex = P[:, 0] + d * np.cos(gam + theta)
    ey = P[:, 1] + d * np.sin(gam + theta)
    return d, distance_to_boundary(su, ex, ey)


def test_boundary_wrong_variants_leave_the_clearance_at_a_corner() -> None:
    su = setup_of(REF)
    rng = np.random.default_rng(9)
    R = 4000
    rs = su.env_r_safe
    # robots at a corner of the rectangle, each wall between r_e^safe and r_e^safe + 0.15 away
    P = np.column_stack([rs + rng.uniform(0.0, 0.15, R), rs + rng.uniform(0.0, 0.15, R)])
    gam = rng.uniform(0, TWO_PI, R)
    sx, sy = NP.sensor_points(su, P[:, 0], P[:, 1], gam)
    ze = NP.boundary_readings(su, sx, sy)
    theta = rng.uniform(0, TWO_PI, R)
    bg = NP.boundary_geometry(su, ze)
    d, clr = boundary_steps(su, bg, P, gam, theta)
    assert (d > 0).sum() > R // 5
    assert clr[d > 0].min() >= rs - 1e-9
    # the reading believed half as strong (the wall believed farther): eta_k beyond the true distance
    far = NP.boundary_hull(bg.bx, bg.by, np.concatenate([bg.be[:, :1], NP.boundary_radii(su, 0.5 * ze)], axis=1))
    d1, clr1 = boundary_steps(su, far, P, gam, theta)
    assert clr1[d1 > 0].min() < rs - 1e-3
    # the robot's own disk enlarged by d_max (a clearance not yet earned)
    be2 = bg.be.copy()
    be2[:, 0] = rs + su.d_max
    d2, clr2 = boundary_steps(su, NP.boundary_hull(bg.bx, bg.by, be2), P, gam, theta)
    assert clr2[d2 > 0].min() < rs - 1e-3


def test_target_wrong_variant_enters_the_safe_disk() -> None:
    su = setup_of(REF)
    rng = np.random.default_rng(2)
    R = 3000
    rg = float(su.target_r_safe[0])
    tc = su.target_center[0]
    ang = rng.uniform(0, TWO_PI, R)
    dist = rg + rng.uniform(0.0, 0.1, R)
    P = tc[None, :] + dist[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
    gam = rng.uniform(0, TWO_PI, R)
    sx, sy = NP.sensor_points(su, P[:, 0], P[:, 1], gam)
    zg, _ = NP.target_readings(su, np.ones((R, 1), dtype=bool), sx, sy)
    theta = rng.uniform(0, TWO_PI, R)

    def steps(geo):
        certs = NP.StepCertificates(None, geo, None, np.zeros((R, su.p)), np.full((R, su.p), math.inf))
        d = NP.safe_step(su, certs, np.arange(R), theta, np.full(R, su.d_max))
        e = P + d[:, None] * np.column_stack([np.cos(gam + theta), np.sin(gam + theta)])
        return d, np.hypot(e[:, 0] - tc[0], e[:, 1] - tc[1])

    d, td = steps(NP.target_geometry(su, zg))
    assert (d > 0).sum() > R // 5
    assert td[d > 0].min() >= rg - 1e-9
    # the reading believed half as strong: the target believed farther than it is
    d1, td1 = steps(NP.target_geometry(su, 0.5 * zg))
    assert td1[d1 > 0].min() < rg - 1e-3


# ------------------------------------------------------------------------------------
# Whole runs, checked from their traces

ASYNC = ('update_period = [1]', 'update_period = [1, 2, 3]'), ('start_offset = [0]', 'start_offset = [0, 1, 2]')
TRACE_CASES = [
    ("rectangle", REF.replace("count = 10", "count = 14")),
    ("rectangle_async", REF.replace(*ASYNC[0]).replace(*ASYNC[1])),
    ("hexagon", HEXAGON),
    ("hexagon_async", HEXAGON.replace(*ASYNC[0]).replace(*ASYNC[1])),
    ("disk", DISK),
    ("disk_async", DISK.replace(*ASYNC[0]).replace(*ASYNC[1])),
]


@pytest.mark.parametrize(("name", "text"), TRACE_CASES, ids=[c[0] for c in TRACE_CASES])
def test_traces_keep_every_clearance(name: str, text: str) -> None:
    p = loads(text + CORRECTED, f"{name}.toml")
    su = build(p)
    assert su.covered_by_preset and su.boundary_sensor_disks
    a = simulate(p, episodes=3, steps=300, seed=4, trace=True, kernel="numba")
    b = simulate(p, episodes=3, steps=300, seed=4, trace=True, kernel="numpy")
    assert a.trace is not None and b.trace is not None
    assert np.array_equal(a.trace.positions, b.trace.positions)
    assert np.array_equal(a.trace.headings, b.trace.headings)
    assert [e.to_json() for e in a.episodes] == [e.to_json() for e in b.episodes]
    n, rr, re = su.n, su.r_safe_robot, su.env_r_safe
    tc, rg = su.target_center, su.target_r_safe
    near_wall = near_target = 0
    for q, e in enumerate(a.episodes):
        P = a.trace.positions[q, : e.steps_run + 1]
        assert e.collisions == {"robot": 0, "target": 0, "boundary": 0}
        pair = np.hypot(P[:, :, None, 0] - P[:, None, :, 0], P[:, :, None, 1] - P[:, None, :, 1])
        pair[:, np.arange(n), np.arange(n)] = np.inf
        assert pair.min() >= rr - 1e-9
        bc = distance_to_boundary(su, P[..., 0], P[..., 1])
        assert bc.min() >= re - 1e-9
        near_wall += int((bc < re + 2 * su.d_max).sum())
        for g in range(su.m):
            td = np.hypot(P[..., 0] - tc[g, 0], P[..., 1] - tc[g, 1])
            assert td.min() >= rg[g] - 1e-9
            near_target += int((td < rg[g] + 2 * su.d_max).sum())
    assert near_target > 0
    if "rectangle" in name:
        assert near_wall > 0


# ------------------------------------------------------------------------------------
# Options


def test_options_default_and_preset() -> None:
    paper = build(loads(REF, "a.toml"))
    assert paper.options["boundary_avoidance"] == "eq12" and paper.options["target_avoidance"] == "eq12"
    assert not paper.uses_certificates
    corr = setup_of(REF)
    assert [corr.options[k] for k in ("robot_avoidance", "boundary_avoidance", "target_avoidance")] == [
        "reciprocal", "certificate", "certificate"]
    assert all(corr.certifies(k) for k in ("robot_avoidance", "boundary_avoidance", "target_avoidance"))
    assert corr.covered_by_preset
    for extra in ('boundary_avoidance = "eq12"', 'target_avoidance = "eq12"'):
        assert not setup_of(REF, extra).covered_by_preset, extra
    assert setup_of(REF, 'target_avoidance = "certificate"').covered_by_preset
    alone = build(loads(REF + '\n[controller]\nboundary_avoidance = "certificate"\n', "b.toml"))
    assert alone.uses_certificates and not alone.covered_by_preset


def test_boundary_certificate_with_eq14_runs_on_both_paths() -> None:
    """``boundary_avoidance = "certificate"`` alone: the robot rule stays Eq. 14 (``d <= DistAvoDynObs``)."""
    p = loads(REF + '\n[controller]\nboundary_avoidance = "certificate"\ntarget_avoidance = "certificate"\n', "b.toml")
    a = simulate(p, episodes=2, steps=200, seed=2, trace=True, kernel="numba")
    b = simulate(p, episodes=2, steps=200, seed=2, trace=True, kernel="numpy")
    assert a.trace is not None and b.trace is not None
    assert np.array_equal(a.trace.positions, b.trace.positions)
    su = build(p)
    for q, e in enumerate(a.episodes):
        P = a.trace.positions[q, : e.steps_run + 1]
        assert distance_to_boundary(su, P[..., 0], P[..., 1]).min() >= su.env_r_safe - 1e-9
