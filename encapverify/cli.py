"""The ``encapverify`` command line: argument parsing and dispatch.

Each subcommand lives in :mod:`encapverify.commands` as a module with ``configure(parser)``
and ``run(args, out, err) -> int``. Command modules import heavy libraries inside ``run`` so
that ``encapverify check`` starts fast.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import importlib.util
import os
import sys
from typing import TextIO

from encapverify import __version__
from encapverify.errors import EncapverifyError

COMMANDS = {
    "check": "decide every premise of Lemmas V.2, V.3 and V.5 for parameter files",
    "bounds": "derived quantities and the feasible range of each parameter",
    "derive": "rebuild Eqs. 6-18 step by step, each step verified",
    "simulate": "run Algorithm 1 in the reference simulator",
    "falsify": "search the simulator for counterexamples to the lemmas",
    "replay": "replay a saved counterexample exactly",
    "experiment": "reproduce a Section VI experiment",
    "prove": "re-decide the proof obligations in proofs/",
    "synth": "synthesise parameters at an exact optimum under every premise",
    "report": "write a Markdown or PDF proof report",
}

NEEDS: dict[str, tuple[str, ...]] = {
    "simulate": ("sim",), "falsify": ("sim",), "replay": ("sim",), "experiment": ("sim", "report"), "report": ("report",),
}
"""The optional dependency groups (:mod:`encapverify.extras`) each command needs; the others need
only a plain install."""

OPTION_NEEDS: tuple[tuple[str, str], ...] = (
    ("simulate", "sim"), ("falsify", "sim"), ("plot", "report"), ("animate", "report"),
    ("workers", "dask"), ("scheduler", "dask"), ("evidence", "sim"),
)
"""Options that need an optional group when given (``report --simulate``, ``bounds --plot``, ...)."""

EPILOG = """exit status:
  0  every check holds (check), nothing falsified (falsify), command succeeded
  1  some check is violated, or a counterexample was found or replayed
  2  bad input: missing file, TOML syntax, unknown or mistyped key, out-of-range value
  3  some check is unknown (solver time limit) and none violated; falsify: nothing falsified, but no case
     could be drawn for some lemma asked for (the campaign is no evidence for it)
  70 internal error (a bug in encapverify; please report it; ENCAPVERIFY_DEBUG=1 shows the traceback)
  141 the output pipe was closed by its reader (nothing more is written)
"""


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser of every command; with ``only``, the options of that command alone are set up
    (the others keep their one-line help), so a run imports one command module, not all."""
    parser = argparse.ArgumentParser(
        prog="encapverify",
        description="Exact checks of swarm target-encapsulation parameters (Sinhmar, Kress-Gazit).",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"encapverify {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, help_text in COMMANDS.items():
        if importlib.util.find_spec(f"encapverify.commands.{name}") is None:
            continue
        p = sub.add_parser(name, help=help_text, description=help_text, epilog=EPILOG,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        if only is None or name == only:
            module = importlib.import_module(f"encapverify.commands.{name}")
            module.configure(p)
            p.add_argument("--debug", action="store_true",
                           help="show the traceback behind an internal error (exit 70), as ENCAPVERIFY_DEBUG=1 does")
            p.set_defaults(_module=module)
    return parser


def main(argv: list[str] | None = None, out: TextIO | None = None, err: TextIO | None = None) -> int:
    """Run the command line; returns the exit status (see ``EPILOG``)."""
    out = out or sys.stdout
    err = err or sys.stderr
    words = sys.argv[1:] if argv is None else argv
    parser = build_parser(words[0] if words and words[0] in COMMANDS else None)
    try:   # argparse writes its usage errors and --help to the process's streams: these are main's
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits 2 on bad usage, 0 on --help
        return int(exc.code or 0)
    if not getattr(args, "command", None):
        parser.print_help(out)
        return 2
    try:
        _require_extras(args)
        return int(args._module.run(args, out, err))
    except ModuleNotFoundError as exc:
        from encapverify import extras

        extra = extras.for_module(exc.name)
        if extra is None:
            return _internal(args.command, exc, err, args.debug)
        print(f"encapverify {args.command}: needs {exc.name}, which is not installed: run {extras.install_hint((extra,))}",
              file=err)
        return 2
    except EncapverifyError as exc:
        print(f"encapverify {args.command}: {_located(exc)}", file=err)
        return 2
    except KeyboardInterrupt:
        print("encapverify: interrupted", file=err)
        return 130
    except BrokenPipeError:
        # the reader went away (``encapverify check examples/ | head -1``): stop quietly, as Unix tools do
        _silence_stdout()
        return 141
    except Exception as exc:  # a bug: say so in one line rather than with a traceback
        return _internal(args.command, exc, err, args.debug)


def _located(exc: EncapverifyError) -> EncapverifyError:
    """``exc`` with the line of its key in its file, when it names a key of a file on disk but
    no line: the simulator's refusals (a polygon it cannot run, a swarm that does not fit) are
    found on the parameters after the file was read."""
    from encapverify.errors import ParamError
    from encapverify.params import MAX_FILE_BYTES, key_line

    if not isinstance(exc, ParamError) or exc.line is not None or exc.key is None or not os.path.isfile(exc.path):
        return exc
    try:
        with open(exc.path, "rb") as f:
            text = f.read(MAX_FILE_BYTES + 1).decode("utf-8")
    except (OSError, UnicodeDecodeError, ValueError):
        return exc
    line = key_line(text, exc.key) if len(text) <= MAX_FILE_BYTES else None
    return exc if line is None else ParamError(exc.path, exc.key, exc.detail, line)


def _internal(command: str, exc: BaseException, err: TextIO, debug: bool = False) -> int:
    if debug or _debug():
        import traceback

        traceback.print_exception(exc, file=err)
    print(f"encapverify {command}: internal error ({type(exc).__name__}: {exc}); "
          "please report it with the input that caused it (--debug or ENCAPVERIFY_DEBUG=1 shows the traceback)", file=err)
    return 70


def _require_extras(args: argparse.Namespace) -> None:
    """Refuse before any work when the command, or an option given, needs a group not installed."""
    from encapverify import extras

    needed = NEEDS.get(args.command, ())
    if needed:
        extras.require(*needed, what="this command")
    for option, extra in OPTION_NEEDS:
        if getattr(args, option, None) and extra not in needed:
            extras.require(extra, what=f"--{option}")


def _debug() -> bool:
    import os

    return os.environ.get("ENCAPVERIFY_DEBUG", "") not in ("", "0")


def _silence_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush does not fail on the closed pipe."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
