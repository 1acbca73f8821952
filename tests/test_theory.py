"""The two theories: every declared link exists with its status, the corrected premises are
decided exactly (strictness at a tie), and every output format carries both verdicts."""

from __future__ import annotations

import io
import json
from fractions import Fraction
from pathlib import Path

import pytest

from encapverify import params as P
from encapverify import proofs, theory
from encapverify.checker import check_params
from encapverify.cli import main
from encapverify.verdict import Verdict
from tests.conftest import EXAMPLES, reciprocal_excess

REFERENCE = EXAMPLES / "reference.toml"
CORRECTED = EXAMPLES / "corrected.toml"
RECORD = json.loads((proofs.default_dir() / "status.json").read_text())


def _without_controller() -> str:
    """``examples/corrected.toml`` without its ``[controller]`` table (its last), for tests that
    write their own."""
    text, sep, _ = CORRECTED.read_text().partition("\n[controller]\n")
    assert sep and "[controller]" not in text
    return text + "\n"


def run(*argv: str) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    return main(list(argv), out=out, err=err), out.getvalue()


@pytest.mark.parametrize("c", theory.CONCLUSIONS, ids=lambda c: c.id)
def test_every_link_is_an_obligation_with_its_status(c: theory.Conclusion) -> None:
    for link in c.links:
        assert link in proofs.BY_ID, link
        assert RECORD[link] == proofs.BY_ID[link].expected
        if not c.open:  # a closed chain rests only on proved links, each with a refuted wrong variant
            assert RECORD[link] == "proved", link
            assert proofs.BY_ID[link].wrong is not None, link
    ids = {x.id for x in check_params(P.load(REFERENCE)).checks}
    res = check_params(P.load(REFERENCE))
    ids |= {x.id for x in res.audit} | {x.id for x in res.corrected}
    for prem in c.premises:
        assert any(i == prem or i.startswith(prem + ".") for i in ids), prem


def test_the_paper_chain_breaks_where_docs_theory_says() -> None:
    text = (proofs.default_dir().parent / "docs" / "theory.md").read_text()
    for broken in ("eq14.solution_set", "eq13.flanking", "eq12.corner", "v1.estimate", "v5.annulus", "eq18.anywhere"):
        assert RECORD[broken] == "refuted" and f"`{broken}` refuted" in text
    assert RECORD["eq13.infeasible"] == "proved"
    for c in theory.CONCLUSIONS:
        for link in c.links:
            assert f"`{link}`" in text, link
        if c.open:
            assert f"corrected.open.{c.id}" in {x.id for x in check_params(P.load(REFERENCE)).corrected}


def _free_step_file(tmp_path: Path, beta: str) -> Path:
    """p = 3 (cos(pi/3) = 1/2), and the Pythagorean and Eisenstein triples of the tie scaled by k = 1 - 10^-6:
    r_r = k/2, T = 2 d_max + sqrt(r_r^safe^2 + 4 d_max^2) = 4k/5, so the bound on beta_r (1 - 10^-6) is exactly 7k/10."""
    text = REFERENCE.read_text()
    for old, new in (("sensors = 8", "sensors = 3"), ("d_max = 0.07", "d_max = 0.0874999125"), ("r_safe = 1.3 ", "r_safe = 0.5999994 "),
                     ("radius = 0.5 ", "radius = 0.4999995 "), ("beta = 1.38", f"beta = {beta}")):
        assert old in text, old
        text = text.replace(old, new, 1)
    f = tmp_path / f"free-{beta}.toml"
    f.write_text(text)
    return f


@pytest.mark.parametrize(("beta", "verdict"), [("0.7", Verdict.VIOLATED), ("0.7000000000000000000001", Verdict.HOLDS),
                                               ("0.6999999999999999999999", Verdict.VIOLATED)])
def test_free_step_is_strict_at_an_exact_tie(tmp_path: Path, beta: str, verdict: Verdict) -> None:
    k = 1 - Fraction(1, 10**6)
    r, dm, rs, w, c = k / 2, k * Fraction(7, 80), k * Fraction(3, 5), k * Fraction(5, 8), Fraction(1, 2)
    assert w * w == rs * rs + 4 * dm * dm
    T = 2 * dm + w  # 2 d_max + sqrt(r_r^safe^2 + 4 d_max^2) = 4k/5
    assert T * T + r * r - 2 * r * T * c == (Fraction(7, 10) * k) ** 2  # the tie, computed independently
    res = check_params(P.load(_free_step_file(tmp_path, beta)), theory="corrected")
    step = next(x for x in res.corrected if x.id == "corrected.certificate.free_step")
    assert step.verdict == verdict, step.message


def test_verdicts_per_theory_and_exit_codes() -> None:
    ref = check_params(P.load(REFERENCE))
    assert dict(ref.verdicts) == {"paper": Verdict.HOLDS, "corrected": Verdict.VIOLATED}
    assert run("check", str(REFERENCE))[0] == 0
    code, out = run("check", str(REFERENCE), "--theory", "corrected")
    assert code == 1 and "audit.liveness.annulus.t1" in out
    cor = check_params(P.load(CORRECTED), theory="corrected")
    assert dict(cor.verdicts) == {"paper": Verdict.HOLDS, "corrected": Verdict.UNKNOWN}
    assert all(x.verdict == Verdict.HOLDS for x in cor.checks + cor.audit)
    assert {x.id for x in cor.corrected if x.verdict == Verdict.UNKNOWN} == {f"corrected.open.{c.id}" for c in theory.open_conclusions()}
    assert run("check", str(CORRECTED), "--theory", "corrected")[0] == 3


@pytest.mark.parametrize("fmt", ["json", "text", "junit", "github"])
def test_every_format_reports_both_verdicts(fmt: str) -> None:
    code, out = run("check", str(REFERENCE), "--format", fmt, "--theory", "corrected")
    assert code == 1
    if fmt == "json":
        doc = json.loads(out)["files"][0]
        assert doc["verdicts"] == {"paper": "holds", "corrected": "violated"} and doc["verdict"] == "violated"
        assert doc["theory"] == "corrected"
        assert {c["id"] for c in doc["corrected"]} >= {"corrected.certificate.free_step"}
    elif fmt == "text":
        first = out.lstrip().splitlines()[0]
        assert first.startswith("violated under the corrected theory") and "holds under the paper's premises" in out
    elif fmt == "junit":
        assert "corrected.open.deadlock" in out and "audit.liveness.annulus.t1" in out
    else:
        assert "audit.liveness.annulus.t1" in out


def test_an_audit_verdict_says_what_it_counts() -> None:
    """With --audit the file's verdict counts the audit's corrected premises, so it can be violated while
    the paper's premises hold: the theory line says so first, naming the audit premises that decide it
    (it read "violated (18 holds, 1 violated)" then "holds under the paper's premises")."""
    code, out = run("check", str(REFERENCE), "--audit", "--brief")
    assert code == 1
    line = out.splitlines()[1].strip()
    assert line.startswith("violated with --audit's corrected premises (audit.liveness.annulus.t1); holds under the paper's premises")
    code, out = run("check", str(REFERENCE), "--brief")
    assert code == 0 and "--audit" not in out.splitlines()[1]


def test_an_audit_verdict_names_only_the_audit_checks_worse_than_the_papers() -> None:
    """With the paper's premises unknown, an audit check that holds does not decide the verdict and is not
    named (every audit check that was not unknown was listed)."""
    import dataclasses

    from encapverify.commands.check import theory_line

    res = check_params(P.load(REFERENCE), audit=True)
    held = next(c for c in res.audit if c.verdict == Verdict.HOLDS)
    broke = next(c for c in res.audit if c.verdict == Verdict.VIOLATED)
    fake = dataclasses.replace(res, verdict=Verdict.VIOLATED, audit=(held, broke),
                               verdicts=(("paper", Verdict.UNKNOWN), ("corrected", Verdict.VIOLATED)))
    line = theory_line(fake)
    assert line.startswith(f"violated with --audit's corrected premises ({broke.id}); unknown under the paper's premises"), line
    assert held.id not in line.split(";")[0]


def _grid_run(k: int, rule: str, steps: int):
    import numpy as np

    from encapverify.params import loads
    from encapverify.sim import simulate

    text = _without_controller()
    rs = float(P.load(CORRECTED).robot.r_safe)
    pts = [[3.0 + rs * i, 3.0 + rs * j, 0.0] for i in range(k) for j in range(k)]
    assert "count = 10" in text and "[swarm]\n" in text
    text = text.replace("count = 10", f"count = {k * k}").replace("[swarm]\n", f"[swarm]\ninitial = {pts}\n", 1)
    prm = loads(text + f'\n[controller]\npreset = "corrected"\nrobot_avoidance = "{rule}"\nkernel = "numpy"\n', "grid.toml")
    assert check_params(prm).by_id("safety.initial_clearance").verdict == Verdict.HOLDS
    res = simulate(prm, episodes=1, steps=steps, seed=1, trace=True)
    assert res.trace is not None
    pos = res.trace.positions[0, : res.episodes[0].steps_run + 1]
    pair = np.hypot(pos[:, :, None, 0] - pos[:, None, :, 0], pos[:, :, None, 1] - pos[:, None, :, 1])
    pair[:, np.arange(k * k), np.arange(k * k)] = np.inf
    assert pair.min() >= rs - 1e-12  # the start's float spacing, 3.0 + 1.3 i, is 1.3 within rounding
    return res, pos, rs


def test_a_grid_at_contact_spacing_is_frozen_under_the_worst_case_certificate() -> None:
    """Why the corrected controller uses the reciprocal certificate: nine robots on a 3 x 3 grid of
    spacing r_r^safe (a start Lemma V.2 (2) allows) each have two or more neighbours at exactly
    r_r^safe, not all opposite; a worst-case certified step would have to end r_r^safe + d_max from
    each (cert.contact), so none moves."""
    import numpy as np

    res, pos, _ = _grid_run(3, "certificate", 60)
    assert np.array_equal(pos[-1], pos[0])  # nobody ever moves
    assert not any(e.success for e in res.episodes)


@pytest.mark.parametrize("k", [3, 5])
def test_a_grid_at_contact_spacing_moves_under_the_reciprocal_certificate(k: int) -> None:
    """The same grids under the corrected preset (cert.reciprocal.contact): the four corner robots,
    whose contact neighbours leave them a quarter-plane, step away at once; a robot on an edge (contact
    neighbours on both sides and inside leave only the exact outward direction, which the float margin
    refuses) and an inner one wait; every robot has moved within 60 steps; no pair comes closer than
    r_r^safe."""
    import numpy as np

    res, pos, rs = _grid_run(k, "reciprocal", 60)
    moved = np.any(pos[1:] != pos[:-1], axis=2)
    corners = [0, k - 1, k * (k - 1), k * k - 1]
    assert sorted(np.flatnonzero(moved[0])) == corners
    assert moved.any(axis=0).all()                # every robot, sooner or later


THREE_SENSOR_BLOCK = """
name = "three-sensor-block"
[robot]
radius = 0.5
sensors = 3
d_max = 0.0038
r_safe = 1.0
beta = 0.8812
signal = { law = "inverse_square", strength = 1.0 }
[swarm]
count = 4
initial = [[5.0, 5.0, 0.0], [5.0, 6.0003, 0.0], [6.0003, 5.0, 0.0], [6.0003, 6.0003, 0.0]]
[environment]
shape = "rectangle"
width = 20.0
height = 20.0
r_safe = 0.5
beta = 0.5238
signal = { law = "inverse_square", strength = 1.0 }
[[targets]]
name = "t1"
center = [10.0, 10.0]
radius = 1.0
r_safe = 1.5
r_encap = 1.5092
beta = 1.4602
required = 2
signal = { law = "inverse_square", strength = 1.0 }
[simulation]
steps = 2000
episodes = 1
seed = 0
update_period = [1]
start_offset = [0]
[controller]
preset = "corrected"
kernel = "numpy"
"""
"""A design the falsifier found (``--explore``): every premise of both theories that the checker
decides holds but T6's two (three sensors), and a 2 x 2 block at spacing r_r^safe + 0.0003 in open space."""


def test_a_three_sensor_block_never_moves_under_the_reciprocal_certificate() -> None:
    """Deadlock freedom fails for this three-sensor design, which only T6's and T7's premises (T13's
    too) reject: after
    two steps none of the four robots moves again, and at the final state the robot certificate
    passes no heading of any robot (3,600 headings, the smallest step), although the real robots
    alone would leave each of them more than a thousand: points of F that no robot occupies block
    the rest."""
    import numpy as np

    from encapverify.params import loads
    from encapverify.sim import numpy_path as NP
    from encapverify.sim import simulate
    from encapverify.sim.setup import build

    prm = loads(THREE_SENSOR_BLOCK, "block.toml")
    res = check_params(prm, theory="corrected")
    assert {c.id for c in (*res.checks, *res.corrected) if c.verdict == Verdict.VIOLATED} == \
        {"corrected.deadlock.sensors", "corrected.deadlock.step", "corrected.deadlock.sensor_margin", "corrected.deadlock.halfplane",
         "corrected.deadlock.halfplane_random"}   # T13's premise too: its block stays still, which T13 would rule out
    out = simulate(prm, episodes=1, steps=2000, seed=0, trace=True)
    assert out.trace is not None
    pos = out.trace.positions[0]
    moved = np.any(pos[1:] != pos[:-1], axis=2).any(axis=1)
    assert not moved[3:].any() and not out.episodes[0].success
    su = build(prm)
    P, G = pos[-1], out.trace.headings[0, -1]
    st = NP.new_state(su, P[None].copy(), G[None].copy(), np.ones((1, 4)), np.zeros((1, 4)))
    sx, sy = NP.sensor_points(su, P[:, 0], P[:, 1], G)
    zr = NP.robot_readings(su, st.pos, np.zeros(4, dtype=int), np.arange(4), sx, sy)
    geo = NP.cert_geometry(su, zr)
    th = np.linspace(0, 2 * np.pi, 3600, endpoint=False)
    d = su.d_max / 8
    rs = su.r_safe_robot
    for r in range(4):
        px, py = d * np.cos(th), d * np.sin(th)
        ok = NP.cert_distance(su, geo, np.full(3600, r), 2 * px, 2 * py) >= su.reciprocal_threshold(np.full(3600, d))
        assert not ok.any(), r
        rel = np.delete(P, r, axis=0) - P[r]
        c, s = np.cos(G[r]), np.sin(G[r])
        ox, oy = rel[:, 0] * c + rel[:, 1] * s, -rel[:, 0] * s + rel[:, 1] * c   # the robot's frame
        real = np.all(reciprocal_excess(px[:, None], py[:, None], ox, oy, rs) < 0, axis=1)
        assert real.sum() > 1000, r


def _isolated_pairs(sensors: int, n: int = 2000, seed: int = 5, d_max: str = "0.07"):
    """Robot 0 at the origin (heading 0) and one neighbour, a fifth of them at exactly ``r_r^safe``
    and the rest up to 1 farther, at uniform bearings; exact Eq. 2 readings, no target or boundary
    heard. Returns the setup, the certificates, the neighbour and the sensor nearest in angle to
    the way straight away from it (T6's ``h``)."""
    import numpy as np

    from encapverify import signals
    from encapverify.sim import numpy_path as NP
    from encapverify.sim.setup import TWO_PI, build

    text = _without_controller().replace("sensors = 8", f"sensors = {sensors}").replace("d_max = 0.07", f"d_max = {d_max}")
    su = build(P.loads(text + '\n[controller]\npreset = "corrected"\n', "pair.toml"))
    rng = np.random.default_rng(seed)
    rs = su.r_safe_robot
    D = np.where(rng.random(n) < 0.2, rs, rs + rng.uniform(0.0, 1.0, n))
    b = rng.uniform(0.0, TWO_PI, n)
    qx, qy = D * np.cos(b), D * np.sin(b)
    dist = np.hypot(qx[:, None] - su.r * su.cos_phi[None, :], qy[:, None] - su.r * su.sin_phi[None, :])
    zr = np.where(dist < su.beta_r, signals.B(su.robot_law, su.beta_r, dist), 0.0)
    quiet = np.zeros((n, su.p))
    certs = NP.step_certificates(su, zr, quiet, quiet, NP.clearance_K(su, zr))
    assert certs.robot is not None and certs.target is not None and certs.boundary is not None
    h = np.argmax(np.cos(su.phi[None, :] - np.arctan2(-qy, -qx)[:, None]), axis=1)
    return su, certs, zr, h


@pytest.mark.parametrize(("d_max", "holds"), [("0.0013", True), ("0.00000000001", False)])
def test_t6s_step_floor_is_where_the_float_margin_stops_refusing(d_max: str, holds: bool) -> None:
    """corrected.deadlock.step_floor (d_max >= 10^-3 r_r^safe): at the floor every isolated pair,
    contact included, has the full step certified along h; far below it the certificate's relative
    margin 1e-9 refuses every step of a robot at contact, fall-back included, and the premise fails."""
    import numpy as np

    from encapverify.sim import numpy_path as NP

    text = _without_controller().replace("d_max = 0.07", f"d_max = {d_max}") + '\n[controller]\npreset = "corrected"\n'
    res = check_params(P.loads(text, "pair.toml"), theory="corrected")
    floor = {c.id: c for c in res.corrected}["corrected.deadlock.step_floor"]
    assert floor.verdict == (Verdict.HOLDS if holds else Verdict.VIOLATED), floor
    su, certs, zr, h = _isolated_pairs(8, d_max=d_max)
    n = zr.shape[0]
    ss = NP.safe_step(su, certs, np.arange(n), su.phi[h], np.full(n, su.d_max))
    _, fb = NP.cert_fallback(su, certs, np.arange(n), zr, np.zeros(n))
    contact = np.random.default_rng(5).random(n) < 0.2      # _isolated_pairs' draw: these are at exactly r_r^safe
    if holds:
        assert np.all(ss == su.d_max)
    else:
        assert np.array_equal((ss == 0) & (fb == 0), contact) and np.all(ss[~contact] == su.d_max)


def test_an_isolated_pair_has_d_max_certified_away_from_its_neighbour() -> None:
    """T6 in the simulator: for examples/corrected.toml (eight sensors, every premise of T6 holds)
    every robot of an isolated pair, at contact or up to 1 beyond, has SafeStep(phi^h, d_max) = d_max
    under all three certificates, and the fall-back moves it. With three sensors (outside
    corrected.deadlock.sensors) the same claim fails for some pairs, so the check has power; the
    fall-back still moves those (the premises are sufficient, not necessary)."""
    import numpy as np

    from encapverify.sim import numpy_path as NP

    prm = P.load(CORRECTED)
    res = check_params(prm, theory="corrected")
    assert {c.id: c.verdict for c in res.corrected if "deadlock" in c.id or "free_step" in c.id} == {
        "corrected.certificate.free_step": Verdict.HOLDS, "corrected.boundary.free_step": Verdict.HOLDS,
        "corrected.target.free_step.t1": Verdict.HOLDS, "corrected.deadlock.sensors": Verdict.HOLDS,
        "corrected.deadlock.step": Verdict.HOLDS, "corrected.deadlock.step_floor": Verdict.HOLDS,
        "corrected.deadlock.sensor_margin": Verdict.HOLDS, "corrected.deadlock.halfplane": Verdict.HOLDS,
        "corrected.deadlock.halfplane_random": Verdict.HOLDS,
        "corrected.deadlock.corridor": Verdict.HOLDS, "corrected.open.deadlock": Verdict.UNKNOWN}
    for sensors, short in ((8, 0), (3, None)):
        su, certs, zr, h = _isolated_pairs(sensors)
        n = zr.shape[0]
        assert (zr > 0).any(axis=1).sum() > n // 2  # most neighbours are heard
        ss = NP.safe_step(su, certs, np.arange(n), su.phi[h], np.full(n, su.d_max))
        _, d = NP.cert_fallback(su, certs, np.arange(n), zr, np.zeros(n))
        assert np.all(d > 0), sensors
        if short is None:
            assert np.count_nonzero(ss < su.d_max) > n // 20
        else:
            assert np.count_nonzero(ss < su.d_max) == short


def test_suggest_and_synth_meet_the_corrected_theory() -> None:
    from encapverify import synth

    prm = P.load(REFERENCE)
    assert synth.suggest(prm) == []  # the paper's premises hold
    sug = synth.suggest(prm, keys=["target_defaults.r_encap"], theory="corrected")
    assert len(sug) == 1 and sug[0].suggested > Fraction(218992, 100000) > sug[0].current
    res = synth.synthesize(prm, ["target_defaults.r_encap"], "target_defaults.r_encap", "minimize", theory="corrected")
    assert "audit.liveness.annulus.t1" in res.binding
    fixed = check_params(res.params, theory="corrected")
    assert all(c.verdict == Verdict.HOLDS for c in fixed.checks + fixed.audit)
    left = {c.id for c in fixed.corrected if c.verdict != Verdict.HOLDS}
    assert left == {"corrected.model", "corrected.open.deadlock", "corrected.open.liveness"}  # no number closes these
    assert fixed.theory_verdict("corrected") == Verdict.VIOLATED       # the reference runs the paper preset


def _corrected_file(tmp_path: Path, name: str, *swaps: tuple[str, str]) -> Path:
    text = CORRECTED.read_text()
    for old, new in swaps:
        assert old in text, old
        text = text.replace(old, new, 1)
    f = tmp_path / f"{name}.toml"
    f.write_text(text)
    return f


def test_t6_premises_margins_agree_with_their_verdicts_at_ties(tmp_path: Path) -> None:
    """At an exact tie of irrational values (decided by z3) and a hair from a bound, the reported
    margin never has the sign of the other verdict: p = 6 and d_max = r_r cos(2 pi/6) / 2 = 1/8
    (non-strict: holds, margin 0), and beta_g 1e-25 below the target free-step bound (violated)."""
    tie = check_params(P.load(_corrected_file(tmp_path, "tie", ("sensors = 8 ", "sensors = 6 "), ("d_max = 0.07 ", "d_max = 0.125 "))),
                       theory="corrected")
    got = {c.id: c for c in tie.corrected}
    assert got["corrected.deadlock.step"].verdict == Verdict.HOLDS and got["corrected.deadlock.step"].margin == 0.0
    assert got["corrected.deadlock.sensors"].verdict == Verdict.VIOLATED and got["corrected.deadlock.sensors"].margin <= 0
    low = check_params(P.load(_corrected_file(tmp_path, "low", ("beta = 8.0 ", "beta = 1.6194076216030473910898134 "))),
                       theory="corrected")
    c = next(x for x in low.corrected if x.id == "corrected.target.free_step.t1")
    assert c.verdict == Verdict.VIOLATED and c.margin is not None and c.margin <= 0
    high = check_params(P.load(_corrected_file(tmp_path, "high", ("beta = 8.0 ", "beta = 1.6194076216030473910898135 "))),
                        theory="corrected")
    c = next(x for x in high.corrected if x.id == "corrected.target.free_step.t1")
    assert c.verdict == Verdict.HOLDS and c.margin is not None and c.margin > 0


def test_the_step_premise_says_when_no_step_size_works_and_when_t6_needs_more_sensors(tmp_path: Path) -> None:
    """Two sensors (alpha = 90 degrees): r_r cos(2 alpha) / 2 < 0, so the repair is to add sensors,
    not a non-positive d_max; one sensor (alpha = 180 degrees): the bound is positive and holds, but
    the message does not claim T6's certificate, whose sensor premise fails."""
    two = check_params(P.load(_corrected_file(tmp_path, "two", ("sensors = 8 ", "sensors = 2 "))), theory="corrected")
    step = next(x for x in two.corrected if x.id == "corrected.deadlock.step")
    assert step.verdict == Verdict.VIOLATED and step.repair is not None
    assert step.repair.startswith("no step size meets it") and "robot.sensors >= 7" in step.repair and "lower robot.d_max" not in step.repair
    one = check_params(P.load(_corrected_file(tmp_path, "one", ("sensors = 8 ", "sensors = 1 "))), theory="corrected")
    got = {c.id: c for c in one.corrected}
    assert got["corrected.deadlock.step"].verdict == Verdict.HOLDS
    assert "needs corrected.deadlock.sensors, which fails" in got["corrected.deadlock.step"].message
    assert got["corrected.deadlock.sensors"].verdict == Verdict.VIOLATED
    seven = check_params(P.load(_corrected_file(tmp_path, "seven", ("sensors = 8 ", "sensors = 7 "), ("d_max = 0.07 ", "d_max = 0.16 "))),
                         theory="corrected")
    step = next(x for x in seven.corrected if x.id == "corrected.deadlock.step")
    assert step.verdict == Verdict.VIOLATED and step.repair is not None and step.repair.startswith("lower robot.d_max to 0.15587 or less")


@pytest.mark.parametrize("brief", [True, False], ids=["brief", "text"])
def test_text_reports_say_what_to_change_for_a_corrected_premise(tmp_path: Path, brief: bool) -> None:
    f = _corrected_file(tmp_path, "seven", ("sensors = 8 ", "sensors = 7 "), ("d_max = 0.07 ", "d_max = 0.16 "))
    code, out = run("check", "--theory", "corrected", *(["--brief"] if brief else []), str(f))
    assert code == 1
    assert "lower robot.d_max to 0.15587 or less" in " ".join(out.split())
    assert "no parameter change closes this link" not in out  # the open links are named, not "repaired"


def _scoped_json(*argv: str) -> tuple[int, dict]:
    code, out = run("check", "--theory", "corrected", "--format", "json", *argv)
    return code, json.loads(out)["files"][0]


def test_conclusions_scope_the_corrected_verdict_to_the_chosen_theorems(tmp_path: Path) -> None:
    """``--conclusions``: the corrected verdict is the worst over the premises the chosen theorems
    declare (recomputed here from the declaration and the unscoped report) and their open links;
    every check is still reported; the paper's verdict is unchanged."""
    code, whole = _scoped_json(str(CORRECTED))
    assert code == 3 and whole["scope"] is None
    every = {c["id"]: c["verdict"] for key in ("checks", "audit", "corrected") for c in whole.get(key, [])}
    rank = {"holds": 0, "unknown": 1, "violated": 2}
    for names, want_code in (("safety", 0), ("robot_safety,pair_deadlock", 0), ("proved", 0), ("hull_deadlock", 0),
                             ("deadlock", 3), ("liveness", 3)):
        code, doc = _scoped_json("--conclusions", names, str(CORRECTED))
        chosen = theory.resolve(names.split(","))
        assert doc["scope"]["conclusions"] == [c.id for c in chosen]
        mine = [v for cid, v in every.items()
                if any(cid == p or cid.startswith(p + ".") for c in chosen for p in c.premises)
                or any(c.open and cid == f"corrected.open.{c.id}" for c in chosen)]
        assert mine and doc["scope"]["verdict"] == max(mine, key=rank.__getitem__) == doc["verdict"]
        assert code == want_code and doc["verdicts"] == whole["verdicts"]   # the whole theories' verdicts stay
        assert {c["id"]: c["verdict"] for key in ("checks", "audit", "corrected") for c in doc.get(key, [])} == every
    assert set(theory.resolve(["safety"])) == {c for c in theory.CONCLUSIONS if c.id.endswith("_safety")}
    # every theorem without an open link, named here by hand so that a change to the declaration shows
    assert [c.id for c in theory.resolve(["proved"])] == ["robot_safety", "robot_free_step", "boundary_safety",
                                                          "boundary_free_step", "target_safety", "pair_deadlock",
                                                          "crowd_deadlock", "hull_deadlock", "hull_motion", "attract_motion", "target_approach", "target_search",
                                                          "quiet_search", "annulus_keep", "crowd_approach"]


def test_the_proved_scope_passes_beside_r1_walls_and_fails_on_the_reference() -> None:
    """``--conclusions proved`` covers T1 to T12, which need no corridor premise (an R1 chain has
    both hull ends on the static branch, where T8 claims nothing): ``examples/corridor.toml`` passes
    it while the whole theory is violated; the reference, on the paper preset, fails it."""
    corridor = EXAMPLES / "corridor.toml"
    code, doc = _scoped_json("--conclusions", "proved", str(corridor))
    assert code == 0 and doc["verdicts"]["corrected"] == "violated"
    code, doc = _scoped_json("--conclusions", "proved", str(REFERENCE))
    assert code == 1 and doc["scope"]["verdict"] == "violated"


def test_a_scoped_verdict_fails_on_a_premise_of_its_theorems_only(tmp_path: Path) -> None:
    """Six sensors break T6's sensor premise: the safety theorems still hold (exit 0), the pair
    theorem does not (exit 1, naming the premise); a robot started inside r_r^safe breaks T1's
    induction base, so the safety scope fails too. The reference's annulus (a liveness premise)
    fails liveness, not safety."""
    six = _corrected_file(tmp_path, "six", ("sensors = 8 ", "sensors = 6 "))
    assert _scoped_json("--conclusions", "safety", str(six))[0] == 0
    code, doc = _scoped_json("--conclusions", "pair_deadlock", str(six))
    assert code == 1 and doc["scope"]["verdict"] == "violated"
    code, out = run("check", "--theory", "corrected", "--conclusions", "pair_deadlock", "--brief", str(six))
    assert code == 1 and "violated corrected.deadlock.sensors" in out and "(--conclusions)" in out.splitlines()[1]
    near = _corrected_file(tmp_path, "near", ("[swarm]\n", "[swarm]\ninitial = [[5.0, 5.0, 0.0], [5.0, 6.0, 0.0]]\n"),
                           ("count = 10 ", "count = 2 "))
    code, out = run("check", "--theory", "corrected", "--conclusions", "safety", "--brief", str(near))
    assert code == 1 and "violated safety.initial_clearance" in out
    code, out = run("check", "--theory", "corrected", "--conclusions", "safety", "--brief", str(REFERENCE))
    assert code == 1 and "violated corrected.model" in out        # the reference runs the paper preset
    ref = _reference_corrected(tmp_path)
    assert _scoped_json("--conclusions", "safety", str(ref))[0] == 0
    code, out = run("check", "--theory", "corrected", "--conclusions", "liveness", "--brief", str(ref))
    assert code == 1 and "violated audit.liveness.annulus.t1" in out
    code, out = run("check", "--theory", "corrected", "--conclusions", "safety", "--brief", str(ref))
    assert "audit.liveness.annulus.t1" in out and "not counted: outside --conclusions" in out


def _reference_corrected(tmp_path: Path) -> Path:
    """``examples/reference.toml`` run by the corrected preset."""
    f = tmp_path / "reference-corrected.toml"
    assert "[controller]" not in REFERENCE.read_text()
    f.write_text(REFERENCE.read_text() + '\n[controller]\npreset = "corrected"\n')
    return f


@pytest.mark.parametrize("fmt", ["junit", "github", "text"])
def test_a_scoped_verdict_in_every_format(fmt: str, tmp_path: Path) -> None:
    code, out = run("check", "--theory", "corrected", "--conclusions", "safety", "--format", fmt, str(_reference_corrected(tmp_path)))
    assert code == 0
    if fmt == "junit":
        import xml.etree.ElementTree as ET

        root = ET.fromstring(out)
        suite = root.find("testsuite")
        assert suite is not None and suite.get("failures") == "0" and suite.get("errors") == "0"
        assert root.get("skipped") == suite.get("skipped") and root.get("tests") == suite.get("tests")
        skipped = {c.get("name") for c in suite if c.find("skipped") is not None}
        counted = {c.get("name") for c in suite if c.find("skipped") is None}
        assert {"audit.liveness.annulus.t1", "corrected.open.deadlock", "deadlock.d_max"} <= skipped
        assert counted == {"model.geometry", "assumption3.monotone.robot", "assumption3.monotone.target",
                           "assumption3.monotone.boundary", "safety.initial_clearance", "corrected.boundary.reading",
                           "corrected.model", "corrected.signal.float_reach.robot", "corrected.signal.float_reach.target",
                           "corrected.signal.float_reach.boundary", "corrected.arena.float_extent"}   # T1, T3 and T4's premises, written out here
        assert int(suite.get("tests", 0)) == len(skipped) + len(counted) == int(suite.get("skipped", 0)) + 11
    elif fmt == "github":
        assert "::error" not in out and "::warning" in out and "audit.liveness.annulus.t1" in out
    else:
        first = out.lstrip().splitlines()[0]
        assert first.startswith("holds under the corrected theory's robot_safety, boundary_safety, target_safety (--conclusions); "
                                "violated under the whole corrected theory: violated audit.liveness.annulus.t1; open links")
        assert "not counted: outside --conclusions" in out


def test_conclusions_refuses_bad_names_and_the_paper_theory(capsys: pytest.CaptureFixture[str]) -> None:
    def refusal(*argv: str) -> tuple[int, str]:
        err = io.StringIO()
        code = main(list(argv), out=io.StringIO(), err=err)
        return code, err.getvalue()

    code, said = refusal("check", "--conclusions", "safety", str(CORRECTED))
    assert code == 2 and "give --theory corrected" in said
    code, said = refusal("check", "--theory", "corrected", "--conclusions", "safty", str(CORRECTED))   # argparse's refusal
    assert code == 2 and "unknown conclusion 'safty'" in said and "robot_safety" in said
    code, said = refusal("check", "--theory", "corrected", "--conclusions", ",", str(CORRECTED))
    assert code == 2 and "no conclusion named" in said
    for text in ("proved,", ",proved", "safety,,proved"):
        code, said = refusal("check", "--theory", "corrected", "--conclusions", text, str(CORRECTED))
        assert code == 2 and "an empty name" in said and "target_search" in said, text
    assert capsys.readouterr() == ("", "")   # every refusal went to main's err


def test_repeated_conclusions_add_up_and_a_scoped_holds_promises_no_encapsulation(tmp_path: Path) -> None:
    """``--conclusions a --conclusions b`` is ``a,b`` (a gate never loses a scope silently); a
    ``holds`` for the safety theorems does not claim the far-below-the-promise line of --evidence."""
    broken = EXAMPLES / "broken" / "safety-initial-clearance.toml"
    code, out = run("check", "--theory", "corrected", "--conclusions", "safety", "--conclusions", "robot_free_step", "--brief", str(broken))
    assert code == 1 and "violated safety.initial_clearance" in out
    assert "robot_safety, boundary_safety, target_safety, robot_free_step" not in out   # declaration order
    assert "robot_safety, robot_free_step, boundary_safety, target_safety (--conclusions)" in out
    short = _corrected_file(tmp_path, "short", ("steps = 3000", "steps = 20"))
    code, out = run("check", "--theory", "corrected", "--conclusions", "safety", "--evidence", "2", "--brief", str(short))
    assert code == 0 and "(0/2;" in out and "far below the promise" not in out
    code, out = run("check", "--evidence", "2", "--brief", str(short))   # the paper's premises do promise it
    assert code == 0 and "far below the promise" in out
    code, out = run("check", "--theory", "corrected", "--conclusions", "safety,liveness", "--evidence", "2", "--brief", str(short))
    assert code == 3 and "far below the promise" not in out   # liveness is not proved: unknown, no promise either


@pytest.mark.parametrize("controller, noise, own, code, said", [
    ('preset = "paper"\n', "0.0", "paper", 1, 'set controller.preset = "corrected"'),
    ("", "0.0", "corrected", 0, None),
    ('robot_avoidance = "eq14"\n', "0.0", "corrected, modified", 1, "remove controller.robot_avoidance"),
    ("", "0.3", "corrected", 1, "set noise.level = 0"),
])
def test_the_corrected_theorems_cover_only_the_corrected_preset_without_noise(
        tmp_path: Path, controller: str, noise: str, own: str, code: int, said: str | None) -> None:
    """``corrected.model``, a premise of every corrected theorem: a scoped ``holds`` is given only
    to a file that runs the corrected preset (no decision option moved, here the paper's refuted
    Eq. 14 rule) with noise-free readings; the paper's theory does not ask it."""
    text = CORRECTED.read_text()
    own_line = next(line for line in text.splitlines() if line.startswith("preset = "))
    mine = controller if controller.startswith("preset") else controller + own_line + "\n"
    text = text.replace(own_line + "\n", mine, 1).replace("\nlevel = 0.0", f"\nlevel = {noise}", 1)
    f = tmp_path / "c.toml"
    f.write_text(text)
    assert P.load(f).noise.level == Fraction(noise)
    got, out = run("check", "--theory", "corrected", "--conclusions", "safety", "--brief", str(f))
    assert got == code
    model = next(c for c in check_params(P.load(f), theory="corrected").corrected if c.id == "corrected.model")
    assert (model.verdict == Verdict.HOLDS) == (said is None)
    if said is not None:
        assert "violated corrected.model" in out and said in " ".join(out.split())
    doc = json.loads(run("check", "--theory", "corrected", "--format", "json", str(f))[1])["files"][0]
    assert doc["controller"] == own
    assert run("check", str(f))[0] == 0          # the paper's theory does not ask it


@pytest.mark.parametrize("n", [12, 24])
def test_a_double_ring_at_contact_spacing_keeps_its_outward_cones(n: int) -> None:
    """Evidence for the open deadlock link, not a proof. ``n`` robots of ``examples/corrected.toml``
    on a circle, adjacent ones ``r_r^safe (1 + 1e-4)`` apart, and a second ring nestled inside, each
    inner robot ``r_r^safe (1 + 1e-4)`` from two outer ones; random headings; open space. Every outer
    robot has an outward cone of ``360 / n`` degrees whose steps approach no real robot. Its sensors
    hear two or three robots at once (signals add, the case T6 leaves open), yet the robot
    certificate passes every one of the 720 headings tried (step ``d_max / 8``) that lies inside
    that cone, about ``720 / n`` of them; and no
    certified heading of any robot approaches a real neighbour by more than the reciprocal share
    (T1, recomputed from the positions by ``reciprocal_excess``)."""
    import math

    import numpy as np

    from encapverify.sim import numpy_path as NP
    from encapverify.sim.setup import build

    rs = float(P.load(CORRECTED).robot.r_safe)
    s = rs * (1 + 1e-4)
    R = s / (2 * math.sin(math.pi / n))
    a = 2 * np.pi * np.arange(n) / n
    outer = np.c_[30 + R * np.cos(a), 30 + R * np.sin(a)]
    Ri = R * math.cos(math.pi / n) - math.sqrt(s * s - s * s / 4)     # in the gap, s from both outer robots
    b = a + math.pi / n
    inner = np.c_[30 + Ri * np.cos(b), 30 + Ri * np.sin(b)]
    keep = [0]
    for k in range(1, n):                                    # thin the inner ring to spacing >= s
        # s (1 - 1e-9): the nestled ring's chords can equal s up to rounding (for n = 12 every other gap)
        if min(np.hypot(*(inner[k] - inner[keep[-1]])), np.hypot(*(inner[k] - inner[0]))) >= s * (1 - 1e-9):
            keep.append(k)
    pos = np.r_[outer, inner[keep]]
    m = len(pos)
    gap = np.hypot(pos[:, None, 0] - pos[None, :, 0], pos[:, None, 1] - pos[None, :, 1]) + np.eye(m) * 1e9
    assert gap.min() >= rs
    text = _without_controller().replace("count = 10 ", f"count = {m} ").replace("width = 20.0", "width = 100.0")
    text = text.replace("height = 20.0", "height = 100.0").replace("center = [10.0, 10.0]", "center = [90.0, 90.0]")
    prm = P.loads(text + '\n[controller]\npreset = "corrected"\nkernel = "numpy"\n', "rings.toml")
    su = build(prm)
    gam = np.random.default_rng(n).uniform(0, 2 * np.pi, m)
    st = NP.new_state(su, pos[None].copy(), gam[None].copy(), np.ones((1, m)), np.zeros((1, m)))
    sx, sy = NP.sensor_points(su, pos[:, 0], pos[:, 1], gam)
    zr = NP.robot_readings(su, st.pos, np.zeros(m, dtype=int), np.arange(m), sx, sy)
    dist = np.hypot(sx[:, :, None] - pos[None, None, :, 0], sy[:, :, None] - pos[None, None, :, 1])  # (robot, sensor, other)
    dist[np.arange(m), :, np.arange(m)] = np.inf
    heard = (dist < float(prm.robot.beta)).sum(axis=2)                                             # robots each sensor hears
    assert np.array_equal(heard > 0, zr > 0)
    geo = NP.cert_geometry(su, zr)
    th = np.linspace(0, 2 * np.pi, 720, endpoint=False)     # headings in each robot's own frame
    d = su.d_max / 8
    px, py = d * np.cos(th), d * np.sin(th)
    for r in range(m):
        ok = NP.cert_distance(su, geo, np.full(720, r), 2 * px, 2 * py) >= su.reciprocal_threshold(np.full(720, d))
        world = th + gam[r]
        rel = np.delete(pos, r, axis=0) - pos[r]
        wx, wy = d * np.cos(world), d * np.sin(world)
        real = np.all(reciprocal_excess(wx[:, None], wy[:, None], rel[:, 0], rel[:, 1], rs) <= 0, axis=1)
        assert not (ok & ~real).any(), r
        if r < n:
            inside = np.abs(np.angle(np.exp(1j * (world - a[r])))) < np.pi / n - 1e-9     # the open outward cone
            assert heard[r].max() >= 2 and inside.sum() >= 720 // n - 2 and ok[inside].all(), r


def test_a_decision_stopped_after_the_file_was_read_keeps_its_controller() -> None:
    from encapverify.checker import Progress, check_params, undecided_result

    prog = Progress()
    done = check_params(P.load(CORRECTED), theory="corrected", progress=prog)
    assert prog.controller == done.controller == "corrected"
    prog.done = prog.done[:3]                       # as if stopped after three checks
    stopped = undecided_result(str(CORRECTED), prog, "the time bound", "raise --timeout", theory="corrected")
    assert stopped.controller == "corrected" and stopped.to_json()["controller"] == "corrected"
    assert undecided_result(str(CORRECTED), Progress(), "the time bound", "raise --timeout").to_json()["controller"] is None


def test_corrected_model_reads_the_effective_options() -> None:
    """The paper preset with every decision option set to the corrected preset's value runs the
    corrected controller, so the theorems cover it; an explicit option that would still differ
    under the corrected preset is named in the same repair as the preset; noise takes a run
    outside the theorems for ``covered_by_theorem`` too; ``synth``'s phrase says what still fails."""
    from encapverify import api, synth
    from encapverify.params import PRESETS, option_text

    base = _without_controller()
    same = "".join(f"{k} = {option_text(v) if isinstance(v, bool) or not isinstance(v, str) else chr(34) + v + chr(34)}\n"
                   for k, v in PRESETS["corrected"].items() if v != PRESETS["paper"][k])
    prm = P.loads(base + '[controller]\npreset = "paper"\n' + same, "same.toml")
    model = next(c for c in check_params(prm, theory="corrected").corrected if c.id == "corrected.model")
    assert model.verdict == Verdict.HOLDS and api.covered_by_theorem(prm)
    prm = P.loads(base + '[controller]\npreset = "paper"\nargmax_ties = "center"\n', "two.toml")
    model = next(c for c in check_params(prm, theory="corrected").corrected if c.id == "corrected.model")
    assert model.verdict == Verdict.VIOLATED and model.repair is not None
    assert 'set controller.preset = "corrected"' in model.repair and "remove controller.argmax_ties" in model.repair
    noisy = P.loads(base.replace("\nlevel = 0.0", "\nlevel = 0.1", 1) + '[controller]\npreset = "corrected"\n', "noisy.toml")
    assert not api.covered_by_theorem(noisy)
    assert synth.holds_phrase(noisy, "corrected").startswith("every check holds but corrected.model (the file runs noise.level = 0.1")
    assert synth.holds_phrase(noisy, "paper") == "every check holds"


def test_a_law_that_underflows_in_doubles_fails_the_float_reach_premise(tmp_path: Path) -> None:
    """An exponential law with beta / scale = 4000 is 0 in doubles far inside beta, so a robot near
    the source reads nothing and the certificates take it to be absent; the premise names the kind
    and the target. The built-in laws of the examples stay positive up to beta (1 - 10^-6)."""
    import math

    from encapverify import readings

    text = CORRECTED.read_text()
    assert text.count('signal = { law = "inverse_square" }') == 2
    f = tmp_path / "under.toml"
    f.write_text(text.replace('signal = { law = "inverse_square" }', 'signal = { law = "exponential", scale = 0.002 }'))
    prm = P.load(f)
    got = {c.id: c for c in check_params(prm, theory="corrected").corrected}
    assert got["corrected.signal.float_reach.target"].verdict == Verdict.VIOLATED
    assert "target t1" in got["corrected.signal.float_reach.target"].message
    assert got["corrected.signal.float_reach.boundary"].verdict == Verdict.VIOLATED
    assert got["corrected.signal.float_reach.robot"].verdict == Verdict.HOLDS
    # the exact law is positive there; in doubles both exponentials underflow to 0
    assert math.exp(-8 * (1 - 1e-6) / 0.002) == 0.0
    assert readings.reading(prm.targets[0].signal, 8.0, 4.0) == 0.0
    for path in (CORRECTED, REFERENCE, EXAMPLES / "three-targets.toml"):
        ok = {c.id: c.verdict for c in check_params(P.load(path), theory="corrected").corrected}
        assert all(ok[f"corrected.signal.float_reach.{k}"] == Verdict.HOLDS for k in ("robot", "target", "boundary")), path
    assert not theory.premises_met("robot_safety", ("corrected.signal.float_reach.robot",))


@pytest.mark.parametrize(("scale", "verdict"), [("0.0023", Verdict.HOLDS), ("0.00229999", Verdict.VIOLATED),
                                                ("138000", Verdict.HOLDS), ("138000.001", Verdict.VIOLATED)])
def test_the_exponential_law_range_of_the_float_premise_is_decided_exactly(tmp_path: Path, scale: str, verdict: Verdict) -> None:
    """beta_r / scale within [10^-5, 600], ends included (beta_r = 1.38: scale 0.0023 gives exactly 600 and
    138000 exactly 10^-5); measured, over that range B_inverse(B(d)) stays within 6e-12 of d (relative to beta)."""
    text = CORRECTED.read_text()
    old = 'signal = { law = "inverse_square", strength = 1.0 }'
    assert old in text
    f = tmp_path / "exp.toml"
    f.write_text(text.replace(old, f'signal = {{ law = "exponential", scale = {scale} }}'))
    got = {c.id: c for c in check_params(P.load(f), theory="corrected").corrected}["corrected.signal.float_reach.robot"]
    assert got.verdict == verdict, got.message
    if verdict == Verdict.VIOLATED:
        assert "[0.00001, 600]" in got.message and got.repair


def test_an_expression_law_leaves_the_float_premise_undecided(tmp_path: Path) -> None:
    """An expression law that is exactly inverse-square but reads 0 in doubles for most distances below
    beta (the cancellation ``(a d + 1e16) - 1e16``): the exact monotonicity check holds, so only the
    float premise can stop it, and it says ``unknown`` for every expression law."""
    from encapverify import readings

    expr = "strength*(1/d^2 - 1/beta^2)*((0.7272*d + 10000000000000000) - 10000000000000000)/(0.7272*d)"
    text = CORRECTED.read_text().replace('signal = { law = "inverse_square", strength = 1.0 }',
                                         f'signal = {{ law = "expression", strength = 1.0, expr = "{expr}" }}')
    f = tmp_path / "expr.toml"
    f.write_text(text)
    prm = P.load(f)
    assert readings.reading(prm.robot.signal, 1.38, 1.0) == 0.0          # 0 in doubles at d = 1 < beta_r
    res = check_params(prm, theory="corrected")
    every = {c.id: c for c in (*res.checks, *res.audit, *res.corrected)}
    assert every["assumption3.monotone.robot"].verdict == Verdict.HOLDS
    assert every["corrected.signal.float_reach.robot"].verdict == Verdict.UNKNOWN
    assert "expression law" in every["corrected.signal.float_reach.robot"].message


def test_a_replay_runs_only_the_theorem_check_its_record_names() -> None:
    from encapverify.falsifier import monitors as M

    assert M.theorems_named(f"{M.T9_WHAT} robot 1 ...") == ("target_approach",)
    assert M.theorems_named(f"{M.T10_WHAT} robot 1 ...") == ("target_search",)
    assert M.theorems_named(f"{M.HULL_WHAT} robot 1 ...") == ("hull_deadlock",)
    assert M.theorems_named(f"{M.T13_WHAT} robot 1 ...") == ("hull_motion",)
    assert M.theorems_named("1 of 1 targets not encapsulated") == ()


def test_r4_a_target_in_the_corner_has_room_for_five_robots_only() -> None:
    """R4 (docs/theory.md): with `examples/corrected.toml`'s target moved to (2.2, 2.2), every premise of
    the paper holds, but the band r_e^safe wide along the walls cuts into the annulus. Six robots
    r_r^safe apart do not fit in what is left (the arithmetic of R4, in exact fractions: the arc's span
    has cosine -24/25, two robots' bearings differ by at least acos(799/968), and T_5(799/968) < -24/25
    with 799/968 >= cos(pi/5)); five do (placed here). The corrected premise corrected.liveness.room
    fails there, with its repair, at an exact tie it holds, and in the simulator no episode gets six
    robots into the annulus."""
    import math
    from fractions import Fraction as Fr

    import numpy as np

    from encapverify.sim import simulate

    def room(prm: P.Params) -> Verdict:
        """The verdict on corrected.liveness.room.t1."""
        return next(c for c in check_params(prm, theory="corrected").corrected if c.id == "corrected.liveness.room.t1").verdict

    text = CORRECTED.read_text()
    assert "center = [10.0, 10.0]" in text
    corner = P.loads(text.replace("center = [10.0, 10.0]", "center = [2.2, 2.2]"), "corner.toml")
    res = check_params(corner, theory="corrected")
    assert dict(res.verdicts)["paper"] == Verdict.HOLDS
    found = next(c for c in res.corrected if c.id == "corrected.liveness.room.t1")
    assert found.verdict == Verdict.VIOLATED and found.repair is not None and "3.2" in found.repair
    assert {c.id for c in (*res.checks, *res.audit, *res.corrected) if c.verdict == Verdict.VIOLATED} == {"corrected.liveness.room.t1"}
    tie = P.loads(text.replace("center = [10.0, 10.0]", "center = [3.2, 3.2]"), "tie.toml")
    assert room(tie) == Verdict.HOLDS
    near = P.loads(text.replace("center = [10.0, 10.0]", "center = [3.2, 3.1999999999]"), "near.toml")
    assert room(near) == Verdict.VIOLATED
    # the counting, exactly: a = 2.2 - 1, R1 = 2, R2 = 2.2, s = 1.3
    a, R1, R2, s = Fr(12, 10), Fr(2), Fr(22, 10), Fr(13, 10)
    assert (R2 - R1) * R2 <= s * s                        # the narrow annulus of block separation
    t = a / R1
    u1, u2 = (Fr(4, 5), -t), (-t, Fr(4, 5))               # (1 - t^2) = (4/5)^2
    assert u1[0] ** 2 + u1[1] ** 2 == 1 and u1[0] * u2[0] + u1[1] * u2[1] == Fr(-24, 25)
    c = 1 - s * s / (2 * R2 * R2)
    assert c == Fr(799, 968) and (4 * c - 1) ** 2 >= 5     # c >= cos(pi/5) = (1 + sqrt 5) / 4
    assert 16 * c ** 5 - 20 * c ** 3 + 5 * c < Fr(-24, 25)
    # five fit: 2.19 from the target, 35.3 degrees apart from -32 degrees
    g = np.array([2.2, 2.2])
    pts = np.array([g + 2.19 * np.array([math.cos(math.radians(-32 + 35.3 * k)), math.sin(math.radians(-32 + 35.3 * k))])
                    for k in range(5)])
    radii = np.hypot(*(pts - g).T)
    assert np.all(pts >= 1.0) and np.all((radii > 2.0) & (radii <= 2.2))
    assert min(np.hypot(*(pts[i] - pts[j])) for i in range(5) for j in range(i)) >= 1.3
    # the premise on a disk, a polygon and a second target: exact ties hold, a hair nearer fails
    disk = text.replace('shape = "rectangle"', 'shape = "disk"').replace("width = 20.0", "radius = 11.0").replace("height = 20.0\n", "")
    for shape_text, centre, want in ((disk, "[7.8, 0.0]", Verdict.HOLDS), (disk, "[7.8000001, 0.0]", Verdict.VIOLATED),
                                     (disk, "[4.68, 6.24]", Verdict.HOLDS)):
        assert room(P.loads(shape_text.replace("center = [10.0, 10.0]", f"center = {centre}"), "disk.toml")) == want, centre
    poly = text.replace('shape = "rectangle"', 'shape = "polygon"\nvertices = [[0, 0], [20, 0], [20, 20], [0, 20]]')
    poly = poly.replace("width = 20.0\n", "").replace("height = 20.0\n", "")
    for centre, want in (("[16.8, 10.0]", Verdict.HOLDS), ("[16.80000001, 10.0]", Verdict.VIOLATED)):
        assert room(P.loads(poly.replace("center = [10.0, 10.0]", f"center = {centre}"), "poly.toml")) == want, centre
    two = text.replace('center = [10.0, 10.0]', 'center = [10.0, 10.0]\n\n[[targets]]\nname = "t2"\ncenter = [17.0, 2.5]\nrequired = 1')
    got = {c.id: c.verdict for c in check_params(P.loads(two, "two.toml"), theory="corrected").corrected if "room" in c.id}
    assert got == {"corrected.liveness.room.t1": Verdict.HOLDS, "corrected.liveness.room.t2": Verdict.VIOLATED}
    sim = simulate(corner, 4, 3000, 1, trace=True)
    assert sim.trace is not None
    d = np.hypot(sim.trace.positions[..., 0] - 2.2, sim.trace.positions[..., 1] - 2.2)
    assert ((d > 2.0) & (d <= 2.2)).sum(axis=-1).max() <= 5 and (sim.trace.encapsulated_at < 0).all()


def test_an_open_conclusion_asks_the_premises_of_the_theorems_it_rests_on(tmp_path) -> None:
    """``deadlock`` and ``liveness`` compose proved theorems (T6, T13, T14; T9 to T12, T15 and
    deadlock): each asks every premise those ask, so a file outside one of them is ``violated``
    under ``--conclusions deadlock``, not ``unknown`` (it was, for a failing
    ``corrected.certificate.free_step``, which T6's link ``cert.free_step`` needs)."""
    by = {c.id: c for c in theory.CONCLUSIONS}
    order = [c.id for c in theory.CONCLUSIONS]
    assert by["deadlock"].rests_on and by["liveness"].rests_on
    for c in theory.CONCLUSIONS:
        for r in c.rests_on:
            assert order.index(r) < order.index(c.id), (c.id, r)
            assert set(by[r].premises) <= set(c.premises), (c.id, r, set(by[r].premises) - set(c.premises))
    assert "deadlock" in by["liveness"].rests_on and "corrected.certificate.free_step" in by["deadlock"].premises
    text = (EXAMPLES / "corrected.toml").read_text()
    assert "\nbeta = 1.38 " in text
    f = tmp_path / "deaf.toml"
    f.write_text(text.replace("\nbeta = 1.38 ", "\nbeta = 1.0 ", 1))
    from encapverify.checker import scoped

    res = check_params(P.load(f), theory="corrected")
    assert next(x for x in res.corrected if x.id == "corrected.certificate.free_step").verdict == Verdict.VIOLATED
    for name in ("deadlock", "liveness"):
        assert scoped(res, [name]).scope_verdict == Verdict.VIOLATED, name
    assert scoped(check_params(P.load(CORRECTED), theory="corrected"), ["deadlock"]).scope_verdict == Verdict.UNKNOWN


def test_every_link_is_named_in_its_own_theorems_section() -> None:
    """A conclusion's links appear in the section of docs/theory.md its text cites (``docs/theory.md T7``),
    not only somewhere in the page: T7, T8, T13 and T14 declared ``v1.reading`` and ``cert.arc``, T9
    ``wall.chord`` and T15 ``cert.arc`` without naming them in their proofs."""
    import re

    text = (proofs.default_dir().parent / "docs" / "theory.md").read_text()
    heads = list(re.finditer(r"^### (T\d+)\. ", text, re.M))
    sections = {}
    for m in heads:
        end = text.find("\n### ", m.end())
        sections[m.group(1)] = text[m.start(): end if end >= 0 else len(text)]
    checked = 0
    for c in theory.CONCLUSIONS:
        cited = re.findall(r"docs/theory\.md (T\d+)", c.what)
        if not cited:
            assert c.open, c.id   # the open conclusions' links are named in "Open links"
            continue
        body = "".join(sections[t] for t in cited)
        assert [link for link in c.links if f"`{link}`" not in body] == [], c.id
        checked += 1
    assert checked >= 14
