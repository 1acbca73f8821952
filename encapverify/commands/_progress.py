"""Progress bars for long commands, on stderr and only when stderr is a terminal.

``bar(err, label, total)`` yields a :class:`Bar`; ``Bar.advance(n, note)`` moves it and shows
``note`` (e.g. the best margin so far) beside it. When ``err`` is not a terminal, or
``ENCAPVERIFY_PROGRESS=0``, the bar draws nothing, so logs and pipes stay clean.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from typing import Any, TextIO


class Bar:
    """A progress bar, or nothing (``progress`` None)."""

    def __init__(self, progress: Any = None, task: Any = None):
        self._progress = progress
        self._task = task
        self.done = 0

    @property
    def shown(self) -> bool:
        return self._progress is not None

    def advance(self, n: int = 1, note: str | None = None) -> None:
        self.done += n
        if self._progress is not None:
            fields = {} if note is None else {"note": note}
            self._progress.update(self._task, advance=n, **fields)

    def total(self, total: int | None) -> None:
        """Change the total (e.g. once a budget-bound search knows its size)."""
        if self._progress is not None:
            self._progress.update(self._task, total=total)


def enabled(err: TextIO) -> bool:
    """Whether bars are drawn on ``err``: a terminal, and ``ENCAPVERIFY_PROGRESS`` not ``0``."""
    if os.environ.get("ENCAPVERIFY_PROGRESS", "") == "0":
        return False
    isatty = getattr(err, "isatty", None)
    return bool(isatty and isatty())


@contextlib.contextmanager
def bar(err: TextIO, label: str, total: int | None, unit: str = "") -> Iterator[Bar]:
    """A transient progress bar on ``err`` with ``label``, counting to ``total`` (None: unknown)."""
    if not enabled(err):
        yield Bar()
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    columns: list[Any] = [TextColumn(label), BarColumn(), MofNCompleteColumn()]
    if unit:
        columns.append(TextColumn(unit))
    columns += [TimeElapsedColumn(), TimeRemainingColumn(), TextColumn("{task.fields[note]}")]
    with Progress(*columns, console=Console(file=err), transient=True, redirect_stdout=False,
                  redirect_stderr=False) as progress:
        task = progress.add_task(label, total=total, note="")
        yield Bar(progress, task)
