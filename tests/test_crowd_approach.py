"""Theorem T15 (docs/theory.md T15): a robot on the attraction branch that hears one target ends every
decision that is not a fall-back no farther from it, wherever it is and whatever robots it hears.
Checked on traces of the corrected designs (``encapverify.sim.approach.check_trace``), for power on the
paper's attraction angle (``eq8.step`` refuted) and on a trace altered by hand, in the falsifier's
liveness monitor, and through the checker's verdict for the conclusion."""

from __future__ import annotations

import functools
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from encapverify import params as P
from encapverify.falsifier import monitors as M
from encapverify.sim import approach as A
from encapverify.sim import numpy_path as NP
from encapverify.sim import simulate
from encapverify.sim.setup import build
from tests.conftest import EXAMPLES

CORRECTED = EXAMPLES / "corrected.toml"


def _hears_robots(prm: P.Params, trace, e: int, t: int, r: int) -> bool:
    """Whether robot ``r`` hears another robot at the state before step ``t`` of episode ``e``."""
    su = build(prm)
    pos = trace.positions[e]
    sx, sy = NP.sensor_points(su, pos[t - 1, [r], 0], pos[t - 1, [r], 1], trace.headings[e, t - 1, [r]])
    return bool((NP.robot_readings(su, pos, np.array([t - 1]), np.array([r]), sx, sy) > 0).any())


def _sensor_angle() -> P.Params:
    """``examples/corrected.toml`` with the paper's attraction angle (``gamma_g`` from the strongest sensor,
    ``eq8.step`` refuted): the deliberately wrong controller."""
    text = CORRECTED.read_text()
    assert 'preset = "corrected"' in text
    return P.loads(text.replace('preset = "corrected"', 'preset = "corrected"\nattract_angle = "sensor"'), "sensor.toml")


FILES = ("corrected.toml", "corrected-disk.toml", "corrected-hexagon.toml")


@functools.cache
def _traced(name: str) -> tuple[P.Params, Any, list[A.ApproachCheck]]:
    """6 episodes of seed 4 of ``examples/NAME`` with each episode's check (once per process)."""
    prm = P.load(EXAMPLES / name)
    res = simulate(prm, 6, 3000, seed=4, trace=True)
    assert res.trace is not None
    return prm, res.trace, [A.check_trace(prm, res.trace, e) for e in range(6)]


@pytest.mark.parametrize("name", FILES)
def test_corrected_traces_meet_t15(name: str) -> None:
    """No decision T15 covers, robots heard or not, takes a robot farther from its target; T15 covers
    more decisions than T9 (robots alone); and fall-backs that do take robots farther are listed apart,
    the same with the monitor's faster classification."""
    prm, trace, checks = _traced(name)
    assert all(c.receded == () for c in checks)
    assert sum(c.crowd for c in checks) > 1.2 * sum(c.covered for c in checks) > 1000
    for e, c in enumerate(checks):
        assert A.check_trace(prm, trace, e, fallbacks=False).crowd_fallbacks == c.crowd_fallbacks
    heard = sum(_hears_robots(prm, trace, e, t, r) for e, c in enumerate(checks) for t, r in c.crowd_fallbacks)
    assert heard == sum(len(c.crowd_fallbacks) for c in checks)   # a fall-back needs a refusal: here, by a robot heard


def test_fall_backs_that_take_robots_farther_are_seen() -> None:
    """The traces above hold fall-backs that took robots farther (so the tests of their classification
    are not empty)."""
    farther = {name: sum(len(c.crowd_fallbacks) for c in _traced(name)[2]) for name in FILES}
    assert sum(farther.values()) >= 10 and farther["corrected.toml"] > 0


def _variant(old: str, new: str, count: int = 10) -> P.Params:
    text = CORRECTED.read_text()
    assert old in text and "count = 10 " in text
    return P.loads(text.replace(old, new).replace("count = 10 ", f"count = {count} "), "variant.toml")


@pytest.mark.parametrize("where", ["two targets", "beside a wall"])
def test_t15_holds_with_two_targets_and_beside_a_wall_where_its_hypotheses_exclude_decisions(where: str) -> None:
    """Two targets 10 apart (a robot hearing both is not covered) and a target beside the left wall (a
    robot reading the wall at or above its threshold is on the static branch, not covered): no
    violation, and many covered decisions. Covering a robot that hears two targets, or one on the
    boundary's static branch, would report decisions that recede."""
    if where == "two targets":
        prm = _variant("center = [10.0, 10.0]", 'center = [5.0, 10.0]\n\n[[targets]]\nname = "t2"\ncenter = [15.0, 10.0]', 14)
        seed, episodes = 5, 2
    else:
        prm = _variant("center = [10.0, 10.0]", "center = [2.2, 10.0]")
        seed, episodes = 1, 4
    res = simulate(prm, episodes, 3000, seed=seed, trace=True)
    assert res.trace is not None
    checks = [A.check_trace(prm, res.trace, e) for e in range(episodes)]
    assert all(c.receded == () for c in checks) and sum(c.crowd for c in checks) > 4000


def test_asynchronous_traces_meet_t15_on_both_paths() -> None:
    text = CORRECTED.read_text().replace("update_period = [1]", "update_period = [1, 2, 3]").replace(
        "start_offset = [0]", "start_offset = [0, 1, 2]")
    prm = P.loads(text, "async.toml")
    for kernel in ("numpy", "numba"):
        res = simulate(prm, [0, 1], 600, 3, trace=True, kernel=kernel)
        assert res.trace is not None
        checks = [A.check_trace(prm, res.trace, q, schedule=(ep.update_period, ep.start_offset))
                  for q, ep in enumerate(res.episodes)]
        assert sum(c.crowd for c in checks) > 300 and all(c.receded == () for c in checks)


def test_the_paper_attraction_angle_takes_robots_hearing_robots_farther_and_the_monitor_reports_it() -> None:
    """Power on ``eq8.step`` (refuted): with the strongest sensor's angle, decisions that are not
    fall-backs take robots farther from the target, some of them while hearing robots (outside T9); the
    liveness monitor reports the first as a T15 finding, and says nothing of T15 when it is not named."""
    wrong = _sensor_angle()
    res = simulate(wrong, 6, 1500, seed=4, trace=True)
    assert res.trace is not None
    checks = [A.check_trace(wrong, res.trace, e) for e in range(6)]
    receded = [(e, t, r) for e, c in enumerate(checks) for t, r in c.receded]
    assert len(receded) > 5
    assert any(_hears_robots(wrong, res.trace, e, t, r) for e, t, r in receded)
    e = next(i for i, c in enumerate(checks) if c.receded)
    tr, ep = res.trace, res.episodes[e]
    args = (wrong, tr.positions[e], tr.headings[e], int(tr.end_step[e]), tr.encapsulated_at[e], ep.update_period, ep.start_offset)
    f = M.approach(*args, episode=e, theorems=("crowd_approach",))
    assert f is not None and f.what.startswith(M.T15_WHAT) and (f.step, f.robots) == (checks[e].receded[0][0], (checks[e].receded[0][1],))
    assert M.theorems_named(f.what) == ("crowd_approach",)
    g = M.approach(*args, episode=e, theorems=("target_search",))
    assert g is None or not g.what.startswith(M.T15_WHAT)


def test_a_trace_altered_to_move_a_robot_hearing_robots_away_is_caught() -> None:
    """One decision T15 covers, of a robot that hears another robot, undone by a micrometre away from the
    target: the check reports that decision and nothing before it."""
    prm = P.load(CORRECTED)
    res = simulate(prm, [0], 3000, 4, trace=True)
    tr = res.trace
    assert tr is not None
    clean = A.check_trace(prm, tr, 0)
    assert clean.receded == ()
    g = np.array([float(v) for v in prm.targets[0].center])
    pos = tr.positions
    for t in range(1, int(tr.end_step[0]) + 1):
        for r in range(prm.swarm.count):
            before, after = pos[0, t - 1, r], pos[0, t, r]
            if np.linalg.norm(after - g) >= np.linalg.norm(before - g) or not _hears_robots(prm, tr, 0, t, r):
                continue
            altered = pos.copy()
            altered[0, t:, r] = before + 1e-6 * (before - g) / np.linalg.norm(before - g)
            bad = A.check_trace(prm, replace(tr, positions=altered, end_step=np.array([t])), 0)
            if bad.receded or bad.crowd_fallbacks:       # covered: the decision was T15's
                if bad.crowd_fallbacks != ((t, r),):     # (a fall-back moved closer is not T15's to judge)
                    assert bad.receded == ((t, r),) and bad.crowd_fallbacks == ()
                    return
    pytest.fail("no covered decision of a robot hearing robots to alter")


def test_the_conclusion_holds_for_the_corrected_design_and_names_its_premises() -> None:
    """``check --theory corrected --conclusions crowd_approach``: holds (exit 0) for
    ``examples/corrected.toml``; the reference, on the paper preset, fails ``corrected.model`` (exit 1);
    T15 does not ask the annulus bound T12 asks."""
    from encapverify import theory
    from tests.test_theory import _scoped_json

    code, doc = _scoped_json("--conclusions", "crowd_approach", str(CORRECTED))
    assert code == 0 and doc["scope"]["verdict"] == "holds"
    code, doc = _scoped_json("--conclusions", "crowd_approach", str(EXAMPLES / "reference.toml"))
    assert code == 1 and any(c["id"] == "corrected.model" and c["verdict"] == "violated" for c in doc["corrected"])
    t15 = next(c for c in theory.CONCLUSIONS if c.id == "crowd_approach")
    t12 = next(c for c in theory.CONCLUSIONS if c.id == "annulus_keep")
    assert "audit.liveness.annulus" in t12.premises and "audit.liveness.annulus" not in t15.premises
    assert "eq8.step.worst" in t15.links and not t15.open
