"""Which reading of Algorithm 1 reproduces Section VI: the study behind the ``paper`` preset.

Algorithm 1 leaves choices open (docs/algorithm.md, "Options"). For each, the reading closest
to the paper's text (:data:`encapverify.params.LITERAL_READINGS`) is the baseline; the study
runs the Section VI experiments (``noise``, ``async``, ``sensors``, ``required``) on the baseline
and on every other reading of one option at a time (:data:`encapverify.params.STUDY_ALTERNATIVES`),
and records which of the paper's findings (:data:`encapverify.experiments.FINDINGS`) each
reproduces, as decided by the experiments' 95 % intervals. :func:`choose` then picks, option by
option, the reading that reproduces the most findings (then the most single comparisons), ties
going to the literal reading; the chosen combination is run once more to confirm it.

One option at a time: interactions between options are seen only in the confirmation run. Nothing
here prints or writes; the command renders :func:`csv_text` and :func:`render`.
"""

from __future__ import annotations

import csv
import io
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from encapverify import experiments
from encapverify.params import LITERAL_READINGS, STUDY_ALTERNATIVES, Controller, Params
from encapverify.params import option_text as _value

STUDY_EXPERIMENTS = ("required", "noise", "async", "sensors")
"""The Section VI experiments whose findings the study scores (``scale`` reports none)."""


@dataclass(frozen=True)
class Reading:
    """One simulated reading: the option changed from the literal baseline (``None`` for the
    baseline itself or the chosen combination) and the outcome of every finding."""

    label: str
    option: str | None
    value: Any
    controller: tuple[tuple[str, Any], ...]
    findings: dict[str, dict[str, Any]]
    seconds: float

    @property
    def reproduced(self) -> int:
        """Findings this reading reproduces (``agrees``)."""
        return sum(f["word"] == "agrees" for f in self.findings.values())

    @property
    def contradicted(self) -> int:
        """Findings this reading contradicts (``disagrees``: an interval decided against the paper)."""
        return sum(f["word"] == "disagrees" for f in self.findings.values())

    @property
    def comparisons(self) -> int:
        """Single comparisons decided for the paper, over every finding."""
        return sum(int(f["agree"]) for f in self.findings.values())

    @property
    def score(self) -> tuple[int, int, int]:
        """How well the reading reproduces the paper, best highest: findings reproduced, then
        findings contradicted (fewer is better), then single comparisons for the paper."""
        return (self.reproduced, -self.contradicted, self.comparisons)


@dataclass(frozen=True)
class Study:
    runs: int
    steps: int
    seed: int
    readings: tuple[Reading, ...]
    chosen: dict[str, Any]
    confirmation: Reading | None

    @property
    def simulated(self) -> tuple[Reading, ...]:
        """Every reading simulated: the one-option readings, then the confirmation run if any."""
        return (*self.readings, *((self.confirmation,) if self.confirmation else ()))


def literal() -> dict[str, Any]:
    """The literal reading of every studied option."""
    return {k: v for k, (v, _) in LITERAL_READINGS.items()}


def configurations(options: Sequence[str] | None = None) -> list[tuple[str, str | None, Any, dict[str, Any]]]:
    """(label, option, value, controller values) of the baseline and of each one-option change."""
    base = literal()
    out: list[tuple[str, str | None, Any, dict[str, Any]]] = [("literal", None, None, dict(base))]
    for key in options if options is not None else STUDY_ALTERNATIVES:
        if key not in STUDY_ALTERNATIVES:
            raise ValueError(f"unknown study option {key!r}; valid: {', '.join(STUDY_ALTERNATIVES)}")
        for v in STUDY_ALTERNATIVES[key]:
            out.append((f"{key} = {_value(v)}", key, v, {**base, key: v}))
    return out


def with_controller(params: Params, values: Mapping[str, Any]) -> Params:
    """``params`` running exactly ``values`` on top of the ``paper`` preset (the file's own
    ``[controller]`` keys are replaced)."""
    return replace(params, controller=Controller(tuple(sorted({"preset": "paper", **values}.items()))), source_text="")


def _simulate(label: str, option: str | None, value: Any, values: dict[str, Any], base: Params, runs: int, steps: int,
              seed: int, kernel: str | None, client: Any, names: Sequence[str],
              progress: Callable[[str], None] | None) -> Reading:
    t0 = time.perf_counter()
    prm = with_controller(base, values)
    found: dict[str, dict[str, Any]] = {}
    for name in names:
        if progress:
            progress(f"{label}: {name}")
        res = experiments.run(name, prm, runs=runs, steps=steps, seed=seed, kernel=kernel, client=client)
        found.update(res.extra["findings"])
    return Reading(label, option, value, tuple(sorted(values.items())), found, time.perf_counter() - t0)


def choose(readings: Sequence[Reading]) -> dict[str, Any]:
    """The chosen reading of every option: the value whose reading scores highest (findings
    reproduced, then single comparisons), the literal reading on a tie. Options the readings do
    not vary keep their literal value."""
    base = next(r for r in readings if r.option is None and r.label == "literal")
    chosen = literal()
    for key in LITERAL_READINGS:
        mine = [r for r in readings if r.option == key]
        best = base.score
        for r in mine:
            if r.score > best:
                best, chosen[key] = r.score, r.value
    return chosen


def study(base: Params, *, runs: int, steps: int | None = None, seed: int | None = None, kernel: str | None = None,
          client: Any = None, options: Sequence[str] | None = None, names: Sequence[str] = STUDY_EXPERIMENTS,
          progress: Callable[[str], None] | None = None) -> Study:
    """Run the study on ``base`` (the reference file) with ``runs`` runs per data point."""
    seed = base.simulation.seed if seed is None else seed
    steps_ = steps or experiments.DEFAULT_STEPS["required"]
    for name in names:
        experiments.check_size(name, base, runs, steps_)
    readings = [_simulate(label, opt, val, vals, base, runs, steps_, seed, kernel, client, names, progress)
                for label, opt, val, vals in configurations(options)]
    chosen = choose(readings)
    confirm = None
    if sum(chosen[k] != v for k, v in literal().items()) > 1:
        confirm = _simulate("chosen", None, None, chosen, base, runs, steps_, seed, kernel, client, names, progress)
    return Study(runs, steps_, seed, tuple(readings), chosen, confirm)


def _cell(f: dict[str, Any]) -> str:
    return f"{f['word']} ({f['agree']}/{f['parts']})"


def ids(names: Sequence[str] = STUDY_EXPERIMENTS) -> list[str]:
    """The findings scored for experiments ``names``, in :data:`experiments.FINDINGS` order."""
    return [f.id for f in experiments.FINDINGS if f.experiment in names]


def csv_text(s: Study) -> str:
    """One row per reading: its label, option and value, then each finding's word and parts."""
    rows = s.simulated
    fids = [k for k in ids() if any(k in r.findings for r in rows)]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["reading", "option", "value", "literal", "reproduced", "contradicted", "comparisons", *fids,
                *(f"{k}.agree" for k in fids), *(f"{k}.parts" for k in fids), "seconds"])
    for r in rows:
        w.writerow([r.label, r.option or "", "" if r.option is None else _value(r.value), int(r.label == "literal"),
                    r.reproduced, r.contradicted, r.comparisons, *(r.findings[k]["word"] for k in fids), *(r.findings[k]["agree"] for k in fids),
                    *(r.findings[k]["parts"] for k in fids), f"{r.seconds:.1f}"])
    return buf.getvalue()


def read_csv(text: str) -> list[Reading]:
    """The readings of a :func:`csv_text` (values typed as the option declares them)."""
    rows = list(csv.DictReader(io.StringIO(text)))
    out = []
    for row in rows:
        fids = [k[: -len(".agree")] for k in row if k.endswith(".agree")]
        opt = row["option"] or None
        val: Any = None
        if opt is not None:
            val = next(v for v in (LITERAL_READINGS[opt][0], *STUDY_ALTERNATIVES[opt]) if _value(v) == row["value"])
        found = {k: {"word": row[k], "agree": int(row[f"{k}.agree"]), "parts": int(row[f"{k}.parts"])} for k in fids}
        out.append(Reading(row["reading"], opt, val, (), found, float(row["seconds"])))
    return out


def render(s: Study) -> str:
    """The study as aligned text: a row per reading, a column per finding, then the choice."""
    fids = ids()
    heads = ["reading", "reproduced", "contradicted", *fids]
    rows = [[r.label, f"{r.reproduced} ({r.comparisons})", str(r.contradicted), *(_cell(r.findings[k]) if k in r.findings else "-" for k in fids)]
            for r in s.simulated]
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(heads)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(heads, widths, strict=True)),
             "  ".join("-" * w for w in widths)]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    lit = literal()
    moved = [f"{k} = {_value(v)}" for k, v in s.chosen.items() if v != lit[k]]
    lines.append("")
    lines.append("chosen: the literal reading" + (" with " + ", ".join(moved) if moved else ""))
    return "\n".join(lines)
