"""Whole runs: identical paths, determinism, monitors recomputed from traces, the CLI. docs/interface.md section 4."""

from __future__ import annotations

import io
import json
import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from encapverify.cli import main
from encapverify.errors import UsageError
from encapverify.params import loads
from encapverify.sim import engine, simulate
from encapverify.sim.invariants import recompute
from encapverify.sim.setup import build

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
REF = (EXAMPLES / "reference.toml").read_text()


def variant(name: str, *subs: tuple[str, str], controller: str = "") -> tuple[str, str]:
    text = REF
    for a, b in subs:
        assert a in text, a
        text = text.replace(a, b)
    if controller:
        text += "\n[controller]\n" + controller + "\n"
    return name, text


RECT = 'shape = "rectangle"                # corner at (0, 0)\nwidth = 20.0\nheight = 20.0'
VARIANTS = [
    variant("reference"),
    variant("noise_sensor", ("level = 0.0", "level = 0.15"), ("truncate_static = 1.0", "truncate_static = 0.6"),
            ("static_threshold_scale = 1.0", "static_threshold_scale = 0.4")),
    variant("noise_robot", ("level = 0.0", "level = 0.2"), ('mode = "per_sensor"', 'mode = "per_robot"')),
    variant("noise_swarm", ("level = 0.0", "level = 0.2"), ('mode = "per_sensor"', 'mode = "per_swarm"')),
    variant("async", ("update_period = [1]", "update_period = [1, 2, 3, 4]"), ("start_offset = [0]", "start_offset = [0, 1, 2, 3, 4, 5]")),
    variant("options", ("update_period = [1]", "update_period = [1, 2]"),
            controller='zero_reading = "beta"\nlower_root = "respect"\nbracket = "both"\nargmax_ties = "center"\n'
                       'fallback_ties = "random"\nstatic_conflict = "stronger"\nattract_angle = "sensor"\nencapsulation = "exactly"\nhold = "repeat"'),
    variant("first_ties", controller='argmax_ties = "first"\nmin_step = 0.01\nrun_after_success = true'),
    variant("laws", ('signal = { law = "inverse_square", strength = 1.0 }', 'signal = { law = "linear", strength = 2.0 }'),
            ('signal = { law = "inverse_square" }\n\n[target_defaults]', 'signal = { law = "exponential", scale = 0.7 }\n\n[target_defaults]')),
    variant("disk", (RECT, 'shape = "disk"\nradius = 11.0'), ("center = [10.0, 10.0]", "center = [0.0, 0.0]")),
    variant("polygon", (RECT, 'shape = "polygon"\nvertices = [[0, 0], [20, 0], [24, 10], [20, 20], [0, 20]]')),
    ("asymmetric", (EXAMPLES / "asymmetric.toml").read_text()),
    variant("corrected", controller='preset = "corrected"'),
    variant("corrected_async", ("update_period = [1]", "update_period = [1, 2, 3]"), ("start_offset = [0]", "start_offset = [0, 1, 2]"),
            controller='preset = "corrected"\nargmax_ties = "center"\nfallback_ties = "random"\nattract_angle = "sensor"\nmin_step = 0.01'),
    variant("corrected_noise", ("level = 0.0", "level = 0.15"), controller='preset = "corrected"\nargmax_ties = "first"'),
    ("corrected_asymmetric", (EXAMPLES / "asymmetric.toml").read_text() + '\n[controller]\npreset = "corrected"\n'),
]

CROWDED = REF.replace("beta = 1.38", "beta = 0.6").replace("required = 6", "required = 9").replace("count = 10", "count = 14")


@pytest.mark.parametrize(("name", "text"), VARIANTS, ids=[v[0] for v in VARIANTS])
def test_compiled_kernel_is_bit_identical_to_numpy(name: str, text: str) -> None:
    p = loads(text, f"{name}.toml")
    a = simulate(p, episodes=[0, 5], steps=150, seed=4, trace=True, kernel="numba")
    b = simulate(p, episodes=[0, 5], steps=150, seed=4, trace=True, kernel="numpy")
    assert a.trace is not None and b.trace is not None
    assert np.array_equal(a.trace.positions, b.trace.positions)
    assert np.array_equal(a.trace.headings, b.trace.headings)
    assert [e.to_json() for e in a.episodes] == [e.to_json() for e in b.episodes]
    for x, y in zip(a.episodes, b.episodes, strict=True):
        assert np.array_equal(x.margins, y.margins)


def test_episode_is_the_same_in_any_batch() -> None:
    p = loads(REF, "ref.toml")
    whole = simulate(p, episodes=6, steps=200, seed=9, trace=True, kernel="numba")
    alone = simulate(p, episodes=[4], steps=200, seed=9, trace=True, kernel="numba")
    small = simulate(p, episodes=6, steps=200, seed=9, trace=True, kernel="numba", batch=2)
    assert whole.trace is not None and alone.trace is not None and small.trace is not None
    assert np.array_equal(whole.trace.positions[4], alone.trace.positions[0])
    assert np.array_equal(whole.trace.positions, small.trace.positions)
    assert whole.episodes[4].to_json() == alone.episodes[0].to_json()
    other = simulate(p, episodes=[4], steps=200, seed=10, trace=True, kernel="numba")
    assert other.trace is not None and not np.array_equal(other.trace.positions, alone.trace.positions)


def test_reference_encapsulates_without_collisions() -> None:
    r = simulate(loads(REF, "ref.toml"), episodes=30, kernel="numba")
    s = r.summary()
    assert s["success_rate"] == 1.0
    assert s["collisions"] == {"robot": 0, "target": 0, "boundary": 0}
    assert s["deadlock_steps"] == 0
    assert all(e.first_violation is None for e in r.episodes)
    assert s["min_clearance"]["robot"] >= 1.3 and s["min_clearance"]["target"] >= 2.0 and s["min_clearance"]["boundary"] >= 1.0


def test_short_influence_and_crowded_target_collide() -> None:
    """beta_r = 0.6, well below r_r^safe = 1.3, and n_g = 9: robots meet before they sense each other."""
    p = loads(CROWDED, "crowded.toml")
    r = simulate(p, episodes=4, steps=600, kernel="numba", trace=True)
    assert r.summary()["collisions"]["robot"] > 0
    for e in r.episodes:
        v = e.first_violation
        assert v is not None and v.kind == "robot" and v.margin < 0
        assert e.margins[v.step, 0] < 0 and np.all(e.margins[: v.step, 0] >= 0)
        i, j = v.robots()
        assert r.trace is not None
        pos = r.trace.positions[e.index, v.step]
        assert math.dist(pos[i], pos[j]) < 1.3


@pytest.mark.parametrize("text", [REF, CROWDED, VARIANTS[8][1], VARIANTS[4][1]], ids=["reference", "crowded", "disk", "async"])
def test_monitors_recompute_from_the_trace(text: str) -> None:
    p = loads(text, "t.toml")
    r = simulate(p, episodes=3, steps=800, seed=2, trace=True, kernel="numba")
    tr = r.trace
    assert tr is not None
    sync = p.simulation.update_period == (1,)
    for q, e in enumerate(r.episodes):
        rc = recompute(p, tr.positions[q], tr.encapsulated_at[q], int(tr.end_step[q]))
        assert rc.collisions == e.collisions
        for k in ("robot", "target", "boundary"):
            assert rc.min_clearance[k] == pytest.approx(e.min_clearance[k], abs=1e-9)
        assert rc.path_length == pytest.approx(e.path_length, rel=1e-9)
        assert rc.encapsulated_at == e.encapsulated_at
        if sync:
            assert rc.deadlock_steps == e.deadlock_steps
        assert e.steps_run == int(tr.end_step[q])


def test_shut_off_stops_the_ring_and_silences_the_target() -> None:
    p = loads(REF + "\n[controller]\nrun_after_success = true\n", "after.toml")
    r = simulate(p, episodes=2, steps=500, seed=3, trace=True, kernel="numba")
    assert r.trace is not None
    for q, e in enumerate(r.episodes):
        t = e.encapsulated_at["t1"]
        assert t is not None and e.steps_run == 500
        P = r.trace.positions[q]
        d = np.hypot(P[t, :, 0] - 10, P[t, :, 1] - 10)
        ring = (d > 2.0) & (d <= 2.14)
        assert ring.sum() >= 6
        assert np.array_equal(P[t:, ring], np.broadcast_to(P[t, ring], P[t:, ring].shape))
        assert not np.array_equal(P[t:, ~ring], np.broadcast_to(P[t, ~ring], P[t:, ~ring].shape))


def test_asynchronous_schedule_is_obeyed() -> None:
    text = REF.replace("update_period = [1]", "update_period = [3]").replace("start_offset = [0]", "start_offset = [2]")
    r = simulate(loads(text, "a.toml"), episodes=1, steps=60, trace=True, kernel="numba")
    assert r.trace is not None
    moved = np.any(r.trace.headings[0, 1:] != r.trace.headings[0, :-1], axis=1) | np.any(
        np.any(r.trace.positions[0, 1:] != r.trace.positions[0, :-1], axis=2), axis=1)
    steps = np.nonzero(moved)[0] + 1
    assert set(steps) <= {t for t in range(1, 61) if (t - 1 - 2) % 3 == 0 and t - 1 >= 2}
    assert r.episodes[0].update_period == (3,) * 10 and r.episodes[0].start_offset == (2,) * 10


def test_safe_random_placement() -> None:
    p = loads(REF.replace("count = 10", "count = 40"), "many.toml")
    su = build(p)
    for k in range(20):
        pos, gam = engine.place(su, engine.episode_streams(1, k)["placement"])
        d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
        np.fill_diagonal(d, np.inf)
        assert d.min() >= 1.3
        assert np.all(np.hypot(pos[:, 0] - 10, pos[:, 1] - 10) >= 2.0)
        assert np.all((pos >= 1.0) & (pos <= 19.0))
        assert np.all((gam >= 0) & (gam < 2 * math.pi))


def test_given_initial_state_is_used() -> None:
    rows = ",".join(f"[{2 + 1.6 * i}, 3.0, {10 * i}]" for i in range(10))
    p = loads(REF.replace("count = 10", f"count = 10\ninitial = [{rows}]"), "init.toml")
    r = simulate(p, episodes=2, steps=5, trace=True, kernel="numba")
    assert r.trace is not None
    assert np.allclose(r.trace.positions[:, 0, :, 0], [[2 + 1.6 * i for i in range(10)]] * 2)
    assert np.allclose(r.trace.headings[0, 0], [math.radians(10 * i) for i in range(10)])


def test_noise_modes_share_draws_as_documented() -> None:
    base = REF.replace("level = 0.0", "level = 0.3").replace("truncate = 1.0", "truncate = 0.5").replace("truncate_static = 1.0", "truncate_static = 0.2")
    for mode in ("per_sensor", "per_robot", "per_swarm"):
        su = build(loads(base.replace('mode = "per_sensor"', f'mode = "{mode}"'), "n.toml"))
        m = engine.noise_chunk(su, np.random.default_rng(0), 50)
        nz = 1.0 - m
        assert np.all(np.abs(nz[..., 0]) <= 0.5) and np.all(np.abs(nz[..., 1:]) <= 0.2)
        assert nz.std() > 0.05
        if mode != "per_sensor":
            assert np.all(nz == nz[:, :, :1, :])
        if mode == "per_swarm":
            assert np.all(nz == nz[:, :1, :1, :])


def test_expression_laws_run_on_the_numpy_path() -> None:
    text = REF.replace('signal = { law = "inverse_square", strength = 1.0 }', 'signal = { law = "expression", expr = "strength*(1/d^2 - 1/beta^2)" }')
    p = loads(text, "e.toml")
    r = simulate(p, episodes=2, steps=400)
    assert r.kernel == "numpy"
    assert r.summary()["collisions"]["robot"] == 0
    with pytest.raises(UsageError):
        simulate(p, episodes=1, steps=5, kernel="numba")


def test_grid_and_dense_sensing_agree() -> None:
    rows = REF.replace("count = 10", "count = 300").replace("width = 20.0", "width = 60.0").replace("height = 20.0", "height = 60.0")
    rows = rows.replace("center = [10.0, 10.0]", "center = [30.0, 30.0]")
    a = simulate(loads(rows + '\n[controller]\ngrid = "always"\n', "g.toml"), episodes=2, steps=60, trace=True, kernel="numba")
    b = simulate(loads(rows + '\n[controller]\ngrid = "never"\n', "g.toml"), episodes=2, steps=60, trace=True, kernel="numba")
    assert a.trace is not None and b.trace is not None
    assert np.array_equal(a.trace.positions, b.trace.positions)
    assert [e.to_json() for e in a.episodes] == [e.to_json() for e in b.episodes]


@pytest.mark.slow
def test_dask_workers_give_the_same_episodes() -> None:
    from distributed import Client, LocalCluster

    p = loads(REF, "ref.toml")
    local = simulate(p, episodes=6, steps=150, seed=5, kernel="numpy", trace=True)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, Client(cluster) as client:
        far = engine.simulate_dask(p, list(range(6)), 150, 5, client=client, kernel="numpy", trace=True)
    assert [e.to_json() for e in far.episodes] == [e.to_json() for e in local.episodes]
    assert far.trace is not None and local.trace is not None
    assert np.array_equal(far.trace.positions, local.trace.positions)


def run_cli(*args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = main(["simulate", *args], out, err)
    return code, out.getvalue(), err.getvalue()


def test_cli_json_and_trace(tmp_path: Path) -> None:
    trace = tmp_path / "t.npz"
    code, out, _ = run_cli(str(EXAMPLES / "reference.toml"), "--episodes", "3", "--steps", "300", "--format", "json", "--trace", str(trace))
    assert code == 0
    doc = json.loads(out)
    assert set(doc) == {"episodes", "summary"}
    ep = doc["episodes"][0]
    for key in ("index", "seed", "success", "encapsulated_at", "path_length", "collisions", "min_clearance", "deadlock_steps"):
        assert key in ep
    assert set(ep["collisions"]) == {"robot", "target", "boundary"}
    with np.load(trace) as z:
        assert z["positions"].shape == (3, 301, 10, 2)
        assert z["headings"].shape == (3, 301, 10)
        assert z["target_centers"].tolist() == [[10.0, 10.0]]
        enc = z["encapsulated_at"]
        assert enc.shape == (3, 1)
        assert [(-1 if e["encapsulated_at"]["t1"] is None else e["encapsulated_at"]["t1"]) for e in doc["episodes"]] == enc[:, 0].tolist()


def test_cli_text_summary_and_animation(tmp_path: Path) -> None:
    gif = tmp_path / "a.gif"
    code, out, _ = run_cli(str(EXAMPLES / "reference.toml"), "--episodes", "2", "--steps", "40", "--animate", str(gif))
    assert code == 0
    for word in ("success rate", "time to encapsulate", "path length", "collisions", "min clearance", "deadlock steps"):
        assert word in out
    assert gif.stat().st_size > 1000 and gif.read_bytes()[:3] == b"GIF"


def test_cli_bad_input(tmp_path: Path) -> None:
    assert run_cli(str(tmp_path / "missing.toml"))[0] == 2
    code, _, err = run_cli(str(EXAMPLES / "reference.toml"), "--trace", str(tmp_path / "x.txt"))
    assert code == 2 and ".npz" in err
    assert run_cli(str(EXAMPLES / "reference.toml"), "--episodes", "0")[0] == 2


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_on_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    from encapverify.commands import simulate as cmd

    monkeypatch.setattr(cmd, "PROGRESS_ABOVE", 1)
    err = _Terminal()
    p = loads(REF, "ref.toml")
    res = cmd._run_local(p, [0, 1], 100, 1, False, "numba", err)
    plain = simulate(p, episodes=2, steps=100, seed=1, kernel="numba")
    assert [e.to_json() for e in res.episodes] == [e.to_json() for e in plain.episodes]
    assert "simulating" in err.getvalue()


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
def test_a_collision_is_a_shortfall_beyond_the_tolerance(kernel: str) -> None:
    """The collision counter and the first violation count a clearance only when it is short of
    r_safe by more than COLLISION_TOLERANCE of it: a chain at exact contact (float clearances
    about 1e-15 short) and one 1e-9 short count nothing; one 1e-5 short counts from step 0, with
    the margin recomputed here."""
    from encapverify.falsifier.monitors import TOLERANCE
    from encapverify.sim.setup import COLLISION_TOLERANCE
    from tests.test_corridor import diagonal_text

    assert Fraction(str(COLLISION_TOLERANCE)) == TOLERANCE == Fraction(1, 10**7)
    for gap, counted in ((0.0, False), (-1e-9, False), (-1e-5, True)):
        res = simulate(loads(diagonal_text(gap), "diag.toml"), 1, 5, seed=1, kernel=kernel)
        e = res.episodes[0]
        assert (e.collisions["robot"] > 0) == counted and (e.first_violation is not None) == counted, gap
        if counted:
            assert e.first_violation is not None and e.first_violation.step == 0 and e.first_violation.kind == "robot"
            assert e.first_violation.margin == pytest.approx(1.3 * (1 - 1e-5) - 1.3, rel=1e-6)
