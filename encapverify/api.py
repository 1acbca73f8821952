"""The Python API: the calls the command line is made of, for scripts and notebooks.

Every function takes a parameter file's path or a :class:`~encapverify.params.Params` (from
:func:`load`), returns a result object (shown as a table in Jupyter), and raises
:class:`~encapverify.errors.ParamError` or :class:`~encapverify.errors.UsageError` where the
command line would exit 2. Nothing here prints. docs/api.md describes each call.

>>> import encapverify as ev
>>> result = ev.check("examples/reference.toml")
>>> print(result.verdict)
holds
>>> print(result.theory_verdict("corrected"))
violated
>>> d = result.by_id("deadlock.d_max")
>>> print(d.verdict, d.exact)
holds (7/100) < ((-1/2)*sqrt((-2*cos(pi/8)*(1/2)*(13/10) + (1/2)^2 + (13/10)^2)) + (1/2)*cos(pi/8)*(1/2) + (1/2)*(13/10))
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from encapverify.errors import UsageError
from encapverify.theory import SAFETY_KINDS

if TYPE_CHECKING:
    import numpy as np

    from encapverify.checker import FileResult
    from encapverify.falsifier.search import Campaign
    from encapverify.params import Params
    from encapverify.quantities import Quantity
    from encapverify.sim.result import EpisodeResult, SimResult

LEMMAS = ("safety", "deadlock", "liveness")


def _option(name: str, value: Any, parse: Any, kind: type) -> Any:
    """``value`` as the command line's option ``--NAME`` takes it, or ``None`` for ``None``: of ``kind`` (``int``:
    any integer, numpy's included, never a bool; ``float``: any real number; ``str``), and within the bounds of the
    option's parser ``parse`` (:mod:`encapverify.commands._args`, where each bound is declared once), else
    :class:`UsageError`; the parsed value (a numpy integer as an ``int``)."""
    import numbers

    if value is None:
        return None
    want = {int: numbers.Integral, float: numbers.Real, str: str}[kind]
    if isinstance(value, bool) or not isinstance(value, want):
        raise UsageError(f"{name} must be {({int: 'a whole number', float: 'a number', str: 'a string'})[kind]}, got {value!r}")
    try:
        return parse(value if kind is str else str(int(value)) if kind is int else str(float(value)))
    except argparse.ArgumentTypeError as exc:
        raise UsageError(f"{name}: {exc}") from None


def _flag(name: str, value: Any) -> bool:
    """``value`` as a switch of the command line takes it: ``True`` or ``False`` (numpy's included), else
    :class:`UsageError` (a string such as ``"no"`` would otherwise count as true)."""
    import sys

    np = sys.modules.get("numpy")   # a numpy bool needs numpy loaded already: a check does not load it
    if not (isinstance(value, bool) or np is not None and isinstance(value, np.bool_)):
        raise UsageError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def _names(name: str, value: Any) -> tuple[str, ...]:
    """A sequence of names (strings; not one string, whose characters would be read as names), else
    :class:`UsageError`."""
    if isinstance(value, str | bytes) or not isinstance(value, Iterable):
        raise UsageError(f"{name} must be a sequence of names, got {value!r}")
    names = tuple(value)
    if not all(isinstance(n, str) for n in names):
        raise UsageError(f"{name} must be a sequence of names (strings), got {value!r}")
    return names


def _episodes(episodes: Any) -> Any:
    """A count of episodes, or a sequence of episode indices (0 to 2^63 - 1), as ``--episodes`` and ``--first``
    take them; ``None`` stays ``None``."""
    from encapverify.commands import _args

    if isinstance(episodes, str | bytes):
        raise UsageError(f"episodes must be a count or a sequence of episode indices, got {episodes!r}")
    if isinstance(episodes, Sequence):
        return [_option("an episode index", k, _args.seed, int) for k in episodes]
    return _option("episodes", episodes, _args.count, int)


def _kernel(kernel: str | None) -> str | None:
    """The simulator path ``kernel`` names (``None`` for ``auto``), as ``--kernel`` takes it."""
    if kernel not in (None, "auto", "numba", "numpy"):
        raise UsageError(f"kernel must be numba, numpy or auto, got {kernel!r}")
    return None if kernel == "auto" else kernel


def load(path: str | os.PathLike[str]) -> Params:
    """The parameters of a TOML file, validated (docs/interface.md section 1).

    >>> import encapverify as ev
    >>> prm = ev.load("examples/reference.toml")
    >>> prm.robot.d_max, prm.robot.p
    (Fraction(7, 100), 8)
    """
    from encapverify import params

    return params.load(_path("path", path))


def loads(text: str, path: str = "<string>") -> Params:
    """The parameters of TOML text; ``path`` names it in messages."""
    from encapverify import params

    if not isinstance(text, str) or not isinstance(path, str):
        raise UsageError(f"loads takes the TOML text and its name as str, got {type(text).__name__} and {type(path).__name__}")
    return params.loads(text, path)


def _params(source: Any) -> Params:
    from encapverify.params import Params

    if isinstance(source, Params):
        return source
    if isinstance(source, str | os.PathLike):
        from encapverify import params

        return params.load(_path("source", source))
    raise UsageError(f"expected a parameter file's path or Params, got {type(source).__name__}")


def _path(name: str, value: Any) -> str:
    """``value`` as a path string, or :class:`UsageError` naming ``name``."""
    if not isinstance(value, str | os.PathLike) or not isinstance(os.fspath(value), str):
        raise UsageError(f"{name} must be a str or a path, got {value!r}")
    return os.fspath(value)


def _controlled(params: Params, controller: str | None) -> Params:
    if controller is None:
        return params
    from encapverify.params import PRESETS, with_controller_preset

    if controller not in PRESETS:
        raise UsageError(f"controller must be one of {', '.join(PRESETS)}, got {controller!r}")
    return with_controller_preset(params, controller)


def covered_by_theorem(params: Params) -> bool:
    """Whether the corrected theory's theorems cover runs of ``params``: every decision option at
    the corrected preset's value and noise-free readings (docs/theory.md;
    :func:`encapverify.params.theorem_gap`)."""
    from encapverify.params import theorem_gap

    return not theorem_gap(params)


def check(source: Any, *, theory: str = "paper", timeout: float = 10.0, audit: bool = False,
          conclusions: Iterable[str] | None = None) -> FileResult:
    """Decide every premise of ``source`` exactly: ``encapverify check`` for one file.

    ``theory`` selects which theory's verdict is ``.verdict`` (both are in ``.verdicts``);
    ``timeout`` sets the solvers' work bounds as ``check --timeout`` does; ``audit`` counts the audit's corrected
    premises towards the paper's verdict; ``conclusions`` (with ``theory="corrected"``, as
    ``check --conclusions``) lets the corrected verdict cover only those theorems, e.g.
    ``["safety"]`` (:func:`encapverify.checker.scoped`).

    >>> import encapverify as ev
    >>> r = ev.check("examples/broken/deadlock-d-max.toml")
    >>> print(r.verdict, [c.id for c in r.checks if str(c.verdict) == "violated"])
    violated ['deadlock.beta_r_lower', 'deadlock.d_max']
    """
    from encapverify.checker import check_params
    from encapverify.theory import THEORIES

    if theory not in THEORIES:
        raise UsageError(f"theory must be one of {', '.join(THEORIES)}, got {theory!r}")
    from encapverify.commands import _args

    timeout, audit = _option("timeout", timeout, _args.seconds, float), _flag("audit", audit)
    if conclusions is not None:
        from encapverify.theory import resolve

        if theory != "corrected":
            raise UsageError("conclusions scopes the corrected theory's verdict; give theory='corrected' with it")
        conclusions = _names("conclusions", conclusions)
        try:
            resolve(conclusions)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
    res = check_params(_params(source), timeout=timeout, audit=audit, theory=theory)
    if conclusions is not None:
        from encapverify.checker import scoped

        res = scoped(res, conclusions)
    return res


@dataclass(frozen=True)
class Bounds(Sequence["Quantity"]):
    """The derived quantities of one parameter set, in closed form and decimal (``encapverify bounds``)."""

    path: str
    quantities: tuple[Quantity, ...]

    def __getitem__(self, i: Any) -> Any:
        return self.quantities[i]

    def __len__(self) -> int:
        return len(self.quantities)

    def by_key(self, key: str) -> Quantity:
        """The quantity with this key (e.g. ``d_max_bound``)."""
        for q in self.quantities:
            if q.key == key:
                return q
        raise KeyError(f"{key!r}; the keys are {', '.join(q.key for q in self.quantities)}")

    def to_json(self) -> dict[str, Any]:
        return {"path": self.path, "quantities": [q.to_json() for q in self.quantities]}

    def _repr_html_(self) -> str:
        from encapverify.display import quantities_html

        return quantities_html(self.path, self.quantities)


def bounds(source: Any, *, timeout: float = 10.0) -> Bounds:
    """Every derived quantity of ``source`` (Eqs. 6-18) in closed form and decimal.

    >>> import encapverify as ev
    >>> b = ev.bounds("examples/reference.toml")
    >>> q = b.by_key("d_max_bound")
    >>> q.decimal
    0.45115695645642456
    """
    from encapverify.commands import _args
    from encapverify.quantities import quantities

    timeout = _option("timeout", timeout, _args.seconds, float)
    prm = _params(source)
    return Bounds(prm.path, tuple(quantities(prm, timeout=timeout)))


@dataclass(frozen=True)
class Simulation:
    """A simulation run of Algorithm 1 (``encapverify simulate``).

    ``episodes`` holds each episode's result, ``summary`` the run's figures (as in the JSON
    output), ``trace`` the arrays of the ``--trace`` file (``positions`` of shape
    ``(episodes, steps + 1, robots, 2)``, ``headings``, ``target_centers``, ``encapsulated_at``,
    ``end_step``, ``episode_index``, ``seed``) when asked for, and ``covered`` whether the
    corrected theory's theorem covers the controller that ran."""

    result: SimResult = field(repr=False)
    covered: bool

    @property
    def episodes(self) -> tuple[EpisodeResult, ...]:
        return self.result.episodes

    @property
    def summary(self) -> dict[str, Any]:
        return self.result.summary()

    @property
    def trace(self) -> dict[str, np.ndarray] | None:
        return None if self.result.trace is None else self.result.trace.arrays()

    @property
    def success_rate(self) -> float:
        return float(self.summary["success_rate"])

    def to_json(self) -> dict[str, Any]:
        return self.result.to_json()

    def __iter__(self) -> Iterator[EpisodeResult]:
        return iter(self.result.episodes)

    def __repr__(self) -> str:
        s = self.summary
        return (f"Simulation({self.result.name!r}, episodes={s['episodes']}, steps={s['steps']}, "
                f"success_rate={s['success_rate']!r}, kernel={s['kernel']!r})")

    def _repr_html_(self) -> str:
        from encapverify.display import summary_html

        return summary_html(self.result.name, self.summary)


def simulate(source: Any, *, episodes: int | Sequence[int] | None = None, steps: int | None = None,
             seed: int | None = None, controller: str | None = None, kernel: str | None = None,
             trace: bool = False) -> Simulation:
    """Run Algorithm 1: ``episodes`` (a count, or episode indices; default ``simulation.episodes``)
    of ``steps`` steps each, seeded by ``seed``; ``controller`` ``"paper"`` or ``"corrected"``
    replaces the file's preset; ``kernel`` ``"numba"`` or ``"numpy"`` (identical results).

    >>> import encapverify as ev
    >>> sim = ev.simulate("examples/reference.toml", episodes=2, steps=50, seed=1, kernel="numpy", trace=True)
    >>> sim.summary["episodes"], sim.trace["positions"].shape
    (2, (2, 51, 10, 2))
    """
    from encapverify.commands import _args
    from encapverify.sim import engine

    kernel = _kernel(kernel)
    episodes, steps, seed = _episodes(episodes), _option("steps", steps, _args.count, int), _option("seed", seed, _args.seed, int)
    trace = _flag("trace", trace)
    prm = _controlled(_params(source), controller)
    res = engine.simulate(prm, episodes, steps, seed, trace=trace, kernel=kernel)
    return Simulation(res, covered_by_theorem(prm))


@dataclass(frozen=True)
class Falsification:
    """A falsification campaign (``encapverify falsify``): ``falsified`` when a counterexample to
    Lemma V.2 or V.3 was found; ``counterexamples`` maps each one's name to its TOML text (a file
    that ``encapverify replay`` reruns)."""

    campaign: Campaign = field(repr=False)
    covered: bool

    @property
    def falsified(self) -> bool:
        return self.campaign.falsified

    @property
    def counterexamples(self) -> dict[str, str]:
        return {s.counterexample.name: s.counterexample.text for s in self.campaign.shards if s.counterexample is not None}

    def to_json(self) -> dict[str, Any]:
        return self.campaign.to_json()

    def __repr__(self) -> str:
        return f"Falsification({self.campaign.path!r}, falsified={self.falsified!r}, lemmas={list(self.campaign.lemmas)!r})"

    def _repr_html_(self) -> str:
        from encapverify.display import campaign_html

        return campaign_html(self.to_json())


def falsify(source: Any, *, lemma: str = "all", examples: int | None = 20, budget: float | None = None,
            seed: int | None = None, shards: int = 4, episodes: int = 2, steps: int | None = None,
            explore: bool = False, fixed: bool = False, schedules: bool = False,
            kinds: Sequence[str] = SAFETY_KINDS, controller: str | None = None,
            kernel: str | None = None, workers: int | None = None, scheduler: str | None = None,
            conclusions: Sequence[str] | None = None) -> Falsification:
    """Search the simulator for runs that break Lemmas V.2, V.3 and V.5 (``encapverify falsify``);
    the same arguments as the command's options (``conclusions``: ``--conclusions``). Nothing is
    written: save ``.counterexamples`` where you like."""
    from encapverify.commands import _args
    from encapverify.falsifier import campaign

    _kernel(kernel)
    examples, budget, seed = (_option("examples", examples, _args.count, int), _option("budget", budget, _args.seconds, float),
                              _option("seed", seed, _args.seed, int))
    shards, episodes, steps = (_option("shards", shards, _args.count, int), _option("episodes", episodes, _args.count, int),
                               _option("steps", steps, _args.count, int))
    workers, scheduler = _option("workers", workers, _args.workers, int), _option("scheduler", scheduler, _args.scheduler, str)
    explore, fixed, schedules = _flag("explore", explore), _flag("fixed", fixed), _flag("schedules", schedules)
    names = _names("kinds", kinds)
    if any("," in k for k in names):
        raise UsageError(f"kinds must be a sequence of names, got {kinds!r}")
    try:
        kinds = _args.safety_kinds(",".join(names))
    except argparse.ArgumentTypeError as exc:
        raise UsageError(f"kinds: {exc}") from None
    base = _controlled(_params(source), controller)
    config = falsify_config(base, lemma=lemma, examples=examples, budget=budget, seed=seed, shards=shards,
                            episodes=episodes, steps=steps, explore=explore, fixed=fixed, schedules=schedules,
                            kinds=kinds, kernel=kernel, conclusions=conclusions)
    return Falsification(campaign(base, config, workers=workers, scheduler=scheduler), covered_by_theorem(base))


def falsify_config(base: Params, *, lemma: str = "all", examples: int | None = 20, budget: float | None = None,
                   seed: int | None = None, shards: int = 4, episodes: int = 2, steps: int | None = None,
                   explore: bool = False, fixed: bool = False, schedules: bool = False,
                   kinds: Sequence[str] = SAFETY_KINDS, kernel: str | None = None,
                   conclusions: Sequence[str] | None = None) -> Any:
    """The campaign settings (:class:`encapverify.falsifier.Config`) that :func:`falsify` and
    ``encapverify falsify`` run for ``base``, refused (:class:`UsageError`) when they contradict
    each other or when the largest case the search can draw exceeds the simulator's memory limit.
    A step budget below a deadlock's ``DEADLOCK_HOLD`` steps refuses ``lemma = "deadlock"`` and
    leaves deadlock out of ``"all"``, unless ``conclusions`` is given: a narrowed campaign counts only
    the named theorems' violations, which need no stall. ``conclusions`` (names of :func:`encapverify.theory.resolve`,
    for the corrected preset only) narrows each lemma's campaign to the theorems its monitor checks
    step by step that it names (:func:`encapverify.theory.attacks`): cases need meet only their
    premises, only they are checked, and only their violations count; every lemma of the campaign
    must check one of them."""
    from encapverify.falsifier import Config, SearchSpace
    from encapverify.falsifier.monitors import DEADLOCK_HOLD, deadlock_too_short
    from encapverify.falsifier.strategies import violated_premises
    from encapverify.sim.engine import check_size
    from encapverify.sim.setup import build

    if explore and fixed:
        raise UsageError("explore and fixed contradict each other; give one of them")
    if lemma != "all" and lemma not in LEMMAS:
        raise UsageError(f"lemma must be one of {', '.join(LEMMAS)} or all, got {lemma!r}")
    origin = "steps" if steps else f"{base.path}: simulation.steps"
    steps = steps or base.simulation.steps
    lemmas: tuple[str, ...] = LEMMAS if lemma == "all" else (lemma,)
    corrected = base.controller.preset == "corrected"  # a corrected campaign stays inside the corrected premises too
    named, lemmas = _attacked_names(conclusions, lemmas, corrected, lemma == "all")
    if steps < DEADLOCK_HOLD and not named:   # no run that short can show a deadlock: refused, or left out of "all"
        if lemma == "deadlock":
            raise UsageError(f"{origin} = {steps}: {deadlock_too_short(steps)}; give steps of at least {DEADLOCK_HOLD}")
        lemmas = tuple(x for x in lemmas if x != "deadlock")
    check_size(base.swarm.count, episodes, steps, trace=True)   # the largest case the search can draw
    build(base)   # a file the simulator refuses (an ill-formed polygon) is refused here, not left to every case
    space = SearchSpace(explore=explore, schedules=schedules, steps=steps,
                        allowed=violated_premises(base, corrected=corrected), perturb=not fixed, corrected=corrected,
                        named=named)
    return Config(lemmas=lemmas, examples=examples, budget=budget,
                  seed=base.simulation.seed if seed is None else seed, shards=shards, episodes=episodes, space=space,
                  kernel=None if kernel == "auto" else kernel, kinds=tuple(kinds))


def _attacked_names(conclusions: Sequence[str] | None, lemmas: tuple[str, ...], corrected: bool,
                    every: bool) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """``conclusions`` of :func:`falsify_config` checked, and the campaign's lemmas: names of
    theorems a monitor checks step by step (:func:`encapverify.theory.attacks`), for a corrected
    campaign; of ``lemmas`` (``every``: all of them, ``--lemma all``) those checking one of them, a
    lemma asked for by name that checks none being refused. ``()`` and ``lemmas`` for none given."""
    from encapverify.theory import STEP_CHECKED, attacks, narrowed

    if conclusions is None:
        return (), lemmas
    names = tuple(dict.fromkeys(_names("conclusions", conclusions)))
    if not names:
        raise UsageError("conclusions is empty; name at least one theorem, or leave it out to attack every conclusion")
    if not corrected:
        raise UsageError("conclusions narrows what a campaign of the corrected preset attacks; give the corrected "
                         "preset (--controller corrected, or controller='corrected') with it")
    try:
        chosen = narrowed(names)
        kept = tuple(lemma for lemma in lemmas if any(c in chosen for c in STEP_CHECKED.get(lemma, ())))
        if not every and kept != lemmas:
            attacks(lemmas[0], names)   # the lemma asked for by name checks none of them: its refusal
    except ValueError as exc:
        raise UsageError(f"conclusions: {exc}") from None
    if not kept:
        raise UsageError(f"conclusions: {', '.join(names)} names no theorem that the lemmas {', '.join(lemmas)} "
                         "check step by step")
    return names, kept


def report(source: str | os.PathLike[str], out: str | os.PathLike[str], *, simulate: int | None = None,
           falsify: float | None = None, timeout: float = 10.0, controller: str | None = None) -> list[Path]:
    """Write the proof report of the parameter file ``source`` to ``out`` (``.md``, figures in
    ``OUT_files/`` beside it, or ``.pdf``); ``simulate`` adds that many episodes, ``falsify`` a
    campaign of that many seconds. Returns the files written."""
    from encapverify.commands import _args
    from encapverify.reporting import Options, write

    simulate, falsify = _option("simulate", simulate, _args.count_of("episode", "episodes"), int), _option("falsify", falsify, _args.seconds, float)
    timeout = _option("timeout", timeout, _args.seconds, float)
    src, dest = _path("source", source), _path("out", out)
    opts = Options(simulate=simulate, falsify=falsify, timeout=timeout,
                              command=f"encapverify.reporting({src!r}, {dest!r})")
    return write(src, Path(dest), opts, prepare=lambda prm: _controlled(prm, controller))
