"""Hypothesis strategies for falsification cases inside the region ``check`` accepts. Lemmas V.2-V.5.

A case is a complete parameter file: parameters (around the file's values, or anywhere in
the feasible region with ``explore``), a fixed initial state (``swarm.initial``: random safe
placements and adversarial ones), a seed, a step budget and a schedule. Every case is run
through :func:`encapverify.checker.check_params`; a case is kept only if every premise that
holds for the file holds for the case too (for a file whose premises all hold: exactly the
region ``check`` accepts). Every number is an exact decimal, so the case written to disk is
the case simulated.

Draws are ordered so that Hypothesis's shrinking (towards smaller choices) means fewer
steps (drawn first, so that the shrinker shortens runs early), fewer targets, fewer robots,
parameters back at the file's values and placements at their simplest.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Any

from hypothesis import assume
from hypothesis import strategies as st

from encapverify import geometry, theory
from encapverify.checker import check_params
from encapverify.params import Environment, Params, Robot, Swarm, Target, fmt
from encapverify.premises import OPEN_PREFIX
from encapverify.sim.setup import MAX_CERTIFIED_SENSORS
from encapverify.verdict import Verdict

PLACEMENTS = ("random", "annulus", "cluster", "wall", "corner", "blind_spot", "near_robot")
"""Initial-condition kinds, simplest first (shrinking moves towards the first)."""

FORMATIONS = ("free", "block", "hex", "ring", "edge")
"""How a start is built: ``free``, robot by robot from :data:`PLACEMENTS`; otherwise the whole
swarm in one crowded formation of spacing just above ``r_r^safe`` (:func:`_formation`): ``block``
a square lattice (the jams of a crowded start, ``cert.contact``), ``hex`` a triangular one (six
neighbours at that spacing), ``ring`` a circle on which every robot has only a narrow outward
cone; or ``edge`` (:func:`_edge_formation`), a square lattice against one wall, at or just above
``r_e^safe`` from it and ``r_r^safe`` apart, contact included (the chains of docs/theory.md R1).
Shrinking moves towards ``free``."""

PERIODS = (1, 2, 3, 4)
OFFSETS = (0, 1, 2, 3, 4, 5)
STEP = Fraction(1, 50)          # around the file: each value times 1 + k/50, |k| <= 10
PLACES = 4                      # decimals of positions and explored parameters
ATTEMPTS = 8                    # drawn tries per robot before the uniform fill (_fill) takes over
FILL_TRIES = 400                # uniform tries per robot of the fill before the case is rejected
LARGE_SWARM = 64
"""Swarms this large get the placement aids: a ring only where it fits (:func:`_ring_fits`), lattice
rows that fit (:func:`_lattice_cols`), formations moved into the arena (:func:`_into_box`) and the
uniform fill (:func:`_fill`). Smaller swarms are drawn as they always were."""


@dataclass(frozen=True)
class SearchSpace:
    """What the strategies vary. ``allowed``: premise ids a case may violate (those the file does).

    ``perturb = False`` (and no ``explore``) keeps the file's parameters, targets and robot
    count: only initial states, seeds, step budgets and schedules vary.
    """

    explore: bool = False
    schedules: bool = False
    steps: int = 3000
    shrink_steps: bool = True
    min_steps: int = 1
    """The fewest steps a drawn run gets (a deadlock hunt asks for a stall of ``DEADLOCK_HOLD``
    steps, so its runs get at least that many: a shorter run could never show one)."""
    allowed: frozenset[str] = frozenset()
    perturb: bool = True
    corrected: bool = False
    """The corrected theory's premises bound the region too (a campaign of the corrected preset):
    a counterexample then counts against the corrected theory, not only against the paper's."""
    conclusions: tuple[str, ...] = ()
    """With ``corrected``: the conclusions whose premises bound the region (the lemma's,
    :func:`encapverify.theory.attacks`); empty for every corrected premise."""
    named: tuple[str, ...] = ()
    """With ``corrected``: the conclusion names of ``falsify --conclusions`` (names of
    :func:`encapverify.theory.resolve`), which narrow each lemma's attacked conclusions to those
    they select; empty: every conclusion each lemma attacks."""


def formation(case: Case) -> str:
    """The formation ``case`` started in (:data:`FORMATIONS`): ``free`` when robot by robot."""
    kind = case.placements[0] if case.placements else "free"
    return kind if kind in FORMATIONS else "free"


@dataclass(frozen=True)
class Case:
    """One falsification case: a complete parameter set and how it was built."""

    params: Params
    placements: tuple[str, ...]
    changed: tuple[tuple[str, str], ...]
    failing_premises: tuple[str, ...]

    def describe(self) -> str:
        kinds: dict[str, int] = {}
        for k in self.placements:
            kinds[k] = kinds.get(k, 0) + 1
        place = ", ".join(f"{v} {k}" for k, v in kinds.items())
        ch = ", ".join(f"{k} = {v}" for k, v in self.changed) or "the file's values"
        return f"{self.params.swarm.count} robots ({place}); {ch}"


def violated_premises(params: Params, timeout: float = 10.0, corrected: bool = False,
                      conclusions: Sequence[str] = ()) -> frozenset[str]:
    """Ids of every check that does not hold (violated or unknown) for ``params``: the paper's
    premises, and with ``corrected`` the corrected theory's too: the audit's corrected liveness
    premises and the corrected controller's (docs/theory.md; its open links, ``corrected.open.*``,
    are ``unknown`` for every file and are not premises). ``conclusions`` (conclusion ids of
    :mod:`encapverify.theory`) keeps, of those, only the premises the named conclusions declare."""
    res = check_params(params, timeout=timeout)
    out = {c.id for c in res.checks if c.verdict != Verdict.HOLDS}
    if corrected:
        chosen = theory.resolve(conclusions) if conclusions else theory.CONCLUSIONS
        out |= {c.id for c in (*res.audit, *res.corrected)
                if c.verdict != Verdict.HOLDS and not c.id.startswith(OPEN_PREFIX + ".") and theory.covers(chosen, c.id)}
    return frozenset(out)


def _q(x: float, places: int = PLACES) -> Fraction:
    """A float as an exact decimal with ``places`` digits."""
    return Fraction(round(x * 10**places), 10**places)


def _unit(draw: st.DrawFn, lo: int = 0, hi: int = 1000) -> float:
    """A number in ``[lo/1000, hi/1000]`` (shrinks towards ``lo``)."""
    return draw(st.integers(lo, hi)) / 1000


# --------------------------------------------------------------------------------------
# parameters


def _scale(x: Fraction, k: int) -> Fraction:
    return x * (1 + k * STEP)


def _around(draw: st.DrawFn, base: Params, targets: list[Target]) -> tuple[Robot, Environment, list[Target], list[tuple[str, str]]]:
    """Every parameter within 20 % of the file's value (shrinks back to the file's value)."""
    changed: list[tuple[str, str]] = []

    def k(key: str, x: Fraction) -> Fraction:
        j = draw(st.integers(-10, 10))
        if j:
            y = _scale(x, j)
            changed.append((key, fmt(y)))
            return y
        return x

    r = base.robot
    angles = r.sensor_angles_deg
    if r.symmetric:
        dp = draw(st.integers(-2, 2))
        # never past the certificates' limit unless the file is already (its certificates off)
        p = min(max(3 if r.p >= 3 else 1, r.p + dp), max(r.p, MAX_CERTIFIED_SENSORS))
        if p != r.p:
            angles = tuple(Fraction(360 * i, p) for i in range(p))
            changed.append(("robot.sensors", str(p)))
    robot = replace(r, sensor_angles_deg=angles, d_max=k("robot.d_max", r.d_max), r_safe=k("robot.r_safe", r.r_safe),
                    beta=k("robot.beta", r.beta))
    e = base.environment
    env = replace(e, r_safe=k("environment.r_safe", e.r_safe), beta=k("environment.beta", e.beta))
    out = [replace(t, beta=k(f"{t.name}.beta", t.beta), r_safe=k(f"{t.name}.r_safe", t.r_safe),
                   r_encap=k(f"{t.name}.r_encap", t.r_encap)) for t in targets]
    return robot, env, out, changed


def _explore(draw: st.DrawFn, base: Params, targets: list[Target],
             corrected: bool = False) -> tuple[Robot, Environment, list[Target], list[tuple[str, str]]]:
    """Parameters drawn across the feasible region of Lemmas V.2, V.3 and V.5 (Eqs. 10, 15-18);
    with ``corrected``, inside the corrected theory's bounds too (docs/theory.md T2 and T6: at
    least 7 equally spaced sensors, ``d_max <= r_r cos(2 alpha) / 2``, ``beta_r`` and ``beta_g``
    above their free-step bounds). The draws are floats; the exact filter in :func:`cases`
    decides."""
    r = base.robot
    rr = float(r.radius)
    angles = r.sensor_angles_deg
    if r.symmetric:
        p = draw(st.integers(7 if corrected else 3, 16))
        angles = tuple(Fraction(360 * i, p) for i in range(p))
        half = math.pi / p
    else:
        half = math.radians(float(r.half_max_gap_deg()))
    c = math.cos(half)
    rs = 2 * rr + _unit(draw, 0, 1000) * 2 * rr
    root = math.sqrt(rs * rs + rr * rr - 2 * rr * rs * c)
    d_bound = (rs + rr * c - root) / 2                                   # Eq. 17
    if corrected:
        d_bound = min(d_bound, rr * math.cos(2 * half) / 2)               # corrected.deadlock.step
    d_max = max(d_bound * _unit(draw, 20, 980), 10.0 ** -PLACES)
    if corrected:                                                       # corrected.deadlock.step_floor
        d_max = max(d_max, 1e-3 * rs + 10.0 ** -PLACES)
        assume(d_max <= d_bound)
    lo, hi = 2 * d_max + root, rs + rr * c                              # V.3 (2)
    if corrected:                                                       # corrected.certificate.free_step
        reach = 2 * d_max + math.sqrt(rs * rs + 4 * d_max * d_max)
        lo = max(lo, rr, math.sqrt(max(0.0, reach * reach + rr * rr - 2 * rr * reach * c)))
        assume(lo < hi)
    beta_r = lo + (hi - lo) * _unit(draw, 20, 980)
    e = base.environment
    res = rr + _unit(draw, 0, 1000) * rr
    root_e = math.sqrt(res * res + rr * rr - 2 * rr * res * c)
    beta_e = d_max + root_e + _unit(draw, 20, 1000) * 2 * rr            # V.2 (1)
    robot = replace(r, sensor_angles_deg=angles, d_max=_q(d_max), r_safe=_q(rs), beta=_q(beta_r))
    env = replace(e, r_safe=_q(res), beta=_q(beta_e))
    out = []
    caps = [(beta_r + rr) / (2 * math.sin(math.pi / t.required)) if t.required >= 2 else 0.0 for t in targets]  # n_g <= n_0, Eq. 18
    # the corrected bound on beta_g needs every r_g^safe first (the paper's draws keep their order),
    # and the corrected capacity (audit.liveness.capacity) puts n_g robots on the inner circle
    drawn = [max(float(t.radius) + rr + _unit(draw, 0, 1000) * rr, cap * (1 + 0.001)) for t, cap in zip(targets, caps, strict=True)] \
        if corrected else []
    widest = max(drawn, default=0.0) + d_max                           # corrected.target.free_step's T
    for i, t in enumerate(targets):
        rgs = drawn[i] if corrected else float(t.radius) + rr + _unit(draw, 0, 1000) * rr
        root_g = math.sqrt(rgs * rgs + rr * rr - 2 * rr * rgs * c)
        floor_g = d_max + root_g                                        # V.2 (1)
        if corrected:
            floor_g = max(floor_g, math.sqrt(widest * widest + rr * rr - 2 * rr * widest * c))
        beta_g = floor_g + (float(t.beta) - floor_g) * _unit(draw, 20, 1000) if float(t.beta) > floor_g else floor_g + 0.5
        low = max(rgs + 2 * d_max, caps[i])
        if corrected:                                                   # audit.liveness.annulus
            low = max(low, rr + 2 * d_max + root_g)
        r_enc = low * (1 + 0.001) + _unit(draw, 0, 1000) * rr
        out.append(replace(t, r_safe=_q(rgs), beta=_q(beta_g), r_encap=_q(r_enc)))
    changed = [("robot.sensors", str(len(angles))), ("robot.d_max", fmt(robot.d_max)), ("robot.r_safe", fmt(robot.r_safe)),
               ("robot.beta", fmt(robot.beta)), ("environment.r_safe", fmt(env.r_safe)), ("environment.beta", fmt(env.beta))]
    for t in out:
        changed += [(f"{t.name}.r_safe", fmt(t.r_safe)), (f"{t.name}.beta", fmt(t.beta)), (f"{t.name}.r_encap", fmt(t.r_encap))]
    return robot, env, out, changed


# --------------------------------------------------------------------------------------
# initial conditions


class _World:
    """Float geometry of a candidate parameter set for placing robots."""

    def __init__(self, params: Params):
        self.params = params
        env = params.environment
        self.env = env
        self.rr = float(params.robot.radius)
        self.rs = float(params.robot.r_safe)
        self.beta = float(params.robot.beta)
        self.re = float(env.r_safe)
        self.beta_e = float(env.beta)
        self.targets = [(float(t.center[0]), float(t.center[1]), float(t.r_safe), float(t.r_encap)) for t in params.targets]
        self.angles = [math.radians(float(a)) for a in params.robot.sensor_angles_deg]
        self.gaps = [math.radians(float(g)) for g in params.robot.gaps_deg()]
        if env.shape == "disk":
            assert env.radius is not None
            R = float(env.radius)
            self.vertices: list[tuple[float, float]] = []
            self.bbox = (-R, -R, R, R)
        else:
            self.vertices = [(float(x), float(y)) for x, y in env.polygon()]
            xs = [v[0] for v in self.vertices]
            ys = [v[1] for v in self.vertices]
            self.bbox = (min(xs), min(ys), max(xs), max(ys))

    def boundary(self, x: float, y: float) -> float:
        if self.env.shape == "disk":
            assert self.env.radius is not None
            return float(self.env.radius) - math.hypot(x, y)
        out = math.inf
        vs = self.vertices
        for i, a in enumerate(vs):
            b = vs[(i + 1) % len(vs)]
            ex, ey = b[0] - a[0], b[1] - a[1]
            out = min(out, (ex * (y - a[1]) - ey * (x - a[0])) / math.hypot(ex, ey))
        return out

    def safe(self, x: float, y: float, placed: Sequence[tuple[float, float, float]]) -> bool:
        slack = 10.0 ** -PLACES
        if self.boundary(x, y) < self.re + slack:
            return False
        for cx, cy, rgs, _ in self.targets:
            if math.hypot(x - cx, y - cy) < rgs + slack:
                return False
        return all(math.hypot(x - px, y - py) >= self.rs + slack for px, py, _ in placed)


def _heading(draw: st.DrawFn, towards: float) -> float:
    """A heading in degrees: ``towards`` turned by a drawn offset (shrinks to no offset)."""
    return towards + draw(st.integers(-1800, 1800)) / 10


def _place_one(draw: st.DrawFn, w: _World, kind: str, placed: list[tuple[float, float, float]], annulus: list[tuple[int, float]]) -> tuple[float, float, float, int | None]:
    """``(x, y, heading_deg, target)`` of one robot of the given kind (``target``: its annulus)."""
    x0, y0, x1, y1 = w.bbox
    if kind in ("blind_spot", "near_robot") and not placed:
        kind = "random"
    if kind in ("annulus", "cluster") and not w.targets:
        kind = "random"
    if kind == "corner" and not w.vertices:
        kind = "wall"
    if kind == "random":
        x = x0 + (x1 - x0) * _unit(draw, 0, 10000) / 10
        y = y0 + (y1 - y0) * _unit(draw, 0, 10000) / 10
        return x, y, draw(st.integers(0, 3599)) / 10, None
    if kind in ("annulus", "cluster"):
        g = draw(st.integers(0, len(w.targets) - 1))
        cx, cy, rgs, renc = w.targets[g]
        rho = rgs + (renc - rgs + w.beta) * _unit(draw, 1, 1000)
        previous = [a for gg, a in annulus if gg == g]
        if kind == "cluster" and previous:
            chord = w.rs * (1 + _unit(draw, 1, 200))
            step = 2 * math.asin(min(1.0, chord / (2 * rho)))
            a = previous[-1] + step * (1 if draw(st.booleans()) else -1)
        else:
            a = math.radians(draw(st.integers(0, 3599)) / 10)
        x, y = cx + rho * math.cos(a), cy + rho * math.sin(a)
        return x, y, _heading(draw, math.degrees(a) + 180), g
    if kind == "wall":
        h = w.re + w.beta_e * _unit(draw, 1, 1000)
        if not w.vertices:
            assert w.env.radius is not None
            a = math.radians(draw(st.integers(0, 3599)) / 10)
            rho = float(w.env.radius) - h
            return rho * math.cos(a), rho * math.sin(a), _heading(draw, math.degrees(a)), None
        i = draw(st.integers(0, len(w.vertices) - 1))
        ax, ay = w.vertices[i]
        bx, by = w.vertices[(i + 1) % len(w.vertices)]
        ln = math.hypot(bx - ax, by - ay)
        ux, uy = (bx - ax) / ln, (by - ay) / ln
        s = ln * _unit(draw, 0, 1000)
        x, y = ax + ux * s - uy * h, ay + uy * s + ux * h                 # inward normal of a ccw edge
        return x, y, _heading(draw, math.degrees(math.atan2(-ux, uy))), None
    if kind == "corner":
        i = draw(st.integers(0, len(w.vertices) - 1))
        vx, vy = w.vertices[i]
        px, py = w.vertices[i - 1]
        nx, ny = w.vertices[(i + 1) % len(w.vertices)]
        a1 = math.atan2(py - vy, px - vx)
        a2 = math.atan2(ny - vy, nx - vx)
        bis = math.atan2(math.sin(a1) + math.sin(a2), math.cos(a1) + math.cos(a2))
        half = abs(math.remainder(a1 - a2, 2 * math.pi)) / 2
        h = w.re + w.beta_e * _unit(draw, 1, 1000)
        dist = h / max(math.sin(half), 1e-9)
        return vx + dist * math.cos(bis), vy + dist * math.sin(bis), _heading(draw, math.degrees(bis) + 180), None
    j = draw(st.integers(0, len(placed) - 1))
    px, py, ph = placed[j]
    if kind == "blind_spot":
        k = draw(st.integers(0, len(w.angles) - 1))
        a = math.radians(ph) + w.angles[k] + w.gaps[k] / 2                 # middle of the gap after sensor k
        dist = w.rs + (w.beta + w.rr) * _unit(draw, 1, 1000)
    else:
        a = math.radians(draw(st.integers(0, 3599)) / 10)
        dist = w.rs * (1 + _unit(draw, 1, 1000))
    x, y = px + dist * math.cos(a), py + dist * math.sin(a)
    return x, y, _heading(draw, math.degrees(a) + 180), None


def _formation(draw: st.DrawFn, w: _World, n: int, kind: str) -> tuple[tuple[tuple[Fraction, Fraction, Fraction], ...], tuple[str, ...]]:
    """The whole swarm in one crowded formation, neighbours ``r_r^safe`` plus 3 to 1000
    ten-thousandths of a unit apart, at a drawn place and orientation, each robot with a drawn
    heading (rejected when a robot would stand too close to a wall or a target):

    - ``block``: a square lattice, ``cols`` robots per row;
    - ``hex``: a triangular lattice (the densest packing: an inner robot has six neighbours at
      that spacing), ``cols`` robots per row, odd rows shifted by half a spacing;
    - ``ring``: every robot on one circle, adjacent robots that spacing apart (chord), so every
      robot is on the swarm's convex hull with an outward cone of only ``360 / n`` degrees.
    """
    x0, y0, x1, y1 = w.bbox
    if kind == "ring":
        cols = n
    else:   # a large swarm: only row lengths whose lattice can fit the safe box unrotated
        lo, hi = _lattice_cols(w, n, kind) if n >= LARGE_SWARM else (2, max(2, n))
        if lo > hi:
            assume(False)   # no row length fits: reject the case
        cols = draw(st.integers(lo, hi))
    spacing = w.rs + draw(st.integers(3, 1000)) * 10.0 ** -PLACES
    # a ring's centre is drawn where the whole ring fits in the bounding box, and its orientation
    # over its own symmetry, 360 / n degrees (a lattice's over 90)
    radius = spacing / (2 * math.sin(math.pi / n)) if kind == "ring" else 0.0
    if 2 * radius >= min(x1 - x0, y1 - y0):
        assume(False)   # the ring cannot fit: reject the case
    ox = x0 + radius + (x1 - x0 - 2 * radius) * _unit(draw, 0, 1000)
    oy = y0 + radius + (y1 - y0 - 2 * radius) * _unit(draw, 0, 1000)
    turn = 360 / n if kind == "ring" else 90.0
    a = math.radians(draw(st.integers(0, 899)) / 10 * turn / 90)
    ux, uy = math.cos(a), math.sin(a)
    points: list[tuple[float, float]] = []
    for k in range(n):
        if kind == "ring":
            b = a + 2 * math.pi * k / n
            points.append((ox + radius * math.cos(b), oy + radius * math.sin(b)))
        else:
            col, row_ = k % cols, k // cols
            i, j = float(col), float(row_)
            if kind == "hex":
                i, j = col + 0.5 * (row_ % 2), row_ * math.sqrt(3) / 2
            points.append((ox + spacing * (i * ux - j * uy), oy + spacing * (i * uy + j * ux)))
    if n >= LARGE_SWARM:
        points = _into_box(w, points)
    placed: list[tuple[float, float, float]] = []
    rows: list[tuple[Fraction, Fraction, Fraction]] = []
    for x, y in points:
        row = (_q(x), _q(y), _q(draw(st.integers(0, 3599)) / 10, 1))
        qx, qy = float(row[0]), float(row[1])
        if not w.safe(qx, qy, placed):
            assume(False)   # the formation does not fit here: reject the case
        placed.append((qx, qy, float(row[2])))
        rows.append(row)
    return tuple(rows), (kind,) * n


def _lattice_cols(w: _World, n: int, kind: str) -> tuple[int, int]:
    """The row lengths ``2 .. n`` of an unrotated ``block`` or ``hex`` lattice of ``n`` robots at
    the widest spacing drawn that fit the box of centres ``r_e^safe`` inside the bounding box."""
    x0, y0, x1, y1 = w.bbox
    s = w.rs + 1000 * 10.0 ** -PLACES
    across = s * (math.sqrt(3) / 2 if kind == "hex" else 1.0)
    width, height = x1 - x0 - 2 * w.re, y1 - y0 - 2 * w.re
    most = min(n, int(width / s - (0.5 if kind == "hex" else 0.0)) + 1)
    lines = int(height / across) + 1 if height >= 0 else 0
    least = max(2, -(-n // lines)) if lines > 0 else n + 1
    return least, most


def _into_box(w: _World, points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """``points`` moved as a whole, by the least shift, into the box of centres ``r_e^safe`` (and two
    position quanta) inside the bounding box where they stick out of it and would fit; unchanged
    otherwise (a formation drawn where it sticks out then fits, rather than being rejected)."""
    x0, y0, x1, y1 = w.bbox
    pad = w.re + 2 * 10.0 ** -PLACES      # past _World.safe's slack, and past rounding to PLACES decimals
    lo_x, hi_x, lo_y, hi_y = x0 + pad, x1 - pad, y0 + pad, y1 - pad
    xs, ys = [p[0] for p in points], [p[1] for p in points]

    def shift(lo: float, hi: float, a: float, b: float) -> float:
        if b - a > hi - lo:
            return 0.0
        return lo - a if a < lo else hi - b if b > hi else 0.0

    dx, dy = shift(lo_x, hi_x, min(xs), max(xs)), shift(lo_y, hi_y, min(ys), max(ys))
    return points if dx == dy == 0 else [(x + dx, y + dy) for x, y in points]


def exactly_safe(params: Params, x: Fraction, y: Fraction, placed: Sequence[tuple[Fraction, Fraction]]) -> bool:
    """Whether a robot at ``(x, y)`` keeps ``r_e^safe`` from the boundary, ``r_g^safe`` from every
    target centre and ``r_r^safe`` from every robot of ``placed``, decided in exact arithmetic
    (ties allowed, as Lemma V.2 (2) allows them)."""
    return geometry.keeps_clear(params.environment, placed, (x, y), params.environment.r_safe, params.robot.r_safe,
                                ((t.center, t.r_safe) for t in params.targets))


def _edge_formation(draw: st.DrawFn, w: _World, n: int) -> tuple[tuple[tuple[Fraction, Fraction, Fraction], ...], tuple[str, ...]]:
    """The whole swarm as a square lattice against one wall: ``cols`` robots in a line along the
    wall's inward normal (``cols = n``: one chain into the arena), lines side by side along the
    wall. The first robot of each line is ``r_e^safe`` plus 0 to 1000 ten-thousandths from the
    wall and neighbours are ``r_r^safe`` plus as much apart, each gap drawn 0 in half of the draws
    (positions are then exact only where rounding to 4 decimals keeps them, as along the axes),
    and all ``n`` robots form one line in half of them, so a chain
    that spans two parallel walls exactly (docs/theory.md R1) is drawn where the design makes one
    fit. Positions are exact decimals and the start is checked exactly (:func:`exactly_safe`),
    ties allowed; on a disk the wall is the circle at a drawn angle, and each line starts as far
    from it as the first."""
    if w.env.shape == "disk":
        R = float(w.env.radius or 0)
        a = math.radians(draw(st.integers(0, 3599)) / 10)
        foot = (R * math.cos(a), R * math.sin(a))
        u = (-math.cos(a), -math.sin(a))
    else:
        vs = w.vertices
        i = draw(st.integers(0, len(vs) - 1))
        (ax, ay), (bx, by) = vs[i], vs[(i + 1) % len(vs)]
        length = math.hypot(bx - ax, by - ay)
        t0 = ((bx - ax) / length, (by - ay) / length)
        along = length * _unit(draw, 0, 1000)
        foot = (ax + along * t0[0], ay + along * t0[1])
        u = (-t0[1], t0[0])   # inward: the polygon is counter-clockwise
    t = (-u[1], u[0])
    # half of the draws each: one line of all n robots, contact with the wall, contact between robots
    cols = draw(st.one_of(st.just(n), st.integers(1, n)))
    first = w.re + draw(st.one_of(st.just(0), st.integers(1, 1000))) * 10.0 ** -PLACES
    spacing = w.rs + draw(st.one_of(st.just(0), st.integers(1, 1000))) * 10.0 ** -PLACES
    exact: list[tuple[Fraction, Fraction]] = []
    rows: list[tuple[Fraction, Fraction, Fraction]] = []
    for k in range(n):
        j, line = k % cols, k // cols
        side = line * spacing
        for quantum in (0, 1):
            off = first + j * spacing
            if w.env.shape == "disk":
                # each line's first robot as far from the circle as the first line's; when rounding
                # puts it outside (a point on a circle is rarely a decimal), one quantum further in
                reach = float(w.env.radius or 0) - first - quantum * 10.0 ** -PLACES
                if reach < side:
                    assume(False)   # this line lies outside the disk: reject the case
                off = float(w.env.radius or 0) - math.sqrt(reach * reach - side * side) + j * spacing
            x, y = _q(foot[0] + off * u[0] + side * t[0]), _q(foot[1] + off * u[1] + side * t[1])
            ok = exactly_safe(w.params, x, y, exact)
            if ok or w.env.shape != "disk":
                break
        if not ok:
            assume(False)   # the lattice does not fit here: reject the case
        exact.append((x, y))
        # headings shrink to 1 degree, off the lattice of the fall-back's headings (multiples of
        # 2 pi / 64 from a sensor) for walls at multiples of 45 degrees: a chain whose robots all
        # point along or across an axis-parallel wall would try a step exactly along it
        rows.append((x, y, _q((draw(st.integers(0, 3599)) + 10) % 3600 / 10, 1)))
    return tuple(rows), ("edge",) * n


def _ring_fits(w: _World, n: int) -> bool:
    """Whether a ring of ``n`` robots at the least spacing drawn fits the bounding box (a ring
    formation is offered only then)."""
    x0, y0, x1, y1 = w.bbox
    return n < 2 or 2 * (w.rs + 3 * 10.0 ** -PLACES) / (2 * math.sin(math.pi / n)) < min(x1 - x0, y1 - y0)


def _placements(draw: st.DrawFn, params: Params) -> tuple[tuple[tuple[Fraction, Fraction, Fraction], ...], tuple[str, ...]]:
    w = _World(params)
    n = params.swarm.count
    options = tuple(f for f in FORMATIONS if f != "ring" or n < LARGE_SWARM or _ring_fits(w, n))
    formation = draw(st.sampled_from(options)) if n >= 2 else "free"
    if formation == "edge":
        return _edge_formation(draw, w, n)
    if formation != "free":
        return _formation(draw, w, n, formation)
    placed: list[tuple[float, float, float]] = []
    rows: list[tuple[Fraction, Fraction, Fraction]] = []
    annulus: list[tuple[int, float]] = []
    kinds: list[str] = []
    filler: random.Random | None = None
    for _ in range(n):
        for _attempt in range(ATTEMPTS):
            kind = draw(st.sampled_from(PLACEMENTS))
            x, y, h, g = _place_one(draw, w, kind, placed, annulus)
            row = (_q(x), _q(y), _q(h % 360, 1) % 360)
            qx, qy = float(row[0]), float(row[1])
            if w.safe(qx, qy, placed):
                placed.append((qx, qy, float(row[2])))
                rows.append(row)
                kinds.append(kind)
                if g is not None:
                    cx, cy = w.targets[g][0], w.targets[g][1]
                    annulus.append((g, math.atan2(qy - cy, qx - cx)))
                break
        else:
            # no drawn spot was safe (the drawn values cluster where a large swarm is already
            # crowded): in a large swarm, uniform tries from one drawn seed, drawn at the first
            # such robot only; a smaller swarm's case is rejected, as it always was
            if n < LARGE_SWARM:
                assume(False)   # no safe spot for this robot: reject the case
            if filler is None:
                filler = random.Random(draw(st.integers(0, 2**32 - 1)))
            spot = _fill(w, filler, placed)
            assume(spot is not None)   # no safe spot for this robot: reject the case
            assert spot is not None
            placed.append((float(spot[0]), float(spot[1]), float(spot[2])))
            rows.append(spot)
            kinds.append("random")
    return tuple(rows), tuple(kinds)


def _fill(w: _World, rng: random.Random, placed: list[tuple[float, float, float]]) -> tuple[Fraction, Fraction, Fraction] | None:
    """A safe spot drawn uniformly in the bounding box (up to :data:`FILL_TRIES` tries), with a
    uniform heading, or None."""
    x0, y0, x1, y1 = w.bbox
    for _ in range(FILL_TRIES):
        row = (_q(x0 + (x1 - x0) * rng.random()), _q(y0 + (y1 - y0) * rng.random()), _q(rng.randrange(3600) / 10, 1))
        if w.safe(float(row[0]), float(row[1]), placed):
            return row
    return None


# --------------------------------------------------------------------------------------
# the case


def _schedule(draw: st.DrawFn, values: Sequence[int]) -> tuple[int, ...]:
    chosen = draw(st.lists(st.sampled_from(values), min_size=1, max_size=len(values), unique=True))
    return tuple(sorted(chosen))


@st.composite
def cases(draw: st.DrawFn, base: Params, space: SearchSpace, episodes: int) -> Case:
    """A falsification case around ``base`` (or across the feasible region), checked exactly."""
    # the step budget first: the shrinker then cuts it early, and every later run is short
    sim = base.simulation
    if space.shrink_steps:
        # about half of the draws run the whole budget (with min_steps = DEADLOCK_HOLD, three in five
        # of a 3000-step one); a violation at step t fails for every budget >= t, so the shrinker's
        # search on this integer finds the budget t itself
        steps = min(space.steps, draw(st.integers(min(space.min_steps, space.steps), 2 * space.steps)))
    else:
        steps = space.steps
    seed = draw(st.integers(0, 2**32 - 1))
    period, offset = sim.update_period, sim.start_offset
    if space.schedules:
        period = _schedule(draw, PERIODS)
        offset = _schedule(draw, OFFSETS)
    m = len(base.targets)
    fixed = not space.explore and not space.perturb
    if fixed:
        chosen = list(range(m))
        targets = list(base.targets)
    else:
        chosen = sorted(draw(st.sets(st.integers(0, m - 1), min_size=1, max_size=m))) if m > 1 else [0]
        targets = [replace(base.targets[i], required=draw(st.integers(1, base.targets[i].required))) for i in chosen]
    changed: list[tuple[str, str]] = []
    if space.explore:
        robot, env, targets, changed = _explore(draw, base, targets, space.corrected)
    elif space.perturb:
        robot, env, targets, changed = _around(draw, base, targets)
    else:
        robot, env = base.robot, base.environment
    need = sum(t.required for t in targets)
    extra = max(0, base.swarm.count - need) if fixed else draw(st.integers(0, max(0, base.swarm.count - need)))
    n = need + extra
    prm = replace(base, robot=robot, environment=env, targets=tuple(targets), swarm=Swarm(n, None),
                  counterexample=None, source_text="")
    initial, kinds = _placements(draw, prm)
    prm = replace(prm, swarm=Swarm(n, initial),
                  simulation=replace(sim, steps=steps, seed=seed, episodes=episodes, update_period=period, start_offset=offset))
    bad = violated_premises(prm, corrected=space.corrected, conclusions=space.conclusions)
    if not bad <= space.allowed:
        assume(False)   # outside the accepted region: reject the case
    if len(chosen) < m:
        changed.insert(0, ("targets", ",".join(t.name for t in targets)))
    return Case(prm, kinds, tuple(changed), tuple(sorted(bad)))


def describe_space(space: SearchSpace, lemmas: Sequence[str] = ()) -> dict[str, Any]:
    """The search space as plain data, for reports; ``conclusions``: per lemma of ``lemmas``, the
    corrected conclusions whose premises bound its cases (none for the paper's theory)."""
    return {"region": "feasible region" if space.explore else ("around the file's values" if space.perturb else "the file's values"),
            "theory": "corrected" if space.corrected else "paper",
            "conclusions": {lemma: list(theory.attacks(lemma, space.named)) for lemma in lemmas} if space.corrected else {},
            "schedules": "explored" if space.schedules else "the file's", "steps": space.steps,
            "allowed_failing_premises": sorted(space.allowed)}
