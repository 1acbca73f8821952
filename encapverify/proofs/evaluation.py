"""Exact evaluation of a script's assertions at a model, with rationals and real algebraic
numbers (sympy), never with z3's arithmetic: every `sat` answer is re-checked this way."""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from fractions import Fraction
from typing import Any

from encapverify.proofs.smt import ScriptBlock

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
