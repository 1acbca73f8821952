"""Algorithm 1 piece by piece against the paper's equations (Eqs. 1, 2, 6, 9, 12, 13, 14)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from encapverify import signals
from encapverify.params import loads
from encapverify.sim import numpy_path as NP
from encapverify.sim.setup import TWO_PI, build, wrap

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

REF = (EXAMPLES / "reference.toml").read_text()
ASYM = (EXAMPLES / "asymmetric.toml").read_text()


def setup_of(text: str, controller: str = ""):
    return build(loads(text + ("\n[controller]\n" + controller if controller else ""), "test.toml"))


@pytest.fixture(scope="module")
def ref():
    return setup_of(REF)


@pytest.mark.parametrize("text", [REF, ASYM], ids=["symmetric", "asymmetric"])
def test_sensor_positions_follow_eq1_frame(text: str) -> None:
    su = setup_of(text)
    deg = [float(a) for a in loads(text, "x.toml").robot.sensor_angles_deg]
    x, y, g = np.array([3.0, -1.0]), np.array([4.0, 2.5]), np.array([0.3, 5.9])
    sx, sy = NP.sensor_points(su, x, y, g)
    for i in range(2):
        for k, a in enumerate(deg):
            ang = g[i] + math.radians(a)
            assert sx[i, k] == pytest.approx(x[i] + 0.5 * math.cos(ang), abs=1e-14)
            assert sy[i, k] == pytest.approx(y[i] + 0.5 * math.sin(ang), abs=1e-14)


def test_robot_readings_are_eq2_sums(ref) -> None:
    pos = np.array([[[5.0, 5.0], [5.9, 5.3], [4.2, 6.0], [12.0, 12.0]]])
    n = pos.shape[1]
    su = setup_of(REF.replace("count = 10", f"count = {n}"))
    e, i = np.zeros(n, dtype=int), np.arange(n)
    sx, sy = NP.sensor_points(su, pos[0, :, 0], pos[0, :, 1], np.zeros(n))
    z = NP.robot_readings(su, pos, e, i, sx, sy)
    law = su.robot_law
    for a in range(n):
        for k in range(su.p):
            want = sum(float(signals.B(law, 1.38, np.array([math.dist((sx[a, k], sy[a, k]), pos[0, b])]))[0])
                       for b in range(n) if b != a)
            assert z[a, k] == pytest.approx(want, rel=1e-13, abs=0)
    assert np.all(z[3] == 0)


def test_eq6_never_exceeds_the_true_distance(ref) -> None:
    """Lemma V.1: the virtual-source estimate from the strongest sensor is at most the true distance."""
    rng = np.random.default_rng(5)
    law = ref.target_laws[0]
    for _ in range(300):
        dist = rng.uniform(1.0, 7.0)
        ang = rng.uniform(0, TWO_PI)
        src = np.array([dist * math.cos(ang), dist * math.sin(ang)])
        sx, sy = NP.sensor_points(ref, np.zeros(1), np.zeros(1), np.zeros(1))
        dk = np.hypot(sx[0] - src[0], sy[0] - src[1])
        z = signals.B(law, 8.0, dk)
        k = int(np.argmax(z))
        est = NP.virtual_source_distance(ref, signals.B_inverse(law, 8.0, z[k:k + 1]), np.array([k]))[0]
        assert est <= dist + 1e-9
    # equality when the source sits at the sector edge, angle pi/p from the sensor
    a = math.pi / 8
    src = np.array([3.0 * math.cos(a), 3.0 * math.sin(a)])
    dk = np.array([math.hypot(0.5 - src[0], src[1])])
    est = NP.virtual_source_distance(ref, dk, np.array([0]))[0]
    assert est == pytest.approx(3.0, rel=1e-12)


def eq13_holds(su, K: float, psi: float, d: float) -> bool:
    """Eq. 13 in its unsquared form: the end point lies within K of the sensor (d_r^l - |c' - A| >= r_s + d_max)."""
    r = su.r
    return math.hypot(d - r * math.cos(psi), r * math.sin(psi)) <= K + 1e-12


@pytest.mark.parametrize("lower", ["ignore", "respect"])
def test_eq14_step_bound(lower: str) -> None:
    su = setup_of(REF, f'lower_root = "{lower}"')
    rng = np.random.default_rng(7)
    K = rng.uniform(-0.2, 0.8, 400)
    psi = rng.uniform(-math.pi, math.pi, 400)
    got = NP.step_bound(su, K, signals.cos(psi))
    grid = np.linspace(0, su.d_max, 2001)
    for Kq, pq, g in zip(K, psi, got, strict=True):
        ok = [d for d in grid if eq13_holds(su, Kq, pq, d)]
        r = su.r
        disc = Kq * Kq - r * r * math.sin(pq) ** 2
        if lower == "respect":
            want = max(ok) if ok else 0.0
            assert g == pytest.approx(want, abs=su.d_max / 2000 + 1e-12)
            if g > 0:
                assert eq13_holds(su, Kq, pq, g)
        else:
            # Eq. 14 as printed: 0 <= d <= r cos(psi) + sqrt(disc), capped at d_max
            want = min(su.d_max, r * math.cos(pq) + math.sqrt(disc)) if (Kq >= 0 and disc >= 0) else 0.0
            assert g == pytest.approx(max(want, 0.0), abs=1e-12)
    assert NP.step_bound(su, np.array([math.inf]), np.array([0.3]))[0] == su.d_max


def grid_values(su, zr, K, start, width, m=20001, sensors=False):
    """``DistAvoDynObs`` on an even grid over the arc; with ``sensors``, also on every sensor
    direction in the arc and 1e-7 either side of it."""
    th = wrap(start + np.linspace(0.0, width, m))
    if sensors:
        near = np.concatenate([su.phi, wrap(su.phi - 1e-7), wrap(su.phi + 1e-7)])
        th = np.concatenate([th, near[wrap(near - start) <= width]])
    return th, NP.dist_avo_dyn_obs(su, zr[None, :], K[None, :], th[None, :])[0]


# d_max above r_r cos(gap): Eq. 14 bounds take values strictly between 0 and d_max
WIDE = REF.replace("d_max = 0.07", "d_max = 0.9").replace("r_safe = 1.3", "r_safe = 0.2")
ARGMAX_CASES = [(name, text, c) for name, text in (("ref", REF), ("wide", WIDE))
                for c in ("", 'lower_root = "respect"', 'bracket = "both"', 'on_sensor = "sensor"')
                if not (name == "wide" and c == 'bracket = "both"')]


@pytest.mark.parametrize("ties", ["random", "center", "first"])
@pytest.mark.parametrize(("geometry", "text", "controller"), ARGMAX_CASES, ids=[f"{a}-{c or 'default'}" for a, _, c in ARGMAX_CASES])
def test_exact_argmax_against_a_fine_grid(ties: str, geometry: str, text: str, controller: str) -> None:
    su = setup_of(text, controller + f'\nargmax_ties = "{ties}"')
    rng = np.random.default_rng(11)
    zmax = 0.8 if geometry == "ref" else 0.3
    for trial in range(60):
        zr = np.where(rng.random(su.p) < 0.5, 0.0, rng.uniform(0.0, zmax, su.p))
        K = NP.clearance_K(su, zr[None, :])[0]
        k = rng.integers(su.p)
        start, width, center = (su.att_start[k], su.width[k], su.att_center[k]) if trial % 2 else (su.avo_start[k], su.width[k], su.avo_center[k])
        u = rng.random(1)
        th, best = NP.argmax_heading(su, zr[None, :], K[None, :], np.array([start]), np.array([width]), np.array([center]), u)
        gth, gval = grid_values(su, zr, K, start, width, sensors=True)
        # the exact maximum dominates every grid point (sensor directions included) and is
        # attained at the returned heading
        assert best[0] >= gval.max() - 1e-12
        assert NP.dist_avo_dyn_obs(su, zr[None, :], K[None, :], th[None, :])[0, 0] == best[0]
        assert wrap(th[0] - start) <= width + 1e-12
        beside = np.concatenate([su.phi, wrap(su.phi - NP.BESIDE), wrap(su.phi + NP.BESIDE)])
        inner = np.array([*wrap(beside - start)[wrap(beside - start) <= width], 0.0, width])
        pts = wrap(start + inner)
        special = NP.dist_avo_dyn_obs(su, zr[None, :], K[None, :], pts[None, :])[0]
        assert best[0] == max(gval.max(), special.max())
        if ties == "center" and best[0] == gval.max():
            near = np.abs(wrap(gth[gval == best[0]] - center + math.pi) - math.pi).min()
            got = abs(wrap(th[0] - center + math.pi) - math.pi)
            assert got <= near + width / 20000 + 1e-12


def test_random_ties_are_uniform_over_the_maximisers(ref) -> None:
    zr = np.array([0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    K = NP.clearance_K(ref, zr[None, :])[0]
    start, width = ref.att_start[0], ref.width[0]
    gth, gval = grid_values(ref, zr, K, start, width)
    u = np.linspace(0.0005, 0.9995, 1000)
    R = u.size
    th, best = NP.argmax_heading(ref, np.tile(zr, (R, 1)), np.tile(K, (R, 1)), np.full(R, start), np.full(R, width),
                                 np.full(R, ref.att_center[0]), u)
    assert np.all(best == ref.d_max)
    frac_grid = (gval == ref.d_max).mean()
    # the chosen headings spread evenly over the maximiser set: quantiles of their arc positions
    pos = np.sort(wrap(th - start))
    assert np.all(np.diff(pos) >= 0)
    assert (pos[-1] - pos[0]) <= width
    inside = np.interp(wrap(th - start), wrap(gth - start), (gval == ref.d_max).astype(float))
    assert inside.min() == 1.0
    assert 0 < frac_grid < 1


def decide_one(su, zr, zg, ze, u_theta=0.25, u_tie=0.5, u_arg=0.5, gdom=None):
    zr, zg, ze = (np.asarray(v, dtype=float)[None, :] for v in (zr, zg, ze))
    gd = np.zeros(zr.shape, dtype=np.int64) if gdom is None else gdom
    th, d, br = NP.decide(su, zr, zg, gd, ze, np.array([u_theta]), np.array([u_tie]), np.array([u_arg]))
    return th[0], d[0], br[0]


def in_arc(theta: float, start: float, width: float) -> bool:
    return wrap(theta - start) <= width + 1e-12


def test_branch_static_avoidance(ref) -> None:
    """Lines 1-3, Eq. 12: a strong boundary reading sends the robot into Theta_e^avo."""
    ze = np.zeros(ref.p)
    ze[2] = ref.env_I_safe * 1.01
    th, d, br = decide_one(ref, np.zeros(ref.p), np.zeros(ref.p), ze)
    assert br == 0 and d == ref.d_max
    assert in_arc(th, ref.avo_start[2], ref.width[2])
    # every direction in Theta^avo points away from the sector of sensor 2 (cos(gamma_o) <= 0)
    for a in np.linspace(ref.phi[2] - math.pi / 8, ref.phi[2] + math.pi / 8, 9):
        assert math.cos(th - a) <= 1e-12


def test_branch_attraction_decreases_eq8_lyapunov(ref) -> None:
    zg = np.zeros(ref.p)
    zg[5] = 0.3 * ref.target_I_safe[0]
    zg[4] = 0.2 * ref.target_I_safe[0]
    th, d, br = decide_one(ref, np.zeros(ref.p), zg, np.zeros(ref.p))
    assert br == 1 and 0 < d <= ref.d_max
    assert in_arc(th, ref.att_start[5], ref.width[5])
    dg = NP.virtual_source_distance(ref, signals.B_inverse(ref.target_laws[0], 8.0, zg[5:6]), np.array([5]))[0]
    for a in np.linspace(ref.phi[5] - math.pi / 8, ref.phi[5] + math.pi / 8, 9):
        # Eq. 8 for every target direction in the sector: d^2 - 2 d d_g cos(gamma_g) <= 0
        assert d * d - 2 * d * dg * math.cos(th - a) <= 1e-12


def test_branch_random_walk(ref) -> None:
    th, d, br = decide_one(ref, np.zeros(ref.p), np.zeros(ref.p), np.zeros(ref.p), u_theta=0.4)
    assert br == 2 and d == ref.d_max and th == pytest.approx(0.4 * TWO_PI)


def test_fallback_to_the_weakest_sensor(ref) -> None:
    """Lines 14-17: a random heading blocked by neighbours falls back to argmin(Z_r)."""
    zr = np.full(ref.p, 0.5)
    zr[[7, 0, 1]] = 0.0
    th, d, br = decide_one(ref, zr, np.zeros(ref.p), np.zeros(ref.p), u_theta=0.4)
    assert br == 5 and th == ref.phi[0] and d == ref.d_max
    zg = np.zeros(ref.p)
    zg[4] = 0.5 * ref.target_I_safe[0]
    th, d, br = decide_one(ref, zr, zg, np.zeros(ref.p))
    assert br == 4 and th == ref.phi[0]


def test_fallback_step_is_bounded_by_the_neighbours_too() -> None:
    """Lines 14-17: the weakest sensor reads nothing, both neighbours read a robot within reach."""
    zr = np.full(8, 0.5)
    zr[6] = 0.0
    for controller, want in (('on_sensor = "both_sides"', 0.0), ('on_sensor = "sensor"', 0.07), ("", 0.07)):
        su = setup_of(REF, controller)
        th, d, br = decide_one(su, zr, np.zeros(su.p), np.zeros(su.p), u_theta=0.1)
        assert br == 5 and th == su.phi[6] and d == want


@pytest.mark.parametrize("text", [REF, WIDE, ASYM], ids=["ref", "wide", "asymmetric"])
def test_on_a_sensor_the_bound_is_the_smaller_one_sided_limit(text: str) -> None:
    """Eq. 14 on ``theta = phi^j``: the smaller limit from either side (``both_sides``), or sensor j
    alone (``sensor``, the paper preset)."""
    su, old = setup_of(text, 'on_sensor = "both_sides"'), setup_of(text)
    rng = np.random.default_rng(3)
    for _ in range(200):
        zr = np.where(rng.random(su.p) < 0.5, 0.0, rng.uniform(0.0, 0.3, su.p))
        K = NP.clearance_K(su, zr[None, :])[0]
        th = np.concatenate([su.phi, wrap(su.phi - 1e-12), wrap(su.phi + 1e-12)])[None, :]
        v = NP.dist_avo_dyn_obs(su, zr[None, :], K[None, :], th)[0]
        p = su.p
        assert np.array_equal(v[:p], np.minimum(v[p:2 * p], v[2 * p:]))
        alone = NP.dist_avo_dyn_obs(old, zr[None, :], K[None, :], th[:, :p])[0]
        assert np.array_equal(alone, NP.step_bound(su, K, np.ones(p)))


FOUR = (REF.replace("sensors = 8", "sensors = 4").replace("r_safe = 1.3", "r_safe = 1.482")
        .replace("beta = 1.38", "beta = 2.2").replace("count = 10", "count = 2"))


def test_heading_on_a_silent_sensor_keeps_eq13_for_the_neighbour() -> None:
    """Eq. 13: robot 0 heads along sensor 1 (reads nothing); sensor 2 (90 deg) reads robot 1.

    The end point must stay ``r_r^safe + d_max`` from every virtual source of sensor 2, i.e.
    within ``K = d_r^2 - r_r^safe - d_max`` of that sensor. Sensor 1's reading alone allows
    ``d_max``, which leaves that disk.
    """
    r, rs, dm, beta = 0.5, 1.482, 0.07, 2.2
    K_want = 0.502                                   # just above r_r: Eq. 13 allows a step below d_max
    s2 = np.array([0.0, r])
    d2 = K_want + rs + dm
    other = s2 + d2 * np.array([-math.sqrt(0.5), math.sqrt(0.5)])
    pos = np.array([[[0.0, 0.0], other]])
    steps = {}
    for controller in ('on_sensor = "both_sides"', 'on_sensor = "sensor"'):
        su = setup_of(FOUR, controller)
        sx, sy = NP.sensor_points(su, pos[0, :, 0], pos[0, :, 1], np.zeros(2))
        zr = NP.robot_readings(su, pos, np.zeros(2, dtype=int), np.arange(2), sx, sy)[0]
        # sensors 1 and 4 (0 and 270 deg) are beyond beta_r of robot 1, sensor 2 reads it
        assert zr[0] == 0.0 and zr[3] == 0.0 and zr[1] > 0.0
        assert math.dist((sx[0, 0], sy[0, 0]), other) >= beta
        th, d, br = decide_one(su, zr, np.zeros(su.p), np.zeros(su.p), u_theta=0.0)
        assert br == 2 and th == 0.0 == su.phi[0]
        d_r = float(signals.B_inverse(su.robot_law, beta, zr[1:2])[0])
        assert d_r == pytest.approx(d2, rel=1e-12)
        end = np.array([d, 0.0])
        # Eq. 13 unsquared: d_r^l - |c' - A_l| >= r_r^safe + d_max
        steps[controller] = (d, d_r - math.dist(end, s2) - (rs + dm))
    d_new, slack_new = steps['on_sensor = "both_sides"']
    d_old, slack_old = steps['on_sensor = "sensor"']
    assert 0 < d_new < dm and slack_new >= -1e-12
    assert d_new == pytest.approx(math.sqrt(K_want ** 2 - r * r), rel=1e-9)
    assert d_old == dm and slack_old < -1e-3


def test_heading_on_a_silent_sensor_keeps_robots_apart() -> None:
    """Lemma V.2 (1) with r_r^safe = 1.482: a robot at 70 deg, 0.01 beyond r_r^safe, heard only by
    the 45-degree sensor; the mover heads along its silent forward sensor."""
    text = REF.replace("r_safe = 1.3", "r_safe = 1.482").replace("count = 10", "count = 2")
    rs = 1.482
    other = (rs + 0.01) * np.array([math.cos(math.radians(70)), math.sin(math.radians(70))])
    pos = np.array([[[0.0, 0.0], other]])
    after = {}
    for controller in ('on_sensor = "both_sides"', 'on_sensor = "sensor"'):
        su = setup_of(text, controller)
        sx, sy = NP.sensor_points(su, pos[0, :, 0], pos[0, :, 1], np.zeros(2))
        zr = NP.robot_readings(su, pos, np.zeros(2, dtype=int), np.arange(2), sx, sy)[0]
        assert zr[0] == 0.0 and zr[1] > 0.0
        th, d, _ = decide_one(su, zr, np.zeros(su.p), np.zeros(su.p), u_theta=0.0)
        assert th == 0.0
        after[controller] = math.dist((d, 0.0), other)
    assert after['on_sensor = "both_sides"'] >= rs
    assert after['on_sensor = "sensor"'] < rs


@pytest.mark.parametrize("controller", ['on_sensor = "sensor"', 'on_sensor = "sensor"\nbracket = "both"\nlower_root = "respect"',
                                        'on_sensor = "both_sides"\nstatic_conflict = "intersect"\nattract_angle = "worst_case"'])
def test_kernel_matches_numpy_with_the_sensor_only_rule(controller: str) -> None:
    from encapverify.sim.engine import simulate

    p = loads(REF.replace("update_period = [1]", "update_period = [1, 2]") + "\n[controller]\n" + controller, "x.toml")
    a = simulate(p, episodes=[0, 3], steps=150, seed=4, trace=True, kernel="numba")
    b = simulate(p, episodes=[0, 3], steps=150, seed=4, trace=True, kernel="numpy")
    assert a.trace is not None and b.trace is not None
    assert np.array_equal(a.trace.positions, b.trace.positions)
    assert np.array_equal(a.trace.headings, b.trace.headings)
    assert [e.to_json() for e in a.episodes] == [e.to_json() for e in b.episodes]


def test_static_conflict_intersects_the_two_ranges() -> None:
    su = setup_of(REF)
    ze = np.zeros(su.p)
    zg = np.zeros(su.p)
    ze[0] = su.env_I_safe * 2
    zg[1] = su.target_I_safe[0] * 2
    th, d, br = decide_one(su, np.zeros(su.p), zg, ze)
    assert br == 0
    assert in_arc(th, su.avo_start[0], su.width[0]) and in_arc(th, su.avo_start[1], su.width[1])


def test_corrected_preset_keeps_the_paper_defaults_elsewhere() -> None:
    """``preset = "corrected"`` changes the three avoidance rules and the four options the paper
    preset takes at their literal reading; the paper preset is Eqs. 12-14."""
    paper, corrected = setup_of(REF), setup_of(REF, 'preset = "corrected"')
    assert paper.options["robot_avoidance"] == "eq14" and corrected.options["robot_avoidance"] == "reciprocal"
    differ = {k for k in paper.options if paper.options[k] != corrected.options[k]}
    assert differ == {"preset", "robot_avoidance", "boundary_avoidance", "target_avoidance",
                      "on_sensor", "static_conflict", "attract_angle", "encapsulation"}
    # a robot straight ahead at r_r^safe + d_max / 2: the paper's rule blocks the forward step and falls
    # back; the reciprocal certificate lets the walk go on towards it by at most a quarter of the slack,
    # (D^2 - r_r^safe^2) / (4 D), so that the neighbour may take its own quarter too
    rs, dm = paper.r_safe_robot, paper.d_max
    q = np.array([rs + dm / 2, 0.0])
    zr = signals.B(paper.robot_law, paper.beta_r, np.hypot(paper.r * paper.cos_phi - q[0], paper.r * paper.sin_phi - q[1]))
    zero = np.zeros(paper.p)
    th, d, br = decide_one(paper, zr, zero, zero, u_theta=0.0)
    assert br == 5
    assert math.hypot(d * math.cos(th) - q[0], d * math.sin(th) - q[1]) >= rs
    th, d, br = decide_one(corrected, zr, zero, zero, u_theta=0.0)
    D = float(q[0])
    assert br == 2 and th == 0.0 and 0 < d <= (D * D - rs * rs) / (4 * D)
    assert d == dm / 8  # the largest level within the share (0.0173 here)
