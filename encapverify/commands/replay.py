"""``encapverify replay COUNTEREXAMPLE.toml``: rerun a saved counterexample exactly.

docs/interface.md section 5. Exit 1 when the recorded violation happens again, 0 when it does
not, 2 on bad input (including a file without a ``[counterexample]`` table).
"""

from __future__ import annotations

import argparse
import json
from typing import Any, TextIO

from encapverify.commands import _args
from encapverify.errors import UsageError


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="COUNTEREXAMPLE.toml", help="a counterexample file written by `encapverify falsify`")
    p.add_argument("--animate", metavar="OUT.gif", help="write an animation of the replayed episode up to the violation")
    p.add_argument("--format", choices=("text", "json"), default="text", help="output format (default: text)")
    p.add_argument("--kernel", choices=("auto", "numba", "numpy"), default=None,
                   help="simulator implementation; both give identical trajectories (default: auto)")
    _args.add_controller(p)


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    _args.tell_compiles(err)
    from encapverify.falsifier import replay
    from encapverify.falsifier.monitors import PAPER
    from encapverify.falsifier.strategies import violated_premises
    from encapverify.params import load
    from encapverify.theory import attacks

    if args.animate is not None:
        from encapverify.outputs import check_output

        if not args.animate.endswith(".gif"):
            raise UsageError(f"--animate {args.animate}: the file name must end in .gif")
        check_output(args.animate, kind="animation", inputs=(args.file,), option="--animate")
    params = _args.controller_params(load(args.file), args, err)
    kernel = None if args.kernel in (None, "auto") else args.kernel
    res = replay(params, kernel=kernel)
    # a counterexample of the corrected preset was drawn inside the premises of the corrected
    # conclusions its lemma attacks too (those of falsify --conclusions, when it recorded them)
    failing = sorted(violated_premises(params, corrected=params.controller.preset == "corrected",
                                       conclusions=attacks(res.lemma, res.recorded.get("conclusions", ()))))
    if args.animate:
        _args.save_gif(params, res.trace, 0, args.animate)
    if args.format == "json":
        payload = res.to_json()
        payload["failing_premises"] = failing
        json.dump(payload, out, indent=1, allow_nan=False)
        out.write("\n")
    else:
        rec = res.recorded
        lines = [f"replay {res.path}: {PAPER[res.lemma]} ({res.lemma}), seed {rec['seed']}, episode {rec['episode']}, "
                 f"{params.simulation.steps} steps, {params.swarm.count} robots"]
        lines.append("premises: " + ("every check holds" if not failing else "failing: " + ", ".join(failing)))
        lines.append(f"recorded: step {rec['step']}, robots {list(rec.get('robots', []))}: {rec.get('what', '')}")
        lines.append("result: " + result_text(res))
        lines.append("")
        lines.extend(res.narrative)
        if args.animate:
            lines.append(f"animation written to {args.animate}")
        out.write("\n".join(lines) + "\n")
    return 1 if res.recurs else 0


def result_text(res: Any) -> str:
    """What the replay shows, against the record (docs/interface.md section 5.3)."""
    if res.status == "exact":
        return ("the violation recurs exactly (the file's parameters and start are those recorded; "
                "same step, robots and source, margin equal to 1e-12 relative)")
    if res.status == "unconfirmed":
        return ("the violation recurs with the recorded step, robots and margin, but the record cannot be confirmed "
                "exactly: the file has no counterexample.params_sha256 (it was written by an earlier encapverify), so "
                "nothing shows that its parameters and start are those the violation was found with")
    if res.status == "differs":
        return f"a {res.lemma} violation recurs, differs from the record: " + "; ".join(res.differences)
    tail = f" ({'; '.join(res.differences)})" if res.differences else ""
    return f"the violation does not recur (the {res.lemma} monitor finds nothing){tail}"
