"""``encapverify replay COUNTEREXAMPLE.toml``: rerun a saved counterexample exactly.

docs/interface.md section 5. Exit 1 when the recorded violation happens again, 0 when it does
not, 2 on bad input (including a file without a ``[counterexample]`` table).
"""

from __future__ import annotations

import argparse
import json
from typing import TextIO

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
    from encapverify.check import check_params
    from encapverify.falsify import replay
    from encapverify.falsify.monitors import PAPER
    from encapverify.params import load
    from encapverify.verdict import Verdict

    if args.animate is not None and not args.animate.endswith(".gif"):
        raise UsageError(f"--animate {args.animate}: the file name must end in .gif")
    params = _args.controller_params(load(args.file), args, err)
    kernel = None if args.kernel in (None, "auto") else args.kernel
    res = replay(params, kernel=kernel)
    failing = sorted(c.id for c in check_params(params).checks if c.verdict != Verdict.HOLDS)
    if args.animate:
        from matplotlib.animation import PillowWriter

        from encapverify.sim.animate import animation

        anim = animation(params, res.trace, 0)
        anim.save(args.animate, writer=PillowWriter(fps=12))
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
        if res.exact:
            lines.append("result: the violation recurs exactly (same step, same robots)")
        elif res.recurs:
            assert res.finding is not None
            lines.append(f"result: a {res.lemma} violation recurs, but not as recorded: step {res.finding.step}, "
                         f"robots {list(res.finding.robots)}")
        else:
            lines.append(f"result: the violation does not recur (the {res.lemma} monitor finds nothing)")
        lines.append("")
        lines.extend(res.narrative)
        if args.animate:
            lines.append(f"animation written to {args.animate}")
        out.write("\n".join(lines) + "\n")
    return 1 if res.recurs else 0
