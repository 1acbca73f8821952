"""Proof reports in Markdown and PDF: what was assumed, derived, decided and observed.

:func:`write` turns one parameter file into ``OUT.md`` (figures in ``OUT_files/`` beside it)
or ``OUT.pdf`` (through Typst). Both render the same :class:`~.model.Report`, built once by
:func:`~.model.build`. :mod:`.regen` keeps ``reports/`` in step with ``examples/``
(``python -m encapverify.reporting --regenerate`` / ``--check-fresh``). Lemmas V.2, V.3, V.5.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path

from encapverify.errors import UsageError
from encapverify.params import Params, load
from encapverify.reporting.model import Options, Report, build

__all__ = ["Options", "Report", "build", "check_destination", "figures_dir", "load_source", "write", "write_markdown",
           "write_pdf"]

FORMATS = (".md", ".pdf")
TRAJECTORY = "trajectory.png"
"""The file name of the trajectory figure (:func:`~.model.simulation_summary`)."""


def figures_dir(out: Path) -> Path:
    """The directory of a Markdown report's images: ``OUT_files`` beside ``OUT.md``."""
    return out.with_name(out.stem + "_files")


def check_destination(path: str | Path, out: str | Path, options: Options | None = None) -> Path:
    """``out`` as the destination of the report of ``path``, checked before any work: it ends in
    ``.md`` or ``.pdf``, its directory exists and is writable, it is not a directory nor the
    input, and (Markdown) its figures directory takes the figures (:mod:`encapverify.outputs`)."""
    from encapverify.outputs import check_output, check_output_dir
    from encapverify.plots import FILES

    dest = Path(out)
    if dest.suffix.lower() not in FORMATS:
        raise UsageError(f"-o {out}: the report must end in .md or .pdf")
    check_output(out, kind="report", inputs=(path,), option="-o")
    if dest.suffix.lower() == ".md":
        names = [*FILES, *([TRAJECTORY] if options is not None and options.simulate else [])]
        check_output_dir(figures_dir(dest), names=names, option=f"-o {out}: figures directory", inputs=(path,))
    return dest


def load_source(path: str | Path) -> tuple[Params, bytes]:
    """The parameters of ``path`` and its exact bytes (hashed in the footer)."""
    params = load(path)
    return params, Path(path).read_bytes()


def write_markdown(report: Report, out: Path) -> list[Path]:
    """Write the Markdown report (its figures are already in :func:`figures_dir`)."""
    from encapverify.outputs import atomic_write_text
    from encapverify.reporting import markdown

    atomic_write_text(out, markdown.render(report, figures_dir(out).name))
    return [out] + [figures_dir(out) / f for f in figure_files(report)]


def write_pdf(report: Report, figdir: Path, out: Path) -> list[Path]:
    """Compile the PDF report, with the figure files found in ``figdir``."""
    from encapverify.reporting import typstdoc

    source = typstdoc.render(report, "")
    typstdoc.compile_pdf(source, [figdir / f for f in figure_files(report)], out)
    return [out]


def figure_files(report: Report) -> list[str]:
    """Names of every figure file the report shows."""
    names = [f.filename for f in report.figures]
    if report.simulation is not None and report.simulation.trajectory is not None:
        names.append(report.simulation.trajectory.filename)
    return names


def write(path: str | Path, out: str | Path, options: Options | None = None,
          prepare: Callable[[Params], Params] | None = None) -> list[Path]:
    """Write the report of parameter file ``path`` to ``out`` (``.md`` or ``.pdf``); returns the
    files written. ``prepare`` maps the loaded parameters before the report is built (e.g. to
    select a controller preset)."""
    options = options or Options()
    dest = check_destination(path, out, options)
    params, source = load_source(path)
    if prepare is not None:
        params = prepare(params)
    if options.simulate:
        from encapverify.sim.engine import check_size

        check_size(params.swarm.count, options.simulate, params.simulation.steps, trace=False)
    if dest.suffix.lower() == ".md":
        figdir = figures_dir(dest)
        report = build(params, source, figdir, options)
        return write_markdown(report, dest)
    with tempfile.TemporaryDirectory(prefix="encapverify-figures-") as tmp:
        report = build(params, source, Path(tmp), options)
        return write_pdf(report, Path(tmp), dest)
