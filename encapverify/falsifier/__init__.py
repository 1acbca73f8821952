"""Falsification: Hypothesis searches the simulator for runs that break Lemmas V.2, V.3 and V.5.

:mod:`~encapverify.falsifier.strategies` draws cases inside the region ``check`` accepts,
:mod:`~encapverify.falsifier.monitors` recomputes each lemma's conclusion from the trajectory,
:mod:`~encapverify.falsifier.search` runs the campaign (shrinking, targeting, Dask) and
:mod:`~encapverify.falsifier.counterexample` writes and replays counterexample files.
docs/interface.md section 5.
"""

from encapverify.falsifier.counterexample import Counterexample, ReplayResult, replay
from encapverify.falsifier.monitors import LEMMAS, EpisodeCheck, Finding
from encapverify.falsifier.search import Campaign, Config, LemmaSummary, ShardResult, campaign
from encapverify.falsifier.strategies import Case, SearchSpace

__all__ = ["LEMMAS", "Campaign", "Case", "Config", "Counterexample", "EpisodeCheck", "Finding", "LemmaSummary",
           "ReplayResult", "SearchSpace", "ShardResult", "campaign", "replay"]
