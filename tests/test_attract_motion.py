"""Theorem T14 (docs/theory.md T14): on the attraction branch, a wide hull vertex moves whenever its
random-walk heading points ``e = (63/64) pi/m`` inside its outward normal cone, because the certificate
fall-back's last heading, after the sensor directions and the grid of 64, is that heading. Checked on a
decision built for it (both paths), on traces (``encapverify.sim.hull.check_trace``), and in the
falsifier's deadlock monitor."""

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


def _corner_points(rs: float, half: float) -> np.ndarray:
    """Robot 0 at ``HOME``, a vertex of exterior angle ``2 half`` whose outward cone is centred on the
    world's x axis: the two hull edges leave it at ``+-(pi/2 + half)``, each with five robots at
    contact spacing ``rs`` along it."""
    rays = [np.array([math.cos(a), math.sin(a)]) for a in (math.pi / 2 + half, -math.pi / 2 - half)]
    return np.array([HOME, *(HOME + k * rs * ray for ray in rays for k in range(1, 6))])


def _corner(su, gam: float) -> tuple[np.ndarray, ...]:
    """Robot 0 of :func:`_corner_points` at exterior angle ``2 pi / M``, with heading ``gam``, and a
    twelfth robot far away: robot 0's readings (robot, target, target owner, boundary), one row each."""
    pos = np.r_[_corner_points(su.r_safe_robot, math.pi / M), [[110.0, 110.0]]]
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
    # and the premise T14 rests on holds for this design at m = 100
    assert _premise(prm, M) == Verdict.HOLDS


def _premise(prm: P.Params, n: int) -> Verdict:
    """``corrected.deadlock.halfplane_random`` for ``prm`` with ``n`` robots."""
    from dataclasses import replace

    swarm = replace(prm.swarm, count=n)
    res = check_params(replace(prm, swarm=swarm), theory="corrected")
    return next(c.verdict for c in res.corrected if c.id == "corrected.deadlock.halfplane_random")


def test_t14_on_traces_of_the_corrected_design() -> None:
    """On traces of `examples/corrected.toml`, whose target most robots hear, every wide vertex on the
    attraction branch whose recomputed random-walk heading pointed e inside its outward cone moved, and
    such decisions are many (both paths, and asynchronous); without the draws none is counted."""
    from encapverify.sim.hull import check_trace
    from tests.test_hull import corrected_traces

    prm, runs, asy_outs = corrected_traces()
    for _trace, outs in runs.values():
        assert all(o.attract_violations == () for o in outs) and sum(o.attract_drawn for o in outs) > 100
    trace, outs = runs["numba"]
    assert check_trace(prm, trace, 0, draws=False).attract_drawn == 0 < outs[0].attract_drawn
    assert all(o.attract_violations == () for o in asy_outs) and sum(o.attract_drawn for o in asy_outs) > 30


def test_t14_check_fires_on_the_worst_case_certificates_jam() -> None:
    """The deliberately wrong rule of T8's test: under the worst-case certificate the 3 x 3 grid at contact
    never moves. Corners 2, 6 and 8 hear the target (within beta_g + r_r of it) below its threshold, so
    each of their decisions whose random heading points e inside the outward cone (a quarter turn wide)
    is a T14 violation, at the rate the draws give; corner 0 hears none (T13's). The falsifier's monitor
    reports the first as a T14 finding. The corrected preset has none."""
    from encapverify.falsifier import monitors as MON
    from encapverify.sim import simulate
    from encapverify.sim.hull import check_trace
    from tests.test_hull import _grid_file

    wrong = _grid_file("certificate")
    res = simulate(wrong, episodes=1, steps=400, seed=1, trace=True)
    assert res.trace is not None
    out = check_trace(wrong, res.trace)
    assert out.attract_violations and len(out.attract_violations) == out.attract_drawn
    assert {r for _, r in out.attract_violations} == {2, 6, 8}
    e = 63 / 64 * math.pi / 9
    assert 0.7 < out.attract_drawn / (3 * 400 * (math.pi / 2 - 2 * e) / (2 * math.pi)) < 1.3
    tr = res.trace
    ep = res.episodes[0]
    found = MON.hull(wrong, tr.positions[0], tr.headings[0], int(tr.end_step[0]), tr.encapsulated_at[0], ep.update_period,
                     ep.start_offset, 0, ("attract_motion",), tr.seed)
    assert found is not None and found.what.startswith(MON.T14_WHAT) and found.step == min(out.attract_violations)[0]
    assert MON.theorems_named(found.what) == ("attract_motion",)
    assert MON.hull(wrong, tr.positions[0], tr.headings[0], int(tr.end_step[0]), tr.encapsulated_at[0], ep.update_period,
                    ep.start_offset, 0, ("attract_motion",), None) is None      # without the seed, no draws to check
    right = _grid_file("reciprocal")
    res = simulate(right, episodes=1, steps=400, seed=1, trace=True)
    assert res.trace is not None
    good = check_trace(right, res.trace)
    assert good.attract_violations == () and good.attract_drawn > 0


def _corner_file(seed: int) -> P.Params:
    """100 robots (``m = 100``, T7's premise failing, T13's holding) in `_design`'s room: robot 0 at
    ``HOME`` at a corner of its hearing group's hull 1.2 times ``2 pi / m`` wide, with its outward cone
    centred on the world's x axis, and turned so that its first random-walk heading (episode 0 of
    ``seed``) points there; the other 89 robots on a lattice far from it and from the target, each
    alone in its hearing group."""
    from encapverify.sim.engine import episode_streams

    u = float(episode_streams(seed, 0)["theta"].random((1, 1))[0, 0])
    corner = _corner_points(float(P.load(CORRECTED).robot.r_safe), 1.2 * math.pi / M)
    pts = [[float(x), float(y), -360.0 * u if i == 0 else 0.0] for i, (x, y) in enumerate(corner)]
    pts += [[80.0 + 3.2 * i, 10.0 + 3.2 * j, 0.0] for i in range(10) for j in range(9)][:89]
    text = _design().replace("count = 12 ", "count = 100 ").replace("[swarm]\n", f"[swarm]\ninitial = {pts}\n", 1)
    return P.loads(text, "t14-corner.toml")


def test_t14_on_a_traced_corner_past_the_grid_and_without_the_last_heading(monkeypatch) -> None:
    """The decision test's corner in a run of 100 robots: at step 1 robot 0, on the attraction branch,
    its first random-walk heading in the middle of its outward cone, steps d_max / 8 or more along it,
    and the trace check counts that decision and finds no violation (both paths). With the fall-back's
    last heading taken away (the grid alone, numpy path) the robot stays, and the check reports it;
    read with another seed's draws the decision is not one T14 covers."""
    from dataclasses import replace

    from encapverify.falsifier import monitors as MON
    from encapverify.sim import simulate
    from encapverify.sim.hull import check_trace

    seed = 5          # its first draw lies 2.78 degrees from the nearest grid heading, beyond the cone's half-width
    prm = _corner_file(seed)
    for kernel in ("numpy", "numba"):
        sim = simulate(prm, episodes=1, steps=3, seed=seed, trace=True, kernel=kernel)
        assert sim.trace is not None
        move = sim.trace.positions[0, 1, 0] - sim.trace.positions[0, 0, 0]
        assert move[0] >= build(prm).d_max / 8 * (1 - 1e-9) and abs(move[1]) < 1e-12
        out = check_trace(prm, sim.trace)
        assert out.attract_violations == () and out.drawn_violations == ()
        assert (1, 0) not in out.violations and out.attract_drawn >= 1
        other = check_trace(prm, replace(sim.trace, seed=seed + 1))
        assert other.attract_drawn < out.attract_drawn
    # a step along that heading shorter than d_max / 8 (the trace edited) is a violation too
    pos = sim.trace.positions.copy()
    pos[0, 1, 0] = pos[0, 0, 0] + [build(prm).d_max / 16, 0.0]
    edited = replace(sim.trace, positions=pos)
    assert (1, 0) in check_trace(prm, edited).attract_violations
    assert (1, 0) in check_trace(prm, edited, count=False).attract_violations   # the monitor's check sees it too
    ep = sim.episodes[0]
    short = MON.hull(prm, pos[0], edited.headings[0], int(edited.end_step[0]), edited.encapsulated_at[0],
                     ep.update_period, ep.start_offset, 0, ("attract_motion",), seed)
    assert short is not None and short.what.startswith(MON.T14_WHAT) and (short.step, short.robots) == (1, (0,))
    real = NP.cert_fallback
    monkeypatch.setattr(NP, "cert_fallback", lambda su, geo, ri, zr, u_tie, u_theta=None, attract=None: real(su, geo, ri, zr, u_tie))
    sim = simulate(prm, episodes=1, steps=3, seed=seed, trace=True, kernel="numpy")
    tr = sim.trace
    assert tr is not None
    assert np.array_equal(tr.positions[0, 1, 0], tr.positions[0, 0, 0])
    out = check_trace(prm, tr)
    assert (1, 0) in out.attract_violations and (1, 0) in out.violations
    # the monitor: T14 alone reports it; with T8 named too, the decision is recorded as T8's, which needs no draw
    ep = sim.episodes[0]
    args = (prm, tr.positions[0], tr.headings[0], int(tr.end_step[0]), tr.encapsulated_at[0], ep.update_period, ep.start_offset, 0)
    alone = MON.hull(*args, ("attract_motion",), seed)
    both = MON.hull(*args, ("hull_deadlock", "attract_motion"), seed)
    assert alone is not None and alone.what.startswith(MON.T14_WHAT) and (alone.step, alone.robots) == (1, (0,))
    assert both is not None and both.what.startswith(MON.HULL_WHAT) and (both.step, both.robots) == (1, (0,))


def test_a_t14_counterexample_is_saved_and_replays(monkeypatch) -> None:
    """The frozen grid of the worst-case certificate, its premises taken as met, in a campaign narrowed
    to ``attract_motion``: the first decision of corners 2, 6 or 8 whose draw points inside the cone is
    saved as a T14 counterexample (recorded with the name), and it replays exactly."""
    from encapverify.falsifier import counterexample as cx
    from encapverify.falsifier import monitors as MON
    from encapverify.sim import simulate
    from encapverify.sim.hull import check_trace
    from tests.test_falsify_conclusions import grid_counterexample

    grid, ce = grid_counterexample(monkeypatch, "attract_motion")
    assert MON.theorems_named(ce.finding.what) == ("attract_motion",) and ce.replayed
    assert ce.finding.robots[0] in (2, 6, 8)
    rec = P.loads(ce.text, "ce.toml")
    assert dict(rec.counterexample or ())["conclusions"] == ("attract_motion",)
    assert cx.replay(rec).exact
    # the step saved is the first T14 violation of that episode, recomputed from its own trace
    record = dict(rec.counterexample or ())
    episode = int(record["episode"])
    sim = simulate(grid, episodes=episode + 1, steps=ce.finding.step, seed=int(record["seed"]), trace=True)
    assert sim.trace is not None
    first = min(check_trace(grid, sim.trace, episode).attract_violations)
    assert first == (ce.finding.step, ce.finding.robots[0])



def test_the_deadlock_conclusion_asks_the_half_plane_premise_at_t13s_margin(tmp_path, capsys) -> None:
    """No deadlock for good needs a wide vertex to move with probability 1, which T13 and T14 give for
    every m under the half-plane premise at their margin; T7's stricter premise is not asked of the
    whole conclusion. So 30 robots of the corrected design, which fail T7's premise and meet T13's,
    leave the deadlock conclusion open (unknown, exit 3), not violated, while the whole theory is
    violated by T7's premise."""
    import json

    from encapverify import theory
    from encapverify.cli import main

    (dead,) = theory.resolve(["deadlock"])
    assert theory.covers([dead], "corrected.deadlock.halfplane_random") and not theory.covers([dead], "corrected.deadlock.halfplane")
    f = tmp_path / "crowd.toml"
    f.write_text(CORRECTED.read_text().replace("count = 10 ", "count = 30 "))
    assert main(["check", "--theory", "corrected", "--conclusions", "deadlock", str(f), "--format", "json"]) == 3
    (doc,) = json.loads(capsys.readouterr().out)["files"]
    assert doc["scope"] == {"conclusions": ["deadlock"], "verdict": "unknown"} and doc["verdicts"]["corrected"] == "violated"
    assert {c["id"]: c["verdict"] for c in doc["corrected"]}["corrected.deadlock.halfplane"] == "violated"
