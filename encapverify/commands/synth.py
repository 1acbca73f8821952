"""``encapverify synth``: parameters at an exact optimum under every premise of ``check``
(docs/interface.md section 7; Lemmas V.2, V.3, V.5).

Exit status: 0 a file was synthesised (every check holds in it); 2 bad input; 3 the search used up its
checks (``--checks``, ``SYNTH_CHECKS`` by default) before deciding the optimum.
"""

from __future__ import annotations

import argparse
import json
from typing import Any, TextIO

from encapverify.commands import _args
from encapverify.errors import UsageError
from encapverify.synth import SYNTH_CHECKS


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="the parameter file to start from")
    parser.add_argument("--free", required=True, metavar="KEY[,KEY...]",
                        help="dotted keys the search may change (robot.d_max, target_defaults.r_encap, "
                             "targets.t1.required, robot.sensors, swarm.count, environment.beta, ...)")
    goal = parser.add_mutually_exclusive_group(required=True)
    goal.add_argument("--maximize", metavar="KEY", help="the key to maximise (one of --free)")
    goal.add_argument("--minimize", metavar="KEY", help="the key to minimise (one of --free)")
    parser.add_argument("-o", "--output", metavar="OUT.toml", help="write the synthesised parameter file here")
    parser.add_argument("--format", choices=("text", "json"), default="text")
    parser.add_argument("--timeout", type=_args.seconds, default=10.0,
                        help="the work limit of each check, in seconds, as check --timeout: counts derived from it bound z3 and the half-plane search (it does not bound the search: --checks does)")
    parser.add_argument("--checks", type=_args.count_of("check", "checks"), default=SYNTH_CHECKS, metavar="N",
                        help=f"decide at most N files (default {SYNTH_CHECKS}; exit 3 beyond): the search runs for "
                             "about N times the time of one check")
    parser.add_argument("--theory", choices=("paper", "corrected"), default="paper",
                        help="the premises to meet: the paper's (default) or the corrected theory's (docs/theory.md; "
                             "its open links, which no parameter closes, are left out)")


def synthesised_text(prm: Any, res: Any, header: str) -> str:
    """The synthesised file: the input's text with only the synthesised keys changed (its comments
    and layout kept), or, when the input's text is not at hand or the edit does not read back to
    the synthesised parameters, the whole file written afresh. Either way it reads back exactly."""
    from encapverify import params as P
    from encapverify import tomlwrite

    def same(text: str) -> bool:
        back = P.loads(text, "<synthesised>")
        return (back.robot, back.swarm, back.environment, back.targets) == (
            res.params.robot, res.params.swarm, res.params.environment, res.params.targets)

    if prm.source_text:
        try:
            edited = tomlwrite.edit(prm.source_text, [(k, v) for k, v in res.free_values], header=header)
        except ValueError:
            edited = None
        if edited is not None and same(edited):
            return edited
    text = tomlwrite.dumps(res.params, header=header)
    if not same(text):
        raise AssertionError("the synthesised file does not read back to the same parameters")  # pragma: no cover
    return text


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from encapverify import params as P
    from encapverify import synth
    from encapverify.params import fmt

    if args.output is not None and not args.output.strip():
        raise UsageError("-o/--output: an empty name; give the path of the file to write, or leave the option out")
    names, empty = _args.comma_names(args.free)
    free = list(names)
    if not free:
        raise UsageError("--free: give at least one key")
    if empty:
        raise UsageError(f"--free {args.free!r}: an empty name (a comma at either end or two in a row); "
                         "give keys separated by single commas")
    if args.output:
        from encapverify.outputs import check_output

        check_output(args.output, kind="synthesised parameter file", inputs=(args.file,))
    prm = P.load(args.file)
    sense = "maximize" if args.maximize else "minimize"
    objective = args.maximize or args.minimize
    try:
        res = synth.synthesize(prm, free, objective, sense, timeout=args.timeout, theory=args.theory, checks=args.checks)
    except synth.SearchStopped as exc:
        err.write(f"encapverify synth: {exc}\n")
        return 3
    header = (f"Synthesised by `encapverify synth {args.file} --free {','.join(free)} --{sense} {objective}`.\n"
              f"{objective} = {fmt(res.value)}; optimum {res.optimum}"
              + ("" if res.unbounded else (" (attained)" if res.attained else " (not attained: this file is just inside)"
                                           if res.attained is False else ""))
              + (f"; binding: {', '.join(res.binding)}" if res.binding else ""))
    text = synthesised_text(prm, res, header)
    if args.output:
        from encapverify.outputs import atomic_write_text

        atomic_write_text(args.output, text)
    if args.format == "json":
        json.dump({"objective": objective, "sense": sense, "value": fmt(res.value), "optimum": res.optimum,
                   "optimum_float": res.optimum_float, "attained": res.attained, "unbounded": res.unbounded,
                   "binding": list(res.binding), "condition": res.condition,
                   "free": {k: fmt(v) for k, v in res.free_values}, "output": args.output,
                   "evaluations": res.evaluations}, out, indent=2)
        out.write("\n")
        return 0
    if res.unbounded:
        out.write(f"{objective} is unbounded ({sense}): no premise binds {'up' if sense == 'maximize' else 'down'} to {fmt(res.value)}\n")
    else:
        bound = "a supremum" if sense == "maximize" else "an infimum"
        state = ("attained" if res.attained else f"{bound}, not attained" if res.attained is False
                 else "bracketed")
        out.write(f"{sense} {objective}: optimum {res.optimum} = {synth.float_text(res.optimum_float)} ({state})\n")
        out.write(f"binding: {', '.join(res.binding) or '-'}" + (f" ({res.condition})" if res.condition else "") + "\n")
    out.write("free keys in the file: " + ", ".join(f"{k} = {fmt(v)}" for k, v in res.free_values) + "\n")
    if args.output:
        out.write(f"wrote {args.output}: {synth.holds_phrase(res.params, args.theory)}\n")
    else:
        out.write(text)
    return 0
