"""Verdicts, ordered so that the worst wins: holds < unknown < violated."""

from __future__ import annotations

import enum
from collections.abc import Iterable


class Verdict(enum.IntEnum):
    HOLDS = 0
    UNKNOWN = 1
    VIOLATED = 2

    def __str__(self) -> str:
        return self.name.lower()

    @classmethod
    def worst(cls, verdicts: Iterable[Verdict]) -> Verdict:
        return max(verdicts, default=cls.HOLDS)

    @property
    def exit_code(self) -> int:
        """Exit status of ``check`` for this overall verdict (docs/interface.md section 3)."""
        return {Verdict.HOLDS: 0, Verdict.VIOLATED: 1, Verdict.UNKNOWN: 3}[self]
