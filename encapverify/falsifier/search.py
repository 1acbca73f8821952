"""The falsification campaign: Hypothesis searches the simulator for broken conclusions. Lemmas V.2, V.3, V.5.

Each lemma is searched in a fixed number of shards; a shard is one Hypothesis search
(``@given`` over :func:`encapverify.falsifier.strategies.cases`, run programmatically with its
own seed) that simulates every case, reports the lemma's margin to ``hypothesis.target`` and
raises when the monitors find a violation, so Hypothesis shrinks it to a minimal case.
Shards are independent, so a campaign gives the same results whether they run one after
the other or across a Dask cluster. Liveness cannot be refuted by a finite run: its shards
first run every example to measure the failure rate, then shrink the first failure into
evidence.
"""

from __future__ import annotations

import contextlib
import math
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from typing import Any

from encapverify import cluster, theory
from encapverify import params as params_mod
from encapverify.errors import UsageError
from encapverify.falsifier import counterexample as cx
from encapverify.falsifier import monitors
from encapverify.falsifier.monitors import DEADLOCK_HOLD, LEMMAS, PAPER, EpisodeCheck, Finding
from encapverify.falsifier.strategies import (
    FORMATIONS,
    Case,
    SearchSpace,
    cases,
    describe_space,
    formation,
    violated_premises,
)
from encapverify.params import Params
from encapverify.stats import wilson

UNLIMITED = 10**6


@dataclass(frozen=True)
class Config:
    """A campaign's settings."""

    lemmas: tuple[str, ...] = LEMMAS
    examples: int | None = 20
    budget: float | None = None
    seed: int = 0
    shards: int = 4
    episodes: int = 2
    space: SearchSpace = SearchSpace()
    kernel: str | None = None
    shrink_limit: int = 300
    """Simulated cases a shard may spend shrinking its counterexample (a count, so runs repeat)."""
    kinds: tuple[str, ...] = monitors.SAFETY_KINDS
    """Which clearances of Lemma V.2 the safety search attacks (robot, target, boundary)."""

    def __post_init__(self) -> None:
        if self.examples is None and self.budget is None:
            raise UsageError("give --examples N or --budget SECONDS (or both)")
        if self.shards < 1 or self.episodes < 1:
            raise UsageError("shards and episodes per example must be at least 1")
        for lemma in self.lemmas:
            if lemma not in LEMMAS:
                raise UsageError(f"unknown lemma {lemma!r}; choose from {', '.join(LEMMAS)} or all")
        bad = [k for k in self.kinds if k not in monitors.SAFETY_KINDS]
        if bad or not self.kinds:
            raise UsageError(f"--kind {','.join(self.kinds)}: choose one or more of {', '.join(monitors.SAFETY_KINDS)}")


@dataclass(frozen=True)
class Evaluation:
    """One simulated case: its lemma margin (smallest over its episodes) and first finding."""

    case: Case
    margin: float
    finding: Finding | None
    checks: tuple[EpisodeCheck, ...]


@dataclass(frozen=True)
class ShardResult:
    """One shard's search for one lemma."""

    lemma: str
    shard: int
    seed: int
    examples: int
    simulations: int
    simulations_to_first: int | None
    best_margin: float
    counterexample: cx.Counterexample | None
    runs: int
    failures: int
    shrink_runs: int
    stopped: str
    seconds: float
    near_misses: int = 0
    seconds_to_first: float | None = None
    """Search time in this shard until its first violation (compile and simulation included)."""
    starts: tuple[int, ...] = (0,) * len(FORMATIONS)
    """Of the examples counted, how many started in each of :data:`FORMATIONS`."""
    largest_swarm: int = 0
    """The most robots in an example counted."""
    t8_episodes: int = 0
    """Of the counted examples' episodes, how many the deadlock monitor also checked against T8, T13 or T14."""
    t9_t10_episodes: int = 0
    """Of the counted examples' episodes, how many the liveness monitor also checked against T9 to T12 and T15."""


@dataclass(frozen=True)
class LemmaSummary:
    """A lemma's results over every shard, ARCH-COMP style."""

    lemma: str
    falsified: bool
    examples: int
    simulations: int
    simulations_to_first: int | None
    best_margin: float | None
    counterexamples: tuple[str, ...]
    runs: int
    failures: int
    ci95: tuple[float, float] | None
    stopped: tuple[str, ...]
    near_misses: int
    seconds_to_first: float | None = None
    """Shard search seconds until the first violation, the shards taken in order (wall-clock time
    on one worker; with several workers, the sum of the earlier shards' search times)."""
    starts: tuple[int, ...] = (0,) * len(FORMATIONS)
    largest_swarm: int = 0
    t8_episodes: int = 0
    t9_t10_episodes: int = 0
    theorem_counterexamples: tuple[str, ...] = ()
    """Of :attr:`counterexamples`, those that refute the lemma (:attr:`Counterexample.refutes`): every
    one that replayed exactly, and for liveness only those to theorem T9, T10 or T11, which a finite run
    can refute, unlike a missed target."""

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"paper": PAPER[self.lemma], "falsified": self.falsified, "examples": self.examples,
                               "simulations": self.simulations, "simulations_to_first": self.simulations_to_first,
                               "seconds_to_first": None if self.seconds_to_first is None else round(self.seconds_to_first, 3),
                               "best_margin": _finite(self.best_margin), "counterexamples": list(self.counterexamples),
                               "near_misses": self.near_misses, "shards_stopped": list(self.stopped),
                               "starts": dict(zip(FORMATIONS, self.starts, strict=True)),
                               "largest_swarm": self.largest_swarm}
        if self.lemma == "deadlock":
            out["t8_episodes"] = self.t8_episodes
        if self.lemma == "liveness":
            out["t9_t10_episodes"] = self.t9_t10_episodes
            out["evidence"] = [c for c in self.counterexamples if c not in self.theorem_counterexamples]
            out["counterexamples"] = list(self.theorem_counterexamples)
            out["runs"] = self.runs
            out["failures"] = self.failures
            out["failure_rate"] = self.failures / self.runs if self.runs else None
            out["ci95"] = list(self.ci95) if self.ci95 else None
        return out


@dataclass(frozen=True)
class Campaign:
    """A whole campaign: per lemma summaries and the shards behind them."""

    path: str
    name: str
    premises_hold: bool
    failing_premises: tuple[str, ...]
    config: Config
    lemmas: dict[str, LemmaSummary]
    shards: tuple[ShardResult, ...]
    seconds: float
    workers: int
    noise: bool = False

    @property
    def falsified(self) -> bool:
        """A counterexample was found, replayed and saved: of safety or deadlock, or of liveness one
        to theorem T9, T10 or T11 (a missed target is evidence, not a counterexample)."""
        return any(s.falsified for s in self.lemmas.values())

    def to_json(self) -> dict[str, Any]:
        c = self.config
        return {"path": self.path, "premises_hold": self.premises_hold, "failing_premises": list(self.failing_premises),
                "seed": c.seed, "shards": c.shards, "episodes_per_example": c.episodes, "examples": c.examples,
                "budget": c.budget, "space": describe_space(c.space, c.lemmas), "workers": self.workers, "noise": self.noise,
                "seconds": round(self.seconds, 3), "safety_kinds": list(c.kinds),
                "lemmas": {k: v.to_json() for k, v in self.lemmas.items()}}


def _finite(x: float | None) -> float | None:
    if x is None or not math.isfinite(x):
        return None
    return float(x)


def shard_seed(seed: int, lemma: str, shard: int) -> int:
    """The Hypothesis seed of one shard, fixed by the campaign seed."""
    return (seed * 1_000_003 + LEMMAS.index(lemma) * 10_007 + shard * 101 + 17) % (2**63)


def share(total: int | None, shards: int, shard: int) -> int | None:
    """Examples of one shard when ``total`` are split as evenly as possible."""
    if total is None:
        return None
    return total // shards + (1 if shard < total % shards else 0)


@contextlib.contextmanager
def _no_local_constants() -> Iterator[None]:
    """Hypothesis without the literals it harvests from every local module in ``sys.modules``.

    Hypothesis (6.13x and later) mixes constants found in the source of imported local
    modules into its draws, so the same seed gives different cases in processes that
    imported different modules (a test session, a Dask worker). Searching without them
    makes a shard's cases depend on its seed alone.
    """
    try:
        from hypothesis.internal.conjecture import providers
        empty = providers.Constants()
        original = providers._get_local_constants
        cache = providers.CONSTANTS_CACHE
    except (ImportError, AttributeError):     # another Hypothesis: nothing to neutralise
        yield
        return
    cache.cache.clear()
    providers._get_local_constants = lambda: empty
    try:
        yield
    finally:
        providers._get_local_constants = original
        cache.cache.clear()


class _Found(Exception):
    def __init__(self, evaluation: Evaluation):
        super().__init__(evaluation.finding.what if evaluation.finding else "")
        self.evaluation = evaluation


class _OutOfTime(BaseException):
    """Raised inside the search when the shard's time is up (passes through Hypothesis)."""


PREFIXES = (50, 400)
"""Step budgets tried before the whole one for safety and deadlock (see :func:`evaluate`)."""


def checks_theorem(corrected: bool, lemma: str, failing: Sequence[str], attacked: Sequence[str] | None = None) -> tuple[str, ...]:
    """The theorems that ``lemma``'s monitor checks step by step (:data:`encapverify.theory.STEP_CHECKED`)
    that a case of a campaign (``corrected``: of the corrected preset) whose failing premises are
    ``failing`` has its episodes checked against: each
    whose every premise the case meets, and, given ``attacked`` (the conclusions the campaign's
    lemma attacks, :func:`encapverify.theory.attacks`), that is one of them."""
    if not corrected:
        return ()
    return tuple(c for c in theory.STEP_CHECKED.get(lemma, ()) if (attacked is None or c in attacked) and theory.premises_met(c, failing))


def evaluate(case: Case, lemma: str, kernel: str | None = None,
             kinds: tuple[str, ...] = monitors.SAFETY_KINDS, theorem: bool | tuple[str, ...] = False) -> Evaluation:
    """Simulate a case's episodes and apply the lemma's monitor to each (``theorem``: the monitor
    also checks the lemma's theorems of :data:`encapverify.theory.STEP_CHECKED` on every episode, by its schedule, for
    cases that meet their premises: T8, T13 and T14 for deadlock, T9 to T12 and T15 for liveness; ``True`` checks every
    theorem of the lemma, a tuple only those conclusion ids).

    Safety and deadlock violations are decided by the trajectory up to the violating step,
    and an episode's first ``t`` steps are the same whatever its step budget (every random
    stream is drawn step by step), so those lemmas run short prefixes first and stop at the
    first one with a violation; the full budget runs only when the prefixes are clean.
    """
    from encapverify.sim import simulate

    prm = case.params
    sim = prm.simulation
    budgets = [b for b in PREFIXES if b < sim.steps] if lemma != "liveness" else []
    budgets.append(sim.steps)
    chosen = theory.STEP_CHECKED.get(lemma, ()) if theorem is True else tuple(theorem or ())
    checks: list[EpisodeCheck] = []
    for steps in budgets:
        res = simulate(prm, episodes=sim.episodes, steps=steps, seed=sim.seed, trace=True, kernel=kernel)
        tr = res.trace
        assert tr is not None
        checks = []
        for q, ep in enumerate(res.episodes):
            checks.append(monitors.check_episode(prm, tr.positions[q], int(tr.end_step[q]), tr.encapsulated_at[q],
                                                 ep.update_period, ep.start_offset, sim.steps, ep.index, (lemma,), kinds,
                                                 tr.headings[q] if chosen else None, chosen, seed=sim.seed))
        found = any(c.findings[lemma] is not None for c in checks)
        finished = all(int(e) < steps for e in tr.end_step)
        if found or finished:
            break
    margin = min(c.margins[lemma] for c in checks)
    seen = [c.findings[lemma] for c in checks if c.findings[lemma] is not None]
    # a counterexample to a proved theorem outranks a missed target in another episode (evidence only)
    finding = next((f for f in seen if by_theorem(f)), seen[0] if seen else None)
    return Evaluation(case, margin, finding, tuple(checks))


def by_theorem(finding: monitors.Finding | None) -> bool:
    """Whether ``finding`` was recorded by a theorem's check (T8 to T11) rather than by a lemma's
    own monitor."""
    return finding is not None and bool(monitors.theorems_named(finding.what))


def run_shard(base_text: str, base_path: str, lemma: str, shard: int, config: Config, deadline: float | None) -> ShardResult:
    """One Hypothesis search for a violation of ``lemma`` (``deadline``: wall-clock ``time.time()``)."""
    from hypothesis import HealthCheck, Phase, Verbosity, given, settings, target
    from hypothesis import seed as hseed
    from hypothesis.errors import HypothesisDeprecationWarning, Unsatisfiable

    t0 = time.time()
    sseed = shard_seed(config.seed, lemma, shard)
    budget = share(config.examples, config.shards, shard)
    if budget == 0 or (deadline is not None and t0 > deadline):
        # no example falls to this shard, or the campaign's time ran out before it started: nothing to
        # draw, so nothing to set up (a campaign of many shards stays within its budget)
        return ShardResult(lemma, shard, sseed, 0, 0, None, math.inf, None, 0, 0, 0, "examples" if budget == 0 else "budget",
                           time.time() - t0)
    base = params_mod.loads(base_text, base_path)
    space = config.space
    if lemma == "liveness":
        space = replace(space, shrink_steps=False)
    elif lemma == "deadlock" and not space.named:   # a stall counts: every run is long enough to show one
        space = replace(space, min_steps=DEADLOCK_HOLD)
    if space.corrected:
        space = replace(space, conclusions=theory.attacks(lemma, space.named))
    strategy = cases(base, space, config.episodes)
    max_examples = budget if budget is not None else UNLIMITED
    cache: dict[Params, Evaluation] = {}
    log: list[Evaluation] = []
    sims = [0]
    sims_at_first: list[int] = []
    secs_at_first: list[float] = []
    first_failure = [0]
    want_theorem = [False]

    def counts(ev: Evaluation) -> bool:
        # a finding the campaign counts: narrowed by falsify --conclusions to some theorems, only a
        # violation of theirs (the lemma's own monitor, whose conclusion's premises need not hold,
        # then only guides the search)
        return ev.finding is not None and (not space.named or by_theorem(ev.finding))

    def run(raising: bool, phases: Sequence[Any]) -> tuple[str, Evaluation | None]:
        @hseed(sseed)
        @settings(database=None, max_examples=max(1, max_examples), deadline=None, derandomize=False,
                  phases=list(phases), suppress_health_check=list(HealthCheck), verbosity=Verbosity.quiet,
                  report_multiple_bugs=False, print_blob=False)
        @given(strategy)
        def probe(case: Case) -> None:
            if deadline is not None and time.time() > deadline:
                raise _OutOfTime()
            ev = cache.get(case.params)
            if ev is None:
                if sims_at_first and raising and len(log) - first_failure[0] > config.shrink_limit:
                    raise _OutOfTime()              # shrunk long enough: keep the smallest so far
                ev = evaluate(case, lemma, config.kernel, config.kinds, theorem=checks_theorem(space.corrected, lemma, case.failing_premises,
                                                                               space.conclusions))
                cache[case.params] = ev
                sims[0] += case.params.simulation.episodes
                log.append(ev)
                if counts(ev) and not sims_at_first:
                    sims_at_first.append(sims[0])
                    first_failure[0] = len(log)
                    secs_at_first.append(time.time() - t0)
            target(max(-monitors.MARGIN_CLAMP, min(monitors.MARGIN_CLAMP, -ev.margin)), label=f"{lemma} margin")
            if raising and counts(ev) and (not want_theorem[0] or by_theorem(ev.finding)):
                raise _Found(ev)

        try:
            with warnings.catch_warnings(), _no_local_constants():
                # a Dask worker's own threads touch the global `random` while cases are drawn
                warnings.filterwarnings("ignore", message="Do not use the `random` module", category=HypothesisDeprecationWarning)
                probe()
        except _Found as exc:
            return "falsified", exc.evaluation
        except _OutOfTime:
            return "budget", None
        except Unsatisfiable:
            return "unsatisfiable", None
        return "examples", None

    shrink = [Phase.generate, Phase.target, Phase.shrink]
    rate_phase = 0
    if lemma == "liveness":
        # rate phase: every example runs to the end; then the first failure is found again
        # (from the cache: the same seed draws the same examples) and shrunk
        stopped, found = run(False, [Phase.generate, Phase.target])
        rate_phase = len(log)
        # a counterexample to T9, T10 or T11 seen in the rate phase is what the shrink keeps, not a missed target
        want_theorem[0] = any(by_theorem(ev.finding) for ev in log)
        if any(counts(ev) for ev in log) and stopped != "budget":
            first_failure[0] = len(log)             # the shrink's own limit counts from here, not from the rate phase
            stopped, found = run(True, shrink)
    else:
        stopped, found = run(True, shrink)
    failing = [ev for ev in log if counts(ev) and (not want_theorem[0] or by_theorem(ev.finding))]
    if found is None and failing:
        found = failing[-1]                         # time ran out while shrinking: the smallest so far
    first_index = next((i for i, ev in enumerate(log) if counts(ev)), None)
    if lemma == "liveness":
        counted = log[:rate_phase]
    else:
        counted = log if first_index is None else log[: first_index + 1]
    runs = sum(len(ev.checks) for ev in counted)
    if lemma == "liveness":   # the failure rate counts missed targets, whatever else an episode broke
        failures = sum(sum(not c.success for c in ev.checks) for ev in counted)
    else:
        failures = sum(sum(c.findings[lemma] is not None for c in ev.checks) for ev in counted)
    examples = len(counted)
    ce = None
    if found is not None and found.finding is not None:
        failing_premises = found.case.failing_premises
        hold = not failing_premises
        name = f"{base.name}.{lemma}.{shard}"
        found_by = (f"encapverify falsify --lemma {lemma}, seed {config.seed}, shard {shard}, "
                    f"hypothesis seed {sseed}; case: {found.case.describe()}")
        ce = cx.build(found.case.params, found.finding, source=base_path, name=name, premises_hold=hold,
                      failing=failing_premises, description=found.case.describe(), found_by=found_by,
                      corrected=config.space.corrected, named=config.space.named)
    best = min((ev.margin for ev in log), default=math.inf)
    near = sum(1 for ev in log for c in ev.checks
               if lemma == "safety" and c.findings["safety"] is None and c.margins["safety"] < 0)
    starts = tuple(sum(formation(ev.case) == f for ev in counted) for f in FORMATIONS)
    return ShardResult(lemma, shard, sseed, examples, sum(ev.case.params.simulation.episodes for ev in log),
                       sims_at_first[0] if sims_at_first else None, best, ce, runs, failures,
                       len(log) - examples, stopped, time.time() - t0, near,
                       secs_at_first[0] if secs_at_first else None, starts,
                       max((ev.case.params.swarm.count for ev in counted), default=0),
                       sum(c.t8 for ev in counted for c in ev.checks), sum(c.t9_t10 for ev in counted for c in ev.checks))


# --------------------------------------------------------------------------------------
# the campaign


def _client(workers: int | None, scheduler: str | None) -> Any:
    """A client of ``scheduler`` (:class:`UsageError` when it does not answer), or of a local cluster of
    ``workers`` processes, which closing the client's ``cluster`` closes."""
    if scheduler:
        return cluster.connect(scheduler)
    return cluster.local(workers or 1)[1]


def _summaries(config: Config, shards: Sequence[ShardResult]) -> dict[str, LemmaSummary]:
    out = {}
    for lemma in config.lemmas:
        mine = sorted((s for s in shards if s.lemma == lemma), key=lambda s: s.shard)
        first = None
        first_s = None
        before, before_s = 0, 0.0
        for s in mine:
            if s.simulations_to_first is not None:
                first = before + s.simulations_to_first
                first_s = None if s.seconds_to_first is None else before_s + s.seconds_to_first
                break
            before += s.simulations
            before_s += s.seconds
        ces = tuple(s.counterexample.name for s in mine if s.counterexample is not None)
        proved = tuple(s.counterexample.name for s in mine if s.counterexample is not None and s.counterexample.refutes)
        runs = sum(s.runs for s in mine)
        fails = sum(s.failures for s in mine)
        margins = [s.best_margin for s in mine if math.isfinite(s.best_margin)]
        out[lemma] = LemmaSummary(
            lemma=lemma, falsified=bool(proved),
            examples=sum(s.examples for s in mine), simulations=sum(s.simulations for s in mine),
            simulations_to_first=first, best_margin=min(margins) if margins else None, counterexamples=ces,
            runs=runs, failures=fails, ci95=wilson(fails, runs) if lemma == "liveness" and runs else None,
            stopped=tuple(s.stopped for s in mine), near_misses=sum(s.near_misses for s in mine), seconds_to_first=first_s,
            starts=tuple(sum(col) for col in zip(*(s.starts for s in mine), strict=True)) if mine else (0,) * len(FORMATIONS),
            largest_swarm=max((s.largest_swarm for s in mine), default=0), t8_episodes=sum(s.t8_episodes for s in mine),
            t9_t10_episodes=sum(s.t9_t10_episodes for s in mine), theorem_counterexamples=proved)
    return out


def attacked(lemmas: Sequence[str], named: Sequence[str] = ()) -> tuple[str, ...]:
    """The corrected theory's conclusions that a campaign of ``lemmas`` attacks
    (:func:`encapverify.theory.attacks`, narrowed by ``named``), in declaration order."""
    ids = {c for lemma in lemmas for c in theory.attacks(lemma, named)}
    return tuple(c.id for c in theory.CONCLUSIONS if c.id in ids)


def campaign(base: Params, config: Config, *, workers: int | None = None, scheduler: str | None = None,
             progress: Callable[[ShardResult], None] | None = None, client: Any = None) -> Campaign:
    """Run every shard of every lemma (locally, or on a Dask cluster) and summarise.

    ``client``: a Dask client to run the shards on (left open), instead of one made here from
    ``workers`` or ``scheduler``."""
    from encapverify import tomlwrite

    t0 = time.time()
    text = base.source_text or tomlwrite.dumps(base)
    failing = tuple(sorted(violated_premises(base, corrected=config.space.corrected, conclusions=attacked(config.lemmas, config.space.named))))
    tasks = [(lemma, k) for lemma in config.lemmas for k in range(config.shards)]
    slots = 1
    owned = client is None
    if client is None and (workers is not None or scheduler is not None):
        client = _client(workers, scheduler)
    if client is not None:
        slots = max(1, sum(client.nthreads().values()))
    deadline = None
    if config.budget is not None:
        # shards run in waves of `slots`; each gets an equal share of the wall-clock budget
        waves = math.ceil(len(tasks) / slots)
        per = config.budget / waves
    results: list[ShardResult] = []
    try:
        if client is None:
            for i, (lemma, k) in enumerate(tasks):
                if config.budget is not None:
                    deadline = t0 + per * (i + 1)
                r = run_shard(text, base.path, lemma, k, config, deadline)
                results.append(r)
                if progress:
                    progress(r)
        else:
            futures = []
            for i, (lemma, k) in enumerate(tasks):
                if config.budget is not None:
                    deadline = t0 + per * (i // slots + 1)
                futures.append(client.submit(run_shard, text, base.path, lemma, k, config, deadline, pure=False))
            for f in futures:
                r = f.result()
                results.append(r)
                if progress:
                    progress(r)
    finally:
        if client is not None and owned:
            local = getattr(client, "cluster", None)
            client.close()
            if local is not None and scheduler is None:
                local.close()
    results.sort(key=lambda s: (LEMMAS.index(s.lemma), s.shard))
    return Campaign(base.path, base.name, not failing, failing, config, _summaries(config, results), tuple(results),
                    time.time() - t0, slots, base.noise.level > 0)
