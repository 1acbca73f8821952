"""``encapverify experiment NAME FILE``: reproduce a Section VI experiment.

docs/interface.md section 6. Prints a table, writes ``DIR/NAME.csv`` (one row per data point),
``DIR/NAME-runs.csv`` (one row per run) and ``DIR/NAME.png`` (box plots like the paper's),
and says how the result compares with the paper's own finding. Exit 0, or 2 on bad input.
"""

from __future__ import annotations

import argparse
import os
from typing import TextIO

from encapverify.commands import _args
from encapverify.errors import UsageError

NAMES = ("noise", "async", "sensors", "required", "scale")


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("name", choices=NAMES, metavar="NAME", help="experiment: " + " | ".join(NAMES))
    p.add_argument("file", metavar="FILE", help="base parameter file (TOML), e.g. examples/reference.toml")
    p.add_argument("--runs", type=_args.count, metavar="N",
                   help="runs per data point (default: 20, scale 1; the paper ran 100)")
    p.add_argument("--steps", type=_args.count, metavar="T", help="time steps per run (default: 3000 as in the paper; scale: 10000)")
    p.add_argument("--seed", type=_args.seed, metavar="S", help="seed (default: simulation.seed)")
    p.add_argument("--out", default="experiments", metavar="DIR", help="output directory (default: experiments)")
    p.add_argument("--kernel", choices=("auto", "numba", "numpy"), default=None, help="simulator implementation (default: auto)")
    _args.add_controller(p)
    _args.add_cluster(p, "the data points")


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from encapverify import experiments
    from encapverify.params import load

    base = _args.controller_params(load(args.file), args, err)
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out {args.out}: cannot create the directory ({exc.strerror})") from None
    kernel = None if args.kernel in (None, "auto") else args.kernel
    with _args.dask_client(args) as client:
        result = experiments.run(args.name, base, runs=args.runs, steps=args.steps, seed=args.seed, kernel=kernel, client=client)
    stem = os.path.join(args.out, args.name)
    with open(stem + ".csv", "w", encoding="utf-8") as f:
        f.write(result.csv())
    with open(stem + "-runs.csv", "w", encoding="utf-8") as f:
        f.write(result.runs_csv())
    fig = result.figure()
    fig.savefig(stem + ".png", dpi=110, metadata={"Software": None})
    import matplotlib.pyplot as plt

    plt.close(fig)
    lines = [f"experiment {args.name} on {args.file}: {result.title}",
             f"{len(result.table)} data points x {result.episodes} runs x {result.steps} steps in {result.seconds:.1f} s", "",
             result.render_table(), "",
             "paper: " + result.paper,
             "this run: " + result.comparison]
    lines += ["note: " + n for n in result.notes]
    lines.append(f"wrote {stem}.csv, {stem}-runs.csv and {stem}.png")
    out.write("\n".join(lines) + "\n")
    return 0
