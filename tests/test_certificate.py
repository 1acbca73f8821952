"""The corrected controller: the robot certificates replacing Eqs. 13-14 (docs/algorithm.md, "The corrected controller").

``F`` is the set of points outside ``D(c, r_r^safe)`` and every ``D(A_k, delta_k)`` (Assumption 3).
The corrected preset's reciprocal certificate passes a step ``s`` when ``s = 0`` or
``dist(c + 2 s, F) >= sqrt((r_r^safe)^2 + 4 |s|^2) (1 + 1e-9)``; the worst-case certificate
(``robot_avoidance = "certificate"``) when ``dist(c + s, F) >= rho (1 + 1e-9)``, ``rho = r_r^safe + d_max``.
Here: the distance against independent brute force, wrong variants caught, whole runs checked
from their traces, both paths compared decision by decision, and the preset and ``--controller`` logic.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from encapverify import signals
from encapverify.cli import build_parser, main
from encapverify.commands._args import CONTROLLER_WARNING
from encapverify.params import loads, with_controller_preset
from encapverify.sim import numpy_path as NP
from encapverify.sim import simulate
from encapverify.sim.setup import TWO_PI, build
from tests.conftest import reciprocal_excess

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
REF = (EXAMPLES / "reference.toml").read_text()
ASYM = (EXAMPLES / "asymmetric.toml").read_text()
CORRECTED = '\n[controller]\npreset = "corrected"\n'
WORST = 'preset = "corrected"\nrobot_avoidance = "certificate"'
"""The corrected preset with the worst-case robot certificate in place of the reciprocal one."""
SIXTEEN = REF.replace("sensors = 8", "sensors = 16")
THREE = REF.replace("sensors = 8", "sensors = 3")

CROWDED = """
name = "crowded"

[robot]
radius = 0.2
sensors = 8
d_max = 0.05
r_safe = 0.55
beta = 0.9
signal = { law = "inverse_square", strength = 1.0 }

[swarm]
count = 10

[environment]
shape = "rectangle"
width = 6.0
height = 6.0
r_safe = 0.4
beta = 0.8
signal = { law = "inverse_square" }

[target_defaults]
radius = 0.3
r_safe = 0.8
r_encap = 1.0
beta = 4.0
required = 7
signal = { law = "inverse_square" }

[[targets]]
name = "t1"
center = [3.0, 3.0]

[simulation]
steps = 300
episodes = 3
seed = 1
update_period = [1]
start_offset = [0]
"""
"""A crowded 6 x 6 arena: 10 robots, 7 of them wanted in a ring of circumference about 6."""


def setup_of(text: str, controller: str = 'preset = "corrected"'):
    return build(loads(text + "\n[controller]\n" + controller + "\n", "cert.toml"))


def kernel_tables(su):
    from encapverify.sim import kernel as K

    n = su.n
    st = NP.new_state(su, np.zeros((1, n, 2)), np.zeros((1, n)), np.ones((1, n)), np.zeros((1, n)))
    run = K.Runner(su, st)
    return K, run.fp, run.ip, run.sens, run.tpar


def in_F(ox, oy, rad, qx, qy, skip=()):
    """Whether points lie outside every open disk (the set F), by direct comparison."""
    ok = np.ones(np.shape(qx), dtype=bool)
    for m in range(ox.size):
        if m in skip:
            continue
        ok &= np.hypot(qx - ox[m], qy - oy[m]) >= rad[m]
    return ok


def brute_distance(ox, oy, rad, px, py, n=20000):
    """``dist(P, F)`` from dense samples of every circle that lie in F (an upper bound of the truth,
    within a sample spacing of it when the nearest point is not isolated)."""
    if not np.any(np.hypot(px - ox, py - oy) < rad):
        return 0.0
    t = np.linspace(0.0, TWO_PI, n, endpoint=False)
    best = math.inf
    for i in range(ox.size):
        qx = ox[i] + rad[i] * np.cos(t)
        qy = oy[i] + rad[i] * np.sin(t)
        ok = in_F(ox, oy, rad, qx, qy, skip=(i,))
        if ok.any():
            best = min(best, float(np.hypot(qx[ok] - px, qy[ok] - py).min()))
    return best


def no_F_point_within(ox, oy, rad, px, py, radius, rings=120, spokes=720) -> bool:
    """Dense polar samples of the open disk ``B(P, radius)`` all lie in the union ``U``."""
    rr = np.linspace(0.0, radius, rings)[:, None]
    a = np.linspace(0.0, TWO_PI, spokes, endpoint=False)[None, :]
    qx = px + rr * np.cos(a)
    qy = py + rr * np.sin(a)
    return not in_F(ox, oy, rad, qx, qy).any()


def random_readings(su, rng, R):
    """Robot readings: silent sensors, and sums of Eq. 2 terms of robots 0.3 to 2 from a sensor."""
    zr = np.where(rng.random((R, su.p)) < 0.35, 0.0, signals.B(su.robot_law, su.beta_r, rng.uniform(0.3, 2.0, (R, su.p))))
    return zr


@pytest.mark.parametrize("text", [REF, ASYM, SIXTEEN], ids=["reference", "asymmetric", "sixteen"])
def test_distance_to_F_against_brute_force_on_both_paths(text: str) -> None:
    su = setup_of(text)
    K, fp, ip, sens, _ = kernel_tables(su)
    rng = np.random.default_rng(21)
    R = 40
    zr = random_readings(su, rng, R)
    geo = NP.cert_geometry(su, zr)
    ang = rng.uniform(0, TWO_PI, R)
    rad_p = np.where(np.arange(R) % 5 == 0, rng.uniform(1.5, 3.0, R), rng.uniform(0.0, 0.6, R))
    px, py = rad_p * np.cos(ang), rad_p * np.sin(ang)
    got = NP.cert_distance(su, geo, np.arange(R), px, py)
    M = su.p + 1
    seen_zero = seen_positive = 0
    for q in range(R):
        ox, oy, rad = geo.ox[q], geo.oy[q], geo.rad[q]
        # the compiled path computes the same number
        kx, ky, kr = np.empty(M), np.empty(M), np.empty(M)
        cx, cy = np.empty(M * su.p), np.empty(M * su.p)
        n = K.cert_geometry(fp, ip, sens, zr[q], kx, ky, kr, cx, cy)
        assert np.array_equal(kr, rad) and np.array_equal(kx, ox)
        assert n == int(geo.cok[q].sum())
        assert K.cert_distance(fp, kx, ky, kr, cx, cy, n, px[q], py[q]) == got[q]
        brute = brute_distance(ox, oy, rad, px[q], py[q])
        if brute == 0.0:
            assert got[q] == 0.0
            seen_zero += 1
            continue
        seen_positive += 1
        # never more than a point of F that exists (the safe direction), never much less
        assert got[q] <= brute + 1e-9
        assert got[q] >= brute - 2.5 * TWO_PI * rad.max() / 20000
        # and no point of F lies closer than the distance returned
        assert no_F_point_within(ox, oy, rad, px[q], py[q], got[q] * (1 - 1e-6))
    assert seen_zero >= 2 and seen_positive >= 20


def test_a_centred_point_and_tangent_circles() -> None:
    """Degenerate inputs: ``c'`` at a disk's centre, and internally tangent circles."""
    su = setup_of(REF)
    rs = su.r_safe_robot
    # all sensors silent: the union is D(c, r_s) and eight disks of radius beta_r
    geo = NP.cert_geometry(su, np.zeros((1, su.p)))
    d0 = NP.cert_distance(su, geo, np.zeros(1, dtype=int), np.zeros(1), np.zeros(1))[0]
    brute = brute_distance(geo.ox[0], geo.oy[0], geo.rad[0], 0.0, 0.0)
    assert brute - 2.5 * TWO_PI * su.beta_r / 20000 <= d0 <= brute + 1e-9
    assert no_F_point_within(geo.ox[0], geo.oy[0], geo.rad[0], 0.0, 0.0, d0 * (1 - 1e-6))
    # a sensor disk internally tangent to D(c, r_s): its tangent point is a point of F
    ox = np.array([[0.0, 0.5]])
    oy = np.array([[0.0, 0.0]])
    rad = np.array([[rs, rs + 0.5]])
    g2 = NP.cert_corners(su, ox, oy, rad)
    d = NP.cert_distance(su, g2, np.zeros(1, dtype=int), np.array([0.1]), np.array([0.0]))[0]
    assert d == pytest.approx(rs + 0.1, abs=1e-9)


# ------------------------------------------------------------------------------------
# Wrong variants are caught


def scene(su, rng, R, others=3, spread=0.25):
    """Robot 0 at the origin, heading 0; ``others`` robots at ``r_r^safe .. r_r^safe + spread`` from
    it (the induction invariant); exact Eq. 2 readings."""
    rs = su.r_safe_robot
    ang = rng.uniform(0, TWO_PI, (R, others))
    dist = rs + rng.uniform(0.0, spread, (R, others))
    qx, qy = dist * np.cos(ang), dist * np.sin(ang)
    ax, ay = su.r * su.cos_phi, su.r * su.sin_phi
    zr = np.zeros((R, su.p))
    for j in range(others):
        d = np.hypot(ax[None, :] - qx[:, j, None], ay[None, :] - qy[:, j, None])
        zr = zr + signals.B(su.robot_law, su.beta_r, d)
    return zr, qx, qy


def worst_margin(su, geo, qx, qy, theta, d_max=None):
    """SafeStep at ``theta`` and, for the steps taken, the end point's distance to the nearest real
    robot minus ``rho`` (``inf`` for a zero step)."""
    R = theta.size
    dm = su.d_max if d_max is None else d_max
    d = NP.safe_step(su, geo, np.arange(R), theta, np.full(R, dm))
    ex, ey = d * np.cos(theta), d * np.sin(theta)
    near = np.hypot(ex[:, None] - qx, ey[:, None] - qy).min(axis=1)
    return d, np.where(d > 0, near - (su.r_safe_robot + su.d_max), np.inf), near


def test_wrong_variants_certify_steps_into_a_neighbour() -> None:
    su = setup_of(REF, WORST)
    rng = np.random.default_rng(8)
    R = 3000
    zr, qx, qy = scene(su, rng, R)
    theta = rng.uniform(0, TWO_PI, R)
    rs, dm = su.r_safe_robot, su.d_max

    # the certificate: every step taken ends at least rho from every real robot
    geo = NP.cert_geometry(su, zr)
    d, margin, _ = worst_margin(su, geo, qx, qy, theta)
    assert (d > 0).sum() > R // 10
    assert margin.min() >= -1e-9

    # rho = r_r^safe (the other robot's own move forgotten): steps end within rho of a robot, and
    # that robot stepping d_max towards the mover breaks r_r^safe
    wrong = dataclasses.replace(su, d_max=0.0)
    d1, m1, near1 = worst_margin(wrong, geo, qx, qy, theta, d_max=dm)
    m1 = np.where(d1 > 0, near1 - (rs + dm), np.inf)
    assert m1.min() < -1e-3
    assert (near1[d1 > 0] - dm).min() < rs

    # a silent sensor over-trusted (no robot within 2 beta_r instead of beta_r)
    zr2, qx2, qy2 = scene(su, rng, R, others=1, spread=0.6)
    geo2 = NP.cert_geometry(su, zr2)
    rad2 = geo2.rad.copy()
    rad2[:, 1:] = np.where(zr2 > 0, rad2[:, 1:], 2.0 * su.beta_r)
    trusting = NP.cert_corners(su, geo2.ox, geo2.oy, rad2)
    _, m2, _ = worst_margin(su, trusting, qx2, qy2, theta)
    assert m2.min() < -1e-3
    _, m2ok, _ = worst_margin(su, geo2, qx2, qy2, theta)
    assert m2ok.min() >= -1e-9


def test_dropping_a_disk_only_shrinks_the_distance() -> None:
    """Less knowledge is safe: without ``D(c, r_r^safe)`` (or any disk) ``dist(c', F)`` can only fall."""
    su = setup_of(REF)
    rng = np.random.default_rng(4)
    R = 400
    zr, _, _ = scene(su, rng, R)
    geo = NP.cert_geometry(su, zr)
    ang = rng.uniform(0, TWO_PI, R)
    px, py = 0.07 * np.cos(ang), 0.07 * np.sin(ang)
    full = NP.cert_distance(su, geo, np.arange(R), px, py)
    for drop in (0, 3):
        rad = geo.rad.copy()
        rad[:, drop] = 0.0
        less = NP.cert_distance(su, NP.cert_corners(su, geo.ox, geo.oy, rad), np.arange(R), px, py)
        assert np.all(less <= full + 1e-12)
        assert np.any(less < full - 1e-3)


def test_reciprocal_certificate_against_brute_force_and_its_wrong_variant() -> None:
    """Every step the reciprocal certificate passes leaves no point of ``F`` (dense samples) in
    ``D(c + 2 s, sqrt((r_r^safe)^2 + 4 |s|^2))``, so every real robot ``x`` gets ``s . (x - c) <=
    (|x - c|^2 - (r_r^safe)^2) / 4``; the wrong variant of ``cert.reciprocal`` (half the slack each,
    ``D(c + s, sqrt((r_r^safe)^2 + |s|^2))``) passes steps that break it, and two robots each taking
    such a step towards the other end closer than ``r_r^safe``."""
    su = setup_of(REF)
    assert su.reciprocal
    rng = np.random.default_rng(12)
    R = 3000
    zr, qx, qy = scene(su, rng, R, others=3, spread=0.3)
    theta = rng.uniform(0, TWO_PI, R)
    rs, rows = su.r_safe_robot, np.arange(R)
    geo = NP.cert_geometry(su, zr)
    d = NP.safe_step(su, geo, rows, theta, np.full(R, su.d_max))
    sx, sy = d * np.cos(theta), d * np.sin(theta)
    used = reciprocal_excess(sx[:, None], sy[:, None], qx, qy, rs)
    assert (d > 0).sum() > R // 4 and np.any((d > 0) & (d < su.d_max))
    assert used[d > 0].max() <= 1e-12
    for q in np.flatnonzero(d > 0)[:40]:
        radius = math.sqrt(rs * rs + 4 * d[q] * d[q]) * (1 - 1e-6)
        assert no_F_point_within(geo.ox[q], geo.oy[q], geo.rad[q], 2 * sx[q], 2 * sy[q], radius)
    # each step length was the largest level passing: the next level up fails
    up = np.minimum(d + su.d_max / 8, su.d_max)
    nxt = NP.cert_distance(su, geo, rows, 2 * up * np.cos(theta), 2 * up * np.sin(theta))
    assert np.all((d == su.d_max) | (nxt < su.reciprocal_threshold(up)))
    # the wrong variant: dist(c + s, F) >= sqrt(rs^2 + |s|^2)
    wrong = np.zeros(R)
    for m in range(8, 0, -1):
        t = su.d_max * m / 8
        ok = (wrong == 0) & (NP.cert_distance(su, geo, rows, t * np.cos(theta), t * np.sin(theta)) >= math.sqrt(rs * rs + t * t))
        wrong[ok] = t
    wx, wy = wrong * np.cos(theta), wrong * np.sin(theta)
    over = reciprocal_excess(wx[:, None], wy[:, None], qx, qy, rs)[wrong > 0]
    assert over.max() > 1e-3
    # two robots D apart, each stepping t straight at the other, both within the wrong rule
    D = rs + 0.02
    t = (D * D - rs * rs) / (2 * D)   # the wrong rule's share: s . x <= (D^2 - rs^2) / 2
    assert D - 2 * t < rs
    assert D - 2 * (D * D - rs * rs) / (4 * D) >= rs   # the reciprocal share keeps them apart


def test_a_neighbour_at_contact_leaves_the_half_plane_away_from_it() -> None:
    """``cert.reciprocal.contact`` in the simulator: one neighbour at exactly ``r_r^safe`` straight
    ahead. Steps of d_max at 100 degrees and more from it pass; the worst-case certificate passes no
    full step (not even straight away, which ends exactly ``r_r^safe + d_max`` away, short of its float
    margin). Steps towards it (less than 90 degrees) pass under neither."""
    for controller, passes in (('preset = "corrected"', lambda a: a >= 100), (WORST, lambda a: False)):
        su = setup_of(REF, controller)
        rs = su.r_safe_robot
        ax, ay = su.r * su.cos_phi, su.r * su.sin_phi
        zr = signals.B(su.robot_law, su.beta_r, np.hypot(ax - rs, ay))[None, :]
        geo = NP.cert_geometry(su, zr)
        angles = np.array([0, 45, 80, 100, 120, 150, 170, 180])
        d = NP.safe_step(su, geo, np.zeros(angles.size, dtype=int), np.radians(angles), np.full(angles.size, su.d_max))
        for a, dd in zip(angles, d, strict=True):
            if passes(a):
                assert dd == su.d_max, (controller, a)
            elif a < 90:
                assert dd == 0.0, (controller, a)
        if not su.reciprocal:
            assert np.all(d < su.d_max)


# ------------------------------------------------------------------------------------
# Whole runs, checked from their traces

TRACE_CASES = [
    ("crowded", CROWDED + CORRECTED),
    ("crowded_async", CROWDED.replace("update_period = [1]", "update_period = [1, 2, 3]").replace("start_offset = [0]", "start_offset = [0, 1, 2]") + CORRECTED),
    ("crowded_ties", CROWDED + CORRECTED + 'argmax_ties = "first"\nfallback_ties = "random"\n'),
    ("reference", REF.replace("count = 10", "count = 14") + CORRECTED),
    ("crowded_worst_case", CROWDED + "\n[controller]\n" + WORST + "\n"),
]


@pytest.mark.parametrize(("name", "text"), TRACE_CASES, ids=[c[0] for c in TRACE_CASES])
def test_traces_keep_every_step_certified(name: str, text: str) -> None:
    """From the traces of both paths (identical): every pair stays r_r^safe apart, and every step
    passes its certificate against every other robot's previous centre (a point of ``F``):
    ``s . (x - c) <= (|x - c|^2 - (r_r^safe)^2) / 4`` for the reciprocal certificate, ``|c' - x| >=
    r_r^safe + d_max`` for the worst-case one."""
    p = loads(text, f"{name}.toml")
    su = build(p)
    a = simulate(p, episodes=3, steps=300, seed=3, trace=True, kernel="numba")
    b = simulate(p, episodes=3, steps=300, seed=3, trace=True, kernel="numpy")
    assert a.trace is not None and b.trace is not None
    assert np.array_equal(a.trace.positions, b.trace.positions)
    assert np.array_equal(a.trace.headings, b.trace.headings)
    assert [e.to_json() for e in a.episodes] == [e.to_json() for e in b.episodes]
    rs = su.r_safe_robot
    rho = rs + su.d_max
    n = su.n
    closest = math.inf
    moves = 0
    near: list[float] = []
    for q, e in enumerate(a.episodes):
        P = a.trace.positions[q, : e.steps_run + 1]
        pair = np.hypot(P[:, :, None, 0] - P[:, None, :, 0], P[:, :, None, 1] - P[:, None, :, 1])
        pair[:, np.arange(n), np.arange(n)] = np.inf
        assert pair.min() >= rs
        closest = min(closest, float(pair.min()))
        assert e.collisions["robot"] == 0
        for t in range(1, P.shape[0]):
            moved = np.flatnonzero(np.any(P[t] != P[t - 1], axis=1))
            moves += moved.size
            for i in moved:
                others = np.delete(P[t - 1], i, axis=0)
                if su.reciprocal:
                    x = others - P[t - 1, i]
                    s = P[t, i] - P[t - 1, i]
                    assert np.all(reciprocal_excess(s[0], s[1], x[:, 0], x[:, 1], rs) <= 1e-9), (q, t, i)
                    near.append(float(np.hypot(*(others - P[t, i]).T).min()))
                else:
                    assert np.hypot(*(others - P[t, i]).T).min() >= rho - 1e-9, (q, t, i)
    assert moves > 1000
    assert closest < rho + 2 * su.d_max      # the robots did come close
    if su.reciprocal:  # steps the worst-case rule refuses: ending within rho of another robot's centre
        assert sum(d < rho - 1e-6 for d in near) > 10


# ------------------------------------------------------------------------------------
# Both paths, decision by decision

DECISION_OPTIONS = [
    "",
    'argmax_ties = "center"\nfallback_ties = "random"',
    'argmax_ties = "first"\nattract_angle = "sensor"\nstatic_conflict = "stronger"\nmin_step = 0.02',
    'robot_avoidance = "certificate"',
]


@pytest.mark.parametrize("text", [REF, ASYM, SIXTEEN, THREE], ids=["reference", "asymmetric", "sixteen", "three"])
@pytest.mark.parametrize("options", DECISION_OPTIONS, ids=["default", "center-random", "first-sensor", "worst-case"])
def test_numpy_and_numba_decide_alike_and_every_step_is_certified(text: str, options: str) -> None:
    su = setup_of(text, 'preset = "corrected"\n' + options)
    K, fp, ip, sens, tpar = kernel_tables(su)
    rng = np.random.default_rng(17)
    R, p = 600, su.p
    zr = random_readings(su, rng, R)
    # crowded rows: robots close on most sensors
    crowd = rng.random(R) < 0.3
    zr[crowd] = signals.B(su.robot_law, su.beta_r, rng.uniform(0.5, 1.0, (int(crowd.sum()), p)))
    kind = rng.integers(0, 4, R)            # 0 boundary avoidance, 1 target avoidance, 2 attraction, 3 walk
    zg = np.zeros((R, p))
    ze = np.zeros((R, p))
    k = rng.integers(0, p, R)
    rows = np.arange(R)
    Ig, Ie = float(su.target_I_safe[0]), su.env_I_safe
    ze[rows, k] = np.where(kind == 0, Ie * rng.uniform(1.0, 2.0, R), 0.0)
    zg[rows, k] = np.where(kind == 1, Ig * rng.uniform(1.0, 2.0, R), np.where(kind == 2, Ig * rng.uniform(0.01, 0.99, R), 0.0))
    zg[rows, (k + 1) % p] = np.where(kind == 2, 0.5 * zg[rows, k], zg[rows, (k + 1) % p])
    both = rng.random(R) < 0.15
    ze[both, (k[both] + 1) % p] = Ie * 1.5
    gd = np.zeros((R, p), dtype=np.int64)
    u_theta, u_tie, u_arg = rng.random(R), rng.random(R), rng.random(R)
    th, d, br = NP.decide(su, zr, zg, gd, ze, u_theta, u_tie, u_arg)
    for q in range(R):
        kt, kd, kb = K.decide_cert(fp, ip, sens, tpar, zr[q].copy(), zg[q].copy(), gd[q].copy(), ze[q].copy(),
                                   u_theta[q], u_tie[q], u_arg[q], su.quad_x, su.quad_w)
        assert (kt, kd, kb) == (th[q], d[q], br[q]), q
    assert set(np.unique(br)) >= {0, 1, 2, 4, 5}
    assert np.any(d == 0) and np.any(d == su.d_max) and np.any((d > 0) & (d < su.d_max))
    # the chosen step is always certified
    geo = NP.cert_geometry(su, zr)
    if su.reciprocal:
        dist = NP.cert_distance(su, geo, rows, 2.0 * d * np.cos(th), 2.0 * d * np.sin(th))
        assert np.all((d == 0) | (dist >= su.reciprocal_threshold(d)))
    else:
        dist = NP.cert_distance(su, geo, rows, d * np.cos(th), d * np.sin(th))
        assert np.all((d == 0) | (dist >= su.cert_threshold))


def test_the_fallback_searches_headings_off_the_sensors() -> None:
    """When no sensor direction has a certified step, the fall-back tries the 63 headings
    ``phi^b + 2 pi j / 64`` on from the weakest sensor and takes the first with one (both paths)."""
    from encapverify.sim.setup import FALLBACK_HEADINGS

    su = setup_of(THREE)
    K, fp, ip, sens, tpar = kernel_tables(su)
    rng = np.random.default_rng(5)
    R, p = 2000, su.p
    zr = signals.B(su.robot_law, su.beta_r, rng.uniform(0.5, 1.3, (R, p)))
    zr[rng.random((R, p)) < 0.3] = 0.0
    zero = np.zeros((R, p))
    gd = np.zeros((R, p), dtype=np.int64)
    u_theta, u_tie, u_arg = rng.random(R), rng.random(R), rng.random(R)
    th, d, br = NP.decide(su, zr, zero, gd, zero, u_theta, u_tie, u_arg)
    for q in range(0, R, 7):
        got = K.decide_cert(fp, ip, sens, tpar, zr[q].copy(), zero[q].copy(), gd[q].copy(), zero[q].copy(),
                            u_theta[q], u_tie[q], u_arg[q], su.quad_x, su.quad_w)
        assert got == (th[q], d[q], br[q]), q
    geo = NP.cert_geometry(su, zr)
    off = np.flatnonzero((br >= 3) & (d > 0) & ~np.isin(th, su.phi))
    assert off.size >= 10
    for q in off[:30]:
        ri = np.full(p, q)
        assert np.all(NP.safe_step(su, geo, ri, su.phi, np.full(p, su.d_max)) == 0.0)  # no sensor direction
        weakest = su.phi[np.lexsort((np.arange(p), zr[q]))[0]]
        seq = (weakest + TWO_PI * np.arange(1, FALLBACK_HEADINGS) / FALLBACK_HEADINGS) % TWO_PI
        ss = NP.safe_step(su, geo, np.full(seq.size, q), seq, np.full(seq.size, su.d_max))
        j = int(np.argmax(ss > 0))
        assert ss[j] > 0 and ss[:j].max(initial=0.0) == 0.0
        assert th[q] == pytest.approx(seq[j], abs=1e-12) and d[q] == ss[j]
    # and some rows have no certified heading at all: the robot stays
    assert np.any((br >= 3) & (d == 0))


def test_the_random_walk_and_fallback_under_the_certificate() -> None:
    su = setup_of(REF, WORST)
    zero = np.zeros((1, su.p))
    th, d, br = NP.decide(su, zero, zero, np.zeros((1, su.p), dtype=np.int64), zero, np.array([0.4]), np.array([0.5]), np.array([0.5]))
    assert br[0] == 2 and d[0] == su.d_max and th[0] == 0.4 * TWO_PI
    # a robot straight ahead at r_r^safe + 0.02: the random walk towards it is blocked; the fall-back
    # tries the silent sensors in order: 90 degrees (sideways, still within rho) is refused, 135 moves
    rs = su.r_safe_robot
    q = np.array([rs + 0.02, 0.0])
    ax, ay = su.r * su.cos_phi, su.r * su.sin_phi
    zr = signals.B(su.robot_law, su.beta_r, np.hypot(ax - q[0], ay - q[1]))[None, :]
    th, d, br = NP.decide(su, zr, zero, np.zeros((1, su.p), dtype=np.int64), zero, np.array([0.0]), np.array([0.5]), np.array([0.5]))
    assert br[0] == 5 and d[0] > 0
    assert int(np.argmin(zr[0])) == 2 and th[0] == su.phi[3]
    geo = NP.cert_geometry(su, zr)
    assert NP.safe_step(su, geo, np.zeros(1, dtype=int), su.phi[2:3], np.array([su.d_max]))[0] == 0.0
    assert math.hypot(d[0] * math.cos(th[0]) - q[0], d[0] * math.sin(th[0]) - q[1]) >= rs + su.d_max


# ------------------------------------------------------------------------------------
# Presets, overrides, --controller


def test_presets_and_overrides() -> None:
    paper = build(loads(REF, "a.toml"))
    assert paper.options["robot_avoidance"] == "eq14" and paper.options["preset"] == "paper" and paper.covered_by_preset
    corr = setup_of(REF)
    assert corr.options["robot_avoidance"] == "reciprocal" and corr.covered_by_preset and corr.reciprocal
    assert not setup_of(REF, WORST).covered_by_preset and not setup_of(REF, WORST).reciprocal
    # the presets differ in the three certificates and in the four options the Section VI study
    # chose at their literal reading for the paper preset (docs/algorithm.md section 13)
    differ = ("preset", "robot_avoidance", "boundary_avoidance", "target_avoidance",
              "on_sensor", "static_conflict", "attract_angle", "encapsulation")
    base = {k: v for k, v in paper.options.items() if k not in differ}
    assert {k: v for k, v in corr.options.items() if k not in differ} == base
    assert {k: paper.options[k] for k in differ[4:]} == {
        "on_sensor": "sensor", "static_conflict": "stronger", "attract_angle": "sensor", "encapsulation": "exactly"}
    assert {k: corr.options[k] for k in differ[4:]} == {
        "on_sensor": "both_sides", "static_conflict": "intersect", "attract_angle": "worst_case", "encapsulation": "at_least"}
    # an explicit key equal to the preset's value keeps the run covered; implementation keys never count
    assert setup_of(REF, 'preset = "corrected"\nargmax_ties = "random"\nkernel = "numpy"\ngrid = "never"').covered_by_preset
    for extra in ('argmax_ties = "center"', 'robot_avoidance = "eq14"', "min_step = 0.01", 'hold = "repeat"'):
        su = setup_of(REF, 'preset = "corrected"\n' + extra)
        assert not su.covered_by_preset, extra
    assert setup_of(REF, 'preset = "corrected"\nrobot_avoidance = "eq14"').options["robot_avoidance"] == "eq14"
    assert setup_of(REF, 'robot_avoidance = "certificate"').options["robot_avoidance"] == "certificate"
    assert not setup_of(REF, 'robot_avoidance = "certificate"').covered_by_preset
    # --controller replaces the preset; the file's explicit keys still override it
    p = loads(REF + '\n[controller]\npreset = "corrected"\nargmax_ties = "center"\n', "b.toml")
    q = with_controller_preset(p, "paper")
    assert q.controller.preset == "paper" and q.controller.effective("robot_avoidance") == "eq14"
    assert q.controller.effective("argmax_ties") == "center"
    r = with_controller_preset(loads(REF + '\n[controller]\nrobot_avoidance = "eq14"\n', "c.toml"), "corrected")
    assert r.controller.effective("robot_avoidance") == "eq14" and not r.controller.covered_by_preset


def run(*args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = main(list(args), out, err)
    return code, out.getvalue(), err.getvalue()


def test_controller_flag_on_simulate(tmp_path: Path) -> None:
    ref = str(EXAMPLES / "reference.toml")
    common = ("--episodes", "2", "--steps", "200", "--format", "json")
    code, flagged, err = run("simulate", ref, "--controller", "corrected", *common)
    assert code == 0 and CONTROLLER_WARNING not in err
    f = tmp_path / "corrected.toml"
    f.write_text(REF + CORRECTED)
    code, filed, err = run("simulate", str(f), *common)
    assert code == 0 and CONTROLLER_WARNING not in err
    strip = [json.loads(x)["episodes"] for x in (flagged, filed)]
    assert strip[0] == strip[1]
    # the flag overrides the file's preset
    code, paper_flag, _ = run("simulate", str(f), "--controller", "paper", *common)
    code, plain, _ = run("simulate", ref, *common)
    assert json.loads(paper_flag)["episodes"] == json.loads(plain)["episodes"]
    assert json.loads(paper_flag)["episodes"] != strip[0]
    # explicit keys away from the corrected preset: a warning on stderr
    g = tmp_path / "override.toml"
    g.write_text(REF + '\n[controller]\nargmax_ties = "center"\n')
    code, _, err = run("simulate", str(g), "--controller", "corrected", *common)
    assert code == 0 and f"warning: {CONTROLLER_WARNING}" in err.splitlines()
    code, _, err = run("simulate", str(g), *common)
    assert CONTROLLER_WARNING not in err


@pytest.mark.parametrize("command", ["simulate", "falsify", "replay", "experiment", "report"])
def test_every_simulating_command_takes_the_flag(command: str) -> None:
    parser = build_parser()
    argv = {"simulate": ["simulate", "x.toml"], "falsify": ["falsify", "x.toml"], "replay": ["replay", "x.toml"],
            "experiment": ["experiment", "noise", "x.toml"], "report": ["report", "x.toml", "-o", "x.md"]}[command]
    assert parser.parse_args(argv + ["--controller", "corrected"]).controller == "corrected"
    assert parser.parse_args(argv).controller is None
    with pytest.raises(SystemExit):
        parser.parse_args(argv + ["--controller", "other"])


def test_noise_voids_the_lower_bound() -> None:
    """Assumption 3's bound ``delta_k`` holds for noise-free readings only: a reading scaled down by
    noise gives a ``delta_k`` beyond the true distance (docs/algorithm.md)."""
    su = setup_of(REF)
    true = np.array([0.9])
    z = signals.B(su.robot_law, su.beta_r, true)
    assert NP.cert_geometry(su, np.full((1, su.p), z[0])).rad[0, 1] == pytest.approx(0.9, rel=1e-12)
    assert NP.cert_geometry(su, np.full((1, su.p), 0.8 * z[0])).rad[0, 1] > 0.9


# ------------------------------------------------------------------------------------
# Many sensors


def test_the_corners_are_the_same_in_blocks_of_any_size(monkeypatch: pytest.MonkeyPatch) -> None:
    """``cert_corners`` tests the corners in blocks of pairs, and ``_support`` takes the directions in
    blocks, so that memory stays bounded; blocks of one give bit for bit what one block gives, on 25
    random disks per robot."""
    su = setup_of(SIXTEEN)
    rng = np.random.default_rng(5)
    ox, oy = rng.uniform(-1, 1, (3, 25)), rng.uniform(-1, 1, (3, 25))
    rad = rng.uniform(0.2, 1.2, (3, 25))
    whole = NP.cert_corners(su, ox, oy, rad)
    monkeypatch.setattr(NP, "BLOCK_TERMS", 1)
    tiny = NP.cert_corners(su, ox, oy, rad)
    assert whole.cok.any() and not whole.cok.all()
    for a, b in ((whole.cx, tiny.cx), (whole.cy, tiny.cy), (whole.cok, tiny.cok)):
        assert np.array_equal(a, b, equal_nan=True)
    # the boundary certificate's support function, in blocks of directions, likewise
    ux, uy = rng.normal(size=(3, 40)), rng.normal(size=(3, 40))
    small = NP._support(ox, oy, rad, ux, uy)
    monkeypatch.setattr(NP, "BLOCK_TERMS", 4_000_000)
    assert np.array_equal(small, NP._support(ox, oy, rad, ux, uy))
    assert np.array_equal(small, np.max(ox[:, None, :] * ux[:, :, None] + oy[:, None, :] * uy[:, :, None] + rad[:, None, :], axis=2))


def test_the_certificates_refuse_more_sensors_than_they_can_take() -> None:
    """p^3 work per decision: with a certificate option the simulator takes at most 256 sensors,
    and a file with more is refused with its line and key (exit 2); the paper preset takes them."""
    from encapverify.errors import ParamError
    from encapverify.sim.setup import MAX_CERTIFIED_SENSORS

    text = (EXAMPLES / "corrected.toml").read_text()
    assert MAX_CERTIFIED_SENSORS == 256 and "sensors = 8 " in text
    build(loads(text.replace("sensors = 8 ", "sensors = 256 "), "p256.toml"))
    many = text.replace("sensors = 8 ", "sensors = 257 ")
    with pytest.raises(ParamError) as exc:
        build(loads(many, "p257.toml"))
    line = next(i for i, row in enumerate(many.splitlines(), 1) if row.startswith("sensors = 257"))
    assert exc.value.key == "robot.sensors" and exc.value.line == line
    assert "is 257; the certificates" in str(exc.value) and "at most 256 sensors" in str(exc.value)
    build(with_controller_preset(loads(many, "p257.toml"), "paper"))
    angles = ", ".join(f"{360 * k / 300:.6f}" for k in range(300))
    listed = text.replace("sensors = 8 ", f"sensor_angles_deg = [{angles}] ")
    with pytest.raises(ParamError, match="has 300 sensors") as exc:
        build(loads(listed, "listed.toml"))
    assert exc.value.key == "robot.sensor_angles_deg"
