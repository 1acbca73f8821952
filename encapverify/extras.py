"""Optional dependency groups: which extra a feature needs, and a clear refusal when it is missing.

A plain ``pip install encapverify`` installs what ``check``, ``bounds``, ``derive``, ``prove``
and ``synth`` need (sympy, z3, mpmath, rich, orjson, tomli, tomlkit). Simulation, reports and
Dask are extras, declared here once; ``pyproject.toml``'s ``[project.optional-dependencies]``
lists the same distributions (a test ties the two).
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass

from encapverify.errors import UsageError


@dataclass(frozen=True)
class Extra:
    """An optional dependency group: the distributions ``pip`` installs and the modules they provide."""

    name: str
    purpose: str
    distributions: tuple[str, ...]
    modules: tuple[str, ...]


EXTRAS: dict[str, Extra] = {e.name: e for e in (
    Extra("sim", "the simulator and the falsifier (simulate, falsify, replay, experiment, report --simulate/--falsify)",
          ("numpy>=1.26", "numba>=0.59", "scipy>=1.11", "hypothesis>=6.100"),
          ("numpy", "numba", "scipy", "hypothesis")),
    Extra("report", "reports, figures and animations (report, bounds --plot, experiment figures, --animate)",
          ("numpy>=1.26", "matplotlib>=3.8", "typst>=0.11"),
          ("numpy", "matplotlib", "typst")),
    Extra("dask", "Dask clusters (--workers, --scheduler)",
          ("dask[distributed]>=2024.1",),
          ("dask", "distributed")),
)}

MODULE_EXTRA = {m: e.name for e in reversed(list(EXTRAS.values())) for m in e.modules}
"""The extra that provides each optional module (the first extra that lists it)."""


class MissingExtra(UsageError):
    """A feature needs an optional dependency group that is not installed."""


def missing(extra: str) -> tuple[str, ...]:
    """The modules of ``extra`` that cannot be imported here."""
    return tuple(m for m in EXTRAS[extra].modules if importlib.util.find_spec(m) is None)


def install_hint(extras: tuple[str, ...]) -> str:
    names = ",".join(extras)
    return f"pip install 'encapverify[{names}]'"


def require(*extras: str, what: str) -> None:
    """Refuse (exit 2) when any of ``extras`` is not installed; ``what`` names the feature."""
    lacking = [(e, missing(e)) for e in extras]
    lacking = [(e, ms) for e, ms in lacking if ms]
    if not lacking:
        return
    mods = ", ".join(m for _, ms in lacking for m in ms)
    raise MissingExtra(f"{what} needs {mods}, which {'is' if ',' not in mods else 'are'} not installed: "
                       f"run {install_hint(tuple(e for e, _ in lacking))}")


def for_module(name: str | None) -> str | None:
    """The extra providing the top-level module of ``name`` (e.g. ``numba.core``), if any."""
    if not name:
        return None
    return MODULE_EXTRA.get(name.split(".")[0])
