"""Argument types shared by the subcommands: each says what would be valid."""

from __future__ import annotations

import argparse
import contextlib
import math
import re
from collections.abc import Callable, Iterator
from typing import Any, TextIO

from encapverify import cluster

CONTROLLER_WARNING = ("controller options differ from the corrected preset: "
                      "the corrected theory's theorem does not cover this run")
NOISE_WARNING = ("noise.level is not 0: the corrected theory's theorems assume noise-free readings "
                 "and do not cover this run")


def _whole(text: str, minimum: int, of: str = "", below: str | None = None) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number{of}, got {text!r}") from None
    if v < minimum:
        raise argparse.ArgumentTypeError(below.format(v) if below else f"must be {'at least 1' if minimum == 1 else '0 or more'}, got {v}")
    return v


def comma_names(text: str) -> tuple[tuple[str, ...], bool]:
    """The comma-separated names of ``text``, stripped, and whether one was empty (a comma at
    either end or two in a row)."""
    parts = [w.strip() for w in text.split(",")]
    names = tuple(w for w in parts if w)
    return names, len(names) < len(parts)


def _names(text: str, valid: tuple[str, ...], check: Callable[[tuple[str, ...]], object]) -> tuple[str, ...]:
    """Comma-separated names of ``text``, none empty, each passing ``check`` (a ``ValueError`` names
    the bad one); ``valid`` is what the messages list."""
    names, empty = comma_names(text)
    if names and empty:
        raise argparse.ArgumentTypeError(f"an empty name in {text!r}: give names separated by single commas, "
                                          f"without a comma at either end (valid: {', '.join(valid)})")
    try:
        check(names)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return names


def add_conclusions(p: argparse.ArgumentParser, parse: Callable[[str], tuple[str, ...]], what: str) -> None:
    """``--conclusions NAMES``, parsed by ``parse`` (:func:`conclusion_names` or
    :func:`step_checked_names`), repeatable; ``what`` opens its help."""
    p.add_argument("--conclusions", type=parse, action="append", metavar="NAMES",
                   help=what + "; given more than once, the lists add up")


def conclusions_given(args: argparse.Namespace) -> tuple[str, ...] | None:
    """The names of every ``--conclusions`` given, in order, each once; ``None`` without the option."""
    groups = getattr(args, "conclusions", None)
    return tuple(dict.fromkeys(n for group in groups for n in group)) if groups else None


def conclusion_names(text: str) -> tuple[str, ...]:
    """``check --conclusions``: comma-separated conclusion ids (or ``safety``, ``proved``), each one known."""
    from encapverify import theory

    return _names(text, theory.valid_names(), theory.resolve)


def step_checked_names(text: str) -> tuple[str, ...]:
    """``falsify --conclusions``: comma-separated ids of theorems the monitors check step by step
    (``theory.STEP_CHECKED``)."""
    from encapverify import theory

    return _names(text, theory.step_checked_ids(), theory.step_checked)


def safety_kinds(text: str) -> tuple[str, ...]:
    """``falsify --kind``: comma-separated clearances of ``SAFETY_KINDS``, none empty, each once (a repeat
    adds nothing, as with ``--conclusions``)."""
    from encapverify.theory import SAFETY_KINDS

    def known(names: tuple[str, ...]) -> None:
        bad = [n for n in names if n not in SAFETY_KINDS]
        if bad or not names:
            raise ValueError(f"{', '.join(map(repr, bad)) or repr(text)}: choose one or more of {', '.join(SAFETY_KINDS)}")

    return tuple(dict.fromkeys(_names(text, SAFETY_KINDS, known)))


def count(text: str) -> int:
    """A whole number >= 1."""
    return _whole(text, 1)


def seed(text: str) -> int:
    """A whole number from 0 to 2^63 - 1, as ``simulation.seed``."""
    from encapverify.params import MAX_SEED

    v = _whole(text, 0)
    if v > MAX_SEED:
        raise argparse.ArgumentTypeError(f"must be at most 2^63 - 1 = {MAX_SEED}, as simulation.seed, got {v}")
    return v


def count_of(singular: str, plural: str) -> Callable[[str], int]:
    """A whole number >= 1 of something, named in the messages (``count_of("episode", "episodes")``)."""

    def parse(text: str) -> int:
        return _whole(text, 1, f" of {plural}", f"expected at least 1 {singular}, got {{}}")

    parse.__name__ = plural
    return parse


MAX_SECONDS = 10**6
"""The longest time limit an option accepts (about 11.6 days; the operating system's timers take
at most about 24.8 days)."""


def seconds(text: str) -> float:
    """A positive, finite number of seconds, at most :data:`MAX_SECONDS`."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not v > 0 or not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be a positive finite number of seconds, got {text!r}")
    if v > MAX_SECONDS:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_SECONDS} seconds, got {text!r}")
    return v


WORKERS_PER_CORE = 8
"""``--workers`` takes 1 to this many worker processes per core (one per core is the useful most;
each process costs its memory)."""
_SCHEDULER = re.compile(r"(?:(?:tcp|tls|ws|wss|ucx)://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9][A-Za-z0-9.\-_]*):([0-9]{1,5})")


def max_workers() -> int:
    """The largest ``--workers``: :data:`WORKERS_PER_CORE` per core this process may run on."""
    import os

    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return WORKERS_PER_CORE * max(1, cores)


def workers(text: str) -> int:
    """A number of local Dask worker processes: 1 to :func:`max_workers`."""
    v = _whole(text, 1, " of worker processes", "expected at least 1 worker process, got {}")
    most = max_workers()
    if v > most:
        raise argparse.ArgumentTypeError(f"{v} worker processes is more than {most}, the most allowed "
                                         f"({WORKERS_PER_CORE} per core, {most // WORKERS_PER_CORE} cores here)")
    return v


def scheduler(text: str) -> str:
    """A Dask scheduler address ``[PROTOCOL://]HOST:PORT`` (protocol tcp, tls, ws, wss or ucx)."""
    m = _SCHEDULER.fullmatch(text.strip())
    if m is None or not 1 <= int(m.group(1)) <= 65535:
        raise argparse.ArgumentTypeError(f"expected a Dask scheduler address PROTOCOL://HOST:PORT such as tcp://127.0.0.1:8786 "
                                         f"(PORT from 1 to 65535), got {text!r}")
    return text.strip()


def add_cluster(p: argparse.ArgumentParser, what: str) -> None:
    """``--workers N`` or ``--scheduler ADDRESS``: where ``what`` (e.g. "the shards") runs."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=workers, metavar="N",
                   help=f"run {what} on a local Dask cluster of N worker processes (1 to {WORKERS_PER_CORE} per core)")
    g.add_argument("--scheduler", type=scheduler, metavar="ADDRESS",
                   help=f"run {what} on an existing Dask scheduler, e.g. tcp://host:8786 "
                        f"(refused when it does not answer within {cluster.SCHEDULER_TIMEOUT} s)")


@contextlib.contextmanager
def dask_client(args: argparse.Namespace) -> Iterator[Any]:
    """The Dask client that ``--scheduler`` or ``--workers`` ask for (None for neither), closed
    afterwards with the local cluster it started."""
    if not (args.workers or args.scheduler):
        yield None
        return
    if args.scheduler:
        with cluster.connect(args.scheduler) as client:
            yield client
        return
    local, client = cluster.local(args.workers)
    with local, client:
        yield client


def add_controller(p: argparse.ArgumentParser) -> None:
    """``--controller paper|corrected``: the controller preset (docs/algorithm.md, "The corrected controller")."""
    from encapverify.params import PRESETS

    p.add_argument("--controller", choices=tuple(PRESETS), default=None,
                   help="controller preset: paper (Algorithm 1 with Eqs. 13-14) or corrected (certified robot-robot steps); "
                        "replaces the file's controller.preset, whose explicit [controller] keys still apply (default: the file's)")


def controller_params(params: Any, args: argparse.Namespace, err: TextIO) -> Any:
    """``params`` under ``--controller`` (when given), with a warning on ``err`` when the corrected
    preset is selected but its theorems do not cover the run (:func:`encapverify.params.theorem_gap`:
    explicit keys move an option away from it, or the readings are noisy)."""
    from encapverify.params import theorem_gap, with_controller_preset

    name = getattr(args, "controller", None)
    if name is not None:
        params = with_controller_preset(params, name)
    gap = theorem_gap(params) if params.controller.preset == "corrected" else ()
    if gap:
        options = any(g.startswith("controller.") for g in gap)
        err.write(f"warning: {CONTROLLER_WARNING if options else NOISE_WARNING}\n")
    return params


def save_gif(params: Any, trace: Any, episode: int, path: str) -> None:
    """Write the animation of episode row ``episode`` of ``trace`` to ``path`` (a GIF), atomically:
    an interrupted write leaves any earlier file at ``path`` as it was."""
    from matplotlib.animation import PillowWriter

    from encapverify.outputs import atomic_path
    from encapverify.sim.animate import animation

    anim = animation(params, trace, episode)
    with atomic_path(path) as tmp:
        anim.save(str(tmp), writer=PillowWriter(fps=12))


def tell_compiles(err: TextIO) -> None:
    """Say on ``err`` when the simulation kernel is about to compile (once per process)."""
    from encapverify.sim import engine

    def say(msg: str) -> None:
        err.write(msg + "\n")
        err.flush()

    engine.COMPILE_LISTENERS[:] = [say]
