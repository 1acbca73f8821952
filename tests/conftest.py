import os
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", deadline=None, max_examples=50)
settings.register_profile("thorough", deadline=None, max_examples=5000, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def edited(example: str, edits: list[tuple[str, str]]) -> str:
    """``examples/<example>`` with each ``(old, new)`` of ``edits`` replaced, every ``old`` present."""
    text = (EXAMPLES / example).read_text()
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new)
    return text


RECTANGLE = 'shape = "rectangle"                # corner at (0, 0)\nwidth = 20.0\nheight = 20.0'
"""The room of ``examples/reference.toml`` (and the files derived from it), as the file writes it."""


def reciprocal_excess(sx: Any, sy: Any, ox: Any, oy: Any, rs: float) -> Any:
    """``s . x - (|x|^2 - r_r^safe^2) / 4`` for a step ``s`` and another robot ``x`` (both relative to
    the mover's centre, arrays broadcast): the reciprocal certificate asks it to be at most 0 for
    every point of ``F``, so for every real robot (docs/theory.md T1). Written out here, apart from the
    simulator's ``dist(c + 2 s, F)``, so that tests check the rule independently."""
    return sx * ox + sy * oy - (ox * ox + oy * oy - rs * rs) / 4.0


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--update-golden", action="store_true", help="rewrite golden files instead of comparing")


@pytest.fixture
def update_golden(request: pytest.FixtureRequest) -> bool:
    return bool(request.config.getoption("--update-golden"))


@pytest.fixture
def reference_text() -> str:
    return (EXAMPLES / "reference.toml").read_text()
