"""The term builder: :class:`Term`, whose text is SMT-LIB 2, and :class:`Block`, one check-sat
of hypotheses and a claim (asserted negated, so `unsat` proves the claim)."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

Number = int | Fraction


class Term:
    """An SMT-LIB 2 term; arithmetic and comparison operators build larger terms."""

    __slots__ = ("s",)

    def __init__(self, s: str):
        self.s = s

    def __repr__(self) -> str:
        return f"Term({self.s})"

    def __bool__(self) -> bool:
        raise TypeError("a Term has no truth value; use And/Or/Implies (chained comparisons are a bug)")

    def __add__(self, o: Any) -> Term:
        return Term(f"(+ {self.s} {lift(o).s})")

    def __radd__(self, o: Any) -> Term:
        return lift(o) + self

    def __sub__(self, o: Any) -> Term:
        return Term(f"(- {self.s} {lift(o).s})")

    def __rsub__(self, o: Any) -> Term:
        return lift(o) - self

    def __mul__(self, o: Any) -> Term:
        return Term(f"(* {self.s} {lift(o).s})")

    def __rmul__(self, o: Any) -> Term:
        return lift(o) * self

    def __truediv__(self, o: Any) -> Term:
        if isinstance(o, Term):
            raise TypeError("divide only by constants; multiply denominators out")
        return self * (Fraction(1) / Fraction(o))

    def __neg__(self) -> Term:
        return Term(f"(- {self.s})")

    def __pow__(self, n: int) -> Term:
        if not isinstance(n, int) or n < 1:
            raise TypeError("only positive integer powers")
        return self if n == 1 else Term("(* " + " ".join([self.s] * n) + ")")

    def __le__(self, o: Any) -> Term:  # type: ignore[override]
        return Term(f"(<= {self.s} {lift(o).s})")

    def __lt__(self, o: Any) -> Term:  # type: ignore[override]
        return Term(f"(< {self.s} {lift(o).s})")

    def __ge__(self, o: Any) -> Term:  # type: ignore[override]
        return Term(f"(>= {self.s} {lift(o).s})")

    def __gt__(self, o: Any) -> Term:  # type: ignore[override]
        return Term(f"(> {self.s} {lift(o).s})")

    __hash__ = None  # type: ignore[assignment]


def num(x: Number | str) -> Term:
    """An exact rational constant."""
    f = Fraction(x)
    n, d = abs(f.numerator), f.denominator
    body = f"{n}.0" if d == 1 else f"(/ {n}.0 {d}.0)"
    return Term(f"(- {body})" if f < 0 else body)


def lift(x: Any) -> Term:
    if isinstance(x, Term):
        return x
    if isinstance(x, (int, Fraction)) and not isinstance(x, bool):
        return num(x)
    raise TypeError(f"not a term: {x!r}")


def eq(a: Any, b: Any) -> Term:
    return Term(f"(= {lift(a).s} {lift(b).s})")


def And(*xs: Term) -> Term:
    return xs[0] if len(xs) == 1 else Term("(and " + " ".join(x.s for x in xs) + ")")


def Or(*xs: Term) -> Term:
    return xs[0] if len(xs) == 1 else Term("(or " + " ".join(x.s for x in xs) + ")")


def Not(x: Term) -> Term:
    return Term(f"(not {x.s})")


def Implies(a: Term, b: Term) -> Term:
    return Term(f"(=> {a.s} {b.s})")


def Iff(a: Term, b: Term) -> Term:
    return Term(f"(= {a.s} {b.s})")


def poly(coeffs: Iterable[int], x: Term) -> Term:
    """``sum c_i x^i`` for integer coefficients listed from the highest degree down."""
    cs = list(coeffs)
    deg = len(cs) - 1
    terms = []
    for i, c in enumerate(cs):
        k = deg - i
        if c == 0:
            continue
        mono = num(c) if k == 0 else (num(c) * x**k if c != 1 else x**k)
        terms.append(mono)
    if not terms:
        return num(0)
    return terms[0] if len(terms) == 1 else Term("(+ " + " ".join(t.s for t in terms) + ")")


# --------------------------------------------------------------------------------------
# Blocks: one check-sat each


@dataclass
class Block:
    """Declarations, hypotheses and a claim: the SMT text asserts the claim's negation."""

    label: str = ""
    logic: str = "QF_NRA"
    decls: list[str] = field(default_factory=list)
    funs: list[tuple[str, int]] = field(default_factory=list)
    hyps: list[tuple[Term, str]] = field(default_factory=list)
    claim_term: Term | None = None

    def real(self, name: str) -> Term:
        if name in self.decls:
            raise ValueError(f"{name} declared twice")
        self.decls.append(name)
        return Term(name)

    def reals(self, names: str) -> tuple[Term, ...]:
        return tuple(self.real(n) for n in names.split())

    def fun(self, name: str, arity: int) -> Callable[..., Term]:
        self.funs.append((name, arity))

        def apply(*args: Any) -> Term:
            return Term(f"({name} " + " ".join(lift(a).s for a in args) + ")")

        return apply

    def assume(self, t: Term, why: str = "") -> None:
        self.hyps.append((t, why))

    def sqrt(self, name: str, radicand: Term, why: str = "") -> Term:
        """A fresh ``v >= 0`` with ``v*v = radicand`` (the caller makes sure radicand >= 0)."""
        v = self.real(name)
        self.assume(And(v >= 0, eq(v * v, radicand)), why or f"{name} = sqrt(...)")
        return v

    def unit(self, cname: str, sname: str, why: str = "") -> tuple[Term, Term]:
        """A direction as its (cos, sin) pair."""
        c, s = self.real(cname), self.real(sname)
        self.assume(eq(c * c + s * s, 1), why or f"({cname}, {sname}) is a unit vector")
        return c, s

    def claim(self, t: Term) -> None:
        self.claim_term = t

    def text(self) -> str:
        assert self.claim_term is not None, "block without a claim"
        out = [f"; block: {self.label}" if self.label else "; block",
               "(set-option :produce-models true)", f"(set-logic {self.logic})"]
        out += [f"(declare-fun {n} () Real)" for n in self.decls]
        out += [f"(declare-fun {n} ({' '.join(['Real'] * a)}) Real)" for n, a in self.funs]
        for t, why in self.hyps:
            if why:
                out.append(f"; {why}")
            out.append(f"(assert {t.s})")
        out.append("; the negation of the claim")
        out.append(f"(assert (not {self.claim_term.s}))")
        out += ["(check-sat)", "(get-model)"]
        return "\n".join(out) + "\n"

    def vacuity_text(self) -> str:
        """The hypotheses alone (sat means the claim is not vacuously true)."""
        out = ["(set-option :produce-models true)", f"(set-logic {self.logic})"]
        out += [f"(declare-fun {n} () Real)" for n in self.decls]
        out += [f"(declare-fun {n} ({' '.join(['Real'] * a)}) Real)" for n, a in self.funs]
        out += [f"(assert {t.s})" for t, _ in self.hyps]
        out += ["(check-sat)", "(get-model)"]
        return "\n".join(out) + "\n"


def script(header: Iterable[str], blocks: list[Block]) -> str:
    """A self-contained SMT-LIB 2 file: one check-sat per block, separated by (reset)."""
    lines = [f"; {h}" if h else ";" for h in header]
    parts = ["\n".join(lines) + "\n"]
    for i, b in enumerate(blocks):
        if i:
            parts.append("(reset)\n")
        parts.append(b.text())
    return "".join(parts)


def nudged(build: Callable[..., list[Block]], *labels: str) -> list[Block]:
    """The blocks ``labels`` of an obligation, each as ``build(nudge=label)`` builds it: wrong
    with that block's own step nudged, so that every block of a proved claim has a wrong variant
    z3 refutes, not only the block its main wrong variant nudges."""
    out = [b for label in labels for b in build(nudge=label) if b.label == label]
    assert [b.label for b in out] == list(labels), (labels, [b.label for b in out])
    return out


def only(blocks: list[Block], *labels: str) -> list[Block]:
    """The blocks of ``blocks`` labelled one of ``labels``: a wrong variant's nudged blocks without
    the unchanged ones its builder returns beside them."""
    return [b for b in blocks if b.label in labels]


def dropped(blocks: list[Block], label: str, hint: str) -> list[Block]:
    """Block ``label`` of ``blocks`` without the one hypothesis whose reason starts with ``hint``:
    a wrong variant showing that the block's claim needs that step (z3 refutes it)."""
    block = next(b for b in blocks if b.label == label)
    hits = [i for i, (_t, why) in enumerate(block.hyps) if why.startswith(hint)]
    assert len(hits) == 1, (label, hint, hits)
    wrong = Block(label=label, logic=block.logic, decls=list(block.decls), funs=list(block.funs),
                  hyps=[h for i, h in enumerate(block.hyps) if i != hits[0]], claim_term=block.claim_term)
    return [wrong]
