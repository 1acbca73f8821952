"""A :class:`~encapverify.reporting.model.Report` as GitHub-flavoured Markdown with LaTeX math.

The report opens with its summary (the verdicts, every premise with its verdict and margin,
what to change and where the detail is), ended by a rule; the detail follows. Every formula
is LaTeX: display math in fenced ``math`` blocks and inline math in ``$`...`$``, the two forms
code-hosting sites render reliably; a check's comparison is not printed a second time in plain
notation. Figures are relative links into the directory written beside the Markdown file.
Rendering only: every value comes from the report model.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence

from encapverify.reporting.derivcache import DerivationEntry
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
from encapverify.reporting.texmath import split_math, text_of
from encapverify.stats import rate_text

_MD_SPECIAL = re.compile(r"([\\`*_{}\[\]<>|$#!~])")

VERDICT_MARK = {"holds": "holds", "violated": "**violated**", "unknown": "*unknown*"}

AUDIT_TITLE = "Corrected premises (beyond the paper)"

PARAMETERS_INTRO = "Every number is the exact decimal the file states. Lengths share the file's unit."

SUMMARY_REPAIRS = 4
"""The most repairs the summary lists for each theory; the rest are in the detail."""

SUMMARY_END = "End of summary."
"""The last words of the summary: everything after them is detail."""


def esc(text: str) -> str:
    """Plain text made literal in Markdown (tables included)."""
    return _MD_SPECIAL.sub(r"\\\1", text).replace("\n", " ")


def im(latex: str) -> str:
    """Inline math (a ``|`` would end a table cell, so it is spelled ``\\vert``)."""
    return f"$`{latex.replace('|', chr(92) + 'vert ')}`$" if latex else ""


def mixed(text: str) -> str:
    """Prose with ``$...$`` inline math."""
    return parts(split_math(text))


def parts(pieces: Iterable[tuple[bool, str]]) -> str:
    """``(is_math, text)`` pieces: LaTeX as inline math, prose literal."""
    return "".join(im(p) if is_math else esc(p) for is_math, p in pieces)


def display(latex: str) -> list[str]:
    """A display formula (or its text, when it is only ``\\text{...}``)."""
    plain = text_of(latex)
    if plain is not None:
        return [f"> {esc(plain)}", ""]
    return ["```math", latex, "```", ""]


def code(text: str) -> str:
    return f"`{text}`"


def slug(heading: str) -> str:
    """The anchor a code-hosting site gives a heading: lower case, punctuation dropped, spaces to hyphens."""
    s = heading.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def deriv_heading(d: DerivationEntry) -> str:
    return f"{d.equation}: {d.title}"


def check_heading(c: CheckEntry) -> str:
    return f"{code(c.id)}: {c.verdict}"


def _table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out + [""]


def _figure(fig: Figure, figdir: str) -> list[str]:
    lines = [f"![{esc(text_only(fig.title))}]({figdir}/{fig.filename})", ""]
    if fig.caption:
        lines += [f"*{mixed(fig.caption)}*", ""]
    return lines


def text_only(text: str) -> str:
    """Prose with ``$...$`` math reduced to its letters (an image's alternative text)."""
    return "".join(re.sub(r"\\(text|mathrm)\{([^}]*)\}", r"\2", p).replace("\\", "") if m else p
                   for m, p in split_math(text))


def sections(report: Report) -> list[tuple[str, str]]:
    """The detail sections the summary points to, as (Typst label, heading), in order."""
    out = [("parameters", "Parameters"), ("derived-quantities", "Derived quantities"), ("checks", "Checks")]
    if report.audit or report.corrected:
        out.append(("corrected-premises", AUDIT_TITLE))
    out += [("proof-obligations", "Proof obligations"), ("design-plots", "Design plots")]
    if report.simulation is not None:
        out.append(("simulation", "Simulation"))
    if report.falsification is not None:
        out.append(("falsification", "Falsification"))
    return out + [("derivations", "Derivations"), ("reproducibility", "Reproducibility")]


def theory_counts(checks: Sequence[CheckEntry]) -> str:
    """``7 checks: 5 hold, 1 violated, 1 unknown``."""
    n = {v: sum(1 for c in checks if c.verdict == v) for v in ("holds", "violated", "unknown")}
    return (f"{len(checks)} further check{'s' if len(checks) != 1 else ''}: {n['holds']} hold, {n['violated']} violated, "
            f"{n['unknown']} unknown")


def render(report: Report, figdir: str) -> str:
    """The report as Markdown; figures are linked as ``figdir/<file>``."""
    L: list[str] = [f"# {esc(report.title)}", ""]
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
    while L and L[-1] == "":
        L.pop()
    return "\n".join(L) + "\n"


# --------------------------------------------------------------------------------------
# The summary


def _premise_rows(entries: Sequence[CheckEntry], anchor: str | None = None) -> list[tuple[str, str, str]]:
    return [(f"[{code(c.id)}](#{anchor or slug(check_heading(c))})", VERDICT_MARK.get(c.verdict, c.verdict), esc(c.margin))
            for c in entries]


def _changes(report: Report) -> list[str]:
    by = {c.id: c for c in report.checks}
    L = ["**What to change**", ""]
    if report.repairs:
        L += ["For the paper's guarantees:", ""]
        for i, (cid, fix) in enumerate(report.repairs[:SUMMARY_REPAIRS], 1):
            L.append(f"{i}. {code(cid)} ({by[cid].verdict}): {esc(fix)}")
        more = len(report.repairs) - SUMMARY_REPAIRS
        if more > 0:
            L.append(f"{SUMMARY_REPAIRS + 1}. and {more} more, each in its section of [Checks](#checks).")
        L.append("")
    else:
        L += ["For the paper's guarantees: nothing; every premise of the paper holds.", ""]
    bad = report.corrected_attention()
    if report.theories and bad:
        fixable = [c for c in bad if c.method != "theory" and c.repair]
        rest = [c for c in bad if c not in fixable]
        L += ["For the corrected theory:", ""]
        L += [f"- {code(c.id)} ({c.verdict}): {esc(c.repair or '')}" for c in fixable[:SUMMARY_REPAIRS]]
        if len(fixable) > SUMMARY_REPAIRS:
            L.append(f"- and {len(fixable) - SUMMARY_REPAIRS} more, in [{esc(AUDIT_TITLE)}](#{slug(AUDIT_TITLE)}).")
        if rest:
            why = ("open links of the corrected theory, unknown whatever the parameters (docs/theory.md)."
                   if all(c.method == "theory" for c in rest) else f"undecided; see [{esc(AUDIT_TITLE)}](#{slug(AUDIT_TITLE)}).")
            L.append(f"- {', '.join(code(c.id) for c in rest)}: {why}")
        L.append("")
    return L


def _summary(report: Report) -> list[str]:
    counts = dict(report.counts)
    total = sum(counts.values())
    L = ["## Summary", "", f"Parameter file {code(report.path)}.", ""]
    rows = [("the paper's premises (the verdict of this report)", f"**{report.verdict}**",
             f"{total} checks: {counts.get('holds', 0)} hold, {counts.get('violated', 0)} violated, "
             f"{counts.get('unknown', 0)} unknown")]
    th = dict(report.theories)
    corrected = report.corrected_theory_checks()
    if report.theories:
        rows.append(("the corrected theory (docs/theory.md)", f"**{th.get('corrected', '')}**", theory_counts(corrected)))
    L += _table(("theory", "verdict", "checks"), rows)
    L += ["**The paper's premises**", ""] + _table(("premise", "verdict", "margin"), _premise_rows(report.checks))
    if report.theories and corrected:
        audit_anchor = None if report.audit else slug(AUDIT_TITLE)
        L += ["**The corrected theory: the audit's corrected premises and its own checks**", ""]
        L += _table(("premise", "verdict", "margin"),
                    _premise_rows([a.check for a in report.audit], audit_anchor)
                    + _premise_rows(report.corrected_checks, slug(AUDIT_TITLE)))
    L += ["Margins are the signed slack of each condition in its own units (positive: room to spare).", ""]
    L += [f"**Evidence:** {esc(line)}" if k == 0 else f"**{esc(line)}**" for k, line in enumerate(report.evidence_lines())]
    if report.evidence_lines():
        L.append("")
    L += _changes(report)
    L += ["**Where the detail is:** " + " · ".join(f"[{esc(title)}](#{slug(title)})" for _, title in sections(report)), "",
          f"*{esc(SUMMARY_END)}*", "", "---", ""]
    return L


# --------------------------------------------------------------------------------------
# The detail


def obligation_group(report: Report, oid: str) -> str | None:
    """The lemma under whose heading of the proof obligations ``oid`` is listed."""
    for lemma, obs in report.obligation_groups:
        if any(o.id == oid for o in obs):
            return lemma
    return None


def obligation_group_heading(lemma: str, obs: Sequence[Obligation]) -> str:
    return f"{lemma}: {len(obs)} obligations, {status_counts(obs)}"


def _parameters(report: Report) -> list[str]:
    L = ["## Parameters", "", PARAMETERS_INTRO, ""]
    if report.defaults_known and any(p.default for p in report.params):
        L += ["Values marked *(default)* are not set in the file: encapverify took its default.", ""]
    rows = [(esc(p.group), code(p.key), im(p.symbol), esc(p.value) + (" *(default)*" if p.default else ""), esc(p.unit),
             mixed(p.meaning)) for p in report.params]
    return L + _table(("group", "key", "symbol", "value", "unit", "meaning"), rows)


def _quantities(report: Report) -> list[str]:
    L = ["## Derived quantities", ""]
    if report.quantities_note:
        L += [esc(report.quantities_note), ""]
    rows = [(mixed(q.name), im(q.symbol), esc(q.paper), im(q.closed), esc(q.decimal), mixed(q.shown_note or q.note))
            for q in report.quantities]
    return L + _table(("quantity", "symbol", "paper", "closed form", "decimal", "note"), rows)


def _chain(c: CheckEntry, report: Report) -> str:
    by = {d.id: d for d in report.derivations}
    items = []
    for cid in c.chain:
        d = by[cid]
        mark = "verified" if d.verified else "NOT verified"
        items.append(f"[{esc(d.equation)}](#{slug(deriv_heading(d))}) ({len(d.steps)} steps, {mark})")
    return " → ".join(items)


def _check_head(c: CheckEntry) -> list[str]:
    """Heading and the paper / verdict / method bullets of one check."""
    return [f"### {check_heading(c)}", "",
            f"- Paper: {mixed(shown_paper(c.paper))}", f"- Verdict: {VERDICT_MARK.get(c.verdict, c.verdict)}; margin {esc(c.margin)}",
            f"- {esc(decided_by(c.method, c.id)) or 'Decided by: n/a'}"]


def _check_body(c: CheckEntry, report: Report, condition: str, repair: str) -> list[str]:
    """Condition, this file's values, result, repair and derivation chain of one check."""
    L: list[str] = []
    if c.condition:
        L += [f"{condition}:", ""] + display(c.condition)
        if c.where:
            L += [f"where {im(c.where)}.", ""]
    result = parts(c.result)
    if c.instance:
        who = f" ({esc(c.instance_of)})" if c.instance_of else ""
        L += [f"With this file's values{who}: {im(c.instance)}." + (f" {result}" if result else ""), ""]
    elif result:
        L += [f"Result: {result}", ""]
    if c.repair:
        L += [f"**{repair}:** {esc(c.repair)}", ""]
    if c.chain:
        L += [f"Bound derived in: {_chain(c, report)}.", ""]
    return L


def _checks(report: Report) -> list[str]:
    L = ["## Checks", "", esc(INTRO), ""]
    groups = dict(report.obligation_groups)
    for c in report.checks:
        L += _check_head(c) + [""]
        L += _check_body(c, report, "Condition", "What to change")
        obs = report.obligations_for(c.lemma)
        if obs:
            target = (slug(esc(obligation_group_heading(c.lemma, groups[c.lemma]))) if c.lemma in groups
                      else "proof-obligations")
            L += [f"{esc(c.lemma)} rests on {len(obs)} proof obligations, {esc(status_counts(obs))}: "
                  f"[Proof obligations](#{target}).", ""]
    return L


def _obligation_ref(report: Report, o: Obligation, claim: bool = True) -> str:
    """An obligation linked to its table, with its status, its claim unless ``claim`` is false (the
    corrected condition shown below says it), and its file."""
    groups = dict(report.obligation_groups)
    lemma = obligation_group(report, o.id)
    target = slug(esc(obligation_group_heading(lemma, groups[lemma]))) if lemma else "proof-obligations"
    said = f": {esc(o.statement)}" if o.statement and claim else ""
    return f"[{code(o.id)}](#{target}) ({esc(o.status)}{said}; proofs/{esc(o.id)}.md)"


def _corrected_theory(report: Report) -> list[str]:
    if not report.corrected_checks:
        return []
    rows = [(code(c.id), VERDICT_MARK.get(c.verdict, c.verdict),
             (im(c.condition) + (f" where {im(c.where)}" if c.where else "")) if c.condition else esc(c.message), esc(c.margin))
            for c in report.corrected_checks]
    return (["The corrected theory's own checks (docs/theory.md): each condition, or why it is open:", ""]
            + _table(("check", "verdict", "condition", "margin"), rows))


def _audit(report: Report) -> list[str]:
    if not report.audit and not report.corrected:
        return []
    L = [f"## {esc(AUDIT_TITLE)}", "", esc(AUDIT_INTRO), ""]
    if report.theories:
        L += [esc(THEORY_TEXT), ""]
    L += _corrected_theory(report)
    for a in report.audit:
        c = a.check
        L += _check_head(c)
        if a.refuted is not None:
            L.append(f"- The paper's claim, refuted: {_obligation_ref(report, a.refuted)}")
        if a.corrected is not None:
            L.append(f"- The corrected statement: {_obligation_ref(report, a.corrected, claim=not c.condition)}")
        L.append("")
        L += _check_body(c, report, "Corrected condition", "Repair (beyond the paper)")
    return L


def status_counts(obs: Sequence[Obligation]) -> str:
    counts: dict[str, int] = {}
    for o in obs:
        counts[o.status] = counts.get(o.status, 0) + 1
    return ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))


OBLIGATIONS_INTRO = ("The claims of the paper that the lemmas rest on, each an SMT-LIB 2 file in proofs/ decided by z3. "
                     "proved: the claim holds for all values; refuted: the claim as stated is false and z3 gives a "
                     "counterexample (a corrected obligation, kind corrected, states what does hold).")


def _obligations(report: Report) -> list[str]:
    L = ["## Proof obligations", ""]
    if not report.obligations:
        return L + [esc(report.obligations_note), ""]
    L += [esc(OBLIGATIONS_INTRO), ""]
    if report.obligations_note:
        L += [esc(report.obligations_note), ""]
    for lemma, obs in report.obligation_groups:
        L += [f"### {esc(obligation_group_heading(lemma, obs))}", ""]
        rows = [(code(o.id), esc(o.paper), esc(o.kind), esc(o.status), esc(o.statement)) for o in obs]
        L += _table(("obligation", "paper", "kind", "status", "claim"), rows)
    return L


def _figures(report: Report, figdir: str) -> list[str]:
    L = ["## Design plots", ""]
    if not report.figures:
        return L + [esc(report.figures_note), ""]
    for f in report.figures:
        L += [f"### {mixed(f.title)}", ""] + _figure(f, figdir)
    return L


def _simulation(report: Report, figdir: str) -> list[str]:
    L = ["## Simulation", ""]
    s = report.simulation
    if s is None:
        return L + [esc(report.simulation_note), ""]
    L += [f"{s.episodes} episodes of {s.steps} steps, {s.robots} robots, seed {s.seed} (kernel {esc(s.kernel)}).", ""]
    rows = [("success rate", esc(rate_text(round(s.success_rate * s.episodes), s.episodes))),
            ("median time to encapsulation", "-" if s.median_time is None else f"{s.median_time:g} steps"),
            ("mean time to encapsulation", "-" if s.mean_time is None else f"{s.mean_time:.1f} steps"),
            ("median path length", "-" if s.median_path_length is None else f"{s.median_path_length:.2f}"),
            ("episodes with a collision", str(s.episodes_with_collisions)),
            ("deadlock steps", str(s.deadlock_steps))]
    L += _table(("measure", "value"), rows)
    crow = [(k, str(n), "-" if clr is None else f"{clr:.5g}", esc(rs)) for (k, n), (_, clr, rs) in zip(s.collisions, s.min_clearance, strict=True)]
    safe = im(r"r^{\text{safe}}")
    L += [f"Collisions by kind (robot-steps closer than that kind's {safe}) and the smallest clearance seen:", ""]
    L += _table(("kind", "collisions", "smallest clearance", safe), crow)
    if s.first_violations:
        L += ["First safety violation per episode:", ""]
        L += _table(("episode", "step", "kind", "robots", "margin"),
                    [(str(e), str(st), k, esc(rb), f"{m:.4g}") for e, st, k, rb, m in s.first_violations])
    if s.trajectory is not None:
        L += _figure(s.trajectory, figdir)
    return L


def _falsification(report: Report) -> list[str]:
    L = ["## Falsification", ""]
    f = report.falsification
    if f is None:
        return L + [esc(report.falsification_note), ""]
    L += [f"Budget {f.budget:g} s, seed {f.seed}.", ""]
    rows = [(esc(n), "yes" if fz else "no", str(ex), "-" if first is None else str(first), "-" if bm is None else f"{bm:.4g}")
            for n, fz, ex, first, bm in f.lemmas]
    L += _table(("lemma", "falsified", "examples", "simulations to first", "best margin"), rows)
    for lemma, why in f.left_out:
        L += [esc(f"Not attacked: {lemma}: {why}."), ""]
    if not f.premises_hold:
        L += [esc(f"Premises that do not hold for this file: {', '.join(f.failing_premises)}. The campaign draws its "
                  "cases from the region the checker accepts, so its counterexamples are parameter sets of their own."), ""]
    for lemma, name, what, text in f.counterexamples:
        L += [f"### Counterexample to {esc(lemma)}: {code(name)}", "", esc(what), "",
              "Save the file below and replay it with `encapverify replay FILE`:", "", "```toml", text.rstrip("\n"), "```", ""]
    return L


def _derivations(report: Report) -> list[str]:
    L = ["## Derivations", "",
         "Each bound the checker evaluates is rebuilt from the paper's premises step by step; every step is "
         "verified exactly (sympy simplification to zero, or z3 on its polynomial form). Symbols:", ""]
    L += [f"- {im(sym)}: {mixed(meaning)}" for sym, meaning in report.symbols] + [""]
    for d in report.derivations:
        L += [f"### {esc(deriv_heading(d))}", ""]
        L += [f"{esc(d.paper)}. " + ("Every step verified." if d.verified else f"**{len([s for s in d.steps if not s.verified])} step(s) not verified.**"), ""]
        L += ["Premises:", ""] + [f"- {esc(p)}" for p in d.premises] + [""]
        for i, st in enumerate(d.steps, 1):
            mark = "verified" if st.verified else "**NOT verified**"
            L += [f"{i}. {esc(st.text)}", ""]
            if text_of(st.latex) != st.text:  # a statement that is only its own words is not printed twice
                L += ["   " + x if x else "" for x in display(st.latex)]
            L += [f"   *{mark} by {esc(st.method)}: {esc(st.detail)}*", ""]
        if d.results:
            L += ["Results:", ""]
            for name, latex in d.results:
                L += [f"- {code(name)}: {im(latex)}"]
            L += [""]
        if d.notes:
            L += ["Notes on the paper:", ""] + [f"- {esc(n)}" for n in d.notes] + [""]
    return L


def _footer(report: Report) -> list[str]:
    L = ["## Reproducibility", ""]
    L += _table(("input", "value"), [(esc(k), code(v) if k.startswith(("sha256", "command", "parameter")) else esc(v)) for k, v in report.footer])
    L += _table(("package", "version"), [(esc(k), esc(v)) for k, v in report.versions])
    L += ["The same inputs and package versions give this file byte for byte.", ""]
    return L
