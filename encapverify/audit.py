"""The audit of the paper's claims and bounds, rendered from the proof obligations (Secs. IV-V).

``python -m encapverify.audit --write`` regenerates ``docs/audit.md`` from the obligations of
:mod:`encapverify.proofs`, their recorded statuses (which ``encapverify prove`` re-decides in CI)
and the exact values of the bounds for ``examples/reference.toml``. ``--run`` decides every
obligation with z3 first and refuses to write when a status differs from the record.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from decimal import ROUND_HALF_EVEN, Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any

from encapverify import proofs
from encapverify.params import Params, fmt, load


def _root() -> Path:
    """The repository: beside the package, else the working directory (an installed package)."""
    here = Path(__file__).resolve().parent.parent
    for cand in (here, Path.cwd()):
        if (cand / "examples" / "reference.toml").is_file():
            return cand
    return here


ROOT = _root()
REFERENCE = ROOT / "examples" / "reference.toml"
AUDIT = ROOT / "docs" / "audit.md"

CORRECTIONS: dict[str, tuple[str, ...]] = {
    "v1.reading.signed": ("v1.reading",),
    "v1.estimate": ("v1.estimate.outside",),
    "v1.estimate.defined": (),
    "eq6.closest": ("eq6.closest.far",),
    "eq8.step": ("eq8.step.worst",),
    "eq12.corner": ("eq12.corner.obtuse",),
    "v2.influence_rsafe": ("eq10.point",),
    "eq14.solution_set": ("eq14.exact", "eq14.far"),
    "eq14.sign": ("eq14.exact", "eq13.triangle"),
    "eq14.step": ("eq14.exact",),
    "eq13.feasible": ("eq13.infeasible", "cert.reciprocal"),
    "eq13.flanking": ("eq13.triangle", "zero.unseen"),
    "eq17.asymmetric": ("eq17.positive",),
    "eq18.anywhere": ("eq18.inner",),
    "v5.annulus": ("v5.annulus.exact",),
}
"""For each claim that fails as stated, the obligations that state what does hold."""


@dataclass(frozen=True)
class Bound:
    """One bound of the paper beside the exact supremum of its own geometric argument."""

    name: str
    paper: str
    paper_form: str
    exact_form: str
    obligations: tuple[str, ...]
    paper_value: Any  # sympy number for the reference design
    exact_value: Any
    kind: str  # "upper" (larger is looser) or "lower" (smaller is looser)
    comment: str


def _q(x: Fraction) -> Any:
    import sympy as sp

    return sp.Rational(x.numerator, x.denominator)


def dec(x: Any, places: int = 5) -> str:
    """A sympy number to ``places`` decimals, deterministically (60-digit evaluation)."""
    import sympy as sp

    v = Decimal(str(sp.N(x, 60)))
    return str(v.quantize(Decimal(1).scaleb(-places), rounding=ROUND_HALF_EVEN))


def bounds(prm: Params) -> list[Bound]:
    """Every bound of Lemmas V.2, V.3 and V.5 for one parameter file, paper against exact."""
    import sympy as sp

    rob, t = prm.robot, prm.targets[0]
    r, rs, dm = _q(rob.radius), _q(rob.r_safe), _q(rob.d_max)
    rgs, R, re = _q(t.r_safe), _q(t.r_encap), _q(prm.environment.r_safe)
    ell = _q(rob.beta) + r
    c = sp.cos(sp.pi * _q(rob.half_max_gap_deg()) / 180)

    def g(x: Any) -> Any:
        return sp.sqrt(x * x + r * r - 2 * r * x * c)

    U = sp.sqrt(rs * rs + r * r + 2 * rs * r * c)

    def n0(rad: Any) -> Any:
        return 2 * sp.pi / sp.acos(1 - ell * ell / (2 * rad * rad))

    return [
        Bound("Eq. 10 threshold distance, robots", "Eq. 10", "d_max + sqrt(r_s^2 + r_r^2 - 2 r_r r_s cos a)",
              "sqrt((r_s + d_max)^2 + r_r^2 - 2 (r_s + d_max) r_r cos a)", ("eq10.point", "eq10.point.tight"),
              dm + g(rs), g(rs + dm), "upper",
              "a larger threshold distance (smaller I^safe) fires earlier; the exact one still fires in time"),
        Bound("Eq. 10 threshold distance, targets", "Eq. 10", "d_max + sqrt(r_g^2 + r_r^2 - 2 r_r r_g cos a)",
              "sqrt((r_g + d_max)^2 + r_r^2 - 2 (r_g + d_max) r_r cos a)", ("eq10.point", "eq10.point.tight"),
              dm + g(rgs), g(rgs + dm), "upper", "as for robots, with r_g^safe"),
        Bound("Eq. 10 threshold distance, boundary edge", "Eq. 10, L_e of docs/interface.md section 1",
              "d_max + sqrt(r_e^2 + r_r^2 - 2 r_r r_e cos a)", "r_e + d_max - r_r cos a",
              ("eq10.line", "eq10.line.tight"), dm + g(re), re + dm - r * c, "upper",
              "perpendicular distance of the nearest sensor from the edge's line"),
        Bound("beta_r upper limit", "Lemma V.3 (2)", "r_r^safe + r_r cos a",
              "sqrt(r_s^2 + r_r^2 + 2 r_s r_r cos a) (attained: beta_r may equal it)",
              ("v3.upper", "v3.upper.tight"), rs + r * c, U, "upper",
              "the paper projects the far sensor onto the line between the robots"),
        Bound("beta_r lower limit", "Lemma V.3 (2)", "B_r^-1(I_r^safe) + d_max = 2 d_max + sqrt(r_s^2 + r_r^2 - 2 r_r r_s cos a)",
              "sqrt((r_s + 2 d_max)^2 + r_r^2 - 2 (r_s + 2 d_max) r_r cos a)", ("zero.unseen", "zero.unseen.tight"),
              2 * dm + g(rs), g(rs + 2 * dm), "lower",
              "under the reading that makes the bound necessary: a robot no sensor sees must be at least "
              "r_s + 2 d_max away (the paper gives no other argument for it)"),
        Bound("d_max (Eq. 17)", "Lemma V.3 (3), Eq. 17", "(r_s + r_r cos a - sqrt(r_s^2 + r_r^2 - 2 r_s r_r cos a)) / 2",
              "(U - sqrt(r_s^2 + r_r^2 - 2 r_s r_r cos a)) / 2 with Eq. 10 kept; r_r cos a with both limits exact",
              ("eq17.tight", "eq17.exact_both", "eq17.family"), (rs + r * c - g(rs)) / 2, (U - g(rs)) / 2, "upper",
              f"with both limits of beta_r exact the supremum is r_r cos a = {dec(r * c)}"),
        Bound("robots per target n_0 (Eq. 18)", "Lemma V.5 (1), Eq. 18", "2 pi / acos(1 - (beta_r + r_r)^2 / (2 r_encap^2))",
              "the same on the outer circle (exact); 2 pi / acos(1 - (beta_r + r_r)^2 / (2 r_gsafe^2)) on every circle of the annulus",
              ("eq18.outer", "eq18.anywhere", "eq18.inner"), n0(R), n0(rgs), "upper",
              "robots stop wherever they are in the annulus; at r_g^safe the chord is shorter"),
        Bound("r_g^encap lower limit", "Lemma V.5 (2)", "r_g^safe + 2 d_max",
              "r_r + 2 d_max + sqrt(r_gs^2 + r_r^2 - 2 r_r r_gs cos a)", ("v5.annulus", "v5.annulus.exact"),
              rgs + 2 * dm, r + 2 * dm + g(rgs), "lower",
              "the paper's limit is too small: avoidance can fire up to r_r + the threshold distance from the centre"),
    ]


def _violates_v5(prm: Params) -> bool:
    b = next(x for x in bounds(prm) if x.name == "r_g^encap lower limit")
    return bool(_q(prm.targets[0].r_encap) < b.exact_value)


def fig5_rows(prm: Params, ps: tuple[int, ...] = (3, 4, 5, 6, 7, 8, 10, 12, 16, 24, 32, 64)) -> list[tuple[int, str, str, str]]:
    """Eq. 17's bound and its exact versions, divided by r_r, at the file's r_s / r_r (Fig. 5)."""
    import sympy as sp

    k = _q(prm.robot.r_safe) / _q(prm.robot.radius)
    rows = []
    for p in ps:
        c = sp.cos(sp.pi / p)
        g = sp.sqrt(k * k + 1 - 2 * k * c)
        U = sp.sqrt(k * k + 1 + 2 * k * c)
        rows.append((p, dec((k + c - g) / 2, 4), dec((U - g) / 2, 4), dec(c, 4)))
    return rows


CATEGORY_TAG = {"stated": "stated by the paper", "proof": "a step of a proof", "implicit": "implicit in the paper"}


def counts(statuses: Mapping[str, str] | None = None) -> dict[str, tuple[int, int]]:
    """For each category, (obligations, refuted ones): what the headline says."""
    st = dict(statuses) if statuses is not None else {o.id: o.expected for o in proofs.OBLIGATIONS}
    return {c: (sum(o.category == c for o in proofs.OBLIGATIONS),
                sum(o.category == c and st[o.id] == "refuted" for o in proofs.OBLIGATIONS))
            for c in proofs.CATEGORIES}


def severity_counts(statuses: Mapping[str, str] | None = None) -> dict[str, int]:
    """How many refuted claims against the paper (stated, proof, implicit) have each severity."""
    st = dict(statuses) if statuses is not None else {o.id: o.expected for o in proofs.OBLIGATIONS}
    bad = [o for o in proofs.OBLIGATIONS if st[o.id] == "refuted" and o.category in proofs.AGAINST_THE_PAPER]
    return {s: sum(o.severity == s for o in bad) for s in proofs.SEVERITIES}


def _fail(n: int) -> str:
    return f"{n} {'fails' if n == 1 else 'fail'}"


def headline(statuses: Mapping[str, str] | None = None) -> str:
    """The audit's first sentences: failures per category; ``not_claimed`` items are not counted."""
    c = counts(statuses)
    sv = severity_counts(statuses)
    n_nc = c["not_claimed"][1]
    failures = sum(c[k][1] for k in proofs.AGAINST_THE_PAPER)
    return (f"Of {c['stated'][0]} claims the paper states, {_fail(c['stated'][1])}; of {c['proof'][0]} steps its "
            f"proofs rely on, {_fail(c['proof'][1])}; of {c['implicit'][0]} conditions the algorithm needs and the "
            f"paper leaves implicit, {_fail(c['implicit'][1])}; {n_nc} stronger "
            f"{'reading' if n_nc == 1 else 'readings'} than the paper's {'is' if n_nc == 1 else 'are'} refuted too "
            f"but kept as remarks, not counted against it. Of those {failures} failures, "
            f"{sv['collision']} can let robots collide, {sv['deadlock']} can deadlock them, "
            f"{sv['missed encapsulation']} can leave a target unencapsulated, and {sv['nothing']} "
            f"{'changes' if sv['nothing'] == 1 else 'change'} nothing a user of the paper's bounds would see.")


def _status_word(ob: proofs.Obligation, status: str) -> str:
    if status == "proved":
        return "holds" if ob.category != "tightness" else "exact"
    if status == "refuted":
        return "does not hold"
    return "unknown"


def _witness_table(ob: proofs.Obligation) -> list[str]:
    if ob.witness is None:
        return []
    label, values = proofs.witness_values(ob)
    lines = ["| variable | value |", "|---|---|"]
    for k, v in values.items():
        shown = "see the note" if callable(v) and not hasattr(v, "is_Number") else proofs.show_value(v)
        lines.append(f"| `{k}` | {shown} |")
    return ([f"Block `{label}`:", ""] if label else []) + lines + [""]


def _refuted_body(o: proofs.Obligation, st: Mapping[str, str], out: list[str]) -> None:
    """A refuted obligation in the audit: claim, the paper's words, severity, counterexample, corrections."""
    w = out.append
    w(f"*{o.paper}.* {o.statement}")
    w("")
    w(f"**The paper's words** ({o.section}):")
    w("")
    w(f"> {o.quote}")
    w("")
    w(f"**Severity: {o.severity}.** {o.severity_note}")
    w("")
    w("**Does not hold.** Exact counterexample:")
    w("")
    out.extend(_witness_table(o))
    if o.note:
        w(o.note)
        w("")
    fixes = CORRECTIONS.get(o.id, ())
    if fixes:
        w("**What holds instead:**" if o.category == "not_claimed" else
          "**Corrected statement" + ("s" if len(fixes) > 1 else "") + ":**")
        w("")
        for f in fixes:
            fo = proofs.BY_ID[f]
            w(f"- [`{f}`](../proofs/{f}.md) ({st[f]}): {fo.statement}")
        w("")
    else:
        w("**No corrected statement:** the algorithm must choose a value (see the note).")
        w("")


def render(statuses: Mapping[str, str] | None = None, reference: Path = REFERENCE) -> str:
    """docs/audit.md as text."""
    st = dict(statuses) if statuses is not None else {o.id: o.expected for o in proofs.OBLIGATIONS}
    prm = load(reference)
    obs = proofs.OBLIGATIONS
    refuted_claims = [o for o in obs if st[o.id] == "refuted" and o.category in proofs.AGAINST_THE_PAPER]
    remarks = [o for o in obs if st[o.id] == "refuted" and o.category == "not_claimed"]
    held = [o for o in obs if st[o.id] == "proved" and o.category in ("stated", "proof")]
    out: list[str] = []
    w = out.append
    w("# Audit of the paper's claims")
    w("")
    w("Generated by `python -m encapverify.audit --write` from the proof obligations in "
      "[`proofs/`](../proofs/README.md); do not edit. Every status below is decided by z3 from the "
      "obligation's SMT-LIB file (`encapverify prove` re-decides them all in CI and fails when one "
      "changes), every counterexample is checked with exact arithmetic, and every number is computed "
      f"exactly from [`{reference.relative_to(ROOT) if reference.is_relative_to(ROOT) else reference}`]"
      "(../examples/reference.toml) and rounded only for display. `a` is half the largest gap between "
      "adjacent sensors (pi/p for p equally spaced sensors).")
    w("")
    w("**In short.** " + headline(st) + " Every failure comes with an exact counterexample, the paper's words "
      "it tests and, where one exists, a corrected statement that is proved. The bounds of Lemma V.3 are valid "
      "but loose; Lemma V.5 (2)'s bound is too small"
      + (", and the reference design violates the corrected one." if _violates_v5(prm) else "."))
    w("")
    w("Categories: " + "; ".join(f"`{k}`, {v}" for k, v in proofs.CATEGORIES.items()) + ". Severities, what a "
      "user of the paper's bounds would see go wrong: "
      + "; ".join(f"`{k}`, {v}" for k, v in proofs.SEVERITIES.items()) + ".")
    w("")
    w("## Every obligation")
    w("")
    w("| obligation | paper | category | status | severity | claim |")
    w("|---|---|---|---|---|---|")
    for o in obs:
        sev = o.severity if st[o.id] == "refuted" and o.severity else "-"
        w(f"| [`{o.id}`](../proofs/{o.id}.md) | {o.paper} | {o.category} | {st[o.id]} ({_status_word(o, st[o.id])}) "
          f"| {sev} | {o.title} |")
    w("")
    w("## Claims that do not hold as stated")
    w("")
    for o in refuted_claims:
        w(f"### `{o.id}`: {o.title} ({CATEGORY_TAG[o.category]})")
        w("")
        _refuted_body(o, st, out)
    w("## Stronger readings kept as remarks")
    w("")
    w("Each of these is refuted, but the paper does not claim it: its words, quoted below, say less. They "
      "are not counted against the paper.")
    w("")
    for o in remarks:
        w(f"### `{o.id}`: {o.title} (not claimed)")
        w("")
        _refuted_body(o, st, out)
    w("## Claims that hold")
    w("")
    for o in held:
        w(f"- [`{o.id}`](../proofs/{o.id}.md) ({o.paper}): {o.title}.")
    for o in obs:
        if o.category == "implicit" and st[o.id] == "proved":
            w(f"- [`{o.id}`](../proofs/{o.id}.md) ({o.paper}, implicit in the paper): {o.title}.")
    w("")
    w("## Tightness of the bounds")
    w("")
    w("For each bound: the paper's form, the exact supremum (or infimum) for which the lemma's own "
      "geometric argument still holds, and both values for the reference design. Slack is how much "
      "room the paper's bound gives away; a negative slack means the paper's bound is not enough.")
    w("")
    w("| bound | paper | exact | obligations | paper (reference) | exact (reference) | slack |")
    w("|---|---|---|---|---|---|---|")
    for b in bounds(prm):
        slack = (b.exact_value - b.paper_value) if b.kind == "upper" else (b.paper_value - b.exact_value)
        if b.name.startswith("Eq. 10") or b.name.startswith("robots per target"):
            slack = b.paper_value - b.exact_value
        obl = ", ".join(f"[`{x}`](../proofs/{x}.md)" for x in b.obligations)
        w(f"| {b.name} ({b.paper}) | `{b.paper_form}` | `{b.exact_form}` | {obl} | {dec(b.paper_value)} | "
          f"{dec(b.exact_value)} | {dec(slack)} |")
    w("")
    for b in bounds(prm):
        w(f"- *{b.name}*: {b.comment}.")
    w("")
    w("Signs: for the Eq. 10 threshold distances the slack is paper minus exact (the paper's threshold "
      "fires earlier than it must); for the upper limits (beta_r, d_max) it is exact minus paper (room "
      "the paper forbids); for the lower limits it is paper minus exact (room the paper demands); for "
      "n_0 it is the loss when the robots rest at r_g^safe instead of r_g^encap.")
    w("")
    w("Further exact results: the heading ranges of Eqs. 9 and 12 are the largest possible "
      "([`eq9.maximal`](../proofs/eq9.maximal.md), [`eq12.maximal`](../proofs/eq12.maximal.md)); "
      "`p >= 3` is necessary ([`eq17.p_le_2`](../proofs/eq17.p_le_2.md)) and, for equally spaced sensors "
      "with r_r^safe >= 2 r_r, sufficient ([`eq17.p3`](../proofs/eq17.p3.md)); for any placement the "
      "bound is positive exactly when 4 r_r^safe cos a > r_r sin^2 a "
      "([`eq17.positive`](../proofs/eq17.positive.md)), so asymmetric placements are governed by their "
      "largest gap, not by p ([`eq17.asymmetric`](../proofs/eq17.asymmetric.md)).")
    w("")
    k = prm.robot.r_safe / prm.robot.radius
    w(f"### Fig. 5: the step bound against p (r_r^safe = {fmt(k)} r_r, as in the reference design)")
    w("")
    w("| p | Eq. 17 / r_r | exact, Eq. 10 kept / r_r | exact, both limits / r_r = cos(pi/p) |")
    w("|---|---|---|---|")
    for p, a, b2, c2 in fig5_rows(prm):
        w(f"| {p} | {a} | {b2} | {c2} |")
    w("")
    w("[`eq17.family`](../proofs/eq17.family.md) proves 0 < Eq. 17 < exact < r_r for every p from 3 to 64 "
      "and every r_r^safe >= 2 r_r.")
    w("")
    w("## The reference design against the exact bounds")
    w("")
    rows = {b.name: b for b in bounds(prm)}
    t = prm.targets[0]
    need = rows["r_g^encap lower limit"].exact_value
    lo, hi = rows["beta_r lower limit"], rows["beta_r upper limit"]
    w(f"- beta_r = {fmt(prm.robot.beta)} lies in the paper's interval ({dec(lo.paper_value)}, "
      f"{dec(hi.paper_value)}) and in the exact one [{dec(lo.exact_value)}, {dec(hi.exact_value)}].")
    w(f"- d_max = {fmt(prm.robot.d_max)} is far below Eq. 17's {dec(rows['d_max (Eq. 17)'].paper_value)}.")
    w(f"- r_g^encap = {fmt(t.r_encap)} meets the paper's Lemma V.5 (2) (r_g^safe + 2 d_max = "
      f"{dec(rows['r_g^encap lower limit'].paper_value)}) but not the corrected one ({dec(need)}): "
      "a robot in the annulus can leave it while it avoids the target "
      "([`v5.annulus`](../proofs/v5.annulus.md) uses exactly these numbers).")
    w(f"- n_g = {t.required} <= n_0 = {dec(rows['robots per target n_0 (Eq. 18)'].paper_value, 4)} on the outer "
      f"circle, and also <= {dec(rows['robots per target n_0 (Eq. 18)'].exact_value, 4)} at r_g^safe, so the "
      "capacity holds wherever the robots rest.")
    w("")
    w("## Implicit in the paper")
    w("")
    w("- **Zero readings.** Algorithm 1 computes `B_s^-1(z)` for every reading, but `B_s` vanishes from "
      "beta_s on, so a zero reading has no inverse. Reading it as \"no robot\" is safe when Eq. 13 is "
      "applied at every sensor: a robot no sensor sees is at least r_r^safe + 2 d_max away "
      "([`zero.unseen`](../proofs/zero.unseen.md), proved), and this is the one argument that makes "
      "V.3 (2)'s lower bound on beta_r necessary. Reading it as beta_s makes Eq. 13 unsatisfiable "
      "at d = 0 under V.3 (2) (beta_r - r_r^safe - d_max < r_r, the lower-root case of "
      "[`eq14.solution_set`](../proofs/eq14.solution_set.md)). Eq. 13 at the two sensors flanking the "
      "heading alone misses neighbours ([`eq13.flanking`](../proofs/eq13.flanking.md), refuted).")
    w("- **Eq. 13 next to a neighbour.** Under V.3 (2) no step, not even d = 0, meets Eq. 13 at a sensor that "
      "reads a robot ([`eq13.infeasible`](../proofs/eq13.infeasible.md), proved), so the step that the "
      "deadlock argument of Lemma V.3 needs does not exist ([`eq13.feasible`](../proofs/eq13.feasible.md), "
      "refuted). Eq. 14 hides this: squaring Eq. 13 drops the sign of d_r^l - r_r^safe - d_max, and Eq. 14 "
      "then admits steps that bring a neighbour closer than r_r^safe "
      "([`eq14.sign`](../proofs/eq14.sign.md), refuted).")
    w("- **Polygon corners.** Moving away from the strongest boundary sensor does not keep a robot off "
      "the other edge of a corner ([`eq12.corner`](../proofs/eq12.corner.md), refuted); it does only at "
      "corners whose exterior angle is at most a ([`eq12.corner.obtuse`](../proofs/eq12.corner.obtuse.md)), "
      "which no rectangle has. Lemma V.2 for the boundary is therefore not established at corners.")
    w("- **Which gamma_g.** The attraction step of Eq. 8 must use the worst direction in the sensor's "
      "wedge ([`eq8.step.worst`](../proofs/eq8.step.worst.md)); measured from the sensor it can move the "
      "robot away from the target ([`eq8.step`](../proofs/eq8.step.md)).")
    w("- **Eq. 6 without a value.** A sum of sources can make the strongest reading's distance smaller "
      "than r_r sin a, or larger than any value of B_s, and Eq. 6 then has no value "
      "([`v1.estimate.defined`](../proofs/v1.estimate.defined.md)).")
    w("- **I_r^safe.** Algorithm 1 never compares a robot reading with I_r^safe (only I_g^safe and "
      "I_e^safe appear in it); the robot threshold enters only through V.3 (2)'s lower bound on beta_r.")
    w("")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    from encapverify.outputs import atomic_write_text

    ap = argparse.ArgumentParser(prog="python -m encapverify.audit", description="write or check docs/audit.md")
    ap.add_argument("--write", action="store_true", help="write docs/audit.md")
    ap.add_argument("--run", action="store_true", help="decide every obligation with z3 first")
    ap.add_argument("--out", type=Path, default=AUDIT)
    args = ap.parse_args(argv)
    statuses = None
    if args.run:
        record = json.loads((proofs.default_dir() / "status.json").read_text())
        statuses = {o.id: proofs.decide(o).status for o in proofs.OBLIGATIONS}
        changed = {k: v for k, v in statuses.items() if v != record.get(k)}
        if changed:
            sys.stderr.write(f"statuses differ from proofs/status.json: {changed}\n")
            return 1
    text = render(statuses)
    if args.write:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out, text)
        sys.stdout.write(f"wrote {args.out}\n")
        return 0
    fresh = args.out.exists() and proofs.comparable(args.out.read_text()) == proofs.comparable(text)
    sys.stdout.write(("fresh: " if fresh else "stale: ") + str(args.out) + "\n")
    return 0 if fresh else 1


if __name__ == "__main__":
    raise SystemExit(main())
