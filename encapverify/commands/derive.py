"""``encapverify derive``: rebuild Eqs. 5-18 step by step and show how each step was verified."""

from __future__ import annotations

import argparse
import json
from typing import TextIO

EPILOG_NOTE = """Every step is verified exactly (sympy simplification to zero, or a z3 proof).
Exit status: 0 when every step verified, 1 otherwise."""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--format", choices=("text", "latex", "json"), default="text",
                   help="text (default), a LaTeX document, or JSON with every step's verified flag")
    p.description = (p.description or "") + ". " + EPILOG_NOTE


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from encapverify import derivations
    from encapverify.commands._progress import bar

    with bar(err, "deriving", derivations.DERIVATION_COUNT, "equations") as b:
        ds = derivations.derive_all(lambda eq: b.advance(1, eq))
    if args.format == "json":
        out.write(json.dumps(derivations.to_json(ds), indent=2) + "\n")
    elif args.format == "latex":
        out.write(derivations.render_latex(ds))
    else:
        out.write(derivations.render_text(ds))
    bad = [f"{dv.equation} step {i}" for dv in ds for i, st in enumerate(dv.steps, 1) if not st.verified]
    if bad:
        err.write("encapverify derive: not verified: " + ", ".join(bad) + "\n")
        return 1
    return 0
