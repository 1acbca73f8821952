"""Argument types shared by the subcommands: each says what would be valid."""

from __future__ import annotations

import argparse
import contextlib
import math
from collections.abc import Callable, Iterator
from typing import Any, TextIO

from encapverify.errors import UsageError

CONTROLLER_WARNING = ("controller options differ from the corrected preset: "
                      "the corrected theory's theorem does not cover this run")


def _whole(text: str, minimum: int, of: str = "", below: str | None = None) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number{of}, got {text!r}") from None
    if v < minimum:
        raise argparse.ArgumentTypeError(below.format(v) if below else f"must be {'at least 1' if minimum == 1 else '0 or more'}, got {v}")
    return v


def count(text: str) -> int:
    """A whole number >= 1."""
    return _whole(text, 1)


def seed(text: str) -> int:
    """A whole number >= 0."""
    return _whole(text, 0)


def count_of(singular: str, plural: str) -> Callable[[str], int]:
    """A whole number >= 1 of something, named in the messages (``count_of("episode", "episodes")``)."""

    def parse(text: str) -> int:
        return _whole(text, 1, f" of {plural}", f"expected at least 1 {singular}, got {{}}")

    parse.__name__ = plural
    return parse


def seconds(text: str) -> float:
    """A positive, finite number of seconds."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not v > 0 or not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be a positive finite number of seconds, got {text!r}")
    return v


def add_cluster(p: argparse.ArgumentParser, what: str) -> None:
    """``--workers N`` or ``--scheduler ADDRESS``: where ``what`` (e.g. "the shards") runs."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=count, metavar="N", help=f"run {what} on a local Dask cluster of N worker processes")
    g.add_argument("--scheduler", metavar="ADDRESS", help=f"run {what} on an existing Dask scheduler, e.g. tcp://host:8786")


@contextlib.contextmanager
def dask_client(args: argparse.Namespace) -> Iterator[Any]:
    """The Dask client that ``--scheduler`` or ``--workers`` ask for (None for neither), closed
    afterwards with the local cluster it started."""
    if not (args.workers or args.scheduler):
        yield None
        return
    from distributed import Client, LocalCluster

    if args.scheduler:
        try:
            client = Client(args.scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise UsageError(f"--scheduler {args.scheduler}: cannot connect ({exc})") from None
        with client:
            yield client
        return
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
        yield client


def add_controller(p: argparse.ArgumentParser) -> None:
    """``--controller paper|corrected``: the controller preset (docs/algorithm.md, "The corrected controller")."""
    from encapverify.params import PRESETS

    p.add_argument("--controller", choices=tuple(PRESETS), default=None,
                   help="controller preset: paper (Algorithm 1 with Eqs. 13-14) or corrected (certified robot-robot steps); "
                        "replaces the file's controller.preset, whose explicit [controller] keys still apply (default: the file's)")


def controller_params(params: Any, args: argparse.Namespace, err: TextIO) -> Any:
    """``params`` under ``--controller`` (when given), with a warning on ``err`` when the corrected
    preset is selected but explicit keys move an option away from it."""
    from encapverify.params import with_controller_preset

    name = getattr(args, "controller", None)
    if name is not None:
        params = with_controller_preset(params, name)
    if params.controller.preset == "corrected" and not params.controller.covered_by_preset:
        err.write(f"warning: {CONTROLLER_WARNING}\n")
    return params
