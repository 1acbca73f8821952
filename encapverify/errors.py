"""The one exception root of encapverify and its user-facing subclasses."""

from __future__ import annotations

import re

CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")
"""A control character: C0 (NUL to US), DEL and C1 (U+0080 to U+009F). No name a file or a directory of
outputs is given may contain one, and messages escape them."""


class EncapverifyError(Exception):
    """Root of every error encapverify raises on purpose."""


class ParamError(EncapverifyError, ValueError):
    """A parameter file is unreadable or invalid.

    ``str()`` gives the one-paragraph message shown to users: file, key, line, value and
    what would be valid.
    """

    def __init__(self, path: str, key: str | None, message: str, line: int | None = None):
        self.path = path
        self.key = key
        self.line = line
        self.detail = message
        where = path
        if line is not None:
            where += f":{line}"
        text = f"{where}: " + (f"{key}: " if key else "") + message
        super().__init__(text)


class ExpressionError(EncapverifyError, ValueError):
    """A signal-law expression is not in the accepted grammar or too large."""

    def __init__(self, message: str, position: int | None = None):
        self.position = position
        super().__init__(message if position is None else f"{message} (at character {position + 1})")


class UsageError(EncapverifyError, ValueError):
    """A command-line argument is invalid."""
