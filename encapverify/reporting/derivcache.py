"""The derivations of Eqs. 5-18 as report data, cached so a report needs no CAS run.

:func:`encapverify.derivations.derive_all` takes several seconds (sympy and z3 verify every
step); a report must render in under three. The cache ``_derivations.json`` beside this module
holds what a report shows of each derivation (steps, their LaTeX, how each was verified,
results, notes), with solver timings removed so that the file, and every report, is the same
on every run. ``python -m encapverify.reporting --write-derivations`` rewrites it and
``--check-fresh`` (run by CI) fails when it differs in meaning from a fresh derivation (the
typeset step text may differ with the sympy release; :func:`differences` ignores it). Eqs. 5-18,
Lemmas V.2, V.3, V.5.
"""

from __future__ import annotations

import functools
import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from encapverify.errors import EncapverifyError

CACHE_PATH = Path(__file__).with_name("_derivations.json")

_TIMING = re.compile(r" \((\d+\.\d+ s)(?:; ([^)]*))?\)")


@dataclass(frozen=True)
class StepEntry:
    """One verified step of a derivation, as a report shows it."""

    text: str
    latex: str
    method: str
    verified: bool
    detail: str


@dataclass(frozen=True)
class DerivationEntry:
    """One derivation of the paper's equations, as a report shows it. Eqs. 5-18."""

    id: str
    equation: str
    title: str
    paper: str
    premises: tuple[str, ...]
    steps: tuple[StepEntry, ...]
    results: tuple[tuple[str, str], ...]
    notes: tuple[str, ...]

    @property
    def verified(self) -> bool:
        return all(s.verified for s in self.steps)

    def result(self, name: str) -> str:
        """The LaTeX of result ``name``."""
        return dict(self.results)[name]


def _normalise_detail(detail: str) -> str:
    """A step's verification detail without the solver's wall-clock time."""
    return _TIMING.sub(lambda m: f" ({m.group(2)})" if m.group(2) else "", detail)


def fresh_records() -> dict[str, Any]:
    """The cache content computed now from :func:`encapverify.derivations.derive_all` (slow)."""
    from encapverify import derivations

    data = derivations.to_json(derivations.derive_all())
    out = []
    for d in data["derivations"]:
        out.append({
            "id": d["id"], "equation": d["equation"], "title": d["title"], "paper": d["paper"],
            "premises": list(d["premises"]),
            "steps": [{"text": s["text"], "latex": s["latex"], "method": s["method"],
                       "verified": bool(s["verified"]), "detail": _normalise_detail(s["detail"])}
                      for s in d["steps"]],
            "results": [[name, r["latex"]] for name, r in d["result"].items()],
            "notes": list(d["notes"]),
        })
    return {"source": "encapverify.derivations.derive_all", "derivations": out}


def _meaning(records: dict[str, Any]) -> dict[str, Any]:
    """The cache without its typesetting (step text and LaTeX as sympy prints them, which a sympy
    release may change): ids, equations, premises, how each step was verified, result names, notes."""
    return {d["id"]: {"equation": d["equation"], "title": d["title"], "paper": d["paper"],
                      "premises": list(d["premises"]),
                      "steps": [[s["method"], bool(s["verified"]), s["detail"]] for s in d["steps"]],
                      "results": [name for name, _ in d["results"]], "notes": list(d["notes"])}
            for d in records["derivations"]}


def differences(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    """How two caches differ in meaning, one line per value (empty when only typesetting differs)."""
    from encapverify.reporting import meaning

    return meaning.differences(_meaning(old), _meaning(new))


def render(records: dict[str, Any]) -> str:
    """The cache file's text for ``records`` (stable: sorted keys, fixed indentation)."""
    return json.dumps(records, indent=1, sort_keys=True, ensure_ascii=False) + "\n"


@functools.lru_cache(maxsize=1)
def load() -> tuple[DerivationEntry, ...]:
    """The cached derivations in paper order."""
    try:
        data = json.loads(CACHE_PATH.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise EncapverifyError(f"the derivation cache {CACHE_PATH} is missing or unreadable ({exc}); "
                               "rebuild it with: python -m encapverify.reporting --write-derivations") from None
    return tuple(
        DerivationEntry(
            d["id"], d["equation"], d["title"], d["paper"], tuple(d["premises"]),
            tuple(StepEntry(s["text"], s["latex"], s["method"], s["verified"], s["detail"]) for s in d["steps"]),
            tuple((name, latex) for name, latex in d["results"]), tuple(d["notes"]),
        )
        for d in data["derivations"]
    )


def by_id() -> dict[str, DerivationEntry]:
    """The cached derivations keyed by id (``eq5``, ``eq6``, ..., ``v2_influence``)."""
    return {d.id: d for d in load()}
