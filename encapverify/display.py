"""HTML tables for results shown in Jupyter (``_repr_html_``): pure functions returning strings.

Every value is escaped; numbers are shown in full (the shortest text that reads back as the
same float), so a table never rounds a margin to a tie.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from html import escape
from typing import Any

_COLOURS = {"holds": "#1a7f37", "violated": "#cf222e", "unknown": "#9a6700", "error": "#cf222e"}


def _cell(value: Any) -> str:
    if value is None:
        return "<td>&ndash;</td>"
    if isinstance(value, float):
        return f"<td style='text-align:right'>{escape(repr(value))}</td>"
    return f"<td>{escape(str(value))}</td>"


def table(header: Sequence[str], rows: Iterable[Sequence[Any]], caption: str = "") -> str:
    """An HTML table with an optional caption; every cell escaped."""
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(_cell(v) for v in row) + "</tr>" for row in rows)
    cap = f"<caption style='text-align:left'>{escape(caption)}</caption>" if caption else ""
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def verdict_html(verdict: Any) -> str:
    """A verdict word in its colour."""
    word = str(verdict)
    return f"<b style='color:{_COLOURS.get(word, 'inherit')}'>{escape(word)}</b>"


def check_html(c: Any) -> str:
    """One premise's verdict (:class:`encapverify.checker.CheckResult`)."""
    rows = [("id", c.id), ("paper", c.paper), ("verdict", str(c.verdict)), ("margin", c.margin),
            ("message", c.message), ("repair", c.repair), ("method", c.method), ("exact", c.exact)]
    return table(("field", "value"), [r for r in rows if r[1] not in (None, "")])


def file_html(r: Any) -> str:
    """Every premise of one file (:class:`encapverify.checker.FileResult`), both theories' verdicts first."""
    if r.error is not None:
        return f"<p>{escape(r.path)}: {verdict_html('error')} {escape(r.error)}</p>"
    from encapverify.checker import counted_by_scope

    verdicts = ", ".join(f"{escape(k)}: {verdict_html(v)}" for k, v in r.verdicts)
    under = f"the {escape(r.theory)} theory"
    if r.scope and r.theory == "corrected":
        under = f"the corrected theory's {escape(', '.join(r.scope))} (conclusions; whole theories: {verdicts})"
    else:
        under += f" ({verdicts})"
    head = f"<p><b>{escape(r.path)}</b>: {verdict_html(r.verdict)} under {under}</p>"
    rows = [(c.id, c.paper, str(c.verdict), c.margin,
             c.message + ("" if counted_by_scope(r, c.id) else " (not counted: outside the conclusions)"))
            for c in (*r.checks, *r.audit, *r.corrected)]
    return head + table(("id", "paper", "verdict", "margin", "message"), rows)


def quantities_html(path: str, qs: Sequence[Any]) -> str:
    """Derived quantities (:class:`encapverify.quantities.Quantity`)."""
    return table(("quantity", "paper", "decimal", "closed form", "note"),
                 [(q.name, q.paper, q.decimal, q.closed_form, q.note) for q in qs], caption=f"{path}: derived quantities")


def summary_html(name: str, summary: dict[str, Any]) -> str:
    """A simulation summary (:meth:`encapverify.sim.result.SimResult.summary`)."""
    rows = []
    for k, v in summary.items():
        rows.append((k, ", ".join(f"{a} {b}" for a, b in v.items()) if isinstance(v, dict) else v))
    return table(("quantity", "value"), rows, caption=f"{name}: simulation")


def campaign_html(payload: dict[str, Any]) -> str:
    """A falsification campaign (:meth:`encapverify.falsifier.search.Campaign.to_json`)."""
    rows = [(lemma, v["paper"], v["falsified"], v["examples"], v["simulations"], v["best_margin"], len(v["counterexamples"]))
            for lemma, v in payload["lemmas"].items()]
    return table(("lemma", "paper", "falsified", "examples", "simulations", "best margin", "counterexamples"), rows,
                 caption=f"{payload['path']}: falsification campaign")
