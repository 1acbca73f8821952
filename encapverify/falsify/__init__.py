"""Falsification: Hypothesis searches the simulator for runs that break Lemmas V.2, V.3 and V.5.

:mod:`~encapverify.falsify.strategies` draws cases inside the region ``check`` accepts,
:mod:`~encapverify.falsify.monitors` recomputes each lemma's conclusion from the trajectory,
:mod:`~encapverify.falsify.search` runs the campaign (shrinking, targeting, Dask) and
:mod:`~encapverify.falsify.counterexample` writes and replays counterexample files.
docs/interface.md section 5.
"""

from encapverify.falsify.counterexample import Counterexample, ReplayResult, replay
from encapverify.falsify.monitors import LEMMAS, EpisodeCheck, Finding
from encapverify.falsify.search import Campaign, Config, LemmaSummary, ShardResult, campaign
from encapverify.falsify.strategies import Case, SearchSpace

__all__ = ["LEMMAS", "Campaign", "Case", "Config", "Counterexample", "EpisodeCheck", "Finding", "LemmaSummary",
           "ReplayResult", "SearchSpace", "ShardResult", "campaign", "replay"]
