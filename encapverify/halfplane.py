"""The half-plane lemma of docs/theory.md T7, decided per file by exact branch and bound.

**HP at margin e.** A robot (centre ``c``, sensors ``A_k = c + r_r u(gamma + 2 pi k / p)``) that
hears no boundary and no target, and whose heard robots all lie in

``Q_e = { q : (q - c) . h <= -|q - c| sin(e), |q - c| >= r_r^safe }``

for a heading ``h``, has the step ``d = d_max / 8`` along ``h`` certified by the reciprocal robot
certificate, whatever the orientation ``gamma`` of its sensors. T7 applies it at the hull robot
with the widest exterior angle, where ``e = pi / m - pi / 64`` for a hull of at most ``m <= 63``
vertices (``m = min(n, H)``, :func:`encapverify.geometry.hull_vertices_at_most`).

**The condition decided here** (premise ``corrected.deadlock.halfplane``), which implies HP
(docs/theory.md T7, obligations ``hp.*``). In the robot's frame (``c = 0``, ``h`` along ``x``), a
step is refused by the certificate exactly when a point of ``F`` lies in

``D = { x : |x| >= r_r^safe, |x - 2 d h| < rho_d }``, ``rho_d = sqrt((r_r^safe)^2 + 4 d^2) (1 + 1e-9)``

(the simulator's threshold, margin included). For a sensor at bearing ``phi`` from ``h`` let

- ``dmin(phi)``: the distance from ``A`` to ``Q_e``, ``sqrt(r_s^2 + r_r^2 - 2 r_s r_r cos(Delta))``
  with ``Delta`` the angle from ``phi`` to the arc of bearings of ``Q_e`` (``hp.nearest``);
- ``w(phi)``: the angular width of the hull of the bearings of ``Q_e`` within ``lambda`` of
  ``phi``, ``cos(lambda) = (r_s^2 + r_r^2 - beta_r^2) / (2 r_s r_r)``: every robot the sensor can
  hear lies in the annular sector of radii ``r_s .. r_r + beta_r`` over those bearings
  (``hp.window``), whose diameter is ``S(w)``;
- ``m(phi) = beta_r`` when ``dmin >= beta_r`` (the sensor is silent), ``dmin`` when ``S(w) <
  r_r^safe`` (it hears at most one robot, so ``delta = B^-1(B(D)) = D >= dmin``), and 0 otherwise.

Then ``delta_k >= m(phi_k)`` for every sensor, so ``F`` lies in ``{ x : |x - A_k| >= m(phi_k) }``,
and the condition is that **every point of ``D`` lies strictly within ``m(phi_k)`` of some
``A_k``, for every orientation**: ``D`` then holds no point of ``F``, so the step is certified
(the certificate's own definition). It is a sufficient condition: a design may satisfy HP and fail it.
The covering is proved with a relative slack of ``COVER_SLACK`` on squared distances, more than
the simulator's tolerance on the "outside every other disk" test of ``F``'s candidate points.

The decision is rigorous: angles are rational multiples of ``pi`` and every bound is an
:class:`encapverify.exact.Interval` (``cos(q pi)`` by :func:`encapverify.exact.cos_pi`). A box of
(orientation, bearing) is proved when one sensor covers all of it; an uncovered point found at
exact rational coordinates refutes the condition; a box budget left over gives ``unknown``.
Pure: no printing, no files.
"""

from __future__ import annotations

import functools
import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, replace
from fractions import Fraction

from encapverify.exact import Interval, cos_pi
from encapverify.verdict import Verdict

PREC = 64
GRID = 64
"""The certificate fall-back's headings per turn (docs/algorithm.md): T7's arc must hold one."""
MAX_ROBOTS = GRID - 1
LEVELS = 8
"""``SafeStep`` tries ``cap m / 8``, ``m = 8 .. 1``: HP asks for the shortest, ``d_max / 8``."""
CERT_MARGIN = Fraction(1, 10**9)
"""The simulator's relative margin on the certificate's threshold (``encapverify.sim.setup``)."""
WORK_PER_SECOND = 20_000
"""Sensor-box comparisons allowed per second of the checker's time limit (``check --timeout``), a count, not
the clock, as z3's resource count is."""
WORK_BUDGET = 10 * WORK_PER_SECOND
"""Sensor-box comparisons before the search gives up with ``unknown``, at the default ``--timeout`` of 10 s
(up to about 30 s of work on a 2-core machine)."""
COVER_SLACK = Fraction(1, 10**9)
"""A box is covered when ``dist^2 (1 + COVER_SLACK) < m^2``: room for the simulator's absolute
tolerance of about ``3e-12`` (``Setup.cert_tol``) in deciding which points are in ``F``."""
FLOAT_ROOM = 1e-9
"""Relative room a float test leaves for its rounding (at most about ``1e-15`` of the lengths squared
it adds) before it decides a comparison the exact arithmetic would decide the same way: the float
tests only spare exact work, and never change an answer or the work counted against the budget.
They are used only for designs whose lengths lie within :data:`FLOAT_RANGE` of 1, where no square
of a length is subnormal or overflows."""
FLOAT_RANGE = 1e100
GRID_SLACK = Fraction(1, 2**40)
"""Taken off the margin ``e`` (units of ``pi``): the fall-back's headings are computed in floats,
so one at the very end of T7's arc may lie ``1e-16`` outside it."""


@dataclass(frozen=True)
class Design:
    """The quantities HP depends on, exact: ``r_r``, ``r_r^safe``, ``beta_r``, ``d = d_max / 8``,
    the sensors' bearings on the robot (units of ``pi``), whether they are equally spaced, and the
    margin ``e`` (units of ``pi``)."""

    r_r: Fraction
    r_s: Fraction
    beta: Fraction
    d: Fraction
    sensors: tuple[Fraction, ...]
    symmetric: bool
    e: Fraction

    @property
    def p(self) -> int:
        return len(self.sensors)


@dataclass(frozen=True)
class Decision:
    """The verdict on the condition, the boxes examined, and for ``violated`` an uncovered point:
    the sensor orientation ``omega`` (bearing of sensor 0 from ``h``) and the point's bearing
    ``theta`` and distance ``rho``, angles in units of ``pi``."""

    verdict: Verdict
    boxes: int
    omega: Fraction | None = None
    theta: Fraction | None = None
    rho: Fraction | None = None
    work: int = 0
    """The sensor-box comparisons the search made (counted against its budget)."""


def margin_for(n: int) -> Fraction:
    """``e / pi = 1 / n - 1 / 64 - 2^-40``: how far behind the perpendicular every other robot lies
    from a heading of the fall-back grid at the hull robot with the widest exterior angle (T7), for
    a swarm of ``n`` robots (one robot alone: as for two), less ``GRID_SLACK`` for the float
    headings. Not positive for ``n >= 64``."""
    return Fraction(1, max(n, 2)) - Fraction(1, GRID) - GRID_SLACK


def margin_random(n: int) -> Fraction:
    """``e / pi = 63 / (64 n) - 2^-40``: the margin of T13 (docs/theory.md), for a hull of at most ``n``
    vertices (one robot alone: as for two). A uniform heading lies at least this far inside both ends
    of an outward normal cone ``2 pi / n`` wide with probability at least ``1/n - e/pi > 1 / (64 n)``;
    ``GRID_SLACK`` is taken off for the float headings, as in :func:`margin_for`. Positive for every
    ``n``, and at least :func:`margin_for`'s."""
    return Fraction(63, 64 * max(n, 2)) - GRID_SLACK


def design(r_r: Fraction, r_s: Fraction, beta: Fraction, d_max: Fraction, sensors_deg: int | tuple[Fraction, ...],
           n: int, margin: Callable[[int], Fraction] = margin_for) -> Design:
    """The :class:`Design` of a robot (``sensors_deg``: ``p`` equally spaced, or their bearings in
    degrees) in a swarm of ``n``, at the margin ``margin(n)`` (T7's, or T13's :func:`margin_random`)."""
    if isinstance(sensors_deg, int):
        bearings = tuple(Fraction(2 * k, sensors_deg) for k in range(sensors_deg))
        symmetric = True
    else:
        bearings = tuple(Fraction(a) / 180 for a in sensors_deg)
        symmetric = False
    return Design(Fraction(r_r), Fraction(r_s), Fraction(beta), Fraction(d_max) / LEVELS, bearings, symmetric,
                  margin(n))


def _iv(x: Fraction | int) -> Interval:
    return Interval.point(Fraction(x), PREC)


def _circ(t: Fraction) -> Fraction:
    """The circular distance of ``t pi`` from 0, in units of ``pi`` (``0 .. 1``)."""
    t = t % 2
    return min(t, 2 - t)


def _circ_range(lo: Fraction, hi: Fraction) -> tuple[Fraction, Fraction]:
    """Bounds of :func:`_circ` over ``lo .. hi``."""
    if hi - lo >= 2:
        return Fraction(0), Fraction(1)
    ends = (_circ(lo), _circ(hi))
    k = -((-lo) // 1)
    has_even = has_odd = False
    while k <= hi:
        has_even |= k % 2 == 0
        has_odd |= k % 2 == 1
        k += 1
    return (Fraction(0) if has_even else min(ends)), (Fraction(1) if has_odd else max(ends))


@functools.lru_cache(maxsize=65536)
def cos_range(lo: Fraction, hi: Fraction) -> tuple[Fraction, Fraction]:
    """Rigorous bounds of ``cos(t pi)`` over ``lo <= t <= hi``: ``cos(t pi)`` is
    ``cos(pi circ(t))``, decreasing in the circular distance ``circ(t)`` from 0."""
    near, far = _circ_range(lo, hi)
    return cos_pi(far, PREC).lo, cos_pi(near, PREC).hi


class Problem:
    """The condition for one design, with the design's constants computed once."""

    def __init__(self, dsg: Design):
        if dsg.p < 1 or dsg.e <= 0:
            raise ValueError("HP needs p >= 1 sensors and a positive margin e (at most 63 hull vertices)")
        self.dsg = dsg
        self.work = 0
        self._m2: dict[tuple[Fraction, Fraction], tuple[Fraction, Fraction]] = {}
        a, r, b, d = dsg.r_r, dsg.r_s, dsg.beta, dsg.d
        self.a2, self.r2, self.b2 = a * a, r * r, b * b
        self.rho_d2 = (r * r + 4 * d * d) * (1 + CERT_MARGIN) ** 2
        self.edge = Fraction(1, 2) + dsg.e          # Q_e's bearings: [edge, 2 - edge]
        self.width_q = 2 - 2 * self.edge            # their arc's width
        self.R = a + b                              # no robot a sensor hears is farther from c
        # the largest angle at c between a sensor and a point within beta_r of it and r_s of c
        g = (r * r + a * a - b * b) / (2 * r * a)
        self.reach_all = g <= -1                    # lambda = pi
        self.reach_none = g >= 1                    # no such point: every sensor is silent
        self.lam_lo, self.lam_hi = self._acos_bounds(g)
        self.floats = all(1 / FLOAT_RANGE <= float(x) <= FLOAT_RANGE for x in (a, r, b, d, self.R))
        """Whether the float tests may be used (:data:`FLOAT_ROOM`)."""

    @staticmethod
    def _acos_bounds(g: Fraction) -> tuple[Fraction, Fraction]:
        """Rationals ``lo <= acos(g) / pi <= hi`` within ``2^-40``."""
        if g <= -1:
            return Fraction(1), Fraction(1)
        if g >= 1:
            return Fraction(0), Fraction(0)
        lo, hi = Fraction(0), Fraction(1)        # cos(lo pi) > g > cos(hi pi)
        for _ in range(40):
            mid = (lo + hi) / 2
            c = cos_pi(mid, PREC)
            if c.lo > g:
                lo = mid
            elif c.hi < g:
                hi = mid
            else:                                 # undecided at this precision: widen safely
                return lo, hi
        return lo, hi

    # -- per sensor bearing -------------------------------------------------------------

    def _dmin2(self, phi_lo: Fraction, phi_hi: Fraction) -> tuple[Fraction, Fraction]:
        """Bounds of ``dmin(phi)^2`` over the bearings ``phi_lo .. phi_hi``."""
        c_min, c_max = _circ_range(phi_lo, phi_hi)
        delta_lo = max(Fraction(0), self.edge - c_max)
        delta_hi = max(Fraction(0), self.edge - c_min)
        two_ra = 2 * self.dsg.r_s * self.dsg.r_r
        lo = self.r2 + self.a2 - two_ra * cos_pi(delta_lo, PREC).hi
        hi = self.r2 + self.a2 - two_ra * cos_pi(delta_hi, PREC).lo
        return lo, hi

    def _window(self, start: Fraction, length: Fraction) -> Fraction:
        """A bound on how far apart in bearing two points of the arc ``[start, start + length]``
        (units of ``pi``) that lie in Q_e's arc of bearings can be: the width of the hull of their
        intersection, measured along the arc, and never more than Q_e's own width (below ``pi``)."""
        if length >= 2:
            return self.width_q
        if length < 0:
            return Fraction(0)
        u = (start - self.edge) % 2
        first = u <= self.width_q
        second = u + length >= 2
        if first and second:
            hull = min(u + length, 2 + self.width_q) - u
        elif first:
            hull = min(u + length, self.width_q) - u
        elif second:
            hull = min(u + length, 2 + self.width_q) - 2
        else:
            return Fraction(0)
        return min(hull, self.width_q)

    def _sector2(self, w: Fraction, upper: bool) -> Fraction:
        """A bound (upper or lower) of ``S(w)^2``, the squared diameter of the annular sector of
        radii ``r_s .. R`` and angular width ``w pi``."""
        R, r = self.R, self.dsg.r_s
        if w >= 1:
            return 4 * R * R
        c = cos_pi(w, PREC)
        cw = c.lo if upper else c.hi
        return max(2 * R * R * (1 - cw), R * R + self.r2 - 2 * R * r * cw, (R - r) ** 2)

    def m2(self, phi_lo: Fraction, phi_hi: Fraction) -> tuple[Fraction, Fraction]:
        """Bounds of ``m(phi)^2`` over the bearings ``phi_lo .. phi_hi`` (a function of the
        bearings mod ``2 pi``, computed once per range: the boxes share their orientations)."""
        shift = phi_lo - phi_lo % 2
        key = (phi_lo - shift, phi_hi - shift)
        hit = self._m2.get(key)
        if hit is None:
            hit = self._m2[key] = self._m2_bounds(*key)
        return hit

    def _m2_bounds(self, phi_lo: Fraction, phi_hi: Fraction) -> tuple[Fraction, Fraction]:
        d_lo, d_hi = self._dmin2(phi_lo, phi_hi)
        if self.reach_none or d_lo >= self.b2:
            return self.b2, self.b2
        # the window: largest over the range for the upper bound of S, smallest for the lower
        w_hi = self._window(phi_lo - self.lam_hi, phi_hi - phi_lo + 2 * self.lam_hi)
        w_lo = self._window(phi_hi - self.lam_lo, phi_lo - phi_hi + 2 * self.lam_lo)
        single_sure = self._sector2(w_hi, True) < self.r2
        single_maybe = self._sector2(w_lo, False) < self.r2
        lo = min(self.b2, d_lo) if single_sure else Fraction(0)
        if d_hi >= self.b2:
            hi = self.b2
        elif single_maybe:
            hi = d_hi
        else:
            hi = Fraction(0)
        return lo, hi

    # -- the region D -------------------------------------------------------------------

    def rho_max_hi(self, th_lo: Fraction, th_hi: Fraction) -> Fraction:
        """An upper bound of ``rho_max(theta) = 2 d cos(theta) + sqrt(rho_d^2 - 4 d^2 sin^2(theta))``,
        the outer edge of ``D`` at bearing ``theta``, over ``th_lo .. th_hi``."""
        c_lo, c_hi = cos_range(th_lo, th_hi)
        c2_hi = max(c_lo * c_lo, c_hi * c_hi)
        d = self.dsg.d
        inner = self.rho_d2 - 4 * d * d * (1 - c2_hi)
        return 2 * d * c_hi + _iv(inner).sqrt().hi

    def covered(self, om_lo: Fraction, om_hi: Fraction, th_lo: Fraction, th_hi: Fraction) -> bool:
        """Whether every point of ``D`` at bearings ``th_lo .. th_hi`` lies strictly within
        ``m(phi_k)`` of a sensor, for every orientation ``om_lo .. om_hi`` (proved)."""
        rho = self.rho_max_hi(th_lo, th_hi)
        if rho <= self.dsg.r_s:
            return True  # no point of D at these bearings
        a = self.dsg.r_r
        mid = (th_lo + th_hi) / 2 - (om_lo + om_hi) / 2
        for step in sorted(self.dsg.sensors, key=lambda b: _circ(mid - b)):
            self.work += 1
            m_lo, _ = self.m2(om_lo + step, om_hi + step)
            if m_lo <= 0:
                continue
            # a float estimate first, with the most favourable angle: a sensor whose estimate misses
            # by far cannot pass the exact test below, which only skipping it spares
            nearest, far = _circ_range(th_lo - om_hi - step, th_hi - om_lo - step)
            fr = float(rho)
            if self._dist2_float(fr, nearest) > 1.01 * float(m_lo) + 1e-9:
                continue
            # a float test of the exact one below, with room for every float error: when it passes,
            # so does the exact test, and the exact arithmetic is spared
            if self.floats:
                room = FLOAT_ROOM * (fr * fr + float(self.a2))
                if (self._dist2_float(fr, far) + room) * (1 + float(COVER_SLACK)) < float(m_lo) * (1 - FLOAT_ROOM):
                    return True
            c_lo, _ = cos_range(th_lo - om_hi - step, th_hi - om_lo - step)
            dist2 = rho * rho + self.a2 - 2 * rho * a * c_lo
            if dist2 * (1 + COVER_SLACK) < m_lo:
                return True
        return False

    def uncovered_at(self, omega: Fraction, theta: Fraction) -> Fraction | None:
        """A distance ``rho`` such that the point at bearing ``theta``, distance ``rho``, lies in
        ``D`` and within ``m(phi_k)`` of no sensor at orientation ``omega`` (proved), or None."""
        ct = cos_pi(theta, PREC)
        d, r = self.dsg.d, self.dsg.r_s
        candidates = [r]
        # a second candidate inside D's outer edge: below the edge's lower bound
        st2_hi = 1 - ct.lo * ct.lo if ct.lo >= 0 else Fraction(1)
        inner = self.rho_d2 - 4 * d * d * st2_hi
        if inner > 0:
            edge_lo = 2 * d * ct.lo + _iv(inner).sqrt().lo
            if edge_lo > r:
                candidates.append(r + (edge_lo - r) * Fraction(1023, 1024))
        for rho in candidates:
            # in D: rho^2 - 4 d rho cos(theta) + 4 d^2 < rho_d^2 (and rho >= r_s)
            if not rho * rho - 4 * d * rho * ct.lo + 4 * d * d < self.rho_d2:
                continue
            self.work += self.dsg.p
            # the sensors nearest in bearing first: the likeliest to cover the point, which ends the test
            sensors = sorted(self.dsg.sensors, key=lambda b: _circ(theta - omega - b))
            if all(not self._covers_float(omega, theta, rho, b) and
                   self._dist2_lo(omega, theta, rho, b) >= self.m2(omega + b, omega + b)[1] for b in sensors):
                return rho
        return None

    def _covers_float(self, omega: Fraction, theta: Fraction, rho: Fraction, bearing: Fraction) -> bool:
        """Whether the point is proved within ``m`` of the sensor (so the exact test of
        :meth:`uncovered_at` fails for it) by floats with room for every float error."""
        if not self.floats:
            return False
        m_hi = self.m2(omega + bearing, omega + bearing)[1]
        fr = float(rho)
        room = FLOAT_ROOM * (fr * fr + float(self.a2))
        return self._dist2_float(fr, _circ(theta - omega - bearing)) + room < float(m_hi) * (1 - FLOAT_ROOM)

    def _dist2_float(self, rho: float, angle: Fraction) -> float:
        """The squared distance, in floats, from a sensor to a point ``rho`` from the centre at ``angle`` (units of
        ``pi``) from the sensor's bearing."""
        return rho * rho + float(self.a2) - 2 * rho * float(self.dsg.r_r) * math.cos(math.pi * float(angle))

    def _dist2_lo(self, omega: Fraction, theta: Fraction, rho: Fraction, bearing: Fraction) -> Fraction:
        c = cos_pi(theta - omega - bearing, PREC)
        return rho * rho + self.a2 - 2 * rho * self.dsg.r_r * c.hi

    # -- the search ---------------------------------------------------------------------

    def decide(self, budget: int = WORK_BUDGET) -> Decision:
        """Branch and bound over the orientations (``0 .. 1/p`` for equally spaced sensors, the
        others following by rotating the sensors and reflecting in ``h``; else ``0 .. 2``) and the
        bearings ``-1 .. 1``. ``budget`` bounds the sensor-box comparisons, so the verdict does not
        depend on the machine's speed."""
        span = Fraction(1, self.dsg.p) if self.dsg.symmetric else Fraction(2)
        queue: deque[tuple[Fraction, Fraction, Fraction, Fraction]] = deque()
        # the bearings in front (and a little beyond the perpendicular) in 16 pieces, the back in two
        front = Fraction(9, 16)
        cuts = [Fraction(-1), -front, *(-front + Fraction(9 * j, 64) for j in range(1, 8)), front, Fraction(1)]
        for lo, hi in zip(cuts, cuts[1:], strict=False):
            queue.append((Fraction(0), span, lo, hi))
        boxes = 0
        self.work = 0
        while queue:
            if self.work > budget:
                return Decision(Verdict.UNKNOWN, boxes, work=self.work)
            om_lo, om_hi, th_lo, th_hi = queue.popleft()
            boxes += 1
            if self.covered(om_lo, om_hi, th_lo, th_hi):
                continue
            om_mid, th_mid = (om_lo + om_hi) / 2, (th_lo + th_hi) / 2
            rho = self.uncovered_at(om_mid, th_mid)
            if rho is not None:
                return Decision(Verdict.VIOLATED, boxes, om_mid, th_mid, rho, self.work)
            # split the wider side, the orientation counted at twice its width (it moves every sensor)
            if (om_hi - om_lo) * 2 >= th_hi - th_lo:
                queue += [(om_lo, om_mid, th_lo, th_hi), (om_mid, om_hi, th_lo, th_hi)]
            else:
                queue += [(om_lo, om_hi, th_lo, th_mid), (om_lo, om_hi, th_mid, th_hi)]
        return Decision(Verdict.HOLDS, boxes, work=self.work)


@functools.lru_cache(maxsize=256)
def decide(dsg: Design, budget: int = WORK_BUDGET) -> Decision:
    """The condition for ``dsg`` (module docstring)."""
    return Problem(dsg).decide(budget)


@dataclass(frozen=True)
class Largest:
    """What :func:`largest_swarm` found: ``n``, the largest swarm size shown to meet the condition (None: none
    shown), and ``undecided``, whether some size's search ran out of the budget, so that a larger size (with
    ``n`` None, any size) may meet it too."""

    n: int | None
    undecided: bool


def largest_swarm(dsg: Design, budget: int = WORK_BUDGET, below: int = MAX_ROBOTS + 1,
                  margin: Callable[[int], Fraction] = margin_for) -> Largest:
    """The largest ``n < below`` for which ``margin(n)`` is positive (``n <= 63`` for :func:`margin_for`)
    and the condition holds with ``e = margin(n)`` (it only gets harder as ``n`` grows, since ``e``
    shrinks and ``Q_e`` grows), searched by bisection. The searches share ``budget`` comparisons; a size
    whose search runs out of it counts as failing and makes the answer ``undecided``. A swarm size already
    known to fail is a ``below``."""
    left, undecided = budget, False

    def holds(n: int) -> bool:
        nonlocal left, undecided
        if margin(n) <= 0:
            return False
        if left <= 0:
            undecided = True
            return False
        d = decide(replace(dsg, e=margin(n)), left)
        left -= d.work
        undecided |= d.verdict == Verdict.UNKNOWN
        return d.verdict == Verdict.HOLDS

    lo, hi = 1, below - 1  # it holds at lo; the answer lies in lo .. hi
    if not holds(1):
        return Largest(None, undecided)
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if holds(mid):
            lo = mid
        else:
            hi = mid - 1
    return Largest(lo, undecided)
