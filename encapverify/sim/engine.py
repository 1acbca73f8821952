"""Running episodes: random streams, safe placement, schedules, batches. Sec. VI, Lemma V.2 (2).

Episode ``k`` of seed ``S`` draws everything from ``SeedSequence(S, spawn_key=(k,))``, the
stream ``SeedSequence(S).spawn`` gives its ``k``-th child, so an episode is the same whatever
batch, worker or episode count it runs in.
"""

from __future__ import annotations

import glob
import hashlib
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from encapverify.errors import ParamError, UsageError
from encapverify.params import Params
from encapverify.sim import numpy_path as NP
from encapverify.sim.result import KINDS, EpisodeResult, SimResult, Trace, Violation
from encapverify.sim.setup import TWO_PI, Setup, build, needs_numpy

CHUNK = 64
BATCH = 128
PLACEMENT_TRIES = 2000

NUMPY_UP_TO = 50_000
"""Robot-steps (episodes x steps x robots, summed over the runs of this process) that
``kernel = "auto"`` runs on the numpy path while the compiled kernel is not compiled on this
machine. Measured on two shared cores (benchmarks/cold_start.py): compiling takes 73-97 s of one
core (up to 180 s when the machine is busy); the numpy path runs 2,200 (2 episodes) to 15,500
(32 episodes) robot-steps/s under Eqs. 13-14 and 1,400 to 3,500 under the corrected controller,
the compiled kernel 300,000 to 440,000 and 46,000 to 80,000. Compiling pays off for one run
above about 110,000 (corrected, 2 episodes) to 1,500,000 robot-steps (Eqs. 13-14, 32
episodes); the threshold is lower because the compiled kernel serves every later run too, and
keeps the numpy path under about 40 s."""

COMPILE_MESSAGE = "compiling the simulation kernel (once per machine, about 1-2 min)..."
"""Said (through ``notice``) before the compiled kernel compiles; nothing is said when it is cached."""

_numpy_work = 0
"""Robot-steps this process ran on the numpy path by the ``auto`` choice (see :data:`NUMPY_UP_TO`)."""

PLACEMENT_STALL = 100_000
"""Random placement gives up after this many draws in a row (or 20 per robot, if more) found no room."""

MEMORY_LIMIT = 3 * 2**30
"""Bytes of per-step records a run may keep in memory (3 GiB): refused beforehand when more."""
RECORD_BYTES = 24
"""Bytes kept per episode-step (the three clearances of :class:`EpisodeResult` ``margins``) and,
with a trace, per robot-step (position and heading)."""


def check_size(robots: int, episodes: int, steps: int, *, trace: bool) -> None:
    """Refuse (:class:`UsageError`) a run whose per-step records would exceed :data:`MEMORY_LIMIT`,
    before anything is allocated."""
    per = RECORD_BYTES * (1 + (robots if trace else 0))
    need = episodes * (steps + 1) * per
    if need <= MEMORY_LIMIT:
        return
    what = ("24 bytes per episode-step and, for the trace, 24 per robot-step" if trace else "24 bytes per episode-step")
    raise UsageError(f"episodes x steps x robots = {episodes} x {steps} x {robots} is too large: the run would keep "
                     f"{what} in memory, about {need / 2**30:.3g} GiB, and the limit is {MEMORY_LIMIT // 2**30} GiB; "
                     "use fewer episodes or steps")


def safe_box(setup: Setup) -> tuple[float, float]:
    """Width and height of the arena's bounding box less ``r_e^safe`` on each side (negative when
    the arena is narrower than ``2 r_e^safe``): a box holding every point a robot centre may take."""
    x0, y0, x1, y1 = setup.bbox
    re = setup.env_r_safe
    return x1 - x0 - 2 * re, y1 - y0 - 2 * re


def fit_bound(setup: Setup) -> int:
    """An upper bound on how many robots fit pairwise ``r_r^safe`` apart and ``r_e^safe`` from the
    boundary: Oler's inequality ``N <= 2A/(sqrt(3) s^2) + P/(2s) + 1`` over the bounding box of the
    region at least ``r_e^safe`` inside the boundary (a convex set containing every centre)."""
    s = max(setup.r_safe_robot, 1e-300)
    w, h = safe_box(setup)
    if w < 0 or h < 0:
        return 0
    bound = 2 * w * h / (math.sqrt(3) * s * s) + (w + h) / s + 1
    return int(math.floor(bound * (1 + 1e-9))) if math.isfinite(bound) else 2**63


def episode_streams(seed: int, k: int) -> dict[str, np.random.Generator]:
    """Independent generators of episode ``k``: placement, schedule, heading, tie, noise."""
    ss = np.random.SeedSequence(seed, spawn_key=(k,))
    names = ("placement", "schedule", "theta", "tie", "argmax", "noise")
    return {nm: np.random.Generator(np.random.PCG64(child)) for nm, child in zip(names, ss.spawn(len(names)), strict=True)}


def walk_draws(trace: Trace, episode: int) -> np.ndarray:
    """The random-walk draws ``u`` of a traced episode (a row of ``trace``), recomputed from its seed
    and episode index: row ``t - 1`` holds every robot's draw for step ``t``, scheduled or not (the
    stream is drawn step by step for the whole swarm, docs/algorithm.md section 9)."""
    steps, n = trace.positions.shape[1] - 1, trace.positions.shape[2]
    return episode_streams(int(trace.seed), int(trace.episodes[episode]))["theta"].random((steps, n))


def place(setup: Setup, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Random initial state: every robot ``r_s^safe`` from every source. Lemma V.2 (2)."""
    n = setup.n
    x0, y0, x1, y1 = setup.bbox
    rs, re = setup.r_safe_robot, setup.env_r_safe
    w, h = safe_box(setup)
    most = fit_bound(setup)
    if n > most:
        where = (f"Oler's area bound over the {w:g} x {h:g} box of the safe region" if w >= 0 and h >= 0 else
                 f"the arena's bounding box is {x1 - x0:g} x {y1 - y0:g}, narrower than 2 r_e^safe = {2 * re:g}, so no point "
                 "is r_e^safe from the boundary")
        raise ParamError(setup.params.path, "swarm.count",
                         f"is {n}, but at most {most} robots fit pairwise r_r^safe = {rs:g} apart and r_e^safe = {re:g} "
                         f"from the boundary ({where}), so no safe random start exists; use fewer robots, a larger "
                         "environment, or swarm.initial")
    cell = max(rs, 1e-9)
    grid: dict[tuple[int, int], list[int]] = {}
    pts = np.zeros((n, 2))
    placed = 0
    tries = 0
    limit = PLACEMENT_TRIES * n + 10_000
    stall_limit = max(PLACEMENT_STALL, 20 * n)
    stall = 0
    while placed < n:
        batch = rng.random((64, 2))
        cx = x0 + re + batch[:, 0] * max(w, 0.0)
        cy = y0 + re + batch[:, 1] * max(h, 0.0)
        ok = NP.boundary_clearance(setup, cx, cy) >= re
        if setup.m:
            dx = cx[:, None] - setup.target_center[None, :, 0]
            dy = cy[:, None] - setup.target_center[None, :, 1]
            ok &= np.all(np.sqrt(dx * dx + dy * dy) >= setup.target_r_safe[None, :], axis=1)
        for q in range(batch.shape[0]):
            tries += 1
            stall += 1
            if tries > limit or stall > stall_limit:
                why = f"in {limit} tries" if tries > limit else f"and the last {stall_limit} draws found no room"
                raise ParamError(setup.params.path, "swarm.count",
                                 f"cannot place {n} robots at random with every clearance r_safe "
                                 f"(placed {placed} {why}); use fewer robots, a larger environment, or swarm.initial")
            if not ok[q]:
                continue
            gx, gy = int(math.floor(cx[q] / cell)), int(math.floor(cy[q] / cell))
            clash = False
            for ax in (gx - 1, gx, gx + 1):
                for ay in (gy - 1, gy, gy + 1):
                    for j in grid.get((ax, ay), ()):
                        ddx, ddy = pts[j, 0] - cx[q], pts[j, 1] - cy[q]
                        if ddx * ddx + ddy * ddy < rs * rs:
                            clash = True
                            break
                    if clash:
                        break
                if clash:
                    break
            if clash:
                continue
            pts[placed] = (cx[q], cy[q])
            grid.setdefault((gx, gy), []).append(placed)
            placed += 1
            stall = 0
            if placed == n:
                break
    headings = rng.random(n) * TWO_PI
    return pts, headings


def initial_state(setup: Setup, streams: dict[str, np.random.Generator], initial: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Positions, headings, update periods and start offsets of one episode. Sec. VI."""
    params = setup.params
    if initial is None and params.swarm.initial is not None:
        initial = np.array([[float(v) for v in row] for row in params.swarm.initial])
    if initial is not None:
        initial = np.asarray(initial, dtype=float)
        if initial.shape != (setup.n, 3):
            raise UsageError(f"initial state must have shape ({setup.n}, 3) as [x, y, heading_deg] rows, got {initial.shape}")
        pos = initial[:, :2].copy()
        gam = np.array([math.radians(h) % TWO_PI for h in initial[:, 2]])
        gam = np.where(gam >= TWO_PI, gam - TWO_PI, gam)
    else:
        pos, gam = place(setup, streams["placement"])
    sch = streams["schedule"]
    periods = np.array(params.simulation.update_period, dtype=np.int64)
    offsets = np.array(params.simulation.start_offset, dtype=np.int64)
    period = periods[sch.integers(0, len(periods), setup.n)]
    offset = offsets[sch.integers(0, len(offsets), setup.n)]
    return pos, gam, period, offset


def truncated_normal(u: np.ndarray, sigma: float, bound: float) -> np.ndarray:
    """Normal ``N(0, sigma^2)`` truncated to ``[-bound, bound]`` from uniforms, by inverse CDF. Eq. 3."""
    from scipy.special import ndtr, ndtri

    if sigma <= 0 or bound <= 0:
        return np.zeros(u.shape)
    a = ndtr(-bound / sigma)
    b = ndtr(bound / sigma)
    return np.clip(sigma * ndtri(a + u * (b - a)), -bound, bound)


def noise_chunk(setup: Setup, rng: np.random.Generator, steps: int) -> np.ndarray:
    """Multipliers ``1 - n_s^k`` for ``steps`` steps: (steps, n, p, 3) for robot, target, boundary. Eq. 3."""
    n, p = setup.n, setup.p
    shape = {"per_sensor": (steps, n, p, 3), "per_robot": (steps, n, 1, 3), "per_swarm": (steps, 1, 1, 3)}[setup.noise_mode]
    u = rng.random(shape)
    nz = np.empty(shape)
    nz[..., 0] = truncated_normal(u[..., 0], setup.noise_level, setup.noise_trunc)
    nz[..., 1:] = truncated_normal(u[..., 1:], setup.noise_level, setup.noise_trunc_static)
    return np.broadcast_to(1.0 - nz, (steps, n, p, 3))


@dataclass
class _Batch:
    setup: Setup
    episodes: list[int]
    streams: list[dict[str, np.random.Generator]]
    state: NP.State
    margins: np.ndarray
    positions: np.ndarray | None
    headings: np.ndarray | None


def choose_kernel(setup: Setup, kernel: str | None, work: int = 0, widths: Sequence[int] = (1,), *,
                  trace: bool = False) -> str:
    """The path a run of ``work`` robot-steps in batches of ``widths`` episodes takes.

    ``numpy`` when asked for, when a law has no compiled form or when numba is missing;
    ``numba`` when asked for. ``auto`` (``kernel`` None and ``controller.kernel = "auto"``) takes
    ``numba`` when the kernel is compiled (in this process or numba's cache), else ``numpy`` as long
    as this run and the earlier such numpy runs of the process add up to at most
    :data:`NUMPY_UP_TO`, else ``numba`` (which compiles it). docs/interface.md section 4.
    """
    return _choose(setup, kernel, work, widths, trace)[0]


def _choose(setup: Setup, kernel: str | None, work: int, widths: Sequence[int], trace: bool) -> tuple[str, bool]:
    """:func:`choose_kernel`, and whether the choice was ``numpy`` for want of a compiled kernel."""
    want = kernel or setup.options["kernel"]
    if want == "numpy":
        return "numpy", False
    if needs_numpy(setup):
        if want == "numba":
            raise UsageError("the compiled kernel has no form for law = \"expression\"; use kernel = \"numpy\"")
        return "numpy", False
    small = _numpy_work + work <= NUMPY_UP_TO
    if want != "numba" and small and "encapverify.sim.kernel" not in sys.modules and not _kernel_cache_exists():
        return "numpy", True   # certainly not compiled: decided without importing numba
    try:
        from encapverify.sim import kernel as K
    except ImportError:
        if want == "numba":
            raise UsageError("numba is not installed; use kernel = \"numpy\"") from None
        return "numpy", False
    if want == "numba" or not small or K.ready(setup, widths, trace, setup.noise_level > 0):
        return "numba", False
    return "numpy", True


def _kernel_cache_exists() -> bool:
    """Whether numba's cache of the compiled kernel may exist: an index file of its
    ``observe_all`` where numba keeps them on Linux (the directory for ``encapverify/sim`` under
    ``NUMBA_CACHE_DIR`` when that is set, else ``__pycache__`` beside ``kernel.py`` or the user's
    cache directory). ``False`` means the kernel is not compiled on this machine (or is cached
    where this does not look, which costs a small run the numpy path, nothing else)."""
    here = os.path.dirname(os.path.abspath(NP.__file__))
    sub = f"{os.path.basename(here)}_{hashlib.sha1(here.encode()).hexdigest()}"
    if os.environ.get("NUMBA_CACHE_DIR"):
        places = [os.path.join(os.environ["NUMBA_CACHE_DIR"], sub)]
    else:
        home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        places = [os.path.join(here, "__pycache__"), os.path.join(home, "numba", sub)]
    return any(glob.glob(os.path.join(glob.escape(d), "kernel.observe_all-*.nbi")) for d in places)


COMPILE_LISTENERS: list[Callable[[str], None]] = []
"""Told :data:`COMPILE_MESSAGE`, once per process, when a batch run outside :func:`simulate`
(a falsification shard, a replay, an experiment's point) is about to compile the kernel. The
command line registers its stderr here; nothing is told when the kernel is cached."""

_kernel_seen = False


def _tell_compile(setup: Setup, width: int, trace: bool) -> None:
    global _kernel_seen
    if _kernel_seen or not COMPILE_LISTENERS:
        return
    from encapverify.sim import kernel as K

    _kernel_seen = True
    if not K.ready(setup, [width], trace, setup.noise_level > 0):
        for listener in COMPILE_LISTENERS:
            listener(COMPILE_MESSAGE)


def run_batch(setup: Setup, episodes: Sequence[int], steps: int, seed: int, *, initial: np.ndarray | None = None,
              trace: bool = False, kernel: str = "numpy", progress: Callable[[int], None] | None = None) -> tuple[list[EpisodeResult], Trace | None]:
    """Simulate ``episodes`` of one parameter set together (vectorised over episodes).

    ``progress`` is called with the number of episode-steps completed since its last call.
    """
    streams = [episode_streams(seed, k) for k in episodes]
    E, n = len(episodes), setup.n
    inits = [initial_state(setup, s, initial) for s in streams]
    pos = np.stack([a[0] for a in inits])
    gam = np.stack([a[1] for a in inits])
    st = NP.new_state(setup, pos, gam, np.stack([a[2] for a in inits]), np.stack([a[3] for a in inits]))
    margins = np.full((E, steps + 1, 3), np.inf)
    positions = np.zeros((E, steps + 1, n, 2)) if trace else None
    headings = np.zeros((E, steps + 1, n)) if trace else None
    if positions is not None and headings is not None:
        positions[:, 0] = st.pos
        headings[:, 0] = st.gam
    runner = None
    if kernel == "numba":
        from encapverify.sim import kernel as K

        _tell_compile(setup, E, trace)
        runner = K.Runner(setup, st)
        runner.observe(0, margins)
    else:
        margins[:, 0] = NP.observe(setup, st, 0)
    t = 0
    noise = setup.noise_level > 0
    while t < steps and not st.done.all():
        c = min(CHUNK, steps - t)
        u_theta = np.stack([s["theta"].random((c, n)) for s in streams], axis=1)   # (c, E, n)
        u_tie = np.stack([s["tie"].random((c, n)) for s in streams], axis=1)
        u_arg = np.stack([s["argmax"].random((c, n)) for s in streams], axis=1)
        mult = np.stack([noise_chunk(setup, s["noise"], c) for s in streams], axis=1) if noise else None
        if runner is not None:
            runner.run(t, c, u_theta, u_tie, u_arg, mult, margins, positions, headings)
        else:
            for s in range(c):
                m = NP.step(setup, st, t + s + 1, u_theta[s], u_tie[s], u_arg[s], None if mult is None else mult[s])
                margins[:, t + s + 1] = m
                if positions is not None and headings is not None:
                    positions[:, t + s + 1] = st.pos
                    headings[:, t + s + 1] = st.gam
        t += c
        if progress is not None:
            progress(c * E)
    if progress is not None and t < steps:
        progress((steps - t) * E)   # episodes that ended early count as done
    end = np.where(st.end_step >= 0, st.end_step, t)
    if positions is not None and headings is not None:
        for q in range(E):
            positions[q, end[q] + 1:] = positions[q, end[q]]
            headings[q, end[q] + 1:] = headings[q, end[q]]
    results = [_episode(setup, st, q, k, seed, int(end[q]), margins[q, : end[q] + 1]) for q, k in enumerate(episodes)]
    tr = None
    if positions is not None and headings is not None:
        tr = Trace(positions, headings, setup.target_center.copy(), st.enc_at.copy(), end.astype(np.int64), np.array(list(episodes)), seed)
    return results, tr


def _episode(setup: Setup, st: NP.State, q: int, k: int, seed: int, end: int, margins: np.ndarray) -> EpisodeResult:
    names = [t.name for t in setup.params.targets]
    enc = {nm: (int(v) if v >= 0 else None) for nm, v in zip(names, st.enc_at[q], strict=True)}
    fv = None
    if st.first[q, 0] >= 0:
        kind = KINDS[int(st.first[q, 1])]
        other = int(st.first[q, 3]) if st.first[q, 3] >= 0 else None
        if kind == "robot":
            oname = f"robot {other}"
        elif kind == "target" and other is not None:
            oname = names[other]
        else:
            oname = "boundary"
        fv = Violation(int(st.first[q, 0]), kind, int(st.first[q, 2]), other, oname, float(st.first_margin[q]))
    bc = st.branch_count[q]
    return EpisodeResult(
        index=k, seed=seed, success=bool(all(v is not None for v in enc.values())), encapsulated_at=enc,
        path_length=float(st.path[q]), collisions={kd: int(st.coll[q, i]) for i, kd in enumerate(KINDS)},
        min_clearance={kd: float(st.minclr[q, i]) for i, kd in enumerate(KINDS)},
        deadlock_steps=int(st.deadlock[q]), steps_run=end, first_violation=fv,
        branch_counts={"avoid": int(bc[0]), "attract": int(bc[1]), "walk": int(bc[2]), "fallback": int(bc[3]), "zero_step": int(bc[4])},
        update_period=tuple(int(v) for v in st.period[q]), start_offset=tuple(int(v) for v in st.offset[q]),
        margins=margins.copy(),
    )


def simulate(params: Params, episodes: Sequence[int] | int | None = None, steps: int | None = None, seed: int | None = None, *,
             initial: np.ndarray | None = None, trace: bool = False, kernel: str | None = None,
             progress: Callable[[int], None] | None = None, batch: int = BATCH,
             notice: Callable[[str], None] | None = None) -> SimResult:
    """Run Algorithm 1 on ``params``: episodes (indices or a count), in batches. docs/interface.md section 4.

    The path is :func:`choose_kernel`'s. The compiled kernel is compiled or loaded before the
    clock of ``seconds`` starts (its time is ``compile_seconds``); ``notice`` is called with
    :data:`COMPILE_MESSAGE` before it compiles.
    """
    global _numpy_work
    setup = build(params)
    sim = params.simulation
    if episodes is None:
        episodes = sim.episodes
    steps = sim.steps if steps is None else int(steps)
    if steps < 1:
        raise UsageError(f"steps must be at least 1, got {steps}")
    check_size(setup.n, episodes if isinstance(episodes, int) else len(episodes), steps, trace=trace)
    idx = list(range(episodes)) if isinstance(episodes, int) else [int(k) for k in episodes]
    if not idx or min(idx) < 0:
        raise UsageError("episodes must be a positive count or a list of non-negative indices")
    seed = sim.seed if seed is None else int(seed)
    per = max(1, batch)
    widths = sorted({len(idx[s: s + per]) for s in range(0, len(idx), per)})
    work = len(idx) * steps * setup.n
    kern, for_want = _choose(setup, kernel, work, widths, trace)
    compile_seconds = 0.0
    if kern == "numba":
        from encapverify.sim import kernel as K

        global _kernel_seen
        noise = setup.noise_level > 0
        tell = [notice] if notice is not None else ([] if _kernel_seen else COMPILE_LISTENERS)
        if tell and not K.ready(setup, widths, trace, noise):
            for f in tell:
                f(COMPILE_MESSAGE)
        _kernel_seen = True
        c0 = time.perf_counter()
        K.prepare(setup, widths, trace, noise)
        compile_seconds = time.perf_counter() - c0
    elif for_want:
        _numpy_work += work
    t0 = time.perf_counter()
    results: list[EpisodeResult] = []
    traces: list[Trace] = []
    for s in range(0, len(idx), per):
        res, tr = run_batch(setup, idx[s: s + per], steps, seed, initial=initial, trace=trace, kernel=kern, progress=progress)
        results.extend(res)
        if tr is not None:
            traces.append(tr)
    seconds = time.perf_counter() - t0
    return SimResult(params.name, params.path, seed, steps, setup.n, tuple(t.name for t in params.targets), tuple(results),
                     kern, seconds, merge_traces(traces) if trace else None, compile_seconds=compile_seconds)


def merge_traces(traces: Sequence[Trace]) -> Trace:
    """One trace from batches run separately (episode order kept)."""
    first = traces[0]
    return Trace(np.concatenate([t.positions for t in traces]), np.concatenate([t.headings for t in traces]),
                 first.target_centers, np.concatenate([t.encapsulated_at for t in traces]),
                 np.concatenate([t.end_step for t in traces]), np.concatenate([t.episodes for t in traces]), first.seed)


def combine(results: Sequence[SimResult]) -> SimResult:
    """One result from parts of a run (e.g. from several workers), episodes in index order."""
    eps = sorted((e for r in results for e in r.episodes), key=lambda e: e.index)
    first = results[0]
    trs = [r.trace for r in results if r.trace is not None]
    tr = None
    if trs:
        merged = merge_traces(trs)
        order = np.argsort(merged.episodes, kind="stable")
        tr = Trace(merged.positions[order], merged.headings[order], merged.target_centers, merged.encapsulated_at[order],
                   merged.end_step[order], merged.episodes[order], merged.seed)
    return SimResult(first.name, first.path, first.seed, first.steps, first.n, first.targets, tuple(eps), first.kernel,
                     max(r.seconds for r in results), tr, compile_seconds=max(r.compile_seconds for r in results))


def simulate_part(params: Params, episodes: Sequence[int], steps: int, seed: int, trace: bool,
                  kernel: str | None, initial: np.ndarray | None = None) -> SimResult:
    """:func:`simulate` with positional arguments: the task a Dask worker runs."""
    return simulate(params, list(episodes), steps, seed, initial=initial, trace=trace, kernel=kernel)


def split(episodes: Sequence[int], parts: int) -> list[list[int]]:
    """Episodes cut into about ``parts`` contiguous groups (at least one episode each)."""
    eps = list(episodes)
    parts = max(1, min(parts, len(eps)))
    size = -(-len(eps) // parts)
    return [eps[i: i + size] for i in range(0, len(eps), size)]


def simulate_dask(params: Params, episodes: Sequence[int], steps: int, seed: int, *, client: object, trace: bool = False,
                  kernel: str | None = None, initial: np.ndarray | None = None, parts: int | None = None) -> SimResult:
    """Run episode groups as tasks on a Dask ``client``; identical to :func:`simulate`. docs/interface.md section 4."""
    workers = len(getattr(client, "scheduler_info")().get("workers", {})) or 1  # noqa: B009
    groups = split(episodes, parts or 4 * workers)
    t0 = time.perf_counter()
    futures = [client.submit(simulate_part, params, g, steps, seed, trace, kernel, initial, pure=False)  # type: ignore[attr-defined]
               for g in groups]
    parts_done = client.gather(futures)  # type: ignore[attr-defined]
    res = combine(parts_done)
    return SimResult(res.name, res.path, res.seed, res.steps, res.n, res.targets, res.episodes, res.kernel,
                     time.perf_counter() - t0, res.trace, compile_seconds=res.compile_seconds)
