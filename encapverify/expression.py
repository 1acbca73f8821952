"""Signal-law expressions: a whitelist grammar, its exact tree, sympy and numpy forms.

The user's formula for ``B_s(d)`` (docs/interface.md section 1, law ``expression``; Assumption 3)
is read by a hand-written tokenizer and recursive-descent parser; no user text ever reaches
``eval``, ``compile``, ``ast`` or a computer-algebra parser. Grammar, loosest first::

    expr   := term (("+" | "-") term)*
    term   := unary (("*" | "/") unary)*
    unary  := ("+" | "-") unary | power
    power  := atom (("^" | "**") unary)?          right-associative; -d^2 = -(d^2)
    atom   := NUMBER | "d" | "beta" | "strength" | FUNC "(" expr ")" | "(" expr ")"
    FUNC   := "exp" | "log" | "sqrt"

Numbers are decimal literals (``3``, ``0.5``, ``1e-3``) kept exact as ``Fraction``. Limits on
length, nesting, size, exponents and constant growth make hostile input fail fast with an
:class:`~encapverify.errors.ExpressionError` instead of exhausting time or memory.
"""

from __future__ import annotations

import difflib
import math
import re
from collections import OrderedDict
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Any

from encapverify.errors import ExpressionError
from encapverify.params import decimal_places

if TYPE_CHECKING:
    import numpy as np
    import sympy

VARIABLES = ("d", "beta", "strength")
FUNCTIONS = ("exp", "log", "sqrt")

MAX_LENGTH = 2000
"""Longest accepted expression text, in characters."""
MAX_NESTING = 64
"""Deepest nesting of parentheses, function calls, unary signs and exponents."""
MAX_HEIGHT = 200
"""Tallest accepted tree (a chain ``d + d + ... + d`` has one level per operator)."""
MAX_NODES = 1000
"""Largest accepted tree, in nodes."""
MAX_EXPONENT = 64
"""Largest absolute value of a constant exponent."""
MAX_DEGREE = 512
"""Largest degree (numerator plus denominator) the expression can expand to."""
MAX_LITERAL_EXPONENT = 300
"""Largest absolute decimal exponent in a number literal (``1e300``)."""
MAX_CONSTANT_BITS = 65536
"""Largest size, in bits of numerator plus denominator, of a folded exact constant."""


# --------------------------------------------------------------------------------------
# The tree


@dataclass(frozen=True)
class Num:
    """An exact number."""

    value: Fraction


@dataclass(frozen=True)
class Var:
    """One of the variables ``d``, ``beta``, ``strength``."""

    name: str


@dataclass(frozen=True)
class Unary:
    """A sign: ``op`` is ``+`` or ``-``."""

    op: str
    arg: Node


@dataclass(frozen=True)
class Binary:
    """An operation: ``op`` is one of ``+ - * / ^`` (``**`` is stored as ``^``)."""

    op: str
    left: Node
    right: Node


@dataclass(frozen=True)
class Call:
    """A function of one argument: ``func`` is ``exp``, ``log`` or ``sqrt``."""

    func: str
    arg: Node


Node = Num | Var | Unary | Binary | Call


# --------------------------------------------------------------------------------------
# Tokens

_NUMBER = re.compile(r"(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE]([+-]?[0-9]+))?")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_SPACE = " \t\r\n"

_HINTS = {
    "e": "write exp(1) for Euler's number",
    "ln": "did you mean 'log'? (log is the natural logarithm)",
    "x": "the distance variable is 'd'",
    "r": "the distance variable is 'd'",
    "dist": "the distance variable is 'd'",
    "distance": "the distance variable is 'd'",
    "pow": "write a^b or a**b for a power",
    "s": "did you mean 'strength'?",
    "b": "did you mean 'beta'?",
}


@dataclass(frozen=True)
class _Token:
    kind: str  # num, var, func, op, (, ), end
    text: str
    pos: int
    value: Fraction | None = None


def _describe(tok: _Token) -> str:
    if tok.kind == "end":
        return "the end of the expression"
    return f"'{tok.text}'"


def _unknown_name(name: str, pos: int, is_call: bool) -> ExpressionError:
    allowed = VARIABLES + FUNCTIONS
    hint = _HINTS.get(name)
    if hint is None:
        lowered = name.lower()
        if lowered in allowed:
            hint = f"did you mean '{lowered}'? (names are case-sensitive)"
        else:
            pool = FUNCTIONS if is_call else allowed
            close = difflib.get_close_matches(name, pool, n=1, cutoff=0.6)
            if close:
                hint = f"did you mean '{close[0]}'?"
    what = "function" if is_call else "name"
    text = f"unknown {what} '{name}'"
    if hint:
        text += f" ({hint})"
    if is_call:
        text += f"; allowed functions: {', '.join(FUNCTIONS)}"
    else:
        text += f"; allowed names: {', '.join(allowed)}"
    return ExpressionError(text, pos)


def _tokens(text: str) -> list[_Token]:
    out: list[_Token] = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c in _SPACE:
            i += 1
            continue
        if c.isascii() and (c.isdigit() or (c == "." and i + 1 < n and text[i + 1].isascii() and text[i + 1].isdigit())):
            m = _NUMBER.match(text, i)
            assert m is not None
            lit = m.group(0)
            if m.group(1) is not None and abs(int(m.group(1))) > MAX_LITERAL_EXPONENT:
                raise ExpressionError(f"number {lit} is out of range: the decimal exponent must be at most {MAX_LITERAL_EXPONENT} in absolute value", i)
            out.append(_Token("num", lit, i, Fraction(lit)))
            i = m.end()
            continue
        if c.isascii() and (c.isalpha() or c == "_"):
            m = _NAME.match(text, i)
            assert m is not None
            name = m.group(0)
            j = m.end()
            while j < n and text[j] in _SPACE:
                j += 1
            if name in VARIABLES:
                out.append(_Token("var", name, i))
            elif name in FUNCTIONS:
                out.append(_Token("func", name, i))
            else:
                raise _unknown_name(name, i, is_call=j < n and text[j] == "(")
            i = m.end()
            continue
        if c == "*" and text.startswith("**", i):
            out.append(_Token("op", "^", i))
            i += 2
            continue
        if c in "+-*/^":
            out.append(_Token("op", c, i))
            i += 1
            continue
        if c in "()":
            out.append(_Token(c, c, i))
            i += 1
            continue
        if c == ",":
            raise ExpressionError("unexpected character ','; functions take exactly one argument", i)
        if c == "β":
            raise ExpressionError("unexpected character 'β'; write 'beta'", i)
        shown = c if c.isprintable() else repr(c)
        raise ExpressionError(f"unexpected character '{shown}'", i)
    out.append(_Token("end", "", n))
    return out


# --------------------------------------------------------------------------------------
# Parser


class _NotRational:
    """Marks a constant that is not folded to an exact rational (irrational or undefined)."""


_NONRAT = _NotRational()


@dataclass(frozen=True)
class _Info:
    height: int
    num: int  # bound on the numerator degree the node can expand to
    den: int  # bound on the denominator degree
    value: Fraction | _NotRational | None  # folded constant; None when the node has a variable


def _bits(x: Fraction) -> int:
    return x.numerator.bit_length() + x.denominator.bit_length()


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.toks = _tokens(text)
        self.i = 0
        self.nesting = 0
        self.nodes = 0
        self.open_parens: list[int] = []

    # -- helpers ------------------------------------------------------------------------

    @property
    def tok(self) -> _Token:
        return self.toks[self.i]

    def advance(self) -> _Token:
        t = self.toks[self.i]
        self.i += 1
        return t

    def enter(self, pos: int) -> None:
        self.nesting += 1
        if self.nesting > MAX_NESTING:
            raise ExpressionError(f"expression nests deeper than {MAX_NESTING} levels (parentheses, function calls, signs and exponents)", pos)

    def leave(self) -> None:
        self.nesting -= 1

    def make(self, node: Node, info: _Info, pos: int) -> tuple[Node, _Info]:
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise ExpressionError(f"expression has more than {MAX_NODES} numbers, names and operations", pos)
        if info.height > MAX_HEIGHT:
            raise ExpressionError(f"expression is a chain of more than {MAX_HEIGHT} operations; split it or factor it", pos)
        if info.num + info.den > MAX_DEGREE:
            raise ExpressionError(f"expression is too large: its degree could reach {info.num + info.den}; at most {MAX_DEGREE} is supported", pos)
        if isinstance(info.value, Fraction) and _bits(info.value) > MAX_CONSTANT_BITS:
            raise ExpressionError(f"a constant in the expression grows beyond {MAX_CONSTANT_BITS} bits", pos)
        return node, info

    def unexpected(self, tok: _Token, after: str | None = None) -> ExpressionError:
        if tok.kind == "end":
            if self.open_parens:
                return ExpressionError("unbalanced parenthesis: '(' is never closed", self.open_parens[-1])
            return ExpressionError("unexpected end of expression" + (f" after {after}" if after else "") + "; a number, a name or '(' is missing", tok.pos)
        if tok.kind == ")":
            if not self.open_parens:
                return ExpressionError("unbalanced parenthesis: ')' without a matching '('", tok.pos)
            return ExpressionError("unexpected ')'; a number, a name or '(' is missing before it", tok.pos)
        return ExpressionError(f"unexpected {_describe(tok)}; expected a number, a name or '('", tok.pos)

    # -- grammar ------------------------------------------------------------------------

    def parse(self) -> Node:
        if self.tok.kind == "end":
            raise ExpressionError("empty expression; write a formula in d, e.g. strength*(beta - d)^3", 0)
        node, _ = self.expr()
        tok = self.tok
        if tok.kind != "end":
            if tok.kind == ")":
                raise ExpressionError("unbalanced parenthesis: ')' without a matching '('", tok.pos)
            prev = self.toks[self.i - 1]
            if tok.kind in ("num", "var", "func", "("):
                raise ExpressionError(f"unexpected {_describe(tok)} after {_describe(prev)}; write '*' for a product", tok.pos)
            raise ExpressionError(f"unexpected {_describe(tok)}", tok.pos)
        return node

    def expr(self) -> tuple[Node, _Info]:
        left, li = self.term()
        while self.tok.kind == "op" and self.tok.text in "+-":
            op = self.advance()
            right, ri = self.term()
            value = _fold(op.text, li.value, ri.value)
            info = _Info(max(li.height, ri.height) + 1, max(li.num + ri.den, ri.num + li.den), li.den + ri.den, value)
            left, li = self.make(Binary(op.text, left, right), info, op.pos)
        return left, li

    def term(self) -> tuple[Node, _Info]:
        left, li = self.unary()
        while self.tok.kind == "op" and self.tok.text in "*/":
            op = self.advance()
            right, ri = self.unary()
            value = _fold(op.text, li.value, ri.value)
            if op.text == "*":
                info = _Info(max(li.height, ri.height) + 1, li.num + ri.num, li.den + ri.den, value)
            else:
                info = _Info(max(li.height, ri.height) + 1, li.num + ri.den, li.den + ri.num, value)
            left, li = self.make(Binary(op.text, left, right), info, op.pos)
        return left, li

    def unary(self) -> tuple[Node, _Info]:
        tok = self.tok
        if tok.kind == "op" and tok.text in "+-":
            self.advance()
            self.enter(tok.pos)
            arg, ai = self.unary()
            self.leave()
            value = ai.value if tok.text == "+" or not isinstance(ai.value, Fraction) else -ai.value
            return self.make(Unary(tok.text, arg), _Info(ai.height + 1, ai.num, ai.den, value), tok.pos)
        return self.power()

    def power(self) -> tuple[Node, _Info]:
        base, bi = self.atom()
        if not (self.tok.kind == "op" and self.tok.text == "^"):
            return base, bi
        op = self.advance()
        self.enter(op.pos)
        if self.tok.kind == "end" or self.tok.kind == ")":
            raise self.unexpected(self.tok, after="'^'")
        exp_pos = self.tok.pos
        exponent, ei = self.unary()
        self.leave()
        height = max(bi.height, ei.height) + 1
        ev = ei.value
        if isinstance(ev, Fraction):
            if abs(ev) > MAX_EXPONENT:
                raise ExpressionError(f"exponent {_plain(ev)} is too large: a constant exponent must be at most {MAX_EXPONENT} in absolute value", exp_pos)
            k = math.ceil(abs(ev))
            num, den = (k * bi.num, k * bi.den) if ev >= 0 else (k * bi.den, k * bi.num)
            value: Fraction | _NotRational | None
            if bi.value is None:
                value = None
            elif isinstance(bi.value, Fraction) and ev.denominator == 1:
                n = ev.numerator
                if bi.value == 0 and n < 0:
                    value = _NONRAT
                else:
                    if _bits(bi.value) * abs(n) > MAX_CONSTANT_BITS:
                        raise ExpressionError(f"a constant in the expression grows beyond {MAX_CONSTANT_BITS} bits", op.pos)
                    value = bi.value**n
            else:
                value = _NONRAT
            info = _Info(height, num, den, value)
        else:
            opaque = bi.num + bi.den + ei.num + ei.den + 1
            const = _NONRAT if bi.value is not None and ev is not None else None
            info = _Info(height, opaque, 0, const)
        return self.make(Binary("^", base, exponent), info, op.pos)

    def atom(self) -> tuple[Node, _Info]:
        tok = self.tok
        if tok.kind == "num":
            self.advance()
            assert tok.value is not None
            return self.make(Num(tok.value), _Info(1, 0, 0, tok.value), tok.pos)
        if tok.kind == "var":
            self.advance()
            if self.tok.kind == "(":
                raise ExpressionError(f"'(' after '{tok.text}': '{tok.text}' is a variable, not a function; write {tok.text}*(...) for a product", self.tok.pos)
            return self.make(Var(tok.text), _Info(1, 1, 0, None), tok.pos)
        if tok.kind == "func":
            self.advance()
            if self.tok.kind != "(":
                raise ExpressionError(f"function '{tok.text}' needs its argument in parentheses, e.g. {tok.text}(-d)", self.tok.pos)
            arg, ai = self.group()
            value = _NONRAT if ai.value is not None else None
            return self.make(Call(tok.text, arg), _Info(ai.height + 1, ai.num + ai.den + 1, 0, value), tok.pos)
        if tok.kind == "(":
            return self.group()
        raise self.unexpected(tok, after=_describe(self.toks[self.i - 1]) if self.i > 0 else None)

    def group(self) -> tuple[Node, _Info]:
        open_tok = self.advance()
        self.enter(open_tok.pos)
        self.open_parens.append(open_tok.pos)
        if self.tok.kind == ")":
            raise ExpressionError("empty parentheses '()'; put an expression inside", self.tok.pos)
        node, info = self.expr()
        if self.tok.kind != ")":
            if self.tok.kind == "end":
                raise ExpressionError("unbalanced parenthesis: '(' is never closed", open_tok.pos)
            tok = self.tok
            if tok.kind in ("num", "var", "func", "("):
                raise ExpressionError(f"unexpected {_describe(tok)} after {_describe(self.toks[self.i - 1])}; write '*' for a product", tok.pos)
            raise ExpressionError(f"unexpected {_describe(tok)}; expected ')'", tok.pos)
        self.advance()
        self.open_parens.pop()
        self.leave()
        return node, info


def _fold(op: str, a: Fraction | _NotRational | None, b: Fraction | _NotRational | None) -> Fraction | _NotRational | None:
    if a is None or b is None:
        return None
    if not isinstance(a, Fraction) or not isinstance(b, Fraction):
        return _NONRAT
    if op == "+":
        return a + b
    if op == "-":
        return a - b
    if op == "*":
        return a * b
    if b == 0:
        return _NONRAT
    return a / b


def parse(text: str) -> Node:
    """Parse a signal-law formula in ``d``, ``beta``, ``strength``. Assumption 3, docs/interface.md section 1.

    Raises :class:`~encapverify.errors.ExpressionError` with a message and a 0-based
    character position for anything outside the grammar or its size limits.
    """
    if not isinstance(text, str):
        raise ExpressionError(f"an expression must be a string, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression has {len(text)} characters; at most {MAX_LENGTH} are allowed")
    return _Parser(text).parse()


# --------------------------------------------------------------------------------------
# Text

_P_ADD, _P_MUL, _P_UNARY, _P_POW, _P_ATOM = 1, 2, 3, 4, 5


def _plain(x: Fraction) -> str:
    """An exact number as decimal text when it terminates, else ``p/q``."""
    sign = "-" if x < 0 else ""
    return sign + _decimal_text(abs(x)) if _terminates(x) else f"{x.numerator}/{x.denominator}"


def _terminates(x: Fraction) -> bool:
    return decimal_places(x.denominator) is not None


def _decimal_text(x: Fraction) -> str:
    """Canonical literal for a terminating non-negative decimal: plain or ``Me±E``."""
    m = decimal_places(x.denominator)
    assert m is not None, "only terminating decimals have a literal"
    digits = x.numerator * 10**m // x.denominator  # exact: x = digits / 10^m
    if digits == 0:
        return "0"
    s = str(digits)
    if m == 0:
        plain = s
    elif len(s) > m:
        plain = s[:-m] + "." + s[-m:]
    else:
        plain = "0." + "0" * (m - len(s)) + s
    if len(plain) <= 24:
        return plain
    stripped = s.rstrip("0")
    exponent = len(s) - len(stripped) - m
    return f"{stripped}e{exponent}"


def _text(node: Node) -> tuple[str, int]:
    if isinstance(node, Num):
        v = node.value
        if v < 0:
            inner, prec = _text(Num(-v))
            return "-" + (inner if prec > _P_MUL else f"({inner})"), _P_UNARY
        if _terminates(v):
            return _decimal_text(v), _P_ATOM
        return f"{v.numerator}/{v.denominator}", _P_MUL
    if isinstance(node, Var):
        return node.name, _P_ATOM
    if isinstance(node, Call):
        return f"{node.func}({_text(node.arg)[0]})", _P_ATOM
    if isinstance(node, Unary):
        s, p = _text(node.arg)
        if p < _P_POW:
            s = f"({s})"
        return node.op + s, _P_UNARY
    if isinstance(node, Binary):
        ls, lp = _text(node.left)
        rs, rp = _text(node.right)
        if node.op == "^":
            if lp < _P_ATOM:
                ls = f"({ls})"
            if rp < _P_POW:
                rs = f"({rs})"
            return f"{ls}^{rs}", _P_POW
        prec = _P_ADD if node.op in "+-" else _P_MUL
        if lp < prec:
            ls = f"({ls})"
        if rp <= prec or rp == _P_UNARY:
            rs = f"({rs})"
        sep = f" {node.op} " if prec == _P_ADD else node.op
        return ls + sep + rs, prec
    raise TypeError(f"not an expression node: {node!r}")


def to_text(node: Node) -> str:
    """Canonical text of a tree; ``parse(to_text(t)) == t`` for every parsed tree."""
    return _text(node)[0]


def free_variables(node: Node) -> frozenset[str]:
    """The variable names a tree uses."""
    out: set[str] = set()
    stack: list[Node] = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, Var):
            out.add(n.name)
        elif isinstance(n, (Unary, Call)):
            stack.append(n.arg)
        elif isinstance(n, Binary):
            stack.append(n.left)
            stack.append(n.right)
    return frozenset(out)


def node_count(node: Node) -> int:
    """Number of nodes in a tree."""
    count = 0
    stack: list[Node] = [node]
    while stack:
        n = stack.pop()
        count += 1
        if isinstance(n, (Unary, Call)):
            stack.append(n.arg)
        elif isinstance(n, Binary):
            stack.append(n.left)
            stack.append(n.right)
    return count


def substitute_exact(node: Node, beta: Fraction | None = None, strength: Fraction | None = None) -> Node:
    """The tree with ``beta`` and ``strength`` replaced by exact numbers (``None``: kept)."""
    values = {k: v for k, v in (("beta", beta), ("strength", strength)) if v is not None}
    return _substitute(node, {k: Fraction(v) for k, v in values.items()})


def _substitute(node: Node, values: Mapping[str, Fraction]) -> Node:
    if isinstance(node, Var):
        return Num(values[node.name]) if node.name in values else node
    if isinstance(node, Unary):
        return Unary(node.op, _substitute(node.arg, values))
    if isinstance(node, Call):
        return Call(node.func, _substitute(node.arg, values))
    if isinstance(node, Binary):
        return Binary(node.op, _substitute(node.left, values), _substitute(node.right, values))
    return node


# --------------------------------------------------------------------------------------
# sympy


def to_sympy(node: Node, symbols: Mapping[str, Any], memo: dict[int, Any] | None = None) -> sympy.Expr:
    """The exact sympy expression of a tree; ``symbols`` maps each variable to a sympy value.

    Numbers become ``sympy.Rational``; ``^`` becomes ``Pow``; ``exp``, ``log`` (natural) and
    ``sqrt`` their sympy functions. Built from the tree, never from text. When ``memo`` is
    given it receives the sympy value of every subtree, keyed by ``id`` of the subtree.
    """
    import sympy

    missing = free_variables(node) - set(symbols)
    if missing:
        raise ExpressionError(f"no value given for {', '.join(sorted(missing))}")
    funcs = {"exp": sympy.exp, "log": sympy.log, "sqrt": sympy.sqrt}
    cache: dict[str, Any] = {k: sympy.sympify(v) if not isinstance(v, sympy.Basic) else v for k, v in symbols.items()}

    def build(n: Node) -> Any:
        if memo is None:
            return make(n)
        key = id(n)
        if key not in memo:
            memo[key] = make(n)
        return memo[key]

    def make(n: Node) -> Any:
        if isinstance(n, Num):
            return sympy.Rational(n.value.numerator, n.value.denominator)
        if isinstance(n, Var):
            return cache[n.name]
        if isinstance(n, Unary):
            a = build(n.arg)
            return -a if n.op == "-" else a
        if isinstance(n, Call):
            return funcs[n.func](build(n.arg))
        if isinstance(n, Binary):
            a, b = build(n.left), build(n.right)
            if n.op == "+":
                return a + b
            if n.op == "-":
                return a - b
            if n.op == "*":
                return a * b
            if n.op == "/":
                return a / b
            return sympy.Pow(a, b)
        raise TypeError(f"not an expression node: {n!r}")

    return build(node)


# --------------------------------------------------------------------------------------
# numpy

NumpyLaw = Callable[[Any, Any, Any], "np.ndarray"]
Step = Callable[[tuple[Any, ...]], Any]


def compile_numpy(node: Node) -> NumpyLaw:
    """Compile a tree once into ``f(d, beta, strength) -> ndarray`` (float64, broadcast).

    Floats only: for simulation and plots, never for a verdict. Division by zero, overflow
    and roots of negative numbers give ``inf``/``nan`` without warnings.
    """
    import numpy as np

    index = {"d": 0, "beta": 1, "strength": 2}
    unary_funcs = {"exp": np.exp, "log": np.log, "sqrt": np.sqrt}
    binary_funcs = {"+": np.add, "-": np.subtract, "*": np.multiply, "/": np.true_divide, "^": np.power}

    def const(value: Any) -> Step:
        return lambda args: value

    def build(n: Node) -> tuple[Step, Any]:
        """The step computing ``n`` and, for a constant subtree, its float value (else None)."""
        if isinstance(n, Num):
            big = abs(n.value) >= Fraction(10) ** 308
            v = np.float64(math.copysign(math.inf, n.value) if big else float(n.value))
            return const(v), v
        if isinstance(n, Var):
            k = index[n.name]
            return (lambda args: args[k]), None
        if isinstance(n, Unary):
            f, v = build(n.arg)
            if n.op == "+":
                return f, v
            if v is not None:
                return const(-v), -v
            return (lambda args: np.negative(f(args))), None
        if isinstance(n, Call):
            f, v = build(n.arg)
            g = unary_funcs[n.func]
            if v is not None:
                with np.errstate(all="ignore"):
                    w = g(v)
                return const(w), w
            return (lambda args: g(f(args))), None
        if isinstance(n, Binary):
            (fl, vl), (fr, vr) = build(n.left), build(n.right)
            op = binary_funcs[n.op]
            if vl is not None and vr is not None:
                with np.errstate(all="ignore"):
                    w = op(vl, vr)
                return const(w), w
            return (lambda args: op(fl(args), fr(args))), None
        raise TypeError(f"not an expression node: {n!r}")

    body, _ = build(node)

    def law(d: Any, beta: Any = 1.0, strength: Any = 1.0) -> np.ndarray:
        args = (np.asarray(d, dtype=np.float64), np.asarray(beta, dtype=np.float64), np.asarray(strength, dtype=np.float64))
        with np.errstate(all="ignore"):
            out = np.asarray(body(args), dtype=np.float64)
        shape = np.broadcast_shapes(*(a.shape for a in args))
        if out.shape != shape:
            out = np.broadcast_to(out, shape).copy()
        return out

    return law


_COMPILED: OrderedDict[int, tuple[Node, NumpyLaw]] = OrderedDict()
_COMPILED_MAX = 256


def compiled(node: Node) -> NumpyLaw:
    """:func:`compile_numpy`, cached per tree object."""
    key = id(node)
    hit = _COMPILED.get(key)
    if hit is not None and hit[0] is node:
        _COMPILED.move_to_end(key)
        return hit[1]
    fn = compile_numpy(node)
    _COMPILED[key] = (node, fn)  # the tree is kept alive, so its id cannot be reused
    if len(_COMPILED) > _COMPILED_MAX:
        _COMPILED.popitem(last=False)
    return fn


def evaluate(node: Node, env: Mapping[str, Any]) -> np.ndarray:
    """Numeric value of a tree with numpy; ``env`` maps ``d``, ``beta``, ``strength`` to floats or arrays."""
    missing = free_variables(node) - set(env)
    if missing:
        raise ExpressionError(f"no value given for {', '.join(sorted(missing))}")
    fn = compiled(node)
    return fn(env.get("d", 0.0), env.get("beta", 0.0), env.get("strength", 0.0))
