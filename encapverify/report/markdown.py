"""A :class:`~encapverify.report.model.Report` as GitHub-flavoured Markdown with LaTeX math.

Display math goes in fenced ``math`` blocks and inline math in ``$`...`$``, the two forms
code-hosting sites render reliably; figures are relative links into the directory written
beside the Markdown file. Rendering only: every value comes from the report model.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Sequence

from encapverify.report.derivcache import DerivationEntry
from encapverify.report.model import (
    AUDIT_INTRO,
    INTRO,
    THEORY_TEXT,
    AuditEntry,
    CheckEntry,
    Figure,
    Obligation,
    Report,
)
from encapverify.report.texmath import split_math, text_of
from encapverify.stats import rate_text

_MD_SPECIAL = re.compile(r"([\\`*_{}\[\]<>|$#!~])")

VERDICT_MARK = {"holds": "holds", "violated": "**violated**", "unknown": "*unknown*"}


def esc(text: str) -> str:
    """Plain text made literal in Markdown (tables included)."""
    return _MD_SPECIAL.sub(r"\\\1", text).replace("\n", " ")


def im(latex: str) -> str:
    """Inline math (a ``|`` would end a table cell, so it is spelled ``\\vert``)."""
    return f"$`{latex.replace('|', chr(92) + 'vert ')}`$" if latex else ""


def mixed(text: str) -> str:
    """Prose with ``$...$`` inline math."""
    return "".join(im(p) if is_math else esc(p) for is_math, p in split_math(text))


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


def _table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out + [""]


def _figure(fig: Figure, figdir: str) -> list[str]:
    lines = [f"![{esc(fig.title)}]({figdir}/{fig.filename})", ""]
    if fig.caption:
        lines += [f"*{esc(fig.caption)}*", ""]
    return lines


def render(report: Report, figdir: str) -> str:
    """The report as Markdown; figures are linked as ``figdir/<file>``."""
    L: list[str] = [f"# {esc(report.title)}", ""]
    counts = dict(report.counts)
    total = sum(counts.values())
    L += [f"**Verdict: {report.verdict}.** {total} checks: {counts.get('holds', 0)} hold, "
          f"{counts.get('violated', 0)} violated, {counts.get('unknown', 0)} unknown. "
          f"Parameter file {code(report.path)}.", ""]
    if report.theories:
        th = dict(report.theories)
        L += [f"Under the paper's premises: **{th.get('paper')}**; under the corrected theory: **{th.get('corrected')}**. "
              + esc(THEORY_TEXT), ""]
    L += [esc(INTRO), ""]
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
    while L and L[-1] == "":
        L.pop()
    return "\n".join(L) + "\n"


def _what_to_change(report: Report) -> list[str]:
    L = ["## What to change", ""]
    by = {c.id: c for c in report.checks}
    n_bad = sum(1 for cid, _ in report.repairs if by[cid].verdict == "violated")
    n_unk = len(report.repairs) - n_bad
    intro = []
    if n_bad:
        intro.append(f"{n_bad} premise{'s are' if n_bad != 1 else ' is'} violated")
    if n_unk:
        intro.append(f"{n_unk} undecided")
    L += [esc("; ".join(intro)) + ". The guarantees of the paper do not apply to this file until these change:", ""]
    for i, (cid, fix) in enumerate(report.repairs, 1):
        c = by[cid]
        L.append(f"{i}. {code(cid)} ({esc(c.paper)}, {c.verdict}): {esc(fix)}")
    return L + [""]


def _summary(report: Report) -> list[str]:
    L = ["## Summary", ""]
    rows = [(code(c.id), esc(c.paper), VERDICT_MARK.get(c.verdict, c.verdict), esc(c.margin)) for c in report.checks]
    L += _table(("check", "paper", "verdict", "margin"), rows) + [
        "Margins are the signed slack of each condition in its own units (positive: room to spare).", ""]
    bad = report.audit_attention()
    if bad:
        items = ", ".join(f"{code(a.check.id)} ({a.check.verdict}, margin {esc(a.check.margin)})" for a in bad)
        L += [f"**Beyond the paper:** {esc(audit_attention_text(bad))}: {items}. The verdict above, on the paper's "
              f"premises, stands; see [{esc(AUDIT_TITLE)}](#{slug(AUDIT_TITLE)}).", ""]
    return L


AUDIT_TITLE = "Corrected premises (beyond the paper)"


def audit_attention_text(bad: Sequence[AuditEntry]) -> str:
    """How many corrected premises are violated or undecided, in words."""
    n_bad = sum(1 for a in bad if a.check.verdict == "violated")
    parts = []
    if n_bad:
        parts.append(f"{n_bad} corrected premise{'s' if n_bad != 1 else ''} of the project's audit "
                     f"{'are' if n_bad != 1 else 'is'} violated")
    if len(bad) - n_bad:
        parts.append(f"{len(bad) - n_bad} undecided")
    return "; ".join(parts)


def obligation_group(report: Report, oid: str) -> str | None:
    """The lemma under whose heading of the proof obligations ``oid`` is listed."""
    for lemma, obs in report.obligation_groups:
        if any(o.id == oid for o in obs):
            return lemma
    return None


def obligation_group_heading(lemma: str, obs: Sequence[Obligation]) -> str:
    return f"{lemma}: {len(obs)} obligations, {status_counts(obs)}"


def _parameters(report: Report) -> list[str]:
    L = ["## Parameters", "", "Every number is the exact decimal the file states. Lengths share the file's unit.", ""]
    rows = [(esc(p.group), code(p.key), im(p.symbol), esc(p.value), esc(p.unit), esc(p.meaning)) for p in report.params]
    return L + _table(("group", "key", "symbol", "value", "unit", "meaning"), rows)


def _quantities(report: Report) -> list[str]:
    L = ["## Derived quantities", ""]
    if report.quantities_note:
        L += [esc(report.quantities_note), ""]
    rows = [(esc(q.name), im(q.symbol), esc(q.paper), im(q.closed), esc(q.decimal), esc(q.note)) for q in report.quantities]
    return L + _table(("quantity", "symbol", "paper", "closed form", "decimal", "note"), rows)


def _chain(c: CheckEntry, report: Report) -> str:
    by = {d.id: d for d in report.derivations}
    parts = []
    for cid in c.chain:
        d = by[cid]
        mark = "verified" if d.verified else "NOT verified"
        parts.append(f"[{esc(d.equation)}](#{slug(deriv_heading(d))}) ({len(d.steps)} steps, {mark})")
    return " → ".join(parts)


def _check_head(c: CheckEntry) -> list[str]:
    """Heading and the paper / verdict / method bullets of one check."""
    return [f"### {code(c.id)}: {c.verdict}", "",
            f"- Paper: {esc(c.paper)}", f"- Verdict: {VERDICT_MARK.get(c.verdict, c.verdict)}; margin {esc(c.margin)}",
            f"- Decided by: {esc(c.method) or 'n/a'}"]


def _check_body(c: CheckEntry, report: Report, condition: str, repair: str) -> list[str]:
    """Condition, this file's values, result, repair and derivation chain of one check."""
    L: list[str] = []
    if c.condition:
        L += [f"{condition}:", ""] + display(c.condition)
        if c.where:
            L += [f"where {im(c.where)}.", ""]
    if c.instance:
        L += [f"With this file's values: {im(c.instance)}", ""]
    L += [f"Result: {esc(c.message)}", ""]
    if c.repair:
        L += [f"**{repair}:** {esc(c.repair)}", ""]
    if c.chain:
        L += [f"Bound derived in: {_chain(c, report)}.", ""]
    return L


def _checks(report: Report) -> list[str]:
    L = ["## Checks", ""]
    for c in report.checks:
        L += _check_head(c) + [""]
        L += _check_body(c, report, "Condition", "What to change")
        obs = report.obligations_for(c.lemma)
        if obs:
            L += [f"{esc(c.lemma)} rests on {len(obs)} proof obligations: {esc(status_counts(obs))} "
                  f"(see [Proof obligations](#proof-obligations))." + refuted_text(obs, code), ""]
    return L


def _obligation_ref(report: Report, o: Obligation) -> str:
    groups = dict(report.obligation_groups)
    lemma = obligation_group(report, o.id)
    target = slug(esc(obligation_group_heading(lemma, groups[lemma]))) if lemma else "proof-obligations"
    claim = f": {esc(o.statement)}" if o.statement else ""
    return f"[{code(o.id)}](#{target}) ({esc(o.status)}{claim}; proofs/{esc(o.id)}.md)"


def _corrected_theory(report: Report) -> list[str]:
    if not report.corrected:
        return []
    rows = [(code(cid), VERDICT_MARK.get(v, v), esc(msg)) for cid, v, msg in report.corrected]
    return ["The corrected theory's own checks (docs/theory.md):", ""] + _table(("check", "verdict", "what it says"), rows)


def _audit(report: Report) -> list[str]:
    if not report.audit:
        return []
    L = [f"## {esc(AUDIT_TITLE)}", "", esc(AUDIT_INTRO), ""] + _corrected_theory(report)
    rows = [(code(a.check.id), esc(a.check.paper), VERDICT_MARK.get(a.check.verdict, a.check.verdict), esc(a.check.margin))
            for a in report.audit]
    L += _table(("check", "paper", "verdict", "margin"), rows)
    for a in report.audit:
        c = a.check
        L += _check_head(c)
        if a.refuted is not None:
            L.append(f"- The paper's claim, refuted: {_obligation_ref(report, a.refuted)}")
        if a.corrected is not None:
            L.append(f"- The corrected statement: {_obligation_ref(report, a.corrected)}")
        L.append("")
        L += _check_body(c, report, "Corrected condition", "Repair (beyond the paper)")
    return L


def status_counts(obs: Sequence[Obligation]) -> str:
    counts: dict[str, int] = {}
    for o in obs:
        counts[o.status] = counts.get(o.status, 0) + 1
    return ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))


def refuted_text(obs: Sequence[Obligation], fmt_id: Callable[[str], str]) -> str:
    bad = [o.id for o in obs if o.status != "proved"]
    if not bad:
        return ""
    return " Not proved as stated: " + ", ".join(fmt_id(b) for b in bad) + "."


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
        L += [f"### {esc(f.title)}", ""] + _figure(f, figdir)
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
    L += ["Collisions by kind (robot-steps closer than that kind's r_safe) and the smallest clearance seen:", ""]
    L += _table(("kind", "collisions", "smallest clearance", "r_safe"), crow)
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
