"""Section VI experiments: the data points match the paper's settings, tiny runs give tables that
agree with their own per-run rows, figures are deterministic, and the command writes its files."""

from __future__ import annotations

import csv
import io
import math
from dataclasses import replace
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from encapverify import experiments as X
from encapverify import params, signals
from encapverify.checker import check_params
from encapverify.cli import main
from encapverify.verdict import Verdict

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(scope="module")
def base() -> params.Params:
    return params.load(EXAMPLES / "reference.toml")


def test_noise_points_follow_experiments_1_and_2(base: params.Params) -> None:
    pts = X.noise_points(base)
    assert len(pts) == 2 * 3 * 7
    assert {p.params.robot.p for p in pts} == {7}
    e1 = [p for p in pts if p.label("experiment") == 1]
    e2 = [p for p in pts if p.label("experiment") == 2]
    assert {p.label("mode") for p in e1} == {"per_sensor", "per_robot", "per_swarm"}
    assert sorted({p.label("level") for p in e1}) == [0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3]
    assert all(p.params.noise.truncate_static == 1 and p.params.noise.static_threshold_scale == 1 for p in e1)
    assert all(p.params.noise.truncate_static == Fraction("0.6") and p.params.noise.static_threshold_scale == Fraction("0.4")
               for p in e2)
    assert all(p.params.targets == base.targets for p in e1)


def test_experiment_2_moves_r_encap_out_with_the_lowered_threshold(base: params.Params) -> None:
    prm = X._with_p(base, 7)
    wide = X.widened_annulus(prm, Fraction("0.4"))
    t, w = prm.targets[0], wide.targets[0]
    assert w.r_safe == t.r_safe and w.r_encap > t.r_encap
    # independently: the robot-centre distance at which the strongest sensor reads 0.4 I_g^safe
    c = math.cos(math.pi / 7)
    rr, dm = 0.5, 0.07
    arg = dm + math.sqrt(4 + rr * rr - 2 * rr * 2 * c)
    i_safe = 1 / arg**2 - 1 / 64
    d = 1 / math.sqrt(0.4 * i_safe + 1 / 64)          # inverse of 1/d^2 - 1/beta^2
    s = d - dm
    eff = rr * c + math.sqrt(s * s - rr * rr * (1 - c * c))
    assert float(w.r_encap) == pytest.approx(2.14 + (eff - 2.0), abs=1e-4)
    assert float(w.r_encap) >= 2.14 + (eff - 2.0)        # rounded up, never inside
    assert signals.safe_threshold(t.signal, 8.0, 2.0, rr, dm, math.pi / 7) == pytest.approx(i_safe)


def test_async_points(base: params.Params) -> None:
    pts = X.async_points(base)
    assert len(pts) == 2 * len(X.ASYNC_P) * 2
    for p in pts:
        sim = p.params.simulation
        assert all(t.required == 5 for t in p.params.targets)
        assert p.params.noise.level == Fraction("0.15") and p.params.noise.truncate_static == Fraction("0.3")
        want = {("a", "sync"): ((1,), (0,)), ("a", "async"): ((1, 2, 3, 4), (0,)),
                ("b", "sync"): ((2,), (0,)), ("b", "async"): ((2,), (0, 1, 2, 3, 4, 5))}[(p.label("panel"), p.label("control"))]
        assert (sim.update_period, sim.start_offset) == want
        assert p.params.robot.p == p.label("p")


def test_required_points_and_sensor_points(base: params.Params) -> None:
    req = X.required_points(base)
    assert [p.label("required") for p in req] == list(range(1, 11))
    assert all(p.params.robot.p == 8 and p.params.swarm.count == 10 for p in req)
    sen = X.sensor_points(base)
    assert [p.params.robot.p for p in sen] == list(X.SENSOR_P)
    for p in sen:
        assert check_params(p.params).verdict == Verdict.HOLDS, p.label("p")


def test_scale_parameters_hold_every_premise(base: params.Params) -> None:
    prm = X.scale_params(base)
    assert len(prm.targets) == 25 and prm.swarm.count == 200
    assert sum(t.required for t in prm.targets) <= 200
    res = check_params(prm)
    assert res.verdict == Verdict.HOLDS, [c.id for c in res.checks if c.verdict != Verdict.HOLDS]


def test_initial_state_is_safe_and_shared(base: params.Params) -> None:
    init = X.initial_state(base, 1)
    assert init.shape == (10, 3)
    again = X.initial_state(base, 1)
    assert (init == again).all()
    d = [math.dist(init[i, :2], init[j, :2]) for i in range(10) for j in range(i)]
    assert min(d) >= 1.3
    assert all(min(x, y, 20 - x, 20 - y) >= 1.0 for x, y in init[:, :2])


def test_tiny_required_run_table_matches_its_runs(base: params.Params) -> None:
    res = X.run("required", base, runs=2, steps=80, seed=3)
    table = list(csv.DictReader(io.StringIO(res.csv())))
    assert list(table[0])[:4] == ["required", "n0", "success_rate", "median_time"]
    assert [int(r["required"]) for r in table] == list(range(1, 11))
    runs = list(csv.DictReader(io.StringIO(res.runs_csv())))
    assert len(runs) == 20
    for row in table:
        mine = [r for r in runs if r["required"] == row["required"]]
        rate = sum(int(r["success"]) for r in mine) / len(mine)
        assert float(row["success_rate"]) == pytest.approx(rate)
        times = sorted(int(r["time"]) for r in mine if r["time"])
        if times:
            med = (times[(len(times) - 1) // 2] + times[len(times) // 2]) / 2
            assert float(row["median_time"]) == pytest.approx(med)
        assert float(row["n0"]) == pytest.approx(6.90815, abs=1e-5)
    assert "6.9051" in res.comparison and "n_0" in res.comparison


def test_figures_are_deterministic(base: params.Params) -> None:
    res = X.run("sensors", base, runs=1, steps=40, seed=2)
    blobs = []
    for _ in range(2):
        fig = res.figure()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", metadata={"Software": None})
        blobs.append(buf.getvalue())
        import matplotlib.pyplot as plt

        plt.close(fig)
    assert blobs[0] == blobs[1] and blobs[0].startswith(b"\x89PNG")


def test_experiment_command_writes_csv_png_and_comparison(tmp_path: Path) -> None:
    out, err = io.StringIO(), io.StringIO()
    code = main(["experiment", "async", str(EXAMPLES / "reference.toml"), "--runs", "1", "--steps", "40",
                 "--out", str(tmp_path)], out, err)
    assert code == 0, err.getvalue()
    text = out.getvalue()
    assert "paper:" in text and "this run:" in text
    for name in ("async.csv", "async-runs.csv", "async.png"):
        assert (tmp_path / name).stat().st_size > 0
    header = (tmp_path / "async.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["panel", "p", "control"]


def test_experiment_command_rejects_unknown_names(tmp_path: Path) -> None:
    out, err = io.StringIO(), io.StringIO()
    assert main(["experiment", "weather", str(EXAMPLES / "reference.toml")], out, err) == 2


@pytest.mark.slow
def test_tiny_noise_and_scale_runs(base: params.Params) -> None:
    res = X.run("noise", base, runs=1, steps=60, seed=1)
    assert len(res.table) == 42 and {r["experiment"] for r in res.table} == {1, 2}
    assert "Experiment 1" in res.comparison and "Experiment 2" in res.comparison
    res = X.run("scale", base, runs=1, steps=30, seed=1)
    assert res.table[0]["targets"] == 25 and res.table[0]["robots"] == 200


def test_a_success_rate_comes_with_its_count_and_interval() -> None:
    from encapverify.stats import rate_text, wilson

    assert rate_text(97, 100) == "97.0 % (97/100; 95 % interval 91.5-99.0 %)"
    lo, hi = wilson(0, 100)
    assert abs(lo) < 1e-12 and abs(hi - 0.036994) < 1e-6  # z^2 / (n + z^2) for k = 0
    assert wilson(5, 5)[1] == 1.0 and wilson(0, 0) == (0.0, 1.0)


# --- comparisons with the paper are stated only when the intervals decide ------------------

def test_median_interval_is_the_binomial_order_statistics() -> None:
    from math import comb

    from encapverify.stats import median_interval

    xs = list(range(100))
    lo, hi = median_interval(xs)
    # independent check: the coverage of [x_(lo), x_(hi)] is P(lo < B <= hi) for B ~ binomial(100, 1/2)
    cover = sum(comb(100, j) for j in range(lo + 1, hi + 1)) / 2**100
    assert 0.94 <= cover <= 0.97 and (lo, hi) == (40, 59)
    assert median_interval([1, 2, 3, 4, 5]) is None
    assert median_interval([5.0] * 10) == (5.0, 5.0)


def test_order_and_rate_comparisons() -> None:
    from encapverify.stats import compare_rate, order

    assert order((0.1, 0.2), (0.3, 0.4)) == "below" and order((0.3, 0.4), (0.1, 0.2)) == "above"
    assert order((0.1, 0.35), (0.3, 0.4)) == "undecided" and order(None, (0, 1)) == "undecided"
    assert compare_rate(100, 100, 1.0, 100) == "agrees"    # both intervals 96.3-100 %
    assert compare_rate(20, 20, 1.0, 100) == "undecided"   # 83.9-100 % is wider than the paper's
    assert compare_rate(50, 100, 0.26, 100) == "differs"   # 40.4-59.6 % against 18.4-35.4 %
    assert compare_rate(30, 100, 0.26, 100) == "undecided"


def _run(labels: tuple, success: bool, time: int | None, path: float = 1.0, static: int = 0, robot: int = 0) -> X.Run:
    return X.Run(labels, 0, success, time, path, {"robot": robot, "target": static, "boundary": 0}, int(success),
                 (), 0)


def test_required_states_agreement_only_when_decided(base: params.Params) -> None:
    pts = X.required_points(base, top=8)[5:8]  # n_g = 6, 7, 8
    table = [dict(pt.labels) for pt in pts]
    many = tuple(_run(pts[0].labels, True, 100) for _ in range(100)) + tuple(
        _run(pts[1].labels, k < 50, 200 if k < 50 else None) for k in range(100)) + tuple(
        _run(pts[2].labels, False, None) for _ in range(100))
    for row, pt in zip(table, pts, strict=True):
        row["success_rate"] = sum(r.success for r in many if r.labels == pt.labels) / 100
    text, extra = X._required(pts, table, many, 3000)[3::3]
    assert extra["findings"] == {"required.success": {"word": "disagrees", "agree": 2, "parts": 3}}
    assert "n_g = 6: 100/100 (96-100 %) against the paper's 100 %: agrees" in text
    assert "n_g = 7: 50/100 (40-60 %) against the paper's 26 %: differs" in text
    assert "n_g = 8: 0/100 (0-4 %) against the paper's 0 %: agrees" in text
    assert "The run disagrees with the paper's success rates" in text
    few = tuple(_run(pts[0].labels, True, 100) for _ in range(5)) + tuple(
        _run(pts[1].labels, k < 2, 200 if k < 2 else None) for k in range(5)) + tuple(
        _run(pts[2].labels, False, None) for _ in range(5))
    text, extra = X._required(pts, table, few, 3000)[3::3]
    assert extra["findings"]["required.success"]["word"] == "undecided"
    assert "The run is undecided against the paper's success rates" in text
    assert text.count(": undecided") >= 2


def test_sensors_fall_only_where_the_median_intervals_separate(base: params.Params) -> None:
    pts = X.sensor_points(base)[:3]
    table = [dict(pt.labels) | {"median_path_length": float(k + 1)} for k, pt in enumerate(pts)]
    # path lengths fall clearly from the first p to the second, not from the second to the third
    runs = tuple(_run(pts[0].labels, True, 1, path=100.0 + j) for j in range(20)) + tuple(
        _run(pts[1].labels, True, 1, path=50.0 + j) for j in range(20)) + tuple(
        _run(pts[2].labels, True, 1, path=45.0 + j) for j in range(20))
    text, extra = X._sensors(pts, table, runs, 100)[3::3]
    assert text.startswith("The run agrees with the paper") and "it falls at 1, rises at 0 and is undecided at 1 of 2" in text
    assert extra["findings"] == {"sensors.path_falls": {"word": "agrees", "agree": 1, "parts": 2}}


def test_every_finding_is_scored_by_its_experiment(base: params.Params) -> None:
    """Each experiment's comparison reports exactly the findings declared for it, with words
    that match its text."""
    for name in ("noise", "async", "sensors", "required"):
        res = X.run(name, base, runs=2, steps=60)
        mine = {f.id for f in X.FINDINGS if f.experiment == name}
        assert set(res.extra["findings"]) == mine
        for out in res.extra["findings"].values():
            assert out["word"] in ("agrees", "disagrees", "undecided")
            assert 0 <= out["agree"] <= out["parts"]
    assert len({f.id for f in X.FINDINGS}) == len(X.FINDINGS)


def test_noise_findings_split_the_rise_from_robot_collisions(base: params.Params) -> None:
    pts = X.noise_points(base, levels=("0", "0.3"))
    table = [dict(pt.labels) for pt in pts]
    runs = []
    for pt in pts:
        hi = pt.label("level") > 0 and pt.label("experiment") == 1
        for j in range(30):
            coll = {"robot": 0, "target": int(hi), "boundary": 0}
            runs.append(X.Run(pt.labels, j, True, 10, 1.0, coll, 1, (10,), 0))
    found = X._noise(pts, table, tuple(runs), 100)[6]["findings"]
    assert found["noise.static_rise"] == {"word": "agrees", "agree": 3, "parts": 3}
    assert found["noise.no_robot_collisions"]["word"] == "agrees"
    assert found["noise.exp2_no_collisions"]["word"] == "agrees"
    # one robot collision anywhere in Experiment 1 breaks that finding alone
    bad = [replace(r, collisions={**r.collisions, "robot": 1}) if k == 0 else r for k, r in enumerate(runs)]
    found = X._noise(pts, table, tuple(bad), 100)[6]["findings"]
    assert found["noise.no_robot_collisions"]["word"] == "disagrees"
    assert found["noise.static_rise"]["word"] == "agrees"


def test_csv_cells_carry_full_precision(base: params.Params) -> None:
    """The CSVs are machine outputs: every float round-trips (its shortest decimal), every exact label is
    exact, as in the JSON outputs."""
    res = X.run("required", base, runs=2, steps=60, seed=3)
    table = list(csv.DictReader(io.StringIO(res.csv())))
    n0 = float(table[0]["n0"])
    assert n0 == res.table[0]["n0"] and len(table[0]["n0"]) > 8      # 6.908148151439099, not 6.90815
    runs = list(csv.DictReader(io.StringIO(res.runs_csv())))
    assert [float(r["path_length"]) for r in runs] == [r.path_length for r in res.runs]
    assert X._cell(Fraction(1, 3)) == "1/3" and X._cell(Fraction(214, 100)) == "2.14" and X._cell(0.1) == "0.1"
    assert (X._cell(np.float64(0.1)), X._cell(np.bool_(True)), X._cell(np.int64(7))) == ("0.1", "1", "7")
