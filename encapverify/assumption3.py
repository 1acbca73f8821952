"""Assumption 3 decided exactly: the signal law is positive and strictly decreasing on (0, beta).

Assumption 3 (``AdistKnown``) asks that ``B_s`` be strictly decreasing, hence invertible, and
the proof of Lemma V.1 uses that ``B_s`` is positive. docs/interface.md section 1 defines the laws:
the formula applies for ``0 < d < beta`` and ``B = 0`` beyond.

- Built-in laws are decided from their parameters in closed form.
- A user expression with ``beta`` and ``strength`` substituted is decided

  * exactly by real-root isolation (Sturm counts on rational points) when it is a rational
    function of ``d`` with rational coefficients, or
  * by interval branch and bound (outward-rounded ``mpmath`` intervals) on ``B'`` otherwise,
    with Taylor arguments at the open ends ``0`` and ``beta``.

Every ``violated`` verdict carries an exact rational witness decided rigorously; ``holds`` is
never concluded from floating-point evidence. What cannot be concluded within the time limit
is ``unknown`` with the reason.

The work is bounded by a count, not by the clock: every step of the prover is charged units
(one per step, plus the size of the expression it builds, differentiates, cancels,
substitutes into or evaluates), and a law may use :data:`UNITS_PER_SECOND` units per second of
the time limit. The same law and time limit therefore stop at the same point on every run, on
every machine. The clock is kept only as a backstop for a step far slower than its charge.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Any

from encapverify import expression as ex
from encapverify.errors import ExpressionError

if TYPE_CHECKING:
    import sympy

    from encapverify.params import SignalLaw

HOLDS, VIOLATED, UNKNOWN = "holds", "violated", "unknown"

CLOCK_NOTE = "the clock ran out before the work allowed: this depends on the machine's speed"
"""Part of the reason of an ``unknown`` stopped by the clock rather than by the work allowed."""

RATIONAL_DEGREE_CAP = 120
"""Largest ``deg P + deg Q`` of ``B = P/Q`` decided by exact root isolation (else intervals)."""
TAYLOR_ORDER = 6
"""Highest derivative used at an open end of ``(0, beta)``."""
CANCEL_COST = 60
"""Largest :func:`_cost` of an expression given to ``cancel``, whose work can explode."""
LEADING_COST = 200
"""Largest :func:`_cost` of an expression whose leading term is computed."""
MONOTONE_DEPTH = 3
"""How many derivatives the monotonicity argument at an open end may use."""
MAX_BOXES = 20000
"""Most boxes one interval proof may examine."""
MIN_WIDTH_BITS = 40
"""Boxes narrower than ``beta / 2**MIN_WIDTH_BITS`` are not split further."""
UNITS_PER_SECOND = 4_000
"""Work units (see the module's docstring) one law's decision may use per second of the time
limit. A two-core machine runs about 8,000 to 30,000 units a second (3,000 when shared by
several processes), so the units run out before the clock except on a machine several times
slower."""


@dataclass(frozen=True)
class Monotonicity:
    """The verdict on Assumption 3 for one law. Asm. 3, Lemma V.1.

    ``witness`` is a point ``d`` in ``(0, beta)``: where ``B(d) <= 0`` (or ``B`` is undefined)
    when ``witness2`` is None, else the first of two points ``witness < witness2`` with
    ``B(witness) <= B(witness2)``. ``method`` names how the verdict was reached:
    ``closed form`` (built-in laws), ``real-root isolation``, ``intervals``, ``exact`` (a
    definedness condition or a constant law), ``timeout`` or ``error`` (both ``unknown``).
    """

    verdict: str
    reason: str
    witness: Fraction | None = None
    witness2: Fraction | None = None
    method: str = ""


# --------------------------------------------------------------------------------------
# The exact law


def _rational(x: Any) -> Any:
    import sympy

    if isinstance(x, sympy.Basic):
        return x
    f = Fraction(x)
    return sympy.Rational(f.numerator, f.denominator)


def law_sympy(law: SignalLaw, beta: Any, d: Any) -> sympy.Expr:
    """The exact ``B(d)`` of a law for ``0 < d < beta`` (zero beyond). docs/interface.md section 1, Asm. 3.

    ``beta`` may be a number (taken exactly) or a sympy expression; ``d`` a sympy symbol.
    """
    import sympy

    b = _rational(beta)
    s = _rational(law.strength)
    if law.law == "inverse_square":
        return s * (1 / d**2 - 1 / b**2)
    if law.law == "linear":
        return s * (1 - d / b)
    if law.law == "exponential":
        if law.scale is None:
            raise ExpressionError("the exponential law needs a scale")
        c = _rational(law.scale)
        return s * (sympy.exp(-d / c) - sympy.exp(-b / c))
    if law.law == "expression":
        return ex.to_sympy(_tree(law), {"d": d, "beta": b, "strength": s})
    raise ExpressionError(f"unknown signal law {law.law!r}")


def _tree(law: SignalLaw) -> ex.Node:
    if law.expression is not None:
        node: ex.Node = law.expression
        return node
    if law.expr is None:
        raise ExpressionError("the expression law needs 'expr'")
    return ex.parse(law.expr)


# --------------------------------------------------------------------------------------
# Entry point


def monotone(law: SignalLaw, beta: Fraction, *, timeout: float = 10.0) -> Monotonicity:
    """Decide whether ``B`` is positive and strictly decreasing on ``(0, beta)``. Asm. 3.

    Built-in laws in closed form; expressions exactly (rational functions) or by rigorous
    interval arithmetic, within ``UNITS_PER_SECOND * timeout`` units of work (else ``unknown``,
    the same on every run) and, as a backstop, ``timeout`` seconds of wall clock.
    """
    beta = Fraction(beta)
    if beta <= 0:
        return Monotonicity(VIOLATED, f"beta = {_show(beta)} <= 0: the interval (0, beta) is empty", None, method="closed form")
    if law.law == "inverse_square":
        return _inverse_square(Fraction(law.strength), beta)
    if law.law == "linear":
        return _linear(Fraction(law.strength), beta)
    if law.law == "exponential":
        if law.scale is None:
            return Monotonicity(UNKNOWN, "the exponential law has no scale", method="closed form")
        return _exponential(Fraction(law.strength), Fraction(law.scale), beta)
    if law.law == "expression":
        import mpmath.ctx_iv  # noqa: F401 - loaded before the clock starts: loading is not the decision's work
        import sympy  # noqa: F401

        limit = max(0.0, float(timeout))
        deadline = time.monotonic() + limit
        node = _tree(law)
        try:
            return _Decider(node, beta, Fraction(law.strength), deadline, int(UNITS_PER_SECOND * limit)).decide()
        except _Timeout as exc:
            if exc.args and exc.args[0] == "clock":
                return Monotonicity(UNKNOWN, f"not decided within the time limit of {timeout:g} s ({CLOCK_NOTE})", method="timeout")
            return Monotonicity(UNKNOWN, f"not decided within the work allowed by the time limit of {timeout:g} s "
                                         f"({int(UNITS_PER_SECOND * limit):,} units; every run stops at the same point)", method="timeout")
        except _TooLarge:
            return Monotonicity(UNKNOWN, "a value of the law, an exponential of an exponential, is too large to enclose "
                                         "(an exp of more than 10^6); not decided", method="intervals")
        except MemoryError:
            return Monotonicity(UNKNOWN, "the prover ran out of memory (the law's values grow beyond what can be held); "
                                         "not decided", method="error")
        except (ArithmeticError, ValueError, TypeError, RecursionError) as exc:
            # A computer-algebra failure is never evidence either way: report it as unknown.
            return Monotonicity(UNKNOWN, f"the prover could not complete ({type(exc).__name__}: {exc})", method="error")
    return Monotonicity(UNKNOWN, f"unknown signal law {law.law!r}")


def _show(x: Fraction) -> str:
    from encapverify.params import fmt

    return fmt(x)


def _val(x: Fraction) -> str:
    """An exact value when short, else ``~`` and six digits (reasons only; witnesses stay exact)."""
    text = _show(x)
    return text if len(text) <= 16 else f"~{float(x):.6g}"


def _pt(x: Fraction) -> str:
    """A point of (0, beta) for a reason: exact when reasonably short, else ``~`` and 12 digits."""
    text = _show(x)
    return text if len(text) <= 40 else f"~{float(x):.12g}"


def _approx(x: Any) -> str:
    try:
        return f"{float(x):.6g}"
    except (TypeError, ValueError, OverflowError):
        return str(x)


# --------------------------------------------------------------------------------------
# Built-in laws


def _inverse_square(s: Fraction, beta: Fraction) -> Monotonicity:
    if s > 0:
        return Monotonicity(HOLDS, f"B(d) = strength*(1/d^2 - 1/beta^2) > 0 since d < beta and strength = {_pt(s)} > 0; B'(d) = -2 strength/d^3 < 0", method="closed form")
    w = beta / 2
    value = s * (1 / w**2 - 1 / beta**2)
    return Monotonicity(VIOLATED, f"strength = {_pt(s)} <= 0, so B(d) = strength*(1/d^2 - 1/beta^2) <= 0: B({_val(w)}) = {_val(value)}", w, method="closed form")


def _linear(s: Fraction, beta: Fraction) -> Monotonicity:
    if s > 0:
        return Monotonicity(HOLDS, f"B(d) = strength*(1 - d/beta) > 0 since d < beta and strength = {_pt(s)} > 0; B'(d) = -strength/beta < 0", method="closed form")
    w = beta / 2
    return Monotonicity(VIOLATED, f"strength = {_pt(s)} <= 0, so B(d) = strength*(1 - d/beta) <= 0: B({_val(w)}) = {_val(s / 2)}", w, method="closed form")


def _exponential(s: Fraction, c: Fraction, beta: Fraction) -> Monotonicity:
    import math

    base = "B'(d) = -(strength/scale) exp(-d/scale)"
    if s * c > 0:
        return Monotonicity(HOLDS, f"{base} < 0 since strength/scale = {_val(s / c)} > 0, and B(beta) = 0, so B > 0 on (0, beta)", method="closed form")
    w = beta / 2
    if s == 0:
        return Monotonicity(VIOLATED, f"strength = 0, so B(d) = 0 for every d: B({_val(w)}) = 0", w, method="closed form")
    # s/c < 0: B' > 0, B increases to B(beta) = 0, so B < 0 inside.
    approx = float(s) * (math.exp(-float(w) / float(c)) - math.exp(-float(beta) / float(c)))
    return Monotonicity(VIOLATED, f"{base} > 0 since strength/scale = {_val(s / c)} < 0 (the law increases, e.g. scale < 0), and B(beta) = 0, so B < 0 inside: B({_val(w)}) = strength*(exp({_val(-w / c)}) - exp({_val(-beta / c)})) ~ {approx:.6g} < 0", w, method="closed form")


# --------------------------------------------------------------------------------------
# Interval arithmetic on sympy expressions


class _Timeout(Exception):
    """The work allowed (``"budget"``) or the clock (``"clock"``) ran out."""


ROOT_NESTING = 4
"""How deep fractional powers may nest in a law before its values at rational points are left
unevaluated (:meth:`_Decider.value_at`)."""


@functools.lru_cache(maxsize=256)
def _root_depth(e: Any) -> int:
    """How deeply powers with a fractional exponent nest in ``e``, a root of degree ``q`` (sympy
    merges nested square roots into one of degree ``2^k``) counting as ``log2(q)`` roots."""
    inner = max((_root_depth(a) for a in e.args), default=0)
    if e.is_Pow and e.exp.is_Rational and not e.exp.is_Integer:
        return inner + max(1, int(e.exp.q).bit_length() - 1)
    return inner


def _tower(e: Any, sympy: Any) -> bool:
    """Whether ``e`` has an exponential (``exp``, or a power whose exponent is not a rational
    number) inside another: a value too large for interval arithmetic then makes sympy's numeric
    evaluation (which its assumptions and ``simplify`` call) run without bound."""

    def growth(x: Any) -> bool:
        return isinstance(x, sympy.exp) or (x.is_Pow and not x.exp.is_Rational)

    return any(growth(x) and any(growth(y) for y in sympy.preorder_traversal(x) if y is not x)
               for x in sympy.preorder_traversal(e))


class _TooLarge(Exception):
    """A value of the law, an exponential of an exponential, is too large for interval arithmetic
    to enclose (an ``exp`` of more than ``10^6``)."""


class _Undecided(Exception):
    """An interval evaluation could not enclose the value (domain edge, pole or overflow)."""


OVERFLOW = "overflow"
"""The reason :class:`_Undecided` gives for an ``exp`` whose argument exceeds ``10^6``."""


def _overflowed(e: Exception) -> bool:
    """Whether an interval evaluation failed because a value grew too large to enclose."""
    return isinstance(e, OverflowError) or (isinstance(e, _Undecided) and str(e) == OVERFLOW)


def _context(prec: int) -> Any:
    from mpmath.ctx_iv import MPIntervalContext

    ctx = MPIntervalContext()
    ctx.prec = prec
    return ctx


def _enclose(ctx: Any, x: Fraction) -> Any:
    return ctx.mpf(x.numerator) / ctx.mpf(x.denominator)


def _box(ctx: Any, lo: Fraction, hi: Fraction) -> Any:
    if lo == hi:
        return _enclose(ctx, lo)
    return ctx.mpf([_enclose(ctx, lo).a, _enclose(ctx, hi).b])


def _iv_sign(x: Any) -> int | None:
    """+1 / -1 when the interval lies strictly on one side of 0, else None."""
    if x.a > 0:
        return 1
    if x.b < 0:
        return -1
    return None


CLAMPED, STRICT, EXTENDED = 0, 1, 2
"""Interval modes: see :func:`_iv_program`."""

IvProgram = Callable[[Any, Any, int], Any]


def _iv_program(expr: Any, d: Any) -> IvProgram:
    """Compile a sympy expression in ``d`` into an outward-rounded interval evaluator.

    The result encloses the value at every point of the box where the expression is defined
    (points of ``(0, beta)`` where the law's own definedness conditions were proved). Modes:

    - ``CLAMPED``: arguments of ``sqrt`` and of positive fractional powers are clamped at 0;
      a divisor or logarithm argument reaching 0 makes the evaluation fail.
    - ``STRICT``: every argument strictly inside the open domain of its function, so that the
      expression is analytic on the box (used for Taylor arguments).
    - ``EXTENDED``: as ``CLAMPED``, but a divisor, negative power or logarithm reaching 0
      yields an infinite bound (``1/(0, b] = [1/b, +inf]``); for boxes that touch an open end.
    """
    import sympy
    from mpmath.libmp import finf, fnan, fninf

    def upper_inf(c: Any, lo: Any) -> Any:
        return c.mpf([lo, "inf"])

    def point(c: Any, v: Any) -> Any:
        return c.mpf([v, v])

    def compile_(e: Any) -> IvProgram:
        if e == d:
            return lambda c, x, mode: x
        if e.is_Rational:
            p, q = int(e.p), int(e.q)
            return lambda c, x, mode: c.mpf(p) / c.mpf(q)
        if e is sympy.E:
            return lambda c, x, mode: c.e
        if e is sympy.pi:
            return lambda c, x, mode: c.pi
        if e.is_Add:
            terms = [compile_(a) for a in e.args]

            def add(c: Any, x: Any, mode: int) -> Any:
                total = terms[0](c, x, mode)
                for t in terms[1:]:
                    total = total + t(c, x, mode)
                return total

            return add
        if e.is_Mul:
            factors = [compile_(a) for a in e.args]

            def mul(c: Any, x: Any, mode: int) -> Any:
                prod = factors[0](c, x, mode)
                for f in factors[1:]:
                    prod = prod * f(c, x, mode)
                return prod

            return mul
        if e.is_Pow:
            base = compile_(e.base)
            expo = e.exp
            if expo.is_Integer:
                n = int(expo)

                def ipow(c: Any, x: Any, mode: int) -> Any:
                    b = base(c, x, mode)
                    if n < 0 and _iv_sign(b) is None:
                        if mode != EXTENDED:
                            raise _Undecided("division by an interval containing 0")
                        if not b.a < 0:  # (0, b]: x^n >= b^n
                            return upper_inf(c, (point(c, b.b) ** n).a)
                        if not b.b > 0:  # [a, 0): x^n <= a^n (odd n) or >= a^n (even n)
                            v = point(c, b.a) ** n
                            return c.mpf(["-inf", v.b]) if n % 2 else upper_inf(c, v.a)
                        raise _Undecided("division by an interval containing 0 inside")
                    return b**n

                return ipow
            if expo.is_Rational:
                r = Fraction(int(expo.p), int(expo.q))

                def rpow(c: Any, x: Any, mode: int) -> Any:
                    b = base(c, x, mode)
                    rr = c.mpf(r.numerator) / c.mpf(r.denominator)
                    if b.a > 0:
                        return c.sqrt(b) if r == Fraction(1, 2) else c.exp(rr * c.log(b))
                    if mode == STRICT or not b.b > 0:
                        raise _Undecided("fractional power of an interval reaching 0")
                    top = point(c, b.b)
                    hi = c.sqrt(top) if r == Fraction(1, 2) else c.exp(rr * c.log(top))
                    if r > 0:
                        return c.mpf([c.mpf(0).a, hi.b])
                    if mode == EXTENDED:
                        return upper_inf(c, hi.a)
                    raise _Undecided("negative power of an interval reaching 0")

                return rpow
            power = compile_(expo)
            log_ = compile_log(lambda c, x, mode: base(c, x, mode))

            def gpow(c: Any, x: Any, mode: int) -> Any:
                return exp_of(c, power(c, x, mode) * log_(c, x, mode), mode)

            return gpow
        if isinstance(e, sympy.exp):
            arg = compile_(e.args[0])
            return lambda c, x, mode: exp_of(c, arg(c, x, mode), mode)
        if isinstance(e, sympy.log):
            return compile_log(compile_(e.args[0]))
        raise _Undecided(f"unsupported term {e}")

    def exp_of(c: Any, a: Any, mode: int) -> Any:
        if a.a > 10**6 or (a.b > 10**6 and not (mode == EXTENDED and a._mpi_[1] == finf)):
            raise _Undecided(OVERFLOW)
        if a._mpi_[1] == finf:
            return upper_inf(c, c.exp(point(c, a.a)).a)
        return c.exp(a)

    def compile_log(arg: IvProgram) -> IvProgram:
        def log_(c: Any, x: Any, mode: int) -> Any:
            a = arg(c, x, mode)
            if a.a > 0:
                return c.log(a)
            if mode == EXTENDED and a.b > 0:
                return c.mpf(["-inf", c.log(point(c, a.b)).b])
            raise _Undecided("logarithm of an interval reaching 0")

        return log_

    body = compile_(expr)

    def run(c: Any, x: Any, mode: int) -> Any:
        y = body(c, x, mode)
        lo, hi = y._mpi_
        if fnan in (lo, hi) or (mode != EXTENDED and (lo in (finf, fninf) or hi in (finf, fninf))):
            raise _Undecided("unbounded")
        return y

    return run


# --------------------------------------------------------------------------------------
# The decision for expressions


@dataclass(frozen=True)
class _Condition:
    kind: str  # nonzero | positive | nonnegative
    node: ex.Node
    text: str


@dataclass(frozen=True)
class _Outcome:
    status: str  # proved | refuted | unknown
    point: Fraction | None = None
    note: str = ""


class _Decider:
    def __init__(self, node: ex.Node, beta: Fraction, strength: Fraction, deadline: float, units: int):
        import sympy

        self.sympy = sympy
        self.node = node
        self.beta = beta
        self.strength = strength
        self.deadline = deadline
        self.units = units
        self.spent = 0
        self.sizes: dict[Any, int] = {}
        self.d = sympy.Symbol("d", positive=True)
        self.beta_s = sympy.Rational(beta.numerator, beta.denominator)
        self.symbols = {"d": self.d, "beta": self.beta_s, "strength": sympy.Rational(strength.numerator, strength.denominator)}
        self.text = ex.to_text(node)
        self.ctxs: dict[int, Any] = {}
        self.programs: dict[Any, IvProgram | None] = {}
        self.memo: dict[int, Any] = {}  # sympy value of every subtree, by id
        self.rat: dict[int, tuple[Any, Any] | None] = {}  # cancelled (P, Q) of every subtree

    # -- utilities ----------------------------------------------------------------------

    def tick(self, cost: int = 1) -> None:
        """Charge ``cost`` units of work; stop when the units (or, as a backstop, the clock) run out."""
        self.spent += cost
        if self.spent > self.units:
            raise _Timeout("budget")
        if time.monotonic() > self.deadline:
            raise _Timeout("clock")

    def size(self, e: Any) -> int:
        """:func:`_cost` of a sympy expression, remembered."""
        n = self.sizes.get(e)
        if n is None:
            if len(self.sizes) > 4096:
                self.sizes.clear()
            n = self.sizes[e] = _cost(e)
        return n

    def work(self, e: Any, weight: int = 1) -> None:
        """Charge a step on ``e``: one unit and ``weight`` per unit of its size."""
        self.tick(1 + weight * self.size(e))

    def poly_work(self, *polys: Any, weight: int = 1) -> None:
        """Charge a step on polynomials: ``weight`` per coefficient and 64 bits of it."""
        total = 0
        for p in polys:
            for c in p.rep.to_list() if hasattr(p.rep, "to_list") else p.all_coeffs():
                total += 1 + (int(c.numerator).bit_length() + int(c.denominator).bit_length()) // 64
        self.tick(1 + weight * total)

    def ctx(self, prec: int) -> Any:
        c = self.ctxs.get(prec)
        if c is None:
            c = self.ctxs[prec] = _context(prec)
        return c

    def program(self, expr: Any) -> IvProgram | None:
        if expr not in self.programs:
            try:
                self.programs[expr] = _iv_program(expr, self.d)
            except _Undecided:
                self.programs[expr] = None
        return self.programs[expr]

    def enclose(self, expr: Any, lo: Fraction, hi: Fraction, prec: int = 64, mode: int = CLAMPED) -> Any | None:
        prog = self.program(expr)
        if prog is None:
            return None
        self.work(expr, max(1, prec // 64))
        c = self.ctx(prec)
        try:
            return prog(c, _box(c, lo, hi), mode)
        except (_Undecided, ZeroDivisionError, ValueError, OverflowError):
            return None

    def box_sign(self, expr: Any, lo: Fraction, hi: Fraction, mode: int = CLAMPED) -> int | None:
        y = self.enclose(expr, lo, hi, mode=mode)
        return None if y is None else _iv_sign(y)

    def const_sign(self, c: Any) -> int | None:
        """Exact sign of a constant sympy expression; None when undefined or undecided."""
        sympy = self.sympy
        if c.is_Rational:
            return 1 if c > 0 else (-1 if c < 0 else 0)
        if not self.defined(c):
            return None
        prog = self.program(c)
        if prog is not None:
            for prec in (64, 128, 256, 512, 1024):
                self.work(c, prec // 64)
                cx = self.ctx(prec)
                try:
                    s = _iv_sign(prog(cx, cx.mpf(0), STRICT))  # nothing is known of a constant's domain
                except (_Undecided, ZeroDivisionError, ValueError, OverflowError) as e:
                    if _overflowed(e) and _tower(c, self.sympy):  # simplify would evaluate it, without bound
                        return None
                    break
                if s is not None:
                    return s
        if _cost(c) > 50:
            return None
        self.work(c, 40)
        try:
            if sympy.simplify(c) == 0:
                return 0
        except Exception:  # noqa: BLE001 - a failed simplification only means "undecided"
            return None
        return None

    def value_at(self, expr: Any, p: Fraction) -> Any:
        """``expr`` at ``d = p``. With roots nested more than :data:`ROOT_NESTING` deep it is left
        unevaluated: sympy's evaluation of a rational power searches for perfect powers of the
        integers it builds, without bound (``sqrt`` nested 60 deep); the interval programs and
        :meth:`const_sign` take the unevaluated tree as it is."""
        self.work(expr, 2)
        r = self.sympy.Rational(p.numerator, p.denominator)
        if _root_depth(expr) > ROOT_NESTING:
            with self.sympy.evaluate(False):
                return expr.xreplace({self.d: r})
        return expr.subs(self.d, r)

    def defined(self, v: Any) -> bool:
        """Whether ``v`` is defined and real. A constant that the interval program encloses at 64
        bits, every function strictly inside its domain, is; one too large to enclose (an ``exp``
        of more than ``10^6``) with an exponential inside an exponential (:func:`_tower`) stops the
        decision (:class:`_TooLarge`), since asking sympy would evaluate it numerically, without
        bound."""
        sympy = self.sympy
        self.work(v)
        if v.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo, sympy.I):
            return False
        if not v.free_symbols:
            prog = self.program(v)
            if prog is not None:
                cx = self.ctx(64)
                try:
                    prog(cx, cx.mpf(0), STRICT)
                    return True
                except (_Undecided, ZeroDivisionError, ValueError, OverflowError) as e:
                    if _overflowed(e) and _tower(v, sympy):
                        raise _TooLarge from None
        return v.is_real is not False

    def sign_at(self, expr: Any, p: Fraction) -> int | None:
        """Rigorous sign of ``expr(p)`` at a rational point; None if undefined or undecided."""
        self.tick()
        v = self.value_at(expr, p)
        if not self.defined(v):
            return None
        return self.const_sign(v)

    def show_expr(self, e: Any, limit: int = 160) -> str:
        s = self.sympy.sstr(e).replace("**", "^")
        return s if len(s) <= limit else s[: limit - 3] + "..."

    # -- structure ----------------------------------------------------------------------

    def sym(self, n: ex.Node) -> Any:
        """The sympy value of a subtree (built on first use: sympy construction is not cheap)."""
        if id(n) not in self.memo:
            ex.to_sympy(n, self.symbols, self.memo)
        return self.memo[id(n)]

    def exponent(self, n: ex.Node) -> Any:
        r = self.rational_of(n)
        if r is not None and r[0].degree() <= 0 and r[1].degree() <= 0:
            return r[0].LC() / r[1].LC()
        return self.sym(n)

    def conditions(self) -> list[_Condition]:
        """Where the formula as written is defined: divisors, log, sqrt and power bases."""
        out: list[_Condition] = []

        def walk(n: ex.Node) -> None:
            if isinstance(n, (ex.Unary, ex.Call)):
                walk(n.arg)
            if isinstance(n, ex.Binary):
                walk(n.left)
                walk(n.right)
            if isinstance(n, ex.Call):
                if n.func == "log":
                    out.append(_Condition("positive", n.arg, f"log argument {ex.to_text(n.arg)}"))
                elif n.func == "sqrt":
                    out.append(_Condition("nonnegative", n.arg, f"sqrt argument {ex.to_text(n.arg)}"))
            elif isinstance(n, ex.Binary) and n.op == "/":
                out.append(_Condition("nonzero", n.right, f"divisor {ex.to_text(n.right)}"))
            elif isinstance(n, ex.Binary) and n.op == "^":
                expo = self.exponent(n.right)
                what = f"base {ex.to_text(n.left)} of the power"
                if expo.is_Integer:
                    if expo < 0:
                        out.append(_Condition("nonzero", n.left, what))
                elif expo.is_Rational and expo > 0:
                    out.append(_Condition("nonnegative", n.left, what))
                else:
                    out.append(_Condition("positive", n.left, what))

        walk(self.node)
        return out

    def rational_of(self, n: ex.Node) -> tuple[Any, Any] | None:
        """``(P, Q)`` over the rationals with the subtree ``= P/Q`` cancelled; None if not rational."""
        key = id(n)
        if key not in self.rat:
            self.rat[key] = self.rational_make(n)
        return self.rat[key]

    def rational_make(self, n: ex.Node) -> tuple[Any, Any] | None:
        sympy = self.sympy
        d = self.d

        def const(x: Fraction) -> Any:
            return sympy.Poly(sympy.Rational(x.numerator, x.denominator), d, domain="QQ")

        one = const(Fraction(1))
        if isinstance(n, ex.Num):
            return const(n.value), one
        if isinstance(n, ex.Var):
            if n.name == "d":
                return sympy.Poly(d, d, domain="QQ"), one
            return const(self.beta if n.name == "beta" else self.strength), one
        if isinstance(n, ex.Call):
            return None
        if isinstance(n, ex.Unary):
            r = self.rational_of(n.arg)
            return None if r is None else ((-r[0], r[1]) if n.op == "-" else r)
        assert isinstance(n, ex.Binary)
        left, right = self.rational_of(n.left), self.rational_of(n.right)
        if left is None or right is None:
            return None
        (P1, Q1), (P2, Q2) = left, right
        self.tick()
        if n.op in "+-":
            num = P1 * Q2 + P2 * Q1 if n.op == "+" else P1 * Q2 - P2 * Q1
            den = Q1 * Q2
        elif n.op == "*":
            num, den = P1 * P2, Q1 * Q2
        elif n.op == "/":
            if P2.is_zero:
                return None
            num, den = P1 * Q2, Q1 * P2
        else:
            if P2.degree() > 0 or Q2.degree() > 0:
                return None
            e = P2.LC() / Q2.LC()
            if not e.is_Integer:
                return None
            k = int(e)
            if abs(k) * (_deg(P1) + _deg(Q1)) > RATIONAL_DEGREE_CAP:
                return None
            if k >= 0:
                num, den = P1**k, Q1**k
            elif P1.is_zero:
                return None
            else:
                num, den = Q1 ** (-k), P1 ** (-k)
        if _deg(num) + _deg(den) > 2 * RATIONAL_DEGREE_CAP:
            return None
        self.poly_work(num, den, weight=2)
        p, q = num.cancel(den, include=True)
        if _deg(p) + _deg(q) > RATIONAL_DEGREE_CAP:
            return None
        return p, q

    def rational_parts(self, n: ex.Node) -> tuple[Any, Any] | None:
        """``(P, Q)`` of a subtree, from the tree or else from its simplified sympy form."""
        r = self.rational_of(n)
        if r is not None:
            return r
        sympy = self.sympy
        expr = self.sym(n)
        if not expr.is_rational_function(self.d):
            return None
        bound = _degree_bound(expr, self.d)
        if bound is None or bound > RATIONAL_DEGREE_CAP:
            return None
        self.work(expr, 4)
        num, den = sympy.fraction(sympy.cancel(expr))
        try:
            P = sympy.Poly(num, self.d, domain="QQ")
            Q = sympy.Poly(den, self.d, domain="QQ")
        except (sympy.PolynomialError, sympy.polys.polyerrors.CoercionFailed, sympy.polys.polyerrors.GeneratorsNeeded):
            return None
        if _deg(P) + _deg(Q) > RATIONAL_DEGREE_CAP:
            return None
        return P, Q

    # -- exact root isolation -------------------------------------------------------------

    def samples(self, polys: list[Any]) -> list[Fraction]:
        """Rational points of (0, beta), at least one in every interval between roots of ``polys``."""
        sympy = self.sympy
        S = None
        for p in polys:
            if p.is_zero or p.degree() <= 0:
                continue
            self.poly_work(p, weight=2)
            q = p.sqf_part()
            S = q if S is None else (S * q).sqf_part()
        beta = self.beta
        if S is None:
            return [beta / 2]
        QQ = sympy.QQ

        def at(x: Fraction) -> Any:
            return S.eval(QQ(x.numerator, x.denominator))

        def count_open(a: Fraction, b: Fraction) -> int:
            self.poly_work(S, weight=2)
            k = int(S.count_roots(QQ(a.numerator, a.denominator), QQ(b.numerator, b.denominator)))
            return k - (at(a) == 0) - (at(b) == 0)

        out: list[Fraction] = []
        stack: list[tuple[Fraction, bool, Fraction, bool]] = [(Fraction(0), True, beta, True)]
        while stack:
            a, a_root, b, b_root = stack.pop()  # *_root: the end is 0, beta or a root of S
            k = count_open(a, b)
            if k == 0:
                out.append((a + b) / 2)
                continue
            if k == 1 and not a_root and not b_root:
                out.extend((a, b))
                continue
            m = (a + b) / 2
            m_root = at(m) == 0
            if not m_root:
                out.append(m)
            stack.append((a, a_root, m, m_root))
            stack.append((m, m_root, b, b_root))
        return sorted(set(out))

    def root_free(self, polys: list[Any], s: Fraction, toward: Fraction) -> Fraction:
        """A point ``t`` between ``s`` and ``toward`` with no root of ``polys`` in ``[s, t]``."""
        sympy = self.sympy
        QQ = sympy.QQ
        h = (toward - s) / 2
        while True:
            self.tick()
            t = s + h
            lo, hi = (s, t) if s < t else (t, s)
            self.poly_work(*polys, weight=2)
            if all(p.is_zero or p.degree() <= 0 or p.count_roots(QQ(lo.numerator, lo.denominator), QQ(hi.numerator, hi.denominator)) == 0 for p in polys):
                return t
            h /= 2

    def rational_condition(self, cond: _Condition, P: Any, Q: Any) -> _Outcome:
        """A definedness condition on a rational function, decided exactly."""
        sympy = self.sympy
        QQ = sympy.QQ
        if P.is_zero:
            if cond.kind == "nonnegative":
                return _Outcome("proved")
            return _Outcome("refuted", self.beta / 2, f"the {cond.text} is identically 0")
        self.poly_work(P, Q, weight=4)
        inside = [Fraction(int(r.p), int(r.q)) for r in P.ground_roots() if 0 < r < self.beta_s]
        if cond.kind in ("nonzero", "positive") and inside:
            return _Outcome("refuted", inside[0], f"the {cond.text} is 0 at d = {_pt(inside[0])}")
        for s in self.samples([P, Q]):
            self.poly_work(P, Q)
            v = P.eval(QQ(s.numerator, s.denominator)) / Q.eval(QQ(s.numerator, s.denominator))
            if (cond.kind == "positive" and v <= 0) or (cond.kind == "nonnegative" and v < 0):
                return _Outcome("refuted", s, f"the {cond.text} is {_val(Fraction(int(v.numerator), int(v.denominator)))} < 0 at d = {_pt(s)}" if v < 0 else f"the {cond.text} is 0 at d = {_pt(s)}")
        if cond.kind in ("nonzero", "positive"):
            k = self.open_roots(P)
            if k:
                return _Outcome("refuted", None, f"the {cond.text} vanishes at {k} irrational point(s) in (0, beta)")
        return _Outcome("proved")

    def open_roots(self, P: Any) -> int:
        QQ = self.sympy.QQ
        if P.degree() <= 0:
            return 0
        self.poly_work(P, weight=2)
        S = P.sqf_part()
        b = QQ(self.beta.numerator, self.beta.denominator)
        return int(S.count_roots(0, b)) - (S.eval(0) == 0) - (S.eval(b) == 0)

    # -- interval proofs ------------------------------------------------------------------

    def interval_sign(self, f: Any, want: int) -> _Outcome:
        """Prove ``sign f = want`` on (0, beta), or find a rational point where ``sign f = -want``."""
        for k in range(1, 16):
            p = self.beta * k / 16
            if self.sign_at(f, p) == -want:
                return _Outcome("refuted", p)
        left = self.endpoint(f, want, Fraction(0), 1)
        if left.status != "proved":
            return left
        right = self.endpoint(f, want, self.beta, -1)
        if right.status != "proved":
            return right
        assert left.point is not None and right.point is not None
        lo, hi = left.point, self.beta - right.point
        if lo >= hi:
            return _Outcome("proved")
        return self.branch_and_bound(f, want, lo, hi)

    def endpoint(self, f: Any, want: int, a: Fraction, direction: int, depth: int = 0) -> _Outcome:
        """Sign of ``f`` on a one-sided neighbourhood of an open end ``a``; point = its width.

        Tried in turn: an interval box reaching ``a``; a Taylor argument on a regularised form
        (:meth:`regularised`); and, up to ``MONOTONE_DEPTH`` times, monotonicity: if ``f'`` has
        the sign that moves ``f`` away from 0 towards ``a`` and ``f(a + eps)`` has the wanted
        sign, so has ``f`` on the whole neighbourhood (this turns ``log(1/d)`` into ``-1/d``).
        """
        sympy = self.sympy
        d = self.d
        a_s = sympy.Rational(a.numerator, a.denominator)
        widths = [self.beta / 4**k for k in range(1, 13)]
        for g, reciprocal in self.regularised(f, a, direction):
            self.tick()
            # 1/f is undefined where f = 0, so an extended enclosure could hide a zero of f.
            mode = CLAMPED if reciprocal else EXTENDED
            for eps in widths:
                lo, hi = (a, a + eps) if direction > 0 else (a - eps, a)
                if self.box_sign(g, lo, hi, mode) == want:
                    return _Outcome("proved", eps)
            derivs = [g]
            for j in range(TAYLOR_ORDER + 1):
                self.tick()
                if j > 0:
                    self.work(derivs[-1], 2)
                    derivs.append(sympy.diff(derivs[-1], d))
                self.work(derivs[j], 2)
                v = derivs[j].subs(d, a_s)
                if not self.defined(v):
                    break  # g is singular at a: try the next form
                s = self.const_sign(v)
                if s == 0:
                    continue
                if s is None:
                    break
                if s * direction**j != want:
                    refuted = self.refute_near(f, want, a, direction)
                    if refuted.status == "refuted":
                        return refuted
                    break
                # g^(i)(a) = 0 for i < j and g^(j) analytic of sign s on the box:
                # g(a + t) = g^(j)(xi) t^j / j!, of sign s * direction^j = want.
                for eps in widths:
                    lo, hi = (a, a + eps) if direction > 0 else (a - eps, a)
                    if all(self.enclose(g_i, lo, hi, mode=STRICT) is not None for g_i in derivs) and self.box_sign(derivs[j], lo, hi, STRICT) == s:
                        return _Outcome("proved", eps)
                break
        if depth < MONOTONE_DEPTH:
            self.work(f, 2)
            inner = self.endpoint(sympy.diff(f, d), -want * direction, a, direction, depth + 1)
            if inner.status == "proved" and inner.point is not None:
                eps = inner.point
                while eps > self.beta / 2**30:
                    if self.sign_at(f, a + direction * eps) == want:
                        return _Outcome("proved", eps)
                    eps /= 2
        return _Outcome("unknown", None, f"the sign of {self.show_expr(f)} near d = {_pt(a)} is not resolved")

    def regularised(self, f: Any, a: Fraction, direction: int) -> Iterator[tuple[Any, bool]]:
        """Expressions with the sign of ``f`` near the open end ``a``, regular at ``a`` if possible.

        ``f * w^k`` for a power ``k`` of ``w = d - a`` (left end) or ``beta - d`` (right end),
        both positive inside, the power from ``f``'s leading term first; then ``1/f`` (flagged
        True: it has the sign of ``f`` only where ``f`` is nonzero).
        """
        sympy = self.sympy
        d = self.d
        w = d if direction > 0 else self.beta_s - d
        powers: list[Any] = []
        lead = self.leading_exponent(f, a, direction)
        if lead is not None and lead != 0:
            powers.append(-lead)
        for k in (0, sympy.Rational(1, 2), 1, sympy.Rational(3, 2), 2, 3, 4):
            if k not in powers:
                powers.append(sympy.sympify(k))
        seen: set[Any] = set()
        for k in powers:
            for form in (self.cancel_terms, self.cancel_all):
                self.tick()
                wk = w**k
                g = form(f if k == 0 else sympy.Add(*[t * wk for t in sympy.Add.make_args(f)]))
                if g not in seen:
                    seen.add(g)
                    yield g, False
        yield 1 / f, True

    def cancel_all(self, e: Any) -> Any:
        """``e`` as one cancelled fraction (``exp``, ``log``, roots taken as generators)."""
        sympy = self.sympy
        if _cost(e) > CANCEL_COST:
            return e
        self.work(e, 8)
        try:
            return sympy.cancel(e)
        except sympy.PolynomialError:
            return e

    def cancel_terms(self, e: Any) -> Any:
        """``e`` with each term's rational part cancelled (``d^2/(d^2 + d)`` -> ``d/(d + 1)``)."""
        sympy = self.sympy
        terms = []
        for t in sympy.Add.make_args(e):
            try:
                if _cost(t) <= CANCEL_COST:
                    self.work(t, 8)
                    terms.append(sympy.cancel(t))
                else:
                    terms.append(t)
            except sympy.PolynomialError:
                terms.append(t)
        return sympy.Add(*terms)

    def leading_exponent(self, f: Any, a: Fraction, direction: int) -> Any:
        """The exponent ``k`` of the leading term ``c t^k`` of ``f`` at ``a`` (``t`` the distance
        into the interval), used only to choose a regularising power; None if not a power."""
        sympy = self.sympy
        t = sympy.Symbol("t", positive=True)
        a_s = sympy.Rational(a.numerator, a.denominator)
        if _cost(f) > LEADING_COST:
            return None
        self.work(f, 40)
        try:
            lt = f.subs(self.d, a_s + direction * t).as_leading_term(t)
            coeff, k = lt.as_coeff_exponent(t)
        except Exception:  # noqa: BLE001 - series expansion is only a hint
            return None
        if coeff.has(t) or not k.is_Rational or abs(k) > 64:
            return None
        return k

    def refute_near(self, f: Any, want: int, a: Fraction, direction: int) -> _Outcome:
        for m in range(2, 200):
            p = a + direction * self.beta / 2**m
            if self.sign_at(f, p) == -want:
                return _Outcome("refuted", p)
        return _Outcome("unknown", None, f"the sign of {self.show_expr(f)} near d = {_pt(a)} is not the required one, but no point was confirmed")

    def branch_and_bound(self, f: Any, want: int, lo: Fraction, hi: Fraction) -> _Outcome:
        """Bisect ``[lo, hi]`` until every box has the wanted sign (natural or mean-value form)."""
        min_width = self.beta / 2**MIN_WIDTH_BITS
        self.work(f, 2)
        fp = self.sympy.diff(f, self.d)
        stack = [(lo, hi)]
        boxes = 0
        while stack:
            self.tick()
            a, b = stack.pop()
            boxes += 1
            if boxes > MAX_BOXES:
                return _Outcome("unknown", None, f"{MAX_BOXES} interval boxes did not settle the sign of {self.show_expr(f)}")
            if self.box_sign(f, a, b) == want:
                continue
            m = (a + b) / 2
            if self.mean_value_sign(f, fp, a, m, b) == want:
                continue
            if self.sign_at(f, m) == -want:
                return _Outcome("refuted", m)
            if b - a < min_width:
                return _Outcome("unknown", None, f"the sign of {self.show_expr(f)} is not resolved near d ~ {_approx(m)}")
            stack.append((m, b))
            stack.append((a, m))
        return _Outcome("proved")

    def mean_value_sign(self, f: Any, fp: Any, a: Fraction, m: Fraction, b: Fraction) -> int | None:
        """Sign of the mean-value enclosure ``f(m) + f'([a, b]) ([a, b] - m)`` of ``f`` on ``[a, b]``."""
        fm = self.enclose(f, m, m)
        slope = self.enclose(fp, a, b)
        if fm is None or slope is None:
            return None
        c = self.ctx(64)
        return _iv_sign(fm + slope * (_box(c, a, b) - _enclose(c, m)))

    # -- the verdict ----------------------------------------------------------------------

    def decide(self) -> Monotonicity:
        parts = self.rational_of(self.node)
        if parts is None:
            B = self.sym(self.node)
            self.tick()
            if not self.defined(B):
                return Monotonicity(VIOLATED, f"B(d) = {self.text} is undefined for every d (after substitution: {self.show_expr(B)})", self.beta / 2, method="exact")
            constant = not B.has(self.d)
        else:
            constant = parts[0].degree() <= 0 and parts[1].degree() <= 0
        if constant:
            return Monotonicity(VIOLATED, f"B(d) = {self.text} does not depend on d once beta and strength are substituted, so it is not strictly decreasing: B({_val(self.beta / 3)}) = B({_val(2 * self.beta / 3)})", self.beta / 3, 2 * self.beta / 3, method="exact")

        # 1. Where the formula is defined.
        for cond in self.conditions():
            self.tick()
            outcome = self.condition(cond)
            if outcome.status == "refuted":
                return self.undefined(cond, outcome)
            if outcome.status == "unknown":
                return Monotonicity(UNKNOWN, f"cannot prove the formula is defined on (0, beta): {outcome.note or cond.text}", method="intervals")

        # 2. Positive and strictly decreasing.
        parts = parts or self.rational_parts(self.node)
        if parts is not None:
            return self.decide_rational(*parts)
        return self.decide_intervals(self.sym(self.node))

    def condition(self, cond: _Condition) -> _Outcome:
        parts = self.rational_of(cond.node)
        if parts is not None:
            return self.rational_condition(cond, *parts)
        e = self.sym(cond.node)
        if not e.has(self.d):
            if not self.defined(e):
                return _Outcome("refuted", self.beta / 2, f"the {cond.text} is undefined")
            s = self.const_sign(e)
            if s is None:
                return _Outcome("unknown", None, f"the sign of the constant {cond.text} is undecided")
            bad = (cond.kind == "nonzero" and s == 0) or (cond.kind == "positive" and s <= 0) or (cond.kind == "nonnegative" and s < 0)
            return _Outcome("refuted", self.beta / 2, f"the {cond.text} is {self.show_expr(e)}") if bad else _Outcome("proved")
        parts = self.rational_parts(cond.node)
        if parts is not None:
            return self.rational_condition(cond, *parts)
        if cond.kind == "nonzero":
            mid, s = None, None
            for k in (8, 4, 12, 2, 6, 10, 14, 1, 3, 5, 7, 9, 11, 13, 15):
                p = self.beta * k / 16
                sp = self.sign_at(e, p)
                if sp == 0:
                    return _Outcome("refuted", p, f"the {cond.text} is 0 at d = {_pt(p)}")
                if sp is not None and s is None:
                    mid, s = p, sp
            if s is None or mid is None:
                return _Outcome("unknown", None, f"the sign of the {cond.text} is undecided")
            outcome = self.interval_sign(e, s)
            if outcome.status == "refuted" and outcome.point is not None:
                return _Outcome("refuted", None, f"the {cond.text} changes sign between d = {_pt(mid)} and d = {_pt(outcome.point)}, so it is 0 in between")
            return outcome
        outcome = self.interval_sign(e, 1)
        if outcome.status == "refuted" and outcome.point is not None:
            return _Outcome("refuted", outcome.point, f"the {cond.text} is negative at d = {_pt(outcome.point)}")
        return outcome

    def undefined(self, cond: _Condition, outcome: _Outcome) -> Monotonicity:
        where = outcome.note or cond.text
        if outcome.point is not None:
            return Monotonicity(VIOLATED, f"B(d) = {self.text} is undefined at d = {_pt(outcome.point)}: {where}", outcome.point, method="exact")
        found = self.scan(self.sym(self.node))
        if found is not None:
            return Monotonicity(VIOLATED, f"B(d) = {self.text} is undefined inside (0, beta) ({where}); also {found.reason}", found.witness, found.witness2, method=found.method)
        return Monotonicity(VIOLATED, f"B(d) = {self.text} is undefined inside (0, beta) ({where}); no rational point where it fails was found", None, method="exact")

    def decide_rational(self, P: Any, Q: Any) -> Monotonicity:
        sympy = self.sympy
        QQ = sympy.QQ
        d = self.d
        N = P.diff(d) * Q - P * Q.diff(d)
        if Q.degree() == 0 and Q.LC() == 1:
            frac = f"B(d) = {self.show_expr(P.as_expr())}"
        else:
            frac = f"B(d) = ({self.show_expr(P.as_expr())})/({self.show_expr(Q.as_expr())})"

        def q(x: Fraction) -> Any:
            return QQ(x.numerator, x.denominator)

        def B_at(x: Fraction) -> Fraction:
            self.poly_work(P, Q)
            v = P.eval(q(x)) / Q.eval(q(x))
            return Fraction(int(v.numerator), int(v.denominator))

        # A point where B <= 0: a rational root of P, or a sample.
        self.poly_work(P, Q, weight=4)
        inside = sorted(Fraction(int(r.p), int(r.q)) for r in P.ground_roots() if 0 < r < self.beta_s)
        if inside and Q.eval(q(inside[0])) != 0:
            return Monotonicity(VIOLATED, f"{frac}: B({_pt(inside[0])}) = 0, so B is not positive on (0, beta)", inside[0], method="real-root isolation")
        samples = self.samples([P, Q, N])
        for s in samples:
            if Q.eval(q(s)) != 0 and B_at(s) <= 0:
                return Monotonicity(VIOLATED, f"{frac}: B({_pt(s)}) = {_val(B_at(s))} <= 0", s, method="real-root isolation")
        if N.is_zero:
            return Monotonicity(VIOLATED, f"{frac} is constant, not strictly decreasing: B({_val(self.beta / 3)}) = B({_val(2 * self.beta / 3)})", self.beta / 3, 2 * self.beta / 3, method="real-root isolation")
        for s in samples:
            if N.eval(q(s)) > 0:
                t = self.root_free([N, Q], s, self.beta)
                b1, b2 = B_at(s), B_at(t)
                assert b1 < b2  # B' > 0 on [s, t]
                return Monotonicity(VIOLATED, f"{frac} increases near d = {_pt(s)}: B({_pt(s)}) = {_val(b1)} < B({_pt(t)}) = {_val(b2)}", s, t, method="real-root isolation")
        # N <= 0 on (0, beta) with finitely many zeros, and no pole inside: B strictly decreases.
        zeros = self.open_roots(N)
        deriv = f"B'(d) has numerator {self.show_expr(N.as_expr())}, negative on (0, beta)" + (f" except at {zeros} isolated point(s)" if zeros else "")
        if Q.eval(q(self.beta)) != 0:
            end = B_at(self.beta)
            if end >= 0:
                return Monotonicity(HOLDS, f"{frac}; {deriv}; B(beta) = {_val(end)} >= 0, so B > 0 on (0, beta)", method="real-root isolation")
        # B decreases to a negative limit (or to -infinity at a pole at beta).
        last = samples[-1]
        for m in range(1, 400):
            self.tick()
            x = self.beta - (self.beta - last) / 2**m
            if B_at(x) <= 0:
                return Monotonicity(VIOLATED, f"{frac}; {deriv}, but B({_pt(x)}) = {_val(B_at(x))} <= 0 near beta", x, method="real-root isolation")
        return Monotonicity(UNKNOWN, f"{frac}; {deriv}; its limit at beta is negative but no rational witness was reached", method="real-root isolation")

    def scan(self, B: Any) -> Monotonicity | None:
        """Cheap rigorous search for a point with B <= 0 or two points where B increases."""
        points = [self.beta * k / 16 for k in range(1, 16)]
        values: list[Any] = []
        for p in points:
            v = self.value_at(B, p)
            values.append(v if self.defined(v) else None)
            if values[-1] is not None and self.const_sign(v) in (-1, 0):
                return Monotonicity(VIOLATED, f"B(d) = {self.text}: B({_pt(p)}) = {self.show_expr(v, 60)} ~ {_approx(v)} <= 0", p, method="intervals")
        for i in range(len(points) - 1):
            a, b = values[i], values[i + 1]
            if a is not None and b is not None:
                diff = b - a
                if self.const_sign(diff) in (1, 0):
                    return Monotonicity(VIOLATED, f"B(d) = {self.text} increases: B({_pt(points[i])}) ~ {_approx(a)} <= B({_pt(points[i + 1])}) ~ {_approx(b)}", points[i], points[i + 1], method="intervals")
        return None

    def increasing_pair(self, B: Any, p: Fraction) -> tuple[Fraction, Fraction] | None:
        """Two points around ``p`` (where B' > 0) with ``B(d1) < B(d2)``, decided rigorously."""
        h = min(p, self.beta - p) / 2
        for _ in range(80):
            self.tick()
            d1, d2 = p - h, p + h
            v1, v2 = self.value_at(B, d1), self.value_at(B, d2)
            if self.defined(v1) and self.defined(v2) and self.const_sign(v2 - v1) == 1:
                return d1, d2
            h /= 2
        return None

    def decide_intervals(self, B: Any) -> Monotonicity:
        sympy = self.sympy
        found = self.scan(B)
        if found is not None:
            return found
        self.work(B, 2)
        dB = sympy.diff(B, self.d)
        outcome = self.interval_sign(dB, -1)
        deriv = f"B'(d) = {self.show_expr(dB)}"
        if outcome.status == "refuted" and outcome.point is not None:
            pair = self.increasing_pair(B, outcome.point)
            if pair is not None:
                return Monotonicity(VIOLATED, f"B(d) = {self.text} increases near d = {_pt(outcome.point)}, where {deriv} > 0: B({_pt(pair[0])}) < B({_pt(pair[1])})", pair[0], pair[1], method="intervals")
            return Monotonicity(UNKNOWN, f"{deriv} is positive at d = {_pt(outcome.point)}, but no increasing pair was confirmed", method="intervals")
        if outcome.status != "proved":
            return Monotonicity(UNKNOWN, f"cannot prove {deriv} < 0 on (0, beta): {outcome.note}", method="intervals")
        self.work(B, 2)
        end = B.subs(self.d, self.beta_s)
        if self.defined(end):
            s = self.const_sign(end)
            if s is not None and s >= 0:
                return Monotonicity(HOLDS, f"B(d) = {self.text}; {deriv} < 0 on (0, beta) (interval arithmetic, Taylor bounds at the ends); B(beta) = {self.show_expr(end, 60)} >= 0, so B > 0 on (0, beta)", method="intervals")
            if s is not None and s < 0:
                for m in range(1, 200):
                    self.tick()
                    x = self.beta - self.beta / 2**m
                    if self.sign_at(B, x) == -1:
                        return Monotonicity(VIOLATED, f"B(d) = {self.text} decreases to B(beta) = {self.show_expr(end, 60)} < 0: B({_pt(x)}) < 0", x, method="intervals")
        positive = self.interval_sign(B, 1)
        if positive.status == "proved":
            return Monotonicity(HOLDS, f"B(d) = {self.text}; {deriv} < 0 and B > 0 on (0, beta) (interval arithmetic, Taylor bounds at the ends)", method="intervals")
        if positive.status == "refuted" and positive.point is not None:
            return Monotonicity(VIOLATED, f"B(d) = {self.text}: B({_pt(positive.point)}) < 0", positive.point, method="intervals")
        return Monotonicity(UNKNOWN, f"B'(d) < 0 on (0, beta) is proved, but not B > 0: {positive.note}", method="intervals")


def _cost(e: Any) -> int:
    """Size of a sympy expression for budgeting: nodes plus integer exponents (expansion work)."""
    total = 0
    stack = [e]
    while stack:
        x = stack.pop()
        total += 1
        if x.is_Pow and x.exp.is_Integer:
            total += abs(int(x.exp))
        stack.extend(x.args)
    return total


def _deg(p: Any) -> int:
    """Degree of a polynomial, 0 for the zero polynomial (sympy gives -oo)."""
    return max(int(p.degree()), 0) if not p.is_zero else 0


def _degree_bound(expr: Any, d: Any) -> int | None:
    """A bound on ``deg P + deg Q`` of a rational function in ``d`` without expanding it."""

    def walk(e: Any) -> tuple[int, int] | None:
        if e == d:
            return 1, 0
        if not e.has(d):
            return 0, 0
        if e.is_Add:
            parts = [walk(a) for a in e.args]
            if any(p is None for p in parts):
                return None
            ps = [p for p in parts if p is not None]
            den = sum(p[1] for p in ps)
            return max(p[0] + den - p[1] for p in ps), den
        if e.is_Mul:
            parts = [walk(a) for a in e.args]
            if any(p is None for p in parts):
                return None
            ps = [p for p in parts if p is not None]
            return sum(p[0] for p in ps), sum(p[1] for p in ps)
        if e.is_Pow and e.exp.is_Integer:
            b = walk(e.base)
            if b is None:
                return None
            n = int(e.exp)
            return (n * b[0], n * b[1]) if n >= 0 else (-n * b[1], -n * b[0])
        return None

    r = walk(expr)
    return None if r is None else r[0] + r[1]
