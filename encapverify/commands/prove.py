"""``encapverify prove``: re-decide the proof obligations of ``proofs/`` (docs/interface.md section 7).

``--format json`` gives each obligation's ``id``, ``paper``, ``category`` (one of
``encapverify.proofs.CATEGORIES``; null for a file the package does not know), ``status``,
``counterexample`` and ``seconds``.

Exit status: 0 every obligation has its recorded status (``proofs/status.json``); 1 some decided
status differs from the record (CI fails); 3 some obligation is unknown and none changed.
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path
from typing import Any, TextIO

from encapverify.commands import _args
from encapverify.errors import UsageError


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--obligation", action="append", metavar="ID",
                        help="decide only this obligation (repeatable); default: all")
    parser.add_argument("--format", choices=("text", "json"), default="text")
    parser.add_argument("--dir", type=Path, default=None,
                        help="directory of <id>.smt2 files and status.json (default: ./proofs, "
                             "else the one shipped beside the package, else generated in memory)")
    parser.add_argument("--timeout", type=_args.seconds, default=60.0,
                        help="wall-clock seconds per obligation (default 60)")
    parser.add_argument("--jobs", type=int, default=2, help="obligations decided at once (default 2)")


def _locate(arg: Path | None) -> Path | None:
    from encapverify import proofs

    if arg is not None:
        if not (arg / "status.json").is_file():
            raise UsageError(f"--dir {arg}: no status.json there; give the directory that holds the "
                             "obligations (python -m encapverify.proofs --write creates one)")
        return arg
    for cand in (Path("proofs"), proofs.default_dir()):
        if (cand / "status.json").is_file():
            return cand
    return None


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from concurrent.futures import ThreadPoolExecutor

    from encapverify import proofs

    if args.timeout <= 0:
        raise UsageError(f"--timeout {args.timeout}: must be a positive number of seconds")
    from encapverify.commands._args import WORKERS_PER_CORE, max_workers

    if not 1 <= args.jobs <= max_workers():
        raise UsageError(f"--jobs {args.jobs}: must be from 1 to {max_workers()} ({WORKERS_PER_CORE} per core)")
    folder = _locate(args.dir)
    if folder is not None:
        try:
            expected: dict[str, str] = json.loads((folder / "status.json").read_text())
        except (OSError, ValueError) as exc:
            raise UsageError(f"{folder / 'status.json'}: not readable JSON ({exc})") from None
        _check_record(folder / "status.json", expected)
    else:
        expected = {o.id: o.expected for o in proofs.OBLIGATIONS}
    ids = list(expected)
    if args.obligation:
        unknown = [i for i in args.obligation if i not in expected]
        if unknown:
            raise UsageError(f"--obligation {unknown[0]}: no such obligation; valid ids: " + ", ".join(ids))
        ids = [i for i in ids if i in args.obligation]

    texts: dict[str, str] = {}
    stale: list[str] = []
    for i in ids:
        ob = proofs.BY_ID.get(i)
        if folder is not None:
            path = folder / f"{i}.smt2"
            try:
                texts[i] = path.read_text()
            except OSError as exc:
                raise UsageError(f"{path}: cannot be read ({exc.strerror})") from None
            except UnicodeDecodeError:
                raise UsageError(f"{path}: not UTF-8 text, so not an SMT-LIB file") from None
            if ob is None or ob.smt2() != texts[i]:
                stale.append(i)
        else:
            assert ob is not None
            texts[i] = ob.smt2()

    def work(i: str) -> proofs.Result:
        ob = proofs.BY_ID.get(i)
        if ob is None:
            # a file the package does not know: its category is unknown (null in JSON)
            ob = proofs.Obligation(i, _paper_of(texts[i]), i, "", expected[i], "", lambda: [])
        return proofs.decide(ob, texts[i], timeout=args.timeout)

    if folder is not None:
        from encapverify.proofs.smt import split_script

        for i in ids:
            try:
                split_script(texts[i])
            except ValueError as exc:
                raise UsageError(f"{folder / (i + '.smt2')}: not an SMT-LIB script this command can run ({exc})") from None

    from encapverify.commands._progress import bar

    with bar(err, "proving", len(ids), "obligations") as b, ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = []
        counts = {"proved": 0, "refuted": 0, "unknown": 0}
        for r in pool.map(work, ids):
            results.append(r)
            counts[r.status] = counts.get(r.status, 0) + 1
            b.advance(1, ", ".join(f"{v} {k}" for k, v in counts.items() if v))

    changed = [r for r in results if r.status != "unknown" and r.status != expected[r.id]]
    unknown_ = [r for r in results if r.status == "unknown"]
    if args.format == "json":
        json.dump({"obligations": [r.as_json() for r in results]}, out, indent=2)
        out.write("\n")
    else:
        _text(results, expected, out)
        counts = {s: sum(r.status == s for r in results) for s in ("proved", "refuted", "unknown")}
        where = str(folder / "status.json") if folder is not None else "the built-in record"
        if changed:
            verdict = f"{len(changed)} changed from {where}"
        elif len(unknown_) == len(results):
            verdict = "none decided within the time limit"
        else:
            verdict = f"{'every decided one' if unknown_ else 'all'} as recorded in {where}"
        out.write(f"{len(results)} obligation{'s' if len(results) != 1 else ''}: {counts['proved']} proved, {counts['refuted']} refuted, "
                  f"{counts['unknown']} unknown; {verdict}\n")
    for i in stale:
        err.write(f"note: {folder}/{i}.smt2 differs from the generator; regenerate with "
                  "`python -m encapverify.proofs --write`\n")
    for r in changed:
        err.write(f"encapverify prove: {r.id} is {r.status}, recorded as {expected[r.id]}\n")
    if changed:
        return 1
    return 3 if unknown_ else 0


_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")
"""An obligation id as a file name: no path separator, no leading dot."""


def _check_record(path: Path, expected: Any) -> None:
    """``status.json`` must map obligation ids (plain file names) to ``proved`` or ``refuted``."""
    if not isinstance(expected, dict) or not expected:
        raise UsageError(f"{path}: must be a JSON object mapping obligation ids to their status "
                         f"(\"proved\" or \"refuted\"), got {type(expected).__name__ if expected else 'an empty one'}")
    for i, status in expected.items():
        if not _ID.fullmatch(i) or ".." in i:
            raise UsageError(f"{path}: obligation id {i!r} is not a plain file name (letters, digits, '_', '.', '-'; "
                             "no path separator)")
        if status not in ("proved", "refuted"):
            raise UsageError(f"{path}: obligation {i} is recorded as {status!r}; valid: \"proved\", \"refuted\"")


def _paper_of(text: str) -> str:
    for line in text.splitlines():
        if line.startswith("; paper:"):
            return line[len("; paper:"):].strip()
    return ""


def _text(results: list[Any], expected: dict[str, str], out: TextIO) -> None:
    width = max(len(r.id) for r in results) if results else 0
    for r in results:
        mark = "" if r.status in (expected[r.id], "unknown") else f"  (recorded: {expected[r.id]})"
        out.write(f"{r.status:8s} {r.id:{width}s}  {r.seconds:6.2f} s  {r.paper}{mark}\n")
        if r.counterexample:
            items = ", ".join(f"{k}={v}" for k, v in r.counterexample.items())
            out.write(f"{'':8s} {'':{width}s}  counterexample: {items}\n")
        if r.status == "unknown":
            out.write(f"{'':8s} {'':{width}s}  {r.detail}\n")
