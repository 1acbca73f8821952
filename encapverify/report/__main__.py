"""``python -m encapverify.report --regenerate | --check-fresh | --write-derivations``.

``--regenerate`` rewrites the derivation cache and ``reports/`` from ``examples/``;
``--check-fresh`` exits 1 when either is stale (CI runs it); ``--write-derivations`` rewrites
only the cache.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import TextIO

from encapverify.report import regen


def main(argv: Sequence[str] | None = None, out: TextIO | None = None, err: TextIO | None = None) -> int:
    """Run the maintenance command; returns the exit status."""
    out = out or sys.stdout
    err = err or sys.stderr
    parser = argparse.ArgumentParser(prog="python -m encapverify.report",
                                     description="Keep reports/ and the derivation cache in step with their inputs.")
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--regenerate", action="store_true", help="rewrite the derivation cache and reports/")
    group.add_argument("--check-fresh", action="store_true", help="exit 1 when reports/ or the derivation cache is stale")
    group.add_argument("--write-derivations", action="store_true", help="rewrite only the derivation cache")
    args = parser.parse_args(argv)
    if args.write_derivations:
        changed = regen.write_derivations()
        out.write(f"derivation cache {'updated' if changed else 'unchanged'}: {regen.derivcache.CACHE_PATH}\n")
        return 0
    if args.regenerate:
        if regen.write_derivations():
            out.write(f"derivation cache updated: {regen.derivcache.CACHE_PATH}\n")
        files = regen.regenerate()
        out.write(f"reports/: {len(files)} file(s) changed\n")
        for c in files:
            out.write(f"  {c}\n")
        return 0
    problems = []
    if regen.derivations_stale():
        problems.append(f"{regen.derivcache.CACHE_PATH.name}: differs from a fresh derivation")
    problems += regen.stale()
    if problems:
        err.write("stale generated files (run: python -m encapverify.report --regenerate, then commit):\n")
        for p in problems:
            err.write(f"  {p}\n")
        return 1
    out.write("reports/ and the derivation cache are fresh\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
