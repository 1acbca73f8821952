"""encapverify: exact checks of swarm target-encapsulation parameters.

Checks the premises of Lemmas V.2 (safety), V.3 (no deadlock) and V.5 (liveness) of
Sinhmar and Kress-Gazit, "Decentralized Control of Minimalistic Robotic Swarms For
Guaranteed Target Encapsulation", for a parameter file, exactly.

The Python API (docs/api.md) is exported here and loaded on first use, so that
``import encapverify`` stays light::

    import encapverify as ev
    result = ev.check("examples/reference.toml")
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

if TYPE_CHECKING:
    from encapverify.api import (
        Bounds,
        Falsification,
        Simulation,
        bounds,
        check,
        covered_by_theorem,
        falsify,
        load,
        loads,
        report,
        simulate,
    )
    from encapverify.checker import CheckResult, FileResult
    from encapverify.errors import EncapverifyError, ParamError, UsageError
    from encapverify.params import Params
    from encapverify.verdict import Verdict

_EXPORTS = {
    **{name: "encapverify.api" for name in ("Bounds", "Falsification", "Simulation", "bounds", "check",
                                             "covered_by_theorem", "falsify", "load", "loads", "report", "simulate")},
    "CheckResult": "encapverify.checker", "FileResult": "encapverify.checker",
    "EncapverifyError": "encapverify.errors", "ParamError": "encapverify.errors", "UsageError": "encapverify.errors",
    "Params": "encapverify.params", "Verdict": "encapverify.verdict",
}

__all__ = [
    "Bounds", "CheckResult", "EncapverifyError", "Falsification", "FileResult", "ParamError", "Params", "Simulation",
    "UsageError", "Verdict", "__version__", "bounds", "check", "covered_by_theorem", "falsify", "load", "loads", "report",
    "simulate",
]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'encapverify' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
