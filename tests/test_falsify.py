"""Falsification: monitors against hand-built trajectories, strategies inside the accepted region,
the broken V.2 file falsified, shrunk and replayed, exact replay, and Dask equal to one process."""

from __future__ import annotations

import io
import json
import math
import time
from dataclasses import replace
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from encapverify import params, tomlwrite
from encapverify.checker import check_params
from encapverify.cli import main
from encapverify.falsifier import Config, SearchSpace, campaign, replay
from encapverify.falsifier import monitors as M
from encapverify.falsifier.search import shard_seed, share, wilson
from encapverify.falsifier.strategies import cases, violated_premises
from encapverify.verdict import Verdict

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
CROWDED = EXAMPLES / "broken" / "safety-crowded-target.toml"


def run_cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = main(list(argv), out, err)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def reference() -> params.Params:
    return params.load(EXAMPLES / "reference.toml")


@pytest.fixture(scope="module")
def crowded_campaign() -> tuple[object, float]:
    base = params.load(CROWDED)
    cfg = Config(lemmas=("safety",), examples=4, seed=1, shards=1, episodes=2,
                 space=SearchSpace(steps=3000, allowed=violated_premises(base)))
    from encapverify.sim import simulate

    simulate(base, episodes=1, steps=2)                 # load (or compile) the kernel outside the timing
    t0 = time.perf_counter()
    result = campaign(base, cfg)
    return result, time.perf_counter() - t0


# ------------------------------------------------------------------ monitors


def _still(n: int, steps: int, spacing: float = 5.0) -> np.ndarray:
    """Robots on a row, far from everything, that never move: (steps + 1, n, 2)."""
    pos = np.zeros((steps + 1, n, 2))
    pos[:, :, 0] = 3.0 + spacing * np.arange(n)
    pos[:, :, 1] = 3.0
    return pos


def test_safety_monitor_finds_the_first_close_pair(reference: params.Params) -> None:
    pos = _still(3, 10)
    pos[4:, 1, 0] = pos[4:, 0, 0] + 1.2          # robot 1 jumps to 1.2 from robot 0 at step 4 (r_safe 1.3)
    margin, f = M.safety(reference, pos, 10, np.array([-1]))
    assert f is not None and f.step == 4 and f.robots == (0, 1)
    assert margin == pytest.approx(1.2 - 1.3)
    assert "1.200000 apart" in f.what


def test_safety_monitor_ignores_shortfalls_within_rounding(reference: params.Params) -> None:
    pos = _still(2, 3)
    pos[2:, 1, 0] = pos[2:, 0, 0] + 1.3 * (1 - 1e-9)    # short by 1.3e-9: float rounding, not a violation
    margin, f = M.safety(reference, pos, 3, np.array([-1]))
    assert f is None and margin < 0
    pos[2:, 1, 0] = pos[2:, 0, 0] + 1.3 * (1 - 1e-6)
    assert M.safety(reference, pos, 3, np.array([-1]))[1] is not None


def test_safety_monitor_boundary_and_target(reference: params.Params) -> None:
    pos = _still(2, 5)
    pos[3:, 0] = (0.95, 5.0)                      # r_e^safe = 1 from the wall x = 0
    f = M.safety(reference, pos, 5, np.array([-1]))[1]
    assert f is not None and f.step == 3 and f.robots == (0,) and "boundary" in f.what
    pos = _still(2, 5)
    pos[2:, 1] = (11.9, 10.0)                     # 1.9 from the target centre (10, 10), r_g^safe = 2
    f = M.safety(reference, pos, 5, np.array([-1]))[1]
    assert f is not None and f.step == 2 and "target t1" in f.what
    # a target encapsulated at step 1 no longer emits: not a source any more (Assumption 2)
    assert M.safety(reference, pos, 5, np.array([1]))[1] is None


def test_deadlock_monitor(reference: params.Params) -> None:
    pos = _still(3, 8)
    for t in range(1, 9):                         # robots 0 and 1 move until step 5; robot 2 never
        if t < 5:
            pos[t:, 0, 1] += 0.07
            pos[t:, 1, 1] += 0.05
    margin, f = M.deadlock(reference, pos, 8, np.array([-1]), (1, 1, 1), (0, 0, 0), hold=4)
    assert f is not None and f.step == 8 and f.robots == (0, 1, 2) and margin == 0.0
    assert "from step 5 to step 8" in f.what
    # a stall of 4 steps is no deadlock when a deadlock must last 5 (the margin still says 0)
    margin, f = M.deadlock(reference, pos, 8, np.array([-1]), (1, 1, 1), (0, 0, 0), hold=5)
    assert f is None and margin == 0.0
    # the same run cut before step 5 has no stall; two of three robots moved each step
    margin, f = M.deadlock(reference, pos, 4, np.array([-1]), (1, 1, 1), (0, 0, 0), hold=1)
    assert f is None and margin == pytest.approx(2 / 3)


def test_a_transient_stall_is_not_a_deadlock(reference: params.Params) -> None:
    """Robots that stand still for a few steps and then move again (a memoryless robot draws a
    new heading at every update) are not deadlocked; only a stall of DEADLOCK_HOLD steps is."""
    n_steps = M.DEADLOCK_HOLD + 20
    pos = _still(2, n_steps)
    for t in range(1, n_steps + 1):
        if not 10 <= t < 10 + M.DEADLOCK_HOLD - 1:          # a stall one step short of a deadlock
            pos[t:, 0, 1] += 0.07
    assert M.deadlock(reference, pos, n_steps, np.array([-1]), (1, 1), (0, 0))[1] is None
    pos = _still(2, n_steps)
    for t in range(1, 10):
        pos[t:, 0, 1] += 0.07
    f = M.deadlock(reference, pos, n_steps, np.array([-1]), (1, 1), (0, 0))[1]
    assert f is not None and f.step == 10 + M.DEADLOCK_HOLD - 1


def test_deadlock_monitor_respects_schedules_and_assumption2(reference: params.Params) -> None:
    pos = _still(2, 6)
    for t in (1, 3, 5):                           # robot 0 updates every 2nd step and moves; robot 1 every step, stuck
        pos[t:, 0, 1] += 0.07
    f = M.deadlock(reference, pos, 6, np.array([-1]), (2, 1), (0, 0), hold=1)[1]
    assert f is None                              # robot 0's latest update always moved it
    f = M.deadlock(reference, pos, 6, np.array([-1]), (1, 1), (0, 0), hold=1)[1]
    assert f is not None and f.step == 2          # synchronous: at step 2 neither moved
    # a robot that has not started yet is not stuck
    assert M.deadlock(reference, _still(2, 4), 4, np.array([-1]), (1, 1), (0, 9), hold=1)[1] is None
    # a robot stopped in the annulus after encapsulation (Assumption 2) is finished, not stuck:
    # every unfinished robot moves at every step
    pos = _still(2, 6)
    pos[:, 0] = (12.07, 10.0)                     # in t1's annulus (2 < 2.07 <= 2.14)
    for t in range(1, 7):
        pos[t:, 1, 1] += 0.07
    p1 = replace(reference, targets=(replace(reference.targets[0], required=1),))
    assert list(M.stop_steps(p1, pos, np.array([0]))) == [1, 7]
    margin, f = M.deadlock(p1, pos, 6, np.array([0]), (1, 1), (0, 0), hold=1)
    assert f is None and margin == 1.0
    margin, f = M.deadlock(p1, pos, 6, np.array([-1]), (1, 1), (0, 0), hold=1)   # never encapsulated: robot 0 counts
    assert f is None and margin == 0.5


def test_liveness_monitor_recounts_the_annulus(reference: params.Params) -> None:
    p1 = replace(reference, targets=(replace(reference.targets[0], required=1),))
    pos = _still(2, 10)
    pos[4:, 0] = (12.05, 10.0)
    margin, f = M.liveness(p1, pos, 10, np.array([4]), 10)
    assert f is None and margin == pytest.approx(0.6)
    margin, f = M.liveness(p1, pos, 10, np.array([3]), 10)      # claimed at step 3, but nobody was there
    assert f is not None and margin == -1.0 and "evidence, not proof" in f.what
    margin, f = M.liveness(p1, pos, 10, np.array([-1]), 10)
    assert f is not None and "at most 1 of n_g = 1" in f.what


def test_wilson_interval() -> None:
    lo, hi = wilson(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.27753, abs=1e-4)
    lo, hi = wilson(5, 10)
    assert lo == pytest.approx(0.23659, abs=1e-4) and hi == pytest.approx(0.76341, abs=1e-4)


def test_shards_split_examples_and_seeds() -> None:
    assert [share(10, 4, k) for k in range(4)] == [3, 3, 2, 2]
    assert share(None, 4, 0) is None
    seeds = {shard_seed(1, lemma, k) for lemma in M.LEMMAS for k in range(4)}
    assert len(seeds) == 12


def test_a_shard_with_nothing_to_draw_returns_without_setting_up(reference: params.Params) -> None:
    """A shard that no example falls to, or that starts after the campaign's deadline, returns at once:
    it does not even read the file (here not TOML at all), so a campaign of many shards stays within
    its budget. A shard with work reads it, and the bad text is refused."""
    from encapverify.errors import ParamError
    from encapverify.falsifier.search import run_shard

    cfg = Config(lemmas=("safety",), examples=2, budget=None, seed=1, shards=5, episodes=1,
                 space=SearchSpace(explore=False, schedules=False, steps=50))
    idle = run_shard("not = [toml", "x.toml", "safety", 4, cfg, None)          # share(2, 5, 4) == 0
    assert (idle.examples, idle.simulations, idle.stopped, idle.counterexample) == (0, 0, "examples", None)
    late = run_shard("not = [toml", "x.toml", "safety", 0, replace(cfg, examples=None, budget=1.0), time.time() - 1)
    assert (late.examples, late.simulations, late.stopped, late.best_margin) == (0, 0, "budget", math.inf)
    with pytest.raises(ParamError):
        run_shard("not = [toml", "x.toml", "safety", 0, cfg, None)


# ------------------------------------------------------------------ strategies


@pytest.mark.parametrize("explore", [False, True], ids=["around", "explore"])
@pytest.mark.parametrize("name", ["reference", "three-targets"])
def test_strategies_only_produce_files_check_accepts(name: str, explore: bool) -> None:
    base = params.load(EXAMPLES / f"{name}.toml")
    space = SearchSpace(explore=explore, schedules=True, steps=500)
    seen = []

    @settings(max_examples=12, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(cases(base, space, 2))
    def check(case) -> None:
        text = tomlwrite.dumps(case.params)          # the file a counterexample would be
        again = params.loads(text, "case.toml")
        res = check_params(again)
        assert res.verdict == Verdict.HOLDS, [c.id for c in res.checks if c.verdict != Verdict.HOLDS]
        assert again.swarm.initial is not None and len(again.swarm.initial) == again.swarm.count
        assert again.swarm.count >= sum(t.required for t in again.targets)
        assert again.simulation.steps in range(1, 501)
        seen.append(case)

    check()
    assert len(seen) >= 6


def _crowded_room() -> params.Params:
    """80 robots in a 22 x 22 room around one target (T7 and T8 cover them: at most 61 hull vertices)."""
    text = (EXAMPLES / "corrected.toml").read_text()
    for old, new in [("count = 10 ", "count = 80 "), ("width = 20.0", "width = 22.0"), ("height = 20.0", "height = 22.0"),
                     ("center = [10.0, 10.0]", "center = [11.0, 11.0]"), ("beta = 1.38 ", "beta = 1.05 ")]:
        assert old in text
        text = text.replace(old, new)
    return params.loads(text, "crowd.toml")


def test_the_strategies_place_a_large_swarm() -> None:
    """A large swarm is drawn, not rejected: formations are offered where they fit, and a robot with
    no safe drawn spot gets uniform tries; every start is safe in exact arithmetic."""
    from encapverify.falsifier import strategies as S

    base = _crowded_room()
    w = S._World(base)
    assert not S._ring_fits(w, 80) and S._ring_fits(w, 10)      # a ring of 80 is 33 across
    lo, hi = S._lattice_cols(w, 80, "block")
    # the safe box is 20 wide; at the widest spacing, 1.4, a row or a column holds int(20 / 1.4) + 1 = 15
    assert (lo, hi) == (math.ceil(80 / 15), 15) == (6, 15)
    assert S._lattice_cols(w, 10, "block") == (2, 10)              # a small swarm: every row length
    moved = S._into_box(w, [(0.0, 5.0), (3.0, 5.0)])          # moved to 2e-4 past r_e^safe = 1 from the wall
    assert np.allclose(moved, [(1.0002, 5.0), (4.0002, 5.0)], rtol=0, atol=1e-12) and all(w.safe(x, y, []) for x, y in moved)
    assert S._into_box(w, [(0.0, 5.0), (30.0, 5.0)]) == [(0.0, 5.0), (30.0, 5.0)]   # too wide: unchanged
    seen: list[object] = []

    @settings(max_examples=30, deadline=None, database=None, derandomize=True, suppress_health_check=list(HealthCheck))
    @given(cases(base, SearchSpace(steps=100, perturb=False), 1))
    def check(case) -> None:
        p = case.params
        assert p.swarm.count == 80 and p.swarm.initial is not None and len(p.swarm.initial) == 80
        placed: list[tuple[Fraction, Fraction]] = []
        for x, y, _h in p.swarm.initial:
            assert S.exactly_safe(p, x, y, placed)
            placed.append((x, y))
        seen.append(case)

    check()
    assert len(seen) == 30
    # a triangular lattice of the 80 drawn from the room's corner, where it sticks out, is moved in
    # and is then safe: 14 robots a row, 1.31 apart, 6 rows (below the target's r_g^safe disk)
    s = 1.31
    lattice = [((k % 14 + 0.5 * (k // 14 % 2)) * s, (k // 14) * s * math.sqrt(3) / 2) for k in range(80)]
    lo, hi = S._lattice_cols(w, 80, "hex")
    assert lo <= 14 <= hi
    moved = S._into_box(w, lattice)
    assert min(x for x, _ in moved) == pytest.approx(1.0002, abs=1e-12) == min(y for _, y in moved)
    placed: list[tuple[float, float, float]] = []
    for x, y in moved:
        assert w.safe(x, y, placed)
        placed.append((x, y, 0.0))
    assert not all(w.safe(x, y, []) for x, y in lattice)          # unmoved, it sticks out of the room


def test_fixed_strategies_keep_the_file_parameters(reference: params.Params) -> None:
    @settings(max_examples=8, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(cases(reference, SearchSpace(steps=100, perturb=False), 1))
    def check(case) -> None:
        p = case.params
        assert p.robot == reference.robot and p.environment == reference.environment
        assert p.targets == reference.targets and p.swarm.count == reference.swarm.count
        assert check_params(p).verdict == Verdict.HOLDS

    check()


@pytest.mark.parametrize("kind", ["block", "hex", "ring"])
def test_crowded_starts_put_the_swarm_in_its_formation_just_above_r_safe(reference: params.Params, kind: str) -> None:
    """The crowded formations: every robot a lattice (or ring) step from a neighbour, spacing
    between r_r^safe + 1e-4 and r_r^safe + 0.1 after rounding, the start accepted by the checker,
    and the formation's own geometry recomputed from the positions: a square lattice (at most four
    neighbours at the spacing, all at right angles), a triangular one (at most six, at multiples of
    60 degrees), a ring (every robot equally far from the centre, two neighbours at the spacing)."""
    from hypothesis import find

    case = find(cases(reference, SearchSpace(steps=100, perturb=False), 1), lambda c: c.placements[0] == kind,
                settings=settings(max_examples=2000, database=None, suppress_health_check=list(HealthCheck)))
    n = reference.swarm.count
    assert set(case.placements) == {kind} and len(case.placements) == n
    pts = np.array([[float(v) for v in row[:2]] for row in case.params.swarm.initial])
    d = np.sqrt(((pts[:, None] - pts[None]) ** 2).sum(-1)) + np.eye(len(pts)) * 1e9
    rs = float(reference.robot.r_safe)
    nearest = d.min(axis=1)
    assert np.all(nearest >= rs + 1e-4) and np.all(nearest <= rs + 0.1 + 2e-4)
    assert check_params(case.params).verdict == Verdict.HOLDS
    spacing = float(np.median(nearest))
    near = d <= spacing + 3e-4                      # neighbours at the formation's spacing (rounding: 1e-4)
    if kind == "ring":
        centre = pts.mean(axis=0)
        radius = np.hypot(*(pts - centre).T)
        assert np.ptp(radius) < 3e-4 and np.allclose(radius, spacing / (2 * math.sin(math.pi / n)), atol=3e-4)
        assert np.all(near.sum(axis=1) == 2)
        return
    unit = 90 if kind == "block" else 60
    assert near.sum(axis=1).max() <= 360 // unit
    for i in range(n):
        js = np.flatnonzero(near[i])
        ang = np.degrees(np.arctan2(pts[js, 1] - pts[i, 1], pts[js, 0] - pts[i, 0]))
        for a in ang:
            off = (ang - a) % unit
            assert np.all(np.minimum(off, unit - off) < 0.05), (kind, i, ang)


def test_strategies_on_a_broken_file_break_only_what_the_file_breaks() -> None:
    base = params.load(CROWDED)
    allowed = violated_premises(base)
    assert allowed == {"safety.influence.robot", "deadlock.beta_r_lower"}

    @settings(max_examples=10, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(cases(base, SearchSpace(steps=100, allowed=allowed), 1))
    def check(case) -> None:
        res = check_params(params.loads(tomlwrite.dumps(case.params), "case.toml"))
        assert {c.id for c in res.checks if c.verdict != Verdict.HOLDS} <= allowed

    check()


def test_a_corrected_campaign_draws_only_inside_the_corrected_premises() -> None:
    """With the corrected preset, --explore draws stay inside both theories' premises (every one
    decided exactly on the case as written to disk), and at least 7 sensors; the paper's region
    (the same draws without ``corrected``) has cases the corrected theory rejects, so the filter
    is what keeps them out."""
    from encapverify.api import falsify_config

    base = params.with_controller_preset(params.load(EXAMPLES / "corrected.toml"), "corrected")
    config = falsify_config(base, lemma="deadlock", examples=1, explore=True)
    assert config.space.corrected and config.space.allowed == frozenset()
    sensors: set[int] = set()

    @settings(max_examples=12, deadline=None, database=None, derandomize=True, suppress_health_check=list(HealthCheck))
    @given(cases(base, replace(config.space, steps=50), 1))
    def inside(case) -> None:
        prm = params.loads(tomlwrite.dumps(case.params), "case.toml")
        res = check_params(prm)
        bad = {c.id for c in (*res.checks, *res.audit, *res.corrected)
               if c.verdict != Verdict.HOLDS and not c.id.startswith("corrected.open.")}
        assert bad == set(), bad
        sensors.add(len(prm.robot.sensor_angles_deg))

    inside()
    assert sensors and min(sensors) >= 7
    outside: list[frozenset[str]] = []

    @settings(max_examples=40, deadline=None, database=None, derandomize=True, suppress_health_check=list(HealthCheck))
    @given(cases(base, replace(config.space, steps=50, corrected=False), 1))
    def paper_region(case) -> None:
        outside.append(violated_premises(case.params, corrected=True))

    paper_region()
    assert any("corrected.deadlock.sensors" in v for v in outside), outside


def test_a_corrected_campaign_asks_only_for_the_premises_of_the_conclusions_its_lemma_attacks(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """``examples/corrected.toml`` with 30 robots fails only ``corrected.deadlock.halfplane``
    (its largest swarm is 24, docs/theory.md T7), a premise of the deadlock conclusions and not
    of the safety theorems, and the liveness premise ``corrected.liveness.ring`` (R5): a safety campaign of the corrected preset on the file's own values
    draws its cases and counts them against the corrected theory, and its counterexample files
    would say so. Wrong variant: with the safety lemma bound by every corrected premise (the
    former filter), no case can be drawn at all."""
    from encapverify import theory
    from encapverify.falsifier import counterexample as cx
    from encapverify.falsifier.strategies import describe_space

    base = params.loads((EXAMPLES / "corrected.toml").read_text().replace("count = 10 ", "count = 30 "), "crowd30.toml")
    assert violated_premises(base, corrected=True) == {"corrected.deadlock.halfplane", "corrected.liveness.ring.t1"}
    assert violated_premises(base, corrected=True, conclusions=theory.ATTACKS["safety"]) == frozenset()
    assert violated_premises(base, corrected=True, conclusions=theory.ATTACKS["deadlock"]) == {"corrected.deadlock.halfplane"}
    assert violated_premises(base, corrected=False) == frozenset()
    with pytest.raises(ValueError, match="unknown conclusion 'nope'"):
        violated_premises(base, corrected=True, conclusions=("nope",))
    assert theory.ATTACKS["liveness"] == tuple(c.id for c in theory.CONCLUSIONS)

    space = SearchSpace(steps=20, perturb=False, corrected=True)
    cfg = Config(lemmas=("safety",), examples=1, seed=3, shards=1, episodes=1, space=space, kernel="numpy")
    result = campaign(base, cfg)
    assert result.premises_hold and result.failing_premises == ()
    assert result.lemmas["safety"].examples == 1 and result.shards[0].stopped != "unsatisfiable"
    assert describe_space(space, ("safety", "deadlock"))["conclusions"] == {
        "safety": ["robot_safety", "boundary_safety", "target_safety"],
        "deadlock": ["pair_deadlock", "crowd_deadlock", "hull_deadlock", "hull_motion", "attract_motion", "deadlock"]}
    assert describe_space(replace(space, corrected=False), ("safety",))["conclusions"] == {}
    finding = M.Finding("safety", 0, 1, (0, 1), "two robots 1.2 apart", -0.1)
    head = cx.header("safety", "crowd30.toml", True, (), finding, corrected=True)
    assert "robot_safety, boundary_safety, target_safety, holds for this file" in head

    monkeypatch.setitem(theory.ATTACKS, "safety", theory.ATTACKS["liveness"])
    wrong = campaign(base, cfg)
    assert not wrong.premises_hold and wrong.lemmas["safety"].examples == 0
    assert wrong.shards[0].stopped == "unsatisfiable"


# ------------------------------------------------------------------ the broken V.2 file


def test_broken_v2_file_is_falsified_shrunk_and_replays(crowded_campaign, tmp_path: Path) -> None:
    result, seconds = crowded_campaign
    assert seconds < 60
    s = result.lemmas["safety"]
    assert s.falsified and s.simulations_to_first is not None and s.best_margin < 0
    assert not result.premises_hold and "safety.influence.robot" in result.failing_premises
    ce = next(sh.counterexample for sh in result.shards if sh.counterexample is not None)
    cex = params.loads(ce.text, "ce.toml")
    assert cex.swarm.count <= 3 and cex.swarm.initial is not None
    assert cex.counterexample is not None
    rec = dict(cex.counterexample)
    assert rec["lemma"] == "safety" and rec["step"] == cex.simulation.steps
    assert "A counterexample is expected here" in ce.text
    # replay: the recorded violation recurs at the same step between the same robots
    path = tmp_path / "ce.toml"
    path.write_text(ce.text)
    code, out, _ = run_cli("replay", str(path))
    assert code == 1 and "recurs exactly" in out
    # and an independent look at the trace: the recorded robots really are too close
    rp = replay(params.load(path))
    tr = rp.trace
    i, j = rec["robots"] if len(rec["robots"]) == 2 else (rec["robots"][0], None)
    if j is not None:
        d = math.hypot(*(tr.positions[0, rec["step"], i] - tr.positions[0, rec["step"], j]))
        assert d < float(cex.robot.r_safe)
    else:
        assert rp.check.margins["safety"] < 0


def test_replay_is_exact_across_runs_and_kernels(crowded_campaign) -> None:
    result, _ = crowded_campaign
    ce = next(sh.counterexample for sh in result.shards if sh.counterexample is not None)
    cex = params.loads(ce.text, "ce.toml")
    a = replay(cex)
    b = replay(cex)
    c = replay(cex, kernel="numpy")
    assert a.exact and b.exact and c.exact
    assert np.array_equal(a.trace.positions, b.trace.positions)
    assert np.array_equal(a.trace.positions, c.trace.positions)
    assert a.finding == c.finding


def test_replay_reports_a_violation_that_no_longer_happens(crowded_campaign, tmp_path: Path) -> None:
    result, _ = crowded_campaign
    ce = next(sh.counterexample for sh in result.shards if sh.counterexample is not None)
    cex = params.loads(ce.text, "ce.toml")
    assert cex.counterexample is not None
    if len(dict(cex.counterexample)["robots"]) != 2:
        pytest.fail("expected a robot-robot counterexample in the disk-shaped broken file")
    # with beta_r = 1.38 (the reference value) the robots read each other and keep apart
    fixed = replace(cex, robot=replace(cex.robot, beta=Fraction("1.38")))
    path = tmp_path / "fixed.toml"
    path.write_text(tomlwrite.dumps(fixed))
    code, out, _ = run_cli("replay", str(path), "--format", "json")
    data = json.loads(out)
    assert code == 0 and data["recurs"] is False and data["found"] is None


def test_replay_needs_a_counterexample_table(tmp_path: Path) -> None:
    code, _, err = run_cli("replay", str(EXAMPLES / "reference.toml"))
    assert code == 2 and "no [counterexample] table" in err


# ------------------------------------------------------------------ the command


def test_falsify_json_follows_the_interface(tmp_path: Path) -> None:
    code, out, _ = run_cli("falsify", str(CROWDED), "--lemma", "safety", "--examples", "2", "--shards", "1",
                           "--out", str(tmp_path / "ce"), "--format", "json")
    data = json.loads(out)
    assert code == 1
    s = data["lemmas"]["safety"]
    assert set(s) >= {"falsified", "examples", "simulations_to_first", "best_margin", "counterexamples"}
    assert s["falsified"] is True and isinstance(s["simulations_to_first"], int)
    assert s["counterexamples"] and all(Path(p).exists() for p in s["counterexamples"])
    assert data["premises_hold"] is False


def test_falsify_with_nothing_found_exits_0(tmp_path: Path) -> None:
    code, out, _ = run_cli("falsify", str(EXAMPLES / "reference.toml"), "--lemma", "deadlock", "--examples", "2",
                           "--shards", "1", "--steps", "1000", "--out", str(tmp_path / "ce"))
    assert code == 0, out
    assert "deadlock" in out and "premises: every check holds" in out
    assert not (tmp_path / "ce").exists()


def test_a_campaign_counts_the_starts_it_drew(tmp_path: Path) -> None:
    """``starts`` and ``largest_swarm`` in the JSON and the text: every example counted once, the
    shards' counts summed, and a one-robot file (no formation fits one robot) only ``free``."""
    code, out, _ = run_cli("falsify", str(EXAMPLES / "reference.toml"), "--lemma", "deadlock", "--examples", "12",
                           "--shards", "2", "--steps", "1000", "--episodes", "1", "--fixed", "--seed", "4",
                           "--out", str(tmp_path / "ce"), "--format", "json")
    s = json.loads(out)["lemmas"]["deadlock"]
    assert code == 0 and sum(s["starts"].values()) == s["examples"] == 12 and list(s["starts"]) == ["free", "block", "hex", "ring", "edge"]
    assert s["largest_swarm"] == params.load(EXAMPLES / "reference.toml").swarm.count   # --fixed keeps the robot count
    one = tmp_path / "one.toml"
    text = (EXAMPLES / "reference.toml").read_text()
    one.write_text(text.replace("count = 10 ", "count = 1 ").replace("required = 6 ", "required = 1 "))
    code, out, _ = run_cli("falsify", str(one), "--lemma", "deadlock", "--examples", "4", "--shards", "1", "--steps", "1000",
                           "--episodes", "1", "--fixed", "--out", str(tmp_path / "ce1"))
    assert code == 0 and "starts of the deadlock examples: free 4, block 0, hex 0, ring 0, edge 0; up to 1 robots" in out


@pytest.mark.parametrize("argv", [["--examples", "0"], ["--budget", "-1"], ["--explore", "--fixed"]])
def test_falsify_bad_input_exits_2(argv: list[str], tmp_path: Path) -> None:
    code, _, _ = run_cli("falsify", str(EXAMPLES / "reference.toml"), *argv, "--out", str(tmp_path))
    assert code == 2


def test_falsify_missing_file_exits_2(tmp_path: Path) -> None:
    code, _, err = run_cli("falsify", str(tmp_path / "nope.toml"))
    assert code == 2 and "no such file" in err


# ------------------------------------------------------------------ Dask


@pytest.mark.slow
def test_two_worker_dask_cluster_gives_the_same_campaign() -> None:
    base = params.load(CROWDED)
    cfg = Config(lemmas=("safety", "deadlock"), examples=4, seed=3, shards=2, episodes=1,
                 space=SearchSpace(steps=300, allowed=violated_premises(base)))
    one = campaign(base, cfg)
    two = campaign(base, cfg, workers=2)
    a, b = one.to_json(), two.to_json()
    for d in (a, b):
        d.pop("seconds")
        d.pop("workers")
        for lm in d["lemmas"].values():  # wall-clock times differ from run to run; the search does not
            assert lm.pop("seconds_to_first") is None or lm["simulations_to_first"] is not None
    assert a == b
    assert a["lemmas"]["safety"]["simulations"] > 0 and a["lemmas"]["deadlock"]["simulations"] > 0

    def texts(c: object) -> list[str | None]:
        return [s.counterexample.text if s.counterexample else None for s in c.shards]  # type: ignore[attr-defined]

    assert texts(one) == texts(two)
    assert any(t is not None for t in texts(one))
    assert two.workers == 2


# ------------------------------------------------------------------ replay narrative


@pytest.mark.parametrize("rule", ["both_sides", "sensor", "preset"])
def test_narrative_states_the_on_sensor_rule_in_force(reference: params.Params, rule: str) -> None:
    from encapverify.falsifier.counterexample import sensing
    from encapverify.params import Controller

    ctl = dict(reference.controller.values)
    if rule == "preset":
        ctl.pop("on_sensor", None)                       # the paper preset's rule must be read: sensor
        rule = "sensor"
    else:
        ctl["on_sensor"] = rule
    prm = replace(reference, controller=Controller(tuple(sorted(ctl.items()))), swarm=replace(reference.swarm, count=2))
    pos = np.array([[[6.0, 10.0], [6.0, 11.2]]] * 2)     # robot 1 straight ahead of sensor 3 of robot 0
    enc = np.full(len(prm.targets), -1)
    on = np.array([[0.0, 0.0], [math.pi / 2, 0.0]])      # robot 0 turns onto sensor 3 (90 deg, p = 8)
    text = sensing(prm, pos, on, enc, 1, 0)
    if rule == "sensor":
        assert "sensor 3's own direction, so that sensor's robot reading" in text and "alone bounds its step" in text
        assert "both bracketing" not in text
    else:
        assert "both bracketing pairs, sensors 2 and 3" in text and "sensors 3 and 4" in text
        assert "alone" not in text
    beside = on.copy()
    beside[1, 0] += 1e-9                                 # strictly inside the sector of sensors 3 and 4
    text = sensing(prm, pos, beside, enc, 1, 0)
    assert "lies between sensors 3 and 4" in text and "own direction" not in text
    below = on.copy()
    below[1, 0] = np.nextafter(math.pi / 2, 0.0)         # an ulp short still counts as on sensor 3
    assert "sensor 3's own direction" in sensing(prm, pos, below, enc, 1, 0)


def test_narrative_names_the_certificates_under_the_corrected_preset() -> None:
    """A corrected controller's step is SafeStep's, not Eq. 14's: the narrative says which certificates
    bounded it, and does not speak of DistAvoDynObs or bracketing pairs."""
    from encapverify.falsifier.counterexample import sensing

    prm = params.load(EXAMPLES / "corrected.toml")
    prm = replace(prm, swarm=replace(prm.swarm, count=2))
    pos = np.array([[[6.0, 10.0], [6.0, 11.4]]] * 2)
    enc = np.full(len(prm.targets), -1)
    head = np.array([[0.0, 0.0], [math.pi / 2, 0.0]])
    text = sensing(prm, pos, head, enc, 1, 0, others=[1])
    assert "reciprocal robot certificate, the boundary certificate and the target certificate passed (SafeStep" in text
    assert "Eq. 14" not in text and "bracketing" not in text and "robot 1 was at bearing 90.0 deg" in text


def test_safety_monitor_attacks_only_the_kinds_asked() -> None:
    """A boundary violation is found with every kind monitored and ignored when only robots are."""
    monitors = M
    prm = params.load(EXAMPLES / "reference.toml")
    rs_e = float(prm.environment.r_safe)
    # two robots far apart; robot 0 steps from 2 r_e^safe to half of r_e^safe from the wall y = 0
    pos = np.array([[[5.0, 2 * rs_e], [15.0, 10.0]], [[5.0, 0.5 * rs_e], [15.0, 10.0]]])
    enc = np.full(len(prm.targets), -1)
    m_all, f_all = monitors.safety(prm, pos, 1, enc)
    assert f_all is not None and f_all.step == 1 and "boundary" in f_all.what
    m_rob, f_rob = monitors.safety(prm, pos, 1, enc, kinds=("robot",))
    assert f_rob is None and m_rob > 0
    assert m_all == pytest.approx(-0.5 * rs_e)


def test_falsify_rejects_an_unknown_kind(tmp_path: Path) -> None:
    code, _, err = run_cli("falsify", str(EXAMPLES / "reference.toml"), "--kind", "robot,wall", "--examples", "1", "--out", str(tmp_path))
    assert code == 2 and "'wall': choose one or more of robot, target, boundary" in err and not any(tmp_path.iterdir())


def test_a_kind_given_twice_counts_once() -> None:
    """As with --conclusions, a repeated name adds nothing."""
    from encapverify.commands._args import safety_kinds

    assert safety_kinds("robot, robot,target") == ("robot", "target")


def test_falsify_refuses_kind_for_a_lemma_without_clearances(tmp_path: Path) -> None:
    """--kind narrows a safety campaign; with --lemma deadlock or liveness it would be ignored, so it
    is refused before any work, naming what to do (with --lemma safety or all it is taken)."""
    for lemma in ("deadlock", "liveness"):
        out, err = io.StringIO(), io.StringIO()
        code = main(["falsify", str(EXAMPLES / "reference.toml"), "--lemma", lemma, "--kind", "robot", "--examples", "1",
                     "--out", str(tmp_path)], out, err)
        assert code == 2 and f"--kind robot: it chooses the clearances a safety campaign attacks, and --lemma {lemma} attacks none" in err.getvalue()
        assert not any(tmp_path.iterdir())
    out, err = io.StringIO(), io.StringIO()
    code = main(["falsify", str(EXAMPLES / "reference.toml"), "--lemma", "safety", "--kind", "robot", "--examples", "1",
                 "--shards", "1", "--steps", "50", "--episodes", "1", "--fixed", "--out", str(tmp_path), "--format", "json"], out, err)
    assert code in (0, 1) and json.loads(out.getvalue())["safety_kinds"] == ["robot"]


def test_a_lemma_no_case_could_be_drawn_for_says_so_in_both_formats(tmp_path: Path) -> None:
    """Two sensors 180 degrees apart: no design --explore draws meets the corrected premises, so
    every deadlock shard stops `unsatisfiable` with no example; the JSON says so per shard (valid
    against its schema), the text warns that the campaign is no evidence for the lemma, and the
    exit status is 3 (no evidence), not 0 (nothing falsified)."""
    from jsonschema import Draft202012Validator

    text = (EXAMPLES / "corrected.toml").read_text().replace("sensors = 8 ", "sensor_angles_deg = [0, 180] ", 1)
    f = tmp_path / "two.toml"
    f.write_text(text)
    argv = ["falsify", str(f), "--controller", "corrected", "--explore", "--lemma", "deadlock", "--examples", "4",
            "--steps", "1000", "--out", str(tmp_path / "cx")]
    out, err = io.StringIO(), io.StringIO()
    assert main([*argv, "--format", "json"], out=out, err=err) == 3
    doc = json.loads(out.getvalue())
    schema = json.loads((EXAMPLES.parent / "docs" / "schemas" / "falsify.schema.json").read_text())
    assert not list(Draft202012Validator(schema).iter_errors(doc))
    dead = doc["lemmas"]["deadlock"]
    assert dead["examples"] == 0 and dead["shards_stopped"] == ["unsatisfiable"] * 4
    out = io.StringIO()
    assert main(argv, out=out, err=io.StringIO()) == 3
    said = " ".join(out.getvalue().split())
    assert "no case inside the accepted region could be drawn for deadlock" in said and "no evidence for it" in said
    assert "try --explore" not in said


# ------------------------------------------------------------------ a deadlock hunt needs DEADLOCK_HOLD steps


def test_deadlock_runs_are_drawn_at_least_a_deadlock_long(reference: params.Params) -> None:
    """A deadlock is a stall of ``DEADLOCK_HOLD`` steps: the strategy gives a run at least
    ``min_steps`` steps (a shorter one could never show a deadlock), and a budget below that keeps
    the whole budget."""
    seen: list[int] = []

    @settings(max_examples=30, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(cases(reference, SearchSpace(steps=3000, perturb=False, min_steps=M.DEADLOCK_HOLD), 1))
    def check(case) -> None:
        seen.append(case.params.simulation.steps)

    check()
    assert min(seen) >= M.DEADLOCK_HOLD and max(seen) == 3000

    @settings(max_examples=5, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(cases(reference, SearchSpace(steps=300, perturb=False, min_steps=M.DEADLOCK_HOLD), 1))
    def short(case) -> None:
        assert case.params.simulation.steps == 300

    short()


def test_the_deadlock_search_asks_for_runs_a_deadlock_long(monkeypatch: pytest.MonkeyPatch) -> None:
    from encapverify.falsifier import search

    spaces: dict[str, SearchSpace] = {}
    real = search.cases

    def spy(base, space, episodes):
        spaces[space.min_steps] = space
        return real(base, space, episodes)

    monkeypatch.setattr(search, "cases", spy)
    base = params.load(EXAMPLES / "corrected.toml")
    cfg = Config(lemmas=("safety", "deadlock"), examples=1, seed=1, shards=1, episodes=1,
                 space=SearchSpace(steps=1000, allowed=violated_premises(base, corrected=True), corrected=True),
                 kernel="numpy")
    campaign(base, cfg)
    assert set(spaces) == {1, M.DEADLOCK_HOLD}


def test_a_deadlock_hunt_shorter_than_a_deadlock_is_refused(tmp_path: Path) -> None:
    code, _, err = run_cli("falsify", str(EXAMPLES / "corrected.toml"), "--lemma", "deadlock", "--steps", "500",
                           "--out", str(tmp_path / "cx"))
    assert code == 2 and "--steps 500" in err and "stall of 1000 consecutive steps" in err and "--steps 1000 or more" in err
    short = tmp_path / "short.toml"
    text = (EXAMPLES / "corrected.toml").read_text()
    assert "steps = 3000" in text
    short.write_text(text.replace("steps = 3000", "steps = 400"))
    line = 1 + text.split("steps = 3000")[0].count("\n")
    code, _, err = run_cli("falsify", str(short), "--lemma", "deadlock", "--out", str(tmp_path / "cx"))
    assert code == 2 and f"{short}:{line}: simulation.steps: 400:" in err and "raise it to 1000 or more" in err
    assert not (tmp_path / "cx").exists()
    from encapverify.api import falsify_config
    from encapverify.errors import UsageError

    with pytest.raises(UsageError, match=r"short\.toml: simulation\.steps = 400: a deadlock is a stall of 1000"):
        falsify_config(params.load(short), lemma="deadlock")
    with pytest.raises(UsageError, match="^steps = 999: a deadlock is a stall of 1000"):
        falsify_config(params.load(EXAMPLES / "corrected.toml"), lemma="deadlock", steps=999)
    assert falsify_config(params.load(short)).lemmas == ("safety", "liveness")
    assert falsify_config(params.load(short), steps=1000).lemmas == ("safety", "deadlock", "liveness")
    code, out, err = run_cli("falsify", str(EXAMPLES / "corrected.toml"), "--steps", "300", "--examples", "1",
                             "--shards", "1", "--kernel", "numpy", "--format", "json", "--out", str(tmp_path / "cx"))
    assert code in (0, 1) and "warning: a deadlock is a stall of 1000" in err and "does not attack deadlock" in err
    assert set(json.loads(out)["lemmas"]) == {"safety", "liveness"}


def test_exactly_safe_allows_ties_and_refuses_a_ten_thousandth_closer() -> None:
    """The exact start check of the ``edge`` formation: a robot exactly r_e^safe from a wall and
    exactly r_r^safe from a neighbour is safe (Lemma V.2 (2) allows ties); 1e-4 closer to either
    is not; on a disk the circle counts, and a target centre r_g^safe away is a tie too."""
    from encapverify.falsifier.strategies import exactly_safe

    base = params.load(EXAMPLES / "corridor.toml")      # 20 x 20, r_e^safe 1, r_r^safe 3/2, target (10, 4), r_g^safe 2
    one, eps = Fraction(1), Fraction(1, 10**4)
    assert exactly_safe(base, one, Fraction(17), [(one + Fraction(3, 2), Fraction(17))])
    assert not exactly_safe(base, one - eps, Fraction(17), [])
    assert not exactly_safe(base, one, Fraction(17), [(one + Fraction(3, 2) - eps, Fraction(17))])
    assert not exactly_safe(base, Fraction(19) + eps, Fraction(17), [])
    assert exactly_safe(base, Fraction(10), Fraction(6), []) and not exactly_safe(base, Fraction(10), Fraction(6) - eps, [])
    disk = params.load(EXAMPLES / "corrected-disk.toml")
    assert disk.environment.radius is not None
    edge = disk.environment.radius - disk.environment.r_safe
    assert exactly_safe(disk, edge, Fraction(0), []) and not exactly_safe(disk, edge + eps, Fraction(0), [])


def _edge_case(base: params.Params, predicate, examples: int = 6000):
    """The first edge start that meets ``predicate``, searched from a fixed seed (so the test does
    not depend on the run's randomness), not shrunk."""
    from hypothesis import Phase, find

    return find(cases(base, SearchSpace(steps=1000, perturb=False), 1),
                lambda c: c.placements[0] == "edge" and predicate(c),
                settings=settings(max_examples=examples, database=None, derandomize=True, phases=[Phase.generate],
                                  suppress_health_check=list(HealthCheck)))


@pytest.mark.parametrize("name", ["corrected.toml", "corrected-hexagon.toml", "corrected-disk.toml"])
def test_edge_starts_put_the_swarm_against_a_wall(name: str) -> None:
    """The ``edge`` formation on a rectangle, a hexagon and a disk, recomputed from the positions:
    the robot nearest the boundary is r_e^safe plus at most 0.1 from it, every robot's nearest
    neighbour r_r^safe plus at most 0.1 away, and the start is accepted by the checker's exact
    initial-clearance premise."""
    from encapverify.falsifier.strategies import _World

    base = params.load(EXAMPLES / name)
    case = _edge_case(base, lambda c: True)
    w = _World(case.params)
    pts = np.array([[float(v) for v in row[:2]] for row in case.params.swarm.initial])
    assert len(pts) == base.swarm.count and set(case.placements) == {"edge"}
    wall = min(w.boundary(x, y) for x, y in pts)
    assert w.re - 1e-9 <= wall <= w.re + 0.1 + 2e-4
    d = np.sqrt(((pts[:, None] - pts[None]) ** 2).sum(-1)) + np.eye(len(pts)) * 1e9
    assert np.all(d.min(axis=1) >= w.rs - 1e-9) and np.all(d.min(axis=1) <= w.rs + 0.1 + 3e-4)
    assert check_params(case.params).by_id("safety.initial_clearance").verdict == Verdict.HOLDS


def test_edge_starts_draw_the_chain_across_parallel_walls_and_it_never_moves() -> None:
    """On examples/corridor.toml (20 = 2 r_e^safe + 12 r_r^safe) the formation draws the chain of
    docs/theory.md R1 at exact contact: 13 robots on one line along a wall's normal, each
    neighbour exactly r_r^safe away and both ends exactly r_e^safe from their walls, none within
    beta_g + r_r of the target (recomputed in rationals). Simulated with the corrected controller,
    no robot of it moves in 1000 steps, every one a deadlock step."""
    from encapverify.sim import simulate

    base = params.load(EXAMPLES / "corridor.toml")
    rs, re = base.robot.r_safe, base.environment.r_safe
    (tx, ty), hear = base.targets[0].center, base.targets[0].beta + base.robot.radius
    side = base.environment.width
    assert side == base.environment.height == 2 * re + 12 * rs

    def spans(c) -> bool:
        pts = [(p[0], p[1]) for p in c.params.swarm.initial]
        for axis in (0, 1):
            if len({p[1 - axis] for p in pts}) == 1:     # one line along this axis
                line = sorted(p[axis] for p in pts)
                steps = {b - a for a, b in zip(line, line[1:], strict=False)}
                return (steps == {rs} and line[0] == re and line[-1] == side - re
                        and all((x - tx) ** 2 + (y - ty) ** 2 >= hear * hear for x, y in pts))
        return False

    case = _edge_case(base, spans)
    assert check_params(case.params).by_id("safety.initial_clearance").verdict == Verdict.HOLDS
    res = simulate(case.params, 1, 1000, seed=3, trace=True, kernel="numpy")
    assert res.trace is not None
    assert not (np.abs(np.diff(res.trace.positions[0], axis=0)).sum(axis=-1) > 0).any()
    assert res.episodes[0].deadlock_steps == 1000 and res.episodes[0].collision_total == 0


def test_edge_starts_draw_the_chain_on_a_disks_diameter_and_it_never_moves() -> None:
    """On a disk whose diameter is 2 r_e^safe + 12 r_r^safe long (docs/theory.md R1, dead.diameter)
    the formation draws 13 robots on a diameter at exact contact, both ends exactly r_e^safe from the
    circle, none within beta_g + r_r of the target (recomputed in rationals); simulated with the
    corrected controller, none moves in 500 steps."""
    from encapverify.sim import simulate
    from tests.test_corridor import disk_text

    base = params.loads(disk_text(), "disk.toml")
    assert base.environment.radius is not None
    rho2, rs2 = (base.environment.radius - base.environment.r_safe) ** 2, base.robot.r_safe ** 2
    (tx, ty), hear = base.targets[0].center, base.targets[0].beta + base.robot.radius

    def diameter(c) -> bool:
        pts = sorted((p[0], p[1]) for p in c.params.swarm.initial)
        return ({(b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2 for a, b in zip(pts, pts[1:], strict=False)} == {rs2}
                and {x * x + y * y for x, y in (pts[0], pts[-1])} == {rho2}
                and all((x - tx) ** 2 + (y - ty) ** 2 >= hear * hear for x, y in pts))

    case = _edge_case(base, diameter)
    res = simulate(case.params, 1, 500, seed=5, trace=True, kernel="numpy")
    assert res.trace is not None
    assert not (np.abs(np.diff(res.trace.positions[0], axis=0)).sum(axis=-1) > 0).any()
    assert res.episodes[0].deadlock_steps == 500


def test_falsify_refuses_a_file_the_simulator_refuses(tmp_path: Path) -> None:
    """A clockwise polygon: the simulator refuses it (exit 2), so falsify refuses it before the
    campaign with the same message, instead of drawing no case and exiting 3."""
    text = (EXAMPLES / "corrected-hexagon.toml").read_text()
    prm = params.loads(text, "hex.toml")
    cw = ", ".join(f"[{float(x)}, {float(y)}]" for x, y in reversed(prm.environment.vertices))
    start = text.index("vertices = [")
    end = text.index("\n", start)
    bad = tmp_path / "cw.toml"
    bad.write_text(text[:start] + f"vertices = [{cw}]" + text[end:])
    code, out, err = run_cli("falsify", str(bad), "--lemma", "safety", "--examples", "2", "--shards", "1",
                             "--out", str(tmp_path / "ce"))
    assert code == 2 and "environment.vertices" in err and "clockwise" in err and out == ""
    assert not (tmp_path / "ce").exists()


def test_a_campaign_whose_shards_partly_ran_dry_says_how_few_cases_it_drew(crowded_campaign) -> None:
    """A shard that found no case inside the accepted region, beside others that did, makes the text
    say how many cases were drawn in all (to weigh the campaign by), not that none was."""
    from dataclasses import replace as dc_replace

    from encapverify.commands.falsify import render_text

    result, _ = crowded_campaign
    n = result.lemmas["safety"].examples
    assert n > 0
    dry = dc_replace(result.shards[0], stopped="unsatisfiable")
    said = " ".join(render_text(dc_replace(result, shards=(dry, *result.shards[1:])), {}).split())
    assert f"only {n} case" in said and "1 of its shards found none inside the accepted region" in said
    assert "no case inside the accepted region could be drawn" not in said
    assert "warning: only" not in render_text(result, {})        # the campaign as it ran: no shard ran dry


@settings(max_examples=40, derandomize=True, deadline=None)
@given(st.data())
def test_drawing_around_a_file_never_passes_the_certificates_sensor_limit(data) -> None:
    """Around a corrected file with 256 sensors (the most the certificates take) the drawn sensor
    count stays at most 256; around a paper file with 400 it never grows."""
    from encapverify.falsifier.strategies import _around
    from encapverify.sim.setup import MAX_CERTIFIED_SENSORS

    text = (EXAMPLES / "corrected.toml").read_text()
    for p, top in ((MAX_CERTIFIED_SENSORS, MAX_CERTIFIED_SENSORS), (400, 400)):
        base = params.loads(text.replace("sensors = 8 ", f"sensors = {p} "), "many.toml")
        robot = _around(data.draw, base, list(base.targets))[0]
        assert robot.p <= top
