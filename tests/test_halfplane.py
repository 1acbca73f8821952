"""The half-plane lemma's condition (docs/theory.md T7, premise ``corrected.deadlock.halfplane``):
the exact branch and bound against an independent float evaluation of the same condition, against
the simulator's own certificate on crowds behind the line, and against a deliberately wrong variant."""

from __future__ import annotations

import math
from dataclasses import replace
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from encapverify import halfplane as H
from encapverify import params as P
from encapverify.checker import check_params
from encapverify.cli import main
from encapverify.verdict import Verdict
from tests.conftest import EXAMPLES
from tests.test_crowd import _design, _forward

CORRECTED = EXAMPLES / "corrected.toml"
HALF, SAFE, DMAX = Fraction(1, 2), Fraction(13, 10), Fraction(7, 100)


def _dsg(beta: str, p: int, n: int) -> H.Design:
    return H.design(HALF, SAFE, Fraction(beta), DMAX, p, n)


# -- an independent float evaluation of the condition (module docstring of encapverify.halfplane)


def _m(dsg: H.Design, phi: float) -> float:
    """``m(phi)`` by its definition, in floats: beta_r if silent, dmin if the sector holds one robot, else 0."""
    a, r, b, e = float(dsg.r_r), float(dsg.r_s), float(dsg.beta), float(dsg.e) * math.pi
    edge = math.pi / 2 + e
    bearing = abs(math.remainder(phi, 2 * math.pi))
    delta = max(0.0, edge - bearing)
    dmin = math.sqrt(r * r + a * a - 2 * r * a * math.cos(delta))
    if dmin >= b:
        return b
    lam = math.acos(max(-1.0, min(1.0, (r * r + a * a - b * b) / (2 * r * a))))
    # the bearings of Q_e within lam of phi, sampled finely: their hull's width
    ts = np.linspace(-lam, lam, 20001)
    inside = np.abs(np.remainder(phi + ts + math.pi, 2 * math.pi) - math.pi) >= edge
    w = float(ts[inside].max() - ts[inside].min()) if inside.any() else 0.0
    R = a + b
    s2 = 4 * R * R if w >= math.pi else max(2 * R * R * (1 - math.cos(w)), R * R + r * r - 2 * R * r * math.cos(w))
    return dmin if s2 < r * r else 0.0


def _uncovered(dsg: H.Design, omega: float, theta: float, rho: float) -> bool:
    a = float(dsg.r_r)
    for bearing in dsg.sensors:
        phi = omega + float(bearing) * math.pi
        dist = math.sqrt(rho * rho + a * a - 2 * rho * a * math.cos(theta - phi))
        if dist < _m(dsg, phi):
            return False
    return True


def _in_d(dsg: H.Design, theta: float, rho: float) -> bool:
    d, r = float(dsg.d), float(dsg.r_s)
    rho_d2 = (r * r + 4 * d * d) * (1 + 1e-9) ** 2
    return rho >= r and rho * rho - 4 * d * rho * math.cos(theta) + 4 * d * d < rho_d2


def _rho_max(dsg: H.Design, theta: float) -> float:
    d, r = float(dsg.d), float(dsg.r_s)
    rho_d2 = (r * r + 4 * d * d) * (1 + 1e-9) ** 2
    return 2 * d * math.cos(theta) + math.sqrt(rho_d2 - 4 * d * d * math.sin(theta) ** 2)


def _float_uncovered_count(dsg: H.Design, samples: int, seed: int) -> int:
    rng = np.random.default_rng(seed)
    bad = 0
    for _ in range(samples):
        omega = float(rng.uniform(0, 2 * math.pi))
        # D reaches about 1e-7 beyond the perpendicular (the simulator's margin): some samples go there
        theta = float(rng.uniform(-math.pi / 2, math.pi / 2)) if rng.random() < 0.9 else \
            float(rng.choice([-1.0, 1.0])) * (math.pi / 2 + float(rng.uniform(0, 2e-7)))
        top = _rho_max(dsg, theta)
        if top <= float(dsg.r_s):
            continue
        rho = float(dsg.r_s) + (top - float(dsg.r_s)) * float(rng.choice([0.0, rng.random(), 1 - 1e-9]))
        if _in_d(dsg, theta, rho) and _uncovered(dsg, omega, theta, rho):
            bad += 1
    return bad


@pytest.mark.parametrize(("beta", "p", "n"), [("1.38", 8, 10), ("1.38", 8, 24), ("1.05", 7, 24), ("1.1", 12, 24), ("1.03", 7, 10)])
def test_a_holding_design_leaves_no_sampled_point_uncovered(beta: str, p: int, n: int) -> None:
    dsg = _dsg(beta, p, n)
    assert H.decide(dsg).verdict == Verdict.HOLDS
    assert _float_uncovered_count(dsg, 1500, seed=p * 100 + n) == 0


@pytest.mark.parametrize(("beta", "p", "n"), [("1.38", 8, 25), ("1.38", 8, 40), ("1.03", 7, 24), ("1.7", 8, 24), ("1.5", 10, 24)])
def test_a_violating_design_has_an_uncovered_point_that_the_float_evaluation_confirms(beta: str, p: int, n: int) -> None:
    dsg = _dsg(beta, p, n)
    res = H.decide(dsg)
    assert res.verdict == Verdict.VIOLATED
    assert res.omega is not None and res.theta is not None and res.rho is not None
    omega, theta, rho = float(res.omega) * math.pi, float(res.theta) * math.pi, float(res.rho)
    assert _in_d(dsg, theta, rho) and _uncovered(dsg, omega, theta, rho)


def test_the_margin_shrinks_with_the_swarm_and_the_largest_swarm_is_where_it_stops_holding() -> None:
    assert H.margin_for(10) == Fraction(1, 10) - Fraction(1, 64) - H.GRID_SLACK
    assert H.margin_for(1) == H.margin_for(2) and H.margin_for(64) < 0 < H.margin_for(63)
    dsg = _dsg("1.38", 8, 10)
    assert H.largest_swarm(dsg) == H.Largest(24, False)
    assert H.decide(_dsg("1.38", 8, 24)).verdict == Verdict.HOLDS
    assert H.decide(_dsg("1.38", 8, 25)).verdict == Verdict.VIOLATED
    with pytest.raises(ValueError, match="at most 63 hull vertices"):
        H.Problem(_dsg("1.38", 8, 64))


def test_a_search_out_of_budget_is_unknown_not_a_verdict() -> None:
    assert H.Problem(_dsg("1.38", 8, 24)).decide(budget=50).verdict == Verdict.UNKNOWN


def test_sensors_listed_by_angle_decide_as_equally_spaced_ones() -> None:
    angles = tuple(Fraction(45 * k) for k in range(8))
    for n, want in ((10, Verdict.HOLDS), (30, Verdict.VIOLATED)):
        listed = H.design(HALF, SAFE, Fraction("1.38"), DMAX, angles, n)
        assert not listed.symmetric and H.decide(listed).verdict == want == H.decide(_dsg("1.38", 8, n)).verdict


# -- the condition against the simulator's certificate


def _tightest(sensors: str, beta: str, n: int, problem: H.Problem) -> tuple[float, int]:
    """The least ``delta_k - m_lo(phi_k)`` over 60 crowds ``e(n)`` behind the perpendicular, and
    how many of them had a sensor hearing two or more robots."""
    from encapverify.signals import B_inverse
    from encapverify.sim import numpy_path as NP
    from encapverify.sim.setup import build
    from tests.test_crowd import HOME, _one_sided, _readings

    prm = P.loads(_design(sensors=sensors, beta=beta, r_encap="2.25"), "crowd.toml")
    su = build(prm)
    rs, b = float(prm.robot.r_safe), float(prm.robot.beta)
    e = float(H.margin_for(n)) * math.pi
    rng = np.random.default_rng(41)
    tight = math.inf
    heard_two = 0
    for _ in range(60):
        rel = _one_sided(rng, e, rs, rs + b + float(prm.robot.radius))
        gam = float(rng.uniform(0, 2 * np.pi))
        zr, dist = _readings(su, rel, gam, rng)
        heard_two += int(((dist < b).sum(axis=1) >= 2).any())
        sx, sy = NP.sensor_points(su, np.array([HOME[0]]), np.array([HOME[1]]), np.array([gam]))
        for k in range(int(sensors)):
            z = float(zr[0, k])
            delta = float(B_inverse(prm.robot.signal, b, z)) if z > 0 else b
            phi = Fraction(math.atan2(float(sy[0, k]) - HOME[1], float(sx[0, k]) - HOME[0]) / math.pi).limit_denominator(10**12)
            m_lo, _ = problem.m2(phi - Fraction(1, 10**9), phi + Fraction(1, 10**9))
            tight = min(tight, delta - math.sqrt(float(m_lo)))
    return tight, heard_two


@pytest.mark.parametrize(("sensors", "beta", "n"), [("8", "1.38", 24), ("7", "1.05", 30), ("8", "1.7", 3), ("10", "1.0", 63)])
def test_the_simulators_known_free_radii_are_at_least_m(sensors: str, beta: str, n: int) -> None:
    """The lower bound itself, against the simulator's readings: for crowds ``e(n)`` behind the
    perpendicular (robots at contact on the edges, several near one sensor), every sensor's
    ``delta_k = B_r^-1(z_k)`` (``beta_r`` when silent) is at least the decision's lower bound on
    ``m(phi_k)``, at the sensor's own bearing."""
    tight, heard_two = _tightest(sensors, beta, n, H.Problem(_dsg(beta, int(sensors), n)))
    assert tight >= -1e-9 and heard_two > 0


def test_the_known_free_radii_test_has_power() -> None:
    """The same comparison with the wrong variant's bound (a sensor that hears robots is taken to
    hear one): where front sensors hear two or more (``beta_r = 1.7``, ``n = 24``), the simulator's
    ``delta_k`` falls below it."""
    tight, heard_two = _tightest("8", "1.7", 24, _NoSector(_dsg("1.7", 8, 24)))
    assert tight < -1e-3 and heard_two > 0



@pytest.mark.parametrize(("sensors", "beta", "n"), [("8", "1.38", 24), ("7", "1.05", 24)])
def test_where_the_condition_holds_the_simulator_certifies_the_step(sensors: str, beta: str, n: int) -> None:
    """Crowds at least ``e(n)`` behind the perpendicular (robots at contact on the edge included):
    the simulator's reciprocal certificate passes a step along the heading in every sample."""
    assert H.decide(_dsg(beta, int(sensors), n)).verdict == Verdict.HOLDS
    steps, summed, _ = _forward(_design(sensors=sensors, beta=beta, r_encap="2.25"), float(H.margin_for(n)) * math.pi, 120, seed=31)
    assert min(steps) > 0 and summed > 0


class _NoSector(H.Problem):
    """The deliberately wrong variant: every sensor that hears a robot is taken to hear only one
    (the sector bound dropped), so summed signals are ignored."""

    def _sector2(self, w: Fraction, upper: bool) -> Fraction:
        return Fraction(0)


def test_the_wrong_variant_without_the_sector_bound_holds_where_the_simulator_blocks_the_step() -> None:
    """``beta_r = 1.7``: the front sensors hear two or three robots. The variant says the condition
    holds at ``n = 24``; the real decision refutes it, and crowds ``e(24)`` behind the line block the
    step in the simulator, so the variant would certify a false lemma."""
    dsg = _dsg("1.7", 8, 24)
    assert _NoSector(dsg).decide().verdict == Verdict.HOLDS
    assert H.decide(dsg).verdict == Verdict.VIOLATED
    steps, summed, _ = _forward(_design(beta="1.7", r_encap="2.25"), float(H.margin_for(24)) * math.pi, 150, seed=5)
    assert summed == 150 and sum(d == 0 for d in steps) >= 3


# -- the premise in the checker


def _with_count(tmp_path: Path, count: int) -> Path:
    text = CORRECTED.read_text()
    assert "count = 10 " in text
    f = tmp_path / f"count-{count}.toml"
    f.write_text(text.replace("count = 10 ", f"count = {count} "))
    return f


def _premise(path: Path):
    res = check_params(P.load(path), theory="corrected")
    return res, next(c for c in res.corrected if c.id == "corrected.deadlock.halfplane")


def test_the_premise_holds_for_the_corrected_example_and_names_the_largest_swarm_when_it_fails(tmp_path: Path) -> None:
    _, ok = _premise(CORRECTED)
    assert ok.verdict == Verdict.HOLDS and dict(ok.values)["n"] == "10"
    res, bad = _premise(_with_count(tmp_path, 25))
    assert bad.verdict == Verdict.VIOLATED and res.verdict == Verdict.VIOLATED
    assert "lower swarm.count to 24 or fewer" in (bad.repair or "")
    _, many = _premise(_with_count(tmp_path, 64))      # the 20 x 20 room: at most 55 hull vertices
    assert many.verdict == Verdict.VIOLATED and "whose hull has at most m = 55 vertices" in many.message
    assert "24 or fewer" in (many.repair or "")


def test_check_conclusions_crowd_deadlock_holds_for_the_corrected_example(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(CORRECTED), "--theory", "corrected", "--conclusions", "crowd_deadlock"]) == 0
    assert main(["check", str(EXAMPLES / "reference.toml"), "--theory", "corrected", "--conclusions", "crowd_deadlock"]) == 1


def test_the_decisions_constants_are_the_simulators() -> None:
    """The decision models the simulator's certificate: its margin, its step levels and its
    fall-back grid are the simulator's own numbers."""
    from encapverify.sim import setup

    assert float(H.CERT_MARGIN) == setup.CERT_MARGIN
    assert H.LEVELS == setup.CERT_LEVELS and H.GRID == setup.FALLBACK_HEADINGS


def _decision_and_work(dsg: H.Design) -> tuple[H.Decision, int]:
    problem = H.Problem(dsg)
    return problem.decide(), problem.work


@pytest.mark.parametrize(("beta", "p", "n"), [("1.38", 8, 24), ("1.38", 8, 25), ("1.05", 7, 24), ("1.7", 8, 24)])
def test_the_float_tests_change_no_decision_and_no_work(monkeypatch: pytest.MonkeyPatch, beta: str, p: int, n: int) -> None:
    """FLOAT_ROOM = 1 makes every float test inconclusive, so the search runs on exact arithmetic alone:
    the verdict, the boxes, the uncovered point and the work counted against the budget are the same."""
    dsg = _dsg(beta, p, n)
    fast = _decision_and_work(dsg)
    monkeypatch.setattr(H, "FLOAT_ROOM", 1.0)
    assert _decision_and_work(dsg) == fast


def test_a_float_test_without_room_for_its_errors_would_change_decisions(monkeypatch: pytest.MonkeyPatch) -> None:
    """The comparison above has power: float tests that claim more than they prove (a negative room)
    cover a point the exact search leaves uncovered."""
    dsg = _dsg("1.38", 8, 25)
    assert H.Problem(dsg).decide().verdict == Verdict.VIOLATED
    monkeypatch.setattr(H, "FLOAT_ROOM", -0.2)
    assert _decision_and_work(dsg)[0].verdict != Verdict.VIOLATED


@pytest.mark.parametrize("scale", [Fraction(1, 10**161), Fraction(10**150)])
def test_far_from_unit_lengths_the_search_keeps_to_exact_arithmetic(scale: Fraction) -> None:
    """The condition does not depend on the unit of length, so a design scaled by 10^-161 (where squares of lengths
    are subnormal doubles, and a float test would claim a cover the exact test refutes) or by 10^150 is decided as
    at scale 1, with the same boxes."""
    dsg = _dsg("1.38", 8, 25)
    big = H.design(HALF * scale, SAFE * scale, Fraction("1.38") * scale, DMAX * scale, 8, 25)
    assert not H.Problem(big).floats and H.Problem(dsg).floats
    got, want = H.Problem(big).decide(), H.Problem(dsg).decide()
    assert got.verdict == want.verdict == Verdict.VIOLATED
    assert (got.boxes, got.omega, got.theta) == (want.boxes, want.omega, want.theta)


def test_the_search_budget_follows_the_checkers_time_limit() -> None:
    """Every solver's work is a count derived from --timeout (docs/interface.md, "Time, work and memory bounds"):
    the half-plane search gets 20,000 comparisons per second of it, so a tiny limit leaves it unknown."""
    prm = P.load(CORRECTED)
    quick = {c.id: c for c in check_params(prm, timeout=0.001).corrected}
    full = {c.id: c for c in check_params(prm).corrected}
    for cid in ("corrected.deadlock.halfplane", "corrected.deadlock.halfplane_random"):
        assert full[cid].verdict == Verdict.HOLDS and quick[cid].verdict == Verdict.UNKNOWN, cid


def test_the_largest_swarm_search_shares_one_budget_and_says_when_it_ran_out() -> None:
    """The bisection's searches share the budget: with too little for the first size nothing is shown, and the
    answer says so (undecided) rather than that no size meets the condition; with room for some sizes, the size
    it names is one shown to hold."""
    dsg = _dsg("1.38", 8, 10)
    assert H.largest_swarm(dsg, budget=1) == H.Largest(None, True)
    full = H.largest_swarm(dsg)
    assert full == H.Largest(24, False)
    some = H.largest_swarm(dsg, budget=1000)    # n = 1 and 2 take 8 comparisons each, 10 takes 284, 24 takes 1087
    assert some.undecided and some.n is not None and some.n <= 24
    assert H.decide(replace(dsg, e=H.margin_for(some.n))).verdict == Verdict.HOLDS
    none = H.largest_swarm(_dsg("1.38", 8, 10), below=2, margin=lambda n: Fraction(-1))
    assert none == H.Largest(None, False)
