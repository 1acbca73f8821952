"""The exact checker: every premise of Lemmas V.2, V.3 and V.5 decided for one parameter set.

The bounds are the formulas that :mod:`encapverify.derivations` rebuilds from the paper's
premises, read from the generated cache :mod:`encapverify._formulas` (no CAS on this path).
Comparisons go through :func:`encapverify.exact.decide`: interval arithmetic first, z3 for
ties and near-ties; ``unknown`` never becomes ``holds``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import Any

from encapverify import exact, geometry, premises, readings
from encapverify._formulas import FORMULAS
from encapverify.errors import UsageError
from encapverify.exact import CosPi, Tree, Value
from encapverify.params import Environment, Params, SignalLaw, Target, decimal_places, fmt
from encapverify.premises import PREMISES, SENSOR_GAP_DEG, WORDS, holds, premise
from encapverify.verdict import Verdict

PAPER = {p.id: p.paper for p in PREMISES if p.theory == "paper"}
"""The paper's reference of each premise of the paper, by id (or id prefix): :mod:`encapverify.premises`."""

KIND_SYMBOL = {"robot": "r", "target": "g", "boundary": "e"}

_NOT_WORDS = {">": "does not exceed", ">=": "is below", "<": "is not below", "<=": "exceeds"}
"""``not (quantity R bound)`` in words, for a message."""


@dataclass(frozen=True)
class Compared:
    """What a check decided by comparing two formulas compared: ``quantity <rel> bound`` over
    ``values`` (the file's exact values of the trees' symbols). ``synth`` reads the closed form
    of a binding premise from it."""

    quantity: Tree
    rel: str
    bound: Tree
    values: Mapping[str, Value]

    def text(self) -> str:
        """The relation in plain notation with the values in it."""
        return f"{exact_text(self.quantity, self.values)} {self.rel} {exact_text(self.bound, self.values)}"


@dataclass(frozen=True)
class CheckResult:
    """The verdict on one premise, with its margin and, when violated, the repair."""

    id: str
    paper: str
    verdict: Verdict
    margin: float | None
    message: str
    repair: str | None = None
    method: str = ""
    values: tuple[tuple[str, str], ...] = ()
    witness: Any = field(default=None, compare=False)
    exact: str | None = None
    """The compared relation in closed form with this file's exact values in it
    (``quantity <relation> bound``), for a check decided by comparing two formulas."""
    compared: tuple[Compared, ...] = field(default=(), compare=False, repr=False)
    """Every comparison of two formulas the check made: one for a check decided by comparing two
    formulas (its ``exact``), each of ``model.geometry``'s comparisons of lengths, each target's for
    a check combined over targets, the nearest pair's and each target's nearest robot's for
    ``safety.initial_clearance``, a rectangle's or a disk's clearance for ``corrected.liveness.room``;
    none for a premise decided by its own code."""

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"id": self.id, "paper": self.paper, "verdict": str(self.verdict),
                               "margin": _round(self.margin), "message": self.message}
        if self.repair:
            out["repair"] = self.repair
        if self.method:
            out["method"] = self.method
        if self.values:
            out["values"] = dict(self.values)
        if self.exact:
            out["exact"] = self.exact
        return out

    def _repr_html_(self) -> str:
        from encapverify.display import check_html

        return check_html(self)


@dataclass(frozen=True)
class Derived:
    """Derived quantities of a parameter set, as floats for display (docs/interface.md section 3)."""

    I_safe: dict[str, float | None]
    I_safe_targets: dict[str, float | None]
    d_max_bound: float
    beta_r_min: float
    beta_r_max: float
    n0: dict[str, float | None]
    r_encap_min: dict[str, float]
    exact: dict[str, Any] = field(default_factory=dict)
    """The closed forms of ``d_max_bound``, ``beta_r_min``, ``beta_r_max`` and ``n0`` with this
    file's exact values in them (plain notation: rationals, ``cos(pi/p)``, ``sqrt``, ``acos``)."""

    def to_json(self) -> dict[str, Any]:
        return {
            "I_safe": {k: _round(v) for k, v in self.I_safe.items()},
            "I_safe_targets": {k: _round(v) for k, v in self.I_safe_targets.items()},
            "d_max_bound": _round(self.d_max_bound),
            "beta_r_min": _round(self.beta_r_min),
            "beta_r_max": _round(self.beta_r_max),
            "n0": {k: _round(v) for k, v in self.n0.items()},
            "r_encap_min": {k: _round(v) for k, v in self.r_encap_min.items()},
            "exact": self.exact,
        }


@dataclass(frozen=True)
class FileResult:
    """All checks of one parameter file; ``error`` set (and no checks) on bad input."""

    path: str
    verdict: Verdict | None
    checks: tuple[CheckResult, ...] = ()
    derived: Derived | None = None
    error: str | None = None
    audit: tuple[CheckResult, ...] = ()
    """Premises as corrected by docs/audit.md; they count towards ``verdict`` only when asked."""
    corrected: tuple[CheckResult, ...] = ()
    """The corrected theory's own premises and its open links (docs/theory.md)."""
    theory: str = "paper"
    verdicts: tuple[tuple[str, Verdict], ...] = ()
    """The verdict under each theory: ``paper`` (the paper's premises), ``corrected`` (the paper's,
    the audit's and the corrected theory's premises, and every open link as unknown)."""
    internal: bool = False
    """With ``error``: the check of this file failed by an internal error (a bug), not bad input."""
    scope: tuple[str, ...] = ()
    """With ``--conclusions`` (:func:`scoped`): the corrected theory's conclusions that
    ``scope_verdict`` covers, which ``verdict`` follows under the corrected theory; ``()`` when the
    verdict is the whole theory's (every premise of the paper, the audit and the corrected
    theory, and every open link). ``verdicts`` always holds the whole theories' verdicts."""
    scope_verdict: Verdict | None = None
    controller: str = ""
    """The file's own controller: ``corrected`` (the preset the corrected theory is about, no
    decision option moved), ``corrected, modified`` (options moved away from it) or ``paper``."""

    evidence: Any = field(default=None, compare=False)
    """Quick simulated episodes beside the verdict (:class:`encapverify.evidence.Evidence`,
    ``check --evidence``); never part of the verdict."""

    def to_json(self) -> dict[str, Any]:
        if self.error is not None:
            out_error: dict[str, Any] = {"path": self.path, "verdict": "error", "error": self.error}
            if self.internal:
                out_error["internal"] = True
            return out_error
        assert self.derived is not None
        out: dict[str, Any] = {"path": self.path, "verdict": str(self.verdict), "theory": self.theory,
                               "verdicts": {k: str(v) for k, v in self.verdicts},
                               "scope": ({"conclusions": list(self.scope), "verdict": str(self.scope_verdict)}
                                         if self.scope else None),
                               "controller": self.controller or None,
                               "checks": [c.to_json() for c in self.checks], "derived": self.derived.to_json()}
        if self.audit:
            out["audit"] = [c.to_json() for c in self.audit]
        if self.corrected:
            out["corrected"] = [c.to_json() for c in self.corrected]
        if self.evidence is not None:
            out["evidence"] = self.evidence.to_json()
        return out

    def _repr_html_(self) -> str:
        from encapverify.display import file_html

        return file_html(self)

    def theory_verdict(self, theory: str) -> Verdict | None:
        """The verdict under ``theory`` (``paper`` or ``corrected``; ``None`` for a file that could
        not be checked). Another name is refused (:class:`UsageError`)."""
        from encapverify.theory import THEORIES

        if theory not in THEORIES:
            raise UsageError(f"theory must be one of {', '.join(THEORIES)}, got {theory!r}")
        return dict(self.verdicts).get(theory)

    def by_id(self, check_id: str) -> CheckResult:
        for c in self.checks:
            if c.id == check_id:
                return c
        raise KeyError(check_id)


def _round(x: float | None) -> float | None:
    """A float for JSON: every digit of it (the shortest text that reads back as the same float),
    ``None`` when it is not finite."""
    if x is None or not math.isfinite(x):
        return None
    return float(x)


def exact_text(tree: Tree, values: Mapping[str, Value]) -> str:
    """``tree`` in plain notation with ``values`` in place of its symbols, exactly: rationals as
    ``p/q``, ``cos(q pi)`` as ``cos(pi/p)`` or ``cos(q*pi)``."""
    tag = tree[0]
    if tag == "sym":
        return _value_text(values[tree[1]])
    if tag == "rat":
        return _value_text(Fraction(tree[1], tree[2]))
    if tag == "pi":
        return "pi"
    kids = [exact_text(k, values) for k in tree[1:] if isinstance(k, tuple)]
    if tag == "add":
        return "(" + " + ".join(kids) + ")"
    if tag == "mul":
        return "*".join(kids)
    if tag == "pow":
        return f"{kids[0]}^{tree[2]}" if tree[2] >= 0 else f"{kids[0]}^({tree[2]})"
    return f"{tag}({kids[0]})"  # sqrt, acos


def _value_text(v: Value) -> str:
    if isinstance(v, CosPi):
        q = v.q
        return f"cos(pi/{q.denominator})" if q.numerator == 1 else f"cos({q.numerator}*pi/{q.denominator})"
    f = Fraction(v)  # type: ignore[arg-type]
    return str(f.numerator) if f.denominator == 1 else f"({f.numerator}/{f.denominator})"


# --------------------------------------------------------------------------------------
# Shared values


def half_gap(params: Params) -> CosPi:
    """``cos`` of half the largest sensor gap: ``cos(pi/p)`` when symmetric. Eqs. 6, 10, 17."""
    r = params.robot
    if r.symmetric:
        return exact.cos_of(Fraction(1, r.p))  # half of 360/p degrees is pi/p
    return exact.cos_of(r.half_max_gap_deg() / 180)


def env_for(params: Params, r_s: Fraction, R: Fraction | None = None) -> dict[str, Value]:
    r = params.robot
    env: dict[str, Value] = {"r_r": r.radius, "r_s": r_s, "c": half_gap(params), "d_max": r.d_max, "beta_r": r.beta}
    if R is not None:
        env["R"] = R
    return env


def _decimals(value: float, digits: int) -> int:
    """``digits``, or for a bound so small that ``digits`` decimals would show fewer than three of its
    significant digits (below ``10^(2 - digits)``), the decimals that show ``digits`` of them."""
    if value == 0 or not math.isfinite(value) or abs(value) >= 10.0 ** (2 - digits):
        return digits
    return digits - 1 - math.floor(math.log10(abs(value)))


def _fixed(n: int, digits: int) -> str:
    """``n / 10^digits`` as a decimal with ``digits`` decimals, exactly (a double would round a large one)."""
    whole, frac = divmod(abs(n), 10**digits)
    return ("-" if n < 0 else "") + f"{whole}." + f"{frac:0{digits}d}"


def closer_text(d2: Fraction, limit: Fraction) -> str:
    """The distance ``sqrt(d2)``, below ``limit``, for a message: exactly when it is rational, else
    correctly rounded to the fewest significant digits (five at least) that keep it visibly below
    ``limit`` ("1.2999999999 apart, closer than 1.3", not "1.3 apart")."""
    a, b = math.isqrt(d2.numerator), math.isqrt(d2.denominator)
    if a * a == d2.numerator and b * b == d2.denominator:
        return fmt(Fraction(a, b))
    for digits in (*range(5, 18), 25, 40, 60, 100, 200):
        shown = _sqrt_rounded(d2, digits)
        if shown < limit:
            return fmt(shown)
    return f"just under {fmt(limit)} (nearer it than 1 part in 10^199)"


def _sqrt_rounded(q: Fraction, digits: int) -> Fraction:
    """``sqrt(q)`` (``q > 0``) rounded to nearest at ``digits`` significant digits, exactly: the floor of
    ``sqrt(q) 10^k`` is ``isqrt(floor(q 10^(2k)))``, and the half-way test is done in rationals."""
    k = digits - 1 - math.floor(math.log10(q) / 2)   # a first guess at the scale, corrected below
    while True:
        scaled = q * Fraction(10) ** (2 * k)
        m = math.isqrt(scaled.numerator // scaled.denominator)
        if m >= 10**digits:
            k -= 1
        elif m < 10 ** (digits - 1):
            k += 1
        else:
            break
    if Fraction(2 * m + 1, 2) ** 2 <= scaled:   # at or past half-way: round up (a tie cannot occur, sqrt(q) is irrational)
        m += 1
    return Fraction(m) / Fraction(10) ** k


def _shown(x: float, digits: int = 5) -> str:
    """A float for display with ``digits`` decimals, more for a small one (:func:`_decimals`), and no more than
    the 15 significant digits a double holds for a large one."""
    places = _decimals(x, digits)
    if math.isfinite(x) and abs(x) >= 1:
        places = max(0, min(places, 15 - len(str(int(abs(x))))))
    return format(x, f".{places}f")


def bound_text(tree: Tree, env: dict[str, Value] | exact.Env, direction: str, digits: int = 5) -> str:
    """A bound to ``digits`` decimals (more for a bound below ``10^(2 - digits)``: :func:`_decimals`),
    rounded to nearest (an exact tie of a rational bound upwards), as users read it.

    Where the rounded decimal falls on the infeasible side of the exact bound, the text adds
    the nearest decimal on the feasible side: ``"0.45116 (0.45115 holds)"``. ``direction`` is
    ``"upper"`` for a bound the parameter must stay below and ``"lower"`` for one it must
    exceed. A rational bound whose decimal terminates is printed exactly, every digit kept.
    """
    ev = env if isinstance(env, exact.Env) else exact.Env(env)
    values = ev.values
    if _is_rational(tree, values):
        # no roots, no cosines: the bound is a fraction, and the decimal is placed exactly
        q = exact.evaluate_rational(tree, values)
        if decimal_places(q.denominator) is not None:   # a terminating decimal: printed exactly
            return fmt(q)
        digits = _decimals(float(q), digits)
        scale = 10**digits
        n = math.floor(q * scale + Fraction(1, 2))  # to nearest, a tie upwards
        above, below = Fraction(n, scale) >= q, Fraction(n, scale) <= q
        safe_upper, safe_lower = math.ceil(q * scale) - 1, math.floor(q * scale) + 1
    else:
        try:
            lo_f, hi_f = ev.fast(tree)
        except (exact.DomainError, OverflowError, ValueError):
            iv = exact.evaluate(tree, values, 96)
            lo_f, hi_f = float(iv.lo), float(iv.hi)
        exact_iv: exact.Interval | None = None

        def enclosure() -> exact.Interval:
            nonlocal exact_iv
            if exact_iv is None:
                exact_iv = exact.evaluate(tree, values, 160)
            return exact_iv

        mid = (lo_f + hi_f) / 2
        if _decimals(mid, digits) != digits:   # small, or float noise about an exact 0: the exact value decides
            mid = _point(enclosure())
        digits = _decimals(mid, digits)
        scale = 10**digits
        where = mid * scale
        slack = (hi_f - lo_f) * scale + 16 * abs(where) * 2.0**-52 + 1e-9   # how far the float position may be off
        if exact_iv is None and abs(where) < 2.0**50 and abs(where - math.floor(where) - 0.5) > slack:
            n = round(where)
        else:   # beyond a double's integers, or near a half-way point: placed from the exact enclosure
            iv = enclosure()
            n = math.floor((iv.lo + iv.hi) / 2 * scale + Fraction(1, 2))
        # which side of the exact bound the decimal n / scale lies on, decided in floats when
        # the enclosure is clear of it, exactly otherwise
        x = n / scale
        gap = 4 * (abs(x) + 1) * 2.0**-52
        if exact_iv is None and x - gap > hi_f:
            above, below = True, False
        elif exact_iv is None and x + gap < lo_f:
            above, below = False, True
        else:
            iv = enclosure()
            above, below = Fraction(n, scale) >= iv.lo, Fraction(n, scale) <= iv.hi
            s = _exact_sign(tree, values, Fraction(n, scale)) if above and below else None
            if s == 0:  # the decimal is the bound: a rational bound reached through roots is printed exactly
                return fmt(Fraction(n, scale))
            if s is not None:
                above, below = s > 0, s < 0
        # the nearest decimal on the feasible side, from the exact enclosure (needed only for the note)
        safe_upper = math.ceil(enclosure().lo * scale) - 1 if direction == "upper" and above else 0
        safe_lower = math.floor(enclosure().hi * scale) + 1 if direction == "lower" and below else 0
    text = _fixed(n, digits)
    if direction == "upper" and above:
        return f"{text} ({_fixed(safe_upper, digits)} holds)"
    if direction == "lower" and below:
        return f"{text} ({_fixed(safe_lower, digits)} holds)"
    return text


def _exact_sign(tree: Tree, values: Mapping[str, Value], x: Fraction) -> int | None:
    """The exact sign of ``x - tree`` over ``values`` (sympy: an algebraic number's minimal
    polynomial), or None when sympy cannot decide it (both sides are then kept possible)."""
    import sympy as sp

    from encapverify.derivations import sympy_from_tree, sympy_value
    from encapverify.proofs import EvalError, sign

    value = sympy_from_tree(tree, {k: sympy_value(v) for k, v in values.items()})
    try:
        return sign(sp.Rational(x.numerator, x.denominator) - value)
    except EvalError:  # pragma: no cover - sympy found no minimal polynomial
        return None


def declared_bound(check_id: str, env: exact.Env) -> tuple[premises.Premise, Tree, str]:
    """The declaration of ``check_id``, its bound's tree and that bound as users read it."""
    decl = premise(check_id)
    tree = decl.tree()
    return decl, tree, bound_text(tree, env, decl.direction)


def _is_rational(tree: Tree, env: Mapping[str, Value]) -> bool:
    """Whether ``tree`` over ``env`` is a rational function of rationals (no roots, no pi, no
    cosines), so its value is computed exactly."""
    irrational_ops, symbols = _tree_shape(tree)
    return not irrational_ops and not any(isinstance(env[n], CosPi) for n in symbols)


def _shape(tree: Tree) -> tuple[bool, frozenset[str]]:
    op = tree[0]
    if op == "sym":
        return False, frozenset((tree[1],))
    parts = [_shape(t) for t in tree[1:] if isinstance(t, tuple)]
    return (op in ("sqrt", "acos", "pi") or any(p[0] for p in parts),
            frozenset().union(*(p[1] for p in parts)))


_tree_shape: exact.IdentityMemo[Tree, tuple[bool, frozenset[str]]] = exact.IdentityMemo(_shape, 1024)


def safe_note(text: str) -> str:
    """``"; 0.45115 holds"`` when the rounded bound needs it, else ``""``."""
    if " (" not in text:
        return ""
    return "; " + text.split(" (", 1)[1].rstrip(")")


def bound_value(text: str) -> str:
    """The rounded number of a :func:`bound_text`, without the feasible-side note."""
    return text.split(" ", 1)[0]


def feasible_value(text: str) -> str:
    """The number of a :func:`bound_text` that meets the bound: the rounded one, or the note's
    nearest decimal on the feasible side when the rounded one does not (for "to X or less")."""
    note = safe_note(text)
    return note[2:].split(" ", 1)[0] if note else bound_value(text)


def _unshrunk_root(tree: Tree) -> Tree:
    """``sqrt(B) / (1 - FLOAT_ALLOWANCE)``: the ``beta`` at which ``(beta (1 - FLOAT_ALLOWANCE))^2 = B``."""
    a = premises.FLOAT_ALLOWANCE
    return ("mul", ("rat", a.denominator, a.denominator - a.numerator), ("sqrt", tree))


FLOAT_RATIO = (Fraction(1, 10**5), Fraction(600))
"""The range of ``beta / scale`` over which an exponential law is positive in doubles below ``beta
(1 - 10^-6)`` and ``B_inverse`` recovers a distance to within ``6e-12`` of ``beta`` (measured over the
range; docs/theory.md), far inside the certificates' ``1e-9`` while ``beta`` is at most
:data:`FLOAT_SCALE_EXPONENTIAL` safe distances."""
FLOAT_WALL_GAP = Fraction(1, 100)
"""``corrected.signal.float_reach.boundary``: with a linear or exponential boundary law every sensor
stays at least ``beta_e / 100`` from the boundary (``r_e^safe - r_r``). Nearer, the law's reading is
nearly flat and its inversion in doubles overshoots the sensor's distance: by up to ``8.6e-5 beta_e``
within ``1e-11 beta_e`` of a straight wall, and by at most ``4.1e-11 beta_e`` (an exponential law of
``beta / scale = 10^-5``; below ``5e-13 beta_e`` for the others) at ``beta_e / 100`` and beyond, where a
disk's readings err on the safe side (docs/theory.md)."""
FLOAT_SCALE = Fraction(10**3)
"""``corrected.signal.float_reach``: each ``beta_s`` at most this many times ``r_s^safe``."""
FLOAT_SCALE_EXPONENTIAL = Fraction(10)
"""``corrected.signal.float_reach``: an exponential law's ``beta_s`` at most this many times ``r_s^safe``
(its inversion in doubles is accurate to about ``6e-12 beta``)."""
FLOAT_EXTENT = Fraction(10**5)
"""``corrected.arena.float_extent``: every coordinate at most this many times the smallest of ``d_max``
and the safe distances."""


def _root_margin(m: float | None, beta: Fraction, tree: Tree, env: exact.Env) -> float | None:
    """``beta - sqrt(B)`` from the decision's signed slack ``m = beta^2 - B``: ``m / (beta + sqrt(B))``,
    so its sign is the exact decision's, never a float difference's near a tie."""
    return None if m is None else m / (float(beta) + _fl(("sqrt", tree), env))


def _agree(x: float, m: float | None) -> float:
    """A margin ``x`` shown in the units of the parameter, unless its float sign contradicts the
    exact decision's signed slack ``m`` (near a tie): then ``m`` itself."""
    if m is None or (m > 0) == (x > 0) and (m == 0) == (x == 0):
        return x
    return m


def ring_room(spacing: Fraction, radius: Fraction) -> float | None:
    """How many robots fit evenly spaced on a circle of ``radius``, neighbours ``spacing`` apart, as a real number:
    ``2 pi / acos(1 - spacing^2 / (2 radius^2)) = pi / asin(spacing / (2 radius))``, the second form computed, whose
    doubles keep their digits for large radii (the first loses them to cancellation); ``None`` when ``spacing >
    2 radius`` (one robot fits). For display and as the start of an exact search (:func:`largest_count`)."""
    half = Fraction(spacing) / (2 * Fraction(radius))
    return None if half > 1 else math.pi / math.asin(float(half))


def ring_slack(spacing: Fraction, radius: Fraction, k: int) -> float:
    """``room - k`` with :func:`ring_room`'s ``room`` (defined: ``spacing <= 2 radius``), to double precision even
    where the two nearly cancel: computed as ``(pi - k asin(h)) / asin(h)``, ``h = spacing / (2 radius)``, with
    ``asin`` evaluated where it is well conditioned, from 30 digits beyond ``k``'s and at twice the digits while the
    difference is not known to 20 (up to about 1000). Its sign is the exact decision's except at a tie (0 here),
    where :func:`_agree` takes over."""
    import mpmath

    half = Fraction(spacing) / (2 * Fraction(radius))
    if half > 1:
        raise ValueError(f"no ring: spacing {spacing} is more than twice the radius {radius}")

    def mp(x: Fraction) -> Any:
        return mpmath.mpf(x.numerator) / x.denominator

    dps = len(str(k)) + 30
    while True:
        with mpmath.workdps(dps):
            # asin(h) for h near 1 from 1 - h, exact: asin(h) = pi/2 - 2 asin(sqrt((1 - h)/2)), whose
            # argument is at most 1/2, so asin is well conditioned wherever it is evaluated
            angle = mpmath.asin(mp(half)) if half <= Fraction(1, 2) else \
                mpmath.pi / 2 - 2 * mpmath.asin(mpmath.sqrt(mp((1 - half) / 2)))
            diff = (mpmath.pi - k * angle) / angle
            if diff == 0 or mpmath.log10(abs(diff)) > len(str(k)) + 20 - dps or dps > 1000:
                return float(diff)
        dps *= 2


def room_margin(spacing: Fraction, radius: Fraction, k: int) -> Callable[[float | None], float | None]:
    """The margin a decision of ``k`` robots on a circle reports (its ``margin`` argument): the room minus ``k``
    (:func:`ring_slack`, agreeing with the exact decision's sign), or None where one robot fits."""
    return lambda m: None if spacing > 2 * radius else _agree(ring_slack(spacing, radius, k), m)


def largest_count(fits: Callable[[int], bool], guess: float | None) -> int:
    """The largest ``k >= 1`` with ``fits(k)``, for a ``fits`` that holds up to some count and fails beyond, searched
    from ``guess`` (exact decisions, one per count passed)."""
    k = 1 if guess is None or not math.isfinite(guess) else max(1, math.floor(guess))
    while k > 1 and not fits(k):
        k -= 1
    while fits(k + 1):
        k += 1
    return k


def least_count(fits: Callable[[int], bool], guess: float) -> int:
    """The smallest ``k >= 1`` with ``fits(k)``, for a ``fits`` that fails up to some count and holds beyond, searched
    from ``guess`` (exact decisions, one per count passed): a bound rounded up to a grid, ``k`` grid steps."""
    k = max(1, math.ceil(guess))
    while not fits(k):
        k += 1
    while k > 1 and fits(k - 1):
        k -= 1
    return k


def grid_edge(fits: Callable[[Fraction], bool], guess: float, least: bool) -> tuple[int, int]:
    """The least (``least``) or greatest value that ``fits`` on a grid of five decimals, or of five significant
    digits for a small ``guess`` (:func:`_decimals`), searched exactly from the float ``guess``: ``(q, d)`` for
    the value ``q / 10^d``."""
    d = _decimals(guess, 5)
    search = least_count if least else largest_count
    return search(lambda q: fits(Fraction(q, 10**d)), guess * 10**d), d


def _point(iv: exact.Interval) -> float:
    """The value shown for an exact enclosure: 0 when it holds 0 (an exact 0 reads as noise in doubles), else
    its midpoint."""
    return 0.0 if iv.lo <= 0 <= iv.hi else float((iv.lo + iv.hi) / 2)


def _fl(tree: Tree, env: dict[str, Value] | exact.Env) -> float:
    """Float value of a formula for display; ``nan`` outside its domain or range. Where the float enclosure
    holds 0, it cannot tell an exact 0 from a tiny value, and a 160-bit enclosure decides (:func:`_point`)."""
    ev = env if isinstance(env, exact.Env) else exact.Env(env)
    try:
        lo, hi = ev.fast(tree)
        if not lo <= 0 <= hi:
            return (lo + hi) / 2
        return _point(exact.evaluate(tree, ev.values, 160))
    except (exact.DomainError, OverflowError, ValueError, ZeroDivisionError):
        pass
    try:
        return exact.evaluate_float(tree, ev.values)
    except (exact.DomainError, OverflowError, ValueError, ZeroDivisionError):
        return math.nan


def cos_text(params: Params) -> str:
    """``cos(pi/8)``, or ``cos(40 deg)`` (half the largest gap) for asymmetric sensors."""
    if params.robot.symmetric:
        return f"cos(pi/{params.robot.p})"
    return f"cos({fmt(params.robot.half_max_gap_deg())} deg)"


def p_text(params: Params) -> str:
    if params.robot.symmetric:
        return f"p = {params.robot.p}"
    return f"p = {params.robot.p} asymmetric, half the largest gap = {fmt(params.robot.half_max_gap_deg())} deg"


# --------------------------------------------------------------------------------------
# The checks


def check_params(params: Params, *, timeout: float = 10.0, audit: bool = False, theory: str = "paper",
                 progress: Progress | None = None) -> FileResult:
    """Decide every premise of docs/interface.md section 2 for ``params``.

    Also decides the corrected premises of docs/audit.md (ids ``audit.*``); with ``audit`` they
    count towards the verdict, otherwise they are reported beside it. And the corrected theory
    (docs/theory.md, :mod:`encapverify.theory`): its premises (ids ``corrected.*``) and its open
    links; ``theory`` says which theory's verdict is ``verdict``; both are in ``verdicts``.

    ``timeout`` sets the work each solver may do (:mod:`encapverify.exact`,
    :mod:`encapverify.assumption3`); ``progress``, when given, is told the plan and each check as
    it is decided, so that a decision stopped from outside can still say what it decided.
    """
    from encapverify import theory as th

    if theory not in th.THEORIES:
        raise ValueError(f"theory must be one of {', '.join(th.THEORIES)}, got {theory!r}")
    ctx = _Context(params, timeout)
    steps = _steps(ctx, params, th.open_conclusions())
    if progress is not None:
        progress.plan = [(section, cid) for section, cid, _ in steps]
        progress.controller = controller_text(params)
    done: dict[str, list[CheckResult]] = {"checks": [], "audit": [], "corrected": []}
    for section, cid, step in steps:
        if progress is not None:
            progress.current = cid
        res = step()
        done[section].append(res)
        if progress is not None:
            progress.done.append((section, res))
    if progress is not None:
        progress.current = "derived"
    out = _file_result(params.path, done["checks"], done["audit"], done["corrected"], ctx.derived(), theory, audit)
    return replace(out, controller=controller_text(params))


def controller_text(params: Params) -> str:
    """:attr:`FileResult.controller` of ``params``: ``corrected`` when every decision option is at
    the corrected preset's value, else ``corrected, modified`` (the corrected preset named, options
    moved) or the preset named."""
    from encapverify.params import theorem_gap

    if not any(g.startswith("controller.") for g in theorem_gap(params)):
        return "corrected"
    return "corrected, modified" if params.controller.preset == "corrected" else params.controller.preset


def _steps(ctx: _Context, params: Params, open_links: Sequence[Any]) -> list[tuple[str, str, Callable[[], CheckResult]]]:
    """Every check of a file in the order of docs/interface.md section 2: ``(section, id, how)``,
    the section being ``checks`` (the paper's), ``audit`` or ``corrected``."""
    out: list[tuple[str, str, Callable[[], CheckResult]]] = [
        ("checks", "model.geometry", ctx.geometry),
        ("checks", "assumption1.target_separation", ctx.target_separation)]
    out += [("checks", f"assumption3.monotone.{kind}", functools.partial(ctx.monotone, kind)) for kind in ("robot", "target", "boundary")]
    out.append(("checks", "problem.robot_count", ctx.robot_count))
    out += [("checks", f"safety.influence.{kind}", functools.partial(ctx.influence, kind)) for kind in ("robot", "target", "boundary")]
    out += [("checks", "safety.initial_clearance", ctx.initial_clearance), ("checks", "deadlock.placement", ctx.placement),
            ("checks", "deadlock.beta_r_lower", ctx.beta_r_lower), ("checks", "deadlock.beta_r_upper", ctx.beta_r_upper),
            ("checks", "deadlock.d_max", ctx.d_max), ("checks", "deadlock.sensor_count", ctx.sensor_count)]
    out += [("checks", f"liveness.capacity.{t.name}", functools.partial(ctx.capacity, t)) for t in params.targets]
    out += [("checks", f"liveness.annulus.{t.name}", functools.partial(ctx.annulus, t)) for t in params.targets]
    for t in params.targets:
        out.append(("audit", f"audit.liveness.annulus.{t.name}", functools.partial(ctx.audit_annulus, t)))
        out.append(("audit", f"audit.liveness.capacity.{t.name}", functools.partial(ctx.audit_capacity, t)))
    out.append(("corrected", "corrected.model", ctx.corrected_model))
    out += [("corrected", f"corrected.signal.float_reach.{kind}", functools.partial(ctx.float_reach, kind)) for kind in ("robot", "target", "boundary")]
    out.append(("corrected", "corrected.arena.float_extent", ctx.float_extent))
    out += [("corrected", "corrected.certificate.free_step", ctx.free_step), ("corrected", "corrected.boundary.reading", ctx.boundary_reading),
            ("corrected", "corrected.boundary.free_step", ctx.boundary_free_step)]
    out += [("corrected", f"corrected.target.free_step.{t.name}", functools.partial(ctx.target_free_step, t)) for t in params.targets]
    out.append(("corrected", "corrected.sensors.float_gap", ctx.sensor_gap))
    out += [("corrected", "corrected.deadlock.sensors", ctx.pair_sensors), ("corrected", "corrected.deadlock.step", ctx.pair_step),
            ("corrected", "corrected.deadlock.step_floor", ctx.pair_floor), ("corrected", "corrected.deadlock.sensor_margin", ctx.pair_sensor_margin),
            ("corrected", "corrected.deadlock.halfplane", ctx.halfplane), ("corrected", "corrected.deadlock.halfplane_random", ctx.halfplane_random),
            ("corrected", "corrected.boundary.below_threshold", ctx.boundary_below)]
    out += [("corrected", f"corrected.target.below_threshold.{t.name}", functools.partial(ctx.target_below, t)) for t in params.targets]
    out.append(("corrected", "corrected.target.threshold_scale", ctx.threshold_scale_one))
    out.append(("corrected", "corrected.deadlock.corridor", ctx.corridor))
    out += [("corrected", f"corrected.liveness.room.{t.name}", functools.partial(ctx.liveness_room, t)) for t in params.targets]
    out += [("corrected", f"corrected.liveness.ring.{t.name}", functools.partial(ctx.liveness_ring, t)) for t in params.targets]
    out += [("corrected", f"corrected.open.{c.id}", functools.partial(ctx.open_link, c)) for c in open_links]
    return out


def _file_result(path: str, checks: Sequence[CheckResult], extra: Sequence[CheckResult], corrected: Sequence[CheckResult],
                 derived: Derived, theory: str, audit: bool) -> FileResult:
    paper_verdict = Verdict.worst(c.verdict for c in checks)
    corrected_verdict = Verdict.worst(c.verdict for c in (*checks, *extra, *corrected))
    if theory == "corrected":
        verdict = corrected_verdict
    else:
        verdict = Verdict.worst(c.verdict for c in ((*checks, *extra) if audit else checks))
    return FileResult(path, verdict, tuple(checks), derived, audit=tuple(extra), corrected=tuple(corrected),
                      theory=theory, verdicts=(("paper", paper_verdict), ("corrected", corrected_verdict)))


def scoped(r: FileResult, conclusions: Sequence[str]) -> FileResult:
    """``r`` with its corrected verdict restricted to the theorems ``conclusions`` names
    (conclusion ids of :data:`encapverify.theory.CONCLUSIONS`, or ``safety`` for the three safety
    theorems; :func:`encapverify.theory.resolve`): ``scope_verdict``, the worst verdict over the
    premises those theorems declare and their open links, which ``verdict`` follows when ``r``'s
    theory is ``corrected``. Every check is still reported, and ``verdicts`` keeps both whole
    theories' verdicts. A file that could not be checked is returned as it is."""
    from encapverify import theory as th

    chosen = th.resolve(conclusions)
    if r.error is not None or r.verdict is None:
        return r
    out = replace(r, scope=tuple(c.id for c in chosen))
    mine = Verdict.worst(c.verdict for c in (*r.checks, *r.audit, *r.corrected) if counted_by_scope(out, c.id))
    return replace(out, verdict=mine if r.theory == "corrected" else r.verdict, scope_verdict=mine)


def counted_by_scope(r: FileResult, check_id: str) -> bool:
    """Whether the corrected verdict of ``r`` counts the check ``check_id``: every check when
    ``r`` is not scoped; else the chosen theorems' premises and open links, and ``parameters``
    (the one entry of a decision stopped before the file was read)."""
    if not r.scope or check_id == "parameters":
        return True
    from encapverify import theory as th

    return th.covers(th.resolve(r.scope), check_id)


@dataclass
class Progress:
    """How far a decision has come: the checks planned (``(section, id)``, once the file is
    read), those decided so far, and the one under way."""

    plan: list[tuple[str, str]] | None = None
    done: list[tuple[str, CheckResult]] = field(default_factory=list)
    current: str | None = None
    controller: str = ""
    """The file's own controller (:func:`controller_text`), once the file is read."""


def undecided_result(path: str, progress: Progress, why: str, repair: str, theory: str = "paper", audit: bool = False) -> FileResult:
    """The result of a decision stopped before it finished (``why``: the bound that was reached):
    the checks decided keep their verdicts, every other planned check is ``unknown`` saying
    ``why``; without a plan (the file was not yet read), one ``unknown`` entry ``parameters``
    says ``why``."""
    nan = math.nan
    derived = Derived({}, {}, nan, nan, nan, {}, {})
    if progress.plan is None:
        c = CheckResult("parameters", "--timeout", Verdict.UNKNOWN, None, f"not decided: {why}", repair, "not decided (bound reached)")
        return FileResult(path, Verdict.UNKNOWN, (c,), derived, theory=theory,
                          verdicts=(("paper", Verdict.UNKNOWN), ("corrected", Verdict.UNKNOWN)))
    decided = {res.id: replace(res, witness=None) for _, res in progress.done}
    sections: dict[str, list[CheckResult]] = {"checks": [], "audit": [], "corrected": []}
    for section, cid in progress.plan:
        res = decided.get(cid)
        if res is None:
            when = "while this premise was being decided" if cid == progress.current else "before this premise was reached"
            paper = "docs/theory.md" if cid.startswith("corrected.open.") else premise(cid).paper
            res = CheckResult(cid, paper, Verdict.UNKNOWN, None, f"not decided: {why} {when}", repair, "not decided (bound reached)")
        sections[section].append(res)
    out = _file_result(path, sections["checks"], sections["audit"], sections["corrected"], derived, theory, audit)
    return replace(out, controller=progress.controller)


class _Context:
    def __init__(self, params: Params, timeout: float):
        self.p = params
        self.timeout = timeout
        self.z3 = exact.Z3Budget(timeout)  # shared by the file's decisions, in their fixed order
        self.robot = params.robot
        self._envs: dict[tuple[int, int], exact.Env] = {}
        self._base: dict[str, tuple[float, float]] = {}
        self._base_values: dict[str, Value] = {}
        self._n0: dict[str, float | None] = {}

    def env(self, r_s: Fraction, R: Fraction | None = None) -> exact.Env:
        """:func:`env_for` as an :class:`exact.Env`, one per pair of values (so each formula is
        evaluated once per file). Keyed by identity: the values are the parameter set's own."""
        key = (id(r_s), id(R))
        hit = self._envs.get(key)
        if hit is None:
            if not self._envs:
                self._base_values = env_for(self.p, r_s)
                self._base = exact.float_env(self._base_values)
            values, floats = dict(self._base_values), dict(self._base)
            values["r_s"], floats["r_s"] = r_s, exact.enclosure(r_s)
            if R is not None:
                values["R"], floats["R"] = R, exact.enclosure(R)
            hit = self._envs[key] = exact.Env(values, floats)
        return hit

    # -- helpers -----------------------------------------------------------------------

    def decide(self, check_id: str, quantity: Tree, bound: Tree, env: exact.Env | Mapping[str, Value],
               message: Callable[[bool], str], repair: Callable[[], str], values: Sequence[tuple[str, str]] = (),
               margin: Callable[[float | None], float | None] | None = None) -> CheckResult:
        """The check ``quantity <relation> bound``, with the relation and the reference of the
        premise declared for ``check_id`` (:mod:`encapverify.premises`); ``margin`` maps the
        decision's margin to the one reported."""
        decl = premise(check_id)
        d = exact.decide(quantity, decl.rel, bound, env, timeout=self.timeout, budget=self.z3)
        paper = decl.paper
        ok = d.verdict == Verdict.HOLDS
        rep = None if ok else repair()
        msg = message(ok)
        if d.verdict == Verdict.UNKNOWN:
            msg += f" (undecided: {d.method})"
        m = d.margin if margin is None else margin(d.margin)
        compared = Compared(quantity, decl.rel, bound, env.values if isinstance(env, exact.Env) else env)
        return CheckResult(check_id, paper, d.verdict, m, msg, rep, d.method, tuple(values), exact=compared.text(),
                           compared=(compared,))

    def simple(self, check_id: str, ok: bool, margin: float | None, message: str, repair: str | None,
               method: str = "exact (rational arithmetic)", witness: Any = None, verdict: Verdict | None = None) -> CheckResult:
        v = verdict if verdict is not None else (Verdict.HOLDS if ok else Verdict.VIOLATED)
        paper = premise(check_id).paper
        return CheckResult(check_id, paper, v, margin, message, None if v == Verdict.HOLDS else repair, method, (), witness)

    def source(self, kind: str, t: Target | None = None) -> tuple[Fraction, Fraction, SignalLaw]:
        return self.p.source(kind, t)

    # -- Sec. II ----------------------------------------------------------------------

    def geometry(self) -> CheckResult:
        p, r = self.p, self.robot
        env = p.environment
        problems: list[str] = []
        fixes: list[str] = []
        compared: list[Compared] = []  # every comparison of lengths, holding or not

        def need(quantity: Tree, rel: str, bound: Tree, values: dict[str, Value], problem: str, fix: str) -> None:
            compared.append(Compared(quantity, rel, bound, values))
            if not holds(exact.evaluate_rational(quantity, values), rel, exact.evaluate_rational(bound, values)):
                problems.append(problem)
                fixes.append(fix)

        if env.shape == "polygon":
            why = geometry.polygon_problem(env.vertices)
            if why:
                problems.append(f"environment.vertices: {why}")
                fixes.append(geometry.polygon_repair(env.vertices))
        twice: Tree = ("mul", ("rat", 2, 1), ("sym", "r_r"))
        need(("sym", "r_s"), ">=", twice, {"r_s": r.r_safe, "r_r": r.radius},
             f"robot.r_safe = {fmt(r.r_safe)} < 2 r_r = {fmt(2 * r.radius)}",
             f"robot.r_safe = {fmt(r.r_safe)} must be >= 2 r_r = {fmt(2 * r.radius)}")
        need(("sym", "r_s"), ">=", ("sym", "r_r"), {"r_s": env.r_safe, "r_r": r.radius},
             f"environment.r_safe = {fmt(env.r_safe)} < r_r = {fmt(r.radius)}",
             f"environment.r_safe = {fmt(env.r_safe)} must be >= r_r = {fmt(r.radius)}")
        polygon_ok = not (env.shape == "polygon" and problems and problems[0].startswith("environment.vertices"))
        for t in p.targets:
            need(("sym", "r_s"), ">=", ("add", ("sym", "r_g"), ("sym", "r_r")), {"r_s": t.r_safe, "r_g": t.radius, "r_r": r.radius},
                 f"target {t.name}: r_safe = {fmt(t.r_safe)} < r_g + r_r = {fmt(t.radius + r.radius)}",
                 f"target {t.name}: r_safe = {fmt(t.r_safe)} must be >= r_g + r_r = {fmt(t.radius + r.radius)}")
            need(("sym", "R"), ">", ("sym", "r_s"), {"R": t.r_encap, "r_s": t.r_safe},
                 f"target {t.name}: r_encap = {fmt(t.r_encap)} <= r_safe = {fmt(t.r_safe)} (the annulus is empty)",
                 f"target {t.name}: r_encap must be > r_safe = {fmt(t.r_safe)}")
            compared.extend(_clearance_compared(env, t.center, ("sym", "R"), {"R": t.r_encap}))
            if polygon_ok and not geometry.clearance_at_least(env, t.center, t.r_encap):
                at = f"({fmt(t.center[0])}, {fmt(t.center[1])})"
                if not geometry.clearance_at_least(env, t.center, Fraction(0)):
                    problems.append(f"target {t.name} at {at}: its centre lies outside the environment")
                    fixes.append(f"move target {t.name} inside the environment, at least r_encap = {fmt(t.r_encap)} "
                                 "from the boundary")
                else:
                    problems.append(f"target {t.name} at {at}: its annulus (radius r_encap = {fmt(t.r_encap)}) is not inside the environment")
                    fixes.append(f"move target {t.name} at least r_encap = {fmt(t.r_encap)} from the boundary")
        if problems:
            return replace(self.simple("model.geometry", False, None, "; ".join(problems), "; ".join(fixes)),
                           compared=tuple(compared))
        shape = {"rectangle": "rectangle", "disk": "disk", "polygon": f"convex polygon with {len(env.vertices)} vertices"}[env.shape]
        return replace(self.simple("model.geometry", True, None,
                                   f"{shape}; every annulus inside; r_r^safe >= 2 r_r, r_g^safe >= r_g + r_r, r_e^safe >= r_r", None),
                       compared=tuple(compared))

    def target_separation(self) -> CheckResult:
        ts, rr = self.p.targets, self.robot.radius
        rel = premise("assumption1.target_separation").rel
        if len(ts) < 2:
            return self.simple("assumption1.target_separation", True, None, "one target: holds vacuously", None)
        worst: tuple[float, str, str] | None = None
        bad: list[str] = []
        # only pairs closer than the largest beta_g + beta_g' + 2 r_r can fail, and the smallest
        # margin is among the pairs closer than that plus the smallest margin found: pairs are
        # compared within a radius grown until it covers both (a grid: near-linear, not quadratic)
        centers = [t.center for t in ts]
        largest = 2 * max(t.beta for t in ts) + 2 * rr
        radius = largest
        while True:
            pairs, complete = geometry.pairs_within(centers, radius)
            if not complete:
                return self.simple("assumption1.target_separation", False, None,
                                   f"not decided: more than 200,000 pairs of targets lie within {fmt(radius)} of each other",
                                   "spread the targets out", "not decided (too many close pairs)", verdict=Verdict.UNKNOWN)
            worst, bad = None, []
            for i, j, d2 in pairs:
                a, b = ts[i], ts[j]
                need = a.beta + b.beta + 2 * rr
                margin = math.sqrt(float(d2)) - float(need)
                if worst is None or margin < worst[0]:
                    worst = (margin, a.name, b.name)
                if not holds(d2, rel, need * need):  # both sides >= 0: compare the squares
                    bad.append(f"{a.name} and {b.name} are {math.sqrt(float(d2)):.5g} apart; they must be {WORDS[rel]} beta_g + beta_g' + 2 r_r = {fmt(need)} apart")
            if worst is not None and float(radius) >= float(largest) + worst[0]:
                break
            grown = Fraction(float(largest) + worst[0]) if worst is not None else 2 * radius
            radius = max(2 * radius, grown)
        assert worst is not None
        if bad:
            return self.simple("assumption1.target_separation", False, worst[0], "; ".join(bad), "move the targets apart: " + "; ".join(bad))
        return self.simple("assumption1.target_separation", True, worst[0],
                           f"closest pair {worst[1]}, {worst[2]} is {worst[0]:.5g} beyond beta_g + beta_g' + 2 r_r", None)

    # -- Assumption 3 -----------------------------------------------------------------

    def _monotone(self, law: SignalLaw, beta: Fraction) -> Any:
        return _monotone_memo(law, beta, self.timeout)

    def _laws(self, kind: str) -> list[tuple[str, SignalLaw, Fraction]]:
        if kind == "target":
            return [(f"target {t.name}", t.signal, t.beta) for t in self.p.targets]
        _, beta, law = self.source(kind)
        return [(kind, law, beta)]

    def monotone(self, kind: str) -> CheckResult:
        cid = f"assumption3.monotone.{kind}"
        results = []
        seen: set[tuple[Any, ...]] = set()
        for who, law, beta in self._laws(kind):
            key = (_law_key(law), beta.numerator, beta.denominator)
            if key in seen:  # the same law and cutoff as an earlier source
                continue
            seen.add(key)
            results.append((who, law, self._monotone(law, beta)))
        verdict = Verdict.worst(Verdict[m.verdict.upper()] for _, _, m in results)
        msg = "; ".join(f"{who}: B_{KIND_SYMBOL[kind]} = {law.describe()}: {m.reason}" for who, law, m in results)
        repair = None
        if verdict != Verdict.HOLDS:
            repair = "use a law that is positive and strictly decreasing on (0, beta): " + "; ".join(
                f"{who}: {m.reason}" for who, _, m in results if m.verdict != "holds")
        return CheckResult(cid, premise(cid).paper, verdict, None, msg, repair, "exact", ())

    # -- Sec. III ---------------------------------------------------------------------

    def robot_count(self) -> CheckResult:
        n = self.p.swarm.count
        need = sum(t.required for t in self.p.targets)
        decl = premise("problem.robot_count")
        ok = holds(n, decl.rel, need)
        return self.simple("problem.robot_count", ok, float(n - need),
                           f"n = {n} {decl.shown(ok)} sum of n_g = {need}",
                           f"swarm.count = {n} must be {decl.rel} sum of required = {need}")

    # -- Lemma V.2 --------------------------------------------------------------------

    def influence(self, kind: str) -> CheckResult:
        cid = f"safety.influence.{kind}"
        decl = premise(cid)
        tree = decl.tree()
        sym = KIND_SYMBOL[kind]
        entries = [(t.name, t) for t in self.p.targets] if kind == "target" else [(kind, None)]
        results = []
        for name, t in entries:
            r_s, beta, _law = self.source(kind, t)
            base = self.env(r_s)
            where = f"target {name}: " if kind == "target" else ""
            bt = bound_text(tree, base, decl.direction)
            env = base.with_values(beta_s=beta)

            def message(ok: bool, beta: Fraction = beta, bt: str = bt, where: str = where, r_s: Fraction = r_s) -> str:
                if ok:
                    return (f"{where}beta_{sym} = {fmt(beta)} {decl.shown(True)} B_{sym}^-1(I_{sym}^safe) = d_max + sqrt(r_{sym}^safe^2 + r_r^2 - 2 r_r r_{sym}^safe {cos_text(self.p)}) = {bound_value(bt)} "
                            f"(Eq. 10, {p_text(self.p)}, r_{sym}^safe = {fmt(r_s)})")
                return (f"{where}beta_{sym} = {fmt(beta)} {_NOT_WORDS[decl.rel]} the Eq. 10 threshold distance {bound_value(bt)}: I_{sym}^safe = 0, so avoidance never triggers")

            def repair(beta: Fraction = beta, bt: str = bt, where: str = where, r_s: Fraction = r_s) -> str:
                return (f"{where}beta_{sym} = {fmt(beta)} must be {decl.rel} {bound_value(bt)} (Lemma V.2 (1) with Eq. 10, {p_text(self.p)}, r_r = {fmt(self.robot.radius)}, "
                        f"r_{sym}^safe = {fmt(r_s)}, d_max = {fmt(self.robot.d_max)}{safe_note(bt)}), or lower d_max or r_{sym}^safe")

            res = self.decide(cid, ("sym", "beta_s"), tree, env, message, repair,
                              [("beta", fmt(beta)), ("threshold_distance", bound_value(bt))])
            results.append(res)
        return _combine(cid, results)

    def initial_clearance(self) -> CheckResult:
        cid = "safety.initial_clearance"
        init = self.p.swarm.initial
        if init is None:
            return self.simple(cid, True, None, "no swarm.initial: the simulator draws safe random placements (holds vacuously)", None)
        r, env = self.robot, self.p.environment
        bad: list[str] = []
        pts = [(x, y) for x, y, _ in init]
        margin = math.inf
        if env.shape == "polygon" and geometry.polygon_problem(env.vertices):
            return self.simple(cid, False, None, "not decided: environment.vertices do not form a convex counter-clockwise "
                               "polygon (see model.geometry)", "fix environment.vertices first (see model.geometry)",
                               "not decided (ill-formed environment)", verdict=Verdict.UNKNOWN)
        # pairs closer than r_r^safe, through a grid (near-linear in the number of robots)
        close, complete = geometry.pairs_within(pts, r.r_safe)
        pairs_of: dict[int, list[tuple[int, Fraction]]] = {}
        for i, j, d2 in close:
            if d2 < r.r_safe**2:
                pairs_of.setdefault(i, []).append((j, d2))
        nearest = min((d2 for _, _, d2 in close), default=None)
        if nearest is None and complete:
            nearest = geometry.closest_pair2(pts, 2 * r.r_safe)
        if nearest is not None:
            margin = math.sqrt(float(nearest)) - float(r.r_safe)
        nearest_to = [Fraction(0)] * len(self.p.targets)  # each target's nearest robot, squared
        for i, a in enumerate(pts):
            margin = min(margin, geometry.boundary_distance(env, a) - float(env.r_safe))
            if not geometry.clearance_at_least(env, a, Fraction(0)):
                bad.append(f"robot {i} at ({fmt(a[0])}, {fmt(a[1])}) is outside the environment")
            elif not geometry.clearance_at_least(env, a, env.r_safe):
                bad.append(f"robot {i} at ({fmt(a[0])}, {fmt(a[1])}) is closer than r_e^safe = {fmt(env.r_safe)} to the boundary")
            for k, t in enumerate(self.p.targets):
                d2 = geometry.dist2(a, t.center)
                if i == 0 or d2 < nearest_to[k]:
                    nearest_to[k] = d2
                margin = min(margin, math.sqrt(float(d2)) - float(t.r_safe))
                if d2 < t.r_safe**2:
                    bad.append(f"robot {i} is {closer_text(d2, t.r_safe)} from target {t.name}, closer than r_g^safe = {fmt(t.r_safe)}")
            for j, d2 in pairs_of.get(i, ()):
                bad.append(f"robots {i} and {j} are {closer_text(d2, r.r_safe)} apart, closer than r_r^safe = {fmt(r.r_safe)}")
        m = None if margin == math.inf else margin
        # the nearest pair's comparison and each target's nearest robot's (squared distances, exactly)
        square: Tree = ("pow", ("sym", "r_s"), 2)
        compared = [] if nearest is None else [Compared(("sym", "d2"), ">=", square, {"d2": nearest, "r_s": r.r_safe})]
        if pts:
            compared += [Compared(("sym", "d2"), ">=", square, {"d2": d2, "r_s": t.r_safe})
                         for t, d2 in zip(self.p.targets, nearest_to, strict=True)]
        if not complete and not bad:
            return self.simple(cid, False, m, "not decided: more than 200,000 pairs of robots lie within r_r^safe "
                               f"= {fmt(r.r_safe)} of each other to be compared", "spread the robots of swarm.initial out",
                               "not decided (too many close pairs)", verdict=Verdict.UNKNOWN)
        if bad:
            shown = bad[:5] + ([f"and {len(bad) - 5} more"] if len(bad) > 5 else [])
            return replace(self.simple(cid, False, m, "; ".join(shown), "move the listed robots in swarm.initial: " + "; ".join(shown)),
                           compared=tuple(compared))
        return replace(self.simple(cid, True, m, f"all {len(pts)} initial positions keep r_s^safe from every source", None),
                       compared=tuple(compared))

    # -- Lemma V.3 --------------------------------------------------------------------

    def placement(self) -> CheckResult:
        from encapverify.placement import place

        res = place(self.p)
        return self.simple("deadlock.placement", res.verdict == Verdict.HOLDS, res.margin, res.message, res.repair,
                           res.method, witness=res.points, verdict=res.verdict)

    def beta_r_lower(self) -> CheckResult:
        r = self.robot
        env = self.env(r.r_safe)
        decl, tree, bt = declared_bound("deadlock.beta_r_lower", env)
        return self.decide(
            "deadlock.beta_r_lower", ("sym", "beta_r"), tree, env,
            lambda ok: f"B_r^-1(I_r^safe) + d_max = 2 d_max + sqrt(r_r^safe^2 + r_r^2 - 2 r_r r_r^safe {cos_text(self.p)}) = {bound_value(bt)} {decl.shown(ok, reverse=True)} beta_r = {fmt(r.beta)}",
            lambda: f"beta_r = {fmt(r.beta)} must be {decl.rel} {bound_value(bt)} (Lemma V.3 (2) with Eq. 10, {p_text(self.p)}, r_r = {fmt(r.radius)}, r_r^safe = {fmt(r.r_safe)}, d_max = {fmt(r.d_max)}{safe_note(bt)}), or lower d_max",
            [("beta_r", fmt(r.beta)), ("beta_r_min", bound_value(bt))])

    def beta_r_upper(self) -> CheckResult:
        r = self.robot
        env = self.env(r.r_safe)
        decl, tree, bt = declared_bound("deadlock.beta_r_upper", env)
        return self.decide(
            "deadlock.beta_r_upper", ("sym", "beta_r"), tree, env,
            lambda ok: f"beta_r = {fmt(r.beta)} {decl.shown(ok)} r_r^safe + r_r {cos_text(self.p)} = {bound_value(bt)}",
            lambda: f"beta_r = {fmt(r.beta)} must be {decl.rel} {bound_value(bt)} (Lemma V.3 (2), {p_text(self.p)}, r_r = {fmt(r.radius)}, r_r^safe = {fmt(r.r_safe)}{safe_note(bt)}), or raise r_r^safe or p",
            [("beta_r", fmt(r.beta)), ("beta_r_max", bound_value(bt))])

    def d_max(self) -> CheckResult:
        r = self.robot
        env = self.env(r.r_safe)
        decl, tree, bt = declared_bound("deadlock.d_max", env)
        return self.decide(
            "deadlock.d_max", ("sym", "d_max"), tree, env,
            lambda ok: f"d_max = {fmt(r.d_max)} {decl.shown(ok)} {bound_value(bt)} (Eq. 17)",
            lambda: self._d_max_repair(bt),
            [("d_max", fmt(r.d_max)), ("d_max_bound", bound_value(bt))])

    def _d_max_repair(self, bt: str) -> str:
        r = self.robot
        text = (f"d_max = {fmt(r.d_max)} must be {premise('deadlock.d_max').rel} {bound_value(bt)} (Eq. 17, {p_text(self.p)}, r_r = {fmt(r.radius)}, "
                f"r_r^safe = {fmt(r.r_safe)}{safe_note(bt)})")
        if bound_value(bt).startswith("-") or bound_value(bt) == "0":
            text += "; the bound is not positive, so no step size works: raise p or r_r^safe"
        return text

    def sensor_count(self) -> CheckResult:
        p = self.robot.p
        decl = premise("deadlock.sensor_count")
        ok = holds(p, decl.rel, 3)
        return self.simple("deadlock.sensor_count", ok, float(p - 3), f"p = {p} {decl.shown(ok)} 3",
                           f"p = {p} must be {decl.rel} 3 (Lemma V.3 (4)): set robot.sensors = 3 or more")

    # -- Lemma V.5 --------------------------------------------------------------------

    def capacity(self, t: Target) -> CheckResult:
        cid = f"liveness.capacity.{t.name}"
        decl = premise(cid)
        r = self.robot
        n0 = self.n0(t)
        n0s = "undefined (beta_r + r_r > 2 r_g^encap: one robot fits)" if n0 is None else f"{n0:.5f}"
        L = r.beta + r.radius
        if t.required == 1:
            return self.simple(cid, True, None if n0 is None else ring_slack(L, t.r_encap, 1),
                               f"n_g = 1 {decl.rel} n_0 = {n0s}: one robot always fits", None)
        env = self.env(t.r_safe, t.r_encap).with_values(cos_n=exact.cos_of(Fraction(2, t.required)))

        def message(ok: bool) -> str:
            return (f"n_g = {t.required} {decl.shown(ok)} n_0 = {n0s} (Eq. 18 with beta_r = {fmt(r.beta)}, r_r = {fmt(r.radius)}, "
                    f"r_g^encap = {fmt(t.r_encap)}; decided as 1 - (beta_r + r_r)^2/(2 R^2) {decl.shown(True, reverse=True)} cos(2 pi/n_g))")

        def repair() -> str:
            most = self.largest_required(t)
            rmin = self.r_encap_for_capacity(t)
            return (f"target {t.name}: required = {t.required} must be {decl.rel} {most} (n_0 = {n0s}, Eq. 18), "
                    f"or r_encap = {fmt(t.r_encap)} must be {decl.shown(True, reverse=True)} {rmin} = (beta_r + r_r)/(2 sin(pi/n_g)), "
                    f"or beta_r + r_r = {fmt(L)} smaller")

        return self.decide(cid, ("sym", "cos_n"), decl.tree(), env, message, repair,
                           [("required", str(t.required)), ("n0", n0s)], margin=room_margin(L, t.r_encap, t.required))

    def annulus(self, t: Target) -> CheckResult:
        cid = f"liveness.annulus.{t.name}"
        env = self.env(t.r_safe, t.r_encap)
        decl, tree, bt = declared_bound(cid, env)
        return self.decide(
            cid, ("sym", "R"), tree, env,
            lambda ok: f"r_g^encap = {fmt(t.r_encap)} {decl.shown(ok)} r_g^safe + 2 d_max = {bound_value(bt)}",
            lambda: f"target {t.name}: r_encap = {fmt(t.r_encap)} must be {decl.rel} {bound_value(bt)} = r_g^safe + 2 d_max (Lemma V.5 (2){safe_note(bt)}), or lower d_max",
            [("r_encap", fmt(t.r_encap)), ("r_encap_min", bound_value(bt))])

    # -- corrected premises (docs/audit.md) ---------------------------------------------

    def audit_annulus(self, t: Target) -> CheckResult:
        """V.5 (2) corrected: a robot avoiding the target from anywhere its reading triggers
        stays in the annulus. Obligation ``v5.annulus.exact`` (proved); the paper's
        ``r_g^safe + 2 d_max`` is refuted by ``v5.annulus``."""
        cid = f"audit.liveness.annulus.{t.name}"
        env = self.env(t.r_safe, t.r_encap)
        decl, tree, bt = declared_bound(cid, env)
        return self.decide(
            cid, ("sym", "R"), tree, env,
            lambda ok: (f"r_g^encap = {fmt(t.r_encap)} {decl.shown(ok)} r_r + 2 d_max + sqrt(r_g^safe^2 + r_r^2 - 2 r_r r_g^safe {cos_text(self.p)}) = {bound_value(bt)}: "
                        + ("a robot avoiding the target stays in the annulus" if ok else "a robot avoiding the target can step out of the annulus")),
            lambda: (f"target {t.name}: r_encap = {fmt(t.r_encap)} must be {decl.rel} {bound_value(bt)} for the corrected Lemma V.5 (2) "
                     f"(docs/audit.md, obligation v5.annulus.exact{safe_note(bt)})"),
            [("r_encap", fmt(t.r_encap)), ("r_encap_min", bound_value(bt))])

    def audit_capacity(self, t: Target) -> CheckResult:
        """V.5 (1) corrected: ``n_g`` robots fit wherever in the annulus they stop, i.e. on the
        inner circle too. Obligation ``eq18.inner`` (proved); ``eq18.anywhere`` refuted."""
        cid = f"audit.liveness.capacity.{t.name}"
        decl = premise(cid)
        env = self.env(t.r_safe, t.r_safe)  # Eq. 18 at R = r_g^safe
        n_in = ring_room(self.robot.beta + self.robot.radius, t.r_safe)
        n_text = "undefined (one robot fits)" if n_in is None else f"{n_in:.5f}"
        if t.required == 1:
            return CheckResult(cid, decl.paper, Verdict.HOLDS, None,
                               "n_g = 1: one robot always fits", None, "exact")
        env = env.with_values(cos_n=exact.cos_of(Fraction(2, t.required)))
        return self.decide(
            cid, ("sym", "cos_n"), decl.tree(), env,
            lambda ok: f"n_g = {t.required} {decl.shown(ok)} n_0 at the inner circle r_g^safe = {fmt(t.r_safe)}: {n_text}",
            lambda: (f"target {t.name}: required = {t.required} robots do not fit on the inner circle of the annulus (n_0 there = {n_text}); "
                     f"lower required or beta_r + r_r, or raise r_safe (docs/audit.md, obligation eq18.inner)"),
            [("required", str(t.required)), ("n0_inner", n_text)],
            margin=room_margin(self.robot.beta + self.robot.radius, t.r_safe, t.required))

    # -- the corrected theory (docs/theory.md) -----------------------------------------

    def free_step(self) -> CheckResult:
        """T2: ``beta_r > r_r`` and ``(beta_r (1 - 10^-6))^2 > T^2 + r_r^2 - 2 r_r T cos(alpha)``, ``T = 2 d_max +
        sqrt((r_r^safe)^2 + 4 d_max^2)``: a robot whose sensors hear no robot has every step of d_max certified
        (obligation cert.free_step), with the simulator's floats allowed for as in T8."""
        cid = "corrected.certificate.free_step"
        decl = premise(cid)
        assert decl.guard is not None and decl.guard[0::2] == ("beta_r", "r_r")
        guard = decl.guard[1]
        r = self.robot
        env = self.env(r.r_safe)
        tree = decl.tree()
        bt = bound_text(_unshrunk_root(tree), env, decl.direction)
        if not holds(r.beta, guard, r.radius):
            return CheckResult(cid, decl.paper, Verdict.VIOLATED, float(r.beta - r.radius),
                               f"beta_r = {fmt(r.beta)} {premises.shown(guard, False)} r_r = {fmt(r.radius)}: a silent sensor leaves its own robot's rim uncovered",
                               f"raise robot.beta above r_r = {fmt(r.radius)} and above {bound_value(bt)}", "exact (rational arithmetic)")
        res = self.decide(
            cid, ("pow", ("mul", premises.SHRUNK, ("sym", "beta_r")), 2), tree, env,
            lambda ok: (f"beta_r = {fmt(r.beta)} {decl.shown(ok)} sqrt(T^2 + r_r^2 - 2 r_r T {cos_text(self.p)}) / (1 - 10^-6) = "
                        f"{bound_value(bt)} (T = 2 d_max + sqrt((r_r^safe)^2 + 4 d_max^2)): " + ("a robot hearing no robot can step d_max any way"
                                                                        if ok else "even a robot hearing no robot may find no certified step")),
            lambda: (f"raise robot.beta above {bound_value(bt)}, or lower r_safe or d_max (docs/theory.md T2, obligation "
                     f"cert.free_step{safe_note(bt)})"),
            [("beta", fmt(r.beta)), ("beta_min", bound_value(bt))],
            margin=lambda m: _root_margin(m, r.beta * (1 - premises.FLOAT_ALLOWANCE), tree, env))
        return res

    def corrected_model(self) -> CheckResult:
        """Every theorem of docs/theory.md: the robots run the corrected controller (every decision
        option at the corrected preset's value) and read without noise
        (:func:`encapverify.params.theorem_gap`)."""
        from encapverify.params import theorem_gap

        cid = "corrected.model"
        gap = theorem_gap(self.p)
        if not gap:
            return self.simple(cid, True, None, "the file runs the corrected controller (every decision option at the "
                               "corrected preset's value) with noise-free readings", None,
                               method="exact (the file's [controller] and [noise])")
        c = self.p.controller
        options = [g for g in gap if g.startswith("controller.")]
        # the explicit keys that would still differ under the corrected preset
        explicit = {f"controller.{k}" for k, _ in c.values if k != "preset"}
        left = [g for g in options if g.split(" = ")[0] in explicit]
        fixes = []
        if len(left) < len(options):
            fixes.append('set controller.preset = "corrected" (simulate, falsify, replay, experiment and report also take '
                         "--controller corrected)")
        if left:
            fixes.append("remove " + ", ".join(g.split(" = ")[0] for g in left)
                         + (" (they differ from the corrected preset)" if len(left) > 1 else " (it differs from the corrected preset)"))
        if any(g.startswith("noise.") for g in gap):
            fixes.append("set noise.level = 0 (with noise the theorems are not proved)")
        message = (f"the file runs {c.describe()}, which differs from the corrected controller with noise-free readings "
                   f"in {', '.join(gap)}: the corrected theory's theorems do not cover its runs")
        return self.simple(cid, False, None, message, "; ".join(fixes), method="exact (the file's [controller] and [noise])")

    def float_reach(self, kind: str) -> CheckResult:
        """Every theorem as the simulator computes it: each law of ``kind`` (each target's for ``target``)
        reads positive in doubles wherever the exact law is positive below ``beta (1 - 10^-6)``, and
        ``B_inverse`` recovers a distance to far better than the certificates' ``1e-9`` margin. The
        inverse-square and linear laws do so for every strength the parser accepts; a linear or exponential
        boundary law also needs ``r_e^safe - r_r >= beta_e / 100`` (:data:`FLOAT_WALL_GAP`); an exponential law
        needs ``10^-5 <= beta / scale <= 600`` (decided exactly): above, the law underflows or turns
        subnormal near ``beta``; below, the difference of two nearly equal exponentials loses the
        distance; and, its inversion error being about ``6e-12 beta``, ``beta <= 10 r_s^safe``. Every
        law needs ``beta <= 10^3 r_s^safe`` (for ``target``, against the smallest ``r_g^safe``), for the
        certificates' tolerances. An expression law's double-precision program is not analysed:
        ``unknown``, unless another of the kind's laws violates the premise."""
        cid = f"corrected.signal.float_reach.{kind}"
        sym = KIND_SYMBOL[kind]
        entries = [(t.name, t) for t in self.p.targets] if kind == "target" else [(kind, None)]
        method = "exact (rational arithmetic)"
        smallest = min(self.source(kind, t)[0] for _n, t in entries)
        of = "the smallest r_g^safe" if kind == "target" else f"r_{sym}^safe"
        undecided: CheckResult | None = None

        def too_far(where: str, beta: Fraction, scale: Fraction, times: str, why: str, also: str) -> CheckResult:
            """``beta`` beyond ``scale`` times the smallest safe distance: violated, with the reason."""
            bound = scale * smallest
            repair = f"raise {of}{also}" if also else f"or raise {of}"
            return self.simple(cid, False, float(bound - beta),
                               f"{where}beta_{sym} = {fmt(beta)} > {times} {of} = {fmt(bound)}: {why}",
                               f"{where}lower beta_{sym} to {fmt(bound)} or less, {repair}", method)

        for name, t in entries:
            _r_s, beta, law = self.source(kind, t)
            where = f"target {name}: " if kind == "target" else ""
            if law.law == "expression":
                undecided = undecided or self.simple(
                    cid, False, None,
                    f"not decided: {where}an expression law is evaluated in doubles by a program whose rounding "
                    "is not analysed, and may read 0 where the exact law is positive",
                    f"{where}use a built-in law (inverse_square, linear or exponential) for the corrected theory",
                    "not decided (expression law)", verdict=Verdict.UNKNOWN)
            if kind == "boundary" and law.law in ("linear", "exponential"):
                gap = self.p.environment.r_safe - self.robot.radius
                if gap < beta * FLOAT_WALL_GAP:
                    return self.simple(cid, False, float(gap - beta * FLOAT_WALL_GAP),
                                       f"r_e^safe - r_r = {fmt(gap)} < beta_e / 100 = {fmt(beta * FLOAT_WALL_GAP)}: a sensor "
                                       f"can come that close to the boundary, where a {law.law} law's reading is nearly flat "
                                       "and its inversion in doubles puts the sensor farther from the wall than it is, by "
                                       "more than the certificates' margin (measured up to 8.6e-5 beta_e within 1e-11 "
                                       "beta_e of a straight wall)",
                                       f"raise environment.r_safe to r_r + beta_e / 100 = {fmt(self.robot.radius + beta * FLOAT_WALL_GAP)} "
                                       "or more, lower environment.beta, or use an inverse-square boundary law", method)
            if law.law == "exponential":
                ratio = beta / Fraction(law.scale or 1)
                if not FLOAT_RATIO[0] <= ratio <= FLOAT_RATIO[1]:
                    why = ("underflows or turns subnormal near beta in doubles" if ratio > FLOAT_RATIO[1] else
                           "is the difference of two nearly equal exponentials, which doubles resolve too coarsely")
                    return self.simple(cid, False, float(ratio),
                                       f"{where}beta_{sym} / scale = {fmt(ratio)} is outside [{fmt(FLOAT_RATIO[0])}, "
                                       f"{fmt(FLOAT_RATIO[1])}]: the exponential law {why}, so a sensor near a source can "
                                       "read 0 or a distance the certificates' margin does not cover",
                                       f"{where}bring beta / scale into [{fmt(FLOAT_RATIO[0])}, {fmt(FLOAT_RATIO[1])}] "
                                       "(raise or lower the law's scale)", method)
                if beta > FLOAT_SCALE_EXPONENTIAL * smallest:
                    return too_far(where, beta, FLOAT_SCALE_EXPONENTIAL, "10",
                                   "an exponential law is inverted in doubles to about 6e-12 beta, which grows with beta "
                                   "(5.6e-9 of the safe distance at 10^3 of it, beyond the certificates' 1e-9 margin); "
                                   "10 safe distances keep it far inside", ", or use an inverse-square or linear law")
            if beta > FLOAT_SCALE * smallest:
                return too_far(where, beta, FLOAT_SCALE, "10^3",
                               "the certificates' tolerances, 10^-12 of the lengths they compare with beta among them, "
                               "then exceed the theorems' float allowances (a target certificate then refuses every "
                               "step towards a target)", "")
        if undecided is not None:
            return undecided
        laws = sorted({self.source(kind, t)[2].law for _n, t in entries})
        return self.simple(cid, True, None,
                           f"{', '.join(laws)}: positive in doubles below beta_{sym} (1 - 10^-6) and inverted to within "
                           f"rounding, far inside the certificates' margin; beta_{sym} <= 10^3 {of}"
                           + (f" (10 {of} for an exponential law)" if "exponential" in laws else ""), None, method)

    def float_extent(self) -> CheckResult:
        """Every theorem as the simulator computes it: the arena, the targets and the given initial
        positions lie within ``10^5 l`` of the origin in each coordinate, ``l`` the smallest of ``d_max``,
        ``r_r^safe``, ``r_e^safe`` and the ``r_g^safe``, so that doubles resolve a position to about
        ``2.2e-11 l``, far inside the certificates' ``1e-9`` margins and the step checks."""
        cid = "corrected.arena.float_extent"
        decl = premise(cid)
        env = self.p.environment
        coords: list[Fraction] = []
        if env.shape == "disk":
            assert env.radius is not None
            coords.append(env.radius)
        else:
            coords += [abs(c) for v in env.polygon() for c in v]
        coords += [abs(c) for t in self.p.targets for c in t.center]
        coords += [abs(c) for q in (self.p.swarm.initial or ()) for c in q[:2]]
        extent = max(coords) if coords else Fraction(0)
        lengths = {"d_max": self.robot.d_max, "r_r^safe": self.robot.r_safe, "r_e^safe": env.r_safe,
                   **({"r_g^safe": min(t.r_safe for t in self.p.targets)} if self.p.targets else {})}
        which = min(lengths, key=lambda k: lengths[k])
        bound = FLOAT_EXTENT * lengths[which]
        ok = holds(extent, decl.rel, bound)
        return self.simple(cid, ok, float(bound - extent),
                           f"the arena's extent max(|x|, |y|) = {fmt(extent)} {decl.shown(ok)} 10^5 {which} = {fmt(bound)} "
                           "(the smallest of d_max and the safe distances)"
                           + (": doubles resolve positions far inside the certificates' margins" if ok else
                              ": so far from the origin doubles resolve a position only to about "
                              f"{2.2e-16 * float(extent):.2g}, which the certificates' 1e-9 margins and the step checks do not cover"),
                           f"move the arena towards the origin, or raise {which} to {fmt(extent / FLOAT_EXTENT)} or more "
                           "(docs/theory.md)")

    def sensor_gap(self) -> CheckResult:
        """T9 as the simulator computes it: every gap between adjacent sensors is at least
        ``10^-4`` degrees, so that doubles place the sensors apart and a reading order spoilt by rounding
        leaves the target's direction only a tiny angle outside the strongest sensor's wedge (two sensors
        ``10^-14`` degrees apart share a double position and tie, and the first one's wedge, cut from the
        exact gaps, can miss the target's direction)."""
        cid = "corrected.sensors.float_gap"
        decl = premise(cid)
        gaps = self.robot.gaps_deg()
        k = min(range(len(gaps)), key=lambda i: gaps[i])
        gap = gaps[k]
        ok = holds(gap, decl.rel, SENSOR_GAP_DEG)
        a = self.robot.sensor_angles_deg
        pair = f"the sensors at {fmt(a[k])} and {fmt(a[(k + 1) % len(a)])} degrees" if len(a) > 1 else "the one sensor and itself"
        return self.simple(cid, ok, float(gap - SENSOR_GAP_DEG),
                           f"the smallest sensor gap, between {pair}, is {fmt(gap)} degrees {decl.shown(ok)} 10^-4 degrees"
                           + (": doubles tell the sensors apart" if ok else
                              ": doubles place those sensors (almost) together, their readings tie or misorder, and the "
                              "strongest one's attraction wedge can miss the target's direction"),
                           "spread robot.sensor_angles_deg so that adjacent angles are at least 10^-4 degrees apart "
                           "(docs/theory.md T9)")

    def boundary_reading(self) -> CheckResult:
        """T3: ``2 beta_e < diam(C)``: every sensor of a robot inside the convex arena then reads at
        least a straight wall's ``L_e`` of its distance to the boundary (obligation wall.chord)."""
        cid = "corrected.boundary.reading"
        decl = premise(cid)
        env = self.p.environment
        if env.shape == "disk":
            assert env.radius is not None
            d2 = (2 * env.radius) ** 2
        else:
            vs = env.polygon()
            if env.shape == "polygon" and geometry.polygon_problem(vs):
                return self.simple(cid, False, None, "not decided: environment.vertices do not form a convex counter-clockwise "
                                   "polygon (see model.geometry)", "fix environment.vertices first (see model.geometry)",
                                   "not decided (ill-formed environment)", verdict=Verdict.UNKNOWN)
            d2 = geometry.diameter2(vs)  # exact, in linear time (the polygon is convex)
        reach2 = (2 * env.beta) ** 2
        ok = holds(reach2, decl.rel, d2)
        diam = math.sqrt(d2)
        return self.simple(cid, ok, diam - 2 * float(env.beta),
                           f"2 beta_e = {fmt(2 * env.beta)} {decl.shown(ok)} the arena's diameter {diam:.5g}",
                           f"lower environment.beta below half the arena's diameter, {diam / 2:.5g} (docs/theory.md T3)")

    def boundary_free_step(self) -> CheckResult:
        """T3: ``beta_e (1 - 10^-6) + r_r cos(alpha) > r_e^safe + d_max + 10^-6 (r_e^safe + r_r)``: a robot whose
        sensors read no boundary has every step of d_max boundary-certified (obligation wall.free_step), with
        the simulator's floats allowed for as in T8."""
        cid = "corrected.boundary.free_step"
        decl = premise(cid)
        e = self.p.environment
        env = self.env(e.r_safe).with_values(beta_e=e.beta)
        lhs: Tree = ("add", ("mul", premises.SHRUNK, ("sym", "beta_e")), ("mul", ("sym", "r_r"), ("sym", "c")))
        tree = decl.tree()
        bt = bound_text(tree, env, "lower", 7)
        return self.decide(
            cid, lhs, tree, env,
            lambda ok: (f"beta_e (1 - 10^-6) + r_r {cos_text(self.p)} = {_shown(_fl(lhs, env), 7)} {decl.shown(ok)} r_e^safe + d_max + "
                        f"10^-6 (r_e^safe + r_r) = {bound_value(bt)}: "
                        + ("a robot reading no boundary can step d_max any way" if ok else
                           "even a robot reading no boundary may find no boundary-certified step")),
            lambda: (f"raise environment.beta, or lower environment.r_safe or d_max, until beta_e (1 - 10^-6) + r_r {cos_text(self.p)} "
                     f"exceeds {bound_value(bt)} (docs/theory.md T3)"),
            [("beta_e", fmt(e.beta))])

    def target_free_step(self, t: Target) -> CheckResult:
        """T6: ``(beta_g (1 - 10^-6))^2 > T^2 + r_r^2 - 2 r_r T cos(alpha)``, ``T = (1 + 10^-6) max r_g^safe + d_max``
        (the largest ``r_g^safe`` of all targets, the target certificate's threshold): a robot whose sensors
        hear no target has every step of d_max target-certified (obligation target.free_step), with the
        simulator's floats allowed for as in T8."""
        cid = f"corrected.target.free_step.{t.name}"
        decl = premise(cid)
        widest = max(self.p.targets, key=lambda g: g.r_safe)
        env = self.env(widest.r_safe, widest.r_safe).with_values(beta_g=t.beta)
        tree = decl.tree()
        bt = bound_text(_unshrunk_root(tree), env, decl.direction)
        return self.decide(
            cid, ("pow", ("mul", premises.SHRUNK, ("sym", "beta_g")), 2), tree, env,
            lambda ok: (f"beta_g = {fmt(t.beta)} {decl.shown(ok)} sqrt(T^2 + r_r^2 - 2 r_r T {cos_text(self.p)}) / (1 - 10^-6) = {bound_value(bt)} "
                        "(T = (1 + 10^-6) max r_g^safe + d_max): " + ("a robot hearing no target can step d_max any way" if ok else
                                                      "even a robot hearing no target may find no target-certified step")),
            lambda: (f"target {t.name}: raise beta above {bound_value(bt)}, or lower the largest r_safe ({fmt(widest.r_safe)}, target "
                     f"{widest.name}) or robot.d_max (docs/theory.md T6, "
                     f"obligation target.free_step{safe_note(bt)})"),
            [("beta", fmt(t.beta)), ("beta_min", bound_value(bt))],
            margin=lambda m: _root_margin(m, t.beta * (1 - premises.FLOAT_ALLOWANCE), tree, env))

    def _threshold_scale(self, cid: str) -> CheckResult | None:
        """T8 reads a robot below a static threshold as one below Eq. 10's distance, which a
        threshold scaled up (``noise.static_threshold_scale > 1``) no longer gives."""
        scale = self.p.noise.static_threshold_scale
        if scale <= 1:
            return None
        return self.simple(cid, False, float(1 - scale),
                           f"noise.static_threshold_scale = {fmt(scale)} > 1: a robot below the scaled threshold may be nearer "
                           "than Eq. 10's distance",
                           "set noise.static_threshold_scale to 1 or less (docs/theory.md T8)")

    def threshold_scale_one(self) -> CheckResult:
        """T9: ``noise.static_threshold_scale = 1``, so that a robot whose target threshold fires has a
        sensor within Eq. 10's distance of the target and one step leaves it within the corrected
        annulus bound (obligation v5.annulus.exact); the T8 premises ask only ``<= 1``."""
        cid = "corrected.target.threshold_scale"
        scale = self.p.noise.static_threshold_scale
        if scale == 1:
            return self.simple(cid, True, 0.0, "noise.static_threshold_scale = 1: the static thresholds are Eq. 10's",
                               None, method="exact (the file's [noise])")
        why = ("below 1 a target threshold fires farther than Eq. 10's distance, where a robot avoiding the target can "
               "step out of the annulus" if scale < 1 else
               "above 1 a robot nearer than Eq. 10's distance stays off the static branch")
        return self.simple(cid, False, float(1 - scale) if scale > 1 else float(scale - 1),
                           f"noise.static_threshold_scale = {fmt(scale)} != 1: {why}",
                           "set noise.static_threshold_scale to 1 (docs/theory.md T9)", method="exact (the file's [noise])")

    def _below_radius(self, cid: str, kind: str, env: exact.Env) -> tuple[Tree, str] | CheckResult:
        """``min(beta_s, l_s)``, ``l_s = d_max + sqrt(r_s^2 + r_r^2 - 2 r_r r_s c)`` (Eq. 10's distance;
        ``kind`` is ``e`` or ``g``), as a tree and its name: the radius every sensor of a robot below the
        static threshold knows to be clear (docs/theory.md T8). The two are compared exactly; when
        that is undecided, the check's ``unknown`` result instead."""
        beta: Tree = ("sym", f"beta_{kind}")
        ell = FORMULAS["threshold_distance"]
        d = exact.decide(beta, "<=", ell, env, timeout=self.timeout, budget=self.z3)
        if d.verdict == Verdict.UNKNOWN:
            return self.simple(cid, False, None, f"not decided: beta_{kind} against Eq. 10's distance l_{kind}",
                               "retry with a larger --timeout", "not decided (timeout)", verdict=Verdict.UNKNOWN)
        return (beta, f"beta_{kind}") if d.verdict == Verdict.HOLDS else (ell, f"l_{kind}")

    def boundary_below(self) -> CheckResult:
        """T8: ``r_r cos(alpha) + min(beta_e, l_e) (1 - 10^-6) > r_e^safe + d_max + 10^-6 (r_e^safe + r_r)``,
        ``l_e`` Eq. 10's distance: a robot whose boundary readings are below ``I_e^safe`` (on the
        attraction or random-walk branch) has every step of d_max boundary-certified (obligations
        wall.below, wall.free_step), with the simulator's floats allowed for."""
        cid = "corrected.boundary.below_threshold"
        scaled = self._threshold_scale(cid)
        if scaled is not None:
            return scaled
        decl = premise(cid)
        e = self.p.environment
        env = self.env(e.r_safe).with_values(beta_e=e.beta)
        below = self._below_radius(cid, "e", env)
        if isinstance(below, CheckResult):
            return below
        reach, name = below
        lhs: Tree = ("add", ("mul", ("sym", "r_r"), ("sym", "c")), ("mul", premises.SHRUNK, reach))
        tree = decl.tree()
        bt = bound_text(tree, env, "lower")
        return self.decide(
            cid, lhs, tree, env,
            lambda ok: (f"r_r {cos_text(self.p)} + {name} (1 - 10^-6) = {_shown(_fl(lhs, env), 7)} {decl.shown(ok)} "
                        f"r_e^safe + d_max + 10^-6 (r_e^safe + r_r) = {bound_text(tree, env, 'lower', 7)} ({name} = "
                        f"{_shown(_fl(reach, env))}): " + ("a robot below the boundary threshold can step d_max any way" if ok else
                                                      "a robot below the boundary threshold may find no boundary-certified step")),
            lambda: (f"raise environment.beta or robot.radius, or lower environment.r_safe or d_max, until r_r {cos_text(self.p)} + "
                     f"{name} (1 - 10^-6) exceeds {bound_value(bt)} (docs/theory.md T8, obligation wall.below)"),
            [("radius", f"{_fl(reach, env):.17g}")])

    def target_below(self, t: Target) -> CheckResult:
        """T8: every target with one signal law and ``beta_g``, and ``(min(beta_g, l_g) (1 - 10^-6))^2 >
        T^2 + r_r^2 - 2 r_r T cos(alpha)``, ``l_g`` Eq. 10's distance for ``t``, ``T = (1 + 10^-6)
        max r_g^safe + d_max``: a robot whose target readings are below ``t``'s ``I_g^safe`` has every
        step of d_max target-certified (obligations target.below, target.free_step)."""
        cid = f"corrected.target.below_threshold.{t.name}"
        scaled = self._threshold_scale(cid)
        if scaled is not None:
            return scaled
        other = next((g for g in self.p.targets if (g.signal, g.beta) != (t.signal, t.beta)), None)
        if other is not None:
            return self.simple(cid, False, None,
                               f"not decided: targets {t.name} and {other.name} differ in signal law or beta_g, so a reading "
                               f"below {t.name}'s threshold bounds the distance to {other.name} by another law",
                               "give every target the same signal and beta (docs/theory.md T8)",
                               "not decided (targets with different signals)", verdict=Verdict.UNKNOWN)
        decl = premise(cid)
        widest = max(self.p.targets, key=lambda g: g.r_safe)
        env = self.env(t.r_safe, widest.r_safe).with_values(beta_g=t.beta)
        below = self._below_radius(cid, "g", env)
        if isinstance(below, CheckResult):
            return below
        reach, name = below
        lhs: Tree = ("pow", ("mul", premises.SHRUNK, reach), 2)
        tree = decl.tree()
        bt = bound_text(("sqrt", tree), env, "lower", 7)
        return self.decide(
            cid, lhs, tree, env,
            lambda ok: (f"{name} (1 - 10^-6) = {_shown(_fl(('sqrt', lhs), env), 7)} {decl.shown(ok)} sqrt(T^2 + r_r^2 - 2 r_r T "
                        f"{cos_text(self.p)}) = {bound_value(bt)} (T = (1 + 10^-6) max r_g^safe + d_max): "
                        + ("a robot below the target threshold can step d_max any way" if ok else
                           "a robot below the target threshold may find no target-certified step")),
            lambda: self._target_below_repair(t, widest, name, bound_value(bt)),
            [("radius", f"{_fl(reach, env):.17g}")],
            margin=lambda m: None if m is None else m / (_fl(("sqrt", lhs), env) + _fl(("sqrt", tree), env)))

    @staticmethod
    def _target_below_repair(t: Target, widest: Target, name: str, bound: str) -> str:
        """What to change for ``corrected.target.below_threshold``: with ``beta_g`` binding, raise it or
        lower the largest ``r_g^safe`` or ``d_max`` (raising ``r_g^safe`` raises the bound); with ``l_g``
        binding, the targets' ``r_g^safe`` differ (``target.below`` proves the premise for one), so
        bring ``t``'s up to the largest or the largest down."""
        if name.startswith("beta"):
            return (f"target {t.name}: raise beta above {bound}, or lower the largest r_safe ({fmt(widest.r_safe)}, target "
                    f"{widest.name}) or robot.d_max (docs/theory.md T8, obligation target.free_step)")
        return (f"target {t.name}: its r_safe ({fmt(t.r_safe)}) is below the largest ({fmt(widest.r_safe)}, target "
                f"{widest.name}), and its Eq. 10 distance l_g (1 - 10^-6) must exceed {bound}: raise its r_safe towards "
                f"{fmt(widest.r_safe)} or lower target {widest.name}'s (docs/theory.md T8, obligation target.below)")

    def pair_sensors(self) -> CheckResult:
        """T6: ``cos(alpha) > sqrt(3)/2`` (alpha, half the largest sensor gap, below 30 degrees):
        the sensor nearest a point ahead lies farther from the one neighbour (obligation dead.pair)."""
        cid = "corrected.deadlock.sensors"
        decl = premise(cid)
        env = self.env(self.robot.r_safe)
        tree = decl.tree()
        c = _fl(("sym", "c"), env)
        return self.decide(
            cid, ("sym", "c"), tree, env,
            lambda ok: (f"{cos_text(self.p)} = {c:.5f} {decl.shown(ok)} sqrt(3)/2 = 0.86603: "
                        + ("half the largest sensor gap is below 30 degrees" if ok else
                           "half the largest sensor gap is 30 degrees or more, where T6 is not proved")),
            self._more_sensors, [("c", f"{c:.5f}")])

    def _more_sensors(self) -> str:
        """The repair when T6's sensor premise, or a step bound it leaves non-positive, fails."""
        return (f"add sensors until half the largest gap is below 30 degrees ({p_text(self.p)} now; equally spaced, "
                "robot.sensors >= 7; docs/theory.md T6, obligation dead.pair)")

    def pair_step(self) -> CheckResult:
        """T6: ``d_max <= r_r cos(2 alpha) / 2`` (obligation dead.pair)."""
        cid = "corrected.deadlock.step"
        r = self.robot
        env = self.env(r.r_safe)
        decl, tree, bt = declared_bound(cid, env)

        def message(ok: bool) -> str:
            head = f"d_max = {fmt(r.d_max)} {decl.shown(ok)} r_r cos(2 alpha) / 2 = {bound_value(bt)} (alpha half the largest sensor gap): "
            if not ok:
                return head + "T6 is not proved for steps this long"
            if self.pair_sensors().verdict == Verdict.HOLDS:
                return head + "a robot hearing one neighbour has d_max certified away from it"
            return head + "T6's step bound, but T6 also needs corrected.deadlock.sensors, which fails"

        def repair() -> str:
            # d_max > 0 always, so a violated bound is either above zero (lower d_max) or not (no d_max works)
            if exact.decide(tree, ">", ("rat", 0, 1), env, timeout=self.timeout, budget=self.z3).verdict != Verdict.HOLDS:
                return (f"no step size meets it with these sensors (r_r cos(2 alpha) / 2 = {bound_value(bt)} is not positive): "
                        + self._more_sensors())
            return f"lower robot.d_max to {feasible_value(bt)} or less, or add sensors (docs/theory.md T6, obligation dead.pair)"

        return self.decide(cid, ("sym", "d_max"), tree, env, message, repair,
                           [("d_max", fmt(r.d_max)), ("d_max_pair", bound_value(bt))])

    def pair_floor(self) -> CheckResult:
        """T6: ``d_max >= 10^-3 r_r^safe``: the full step clears the certificate's float margin (obligation dead.pair)."""
        cid = "corrected.deadlock.step_floor"
        r = self.robot
        env = self.env(r.r_safe)
        decl, tree, bt = declared_bound(cid, env)
        return self.decide(
            cid, ("sym", "d_max"), tree, env,
            lambda ok: (f"d_max = {fmt(r.d_max)} {decl.shown(ok)} 10^-3 r_r^safe = {bound_value(bt)}: "
                        + ("the full step clears the certificate's 1e-9 float margin at contact" if ok else
                           "T6 is not proved for steps this short, where the certificate's 1e-9 float margin can refuse every step")),
            lambda: f"raise robot.d_max to {feasible_value(bt)} or more (docs/theory.md T6, obligation dead.pair)",
            [("d_max", fmt(r.d_max)), ("d_max_floor", bound_value(bt))])

    def pair_sensor_margin(self) -> CheckResult:
        """T6: ``r_r cos(alpha) (1 - 2 sin(alpha)) >= 10^-3 r_r^safe`` (obligation dead.pair)."""
        cid = "corrected.deadlock.sensor_margin"
        env = self.env(self.robot.r_safe)
        decl, tree, bt = declared_bound(cid, env)
        quantity: Tree = ("mul", ("sym", "r_r"), ("sym", "c"),
                          ("add", ("rat", 1, 1), ("mul", ("rat", -2, 1), ("sqrt", ("add", ("rat", 1, 1), ("mul", ("rat", -1, 1), ("pow", ("sym", "c"), 2)))))))
        q = _fl(quantity, env)   # exactly 0 at alpha = 30 degrees
        return self.decide(
            cid, quantity, tree, env,
            lambda ok: (f"r_r cos(alpha) (1 - 2 sin(alpha)) = {q:.6g} {decl.shown(ok)} 10^-3 r_r^safe = {bound_value(bt)} "
                        "(alpha half the largest sensor gap): "
                        + ("room below 30 degrees for the simulator's floats" if ok else
                           "half the largest sensor gap is too close to 30 degrees for T6's float allowance")),
            self._more_sensors, [("sensor_margin", f"{q:.6g}")])

    def halfplane(self) -> CheckResult:
        """T7: the half-plane lemma's sufficient condition at ``e = pi/m - pi/64``, ``m = min(n, H)``
        the most vertices the robots' hull can have (:func:`geometry.hull_vertices_at_most`), decided
        by :mod:`encapverify.halfplane` (obligations hp.nearest, hp.window, hp.sector)."""
        return self._halfplane("corrected.deadlock.halfplane", False)

    def halfplane_random(self) -> CheckResult:
        """T13 and T14: the same condition at ``e = (63/64) pi/m``, for every ``m``: a uniform random
        heading lies that far inside the widest outward cone with probability at least ``1 / (64 m)``."""
        return self._halfplane("corrected.deadlock.halfplane_random", True)

    def _halfplane(self, cid: str, random: bool) -> CheckResult:
        """The half-plane condition for T7 (``random`` false: the fall-back's grid, ``m <= 63``) or
        T13 and T14 (``random``: the random-walk heading, any ``m``)."""
        from encapverify import halfplane

        theorem = "T13 and T14" if random else "T7"
        margin = halfplane.margin_random if random else halfplane.margin_for
        r = self.robot
        n = self.p.swarm.count
        m = geometry.hull_vertices_at_most(self.p)
        method = "exact (branch and bound over rational intervals)"
        sensors: int | tuple[Fraction, ...] = r.p if r.symmetric else tuple(r.sensor_angles_deg)
        dsg = halfplane.design(r.radius, r.r_safe, r.beta, r.d_max, sensors, m if random else min(m, halfplane.MAX_ROBOTS), margin)
        budget = max(1, int(halfplane.WORK_PER_SECOND * self.timeout))
        hull = (f"n = {n} robots" if m == n else
                f"n = {n} robots, whose hull has at most m = {m} vertices in this arena (its perimeter over r_r^safe)")

        def fewer(more: str) -> str:
            """The repair: the largest swarm below ``m`` for which the premise holds."""
            most = halfplane.largest_swarm(dsg, budget, below=m, margin=margin)
            if most.n is not None:
                fix = f"lower swarm.count to {most.n} or fewer{more}" + (
                    "; larger sizes were not all decided within the search's budget: raise --timeout to try them"
                    if most.undecided else "")
            elif most.undecided:
                fix = ("no swarm size was shown to meet it within the search's budget (--timeout): change robot.beta, "
                       "robot.sensors or robot.d_max, or raise --timeout")
            else:
                fix = "no swarm size meets it for this robot: change robot.beta, robot.sensors or robot.d_max"
            return fix + f" (docs/theory.md {theorem})"

        if not random and m > halfplane.MAX_ROBOTS:
            return self.simple(cid, False, None,
                               f"{hull}: T7 needs at most {halfplane.MAX_ROBOTS} hull vertices (the widest exterior angle "
                               f"of the hull, at least 2 pi / m, must hold a heading of the fall-back's {halfplane.GRID} "
                               "with room on both sides)", fewer(", or make the arena smaller"), method)
        res = halfplane.decide(dsg, budget)
        e_deg = float(dsg.e) * 180
        head = f"with {hull} (e = {e_deg:.4g} degrees), "
        values = [("n", str(n)), ("m", str(m)), ("e_deg", f"{e_deg:.17g}"), ("boxes", str(res.boxes))]
        if res.verdict == Verdict.HOLDS:
            who = ("a hull vertex with an exterior angle of at least 2 pi / m has a certified step along its random heading "
                   "whenever that heading lies e inside its outward cone" if random else
                   "the hull robot with the widest exterior angle has a certified step in open space")
            return CheckResult(cid, premise(cid).paper, Verdict.HOLDS, None,
                               head + f"every point a step of d_max / 8 along h must keep clear of is ruled out by a sensor, "
                               f"for every orientation ({res.boxes} boxes): {who}", None, method, tuple(values))
        if res.verdict == Verdict.UNKNOWN:
            return CheckResult(cid, premise(cid).paper, Verdict.UNKNOWN, None,
                               head + f"the branch and bound neither covered every point nor found an uncovered one within "
                               f"its budget ({res.boxes} boxes)",
                               f"move the design away from the edge of the condition (docs/theory.md {theorem})", method, tuple(values))
        assert res.omega is not None and res.theta is not None and res.rho is not None
        where = (f"with the robot's heading (sensor angle 0) at {float(res.omega) * 180:.6g} degrees from h, the point at bearing "
                 f"{float(res.theta) * 180:.6g} degrees and distance {float(res.rho):.9g} from the centre")
        return CheckResult(cid, premise(cid).paper, Verdict.VIOLATED, None,
                           head + f"a point a step of d_max / 8 along h must keep clear of is ruled out by no sensor ({where}): "
                           f"{theorem} {'do' if random else 'does'} not cover this design", fewer(" (a larger margin e), or change robot.beta or robot.sensors"), method,
                           tuple(values))

    def liveness_room(self, t: Target) -> CheckResult:
        """R4: the whole annulus of ``t`` lies where robot centres may stand, at least ``r_e^safe``
        from the boundary (decided exactly, :func:`geometry.clearance_at_least`)."""
        cid = f"corrected.liveness.room.{t.name}"
        env = self.p.environment
        need = t.r_encap + env.r_safe
        ok = geometry.clearance_at_least(env, t.center, need)
        at = f"({fmt(t.center[0])}, {fmt(t.center[1])})"
        compared = _clearance_compared(env, t.center, ("add", ("sym", "R"), ("sym", "r_e")), {"R": t.r_encap, "r_e": env.r_safe})
        return replace(self.simple(
            cid, ok, None,
            f"target {t.name} at {at} is {'at least' if ok else 'less than'} r_g^encap + r_e^safe = {fmt(need)} from the "
            "boundary: " + ("every point of its annulus is a place a robot centre may stand" if ok else
                            "the band r_e^safe wide along the boundary, where no robot centre may stand, cuts into its "
                            "annulus, which may then hold fewer than n_g robots"),
            f"move target {t.name} at least r_encap + r_e^safe = {fmt(need)} from the boundary (docs/theory.md R4)"),
            compared=tuple(compared))

    def liveness_ring(self, t: Target) -> CheckResult:
        """R5: the swarm's ``n`` robots fit evenly spaced on the circle of radius ``r_g^encap`` about ``t``,
        neighbours ``r_r^safe`` apart: ``cos(2 pi / n) <= 1 - (r_r^safe)^2 / (2 (r_g^encap)^2)``, decided
        exactly (obligation live.ring: else, in a disk centred on a lone target, a deterministic rule that keeps
        the clearances never brings such a ring into the annulus; elsewhere the premise is a choice)."""
        cid = f"corrected.liveness.ring.{t.name}"
        decl = premise(cid)
        n, rs, E = self.p.swarm.count, self.robot.r_safe, t.r_encap
        room = ring_room(rs, E)
        room_text = f"{room:.5f}" if room is not None else "1"
        if n <= 1:
            return CheckResult(cid, decl.paper, Verdict.HOLDS, None, "one robot: it always fits on the circle", None, "exact")

        def fits(k: int, radius: Fraction = E, spacing: Fraction = rs) -> bool:
            """Whether ``k`` robots fit evenly spaced ``spacing`` apart on the circle of ``radius`` (exactly)."""
            return self.fits_on_circle(cid, self.env(spacing, radius), k)

        def repair() -> str:
            most = largest_count(fits, room)
            chord = 2 * math.sin(math.pi / n)         # the spacing of n robots on a unit circle
            q_wide, d_wide = grid_edge(lambda radius: fits(n, radius), float(rs) / chord, least=True)
            q_close, d_close = grid_edge(lambda spacing: fits(n, E, spacing), float(E) * chord, least=False)
            wider, closer = Fraction(q_wide, 10**d_wide), Fraction(q_close, 10**d_close)
            need = sum(o.required for o in self.p.targets)
            fewer = (f", or use at most {most} robot{'s' if most > 1 else ''} (swarm.count)" if most >= need else
                     f"; fewer robots will not do, the targets need {need}")
            floor = 2 * self.robot.radius   # model.geometry: r_r^safe >= 2 r_r
            spacing_text = (f", or lower robot.r_safe to at most {fmt(closer)} (2 r_encap sin(pi/{n}), rounded down)"
                           if closer >= floor else
                           f" (lowering robot.r_safe will not do: 2 r_encap sin(pi/{n}) = {fmt(closer)} is below "
                           f"2 r_r = {fmt(floor)}, which model.geometry asks of it)")
            return (f"target {t.name}: the circle of radius r_encap = {fmt(E)} about it has room for {most} of the swarm's {n} "
                    f"robots r_r^safe apart; started evenly spaced on a wider circle about it, they can stay out of its annulus "
                    f"for good (shown for deterministic rules in a disk centred on a lone target, a choice elsewhere: "
                    f"docs/theory.md R5); raise r_encap to at least {fmt(wider)} (r_r^safe / (2 sin(pi/{n})), "
                    f"rounded up){spacing_text}{fewer}")

        return self.decide(
            cid, ("sym", "cos_n"), decl.tree(), self.env(rs, E).with_values(cos_n=exact.cos_of(Fraction(2, n))),
            lambda ok: (f"the n = {n} robots {'fit' if ok else 'do not fit'} evenly spaced on the circle of radius r_g^encap = "
                        f"{fmt(E)} about target {t.name}, neighbours r_r^safe = {fmt(rs)} apart (room for {room_text}: "
                        f"cos(2 pi/{n}) {decl.shown(ok)} 1 - (r_r^safe)^2/(2 (r_g^encap)^2))"),
            repair, [("n", str(n)), ("ring", room_text)],
            margin=room_margin(rs, E, n))

    def corridor(self) -> CheckResult:
        """R1: no straight chain of ``k <= n`` robots at contact that never moves: none across two
        parallel walls exactly ``2 r_e^safe + (k - 1) r_r^safe`` apart (obligation dead.corridor),
        none between two corners of the arena inset by ``r_e^safe`` that are exactly ``(k - 1)
        r_r^safe`` apart (dead.corner), and no disk with a diameter ``2 r_e^safe + (k - 1)
        r_r^safe`` long (dead.diameter), each in a state that meets the invariants; decided by
        :mod:`encapverify.corridor`."""
        from encapverify import corridor

        cid = "corrected.deadlock.corridor"
        p, env = self.p, self.p.environment
        n = p.swarm.count
        method = "exact (rational arithmetic)"
        if env.shape == "polygon" and geometry.polygon_problem(env.vertices):
            return self.simple(cid, False, None, "not decided: environment.vertices do not form a convex counter-clockwise "
                               "polygon (see model.geometry)", "fix environment.vertices first (see model.geometry)",
                               "not decided (ill-formed environment)", verdict=Verdict.UNKNOWN)
        res = corridor.decide(env, env.r_safe, self.robot.r_safe, self.robot.radius, n, p.targets)
        values = tuple((f"slack {name}", "irrational" if q is None else fmt(q)) for name, q in res.pairs)
        disk = env.shape == "disk"
        spans = "; ".join([f"{name}: ({'2 R' if disk else 'w'} - 2 r_e^safe) / r_r^safe = "
                           + ("irrational" if q is None else f"{float(q):.6g}") for name, q in res.pairs]
                          + [f"{name} of the inset arena: distance / r_r^safe = {q:.9g}" for name, q in res.corners]
                          + ([f"these {len(res.corners)} pairs of corners are the nearest to a whole number of spacings"]
                             if len(res.corners) == 3 else []))
        fit = res.violated
        if fit is not None:
            assert fit.chain is not None
            chain = ", ".join(f"({fmt(x)}, {fmt(y)})" for x, y in fit.chain)
            if disk:
                what = (f"the disk's diameter is exactly 2 r_e^safe + {fit.k - 1} r_r^safe long: {fit.k} robots at "
                        f"contact along it, centres {chain}, cannot move: the two at the ends have no step at all "
                        "(obligation dead.diameter) and the others can step only perpendicular to it (dead.corridor)")
            elif fit.walls.startswith("corners"):
                what = (f"{fit.walls} of the inset arena (the points r_e^safe or more from every wall) are exactly {fit.k - 1} r_r^safe apart: {fit.k} "
                        f"robots at contact from one to the other, centres {chain}, cannot move: the two in the corners "
                        "have no step at all (obligation dead.corner) and the others can step only perpendicular to the "
                        "chain (dead.corridor)")
            else:
                what = (f"walls {fit.walls} are exactly 2 r_e^safe + {fit.k - 1} r_r^safe apart: {fit.k} robots at "
                        f"contact across them, centres {chain}, can step only along the walls (obligation "
                        "dead.corridor)")
            return CheckResult(cid, premise(cid).paper, Verdict.VIOLATED, None,
                               what + "; a robot tries a step exactly along the walls or perpendicular to the chain only "
                               "when its heading is aligned with it to a multiple of 2 pi / 64 (the fall-back's headings; "
                               "the random walk draws such a step with probability 0), so in a state that meets every "
                               "invariant, in which none of them hears a target and no heading is so aligned, they never "
                               "move", self._corridor_repair(res) + "; a near fit leaves long stalls (docs/theory.md R1)",
                               method, (*values, ("k", str(fit.k)), ("chain", chain)))
        unplaced = "; ".join(f"{f.k} robots across {f.walls}: {f.why}" for f in res.fits)
        if res.undecided:
            also = f"; besides, a chain fits exactly between parallel walls, but no state with it was placed ({unplaced})" \
                if res.fits else ""
            return CheckResult(cid, premise(cid).paper, Verdict.UNKNOWN, None,
                               f"not decided: {res.undecided}, so the chains between corners (dead.corner) are not "
                               f"looked for{also}",
                               "list fewer vertices in environment.vertices (at most "
                               f"{corridor.GENERAL_EDGES} edges), or none that an inset of r_e^safe makes vanish "
                               "(docs/theory.md R1)", method, values)
        if res.fits:
            where = "along a diameter of the disk" if disk else "between parallel walls or corners"
            return CheckResult(cid, premise(cid).paper, Verdict.UNKNOWN, None,
                               f"a chain of robots at contact fits exactly {where}, but no state with it was "
                               f"placed ({unplaced})", self._corridor_repair(res) + " (docs/theory.md R1)", method, values)
        if disk:
            return CheckResult(cid, premise(cid).paper, Verdict.HOLDS, None,
                               f"the disk's diameter is not 2 r_e^safe + (k - 1) r_r^safe long for any 2 <= k <= n = {n} "
                               f"({spans})", None, method, values)
        walls = ("no two parallel walls are exactly 2 r_e^safe + (k - 1) r_r^safe apart" if res.pairs
                 else "no two walls of the arena are parallel")
        return CheckResult(cid, premise(cid).paper, Verdict.HOLDS, None,
                           f"{walls} and no two corners of the inset arena are exactly (k - 1) r_r^safe apart, for any "
                           f"2 <= k <= n = {n} ({spans})", None, method, values)

    def _corridor_repair(self, res: Any) -> str:
        """What to change so that no chain fits exactly: for a rectangle or a disk a concrete new
        size, offered only when the decision, run again on it, finds no fit at all."""
        from encapverify import corridor

        env, r = self.p.environment, self.robot
        generic = "change robot.r_safe or environment.r_safe so that no chain fits exactly"
        if env.shape == "disk":
            assert env.radius is not None
            trial: Environment = replace(env, radius=env.radius + r.r_safe / 4)
            change = f"set environment.radius to {fmt(env.radius + r.r_safe / 4)} (half a spacing of slack for a chain)"
        elif env.shape == "rectangle":
            assert env.width is not None and env.height is not None
            # the sides whose walls a chain spans (a corner chain spans both)
            height = any(f.walls.startswith(("y", "corners")) for f in res.fits)
            width = any(f.walls.startswith(("x", "corners")) for f in res.fits)
            trial = replace(env, width=env.width + r.r_safe / 2 if width else env.width,
                            height=env.height + r.r_safe / 2 if height else env.height)
            keys = [f"environment.{k} to {fmt(v + r.r_safe / 2)}" for k, v, on in
                    (("height", env.height, height), ("width", env.width, width)) if on]
            change = f"set {' and '.join(keys)} (half a spacing of slack for a chain)"
        else:
            return "move a wall, or " + generic
        again = corridor.decide(trial, trial.r_safe, r.r_safe, r.radius, self.p.swarm.count, self.p.targets)
        return f"{change}, or {generic}" if not again.fits else generic

    def open_link(self, c: Any) -> CheckResult:
        """An open link of the corrected theory's chain: ``unknown`` whatever the parameters."""
        return CheckResult(f"corrected.open.{c.id}", "docs/theory.md", Verdict.UNKNOWN, None,
                           f"not proved for the corrected controller: {c.what}; open link: {c.open}",
                           "no parameter change closes this link; docs/theory.md says what is proved", "theory")

    # -- derived values ---------------------------------------------------------------

    def n0(self, t: Target) -> float | None:
        """Eq. 18's ``n_0`` for ``t`` (:func:`ring_room` of ``beta_r + r_r`` on the circle of radius ``r_g^encap``)."""
        if t.name not in self._n0:
            self._n0[t.name] = ring_room(self.robot.beta + self.robot.radius, t.r_encap)
        return self._n0[t.name]

    def largest_required(self, t: Target) -> int:
        """The largest ``n_g`` with ``n_g <= n_0``, decided exactly. Eq. 18."""
        env = self.env(t.r_safe, t.r_encap)
        return largest_count(lambda n: self.fits_on_circle("liveness.capacity", env, n), self.n0(t))

    def fits_on_circle(self, check_id: str, env: exact.Env, k: int) -> bool:
        """Whether ``k`` robots meet premise ``check_id`` (Eq. 18's capacity or R5's ring: ``cos(2 pi / k) REL`` its
        bound), decided exactly in ``env``; one robot always does."""
        if k <= 1:
            return True
        decl = premise(check_id)
        d = exact.decide(("sym", "cos_n"), decl.rel, decl.tree(), env.with_values(cos_n=exact.cos_of(Fraction(2, k))),
                         timeout=self.timeout, budget=self.z3)
        return d.verdict == Verdict.HOLDS

    def r_encap_for_capacity(self, t: Target) -> str:
        """Smallest r_g^encap with five decimals (five significant digits if small) for which Eq. 18's ``n_g <= n_0`` holds, decided exactly at each
        candidate: ``(beta_r + r_r) / (2 sin(pi/n_g))`` rounded up, or that value itself at a tie."""
        L = self.robot.beta + self.robot.radius
        n = t.required
        q, d = grid_edge(lambda radius: self.fits_on_circle("liveness.capacity", self.env(t.r_safe, radius), n),
                         float(L) / (2 * math.sin(math.pi / n)), least=True)
        return _fixed(q, d)

    def derived(self) -> Derived:
        p, r = self.p, self.robot
        i_safe: dict[str, float | None] = {}
        It: dict[str, float | None] = {}
        for kind in ("robot", "boundary"):
            r_s, beta, law = self.source(kind)
            x = _fl(FORMULAS["threshold_distance"], self.env(r_s))
            i_safe[kind] = _law_value(kind, law, beta, x)
        for t in p.targets:
            x = _fl(FORMULAS["threshold_distance"], self.env(t.r_safe))
            It[t.name] = _law_value("target", t.signal, t.beta, x)
        i_safe["target"] = It[p.targets[0].name]
        env = self.env(r.r_safe)
        n0 = {t.name: self.n0(t) for t in p.targets}
        rmin: dict[str, float] = {}
        for t in p.targets:
            ann = _fl(FORMULAS["annulus_min"], self.env(t.r_safe))
            cap = 0.0 if t.required == 1 else float(r.beta + r.radius) / (2 * math.sin(math.pi / t.required))
            rmin[t.name] = max(ann, cap)
        vals = env.values
        exact = {"d_max_bound": exact_text(FORMULAS["d_max_bound"], vals),
                 "beta_r_min": exact_text(FORMULAS["beta_r_lower"], vals),
                 "beta_r_max": exact_text(FORMULAS["beta_r_upper"], vals),
                 "n0": {t.name: exact_text(FORMULAS["n0"], self.env(t.r_safe, t.r_encap).values) for t in p.targets}}
        return Derived(i_safe, It, _fl(FORMULAS["d_max_bound"], env), _fl(FORMULAS["beta_r_lower"], env),
                       _fl(FORMULAS["beta_r_upper"], env), n0, rmin, exact)


def _monotone_memo(law: SignalLaw, beta: Fraction, timeout: float) -> Any:
    """Assumption 3 for a law and cutoff, decided once per process: files of a repository
    usually share their signal laws. A pure function of its arguments, remembered under the
    law and cutoff in integers and text (they hash fast); an unknown (out of work) is
    remembered only for the same timeout; one stopped by the clock or by an error is not
    remembered."""
    k = (_law_key(law), beta.numerator, beta.denominator, timeout)
    hit = _MONOTONE.get(k)
    if hit is None:
        from encapverify.assumption3 import CLOCK_NOTE, monotone

        if len(_MONOTONE) >= 256:
            _MONOTONE.clear()
        hit = monotone(law, beta, timeout=timeout)
        if hit.method != "error" and CLOCK_NOTE not in hit.reason:  # those two may not recur
            _MONOTONE[k] = hit
    return hit


_MONOTONE: dict[tuple[Any, ...], Any] = {}


def _law_key(law: SignalLaw) -> tuple[Any, ...]:
    """A signal law as a tuple of strings and integers: equal laws give equal keys."""
    s, sc = law.strength, law.scale
    return (law.law, law.expr, s.numerator, s.denominator, None if sc is None else (sc.numerator, sc.denominator))


def _law_value(kind: str, law: SignalLaw, beta: Fraction, x: float) -> float | None:
    try:
        if kind == "boundary":
            return readings.line_reading(law, float(beta), x)
        return readings.reading(law, float(beta), x)
    except (ValueError, ArithmeticError):
        return None


def _clearance_compared(env: Environment, centre: tuple[Fraction, Fraction], reach: Tree,
                        values: dict[str, Value]) -> list[Compared]:
    """The comparisons that keep the disk of radius ``reach`` (a tree over ``values``) about ``centre``
    inside a rectangle (each side) or a disk (centred at the origin), as
    :func:`encapverify.geometry.clearance_at_least` decides them; none for a polygon, whose edges'
    distances are not compared as formulas."""
    if env.shape == "rectangle":
        assert env.width is not None and env.height is not None
        out = []
        for z, side in ((centre[0], env.width), (centre[1], env.height)):
            out.append(Compared(("sym", "z"), ">=", reach, {**values, "z": z}))
            out.append(Compared(("sym", "side"), ">=", ("add", ("sym", "z"), reach), {**values, "side": side, "z": z}))
        return out
    if env.shape == "disk":
        assert env.radius is not None
        room: Tree = ("add", ("sym", "E"), ("mul", ("rat", -1, 1), reach))
        return [Compared(room, ">=", ("sqrt", ("sym", "c2")),
                         {**values, "E": env.radius, "c2": centre[0] ** 2 + centre[1] ** 2})]
    return []


def _combine(cid: str, results: list[CheckResult]) -> CheckResult:
    """One check from several per-target decisions: the worst verdict, the smallest margin."""
    if len(results) == 1:
        return results[0]
    worst = max(results, key=lambda c: (c.verdict, -(c.margin if c.margin is not None else math.inf)))
    margins = [c.margin for c in results if c.margin is not None]
    repairs = [c.repair for c in results if c.repair]
    return CheckResult(cid, worst.paper, worst.verdict, min(margins) if margins else None,
                       "; ".join(c.message for c in results), "; ".join(repairs) or None, worst.method, worst.values,
                       compared=tuple(c for r in results for c in r.compared))
