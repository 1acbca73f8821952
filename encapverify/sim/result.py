"""Simulation results as frozen values: per episode, the whole run, and the trace. docs/interface.md section 4."""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field
from typing import Any

import numpy as np

KINDS = ("robot", "target", "boundary")


@dataclass(frozen=True)
class Violation:
    """The first step at which some clearance fell below its ``r_s^safe``. Lemma V.2."""

    step: int
    kind: str            # robot | target | boundary
    robot: int
    other: int | None    # the other robot, the target's index, or None for the boundary
    other_name: str | None
    margin: float        # clearance minus r_safe (negative)

    def robots(self) -> tuple[int, ...]:
        if self.kind == "robot" and self.other is not None:
            return tuple(sorted((self.robot, self.other)))
        return (self.robot,)

    def to_json(self) -> dict[str, Any]:
        return {"step": self.step, "kind": self.kind, "robots": list(self.robots()),
                "source": self.other_name, "margin": self.margin}


@dataclass(frozen=True)
class EpisodeResult:
    """One episode's monitors and metrics. docs/interface.md section 4."""

    index: int
    seed: int
    success: bool
    encapsulated_at: dict[str, int | None]
    path_length: float
    collisions: dict[str, int]
    min_clearance: dict[str, float]
    deadlock_steps: int
    steps_run: int
    first_violation: Violation | None
    branch_counts: dict[str, int]
    update_period: tuple[int, ...]
    start_offset: tuple[int, ...]
    margins: np.ndarray = field(repr=False, compare=False)
    """Per step (``steps_run + 1`` rows) the smallest clearance minus ``r_safe`` per kind."""

    @property
    def time(self) -> int | None:
        """Step at which the last target was encapsulated (``None`` unless success)."""
        if not self.success:
            return None
        return max(v for v in self.encapsulated_at.values() if v is not None)

    @property
    def collision_total(self) -> int:
        return sum(self.collisions.values())

    def to_json(self) -> dict[str, Any]:
        return {
            "index": self.index, "seed": self.seed, "success": self.success,
            "encapsulated_at": dict(self.encapsulated_at), "time": self.time,
            "path_length": self.path_length, "collisions": dict(self.collisions),
            "min_clearance": {k: _finite(v) for k, v in self.min_clearance.items()},
            "deadlock_steps": self.deadlock_steps, "steps_run": self.steps_run,
            "first_violation": self.first_violation.to_json() if self.first_violation else None,
            "branches": dict(self.branch_counts),
        }


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


@dataclass(frozen=True)
class Trace:
    """Positions and headings of every step, enough to recompute every monitor. docs/interface.md section 4."""

    positions: np.ndarray        # (episodes, steps + 1, n, 2)
    headings: np.ndarray         # (episodes, steps + 1, n), radians
    target_centers: np.ndarray   # (m, 2)
    encapsulated_at: np.ndarray  # (episodes, m), -1 when never
    end_step: np.ndarray         # (episodes,) last simulated step (frozen afterwards)
    episodes: np.ndarray         # (episodes,) episode indices
    seed: int

    def arrays(self) -> dict[str, np.ndarray]:
        return {"positions": self.positions, "headings": self.headings, "target_centers": self.target_centers,
                "encapsulated_at": self.encapsulated_at, "end_step": self.end_step,
                "episode_index": self.episodes, "seed": np.array(self.seed)}


@dataclass(frozen=True)
class SimResult:
    """A simulation run: its episodes, summary and optional trace. docs/interface.md section 4."""

    name: str
    path: str
    seed: int
    steps: int
    n: int
    targets: tuple[str, ...]
    episodes: tuple[EpisodeResult, ...]
    kernel: str
    seconds: float
    trace: Trace | None = field(default=None, repr=False, compare=False)
    compile_seconds: float = 0.0
    """Time spent compiling or loading the compiled kernel before the stepping (not in ``seconds``)."""

    def summary(self) -> dict[str, Any]:
        eps = self.episodes
        times = [e.time for e in eps if e.time is not None]
        coll = {k: sum(e.collisions[k] for e in eps) for k in KINDS}
        robot_steps = sum(e.steps_run for e in eps) * self.n
        return {
            "episodes": len(eps),
            "steps": self.steps,
            "robots": self.n,
            "success_rate": (sum(e.success for e in eps) / len(eps)) if eps else 0.0,
            "median_time": statistics.median(times) if times else None,
            "mean_time": statistics.fmean(times) if times else None,
            "median_path_length": statistics.median(e.path_length for e in eps) if eps else None,
            "mean_path_length": statistics.fmean(e.path_length for e in eps) if eps else None,
            "collisions": coll,
            "episodes_with_collisions": sum(e.collision_total > 0 for e in eps),
            "min_clearance": {k: _finite(min((e.min_clearance[k] for e in eps), default=float("inf"))) for k in KINDS},
            "deadlock_steps": sum(e.deadlock_steps for e in eps),
            "kernel": self.kernel,
            "seconds": self.seconds,
            "compile_seconds": self.compile_seconds,
            "robot_steps_per_second": robot_steps / self.seconds if self.seconds > 0 else None,
        }

    def to_json(self) -> dict[str, Any]:
        return {"episodes": [e.to_json() for e in self.episodes], "summary": self.summary()}
