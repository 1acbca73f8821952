"""Section VI reproduced: the paper's experiments as sweeps over parameter sets. Sec. VI, Figs. 9-12.

Each experiment turns a base parameter file into data points (one parameter set per swept
value), simulates every point for the same episodes from the same initial state (the paper
ran "100 simulations for each data point with the same initial conditions"; the randomness
is the random-walk heading), and summarises them into a table, per-run rows for box plots,
and a comparison with the paper's own finding. Nothing here writes files: the command
renders :meth:`ExperimentResult.csv` and saves :meth:`ExperimentResult.figure`.

Where the paper leaves a setting open the choice is stated in ``notes``: after Experiment 2
the paper uses "a noise level of 15 % ... and a truncated noise addition (within 2 standard
deviations) for signals from static sources", read here as ``level = 0.15``,
``mode = "per_sensor"``, ``truncate_static = 0.3`` and unchanged thresholds.
"""

from __future__ import annotations

import csv
import io
import math
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import Any

import numpy as np

from encapverify.errors import UsageError
from encapverify.params import Noise, Params, Swarm, Target, fmt
from encapverify.stats import compare_rate, median_interval, order, wilson

EXPERIMENTS = ("noise", "async", "sensors", "required", "scale")
LEVELS = ("0", "0.05", "0.1", "0.15", "0.2", "0.25", "0.3")
MODES = ("per_sensor", "per_robot", "per_swarm")
ASYNC_P = (4, 6, 8, 10)
SENSOR_P = (3, 4, 5, 6, 7, 8, 10, 12)
DEFAULT_RUNS = {"noise": 20, "async": 20, "sensors": 20, "required": 20, "scale": 1}
DEFAULT_STEPS = {"noise": 3000, "async": 3000, "sensors": 3000, "required": 3000, "scale": 10000}
PAPER_RUNS = {"noise": 100, "async": 100, "sensors": 100, "required": 100, "scale": 1}
LATER_NOISE = Noise(level=Fraction("0.15"), mode="per_sensor", truncate=Fraction(1), truncate_static=Fraction("0.3"),
                    static_threshold_scale=Fraction(1))
"""The noise of every experiment after Experiment 2 (Sec. VI)."""


@dataclass(frozen=True)
class Point:
    """One data point: its labels (swept values first) and the parameter set simulated."""

    labels: tuple[tuple[str, Any], ...]
    params: Params

    def label(self, key: str) -> Any:
        return dict(self.labels)[key]


@dataclass(frozen=True)
class Run:
    """One episode at one data point."""

    labels: tuple[tuple[str, Any], ...]
    episode: int
    success: bool
    time: int | None
    path_length: float
    collisions: dict[str, int]
    encapsulated: int
    encapsulation_times: tuple[int, ...]
    deadlock_steps: int

    def label(self, key: str) -> Any:
        return dict(self.labels)[key]


@dataclass(frozen=True)
class ExperimentResult:
    """An experiment's per-run data, its table, and how it compares with the paper."""

    name: str
    title: str
    paper: str
    runs: tuple[Run, ...]
    table: tuple[dict[str, Any], ...]
    columns: tuple[str, ...]
    comparison: str
    notes: tuple[str, ...]
    steps: int
    episodes: int
    seconds: float
    figure_kind: str
    extra: dict[str, Any] = field(default_factory=dict)

    def csv(self) -> str:
        """The table as CSV (swept variables first; for ``required``: required, n0, success_rate, median_time)."""
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=list(self.columns), lineterminator="\n", extrasaction="ignore")
        w.writeheader()
        for row in self.table:
            w.writerow({k: _cell(row.get(k)) for k in self.columns})
        return buf.getvalue()

    def runs_csv(self) -> str:
        """Every run as CSV: the labels, then the metrics."""
        keys = [k for k, _ in self.runs[0].labels] if self.runs else []
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow([*keys, "episode", "success", "time", "path_length", "collisions_robot", "collisions_target",
                     "collisions_boundary", "encapsulated", "deadlock_steps"])
        for r in self.runs:
            w.writerow([*(_cell(v) for _, v in r.labels), r.episode, int(r.success), _cell(r.time), _cell(r.path_length),
                        r.collisions["robot"], r.collisions["target"], r.collisions["boundary"], r.encapsulated,
                        r.deadlock_steps])
        return buf.getvalue()

    def render_table(self) -> str:
        """The table as aligned text."""
        cols = list(self.columns)
        cells = [[_shown(row.get(c)) for c in cols] for row in self.table]
        widths = [max(len(c), *(len(r[i]) for r in cells)) if cells else len(c) for i, c in enumerate(cols)]
        out = ["  ".join(c.rjust(w) for c, w in zip(cols, widths, strict=True))]
        out.append("  ".join("-" * w for w in widths))
        out += ["  ".join(v.rjust(w) for v, w in zip(r, widths, strict=True)) for r in cells]
        return "\n".join(out)

    def figure(self) -> Any:
        """A matplotlib figure in the manner of the paper's box plots (not saved here)."""
        return figure(self)


def _shown(v: Any) -> str:
    """A cell of the text table, for reading: numbers to 6 significant digits (the CSVs carry them whole)."""
    if isinstance(v, float) and math.isfinite(v) or isinstance(v, Fraction):
        return f"{float(v):.6g}"
    return _cell(v)


def _cell(v: Any) -> str:
    """A CSV cell at full precision: a float as its shortest round-trip decimal, an exact number as the
    shortest decimal that states it (or a fraction), nothing for a missing or non-finite value."""
    if v is None:
        return ""
    if isinstance(v, np.generic):
        v = v.item()                     # a NumPy scalar, as the Python number it holds
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        if not math.isfinite(v):
            return ""
        return repr(v)
    if isinstance(v, Fraction):
        return fmt(v)
    return str(v)


# --------------------------------------------------------------------------------------
# parameter sets


def _with_p(params: Params, p: int) -> Params:
    angles = tuple(Fraction(360 * k, p) for k in range(p))
    return replace(params, robot=replace(params.robot, sensor_angles_deg=angles, symmetric=True))


def _with_required(params: Params, n_g: int) -> Params:
    return replace(params, targets=tuple(replace(t, required=n_g) for t in params.targets))


def _clean(params: Params) -> Params:
    return replace(params, counterexample=None, source_text="")


def widened_annulus(params: Params, scale: Fraction) -> Params:
    """Targets with ``r_g^encap`` moved out as far as a threshold ``scale * I_g^safe`` moves ``r_g^safe``. Sec. VI, Exp. 2.

    A lower threshold makes a robot turn away from a target at a larger distance: the
    effective ``r_g^safe`` solves Eq. 10 for the distance at which a sensor reads
    ``scale * I_g^safe``. The paper: "A decrease in I_s^safe implies that r_s^safe increased,
    resulting in the increase of r_g^encap or the area of the annular ring"; the annulus keeps
    its width above the effective ``r_g^safe`` (rounded up to 4 decimals).
    """
    from encapverify import signals

    r = params.robot
    rr, dm = float(r.radius), float(r.d_max)
    c = math.cos(math.radians(float(r.half_max_gap_deg())))
    out = []
    for t in params.targets:
        i_safe = signals.safe_threshold(t.signal, float(t.beta), float(t.r_safe), rr, dm, math.radians(float(r.half_max_gap_deg())))
        d = float(signals.B_inverse(t.signal, float(t.beta), np.array([float(scale) * i_safe]))[0])
        s = max(d - dm, 0.0)
        eff = rr * c + math.sqrt(max(s * s - rr * rr * (1 - c * c), 0.0))
        shift = max(0.0, eff - float(t.r_safe))
        r_encap = t.r_encap + Fraction(math.ceil(shift * 10**4), 10**4)
        out.append(replace(t, r_encap=r_encap))
    return replace(params, targets=tuple(out))


def noise_points(base: Params, levels: Sequence[str] = LEVELS) -> list[Point]:
    """Experiments 1 and 2: three noise modes, levels 0 to 0.3, ``p = 7``. Sec. VI, Fig. 9."""
    prm = _with_p(_clean(base), 7)
    wide = widened_annulus(prm, Fraction("0.4"))
    pts = []
    for exp in (1, 2):
        for mode in MODES:
            for lv in levels:
                nz = Noise(level=Fraction(lv), mode=mode, truncate=Fraction(1),
                           truncate_static=Fraction(1) if exp == 1 else Fraction("0.6"),
                           static_threshold_scale=Fraction(1) if exp == 1 else Fraction("0.4"))
                q = prm if exp == 1 else wide
                pts.append(Point((("experiment", exp), ("mode", mode), ("level", float(Fraction(lv)))), replace(q, noise=nz)))
    return pts


def async_points(base: Params, ps: Sequence[int] = ASYNC_P) -> list[Point]:
    """Asynchronous control against synchronous, as a function of ``p``, ``n_g = 5``. Sec. VI, Fig. 10."""
    prm = replace(_with_required(_clean(base), 5), noise=LATER_NOISE)
    sim = prm.simulation
    pts = []
    arms: dict[str, dict[str, tuple[tuple[int, ...], tuple[int, ...]]]] = {
        "a": {"sync": ((1,), (0,)), "async": ((1, 2, 3, 4), (0,))},
            "b": {"sync": ((2,), (0,)), "async": ((2,), (0, 1, 2, 3, 4, 5))}}
    for panel, arm in arms.items():
        for p in ps:
            for control, (period, offset) in arm.items():
                q = replace(_with_p(prm, p), simulation=replace(sim, update_period=period, start_offset=offset))
                pts.append(Point((("panel", panel), ("p", p), ("control", control)), q))
    return pts


def sensor_points(base: Params, ps: Sequence[int] = SENSOR_P) -> list[Point]:
    """Cumulative path length against ``p``, ``n_g = 5``, synchronous. Sec. VI, Fig. 11."""
    prm = replace(_with_required(_clean(base), 5), noise=LATER_NOISE)
    return [Point((("p", p),), _with_p(prm, p)) for p in ps]


def required_points(base: Params, top: int | None = None) -> list[Point]:
    """Success rate and time against ``n_g`` at ``p = 8``, one target, ``n = 10``. Sec. VI, Fig. 12."""
    prm = replace(_with_p(_clean(base), 8), noise=LATER_NOISE)
    top = min(prm.swarm.count, 10) if top is None else top
    return [Point((("required", k),), _with_required(prm, k)) for k in range(1, top + 1)]


def scale_params(base: Params, targets: int = 25, robots: int = 200) -> Params:
    """The scalability demonstration: ``targets`` targets on a square grid, ``robots`` robots. Sec. VI.

    Targets are spaced ``2 beta_g + 2 r_r + 1`` apart (Assumption 1 with room to spare) with a
    margin of half a spacing to the walls of a square environment; each needs the base
    file's ``n_g`` robots (lowered so that ``sum n_g <= n``).
    """
    prm = _clean(base)
    t0 = prm.targets[0]
    side = math.isqrt(targets)
    if side * side != targets:
        raise UsageError(f"the scale experiment needs a square number of targets, got {targets}")
    spacing = 2 * t0.beta + 2 * prm.robot.radius + 1
    width = spacing * side
    n_g = min(t0.required, robots // targets)
    ts = tuple(Target(name=f"g{r * side + c + 1}", center=(spacing * c + spacing / 2, spacing * r + spacing / 2),
                      radius=t0.radius, r_safe=t0.r_safe, r_encap=t0.r_encap, beta=t0.beta, required=n_g, signal=t0.signal)
               for r in range(side) for c in range(side))
    env = replace(prm.environment, shape="rectangle", width=width, height=width, radius=None, vertices=())
    return replace(prm, name=f"{prm.name}-scale", targets=ts, environment=env, swarm=Swarm(robots, None), noise=LATER_NOISE)


def points(name: str, base: Params) -> list[Point]:
    """The data points of experiment ``name``."""
    if name == "noise":
        return noise_points(base)
    if name == "async":
        return async_points(base)
    if name == "sensors":
        return sensor_points(base)
    if name == "required":
        return required_points(base)
    if name == "scale":
        return [Point((("targets", 25), ("robots", 200)), scale_params(base))]
    raise UsageError(f"unknown experiment {name!r}; choose from {', '.join(EXPERIMENTS)}")


# --------------------------------------------------------------------------------------
# running


def initial_state(params: Params, seed: int) -> np.ndarray:
    """One safe initial state ``[x, y, heading_deg]`` per robot, shared by every run. Lemma V.2 (2)."""
    from encapverify.sim.engine import episode_streams, place
    from encapverify.sim.setup import build

    if params.swarm.initial is not None:
        return np.array([[float(v) for v in row] for row in params.swarm.initial])
    pos, gam = place(build(params), episode_streams(seed, 0)["placement"])
    return np.column_stack([pos, np.degrees(gam)])


def _runs(point: Point, sim: Any) -> list[Run]:
    out = []
    for e in sim.episodes:
        times = tuple(int(v) for v in e.encapsulated_at.values() if v is not None)
        out.append(Run(point.labels, e.index, e.success, e.time, e.path_length, dict(e.collisions), len(times),
                       times, e.deadlock_steps))
    return out


def simulate_points(pts: Sequence[Point], runs: int, steps: int, seed: int, initial: np.ndarray | None, *,
                    kernel: str | None = None, client: Any = None,
                    progress: Callable[[int, int], None] | None = None) -> list[list[Run]]:
    """Every point's episodes ``0 .. runs - 1`` (locally, or one task per point on a Dask client)."""
    from encapverify.sim import engine

    episodes = list(range(runs))
    if client is None:
        out = []
        for k, pt in enumerate(pts):
            out.append(_runs(pt, engine.simulate(pt.params, episodes, steps, seed, initial=initial, kernel=kernel)))
            if progress:
                progress(k + 1, len(pts))
        return out
    futures = [client.submit(engine.simulate_part, pt.params, episodes, steps, seed, False, kernel, initial, pure=False)
               for pt in pts]
    results = client.gather(futures)
    return [_runs(pt, r) for pt, r in zip(pts, results, strict=True)]


def _median(xs: Sequence[float]) -> float | None:
    return statistics.median(xs) if xs else None


def _summary(rs: Sequence[Run]) -> dict[str, Any]:
    times = [r.time for r in rs if r.time is not None]
    return {"runs": len(rs), "success_rate": sum(r.success for r in rs) / len(rs) if rs else None,
            "median_time": _median(times), "mean_time": statistics.fmean(times) if times else None,
            "median_path_length": _median([r.path_length for r in rs]),
            "collisions_robot": sum(r.collisions["robot"] for r in rs),
            "collisions_target": sum(r.collisions["target"] for r in rs),
            "collisions_boundary": sum(r.collisions["boundary"] for r in rs),
            "collisions_static": sum(r.collisions["target"] + r.collisions["boundary"] for r in rs),
            "deadlock_steps": sum(r.deadlock_steps for r in rs)}


def _check_size(pts: Sequence[Point], runs: int, steps: int) -> None:
    from encapverify.sim.engine import check_size as check

    check(max(pt.params.swarm.count for pt in pts), runs, steps, trace=False)


def check_size(name: str, base: Params, runs: int | None = None, steps: int | None = None) -> None:
    """Refuse (:class:`UsageError`), before any work, an experiment whose runs would keep more
    per-step records than the simulator's memory limit (:func:`encapverify.sim.engine.check_size`)."""
    if name not in EXPERIMENTS:
        raise UsageError(f"unknown experiment {name!r}; choose from {', '.join(EXPERIMENTS)}")
    _check_size(points(name, base), runs or DEFAULT_RUNS[name], steps or DEFAULT_STEPS[name])


def run(name: str, base: Params, *, runs: int | None = None, steps: int | None = None, seed: int | None = None,
        kernel: str | None = None, client: Any = None, progress: Callable[[int, int], None] | None = None) -> ExperimentResult:
    """Run experiment ``name`` on ``base``: simulate every data point and compare with the paper."""
    import time

    from encapverify.falsifier.strategies import violated_premises

    if name not in EXPERIMENTS:
        raise UsageError(f"unknown experiment {name!r}; choose from {', '.join(EXPERIMENTS)}")
    runs = runs or DEFAULT_RUNS[name]
    steps = steps or DEFAULT_STEPS[name]
    seed = base.simulation.seed if seed is None else seed
    pts = points(name, base)
    _check_size(pts, runs, steps)
    t0 = time.perf_counter()
    initial = initial_state(pts[0].params, seed)
    per_point = simulate_points(pts, runs, steps, seed, initial, kernel=kernel, client=client, progress=progress)
    seconds = time.perf_counter() - t0
    table = []
    for pt, rs in zip(pts, per_point, strict=True):
        row: dict[str, Any] = dict(pt.labels)
        row.update(_summary(rs))
        bad = sorted(violated_premises(pt.params))
        row["premises"] = "hold" if not bad else "fail: " + " ".join(bad)
        table.append(row)
    all_runs = tuple(r for rs in per_point for r in rs)
    maker = _COMPARE[name]
    columns, title, paper, comparison, kind, notes, extra = maker(pts, table, all_runs, steps)
    notes = (*notes, f"{runs} run{'s' if runs != 1 else ''} per data point from one initial state (seed {seed}); the paper ran {PAPER_RUNS[name]}.")
    return ExperimentResult(name, title, paper, all_runs, tuple(table), columns, comparison, notes, steps, runs, seconds,
                            kind, extra)


# --------------------------------------------------------------------------------------
# comparison with the paper


def _by_point(pts: Sequence[Point], runs: tuple[Run, ...]) -> list[list[Run]]:
    """Each point's runs, in the order of ``pts``."""
    groups: dict[tuple[tuple[str, Any], ...], list[Run]] = {}
    for r in runs:
        groups.setdefault(r.labels, []).append(r)
    return [groups.get(pt.labels, []) for pt in pts]


def _rate(rs: Sequence[Run], hit: Callable[[Run], bool]) -> tuple[int, int, tuple[float, float]]:
    k = sum(1 for r in rs if hit(r))
    return k, len(rs), wilson(k, len(rs))


def _static(r: Run) -> bool:
    return r.collisions["target"] + r.collisions["boundary"] > 0


def _pct(iv: tuple[float, float]) -> str:
    return f"{100 * iv[0]:.0f}-{100 * iv[1]:.0f} %"


def _interval(iv: tuple[float, float] | None) -> str:
    return "-" if iv is None else f"{_fmt(iv[0])}-{_fmt(iv[1])}"


def _says(word: str) -> str:
    """``agrees with``, ``disagrees with`` or ``is undecided against`` (the paper)."""
    return {"agrees": "agrees with", "disagrees": "disagrees with"}.get(word, "is undecided against")


def _overall(decided_for: int, decided_against: int, total: int) -> str:
    """The experiment's word: ``agrees`` only when every comparison is decided for the paper,
    ``disagrees`` when any is decided against it, else ``undecided`` (the intervals overlap)."""
    if decided_against:
        return "disagrees"
    if decided_for == total and total:
        return "agrees"
    return "undecided"


@dataclass(frozen=True)
class Finding:
    """One of the paper's Section VI findings that an experiment can reproduce."""

    id: str
    experiment: str
    claim: str
    """What the paper observed, in short."""
    quote: str
    """The paper's words (Sec. VI)."""


FINDINGS = (
    Finding("required.success", "required", "success 100 % for n_g <= 6, 26 % at n_g = 7, 0 % above",
            "Fig. 12 (p = 8, n_0 = 6.9051): every n_g <= 6 succeeds; 26 % at n_g = 7; none above"),
    Finding("noise.static_rise", "noise", "static collisions rise with noise in all three modes",
            "In all cases of added noise, we observed that the number of collisions with static obstacles (targets and "
            "environment boundary) increased with an increase in the noise levels."),
    Finding("noise.no_robot_collisions", "noise", "no robot-robot collisions at any noise level",
            "In contrast, at all noise levels there were no collisions among robots."),
    Finding("noise.exp2_no_collisions", "noise", "Experiment 2: no collisions at all",
            "Given this more conservative bound, we did not observe any collisions with static or dynamic obstacles."),
    Finding("async.slower", "async", "both asynchronous variants take longer than synchronous control",
            "Less frequent sensor and control updates of some robots in the swarm resulted in a higher total time taken "
            "for task completion. We observed a similar phenomenon [with] different initial start time"),
    Finding("sensors.path_falls", "sensors", "the cumulative path length falls as p grows",
            "The cumulative path length of all robots decreases quickly as the number of sensors p increases."),
)
"""The paper's Section VI findings, each decided by one experiment's comparison (``extra["findings"]``)."""


def _finding(word: str, agree: int, parts: int) -> dict[str, Any]:
    """A finding's outcome: ``agrees``/``disagrees``/``undecided`` (also ``differs`` read as
    ``disagrees``), with how many of its ``parts`` comparisons were decided for the paper."""
    return {"word": {"differs": "disagrees"}.get(word, word), "agree": agree, "parts": parts}


def _noise(pts: Sequence[Point], table: list[dict[str, Any]], runs: tuple[Run, ...], steps: int) -> tuple[Any, ...]:
    cols = ("experiment", "mode", "level", "runs", "collisions_robot", "collisions_target", "collisions_boundary",
            "collisions_static", "success_rate", "median_time", "premises")
    per = _by_point(pts, runs)
    rows = list(zip(table, per, strict=True))
    e1 = [(t, rs) for t, rs in rows if t["experiment"] == 1]
    e2 = [(t, rs) for t, rs in rows if t["experiment"] == 2]
    lines = []
    up = down = 0
    for mode in MODES:
        mine = sorted((x for x in e1 if x[0]["mode"] == mode), key=lambda x: x[0]["level"])
        (lo_t, lo_rs), (hi_t, hi_rs) = mine[0], mine[-1]
        k0, n0, i0 = _rate(lo_rs, _static)
        k1, n1, i1 = _rate(hi_rs, _static)
        how = order(i1, i0)
        word = {"above": "rise", "below": "fall", "undecided": "undecided"}[how]
        up += how == "above"
        down += how == "below"
        lines.append(f"{mode}: runs with a static collision {k0}/{n0} ({_pct(i0)}) at level {lo_t['level']:g} and "
                     f"{k1}/{n1} ({_pct(i1)}) at {hi_t['level']:g}: {word}")
    e1_runs = [r for _, rs in e1 for r in rs]
    kr, nr, ir = _rate(e1_runs, lambda r: r.collisions["robot"] > 0)
    verdict1 = _overall(up + (kr == 0), down + (kr > 0), len(MODES) + 1)
    rise = _overall(up, down, len(MODES))
    e2_runs = [r for _, rs in e2 for r in rs]
    k2, n2, i2 = _rate(e2_runs, lambda r: r.collisions["robot"] + r.collisions["target"] + r.collisions["boundary"] > 0)
    verdict2 = "agrees" if k2 == 0 else "disagrees"
    no_robot = "agrees" if kr == 0 else "disagrees"
    findings = {"noise.static_rise": _finding(rise, up, len(MODES)),
                "noise.no_robot_collisions": _finding(no_robot, int(kr == 0), 1),
                "noise.exp2_no_collisions": _finding(verdict2, int(k2 == 0), 1)}
    text = (f"Experiment 1 {_says(verdict1)} the paper (static collisions rise with noise in every mode, no robot "
            "collisions; a rise or fall is stated only when the two 95 % intervals are disjoint): " + "; ".join(lines)
            + f"; runs with a robot collision over every mode and level: {kr}/{nr} ({_pct(ir)}). "
            f"Experiment 2 (static noise truncated to 0.6, I_s^safe scaled by 0.4) {verdict2}: runs with any collision "
            f"{k2}/{n2} ({_pct(i2)}); the paper observed none.")
    paper = ("Exp. 1: collisions with static obstacles increase with the noise level in all three modes; no robot-robot "
             "collisions at any level. Exp. 2: no collisions with static or dynamic obstacles.")
    wide = pts[-1].params.targets[0]
    notes = ("p = 7 as in the paper; collisions are robot-steps closer than r_s^safe (target and boundary summed as static).",
             "A mode's static collisions rise when the share of runs with one is higher at the highest noise level than "
             "at the lowest, their 95 % Wilson intervals disjoint.",
             f"Experiment 2 widens the annulus with the lowered threshold: r_g^encap = {float(wide.r_encap):g} "
             f"(from {float(pts[0].params.targets[0].r_encap):g}), as the paper describes.")
    return cols, "Noise against collisions (Experiments 1 and 2)", paper, text, "noise", notes, {"findings": findings}


def _times(rs: Sequence[Run]) -> list[float]:
    return [float(r.time) for r in rs if r.time is not None]


def _async(pts: Sequence[Point], table: list[dict[str, Any]], runs: tuple[Run, ...], steps: int) -> tuple[Any, ...]:
    cols = ("panel", "p", "control", "runs", "success_rate", "median_time", "mean_time", "collisions_robot", "premises")
    rows = list(zip(table, _by_point(pts, runs), strict=True))

    def cell(panel: str, p: int, control: str) -> tuple[dict[str, Any], list[Run]]:
        return next(x for x in rows if x[0]["panel"] == panel and x[0]["p"] == p and x[0]["control"] == control)

    parts = []
    verdicts = []
    for_ = against = total = 0
    for panel in ("a", "b"):
        slower = faster = n_p = 0
        for p in sorted({r["p"] for r in table}):
            (s, s_runs), (a, a_runs) = cell(panel, p, "sync"), cell(panel, p, "async")
            si, ai = median_interval(_times(s_runs)), median_interval(_times(a_runs))
            how = order(ai, si)
            n_p += 1
            slower += how == "above"
            faster += how == "below"
            parts.append(f"({panel}) p = {p}: median {_fmt(s['median_time'])} [{_interval(si)}] sync, "
                         f"{_fmt(a['median_time'])} [{_interval(ai)}] async: "
                         + {"above": "slower", "below": "faster", "undecided": "undecided"}[how])
        word = _overall(slower, faster, n_p)
        verdicts.append(f"({panel}) {word}: async slower at {slower}, faster at {faster}, undecided at "
                        f"{n_p - slower - faster} of {n_p} values of p")
        for_, against, total = for_ + slower, against + faster, total + n_p
    text = ("Against the paper (asynchronous control takes longer; slower or faster only where the 95 % intervals of "
            "the two medians are disjoint): " + "; ".join(verdicts) + ". Medians of successful runs with their 95 % "
            "intervals: " + "; ".join(parts) + ".")
    paper = ("(a) update periods drawn from {1,2,3,4} take longer than synchronous updates every step; (b) start offsets "
             "drawn from {0..5} with period 2 take longer than all robots starting at 0 with period 2.")
    notes = ("n_g = 5; noise level 0.15 per sensor, static signals truncated to 0.3 (two standard deviations);"
             " times of successful runs only (steps).",
             "Median intervals are distribution-free (order statistics); fewer than 6 successful runs give none.")
    findings = {"async.slower": _finding(_overall(for_, against, total), for_, total)}
    return cols, "Asynchronous against synchronous control", paper, text, "async", notes, {"findings": findings}


def _sensors(pts: Sequence[Point], table: list[dict[str, Any]], runs: tuple[Run, ...], steps: int) -> tuple[Any, ...]:
    cols = ("p", "runs", "median_path_length", "median_path_diameters", "success_rate", "median_time", "premises")
    diam = 2 * float(pts[0].params.robot.radius)
    per = _by_point(pts, runs)
    for r in table:
        r["median_path_diameters"] = r["median_path_length"] / diam if r["median_path_length"] is not None else None
    order_p = sorted(range(len(table)), key=lambda i: table[i]["p"])
    ivs = [median_interval([r.path_length / diam for r in per[i]]) for i in order_p]
    rows = [table[i] for i in order_p]
    steps_ = [order(b, a) for a, b in zip(ivs, ivs[1:], strict=False)]
    falls, rises = steps_.count("below"), steps_.count("above")
    first, last = rows[0], rows[-1]
    overall = order(ivs[-1], ivs[0])
    verdict = "agrees" if overall == "below" and not rises else "disagrees" if overall == "above" else "undecided"
    text = (f"The run {_says(verdict)} the paper (path length falls quickly as p grows; a fall is stated only where the "
            f"95 % intervals of the two medians are disjoint): median cumulative path "
            f"{_fmt(first['median_path_diameters'])} [{_interval(ivs[0])}] robot diameters at p = {first['p']} and "
            f"{_fmt(last['median_path_diameters'])} [{_interval(ivs[-1])}] at p = {last['p']}; between consecutive "
            f"values of p it falls at {falls}, rises at {rises} and is undecided at {len(steps_) - falls - rises} of "
            f"{len(steps_)}.")
    paper = "The cumulative path length of all robots decreases quickly as the number of sensors p increases."
    notes = ("n_g = 5, synchronous; noise as after Experiment 2; path lengths in robot diameters as in the paper.",)
    findings = {"sensors.path_falls": _finding(verdict, falls, len(steps_))}
    return cols, "Cumulative path length against the number of sensors", paper, text, "sensors", notes, {
        "diameter": diam, "findings": findings}


PAPER_SUCCESS = {6: 1.0, 7: 0.26, 8: 0.0}


def _required(pts: Sequence[Point], table: list[dict[str, Any]], runs: tuple[Run, ...], steps: int) -> tuple[Any, ...]:
    from encapverify.checker import check_params

    cols = ("required", "n0", "success_rate", "median_time", "runs", "mean_time", "premises")
    derived = check_params(pts[0].params).derived
    assert derived is not None
    n0 = next(iter(derived.n0.values()))
    per = _by_point(pts, runs)
    for r in table:
        r["n0"] = n0
    parts = []
    words = []
    for r, rs in zip(table, per, strict=True):
        k = r["required"]
        want = 1.0 if k <= 6 else PAPER_SUCCESS.get(k, 0.0)
        hits, n, iv = _rate(rs, lambda x: x.success)
        word = compare_rate(hits, n, want, PAPER_RUNS["required"])
        words.append(word)
        parts.append(f"n_g = {k}: {hits}/{n} ({_pct(iv)}) against the paper's {100 * want:.0f} %: {word}")
    guaranteed = [r for r in table if n0 is not None and r["required"] <= n0]
    all_ok = all(r["success_rate"] == 1.0 for r in guaranteed)
    overall = _overall(words.count("agrees"), words.count("differs"), len(words))
    text = (f"n_0 = {_fmt(n0)} (the paper reports 6.9051). Every n_g <= n_0 succeeded in every run: "
            f"{'yes' if all_ok else 'no'}. The run {_says(overall)} the paper's success rates (agrees where this run's 95 % "
            "interval lies inside the paper's from 100 runs, differs where the two are disjoint, undecided otherwise): "
            + "; ".join(parts) + ".")
    paper = ("p = 8, n_0 = 6.9051: success 100 % for n_g <= 6, 26 % for n_g = 7 and 0 % for n_g > 7 within 3000 steps "
             "(100 runs, n = 10, one target).")
    notes = ("p = 8, n = 10, one target; noise as after Experiment 2; median time over successful runs (steps).",)
    findings = {"required.success": _finding(overall, words.count("agrees"), len(words))}
    return cols, "Success and time against the number of robots required", paper, text, "required", notes, {
        "n0": n0, "findings": findings}


def _scale(pts: Sequence[Point], table: list[dict[str, Any]], runs: tuple[Run, ...], steps: int) -> tuple[Any, ...]:
    cols = ("targets", "robots", "runs", "success_rate", "median_time", "mean_encapsulated", "median_target_time",
            "collisions_robot", "collisions_static", "premises")
    row = table[0]
    row["mean_encapsulated"] = statistics.fmean(r.encapsulated for r in runs) if runs else None
    times = [t for r in runs for t in r.encapsulation_times]
    row["median_target_time"] = _median(times)
    m = len(pts[0].params.targets)
    text = (f"{_fmt(row['mean_encapsulated'])} of {m} targets encapsulated on average within {steps} steps "
            f"(every target in {100 * row['success_rate']:.0f} % of runs), with {row['collisions_robot']} robot and "
            f"{row['collisions_static']} static collision robot-steps; the paper shows the 25-target, 200-robot swarm "
            "completing the task in its video, without reporting times.")
    paper = "A large-scale simulation of 25 targets and 200 robots completes the encapsulation (supplemental video)."
    notes = ("targets on a 5 x 5 grid spaced 2 beta_g + 2 r_r + 1 apart; each needs the base file's n_g; noise as after "
             "Experiment 2.",)
    return cols, "Scalability: 25 targets, 200 robots", paper, text, "scale", notes, {}


def _fmt(x: Any) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.4g}"
    return str(x)


_COMPARE: dict[str, Callable[..., tuple[Any, ...]]] = {
    "noise": _noise, "async": _async, "sensors": _sensors, "required": _required, "scale": _scale}


# --------------------------------------------------------------------------------------
# figures


def _boxes(ax: Any, groups: Sequence[Sequence[float]], positions: Sequence[float], color: str, width: float = 0.6,
           label: str | None = None) -> None:
    """Box plots (median, quartiles, min/max whiskers) with a line through the medians, as in the paper."""
    data = [list(g) if len(g) else [math.nan] for g in groups]
    bp = ax.boxplot(data, positions=list(positions), widths=width, whis=(0, 100), patch_artist=True, manage_ticks=False)
    for box in bp["boxes"]:
        box.set(facecolor=color, alpha=0.35, edgecolor=color)
    for part in ("whiskers", "caps", "medians"):
        for line in bp[part]:
            line.set(color=color)
    meds = [statistics.median(g) if len(g) else math.nan for g in groups]
    ax.plot(list(positions), meds, color=color, lw=1.2, marker="o", ms=3, label=label)


def figure(result: ExperimentResult) -> Any:
    """The experiment's figure (matplotlib, Agg backend). Sec. VI, Figs. 9-12."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = result.runs
    kind = result.figure_kind
    if kind == "noise":
        fig, axes = plt.subplots(2, 3, figsize=(11, 6.5), sharey="row", squeeze=False)
        levels = sorted({r.label("level") for r in runs})
        for row, exp in enumerate((1, 2)):
            for col, mode in enumerate(MODES):
                ax = axes[row][col]
                mine = [r for r in runs if r.label("experiment") == exp and r.label("mode") == mode]
                stat = [[r.collisions["target"] + r.collisions["boundary"] for r in mine if r.label("level") == lv] for lv in levels]
                rob = [[r.collisions["robot"] for r in mine if r.label("level") == lv] for lv in levels]
                _boxes(ax, stat, levels, "tab:red", width=0.03, label="static (target + boundary)")
                _boxes(ax, rob, levels, "tab:blue", width=0.015, label="robot-robot")
                ax.set_title(f"Exp. {exp}, {mode.replace('_', ' ')}", fontsize=9)
                ax.set_xlabel("noise level")
                if col == 0:
                    ax.set_ylabel("collisions (robot-steps)")
        axes[0][0].legend(fontsize=7)
    elif kind == "async":
        fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True, squeeze=False)
        ps = sorted({r.label("p") for r in runs})
        for col, panel in enumerate(("a", "b")):
            ax = axes[0][col]
            for control, color, shift in (("sync", "tab:blue", -0.2), ("async", "tab:orange", 0.2)):
                groups = [[r.time if r.time is not None else result.steps for r in runs
                           if r.label("panel") == panel and r.label("p") == p and r.label("control") == control] for p in ps]
                _boxes(ax, groups, [p + shift for p in ps], color, width=0.35, label=control)
            ax.set_xticks(ps)
            ax.set_xlabel("number of sensors p")
            ax.set_title("(a) update period from {1,2,3,4}" if panel == "a" else "(b) period 2, start offset from {0..5}", fontsize=9)
            ax.legend(fontsize=8)
        axes[0][0].set_ylabel(f"time to encapsulate (steps, capped at {result.steps})")
    elif kind == "sensors":
        fig, axes = plt.subplots(1, 1, figsize=(6, 4), squeeze=False)
        ax = axes[0][0]
        diam = float(result.extra.get("diameter", 1.0))
        ps = sorted({r.label("p") for r in runs})
        paths = [[r.path_length / diam for r in runs if r.label("p") == p] for p in ps]
        _boxes(ax, paths, ps, "tab:green", width=0.5)
        ax.set_xticks(ps)
        ax.set_xlabel("number of sensors p")
        ax.set_ylabel("cumulative path length (robot diameters)")
    elif kind == "required":
        fig, axes = plt.subplots(1, 2, figsize=(10, 4), squeeze=False)
        ks = sorted({r.label("required") for r in runs})
        groups = [[r.time if r.time is not None else result.steps for r in runs if r.label("required") == k] for k in ks]
        _boxes(axes[0][0], groups, ks, "tab:purple", width=0.5)
        axes[0][0].set_xticks(ks)
        axes[0][0].set_xlabel("robots required n_g")
        axes[0][0].set_ylabel(f"time to encapsulate (steps, capped at {result.steps})")
        rate = [sum(r.success for r in runs if r.label("required") == k) / max(1, sum(1 for r in runs if r.label("required") == k))
                for k in ks]
        axes[0][1].plot(ks, [100 * x for x in rate], marker="o", color="tab:purple", label="this run")
        axes[0][1].plot([6, 7, 8], [100, 26, 0], ls=":", marker="s", color="gray", label="paper (n_g = 6, 7, 8)")
        n0 = result.extra.get("n0")
        for ax in (axes[0][0], axes[0][1]):
            if n0 is not None:
                ax.axvline(n0, ls="--", color="black", lw=0.8)
        axes[0][1].set_xticks(ks)
        axes[0][1].set_xlabel("robots required n_g")
        axes[0][1].set_ylabel("success rate (%)")
        axes[0][1].legend(fontsize=8)
        if n0 is not None:
            axes[0][1].text(n0, 50, f" n_0 = {n0:.4f}", fontsize=8)
    else:
        fig, axes = plt.subplots(1, 1, figsize=(6, 4), squeeze=False)
        ax = axes[0][0]
        groups = [list(r.encapsulation_times) for r in runs]
        _boxes(ax, groups, list(range(1, len(groups) + 1)), "tab:brown", width=0.5)
        ax.set_xticks(list(range(1, len(groups) + 1)))
        ax.set_xlabel("run")
        ax.set_ylabel("step at which each target was encapsulated")
    fig.suptitle(result.title, fontsize=11)
    fig.tight_layout()
    return fig
