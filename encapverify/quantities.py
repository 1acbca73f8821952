"""Derived quantities of a parameter set in closed form, and the feasible range of each parameter.

Closed forms come from the cached derivation formulas (:mod:`encapverify._formulas`) with the
file's exact values substituted (sympy), decimals from exact intervals. Paper Eqs. 10, 17, 18,
Lemmas V.3 and V.5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Any

from encapverify import exact
from encapverify._formulas import FORMULAS
from encapverify.checker import _Context, env_for
from encapverify.params import Params, Robot, fmt
from encapverify.verdict import Verdict

MAX_P = 3600


@dataclass(frozen=True)
class Quantity:
    """One derived value: exact closed form, LaTeX, and a decimal."""

    key: str
    name: str
    paper: str
    closed_form: str
    latex: str
    decimal: float | None
    note: str = ""

    def to_json(self) -> dict[str, Any]:
        return {"key": self.key, "name": self.name, "paper": self.paper, "closed_form": self.closed_form,
                "latex": self.latex, "decimal": self.decimal, "note": self.note}


def _sym_env(params: Params, r_s: Fraction, R: Fraction | None = None) -> dict[str, Any]:
    import sympy

    q = params.robot.half_max_gap_deg() / 180
    env = {k: (sympy.Rational(v.numerator, v.denominator) if isinstance(v, Fraction) else v)
           for k, v in env_for(params, r_s, R).items()}
    env["c"] = sympy.cos(sympy.pi * sympy.Rational(q.numerator, q.denominator))
    return env


def _closed(tree: Any, env: dict[str, Any]) -> Any:
    from encapverify.derivations import sympy_from_tree

    return sympy_from_tree(tree, env)


def _q(key: str, name: str, paper: str, expr: Any, note: str = "") -> Quantity:
    import sympy

    try:
        dec: float | None = float(sympy.N(expr, 30))
    except (TypeError, ValueError):
        dec = None
    if dec is not None and not math.isfinite(dec):
        dec = None  # sympy's nan (no feasible p) or an infinity: JSON has no such number
    return Quantity(key, name, paper, sympy.sstr(expr), sympy.latex(expr), dec, note)


def smallest_p(params: Params, timeout: float = 10.0) -> int | None:
    """Smallest number of equally spaced sensors for which every p-dependent bound holds.

    Those are V.2 (1) for every source and V.3 (2)-(4).
    """
    r = params.robot

    def ok(p: int) -> bool:
        angles = tuple(Fraction(360 * k, p) for k in range(p))
        prm = replace(params, robot=replace(r, sensor_angles_deg=angles, symmetric=True))
        env = env_for(prm, r.r_safe)
        checks = [
            (FORMULAS["beta_r_lower"], "<", ("sym", "beta_r")),
            (("sym", "beta_r"), "<", FORMULAS["beta_r_upper"]),
            (("sym", "d_max"), "<", FORMULAS["d_max_bound"]),
        ]
        sources = [(params.environment.r_safe, params.environment.beta), (r.r_safe, r.beta)]
        sources += [(t.r_safe, t.beta) for t in params.targets]
        for r_s, beta in sources:
            e = dict(env_for(prm, r_s), beta_s=beta)
            if exact.decide(FORMULAS["threshold_distance"], "<", ("sym", "beta_s"), e, timeout=timeout).verdict != Verdict.HOLDS:
                return False
        return p >= 3 and all(exact.decide(a, op, b, env, timeout=timeout).verdict == Verdict.HOLDS for a, op, b in checks)

    # every bound improves as p grows (cos(pi/p) increases), so the feasible p form a ray
    if not ok(MAX_P):
        return None
    lo, hi = 3, MAX_P
    if ok(lo):
        return lo
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ok(mid):
            hi = mid
        else:
            lo = mid
    return hi


def quantities(params: Params, timeout: float = 10.0) -> list[Quantity]:
    """Every derived quantity of ``params`` (docs/interface.md section 3, ``bounds``)."""
    import sympy

    from encapverify.assumption3 import law_sympy

    r: Robot = params.robot
    out: list[Quantity] = []
    d = sympy.Symbol("d", positive=True)
    cos_note = f"cos of half the largest sensor gap ({fmt(r.half_max_gap_deg())} deg)" if not r.symmetric else f"p = {r.p}"
    for kind, sym in (("robot", "r"), ("target", "g"), ("boundary", "e")):
        entries = [(t.name, t) for t in params.targets] if kind == "target" else [(kind, None)]
        for name, t in entries:
            r_s, beta, law = params.source(kind, t)
            env = _sym_env(params, r_s)
            x = _closed(FORMULAS["threshold_distance"], env)
            b = law_sympy(law, beta, d)
            if kind == "boundary":
                h, tt = sympy.Symbol("h", positive=True), sympy.Symbol("t", real=True)
                w = sympy.sqrt(sympy.Rational(beta.numerator, beta.denominator) ** 2 - h**2)
                integrand = b.subs(d, sympy.sqrt(h**2 + tt**2))
                if law.law in ("inverse_square", "linear"):
                    reading = sympy.simplify(2 * sympy.integrate(integrand, (tt, 0, w)))
                else:
                    reading = 2 * sympy.Integral(integrand, (tt, 0, w))
                value = reading.subs(h, x)
            else:
                value = b.subs(d, x)
            label = f"I_{sym}^safe" + (f" ({name})" if kind == "target" and len(params.targets) > 1 else "")
            out.append(_q(f"I_safe.{kind}" + (f".{name}" if kind == "target" else ""), label, "Eq. 10",
                          value, f"{cos_note}; " + ("line-source reading of one straight edge at distance h" if kind == "boundary" else f"B_{sym} at d_max + sqrt(r_{sym}^safe^2 + r_r^2 - 2 r_r r_{sym}^safe c)")))
            out.append(_q(f"threshold_distance.{kind}" + (f".{name}" if kind == "target" else ""),
                          f"B_{sym}^-1(I_{sym}^safe)" + (f" ({name})" if kind == "target" and len(params.targets) > 1 else ""),
                          "Eq. 10", x, f"Lemma V.2 (1) needs beta_{sym} above it"))
    env = _sym_env(params, r.r_safe)
    out.append(_q("d_max_bound", "d_max upper bound", "Eq. 17", _closed(FORMULAS["d_max_bound"], env), "d_max must be below it"))
    out.append(_q("beta_r_min", "beta_r lower bound", "Lemma V.3 (2)", _closed(FORMULAS["beta_r_lower"], env), "beta_r must exceed it"))
    out.append(_q("beta_r_max", "beta_r upper bound", "Lemma V.3 (2)", _closed(FORMULAS["beta_r_upper"], env), "beta_r must be below it"))
    ctx = _Context(params, timeout)
    for t in params.targets:
        tenv = _sym_env(params, t.r_safe, t.r_encap)
        X = _closed(FORMULAS["capacity_cos"], tenv)
        n0 = 2 * sympy.pi / sympy.acos(X)
        out.append(_q(f"n0.{t.name}", f"n_0 ({t.name})", "Eq. 18", n0,
                      "undefined: beta_r + r_r > 2 r_g^encap" if float(X) < -1 else "capacity of the annulus"))
        out.append(_q(f"required_max.{t.name}", f"largest n_g ({t.name})", "Lemma V.5 (1)", sympy.Integer(ctx.largest_required(t)),
                      "decided exactly: 1 - (beta_r + r_r)^2/(2 R^2) >= cos(2 pi/n_g)"))
        L = sympy.Rational((r.beta + r.radius).numerator, (r.beta + r.radius).denominator)
        ann = _closed(FORMULAS["annulus_min"], tenv)
        cap = L / (2 * sympy.sin(sympy.pi / t.required)) if t.required > 1 else sympy.Integer(0)
        rmin = sympy.Max(ann, cap) if t.required > 1 else ann
        out.append(_q(f"r_encap_min.{t.name}", f"smallest r_g^encap ({t.name})", "Lemma V.5 (1), (2)", rmin,
                      "max of r_g^safe + 2 d_max and (beta_r + r_r) / (2 sin(pi/n_g))"))
    pmin = smallest_p(params, timeout)
    out.append(_q("p_min", "smallest p (equally spaced)", "Lemmas V.2 (1), V.3 (2)-(4)",
                  sympy.Integer(pmin) if pmin is not None else sympy.nan,
                  "for these radii, beta_r and d_max" if pmin is not None else f"no p up to {MAX_P} satisfies V.3 with these values"))
    return out
