"""A :class:`~encapverify.report.model.Report` as a Typst document, compiled to PDF.

Typst (the ``typst`` package embeds the compiler, so no TeX is needed) typesets the LaTeX of
the model through :func:`encapverify.report.texmath.to_typst`. The document date is unset and
system fonts are ignored, so that the same inputs give the same PDF bytes. Rendering only:
every value comes from the report model.
"""

from __future__ import annotations

import re
import shutil
import tempfile
from collections.abc import Iterable, Sequence
from pathlib import Path

from encapverify.report.derivcache import DerivationEntry
from encapverify.report.markdown import (
    AUDIT_TITLE,
    OBLIGATIONS_INTRO,
    audit_attention_text,
    obligation_group,
    obligation_group_heading,
    refuted_text,
    status_counts,
)
from encapverify.report.model import (
    AUDIT_INTRO,
    INTRO,
    THEORY_TEXT,
    CheckEntry,
    Figure,
    Obligation,
    Report,
)
from encapverify.report.texmath import UnsupportedLatex, break_lines, split_math, text_of, to_typst
from encapverify.stats import rate_text

_SPECIAL = re.compile(r"([\\#$*_`<>@\[\]~/=+\-\"'{}])")

VERDICT_COLOR = {"holds": "rgb(\"#1e7b34\")", "violated": "rgb(\"#b3261e\")", "unknown": "rgb(\"#8a6d00\")"}


def esc(text: str) -> str:
    """Plain text made literal in Typst markup."""
    return _SPECIAL.sub(r"\\\1", text).replace("\n", " ")


def math(latex: str, block: bool = False) -> str:
    """Typst math for LaTeX; text-only formulas become text."""
    if not latex:
        return ""
    plain = text_of(latex)
    if plain is not None:
        return esc(plain)
    try:
        body = to_typst(latex)
    except UnsupportedLatex as exc:
        raise RuntimeError(f"cannot typeset {latex!r}: {exc}") from None
    if not block:
        return f"${body}$"
    lines = break_lines(body)
    if len(lines) == 1:
        return f"#fit[$ {body} $]"
    return "#fit[$ " + " \\\n  ".join(("& " if i == 0 else "& quad ") + ln for i, ln in enumerate(lines)) + " $]"


def math_or_text(latex: str, plain: str) -> str:
    """Typst math for ``latex``; its plain form in monospace when the translator does not know a construct."""
    try:
        return math(latex)
    except RuntimeError:
        return raw(plain or latex)


def mixed(text: str) -> str:
    return "".join(math(p) if is_math else esc(p) for is_math, p in split_math(text))


def raw(text: str) -> str:
    """Monospace text (check ids, keys, paths)."""
    return "#raw(" + '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"' + ")"


def raw_block(text: str) -> str:
    """A monospace block of ``text``, line breaks kept."""
    return "#raw(block: true, lang: \"toml\", " + '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"' + ")"


def verdict(v: str) -> str:
    color = VERDICT_COLOR.get(v, "black")
    return f"#text(fill: {color}, weight: \"bold\")[{esc(v)}]"


def _cell(content: str) -> str:
    return f"[{content}]"


def _table(columns: str, header: Sequence[str], rows: Iterable[Sequence[str]], size: str = "8.5pt") -> list[str]:
    out = [f"#text(size: {size})[#table(", f"  columns: {columns},", "  stroke: 0.4pt + luma(180),",
           "  inset: (x: 4pt, y: 3pt),", "  align: left + horizon,",
           "  table.header(" + ", ".join(_cell(f"*{esc(h)}*") for h in header) + "),"]
    for r in rows:
        out.append("  " + ", ".join(_cell(c) for c in r) + ",")
    out.append(")]")
    return out + [""]


def label_of(d: DerivationEntry) -> str:
    return f"deriv-{d.id.replace('_', '-')}"


PREAMBLE = """#set document(title: {title}, date: none)
#set page(paper: "a4", margin: (x: 2cm, y: 2.2cm), numbering: "1 / 1",
  header: context {{ if counter(page).get().first() > 1 [#text(size: 8pt, fill: luma(110))[{short}]] }})
#set text(size: 10pt, lang: "en")
#set par(justify: true)
#set heading(numbering: "1.1")
#show heading.where(level: 1): set text(size: 13pt)
#show heading.where(level: 2): set text(size: 11pt)
#show link: set text(fill: rgb("#1a4f8b"))
"""

FIT = """#let fit(body) = layout(size => {
  let w = measure(body).width
  if w > size.width { scale(x: size.width / w * 100%, y: size.width / w * 100%, reflow: true, body) } else { body }
})
"""
"""``fit``: a display formula wider than the line is scaled down to fit it."""


def render(report: Report, figdir: str) -> str:
    """The Typst source of the report; figures are read from ``figdir/<file>`` (relative)."""
    title_str = '"' + report.title.replace("\\", "\\\\").replace('"', '\\"') + '"'
    L: list[str] = [PREAMBLE.format(title=title_str, short=esc(report.title)) + FIT]
    counts = dict(report.counts)
    total = sum(counts.values())
    L += [f"#align(center)[#text(size: 17pt, weight: \"bold\")[{esc(report.title)}]]", ""]
    L += [f"#align(center)[Parameter file {raw(report.path)} #h(1em) Verdict: {verdict(report.verdict)}]", ""]
    L += [f"#align(center)[{total} checks: {counts.get('holds', 0)} hold, {counts.get('violated', 0)} violated, "
          f"{counts.get('unknown', 0)} unknown]", ""]
    if report.theories:
        th = dict(report.theories)
        L += [f"#align(center)[Under the paper's premises: {verdict(th.get('paper', ''))} #h(1em) "
              f"under the corrected theory: {verdict(th.get('corrected', ''))}]", "",
              f"#text(size: 9pt)[{esc(THEORY_TEXT)}]", ""]
    L += [f"#text(size: 9pt)[{esc(INTRO)}]", ""]
    if report.repairs:
        L += _what_to_change(report)
    L += _summary(report)
    L += _parameters(report)
    L += _quantities(report)
    L += _checks(report)
    L += _audit(report)
    L += _obligations(report)
    L += _figures(report, figdir)
    L += _simulation(report, figdir)
    L += _falsification(report)
    L += _derivations(report)
    L += _footer(report)
    return "\n".join(L).rstrip("\n") + "\n"


def _what_to_change(report: Report) -> list[str]:
    by = {c.id: c for c in report.checks}
    L = ["= What to change", "",
         "The guarantees of the paper do not apply to this file until these change:", ""]
    for cid, fix in report.repairs:
        c = by[cid]
        L.append(f"+ {raw(cid)} ({esc(c.paper)}, {verdict(c.verdict)}): {esc(fix)}")
    return L + [""]


def _summary(report: Report) -> list[str]:
    L = ["= Summary", ""]
    rows = [(raw(c.id), esc(c.paper), verdict(c.verdict), esc(c.margin)) for c in report.checks]
    L += _table("(auto, 1fr, auto, auto)", ("check", "paper", "verdict", "margin"), rows)
    L += ["Margins are the signed slack of each condition in its own units (positive: room to spare).", ""]
    bad = report.audit_attention()
    if bad:
        items = ", ".join(f"{raw(a.check.id)} ({verdict(a.check.verdict)}, margin {esc(a.check.margin)})" for a in bad)
        L += [f"*Beyond the paper:* {esc(audit_attention_text(bad))}: {items}. The verdict above, on the paper's "
              f"premises, stands; see @corrected-premises.", ""]
    return L


def _parameters(report: Report) -> list[str]:
    L = ["= Parameters", "", "Every number is the exact decimal the file states. Lengths share the file's unit.", ""]
    rows = [(esc(p.group), raw(p.key), math(p.symbol), esc(p.value), esc(p.unit), esc(p.meaning)) for p in report.params]
    return L + _table("(auto, auto, auto, 1fr, auto, 1.3fr)", ("group", "key", "symbol", "value", "unit", "meaning"), rows, "8pt")


def _quantities(report: Report) -> list[str]:
    L = ["= Derived quantities", ""]
    if report.quantities_note:
        L += [esc(report.quantities_note), ""]
    rows = [(esc(q.name), math(q.symbol), esc(q.paper), math_or_text(q.closed, q.closed_text), esc(q.decimal), esc(q.note))
            for q in report.quantities]
    return L + _table("(1fr, auto, auto, 2fr, auto, 1fr)", ("quantity", "symbol", "paper", "closed form", "decimal", "note"), rows, "8pt")


def _chain(c: CheckEntry, report: Report) -> str:
    by = {d.id: d for d in report.derivations}
    parts = []
    for cid in c.chain:
        d = by[cid]
        mark = "verified" if d.verified else "NOT verified"
        parts.append(f"#link(<{label_of(d)}>)[{esc(d.equation)}] ({len(d.steps)} steps, {mark})")
    return " #sym.arrow.r ".join(parts)


def _check_head(c: CheckEntry) -> list[str]:
    """Heading and the paper / margin / method line of one check."""
    return [f"== {raw(c.id)}: {verdict(c.verdict)}", "",
            f"#text(size: 9pt)[{esc(c.paper)} #h(1em) margin {esc(c.margin)} #h(1em) decided by {esc(c.method) or 'n/a'}]", ""]


def _check_body(c: CheckEntry, report: Report, condition: str, repair: str) -> list[str]:
    """Condition, this file's values, result, repair and derivation chain of one check."""
    L: list[str] = []
    if c.condition:
        L += [f"{condition}:", "", math(c.condition, block=True), ""]
        if c.where:
            L += [f"where {math(c.where)}.", ""]
    if c.instance:
        L += [f"With this file's values: {math(c.instance)}.", ""]
    L += [f"Result: {esc(c.message)}", ""]
    if c.repair:
        L += [f"#block(fill: rgb(\"#fdecea\"), inset: 6pt, radius: 3pt, width: 100%)[*{repair}:* {esc(c.repair)}]", ""]
    if c.chain:
        L += [f"Bound derived in: {_chain(c, report)}.", ""]
    return L


def _checks(report: Report) -> list[str]:
    L = ["= Checks", ""]
    for c in report.checks:
        L += _check_head(c)
        L += _check_body(c, report, "Condition", "What to change")
        obs = report.obligations_for(c.lemma)
        if obs:
            L += [f"{esc(c.lemma)} rests on {len(obs)} proof obligations: {esc(status_counts(obs))} "
                  f"(see @proof-obligations)." + refuted_text(obs, raw), ""]
    return L


def group_label(lemma: str) -> str:
    """The Typst label of the proof-obligation heading of ``lemma`` (``Lemma V.5``: ``obligations-lemma-v-5``)."""
    return "obligations-" + re.sub(r"[^a-z0-9]+", "-", lemma.lower()).strip("-")


def _obligation_ref(report: Report, o: Obligation) -> str:
    lemma = obligation_group(report, o.id)
    target = group_label(lemma) if lemma else "proof-obligations"
    claim = f": {esc(o.statement)}" if o.statement else ""
    return f"#link(<{target}>)[{raw(o.id)}] ({esc(o.status)}{claim}; {raw(f'proofs/{o.id}.md')})"


def _audit(report: Report) -> list[str]:
    if not report.audit:
        return []
    L = [f"= {esc(AUDIT_TITLE)} <corrected-premises>", "", esc(AUDIT_INTRO), ""]
    if report.corrected:
        L += ["The corrected theory's own checks (docs/theory.md):", ""]
        L += _table("(auto, auto, 1fr)", ("check", "verdict", "what it says"),
                    [(raw(cid), verdict(v), esc(msg)) for cid, v, msg in report.corrected])
    rows = [(raw(a.check.id), esc(a.check.paper), verdict(a.check.verdict), esc(a.check.margin)) for a in report.audit]
    L += _table("(auto, 1fr, auto, auto)", ("check", "paper", "verdict", "margin"), rows)
    for a in report.audit:
        c = a.check
        L += _check_head(c)
        if a.refuted is not None:
            L += [f"The paper's claim, refuted: {_obligation_ref(report, a.refuted)}.", ""]
        if a.corrected is not None:
            L += [f"The corrected statement: {_obligation_ref(report, a.corrected)}.", ""]
        L += _check_body(c, report, "Corrected condition", "Repair (beyond the paper)")
    return L


def _obligations(report: Report) -> list[str]:
    L = ["= Proof obligations <proof-obligations>", ""]
    if not report.obligations:
        return L + [esc(report.obligations_note), ""]
    L += [esc(OBLIGATIONS_INTRO), ""]
    if report.obligations_note:
        L += [esc(report.obligations_note), ""]
    for lemma, obs in report.obligation_groups:
        L += [f"== {esc(obligation_group_heading(lemma, obs))} <{group_label(lemma)}>", ""]
        rows = [(raw(o.id), esc(o.paper), esc(o.kind), esc(o.status), esc(o.statement)) for o in obs]
        L += _table("(auto, 1fr, auto, auto, 1.6fr)", ("obligation", "paper", "kind", "status", "claim"), rows, "8pt")
    return L


def _figure(fig: Figure, figdir: str) -> list[str]:
    path = f"{figdir}/{fig.filename}" if figdir else fig.filename
    return [f"#figure(image(\"{path}\", width: 75%), caption: [{esc(fig.caption or fig.title)}])", ""]


def _figures(report: Report, figdir: str) -> list[str]:
    L = ["= Design plots", ""]
    if not report.figures:
        return L + [esc(report.figures_note), ""]
    for f in report.figures:
        L += _figure(f, figdir)
    return L


def _simulation(report: Report, figdir: str) -> list[str]:
    L = ["= Simulation", ""]
    s = report.simulation
    if s is None:
        return L + [esc(report.simulation_note), ""]
    L += [esc(f"{s.episodes} episodes of {s.steps} steps, {s.robots} robots, seed {s.seed} (kernel {s.kernel})."), ""]
    rows = [("success rate", esc(rate_text(round(s.success_rate * s.episodes), s.episodes))),
            ("median time to encapsulation", "-" if s.median_time is None else f"{s.median_time:g} steps"),
            ("mean time to encapsulation", "-" if s.mean_time is None else f"{s.mean_time:.1f} steps"),
            ("median path length", "-" if s.median_path_length is None else f"{s.median_path_length:.2f}"),
            ("episodes with a collision", str(s.episodes_with_collisions)),
            ("deadlock steps", str(s.deadlock_steps))]
    L += _table("(auto, auto)", ("measure", "value"), [(esc(a), esc(b)) for a, b in rows])
    crow = [(esc(k), str(n), "-" if clr is None else esc(f"{clr:.5g}"), esc(rs))
            for (k, n), (_, clr, rs) in zip(s.collisions, s.min_clearance, strict=True)]
    L += ["Collisions by kind (robot-steps closer than that kind's $r^\"safe\"$) and the smallest clearance seen:", ""]
    L += _table("(auto, auto, auto, auto)", ("kind", "collisions", "smallest clearance", "r_safe"), crow)
    if s.first_violations:
        L += ["First safety violation per episode:", ""]
        L += _table("(auto, auto, auto, auto, auto)", ("episode", "step", "kind", "robots", "margin"),
                    [(str(e), str(st), esc(k), esc(rb), esc(f"{m:.4g}")) for e, st, k, rb, m in s.first_violations])
    if s.trajectory is not None:
        L += _figure(s.trajectory, figdir)
    return L


def _falsification(report: Report) -> list[str]:
    L = ["= Falsification", ""]
    f = report.falsification
    if f is None:
        return L + [esc(report.falsification_note), ""]
    L += [esc(f"Budget {f.budget:g} s, seed {f.seed}."), ""]
    rows = [(esc(n), "yes" if fz else "no", str(ex), "-" if first is None else str(first), "-" if bm is None else esc(f"{bm:.4g}"))
            for n, fz, ex, first, bm in f.lemmas]
    L += _table("(auto, auto, auto, auto, auto)", ("lemma", "falsified", "examples", "simulations to first", "best margin"), rows)
    if not f.premises_hold:
        L += [esc(f"Premises that do not hold for this file: {', '.join(f.failing_premises)}. The campaign draws its "
                  "cases from the region the checker accepts, so its counterexamples are parameter sets of their own."), ""]
    for lemma, name, what, text in f.counterexamples:
        L += [f"== Counterexample to {esc(lemma)}: {raw(name)}", "", esc(what), "",
              "Save the file below and replay it with #raw(\"encapverify replay FILE\"):", "",
              "#text(size: 7.5pt)[" + raw_block(text) + "]", ""]
    return L


def _derivations(report: Report) -> list[str]:
    L = ["= Derivations", "",
         "Each bound the checker evaluates is rebuilt from the paper's premises step by step; every step is verified "
         "exactly (sympy simplification to zero, or z3 on its polynomial form). Symbols:", ""]
    L += [f"- {math(sym)}: {mixed(meaning)}" for sym, meaning in report.symbols] + [""]
    for d in report.derivations:
        L += [f"== {esc(d.equation)}: {esc(d.title)} <{label_of(d)}>", ""]
        state = "Every step verified." if d.verified else f"*{len([s for s in d.steps if not s.verified])} step(s) not verified.*"
        L += [f"{esc(d.paper)}. {state}", ""]
        L += ["Premises:", ""] + [f"- {esc(p)}" for p in d.premises] + [""]
        for i, st in enumerate(d.steps, 1):
            mark = "verified" if st.verified else "*NOT verified*"
            L += [f"{i}. {esc(st.text)}", "", f"  #text(size: 9pt)[{math(st.latex, block=True)}]", "",
                  f"  #text(size: 8.5pt, fill: luma(90))[{mark} by {esc(st.method)}: {esc(st.detail)}]", ""]
        if d.results:
            L += ["Results:", ""] + [f"- {raw(name)}: {math(latex)}" for name, latex in d.results] + [""]
        if d.notes:
            L += ["Notes on the paper:", ""] + [f"- {esc(n)}" for n in d.notes] + [""]
    return L


def _footer(report: Report) -> list[str]:
    L = ["= Reproducibility", ""]
    L += _table("(auto, 1fr)", ("input", "value"),
                [(esc(k), raw(v) if k.startswith(("sha256", "command", "parameter")) else esc(v)) for k, v in report.footer])
    L += _table("(auto, 1fr)", ("package", "version"), [(esc(k), esc(v)) for k, v in report.versions])
    L += ["The same inputs and package versions give this document byte for byte.", ""]
    return L


def compile_pdf(source: str, figures: Iterable[Path], out: Path) -> None:
    """Compile Typst ``source`` with its figure files into ``out`` (a PDF), in a scratch directory."""
    import typst

    with tempfile.TemporaryDirectory(prefix="encapverify-report-") as tmp:
        root = Path(tmp)
        for f in figures:
            shutil.copyfile(f, root / f.name)
        (root / "report.typ").write_text(source, encoding="utf-8")
        try:
            pdf = typst.compile(str(root / "report.typ"), root=str(root), ignore_system_fonts=True, pdf_tags=False)
        except Exception as exc:  # typst raises its own error types; a failure here is a bug of this module
            raise RuntimeError(f"typst could not compile the report: {exc}") from None
        out.write_bytes(pdf)
