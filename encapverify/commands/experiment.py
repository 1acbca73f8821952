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

NAMES = ("noise", "async", "sensors", "required", "scale", "readings")


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("name", choices=NAMES, metavar="NAME",
                   help="experiment: " + " | ".join(NAMES) + " (readings: which reading of Algorithm 1 reproduces the "
                   "paper's findings, over noise, async, sensors and required)")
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
    _args.tell_compiles(err)
    from encapverify import experiments
    from encapverify.outputs import check_output_dir, output_in, write_in
    from encapverify.params import load

    if args.name == "readings":
        return _readings(args, out, err)
    names = (f"{args.name}.csv", f"{args.name}-runs.csv", f"{args.name}.png")
    check_output_dir(args.out, names=names, option="--out", inputs=(args.file,))
    base = _args.controller_params(load(args.file), args, err)
    experiments.check_size(args.name, base, args.runs, args.steps)
    kernel = None if args.kernel in (None, "auto") else args.kernel
    from encapverify.commands._progress import bar

    points = len(experiments.points(args.name, base))
    with _args.dask_client(args) as client, bar(err, f"experiment {args.name}", points, "data points") as b:
        result = experiments.run(args.name, base, runs=args.runs, steps=args.steps, seed=args.seed, kernel=kernel, client=client,
                                 progress=lambda done, total: b.advance(done - b.done))
    stem = os.path.join(args.out, args.name)
    write_in(args.out, names[0], result.csv(), option="--out")
    write_in(args.out, names[1], result.runs_csv(), option="--out")
    fig = result.figure()
    import matplotlib.pyplot as plt

    try:
        with output_in(args.out, names[2], option="--out") as tmp:
            fig.savefig(tmp, format="png", dpi=110, metadata={"Software": None})
    finally:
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


def _readings(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from encapverify import preset_study
    from encapverify.commands._progress import bar
    from encapverify.outputs import check_output_dir, write_in
    from encapverify.params import load

    check_output_dir(args.out, names=("readings.csv",), option="--out", inputs=(args.file,))
    if args.controller is not None:
        from encapverify.errors import UsageError

        raise UsageError("experiment readings sets the controller itself; drop --controller")
    base = load(args.file)
    kernel = None if args.kernel in (None, "auto") else args.kernel
    configs = preset_study.configurations()
    total = len(configs) * len(preset_study.STUDY_EXPERIMENTS) + len(preset_study.STUDY_EXPERIMENTS)
    with _args.dask_client(args) as client, bar(err, "experiment readings", total, "experiments") as b:
        result = preset_study.study(base, runs=args.runs or 20, steps=args.steps, seed=args.seed, kernel=kernel,
                                    client=client, progress=lambda _label: b.advance(1))
    write_in(args.out, "readings.csv", preset_study.csv_text(result), option="--out")
    secs = sum(r.seconds for r in result.simulated)
    lines = [f"experiment readings on {args.file}: which reading of Algorithm 1 reproduces Section VI",
             f"{len(result.readings)} readings x {len(preset_study.STUDY_EXPERIMENTS)} experiments x {result.runs} runs x "
             f"{result.steps} steps in {secs:.1f} s", "",
             preset_study.render(result), "",
             "note: each cell is a finding's word (decided by the experiments' 95 % intervals) and how many of its "
             "single comparisons were decided for the paper; 'reproduced' counts the findings that agree (and, in brackets, "
             "the single comparisons), 'contradicted' those that disagree.",
             "note: one option is changed at a time from the literal reading; an option keeps the reading that reproduces "
             "the most findings, then contradicts the fewest, then wins the most comparisons; ties go to the literal reading.",
             f"wrote {os.path.join(args.out, 'readings.csv')}"]
    out.write("\n".join(lines) + "\n")
    return 0
