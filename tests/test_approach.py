"""Theorem T9 (docs/theory.md): a robot alone with one target approaches it and, once its threshold
fires, stays in the annulus. Tested on the controller's decision function directly (every tie
draw of a decision, against the distance computed here), on traces of the corrected designs
(`encapverify.sim.approach.check_trace`), and for power on the two refuted links of the paper's
chain it replaces (`eq8.step`: the paper's attraction angle; `v5.annulus`: the reference's annulus)
and on a trace altered by hand."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from encapverify import params as P
from encapverify.sim import approach as A
from encapverify.sim import numpy_path as NP
from encapverify.sim import simulate
from encapverify.sim.result import Trace
from encapverify.sim.setup import CERT_INTERIOR, Setup, build
from tests.conftest import EXAMPLES

CORRECTED = EXAMPLES / "corrected.toml"
REFERENCE = EXAMPLES / "reference.toml"


def _with_controller(path: object, line: str) -> P.Params:
    text = (EXAMPLES / "corrected.toml").read_text()
    assert 'preset = "corrected"' in text
    return P.loads(text.replace('preset = "corrected"', 'preset = "corrected"\n' + line), str(path))


def test_kappa_is_the_theorems() -> None:
    su = build(P.load(CORRECTED))
    # 2 r_r d_max cos(pi/8)^2 = 0.07 (1 + cos(pi/4)) / 2, computed independently
    assert A.kappa(su) == pytest.approx(0.07 * (1 + math.sqrt(0.5)) / 2, rel=1e-12)


@pytest.mark.parametrize("design", ["symmetric", "asymmetric"])
def test_the_candidate_count_bounds_the_headings_the_decision_function_ties_among(design: str) -> None:
    """T9 (2)'s 1 / (19 + p) rests on the attraction branch drawing uniformly among the distinct
    tied headings, of which there are at most ``candidates``. Counted from the decision function
    itself over 1,200 evenly spaced tie draws for each of 12 lone robots: each robot chose among
    more than one heading (about 20, against 27 and 28), and took each of them equally often, to
    within one draw, the centre in at least 1 / candidates of the draws; a candidate counted twice (with eight symmetric sensors the centre of
    Theta_g^att is also a sensor direction) or a biased draw would break that."""
    su = build(P.load(CORRECTED) if design == "symmetric" else _asymmetric())
    draws = 1200
    *_, theta, _d, branch, kg = _lone_decisions(su, np.random.default_rng(9), 12, draws)
    assert (branch == 1).all()

    def key(a: np.ndarray) -> np.ndarray:
        return np.round(np.mod(a, 2 * math.pi), 12)

    for row, k in zip(theta.reshape(-1, draws), kg.reshape(-1, draws)[:, 0], strict=True):
        chosen, counts = np.unique(key(row), return_counts=True)
        assert counts.size > 1
        assert counts.max() - counts.min() <= 1          # uniform over the distinct tied headings
        # the candidates of Theta_g^att, enumerated from the arc: the centre, both ends, the interior
        # headings and the sensor directions inside it; the draw chose among them, the centre included
        start, width = su.att_start[k], su.width[k]
        inside = su.phi[np.mod(su.phi - start, 2 * math.pi) <= width]
        interior = start + width * np.arange(1, CERT_INTERIOR + 1) / (CERT_INTERIOR + 1)
        arc = np.concatenate([[su.att_center[k], start, start + width], interior, inside])
        centre = key(np.array([su.att_center[k]]))[0]
        assert set(chosen) <= set(key(arc)) and centre in set(chosen)
        # the theorem's claim itself: the centre is taken in at least 1 / candidates of the draws
        assert counts[list(chosen).index(centre)] >= draws // A.candidates(su)


def _lone_decisions(su: Setup, rng: np.random.Generator, states: int, draws: int) -> tuple[np.ndarray, ...]:
    """``states`` robots alone with the target of ``su`` (3 to 6 from its centre, so no sensor reads
    a wall of the 20 x 20 arena), each decided under ``draws`` tie draws spread over [0, 1); the
    decisions are those of the decision function itself, whatever the sensor layout."""
    g = su.target_center[0]
    D = rng.uniform(3.0, 6.0, states)
    psi = rng.uniform(0, 2 * math.pi, states)
    gam = rng.uniform(0, 2 * math.pi, states)
    x = np.repeat(g[0] - D * np.cos(psi), draws)
    y = np.repeat(g[1] - D * np.sin(psi), draws)
    gm = np.repeat(gam, draws)
    sx, sy = NP.sensor_points(su, x, y, gm)
    R = x.size
    zg, gdom = NP.target_readings(su, np.ones((R, 1), dtype=bool), sx, sy)
    ze = NP.boundary_readings(su, sx, sy)
    assert not ze.any() and zg.any(axis=1).all()
    u_arg = np.tile((np.arange(draws) + 0.5) / draws, states)
    theta, d, branch = NP.decide(su, np.zeros_like(zg), zg, gdom, ze, np.full(R, 0.3), np.full(R, 0.3), u_arg)
    kg = np.argmax(zg, axis=1)
    return x, y, gm, theta, d, branch, kg


ASYMMETRIC = ("sensors = 8 ", "sensor_angles_deg = [0, 50, 95, 130, 180, 220, 260, 300, 335]\n#")


def _asymmetric() -> P.Params:
    """``examples/corrected.toml`` with nine unequally spaced sensors (gaps 25 to 50 degrees), where
    the centre of ``Theta_g^att`` is no sensor direction, and ``r_g^encap = 2.4`` for its annulus bound."""
    text = CORRECTED.read_text()
    assert ASYMMETRIC[0] in text and "r_encap = 2.2 " in text
    return P.loads(text.replace(ASYMMETRIC[0], ASYMMETRIC[1], 1).replace("r_encap = 2.2 ", "r_encap = 2.4 "), "asym9.toml")


def test_the_asymmetric_design_meets_t9s_premises_and_its_kappa_uses_the_largest_gap() -> None:
    from encapverify.checker import check_params
    from encapverify.theory import premises_met
    from encapverify.verdict import Verdict

    prm = _asymmetric()
    res = check_params(prm, theory="corrected")
    failing = [c.id for c in (*res.checks, *res.audit, *res.corrected) if c.verdict != Verdict.HOLDS]
    assert premises_met("target_approach", failing), failing
    su = build(prm)
    assert su.p == 9 and A.candidates(su) == 28
    # the largest gap is 50 degrees: alpha = 25 degrees, not the 12.5 of the smallest gap
    assert A.kappa(su) == pytest.approx(2 * 0.5 * 0.07 * math.cos(math.radians(25)) ** 2, rel=1e-12)
    centre_is_a_sensor = np.isclose(np.cos(su.att_center[:, None] - su.phi[None, :]), 1.0, rtol=0, atol=1e-15).any(axis=1)
    assert not centre_is_a_sensor.all()


@pytest.mark.parametrize("design", ["symmetric", "asymmetric"])
def test_every_tie_draw_of_a_lone_attracted_robot_keeps_eq8_and_the_centre_comes_often_enough(design: str) -> None:
    su = build(P.load(CORRECTED) if design == "symmetric" else _asymmetric())
    draws = 270
    x, y, gm, theta, d, branch, kg = _lone_decisions(su, np.random.default_rng(9), 40, draws)
    g = su.target_center[0]
    assert (branch == 1).all()                                # the attraction branch, no fall-back
    nx, ny = x + d * np.cos(gm + theta), y + d * np.sin(gm + theta)
    before2 = (x - g[0]) ** 2 + (y - g[1]) ** 2
    after2 = (nx - g[0]) ** 2 + (ny - g[1]) ** 2
    assert (after2 <= before2 * (1 + 1e-12)).all()            # T9 (1): never farther (Eq. 8)
    centre = np.isclose(np.cos(theta - su.att_center[kg]), 1.0, rtol=0, atol=1e-15)
    assert (d[centre] == su.d_max).all()                      # the cap at the centre is d_max
    assert (before2[centre] - after2[centre] >= A.kappa(su)).all()   # T9 (2): the decrease
    per_state = centre.reshape(-1, draws).sum(axis=1)
    assert (per_state >= draws / A.candidates(su)).all()      # taken with probability >= 1 / (19 + p)
    assert per_state.max() < draws                            # ties are real: other headings are taken too


def test_with_the_first_tie_rule_the_centre_is_not_taken() -> None:
    """The deliberately wrong variant of step 2's tie rule: ``argmax_ties = "first"`` always takes
    the first tied heading counter-clockwise, which is not the centre, so no decrease of kappa is
    guaranteed."""
    prm = _with_controller(CORRECTED, 'argmax_ties = "first"')
    su = build(prm)
    x, y, gm, theta, d, branch, kg = _lone_decisions(su, np.random.default_rng(9), 40, 3)
    centre = np.isclose(np.cos(theta - su.att_center[kg]), 1.0, rtol=0, atol=1e-15)
    assert not centre.any()


def _episodes(prm: P.Params, episodes: list[int], seed: int) -> list[A.ApproachCheck]:
    res = simulate(prm, episodes, 3000, seed, trace=True)
    assert res.trace is not None
    return [A.check_trace(prm, res.trace, q, schedule=(ep.update_period, ep.start_offset))
            for q, ep in enumerate(res.episodes)]


@pytest.mark.parametrize("name", ["corrected.toml", "corrected-disk.toml"])
def test_corrected_traces_meet_t9(name: str) -> None:
    prm = P.load(EXAMPLES / name)
    checks = _episodes(prm, [0, 1, 2], 1)
    covered = sum(c.covered for c in checks)
    assert covered > 100 and sum(c.avoiding for c in checks) > 10
    assert all(not c.farther and not c.outside for c in checks)
    assert 0 < sum(c.progress for c in checks) <= covered
    assert all(sum(c.runs) == c.covered for c in checks)


def test_asynchronous_traces_meet_t9_and_need_their_schedule() -> None:
    text = CORRECTED.read_text().replace("update_period = [1]", "update_period = [1, 2, 3]").replace(
        "start_offset = [0]", "start_offset = [0, 1, 2]")
    prm = P.loads(text, "async.toml")
    res = simulate(prm, [0, 1], 3000, 3, trace=True)
    assert res.trace is not None
    with pytest.raises(ValueError, match="schedule"):
        A.check_trace(prm, res.trace, 0)
    for q, ep in enumerate(res.episodes):
        c = A.check_trace(prm, res.trace, q, schedule=(ep.update_period, ep.start_offset))
        assert c.covered > 0 and not c.farther and not c.outside


def test_the_paper_attraction_angle_takes_robots_farther() -> None:
    """Power on ``eq8.step`` (refuted): with ``gamma_g`` measured from the strongest sensor
    (``attract_angle = "sensor"``) covered decisions take robots farther from the target."""
    prm = _with_controller(CORRECTED, 'attract_angle = "sensor"')
    checks = _episodes(prm, [18, 19], 1)
    assert any(c.farther for c in checks)


def test_the_reference_annulus_is_left_by_an_avoiding_robot() -> None:
    """Power on ``v5.annulus`` (refuted): with the reference's ``r_g^encap = 2.14`` a robot avoiding
    the target alone steps out of the annulus."""
    prm = P.load(REFERENCE)
    checks = _episodes(prm, [0, 1], 1)
    assert any(c.outside for c in checks)


def test_a_trace_altered_to_move_a_robot_away_is_caught() -> None:
    """A lone robot's trace, with one covered step undone by a micrometre: the check reports that
    decision (T9 (1) fails there) and nothing before it."""
    text = CORRECTED.read_text().replace("count = 10 ", "count = 1  ")
    prm = P.loads(text, "one.toml")
    assert prm.swarm.count == 1
    res = simulate(prm, [0], 3000, 4, trace=True)
    tr = res.trace
    assert tr is not None
    clean = A.check_trace(prm, tr, 0)
    assert clean.covered > 10 and not clean.farther
    g = np.array([float(v) for v in prm.targets[0].center])
    pos = tr.positions
    for t in range(1, int(tr.end_step[0]) + 1):
        before, after = pos[0, t - 1, 0], pos[0, t, 0]
        if np.linalg.norm(after - g) >= np.linalg.norm(before - g):
            continue
        altered = pos.copy()
        altered[0, t:, 0] = before + 1e-6 * (before - g) / np.linalg.norm(before - g)
        bad = A.check_trace(prm, replace(tr, positions=altered, end_step=np.array([t])), 0)
        if bad.covered:
            assert bad.farther == ((t, 0),)
            return
    pytest.fail("no covered decision to alter")


def test_the_falsifiers_liveness_monitor_checks_t9_and_its_counterexample_replays() -> None:
    """In a corrected campaign the liveness monitor also checks T9 at every decision, so a robot
    stepping away from its target is a counterexample found at that step, not a missed target. On
    the deliberately wrong controller (the paper's attraction angle) it finds one; without the T9
    check the same case only succeeds. The counterexample file replays exactly, by the T9 check its
    record names."""
    from encapverify.falsifier import counterexample as cx
    from encapverify.falsifier import monitors as M
    from encapverify.falsifier.search import evaluate
    from encapverify.falsifier.strategies import Case

    drawn = _with_controller(CORRECTED, 'attract_angle = "sensor"')
    start = simulate(drawn, [0], 1, 16, trace=True).trace
    assert start is not None
    pts = [[float(x), float(y), float(h)] for (x, y), h in zip(start.positions[0, 0], start.headings[0, 0], strict=True)]
    text = CORRECTED.read_text().replace("[swarm]\n", f"[swarm]\ninitial = {pts}\n", 1).replace(
        'preset = "corrected"', 'preset = "corrected"\nattract_angle = "sensor"').replace("episodes = 100", "episodes = 6")
    wrong = P.loads(text, "sensor.toml")
    case = Case(wrong, (), (), ("corrected.model",))
    ev = evaluate(case, "liveness", kernel="numpy", theorem=True)
    assert ev.finding is not None and ev.finding.what.startswith(M.APPROACH_WHAT) and ev.margin == -1.0
    assert "moved farther" in ev.finding.what
    assert evaluate(case, "liveness", kernel="numpy").finding is None   # every episode encapsulates
    cex = cx.build(wrong, ev.finding, source="sensor.toml", name="sensor-t9", premises_hold=False,
                   failing=("corrected.model",), description="the paper's attraction angle", found_by="test", corrected=True)
    assert cex.replayed
    assert "evidence, not proof" not in cex.text and "breaks a proved theorem" in cex.text
    rp = cx.replay(P.loads(cex.text, "sensor-t9.toml"))
    assert rp.exact and rp.finding is not None and (rp.finding.step, rp.finding.robots) == (ev.finding.step, ev.finding.robots)


def test_a_corrected_liveness_campaign_checks_t9_on_every_episode() -> None:
    from encapverify.falsifier import Config, SearchSpace, campaign

    cfg = Config(lemmas=("liveness",), examples=2, seed=3, shards=1, episodes=1,
                 space=SearchSpace(steps=400, perturb=False, corrected=True), kernel="numpy")
    res = campaign(P.load(CORRECTED), cfg)
    s = res.lemmas["liveness"]
    assert s.examples == 2 and s.t9_t10_episodes == 2 and not s.falsified and s.theorem_counterexamples == ()
    doc = s.to_json()
    assert doc["t9_t10_episodes"] == 2 and doc["counterexamples"] == [] and doc["falsified"] is False


def _covered_step_by_step(prm: P.Params, tr: Trace, e: int) -> tuple[int, int]:
    """T9's covered and target-avoidance decisions of episode ``e``, recomputed one step at a time
    from the hull module's stopped and emitting sets (an oracle for the batched check). The static
    thresholds are Eq. 10's, computed here from the file's values (the boundary's as the straight
    wall's reading L_e), and fire as docs/algorithm.md section 3 says: the strongest reading at or
    above its source's threshold, and positive; with one target heard, that target's threshold."""
    from encapverify import signals as S
    from encapverify.sim import hull as H

    su = build(prm)
    assert prm.robot.symmetric and prm.noise.static_threshold_scale == 1
    c, r, d = math.cos(math.pi / prm.robot.p), float(prm.robot.radius), float(prm.robot.d_max)

    def eq10(rs: float) -> float:
        return d + math.sqrt(rs * rs + r * r - 2 * r * rs * c)

    env = prm.environment
    I_e = float(S.line_source(env.signal, float(env.beta), eq10(float(env.r_safe))))
    I_g = [float(S.B(t.signal, float(t.beta), eq10(float(t.r_safe)))) for t in prm.targets]
    pos, gam = tr.positions[e], tr.headings[e]
    covered = avoiding = 0
    for t in range(1, int(tr.end_step[e]) + 1):
        who = np.flatnonzero(~H.stopped_before(su, tr, e, t))
        sx, sy = NP.sensor_points(su, pos[t - 1, who, 0], pos[t - 1, who, 1], gam[t - 1, who])
        zr = NP.robot_readings(su, pos[t - 1][None], np.zeros(who.size, dtype=np.int64), who, sx, sy)
        emitting = H.emitting_before(tr, e, t)
        ze = NP.boundary_readings(su, sx, sy)
        for j in range(who.size):
            own = [NP.target_readings(su, (emitting & (np.arange(su.m) == g))[None], sx[j:j + 1], sy[j:j + 1])[0][0]
                   for g in range(su.m)]
            heard = [g for g in range(su.m) if own[g].max() > 0]
            if (zr[j] > 0).any() or len(heard) != 1 or (ze[j].max() >= I_e and ze[j].max() > 0):
                continue
            zg = own[heard[0]].max()
            if zg >= I_g[heard[0]]:
                avoiding += 1
            else:
                covered += 1
    return covered, avoiding


def test_the_batched_check_counts_what_a_step_by_step_recomputation_counts() -> None:
    prm = P.load(EXAMPLES / "three-targets.toml")
    prm = P.with_controller_preset(prm, "corrected")
    res = simulate(prm, [0, 1], 600, 4, trace=True, kernel="numpy")
    assert res.trace is not None
    assert any(0 <= s < int(res.trace.end_step[e]) for e in range(2) for s in res.trace.encapsulated_at[e])
    for e in range(2):
        c = A.check_trace(prm, res.trace, e)
        assert (c.covered, c.avoiding) == _covered_step_by_step(prm, res.trace, e) and c.covered > 0


# -- T10: a robot that hears nothing walks ---------------------------------------------------


def test_a_robot_hearing_nothing_takes_d_max_at_its_uniform_random_heading() -> None:
    """T10 on the decision function: with every reading zero the robot is on the random-walk branch,
    turns by exactly ``2 pi u`` for its draw ``u`` and steps exactly ``d_max`` (T2, wall.free_step and
    target.free_step certify it), so its direction is uniform whatever its heading."""
    su = build(P.load(CORRECTED))
    R = 500
    z = np.zeros((R, su.p))
    u = (np.arange(R) + 0.5) / R
    theta, d, branch = NP.decide(su, z, z, np.zeros((R, su.p), dtype=np.int64), z, u, np.full(R, 0.3), np.full(R, 0.3))
    assert (branch == 2).all() and (d == su.d_max).all()
    assert np.array_equal(theta, u * 2 * math.pi)


def _beta4() -> P.Params:
    text = CORRECTED.read_text()
    assert "\nbeta = 8.0 " in text
    return P.loads(text.replace("\nbeta = 8.0 ", "\nbeta = 4.0 "), "beta4.toml")   # a smaller reach: more silent robots


def test_silent_robots_step_d_max_in_uniform_directions_on_traces() -> None:
    from scipy import stats

    from encapverify.stats import wilson

    prm = _beta4()
    checks = _episodes(prm, list(range(8)), 11)
    silent = sum(c.silent for c in checks)
    toward = sum(c.toward for c in checks)
    assert silent > 20_000 and all(c.short == () for c in checks)
    lo, hi = wilson(toward, silent, z=3.29)   # 99.9 %: within 60 degrees of the nearest target with probability 1/3
    assert lo < 1 / 3 < hi
    bearings = np.concatenate([np.array(c.bearings) for c in checks]) / (2 * math.pi)
    assert len(bearings) == silent and stats.kstest(bearings, "uniform").pvalue > 1e-3


def test_a_shortened_silent_step_is_a_t10_finding() -> None:
    from encapverify.falsifier import monitors as M

    prm = _beta4()
    res = simulate(prm, [0], 3000, 11, trace=True)
    tr = res.trace
    assert tr is not None
    ep = res.episodes[0]
    first = A.check_trace(prm, tr, 0)
    assert first.silent and not first.short
    pos = tr.positions[0]
    for t in range(1, int(tr.end_step[0]) + 1):
        step = np.hypot(*(pos[t] - pos[t - 1]).T)
        for r in np.flatnonzero(step > 0):
            altered = tr.positions.copy()
            altered[0, t:, r] -= 0.5 * (pos[t, r] - pos[t - 1, r])     # half the step, kept from then on
            cut = replace(tr, positions=altered, end_step=np.array([t]))
            if (t, int(r)) in A.check_trace(prm, cut, 0).short:
                f = M.approach(prm, altered[0], tr.headings[0], t, tr.encapsulated_at[0], ep.update_period, ep.start_offset)
                assert f is not None and f.what.startswith(M.T10_WHAT) and (f.step, f.robots) == (t, (int(r),))
                return
    pytest.fail("no silent decision to alter")


def test_a_threshold_scaled_down_breaks_part_4_and_fails_its_premise() -> None:
    """Why T9 asks ``noise.static_threshold_scale = 1`` (premise corrected.target.threshold_scale):
    scaled down to 0.3 the target threshold fires 3.32 from the target, farther than Eq. 10's
    distance, and the avoiding step ends beyond ``r_g^encap = 2.2``. The T8 premises, which ask
    only ``<= 1``, hold at 0.3."""
    from encapverify import theory
    from encapverify.checker import check_params
    from encapverify.verdict import Verdict

    text = CORRECTED.read_text()
    assert "static_threshold_scale = 1.0" in text
    verdicts = {}
    for scale in ("0.3", "1.0", "1.5"):
        prm = P.loads(text.replace("static_threshold_scale = 1.0", f"static_threshold_scale = {scale}"), "s.toml")
        res = check_params(prm, theory="corrected")
        got = {c.id: c.verdict for c in res.corrected}
        verdicts[scale] = got["corrected.target.threshold_scale"]
        if scale == "0.3":
            assert got["corrected.target.below_threshold.t1"] == Verdict.HOLDS
            su = build(prm)
            x, y, g = np.array([7.65]), np.array([12.35]), np.zeros(1)
            sx, sy = NP.sensor_points(su, x, y, g)
            zg, gdom = NP.target_readings(su, np.ones((1, 1), dtype=bool), sx, sy)
            ze = NP.boundary_readings(su, sx, sy)
            theta, d, branch = NP.decide(su, np.zeros_like(zg), zg, gdom, ze, np.full(1, 0.3), np.full(1, 0.3), np.full(1, 0.3))
            c = su.target_center[0]
            after = math.hypot(x[0] + d[0] * math.cos(theta[0]) - c[0], y[0] + d[0] * math.sin(theta[0]) - c[1])
            assert branch[0] == 0 and math.hypot(x[0] - c[0], y[0] - c[1]) > 3.3 and after > prm.targets[0].r_encap
    assert verdicts == {"0.3": Verdict.VIOLATED, "1.0": Verdict.HOLDS, "1.5": Verdict.VIOLATED}
    assert not theory.premises_met("target_approach", ("corrected.target.threshold_scale",))


def test_a_shortened_centre_step_is_reported() -> None:
    """T9 (2) on a trace: a lone robot's step along the centre of ``Theta_g^att``, cut to a hundredth,
    still does not take it farther, but lowers the squared distance by less than ``kappa``."""
    text = CORRECTED.read_text().replace("count = 10 ", "count = 1  ")
    prm = P.loads(text, "one.toml")
    res = simulate(prm, [0], 3000, 4, trace=True)
    tr = res.trace
    assert tr is not None
    assert A.check_trace(prm, tr, 0).centre > 0 and A.check_trace(prm, tr, 0).slow == ()
    pos = tr.positions
    before = 0
    for t in range(1, int(tr.end_step[0]) + 1):
        upto = A.check_trace(prm, replace(tr, end_step=np.array([t])), 0).centre
        if upto == before:
            continue                                  # the decision of step t was no centre step
        altered = pos.copy()
        altered[0, t:, 0] -= 0.99 * (pos[0, t, 0] - pos[0, t - 1, 0])
        out = A.check_trace(prm, replace(tr, positions=altered, end_step=np.array([t])), 0)
        assert out.slow == ((t, 0),) and out.farther == () and out.centre == upto
        return
    pytest.fail("no centre step to shorten")


def test_a_theorem_finding_outranks_a_missed_target_in_an_earlier_episode(monkeypatch: pytest.MonkeyPatch) -> None:
    """A case whose first episode only missed its target (evidence) and whose second broke T9
    reports the T9 finding, so the campaign saves a counterexample rather than evidence."""
    import importlib

    from encapverify.falsifier import monitors as M
    from encapverify.falsifier.strategies import Case

    search = importlib.import_module("encapverify.falsifier.search")
    missed = M.Finding("liveness", 0, 400, (), "1 of 1 targets not encapsulated within 400 steps", -1.0)
    broke = M.Finding("liveness", 1, 7, (3,), f"{M.T9_WHAT} robot 3, alone with one target, moved farther", -1.0)
    made = iter([M.EpisodeCheck(0, {"liveness": -1.0}, {"liveness": missed}, False, None),
                 M.EpisodeCheck(1, {"liveness": -1.0}, {"liveness": broke}, True, 90, t9_t10=True)])
    monkeypatch.setattr(search.monitors, "check_episode", lambda *a, **k: next(made))
    prm = P.load(CORRECTED)
    case = Case(replace(prm, simulation=replace(prm.simulation, steps=20, episodes=2)), (), (), ())
    ev = search.evaluate(case, "liveness", kernel="numpy", theorem=True)
    assert ev.finding is broke and search.by_theorem(ev.finding) and not search.by_theorem(missed)


def test_each_liveness_theorem_is_checked_on_the_cases_that_meet_its_own_premises() -> None:
    """A case failing only T9's threshold-scale premise is still checked against T10, whose premises
    it meets; one failing a premise of both is checked against neither; T12 needs the threshold
    scale and the annulus bound but not the boundary's premises; the paper's space, never."""
    from encapverify.falsifier.search import checks_theorem

    every = ("target_approach", "target_search", "quiet_search", "annulus_keep", "crowd_approach")
    assert checks_theorem(True, "liveness", ()) == every
    assert checks_theorem(True, "liveness", ("corrected.target.threshold_scale",)) == ("target_search", "quiet_search", "crowd_approach")
    assert checks_theorem(True, "liveness", ("corrected.boundary.free_step",)) == ("target_approach", "quiet_search", "annulus_keep",
                                                                                  "crowd_approach")
    assert checks_theorem(True, "liveness", ("corrected.boundary.below_threshold",)) == ("target_search", "annulus_keep", "crowd_approach")
    assert checks_theorem(True, "liveness", ("audit.liveness.annulus",)) == ("target_search", "quiet_search", "crowd_approach")
    # T15 needs neither the boundary's premises nor the annulus bound, but does need the sensors' float gap
    assert checks_theorem(True, "liveness", ("corrected.sensors.float_gap",)) == ("target_search", "quiet_search")
    assert checks_theorem(True, "liveness", ("corrected.model",)) == ()
    assert checks_theorem(False, "liveness", ()) == () and checks_theorem(True, "safety", ()) == ()
    assert checks_theorem(True, "deadlock", ()) == ("hull_deadlock", "hull_motion", "attract_motion")
    assert checks_theorem(True, "deadlock", ("corrected.target.below_threshold.t1",)) == ("hull_motion",)
    assert checks_theorem(True, "deadlock", ("corrected.deadlock.halfplane",)) == ("hull_motion", "attract_motion")


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
def test_every_silent_turn_is_the_episodes_own_draw(kernel: str) -> None:
    """T10 (1) on traces, exactly: each silent decision's new heading is the old one turned by
    2 pi u, u recomputed from the trace's seed and episode (both paths). The check has power: the
    same trace read with another seed, or with one heading moved by 1e-12, is caught."""
    prm = _beta4()
    res = simulate(prm, [0, 3], 1500, 11, trace=True, kernel=kernel)
    tr = res.trace
    assert tr is not None
    for e in range(2):
        chk = A.check_trace(prm, tr, e)
        assert chk.turns_checked and chk.silent > 1000 and chk.misturned == ()
    other = A.check_trace(prm, replace(tr, seed=12), 0)
    assert len(other.misturned) == other.silent          # another seed's draws match no silent turn
    t, r = other.misturned[len(other.misturned) // 2]    # a silent decision of episode 0
    nudged = tr.headings.copy()
    nudged[0, t, r] += 1e-12
    assert (t, r) in A.check_trace(prm, replace(tr, headings=nudged), 0).misturned
    from encapverify.falsifier import monitors as M
    ep = res.episodes[0]
    f = M.approach(prm, tr.positions[0], nudged[0], int(tr.end_step[0]), tr.encapsulated_at[0], ep.update_period,
                   ep.start_offset, seed=11)
    assert f is not None and f.what.startswith(M.T10_WHAT) and "2 pi u" in f.what and f.step <= t


# -- T11: a robot that hears no robot or target, below the boundary's threshold, walks ---------------


def _scaled(scale: str) -> P.Params:
    text = CORRECTED.read_text()
    assert "static_threshold_scale = 1.0" in text
    return P.loads(text.replace("static_threshold_scale = 1.0", f"static_threshold_scale = {scale}"), "s.toml")


def test_a_quiet_robot_takes_d_max_at_its_uniform_random_heading_and_a_threshold_scaled_up_breaks_it() -> None:
    """T11 (1) on the decision function: boundary readings at every sensor up to just below
    ``I_e^safe``, every other reading zero: the random-walk branch, a turn of exactly ``2 pi u``
    and a step of exactly ``d_max`` (wall.below, wall.free_step). The wrong variant, the threshold
    scaled up by 2 (so that premise corrected.boundary.below_threshold fails), has the step at
    its random heading refused for many draws at readings just below its threshold: the fall-back
    then turns it elsewhere (branch 5)."""
    from encapverify.checker import check_params
    from encapverify.verdict import Verdict

    R = 500
    u = (np.arange(R) + 0.5) / R
    for scale, full in (("1.0", True), ("2.0", False)):
        prm = _scaled(scale)
        su = build(prm)
        z = np.zeros((R, su.p))
        got = {c.id: c.verdict for c in check_params(prm, theory="corrected").corrected}
        assert (got["corrected.boundary.below_threshold"] == Verdict.HOLDS) is full
        for frac in (1 - 1e-12, 0.999, 0.5):
            ze = np.full((R, su.p), su.env_I_safe * frac)
            ze[:, 1:] *= np.linspace(0.2, 1.0, su.p - 1)                 # the others lower, down to a fifth
            theta, d, branch = NP.decide(su, z, z, np.zeros((R, su.p), dtype=np.int64), ze, u, np.full(R, 0.3),
                                         np.full(R, 0.3))
            if full:
                assert (branch == 2).all() and (d == su.d_max).all() and np.array_equal(theta, u * 2 * math.pi)
            elif frac > 0.99:
                broken = (d < su.d_max) | (theta != u * 2 * math.pi)      # refused: the fall-back turned it elsewhere
                assert broken.sum() > R // 10 and (branch[broken] == 5).all()


def test_quiet_robots_step_d_max_and_turn_by_their_draws_on_traces() -> None:
    """T11 on traces of ``examples/corrected.toml`` (both paths): every decision of a robot that
    heard no robot or target and read the boundary below its threshold stepped ``d_max`` at the old
    heading turned by ``2 pi u``; such decisions are many (more than 500 in 4 episodes)."""
    prm = P.load(CORRECTED)
    for kernel in ("numpy", "numba"):
        res = simulate(prm, [0, 1, 2, 3], 2000, 5, trace=True, kernel=kernel)
        assert res.trace is not None
        checks = [A.check_trace(prm, res.trace, e) for e in range(4)]
        assert sum(c.quiet for c in checks) > 500
        assert all(c.turns_checked and c.quiet_short == () and c.quiet_misturned == () for c in checks)


def test_a_threshold_scaled_up_gives_t11_findings_that_the_monitor_reports() -> None:
    """The trace check's power: with the boundary threshold scaled up by 2 robots nearer the walls
    than Eq. 10's distance stay off the static branch, and the certificate shortens their steps or
    refuses their random heading; the check reports both, and the falsifier's monitor reports the
    first as a T11 finding. T10's silent robots are unaffected."""
    from encapverify.falsifier import monitors as M

    prm = _scaled("2.0")
    res = simulate(prm, [0, 1], 3000, 1, trace=True)
    tr = res.trace
    assert tr is not None
    checks = [A.check_trace(prm, tr, e) for e in range(2)]
    assert any(c.quiet_short for c in checks) and any(c.quiet_misturned for c in checks)
    assert all(c.short == () and c.misturned == () for c in checks)
    e = next(i for i, c in enumerate(checks) if c.quiet_short or c.quiet_misturned)
    first = min(checks[e].quiet_short + checks[e].quiet_misturned)
    ep = res.episodes[e]
    f = M.approach(prm, tr.positions[e], tr.headings[e], int(tr.end_step[e]), tr.encapsulated_at[e], ep.update_period,
                   ep.start_offset, episode=e, seed=1)
    assert f is not None and f.what.startswith(M.T11_WHAT) and (f.step, f.robots) == (first[0], (first[1],))
    assert M.theorems_named(f.what) == ("quiet_search",)


def _target_distance(prm: P.Params, xy: np.ndarray) -> float:
    cx, cy = (float(v) for v in prm.targets[0].center)
    return math.hypot(float(xy[0]) - cx, float(xy[1]) - cy)


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
def test_t12_in_the_annulus_only_a_fall_back_takes_a_robot_out(kernel: str) -> None:
    """T12 and R3 (docs/theory.md) on `examples/corrected.toml`, episode 19 of seed 1: no decision in
    the annulus that is not a fall-back leaves it, and three fall-backs do, each a full step of d_max
    that takes the robot farther from the target, which no attraction step can (eq8.step.worst) and no
    static step does there (its threshold does not fire so far out). Both simulator paths."""
    prm = P.load(CORRECTED)
    su = build(prm)
    res = simulate(prm, [19], 130, 1, trace=True, kernel=kernel)
    tr = res.trace
    assert tr is not None
    out = A.check_trace(prm, tr, 0)
    assert (out.annulus, out.fallbacks, out.left) == (282, 5, ())
    assert out.exits == ((121, 6), (123, 4), (125, 4))
    fast = A.check_trace(prm, tr, 0, fallbacks=False)     # the monitor's way: only the decisions that left are classified
    assert (fast.left, fast.exits, fast.fallbacks) == (out.left, out.exits, len(out.exits))
    pos = tr.positions[0]
    r_safe, r_encap = float(prm.targets[0].r_safe), float(prm.targets[0].r_encap)
    l_g = su.d_max + math.sqrt(r_safe ** 2 + su.r ** 2 - 2 * su.r * r_safe * math.cos(math.pi / 8))  # Eq. 10
    for t, r in out.exits:
        before, after = _target_distance(prm, pos[t - 1, r]), _target_distance(prm, pos[t, r])
        assert r_safe < before <= r_encap < after and before > l_g + su.r
        assert math.hypot(*(pos[t, r] - pos[t - 1, r])) == pytest.approx(su.d_max, rel=1e-12)
        assert after - before > 0.9 * su.d_max


def test_t12_check_finds_the_paper_annulus_and_the_monitor_reports_it() -> None:
    """Power of the T12 check: with `r_g^encap = 2.14`, Lemma V.5 (2)'s bound (`v5.annulus` refuted,
    premise audit.liveness.annulus violated), robots on the static branch for the target step out of
    the annulus at decisions that are not fall-backs; the falsifier's monitor reports the first as a T12
    finding, and not when T12 is left out of the theorems it checks."""
    from encapverify.falsifier import monitors as M

    text = CORRECTED.read_text()
    assert "r_encap = 2.2 " in text
    prm = P.loads(text.replace("r_encap = 2.2 ", "r_encap = 2.14 "), "narrow.toml")
    su = build(prm)
    res = simulate(prm, [0, 1, 2], 1500, 1, trace=True)
    tr = res.trace
    assert tr is not None
    checks = [A.check_trace(prm, tr, e) for e in range(3)]
    e = next(i for i, c in enumerate(checks) if c.left)
    assert A.check_trace(prm, tr, e, fallbacks=False).left == checks[e].left
    t, r = checks[e].left[0]
    pos = tr.positions[e]
    assert 2.0 < _target_distance(prm, pos[t - 1, r]) <= 2.14 < _target_distance(prm, pos[t, r])
    x, y = pos[t - 1, r]
    sx, sy = NP.sensor_points(su, np.array([x]), np.array([y]), tr.headings[e, t - 1, [r]])
    zg, gdom = NP.target_readings(su, np.ones((1, 1), dtype=bool), sx, sy)
    assert NP.triggers(su, zg, gdom, NP.boundary_readings(su, sx, sy)).trig_g[0]   # the static branch, no fall-back
    ep = res.episodes[e]
    args = (prm, pos, tr.headings[e], int(tr.end_step[e]), tr.encapsulated_at[e], ep.update_period, ep.start_offset)
    f = M.approach(*args, episode=e, theorems=("annulus_keep",))
    assert f is not None and f.what.startswith(M.T12_WHAT) and (f.step, f.robots) == (t, (r,))
    assert M.theorems_named(f.what) == ("annulus_keep",)
    g = M.approach(*args, episode=e, theorems=("target_search",))
    assert g is None or not g.what.startswith(M.T12_WHAT)


def test_t12_covers_only_its_hypotheses_and_catches_an_attraction_step_out() -> None:
    """The T12 check on its hypotheses and its attraction half. With the target moved beside the left
    wall (every premise T12 declares holds), robots reading the boundary at or above its threshold
    leave the annulus at decisions that are not fall-backs: the check does not count them (T12 does not
    cover them) and reports no violation. And a trace altered by hand, one attraction step of a robot
    in the annulus pushed out beyond r_g^encap, is caught at that decision, and the monitor reports it."""
    from encapverify.checker import check_params
    from encapverify.falsifier import monitors as M
    from encapverify.verdict import Verdict

    text = CORRECTED.read_text()
    assert "center = [10.0, 10.0]" in text
    wall = P.loads(text.replace("center = [10.0, 10.0]", "center = [2.2, 10.0]"), "wall.toml")
    from encapverify import theory

    res = check_params(wall, theory="corrected")
    declared = next(c for c in theory.CONCLUSIONS if c.id == "annulus_keep").premises
    mine = [c for c in (*res.checks, *res.audit, *res.corrected) if any(c.id == q or c.id.startswith(q + ".") for q in declared)]
    assert len(mine) >= len(declared) and all(c.verdict == Verdict.HOLDS for c in mine)
    sim = simulate(wall, [0, 1, 2, 3], 3000, 1, trace=True)
    tr = sim.trace
    assert tr is not None
    su = build(wall)
    exits_outside = 0
    for e in range(4):
        out = A.check_trace(wall, tr, e)
        assert out.left == ()
        pos, end = tr.positions[e], int(tr.end_step[e])
        d = np.hypot(pos[: end + 1, :, 0] - 2.2, pos[: end + 1, :, 1] - 10.0)
        ring = (d > 2.0) & (d <= 2.2)
        for t, r in zip(*np.nonzero(ring[:-1] & ~ring[1:]), strict=True):
            if (int(t) + 1, int(r)) not in out.exits:     # not a fall-back: the robot read the wall above its threshold
                x, y = pos[t, r]
                sx, sy = NP.sensor_points(su, np.array([x]), np.array([y]), tr.headings[e, t, [r]])
                assert NP.boundary_readings(su, sx, sy).max() >= su.env_I_safe
                exits_outside += 1
    assert exits_outside > 0

    prm = P.load(CORRECTED)
    sim = simulate(prm, [19], 110, 1, trace=True)
    tr = sim.trace
    assert tr is not None
    pos = tr.positions[0]
    g = np.array([10.0, 10.0])
    d = np.hypot(*(pos - g).transpose(2, 0, 1))
    for t in range(1, 111):
        for r in np.flatnonzero((d[t - 1] > 2.0) & (d[t - 1] <= 2.2) & (d[t] <= d[t - 1]) & (d[t] < d[t - 1])):
            altered = tr.positions.copy()
            out_dir = (pos[t - 1, r] - g) / d[t - 1, r]
            altered[0, t:, r] = g + out_dir * 2.25      # one step pushed out of the annulus, kept from then on
            cut = replace(tr, positions=altered, end_step=np.array([t]))
            chk = A.check_trace(prm, cut, 0)
            if (t, int(r)) in chk.left:
                ep = sim.episodes[0]
                f = M.approach(prm, altered[0], tr.headings[0], t, tr.encapsulated_at[0], ep.update_period, ep.start_offset,
                               episode=19, theorems=("annulus_keep",))
                assert f is not None and f.what.startswith(M.T12_WHAT) and (f.step, f.robots) == (t, (int(r),))
                return
    pytest.fail("no attraction decision in the annulus to alter")
