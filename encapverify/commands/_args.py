"""Argument types shared by the subcommands: each says what would be valid."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable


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
