"""Theorem T8 (docs/theory.md) checked on traces: every hull vertex with an exterior angle of at
least 2 pi / n that is neither stopped nor on the static-avoidance branch moves at the step it
decides. The check (:mod:`encapverify.sim.hull`) is tested on known shapes and against scipy's
hull, shown to fire on a known jam outside the theorem (the worst-case certificate's grid), and
run on the corrected design from random starts and from crowds pressed against the walls."""

from __future__ import annotations

import functools
import math
from fractions import Fraction
from typing import Any

import numpy as np
import pytest

from encapverify import params as P
from encapverify import tomlwrite
from encapverify.checker import check_params
from encapverify.sim import simulate
from encapverify.sim.hull import check_trace, wide_vertices
from encapverify.sim.setup import build
from encapverify.verdict import Verdict
from tests.conftest import EXAMPLES


def _verdict(prm: P.Params, cid: str) -> Verdict:
    res = check_params(prm, theory="corrected")
    return {c.id: c for c in (*res.checks, *res.audit, *res.corrected)}[cid].verdict

CORRECTED = EXAMPLES / "corrected.toml"


def test_wide_vertices_of_known_shapes() -> None:
    # a unit square with a point inside an edge and one inside: four corners of exterior angle pi/2
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.0], [0.5, 0.5]])
    assert sorted(wide_vertices(square, 6)) == [0, 1, 2, 3]
    assert wide_vertices(square, 4).size == 0      # pi/2 = 2 pi / 4: the tie is left out
    triangle = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 1.0], [1.0, 0.2]])
    # exterior angles: 90 degrees at the origin, 180 - 14.04 at (4, 0), 90 + 14.04 at (0, 1)
    assert sorted(wide_vertices(triangle, 5)) == [0, 1, 2]   # all above 72 degrees
    assert sorted(wide_vertices(triangle, 4)) == [1, 2]      # 90 degrees is the tie
    assert sorted(wide_vertices(triangle, 3)) == [1]         # above 120 degrees
    assert list(wide_vertices(np.array([[2.0, 3.0]]), 9)) == [0]
    assert sorted(wide_vertices(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]), 3)) == [0, 2]


def test_wide_vertices_agree_with_scipy_on_random_points() -> None:
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(3)
    for trial in range(200):
        k = int(rng.integers(3, 40))
        pts = rng.normal(size=(k, 2)) * rng.uniform(0.1, 10.0)
        n = int(rng.integers(k, 64))
        hull = list(ConvexHull(pts).vertices)  # counter-clockwise
        want = set()
        for a, v in enumerate(hull):
            e1 = pts[v] - pts[hull[a - 1]]
            e2 = pts[hull[(a + 1) % len(hull)]] - pts[v]
            ext = math.acos(max(-1.0, min(1.0, float(e1 @ e2) / (np.linalg.norm(e1) * np.linalg.norm(e2)))))
            if abs(ext - 2 * math.pi / n) < 1e-6:
                break  # too near the bound for two float computations to agree: skip the sample
            if ext > 2 * math.pi / n:
                want.add(int(v))
        else:
            assert set(wide_vertices(pts, n).tolist()) == want, trial


def _grid_file(rule: str) -> P.Params:
    text = CORRECTED.read_text()
    rs = float(P.load(CORRECTED).robot.r_safe)
    pts = [[3.0 + rs * i, 3.0 + rs * j, 0.0] for i in range(3) for j in range(3)]
    text = text.replace("count = 10 ", "count = 9 ").replace("[swarm]\n", f"[swarm]\ninitial = {pts}\n", 1)
    return P.loads(text.replace('preset = "corrected"', f'preset = "corrected"\nrobot_avoidance = "{rule}"'), "grid.toml")


def test_the_check_fires_on_the_worst_case_certificates_jam() -> None:
    """The deliberately wrong controller: under the worst-case certificate nine robots on a 3 x 3
    grid at contact never move (cert.contact), so each corner, a hull vertex of exterior angle
    pi/2 >= 2 pi / 9 in open space, is a violation at every step; the corrected preset has none."""
    wrong = _grid_file("certificate")
    assert _verdict(wrong, "corrected.model") == Verdict.VIOLATED
    res = simulate(wrong, episodes=1, steps=40, seed=1, trace=True)
    assert res.trace is not None
    out = check_trace(wrong, res.trace)
    corners = {0, 2, 6, 8}
    assert {r for _, r in out.violations} == corners and len(out.violations) == 4 * 40 == out.covered
    assert out.steps == out.guaranteed == 40
    right = _grid_file("reciprocal")
    res = simulate(right, episodes=1, steps=40, seed=1, trace=True)
    assert res.trace is not None
    good = check_trace(right, res.trace)
    assert good.violations == () and good.covered >= 4 * 40


def test_the_group_check_fires_on_each_of_two_jams() -> None:
    """Two worst-case 3 x 3 grids far apart are two hearing groups. The whole swarm's hull has only
    the outer corners of the two grids; each group's hull has its own four, every one a violation
    at every step (the corollary for groups covers the inner corners too)."""
    text = CORRECTED.read_text()
    rs = float(P.load(CORRECTED).robot.r_safe)
    pts = [[3.0 + rs * i + 11.0 * g, 3.0 + rs * j, 0.0] for g in range(2) for i in range(3) for j in range(3)]
    text = text.replace("count = 10 ", "count = 18 ").replace("[swarm]\n", f"[swarm]\ninitial = {pts}\n", 1)
    wrong = P.loads(text.replace('preset = "corrected"', 'preset = "corrected"\nrobot_avoidance = "certificate"'), "grids.toml")
    res = simulate(wrong, episodes=1, steps=20, seed=1, trace=True)
    assert res.trace is not None
    from encapverify.sim.hull import hearing_groups

    groups = hearing_groups(res.trace.positions[0, 0], float(wrong.robot.beta + wrong.robot.radius))
    assert sorted(sorted(g.tolist()) for g in groups) == [list(range(9)), list(range(9, 18))]
    out = check_trace(wrong, res.trace)
    corners = {0, 2, 6, 8, 9, 11, 15, 17}
    assert {r for _, r in out.violations} == corners and len(out.violations) == 8 * 20 == out.covered
    # the whole swarm's hull has a vertex of exterior angle >= 2 pi / 18 at the four outer corners only
    assert wide_vertices(res.trace.positions[0, 0], 18).tolist() != [] and out.grouped == 4 * 20


def test_t8_on_random_starts_of_the_corrected_design() -> None:
    prm = P.load(CORRECTED)
    for cid in ("corrected.deadlock.halfplane", "corrected.boundary.below_threshold", "corrected.target.below_threshold.t1"):
        assert _verdict(prm, cid) == Verdict.HOLDS, cid
    sim = simulate(prm, episodes=6, steps=400, seed=5, trace=True)
    assert sim.trace is not None
    outs = [check_trace(prm, sim.trace, e) for e in range(6)]
    assert all(o.violations == () for o in outs)
    # covered decisions of robots that hear a boundary or a target: beyond T7's open space
    assert sum(o.covered for o in outs) > 1000 and sum(o.near for o in outs) > 500
    assert [o.steps for o in outs] == [int(e) for e in sim.trace.end_step]
    assert all(0 < o.guaranteed <= o.steps for o in outs)


def _wall_crowd(prm: P.Params) -> str:
    """Ten robots in two rows of five pressed against the bottom wall and the left wall's corner,
    at r_e^safe (1 + 1e-6) from the walls and r_r^safe (1 + 1e-6) apart."""
    rs, re = float(prm.robot.r_safe), float(prm.environment.r_safe)
    g, w = rs * (1 + 1e-6), re * (1 + 1e-6)
    pts = [[w + g * i, w + g * j, 0.7 * (i + 5 * j) + 0.1] for j in range(2) for i in range(5)]
    return f"initial = {pts}\n"


def test_t8_on_a_crowd_pressed_into_a_corner() -> None:
    prm = P.load(CORRECTED)
    text = CORRECTED.read_text().replace("[swarm]\n", "[swarm]\n" + _wall_crowd(prm), 1)
    crowd = P.loads(text, "crowd.toml")
    assert check_params(crowd).by_id("safety.initial_clearance").verdict == Verdict.HOLDS
    sim = simulate(crowd, episodes=3, steps=300, seed=2, trace=True)
    assert sim.trace is not None
    outs = [check_trace(crowd, sim.trace, e) for e in range(3)]
    assert all(o.violations == () for o in outs)
    assert sum(o.near for o in outs) > 100


def test_an_asynchronous_run_is_checked_by_its_own_schedule() -> None:
    """A file that draws update periods and offsets needs the episode's schedule; with it, T8 holds
    for the scheduled robots of the corrected design, and on the worst-case grid updated every
    second step the corners are violations exactly at the steps they decide (1, 3, 5, ...)."""
    text = CORRECTED.read_text().replace("update_period = [1]", "update_period = [1, 2]").replace(
        "start_offset = [0]", "start_offset = [0, 1]")
    prm = P.loads(text, "async.toml")
    sim = simulate(prm, episodes=2, steps=300, seed=1, trace=True)
    assert sim.trace is not None
    with pytest.raises(ValueError, match="give the episode's schedule"):
        check_trace(prm, sim.trace)
    outs = [check_trace(prm, sim.trace, e, schedule=(ep.update_period, ep.start_offset)) for e, ep in enumerate(sim.episodes)]
    assert all(o.violations == () for o in outs) and sum(o.covered for o in outs) > 100
    assert any(set(ep.update_period) == {1, 2} for ep in sim.episodes)
    wrong = _grid_file("certificate")
    grid = P.loads(tomlwrite.dumps(wrong).replace("update_period = [1]", "update_period = [2]"), "grid2.toml")
    res = simulate(grid, episodes=1, steps=20, seed=1, trace=True)
    assert res.trace is not None
    ep = res.episodes[0]
    assert set(ep.update_period) == {2} and set(ep.start_offset) == {0}
    out = check_trace(grid, res.trace, 0, schedule=(ep.update_period, ep.start_offset))
    assert {t for t, _ in out.violations} == set(range(1, 21, 2)) and len(out.violations) == 4 * 10


def test_the_falsifiers_deadlock_monitor_checks_t8_and_its_counterexample_replays() -> None:
    """In a corrected campaign the deadlock monitor also checks T8 on every episode, so a
    violation is found at its first step rather than after a 1000-step stall. On the deliberately
    wrong controller (the worst-case certificate's frozen grid) it finds one at step 1, which the
    monitor without the T8 check misses in 100 steps; the counterexample file it writes replays
    exactly, by the T8 check its record names."""
    from dataclasses import replace

    from encapverify.falsifier import counterexample as cx
    from encapverify.falsifier import monitors as M
    from encapverify.falsifier.search import evaluate
    from encapverify.falsifier.strategies import Case

    wrong = _grid_file("certificate")
    wrong = replace(wrong, simulation=replace(wrong.simulation, steps=100, episodes=1))
    case = Case(wrong, (), (), ("corrected.model",))
    ev = evaluate(case, "deadlock", kernel="numpy", theorem=True)
    assert ev.finding is not None and ev.finding.what.startswith(M.HULL_WHAT)
    assert ev.finding.step == 1 and ev.finding.robots[0] in {0, 2, 6, 8} and ev.margin == 0.0
    assert evaluate(case, "deadlock", kernel="numpy").finding is None
    cex = cx.build(wrong, ev.finding, source="grid.toml", name="grid-t8", premises_hold=False,
                   failing=("corrected.model",), description="3 x 3 grid", found_by="test", corrected=True)
    assert cex.replayed
    rp = cx.replay(P.loads(cex.text, "grid-t8.toml"))
    assert rp.exact and rp.finding is not None and rp.finding.step == 1


def test_a_threshold_scaled_up_breaks_t8_and_fails_its_premises() -> None:
    """Why the threshold premises ask ``noise.static_threshold_scale <= 1``: scaled up by 3, a robot
    pressed into a corner stays off the static branch while the boundary certificate refuses its
    outward steps, so a covered hull vertex stands still; the checker says both premises fail, and
    the falsifier does not check T8 on such a case (``theory.premises_met``)."""
    from encapverify import theory

    prm = P.load(CORRECTED)
    text = CORRECTED.read_text().replace("[swarm]\n", "[swarm]\n" + _wall_crowd(prm), 1)
    assert "static_threshold_scale = 1.0" in text
    scaled = P.loads(text.replace("static_threshold_scale = 1.0", "static_threshold_scale = 3.0"), "scaled.toml")
    for cid in ("corrected.boundary.below_threshold", "corrected.target.below_threshold.t1"):
        assert _verdict(scaled, cid) == Verdict.VIOLATED, cid
    sim = simulate(scaled, episodes=1, steps=30, seed=2, trace=True)
    assert sim.trace is not None
    assert check_trace(scaled, sim.trace).violations
    assert not theory.premises_met("hull_deadlock", ("corrected.boundary.below_threshold",))
    assert not theory.premises_met("hull_deadlock", ("corrected.target.below_threshold.t1",))
    assert theory.premises_met("hull_deadlock", ("corrected.deadlock.corridor", "corrected.deadlock.sensors")) and theory.premises_met("hull_deadlock", ())


def test_the_monitor_checks_an_episode_by_the_schedule_it_drew() -> None:
    """A file with ``update_period = [1, 2]`` draws each robot's period. The monitor checks the
    episode by the schedule it drew and finds nothing; told that every robot decides at every step
    (the deliberately wrong schedule), it reports a robot of period 2 that was not due to move."""
    from encapverify.falsifier import monitors as M

    text = CORRECTED.read_text().replace("update_period = [1]", "update_period = [1, 2]")
    prm = P.loads(text, "mixed.toml")
    sim = simulate(prm, episodes=1, steps=20, seed=1, trace=True)
    assert sim.trace is not None
    tr, n, ep = sim.trace, prm.swarm.count, sim.episodes[0]
    assert 2 in ep.update_period
    end = int(tr.end_step[0])
    chk = M.check_episode(prm, tr.positions[0], end, tr.encapsulated_at[0], ep.update_period, ep.start_offset, 20, 0,
                          ("deadlock",), headings=tr.headings[0])
    assert chk.t8 and chk.findings["deadlock"] is None
    wrong = check_trace(prm, tr, 0, schedule=((1,) * n, (0,) * n))
    assert wrong.violations and all(ep.update_period[r] == 2 for _, r in wrong.violations)


def test_the_target_premise_fails_when_a_smaller_target_sets_the_threshold() -> None:
    """With two targets of different r_g^safe, a robot below the smaller one's threshold knows
    every target only ``l_g`` of that one away, which the larger r_g^safe's certificate radius can
    exceed: the premise is violated for the smaller target and holds for the larger."""
    text = (EXAMPLES / "three-targets.toml").read_text()
    prm = P.loads(text, "three.toml")
    names = [t.name for t in prm.targets]
    assert len({t.r_safe for t in prm.targets}) == 1
    big = text.replace("[[targets]]\n", "[[targets]]\nr_safe = 4.0\nr_encap = 4.5\n", 1)
    two = P.loads(big, "two-sizes.toml")
    assert {t.r_safe for t in two.targets} == {Fraction(4), prm.targets[1].r_safe}
    first = two.targets[0].name
    assert _verdict(two, f"corrected.target.below_threshold.{first}") == Verdict.HOLDS
    for name in names[1:]:
        assert _verdict(two, f"corrected.target.below_threshold.{name}") == Verdict.VIOLATED


def test_stopped_robots_and_silent_targets_follow_the_encapsulation_step() -> None:
    """Three targets under the corrected preset, where a target is encapsulated mid-run: a robot
    stopped at step s stays put after it (checked on the trace), the stopped set and the silent
    targets start with the decision of step s + 1, and T8 holds throughout. Ignoring the stopped
    robots (a deliberately wrong variant of the check) reports false violations on the same trace."""
    from encapverify.sim import hull as H

    prm = P.with_controller_preset(P.load(EXAMPLES / "three-targets.toml"), "corrected")
    for cid in ("corrected.deadlock.halfplane", "corrected.boundary.below_threshold", "corrected.target.below_threshold.t2"):
        assert _verdict(prm, cid) == Verdict.HOLDS, cid
    sim = simulate(prm, episodes=3, steps=600, seed=4, trace=True, kernel="numpy")
    tr = sim.trace
    assert tr is not None
    done = [(e, g, int(s)) for e in range(3) for g, s in enumerate(tr.encapsulated_at[e]) if 0 <= s < int(tr.end_step[e])]
    assert done, "some target must be encapsulated before the run ends"
    su = build(prm)
    for e, g, s in done:
        assert not H.stopped_before(su, tr, e, s).any() or any(0 <= x < s for x in tr.encapsulated_at[e])
        stopped = H.stopped_before(su, tr, e, s + 1)
        assert stopped.sum() >= prm.targets[g].required
        pos = tr.positions[e]
        assert np.all(pos[s + 1:, stopped] == pos[s, stopped])      # stopped robots never move again
        assert H.emitting_before(tr, e, s)[g] and not H.emitting_before(tr, e, s + 1)[g]
    outs = [check_trace(prm, tr, e) for e in range(3)]
    assert all(o.violations == () for o in outs)
    wrong = H.stopped_before
    try:
        H.stopped_before = lambda setup, trace, episode, t: np.zeros(setup.n, dtype=bool)  # type: ignore[assignment]
        assert sum(len(check_trace(prm, tr, e).violations) for e, _, _ in done) > 0
    finally:
        H.stopped_before = wrong


def test_the_check_decides_from_the_state_before_the_step() -> None:
    """A synthetic trace of three robots: robot 0 is a hull vertex with a wide exterior angle at
    step 0 and does not move into step 1, while the other two move round it so that at step 1 it
    lies inside their hull. The check reads the hull at step 0, so it reports robot 0 at step 1."""
    from encapverify.sim.result import Trace

    text = CORRECTED.read_text().replace("count = 10 ", "count = 3 ")
    prm = P.loads(text, "three.toml")
    before = np.array([[5.0, 15.0], [9.0, 15.0], [9.0, 16.0]])   # robot 0 at the sharp vertex: 166 degrees outside
    after = np.array([[5.0, 15.0], [3.0, 15.0], [7.0, 15.0]])     # robot 0 now inside the segment between them
    assert 0 in wide_vertices(before, 3) and 0 not in wide_vertices(after, 3)
    tr = Trace(np.array([[before, after]]), np.zeros((1, 2, 3)), np.array([[10.0, 10.0]]), np.array([[-1]]),
               np.array([1]), np.array([0]), 0)
    out = check_trace(prm, tr)
    assert out.violations == ((1, 0),) and out.steps == 1


def test_the_monitor_checks_an_episode_with_start_offsets_by_its_schedule() -> None:
    from encapverify.falsifier import monitors as M

    prm = P.load(CORRECTED)
    sim = simulate(prm, episodes=1, steps=10, seed=1, trace=True)
    assert sim.trace is not None
    tr, n = sim.trace, prm.swarm.count
    chk = M.check_episode(prm, tr.positions[0], int(tr.end_step[0]), tr.encapsulated_at[0], (1,) * n, (1,) + (0,) * (n - 1),
                          10, 0, ("deadlock",), headings=tr.headings[0])
    assert chk.t8 and chk.findings["deadlock"] is None


def test_the_target_premise_is_unknown_for_targets_of_different_signals_and_needs_scale_at_most_1() -> None:
    text = (EXAMPLES / "three-targets.toml").read_text()
    assert '[[targets]]\nname = "t2"' in text
    for extra in ("beta = 7.5\n", 'signal = { law = "linear" }\n'):
        prm = P.loads(text.replace('[[targets]]\nname = "t2"', f'[[targets]]\n{extra}name = "t2"', 1), "mixed.toml")
        res = check_params(prm, theory="corrected")
        got = {c.id: c for c in res.corrected}
        for name in ("t1", "t2", "t3"):
            c = got[f"corrected.target.below_threshold.{name}"]
            assert c.verdict == Verdict.UNKNOWN and "differ in signal law or beta_g" in c.message, (extra, c)
    for scale, want in (("1.0", Verdict.HOLDS), ("0.5", Verdict.HOLDS), ("1.5", Verdict.VIOLATED), ("1.000001", Verdict.VIOLATED)):
        prm = P.loads(CORRECTED.read_text().replace("static_threshold_scale = 1.0", f"static_threshold_scale = {scale}"), "s.toml")
        for cid in ("corrected.boundary.below_threshold", "corrected.target.below_threshold.t1"):
            assert _verdict(prm, cid) == want, (scale, cid)


def test_a_corrected_campaign_checks_t8_only_on_cases_that_meet_its_premises(monkeypatch: pytest.MonkeyPatch) -> None:
    """The campaign's gate: the deadlock monitor is asked to check T8 for a case of
    ``examples/corrected.toml`` (every premise holds) and not for one of the same file with its
    thresholds scaled up by 3, which fails T8's threshold premises (a failing premise of the base
    file is allowed in its cases, but T8 says nothing there)."""
    import importlib
    from dataclasses import replace

    from encapverify.falsifier import Config, SearchSpace, campaign
    from encapverify.falsifier.strategies import violated_premises

    search = importlib.import_module("encapverify.falsifier.search")  # the module, not the package's function
    seen: list[bool] = []
    real = search.evaluate

    def spy(case, lemma, kernel=None, kinds=search.monitors.SAFETY_KINDS, theorem=False):  # type: ignore[no-untyped-def]
        seen.append(theorem)
        return real(case, lemma, kernel, kinds, theorem=theorem)

    monkeypatch.setattr(search, "evaluate", spy)
    cfg = Config(lemmas=("deadlock",), examples=2, seed=3, shards=1, episodes=1,
                 space=SearchSpace(steps=1000, perturb=False, corrected=True), kernel="numpy")
    res = campaign(P.load(CORRECTED), cfg)
    assert seen and all(seen), (res.lemmas["deadlock"].examples, [sh.stopped for sh in res.shards])
    # the summary counts the episodes checked against T8: one per example here (one episode each)
    assert res.lemmas["deadlock"].t8_episodes == res.lemmas["deadlock"].examples == 2
    assert res.lemmas["deadlock"].to_json()["t8_episodes"] == 2
    seen.clear()
    text = CORRECTED.read_text().replace("static_threshold_scale = 1.0", "static_threshold_scale = 3.0")
    scaled = P.loads(text, "scaled.toml")
    failing = violated_premises(scaled, corrected=True)
    assert failing == {"corrected.boundary.below_threshold", "corrected.target.below_threshold.t1", "corrected.target.threshold_scale"}
    res = campaign(scaled, replace(cfg, space=replace(cfg.space, allowed=failing)))   # as `falsify` builds it
    assert seen and not any(seen), (res.lemmas["deadlock"].examples, [sh.stopped for sh in res.shards])
    assert res.lemmas["deadlock"].t8_episodes == 0 < res.lemmas["deadlock"].examples


def test_the_target_premise_margin_is_a_length_and_its_repair_names_the_binding_side() -> None:
    """The margin is ``l_g (1 - 10^-6) - sqrt(T^2 + r_r^2 - 2 r_r T c)``, in the units of a length
    (recomputed here from the message's two sides); with ``beta_g`` binding the repair says to raise
    it (raising ``r_safe`` would raise the bound), with ``l_g`` binding to bring the targets'
    ``r_safe`` together."""
    import re

    res = check_params(P.load(CORRECTED), theory="corrected")
    c = {x.id: x for x in res.corrected}["corrected.target.below_threshold.t1"]
    left, right = (float(v) for v in re.findall(r"= (\d+\.\d+)", c.message)[:2])
    assert c.margin is not None and abs(c.margin - (left - right)) < 2e-7
    low = P.loads(CORRECTED.read_text().replace("beta = 8.0 ", "beta = 1.5 "), "low.toml")
    c = {x.id: x for x in check_params(low, theory="corrected").corrected}["corrected.target.below_threshold.t1"]
    assert c.verdict == Verdict.VIOLATED and c.repair is not None and "raise beta above" in c.repair
    assert "raise its r_safe" not in c.repair and c.margin is not None and -0.2 < c.margin < 0
    text = (EXAMPLES / "three-targets.toml").read_text().replace("[[targets]]\n", "[[targets]]\nr_safe = 4.0\nr_encap = 4.5\n", 1)
    two = P.loads(text, "two-sizes.toml")
    small = two.targets[1]
    c = {x.id: x for x in check_params(two, theory="corrected").corrected}[f"corrected.target.below_threshold.{small.name}"]
    assert c.verdict == Verdict.VIOLATED and c.repair is not None and "raise its r_safe towards 4" in c.repair


def test_a_heading_inside_a_wide_cone_leaves_every_other_point_behind() -> None:
    """The cones of :func:`wide_cones` are the outward normal cones: for a heading ``e`` inside both
    ends, every other point of the set lies at least ``e`` behind the perpendicular to it
    (``(q - c) . h <= -|q - c| sin(e)``, obligation hp.behind), recomputed here for random point
    sets, a segment and a single point; a heading just outside an end has some point in front."""
    from encapverify.sim.hull import inside_cone, wide_cones

    rng = np.random.default_rng(7)
    sets = [rng.uniform(0, 10, size=(k, 2)) for k in (3, 5, 12, 40)] + [np.array([[0.0, 0.0], [3.0, 4.0]]), np.array([[1.0, 2.0]])]
    checked = 0
    for pts in sets:
        wide, start, width = wide_cones(pts, 6)
        assert wide.size > 0 and np.all(width > 0)
        for v, s0, w in zip(wide, start, width, strict=True):
            e = min(0.2, w / 4)
            for frac in np.linspace(0, 1, 9):
                h = s0 + e + frac * (w - 2 * e)
                assert inside_cone(np.array([h]), np.array([s0]), np.array([w]), e * 0.999)[0]
                u = np.array([math.cos(h), math.sin(h)])
                d = np.delete(pts, v, axis=0) - pts[v]
                assert np.all(d @ u <= -np.hypot(d[:, 0], d[:, 1]) * math.sin(e) + 1e-9)
                checked += 1
            if len(pts) > 1:   # just outside the start: the neighbour along the incoming edge is in front
                h = s0 - 0.05
                u = np.array([math.cos(h), math.sin(h)])
                d = np.delete(pts, v, axis=0) - pts[v]
                assert np.max(d @ u) > 0
                assert not inside_cone(np.array([h]), np.array([s0]), np.array([w]), 0.0)[0]
    assert checked > 100


@functools.cache
def corrected_traces() -> tuple[P.Params, dict[str, tuple[Any, list[Any]]], list[Any]]:
    """The traced runs the T13 and T14 tests read (once per process): `examples/corrected.toml`, 4
    episodes of 400 steps of seed 5 on each path, with each episode's ``check_trace``; and the same
    file asynchronous (periods 1 to 3, offsets 0 to 2), 3 episodes of seed 3, checked by their
    schedules."""
    prm = P.load(CORRECTED)
    runs = {}
    for kernel in ("numpy", "numba"):
        sim = simulate(prm, episodes=4, steps=400, seed=5, trace=True, kernel=kernel)
        assert sim.trace is not None
        runs[kernel] = (sim.trace, [check_trace(prm, sim.trace, e) for e in range(4)])
    text = CORRECTED.read_text().replace("update_period = [1]", "update_period = [1, 2, 3]").replace("start_offset = [0]", "start_offset = [0, 1, 2]")
    asy = P.loads(text, "async.toml")
    sim = simulate(asy, episodes=3, steps=400, seed=3, trace=True)
    assert sim.trace is not None
    return prm, runs, [check_trace(asy, sim.trace, e, schedule=(ep.update_period, ep.start_offset))
                       for e, ep in enumerate(sim.episodes)]


def test_t13_on_the_corrected_design_and_its_premise() -> None:
    """T13 on traces of `examples/corrected.toml`: every wide vertex on the random-walk branch whose
    recomputed heading points e inside its outward cone turns to that heading and steps at least
    d_max / 8 along it, and such decisions are many (both paths, and asynchronous). Read with another
    seed's draws, or another episode's, the headings are other ones: the turns no longer match, and
    the check reports them."""
    from dataclasses import replace

    prm, runs, asy_outs = corrected_traces()
    assert _verdict(prm, "corrected.deadlock.halfplane_random") == Verdict.HOLDS
    for _trace, outs in runs.values():
        assert all(o.drawn_violations == () for o in outs) and sum(o.drawn for o in outs) > 300
    trace, outs = runs["numba"]
    other = [check_trace(prm, replace(trace, seed=6), e) for e in range(4)]
    assert sum(len(o.drawn_violations) for o in other) > 0.9 * sum(o.drawn for o in other) > 100
    shifted = check_trace(prm, replace(trace, episodes=trace.episodes + 1), 0)
    assert len(shifted.drawn_violations) > 0.9 * shifted.drawn > 20
    assert check_trace(prm, trace, 0, draws=False).drawn == 0 < outs[0].drawn
    assert all(o.drawn_violations == () for o in asy_outs) and sum(o.drawn for o in asy_outs) > 100


def _same_violations(prm: P.Params, trace: Any, steps: set[int]) -> None:
    """``check_trace`` finds T13 violations at some of ``steps`` in episode 0 of ``trace``, and its fast
    mode (``count=False``) finds exactly the violations of T8, T13 and T14 that the full check finds."""
    full, fast = check_trace(prm, trace, 0), check_trace(prm, trace, 0, count=False)
    assert {t for t, _ in full.drawn_violations} & steps
    assert (fast.violations, fast.drawn_violations, fast.attract_violations) == \
        (full.violations, full.drawn_violations, full.attract_violations)


def test_the_monitors_fast_check_finds_every_violation_of_the_full_check() -> None:
    """``check_trace(count=False)``, the falsifier's monitor, examines only the decisions that could break
    T8, T13 or T14, and finds what the full check finds: on traces read with another seed's draws, where
    most T13 decisions are violations by a full step along another heading (robots that moved), and on
    the worst-case certificate's frozen grid (robots that stood still); on steps cut short, a robot misread
    at another's point, and two targets of which one falls silent early."""
    from dataclasses import replace

    prm, runs, _ = corrected_traces()
    trace, outs = runs["numba"]
    moved = 0
    for e in range(4):
        wrong = replace(trace, seed=6)
        full, fast = check_trace(prm, wrong, e), check_trace(prm, wrong, e, count=False)
        assert (fast.violations, fast.drawn_violations, fast.attract_violations) == \
            (full.violations, full.drawn_violations, full.attract_violations)
        pos = wrong.positions[e]
        moved += sum(bool(np.any(pos[t, r] != pos[t - 1, r])) for t, r in full.drawn_violations)
        assert check_trace(prm, trace, e, count=False).steps < outs[e].steps   # with its own draws, it skips steps
    assert moved > 100
    # a short step that moved (step 1 of every robot cut to a sixteenth), and a robot misread at another's point
    pos = trace.positions.copy()
    pos[0, 1] = pos[0, 0] + (pos[0, 1] - pos[0, 0]) / 16
    _same_violations(prm, replace(trace, positions=pos), {1})
    pos = trace.positions.copy()
    pos[0, 0, 0] = pos[0, 0, 2]
    _same_violations(prm, replace(trace, positions=pos, seed=6), {1})
    # two targets, one of which falls silent early: the fast check reads only the targets still emitting
    text = CORRECTED.read_text().replace("count = 10 ", "count = 14 ").replace(
        'center = [10.0, 10.0]', 'center = [6.0, 6.0]\n\n[[targets]]\nname = "t2"\ncenter = [14.0, 14.0]')
    two = P.loads(text, "two-targets.toml")
    res = simulate(two, episodes=1, steps=600, seed=2, trace=True)
    assert res.trace is not None and sorted(res.trace.encapsulated_at[0]) == [-1, 84]
    _same_violations(two, replace(res.trace, seed=7), set(range(85, 601)))
    grid = _grid_file("certificate")
    res = simulate(grid, episodes=1, steps=200, seed=1, trace=True)
    assert res.trace is not None
    full, fast = check_trace(grid, res.trace), check_trace(grid, res.trace, count=False)
    assert full.violations and full.drawn_violations and full.attract_violations
    assert (fast.violations, fast.drawn_violations, fast.attract_violations) == \
        (full.violations, full.drawn_violations, full.attract_violations)


def test_t13_check_fires_on_the_worst_case_certificates_jam() -> None:
    """The deliberately wrong controller of the T8 test: under the worst-case certificate the 3 x 3
    grid's corners never move. Corner 0 alone hears no target (the others are within beta_g + r_r of
    it, on the attraction branch), so each of its decisions whose random heading points e inside its
    outward cone (a quarter turn wide) is a T13 violation, at the rate the draws give."""
    wrong = _grid_file("certificate")
    res = simulate(wrong, episodes=1, steps=400, seed=1, trace=True)
    assert res.trace is not None
    out = check_trace(wrong, res.trace)
    assert out.drawn_violations and len(out.drawn_violations) == out.drawn
    assert {r for _, r in out.drawn_violations} == {0}
    # 400 steps, each with a chance (pi/2 - 2 e) / (2 pi) = 0.1406, e = (63/64) pi / 9
    e = 63 / 64 * math.pi / 9
    assert 0.6 < out.drawn / (400 * (math.pi / 2 - 2 * e) / (2 * math.pi)) < 1.4
    right = _grid_file("reciprocal")
    res = simulate(right, episodes=1, steps=400, seed=1, trace=True)
    assert res.trace is not None
    assert check_trace(right, res.trace).drawn_violations == ()


def test_the_random_half_plane_premise_covers_swarms_past_the_grid() -> None:
    """T13's premise has no bound on m: 80 robots in a 30 x 30 room (H = 86, so m = 80) with
    beta_r = 1.05, where T7's premise fails (m > 63) and T13's holds; for the corrected design
    (beta_r = 1.38) it holds up to 38 robots, where T7's stops at 24 (exact, by bisection)."""
    from encapverify import halfplane as H

    text = CORRECTED.read_text().replace("count = 10 ", "count = 80 ").replace("beta = 1.38", "beta = 1.05")
    big = P.loads(text.replace("width = 20.0", "width = 30.0").replace("height = 20.0", "height = 30.0"), "big.toml")
    assert _verdict(big, "corrected.deadlock.halfplane") == Verdict.VIOLATED
    assert _verdict(big, "corrected.deadlock.halfplane_random") == Verdict.HOLDS
    d = H.design(Fraction(1, 2), Fraction(13, 10), Fraction(138, 100), Fraction(7, 100), 8, 1)
    assert H.largest_swarm(d) == H.Largest(24, False)
    assert H.largest_swarm(d, below=100, margin=H.margin_random) == H.Largest(38, False)
    assert H.margin_random(64) > 0 >= H.margin_for(64) and all(H.margin_random(k) >= H.margin_for(k) for k in range(1, 64))
