"""``encapverify check FILE|DIR|GLOB...``: the gate over parameter files."""

from __future__ import annotations

import argparse
import contextlib
import functools
import gc
import glob
import os
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from encapverify.commands import _args

FORMATS = ("text", "json", "junit", "github")


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("paths", nargs="+", metavar="FILE|DIR|GLOB",
                   help="parameter files; a directory means every *.toml below it; globs are expanded (quote them)")
    p.add_argument("--format", choices=FORMATS, default="text", help="output format (default: text)")
    p.add_argument("--timeout", type=_args.seconds, default=10.0, metavar="SECONDS",
                   help="wall-clock limit for each solver call (default: 10); a check the solver cannot decide in time is unknown")
    p.add_argument("--audit", action="store_true",
                   help="let the corrected premises of docs/audit.md (checks audit.*) count towards the verdict and exit status; "
                        "without it they are reported beside the paper's premises")
    p.add_argument("--theory", choices=("paper", "corrected"), default="paper",
                   help="which theory the verdict and exit status follow: paper (the lemmas' premises as the paper "
                        "states them; default) or corrected (the corrected controller's proved chain, docs/theory.md); "
                        "every format reports both verdicts")
    p.add_argument("--suggest", action="store_true",
                   help="for a violated file, the smallest change of each single parameter that makes every check hold")
    p.add_argument("--brief", action="store_true",
                   help="text format: one line per file and what to change, instead of a table per file")


def expand(paths: list[str]) -> list[tuple[str, str | None]]:
    """Files named by the arguments, each with an error text when the argument names none."""
    out: list[tuple[str, str | None]] = []
    for arg in paths:
        if os.path.isdir(arg):
            found = sorted(_toml_files(str(Path(arg))))
            if not found:
                out.append((arg, "directory contains no *.toml parameter files"))
            out.extend((f, None) for f in found)
        elif glob.has_magic(arg):
            found = sorted(f for f in glob.glob(arg, recursive=True) if os.path.isfile(f))
            if not found:
                out.append((arg, "pattern matches no files"))
            out.extend((f, None) for f in found)
        else:
            out.append((arg, None))
    return out


def _toml_files(top: str) -> Iterator[str]:
    """Every ``*.toml`` file below ``top``, as ``Path(top).rglob("*.toml")`` finds them
    (symbolic links to directories are not followed)."""
    with os.scandir(top) as entries:
        for e in entries:
            if e.is_dir() and not e.is_symlink():
                yield from _toml_files(os.path.join(top, e.name))
            elif e.name.endswith(".toml") and e.is_file():
                yield os.path.join(top, e.name)


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from encapverify import params as params_mod
    from encapverify.check import FileResult
    from encapverify.verdict import Verdict

    # every format (text without --suggest, whose lines are added here) is rendered file by
    # file where the file is checked: in the workers of a batch
    render: Callable[[Any], Any] | None = None
    if args.format == "json":
        render = _json_record
    elif args.format == "junit":
        render = functools.partial(junit_block, strict=args.audit)
    elif args.format == "github":
        render = functools.partial(github_block, strict=args.audit)
    elif not args.suggest:
        render = functools.partial(_text_record, strict=args.audit, look=text_look(out), brief=args.brief)
    results: list[Any] = []
    suggestions: dict[str, list[str]] = {}
    todo = expand(args.paths)
    checked = _check_all([p for p, problem in todo if not problem], args.timeout, args.audit, render, args.theory)
    for path, problem in todo:
        if problem:
            bad = FileResult(path, None, error=f"{path}: {problem}")
            results.append(render(bad) if render else bad)
            continue
        res = checked[path]
        results.append(res)
        if args.suggest and res.verdict == Verdict.VIOLATED:
            suggestions[path] = _suggest(params_mod.load(path), args.theory)

    if args.format == "json":
        _write_bytes(out, join_json(results, suggestions if args.suggest else None))
    elif args.format == "junit":
        out.write(render_junit(results, args.audit))
    elif args.format == "github":
        out.write(render_github(results, args.audit))
    else:
        render_text(results, suggestions, out, args.audit, args.brief)
    if args.format != "text":
        for r in results:
            if r.error:
                err.write(shown(r.error) + "\n")
    return exit_status(results)


@dataclass(frozen=True)
class Rendered:
    """One file's part of a report, already written where the file was checked, with what
    the exit status and the report's totals need (``counts``: JUnit tests, failures, errors)."""

    path: str
    verdict: Any
    error: str | None
    text: str | bytes
    counts: tuple[int, int, int] = (0, 0, 0)

    def as_str(self) -> str:
        assert isinstance(self.text, str)
        return self.text

    def as_bytes(self) -> bytes:
        assert isinstance(self.text, bytes)
        return self.text


def _json_record(res: Any) -> Rendered:
    """One file's entry of the JSON report (UTF-8, indented as an element of ``"files"``)."""
    import orjson

    text = orjson.dumps(res.to_json(), option=orjson.OPT_INDENT_2).replace(b"\n", b"\n    ")
    return Rendered(res.path, res.verdict, res.error, text)


def join_json(records: list[Rendered], suggestions: dict[str, list[str]] | None) -> bytes:
    """The JSON report ``{"files": [...], "suggestions": {...}}`` (UTF-8) from entries written
    one by one: byte for byte what orjson writes for the whole with a two-space indent (JSON text
    has newlines only between tokens, so an entry is indented by indenting its lines).

    The values are those of ``json.dumps(payload, indent=2)``, spelled differently in two ways:
    non-ASCII text stays UTF-8 rather than ``\\u`` escapes, and very small or large floats get
    another shortest form (``0.00001`` for ``1e-05``, ``1e16`` for ``1e+16``)."""
    import orjson

    parts = [b'{\n  "files": [']
    for k, r in enumerate(records):
        parts += (b",\n    " if k else b"\n    "), r.as_bytes()
    parts.append(b"\n  ]" if records else b"]")
    if suggestions is not None:
        parts += b',\n  "suggestions": ', orjson.dumps(suggestions, option=orjson.OPT_INDENT_2).replace(b"\n", b"\n  ")
    parts.append(b"\n}\n")
    return b"".join(parts)


def _write_bytes(out: TextIO, data: bytes) -> None:
    """UTF-8 JSON ``data`` to ``out``: straight to its byte buffer when that takes UTF-8; to a
    stream of another encoding with non-ASCII characters escaped (they occur only in strings)."""
    buffer = getattr(out, "buffer", None)
    encoding = (getattr(out, "encoding", None) or "utf-8").lower().replace("-", "").replace("_", "")
    if buffer is not None and encoding == "utf8":
        out.flush()
        buffer.write(data)
        buffer.flush()
        return
    text = data.decode()
    if encoding != "utf8" and not text.isascii():
        import json

        text = re.sub(r"[^\x00-\x7f]", lambda m: json.dumps(m.group(0)).strip('"'), text)
    out.write(text)


PARALLEL_FROM = 64
"""Batches at least this large are checked in a process pool, one worker per core."""


def check_file(path: str, timeout: float, audit: bool = False, theory: str = "paper") -> object:
    """Load and check one file; bad input becomes a result with ``error`` set."""
    from encapverify import params as params_mod
    from encapverify.check import FileResult, check_params
    from encapverify.errors import ParamError

    try:
        prm = params_mod.load(path)
    except ParamError as exc:
        return FileResult(path, None, error=str(exc))
    return check_params(prm, timeout=timeout, audit=audit, theory=theory)


def _check_all(paths: list[str], timeout: float, audit: bool = False, render: Callable[[Any], Any] | None = None,
               theory: str = "paper") -> dict:
    """Each path's result (or ``render`` of it, computed where the file is checked)."""
    unique = list(dict.fromkeys(paths))
    workers = min(_cores(), 8)
    with _batch_gc():
        if len(unique) < PARALLEL_FROM or workers < 2:
            return dict(zip(unique, _check_chunk(unique, timeout, audit, render, theory), strict=True))
        import concurrent.futures
        import multiprocessing

        # the first file is checked here, before the workers fork: they inherit every module
        # and compiled formula it needed instead of each loading them again
        first = dict(zip(unique[:1], _check_chunk(unique[:1], timeout, audit, render, theory), strict=True))
        rest = unique[1:]
        size = max(1, len(rest) // (workers * 8))
        chunks = [rest[i:i + size] for i in range(0, len(rest), size)]
        ctx = multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods() else None
        with concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            done = pool.map(functools.partial(_check_chunk, timeout=timeout, audit=audit, render=render, theory=theory), chunks)
            results = [r for chunk in done for r in chunk]
        return first | dict(zip(rest, results, strict=True))


def _check_chunk(paths: list[str], timeout: float, audit: bool, render: Callable[[Any], Any] | None = None,
                 theory: str = "paper") -> list:
    """:func:`check_file` (then ``render``) for each path; then the young objects are swept
    for cycles, which keeps memory bounded while :func:`_batch_gc` holds automatic collection
    off."""
    out = [check_file(p, timeout, audit, theory) for p in paths]
    if render is not None:
        out = [render(r) for r in out]
    if not gc.isenabled():
        gc.collect(0)
    return out


@contextlib.contextmanager
def _batch_gc() -> Iterator[None]:
    """Automatic cyclic garbage collection off while a batch is checked.

    Checking allocates many small objects and keeps every result, so the collector would run
    often and rescan everything that lives on (the modules included): about a third of the
    time of a large batch. Checking makes no reference cycles of its own; those of other
    libraries are swept after each chunk by :func:`_check_chunk`. Objects alive at the start
    are frozen (never rescanned, and not copied into forked workers by the collector)."""
    was_enabled = gc.isenabled()
    gc.freeze()
    gc.disable()
    try:
        yield
    finally:
        gc.unfreeze()
        if was_enabled:
            gc.enable()


def _cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def exit_status(results: list) -> int:
    """2 on bad input, else 1 on a violation, else 3 on an unknown, else 0 (docs/interface.md section 3)."""
    from encapverify.verdict import Verdict

    if any(r.error for r in results):
        return 2
    worst = Verdict.worst(r.verdict for r in results)
    return worst.exit_code


def _suggest(prm: Any, theory: str = "paper") -> list[str]:
    from encapverify import synth

    return [s.text() if hasattr(s, "text") else str(s) for s in synth.suggest(prm, theory=theory)]


def _margin(m: float | None) -> str:
    return "" if m is None else f"{m:+.5g}"


def render_text(results: list, suggestions: dict[str, list[str]], out: TextIO, strict: bool = False, brief: bool = False) -> None:
    """A rich table per file (with what to change), or with ``brief`` one line per file and
    what to change; then a count of verdicts for a batch. Entries already rendered
    (:class:`Rendered`) are written as they are."""
    look = text_look(out)
    for r in results:
        if isinstance(r, Rendered):
            out.write(r.as_str())
        elif brief:
            out.write(brief_block(r, suggestions.get(r.path, []), strict))
        else:
            out.write(text_block(r, suggestions.get(r.path, []), strict, look))
    n_files = len(results)
    if n_files > 1:
        from collections import Counter

        cnt = Counter("error" if r.error else str(r.verdict) for r in results)
        _console(out, look).print(f"{n_files} files: " + ", ".join(f"{k} {v}" for k, v in sorted(cnt.items())))


TextLook = tuple[bool, int | None, str | None]
"""How text is rendered: ``(terminal, width, colour system)``."""


def text_look(out: TextIO) -> TextLook:
    """Colour and width of ``out``: the terminal's, or plain text 150 columns wide."""
    if out.isatty():
        from rich.console import Console

        c = Console(file=out)
        return True, c.width, c.color_system
    return False, 150, None


def _console(file: TextIO, look: TextLook) -> Any:
    from rich.console import Console

    tty, width, colors = look
    if tty:
        return Console(file=file, width=width, highlight=False, force_terminal=True, color_system=colors, soft_wrap=False)  # type: ignore[arg-type]
    return Console(file=file, width=width, highlight=False, force_terminal=False, soft_wrap=False)


def text_block(r: Any, suggestions: list[str], strict: bool, look: TextLook) -> str:
    """One file's part of the text report."""
    import io

    from rich.table import Table

    buf = io.StringIO()
    console = _console(buf, look)
    style = {"holds": "green", "violated": "bold red", "unknown": "yellow"}
    if r.error:
        console.print("[bold red]error[/] " + rich_escape(shown(r.error)), markup=True)
        return buf.getvalue()
    console.print(theory_line(r), markup=False, highlight=False, soft_wrap=True)
    counts: dict[str, int] = {}
    for c in r.checks:
        counts[str(c.verdict)] = counts.get(str(c.verdict), 0) + 1
    summary = ", ".join(f"{n} {v}" for v, n in sorted(counts.items()))
    table = Table(title=rich_escape(shown(r.path)) + f": {r.verdict} ({summary})", title_justify="left", show_lines=False)
    table.add_column("check", no_wrap=True)
    table.add_column("paper", no_wrap=True)
    table.add_column("verdict", no_wrap=True)
    table.add_column("margin", justify="right", no_wrap=True)
    table.add_column("why", overflow="fold")
    for c in r.checks:
        v = str(c.verdict)
        table.add_row(c.id, c.paper, f"[{style[v]}]{v}[/]", _margin(c.margin), c.message)
    console.print(table)
    bad = [c for c in r.checks if c.repair]
    if bad:
        console.print("What to change:")
        for c in bad:
            console.print(f"  [{style[str(c.verdict)]}]{c.id}[/]: {c.repair}")
    for s in suggestions:
        console.print(f"  suggestion: {s}")
    if r.audit:
        head = "Corrected premises (docs/audit.md" + ("; counted, --audit)" if strict else "; not counted without --audit)")
        console.print(head + ":")
        for c in r.audit:
            v = str(c.verdict)
            console.print(f"  [{style[v]}]{v:8}[/] {c.id} ({c.paper}): {c.message}")
    if r.corrected:
        counted = "counted" if r.theory == "corrected" else "not counted without --theory corrected"
        console.print(f"Corrected theory (docs/theory.md; {counted}):")
        for c in r.corrected:
            v = str(c.verdict)
            console.print(f"  [{style[v]}]{v:8}[/] {c.id}: {c.message}")
    return buf.getvalue()


def theory_line(r: Any) -> str:
    """Both theories' verdicts in one sentence, the one the exit status follows first."""
    names = {"paper": "the paper's premises", "corrected": "the corrected theory"}
    parts = []
    for name in sorted(dict(r.verdicts), key=lambda n: n != r.theory):
        v = str(dict(r.verdicts)[name])
        why = ""
        if name == "corrected" and v != "holds":
            bad = [c.id for c in (*r.checks, *r.audit, *r.corrected) if str(c.verdict) == "violated"]
            opened = [c.id.removeprefix("corrected.open.") for c in r.corrected if c.id.startswith("corrected.open.")]
            why = ": " + "; ".join(x for x in (f"violated {', '.join(bad)}" if bad else "",
                                                f"open links {', '.join(opened)}" if opened else "") if x)
        parts.append(f"{v} under {names[name]}{why}")
    return "; ".join(parts)


def brief_block(r: Any, suggestions: list[str], strict: bool) -> str:
    """One file in a line (its verdict and how many checks have each verdict), then every
    check that does not hold with what to change, and the corrected premises that do not."""
    if r.error:
        return f"error {shown(r.error)}\n"
    counts: dict[str, int] = {}
    for c in r.checks:
        counts[str(c.verdict)] = counts.get(str(c.verdict), 0) + 1
    lines = [f"{shown(r.path)}: {r.verdict} (" + ", ".join(f"{n} {v}" for v, n in sorted(counts.items())) + ")",
             f"  {theory_line(r)}"]
    for c in r.checks:
        if str(c.verdict) != "holds":
            lines.append(f"  {c.verdict} {c.id} ({c.paper}): {c.repair or c.message}")
    lines.extend(f"  suggestion: {s}" for s in suggestions)
    for c in r.audit:
        if str(c.verdict) != "holds":
            counted = "counted" if strict or r.theory == "corrected" else "not counted without --audit"
            lines.append(f"  {c.verdict} {c.id} ({c.paper}; {counted}): {c.repair or c.message}")
    return "\n".join(lines) + "\n"


def _text_record(res: Any, strict: bool, look: TextLook, brief: bool = False) -> Rendered:
    text = brief_block(res, [], strict) if brief else text_block(res, [], strict, look)
    return Rendered(res.path, res.verdict, res.error, text)


def _cases(r: Any, strict: bool) -> tuple:
    corrected = r.theory == "corrected"
    return tuple(r.checks) + (tuple(r.audit) if strict or corrected else ()) + (tuple(r.corrected) if corrected else ())


def render_junit(results: list, strict: bool = False) -> str:
    """JUnit XML: one test suite per file, one test case per check (``audit.*`` ones with ``--audit``)."""
    blocks = [r if isinstance(r, Rendered) else junit_block(r, strict) for r in results]
    total, fails, errors = (sum(b.counts[k] for b in blocks) for k in range(3))
    head = f'<?xml version="1.0" encoding="UTF-8"?>\n<testsuites name="encapverify" tests="{total}" failures="{fails}" errors="{errors}">\n'
    return head + "".join(b.as_str() for b in blocks) + "</testsuites>\n"


def junit_block(r: Any, strict: bool) -> Rendered:
    """One file's test suite, with its counts of tests, failures and errors."""
    from xml.sax.saxutils import escape, quoteattr

    lines = []
    if r.error:
        lines.append(f'  <testsuite name={quoteattr(shown(r.path))} tests="1" failures="0" errors="1">')
        lines.append(f'    <testcase classname={quoteattr(shown(r.path))} name="parameters">')
        lines.append(f'      <error message={quoteattr(shown(r.error))} type="bad-input">{escape(shown(r.error))}</error>')
        lines.append("    </testcase>")
        lines.append("  </testsuite>")
        return Rendered(r.path, r.verdict, r.error, "\n".join(lines) + "\n", (1, 0, 1))
    cases = _cases(r, strict)
    f = sum(1 for c in cases if str(c.verdict) == "violated")
    e = sum(1 for c in cases if str(c.verdict) == "unknown")
    lines.append(f'  <testsuite name={quoteattr(shown(r.path))} tests="{len(cases)}" failures="{f}" errors="{e}">')
    for c in cases:
        lines.append(f'    <testcase classname={quoteattr(shown(r.path))} name={quoteattr(c.id)}>')
        text = f"{c.paper}: {c.message}" + (f"\nrepair: {c.repair}" if c.repair else "")
        if str(c.verdict) == "violated":
            lines.append(f'      <failure message={quoteattr(c.repair or c.message)} type="violated">{escape(text)}</failure>')
        elif str(c.verdict) == "unknown":
            lines.append(f'      <error message={quoteattr(c.message)} type="unknown">{escape(text)}</error>')
        else:
            lines.append(f"      <system-out>{escape(text)}</system-out>")
        lines.append("    </testcase>")
    lines.append("  </testsuite>")
    return Rendered(r.path, r.verdict, r.error, "\n".join(lines) + "\n", (max(1, len(cases)), f, e))


_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")


def rich_escape(text: str) -> str:
    """``text`` with rich's markup brackets escaped (a file named ``[bold]x.toml`` is shown as is)."""
    from rich.markup import escape

    return escape(text)


def shown(text: str) -> str:
    """``text`` with every control character (ESC, NUL, newline, ...) written as an escape, so a
    file name can neither drive the terminal nor start a line of its own."""
    return _CONTROL.sub(lambda m: "\\n" if m.group() == "\n" else f"\\x{ord(m.group()):02x}", text)


def _gh(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _gh_prop(text: str) -> str:
    return _gh(text).replace(":", "%3A").replace(",", "%2C")


def render_github(results: list, strict: bool = False) -> str:
    """GitHub Actions workflow commands: an annotation per violated or unknown check.

    Corrected premises (``audit.*``) annotate as warnings unless ``strict`` (``--audit``)."""
    return "".join((r if isinstance(r, Rendered) else github_block(r, strict)).as_str() for r in results)


def github_block(r: Any, strict: bool) -> Rendered:
    """One file's annotations and its verdict line."""
    lines = []
    if r.error:
        line = ""
        m = re.match(r"^[^:]+:(\d+):", r.error)
        if m:
            line = f",line={m.group(1)}"
        lines.append(f"::error file={_gh_prop(shown(r.path))}{line},title=encapverify bad input::{_gh(shown(r.error))}")
        return Rendered(r.path, r.verdict, r.error, "\n".join(lines) + "\n")
    corrected = r.theory == "corrected"
    for c, counted in ([(c, True) for c in r.checks] + [(c, strict or corrected) for c in r.audit]
                       + [(c, True) for c in (r.corrected if corrected else ())]):
        v = str(c.verdict)
        level = "error" if counted and v == "violated" else "warning"
        if v == "violated":
            lines.append(f"::{level} file={_gh_prop(shown(r.path))},title={_gh_prop(c.id + ' (' + c.paper + ')')}::{_gh(c.repair or c.message)}")
        elif v == "unknown":
            lines.append(f"::warning file={_gh_prop(shown(r.path))},title={_gh_prop(c.id + ' (' + c.paper + ')')}::{_gh(c.message)}")
    lines.append(f"{shown(r.path)}: {r.verdict}")
    return Rendered(r.path, r.verdict, r.error, "\n".join(lines) + "\n")
