"""The corrected theory's float premises, each shown necessary by the simulator: an arena far from
the origin (``corrected.arena.float_extent``) and an influence distance far beyond the safe one
(``corrected.signal.float_reach``'s ``beta_s <= 10^3 r_s^safe``), and two sensors closer than
doubles resolve (``corrected.sensors.float_gap``). Every other premise of the
proved theorems holds for these files, and the simulator breaks a claim of T10 or T9; the same
design near the origin, or with the reference's ``beta_g``, does not."""

from __future__ import annotations

import numpy as np
import pytest

from encapverify.checker import check_params
from encapverify.params import loads
from encapverify.sim import approach, simulate
from encapverify.verdict import Verdict
from tests.conftest import EXAMPLES

CORRECTED = (EXAMPLES / "corrected.toml").read_text()


def _shifted(offset: int) -> str:
    """examples/corrected.toml (a 20 x 20 rectangle at the origin) as a polygon moved by (offset, offset)."""
    o = offset
    square = f"[[{o}, {o}], [{o + 20}, {o}], [{o + 20}, {o + 20}], [{o}, {o + 20}]]"
    text = CORRECTED.replace('shape = "rectangle"', f'shape = "polygon"\nvertices = {square}')
    text = text.replace("width = 20.0", "").replace("height = 20.0", "").replace("center = [10.0, 10.0]", f"center = [{o + 10}, {o + 10}]")
    assert f"center = [{o + 10}, {o + 10}]" in text and "width" not in text.split("[environment]")[1].split("[")[0]
    return text + 'kernel = "numpy"\n'


def _verdicts(text: str) -> dict[str, Verdict]:
    res = check_params(loads(text, "f.toml"), theory="corrected")
    return {c.id: c.verdict for c in (*res.checks, *res.corrected)}


@pytest.mark.parametrize(("offset", "holds"), [(0, True), (5_000_000, False)])
def test_far_from_the_origin_silent_steps_fall_short_of_d_max(offset: int, holds: bool) -> None:
    text = _shifted(offset)
    v = _verdicts(text)
    assert v["corrected.arena.float_extent"] == (Verdict.HOLDS if holds else Verdict.VIOLATED)
    assert all(x == Verdict.HOLDS for k, x in v.items() if k.startswith(("corrected.signal", "corrected.certificate",
                                                                              "corrected.boundary", "corrected.deadlock.step")))
    prm = loads(text, "f.toml")
    out = simulate(prm, episodes=1, steps=300, seed=1, trace=True)
    assert out.trace is not None
    a = approach.check_trace(prm, out.trace, 0)
    assert a.silent > 20                       # T10 has something to check
    assert (len(a.short) == 0) == holds        # at 5e6 the doubles' steps miss d_max by more than 1e-9 of it


@pytest.mark.parametrize(("beta_g", "holds"), [("8.0", True), ("1000000000000", False)])
def test_a_huge_beta_g_makes_the_target_certificate_refuse_the_approach(beta_g: str, holds: bool) -> None:
    head, sep, tail = CORRECTED.partition("[target_defaults]")
    text = head + sep + tail.replace("beta = 8.0", f"beta = {beta_g}", 1) + 'kernel = "numpy"\n'
    v = _verdicts(text)
    assert v["corrected.signal.float_reach.target"] == (Verdict.HOLDS if holds else Verdict.VIOLATED)
    assert v["corrected.target.below_threshold.t1"] == Verdict.HOLDS and v["corrected.target.free_step.t1"] == Verdict.HOLDS
    prm = loads(text, "f.toml")
    out = simulate(prm, episodes=1, steps=400, seed=1, trace=True)
    assert out.trace is not None
    a = approach.check_trace(prm, out.trace, 0)
    assert a.covered > 100
    assert (len(a.farther) == 0) == holds      # T9 (1): a covered decision never moves the robot away
    if not holds:
        pos = out.trace.positions[0]
        g = np.array([float(c) for c in prm.targets[0].center])
        gaps = [float(np.hypot(*(pos[t, r] - g)) - np.hypot(*(pos[t - 1, r] - g))) for t, r in a.farther]
        assert max(gaps) > 0.01                # not rounding: steps of a sizeable part of d_max = 0.07 away


def _robot_law(text: str, law: str, beta: str) -> str:
    head, sep, tail = text.partition("[robot]")
    tail = tail.replace('signal = { law = "inverse_square", strength = 1.0 }', law, 1).replace("beta = 1.38", f"beta = {beta}", 1)
    return head + sep + tail


@pytest.mark.parametrize(("beta", "verdict"), [("13", Verdict.HOLDS), ("13.0000001", Verdict.VIOLATED)])
def test_an_exponential_law_may_reach_ten_safe_distances(beta: str, verdict: Verdict) -> None:
    """beta_r <= 10 r_r^safe (= 13) for an exponential law, a tie included; the reason, measured: its
    inversion error grows with beta, to 5.6e-9 r_r^safe at beta = 10^3 r_r^safe, beyond the
    certificates' 1e-9 margin, where an inverse-square law's stays at rounding."""
    from fractions import Fraction

    from encapverify import signals as S
    from encapverify.params import SignalLaw

    text = _robot_law(CORRECTED, f'signal = {{ law = "exponential", scale = {beta} }}', beta)
    assert _verdicts(text)["corrected.signal.float_reach.robot"] == verdict
    rs = 1.3
    d = np.linspace(0.5 * rs, 2 * rs, 4001)
    expo = SignalLaw("exponential", Fraction(1), Fraction(1300 * 100000), None, None)   # beta / scale = 10^-5
    isq = SignalLaw("inverse_square", Fraction(1), None, None, None)
    assert np.abs(S.B_inverse(expo, 1300.0, S.B(expo, 1300.0, d)) - d).max() > 1e-9 * rs
    assert np.abs(S.B_inverse(isq, 1300.0, S.B(isq, 1300.0, d)) - d).max() < 1e-13 * rs


def test_a_decided_violation_outranks_an_undecided_expression_law() -> None:
    tail = '''
[[targets]]
name = "t2"
center = [15.0, 15.0]
beta = 1000000000
'''
    text = CORRECTED.replace('[[targets]]\nname = "t1"', '[[targets]]\nname = "t1"\nsignal = { law = "expression", expr = "1/d^2 - 1/beta^2" }', 1)
    assert 'law = "expression"' in text
    head, sep, rest = text.partition("[noise]")
    both = head + tail + "\n" + sep + rest
    res = check_params(loads(both, "f.toml"), theory="corrected")
    c = {x.id: x for x in res.corrected}["corrected.signal.float_reach.target"]
    assert c.verdict == Verdict.VIOLATED and "target t2" in c.message
    alone = check_params(loads(text, "f.toml"), theory="corrected")
    assert {x.id: x for x in alone.corrected}["corrected.signal.float_reach.target"].verdict == Verdict.UNKNOWN


def test_the_extent_is_measured_against_the_smallest_safe_length() -> None:
    """The extent's unit is the smallest of d_max and the safe distances: with d_max = 2 the arena at
    (150000, 150000) is within 10^5 d_max but not within 10^5 r_e^safe (r_e^safe = 1), and fails."""
    for offset, verdict in ((0, Verdict.HOLDS), (150_000, Verdict.VIOLATED)):
        text = _shifted(offset).replace("d_max = 0.07", "d_max = 2")
        c = {x.id: x for x in check_params(loads(text, "f.toml"), theory="corrected").corrected}["corrected.arena.float_extent"]
        assert c.verdict == verdict and "10^5 r_e^safe = 100000" in c.message, c.message


def _nine_sensors(extra: str) -> str:
    """examples/corrected.toml with a ninth sensor ``extra`` degrees past the one at 315 degrees."""
    line = "sensors = 8                        # p, equally spaced, sensor 1 on the heading"
    assert line in CORRECTED
    return CORRECTED.replace(line, f"sensor_angles_deg = [0, 45, 90, 135, 180, 225, 270, 315, 315.{extra}]")


@pytest.mark.parametrize(("extra", "holds"), [("00000000000001", False), ("0001", True)])
def test_two_sensors_doubles_cannot_tell_apart_break_t9_and_fail_the_gap_premise(extra: str, holds: bool) -> None:
    """A ninth sensor ``10^-14`` degrees past another: in doubles both sit at one position and read
    the same, the first wins the tie, and its attraction wedge, cut from the exact gaps, misses a
    target on the other one's side; covered decisions then move the robot farther from the target,
    breaking T9 (1). ``10^-4`` degrees apart (the premise's tie), none does, in 4,000 decisions."""
    import math

    from encapverify.sim import numpy_path as NP
    from encapverify.sim.setup import build

    text = _nine_sensors(extra)
    v = _verdicts(text)
    assert v["corrected.sensors.float_gap"] == (Verdict.HOLDS if holds else Verdict.VIOLATED)
    assert v["corrected.deadlock.sensors"] == Verdict.HOLDS       # alpha is 22.5 degrees either way
    su = build(loads(text, "f.toml"))
    g = su.target_center[0]
    rng = np.random.default_rng(0)
    N = 4000
    D = rng.uniform(2.5, 7, N)
    psi = np.radians(rng.uniform(315.5, 337, N))     # the target's bearing from the heading: sensor 8's side
    gm = rng.uniform(0, 2 * math.pi, N)
    x, y = g[0] - D * np.cos(psi + gm), g[1] - D * np.sin(psi + gm)
    sx, sy = NP.sensor_points(su, x, y, gm)
    zg, gdom = NP.target_readings(su, np.ones((N, 1), dtype=bool), sx, sy)
    ze = NP.boundary_readings(su, sx, sy)
    theta, d, branch = NP.decide(su, np.zeros_like(zg), zg, gdom, ze, np.full(N, 0.3), np.full(N, 0.3), rng.random(N))
    after = np.hypot(x + d * np.cos(gm + theta) - g[0], y + d * np.sin(gm + theta) - g[1])
    covered = (branch == 1) & ~(ze > 0).any(axis=1)
    assert covered.sum() > 3000
    farther = covered & (after > D * (1 + approach.DISTANCE_SLACK))
    assert bool(farther.sum() == 0) == holds
    if not holds:
        assert farther.sum() > 40 and (after - D)[farther].max() > 0.1 * su.d_max


def test_the_sensor_disks_are_used_when_2_beta_e_is_below_the_diameter_exactly_but_not_in_doubles() -> None:
    """Premise corrected.boundary.reading decides ``2 beta_e < diam(C)`` exactly, and so does the
    simulator's switch to the sensors' disks: with ``beta_e`` 10^-16 below a disk's radius, which
    doubles round to the radius, the premise holds, the disks are used, and robots that hear no robot
    or target, below the boundary's threshold, step ``d_max`` at their random heading (T11). Decided
    in doubles, the switch refused every step of every robot (the certificate then has only
    ``D(c, r_e^safe)``, which holds no other disk of that radius)."""
    from encapverify.sim.setup import build

    text = (EXAMPLES / "corrected-disk.toml").read_text()
    line = "beta = 2.0                         # beta_e"
    assert line in text and "radius = 11.0" in text
    text = text.replace(line, "beta = 10.9999999999999999")
    assert float("10.9999999999999999") == 11.0
    assert _verdicts(text)["corrected.boundary.reading"] == Verdict.HOLDS
    prm = loads(text, "f.toml")
    su = build(prm)
    assert su.boundary_sensor_disks and not 2.0 * su.env_beta < 2.0 * float(prm.environment.radius)
    res = simulate(prm, [0, 1], 60, 1, trace=True)
    assert res.trace is not None
    checks = [approach.check_trace(prm, res.trace, e) for e in range(2)]
    assert sum(c.quiet for c in checks) > 100
    assert all(c.quiet_short == () and c.quiet_misturned == () for c in checks)


DISK = (EXAMPLES / "corrected-disk.toml").read_text()


def _boundary_law(text: str, law: str) -> str:
    head, env = text.split("[environment]", 1)
    env_table, rest = env.split("\n[", 1)
    lines = [law if line.startswith("signal =") else line for line in env_table.split("\n")]
    assert law in lines
    return head + "[environment]" + "\n".join(lines) + "\n[" + rest


def _boundary(base: str, law: str, r_safe: str) -> str:
    text = _boundary_law(base, law)
    head, env = text.split("[environment]", 1)
    table, rest = env.split("\n[", 1)
    table = "\n".join(f"r_safe = {r_safe}" if line.startswith("r_safe =") else line for line in table.split("\n"))
    return head + "[environment]" + table + "\n[" + rest


EXPO, LINEAR, ISQ = ('signal = { law = "exponential", scale = 0.2 }', 'signal = { law = "linear" }',
                     'signal = { law = "inverse_square" }')


@pytest.mark.parametrize(("base", "law", "r_safe", "verdict"), [
    # r_r = 0.5, beta_e = 2: the tie is r_e^safe = 0.52
    (CORRECTED, EXPO, "0.52", Verdict.HOLDS), (CORRECTED, EXPO, "0.5199999", Verdict.VIOLATED),
    (CORRECTED, EXPO, "0.5", Verdict.VIOLATED), (CORRECTED, LINEAR, "0.52", Verdict.HOLDS),
    (CORRECTED, LINEAR, "0.5199999", Verdict.VIOLATED), (CORRECTED, ISQ, "0.5", Verdict.HOLDS),
    (DISK, EXPO, "0.5", Verdict.VIOLATED), (DISK, EXPO, "1.0", Verdict.HOLDS), (DISK, LINEAR, "1.0", Verdict.HOLDS),
])
def test_a_flat_boundary_law_keeps_the_sensors_off_the_wall(base: str, law: str, r_safe: str, verdict: Verdict) -> None:
    """A linear or exponential boundary law needs ``r_e^safe - r_r >= beta_e / 100`` (the tie
    included); an inverse-square law does not."""
    got = check_params(loads(_boundary(base, law, r_safe), "f.toml"), theory="corrected")
    c = next(c for c in got.corrected if c.id == "corrected.signal.float_reach.boundary")
    assert c.verdict == verdict, c.message
    if verdict == Verdict.VIOLATED:
        assert "beta_e / 100" in c.message and "raise environment.r_safe to r_r + beta_e / 100" in (c.repair or "")


def test_near_the_wall_a_flat_law_is_inverted_too_far_and_from_beta_e_over_100_it_is_not() -> None:
    """The measurement behind the gap: within 1e-11 beta_e of a straight wall the inverted reading
    of an exponential law overshoots the distance by more than 1e-6 beta_e, and a disk's by more
    than 1e-7 beta_e; from beta_e / 100 on every overshoot is below 1e-10 beta_e (the margin is at
    least 1e-9 r_e^safe, and beta_e <= 10 r_e^safe for an exponential law); an inverse-square law
    overshoots by less than 1e-12 beta_e everywhere."""
    from fractions import Fraction

    from encapverify import signals as S
    from encapverify.params import SignalLaw

    h = np.geomspace(1e-13, 0.9999, 3000)
    far = h >= 0.01
    for ratio in (Fraction(1, 10**5), Fraction(1, 10), 1, 10, 100, 600):
        law = SignalLaw("exponential", scale=1 / Fraction(ratio))
        line = S.line_source_inverse(law, 1.0, S.line_source(law, 1.0, h)) - h
        assert line[far].max() < 1e-10, ratio
        for radius in (1.01, 100.0, 1e5):
            arc = S.line_source_inverse(law, 1.0, S._arc_integral(law, 1.0, radius, radius - h, h)) - h
            assert arc[far].max() <= 0, (ratio, radius)
    expo = SignalLaw("exponential", scale=Fraction(1, 100))
    assert (S.line_source_inverse(expo, 1.0, S.line_source(expo, 1.0, h)) - h).max() > 1e-6
    expo = SignalLaw("exponential", scale=Fraction(1, 10))
    assert (S.line_source_inverse(expo, 1.0, S._arc_integral(expo, 1.0, 1000.0, 1000.0 - h, h)) - h).max() > 1e-7
    isq = SignalLaw("inverse_square")
    for radius in (1.01, 1000.0):
        over = S.line_source_inverse(isq, 1.0, S._arc_integral(isq, 1.0, radius, radius - h, h)) - h
        assert over.max() < 1e-12
    assert (S.line_source_inverse(isq, 1.0, S.line_source(isq, 1.0, h)) - h).max() < 1e-12
