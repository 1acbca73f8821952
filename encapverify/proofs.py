"""Proof obligations: the geometric claims of Sec. IV-V as SMT-LIB 2, decided by z3 (Lemmas V.1-V.5).

Each obligation is one claim with its paper reference, its category (:data:`CATEGORIES`: the paper
states it, its proofs rely on it, the algorithm needs it while the paper is silent, a stronger
reading kept as a remark, or the project's own corrected statement or tightness result), its
quantifiers in words and its encoding: hypotheses plus the NEGATION of the claim, so `unsat`
proves it and `sat` refutes it. A refuted obligation quotes the paper's words it tests and names
what would go wrong (:data:`SEVERITIES`).

Obligations are written with :class:`Term`, a tiny builder whose text is SMT-LIB 2. A file is
decided by the z3 executable (or z3's own SMT-LIB front end when the executable is missing) in a
subprocess, so the wall-clock limit is ours. Every ``sat`` answer is re-checked: the file's
assertions are evaluated at the model with exact rationals and real algebraic numbers (sympy),
never with z3's arithmetic, because nlsat has had soundness bugs.
"""

from __future__ import annotations

import functools
import re
import shutil
import subprocess
import sys
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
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


# --------------------------------------------------------------------------------------
# S-expressions


_TOKEN = re.compile(r"\s*(?:(;[^\n]*)|(\()|(\))|(\"(?:[^\"]|\"\")*\")|(\|[^|]*\|)|([^\s()\";|]+))")


def parse_sexprs(text: str) -> list[Any]:
    """S-expressions of a script or solver output (comments dropped; ``; block:`` kept)."""
    stack: list[list[Any]] = [[]]
    pos = 0
    while True:
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            break
        pos = m.end()
        comment, lp, rp, string, quoted, atom = m.groups()
        if comment is not None:
            if comment.startswith("; block:") and len(stack) == 1:
                stack[0].append(("block", comment[len("; block:"):].strip()))
            continue
        if lp:
            stack.append([])
        elif rp:
            if len(stack) == 1:
                raise ValueError("unbalanced ')'")
            done = stack.pop()
            stack[-1].append(done)
        elif string is not None:
            stack[-1].append(("str", string[1:-1]))
        elif quoted is not None:
            stack[-1].append(quoted[1:-1])
        else:
            stack[-1].append(atom)
    if len(stack) != 1:
        raise ValueError("unbalanced '('")
    return stack[0]


@dataclass(frozen=True)
class ScriptBlock:
    """One check-sat of a script: its label, declarations and assertions."""

    label: str
    decls: tuple[str, ...]
    funs: tuple[str, ...]
    asserts: tuple[Any, ...]


def split_script(text: str) -> list[ScriptBlock]:
    blocks: list[ScriptBlock] = []
    label = ""
    decls: list[str] = []
    funs: list[str] = []
    asserts: list[Any] = []
    for cmd in parse_sexprs(text):
        if isinstance(cmd, tuple) and cmd[0] == "block":
            label = cmd[1]
            continue
        if not isinstance(cmd, list) or not cmd:
            continue
        head = cmd[0]
        if head == "declare-fun":
            (funs if cmd[2] else decls).append(cmd[1])
        elif head == "declare-const":
            decls.append(cmd[1])
        elif head == "assert":
            asserts.append(cmd[1])
        elif head == "check-sat":
            blocks.append(ScriptBlock(label, tuple(decls), tuple(funs), tuple(asserts)))
        elif head == "reset":
            label, decls, funs, asserts = "", [], [], []
    return blocks


# --------------------------------------------------------------------------------------
# Running z3


@dataclass(frozen=True)
class Answer:
    """z3's answer to one check-sat, with its model (raw s-expressions) when sat."""

    status: str  # sat | unsat | unknown | timeout | error
    model: tuple[Any, ...] = ()
    detail: str = ""


def z3_executable() -> str | None:
    cand = Path(sys.executable).parent / "z3"
    if cand.exists():
        return str(cand)
    return shutil.which("z3")


_PY_RUNNER = (
    "import sys, z3\n"
    "text = sys.stdin.read()\n"
    "try:\n"
    "    out = z3.Z3_eval_smtlib2_string(z3.main_ctx().ref(), text)\n"
    "except z3.Z3Exception as exc:\n"
    "    out = exc.value.decode() if isinstance(exc.value, bytes) else str(exc.value)\n"
    "sys.stdout.write(out if isinstance(out, str) else out.decode())\n"
)


def run_z3(text: str, timeout: float) -> tuple[list[Answer], bool]:
    """Decide every check-sat of ``text``; returns the answers and whether time ran out."""
    exe = z3_executable()
    cmd = [exe, "-in", "-smt2"] if exe else [sys.executable, "-c", _PY_RUNNER]
    try:
        proc = subprocess.run(cmd, input=text, capture_output=True, text=True, timeout=timeout)
        out, timed_out = proc.stdout, False
    except subprocess.TimeoutExpired as exc:
        raw = exc.stdout or ""
        out = raw.decode() if isinstance(raw, bytes) else raw
        timed_out = True
    return parse_answers(out), timed_out


def parse_answers(out: str) -> list[Answer]:
    answers: list[Answer] = []
    for item in parse_sexprs(out):
        if item in ("sat", "unsat", "unknown"):
            answers.append(Answer(item))
        elif isinstance(item, list) and answers and answers[-1].status == "sat" and not answers[-1].model:
            if item and item[0] == "error":
                continue
            body = item[1:] if item and item[0] == "model" else item
            answers[-1] = Answer("sat", tuple(body))
    return answers


# --------------------------------------------------------------------------------------
# Exact evaluation


class EvalError(Exception):
    """The evaluator met a construct or value it cannot decide exactly."""


def _sympy() -> Any:
    import sympy

    return sympy


def _to_number(tok: str) -> Any:
    sp = _sympy()
    if re.fullmatch(r"\d+", tok):
        return sp.Integer(int(tok))
    if re.fullmatch(r"\d+\.\d*", tok):
        return sp.Rational(Fraction(tok))
    raise EvalError(f"not a number: {tok}")


class _Fun:
    def __init__(self, params: list[str], body: Any, env: Mapping[str, Any]):
        self.params, self.body, self.env = params, body, env

    def __call__(self, *args: Any) -> Any:
        local = dict(self.env)
        local.update(zip(self.params, args, strict=True))
        return evaluate(self.body, local)


def model_values(model: Iterable[Any]) -> dict[str, Any]:
    """A z3 model (``define-fun`` s-expressions) as exact sympy numbers and functions."""
    env: dict[str, Any] = {}
    for d in model:
        if not (isinstance(d, list) and d and d[0] == "define-fun"):
            continue
        name, params, _sort, body = d[1], d[2], d[3], d[4]
        if params:
            env[name] = _Fun([p[0] for p in params], body, env)
        else:
            env[name] = evaluate(body, env)
    return env


def sign(x: Any) -> int:
    """The exact sign of a real algebraic number given as a sympy expression."""
    sp = _sympy()
    x = sp.sympify(x)
    if x.is_Rational:
        return int(bool(x > 0)) - int(bool(x < 0))
    x = sp.expand(x)
    if x.is_Rational:
        return int(bool(x > 0)) - int(bool(x < 0))
    v = x.evalf(60)
    if v.is_Number and abs(v) > sp.Float("1e-45"):
        return 1 if v > 0 else -1
    X = sp.Dummy("X")
    try:
        mp = sp.minimal_polynomial(x, X)
    except Exception as exc:  # pragma: no cover - sympy failure is reported as unknown
        raise EvalError(f"cannot decide the sign of {x}: {exc}") from None
    if sp.Poly(mp, X).as_expr() == X:
        return 0
    for prec in (200, 1000, 4000):
        v = x.evalf(prec)
        if v.is_Number and abs(v) > sp.Float(f"1e-{prec - 20}"):
            return 1 if v > 0 else -1
    raise EvalError(f"cannot decide the sign of {x}")  # pragma: no cover


def evaluate(t: Any, env: Mapping[str, Any]) -> Any:
    """Evaluate an SMT-LIB term exactly: numbers as sympy algebraics, formulas as bool."""
    sp = _sympy()
    if isinstance(t, str):
        if t == "true":
            return True
        if t == "false":
            return False
        if t in env:
            return env[t]
        return _to_number(t)
    if not isinstance(t, list) or not t:
        raise EvalError(f"cannot evaluate {t!r}")
    head, args = t[0], t[1:]
    if head == "let":
        local = dict(env)
        for name, val in args[0]:
            local[name] = evaluate(val, env)
        return evaluate(args[1], local)
    if head == "root-obj":
        X = sp.Symbol("x")
        p = evaluate(args[0], {"x": X})
        idx = int(args[1])
        return sp.CRootOf(sp.Poly(p, X), idx - 1)
    if head == "ite":
        return evaluate(args[1], env) if evaluate(args[0], env) else evaluate(args[2], env)
    if head == "and":
        return all(evaluate(a, env) for a in args)
    if head == "or":
        return any(evaluate(a, env) for a in args)
    if head == "not":
        return not evaluate(args[0], env)
    if head == "=>":
        return (not evaluate(args[0], env)) or bool(evaluate(args[1], env))
    vals = [evaluate(a, env) for a in args]
    if head == "=":
        if all(isinstance(v, bool) for v in vals):
            return all(v == vals[0] for v in vals)
        return all(sign(v - vals[0]) == 0 for v in vals[1:])
    if head in ("<", "<=", ">", ">="):
        ok = {"<": lambda s: s < 0, "<=": lambda s: s <= 0, ">": lambda s: s > 0, ">=": lambda s: s >= 0}[head]
        return all(ok(sign(a - b)) for a, b in zip(vals, vals[1:], strict=False))
    if head == "+":
        return sp.Add(*vals)
    if head == "-":
        return -vals[0] if len(vals) == 1 else vals[0] - sp.Add(*vals[1:])
    if head == "*":
        return sp.Mul(*vals)
    if head == "/":
        if sign(vals[1]) == 0:
            raise EvalError("division by zero")
        return vals[0] / vals[1]
    if head == "^":
        return vals[0] ** vals[1]
    if head in env and callable(env[head]):
        return env[head](*vals)
    raise EvalError(f"unknown operator {head}")


def holds_at(block: ScriptBlock, values: Mapping[str, Any]) -> tuple[bool, str]:
    """Whether every assertion of ``block`` (hypotheses and the negated claim) is true at
    ``values``; the second item names the first false assertion."""
    env = dict(values)
    missing = [d for d in block.decls + block.funs if d not in env]
    if missing:
        return False, "no value for " + ", ".join(missing)
    for i, a in enumerate(block.asserts):
        try:
            ok = evaluate(a, env)
        except EvalError as exc:
            return False, f"assertion {i + 1}: {exc}"
        if not ok:
            return False, f"assertion {i + 1} is false"
    return True, ""


def show_value(v: Any) -> str:
    """An exact value as text: a fraction, or an algebraic number with its decimal value."""
    sp = _sympy()
    if callable(v) and not isinstance(v, sp.Basic):
        return "(function)"
    v = sp.sympify(v)
    if v.is_Rational:
        f = Fraction(int(v.p), int(v.q))
        return str(f.numerator) if f.denominator == 1 else f"{f.numerator}/{f.denominator}"
    if isinstance(v, sp.CRootOf):
        return f"{sp.N(v, 8)} (root of {sp.sstr(v.expr.as_expr())})"
    return f"{sp.N(v, 8)} (= {sp.sstr(v)})"


# ======================================================================================
# The obligations


def _alpha(b: Block, sine: bool = True) -> tuple[Term, Term | None]:
    """alpha in (0, pi]: its cosine, and its sine when the claim needs it."""
    why = ("alpha = half the largest gap between adjacent sensors (pi/p when symmetric); "
           "(c, s) = (cos alpha, sin alpha), 0 < alpha <= pi")
    if not sine:
        c = b.real("c")
        b.assume(And(c >= -1, c < 1), why.replace("(c, s) = (cos alpha, sin alpha)", "c = cos alpha"))
        return c, None
    c, s = b.unit("c", "s", why)
    b.assume(And(s >= 0, c < 1), "0 < alpha <= pi")
    return c, s


def _offset(b: Block, c: Term, what: str, at_least: bool = True) -> Term:
    """The cosine of an angle delta between a sensor and a direction: |delta| <= alpha
    (``at_least``: cos delta >= cos alpha) or |delta| >= pi - alpha (cos delta <= -cos alpha)."""
    cd = b.real("cd")
    if at_least:
        b.assume(And(cd >= c, cd <= 1), f"cd = cos delta, delta = {what}; |delta| <= alpha")
    else:
        b.assume(And(cd >= -1, cd <= -c), f"cd = cos delta, delta = {what}; |delta| >= pi - alpha")
    return cd


def _half_gaps(b: Block, strict: bool = False) -> tuple[Term, Term, Term, Term]:
    c1, s1 = b.unit("c1", "s1", "a1 = half the gap to sensor k-1: (c1, s1) = (cos a1, sin a1)")
    c2, s2 = b.unit("c2", "s2", "a2 = half the gap to sensor k+1: (c2, s2) = (cos a2, sin a2)")
    b.assume(And(s1 >= 0, s2 >= 0), "0 <= a1, a2 <= pi")
    if strict:
        b.assume(c1 + c2 > 0, "a1 + a2 < pi (two adjacent gaps of p >= 3 sensors)")
    else:
        b.assume(c1 + c2 >= 0, "a1 + a2 <= pi (two adjacent gaps never exceed a full turn)")
    return c1, s1, c2, s2


def _in_arc(start: tuple[Any, Any], end: tuple[Any, Any], u: tuple[Term, Term]) -> Term:
    """Unit vector ``u`` lies on the counter-clockwise arc from ``start`` to ``end`` (length <= pi)."""
    sx, sy = start
    ex, ey = end
    ux, uy = u
    return And(lift(sx * uy - sy * ux) >= 0, lift(ux * ey - uy * ex) >= 0,
               lift(ux * (sx + ex) + uy * (sy + ey)) >= 0)


def _g(b: Block, name: str, rs: Term, r: Term, c: Term) -> Term:
    """sqrt(rs^2 + r^2 - 2 r rs cos alpha): the distance from a sensor at the edge of its
    wedge to a source ``rs`` from the robot's centre (Eq. 10's root)."""
    rn = rs.s if re.fullmatch(r"\w+", rs.s) else "r_s"
    return b.sqrt(name, rs * rs + r * r - 2 * r * rs * c,
                  f"{name} = sqrt({rn}^2 + r^2 - 2 r {rn} cos alpha) (Eq. 10's root)")


# -- Lemma V.1 ---------------------------------------------------------------------------


def _v1_reading(signed: bool = False, nudge: bool = False) -> list[Block]:
    b = Block(logic="QF_UFLRA")
    beta = b.real("beta")
    B = b.fun("B", 1)
    e, dl, zk, zl = b.reals("e dl zk zl")
    b.assume(And(beta > 0, dl > 0), "beta_s > 0; dl = distance from sensor l to a source q")
    pts = [e, dl]
    if signed:
        d2 = b.real("d2")
        b.assume(And(d2 > 0, d2 < beta), "a second source within beta_s of sensor l")
        pts.append(d2)
    for x in pts:
        b.assume(Implies(x >= beta, eq(B(x), 0)), "B_s vanishes at and beyond beta_s (Sec. II)")
        if not signed:
            b.assume(Implies(And(x > 0, x < beta), B(x) > 0), "B_s positive on (0, beta_s)")
    for x in pts:
        for y in pts:
            if x is not y:
                b.assume(Implies(And(x > 0, x < y, y < beta), B(x) > B(y)),
                         "B_s strictly decreasing on (0, beta_s) (Asm. 3)")
    if signed:
        b.assume(eq(zl, B(dl) + B(d2)), "Eq. 2: sensor l reads the sum of both sources")
    else:
        rest = b.real("rest")
        b.assume(rest >= (num(0) if not nudge else -b.real("eps")),
                 "the other sources' terms at sensor l, any number of them, each B_s >= 0")
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant lets the other terms sum below zero")
        b.assume(eq(zl, B(dl) + rest), "Eq. 2: sensor l reads the sum over all sources")
    b.assume(zk >= zl, "sensor k has the strongest reading")
    b.assume(Implies(zk > 0, And(e > 0, e < beta, eq(B(e), zk))), "e = B_s^-1(z_k) (Asm. 3)")
    b.assume(Implies(zk <= 0, eq(e, beta)), "a zero reading is read as the influence distance beta_s")
    b.claim(e <= dl)
    return [b]


def _v1_estimate(corrected: bool = False, nudge: bool = False, defined_only: bool = False) -> list[Block]:
    b = Block()
    r, D = b.reals("r D")
    b.assume(And(r > 0, D >= 0), "r = r_r; D = distance from the robot's centre to the nearest source")
    c, s = _alpha(b)
    assert s is not None
    cd = _offset(b, c, "the angle between that source and the sensor nearest to it")
    e = b.real("e")
    b.assume(And(e >= 0, e * e <= D * D + r * r - 2 * D * r * cd),
             "e = B_s^-1(strongest reading) is at most that sensor's distance to the source (v1.reading)")
    if defined_only:
        b.assume(D >= r, "the source is outside the robot's disk")
        b.claim(e * e >= r * r * s * s)
        return [b]
    b.assume(e * e >= r * r * s * s, "Eq. 6's root is real")
    q = b.sqrt("q", e * e - r * r * s * s, "q = sqrt(e^2 - r^2 sin^2 alpha) (Eq. 6)")
    if corrected:
        lo = r * c - b.real("eps") if nudge else r * c
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant lowers the premise by eps > 0")
        b.assume(D >= lo, "the nearest source is at least r_r cos alpha from the centre")
    b.claim(r * c + q <= D)
    return [b]


def _eq6_closest(far: bool = False, nudge: bool = False) -> list[Block]:
    b = Block()
    r, e = b.reals("r e")
    b.assume(And(r > 0, e >= 0), "r = r_r; e = the reading's distance d_s^k from sensor A = (r, 0)")
    c, s = _alpha(b)
    assert s is not None
    b.assume(e * e >= r * r * s * s, "Eq. 6's root is real")
    q = b.sqrt("q", e * e - r * r * s * s, "q = sqrt(e^2 - r^2 sin^2 alpha) (Eq. 6)")
    if far:
        lo = r - b.real("eps") if nudge else r
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant lowers the premise by eps > 0")
        b.assume(e > lo, "the reading's distance exceeds r_r")
    x, y = b.reals("x y")
    b.assume(eq((x - r) * (x - r) + y * y, e * e), "S = (x, y) is e from the sensor (Eq. 5's circle)")
    n = b.sqrt("n", x * x + y * y, "n = |RS|")
    b.assume(x >= c * n, "angle SRA within [-alpha, alpha]")
    b.claim(n >= r * c + q)
    return [b]


# -- Eqs. 8, 9, 11, 12 ------------------------------------------------------------------


def _wedge(b: Block, c1: Term, s1: Term, c2: Term, s2: Term, name: str = "w",
           first: tuple[Any, Any] | None = None) -> tuple[Term, Term]:
    w = b.unit(f"{name}x", f"{name}y", f"{name} = direction of the source, seen from the robot")
    b.assume(_in_arc(first or (c1, -s1), (c2, s2), w),
             "it lies in sensor k's wedge [phi^k - a1, phi^k + a2] (phi^k = 0)")
    return w


def _turn(b: Block, v: tuple[Any, Any], ccw: bool) -> tuple[Any, Any]:
    """``v`` turned by a small angle t (cos t = 1 - eps): the wrong variants' nudge."""
    eps = b.real("eps")
    b.assume(And(eps > 0, eps < num(Fraction(1, 100))), "the wrong variant turns one edge by t, cos t = 1 - eps")
    ct = 1 - eps
    st = b.sqrt("st", 1 - ct * ct, "st = sin t")
    x, y = v
    return (x * ct - y * st, x * st + y * ct) if ccw else (x * ct + y * st, -x * st + y * ct)


def _range_claim(kind: str, maximal: bool, nudge: bool) -> list[Block]:
    """Eq. 9 (``att``) or Eq. 12 (``avo``): the heading range and its maximality."""
    b = Block(label="" if (maximal or kind == "att") else "cos")
    c1, s1, c2, s2 = _half_gaps(b, strict=maximal)
    if nudge:
        b.assume(c1 + c2 >= num(Fraction(1, 2)), "a1 + a2 well below pi, so the nudged arcs stay short")
    u = b.unit("ux", "uy", "u = the heading theta")
    if kind == "att":
        start, end = (s2, -c2), (s1, c1)
        name = "Theta_g^att = [phi^k + a2 + 3pi/2, phi^k - a1 + pi/2] (Eq. 9)"
    else:
        start, end = (-s2, c2), (-s1, -c1)
        name = "Theta_s^avo = [phi^k + a2 + pi/2, phi^k - a1 + 3pi/2] (Eq. 12)"
    e1: tuple[Any, Any] = (c1, -s1)
    if maximal:
        b.assume(Not(_in_arc(start, end, u)), "theta outside " + name)
        if nudge:
            e1 = _turn(b, e1, ccw=True)  # a narrower wedge in the claim
        d1 = u[0] * e1[0] + u[1] * e1[1]
        d2 = u[0] * c2 + u[1] * s2
        b.claim(Or(d1 < 0, d2 < 0) if kind == "att" else Or(d1 > 0, d2 > 0))
        return [b]
    b.assume(_in_arc(start, end, u), "theta in " + name)
    w = _wedge(b, c1, s1, c2, s2, first=_turn(b, e1, ccw=False) if nudge else None)
    cos_g = u[0] * w[0] + u[1] * w[1]
    if kind == "att":
        b.claim(cos_g >= 0)
        return [b]
    b.claim(cos_g <= 0)
    b2 = Block(label="eq11")
    k, D, d = b2.reals("k D d")
    b2.assume(k <= 0, "k = cos(gamma_o) <= 0 (block cos)")
    b2.assume(And(D >= 0, d >= 0), "D = distance to the static obstacle, d = step length")
    b2.claim(d * d - 2 * d * D * k >= 0)
    return [b, b2]


def _eq9(maximal: bool = False, nudge: bool = False) -> list[Block]:
    return _range_claim("att", maximal, nudge)


def _eq12(maximal: bool = False, nudge: bool = False) -> list[Block]:
    return _range_claim("avo", maximal, nudge)


def _eq12_corner(obtuse: bool = False, nudge: bool = False) -> list[Block]:
    b = Block()
    c, s = _alpha(b)
    assert s is not None
    b.assume(c > 0, "alpha < pi/2")
    ce, se = b.unit("ce", "se", "the corner's exterior angle e: edge normals n1 = (1, 0), n2 = (cos e, sin e)")
    b.assume(se > 0, "0 < e < pi (a convex corner)")
    if obtuse:
        if nudge:
            eps = b.real("eps")
            b.assume(eps > 0, "the wrong variant admits corners slightly sharper")
            b.assume(ce >= c - eps, "e <= alpha, nudged")
        else:
            b.assume(ce >= c, "e <= alpha: the exterior angle is at most half the sensor gap")
    f = b.unit("fx", "fy", "f = the strongest sensor's direction")
    b.assume(_in_arc((1, 0), (ce, se), f), "f lies between the two edge normals")
    # Theta_avo(f): from f + alpha + pi/2 to f - alpha + 3pi/2
    start = (f[0] * (-s) - f[1] * c, f[1] * (-s) + f[0] * c)
    end = (f[0] * (-s) - f[1] * (-c), f[1] * (-s) + f[0] * (-c))
    u = b.unit("ux", "uy", "u = the heading")
    b.assume(_in_arc(start, end, u), "u in Theta_e^avo of the strongest sensor (Eq. 12)")
    b.claim(And(u[0] <= 0, u[0] * ce + u[1] * se <= 0))
    return [b]


def _eq8_step(worst_case: bool = True, nudge: bool = False) -> list[Block]:
    if not worst_case:
        b = Block()
        c1, s1, c2, s2 = _half_gaps(b)
        u = b.unit("ux", "uy", "u = the heading theta")
        b.assume(_in_arc((s2, -c2), (s1, c1), u), "theta in Theta_g^att (Eq. 9)")
        w = _wedge(b, c1, s1, c2, s2)
        D, dg, d = b.reals("D dg d")
        b.assume(And(dg >= 0, dg <= D), "d_g = the estimate of ||c_g - c_r||, never above it (Lemma V.1)")
        b.assume(d >= 0, "d = the step")
        b.assume(d <= 2 * dg * u[0], "d <= 2 d_g cos(theta - phi^k): gamma measured from the strongest sensor")
        b.claim(d * d - 2 * d * D * (u[0] * w[0] + u[1] * w[1]) <= 0)
        return [b]
    b = Block(label="edge")
    p1, q1 = b.unit("p1", "q1", "in the heading's frame (theta = 0), e1 = the wedge's edge phi^k - a1")
    p2, q2 = b.unit("p2", "q2", "and e2 = the edge phi^k + a2")
    b.assume(And(p1 >= 0, p2 >= 0, q1 <= q2),
             "theta in Theta_g^att: both edges within pi/2 of the heading, e1 clockwise of e2 (eq9.attraction, eq9.maximal)")
    w = b.unit("wx", "wy", "w = the target's direction")
    b.assume(_in_arc((p1, q1), (p2, q2), w), "w in the wedge")
    b.claim(Or(w[0] >= p1, w[0] >= p2))
    b2 = Block(label="step")
    k, m, D, dg, d = b2.reals("k m D dg d")
    b2.assume(And(m >= 0, k >= m), "k = cos(gamma_g) >= m = the smaller edge cosine >= 0 (block edge)")
    b2.assume(And(dg >= 0, dg <= D), "d_g = the estimate of ||c_g - c_r||, never above it (Lemma V.1)")
    kk = 2 + b2.real("eps") if nudge else num(2)
    if nudge:
        b2.assume(Term("eps") > 0, "the wrong variant allows (2 + eps) d_g m")
    b2.assume(And(d >= 0, d <= kk * dg * m), "0 <= d <= 2 d_g m: the worst case over the wedge")
    b2.claim(d * d - 2 * d * D * k <= 0)
    return [b, b2]




# -- Eq. 10 -------------------------------------------------------------------------------


def _eq10_point(tight: bool = False, nudge: bool = False) -> list[Block]:
    blocks = []
    for part in ("bound", "attained") if tight else ("bound",):
        b = Block(label=part if tight else "")
        r, rs, dm, D = b.reals("r rs dm D")
        b.assume(And(r > 0, rs >= r, dm > 0), "r = r_r, rs = r_s^safe >= r_r (model.geometry), dm = d_max")
        c, _s = _alpha(b, sine=False)
        if part == "attained":
            cd = c
            b.assume(eq(D, rs + dm), "the extreme configuration: D = r_s^safe + d_max, delta = alpha")
        else:
            cd = _offset(b, c, "the offset of the sensor nearest to the source")
            b.assume(And(D >= rs, D <= rs + dm), "the robot is safe now but one step could bring it within r_s^safe")
        t = b.sqrt("t", D * D + r * r - 2 * D * r * cd, "t = that sensor's distance to the source")
        if tight:
            ts = b.sqrt("ts", (rs + dm) * (rs + dm) + r * r - 2 * (rs + dm) * r * c,
                        "ts = sqrt((rs + dm)^2 + r^2 - 2 (rs + dm) r cos alpha), the tight threshold distance")
            if part == "attained":
                b.claim(eq(t, ts))
            elif nudge:
                eps = b.real("eps")
                b.assume(eps > 0, "the wrong variant lowers the tight threshold by eps")
                b.claim(t <= ts - eps)
            else:
                b.claim(t <= ts)
        else:
            g = _g(b, "g", rs, r, c)
            b.claim(t <= dm + g)
        blocks.append(b)
    return blocks


def _eq10_line(tight: bool = False, nudge: bool = False) -> list[Block]:
    blocks = []
    for part in ("bound", "attained") if tight else ("bound",):
        b = Block(label=part if tight else "")
        r, re_, dm, H = b.reals("r re dm H")
        b.assume(And(r > 0, re_ >= r, dm > 0), "r = r_r, re = r_e^safe >= r_r (model.geometry), dm = d_max")
        c, _s = _alpha(b, sine=False)
        if part == "attained":
            cd = c
            b.assume(eq(H, re_ + dm), "the extreme configuration: H = r_e^safe + d_max, delta = alpha")
        else:
            cd = _offset(b, c, "the offset of the sensor nearest to the edge's normal")
            b.assume(And(H >= re_, H <= re_ + dm), "the centre is H from the edge's line, within one step of r_e^safe")
        h = H - r * cd
        if tight:
            hs = re_ + dm - r * c
            if part == "attained":
                b.claim(eq(h, hs))
            elif nudge:
                eps = b.real("eps")
                b.assume(eps > 0, "the wrong variant lowers the tight threshold by eps")
                b.claim(h <= hs - eps)
            else:
                b.claim(h <= hs)
        else:
            g = _g(b, "g", re_, r, c)
            b.claim(h <= dm + g)
        blocks.append(b)
    return blocks


# -- Eqs. 13 and 14 --------------------------------------------------------------------------


def _eq13_triangle(nudge: bool = False) -> list[Block]:
    b = Block(label="cosine-rule")
    r, d = b.reals("r d")
    b.assume(And(r > 0, d >= 0), "r = r_r, d = the step")
    ct, st = b.unit("ct", "st", "the heading theta relative to sensor l: (cos, sin)(theta - phi^l)")
    px, py = d * ct - r, d * st  # c_{T+1} with sensor l at the origin and c_T = (-r, 0)
    m = b.sqrt("m", d * d + r * r - 2 * d * r * ct, "m = Eq. 13's root")
    b.claim(eq(px * px + py * py, m * m))
    b2 = Block(label="triangle")
    K, L, m2 = b2.reals("K L m")
    b2.assume(And(K > 0, L >= 0, m2 >= 0), "K = r_r^safe + d_max, L = d_r^l, m = |c_{T+1} - A_l| (block cosine-rule)")
    b2.assume(L - m2 >= K, "Eq. 13")
    x, y = b2.reals("x y")
    b2.assume((x - m2) * (x - m2) + y * y >= L * L,
              "S = (x, y) in the frame of c_{T+1} with A_l = (m, 0): at least d_r^l from sensor l (Lemma V.1)")
    k = K + b2.real("eps") if nudge else K
    if nudge:
        b2.assume(Term("eps") > 0, "the wrong variant asks for eps more")
    b2.claim(x * x + y * y >= k * k)
    return [b, b2]




def _eq14_common(b: Block) -> tuple[Term, ...]:
    r, K, L, C, d = b.reals("r K L C d")
    b.assume(And(r > 0, K > 0, L >= 0, C >= -1, C <= 1, d >= 0),
             "r = r_r, K = r_r^safe + d_max, L = d_r^l, C = cos(phi^l - theta), d = the step")
    m = b.sqrt("m", d * d + r * r - 2 * d * r * C, "m = |c_{T+1} - A_l|")
    delta = (L - K) * (L - K) - r * r * (1 - C * C)
    q = b.real("q")
    b.assume(And(q >= 0, Implies(delta >= 0, eq(q * q, delta))), "q = sqrt(Delta) where Delta >= 0 (Eq. 14's root)")
    eq13 = L - m >= K
    eq14 = And(delta >= 0, d <= r * C + q)
    return r, K, L, C, d, m, delta, q, eq13, eq14


def _eq14(variant: str, nudge: bool = False) -> list[Block]:
    b = Block()
    r, K, L, C, d, m, delta, q, eq13, eq14 = _eq14_common(b)
    if variant == "solution_set":
        b.claim(Iff(eq13, eq14))
    elif variant == "exact":
        lo = r * C - q + b.real("eps") if nudge else r * C - q
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant raises the lower root by eps")
        b.claim(Iff(eq13, And(L >= K, delta >= 0, lo <= d, d <= r * C + q)))
    elif variant == "far":
        lo = r - b.real("eps") if nudge else r
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant lowers the premise by eps")
        b.assume(L - K >= lo, "d_r^l - r_r^safe - d_max >= r_r")
        b.claim(Iff(eq13, eq14))
    elif variant == "step":
        rs, dm = b.reals("rs dm")
        b.assume(And(rs >= 2 * r, dm > 0, eq(K, rs + dm)), "K = r_r^safe + d_max, r_r^safe >= 2 r_r")
        b.assume(delta >= 0, "Eq. 14's root is real")
        b.assume(And(d <= dm, d <= r * C + q, Or(eq(d, dm), eq(d, r * C + q))),
                 "d = min(d_max, Eq. 14's upper end): the step DistAvoDynObs returns")
        b.claim(eq13)
    return [b]


def _eq13_flanking() -> list[Block]:
    b = Block()
    r, rs, dm = num(Fraction(1, 2)), num(Fraction(13, 10)), num(Fraction(7, 100))
    c, sn = b.unit("c", "s", "alpha = half the gap: (c, s) = (cos alpha, sin alpha)")
    b.assume(And(sn > 0, c >= num(Fraction(1, 2))), "0 < alpha <= pi/3 (p >= 3)")
    beta = b.real("beta")
    g = _g(b, "g", rs, r, c)
    b.assume(And(2 * dm + g < beta, beta < rs + r * c),
             "the reference robot (r_r = 1/2, r_r^safe = 13/10, d_max = 7/100) and any beta_r allowed by V.3 (2) with Eq. 10")
    x, y = b.reals("x y")
    b.assume(x * x + y * y >= rs * rs, "a neighbour S = (x, y) at least r_r^safe away now")
    d = dm
    b.assume((x - d) * (x - d) + y * y < x * x + y * y,
             "a step of d_max along the heading (1, 0), midway between sensors k and l at -alpha and +alpha, approaches S")
    b.assume((x - d) * (x - d) + y * y < (rs + dm) * (rs + dm), "and leaves less than r_r^safe + d_max to it")
    seen_k = (x - r * c) * (x - r * c) + (y + r * sn) * (y + r * sn) < beta * beta
    seen_l = (x - r * c) * (x - r * c) + (y - r * sn) * (y - r * sn) < beta * beta
    b.claim(Or(seen_k, seen_l))
    return [b]


def _zero_unseen(tight: bool = False, nudge: bool = False) -> list[Block]:
    blocks = []
    for part in ("bound", "attained") if tight else ("bound",):
        b = Block(label=part if tight else "")
        r, rs, dm, beta, D = b.reals("r rs dm beta D")
        b.assume(And(r > 0, rs >= 2 * r, dm > 0, beta > 0, D >= 0),
                 "r = r_r, rs = r_r^safe >= 2 r_r, dm = d_max; D = distance to a neighbour S")
        c, _s = _alpha(b, sine=False)
        cd = c if (tight and part == "attained") else _offset(b, c, "the offset of the sensor nearest to S")
        t = b.sqrt("t", D * D + r * r - 2 * D * r * cd, "t = that sensor's distance to S")
        if tight:
            gt = b.sqrt("gt", (rs + 2 * dm) * (rs + 2 * dm) + r * r - 2 * (rs + 2 * dm) * r * c,
                        "gt = sqrt((rs + 2dm)^2 + r^2 - 2 (rs + 2dm) r cos alpha)")
            if part == "attained":
                b.assume(And(eq(D, rs + 2 * dm), eq(beta, gt)), "the extreme configuration: D = r_s + 2 d_max, delta = alpha")
                b.claim(eq(t, beta))
            else:
                b.assume(t >= beta, "that sensor reads zero")
                lo = gt - b.real("eps") if nudge else gt
                if nudge:
                    b.assume(Term("eps") > 0, "the wrong variant lowers the tight bound by eps")
                b.assume(beta >= lo, "beta_r >= gt")
                b.claim(D >= rs + 2 * dm)
        else:
            b.assume(t >= beta, "that sensor reads zero")
            g = _g(b, "g", rs, r, c)
            b.assume(beta > 2 * dm + g, "V.3 (2) lower bound with Eq. 10: beta_r > B_r^-1(I_r^safe) + d_max")
            b.claim(D >= rs + 2 * dm)
        blocks.append(b)
    return blocks


# -- Lemma V.2 (1), Lemma V.3 (2)-(4), Eqs. 15-17 ---------------------------------------------


def _v2_influence() -> list[Block]:
    b = Block()
    r, rs, dm, beta = b.reals("r rs dm beta")
    b.assume(And(r > 0, rs >= r, dm > 0), "r = r_r, rs = r_s^safe >= r_r, dm = d_max")
    c, _s = _alpha(b, sine=False)
    g = _g(b, "g", rs, r, c)
    b.assume(beta >= dm + g, "V.2 (1): beta_s >= B_s^-1(I_s^safe) = d_max + g (Eq. 10)")
    b.claim(beta >= rs)
    return [b]


def _bound_vars(b: Block) -> tuple[Term, ...]:
    r, rs, dm = b.reals("r rs dm")
    b.assume(And(r > 0, rs > 0), "r = r_r, rs = r_r^safe")
    c, s = _alpha(b)
    assert s is not None
    g = _g(b, "g", rs, r, c)
    return r, rs, dm, c, s, g


def _eq16(nudge: bool = False) -> list[Block]:
    b = Block()
    r, rs, dm, c, s, g = _bound_vars(b)
    b.assume(dm > 0, "dm = d_max")
    T = dm + g  # B_r^-1(I_r^safe) by Eq. 10
    eq15 = T + dm < rs + r * c
    eq16 = 2 * dm + g < rs + r * c
    eq17 = (dm < rs + r * c - g) if nudge else (2 * dm < rs + r * c - g)
    b.claim(And(Iff(eq15, eq16), Iff(eq16, eq17)))
    return [b]


def _eq17_nonempty(nudge: bool = False) -> list[Block]:
    b = Block()
    r, rs, dm, c, s, g = _bound_vars(b)
    b.assume(dm > 0, "dm = d_max")
    beta = b.real("beta")
    T = dm + g
    eq17 = 2 * dm < rs + r * c - g + (b.real("eps") if nudge else 0)
    if nudge:
        b.assume(Term("eps") > 0, "the wrong variant relaxes Eq. 17 by eps")
    mid = (T + dm + rs + r * c) / 2
    b.claim(And(Implies(And(T + dm < beta, beta < rs + r * c), eq17),
                Implies(eq17, And(T + dm < mid, mid < rs + r * c))))
    return [b]


def _eq17_sign(variant: str, nudge: bool = False) -> list[Block]:
    b = Block()
    r, rs, dm, c, s, g = _bound_vars(b)
    bound2 = rs + r * c - g  # twice Eq. 17's bound
    if variant == "p_le_2":
        hi = b.real("eps") if nudge else num(0)
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant admits cos alpha up to eps > 0")
        b.assume(c <= hi, "alpha >= pi/2: p <= 2, or a gap of at least 180 degrees")
        b.assume(dm > 0, "dm = d_max > 0")
        b.claim(Not(2 * dm < bound2))
    elif variant == "positive":
        extra = b.real("eps") if nudge else num(0)
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant asks for eps more")
        b.claim(Iff(bound2 > 0, 4 * rs * c > r * s * s + extra))
    elif variant == "p3":
        lo = num(0) if nudge else num(Fraction(1, 2))
        b.assume(c >= lo, "alpha <= pi/3: p >= 3 equally spaced, or every gap at most 120 degrees"
                 if not nudge else "the wrong variant: alpha <= pi/2 (p >= 2)")
        b.assume(rs >= 2 * r, "r_r^safe >= 2 r_r (model.geometry)")
        b.claim(And(bound2 > 0, bound2 < 2 * r))
    elif variant == "asymmetric":
        b.assume(And(c <= num(Fraction(1, 2)), s > 0), "pi/3 <= alpha < pi: the largest gap of p >= 3 sensors")
        b.assume(rs >= 2 * r, "r_r^safe >= 2 r_r (model.geometry)")
        b.claim(bound2 > 0)
    return [b]


def _eq17_tight(nudge: bool = False) -> list[Block]:
    b = Block()
    r, rs, dm, c, s, g = _bound_vars(b)
    U = b.sqrt("U", rs * rs + r * r + 2 * rs * r * c, "U = sqrt(rs^2 + r^2 + 2 rs r cos alpha) (v3.upper.tight)")
    b.assume(dm > 0, "dm = d_max")
    beta = b.real("beta")
    T = dm + g
    cond = 2 * dm < U - g + (b.real("eps") if nudge else 0)
    if nudge:
        b.assume(Term("eps") > 0, "the wrong variant relaxes the bound by eps")
    mid = (T + dm + U) / 2
    b.claim(And(Implies(And(T + dm < beta, beta <= U), cond), Implies(cond, And(T + dm < mid, mid <= U))))
    return [b]


def _eq17_both(nudge: bool = False) -> list[Block]:
    b = Block()
    r, rs, dm = b.reals("r rs dm")
    b.assume(And(r > 0, rs >= 2 * r, dm > 0), "r = r_r, rs = r_r^safe >= 2 r_r, dm = d_max")
    c, _s = _alpha(b, sine=False)
    b.assume(c > 0, "alpha < pi/2")
    gt2 = (rs + 2 * dm) * (rs + 2 * dm) + r * r - 2 * (rs + 2 * dm) * r * c  # zero.unseen.tight's limit, squared
    U2 = rs * rs + r * r + 2 * rs * r * c  # v3.upper.tight's limit, squared
    hi = r * c + (b.real("eps") if nudge else 0)
    if nudge:
        b.assume(Term("eps") > 0, "the wrong variant relaxes the bound by eps")
    b.claim(Iff(gt2 <= U2, dm <= hi))
    return [b]


@functools.cache
def cos_pi_over(p: int) -> tuple[tuple[int, ...], Fraction, Fraction]:
    """cos(pi/p) as its minimal polynomial (integer coefficients, highest degree first) and a
    rational interval isolating it: the largest real root. Lemma V.3 (3), Eq. 17."""
    import sympy as sp

    X = sp.Symbol("x")
    mp = sp.Poly(sp.minimal_polynomial(sp.cos(sp.pi / p), X), X)
    coeffs = tuple(int(k) for k in mp.all_coeffs())
    (lo, hi), _mult = mp.intervals()[-1]
    lo, hi = mp.refine_root(lo, hi, eps=sp.Rational(1, 10**9))
    if mp.count_roots(lo, hi) != 1:  # pragma: no cover - sympy guarantees isolation
        raise ArithmeticError(f"interval for cos(pi/{p}) does not isolate one root")
    return coeffs, Fraction(int(lo.p), int(lo.q)), Fraction(int(hi.p), int(hi.q))


def _exact_cos(b: Block, p: int, name: str = "c") -> Term:
    coeffs, lo, hi = cos_pi_over(p)
    c = b.real(name)
    b.assume(And(eq(poly(coeffs, c), 0), c >= num(lo), c <= num(hi)),
             f"{name} = cos(pi/{p}): a root of its minimal polynomial, isolated in [{lo}, {hi}]")
    return c


def _eq17_family(nudge: bool = False, ps: Iterable[int] = range(3, 65)) -> list[Block]:
    blocks = []
    for p in ps:
        coeffs, lo, hi = cos_pi_over(p)
        b = Block(label=f"p={p}")
        r, rs = b.reals("r rs")
        b.assume(And(r > 0, rs >= 2 * r), "r = r_r, rs = r_r^safe >= 2 r_r (model.geometry)")
        c = b.real("c")
        b.assume(And(c >= num(lo), c <= num(hi)),
                 f"c in [{lo}, {hi}], which isolates cos(pi/{p}), the largest root of "
                 + " ".join(f"{k:+d}x^{len(coeffs) - 1 - i}" for i, k in enumerate(coeffs) if k))
        g = _g(b, "g", rs, r, c)
        U = b.sqrt("U", rs * rs + r * r + 2 * rs * r * c, "U = the exact upper limit of beta_r (v3.upper.tight)")
        paper2 = rs + r * c - g  # twice Eq. 17's bound
        exact2 = U - g  # twice the exact bound (eq17.tight)
        if nudge:
            b.claim(exact2 <= paper2)
        else:
            b.claim(And(paper2 > 0, paper2 < exact2, exact2 < 2 * r))
        blocks.append(b)
    return blocks




def _v3_upper(tight: bool = False, nudge: bool = False) -> list[Block]:
    blocks = []
    for part in ("bound", "attained") if tight else ("bound",):
        b = Block(label=part if tight else "")
        r, rs, D = b.reals("r rs D")
        b.assume(And(r > 0, rs >= 2 * r), "r = r_r, rs = r_r^safe >= 2 r_r (model.geometry)")
        c, _s = _alpha(b, sine=False)
        if part == "attained":
            cd = b.real("cd")
            b.assume(And(cd >= -c, cd <= 1), "cd = cos delta, delta = the angle of any sensor of robot 1 from the "
                     "direction of robot 2; the worst orientation puts every sensor within pi - alpha of it")
        else:
            cd = _offset(b, c, "the angle from the direction of robot 2 of robot 1's sensor nearest the "
                         "opposite direction", at_least=False)
        t = b.sqrt("t", D * D + r * r - 2 * D * r * cd, "t = that sensor's distance to robot 2's centre")
        beta = b.real("beta")
        if part == "attained":
            U = b.sqrt("U", rs * rs + r * r + 2 * rs * r * c, "U = sqrt(rs^2 + r^2 + 2 rs r cos alpha)")
            b.assume(eq(D, rs), "the robots are r_r^safe apart")
            b.claim(t <= U)
        else:
            b.assume(D >= rs, "the robots are at least r_r^safe apart")
            if tight:
                U = b.sqrt("U", rs * rs + r * r + 2 * rs * r * c, "U = sqrt(rs^2 + r^2 + 2 rs r cos alpha)")
                hi = U + b.real("eps") if nudge else U
                if nudge:
                    b.assume(Term("eps") > 0, "the wrong variant allows eps more")
                b.assume(And(beta > 0, beta <= hi), "beta_r <= U")
            else:
                b.assume(And(beta > 0, beta < rs + r * c), "V.3 (2): beta_r < r_r^safe + r_r cos alpha")
            b.claim(t >= beta)
        blocks.append(b)
    return blocks


# -- Eq. 18 and Lemma V.5 (2) ----------------------------------------------------------------


def _eq18(variant: str, nudge: bool = False) -> list[Block]:
    b = Block()
    R, ell, w, rho = b.reals("R ell w rho")
    b.assume(And(R > 0, ell > 0, ell <= 2 * R), "R = r_g^encap, ell = beta_r + r_r <= 2 R")
    b.assume(And(w >= -1, w < 1), "w = cos(2 pi / n) for n >= 2 robots")
    chord2 = 2 * rho * rho * (1 - w)  # squared distance of neighbours, n equally spaced at radius rho
    if variant == "outer":
        b.assume(2 * R * R * w <= 2 * R * R - ell * ell, "n <= n_0 (Eq. 18), i.e. w <= 1 - ell^2 / (2 R^2)")
        b.assume(eq(rho, R), "the robots on the outer circle")
        extra = b.real("eps") if nudge else num(0)
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant asks for eps more")
        b.claim(chord2 >= ell * ell + extra)
    elif variant == "anywhere":
        rgs = b.real("rgs")
        b.assume(And(rgs > 0, rgs < R), "rgs = r_g^safe < r_g^encap")
        b.assume(2 * R * R * w <= 2 * R * R - ell * ell, "n <= n_0 (Eq. 18)")
        b.assume(And(rho > rgs, rho <= R), "the robots rest on a circle of the annulus (Eq. 4)")
        b.claim(chord2 >= ell * ell)
    elif variant == "inner":
        rgs = b.real("rgs")
        b.assume(And(rgs > 0, rgs < R), "rgs = r_g^safe < r_g^encap")
        b.assume(2 * rgs * rgs * w <= 2 * rgs * rgs - ell * ell, "n <= n_0 evaluated at r_g^safe")
        lo = rgs - b.real("eps") if nudge else rgs
        if nudge:
            b.assume(Term("eps") > 0, "the wrong variant admits circles slightly inside r_g^safe")
        b.assume(And(rho >= lo, rho <= R), "the robots rest on a circle of the annulus")
        b.claim(chord2 >= ell * ell)
    return [b]


def _v5_annulus(exact: bool = False, nudge: bool = False) -> list[Block]:
    blocks = []
    for part in ("bound", "attained") if exact else ("bound",):
        b = Block(label=part if exact else "")
        r, rgs, dm, R, D = b.reals("r rgs dm R D")
        b.assume(And(r > 0, rgs > r, dm > 0), "r = r_r, rgs = r_g^safe > r_r, dm = d_max")
        c, _s = _alpha(b, sine=False)
        g = _g(b, "g", rgs, r, c)
        if exact:
            lo = r + 2 * dm + g - (b.real("eps") if nudge else 0)
            if nudge:
                b.assume(Term("eps") > 0, "the wrong variant lowers the corrected bound by eps")
            b.assume(R >= lo, "R = r_g^encap >= r_r + 2 d_max + g (the corrected condition)")
        else:
            b.assume(R >= rgs + 2 * dm, "V.5 (2): r_g^encap >= r_g^safe + 2 d_max")
        cd = b.real("cd")
        t = b.sqrt("t", D * D + r * r - 2 * D * r * cd, "t = that sensor's distance to the target's centre")
        ux, uy = b.unit("ux", "uy", "the step's direction; the robot is at (D, 0), the target at the origin")
        d = b.real("d")
        newd2 = (D + d * ux) * (D + d * ux) + (d * uy) * (d * uy)
        if part == "attained":
            b.assume(And(eq(D, r + dm + g), eq(cd, 1), eq(ux, 1), eq(d, dm)),
                     "a sensor points at the target from D = r_r + d_max + g; the robot steps d_max straight out")
            b.claim(And(t <= dm + g, D <= R, D > rgs, eq(newd2, (r + 2 * dm + g) * (r + 2 * dm + g))))
        else:
            b.assume(And(D > rgs, D <= R), "the robot is in the annulus (Eq. 4)")
            b.assume(And(cd >= c, cd <= 1), "cd = cos delta, delta = the offset of the sensor nearest to the target; |delta| <= alpha")
            b.assume(t <= dm + g, "the target's signal triggers avoidance: max(Z_g) >= I_g^safe (Eq. 10)")
            b.assume(ux >= 0, "the step does not approach the target (Eq. 11)")
            b.assume(And(d >= 0, d <= dm), "0 <= d <= d_max")
            b.claim(newd2 <= R * R)
        blocks.append(b)
    return blocks


# --------------------------------------------------------------------------------------
# Registry


# --------------------------------------------------------------------------------------
# The corrected controller's robot-avoidance certificate (docs/theory.md)


_WHO_MOVES = {(True, True): "both-move", (True, False): "only-i-moves", (False, True): "only-j-moves",
              (False, False): "neither-moves"}
"""The four cases of a step of robots i and j (whether each moves), by block label."""


def _whoever_moves(pair: Callable[[bool, bool, bool], Block], nudge: bool) -> list[Block]:
    """A pair-separation claim in all four cases; its wrong variant needs only the first (both move)."""
    cases = list(_WHO_MOVES)
    return [pair(i, j, nudge) for i, j in (cases[:1] if nudge else cases)]


def _cert_pair(moves_i: bool, moves_j: bool, nudge: bool = False) -> Block:
    """One case of a step of two robots i and j under the certificate, in the frame with j's centre
    at step t at the origin and i's centre at step t + 1 on the positive x axis (a rotation)."""
    b = Block(label=_WHO_MOVES[(moves_i, moves_j)])
    rs, dm, X, u, v = b.reals("rs dm X u v")
    b.assume(And(rs > 0, dm > 0, X >= 0), "rs = r_r^safe > 0, dm = d_max > 0; i's next centre is (X, 0), j's centre at t is (0, 0)")
    rho = rs if nudge else rs + dm  # the wrong variant certifies against r_r^safe alone
    if moves_i:
        b.assume(X >= rho, "i moves: the certificate puts its next centre at least r_r^safe + d_max from j's centre at t")
    else:
        b.assume(X >= rs, "i stays (d = 0, always certified); the pair was at least r_r^safe apart at t")
    if moves_j:
        b.assume(u * u + v * v <= dm * dm, "j moves at most d_max (Eq. 1) to (u, v)")
        if not moves_i:
            b.assume((X - u) * (X - u) + v * v >= rho * rho,
                     "j's certificate: (u, v) at least r_r^safe + d_max from i's centre at t, which i keeps")
    else:
        b.assume(And(eq(u, 0), eq(v, 0)), "j stays (d = 0)")
    b.claim((X - u) * (X - u) + v * v >= rs * rs)
    return b


def _cert_step(nudge: bool = False) -> list[Block]:
    return _whoever_moves(_cert_pair, nudge)


def _cert_arc(nudge: bool = False) -> list[Block]:
    b = Block(label="arc")
    R, px, py = b.reals("R px py")
    b.assume(R > 0, "a circle of radius R about the origin; p = the next centre minus the circle's centre")
    u1, v1 = b.unit("u1", "v1", "a point of the circle in direction (u1, v1)")
    u2, v2 = b.unit("u2", "v2", "another point in direction (u2, v2)")
    closer = px * u1 + py * v1 >= px * u2 + py * v2
    b.assume(closer if not nudge else px * u1 + py * v1 <= px * u2 + py * v2,
             "direction 1 is at least as close in angle to p as direction 2" if not nudge else
             "the wrong variant takes the direction farther in angle")
    b.claim((px - R * u1) ** 2 + (py - R * v1) ** 2 <= (px - R * u2) ** 2 + (py - R * v2) ** 2)
    return [b]


def _cert_free(nudge: bool = False) -> list[Block]:
    def radius(b: Block, T: Term, dm: Term) -> None:
        b.assume(And(T >= 2 * dm, eq((T - 2 * dm) * (T - 2 * dm), Term("rs") * Term("rs") + 4 * dm * dm)),
                 "T = 2 d_max + sqrt(rs^2 + 4 d_max^2): every point of D(c + 2 s, sqrt(rs^2 + 4 |s|^2)), |s| <= d_max, is within T of c")
    b = _silent("silent-sensors", radius, "the premise corrected.certificate.free_step", nudge,
                t_text="t = |q - c| <= T: q in the reciprocal certificate's disk of a step of at most d_max")
    reach = Block(label="reach")
    rs2, dm2, d, T2, w = reach.reals("rs dm d T w")
    reach.assume(And(rs2 > 0, dm2 > 0, d >= 0, d <= dm2), "a step of length 0 <= d <= d_max")
    if nudge:  # the worst-case rule's reach, which the reciprocal disk exceeds
        reach.assume(eq(T2, rs2 + 2 * dm2), "the wrong variant: T = r_r^safe + 2 d_max")
    else:
        reach.assume(And(T2 >= 2 * dm2, eq((T2 - 2 * dm2) * (T2 - 2 * dm2), rs2 * rs2 + 4 * dm2 * dm2)),
                     "T = 2 d_max + sqrt(rs^2 + 4 d_max^2)")
    reach.assume(And(w >= 0, eq(w * w, rs2 * rs2 + 4 * d * d)), "w = sqrt(rs^2 + 4 d^2), the certificate disk's radius")
    reach.claim(2 * d + w <= T2)  # the disk about c + 2 s lies within 2 d + w of c
    return [b, reach]


def _eq13_infeasible(nudge: bool = False) -> list[Block]:
    b = Block(label="under-V.3-(2)")
    r, rs, dm, beta, ca, L, d, m = b.reals("r rs dm beta ca L d m")
    b.assume(And(r > 0, rs > 0, dm > 0, ca > 0, ca <= 1), "r = r_r, rs = r_r^safe, dm = d_max, ca = cos(alpha)")
    if not nudge:
        b.assume(beta < rs + r * ca, "Lemma V.3 (2), upper bound: beta_r < r_r^safe + r_r cos(pi/p)")
    else:
        b.assume(beta > 0, "the wrong variant drops V.3 (2)'s upper bound on beta_r")
    b.assume(And(L >= 0, L < beta), "sensor l reads a robot: d_r^l = B_r^-1(z_r^l) < beta_r")
    b.assume(And(d >= 0, d <= dm), "a step 0 <= d <= d_max")
    b.assume(And(m >= 0, m >= r - d), "m = |c_{T+1} - A_l| >= r_r - d (the sensor sits r_r from c_T)")
    b.claim(L - m < rs + dm)
    return [b]


def _eq13_feasible() -> list[Block]:
    b = Block(label="best-step")
    r, rs, dm, ca = b.reals("r rs dm ca")
    b.assume(And(r > 0, rs >= 2 * r, dm > 0, ca > 0, ca <= 1),
             "r = r_r, rs = r_r^safe >= 2 r_r, dm = d_max, ca = cos(alpha), alpha < pi/2")
    g = _g(b, "g", rs, r, ca)
    beta = b.real("beta")
    b.assume(And(2 * dm + g < beta, beta < rs + r * ca),
             "Lemma V.3 (2) with Eq. 10: B_r^-1(I_r^safe) + d_max = 2 d_max + g < beta_r < r_r^safe + r_r cos(alpha)")
    L = b.real("L")
    b.assume(And(L >= rs - r, L < beta),
             "sensor l reads a neighbour at least r_r^safe from the centre: r_r^safe - r_r <= d_r^l < beta_r")
    C, d = b.reals("C d")
    b.assume(And(eq(C, 1), Or(And(dm <= r, eq(d, dm)), And(dm > r, eq(d, r)))),
             "the heading at sensor l (C = cos(phi^l - theta) = 1) and the step d = min(d_max, r_r): of all "
             "headings and steps 0 <= d <= d_max they minimise |c_{T+1} - A_l| (it is at least |r_r - d|), so "
             "Eq. 13 holds for some step iff it holds for this one")
    m = b.sqrt("m", d * d + r * r - 2 * d * r * C, "m = |c_{T+1} - A_l| (Eq. 13's root)")
    b.claim(L - m >= rs + dm)
    return [b]


def _eq14_sign() -> list[Block]:
    b = Block(label="reference-robot")
    r, rs, dm = num(Fraction(1, 2)), num(Fraction(13, 10)), num(Fraction(7, 100))
    K = rs + dm
    c, s = b.unit("c", "s", "alpha = pi/p, half the gap between adjacent sensors: (c, s) = (cos alpha, sin alpha)")
    b.assume(And(s > 0, c >= num(Fraction(1, 2))), "0 < alpha <= pi/3 (p >= 3)")
    g = _g(b, "g", rs, r, c)
    beta = b.real("beta")
    b.assume(And(2 * dm + g < beta, beta < rs + r * c),
             "the reference robot (r_r = 1/2, r_r^safe = 13/10, d_max = 7/100) and any beta_r allowed by "
             "V.3 (2) with Eq. 10")
    x, y = b.reals("x y")
    b.assume(x * x + y * y >= rs * rs,
             "the robot at the origin heading (1, 0), midway between sensors k at -alpha and l at +alpha; "
             "a neighbour S = (x, y) at least r_r^safe away now")
    dl2 = (x - r * c) * (x - r * c) + (y - r * s) * (y - r * s)
    dk2 = (x - r * c) * (x - r * c) + (y + r * s) * (y + r * s)
    b.assume(dl2 < dk2, "d_r^l < d_r^k: l is the flanking sensor nearer S, the one Eq. 13 uses")
    L = b.real("L")
    b.assume(And(L >= 0, eq(L * L, dl2), L < beta),
             "L = d_r^l = |S - A_l| < beta_r: S is the only robot sensor l reads, so its reading distance is exact")
    d = b.real("d")
    b.assume(And(d >= 0, d <= dm), "a step 0 <= d <= d_max along the heading")
    delta = (L - K) * (L - K) - r * r * s * s
    b.assume(And(delta >= 0, Or(d <= r * c, (d - r * c) * (d - r * c) <= delta)),
             "Eq. 14 as printed admits d: Delta = (d_r^l - r_r^safe - d_max)^2 - r_r^2 sin^2(phi^l - theta) >= 0 and "
             "d <= r_r cos(phi^l - theta) + sqrt(Delta) (phi^l - theta = alpha)")
    b.claim((x - d) * (x - d) + y * y >= rs * rs)
    return [b]


def _wall_chord(nudge: bool = False) -> list[Block]:
    b = Block(label="chord")
    h, t, yx, yy = b.reals("h t yx yy")
    b.assume(And(h > 0, t >= h), "a = (0, 0) the sensor, x0 = (h, 0) its nearest boundary point, t in [h, beta_e]")
    b.assume(eq(yx * yx + yy * yy, t * t), "y on the circle of radius t about a")
    b.assume(yx <= h if not nudge else yx >= h,
             "y on a's side of the tangent line x = h at x0, where the convex arena lies" if not nudge else
             "the wrong variant puts y beyond the tangent line")
    b.claim((yx - h) * (yx - h) + yy * yy >= t * t - h * h)
    return [b]


def _wall_free(nudge: bool = False) -> list[Block]:
    b = Block(label="silent-sensors")
    r, re, dm, beta, ca, C, s = b.reals("r re dm beta ca C s")
    b.assume(And(r > 0, re > 0, dm > 0, beta > 0, ca > 0, ca <= 1), "r = r_r, re = r_e^safe, dm = d_max, beta = beta_e, ca = cos(alpha)")
    if not nudge:
        b.assume(beta + r * ca > re + dm, "the premise corrected.boundary.free_step")
    b.assume(And(C >= ca, C <= 1), "C = u . v: the sensor nearest in angle to the direction u is within alpha of it")
    b.assume(And(s >= -dm, s <= dm), "s = u . (c' - c): a step of at most d_max")
    b.claim(r * C + beta >= s + re)  # support of D(A_k, beta_e) in direction u >= support of D(c', r_e^safe), frame of c
    return [b]


CATEGORIES: dict[str, str] = {
    "stated": "the paper states it (a lemma, an equation, a sentence presented as a result)",
    "proof": "a step the paper's proofs rely on",
    "implicit": "a condition the algorithm needs and the paper leaves implicit",
    "not_claimed": "a stronger reading than the paper's, kept as a remark (not counted against the paper)",
    "corrected": "a corrected statement (the project's own)",
    "tightness": "the tightness of a bound (the project's own)",
}
"""What an obligation is, relative to the paper. Only ``stated``, ``proof`` and ``implicit`` are
claims the paper makes or needs; a refuted ``not_claimed`` item does not count against it."""

AGAINST_THE_PAPER = ("stated", "proof", "implicit")

STATUSES = ("proved", "refuted", "unknown")
"""The status of a decided obligation: its statement holds (its negation is unsatisfiable), it is
false (with a counterexample re-checked exactly), or the solver decided nothing in time."""

SEVERITIES: dict[str, str] = {
    "collision": "a robot can come closer than r_s^safe to another robot, a target or the boundary",
    "deadlock": "robots can be left with no admissible step",
    "missed encapsulation": "a target can stay unencapsulated",
    "nothing": "no user of the paper's bounds would see anything go wrong",
}
"""What a user of the paper's bounds would see go wrong when a refuted obligation fails."""


def _cert_reciprocal_pair(moves_i: bool, moves_j: bool, nudge: bool) -> Block:
    b = Block(label=_WHO_MOVES[(moves_i, moves_j)])
    rs, D, a, bb, u, v = b.reals("rs D a b u v")
    b.assume(And(rs > 0, D >= rs),
             "rs = r_r^safe > 0; i's centre at t is (0, 0), j's is (D, 0), at least r_r^safe apart (the invariant)")
    # the wrong variant certifies |x - s| >= sqrt(rs^2 + |s|^2), i.e. s . x <= (|x|^2 - rs^2) / 2: each robot
    # takes half the slack instead of a quarter
    k, w = (1, 1) if nudge else (4, 2)

    def certified(x: Any, y: Any, p: Any, q: Any) -> Any:
        # the step (p, q) of a robot whose neighbour's centre, a point of its F, is (x, y) from it
        return (x - w * p) ** 2 + (y - w * q) ** 2 >= rs * rs + k * (p * p + q * q)

    if moves_i:
        b.assume(certified(D, num(0), a, bb),
                 "i steps by (a, b): its certificate puts j's centre, a point of F_i (v1.reading and the invariant), at "
                 "least sqrt(rs^2 + 4 |s_i|^2) from c_i + 2 s_i")
    else:
        b.assume(And(eq(a, 0), eq(bb, 0)), "i stays (d = 0, always certified)")
    if moves_j:
        b.assume(certified(-D, num(0), u, v),
                 "j steps by (u, v): its certificate puts i's centre, a point of F_j, at least sqrt(rs^2 + 4 |s_j|^2) "
                 "from c_j + 2 s_j")
    else:
        b.assume(And(eq(u, 0), eq(v, 0)), "j stays (d = 0)")
    b.claim((D + u - a) * (D + u - a) + (v - bb) * (v - bb) >= rs * rs)
    return b


def _cert_reciprocal(nudge: bool = False) -> list[Block]:
    return _whoever_moves(_cert_reciprocal_pair, nudge)


def _cert_reciprocal_contact(nudge: bool = False) -> list[Block]:
    b = Block(label="contact")
    rs, d = b.reals("rs d")
    b.assume(And(rs > 0, d > 0), "rs = r_r^safe; the robot at the origin, a neighbour's centre at (rs, 0), at contact")
    cx, sx = b.unit("cx", "sx", "the heading of a step of length d > 0")
    px, py = d * cx, d * sx
    if nudge:  # the wrong variant: the worst-case rule, the next centre at least r_r^safe + d from the neighbour
        passes = (px - rs) ** 2 + py ** 2 >= (rs + d) ** 2
    else:  # the reciprocal certificate at the neighbour's centre x: |x - 2 s|^2 >= rs^2 + 4 |s|^2
        passes = (rs - 2 * px) ** 2 + (2 * py) ** 2 >= rs * rs + 4 * d * d
    b.claim(Iff(passes, cx <= 0))
    return [b]


def _cert_contact(nudge: bool = False) -> list[Block]:
    b = Block(label="contact")
    rs, dm, d = b.reals("rs dm d")
    b.assume(And(rs > 0, dm > 0), "rs = r_r^safe, dm = d_max; the robot at the origin, a neighbour at (D, 0)")
    D = rs + dm / 2 if nudge else rs
    cx, sx = b.unit("cx", "sx", "the heading of the step")
    b.assume(And(d > 0, d <= dm), "a step 0 < d <= d_max")
    b.assume((d * cx - D) ** 2 + (d * sx) ** 2 >= (rs + dm) ** 2,
             "the neighbour's true centre, a point of F, is at least r_r^safe + d_max from the next centre (certified)")
    b.claim(And(eq(d, dm), eq(cx, -1)))
    return [b]


def _pair_alpha(b: Block, nudge: bool) -> tuple[Term, Term]:
    """``ca = cos(alpha)``, ``sa = sin(alpha)`` under the premise corrected.deadlock.sensors (the
    wrong variant: alpha < pi/4 only)."""
    ca, sa = b.reals("ca sa")
    b.assume(And(ca > 0, sa >= 0, eq(ca * ca + sa * sa, 1)), "ca = cos(alpha), sa = sin(alpha), alpha half the largest sensor gap")
    if nudge:
        b.assume(2 * ca * ca > 1, "the wrong variant: alpha < pi/4 only")
    else:
        b.assume(4 * ca * ca > 3, "the premise corrected.deadlock.sensors: alpha < pi/6 (cos(alpha) > sqrt(3)/2)")
    return ca, sa


def _dead_pair(nudge: bool = False) -> list[Block]:
    """docs/theory.md T6: the robot at the origin steps d along h = (1, 0), the direction of its sensor
    nearest in angle to the way straight away from its only neighbour q; x = R (cx, sx) is a point of
    the certificate's disk outside D(0, r_r^safe), e the direction of the sensor nearest x."""
    ang = Block(label="angle")
    ca, sa = _pair_alpha(ang, nudge)
    ct, st = ang.unit("ct", "st", "tau: the bearing of e from x's direction")
    ang.assume(ct >= ca, "|tau| <= alpha: e is the sensor nearest x in angle")
    cw, sw = ang.unit("cw", "sw", "omega: the bearing of w = -q / |q| (straight away from q) from h")
    ang.assume(cw >= ca, "|omega| <= alpha: h is the sensor direction nearest w in angle")
    cd, sd = ct * cw + st * sw, st * cw - ct * sw  # cos and sin of tau - omega
    ang.claim(And(cd >= 2 * ca * ca - 1, sd <= 2 * ca * sa, sd >= -(2 * ca * sa)))

    brg = Block(label="bearing")
    ca, sa = _pair_alpha(brg, nudge)
    cx, sx, cd, sd = brg.reals("cx sx cd sd")
    brg.assume(And(eq(cx * cx + sx * sx, 1), cx >= 0), "x's direction; x lies ahead, x . h >= 0 (block cover-far derives it)")
    ax = brg.sqrt("ax", sx * sx, "ax = |sin(xi)|")
    brg.assume(And(cd >= 2 * ca * ca - 1, sd <= 2 * ca * sa, sd >= -(2 * ca * sa)), "cd, sd = cos, sin of tau - omega (block angle)")
    brg.claim(cx * cd - sx * sd >= cx * (2 * ca * ca - 1) - ax * (2 * ca * sa))  # = e . w by block distances

    mono = Block(label="farther")
    r, rs, D, C = mono.reals("r rs D C")
    mono.assume(And(r > 0, rs > r), "r = r_r, rs = r_r^safe > r_r")
    mono.assume(D >= rs, "D = |q| >= r_r^safe (T1's invariant)")
    mono.assume(And(C >= -1, C <= 1), "C = e . w")
    mono.claim(D * D + 2 * r * D * C >= rs * rs + 2 * r * rs * C)  # |q - r e|^2 - r^2 is least at D = r_r^safe

    dist = Block(label="distances")
    r, D, R = dist.reals("r D R")
    cx, sx = dist.unit("cx", "sx", "x / |x|, at bearing xi from h = (1, 0)")
    ct, st = dist.unit("ct", "st", "tau: e is x's direction turned by tau")
    cw, sw = dist.unit("cw", "sw", "omega: w = -q / |q| = (cw, sw)")
    ex, ey = cx * ct - sx * st, sx * ct + cx * st  # e
    qa = (-D * cw - r * ex) ** 2 + (-D * sw - r * ey) ** 2
    xa = (R * cx - r * ex) ** 2 + (R * sx - r * ey) ** 2
    cd, sd = ct * cw + st * sw, st * cw - ct * sw  # cos and sin of tau - omega
    C = cx * cd - sx * sd  # e . w = cos(xi + tau - omega)
    dist.claim(eq(qa - xa, D * D + 2 * r * D * C - R * R + 2 * r * R * ct))  # |q - A|^2 - |x - A|^2, A = r_r e

    far = Block(label="cover-far")
    r, rs, dm, d, R, E, ca = far.reals("r rs dm d R E ca")
    far.assume(And(ca > 0, ca <= 1), "ca = cos(alpha)")
    far.assume(And(r > 0, rs > r), "r = r_r, rs = r_r^safe > r_r")
    far.assume(And(dm > 0, 2 * dm <= r * (2 * ca * ca - 1)), "the premise corrected.deadlock.step: 2 d_max <= r_r cos(2 alpha)")
    far.assume(And(d > 0, d <= dm), "a step of length 0 < d <= d_max along h")
    cx, sx = far.unit("cx", "sx", "x / |x|")
    far.assume(And(R >= rs, R * R - 4 * d * R * cx < rs * rs),
               "x = R (cx, sx) outside D(0, r_r^safe) and inside the certificate's disk: |x - 2 d h|^2 < r_r^safe^2 + 4 d^2")
    far.assume(And(E >= ca, E <= 1), "E = e . x / |x| = cos(tau) >= cos(alpha)")
    far.claim(And(cx > 0, rs * rs - R * R + 2 * r * R * E > rs * (2 * r * ca - 4 * d * cx)))

    ahead = Block(label="cover-bearing")
    ca, sa = _pair_alpha(ahead, nudge)
    r, dm, d, C = ahead.reals("r dm d C")
    ahead.assume(And(r > 0, dm > 0, 2 * dm <= r * (2 * ca * ca - 1)), "the premise corrected.deadlock.step")
    ahead.assume(And(d > 0, d <= dm), "0 < d <= d_max")
    cx, sx = ahead.unit("cx", "sx", "x / |x|")
    ahead.assume(cx > 0, "block cover-far")
    ax = ahead.sqrt("ax", sx * sx, "ax = |sin(xi)|")
    ahead.assume(C >= cx * (2 * ca * ca - 1) - ax * (2 * ca * sa), "C = e . w (block bearing)")
    ahead.claim(r * C + r * ca - 2 * d * cx > 0)

    cov = Block(label="cover")
    r, rs, R, C, E, ca, d, cx, L = cov.reals("r rs R C E ca d cx L")
    cov.assume(rs > 0, "rs = r_r^safe")
    cov.assume(eq(L, rs * rs - R * R + 2 * r * R * E), "L = r_r^safe^2 - R^2 + 2 r_r R E")
    cov.assume(L > rs * (2 * r * ca - 4 * d * cx), "block cover-far")
    cov.assume(r * C + r * ca - 2 * d * cx > 0, "block cover-bearing")
    cov.claim(L + 2 * r * rs * C > 0)  # with block farther and distances: |q - r_r e|^2 > |x - r_r e|^2
    return [ang, brg, mono, dist, far, ahead, cov]


def _silent(label: str, reach: Callable[[Block, Term, Term], None], premise_text: str, nudge: bool,
            rs_name: str = "rs", t_text: str = "t = |q - c| <= T", nearest: bool = False) -> Block:
    """Every point within ``T`` of the centre is closer than ``beta`` to the sensor nearest its
    direction, under ``beta^2 > T^2 + r_r^2 - 2 r_r T cos(alpha)`` (the wrong variant drops it);
    ``reach(block, T, d_max)`` says what ``T`` is. With ``nearest`` false the points run from the
    centre out and the premise also needs ``beta > r_r``; with ``nearest`` true they run from the
    smallest ``r_g^safe`` (> r_r) out, the certificate's own disk ``D(c, min r_g^safe)`` holding the
    rest, and the first premise alone suffices: the squared distance is convex in ``t``, and at
    ``t = min r_g^safe`` it is below its value at ``T``."""
    b = Block(label=label)
    r, rs, dm, beta, ca, t = b.reals(f"r {rs_name} dm beta ca t")
    b.assume(And(r > 0, rs > 0, dm > 0, ca > 0, ca <= 1),
             f"r = r_r, {rs_name} = r_{'r' if rs_name == 'rs' else 'g'}^safe, dm = d_max, ca = cos(alpha), alpha < pi/2")
    T = b.real("T")
    reach(b, T, dm)
    if nudge:
        b.assume(beta > r, "the wrong variant drops the premise")
    elif nearest:
        b.assume(beta * beta > T * T + r * r - 2 * r * T * ca, premise_text)
    else:
        b.assume(And(beta > r, beta * beta > T * T + r * r - 2 * r * T * ca), premise_text)
    C = b.real("C")
    b.assume(And(C >= ca, C <= 1), "C = cos of the angle between q's direction and the nearest sensor's, within alpha")
    if nearest:
        lo = b.real("rl")
        b.assume(And(lo > r, lo <= rs), f"rl = the smallest r_g^safe, > r_r (model.geometry: r_g^safe >= r_g + r_r, r_g > 0); {rs_name} the largest")
        b.assume(And(t >= lo, t <= T), t_text)
    else:
        b.assume(And(t >= 0, t <= T), t_text)
    b.claim(t * t + r * r - 2 * t * r * C < beta * beta)  # |q - A_k|^2 by the cosine rule
    return b


def _target_free(nudge: bool = False) -> list[Block]:
    def reach(b: Block, T: Term, dm: Term) -> None:
        b.assume(eq(T, Term("rg") + dm), "T = max r_g^safe + d_max: every point within max r_g^safe (the certificate's "
                 "threshold) of a next centre c', |c' - c| <= d_max, is within T of c")
    b = _silent("silent-sensors", reach, "the premise corrected.target.free_step (beta = beta_g)", nudge, rs_name="rg",
                t_text="t = |x - c| in [min r_g^safe, T]: x a point of F_g (outside D(c, min r_g^safe)) within T",
                nearest=True)
    return [b]


@dataclass(frozen=True)
class Obligation:
    """One claim of the paper (or one it leaves implicit), with its encoding and expected status.

    A refuted obligation also carries the paper's words it tests (``quote``, verbatim from the
    paper with the LaTeX markup cleaned, and the ``section`` they stand in) and a ``severity``
    (one of :data:`SEVERITIES`) with one sentence why (``severity_note``)."""

    id: str
    paper: str
    title: str
    category: str  # one of CATEGORIES
    expected: str  # proved | refuted
    statement: str
    build: Callable[[], list[Block]]
    wrong: Callable[[], list[Block]] | None = None
    wrong_note: str = ""
    witness: Callable[[], dict[str, Any]] | None = None
    note: str = ""
    section: str = ""
    quote: str = ""
    severity: str = ""
    severity_note: str = ""

    @property
    def kind(self) -> str:
        """The category under its former name (read by older renderers)."""
        return self.category

    def words(self) -> str:
        """The paper's words, with their place: ``Sec. IV-C: "..."`` (empty when none)."""
        return f'{self.section}: "{self.quote}"' if self.quote else ""

    def blocks(self) -> list[Block]:
        return self.build()

    def smt2(self) -> str:
        header = [f"{self.id}: {self.title}", f"paper: {self.paper}", f"expected: {self.expected}",
                  "each block asserts the NEGATION of the claim: unsat = proved, sat = refuted (the model is a counterexample)",
                  "generated by `python -m encapverify.proofs --write`; do not edit"]
        return script(header, self.blocks())


def _w(**kv: Any) -> Callable[[], dict[str, Any]]:
    """A witness given as sympy-parsable text (our own constants, never user input)."""

    def make() -> dict[str, Any]:
        import sympy as sp

        return {k: (v if callable(v) else sp.sympify(v)) for k, v in kv.items()}

    return make


def _lin_law(x: Any) -> Any:
    import sympy as sp

    return 1 - sp.Rational(4, 3) * x if 0 < x < 1 else sp.Integer(0)


_P6 = {"c": "sqrt(3)/2", "s": "1/2"}
_P8 = {"c": "sqrt(2 + sqrt(2))/2", "s": "sqrt(2 - sqrt(2))/2"}

OBLIGATIONS: tuple[Obligation, ...] = (
    Obligation(
        "v1.reading", "Lemma V.1 (proof), Eq. 2, Asm. 3",
        "the strongest sensor's reading bounds the distance from every sensor to every source",
        "proof", "proved",
        "For every influence distance beta_s > 0, every signal law B_s that vanishes from beta_s on "
        "and is positive and strictly decreasing on (0, beta_s), every number of sources, every sensor "
        "l and every source q at distance dl from it: if sensor k has the strongest reading z_k and "
        "e = B_s^-1(z_k) (e = beta_s when z_k = 0), then e <= dl. The other sources enter only through "
        "their sum `rest` at sensor l, which is >= 0, so one encoding covers any number of them; B_s is "
        "an uninterpreted function constrained at the points used.",
        lambda: _v1_reading(),
        lambda: _v1_reading(nudge=True), "the other sources' sum may be below zero by eps",
    ),
    Obligation(
        "v1.reading.signed", "Lemma V.1 (proof): 'because B_s(d) is always positive'",
        "without B_s >= 0, a second source can make the reading overstate the distance",
        "not_claimed", "refuted",
        "The same claim when B_s is only strictly decreasing on (0, beta_s) (Assumption 3 as written) "
        "and may be negative there: for two sources at dl and d2 from sensor l, e <= dl. Refuted, but "
        "the paper does not claim it: the proof of Lemma V.1 takes B_s positive, and a law that is negative "
        "before beta_s and 0 from it on jumps upwards there, so it does not strictly decrease with distance "
        "(Assumption 3). check's assumption3.monotone demands B_s > 0 on (0, beta_s).",
        lambda: _v1_reading(signed=True),
        witness=_w(beta="1", dl="1/2", d2="9/10", zl="2/15", zk="2/15", e="13/20", B=_lin_law),
        note="Witness: B_s(d) = 1 - 4d/3 on (0, 1) (strictly decreasing, negative beyond 3/4), "
             "sources at 1/2 and 9/10 from sensor l: the reading 2/15 is read as 13/20 > 1/2.",
        section="Sec. V-A, proof of Lemma V.1",
        quote=("A sensor receives the sum total of signal strengths from all nearby sources, which is always greater "
               "than or equal to the signal strength from a single source because B_s(d) is always positive."),
        severity="nothing",
        severity_note=("The proof takes B_s positive, and with it the claim holds (v1.reading); the witness law is negative "
                       "on (3/4, 1) and jumps upwards at beta_s, so it does not strictly decrease with distance as "
                       "Assumption 3 asks."),
    ),
    Obligation(
        "v1.estimate", "Lemma V.1, Eq. 6",
        "the Eq. 6 estimate never exceeds the distance to the nearest source",
        "not_claimed", "refuted",
        "For every r_r > 0, every alpha in (0, pi] (half the largest sensor gap; pi/p when symmetric), "
        "every distance D >= 0 from the robot's centre to the nearest source, every offset delta "
        "(|delta| <= alpha) of the sensor nearest that source, and every reading distance e with "
        "0 <= e <= that sensor's distance to the source (v1.reading) for which Eq. 6 is real: "
        "d_s = r_r cos(alpha) + sqrt(e^2 - r_r^2 sin^2(alpha)) <= D.",
        lambda: _v1_estimate(),
        witness=_w(r="1/2", D="1/4", cd="1", sd="0", e="1/4", q="0", **_P6),
        note="Fails exactly when the source is closer than r_r cos(alpha) to the centre (inside the "
             "robot's disk): the estimate is then 2 r_r cos(alpha) - D > D. Witness: p = 6, "
             "r_r = 1/2, a source 1/4 from the centre straight in front of a sensor.",
        section="Sec. V-A, Lemma V.1",
        quote=("The estimate of the relative distance d_s between a virtual source and robot's center in Eq. (6) is "
               "always less than or equal to the distance from the actual closest source."),
        severity="nothing",
        severity_note=("The counterexample puts a real source inside the robot's own disk (closer than r_r cos(alpha) to its "
                       "centre), which disk robots, targets and a convex boundary never reach; for every source at least "
                       "that far the lemma holds (v1.estimate.outside)."),
    ),
    Obligation(
        "v1.estimate.outside", "Lemma V.1, Eq. 6 (corrected)",
        "the Eq. 6 estimate never exceeds the distance to a nearest source at least r_r cos(alpha) away",
        "corrected", "proved",
        "As v1.estimate, for every nearest source at D >= r_r cos(alpha); in particular for every "
        "source outside the robot's disk, which model.geometry (every r_s^safe >= r_r) and safety "
        "guarantee.",
        lambda: _v1_estimate(corrected=True),
        lambda: _v1_estimate(corrected=True, nudge=True), "D >= r_r cos(alpha) - eps",
    ),
    Obligation(
        "v1.estimate.defined", "Lemma V.1, Eq. 6 (its root)",
        "Eq. 6 is real whenever the nearest source is outside the robot",
        "implicit", "refuted",
        "For every r_r, alpha, D >= r_r and reading distance e as in v1.estimate: e >= r_r sin(alpha), "
        "so that Eq. 6's root is real.",
        lambda: _v1_estimate(defined_only=True),
        witness=_w(r="1/2", D="2", cd="1", sd="0", e="1/10", **_P6),
        note="Several sources summed at one sensor can make e arbitrarily small, and a reading above "
             "sup B_s has no inverse at all; Eq. 6 then has no value and Algorithm 1 does not say what "
             "to use (0 is the safe reading).",
        section="Sec. II-A, Assumption 3",
        quote=("The inverse of the signal function B_s exists and is known to the robots, i.e. given a signal "
               "strength reading of source s for the k^th sensor, a robot can compute the distance d^k_s = "
               "B_s^-1(z^k_s)."),
        severity="nothing",
        severity_note=("Algorithm 1 evaluates Eq. 6 only for the target estimate d_g, and with one target in range "
                       "(Assumption 1) and noiseless sensors that reading distance is the true one, at least r_g^safe - r_r "
                       ">= r_r sin(alpha) for any target at least as large as a robot, so the root is real."),
    ),
    Obligation(
        "eq6.closest", "Eqs. 5-6",
        "Eq. 6 is the smallest distance to a virtual source in the sensor's wedge",
        "stated", "refuted",
        "For every r_r > 0, alpha in (0, pi], reading distance e with Eq. 6 real, and every point S at "
        "distance e from the sensor A with angle SRA in [-alpha, alpha]: |RS| >= r_r cos(alpha) + "
        "sqrt(e^2 - r_r^2 sin^2(alpha)).",
        lambda: _eq6_closest(),
        witness=_w(r="1/2", e="3/10", q="sqrt(11)/20", x="1/5", y="0", n="1/5", **_P6),
        note="Eq. 5 drops the root r_r cos - sqrt(...), which is a real point of the circle when "
             "e < r_r (the circle around A then contains points between R and A).",
        section="Sec. IV-A",
        quote=("It can then be seen that the source will be closest to the robot's center when angle SRA = +-pi/p "
               "and farthest when angle SRA = 0."),
        severity="nothing",
        severity_note=("The closer points of the circle that Eq. 5 drops (its other root) lie inside the robot's own disk, "
                       "where no real source is, and the estimate still bounds every real source outside it "
                       "(v1.estimate.outside)."),
    ),
    Obligation(
        "eq6.closest.far", "Eqs. 5-6 (corrected)",
        "Eq. 6 is the smallest such distance whenever e > r_r",
        "corrected", "proved",
        "As eq6.closest, for every reading distance e > r_r (at e = r_r the circle passes through "
        "the centre R itself).",
        lambda: _eq6_closest(far=True),
        lambda: _eq6_closest(far=True, nudge=True), "e > r_r - eps",
    ),
    Obligation(
        "eq9.attraction", "Eq. 9 (with Eq. 8)",
        "every heading in Theta_g^att meets Eq. 8's necessary condition cos(gamma_g) >= 0",
        "stated", "proved",
        "For every pair of half-gaps a1, a2 in [0, pi] with a1 + a2 <= pi (symmetric: a1 = a2 = pi/p; "
        "asymmetric: half the gaps to sensors k-1 and k+1), every target direction psi in sensor k's "
        "wedge [phi^k - a1, phi^k + a2] and every heading theta in Theta_g^att = "
        "[phi^k + a2 + 3pi/2, phi^k - a1 + pi/2]: cos(theta - psi) >= 0. Angles are unit vectors; "
        "arcs are tested with cross products.",
        lambda: _eq9(),
        lambda: _eq9(nudge=True), "the target may lie an angle t beyond the wedge (cos t = 1 - eps)",
    ),
    Obligation(
        "eq9.maximal", "Eq. 9",
        "Theta_g^att is the largest such range",
        "tightness", "proved",
        "For every a1, a2 with a1 + a2 < pi and every heading theta outside Theta_g^att, one edge of "
        "the wedge has cos(theta - psi) < 0: no heading could be added.",
        lambda: _eq9(maximal=True),
        lambda: _eq9(maximal=True, nudge=True), "one wedge edge turned inwards by an angle t",
    ),
    Obligation(
        "eq8.step", "Eq. 8, DistAttractTarget",
        "d <= 2 d_g cos(theta - phi^k) keeps Eq. 8",
        "implicit", "refuted",
        "Algorithm 1 bounds the attraction step by 2 d_g cos(gamma_g), but gamma_g is unknown within "
        "the wedge. Claim: with gamma_g measured from the strongest sensor's direction, for every "
        "heading in Theta_g^att, every target direction in the wedge and every estimate "
        "0 <= d_g <= ||c_g - c_r||, Eq. 8 holds.",
        lambda: _eq8_step(worst_case=False),
        witness=_w(c1="sqrt(3)/2", s1="1/2", c2="sqrt(3)/2", s2="1/2", ux="1/2", uy="sqrt(3)/2",
                   wx="sqrt(3)/2", wy="-1/2", D="1", dg="1", d="1"),
        note="p = 6: heading 60 degrees off the sensor, target at -30 degrees: cos(gamma_g) = 0 but the "
             "step may be d_g.",
        section="Sec. IV-B",
        quote=("Let d_g be the estimate of ||c_g - c_{r,T}|| obtained using z^k_g, then from Eq. (8), d <= 2d_g cos "
               "gamma_g."),
        severity="missed encapsulation",
        severity_note=("With gamma_g measured from the strongest sensor an attraction step can take the robot farther from "
                       "the target, so the Lyapunov decrease on which Lemma V.5's argument that attracted robots reach the "
                       "annulus rests is lost."),
    ),
    Obligation(
        "eq8.step.worst", "Eq. 8, DistAttractTarget (corrected)",
        "d <= 2 d_g min over the wedge's edges of cos(gamma) keeps Eq. 8",
        "corrected", "proved",
        "As eq8.step with d <= 2 d_g cos(theta - psi) for both edges psi = phi^k - a1 and "
        "phi^k + a2 of the wedge. Block edge: in the heading's frame, every direction of the wedge has "
        "cos(gamma_g) at least the smaller edge cosine; block step: that bound keeps Eq. 8.",
        lambda: _eq8_step(worst_case=True),
        lambda: _eq8_step(worst_case=True, nudge=True), "d <= (2 + eps) d_g cos(...)",
    ),
    Obligation(
        "eq12.avoidance", "Eq. 12 (with Eq. 11)",
        "every heading in Theta_s^avo satisfies Eq. 11 for every obstacle in the wedge",
        "stated", "proved",
        "For every a1, a2 as in eq9.attraction, every obstacle direction psi in the wedge, every "
        "distance D >= 0, every step d >= 0 and every heading theta in Theta_s^avo = "
        "[phi^k + a2 + pi/2, phi^k - a1 + 3pi/2]: d^2 - 2 d D cos(theta - psi) >= 0 (the robot does not "
        "get closer to the obstacle, or to the line of a straight edge whose normal is psi). Block cos: "
        "cos(theta - psi) <= 0; block eq11: then Eq. 11 holds for every d, D >= 0 (the paper's own "
        "two steps).",
        lambda: _eq12(),
        lambda: _eq12(nudge=True), "the obstacle may lie an angle t beyond the wedge",
    ),
    Obligation(
        "eq12.maximal", "Eq. 12",
        "Theta_s^avo is the largest such range",
        "tightness", "proved",
        "For every a1 + a2 < pi and every heading outside Theta_s^avo, one edge of the wedge has "
        "cos(theta - psi) > 0.",
        lambda: _eq12(maximal=True),
        lambda: _eq12(maximal=True, nudge=True), "one wedge edge turned inwards by an angle t",
    ),
    Obligation(
        "eq12.corner", "Eq. 12 at a polygon corner (Lemma V.2 for s = e)",
        "moving away from the strongest boundary sensor keeps a robot off both edges of a corner",
        "implicit", "refuted",
        "For every alpha < pi/2, every convex corner with exterior angle e in (0, pi) (edge normals "
        "n1, n2), every strongest-sensor direction between n1 and n2 and every heading in that "
        "sensor's Theta_e^avo: the heading approaches neither edge (u.n1 <= 0 and u.n2 <= 0).",
        lambda: _eq12_corner(),
        witness=_w(ce="0", se="1", fx="0", fy="1", ux="1/2", uy="-sqrt(3)/2", **_P6),
        note="A rectangle's corner, p = 6, the strongest sensor pointing at one edge: the heading "
             "300 degrees lies in Theta_e^avo and approaches the other edge.",
        section="Sec. IV-C",
        quote=("Let c_o^static be the location of a static obstacle (target or boundary). To avoid collision, the "
               "robot's motion at time step T should be such that it does not move towards the obstacle, that is "
               "||c_o^static - c_{r,T+1}|| >= ||c_o^static - c_{r,T}||."),
        severity="collision",
        severity_note=("At a corner of a rectangular arena a heading of Theta_e^avo approaches the other edge, so a robot "
                       "can come closer than r_e^safe to the boundary."),
    ),
    Obligation(
        "eq12.corner.obtuse", "Eq. 12 at a polygon corner (corrected)",
        "it does when the corner's exterior angle is at most alpha",
        "corrected", "proved",
        "As eq12.corner for every corner whose exterior angle e <= alpha (interior angle >= 180 - "
        "alpha degrees). A convex polygon's exterior angles sum to 360 degrees, so this needs at least "
        "2p sides for p equally spaced sensors; no rectangle qualifies.",
        lambda: _eq12_corner(obtuse=True),
        lambda: _eq12_corner(obtuse=True, nudge=True), "cos e >= cos alpha - eps",
    ),
    Obligation(
        "eq10.point", "Eq. 10, Lemma V.2 (1)",
        "the threshold fires before a robot can get within r_s^safe of a point source",
        "proof", "proved",
        "For every r_r > 0, r_s^safe >= r_r, d_max > 0, alpha in (0, pi], every distance D of a point "
        "source with r_s^safe <= D <= r_s^safe + d_max (one step could bring the robot within "
        "r_s^safe) and every offset |delta| <= alpha of the nearest sensor: that sensor's distance "
        "t satisfies t <= d_max + sqrt(r_s^2 + r_r^2 - 2 r_r r_s cos(alpha)), so with B_s strictly "
        "decreasing its reading (and the strongest one, other sources adding >= 0) is >= I_s^safe.",
        lambda: _eq10_point(),
        lambda: _eq10_point(tight=True, nudge=True)[:1], "the tight threshold distance minus eps",
    ),
    Obligation(
        "eq10.point.tight", "Eq. 10 (tightness)",
        "the least threshold distance that still fires: sqrt((r_s + d_max)^2 + r_r^2 - 2 (r_s + d_max) r_r cos(alpha))",
        "tightness", "proved",
        "Block bound: every configuration of eq10.point has t <= ts = sqrt((r_s^safe + d_max)^2 + "
        "r_r^2 - 2 (r_s^safe + d_max) r_r cos(alpha)). Block attained: D = r_s^safe + d_max, "
        "delta = alpha gives t = ts. So ts is the exact (attained) supremum; Eq. 10's distance exceeds "
        "it (the root is 1-Lipschitz in D).",
        lambda: _eq10_point(tight=True),
        lambda: _eq10_point(tight=True, nudge=True)[:1], "ts - eps",
    ),
    Obligation(
        "eq10.line", "Eq. 10 for the boundary, Lemma V.2 (1)",
        "the threshold fires before a robot can get within r_e^safe of a straight edge",
        "proof", "proved",
        "For every r_r > 0, r_e^safe >= r_r, d_max > 0, alpha, every perpendicular distance H of the "
        "centre from an edge's line with r_e^safe <= H <= r_e^safe + d_max, and every offset "
        "|delta| <= alpha of the sensor nearest the normal: that sensor's distance h = H - r_r cos "
        "(delta) to the line is <= d_max + sqrt(r_e^2 + r_r^2 - 2 r_r r_e cos(alpha)), so its reading "
        "L_e(h) >= I_e^safe (L_e decreasing, the edge long enough that the reading is the full "
        "L_e(h) of docs/interface.md section 1).",
        lambda: _eq10_line(),
        lambda: _eq10_line(tight=True, nudge=True)[:1], "the tight threshold minus eps",
    ),
    Obligation(
        "eq10.line.tight", "Eq. 10 for the boundary (tightness)",
        "the least threshold distance for an edge: r_e^safe + d_max - r_r cos(alpha)",
        "tightness", "proved",
        "Block bound: h <= r_e^safe + d_max - r_r cos(alpha); block attained: equality at "
        "H = r_e^safe + d_max, delta = alpha.",
        lambda: _eq10_line(tight=True),
        lambda: _eq10_line(tight=True, nudge=True)[:1], "minus eps",
    ),
    Obligation(
        "v2.influence_rsafe", "Lemma V.2 (proof): 'Condition (1) ensures ... at least r_s^safe'",
        "beta_s >= B_s^-1(I_s^safe) makes beta_s >= r_s^safe",
        "proof", "refuted",
        "For every r_r, r_s^safe >= r_r, d_max, alpha and beta_s >= d_max + sqrt(r_s^2 + r_r^2 - "
        "2 r_r r_s cos(alpha)): beta_s >= r_s^safe.",
        lambda: _v2_influence(),
        witness=_w(r="1/2", rs="13/10", dm="7/100", beta="1",
                   g="sqrt(194/100 - 13*sqrt(3)/20)", **_P6),
        note="Harmless: what the proof needs is that a source at r_s^safe is within beta_s of the "
             "nearest sensor, which eq10.point gives.",
        section="Sec. V-A, proof of Lemma V.2",
        quote=("Condition (1) ensures that the maximum influence distance of a source is at least r_s^safe."),
        severity="nothing",
        severity_note=("What the proof needs from condition (1), that a source r_s^safe + d_max away already triggers "
                       "avoidance, holds (eq10.point)."),
    ),
    Obligation(
        "eq13.triangle", "Eq. 13",
        "Eq. 13 keeps r_r^safe + d_max from every source at least d_r^l from sensor l",
        "stated", "proved",
        "For every r_r > 0, K = r_r^safe + d_max > 0, reading distance L = d_r^l >= 0, heading, step "
        "d >= 0 and source S with |S - A_l| >= L: if L - |c_{T+1} - A_l| >= K (Eq. 13) then "
        "|c_{T+1} - S| >= K. Block cosine-rule: Eq. 13's root is |c_{T+1} - A_l|; block triangle: "
        "in the frame of c_{T+1} with A_l on the x axis, every S at least L from A_l is at least K "
        "from c_{T+1}.",
        lambda: _eq13_triangle(),
        lambda: _eq13_triangle(nudge=True), "asks for K + eps",
    ),
    Obligation(
        "eq14.solution_set", "Eq. 14",
        "Eq. 14 is exactly the solution set of Eq. 13",
        "stated", "refuted",
        "For every r_r, K, L >= 0, C = cos(phi^l - theta) in [-1, 1] and d >= 0: Eq. 13 holds iff "
        "Delta = (L - K)^2 - r_r^2 sin^2 >= 0 and d <= r_r C + sqrt(Delta).",
        lambda: _eq14("solution_set"),
        witness=_w(r="1/2", K="11/10", L="7/5", C="1", d="0", m="1/2", q="3/10"),
        note="Squaring Eq. 13 loses two things: the sign of L - K (for L < K Eq. 13 has no solution "
             "yet Eq. 14 may admit steps) and the lower root r_r C - sqrt(Delta), which is positive "
             "when L - K < r_r (then d = 0 violates Eq. 13). Witness: r_r = 1/2, r_r^safe = 1, "
             "d_max = 1/10, d_r^l = 7/5, heading at sensor l, d = 0.",
        section="Sec. IV-C, Eqs. 13-14",
        quote=("To ensure safety, ||c_{r,T+1} - S|| >= r_r^safe + d_max. Using the geometry of triangle c_{r,T} A "
               "c_{r,T+1}, we have"),
        severity="collision",
        severity_note=("Eq. 14 admits steps that violate Eq. 13 (every step up to its upper root when d_r^l < r_r^safe + "
                       "d_max), so the margin Lemma V.2 relies on is lost and a step can end within r_r^safe of a neighbour "
                       "(eq14.sign)."),
    ),
    Obligation(
        "eq14.sign", "Eq. 14 (the sign of d_r^l - r_r^safe - d_max), Lemma V.2 for s = r",
        "Eq. 14 as printed never admits a step that brings a neighbour closer than r_r^safe",
        "stated", "refuted",
        "For every r_r, r_r^safe, d_max, alpha = pi/p (p >= 3) and beta_r within V.3 (2), every heading midway "
        "between the two sensors k, l that flank it, every neighbour S at least r_r^safe from the centre that "
        "sensor l reads as the only robot (d_r^l = |S - A_l| < beta_r) with d_r^l < d_r^k, and every step "
        "0 <= d <= d_max along the heading that Eq. 14 as printed admits (its root real and d <= r_r "
        "cos(phi^l - theta) + sqrt((d_r^l - r_r^safe - d_max)^2 - r_r^2 sin^2(phi^l - theta))): the robot ends "
        "at least r_r^safe from S. The file decides the special case of the reference robot (r_r = 1/2, "
        "r_r^safe = 13/10, d_max = 7/100) with alpha <= pi/3; a counterexample to it is one to the claim.",
        lambda: _eq14_sign(),
        witness=_w(x="13/10", y="1/1000", d="7/100", beta="138/100",
                   g="sqrt(194/100 - 13*sqrt(2 + sqrt(2))/20)",
                   L="sqrt((13/10 - sqrt(2 + sqrt(2))/4)**2 + (1/1000 - sqrt(2 - sqrt(2))/4)**2)", **_P8),
        note="Squaring Eq. 13 drops the sign of d_r^l - r_r^safe - d_max: when it is negative Eq. 13 has no "
             "solution, yet Eq. 14 admits every step up to its upper root. Witness: the reference robot (p = 8, "
             "beta_r = 1.38) heading midway between the sensors at -22.5 and +22.5 degrees, a neighbour at "
             "(1.3, 0.001) in its frame, r_r^safe away: sensor l reads d_r^l = 0.8594 (sensor k 0.8598), so "
             "d_r^l - r_r^safe - d_max = -0.5106, and Eq. 14 allows d up to 0.4619 + 0.4734 = 0.935; the step "
             "of d_max = 0.07 towards the neighbour, which has not moved, leaves 1.2300 < r_r^safe = 1.3 to it.",
        section="Sec. IV-C",
        quote=("Then the distance that the robot can move is chosen such that it maintains a safe distance of "
               "r_r^safe from neighboring moving robots after moving d units in the direction of motion."),
        severity="collision",
        severity_note=("In the reference design one step that Eq. 14 admits takes a robot from r_r^safe = 1.3 to "
                       "1.230 from a neighbour that does not move."),
    ),
    Obligation(
        "eq14.exact", "Eq. 14 (corrected)",
        "the exact solution set of Eq. 13",
        "corrected", "proved",
        "For every r_r, K, L, C, d >= 0: Eq. 13 holds iff L >= K, Delta >= 0 and "
        "r_r C - sqrt(Delta) <= d <= r_r C + sqrt(Delta).",
        lambda: _eq14("exact"),
        lambda: _eq14("exact", nudge=True), "the lower root raised by eps",
    ),
    Obligation(
        "eq14.far", "Eq. 14 (its lower root)",
        "Eq. 14 is exact when d_r^l - r_r^safe - d_max >= r_r",
        "corrected", "proved",
        "As eq14.solution_set for every L - K >= r_r: then the lower root is <= 0 and Eq. 14's "
        "0 <= d is right.",
        lambda: _eq14("far"),
        lambda: _eq14("far", nudge=True), "L - K >= r_r - eps",
    ),
    Obligation(
        "eq14.step", "Eq. 14, DistAvoDynObs",
        "the step min(d_max, Eq. 14's upper end) satisfies Eq. 13",
        "implicit", "refuted",
        "For every r_r, r_r^safe >= 2 r_r, d_max, L, C with Delta >= 0: d = min(d_max, r_r C + "
        "sqrt(Delta)) satisfies Eq. 13.",
        lambda: _eq14("step"),
        witness=_w(r="1/2", K="11/10", L="7/5", C="1", d="1/10", m="2/5", q="3/10", rs="1", dm="1/10"),
        note="When d_max is below the lower root the capped step is not covered by Lemma V.2's "
             "argument (controller option lower_root = exact avoids it).",
        section="Sec. IV-C",
        quote=("In Algorithm 1, the function DistAvoDynObs computes the maximum possible value of d from Eq. (14)."),
        severity="collision",
        severity_note=("The capped step leaves less than r_r^safe + d_max to a neighbour d_r^l from sensor l, so a neighbour "
                       "that steps d_max towards the robot at the same time can end closer than r_r^safe."),
    ),
    Obligation(
        "eq13.flanking", "Eq. 13 (which sensor), Lemma V.2 for s = r",
        "the two sensors flanking the heading see every robot the step comes close to",
        "implicit", "refuted",
        "For every r_r, r_r^safe >= 2 r_r, d_max, alpha <= pi/3 and beta_r within V.3 (2) "
        "(2 d_max + sqrt(r_s^2 + r_r^2 - 2 r_r r_s cos(alpha)) < beta_r < r_r^safe + r_r cos(alpha)), "
        "every pair of adjacent sensors k, l flanking the heading, every neighbour S at least "
        "r_r^safe away and every step 0 < d <= d_max that approaches S and leaves less than "
        "r_r^safe + d_max to it: S is within beta_r of sensor k or l (so DistAvoDynObs sees it). The file "
        "decides the special case of the reference robot (r_r = 1/2, r_r^safe = 13/10, d_max = 7/100), "
        "a full step and a heading midway between k and l; a counterexample to it is one to the claim.",
        lambda: _eq13_flanking(),
        witness=_w(beta="21/20", g="sqrt(194/100 - 13*sqrt(3)/20)", x="6/25", y="27/20", **_P6),
        note="Eq. 13 uses one sensor l; a neighbour seen only by other sensors is ignored. Corrected "
             "reading: apply Eq. 13 at every sensor with a non-zero reading; eq13.triangle then covers "
             "seen neighbours and zero.unseen the others.",
        section="Sec. IV-C",
        quote=("At time step T, given the direction of motion theta (shown by the dashed magenta line), let k and l "
               "be the indices of the sensors that are closest to theta i.e. phi^k < theta < phi^l such that d_r^l < "
               "d_r^k."),
        severity="collision",
        severity_note=("The neighbour neither flanking sensor reads is ignored, and the witness step leaves it about 1.361 < "
                       "r_r^safe + d_max = 1.37 away, so if it steps d_max towards the robot they end closer than r_r^safe."),
    ),
    Obligation(
        "zero.unseen", "Algorithm 1 with zero readings; V.3 (2) lower bound",
        "a robot no sensor reads is at least r_r^safe + 2 d_max away",
        "implicit", "proved",
        "For every r_r, r_r^safe >= 2 r_r, d_max > 0, alpha, beta_r > B_r^-1(I_r^safe) + d_max = "
        "2 d_max + sqrt(r_s^2 + r_r^2 - 2 r_r r_s cos(alpha)) (V.3 (2) with Eq. 10) and every "
        "neighbour at distance D whose nearest sensor (offset |delta| <= alpha) reads zero (is at "
        "least beta_r away): D >= r_r^safe + 2 d_max. So a zero reading may be read as 'no robot': "
        "both robots can step d_max and keep r_r^safe.",
        lambda: _zero_unseen(),
        lambda: _zero_unseen(tight=True, nudge=True)[:1], "beta_r >= the tight bound - eps",
    ),
    Obligation(
        "zero.unseen.tight", "V.3 (2) lower bound (tightness)",
        "the least beta_r for which unseen robots are harmless",
        "tightness", "proved",
        "Block bound: beta_r >= gt = sqrt((r_s + 2 d_max)^2 + r_r^2 - 2 (r_s + 2 d_max) r_r cos(alpha)) "
        "suffices; block attained: at D = r_s + 2 d_max, delta = alpha the nearest sensor is exactly "
        "gt away.",
        lambda: _zero_unseen(tight=True),
        lambda: _zero_unseen(tight=True, nudge=True)[:1], "gt - eps",
    ),
    Obligation(
        "eq16.substitution", "Eqs. 15, 16, 17 with Eq. 10",
        "Eq. 15 with Eq. 10 substituted is Eq. 16, which is Eq. 17",
        "proof", "proved",
        "For every r_r, r_r^safe > 0, d_max > 0, alpha, with B_r^-1(I_r^safe) = d_max + sqrt(r_s^2 + "
        "r_r^2 - 2 r_r r_s cos(alpha)) (Eq. 10): Eq. 15 iff Eq. 16 iff Eq. 17.",
        lambda: _eq16(),
        lambda: _eq16(nudge=True), "Eq. 17 without its factor 1/2",
    ),
    Obligation(
        "eq17.nonempty", "Lemma V.3 (2)-(3), Eq. 17",
        "Eq. 17 holds exactly when V.3 (2)'s interval for beta_r is non-empty",
        "proof", "proved",
        "For every r_r, r_r^safe, d_max > 0, alpha: some beta_r has B_r^-1(I_r^safe) + d_max < "
        "beta_r < r_r^safe + r_r cos(alpha) iff Eq. 17 (the midpoint is the witness).",
        lambda: _eq17_nonempty(),
        lambda: _eq17_nonempty(nudge=True), "Eq. 17 relaxed by eps",
    ),
    Obligation(
        "eq17.p_le_2", "Lemma V.3 (4)",
        "p >= 3 is necessary: with alpha >= pi/2 no d_max > 0 meets Eq. 17",
        "proof", "proved",
        "For every r_r, r_r^safe > 0, d_max > 0 and alpha >= pi/2 (cos alpha <= 0: p <= 2 equally "
        "spaced, or any placement with a gap of at least 180 degrees): Eq. 17 fails.",
        lambda: _eq17_sign("p_le_2"),
        lambda: _eq17_sign("p_le_2", nudge=True), "cos alpha <= eps",
    ),
    Obligation(
        "eq17.positive", "Lemma V.3 (3)-(4), Eq. 17",
        "what positivity of the bound needs: 4 r_r^safe cos(alpha) > r_r sin^2(alpha)",
        "corrected", "proved",
        "For every r_r, r_r^safe > 0 and alpha: Eq. 17's bound is positive iff "
        "4 r_r^safe cos(alpha) > r_r sin^2(alpha).",
        lambda: _eq17_sign("positive"),
        lambda: _eq17_sign("positive", nudge=True), "asks for eps more",
    ),
    Obligation(
        "eq17.p3", "Lemma V.3 (3)-(4), Fig. 5",
        "with p >= 3 equally spaced sensors and r_r^safe >= 2 r_r: 0 < bound < r_r",
        "proof", "proved",
        "For every r_r > 0, r_r^safe >= 2 r_r and alpha <= pi/3: 0 < Eq. 17's bound < r_r.",
        lambda: _eq17_sign("p3"),
        lambda: _eq17_sign("p3", nudge=True), "alpha <= pi/2 (p >= 2)",
    ),
    Obligation(
        "eq17.asymmetric", "Lemma V.3 (4) for asymmetric placements",
        "p >= 3 sensors make the bound positive for any placement",
        "not_claimed", "refuted",
        "For every r_r > 0, r_r^safe >= 2 r_r and every largest gap 2 alpha in [120, 360) degrees "
        "(any placement of p >= 3 sensors): Eq. 17's bound is positive.",
        lambda: _eq17_sign("asymmetric"),
        witness=_w(c="0", s="1", r="1/2", rs="1", dm="1/10", g="sqrt(5)/2"),
        note="Sensors at 0, 90 and 180 degrees: the 180-degree gap makes the bound negative. For "
             "asymmetric placements the condition is on the largest gap (eq17.positive), not on p.",
        section="Sec. V-B, proof of Lemma V.3",
        quote=("Furthermore, we require p >= 3 otherwise d_max < 0 for any given r^safe_r > 0."),
        severity="nothing",
        severity_note=("The paper gives p >= 3 as necessary, not sufficient, and condition (3) with its asymmetric "
                       "replacement (half the largest gap) already fails for this placement (the bound is negative), so a "
                       "user who checks the lemma's conditions sees it."),
    ),
    Obligation(
        "eq17.tight", "Eq. 17 (tightness)",
        "the exact supremum of d_max: (sqrt(r_s^2 + r_r^2 + 2 r_s r_r cos(alpha)) - sqrt(r_s^2 + r_r^2 - 2 r_s r_r cos(alpha))) / 2",
        "tightness", "proved",
        "With the exact upper limit U of beta_r (v3.upper.tight) in place of r_r^safe + r_r cos(alpha) "
        "and Eq. 10 as written: some beta_r has B_r^-1(I_r^safe) + d_max < beta_r <= U iff "
        "2 d_max < U - sqrt(r_s^2 + r_r^2 - 2 r_s r_r cos(alpha)).",
        lambda: _eq17_tight(),
        lambda: _eq17_tight(nudge=True), "relaxed by eps",
    ),
    Obligation(
        "eq17.exact_both", "Eq. 17 with both limits of V.3 (2) exact",
        "with both limits of beta_r exact the step bound is d_max <= r_r cos(alpha)",
        "tightness", "proved",
        "For every r_r > 0, r_r^safe >= 2 r_r, d_max > 0 and alpha < pi/2: the exact lower limit "
        "sqrt((r_s + 2 d_max)^2 + r_r^2 - 2 (r_s + 2 d_max) r_r cos(alpha)) (zero.unseen.tight) is at "
        "most the exact upper limit sqrt(r_s^2 + r_r^2 + 2 r_s r_r cos(alpha)) (v3.upper.tight) iff "
        "d_max <= r_r cos(alpha): the supremum of d_max for which V.3 (2)'s geometric argument can "
        "still choose beta_r, independent of r_r^safe. Both limits are non-negative lengths, so the "
        "file compares their squares.",
        lambda: _eq17_both(),
        lambda: _eq17_both(nudge=True), "d_max <= r_r cos(alpha) + eps",
    ),
    Obligation(
        "eq17.family", "Eq. 17, Fig. 5, for p = 3..64",
        "for each p = 3..64: 0 < Eq. 17's bound < the exact bound < r_r",
        "proof", "proved",
        "For each p from 3 to 64 and every r_r > 0, r_r^safe >= 2 r_r: 0 < Eq. 17's bound < "
        "eq17.tight's bound < r_r at alpha = pi/p. Each block proves it for every cos(alpha) in a "
        "rational interval of width < 1e-9 that isolates cos(pi/p) among the roots of its minimal "
        "polynomial (sympy's minimal_polynomial and Sturm counting; the polynomial is quoted in the "
        "hypothesis): a stronger statement than for the one algebraic number, and one nlsat decides "
        "in milliseconds where the degree-32 polynomial of p = 64 would stall it.",
        lambda: _eq17_family(),
        lambda: _eq17_family(nudge=True, ps=(3, 8, 64)), "the exact bound is at most the paper's",
    ),
    Obligation(
        "v3.upper", "Lemma V.3 (2) upper bound",
        "two robots r_r^safe apart each keep a sensor outside the other's beta_r",
        "proof", "proved",
        "For every r_r, r_r^safe > 0, alpha, distance D >= r_r^safe and beta_r < r_r^safe + r_r "
        "cos(alpha): the sensor of robot 1 nearest the direction away from robot 2 (within alpha of "
        "it) is at least beta_r from robot 2's centre, so it reads nothing from robot 2.",
        lambda: _v3_upper(),
        lambda: _v3_upper(tight=True, nudge=True)[:1], "beta_r <= U + eps",
    ),
    Obligation(
        "v3.upper.tight", "Lemma V.3 (2) upper bound (tightness)",
        "the exact supremum of beta_r: sqrt(r_s^2 + r_r^2 + 2 r_s r_r cos(alpha))",
        "tightness", "proved",
        "Block bound: beta_r <= U = sqrt(r_s^2 + r_r^2 + 2 r_s r_r cos(alpha)) suffices. Block "
        "attained: two robots r_r^safe apart, the direction away from robot 2 in the middle of the "
        "largest gap: every sensor is within U, so for beta_r > U none is outside.",
        lambda: _v3_upper(tight=True),
        lambda: _v3_upper(tight=True, nudge=True)[:1], "U + eps",
    ),
    Obligation(
        "eq18.outer", "Eq. 18, Lemma V.5 (1)",
        "n_g <= n_0 robots fit on the outer circle pairwise beta_r + r_r apart",
        "proof", "proved",
        "For every r_g^encap = R > 0, ell = beta_r + r_r in (0, 2R] and n >= 2 (w = cos(2pi/n) in "
        "[-1, 1)) with n <= n_0, i.e. w <= 1 - ell^2/(2R^2) (acos is decreasing): n robots equally "
        "spaced on the circle of radius R are ell apart from their neighbours (cosine rule).",
        lambda: _eq18("outer"),
        lambda: _eq18("outer", nudge=True), "asks for eps more",
    ),
    Obligation(
        "eq18.anywhere", "Eq. 18, Lemma V.5 (proof)",
        "n_0 robots resting on any circle of the annulus fit",
        "not_claimed", "refuted",
        "For every r_g^safe < R, ell, n <= n_0 and every radius rho in (r_g^safe, R]: n robots equally "
        "spaced on the circle of radius rho are ell apart.",
        lambda: _eq18("anywhere"),
        witness=_w(R="2", ell="19/10", w="1/2", rho="8/5", rgs="3/2"),
        note="Robots stop wherever they are in the annulus (Asm. 2); nearer r_g^safe the chord is "
             "shorter and fewer fit. Witness: n = 6, R = 2, r_g^safe = 3/2, ell = 19/10, rho = 8/5.",
        section="Sec. V-C, proof of Lemma V.5",
        quote=("This, along with condition (2), ensures that there exists a configuration where the robots "
               "encapsulating a target are in the annular region without any chattering."),
        severity="nothing",
        severity_note=("The proof asks only that one such configuration exist, and the outer circle gives it (eq18.outer); "
                       "no guarantee rests on where in the annulus the robots stop."),
    ),
    Obligation(
        "eq18.inner", "Eq. 18 (corrected)",
        "n robots fit on every circle of the annulus when n <= n_0 evaluated at r_g^safe",
        "corrected", "proved",
        "As eq18.anywhere with n <= 2pi / acos(1 - ell^2 / (2 r_g^safe^2)) and every rho in "
        "[r_g^safe, R].",
        lambda: _eq18("inner"),
        lambda: _eq18("inner", nudge=True), "rho >= r_g^safe - eps",
    ),
    Obligation(
        "v5.annulus", "Lemma V.5 (2) and its proof",
        "with r_g^encap >= r_g^safe + 2 d_max a robot oscillating in the annulus stays in it",
        "proof", "refuted",
        "For every r_r, r_g^safe > r_r, d_max, alpha, r_g^encap >= r_g^safe + 2 d_max, every robot in "
        "the annulus whose target reading triggers avoidance (nearest sensor within Eq. 10's "
        "distance) and every step of at most d_max that does not approach the target: the robot is "
        "still within r_g^encap.",
        lambda: _v5_annulus(),
        witness=_w(r="1/2", rgs="2", dm="7/100", R="107/50", D="21/10", g="sqrt(17/4 - sqrt(2 + sqrt(2)))",
                   cd="1", sd="0", t="8/5", ux="1", uy="0", d="7/100", **_P8),
        note="The trigger fires up to r_r + I-distance from the target's centre, not at r_g^safe + "
             "d_max. Witness: examples/reference.toml: a robot 2.1 from t1 with a sensor pointing "
             "at it reads distance 1.6 <= 1.6199, avoids, and one step of 0.07 straight out takes "
             "it to 2.17 > r_g^encap = 2.14.",
        section="Sec. V-C, proof of Lemma V.5",
        quote=("Since in the annular region a robot oscillates between getting attracted to a target and maintaining "
               "a distance of r_g^safe from it, the upper bound on r^encap_g is such that Eq. (4) can be satisfied "
               "despite these oscillations."),
        severity="missed encapsulation",
        severity_note=("In the reference design a robot in the annulus that avoids the target steps out of it (2.17 > "
                       "r_g^encap = 2.14), so the count of robots in A_g can keep dropping below n_g and the target is not "
                       "encapsulated."),
    ),
    Obligation(
        "v5.annulus.exact", "Lemma V.5 (2) (corrected)",
        "the least r_g^encap that keeps oscillating robots in: r_r + 2 d_max + sqrt(r_gs^2 + r_r^2 - 2 r_r r_gs cos(alpha))",
        "tightness", "proved",
        "Block bound: with r_g^encap >= r_r + 2 d_max + sqrt(r_g^safe^2 + r_r^2 - 2 r_r r_g^safe "
        "cos(alpha)) the claim of v5.annulus holds. Block attained: a robot at r_r + d_max + sqrt(...) "
        "with a sensor pointing at the target triggers, and a step of d_max straight out reaches the "
        "bound exactly.",
        lambda: _v5_annulus(exact=True),
        lambda: _v5_annulus(exact=True, nudge=True)[:1], "the bound minus eps",
    ),
    Obligation(
        "cert.step", "worst-case robot certificate (docs/algorithm.md section 15)",
        "a step certified against r_r^safe + d_max keeps every pair at least r_r^safe apart, whoever moves",
        "corrected", "proved",
        "For every r_r^safe > 0, d_max > 0 and robots i, j at centres a, b with |a - b| >= r_r^safe at "
        "step t: if each robot either stays (d = 0) or moves at most d_max to a next centre at least "
        "r_r^safe + d_max from the other's centre at step t, then the centres at t + 1 are at least "
        "r_r^safe apart. Four blocks: both move (synchronous), only i, only j (asynchronous), neither.",
        lambda: _cert_step(),
        lambda: _cert_step(nudge=True), "certifies against r_r^safe instead of r_r^safe + d_max",
    ),
    Obligation(
        "cert.arc", "corrected controller (docs/theory.md T1)",
        "along a circle the distance to a point falls as the direction turns towards it",
        "corrected", "proved",
        "For every circle (radius R > 0) and point p: of two points of the circle, the one whose "
        "direction from the centre has the larger projection on p is at least as close to p. So on an "
        "arc of the boundary of the union of disks the nearest point to the next centre is the radial "
        "point when the arc contains it, else an end of the arc, an intersection of two circles: the "
        "candidates the certificate computes dist(c', F) from.",
        lambda: _cert_arc(),
        lambda: _cert_arc(nudge=True), "takes the direction farther in angle",
    ),
    Obligation(
        "cert.free_step", "corrected controller (docs/theory.md T2)",
        "a robot whose sensors hear no robot has a full step certified in every direction",
        "corrected", "proved",
        "For every r_r, r_r^safe, d_max > 0 and alpha < pi/2 (half the largest sensor gap) with "
        "beta_r > r_r and beta_r^2 > T^2 + r_r^2 - 2 r_r T cos(alpha), T = 2 d_max + sqrt(r_r^safe^2 + 4 d_max^2) "
        "(premise corrected.certificate.free_step): every point q within T of the centre is closer than "
        "beta_r to the sensor nearest its direction (block silent-sensors), and the reciprocal "
        "certificate's disk D(c + 2 s, sqrt(r_r^safe^2 + 4 |s|^2)) of a step |s| <= d_max lies within T of "
        "the centre (block reach). With every sensor silent, the known-free disks of radius beta_r then "
        "cover that disk, so every step of at most d_max, in every direction, is certified. T is at least "
        "r_r^safe + 2 d_max, so the premise also covers the worst-case rule's disk D(c', r_r^safe + d_max).",
        lambda: _cert_free(),
        lambda: _cert_free(nudge=True), "drops the premise, and takes the worst-case rule's reach r_r^safe + 2 d_max",
    ),
    Obligation(
        "eq13.infeasible", "Eq. 13, Lemma V.3 (2)",
        "under V.3 (2), no step meets Eq. 13 at a sensor that reads a robot",
        "corrected", "proved",
        "For every r_r, r_r^safe, d_max > 0, alpha and beta_r < r_r^safe + r_r cos(alpha) (Lemma V.3 (2)): "
        "if sensor l reads a robot (d_r^l < beta_r), then every step 0 <= d <= d_max violates Eq. 13: "
        "d_r^l - |c_{T+1} - A_l| < r_r^safe + d_max, because |c_{T+1} - A_l| >= r_r - d. The paper's robot "
        "safety (Lemma V.2 through Eq. 13) and its deadlock freedom (Lemma V.3, a non-zero step towards the "
        "weakest sensor) need the opposite near every neighbour; the paper's chain breaks here.",
        lambda: _eq13_infeasible(),
        lambda: _eq13_infeasible(nudge=True), "drops V.3 (2)'s upper bound",
    ),
    Obligation(
        "eq13.feasible", "Eq. 13, Lemma V.3 (2) and its proof",
        "under V.3 (2), a robot whose sensor l reads a neighbour has a step meeting Eq. 13 at l",
        "implicit", "refuted",
        "For every r_r, r_r^safe >= 2 r_r, d_max > 0, alpha < pi/2 and beta_r within V.3 (2) (2 d_max + "
        "sqrt(r_s^2 + r_r^2 - 2 r_r r_s cos(alpha)) < beta_r < r_r^safe + r_r cos(alpha)), and every reading "
        "r_r^safe - r_r <= d_r^l < beta_r of a neighbour at sensor l: some heading and step 0 <= d <= d_max "
        "meet Eq. 13, d_r^l - |c_{T+1} - A_l| >= r_r^safe + d_max. The file tests the heading at sensor l "
        "and d = min(d_max, r_r), which minimise |c_{T+1} - A_l| over every heading and step, so a "
        "counterexample there is one for every step (eq13.infeasible proves that none exists).",
        lambda: _eq13_feasible(),
        witness=_w(r="1/2", rs="13/10", dm="7/100", ca="sqrt(2 + sqrt(2))/2",
                   g="sqrt(194/100 - 13*sqrt(2 + sqrt(2))/20)", beta="138/100", L="1", C="1", d="7/100",
                   m="43/100"),
        note="Witness: the reference robot (r_r = 1/2, r_r^safe = 1.3, d_max = 0.07, p = 8, beta_r = 1.38) reads "
             "a neighbour at d_r^l = 1 on sensor l; its best step, d_max straight at sensor l, leaves "
             "|c_{T+1} - A_l| = 0.43 and d_r^l - 0.43 = 0.57 < r_r^safe + d_max = 1.37. Every reading below "
             "beta_r fails the same way, because beta_r < r_r^safe + r_r cos(alpha) <= r_r^safe + r_r.",
        section="Sec. V-B, proof of Lemma V.3",
        quote=("This, along with condition (1), ensures that there always exists at least one robot in the swarm "
               "which has u != 0 in an obstacle free direction."),
        severity="deadlock",
        severity_note=("A robot that applies Eq. 13, as Lemma V.2's safety argument requires, has no admissible step "
                       "(not even d = 0) while the sensor it applies Eq. 13 at reads a neighbour, so robots within beta_r of "
                       "one another stop for good; Eq. 14 as printed lets them move instead, and then they can collide "
                       "(eq14.sign)."),
    ),
    Obligation(
        "cert.reciprocal", "corrected controller (docs/theory.md T1)",
        "a reciprocal step keeps every pair at least r_r^safe apart, whoever moves, at any step length",
        "corrected", "proved",
        "For every r_r^safe > 0 and robots i, j at centres c_i, c_j with D = |c_i - c_j| >= r_r^safe at step t: "
        "if each robot either stays (s = 0) or steps by s with the other's centre x (a point of its F) at "
        "least sqrt(r_r^safe^2 + 4 |s|^2) from c + 2 s (the reciprocal certificate, equivalently "
        "s . (x - c) <= (|x - c|^2 - r_r^safe^2) / 4), then the centres at t + 1 are at least r_r^safe apart. "
        "No bound on the step is needed: each robot takes at most a quarter of the slack D^2 - r_r^safe^2, "
        "and (D^2 + r_r^safe^2) / (2 D) >= r_r^safe. Four blocks: both move (synchronous), only i, only j "
        "(asynchronous), neither.",
        lambda: _cert_reciprocal(),
        lambda: _cert_reciprocal(nudge=True), "lets each robot take half the slack (|x - c - s| >= sqrt(rs^2 + |s|^2))",
    ),
    Obligation(
        "cert.reciprocal.contact", "corrected controller (docs/theory.md T5)",
        "a neighbour's centre at exactly r_r^safe blocks exactly the reciprocal steps that approach it",
        "corrected", "proved",
        "For every r_r^safe > 0, a neighbour's centre x at distance exactly r_r^safe and a step s of length "
        "d > 0: the point x passes the reciprocal certificate (|x - 2 s|^2 >= r_r^safe^2 + 4 d^2) if and only "
        "if s . x <= 0. So a neighbour at contact leaves the whole closed half-plane of steps away from it, "
        "of every length, where the worst-case rule (cert.contact) leaves only d_max straight away. This is "
        "about the neighbour's own centre; the other points of F (positions the readings do not rule out) "
        "can block more.",
        lambda: _cert_reciprocal_contact(),
        lambda: _cert_reciprocal_contact(nudge=True), "the worst-case rule: r_r^safe + d from the next centre",
    ),
    Obligation(
        "dead.pair", "corrected controller (docs/theory.md T6; the two robots r_r^safe apart of Lemma V.3's proof)",
        "a robot whose sensors hear one neighbour has d_max certified towards its sensor most nearly opposite it",
        "corrected", "proved",
        "For every r_r > 0, r_r^safe > r_r, alpha < pi/6 (half the largest sensor gap; premise "
        "corrected.deadlock.sensors) and 0 < d <= d_max with 2 d_max <= r_r cos(2 alpha) (premise "
        "corrected.deadlock.step): let the robot's only heard neighbour be q, |q| = D >= r_r^safe, h the "
        "direction of the sensor nearest in angle to -q (within alpha), x a point of the reciprocal "
        "certificate's disk of the step d h outside D(0, r_r^safe), and e the direction of the sensor nearest "
        "x in angle (within alpha). Then e . (-q / D) >= cos(xi) cos(2 alpha) - |sin(xi)| sin(2 alpha), xi the "
        "bearing of x from h (blocks angle, bearing), and |q - r_r e| > |x - r_r e| (blocks farther, distances, "
        "cover). The sensor at r_r e reads q alone, so delta_e = min(beta_r, |q - r_r e|); with "
        "cert.free_step's blocks (x lies within T of the centre, so |x - r_r e| < beta_r), x lies in that "
        "sensor's known-free disk. So F meets no point of the certificate's disk: the step is certified.",
        lambda: _dead_pair(),
        lambda: _dead_pair(nudge=True), "alpha < pi/4 in place of pi/6 (five or six sensors)",
    ),
    Obligation(
        "target.free_step", "corrected controller (docs/theory.md T6)",
        "a robot whose sensors hear no target has every step of d_max target-certified",
        "corrected", "proved",
        "For every r_r, d_max > 0, r_r < min r_g^safe <= max r_g^safe and alpha < pi/2 with beta_g^2 > T^2 + "
        "r_r^2 - 2 r_r T cos(alpha), T = max r_g^safe + d_max (premise corrected.target.free_step, every "
        "target g): every point at a distance in [min r_g^safe, T] from the centre is closer than beta_g to "
        "the sensor nearest its direction (the certificate's own disk D(c, min r_g^safe) holds the nearer "
        "ones). Every point within max r_g^safe (the certificate's threshold) of a next centre c', |c' - c| <= "
        "d_max, lies within T of c; with every sensor silent, the known-free disks of radius min beta_g cover "
        "those of F_g, so the target certificate passes every step of at most d_max.",
        lambda: _target_free(),
        lambda: _target_free(nudge=True), "drops the premise",
    ),
    Obligation(
        "cert.contact", "worst-case robot certificate (docs/theory.md, why not the worst case)",
        "next to a neighbour at exactly r_r^safe the only certified step is d_max straight away from it",
        "corrected", "proved",
        "For every r_r^safe, d_max > 0, a neighbour at distance exactly r_r^safe and a step 0 < d <= d_max "
        "that the certificate passes (so the neighbour's true centre, a point of F, ends at least "
        "r_r^safe + d_max from the next centre): d = d_max and the heading points straight away from the "
        "neighbour. A robot with two such neighbours that are not opposite has no certified step; nine robots "
        "on a 3 x 3 grid of spacing r_r^safe never move, so the worst-case certificate (robot_avoidance = "
        "\"certificate\") can deadlock; the corrected preset's reciprocal certificate replaced it (cert.reciprocal.contact).",
        lambda: _cert_contact(),
        lambda: _cert_contact(nudge=True), "puts the neighbour d_max / 2 farther",
    ),
    Obligation(
        "wall.chord", "corrected controller (docs/theory.md T3)",
        "a circle point on the arena's side of the tangent line is at least sqrt(t^2 - h^2) from the tangent point",
        "corrected", "proved",
        "For every h > 0, t >= h and point y with |y - a| = t on a's side of the line tangent at x0 to the "
        "disk D(a, h) (a = the sensor, x0 its nearest boundary point): |y - x0|^2 >= t^2 - h^2. So the "
        "boundary arc through x0, which stays on that side (the arena is convex), leaves D(a, t) at two "
        "points each at least sqrt(t^2 - h^2) from x0: its length inside D(a, t) is at least 2 sqrt(t^2 - h^2), "
        "a straight wall's. With the reading written as the integral over t of that length against -dB_e(t) "
        "(a layer-cake identity), a sensor at distance h reads at least L_e(h).",
        lambda: _wall_chord(),
        lambda: _wall_chord(nudge=True), "puts y beyond the tangent line",
    ),
    Obligation(
        "wall.free_step", "corrected controller (docs/theory.md T3)",
        "a robot whose sensors read no boundary has every step of d_max boundary-certified",
        "corrected", "proved",
        "For every r_r, r_e^safe, d_max, beta_e > 0 and alpha < pi/2 with beta_e + r_r cos(alpha) > r_e^safe + "
        "d_max (premise corrected.boundary.free_step), every direction u and every step c' - c of at most d_max: "
        "the sensor nearest u in angle, whose known-inside disk has radius beta_e, reaches at least as far in "
        "direction u as the disk of radius r_e^safe about c'. So that disk lies in the convex hull of the "
        "sensors' disks, hence in the arena.",
        lambda: _wall_free(),
        lambda: _wall_free(nudge=True), "drops the premise",
    ),
)

BY_ID = {o.id: o for o in OBLIGATIONS}


# --------------------------------------------------------------------------------------
# Deciding


@dataclass(frozen=True)
class BlockResult:
    label: str
    status: str  # proved | refuted | unknown
    counterexample: dict[str, str] | None = None
    detail: str = ""


@dataclass(frozen=True)
class Result:
    """The decision of one obligation (docs/interface.md section 7)."""

    id: str
    paper: str
    status: str  # proved | refuted | unknown
    counterexample: dict[str, Any] | None
    seconds: float
    blocks: tuple[BlockResult, ...] = ()
    detail: str = ""
    category: str | None = None  # the obligation's category; None for a file the package does not know

    def as_json(self) -> dict[str, Any]:
        return {"id": self.id, "paper": self.paper, "category": self.category, "status": self.status,
                "counterexample": self.counterexample, "seconds": round(self.seconds, 3)}


def _complete(block: ScriptBlock, values: dict[str, Any]) -> dict[str, Any]:
    """Variables z3 left out of a model are unconstrained: give them 0."""
    import sympy as sp

    out = dict(values)
    for d in block.decls:
        out.setdefault(d, sp.Integer(0))
    for f in block.funs:
        out.setdefault(f, lambda *a: sp.Integer(0))
    return out


def recheck(block: ScriptBlock, model: Iterable[Any]) -> tuple[bool, dict[str, str], str]:
    """Evaluate a sat answer's model exactly against the block's own assertions."""
    try:
        values = _complete(block, model_values(model))
    except EvalError as exc:
        return False, {}, f"model not understood: {exc}"
    ok, why = holds_at(block, values)
    shown = {k: show_value(v) for k, v in values.items() if k in block.decls}
    return ok, shown, why


def decide_text(text: str, timeout: float = 60.0) -> tuple[str, dict[str, Any] | None, tuple[BlockResult, ...], str]:
    """Decide every block of an SMT-LIB script and combine: refuted if any block is refuted
    (with an exactly re-checked model), proved if every block is unsat, unknown otherwise."""
    blocks = split_script(text)
    answers, timed_out = run_z3(text, timeout)
    results = []
    for i, blk in enumerate(blocks):
        ans = answers[i] if i < len(answers) else Answer("timeout" if timed_out else "error")
        if ans.status == "unsat":
            results.append(BlockResult(blk.label, "proved"))
        elif ans.status == "sat":
            ok, shown, why = recheck(blk, ans.model)
            if ok:
                results.append(BlockResult(blk.label, "refuted", shown))
            else:
                results.append(BlockResult(blk.label, "unknown", shown, f"z3's model fails the exact re-check: {why}"))
        else:
            results.append(BlockResult(blk.label, "unknown", None, f"z3 answered {ans.status}"))
    refuted = [b for b in results if b.status == "refuted"]
    if refuted:
        first = refuted[0]
        cx: dict[str, Any] = dict(first.counterexample or {})
        if first.label:
            cx = {"block": first.label, **cx}
        return "refuted", cx, tuple(results), ""
    if results and all(b.status == "proved" for b in results):
        return "proved", None, tuple(results), ""
    detail = "; ".join(f"{b.label or 'block'}: {b.detail}" for b in results if b.status == "unknown")
    return "unknown", None, tuple(results), detail or "no answer"


def decide(ob: Obligation, text: str | None = None, timeout: float = 60.0) -> Result:
    """Decide one obligation from its SMT-LIB text (generated when not given)."""
    import time

    text = ob.smt2() if text is None else text
    t0 = time.monotonic()
    status, cx, blocks, detail = decide_text(text, timeout)
    category = ob.category if BY_ID.get(ob.id) is ob else None
    return Result(ob.id, ob.paper, status, cx, time.monotonic() - t0, blocks, detail, category)


def witness_values(ob: Obligation) -> tuple[str, dict[str, Any]]:
    """The witness's block label and its values, restricted to that block's variables."""
    if ob.witness is None:
        return "", {}
    values = ob.witness()
    label = str(values.pop("block", ""))
    blocks = split_script(ob.smt2())
    blk = next((b for b in blocks if b.label == label), blocks[0])
    names = set(blk.decls) | set(blk.funs)
    return label, {k: v for k, v in values.items() if k in names}


def check_witness(ob: Obligation) -> tuple[bool, str]:
    """Whether the obligation's exact counterexample satisfies its hypotheses and violates its
    claim (every assertion of the block named by the witness, or the first)."""
    if ob.witness is None:
        return False, "no witness"
    values = ob.witness()
    label = str(values.pop("block", ""))
    blocks = split_script(ob.smt2())
    blk = next((b for b in blocks if b.label == label), blocks[0])
    return holds_at(blk, values)


# --------------------------------------------------------------------------------------
# The committed artefacts: proofs/<id>.smt2, proofs/<id>.md, proofs/status.json


def markdown(ob: Obligation) -> str:
    blocks = ob.blocks()
    lines = [f"# {ob.id}: {ob.title}", "",
             f"- Paper: {ob.paper}",
             f"- Category: `{ob.category}`, {CATEGORIES[ob.category]}",
             f"- Expected status: **{ob.expected}**",
             f"- SMT-LIB: [`{ob.id}.smt2`]({ob.id}.smt2), {len(blocks)} check-sat block{'s' if len(blocks) != 1 else ''}"
             + (f" ({blocks[0].label} ... {blocks[-1].label})" if len(blocks) > 2 else
                (" (" + ", ".join(b.label for b in blocks) + ")" if len(blocks) == 2 else "")),
             "", "## Claim", "", ob.statement, ""]
    if ob.quote:
        lines += ["## The paper's words", "", f"{ob.section}:", "", f"> {ob.quote}", ""]
    if ob.severity:
        lines += ["## Severity", "", f"**{ob.severity}** ({SEVERITIES[ob.severity]}). {ob.severity_note}", ""]
    lines += ["## Hypotheses, as encoded", ""]
    seen: list[str] = []
    for b in blocks[:2] if len(blocks) <= 2 else blocks[:1]:
        if len(blocks) == 2:
            lines.append(f"Block `{b.label}`:")
            lines.append("")
            seen = []
        for _t, why in b.hyps:
            if why and why not in seen:
                seen.append(why)
                lines.append(f"- {why}")
        lines.append("")
    if len(blocks) > 2:
        lines += ["(The same hypotheses in every block, with that block's exact cos(pi/p).)", ""]
    lines += ["The file asserts the hypotheses and the negation of the claim: `unsat` proves the "
              "claim, `sat` refutes it and the model is a counterexample, which `encapverify prove` "
              "re-checks with exact arithmetic.", ""]
    if ob.wrong is not None:
        lines += ["## Deliberately wrong variant", "",
                  f"Nudged the wrong way ({ob.wrong_note}); the tests check that z3 refutes it.", ""]
    if ob.witness is not None:
        label, values = witness_values(ob)
        lines += ["## Counterexample (exact)", ""]
        if label:
            lines += [f"Block `{label}`.", ""]
        lines += ["| variable | value |", "|---|---|"]
        for k, v in values.items():
            lines.append(f"| `{k}` | {show_value(v) if not callable(v) or hasattr(v, 'is_Number') else 'see below'} |")
        lines.append("")
    if ob.note:
        lines += [ob.note, ""]
    return "\n".join(lines)


def status_json() -> str:
    import json

    return json.dumps({o.id: o.expected for o in OBLIGATIONS}, indent=2) + "\n"


def index_markdown() -> str:
    lines = ["# Proof obligations", "",
             "One file pair per claim: `<id>.md` states the claim, its paper reference and its "
             "quantifiers; `<id>.smt2` is self-contained SMT-LIB 2 that z3 decides on its own "
             "(`z3 <id>.smt2`). `status.json` records the expected status; `encapverify prove` "
             "re-decides every file and exits 1 when a status changes. Generated by "
             "`python -m encapverify.proofs --write`; the audit of these results is "
             "[`docs/audit.md`](../docs/audit.md).", "",
             "Categories: " + "; ".join(f"`{k}`, {v}" for k, v in CATEGORIES.items()) + ". A refuted "
             "obligation's file quotes the paper's words it tests and names its severity: "
             + "; ".join(f"`{k}`, {v}" for k, v in SEVERITIES.items()) + ".", "",
             "| id | paper | category | expected | severity | claim |", "|---|---|---|---|---|---|"]
    for o in OBLIGATIONS:
        lines.append(f"| [`{o.id}`]({o.id}.md) | {o.paper} | {o.category} | {o.expected} | {o.severity or '-'} | "
                     f"{o.title} |")
    return "\n".join(lines) + "\n"


def artefacts() -> dict[str, str]:
    """Every file of ``proofs/`` by name."""
    files = {"README.md": index_markdown(), "status.json": status_json()}
    for o in OBLIGATIONS:
        files[f"{o.id}.smt2"] = o.smt2()
        files[f"{o.id}.md"] = markdown(o)
    return files


def default_dir() -> Path:
    return Path(__file__).resolve().parent.parent / "proofs"


_SYMPY_FORM = re.compile(r" \((?:=|root of) [^|\n]*?\)(?= \||$)", re.MULTILINE)


def comparable(text: str) -> str:
    """``text`` without the closed forms that sympy prints beside an exact value's decimal (a sympy
    release may order their terms differently); the value's eight-digit decimal stays."""
    return _SYMPY_FORM.sub("", text)


def stale_files(directory: Path | None = None) -> list[str]:
    """The files of ``proofs/`` that are missing or mean something else than a fresh rendering."""
    directory = directory or default_dir()
    out = []
    for n, t in artefacts().items():
        f = directory / n
        if not f.exists() or comparable(f.read_text(encoding="utf-8")) != comparable(t):
            out.append(n)
    return out


def main(argv: list[str] | None = None) -> int:
    import argparse

    from encapverify.outputs import atomic_write_text

    ap = argparse.ArgumentParser(prog="python -m encapverify.proofs",
                                 description="write or check the proof obligations in proofs/")
    ap.add_argument("--write", action="store_true", help="(re)write every file of the directory")
    ap.add_argument("--check", action="store_true", help="exit 1 when a committed file is stale")
    ap.add_argument("--dir", type=Path, default=default_dir())
    args = ap.parse_args(argv)
    files = artefacts()
    stale = stale_files(args.dir)
    if args.write:
        args.dir.mkdir(parents=True, exist_ok=True)
        for n in stale:
            atomic_write_text(args.dir / n, files[n])
        sys.stdout.write(f"wrote {len(stale)} of {len(files)} files in {args.dir}\n")
        return 0
    if stale:
        sys.stdout.write("stale: " + ", ".join(stale) + "\n")
        return 1
    sys.stdout.write(f"{len(files)} files fresh in {args.dir}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
