"""``python -m encapverify.reporting --regenerate | --check-fresh | --write-derivations``.

Every generated file of the repository, in the order each depends on the one before:

1. ``encapverify/_formulas.py``: the formulas the checker evaluates (from the derivations);
2. ``encapverify/reporting/_derivations.json``: the derivations as reports show them;
3. ``proofs/``: the proof obligations, their SMT-LIB files and ``status.json``;
4. ``docs/audit.md``: the audit of the paper's claims (from the obligations);
5. ``reports/``: what the report of every example says (from all of the above);
6. ``tests/golden/``: ``check --format json`` of every example (from the formulas).

``--regenerate`` rewrites each one whose meaning changed and lists what changed;
``--check-fresh`` (CI runs it) exits 1 when any is stale and shows, value by value, what a
fresh generation would change, so the change can be reviewed before it is committed. Files are
compared by meaning, not bytes: what a dependency's release may print differently (sympy's term
order, package versions, typesetting) is left out of the comparison. ``--write-derivations``
rewrites only the derivation cache.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TextIO

from encapverify.outputs import atomic_write_text
from encapverify.reporting import regen

REVIEW = "review the differences, then run: python -m encapverify.reporting --regenerate, and commit"


def _formulas(write: bool) -> list[str]:
    from encapverify import _formulas, derivations

    target = Path(derivations.__file__).with_name("_formulas.py")
    changes = derivations.formulas_differences(_formulas.FORMULAS)
    if write and changes:
        atomic_write_text(target, derivations.render_formulas_module())
    return changes


def _derivations(write: bool) -> list[str]:
    changes = regen.derivations_stale()
    if write and changes:
        regen.write_derivations()
    return changes


def _proofs(write: bool) -> list[str]:
    from encapverify import proofs

    stale = proofs.stale_files()
    if write:
        files = proofs.artefacts()
        for n in stale:
            atomic_write_text(proofs.default_dir() / n, files[n])
    return [f"proofs/{n}" for n in stale]


def _audit(write: bool) -> list[str]:
    from encapverify import audit, proofs

    text = audit.render()
    fresh = audit.AUDIT.exists() and proofs.comparable(audit.AUDIT.read_text(encoding="utf-8")) == proofs.comparable(text)
    if write and not fresh:
        atomic_write_text(audit.AUDIT, text)
    return [] if fresh else ["docs/audit.md: differs from a fresh rendering of the obligations"]


def _reports(write: bool) -> list[str]:
    return regen.regenerate() if write else regen.stale()


def _golden(write: bool) -> list[str]:
    from encapverify.reporting import meaning

    gold = regen.repo_root() / "tests" / "golden"
    if not gold.is_dir():
        return []
    out = []
    for name, text in regen.golden_outputs().items():
        f = gold / name
        if f.exists():
            changes = [f"tests/golden/{name}: {c}" for c in
                       meaning.differences(json.loads(f.read_text(encoding="utf-8")), json.loads(text))]
        else:
            changes = [f"tests/golden/{name}: missing"]
        if write and changes:
            atomic_write_text(f, text)
        out += changes
    return out


STAGES: tuple[tuple[str, Callable[[bool], list[str]]], ...] = (
    ("encapverify/_formulas.py", _formulas),
    ("encapverify/reporting/_derivations.json", _derivations),
    ("proofs/", _proofs),
    ("docs/audit.md", _audit),
    ("reports/", _reports),
    ("tests/golden/", _golden),
)


def main(argv: Sequence[str] | None = None, out: TextIO | None = None, err: TextIO | None = None) -> int:
    """Run the maintenance command; returns the exit status."""
    out = out or sys.stdout
    err = err or sys.stderr
    parser = argparse.ArgumentParser(prog="python -m encapverify.reporting",
                                     description="Keep every generated file in step with its inputs.")
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--regenerate", action="store_true", help="rewrite every generated file whose meaning changed")
    group.add_argument("--check-fresh", action="store_true", help="exit 1 when a generated file is stale, showing what changed")
    group.add_argument("--write-derivations", action="store_true", help="rewrite only the derivation cache")
    args = parser.parse_args(argv)
    if args.write_derivations:
        changed = regen.write_derivations()
        out.write(f"derivation cache {'updated' if changed else 'unchanged'}: {regen.derivcache.CACHE_PATH}\n")
        return 0
    stale = False
    for i, (name, stage) in enumerate(STAGES):
        changes = stage(args.regenerate)
        if args.regenerate:
            out.write(f"{name}: {'updated' if changes else 'unchanged'}\n")
            out.writelines(f"  {c}\n" for c in changes)
            if i == 0 and changes:
                # the checker of this process has the old formulas loaded: continue in a fresh one
                import subprocess

                out.flush()
                return subprocess.run([sys.executable, "-m", "encapverify.reporting", "--regenerate"], check=False).returncode
        elif changes:
            stale = True
            err.write(f"{name}: stale\n")
            err.writelines(f"  {c}\n" for c in changes)
    if stale:
        err.write(REVIEW + "\n")
        return 1
    if not args.regenerate:
        out.write("every generated file is fresh\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
