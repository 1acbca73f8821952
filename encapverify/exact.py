"""Exact real arithmetic for the checker: rigorous rational intervals, algebraic cosines, z3.

A quantity is decided in two stages. First, rigorous interval arithmetic over
:class:`fractions.Fraction` at increasing precision: every operation rounds outward, so an
interval that excludes zero proves the sign. A point interval arises only from exact
computation (rational inputs, perfect squares, the rational cosines of Niven's theorem), so a
zero point interval proves a tie. Second, what intervals cannot decide (a tie hidden behind an
irrational, or a difference below 2^-512) goes to a fresh z3 solver: ``cos(q pi)`` by its
minimal polynomial and an isolating interval, a square root as ``s >= 0, s*s = e``, a
reciprocal as ``r * e = 1``. Both z3 answers (the condition and its negation) are asked, and
they must disagree, since every variable is determined uniquely; otherwise the result is
unknown.

Every bound on the work is deterministic, so the same input and time limit give the same
verdict on every run: the precisions are fixed, and z3 is bounded by its resource count
(``rlimit``, :data:`Z3_RLIMIT_PER_SECOND` per second of the time limit) rather than by the
clock; the clock is only a backstop for a solver call that runs far slower than its count.
"""

from __future__ import annotations

import functools
import math
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Generic, TypeVar

from encapverify.verdict import Verdict

K = TypeVar("K")
V = TypeVar("V")


class IdentityMemo(Generic[K, V]):
    """Values computed once per object, keyed by identity (for unhashable or costly-to-hash
    keys). The key object is kept alive with its value, so its ``id`` cannot be reused."""

    def __init__(self, compute: Callable[[K], V], size: int):
        self._compute = compute
        self._size = size
        self._items: dict[int, tuple[K, V]] = {}

    def __call__(self, key: K) -> V:
        hit = self._items.get(id(key))
        if hit is not None and hit[0] is key:
            return hit[1]
        value = self._compute(key)
        if len(self._items) >= self._size:
            self._items.clear()
        self._items[id(key)] = (key, value)
        return value


PRECISIONS = (64, 160, 512)
"""Bits of precision tried by interval arithmetic before z3 is asked."""

Z3_RLIMIT_PER_SECOND = 5_000
"""z3's resource count (``rlimit``) allowed per second of the time limit. Low enough that the
count runs out before the clock even on a slow or loaded machine (nlsat counts between about
6,000 and 400,000 per second on a shared two-core machine), so the count, not the machine's
speed, decides when z3 gives up.
"""
MAX_COS_DENOMINATOR = 10_000
"""The largest denominator ``b`` of a ``cos(a/b pi)`` given to z3 (its minimal polynomial has
degree up to ``b``)."""
MAX_COS_DEGREE = 64
"""The largest degree of the minimal polynomial of a cosine given to z3."""


# --------------------------------------------------------------------------------------
# Outward rounding


def _down(x: Fraction, prec: int) -> Fraction:
    n, d = x.numerator, x.denominator
    if n == 0 or d.bit_length() <= prec:
        return x
    e = prec - (n.bit_length() - d.bit_length())
    if e >= 0:
        return Fraction((n << e) // d, 1 << e)
    return Fraction((n // (d << -e)) << -e)


def _up(x: Fraction, prec: int) -> Fraction:
    return -_down(-x, prec)


@dataclass(frozen=True, slots=True)
class Interval:
    """A closed interval ``[lo, hi]`` of rationals containing the true value."""

    lo: Fraction
    hi: Fraction
    prec: int = 64

    @staticmethod
    def point(x: Fraction | int, prec: int = 64) -> Interval:
        f = Fraction(x)
        return Interval(f, f, prec)

    @property
    def is_point(self) -> bool:
        return self.lo == self.hi

    def mid(self) -> float:
        return _to_float((self.lo + self.hi) / 2)

    def sign(self) -> int | None:
        """+1 / -1 / 0 when the sign is proved, ``None`` when the interval straddles 0."""
        if self.lo > 0:
            return 1
        if self.hi < 0:
            return -1
        if self.lo == 0 and self.hi == 0:
            return 0
        return None

    def _r(self, lo: Fraction, hi: Fraction) -> Interval:
        return Interval(_down(lo, self.prec), _up(hi, self.prec), self.prec)

    def __add__(self, o: Interval) -> Interval:
        return self._r(self.lo + o.lo, self.hi + o.hi)

    def __sub__(self, o: Interval) -> Interval:
        return self._r(self.lo - o.hi, self.hi - o.lo)

    def __neg__(self) -> Interval:
        return Interval(-self.hi, -self.lo, self.prec)

    def __mul__(self, o: Interval) -> Interval:
        if self.lo >= 0 and o.lo >= 0:
            return self._r(self.lo * o.lo, self.hi * o.hi)
        c = (self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi)
        return self._r(min(c), max(c))

    def reciprocal(self) -> Interval:
        if self.lo <= 0 <= self.hi:
            raise DomainError("division by an interval containing zero")
        return self._r(1 / self.hi, 1 / self.lo)

    def __truediv__(self, o: Interval) -> Interval:
        return self * o.reciprocal()

    def __pow__(self, k: int) -> Interval:
        if k < 0:
            return (self ** (-k)).reciprocal()
        if k == 0:
            return Interval.point(1, self.prec)
        if k % 2 == 1 or self.lo >= 0:
            return self._r(self.lo**k, self.hi**k)
        if self.hi <= 0:
            return self._r(self.hi**k, self.lo**k)
        return self._r(Fraction(0), max(self.lo**k, self.hi**k))

    def sqrt(self) -> Interval:
        if self.hi < 0:
            raise DomainError("square root of a negative quantity")
        lo = _sqrt_bound(max(self.lo, Fraction(0)), self.prec, up=False)
        hi = _sqrt_bound(self.hi, self.prec, up=True)
        return Interval(lo, hi, self.prec)


def _to_float(x: Fraction) -> float:
    """``float(x)``, or an infinity of its sign when ``x`` is beyond the float range."""
    try:
        return float(x)
    except OverflowError:
        return math.inf if x > 0 else -math.inf


class DomainError(ArithmeticError):
    """A formula left its domain (a negative square root, a zero divisor)."""


def _sqrt_bound(x: Fraction, prec: int, up: bool) -> Fraction:
    """A rational below (or, with ``up``, above) ``sqrt(x)`` within about ``2^-prec``
    relatively; the root itself when ``x`` is a rational square."""
    n, d = x.numerator, x.denominator
    r = math.isqrt(n * d)
    if r * r == n * d:
        return Fraction(r, d)
    k = max(0, prec - (r.bit_length() - d.bit_length()) + 2)
    return Fraction(math.isqrt((n * d) << (2 * k)) + up, d << k)



# --------------------------------------------------------------------------------------
# pi and cos(q pi)


@functools.lru_cache(maxsize=16)
def pi_interval(prec: int) -> Interval:
    """Rigorous enclosure of pi (Machin's formula in fixed point)."""
    g = prec + 32
    one = 1 << g

    def atan_inv(x: int) -> tuple[int, int]:
        total, k, x2 = 0, 0, x * x
        power = one // x
        while power:
            term = power // (2 * k + 1)
            total += -term if k % 2 else term
            power //= x2
            k += 1
        return total, k + 2  # value, error bound in units

    a, ea = atan_inv(5)
    b, eb = atan_inv(239)
    val = 16 * a - 4 * b
    err = 16 * ea + 4 * eb + 4
    return Interval(_down(Fraction(val - err, one), prec), _up(Fraction(val + err, one), prec), prec)


_EXACT_COS = {Fraction(0): Fraction(1), Fraction(1, 3): Fraction(1, 2), Fraction(1, 2): Fraction(0)}


def _cos_fixed(r: Fraction, prec: int) -> tuple[Fraction, Fraction]:
    """Enclosure of cos(r) for a rational 0 <= r <= 2 (Taylor series, fixed point)."""
    g = prec + 40
    R = (r.numerator << g) // r.denominator  # floor(r 2^g), error < 1 unit
    R2 = R * R
    total, term, k = 0, 1 << g, 0
    while term:
        total += -term if k % 2 else term
        term = term * R2 // ((2 * k + 1) * (2 * k + 2)) >> (2 * g)
        k += 1
    err = 4 * (k + 2) ** 2 + 2
    scale = 1 << g
    return _down(Fraction(total - err, scale), prec), _up(Fraction(total + err, scale), prec)


@functools.lru_cache(maxsize=4096)
def cos_pi(q: Fraction, prec: int = 64) -> Interval:
    """Rigorous enclosure of ``cos(q pi)`` for rational ``q``; exact where Niven allows."""
    q = q % 2
    if q > 1:
        q = 2 - q
    sign = 1
    if q > Fraction(1, 2):
        q, sign = 1 - q, -1
    if q in _EXACT_COS:
        v = sign * _EXACT_COS[q]
        return Interval(v, v, prec)
    pi = pi_interval(prec + 8)
    x_lo, x_hi = q * pi.lo, q * pi.hi
    lo, _ = _cos_fixed(x_hi, prec)  # cos decreasing on [0, pi/2]
    _, hi = _cos_fixed(x_lo, prec)
    if sign < 0:
        lo, hi = -hi, -lo
    return Interval(max(lo, Fraction(-1)), min(hi, Fraction(1)), prec)


# --------------------------------------------------------------------------------------
# Exact values and formula trees


def cos_of(q: Fraction) -> CosPi:
    """The :class:`CosPi` of ``q``, one object per value (so its float enclosure is computed
    once per process)."""
    q = Fraction(q)
    return _cos_of(q.numerator, q.denominator)  # ints hash much faster than a Fraction


@dataclass(frozen=True)
class CosPi:
    """The algebraic number ``cos(q pi)`` for rational ``q``."""

    q: Fraction

    def interval(self, prec: int) -> Interval:
        return cos_pi(self.q, prec)

    @functools.cached_property
    def floats(self) -> tuple[float, float]:
        """A float enclosure, rounded outward."""
        iv = cos_pi(self.q, 64)
        return _fdown(float(iv.lo)), _fup(float(iv.hi))

    def __float__(self) -> float:
        return math.cos(math.pi * self.q)


@functools.lru_cache(maxsize=4096)
def _cos_of(numerator: int, denominator: int) -> CosPi:
    return CosPi(Fraction(numerator, denominator))

Value = Fraction | CosPi
Tree = tuple[Any, ...]


def to_interval(v: Value, prec: int) -> Interval:
    if isinstance(v, CosPi):
        return v.interval(prec)
    return Interval.point(v, prec)


def evaluate(tree: Tree, env: Mapping[str, Value], prec: int) -> Interval:
    """Evaluate a formula tree (see :mod:`encapverify._formulas`) over intervals."""
    op = tree[0]
    if op == "sym":
        return to_interval(env[tree[1]], prec)
    if op == "rat":
        return Interval.point(Fraction(tree[1], tree[2]), prec)
    if op == "add":
        acc = evaluate(tree[1], env, prec)
        for t in tree[2:]:
            acc = acc + evaluate(t, env, prec)
        return acc
    if op == "mul":
        acc = evaluate(tree[1], env, prec)
        for t in tree[2:]:
            acc = acc * evaluate(t, env, prec)
        return acc
    if op == "pow":
        return evaluate(tree[1], env, prec) ** int(tree[2])
    if op == "sqrt":
        return evaluate(tree[1], env, prec).sqrt()
    if op == "pi":
        return pi_interval(prec)
    raise ValueError(f"formula node {op!r} cannot be evaluated exactly")


def evaluate_rational(tree: Tree, env: Mapping[str, Value]) -> Fraction:
    """The exact value of a tree of ``+ * ^`` over rationals (no roots, cosines or pi)."""
    op = tree[0]
    if op == "sym":
        v = env[tree[1]]
        if not isinstance(v, Fraction):
            raise ValueError(f"{tree[1]} = {v} is not rational")
        return v
    if op == "rat":
        return Fraction(tree[1], tree[2])
    if op == "add":
        return sum((evaluate_rational(t, env) for t in tree[2:]), evaluate_rational(tree[1], env))
    if op == "mul":
        out = evaluate_rational(tree[1], env)
        for t in tree[2:]:
            out *= evaluate_rational(t, env)
        return out
    if op == "pow":
        base, k = evaluate_rational(tree[1], env), int(tree[2])
        if k < 0 and base == 0:
            raise DomainError("division by zero")
        return base**k
    raise ValueError(f"formula node {op!r} is not rational")


def evaluate_float(tree: Tree, env: Mapping[str, Value]) -> float:
    """Float value of a formula tree (margins and display only)."""
    return _compiled_float(tree)(env)


def _compile_float(tree: Tree) -> Callable[[Mapping[str, Value]], float]:
    """Straight-line Python for the float value of ``tree``: sums by ``fsum``, square roots and
    ``acos`` clamped to their domain (as a display value should be, never a decision)."""
    lines: list[str] = []
    counter = [0]

    def emit(t: Tree) -> str:
        k = counter[0] = counter[0] + 1
        v = f"v{k}"
        op = t[0]
        if op == "sym":
            lines.append(f"{v} = float(e[{t[1]!r}])")
        elif op == "rat":
            lines.append(f"{v} = {int(t[1])!r} / {int(t[2])!r}")
        elif op == "pi":
            lines.append(f"{v} = pi")
        elif op == "add":
            parts = [emit(u) for u in t[1:]]
            lines.append(f"{v} = fsum(({', '.join(parts)},))")
        elif op == "mul":
            parts = [emit(u) for u in t[1:]]
            lines.append(f"{v} = 1.0")
            lines.extend(f"{v} *= {p}" for p in parts)
        elif op == "pow":
            lines.append(f"{v} = float({emit(t[1])} ** {int(t[2])!r})")
        elif op == "sqrt":
            lines.append(f"{v} = sqrt(max({emit(t[1])}, 0.0))")
        elif op == "acos":
            lines.append(f"{v} = acos(min(1.0, max(-1.0, {emit(t[1])})))")
        else:
            raise ValueError(f"unknown formula node {op!r}")
        return v

    result = emit(tree)
    fn: Callable[[Mapping[str, Value]], float] = _define(
        [*lines, f"return {result}"], {"fsum": math.fsum, "sqrt": math.sqrt, "acos": math.acos, "pi": math.pi})
    return fn


def _define(lines: list[str], names: dict[str, Any]) -> Any:
    """The function ``(e) -> ...`` whose body is ``lines``, with ``names`` bound as locals.

    The lines are generated from a formula tree's structure by the compilers here: symbol
    names enter only as ``repr`` of strings and numbers as ``repr`` of ints or through
    ``names``; never user text."""
    body = "\n    ".join(lines)
    bound = ", ".join(f"{n}={n}" for n in names)
    scope = dict(names)
    exec(compile(f"def compiled(e, {bound}):\n    {body}\n", "<encapverify.exact: compiled formula>", "exec"), scope)  # noqa: S102
    return scope["compiled"]


_compiled_float: IdentityMemo[Tree, Callable[[Mapping[str, Value]], float]] = IdentityMemo(_compile_float, 4096)


# --------------------------------------------------------------------------------------
# Float intervals: the fast first pass


_INF = math.inf


def _fdown(x: float) -> float:
    return math.nextafter(x, -_INF)


def _fup(x: float) -> float:
    return math.nextafter(x, _INF)


def _float_enclosure(v: Value) -> tuple[float, float]:
    if isinstance(v, CosPi):
        return v.floats
    if v.denominator == 1 and abs(v.numerator) < 2**53:
        f = float(v.numerator)
        return f, f
    f = _to_float(v)  # correctly rounded, so the value lies within one ulp
    if math.isinf(f):  # beyond the float range: the enclosure reaches infinity
        big = math.copysign(_MAX_FLOAT, f)
        return (big, f) if f > 0 else (f, big)
    return _fdown(f), _fup(f)


_MAX_FLOAT = 1.7976931348623157e308


FloatEnv = Mapping[str, tuple[float, float]]
FastFn = Callable[[FloatEnv], tuple[float, float]]


_enclosure_of: IdentityMemo[Value, tuple[float, float]] = IdentityMemo(_float_enclosure, 65536)


def enclosure(v: Value) -> tuple[float, float]:
    """A float enclosure of one value (remembered per value object)."""
    return _enclosure_of(v)


def float_env(env: Mapping[str, Value]) -> dict[str, tuple[float, float]]:
    """Float enclosures of every value of ``env`` (remembered per value object)."""
    return {k: _enclosure_of(v) for k, v in env.items()}


def evaluate_fast(tree: Tree, env: Mapping[str, Value] | Env) -> tuple[float, float]:
    """Rigorous float enclosure of a formula tree.

    IEEE 754 rounds ``+ - * / sqrt`` correctly, so widening each result by one ulp on each
    side keeps the true value inside.
    """
    if isinstance(env, Env):
        return env.fast(tree)
    return compile_fast(tree)(float_env(env))


class Env:
    """The values of a formula's symbols, with their float enclosures and the float enclosure
    of each tree evaluated over them, each computed once.

    A checker evaluates the same few formulas over the same values several times (to decide,
    to round the bound it prints, to report derived values); an ``Env`` shares that work. The
    values must not change once given. Trees are remembered by identity (and kept alive with
    their result, so an identity cannot be reused)."""

    __slots__ = ("values", "_floats", "_fast")

    def __init__(self, values: Mapping[str, Value], floats: dict[str, tuple[float, float]] | None = None):
        self.values: Mapping[str, Value] = values
        self._floats = floats
        self._fast: dict[int, tuple[Tree, tuple[float, float] | None, tuple[type[Exception], tuple[Any, ...]] | None]] = {}

    def floats(self) -> dict[str, tuple[float, float]]:
        if self._floats is None:
            self._floats = float_env(self.values)
        return self._floats

    def with_values(self, **more: Value) -> Env:
        """These values and ``more``. Enclosures already computed are kept when ``more`` only
        adds symbols: a tree that was evaluated without them does not depend on them."""
        floats = None if self._floats is None else {**self._floats, **float_env(more)}
        out = Env({**self.values, **more}, floats)
        if not any(k in self.values for k in more):
            out._fast = dict(self._fast)
        return out

    def fast(self, tree: Tree) -> tuple[float, float]:
        """:func:`evaluate_fast` of ``tree`` over these values (raising as it does)."""
        hit = self._fast.get(id(tree))
        if hit is None or hit[0] is not tree:
            try:
                hit = (tree, compile_fast(tree)(self.floats()), None)
            except (DomainError, OverflowError, ZeroDivisionError, ValueError) as exc:
                # the type and message only: the exception itself (its traceback holds this
                # frame and so this Env) would make a reference cycle
                hit = (tree, None, (type(exc), exc.args))
            self._fast[id(tree)] = hit
        if hit[2] is not None:
            kind, args = hit[2]
            raise kind(*args)
        assert hit[1] is not None
        return hit[1]


def compile_fast(tree: Tree) -> FastFn:
    """The float-interval evaluator of a tree, compiled once per tree (see :func:`_compile`)."""
    return _compiled(tree)


def _compile(tree: Tree) -> FastFn:
    """Straight-line Python for the enclosure of ``tree``: one local pair per node.

    The source is generated from the tree's structure only: symbol names are looked up with
    ``repr`` of the name and constants are passed in as arguments, never spliced as text.
    Each operation rounds outward by one ulp, as :func:`_fdown` and :func:`_fup` do.
    """
    lines: list[str] = []
    consts: list[tuple[float, float]] = []
    counter = [0]

    def emit(t: Tree) -> tuple[str, str]:
        k = counter[0] = counter[0] + 1
        lo, hi = f"l{k}", f"h{k}"
        op = t[0]
        if op == "sym":
            lines.append(f"{lo}, {hi} = e[{t[1]!r}]")
        elif op == "rat" or op == "pi":
            consts.append(_const_enclosure(t))
            lines.append(f"{lo}, {hi} = k[{len(consts) - 1}]")
        elif op == "add":
            a, b = emit(t[1])
            lines.append(f"{lo}, {hi} = {a}, {b}")
            for u in t[2:]:
                c, d = emit(u)
                lines.append(f"{lo}, {hi} = nxt({lo} + {c}, -inf), nxt({hi} + {d}, inf)")
        elif op == "mul":
            first, rest = t[1], t[2:]
            if first[0] in ("rat", "pi") and rest:
                # a constant factor: its sign is known now, the other's is tested once
                x, y = _const_enclosure(first)
                consts.append((x, y))
                index = len(consts) - 1
                c, d = emit(rest[0])
                lines.append(f"x, y = k[{index}]")
                if x > 0 or y < 0:
                    lines.append(f"if {c} >= 0:")
                    lines.append(f"    {lo}, {hi} = nxt(x * {c}, -inf), nxt(y * {d}, inf)" if x > 0 else
                                 f"    {lo}, {hi} = nxt(x * {d}, -inf), nxt(y * {c}, inf)")
                    lines.append("else:")
                    lines.extend(_products("x", "y", c, d, lo, hi))
                else:
                    lines.append("if True:")
                    lines.extend(_products("x", "y", c, d, lo, hi))
                rest = rest[1:]
            else:
                a, b = emit(first)
                lines.append(f"{lo}, {hi} = {a}, {b}")
            for u in rest:
                c, d = emit(u)
                lines.append(f"if {lo} >= 0 and {c} >= 0:")
                lines.append(f"    {lo}, {hi} = nxt({lo} * {c}, -inf), nxt({hi} * {d}, inf)")
                lines.append("else:")
                lines.extend(_products(lo, hi, c, d))
        elif op == "pow":
            a, b = emit(t[1])
            n = int(t[2])
            if n == 0:
                lines.append(f"{lo}, {hi} = 1.0, 1.0")
            elif abs(n) == 2:
                lines.append(f"if {a} >= 0:")
                lines.append(f"    {lo}, {hi} = nxt({a} * {a}, -inf), nxt({b} * {b}, inf)")
                lines.append(f"elif {b} <= 0:")
                lines.append(f"    {lo}, {hi} = nxt({b} * {b}, -inf), nxt({a} * {a}, inf)")
                lines.append("else:")
                lines.append(f"    {lo}, {hi} = 0.0, nxt(max({a} * {a}, {b} * {b}), inf)")
            else:
                # repeated products, then the sign case of an even power
                lines.append(f"{lo}, {hi} = {a}, {b}")
                for _ in range(abs(n) - 1):
                    lines.append(f"if {lo} >= 0 and {a} >= 0:")
                    lines.append(f"    {lo}, {hi} = nxt({lo} * {a}, -inf), nxt({hi} * {b}, inf)")
                    lines.append("else:")
                    lines.extend(_products(lo, hi, a, b))
                if n % 2 == 0:
                    lines.append(f"if {lo} < 0:")  # an even power is never negative
                    lines.append(f"    {lo} = 0.0")
            if n < 0:
                lines.append(f"if {lo} <= 0 <= {hi}:")
                lines.append("    raise DomainError('division by an interval containing zero')")
                lines.append(f"{lo}, {hi} = nxt(1 / {hi}, -inf), nxt(1 / {lo}, inf)")
        elif op == "sqrt":
            a, b = emit(t[1])
            lines.append(f"if {b} < 0:")
            lines.append("    raise DomainError('square root of a negative quantity')")
            lines.append(f"{lo}, {hi} = (nxt(sqrt({a}), -inf) if {a} > 0 else 0.0), nxt(sqrt({b}), inf)")
        else:
            raise _Unsupported(op)
        return lo, hi

    try:
        lo, hi = emit(tree)
    except _Unsupported as exc:
        what = exc.args[0]

        def unsupported(e: FloatEnv) -> tuple[float, float]:
            raise ValueError(f"formula node {what!r} cannot be evaluated exactly")
        return unsupported
    # an overflow (or a NaN from one) anywhere leaves the result non-finite: the exact pass decides
    lines.append(f"if not -inf < {lo} <= {hi} < inf:")
    lines.append("    raise OverflowError('float enclosure overflowed')")
    fn: FastFn = _define([*lines, f"return {lo}, {hi}"], {"k": tuple(consts), "nxt": math.nextafter, "sqrt": math.sqrt,
                                                         "inf": math.inf, "DomainError": DomainError})
    return fn


def _const_enclosure(t: Tree) -> tuple[float, float]:
    """Float enclosure of a ``rat`` or ``pi`` node."""
    if t[0] == "pi":
        return _fdown(math.pi), _fup(math.pi)
    num, den = int(t[1]), int(t[2])
    if den == 1 and abs(num) < 2**53:
        return float(num), float(num)
    if abs(num) < 2**53 and den < 2**53:
        q = num / den  # one correctly rounded division
        return _fdown(q), _fup(q)
    return _float_enclosure(Fraction(num, den))


def _products(lo: str, hi: str, c: str, d: str, out_lo: str | None = None, out_hi: str | None = None) -> list[str]:
    """Source lines (indented one level) for ``[lo, hi] * [c, d]`` by the four end-point
    products; a NaN among them (``inf * 0``), which ``min`` and ``max`` would silently drop,
    raises instead."""
    out_lo, out_hi = out_lo or lo, out_hi or hi
    return [f"    p = ({lo} * {c}, {lo} * {d}, {hi} * {c}, {hi} * {d})",
            "    s = p[0] + p[1] + p[2] + p[3]",
            "    if s != s:",
            "        raise OverflowError('float enclosure overflowed')",
            f"    {out_lo}, {out_hi} = nxt(min(p), -inf), nxt(max(p), inf)"]


class _Unsupported(Exception):
    """A node the float pass does not evaluate (``acos``)."""


_compiled: IdentityMemo[Tree, FastFn] = IdentityMemo(_compile, 4096)


# --------------------------------------------------------------------------------------
# Deciding a comparison


@dataclass(frozen=True)
class Decision:
    """The exact outcome of ``lhs OP rhs``."""

    verdict: Verdict
    margin: float | None
    method: str


class Z3Budget:
    """The z3 resource count (``rlimit``) a run of decisions may still use: one file's checks
    share one, in the order they are decided, so the whole file is bounded by its time limit
    and every run spends it the same way."""

    def __init__(self, timeout: float):
        self.timeout = float(timeout)
        self.rlimit = max(1, int(Z3_RLIMIT_PER_SECOND * max(0.0, self.timeout)))


def decide(lhs: Tree, op: str, rhs: Tree, env: Mapping[str, Value] | Env, *, timeout: float = 10.0,
           budget: Z3Budget | None = None) -> Decision:
    """Decide ``lhs op rhs`` (op in ``< <= >= >``) exactly; margin is the signed slack.

    ``timeout`` sets z3's resource count (:class:`Z3Budget`) when ``budget`` is not given, and
    the clock backstop of each z3 call."""
    strict = op in ("<", ">")
    # positive slack means the condition has room: for < and <= it is rhs - lhs
    pos, neg = (rhs, lhs) if op in ("<", "<=") else (lhs, rhs)
    margin: float | None = None
    ev = env if isinstance(env, Env) else Env(env)
    env = ev.values
    try:
        plo, phi = ev.fast(pos)
        nlo, nhi = ev.fast(neg)
        dlo, dhi = _fdown(plo - nhi), _fup(phi - nlo)
        if math.isfinite(dlo) and math.isfinite(dhi):
            margin = (dlo + dhi) / 2
        if dlo > 0:
            return Decision(Verdict.HOLDS, margin, "interval arithmetic (floats, outward rounding)")
        if dhi < 0:
            return Decision(Verdict.VIOLATED, margin, "interval arithmetic (floats, outward rounding)")
    except (DomainError, OverflowError, ZeroDivisionError, ValueError):
        pass  # the exact pass below says what is wrong
    for prec in PRECISIONS:
        try:
            diff = evaluate(pos, env, prec) - evaluate(neg, env, prec)
        except DomainError as exc:
            return Decision(Verdict.VIOLATED, margin, f"outside the formula's domain: {exc}")
        s = diff.sign()
        if s is None:
            continue
        if margin is None or s == 0 or math.copysign(1, margin) != s:
            margin = 0.0 if s == 0 else diff.mid()
        if s == 0:
            return Decision(Verdict.VIOLATED if strict else Verdict.HOLDS, 0.0, "exact (a tie)")
        return Decision(Verdict.HOLDS if s > 0 else Verdict.VIOLATED, margin, f"interval arithmetic ({prec} bits)")
    return _decide_z3(pos, neg, strict, env, timeout, margin, budget or Z3Budget(timeout))


class _NoEncoding(ArithmeticError):
    """A value z3 is not given (a cosine of too high a degree)."""


def _decide_z3(pos: Tree, neg: Tree, strict: bool, env: Mapping[str, Value], timeout: float, margin: float | None,
               budget: Z3Budget) -> Decision:
    """Both polarities asked of z3: the first may use half of what is left of ``budget``, the
    second the rest of it. The clock (``timeout`` from the first call) is only a backstop."""
    start = time.monotonic()
    results = []
    for want in (True, False):
        allowance = budget.rlimit // 2 if want else budget.rlimit
        if allowance < 1:
            return Decision(Verdict.UNKNOWN, margin, f"z3's work bound for a time limit of {budget.timeout:g} s is used up")
        remaining = timeout - (time.monotonic() - start)
        if remaining <= 0:
            return Decision(Verdict.UNKNOWN, margin, f"z3 gave no answer within {timeout:g} s")
        try:
            answer, used = _z3_sat(pos, neg, strict, env, want, remaining, allowance)
        except _NoEncoding as exc:
            return Decision(Verdict.UNKNOWN, margin, f"not decided by z3: {exc}")
        budget.rlimit = max(0, budget.rlimit - used)
        results.append(answer)
    holds_sat, fails_sat = results
    # the float estimate of the slack keeps its value only where its sign agrees with z3's answer;
    # otherwise (a tie of irrational values, or a slack within float noise of one) it is 0
    if holds_sat == "sat" and fails_sat == "unsat":
        return Decision(Verdict.HOLDS, margin if margin is not None and margin >= 0 else 0.0, "z3 (nlsat, both polarities)")
    if holds_sat == "unsat" and fails_sat == "sat":
        return Decision(Verdict.VIOLATED, margin if margin is not None and margin <= 0 else 0.0, "z3 (nlsat, both polarities)")
    return Decision(Verdict.UNKNOWN, margin, f"z3 answered {holds_sat}/{fails_sat} within its work bound for a time limit of {budget.timeout:g} s")


def _z3_sat(pos: Tree, neg: Tree, strict: bool, env: Mapping[str, Value], want: bool, timeout: float,
            rlimit: int) -> tuple[str, int]:
    """Is ``pos - neg (>|>=) 0`` (``want``) or its negation satisfiable, within z3's resource
    count ``rlimit`` (and, as a backstop, ``timeout`` seconds)? The answer and the count used."""
    import z3

    ctx = z3.Context()
    solver = z3.SolverFor("QF_NRA", ctx=ctx)
    side: list[Any] = []
    counter = [0]
    cache: dict[Any, Any] = {}

    def fresh(prefix: str) -> Any:
        counter[0] += 1
        return z3.Real(f"{prefix}{counter[0]}", ctx)

    def val(v: Value) -> Any:
        if isinstance(v, CosPi):
            key = ("cos", v.q)
            if key not in cache:
                c = fresh("c")
                poly, lo, hi = _minpoly_isolated(v.q)
                expr = z3.RealVal(0, ctx)
                for i, a in enumerate(poly):
                    expr = expr + z3.RealVal(str(a), ctx) * (c**i if i else z3.RealVal(1, ctx))
                side.extend([expr == 0, c >= z3.RealVal(str(lo), ctx), c <= z3.RealVal(str(hi), ctx)])
                cache[key] = c
            return cache[key]
        return z3.RealVal(f"{v.numerator}/{v.denominator}", ctx)

    def term(t: Tree) -> Any:
        op = t[0]
        if op == "sym":
            return val(env[t[1]])
        if op == "rat":
            return z3.RealVal(f"{t[1]}/{t[2]}", ctx)
        if op == "add":
            out = term(t[1])
            for u in t[2:]:
                out = out + term(u)
            return out
        if op == "mul":
            out = term(t[1])
            for u in t[2:]:
                out = out * term(u)
            return out
        if op == "pow":
            base, k = term(t[1]), int(t[2])
            if k >= 0:
                out = z3.RealVal(1, ctx)
                for _ in range(k):
                    out = out * base
                return out
            r = fresh("r")
            side.append(r * base == 1)
            out = z3.RealVal(1, ctx)
            for _ in range(-k):
                out = out * r
            return out
        if op == "sqrt":
            s = fresh("s")
            side.extend([s >= 0, s * s == term(t[1])])
            return s
        raise ValueError(f"formula node {op!r} has no exact encoding")

    diff = term(pos) - term(neg)
    zero = z3.RealVal(0, ctx)
    cond = (diff > zero) if strict else (diff >= zero)
    solver.add(*side)
    solver.add(cond if want else z3.Not(cond))
    solver.set("rlimit", max(1, min(int(rlimit), 2**32 - 1)))  # an unsigned 32-bit parameter
    solver.set("timeout", max(1, min(int(timeout * 1000), 2**32 - 1)))
    answer: list[str] = []

    def work() -> None:
        answer.append(str(solver.check()))

    th = threading.Thread(target=work, daemon=True)
    th.start()
    th.join(timeout)
    if th.is_alive():
        ctx.interrupt()
        th.join(1.0)
        return "unknown", rlimit
    used = rlimit
    try:
        stats = solver.statistics()
        if "rlimit count" in stats.keys():
            used = int(stats.get_key_value("rlimit count"))
    except z3.Z3Exception:
        pass
    return (answer[0] if answer else "unknown"), used


# --------------------------------------------------------------------------------------
# Minimal polynomials of cos(q pi), from cyclotomic polynomials


def _cos_order(q: Fraction) -> tuple[int, int]:
    """``(k, n)`` with ``cos(q pi) = cos(2 pi k / n)``, ``gcd(k, n) = 1`` and ``0 <= k <= n / 2``."""
    k, n = q.numerator, 2 * q.denominator
    g = math.gcd(k, n)
    k, n = (k // g) % (n // g), n // g
    return min(k, n - k), n


def _totient(n: int) -> int:
    out, m, p = n, n, 2
    while p * p <= m:
        if m % p == 0:
            while m % p == 0:
                m //= p
            out -= out // p
        p += 1
    if m > 1:
        out -= out // m
    return out


def _poly_mul(a: list[int], b: list[int]) -> list[int]:
    out = [0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        if x:
            for j, y in enumerate(b):
                out[i + j] += x * y
    return out


def _cyclotomic(n: int) -> list[int]:
    """Coefficients (ascending) of the n-th cyclotomic polynomial: ``z^n - 1`` divided by every
    ``Phi_d`` of a proper divisor ``d`` of ``n``."""
    num = [-1] + [0] * (n - 1) + [1]
    for d in range(1, n):
        if n % d == 0:
            div = _cyclotomic_cached(d)
            # exact long division by a monic polynomial
            out = [0] * (len(num) - len(div) + 1)
            rem = list(num)
            for i in range(len(out) - 1, -1, -1):
                c = rem[i + len(div) - 1]
                out[i] = c
                if c:
                    for j, y in enumerate(div):
                        rem[i + j] -= c * y
            num = out
    return num


_cyclotomic_cached = functools.lru_cache(maxsize=256)(_cyclotomic)


def _cos_minpoly(q: Fraction) -> list[int]:
    """Integer coefficients (ascending) of the minimal polynomial of ``cos(q pi)``.

    With ``cos(q pi) = cos(2 pi k/n)``, ``gcd(k, n) = 1``: ``x - 1`` (n = 1), ``x + 1`` (n = 2),
    else ``Phi_n(z) = z^m M(x)`` for ``x = (z + 1/z)/2``, ``m = phi(n)/2``, so
    ``M(x) = a_m + 2 sum_k a_(m+k) T_k(x)`` with ``Phi_n = sum a_j z^j`` and ``T_k`` Chebyshev's
    polynomials (``z^k + z^-k = 2 T_k(x)``)."""
    _, n = _cos_order(q)
    if n == 1:
        return [-1, 1]
    if n == 2:
        return [1, 1]
    phi = _cyclotomic_cached(n)
    m = (len(phi) - 1) // 2
    out = [0] * (m + 1)
    out[0] = phi[m]
    t_prev, t_cur = [1], [0, 1]  # T_0, T_1
    for k in range(1, m + 1):
        c = 2 * phi[m + k]
        for i, x in enumerate(t_cur):
            out[i] += c * x
        t_prev, t_cur = t_cur, [a - b for a, b in zip([0, *(2 * x for x in t_cur)], [*t_prev, 0, 0], strict=False)]
    return out


@functools.lru_cache(maxsize=256)
def _minpoly_isolated(q: Fraction) -> tuple[tuple[Fraction, ...], Fraction, Fraction]:
    """Minimal polynomial of cos(q pi) (coefficients, ascending) and an isolating interval.

    The other roots are the cosines ``cos(2 pi j/n)`` of the other ``j`` prime to ``n``
    (``0 < j < n/2``); the nearest of them on each side are enclosed until they are clear of
    the enclosure of ``cos(q pi)``, which then holds no other root. Raises when the degree
    exceeds :data:`MAX_COS_DEGREE`."""
    k, n = _cos_order(q)
    if n > 2 * MAX_COS_DENOMINATOR:
        raise _NoEncoding(f"cos({q} pi) has a denominator above {MAX_COS_DENOMINATOR:,}; its minimal polynomial is too large for the exact solver")
    degree = 1 if n <= 2 else _totient(n) // 2
    if degree > MAX_COS_DEGREE:
        raise _NoEncoding(f"the minimal polynomial of cos({q} pi) has degree {degree}; the exact solver takes degrees up to {MAX_COS_DEGREE}")
    coeffs = tuple(Fraction(c) for c in _cos_minpoly(q))
    neighbours = [j for j in (_coprime_step(k, n, -1), _coprime_step(k, n, 1)) if j is not None]
    prec = 64
    while True:
        enc = cos_pi(Fraction(2 * k, n), prec)
        clear = True
        for j in neighbours:
            other = cos_pi(Fraction(2 * j, n), prec)
            if not (other.hi < enc.lo or other.lo > enc.hi):
                clear = False
        if clear:
            return coeffs, enc.lo, enc.hi
        prec *= 2
        if prec > 1 << 16:
            raise _NoEncoding(f"could not isolate cos({q} pi)")


def _coprime_step(k: int, n: int, step: int) -> int | None:
    """The nearest ``j`` beyond ``k`` in direction ``step`` with ``0 <= j <= n/2`` and ``gcd(j, n) = 1``."""
    j = k + step
    while 0 <= j and 2 * j <= n:
        if math.gcd(j, n) == 1:
            return j
        j += step
    return None
