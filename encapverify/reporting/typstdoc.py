"""A :class:`~encapverify.reporting.model.Report` as a Typst document, compiled to PDF.

Typst (the ``typst`` package embeds the compiler, so no TeX is needed) typesets the LaTeX of
the model through :func:`encapverify.reporting.texmath.to_typst`. The first page is a summary
that always fits on it (the verdicts, every premise with its verdict and margin, what to
change and where the detail is); the detail follows from page 2. A display formula is set on
one line when it fits the line, else cut at its top-level relations and sums
(:func:`~encapverify.reporting.texmath.break_points`) into as few lines as fit, measured by
Typst itself, so that no formula overflows or is cut inside a fraction or a root. The
document date is unset and system fonts are ignored, so that the same inputs give the same
PDF bytes. Rendering only: every value comes from the report model.
"""

from __future__ import annotations

import re
import shutil
import tempfile
from collections.abc import Iterable, Sequence
from pathlib import Path

from encapverify.reporting.derivcache import DerivationEntry
from encapverify.reporting.markdown import (
    AUDIT_TITLE,
    OBLIGATIONS_INTRO,
    PARAMETERS_INTRO,
    SUMMARY_END,
    SUMMARY_REPAIRS,
    obligation_group,
    obligation_group_heading,
    sections,
    status_counts,
    theory_counts,
)
from encapverify.reporting.model import (
    AUDIT_INTRO,
    INTRO,
    THEORY_TEXT,
    CheckEntry,
    Figure,
    Obligation,
    Report,
    decided_by,
    shown_paper,
)
from encapverify.reporting.texmath import (
    UnsupportedLatex,
    break_points,
    split_math,
    text_of,
    to_typst,
    typst_string,
)
from encapverify.stats import rate_text

_SPECIAL = re.compile(r"([\\#$*_`<>@\[\]~/=+\-\"'{}])")

VERDICT_COLOR = {"holds": "rgb(\"#1e7b34\")", "violated": "rgb(\"#b3261e\")", "unknown": "rgb(\"#8a6d00\")"}

def esc(text: str) -> str:
    """Plain text made literal in Typst markup."""
    return _SPECIAL.sub(r"\\\1", text).replace("\n", " ")


def math(latex: str, block: bool = False) -> str:
    """Typst math for LaTeX; text-only formulas become text. A display formula (``block``) is a call
    of ``mathlines`` (:data:`FIT`): one line where it fits, else cut at its top-level operators."""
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
    return display(body)


def display(body: str) -> str:
    """A display formula of Typst math ``body``, cut where :func:`break_points` allows when it is
    wider than the line."""
    groups = ", ".join("(" + typst_string(op) + ", (" + "".join(typst_string(t) + ", " for t in terms) + "))"
                       for op, terms in break_points(body))
    return f"#mathlines(({groups},))"


INLINE_MAX = 90
"""The longest Typst math (in characters) :func:`unbroken` sets inline."""


def unbroken(latex: str) -> str:
    """A formula inside prose that is never cut: inline and unbreakable when short, else a display
    formula of its own, left aligned."""
    try:
        short = len(to_typst(latex)) <= INLINE_MAX
    except UnsupportedLatex:
        short = True  # math() says what it cannot typeset
    if short:
        return f"#box[{math(latex)}]"
    return f"#block[#show math.equation: set align(left); {math(latex, block=True)}]"


def math_or_text(latex: str, plain: str, block: bool = False) -> str:
    """Typst math for ``latex``; its plain form in monospace when the translator does not know a construct."""
    try:
        return math(latex, block)
    except RuntimeError:
        return raw(plain or latex)


def mixed(text: str) -> str:
    """Prose with ``$...$`` inline LaTeX."""
    return parts(split_math(text))


def parts(pieces: Iterable[tuple[bool, str]]) -> str:
    """``(is_math, text)`` pieces: LaTeX typeset, prose literal."""
    return "".join(math(p) if is_math else esc(p) for is_math, p in pieces)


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


def _table(columns: str, header: Sequence[str], rows: Iterable[Sequence[str]], size: str = "8.5pt",
           inset: str = "(x: 4pt, y: 3pt)") -> list[str]:
    out = [f"#text(size: {size})[#table(", f"  columns: {columns},", "  stroke: 0.4pt + luma(180),",
           f"  inset: {inset},", "  align: left + horizon,",
           "  table.header(" + ", ".join(_cell(f"*{esc(h)}*") for h in header) + "),"]
    for r in rows:
        out.append("  " + ", ".join(c if c.startswith("table.cell(") else _cell(c) for c in r) + ",")
    out.append(")]")
    return out + [""]


def label_of(d: DerivationEntry) -> str:
    return f"deriv-{d.id.replace('_', '-')}"


def check_label(check_id: str) -> str:
    """The Typst label of a check's section (``deadlock.d_max``: ``check-deadlock-d-max``)."""
    return "check-" + re.sub(r"[^A-Za-z0-9]+", "-", check_id).strip("-").lower()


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

FIT = r"""#let fit(body) = layout(size => {
  let w = measure(body).width
  if w > size.width { scale(x: size.width / w * 100%, y: size.width / w * 100%, reflow: true, body) } else { body }
})
#let fitpage(body) = layout(size => {
  let b = block(width: size.width, body)
  let h = measure(b).height
  if h > size.height { scale(size.height / h * 100%, origin: top + left, reflow: true, b) } else { b }
})
#let mathlines(groups) = layout(size => {
  let eq(src) = math.equation(block: true, eval(src, mode: "math"))
  let fits(src) = measure(eq("quad " + src)).width <= size.width
  let join(items) = items.filter(x => x != "").join(" ")
  let whole = join(groups.map(g => join((g.at(0), ..g.at(1)))))
  if fits(whole) { return eq(whole) }
  let lines = ()
  let cur = ""
  for g in groups {
    let (op, terms) = g
    let spaced = op == "quad" or op == "wide"
    let src = join((op, ..terms))
    if cur != "" and op not in ("⇒", "⇔") and fits(cur + " " + src) { cur = cur + " " + src; continue }
    if cur != "" { lines.push(cur); cur = "" }
    if spaced { src = join(terms) }
    if fits(src) { cur = src; continue }
    let items = if spaced or op == "" { terms } else { (op + " " + terms.at(0, default: ""), ..terms.slice(1)) }
    for t in items {
      if cur == "" { cur = t } else if fits(cur + " " + t) { cur = cur + " " + t } else { lines.push(cur); cur = t }
    }
  }
  if cur != "" { lines.push(cur) }
  fit(eq(lines.enumerate().map(((i, l)) => if i == 0 { "& " + l } else { "& quad " + l }).join(" \\ ")))
})
"""
"""Typst helpers: ``fit`` scales a block down to the line width; ``fitpage`` scales the summary
down to the page; ``mathlines`` sets a display formula from its break points (:func:`display`):
on one line when it fits, else with a new line before each implication and wherever the next
group, or term of a group too wide for a line, would overflow, continuation lines indented."""


def render(report: Report, figdir: str) -> str:
    """The Typst source of the report; figures are read from ``figdir/<file>`` (relative)."""
    title_str = '"' + report.title.replace("\\", "\\\\").replace('"', '\\"') + '"'
    L: list[str] = [PREAMBLE.format(title=title_str, short=esc(report.title)) + FIT]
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


# --------------------------------------------------------------------------------------
# The first page


def _verdict_box(title: str, v: str, counts: str, what: str) -> str:
    return (f"block(fill: luma(244), inset: 7pt, radius: 3pt, width: 100%)[#text(size: 9pt)[*{esc(title)}*] #h(1fr) "
            f"#text(size: 15pt, weight: \"bold\", fill: {VERDICT_COLOR.get(v, 'black')})[{esc(v)}] \\ "
            f"#text(size: 8pt)[{esc(counts)}. {esc(what)}]]")


def _premise_table(entries: Sequence[tuple[CheckEntry, str]]) -> str:
    """The compact table of the first page: premise (linked to the section of label ``target``),
    verdict, margin."""
    rows = [f"[#link(<{target}>)[{raw(c.id)}]], [{verdict(c.verdict)}], [{esc(c.margin)}]" for c, target in entries]
    return ("text(size: 8pt)[#table(columns: (1fr, auto, auto), stroke: 0.4pt + luma(190), inset: (x: 3pt, y: 2pt), "
            "align: left + horizon, table.header([*premise*], [*verdict*], [*margin*]), " + ", ".join(rows) + ")]")


def _changes(report: Report) -> list[str]:
    """What to change, in a few lines: the paper's premises first, then the corrected theory's."""
    by = {c.id: c for c in report.checks}
    L = ["#text(weight: \"bold\")[What to change]", ""]
    if report.repairs:
        L += ["For the paper's guarantees:", ""]
        for cid, fix in report.repairs[:SUMMARY_REPAIRS]:
            c = by[cid]
            L.append(f"+ {raw(cid)} ({verdict(c.verdict)}): {esc(fix)}")
        more = len(report.repairs) - SUMMARY_REPAIRS
        if more > 0:
            L.append(f"+ and {more} more, each in its section of @checks.")
        L.append("")
    else:
        L += ["For the paper's guarantees: nothing; every premise of the paper holds.", ""]
    bad = report.corrected_attention()
    if report.theories and bad:
        fixable = [c for c in bad if c.method != "theory" and c.repair]
        rest = [c for c in bad if c not in fixable]
        L += ["For the corrected theory:", ""]
        for c in fixable[:SUMMARY_REPAIRS]:
            L.append(f"- {raw(c.id)} ({verdict(c.verdict)}): {esc(c.repair or '')}")
        if len(fixable) > SUMMARY_REPAIRS:
            L.append(f"- and {len(fixable) - SUMMARY_REPAIRS} more, in @corrected-premises.")
        if rest:
            names = ", ".join(raw(c.id) for c in rest)
            L.append(f"- {names}: " + ("open links of the corrected theory, unknown whatever the parameters "
                                       "(docs/theory.md)." if all(c.method == "theory" for c in rest)
                                       else "undecided; see @corrected-premises."))
        L.append("")
    return L


def _summary(report: Report) -> list[str]:
    counts = dict(report.counts)
    total = sum(counts.values())
    th = dict(report.theories)
    paper_counts = (f"{total} checks: {counts.get('holds', 0)} hold, {counts.get('violated', 0)} violated, "
                    f"{counts.get('unknown', 0)} unknown")
    L = ["#fitpage[", f"#align(center)[#text(size: 17pt, weight: \"bold\")[{esc(report.title)}]]", "",
         f"#align(center)[Parameter file {raw(report.path)}]", "", "#v(4pt)"]
    left_box = _verdict_box("The paper's premises", report.verdict, paper_counts,
                            "The verdict of this report: Lemmas V.2, V.3 and V.5 as the paper states them")
    left = _premise_table([(c, check_label(c.id)) for c in report.checks])
    if report.theories:
        corrected = report.corrected_theory_checks()
        right_box = _verdict_box("The corrected theory", th.get("corrected", ""), theory_counts(corrected),
                                 "The paper's premises with the audit's corrections and the corrected controller's "
                                 "own checks; a conclusion not yet proved is unknown (docs/theory.md)")
        right = _premise_table([(a.check, check_label(a.check.id)) for a in report.audit]
                               + [(c, "corrected-premises") for c in report.corrected_checks])
        L += [f"#grid(columns: (1fr, 1fr), column-gutter: 10pt, row-gutter: 6pt, {left_box}, {right_box}, {left}, {right})", ""]
    else:
        L += [f"#{left_box}", "", f"#{left}", ""]
    L += ["#v(2pt)", "#text(size: 8.5pt)[Margins are the signed slack of each condition in its own units "
          "(positive: room to spare). Each premise links to its section.]", ""]
    for k, line in enumerate(report.evidence_lines()):
        L += [f"#text(size: 9pt)[*Evidence:* {esc(line)}]" if k == 0 else f"#text(size: 9pt)[*{esc(line)}*]", ""]
    L += ["#text(size: 9pt)["] + _changes(report) + ["]"]
    items = " #h(0.6em)·#h(0.6em) ".join(
        f"#box[#link(<{lbl}>)[{esc(title)}, p. #context counter(page).at(<{lbl}>).first()]]" for lbl, title in sections(report))
    L += [f"#text(size: 9pt)[*Where the detail is:* {items}]", "",
          f"#text(size: 8pt, fill: luma(110))[{esc(SUMMARY_END)} The detail follows from page 2.]", "]",
          "#pagebreak()", ""]
    return L


# --------------------------------------------------------------------------------------
# The detail


def _parameters(report: Report) -> list[str]:
    L = ["= Parameters <parameters>", "", esc(PARAMETERS_INTRO), ""]
    if report.defaults_known and any(p.default for p in report.params):
        L += ["Values marked _default_ are not set in the file: encapverify took its default.", ""]
    tag = " #box(text(size: 7pt, fill: luma(100))[_default_])"
    rows = [(esc(p.group), raw(p.key), math(p.symbol), esc(p.value) + (tag if p.default else ""), esc(p.unit), mixed(p.meaning))
            for p in report.params]
    return L + _table("(auto, auto, auto, 1fr, auto, 1.3fr)", ("group", "key", "symbol", "value", "unit", "meaning"), rows, "8pt")


def _quantities(report: Report) -> list[str]:
    L = ["= Derived quantities <derived-quantities>", "",
         "Each quantity with its exact closed form below it; decimals are for reading only.", ""]
    if report.quantities_note:
        L += [esc(report.quantities_note), ""]
    rows: list[tuple[str, ...]] = []
    for q in report.quantities:
        rows.append((mixed(q.name) + (f" {math(q.symbol)}" if q.symbol else ""), esc(q.paper), esc(q.decimal),
                     mixed(q.shown_note or q.note)))
        formula = f"{q.symbol} = {q.closed}" if q.symbol else q.closed
        rows.append((f"table.cell(colspan: 4, inset: (left: 14pt, y: 2pt))[#show math.equation: set align(left); "
                     f"{math_or_text(formula, q.closed_text, block=True)}]",))
    return L + _table("(1.3fr, auto, auto, 1.6fr)", ("quantity", "paper", "decimal", "note"), rows, "8pt")


def _chain(c: CheckEntry, report: Report) -> str:
    by = {d.id: d for d in report.derivations}
    items = []
    for cid in c.chain:
        d = by[cid]
        mark = "verified" if d.verified else "NOT verified"
        items.append(f"#link(<{label_of(d)}>)[{esc(d.equation)}] ({len(d.steps)} steps, {mark})")
    return " #sym.arrow.r ".join(items)


def _check_head(c: CheckEntry) -> list[str]:
    """Heading, the paper reference and margin, and how the check was decided."""
    return [f"== {raw(c.id)}: {verdict(c.verdict)} <{check_label(c.id)}>", "",
            f"#text(size: 9pt)[{mixed(shown_paper(c.paper))} #h(1em) margin {esc(c.margin)}. #h(0.5em) "
            f"{esc(decided_by(c.method, c.id))}]", ""]


def _check_body(c: CheckEntry, report: Report, condition: str, repair: str) -> list[str]:
    """Condition, this file's values, result, repair and derivation chain of one check."""
    L: list[str] = []
    if c.condition:
        L += [f"{condition}:", "", math(c.condition, block=True), ""]
        if c.where:
            L += [f"where {math(c.where)}.", ""]
    result = parts(c.result)
    if c.instance:
        who = f" ({esc(c.instance_of)})" if c.instance_of else ""
        L += [f"With this file's values{who}: {math(c.instance)}." + (f" {result}" if result else ""), ""]
    elif result:
        L += [f"Result: {result}", ""]
    if c.repair:
        L += [f"#block(fill: rgb(\"#fdecea\"), inset: 6pt, radius: 3pt, width: 100%)[*{repair}:* {esc(c.repair)}]", ""]
    if c.chain:
        L += [f"Bound derived in: {_chain(c, report)}.", ""]
    return L


def _checks(report: Report) -> list[str]:
    L = ["= Checks <checks>", "", f"#text(size: 9pt)[{esc(INTRO)}]", ""]
    for c in report.checks:
        L += _check_head(c)
        L += _check_body(c, report, "Condition", "What to change")
        obs = report.obligations_for(c.lemma)
        if obs:
            L += [f"{esc(c.lemma)} rests on {len(obs)} proof obligations, {esc(status_counts(obs))}: "
                  f"@{group_label(c.lemma)}.", ""]
    return L


def group_label(lemma: str) -> str:
    """The Typst label of the proof-obligation heading of ``lemma`` (``Lemma V.5``: ``obligations-lemma-v-5``)."""
    return "obligations-" + re.sub(r"[^a-z0-9]+", "-", lemma.lower()).strip("-")


def _obligation_ref(report: Report, o: Obligation, claim: bool = True) -> str:
    """An obligation linked to its table, with its status, its claim unless ``claim`` is false (the
    corrected condition typeset below says it), and its file."""
    lemma = obligation_group(report, o.id)
    target = group_label(lemma) if lemma else "proof-obligations"
    said = f": {esc(o.statement)}" if o.statement and claim else ""
    return f"#link(<{target}>)[{raw(o.id)}] ({esc(o.status)}{said}; {raw(f'proofs/{o.id}.md')})"


def _audit(report: Report) -> list[str]:
    if not report.audit and not report.corrected:
        return []
    L = [f"= {esc(AUDIT_TITLE)} <corrected-premises>", "", esc(AUDIT_INTRO), ""]
    if report.theories:
        L += [esc(THEORY_TEXT), ""]
    if report.corrected_checks:
        L += ["The corrected theory's own checks (docs/theory.md): each condition, or why it is open:", ""]
        L += _table("(auto, auto, 1fr, auto)", ("check", "verdict", "condition", "margin"),
                    [(raw(c.id), verdict(c.verdict), _condition_cell(c), esc(c.margin)) for c in report.corrected_checks])
    for a in report.audit:
        c = a.check
        L += _check_head(c)
        if a.refuted is not None:
            L += [f"The paper's claim, refuted: {_obligation_ref(report, a.refuted)}.", ""]
        if a.corrected is not None:
            L += [f"The corrected statement: {_obligation_ref(report, a.corrected, claim=not c.condition)}.", ""]
        L += _check_body(c, report, "Corrected condition", "Repair (beyond the paper)")
    return L


def _condition_cell(c: CheckEntry) -> str:
    """A check's condition typeset (with its legend) for a table cell, or its message when it has none."""
    if not c.condition:
        return esc(c.message)
    where = f" #text(size: 7.5pt)[where {math(c.where)}]" if c.where else ""
    return f"#show math.equation: set align(left); {math(c.condition, block=True)}{where}"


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
    return [f"#figure(image(\"{path}\", width: 75%), caption: [{mixed(fig.caption or fig.title)}])", ""]


def _figures(report: Report, figdir: str) -> list[str]:
    L = ["= Design plots <design-plots>", ""]
    if not report.figures:
        return L + [esc(report.figures_note), ""]
    for f in report.figures:
        L += _figure(f, figdir)
    return L


def _simulation(report: Report, figdir: str) -> list[str]:
    L = ["= Simulation <simulation>", ""]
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
    L += _table("(auto, auto, auto, auto)", ("kind", "collisions", "smallest clearance", "r^safe"), crow)
    if s.first_violations:
        L += ["First safety violation per episode:", ""]
        L += _table("(auto, auto, auto, auto, auto)", ("episode", "step", "kind", "robots", "margin"),
                    [(str(e), str(st), esc(k), esc(rb), esc(f"{m:.4g}")) for e, st, k, rb, m in s.first_violations])
    if s.trajectory is not None:
        L += _figure(s.trajectory, figdir)
    return L


def _falsification(report: Report) -> list[str]:
    L = ["= Falsification <falsification>", ""]
    f = report.falsification
    if f is None:
        return L + [esc(report.falsification_note), ""]
    L += [esc(f"Budget {f.budget:g} s, seed {f.seed}."), ""]
    rows = [(esc(n), "yes" if fz else "no", str(ex), "-" if first is None else str(first), "-" if bm is None else esc(f"{bm:.4g}"))
            for n, fz, ex, first, bm in f.lemmas]
    L += _table("(auto, auto, auto, auto, auto)", ("lemma", "falsified", "examples", "simulations to first", "best margin"), rows)
    for lemma, why in f.left_out:
        L += [esc(f"Not attacked: {lemma}: {why}."), ""]
    if not f.premises_hold:
        L += [esc(f"Premises that do not hold for this file: {', '.join(f.failing_premises)}. The campaign draws its "
                  "cases from the region the checker accepts, so its counterexamples are parameter sets of their own."), ""]
    for lemma, name, what, text in f.counterexamples:
        L += [f"== Counterexample to {esc(lemma)}: {raw(name)}", "", esc(what), "",
              "Save the file below and replay it with #raw(\"encapverify replay FILE\"):", "",
              "#text(size: 7.5pt)[" + raw_block(text) + "]", ""]
    return L


def _derivations(report: Report) -> list[str]:
    L = ["= Derivations <derivations>", "",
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
            L += [f"{i}. {esc(st.text)}", ""]
            if text_of(st.latex) != st.text:  # a statement that is only its own words is not printed twice
                L += [f"  #text(size: 9pt)[{math(st.latex, block=True)}]", ""]
            L += [f"  #text(size: 8.5pt, fill: luma(90))[{mark} by {esc(st.method)}: {esc(st.detail)}]", ""]
        if d.results:
            L += ["Results:", ""] + [f"- {raw(name)}: {unbroken(latex)}" for name, latex in d.results] + [""]
        if d.notes:
            L += ["Notes on the paper:", ""] + [f"- {esc(n)}" for n in d.notes] + [""]
    return L


def _footer(report: Report) -> list[str]:
    L = ["= Reproducibility <reproducibility>", ""]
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
        from encapverify.outputs import atomic_write_bytes

        atomic_write_bytes(out, pdf)
