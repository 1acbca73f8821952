"""``encapverify check FILE|DIR|GLOB...``: the gate over parameter files."""

from __future__ import annotations

import argparse
import contextlib
import functools
import gc
import glob
import os
import re
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, TextIO

from encapverify.commands import _args
from encapverify.errors import CONTROL

FORMATS = ("text", "json", "junit", "github")


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("paths", nargs="+", metavar="FILE|DIR|GLOB",
                   help="parameter files; a directory means every *.toml below it; globs are expanded (quote them)")
    p.add_argument("--format", choices=FORMATS, default="text", help="output format (default: text)")
    p.add_argument("--timeout", type=_args.seconds, default=10.0, metavar="SECONDS",
                   help="time bound of each file (default: 10), from which the solvers' work bounds are derived (so every run "
                        "gives the same verdict); a file still undecided then is stopped; what was not decided is unknown")
    p.add_argument("--audit", action="store_true",
                   help="let the corrected premises of docs/audit.md (checks audit.*) count towards the paper's verdict and "
                        "the exit status; without it they are reported beside the paper's premises (under --theory corrected "
                        "they count anyway, as far as --conclusions needs them)")
    p.add_argument("--theory", choices=("paper", "corrected"), default="paper",
                   help="which theory the verdict and exit status follow: paper (the lemmas' premises as the paper "
                        "states them; default) or corrected (the corrected controller's proved chain, docs/theory.md); "
                        "every format reports both verdicts")
    _args.add_conclusions(p, _args.conclusion_names,
                          "with --theory corrected: let the corrected verdict and exit status cover only these theorems "
                          "of docs/theory.md, a comma-separated list of conclusion ids, 'safety' (robot_safety, "
                          "boundary_safety, target_safety) or 'proved' (every theorem whose chain has no open link): the "
                          "premises they declare and their open links; every check is still reported, and so is the "
                          "whole theory's verdict (default: the whole theory)")
    p.add_argument("--suggest", action="store_true",
                   help="for a violated file, the smallest change of each single parameter that makes every check hold; "
                        "it decides at most 100 variants of the file per second of --timeout (a count, so the same "
                        "file gives the same suggestions), and starts none after 100 times --timeout squared plus 2 "
                        "seconds")
    p.add_argument("--evidence", type=_args.count_of("episode", "episodes"), metavar="EPISODES",
                   help="also simulate EPISODES quick episodes of each file (its own steps and seed) and print the success "
                        "rate with its 95 %% interval and the median time beside the verdicts; never changes the exit status")
    p.add_argument("--brief", action="store_true",
                   help="text format: one line per file and what to change, instead of a table per file")


def _scoped_render(conclusions: tuple[str, ...], render: Callable[[Any], Any] | None, res: Any) -> Any:
    """``render`` of ``res`` with its corrected verdict scoped to ``conclusions`` (``checker.scoped``)."""
    from encapverify.checker import scoped

    res = scoped(res, conclusions)
    return render(res) if render is not None else res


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
            found = sorted(f for f in _glob(arg) if os.path.isfile(f))
            if not found:
                out.append((arg, "pattern matches no files"))
            out.extend((f, None) for f in found)
        else:
            out.append((arg, None))
    return out


def _glob(pattern: str) -> list[str]:
    """The paths a glob pattern matches, as ``glob.glob(pattern, recursive=True)`` finds them,
    except that ``**`` never descends through a symbolic link to a directory: a link that loops
    back cannot make the walk endless."""
    if "**" not in pattern:
        return glob.glob(pattern)
    base = os.sep if pattern.startswith(os.sep) else ""
    parts = [p for p in pattern.split(os.sep) if p]
    out: dict[str, None] = {}
    _glob_below(base, parts, out)
    return list(out)


def _glob_below(base: str, parts: list[str], out: dict[str, None]) -> None:
    import fnmatch

    def join(name: str) -> str:
        return os.path.join(base, name) if base else name

    def entries() -> list[os.DirEntry[str]]:
        try:
            with os.scandir(base or os.curdir) as it:
                return list(it)
        except OSError:
            return []

    if not parts:
        if base:
            out[base] = None
        return
    head, rest = parts[0], parts[1:]
    if head == "**":
        _glob_below(base, rest, out)  # no directory at all
        for e in entries():
            if e.name.startswith("."):
                continue
            if e.is_dir(follow_symlinks=False):
                _glob_below(join(e.name), parts, out)
            elif not rest:  # a last "**" matches files too
                out[join(e.name)] = None
    elif glob.has_magic(head):
        for e in entries():
            if fnmatch.fnmatchcase(e.name, head) and (head.startswith(".") or not e.name.startswith(".")):
                _glob_below(join(e.name), rest, out)
    elif os.path.lexists(join(head)):
        _glob_below(join(head), rest, out)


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
    from encapverify.checker import FileResult
    from encapverify.verdict import Verdict

    if args.brief and args.format != "text":
        from encapverify.errors import UsageError

        raise UsageError(f"--brief shapes the text format only; --format {args.format} has its own layout")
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
    if args.conclusions and args.theory != "corrected":
        err.write("encapverify check: --conclusions scopes the corrected theory's verdict; give --theory corrected with it\n")
        return 2
    names = _args.conclusions_given(args)
    if names:
        render = functools.partial(_scoped_render, names, render)
    results: list[Any] = []
    suggestions: dict[str, list[str]] = {}
    todo = expand(args.paths)
    checked = _check_all([p for p, problem in todo if not problem], args.timeout, args.audit,
                         None if args.evidence else render, args.theory)
    if args.evidence:
        _args.tell_compiles(err)
        checked = {path: _with_evidence(res, args.evidence) for path, res in checked.items()}
        if render is not None:
            checked = {path: render(res) for path, res in checked.items()}
    for path, problem in todo:
        if problem:
            bad = FileResult(path, None, error=f"{path}: {problem}")
            results.append(render(bad) if render else bad)
            continue
        res = checked[path]
        results.append(res)
        if args.suggest and res.verdict == Verdict.VIOLATED:
            suggestions[path] = _suggest(params_mod.load(path), args.theory, args.timeout)

    if args.format == "json":
        _write_bytes(out, join_json(results, suggestions if args.suggest else None))
    elif args.format == "junit":
        out.write(render_junit(results, args.audit))
    elif args.format == "github":
        out.write(render_github(results, args.audit))
    else:
        render_text(results, suggestions, out, args.audit, args.brief)
    for r in results:   # bad input goes to standard error in every format (the text report leaves it out)
        if r.error:
            err.write(shown(r.error) + "\n")
    return exit_status(results)


def _with_evidence(res: Any, episodes: int) -> Any:
    """``res`` with quick simulated episodes of its file beside the verdict (files that could
    not be read, and records stopped by an internal error, get none; a file the simulator refuses
    gets the reason instead)."""
    if res.error is not None or res.verdict is None:
        return res
    from encapverify import params as params_mod
    from encapverify.errors import ParamError
    from encapverify.evidence import NoEvidence, gather

    prm = params_mod.load(res.path)
    try:
        return replace(res, evidence=gather(prm, episodes))
    except ParamError as exc:   # one file the simulator refuses never stops the others' records
        return replace(res, evidence=NoEvidence((f"{exc.key}: " if exc.key else "") + exc.detail))


def evidence_lines(r: Any) -> list[str]:
    """The evidence line of a file, and the shortfall line when it is far below the promise."""
    from encapverify.verdict import Verdict

    if getattr(r, "evidence", None) is None:
        return []
    lines = [r.evidence.text()]
    # a verdict scoped to theorems that are not liveness promises no encapsulation
    promised = r.verdict == Verdict.HOLDS and (not getattr(r, "scope", ()) or "liveness" in r.scope)
    short = r.evidence.shortfall(promised)
    if short:
        lines.append(short)
    return lines


@dataclass(frozen=True)
class Rendered:
    """One file's part of a report, already written where the file was checked, with what
    the exit status and the report's totals need (``counts``: JUnit tests, failures, errors,
    skipped)."""

    path: str
    verdict: Any
    error: str | None
    text: str | bytes
    counts: tuple[int, int, int, int] = (0, 0, 0, 0)
    internal: bool = False
    """``error`` is an internal error (a bug), not bad input."""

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
"""Batches at least this large are checked by one worker per core (up to 8); smaller ones by one."""
STOP_GRACE = 1.0
"""Seconds a decision stopped at its time bound has to report what it decided before it is killed."""
MEMORY_LIMIT = 4 * 2**30
"""Bytes of address space one worker may add to what it starts with (its decisions beyond it
are ``unknown``: the memory bound was reached)."""
PAUSE_LIMIT = 120.0
"""Seconds a worker may spend loading the computer algebra libraries, outside the time bound."""


def check_file(path: str, timeout: float, audit: bool = False, theory: str = "paper", progress: Any = None,
               loading: Callable[[bool], None] | None = None) -> object:
    """Load and check one file; bad input becomes a result with ``error`` set. ``progress`` is
    told what is decided (:class:`encapverify.checker.Progress`); ``loading(True)`` and
    ``loading(False)`` frame the first loading of the computer algebra a signal-law expression
    needs, which is not part of the file's decision."""
    from encapverify import params as params_mod
    from encapverify.checker import FileResult, check_params
    from encapverify.errors import ParamError

    try:
        prm = params_mod.load(path)
    except ParamError as exc:
        return FileResult(path, None, error=str(exc))
    if loading is not None and "sympy" not in sys.modules and _has_expression(prm):
        loading(True)
        import mpmath.ctx_iv  # noqa: F401
        import sympy  # noqa: F401

        loading(False)
    return check_params(prm, timeout=timeout, audit=audit, theory=theory, progress=progress)


def _has_expression(prm: Any) -> bool:
    laws = (prm.robot.signal, prm.environment.signal, *(t.signal for t in prm.targets))
    return any(law.law == "expression" for law in laws)


def _check_all(paths: list[str], timeout: float, audit: bool = False, render: Callable[[Any], Any] | None = None,
               theory: str = "paper") -> dict:
    """Each path's result (or ``render`` of it, computed where the file is checked).

    Every file is decided in a worker process that is stopped at the file's time bound
    (``timeout`` seconds, :func:`_supervise`), so that no file can hang the run, exhaust its
    memory or take the other files' records with it. Without ``fork`` (not on Linux or macOS)
    the files are decided here, bounded by the solvers' own limits only."""
    import multiprocessing

    unique = list(dict.fromkeys(paths))
    if not unique:
        return {}
    with _batch_gc():
        if "fork" not in multiprocessing.get_all_start_methods():
            return dict(zip(unique, _check_chunk(unique, timeout, audit, render, theory), strict=True))
        workers = 1 if len(unique) < PARALLEL_FROM else max(1, min(_cores(), 8))
        return _supervise(unique, workers, timeout, audit, render, theory)


def _check_chunk(paths: list[str], timeout: float, audit: bool, render: Callable[[Any], Any] | None = None,
                 theory: str = "paper") -> list:
    """:func:`check_file` (then ``render``) for each path, in this process; then the young
    objects are swept for cycles, which keeps memory bounded while :func:`_batch_gc` holds
    automatic collection off."""
    out = [check_file(p, timeout, audit, theory) for p in paths]
    if render is not None:
        out = [render(r) for r in out]
    if not gc.isenabled():
        gc.collect(0)
    return out


class _Stop(BaseException):
    """Raised in a worker when its file reaches the time bound (a ``BaseException``, so that no
    ``except Exception`` of a library swallows it)."""


@dataclass
class _Slot:
    """A worker process, the file it is deciding and when that file's time is up."""

    proc: Any
    conn: Any
    path: str | None = None
    deadline: float = 0.0
    paused: float | None = None
    kill_at: float | None = None


def _supervise(paths: list[str], workers: int, timeout: float, audit: bool, render: Callable[[Any], Any] | None,
               theory: str) -> dict:
    """Decide ``paths`` in ``workers`` forked processes, each handed one file at a time.

    A file still undecided ``timeout`` seconds after it was handed over is told to stop; it
    reports what it decided (the rest is ``unknown``: the time bound was reached), or after
    :data:`STOP_GRACE` seconds it is killed and every check is ``unknown``. A worker that runs
    out of memory reports the same way. A worker that fails (an internal error) or dies takes
    only its file's record with it: that record is an internal error, and a new worker takes
    the next file."""
    import multiprocessing
    import signal
    import time
    from collections import deque
    from multiprocessing.connection import wait

    import encapverify.checker  # noqa: F401 - loaded once here, inherited by every worker
    import encapverify.placement  # noqa: F401

    ctx = multiprocessing.get_context("fork")
    # the handler of the stop signal is set before the workers fork, so that none can be killed
    # by a signal that arrives before it would have set its own
    try:
        previous = signal.signal(signal.SIGUSR1, _on_stop)
    except ValueError:  # not the main thread: each worker sets it when it starts
        previous = None
    pending = deque(paths)
    results: dict[str, Any] = {}
    slots: list[_Slot] = []

    def start() -> _Slot:
        here, there = ctx.Pipe()
        proc = ctx.Process(target=_worker, args=(there, timeout, audit, render, theory), daemon=True)
        proc.start()
        there.close()
        # a signal that reached the new process before the interpreter had finished forking
        # would be lost: its first file is handed over once it says it is ready
        if here.poll(PAUSE_LIMIT):
            with contextlib.suppress(EOFError, OSError):
                here.recv()
        return _Slot(proc, here)

    def feed(slot: _Slot) -> None:
        slot.path, slot.paused, slot.kill_at = None, None, None
        if pending:
            slot.path = pending.popleft()
            slot.deadline = time.monotonic() + timeout
            try:
                slot.conn.send(slot.path)
            except OSError:  # the worker is gone: its next message is the end of its pipe
                pass

    def retire(slot: _Slot) -> None:
        slots.remove(slot)
        slot.conn.close()
        slot.proc.join(1.0)
        if slot.proc.is_alive():
            slot.proc.kill()
            slot.proc.join()

    def record(path: str, res: Any, internal: bool = False) -> None:
        out = render(res) if render is not None else res
        if internal and isinstance(out, Rendered):
            out = replace(out, internal=True)
        results[path] = out

    try:
        while pending or any(s.path is not None for s in slots):
            while len(slots) < workers and pending:
                slot = start()
                slots.append(slot)
                feed(slot)
            busy = [s for s in slots if s.path is not None]
            now = time.monotonic()
            due = [s.kill_at if s.kill_at is not None else (s.paused + PAUSE_LIMIT if s.paused is not None else s.deadline)
                   for s in busy]
            for conn in wait([s.conn for s in busy], timeout=max(0.0, min(due) - now) if due else None):
                slot = next(s for s in busy if s.conn is conn)
                path = slot.path
                assert path is not None
                try:
                    msg: Any = slot.conn.recv()
                except (EOFError, OSError):
                    slot.proc.join(1.0)
                    code = slot.proc.exitcode
                    how = f"killed by signal {-code}" if code is not None and code < 0 else f"exit status {code}"
                    record(path, _internal_result(path, f"the worker deciding it ended unexpectedly ({how})"), True)
                    retire(slot)
                    continue
                kind = msg[0]
                if kind == "loading":
                    slot.paused = time.monotonic()
                elif kind == "loaded":
                    if slot.paused is not None:
                        slot.deadline += time.monotonic() - slot.paused
                    slot.paused = None
                elif kind == "done":
                    results[path] = msg[1]
                    if slot.kill_at is None:
                        feed(slot)
                    else:  # told to stop as it finished: the stop may still be on its way
                        slot.path = None
                        retire(slot)
                elif kind == "stopped":
                    record(path, _stopped_result(path, msg[2], msg[1], timeout, theory, audit))
                    slot.path = None
                    retire(slot)
                else:  # "crashed": an internal error while deciding this file
                    record(path, _internal_result(path, msg[1]), True)
                    slot.path = None
                    retire(slot)
            now = time.monotonic()
            for slot in [s for s in slots if s.path is not None]:
                if slot.kill_at is not None and now >= slot.kill_at:
                    from encapverify.checker import Progress

                    assert slot.path is not None
                    record(slot.path, _stopped_result(slot.path, Progress(), "killed", timeout, theory, audit))
                    slot.path = None
                    retire(slot)
                elif slot.kill_at is None and slot.paused is None and now >= slot.deadline:
                    os.kill(slot.proc.pid, signal.SIGUSR1)
                    slot.kill_at = now + STOP_GRACE
                elif slot.paused is not None and now >= slot.paused + PAUSE_LIMIT:
                    slot.proc.kill()  # loading never finished: seen as an ended worker next time round
    finally:
        for slot in list(slots):
            if slot.path is None and slot.proc.is_alive():
                with contextlib.suppress(OSError):
                    slot.conn.send(None)
            else:
                slot.proc.kill()
            retire(slot)
        if previous is not None:
            signal.signal(signal.SIGUSR1, previous)
    return results


_BUSY = [False, False]
"""In a worker: whether a file is being decided, and whether a stop came while none was (it
then stops the file as soon as it starts)."""


def _on_stop(signum: int, frame: Any) -> None:
    if _BUSY[0]:
        raise _Stop
    _BUSY[1] = True


def _worker(conn: Any, timeout: float, audit: bool, render: Callable[[Any], Any] | None, theory: str) -> None:
    """A worker: decides the files it is sent, one at a time, until it is sent ``None``.

    It stops a file when told to (``SIGUSR1``, at the file's time bound) and when its memory
    bound is reached, reporting what it decided, and then ends; so it does after an internal
    error, which it reports. Interrupts (``SIGINT``) are left to the supervisor."""
    import signal
    import traceback
    from dataclasses import replace as copy

    from encapverify.checker import Progress

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGUSR1, _on_stop)
    _limit_memory(MEMORY_LIMIT)
    busy = _BUSY
    conn.send(("ready",))

    def loading(start: bool) -> None:
        conn.send(("loading",) if start else ("loaded",))

    while True:
        try:
            path = conn.recv()
        except (EOFError, OSError):
            return
        if path is None:
            return
        progress = Progress()
        why = ""
        busy[0] = True
        try:
            if busy[1]:
                raise _Stop
            res = check_file(path, timeout, audit, theory, progress, loading)
            out = render(res) if render is not None else res
            busy[0] = False
            conn.send(("done", out))
        except _Stop:
            why = "time"
        except MemoryError:
            why = "memory"
        except Exception as exc:  # an internal error: this file's record says so
            busy[0] = False
            if _debug():
                traceback.print_exc()
            conn.send(("crashed", f"{type(exc).__name__}: {exc}"))
            return
        finally:
            busy[0] = False
        if why:
            progress.done = [(section, copy(c, witness=None)) for section, c in progress.done]
            conn.send(("stopped", why, progress))
            return
        if not gc.isenabled():
            gc.collect(0)


def _limit_memory(extra: int) -> None:
    """Cap this process's address space at its present size plus ``extra`` bytes (where the
    system allows it): an allocation beyond raises ``MemoryError`` instead of exhausting the
    machine."""
    try:
        import resource

        with open("/proc/self/status") as fh:
            size = next(int(line.split()[1]) * 1024 for line in fh if line.startswith("VmSize:"))
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        want = size + extra
        if hard != resource.RLIM_INFINITY:
            want = min(want, hard)
        if soft == resource.RLIM_INFINITY or want < soft:
            resource.setrlimit(resource.RLIMIT_AS, (want, hard))
    except (ImportError, OSError, ValueError, StopIteration):
        pass


def _debug() -> bool:
    return os.environ.get("ENCAPVERIFY_DEBUG", "") not in ("", "0")


def _stopped_result(path: str, progress: Any, why: str, timeout: float, theory: str, audit: bool) -> Any:
    """The record of a file whose decision was stopped at its time bound or memory bound."""
    from encapverify.checker import undecided_result

    if why == "memory":
        size = f"{MEMORY_LIMIT // 2**30} GiB" if MEMORY_LIMIT % 2**30 == 0 else f"{MEMORY_LIMIT // 2**20} MiB"
        text = f"the memory bound ({size}) was reached"
        repair = "simplify the file (a simpler signal law, fewer vertices or robots)"
    else:
        text = f"the time bound of {timeout:g} s (--timeout) was reached"
        repair = f"allow more time with --timeout (now {timeout:g} s), or simplify the file"
    if why == "killed":
        text += f"; the decision did not stop within {STOP_GRACE:g} s of it and was ended, so nothing it decided is known"
    elif progress.plan is None:
        text += " before the file was read"
    return undecided_result(path, progress, text, repair, theory, audit)


def _internal_result(path: str, what: str) -> Any:
    from encapverify.checker import FileResult

    return FileResult(path, None, error=f"{path}: internal error ({what}); please report it with this file "
                                        "(ENCAPVERIFY_DEBUG=1 shows the traceback)", internal=True)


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
    """70 when a file's check failed by an internal error, else 2 on bad input, else 1 on a
    violation, else 3 on an unknown, else 0 (docs/interface.md section 3)."""
    from encapverify.verdict import Verdict

    if any(getattr(r, "internal", False) for r in results):
        return 70
    if any(r.error for r in results):
        return 2
    worst = Verdict.worst(r.verdict for r in results)
    return worst.exit_code


def _suggest(prm: Any, theory: str = "paper", timeout: float = 10.0) -> list[str]:
    from encapverify import synth

    return [s.text() for s in synth.suggest(prm, theory=theory, timeout=timeout)]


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
        return ""   # written to standard error by run()
    console.print(theory_line(r), markup=False, highlight=False, soft_wrap=True)
    for line in evidence_lines(r):
        console.print(line, markup=False, highlight=False, soft_wrap=True)
    summary = verdict_counts(r, strict)
    table = Table(title=rich_escape(shown(r.path)) + f": {r.verdict} ({summary})", title_justify="left", show_lines=False)
    table.add_column("check", no_wrap=True)
    table.add_column("paper", no_wrap=True)
    table.add_column("verdict", no_wrap=True)
    table.add_column("margin", justify="right", no_wrap=True)
    table.add_column("why", overflow="fold")
    for c in r.checks:
        v = str(c.verdict)
        table.add_row(c.id, rich_escape(c.paper), f"[{style[v]}]{v}[/]", _margin(c.margin), rich_escape(c.message + _not_counted(r, c, strict)))
    console.print(table)
    bad = [c for c in r.checks if c.repair]
    if bad:
        console.print("What to change:")
        for c in bad:
            console.print(f"  [{style[str(c.verdict)]}]{c.id}[/]{rich_escape(_not_counted(r, c, strict) + ': ' + c.repair)}")
    for s in suggestions:
        console.print(f"  suggestion: {rich_escape(s)}")
    scope = getattr(r, "scope", ())
    if r.audit:
        head = "Corrected premises (docs/audit.md" + ("; counted, --audit)" if strict else "; not counted without --audit)")
        if r.theory == "corrected":
            head = "Corrected premises (docs/audit.md; " + ("counted where --conclusions needs them)" if scope else "counted)")
        console.print(head + ":")
        for c in r.audit:
            v = str(c.verdict)
            console.print(f"  [{style[v]}]{v:8}[/] {c.id} {rich_escape(f'({c.paper}){_not_counted(r, c, strict)}: {c.message}')}")
            if _to_change(c):
                console.print(f"           what to change: {rich_escape(c.repair)}")
    if r.corrected:
        head = "counted" if r.theory == "corrected" else "not counted without --theory corrected"
        if scope and r.theory == "corrected":
            head = "counted where --conclusions needs them"
        console.print(f"Corrected theory (docs/theory.md; {head}):")
        for c in r.corrected:
            v = str(c.verdict)
            console.print(f"  [{style[v]}]{v:8}[/] {c.id}{rich_escape(_not_counted(r, c, strict) + ': ' + c.message)}")
            if _to_change(c):
                console.print(f"           what to change: {rich_escape(c.repair)}")
    return buf.getvalue()


def _not_counted(r: Any, c: Any, strict: bool) -> str:
    """`` (not counted: outside --conclusions)`` for a check a scoped corrected verdict leaves out."""
    return " (not counted: outside --conclusions)" if getattr(r, "scope", ()) and not counted(r, c, strict) else ""


def _to_change(c: Any) -> bool:
    """Whether a check of the audit or the corrected theory has a change to show: it does not hold
    and is a premise (an open link of the corrected chain has none; the theory line names it)."""
    return str(c.verdict) != "holds" and bool(c.repair) and not c.id.startswith("corrected.open.")


def theory_line(r: Any) -> str:
    """Both theories' verdicts in one sentence, the one the exit status follows first."""
    from encapverify.checker import counted_by_scope

    scope = tuple(getattr(r, "scope", ()))
    names = {"paper": "the paper's premises", "corrected": "the whole corrected theory" if scope else "the corrected theory"}
    rows = [(name, str(v), False) for name, v in sorted(r.verdicts, key=lambda nv: nv[0] != r.theory)]
    if scope:
        rows.insert(0, ("scope", str(r.scope_verdict), True))
        names["scope"] = f"the corrected theory's {', '.join(scope)} (--conclusions)"
    parts = []
    for name, v, scoped_row in rows:
        why = ""
        if name in ("corrected", "scope") and v != "holds":
            def mine(cid: str, scoped_row: bool = scoped_row) -> bool:
                return not scoped_row or counted_by_scope(r, cid)
            bad = [c.id for c in (*r.checks, *r.audit, *r.corrected) if str(c.verdict) == "violated" and mine(c.id)]
            opened = [c.id.removeprefix("corrected.open.") for c in r.corrected
                      if c.id.startswith("corrected.open.") and mine(c.id)]
            why = "; ".join(x for x in (f"violated {', '.join(bad)}" if bad else "",
                                         f"open links {', '.join(opened)}" if opened else "") if x)
            why = f": {why}" if why else ""
        parts.append(f"{v} under {names[name]}{why}")
    from encapverify.verdict import Verdict

    paper = dict(r.verdicts).get("paper")
    if r.theory == "paper" and paper is not None and r.verdict != paper:
        # --audit counts the audit's premises towards the verdict, which the paper's alone do not decide
        off = [c.id for c in r.audit if Verdict.worst((c.verdict, paper)) != paper]   # the audit checks worse than the paper's verdict
        parts.insert(0, f"{r.verdict} with --audit's corrected premises ({', '.join(map(str, off))})")
    return "; ".join(parts)


def brief_block(r: Any, suggestions: list[str], strict: bool) -> str:
    """One file in a line (its verdict and how many checks have each verdict), then every
    check that does not hold with what to change: the paper's, the audit's and the corrected
    theory's premises (its open links are named in the theory line)."""
    if r.error:
        return ""   # written to standard error by run()
    lines = [f"{shown(r.path)}: {r.verdict} ({verdict_counts(r, strict)})", f"  {theory_line(r)}"]
    lines += [f"  {line}" for line in evidence_lines(r)]
    for c in r.checks:
        if str(c.verdict) != "holds":
            lines.append(f"  {c.verdict} {c.id} ({c.paper}){_not_counted(r, c, strict)}: {c.repair or c.message}")
    lines.extend(f"  suggestion: {s}" for s in suggestions)
    for c in r.audit:
        if str(c.verdict) != "holds":
            how = "counted" if counted(r, c, strict) else "not counted without --audit"
            if r.theory == "corrected" and not counted(r, c, strict):
                how = "not counted: outside --conclusions"
            lines.append(f"  {c.verdict} {c.id} ({c.paper}; {how}): {c.repair or c.message}")
    for c in r.corrected:
        if _to_change(c):
            how = "counted" if counted(r, c, strict) else "not counted without --theory corrected"
            if r.theory == "corrected" and not counted(r, c, strict):
                how = "not counted: outside --conclusions"
            lines.append(f"  {c.verdict} {c.id} ({c.paper}; {how}): {c.repair}")
    return "\n".join(lines) + "\n"


def _text_record(res: Any, strict: bool, look: TextLook, brief: bool = False) -> Rendered:
    text = brief_block(res, [], strict) if brief else text_block(res, [], strict, look)
    return Rendered(res.path, res.verdict, res.error, text)


def verdict_counts(r: Any, strict: bool) -> str:
    """How many of the checks the verdict counts have each verdict (``17 holds, 1 violated``):
    the paper's, and the ``audit.*`` ones with ``--audit`` or the corrected theory's too under it."""
    counts: dict[str, int] = {}
    for c in _cases(r, strict):
        counts[str(c.verdict)] = counts.get(str(c.verdict), 0) + 1
    return ", ".join(f"{n} {v}" for v, n in sorted(counts.items()))


def _cases(r: Any, strict: bool) -> tuple:
    return tuple(c for c in (*r.checks, *r.audit, *r.corrected) if counted(r, c, strict))


def counted(r: Any, c: Any, strict: bool) -> bool:
    """Whether the verdict of ``r`` counts its check ``c``: under the paper's theory the paper's
    premises, and the audit's with ``strict`` (``--audit``); under the corrected theory every
    check, or with ``--conclusions`` those of the chosen theorems (:func:`checker.counted_by_scope`)."""
    from encapverify.checker import counted_by_scope

    if r.theory == "corrected":
        return counted_by_scope(r, c.id)
    # the sections are told apart by their ids' theory (premises.Premise.id), in constant time: a
    # file with thousands of targets has thousands of checks, each asked about
    if c.id.startswith("audit."):
        return strict
    return not c.id.startswith("corrected.")


def render_junit(results: list, strict: bool = False) -> str:
    """JUnit XML: one test suite per file, one test case per check (``audit.*`` ones with ``--audit``)."""
    blocks = [r if isinstance(r, Rendered) else junit_block(r, strict) for r in results]
    total, fails, errors, skipped = (sum(b.counts[k] for b in blocks) for k in range(4))
    skip = f' skipped="{skipped}"' if skipped else ""
    head = (f'<?xml version="1.0" encoding="UTF-8"?>\n<testsuites name="encapverify" tests="{total}" failures="{fails}" '
            f'errors="{errors}"{skip}>\n')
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
        return Rendered(r.path, r.verdict, r.error, "\n".join(lines) + "\n", (1, 0, 1, 0))
    cases = _cases(r, strict)
    # under --conclusions the checks left out are skipped test cases: still reported, never failing
    skipped = tuple(c for c in (*r.checks, *r.audit, *r.corrected) if getattr(r, "scope", ()) and not counted(r, c, strict))
    f = sum(1 for c in cases if str(c.verdict) == "violated")
    e = sum(1 for c in cases if str(c.verdict) == "unknown")
    skip = f' skipped="{len(skipped)}"' if skipped else ""
    lines.append(f'  <testsuite name={quoteattr(shown(r.path))} tests="{len(cases) + len(skipped)}" failures="{f}" errors="{e}"{skip}>')
    for c in (*cases, *skipped):
        lines.append(f'    <testcase classname={quoteattr(shown(r.path))} name={quoteattr(c.id)}>')
        text = f"{c.paper}: {c.message}" + (f"\nrepair: {c.repair}" if c.repair else "")
        if any(c is k for k in skipped):
            lines.append(f'      <skipped message="not counted: outside --conclusions">{escape(str(c.verdict) + " - " + text)}</skipped>')
        elif str(c.verdict) == "violated":
            lines.append(f'      <failure message={quoteattr(c.repair or c.message)} type="violated">{escape(text)}</failure>')
        elif str(c.verdict) == "unknown":
            lines.append(f'      <error message={quoteattr(c.message)} type="unknown">{escape(text)}</error>')
        else:
            lines.append(f"      <system-out>{escape(text)}</system-out>")
        lines.append("    </testcase>")
    lines.append("  </testsuite>")
    return Rendered(r.path, r.verdict, r.error, "\n".join(lines) + "\n", (max(1, len(cases) + len(skipped)), f, e, len(skipped)))


def rich_escape(text: str) -> str:
    """``text`` with rich's markup brackets escaped (a file named ``[bold]x.toml`` is shown as is)."""
    from rich.markup import escape

    return escape(text)


def shown(text: str) -> str:
    """``text`` with every control character (ESC, NUL, newline, ...) written as an escape, so a
    file name can neither drive the terminal nor start a line of its own."""
    return CONTROL.sub(lambda m: "\\n" if m.group() == "\n" else f"\\x{ord(m.group()):02x}", text)


def _gh(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _gh_prop(text: str) -> str:
    return _gh(text).replace(":", "%3A").replace(",", "%2C")


def render_github(results: list, strict: bool = False) -> str:
    """GitHub Actions workflow commands: an annotation per violated or unknown check.

    Corrected premises (``audit.*``) annotate as warnings unless ``strict`` (``--audit``)."""
    return "".join((r if isinstance(r, Rendered) else github_block(r, strict)).as_str() for r in results)


_CHECK_KEYS = {
    "model.geometry": "environment",
    "assumption1.target_separation": "targets",
    "assumption3.monotone.robot": "robot.signal",
    "assumption3.monotone.boundary": "environment.signal",
    "problem.robot_count": "swarm.count",
    "safety.influence.robot": "robot.beta",
    "safety.influence.boundary": "environment.beta",
    "safety.initial_clearance": "swarm.initial",
    "deadlock.placement": "swarm.count",
    "deadlock.beta_r_lower": "robot.beta",
    "deadlock.beta_r_upper": "robot.beta",
    "deadlock.d_max": "robot.d_max",
}
"""The parameter-file key each check is about (what a GitHub annotation points at)."""
_TARGET_CHECK_KEYS = {"liveness.capacity.": "required", "liveness.annulus.": "r_encap",
                      "audit.liveness.capacity.": "required", "audit.liveness.annulus.": "r_encap"}


def check_key(params: Any, check_id: str) -> str | None:
    """The key of ``params`` (as validation messages name keys) that check ``check_id`` is about:
    ``robot.d_max`` for ``deadlock.d_max``, ``targets[1].r_encap`` (or ``target_defaults.r_encap``
    when the target takes it from there) for ``liveness.annulus.t2``; ``None`` when none is."""
    given: frozenset[str] = getattr(params, "given", frozenset())

    def of_target(i: int, key: str) -> str:
        return f"targets[{i}].{key}" if f"targets[{i}].{key}" in given else f"target_defaults.{key}"

    if check_id in _CHECK_KEYS:
        return _CHECK_KEYS[check_id]
    if check_id == "deadlock.sensor_count":
        return "robot.sensors" if params.robot.symmetric else "robot.sensor_angles_deg"
    if check_id in ("assumption3.monotone.target", "safety.influence.target"):
        return of_target(0, "signal" if check_id.startswith("assumption3") else "beta")
    for prefix, key in _TARGET_CHECK_KEYS.items():
        if check_id.startswith(prefix):
            names = [t.name for t in params.targets]
            name = check_id[len(prefix):]
            return of_target(names.index(name), key) if name in names else None
    return None


def _key_lines_of(path: str) -> Callable[[str], int | None]:
    """The TOML line of the key each check id of the file at ``path`` is about (``None`` when the
    file no longer reads or the check is about no single key)."""
    from encapverify import params as params_mod
    from encapverify.errors import ParamError

    try:
        prm = params_mod.load(path)
    except (ParamError, OSError):
        return lambda check_id: None

    def line(check_id: str) -> int | None:
        key = check_key(prm, check_id)
        return None if key is None else params_mod.key_line(prm.source_text, key)

    return line


def github_block(r: Any, strict: bool) -> Rendered:
    """One file's annotations and its verdict line."""
    lines = []
    if r.error:
        line = ""
        m = re.match(re.escape(r.path) + r":(\d+):", r.error) or re.match(r"^[^:]+:(\d+):", r.error)
        if m:
            line = f",line={m.group(1)}"
        lines.append(f"::error file={_gh_prop(shown(r.path))}{line},title=encapverify bad input::{_gh(shown(r.error))}")
        lines.append(f"{shown(r.path)}: error")   # the verdict JSON gives bad input
        return Rendered(r.path, r.verdict, r.error, "\n".join(lines) + "\n")
    corrected = r.theory == "corrected"
    where = _key_lines_of(r.path)
    for c in (*r.checks, *r.audit, *(r.corrected if corrected else ())):
        v = str(c.verdict)
        level = "error" if counted(r, c, strict) and v == "violated" else "warning"
        if v not in ("violated", "unknown"):
            continue
        at = where(c.id)
        line = f",line={at}" if at is not None else ""
        if v == "violated":
            lines.append(f"::{level} file={_gh_prop(shown(r.path))}{line},title={_gh_prop(c.id + ' (' + c.paper + ')')}::{_gh(c.repair or c.message)}")
        else:
            lines.append(f"::warning file={_gh_prop(shown(r.path))}{line},title={_gh_prop(c.id + ' (' + c.paper + ')')}::{_gh(c.message)}")
    ev = evidence_lines(r)
    if len(ev) > 1:   # far below the promise: a notice on the file
        lines.append(f"::notice file={_gh_prop(shown(r.path))},title=encapverify evidence::{_gh(ev[1])}")
    lines.append(f"{shown(r.path)}: {r.verdict}" + (f" ({ev[0]})" if ev else ""))
    return Rendered(r.path, r.verdict, r.error, "\n".join(lines) + "\n")
