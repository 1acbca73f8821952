"""``encapverify report FILE -o OUT.pdf|OUT.md``: a proof report of one parameter file."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TextIO

from encapverify.commands import _args

NOTE = """The report gives the parameters with units, every derived quantity in closed form
and decimal, every check with its verdict, margin, paper reference and the derivation chain
of its bound, the proof obligations each lemma rests on, and the design plots. It opens with
a one-page summary: both verdicts, every premise with its margin, and what to change. OUT.md
writes its figures into OUT_files/ beside it; OUT.pdf is typeset by Typst. Exit status: 0 when
the report was written (whatever the verdict; use `encapverify check` to gate), 2 on bad input."""



def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("path", metavar="FILE", help="a parameter file")
    p.add_argument("-o", "--output", required=True, metavar="OUT", help="OUT.pdf (Typst) or OUT.md (Markdown, figures in OUT_files/)")
    p.add_argument("--simulate", type=_args.count_of("episode", "episodes"), metavar="EPISODES",
                   help="add a simulation of EPISODES episodes: success rate, times, collisions by kind, a trajectory figure")
    p.add_argument("--falsify", type=_args.seconds, metavar="SECONDS",
                   help="add a falsification campaign of SECONDS seconds and any counterexample")
    p.add_argument("--timeout", type=_args.seconds, default=10.0, metavar="SECONDS", help="wall-clock limit per solver call")
    _args.add_controller(p)
    p.description = (p.description or "") + ". " + NOTE


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    if args.simulate or args.falsify:
        _args.tell_compiles(err)
    import encapverify.reporting as report

    command = f"encapverify report {args.path} -o {args.output}"
    if args.simulate:
        command += f" --simulate {args.simulate}"
    if args.falsify:
        command += f" --falsify {args.falsify:g}"
    if args.controller:
        command += f" --controller {args.controller}"
    from dataclasses import replace

    from encapverify.commands._progress import bar
    from encapverify.reporting.model import stages

    opts = report.Options(simulate=args.simulate, falsify=args.falsify, timeout=args.timeout, command=command)
    parts = stages(opts)
    with bar(err, "report", len(parts) + 1, "parts") as b:
        def built(part: str) -> None:
            nxt = parts.index(part) + 1
            b.advance(1, f"{part} done; now {parts[nxt] if nxt < len(parts) else 'typesetting'}")

        written = report.write(args.path, Path(args.output), replace(opts, progress=built),
                               prepare=lambda params: _args.controller_params(params, args, err))
        b.advance(1, "written")
    for w in written:
        out.write(f"wrote {w}\n")
    return 0
