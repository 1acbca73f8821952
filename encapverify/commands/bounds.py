"""``encapverify bounds FILE``: derived quantities in closed form and decimal."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TextIO

from encapverify.commands import _args


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("path", metavar="FILE", help="a parameter file")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("--plot", metavar="DIR", help="also write the design plots (Eq. 17 against p, n_0 against r_g^encap, the feasible (d_max, beta_r) region) as PNG files into DIR")
    p.add_argument("--timeout", type=_args.seconds, default=10.0, metavar="SECONDS", help="wall-clock limit per solver call")


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    import encapverify.params as params
    import encapverify.quantities as bounds

    if args.plot:
        from encapverify.outputs import check_output_dir
        from encapverify.plots import FILES

        check_output_dir(args.plot, names=FILES, option="--plot", inputs=(args.path,))
    prm = params.load(args.path)
    qs = bounds.quantities(prm, timeout=args.timeout)
    written: list[str] = []
    if args.plot:
        from encapverify.plots import design_plots

        written = [str(p) for p in design_plots(prm, Path(args.plot), option="--plot")]
    if args.format == "json":
        payload: dict[str, object] = {"path": prm.path, "quantities": [q.to_json() for q in qs]}
        if written:
            payload["plots"] = written
        out.write(json.dumps(payload, indent=2, allow_nan=False) + "\n")
        return 0
    from rich.console import Console
    from rich.table import Table

    console = Console(file=out, width=None if out.isatty() else 150, highlight=False,
                      force_terminal=None if out.isatty() else False)
    table = Table(title=f"{prm.path}: derived quantities", title_justify="left")
    for col in ("quantity", "paper", "decimal", "closed form", "note"):
        table.add_column(col, overflow="fold", no_wrap=col in ("quantity", "paper", "decimal"))
    for q in qs:
        table.add_row(q.name, q.paper, "" if q.decimal is None else f"{q.decimal:.6g}", q.closed_form, q.note)
    console.print(table)
    for w in written:
        console.print(f"wrote {w}")
    return 0
