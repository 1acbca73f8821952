"""Evidence beside a verdict: a few quick simulated episodes and what they show.

A verdict says whether the premises of the lemmas hold; it says nothing of how often the
controller actually encapsulates within a finite horizon. :func:`gather` runs a few episodes
of a parameter file and reports the success rate with its 95 % Wilson interval and the median
time to encapsulate, for ``check --evidence``. It never changes a verdict.

"Far below the promise" (:meth:`Evidence.shortfall`): when the premises hold, Lemma V.5
promises that every target is eventually encapsulated, so a success rate whose 95 % interval
lies entirely below :data:`PROMISE` within the horizon simulated is reported in one line. The
lemma speaks of eventual encapsulation, so the line names the horizon; it is not a
counterexample.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass
from typing import Any

from encapverify.params import Params
from encapverify.stats import rate_text, wilson

PROMISE = 0.9
"""The success rate below which (the whole 95 % interval) evidence is called far below the
premises' promise of eventual encapsulation."""


@dataclass(frozen=True)
class Evidence:
    """Quick episodes of one file: how many encapsulated every target within ``steps``."""

    episodes: int
    steps: int
    seed: int
    successes: int
    median_time: float | None
    controller: str
    covered: bool
    """Whether the corrected theory's theorem covers the controller that ran."""

    @property
    def interval(self) -> tuple[float, float]:
        return wilson(self.successes, self.episodes)

    def to_json(self) -> dict[str, Any]:
        lo, hi = self.interval
        return {"episodes": self.episodes, "steps": self.steps, "seed": self.seed, "successes": self.successes,
                "success_rate": self.successes / self.episodes, "ci95": [lo, hi], "median_time": self.median_time,
                "controller": self.controller}

    def rate(self) -> str:
        """The success rate with its interval and the median time, in words."""
        med = "-" if self.median_time is None else f"{self.median_time:g} steps"
        return f"{rate_text(self.successes, self.episodes)} encapsulated every target; median time {med}"

    def text(self) -> str:
        return f"evidence: {self.episodes} episodes x {self.steps} steps (controller {self.controller}): {self.rate()}"

    def shortfall(self, premises_hold: bool) -> str | None:
        """One line when the premises hold and the rate is far below their promise, else None."""
        lo, hi = self.interval
        if not premises_hold or hi >= PROMISE:
            return None
        return (f"far below the promise: the premises hold, so every target should eventually be encapsulated, but "
                f"only {self.successes} of {self.episodes} episodes did within {self.steps} steps "
                f"(95 % interval {100 * lo:.1f}-{100 * hi:.1f} %, all below {100 * PROMISE:.0f} %)")


@dataclass(frozen=True)
class NoEvidence:
    """No episode could be simulated: the simulator refused the file (an arena it cannot run, a
    swarm it cannot place), which the verdict has already judged. Never changes a verdict."""

    reason: str

    def to_json(self) -> dict[str, Any]:
        return {"refused": self.reason}

    def text(self) -> str:
        return f"evidence: none, the simulator refused the file: {self.reason}"

    def shortfall(self, premises_hold: bool) -> str | None:
        return None


def gather(params: Params, episodes: int, *, steps: int | None = None, seed: int | None = None,
           kernel: str | None = None) -> Evidence:
    """Simulate ``episodes`` episodes of ``params`` (its own steps and seed unless given)."""
    from encapverify.api import covered_by_theorem
    from encapverify.sim import engine

    res = engine.simulate(params, episodes, steps, seed, kernel=kernel)
    times = [e.time for e in res.episodes if e.time is not None]
    return Evidence(len(res.episodes), res.steps, res.seed, sum(e.success for e in res.episodes),
                    statistics.median(times) if times else None, params.controller.preset, covered_by_theorem(params))
