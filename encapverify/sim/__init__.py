"""The reference simulator of Algorithm 1 (Sinhmar, Kress-Gazit), vectorised and compiled.

``simulate(params, episodes, steps, seed)`` returns a :class:`SimResult`; see
docs/algorithm.md for every choice the paper leaves open. docs/interface.md section 4.
"""

from encapverify.sim.engine import combine, episode_streams, simulate
from encapverify.sim.result import EpisodeResult, SimResult, Trace, Violation

__all__ = ["EpisodeResult", "SimResult", "Trace", "Violation", "combine", "episode_streams", "simulate"]
