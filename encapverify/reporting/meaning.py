"""What a proof report says, without how it is typeset: the part of a report that is compared.

A rendered report carries incidental facts: the versions of Python and of the packages that
drew its figures, typeset its PDF or printed its formulas. Those change with every install and
say nothing about the design. :func:`meaning` keeps what a reader acts on (verdicts, margins,
messages, bounds, derived decimals, which parameters took their defaults, obligation statuses,
which figures and sections there are)
as plain JSON values, so ``reports/`` is compared by meaning on any machine, and
:func:`differences` says what changed, key by key. Lemmas V.2, V.3, V.5.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

from encapverify.reporting.model import CheckEntry, Report

FORMAT = 1
"""Version of the layout below; bump it when a key changes meaning."""


def _check(c: CheckEntry) -> dict[str, Any]:
    return {"id": c.id, "paper": c.paper, "lemma": c.lemma, "verdict": c.verdict, "margin": c.margin,
            "message": c.message, "repair": c.repair, "method": c.method, "chain": list(c.chain)}


def meaning(report: Report) -> dict[str, Any]:
    """The report's content as JSON values, free of versions, paths of this machine and typesetting."""
    return {
        "format": FORMAT,
        "title": report.title,
        "parameter_file": report.path,
        "verdict": report.verdict,
        "counts": dict(report.counts),
        "repairs": [[i, text] for i, text in report.repairs],
        "parameters": [[p.group, p.key, p.value, p.unit] for p in report.params],
        "parameter_defaults": [p.key for p in report.params if p.default],
        "quantities": [[q.key, q.decimal, q.note] for q in report.quantities],
        "quantities_note": report.quantities_note,
        "checks": [_check(c) for c in report.checks],
        "corrected_premises": [
            {**_check(a.check), "refuted": a.refuted.id if a.refuted else None,
             "corrected": a.corrected.id if a.corrected else None} for a in report.audit],
        "derivations": [{"id": d.id, "equation": d.equation, "verified": d.verified, "steps": len(d.steps),
                         "results": [name for name, _ in d.results]} for d in report.derivations],
        "obligations": [[o.id, o.status, o.kind] for o in report.obligations],
        "obligation_groups": [[lemma, [o.id for o in obs]] for lemma, obs in report.obligation_groups],
        "obligations_note": report.obligations_note,
        "figures": [[f.key, f.filename, f.title] for f in report.figures],
        "figures_note": report.figures_note,
        "simulation": None if report.simulation is None else {
            "episodes": report.simulation.episodes, "steps": report.simulation.steps,
            "success_rate": report.simulation.success_rate, "collisions": dict(report.simulation.collisions),
            "deadlock_steps": report.simulation.deadlock_steps},
        "simulation_note": report.simulation_note,
        "falsification": None if report.falsification is None else {
            "lemmas": [[lm, bool(f)] for lm, f, *_ in report.falsification.lemmas]},
        "falsification_note": report.falsification_note,
        "footer": [[k, v] for k, v in report.footer],
        "theories": dict(report.theories),
        "corrected_theory": [[cid, v, msg] for cid, v, msg in report.corrected],
    }


def dumps(m: dict[str, Any]) -> str:
    """The committed text of a meaning: sorted keys, one indentation, UTF-8 kept."""
    return json.dumps(m, indent=1, sort_keys=True, ensure_ascii=False) + "\n"


def _walk(old: Any, new: Any, path: str) -> Iterator[str]:
    if isinstance(old, dict) and isinstance(new, dict):
        for k in sorted(old.keys() | new.keys(), key=str):
            sub = f"{path}.{k}" if path else str(k)
            if k not in old:
                yield f"{sub}: added {json.dumps(new[k], ensure_ascii=False)[:200]}"
            elif k not in new:
                yield f"{sub}: removed (was {json.dumps(old[k], ensure_ascii=False)[:200]})"
            else:
                yield from _walk(old[k], new[k], sub)
        return
    if isinstance(old, list) and isinstance(new, list):
        if len(old) == len(new):
            for i, (a, b) in enumerate(zip(old, new, strict=True)):
                yield from _walk(a, b, f"{path}[{i}]")
            return
        # keyed rows (checks, obligations): report by the first element or the id
        def key(x: Any) -> Any:
            if isinstance(x, dict):
                return x.get("id", json.dumps(x, sort_keys=True))
            return x[0] if isinstance(x, list) and x else json.dumps(x)
        ko, kn = {key(x): x for x in old}, {key(x): x for x in new}
        if len(ko) == len(old) and len(kn) == len(new):
            for k in [key(x) for x in old] + [key(x) for x in new if key(x) not in ko]:
                sub = f"{path}[{k}]"
                if k not in kn:
                    yield f"{sub}: removed"
                elif k not in ko:
                    yield f"{sub}: added"
                else:
                    yield from _walk(ko[k], kn[k], sub)
            return
        yield f"{path}: {len(old)} entries -> {len(new)} entries"
        return
    if old != new:
        yield f"{path}: {json.dumps(old, ensure_ascii=False)[:200]} -> {json.dumps(new, ensure_ascii=False)[:200]}"


def differences(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    """What changed from ``old`` to ``new``, one line per changed value (empty when they mean the same)."""
    return list(_walk(old, new, ""))
