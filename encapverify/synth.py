"""Synthesis: the exact optimum of one parameter under every premise of ``check``, and the
smallest single-parameter repairs of a violated file (Lemmas V.2, V.3, V.5; docs/interface.md section 7).

The search is exact bisection on the checker (:func:`encapverify.checker.check_params`, which
decides every premise exactly): rational midpoints bracket the optimum between a value where
every check holds and one where some check fails. The checks that fail just past the bracket
bind; when a binding premise depends on the objective alone (the other free keys held at their
chosen values), its condition, read from what its check compared (the premise's declared trees,
:class:`encapverify.checker.Compared`), is solved exactly (sympy) for the closed-form optimum, and
the condition's strictness says whether the optimum is attained. A supremum that is not attained,
or not a finite decimal, is written just inside, with as few decimals as keep every check true.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from encapverify.errors import UsageError
from encapverify.params import MAX_ROBOTS, NUMBER_RANGE, Params, fmt
from encapverify.verdict import Verdict

# --------------------------------------------------------------------------------------
# Keys: dotted paths into the parameter file

ROBOT_KEYS = ("radius", "d_max", "r_safe", "beta")
TARGET_KEYS = ("radius", "r_safe", "r_encap", "beta", "required")
ENV_KEYS = ("r_safe", "beta", "width", "height", "radius")
INTEGER_KEYS = ("robot.sensors", "swarm.count")


@dataclass(frozen=True)
class Key:
    """A parameter the search may change."""

    path: str
    integer: bool
    get: Callable[[Params], Fraction]
    set: Callable[[Params, Fraction], Params]
    minimum: Fraction  # the smallest admissible value (exclusive for reals, inclusive for integers)
    maximum: Fraction | None = None  # the largest admissible value (inclusive)


def _target_setter(name: str | None, field: str) -> Callable[[Params, Fraction], Params]:
    def setter(p: Params, v: Fraction) -> Params:
        val: Any = int(v) if field == "required" else v
        ts = tuple(dataclasses.replace(t, **{field: val}) if name is None or t.name == name else t for t in p.targets)
        return dataclasses.replace(p, targets=ts)

    return setter


def key(params: Params, path: str) -> Key:
    """The :class:`Key` for a dotted path (``robot.d_max``, ``target_defaults.r_encap``,
    ``targets.t1.required``, ``robot.sensors``, ``swarm.count``, ``environment.beta``)."""
    parts = path.split(".")
    valid = ("robot." + "|".join(ROBOT_KEYS + ("sensors",)) + ", swarm.count, environment."
             + "|".join(ENV_KEYS) + ", target_defaults." + "|".join(TARGET_KEYS) + ", targets.<name>.<key>")
    bad = UsageError(f"key {path!r} cannot be searched; valid keys: {valid}")
    if parts[0] == "robot" and len(parts) == 2:
        f = parts[1]
        if f == "sensors":
            def set_p(p: Params, v: Fraction) -> Params:
                n = int(v)
                angles = tuple(Fraction(360 * k, n) for k in range(n))
                return dataclasses.replace(p, robot=dataclasses.replace(p.robot, sensor_angles_deg=angles, symmetric=True))

            if not params.robot.symmetric:
                raise UsageError("robot.sensors: the file places its sensors asymmetrically (sensor_angles_deg); "
                                 "only an equally spaced count can be searched")
            return Key(path, True, lambda p: Fraction(p.robot.p), set_p, Fraction(1), Fraction(3600))
        if f in ROBOT_KEYS:
            return Key(path, False, lambda p: getattr(p.robot, f),
                       lambda p, v: dataclasses.replace(p, robot=dataclasses.replace(p.robot, **{f: v})),  # type: ignore[arg-type]
                       Fraction(0))
        raise bad
    if parts == ["swarm", "count"]:
        if params.swarm.initial is not None:
            raise UsageError(f"swarm.count: the file places its {len(params.swarm.initial)} robots (swarm.initial), "
                             "so their count cannot change without new positions; remove swarm.initial to search it")
        return Key(path, True, lambda p: Fraction(p.swarm.count),
                   lambda p, v: dataclasses.replace(p, swarm=dataclasses.replace(p.swarm, count=int(v))),
                   Fraction(1), Fraction(MAX_ROBOTS))
    if parts[0] == "environment" and len(parts) == 2 and parts[1] in ENV_KEYS:
        f = parts[1]
        if getattr(params.environment, f) is None:
            raise UsageError(f"{path}: the environment is a {params.environment.shape}, which has no {f}")
        return Key(path, False, lambda p: getattr(p.environment, f),
                   lambda p, v: dataclasses.replace(p, environment=dataclasses.replace(p.environment, **{f: v})),  # type: ignore[arg-type]
                   Fraction(0))
    if parts[0] == "target_defaults" and len(parts) == 2 and parts[1] in TARGET_KEYS:
        f = parts[1]
        vals = {getattr(t, f) for t in params.targets}
        if len(vals) > 1:
            raise UsageError(f"{path}: the targets differ in {f}; name one with targets.<name>.{f}")
        return Key(path, f == "required", lambda p: Fraction(getattr(p.targets[0], f)), _target_setter(None, f),
                   Fraction(1) if f == "required" else Fraction(0), Fraction(MAX_ROBOTS) if f == "required" else None)
    if parts[0] == "targets" and len(parts) == 3 and parts[2] in TARGET_KEYS:
        name, f = parts[1], parts[2]
        idx = next((i for i, t in enumerate(params.targets) if t.name == name), None)
        if idx is None:
            raise UsageError(f"{path}: no target named {name!r}; targets: " + ", ".join(t.name for t in params.targets))
        return Key(path, f == "required", lambda p: Fraction(getattr(p.targets[idx], f)), _target_setter(name, f),
                   Fraction(1) if f == "required" else Fraction(0), Fraction(MAX_ROBOTS) if f == "required" else None)
    raise bad


def numeric_keys(params: Params) -> list[str]:
    """Every key :func:`suggest` tries for this file."""
    out = [f"robot.{k}" for k in ROBOT_KEYS]
    if params.robot.symmetric:
        out.append("robot.sensors")
    if params.swarm.initial is None:   # placed robots keep their count
        out.append("swarm.count")
    out += [f"environment.{k}" for k in ENV_KEYS if getattr(params.environment, k) is not None]
    if len(params.targets) == 1 or all(len({getattr(t, f) for t in params.targets}) == 1 for f in TARGET_KEYS):
        out += [f"target_defaults.{k}" for k in TARGET_KEYS]
    else:
        out += [f"targets.{t.name}.{k}" for t in params.targets for k in TARGET_KEYS]
    return out


# --------------------------------------------------------------------------------------
# The checker as an oracle


SUGGEST_CHECKS_PER_SECOND = 100
""":func:`suggest` decides at most this many variants of the file per second of ``timeout``: a
count, not the clock, so the same file and time limit give the same suggestions."""
SUGGEST_CLOCK_SLACK = 2.0
"""Seconds beyond ``SUGGEST_CHECKS_PER_SECOND * timeout^2`` after which :func:`suggest` decides no new
variant: a backstop for files whose every check outlasts its time limit (the count stops the others
first, the same way on every run)."""


SYNTH_CHECKS = 10_000
""":func:`synthesize` decides at most this many files unless told otherwise (``synth --checks``): a count,
not the clock, so the same file and limit give the same result, and a search over several free keys, whose
checks multiply, still ends. The count, not ``timeout`` (a limit on each check's solver), bounds how long
the search runs: about the count times the time of one check."""


class OutOfChecks(Exception):
    """The oracle decided as many variants as it was allowed to."""


class SearchStopped(Exception):
    """:func:`synthesize` used up its checks (``checks``, :data:`SYNTH_CHECKS` by default) before it
    decided the optimum."""

    def __init__(self, checks: int, why: str = ""):
        self.checks = checks
        super().__init__(why or f"stopped after deciding {checks} files (--checks {checks}) without deciding the optimum: "
                         "raise --checks, or free fewer keys (each free key multiplies the checks the others need)")


class Oracle:
    """check_params with a cache; ``holds`` is True only when every check of ``theory`` holds.

    Under the ``corrected`` theory (docs/theory.md) that is every paper check, every audit check
    and every corrected premise; its open links (``corrected.open.*``) are unknown whatever the
    parameters, and ``corrected.model`` (the controller and noise the theorems are about) is no
    number, so no parameter change can be asked of them and they are left out."""

    def __init__(self, timeout: float = 10.0, theory: str = "paper", max_calls: int | None = None):
        self.timeout = timeout
        self.theory = theory
        self.cache: dict[Any, Any] = {}
        self.calls = 0
        self.max_calls = max_calls
        """At most this many files decided (:class:`OutOfChecks` beyond), or no bound."""
        self.deadline: float | None = None
        """No new file is decided after this ``time.monotonic()`` (:class:`OutOfChecks`), or no bound."""

    def _checks(self, res: Any) -> list[Any]:
        if self.theory == "paper":
            return list(res.checks)
        from encapverify.premises import OPEN_PREFIX

        return [*res.checks, *res.audit,
                *(c for c in res.corrected if not c.id.startswith(OPEN_PREFIX) and c.id != "corrected.model")]

    def result(self, p: Params) -> Any:
        from encapverify.checker import check_params

        k = _fingerprint(p)
        if k not in self.cache:
            if self.max_calls is not None and self.calls >= self.max_calls or \
                    self.deadline is not None and time.monotonic() > self.deadline:
                raise OutOfChecks(self.calls)
            self.calls += 1
            try:
                self.cache[k] = check_params(p, timeout=self.timeout)
            except (ArithmeticError, ValueError) as exc:  # the checker cannot evaluate this point
                self.cache[k] = exc
        return self.cache[k]

    def holds(self, p: Params) -> bool:
        res = self.result(p)
        return not isinstance(res, Exception) and all(c.verdict == Verdict.HOLDS for c in self._checks(res))

    def violated(self, p: Params) -> bool:
        """Whether some check of ``p`` is violated (or could not be evaluated), not merely unknown."""
        res = self.result(p)
        return isinstance(res, Exception) or any(c.verdict == Verdict.VIOLATED for c in self._checks(res))

    def checked(self, p: Params) -> dict[str, Any]:
        """The checks of ``p`` by id (none when the checker could not evaluate it)."""
        res = self.result(p)
        return {} if isinstance(res, Exception) else {c.id: c for c in self._checks(res)}

    def failing(self, p: Params) -> list[str]:
        res = self.result(p)
        if isinstance(res, Exception):
            return [f"check could not evaluate ({type(res).__name__})"]
        return [c.id for c in self._checks(res) if c.verdict != Verdict.HOLDS]


def _fingerprint(p: Params) -> Any:
    return (p.robot, p.swarm, p.environment, p.targets)


def _valid(k: Key, p: Params, v: Fraction) -> Params | None:
    if v < k.minimum or (not k.integer and v == k.minimum):
        return None
    if k.maximum is not None and v > k.maximum:
        return None
    if k.integer and v.denominator != 1:
        return None
    try:
        return k.set(p, v)
    except (ValueError, TypeError):  # pragma: no cover - a setter refusing a value
        return None


def _ok(oracle: Oracle, k: Key, p: Params, v: Fraction) -> bool:
    q = _valid(k, p, v)
    return q is not None and oracle.holds(q)


def _size(*values: Fraction) -> Fraction:
    """The scale that tolerances and steps are relative to: the largest ``|value|``, or 1 when
    every value is 0. Relative throughout, so a design written at any scale is searched alike."""
    return max((abs(v) for v in values), default=Fraction(0)) or Fraction(1)


def _shortest_decimal(good: Fraction, bad: Fraction) -> Fraction:
    """The decimal with the fewest places from ``good`` (included) towards ``bad`` (excluded), the
    one nearest ``bad`` among those: where a search's bracket closes, the value a user would write."""
    if good == bad:
        return good
    n = _places(_size(good, bad)) - 2   # a unit above both: no multiple of it lies between them but 0
    while True:
        n += 1
        unit = Fraction(10) ** -n
        if good < bad:
            cand = math.ceil(bad / unit) * unit - unit      # the largest multiple of unit below bad
            if cand >= good:
                return cand
        else:
            cand = math.floor(bad / unit) * unit + unit       # the smallest multiple of unit above bad
            if cand <= good:
                return cand


def _places(tol: Fraction) -> int:
    """The fewest decimal places whose unit is at most ``tol`` (negative: whole tens, hundreds, ...)."""
    n = 1 - len(str(tol.numerator // tol.denominator)) if tol >= 1 else 0
    while Fraction(10) ** -n > tol:
        n += 1
    return n


def _bisect(oracle: Oracle, k: Key, p: Params, good: Fraction, bad: Fraction, rel: Fraction) -> tuple[Fraction, Fraction]:
    """Shrink [good, bad] (either order) keeping ``good`` feasible and ``bad`` infeasible."""
    if k.integer:
        while abs(bad - good) > 1:
            mid = Fraction((good + bad) // 2) if good < bad else Fraction(-((-(good + bad)) // 2))
            if mid in (good, bad):
                break
            if _ok(oracle, k, p, mid):
                good = mid
            else:
                bad = mid
        return good, bad
    scale = _size(good, bad)
    while abs(bad - good) > rel * scale:
        mid = (good + bad) / 2
        if _ok(oracle, k, p, mid):
            good = mid
        else:
            bad = mid
    return good, bad


def _outward(k: Key, v: Fraction, direction: int, steps: int = 21) -> list[Fraction]:
    """Candidate values moving away from ``v`` (geometric steps), nearest first."""
    out = []
    if k.integer:
        d = 1
        for _ in range(steps):
            out.append(v + direction * d)
            d = d + 1 if d < 8 else d * 2
        return [x for x in out if k.maximum is None or x <= k.maximum]
    base = abs(v) if v != 0 else Fraction(1)
    f = Fraction(1, 1000)
    halvings = 1
    for _ in range(steps):
        if direction < 0 and f >= Fraction(1, 2):
            out.append(v * Fraction(1, 2) ** halvings)
            halvings += 1
        else:
            out.append(v + direction * base * f)
            f *= 2
    return out


def _failing_at(oracle: Oracle, k: Key, p: Params, v: Fraction) -> set[str] | None:
    """The checks that do not hold with ``k`` at ``v`` (empty: every check holds), or None when ``v``
    is out of ``k``'s range."""
    q = _valid(k, p, v)
    return None if q is None else set(oracle.failing(q))


def nearest_feasible(oracle: Oracle, k: Key, p: Params, direction: int, rel: Fraction = Fraction(1, 10**9)) -> tuple[Fraction, Fraction] | None:
    """The boundary of the feasible set nearest to the current value in ``direction``
    (+1 up, -1 down): ``(inside, outside)`` bracketing it, or None when nothing is found."""
    v = k.get(p)
    last_bad = v
    last_failing = set(oracle.failing(p))
    for cand in _outward(k, v, direction):
        failing = _failing_at(oracle, k, p, cand)
        if failing is None:
            return None
        if not failing:
            return _bisect(oracle, k, p, cand, last_bad, rel)
        if last_failing and not last_failing & failing:
            band = _band(oracle, k, p, (last_bad, last_failing), (cand, failing), rel)
            if band is not None:
                return band
        last_bad, last_failing = cand, failing
    return None


BAND_RESOLUTION = Fraction(1, 10**6)
"""The narrowest feasible band, relative to the values, that :func:`_band` looks for."""


def _band(oracle: Oracle, k: Key, p: Params, near: tuple[Fraction, set[str]], far: tuple[Fraction, set[str]],
          rel: Fraction) -> tuple[Fraction, Fraction] | None:
    """A feasible band between two values that fail disjoint sets of checks (``(value, failing)``
    each), where a geometric step can jump over it: bisection keeps the end whose checks a midpoint
    fails, and gives up when a midpoint fails checks of both ends or others (the failures overlap).
    ``(inside, outside)`` bracketing the band's boundary nearer ``near``, as :func:`nearest_feasible`."""
    (a, fa), (b, fb) = near, far
    scale = _size(a, b)
    # a band narrower than 10^-6 of the values is not looked for: where there is none, the search costs
    # its bisection's checks (the nearest boundary itself is bracketed to ``rel`` once a band is found)
    while abs(b - a) > (1 if k.integer else max(rel, BAND_RESOLUTION) * scale):
        mid = Fraction((a + b) // 2) if k.integer else (a + b) / 2
        fm = None if mid in (a, b) else _failing_at(oracle, k, p, mid)
        if fm is None:
            return None
        if not fm:
            return _bisect(oracle, k, p, mid, a, rel)
        if fm <= fa and not fm & fb:
            a = mid
        elif fm <= fb and not fm & fa:
            b = mid
        else:
            return None
    return None


# --------------------------------------------------------------------------------------
# Exact conditions of the premises, for the closed form at the optimum


@dataclass(frozen=True)
class Condition:
    """``slack >= 0`` (or ``> 0`` when strict) for one premise, as a sympy expression in ``x``."""

    check: str
    strict: bool
    slack: Any
    text: str


def binding_conditions(oracle: Oracle, k: Key, good_p: Params, bad: Fraction) -> list[Condition]:
    """The conditions, in ``x`` for ``k``, of the comparisons that hold with ``k`` as in ``good_p`` and
    fail with ``k`` at ``bad``, read from what the checks failing at ``bad`` compared
    (:class:`encapverify.checker.Compared`: the premises' declared trees). A comparison qualifies when
    the check made it, in the same trees, at both ends and every symbol whose value moved is ``k``
    itself at both (so it depends on ``k`` alone); a symbol that is a function of ``k`` (``cos(pi/p)``
    of the sensor count) leaves it without a closed form. Holding and failing are decided exactly."""
    import sympy as sp

    from encapverify.derivations import sympy_from_tree, sympy_value
    from encapverify.premises import holds, premise
    from encapverify.proofs import sign

    bad_p = k.set(good_p, bad)
    at_good, at_bad = oracle.checked(good_p), oracle.checked(bad_p)
    good = k.get(good_p)
    x, named = sp.Symbol("x", positive=True), sp.Symbol(k.path)
    out = []
    for cid, res in at_bad.items():
        before = at_good.get(cid)
        if res.verdict == Verdict.HOLDS or before is None or len(before.compared) != len(res.compared):
            continue
        for cb, cg in zip(res.compared, before.compared, strict=True):
            if (cb.quantity, cb.rel, cb.bound) != (cg.quantity, cg.rel, cg.bound) or cb.values.keys() != cg.values.keys():
                continue
            moved = {s for s in cb.values if cb.values[s] != cg.values[s]}
            if not moved or any(cb.values[s] != bad or cg.values[s] != good for s in moved):
                continue

            def side(tree: Any, var: Any, cb: Any = cb, moved: set[str] = moved) -> Any:
                return sympy_from_tree(tree, {s: var if s in moved else sympy_value(v) for s, v in cb.values.items()})

            quantity, bound = side(cb.quantity, x), side(cb.bound, x)
            slack = quantity - bound if cb.rel in (">", ">=") else bound - quantity
            at = {e: sign(slack.subs(x, sp.Rational(e.numerator, e.denominator))) for e in (good, bad)}
            strict = cb.rel in ("<", ">")
            if not (holds(at[good], ">" if strict else ">=", 0) and not holds(at[bad], ">" if strict else ">=", 0)):
                continue  # the comparison does not turn false across the bracket
            text = f"{premise(cid).paper}: {sp.sstr(side(cb.quantity, named))} {cb.rel} {sp.sstr(side(cb.bound, named))}"
            out.append(Condition(cid, strict, slack, text))
    return out


def _exact_boundary(oracle: Oracle, k: Key, good_p: Params, bad: Fraction) -> tuple[Any, Condition] | None:
    """The exact value between ``k``'s value in ``good_p`` (where every check holds) and ``bad``
    (where some fail) at which the first binding premise that depends on ``k`` alone turns false,
    with that premise (:func:`binding_conditions`): of every root in the bracket, the one nearest
    ``good_p``. None when no closed form applies, and when a check failing at ``bad`` has no
    comparison that turns false across the bracket (it may turn false first, where no formula says)."""
    import sympy as sp

    from encapverify.proofs import sign

    x = sp.Symbol("x", positive=True)
    good = k.get(good_p)
    lo, hi = sorted((good, bad))
    lo_s, hi_s = sp.Rational(lo.numerator, lo.denominator), sp.Rational(hi.numerator, hi.denominator)
    conditions = binding_conditions(oracle, k, good_p, bad)
    failing = {c for c, r in oracle.checked(k.set(good_p, bad)).items() if r.verdict != Verdict.HOLDS}
    if not conditions or failing - {c.check for c in conditions}:
        return None
    found: list[tuple[Any, Condition]] = []
    for cond in conditions:
        if x not in cond.slack.free_symbols:
            continue
        try:
            roots = sp.solve(sp.Eq(cond.slack, 0), x)
        except (NotImplementedError, ValueError):  # pragma: no cover - sympy cannot solve it
            continue
        for root in roots:
            root = sp.nsimplify(root) if root.is_Float else root
            if not root.is_real:
                continue
            if sign(root - lo_s) >= 0 and sign(hi_s - root) >= 0 and sign(cond.slack.subs(x, root)) == 0:
                found.append((sp.radsimp(root), cond))
    if not found:
        return None
    g = sp.Rational(good.numerator, good.denominator)
    nearest = found[0]
    for cand in found[1:]:
        if sign(abs(cand[0] - g) - abs(nearest[0] - g)) < 0:
            nearest = cand
    return nearest


# --------------------------------------------------------------------------------------
# Synthesis


@dataclass(frozen=True)
class SynthResult:
    """The optimum of ``objective`` over the free keys under every check."""

    objective: str
    sense: str  # maximize | minimize
    params: Params  # the file written: every check holds
    value: Fraction  # the objective's value in that file
    optimum: str  # the exact optimum (closed form or bracket) as text
    optimum_float: float
    attained: bool | None  # None when unbounded
    binding: tuple[str, ...]
    condition: str
    free_values: tuple[tuple[str, Fraction], ...]
    unbounded: bool = False
    evaluations: int = 0


def _inner(oracle: Oracle, keys: list[Key], p: Params) -> Params | None:
    """Make every check hold by changing the non-objective free keys one at a time (nearest
    feasible value of each, two passes); None when that fails."""
    if oracle.holds(p):
        return p
    for _ in range(2):
        for k in keys:
            best = None
            for direction in (1, -1):
                hit = nearest_feasible(oracle, k, p, direction)
                if hit is not None:
                    v = hit[0] if k.integer else _nice(oracle, k, p, hit[0], hit[1])
                    if best is None or abs(v - k.get(p)) < abs(best - k.get(p)):
                        best = v
            if best is not None:
                p = k.set(p, best)
                if oracle.holds(p):
                    return p
    return p if oracle.holds(p) else None


def synthesize(params: Params, free: list[str], objective: str, sense: str, *,
               timeout: float = 10.0, rel: Fraction = Fraction(1, 10**12), theory: str = "paper",
               checks: int = SYNTH_CHECKS) -> SynthResult:
    """Optimise ``objective`` (one of ``free``) under every premise of ``theory`` (``paper`` or
    ``corrected``, whose open links no parameter can close), each check's solver limited to ``timeout``
    seconds. :class:`SearchStopped` when that takes more than ``checks`` checks."""
    if isinstance(checks, bool) or not isinstance(checks, int) or checks < 1:
        raise UsageError(f"checks: expected a whole number of at least 1, got {checks!r}")
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not (math.isfinite(timeout) and timeout > 0):
        raise UsageError(f"timeout: must be a positive finite number of seconds, got {timeout!r}")
    oracle = Oracle(timeout, theory, max_calls=checks)
    try:
        return _synthesize(oracle, params, free, objective, sense, rel)
    except OutOfChecks as exc:
        raise SearchStopped(exc.args[0]) from None


def _synthesize(oracle: Oracle, params: Params, free: list[str], objective: str, sense: str, rel: Fraction) -> SynthResult:
    if sense not in ("maximize", "minimize"):
        raise UsageError(f"sense {sense!r}: use maximize or minimize")
    if objective not in free:
        raise UsageError(f"--{sense} {objective}: the objective must be one of the --free keys ({', '.join(free)})")
    twice = sorted({f for f in free if free.count(f) > 1})
    if twice:
        raise UsageError(f"--free lists {', '.join(twice)} twice; give each key once")
    keys = [key(params, f) for f in free]
    k = keys[free.index(objective)]
    others = [x for x in keys if x.path != objective]
    start = _inner(oracle, others, params) if others else (params if oracle.holds(params) else None)
    if start is None:
        hit_up = nearest_feasible(oracle, k, params, 1)
        hit_dn = nearest_feasible(oracle, k, params, -1)
        cands = [h for h in (hit_up, hit_dn) if h is not None]
        if not cands:
            raise UsageError(f"no value of {objective} near {fmt(k.get(params))} makes every check hold "
                             f"(failing: {', '.join(oracle.failing(params))}); free more keys")
        start = k.set(params, min(cands, key=lambda h: abs(h[0] - k.get(params)))[0])
    direction = 1 if sense == "maximize" else -1

    def feasible(v: Fraction) -> Params | None:
        q = _valid(k, start, v)
        if q is None:
            return None
        return _inner(oracle, others, q) if others else (q if oracle.holds(q) else None)

    good = k.get(start)
    good_p = start
    bad: Fraction | None = None
    step = Fraction(1) if k.integer else _size(good) / 8
    top = NUMBER_RANGE[1] if k.maximum is None else min(k.maximum, NUMBER_RANGE[1])
    # a positive length or strength shrinks at most to the smallest number a parameter file takes
    bottom = max(k.minimum, NUMBER_RANGE[0]) if not k.integer and k.minimum >= 0 else None
    # doubling from a step relative to the start reaches the largest number a file takes from the smallest
    for _ in range(math.ceil(math.log2(NUMBER_RANGE[1] / NUMBER_RANGE[0])) + 8):
        cand = good + direction * step
        if direction > 0 and cand > top:
            cand = top  # the largest number a parameter file takes
        if direction < 0 and bottom is not None and cand < bottom:
            cand = bottom
        q = feasible(cand)
        if q is None:
            bad = cand
            break
        good, good_p = cand, q
        if good in (top, bottom):
            break
        step *= 2
    if bad is None:
        how = "grows without a premise binding, up to" if direction > 0 else "shrinks without a premise binding, down to"
        edge = " (the largest number a parameter file takes)" if good == NUMBER_RANGE[1] else (
            " (the smallest number a parameter file takes)" if good == NUMBER_RANGE[0] else "")
        return SynthResult(objective, sense, good_p, good, f"unbounded ({how} {fmt(good)}{edge})", float(good),
                           None, (), "", tuple((x.path, x.get(good_p)) for x in keys), True, oracle.calls)
    # bisection between good and bad
    scale = _size(good)
    while (abs(bad - good) > 1) if k.integer else (abs(bad - good) > rel * scale):
        mid = Fraction((good + bad) // 2) if k.integer else (good + bad) / 2
        if k.integer and mid in (good, bad):
            mid = good + direction
            if mid == bad:
                break
        q = feasible(mid)
        if q is None:
            bad = mid
        else:
            good, good_p = mid, q
    bad_p = k.set(good_p, bad)
    in_range = _valid(k, good_p, bad) is not None
    failing = oracle.failing(bad_p) if in_range else [f"{objective} out of range"]
    if in_range and not oracle.violated(bad_p):
        # beyond the last value found, the checks that do not hold are unknown, not violated: no optimum is decided
        raise SearchStopped(oracle.calls, f"every check holds at {objective} = {fmt(good)}, but at {fmt(bad)} "
                            f"{', '.join(failing)} {'is' if len(failing) == 1 else 'are'} unknown, not violated, so the "
                            "optimum is not decided (an unknown is not taken for a violation)")
    if k.integer:
        return SynthResult(objective, sense, good_p, good, fmt(good), float(good), True, tuple(failing),
                           "", tuple((x.path, x.get(good_p)) for x in keys), False, oracle.calls)

    def bracketed() -> SynthResult:
        lo, hi = sorted((good, bad))
        # the decimal with the fewest places between the two ends (the bad end excluded), when it holds:
        # a polygon's largest r_g^encap of 4.79 was written 4.789999999996143742464482784271240234375
        short = _shortest_decimal(good, bad)
        q = feasible(short) if short != good else None
        value, at = (short, q) if q is not None else (good, good_p)
        return SynthResult(objective, sense, at, value, f"in [{fmt(lo)}, {fmt(hi)}] (no closed form for the binding premise)",
                           float(value), None, tuple(failing), "", tuple((x.path, x.get(at)) for x in keys), False, oracle.calls)

    exact = _exact_boundary(oracle, k, good_p, bad)
    if exact is None:
        return bracketed()
    root, cond = exact
    import sympy as sp

    attained = (not cond.strict) and bool(root.is_Rational)
    best = good
    if attained:
        fr = Fraction(int(root.p), int(root.q))
        q = _valid(k, good_p, fr)
        if q is not None and _writable(fr) and oracle.holds(q):
            best, good_p = fr, q
        elif q is not None and _writable(fr):
            return bracketed()  # the premise's own condition holds there, yet a check fails: the root is not the optimum
        else:
            attained = False
    if not attained:
        best, good_p = _just_inside(oracle, k, good_p, root, direction)
    return SynthResult(objective, sense, good_p, best, sp.sstr(root), float(sp.N(root, 30)), attained,
                       tuple(failing), cond.text, tuple((x.path, x.get(good_p)) for x in keys), False, oracle.calls)


def _just_inside(oracle: Oracle, k: Key, p: Params, root: Any, direction: int) -> tuple[Fraction, Params]:
    """The value with the fewest decimals strictly inside the optimum that keeps every check."""
    import sympy as sp

    from encapverify.tomlwrite import round_inside

    exact = sp.N(root, 60)
    approx = Fraction(str(exact))
    # just inside: within 1e-9 of the optimum (relative to its size), then as few decimals as that allows
    tol = _size(approx) / 10**9
    first = _places(tol)
    for places in range(first, first + 30):
        v = round_inside(approx, places, "down" if direction > 0 else "up")
        if (v - approx) * direction >= 0:  # rounding hit the optimum itself: step inside
            v -= direction * Fraction(10) ** -places
        q = _valid(k, p, v)
        if q is not None and oracle.holds(q):
            return v, q
    return k.get(p), p  # pragma: no cover - the bracket's feasible end is always available


# --------------------------------------------------------------------------------------
# check --suggest


@dataclass(frozen=True)
class Suggestion:
    """The smallest change of one parameter that makes every check hold."""

    key: str
    current: Fraction
    suggested: Fraction
    note: str

    def text(self) -> str:
        return self.note


def holds_phrase(params: Params, theory: str) -> str:
    """``every check holds``, or under the corrected theory for a file whose runs its theorems do
    not cover, ``every check holds but corrected.model (...)``: no number closes that premise."""
    from encapverify.params import theorem_gap

    gap = theorem_gap(params) if theory == "corrected" else ()
    if not gap:
        return "every check holds"
    return ("every check holds but corrected.model (the file runs " + ", ".join(gap)
            + "; the corrected theorems need the corrected controller with noise-free readings)")


def suggest(params: Params, *, timeout: float = 10.0, keys: list[str] | None = None,
            theory: str = "paper") -> list[Suggestion]:
    """For a violated file: each single parameter's smallest change that makes every check of
    ``theory`` hold (nearest feasible value, with as few decimals as keep it feasible), nearest first."""
    limit = max(1, int(SUGGEST_CHECKS_PER_SECOND * timeout))
    start = time.monotonic()
    oracle = Oracle(timeout, theory, max_calls=limit + 1)   # the file itself, then the variants
    if oracle.holds(params):
        return []
    # the clock bounds the variants too, since one check's work can outlast its time limit
    oracle.deadline = start + SUGGEST_CHECKS_PER_SECOND * timeout * timeout + SUGGEST_CLOCK_SLACK
    failing = oracle.failing(params)
    out: list[Suggestion] = []
    try:
        _suggest_keys(oracle, params, keys or numeric_keys(params), failing, theory, out)
        stopped = False
    except OutOfChecks:
        stopped = True
    out.sort(key=lambda s: abs(s.suggested - s.current) / _size(s.current))
    if stopped:
        decided = oracle.calls - 1
        why = (f"the work a time limit of {timeout:g} s allows them, {SUGGEST_CHECKS_PER_SECOND} per second" if decided >= limit
               else f"when their clock bound of {SUGGEST_CHECKS_PER_SECOND} x {timeout:g}^2 + {SUGGEST_CLOCK_SLACK:g} s ran out")
        out.append(Suggestion("", Fraction(0), Fraction(0),
                              f"(suggestions stopped after deciding {decided} variant{'s' if decided != 1 else ''} of the "
                              f"file, {why}; raise --timeout for the rest)"))
    return out


def _suggest_keys(oracle: Oracle, params: Params, paths: list[str], failing: list[str], theory: str,
                  out: list[Suggestion]) -> None:
    """:func:`suggest`'s search, key by key, appending to ``out`` (kept when the oracle runs out)."""
    for path in paths:
        try:
            k = key(params, path)
        except UsageError:
            continue
        cur = k.get(params)
        best: tuple[Fraction, Fraction, Params] | None = None
        for direction in (1, -1):
            hit = nearest_feasible(oracle, k, params, direction)
            if hit is None:
                continue
            inside, outside = hit
            v = inside if k.integer else _nice(oracle, k, params, inside, outside, Fraction(1, 10**4))
            if best is None or abs(v - cur) < abs(best[0] - cur):
                best = (v, outside, k.set(params, v))
        if best is not None:
            v, outside, q = best
            limit = ""
            if not k.integer:
                exact = _exact_boundary(oracle, k, q, outside)
                if exact is not None:
                    root, cond = exact
                    import sympy as sp

                    limit = (f"; the limit is {sp.sstr(root)} = {float_text(float(sp.N(root, 30)))}"
                             f" ({'excluded' if cond.strict else 'allowed'}, {cond.text})")
                    if not cond.strict and root.is_Rational:
                        fr = Fraction(int(root.p), int(root.q))
                        if _writable(fr) and _ok(oracle, k, params, fr):
                            v = fr
                        elif _valid(k, params, fr) is not None and _writable(fr):
                            limit = ""  # its condition allows it, yet a check fails there: it is not the limit
            verb = "raise" if v > cur else "lower"
            out.append(Suggestion(path, cur, v, f"{verb} {path} from {fmt(cur)} to {fmt(v)}{limit}; "
                                  f"then {holds_phrase(params, theory)}, fixing {', '.join(failing)}"))


def float_text(x: float) -> str:
    """A double with every digit it holds (the shortest text that reads back as it), ``2`` for ``2.0``:
    a limit of 1.9999999999999 read "= 2" at eight digits."""
    r = repr(x)
    return r[:-2] if r.endswith(".0") else r


def _writable(x: Fraction) -> bool:
    from encapverify.tomlwrite import decimal_text

    try:
        decimal_text(x)
    except ValueError:
        return False
    return True


def _nice(oracle: Oracle, k: Key, p: Params, inside: Fraction, outside: Fraction,
          rel: Fraction | None = None) -> Fraction:
    """The value with the fewest decimals in the feasible part next to ``inside`` (within
    ``rel`` of the boundary, relative to its size, when given)."""
    from encapverify.tomlwrite import round_inside

    direction = 1 if inside > outside else -1  # from the boundary into the feasible side
    first = 0
    if rel is not None:
        tol = rel * _size(inside)
        first = _places(tol)
    for places in range(first, first + 15):
        v = round_inside(inside, places, "up" if direction > 0 else "down")
        if (v - outside) * direction > 0 and _ok(oracle, k, p, v):
            return v
    return inside
