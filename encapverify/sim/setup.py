"""A parameter file turned into the float arrays both simulator paths read. Algorithm 1, Eqs. 6-14.

Everything the controller needs that does not change during a run is computed here once:
sensor geometry (Eq. 1 frame), the half-gaps of the asymmetric placement (Eqs. 6, 9, 12),
the angular ranges ``Theta_g^att`` (Eq. 9) and ``Theta_s^avo`` (Eq. 12) for each strongest
sensor, the thresholds ``I_g^safe`` and ``I_e^safe`` (Eq. 10, scaled by
``noise.static_threshold_scale``), the boundary edges and the quadrature rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from encapverify import signals
from encapverify.params import CONTROLLER_KEYS, Params, SignalLaw

TWO_PI = 2.0 * math.pi
SNAP = 1e-9

OPTIONS: dict[str, tuple[str, ...]] = {k: v for k, v in CONTROLLER_KEYS.items() if isinstance(v, tuple)}
"""Choices where Algorithm 1 is silent; the first of each is the default (docs/algorithm.md)."""

GRID_ABOVE = 128
"""Robot count above which ``grid = "auto"`` senses through a cell grid."""

CERT_LEVELS = 8
"""SafeStep tries ``cap * m / CERT_LEVELS`` for ``m = CERT_LEVELS, ..., 1`` (docs/algorithm.md,
"The corrected controller")."""
CERT_INTERIOR = 16
"""Equally spaced interior headings of an arc ``Theta`` the certificate's argmax evaluates."""
FALLBACK_HEADINGS = 64
"""The certified fall-back's second round: when no sensor direction has a certified step, the
headings ``phi^b + 2 pi j / FALLBACK_HEADINGS`` (``j = 1 .. 63``, ``b`` the weakest sensor), in order."""
COLLISION_TOLERANCE = 1e-7
"""A clearance counts as a collision (``collisions``, the first violation) only when it is short of
its ``r_safe`` by more than this fraction of it: a start at an exact tie, which Lemma V.2 (2)
allows, has float clearances about 1e-15 short. The falsifier's monitors confirm a violation at
the same tolerance (:data:`encapverify.falsifier.monitors.TOLERANCE`)."""

CERT_MARGIN = 1e-9
"""Relative float margin of the certificate: ``dist(c', F) >= rho (1 + CERT_MARGIN)``."""
CERT_TOL = 1e-12
"""Relative tolerance (of ``r_r^safe + beta_r + r_r + d_max``) within which a point on a
circle's boundary counts as outside that open disk (the conservative direction)."""
BND_BISECT = 64
"""Bisection steps of the boundary certificate's ``L_e^-1`` (docs/algorithm.md, "The corrected
controller")."""
BND_SHRINK = 1e-9
"""Relative shrink of the boundary certificate's radii ``eta_k`` (float error can only make them smaller)."""


def wrap(x: Any) -> Any:
    """An angle (or array of angles) reduced to ``[0, 2 pi)``."""
    y = x - TWO_PI * np.floor(x / TWO_PI)
    return np.where(y >= TWO_PI, y - TWO_PI, y)


def wrap1(x: float) -> float:
    y = x - TWO_PI * math.floor(x / TWO_PI)
    return y - TWO_PI if y >= TWO_PI else y


@dataclass(frozen=True)
class Setup:
    """Float model of one parameter file for the simulator (both paths)."""

    params: Params
    n: int
    p: int
    m: int
    r: float
    d_max: float
    r_safe: np.ndarray          # (3,) robot, target-default (unused), boundary r_safe
    beta_r: float
    robot_law: SignalLaw
    phi: np.ndarray             # (p,) sensor angles, radians, ccw from heading, in [0, 2 pi)
    cos_phi: np.ndarray
    sin_phi: np.ndarray
    h_minus: np.ndarray         # (p,) half the angle to the previous sensor
    h_plus: np.ndarray          # (p,) half the angle to the next sensor
    cos_alpha: np.ndarray       # (p,) Eq. 6 angle: half the larger of the two gaps
    sin_alpha: np.ndarray
    width: np.ndarray           # (p,) width of Theta_g^att and Theta_s^avo for sensor k
    att_start: np.ndarray       # (p,) start (ccw) of Theta_g^att, Eq. 9
    att_center: np.ndarray
    avo_start: np.ndarray       # (p,) start of Theta_s^avo, Eq. 12
    avo_center: np.ndarray
    att_lo: np.ndarray          # (p,) phi - h_minus: the target direction's range, Eq. 9
    att_hi: np.ndarray          # (p,) phi + h_plus
    target_center: np.ndarray   # (m, 2)
    target_beta: np.ndarray
    target_law: np.ndarray      # (m,) law codes
    target_strength: np.ndarray
    target_scale: np.ndarray
    target_r_safe: np.ndarray
    target_r_encap: np.ndarray
    target_required: np.ndarray  # (m,) int
    target_I_safe: np.ndarray    # (m,) Eq. 10, scaled
    target_laws: tuple[SignalLaw, ...]
    env_shape: int               # 0 polygon (rectangle included), 1 disk
    edges: np.ndarray            # (M, 5): ax, ay, ux, uy, length
    disk_radius: float
    env_beta: float
    env_law: SignalLaw
    env_r_safe: float
    env_I_safe: float            # Eq. 10 with L_e, scaled
    bbox: tuple[float, float, float, float]
    quad_x: np.ndarray
    quad_w: np.ndarray
    options: dict[str, str] = field(default_factory=dict)
    min_step: float = 0.0
    run_after_success: bool = False
    noise_level: float = 0.0
    noise_mode: str = "per_sensor"
    noise_trunc: float = 1.0
    noise_trunc_static: float = 1.0
    use_grid: bool = False
    boundary_sensor_disks: bool = False
    """Whether the boundary certificate may use the sensors' disks ``D(A_k, eta_k)``: the reading
    lemma needs ``2 beta_e < diam(C)`` and the sensors inside ``C`` (``r_r <= r_e^safe``), decided
    exactly from the file's rationals (as premise corrected.boundary.reading is), not in doubles,
    which can round a strict inequality to an equality."""
    cell: float = 1.0
    """Grid cell side: at least the reach of a robot's signal (``beta_r + r_r``) and ``r_r^safe``,
    and no smaller than the area per robot, so that cells never outnumber robots."""

    def option(self, key: str) -> int:
        """Index of the chosen value of a controller option (0 is the default)."""
        return OPTIONS[key].index(self.options[key])

    @property
    def r_safe_robot(self) -> float:
        return float(self.r_safe[0])

    @property
    def covered_by_preset(self) -> bool:
        """Whether the options are exactly the preset's (``controller.preset``); see
        :attr:`encapverify.params.Controller.covered_by_preset`."""
        return self.params.controller.covered_by_preset

    @property
    def cert_threshold(self) -> float:
        """``rho (1 + 1e-9)`` with ``rho = r_r^safe + d_max``: under the worst-case certificate
        (``robot_avoidance = "certificate"``) a step is certified when its end point is at least this
        far from every possible robot centre (docs/algorithm.md)."""
        return (self.r_safe_robot + self.d_max) * (1.0 + CERT_MARGIN)

    @property
    def cert_tol(self) -> float:
        """Absolute boundary tolerance of the certificate's "outside every other disk" test."""
        return CERT_TOL * (self.r_safe_robot + self.beta_r + self.r + self.d_max)

    def certifies(self, key: str) -> bool:
        """Whether ``key`` (``robot_avoidance``, ``boundary_avoidance``, ``target_avoidance``) is certified:
        ``"certificate"``, or for robots also ``"reciprocal"``."""
        return self.options.get(key) in ("certificate", "reciprocal")

    @property
    def reciprocal(self) -> bool:
        """Whether the robot certificate is the reciprocal one: ``dist(c + 2 s, F) >= sqrt((r_r^safe)^2 + 4 |s|^2)``
        (docs/theory.md T1) instead of ``dist(c + s, F) >= r_r^safe + d_max``."""
        return self.options.get("robot_avoidance") == "reciprocal"

    def reciprocal_threshold(self, d: np.ndarray) -> np.ndarray:
        """``sqrt((r_r^safe)^2 + 4 d^2) (1 + 1e-9)``: the reciprocal certificate's radius about ``c + 2 s``."""
        rs = self.r_safe_robot
        return np.sqrt(rs * rs + 4.0 * d * d) * (1.0 + CERT_MARGIN)

    @property
    def uses_certificates(self) -> bool:
        """Whether any step is certified: Algorithm 1 runs with ``SafeStep`` in place of ``DistAvoDynObs``."""
        return any(self.certifies(k) for k in ("robot_avoidance", "boundary_avoidance", "target_avoidance"))

    @property
    def boundary_eps(self) -> float:
        """Float margin of the boundary certificate's hull test: ``1e-9 (r_e^safe + r_r)``."""
        return CERT_MARGIN * (self.env_r_safe + self.r)

    @property
    def target_clear_radius(self) -> float:
        """Radius of the target certificate's disk ``D(c, r_g^safe)``: the smallest ``r_g^safe``."""
        return float(self.target_r_safe.min()) if self.m else 0.0

    @property
    def target_cert_threshold(self) -> float:
        """``rho_g (1 + 1e-9)`` with ``rho_g`` the largest ``r_g^safe`` (targets do not move)."""
        return (float(self.target_r_safe.max()) if self.m else 0.0) * (1.0 + CERT_MARGIN)

    @property
    def target_cert_tol(self) -> float:
        """Absolute boundary tolerance of the target certificate's "outside every other disk" test."""
        big = float(self.target_r_safe.max() + self.target_beta.max()) if self.m else 0.0
        return CERT_TOL * (big + self.r + self.d_max)


def _snap(angle: float, phi: np.ndarray) -> float:
    a = wrap1(angle)
    for ph in phi:
        diff = abs(a - ph)
        if diff < SNAP or abs(diff - TWO_PI) < SNAP:
            return float(ph)
    return a


MAX_CERTIFIED_SENSORS = 256
"""The most sensors the simulator takes when a step is certified (:attr:`Setup.uses_certificates`):
the certificates' work grows as ``p^3`` per decision."""


def build(params: Params) -> Setup:
    """The simulator's float model of ``params``."""
    rb = params.robot
    p = rb.p
    deg = np.array([float(a) for a in rb.sensor_angles_deg])
    phi = np.array([wrap1(math.radians(a)) for a in deg])
    gaps = np.array([math.radians(float(g)) for g in rb.gaps_deg()])   # gap k: sensor k -> k+1
    h_plus = gaps / 2.0
    h_minus = np.roll(gaps, 1) / 2.0
    alpha = np.maximum(h_minus, h_plus)
    half_max_gap = math.radians(float(rb.half_max_gap_deg()))
    width = math.pi - h_plus - h_minus
    att_start = np.array([_snap(phi[k] + h_plus[k] - math.pi / 2, phi) for k in range(p)])
    avo_start = np.array([_snap(phi[k] + h_plus[k] + math.pi / 2, phi) for k in range(p)])
    att_center = np.array([_snap(att_start[k] + width[k] / 2, phi) for k in range(p)])
    avo_center = np.array([_snap(avo_start[k] + width[k] / 2, phi) for k in range(p)])
    r = float(rb.radius)
    d_max = float(rb.d_max)
    scale = float(params.noise.static_threshold_scale)

    ts = params.targets
    m = len(ts)
    t_I = np.array([scale * signals.safe_threshold(t.signal, float(t.beta), float(t.r_safe), r, d_max, half_max_gap) for t in ts])
    env = params.environment
    if env.shape == "disk":
        assert env.radius is not None
        shape, edges, R = 1, np.zeros((0, 5)), float(env.radius)
        bbox = (-R, -R, R, R)
        diam2 = (2 * env.radius) ** 2
    else:
        from encapverify import geometry
        from encapverify.errors import ParamError

        why = geometry.polygon_problem(env.vertices) if env.shape == "polygon" else None
        if why:
            raise ParamError(params.path, "environment.vertices", f"{why}; the simulator needs a strictly convex polygon")
        shape, R = 0, 0.0
        vs = [(float(x), float(y)) for x, y in env.polygon()]
        rows = []
        for i, a in enumerate(vs):
            b = vs[(i + 1) % len(vs)]
            ex, ey = b[0] - a[0], b[1] - a[1]
            ln = math.sqrt(ex * ex + ey * ey)
            rows.append((a[0], a[1], ex / ln, ey / ln, ln))
        edges = np.array(rows)
        xs, ys = [v[0] for v in vs], [v[1] for v in vs]
        bbox = (min(xs), min(ys), max(xs), max(ys))
        diam2 = geometry.diameter2(env.polygon())
    e_I = scale * signals.safe_threshold(env.signal, float(env.beta), float(env.r_safe), r, d_max, half_max_gap, line=True)
    qx, qw = signals.quadrature_rule()

    opts = {k: str(params.controller.get(k, v[0])) for k, v in OPTIONS.items()}
    n = params.swarm.count
    grid = opts["grid"]
    use_grid = grid == "always" or (grid == "auto" and n > GRID_ABOVE)
    beta_r = float(rb.beta)
    nz = params.noise
    setup = Setup(
        params=params, n=n, p=p, m=m, r=r, d_max=d_max,
        r_safe=np.array([float(rb.r_safe), 0.0, float(env.r_safe)]),
        beta_r=beta_r, robot_law=rb.signal,
        phi=phi, cos_phi=np.array([math.cos(a) for a in phi]), sin_phi=np.array([math.sin(a) for a in phi]),
        h_minus=h_minus, h_plus=h_plus,
        cos_alpha=np.array([math.cos(a) for a in alpha]), sin_alpha=np.array([math.sin(a) for a in alpha]),
        width=width, att_start=att_start, att_center=att_center, avo_start=avo_start, avo_center=avo_center,
        att_lo=np.array([wrap1(phi[k] - h_minus[k]) for k in range(p)]),
        att_hi=np.array([wrap1(phi[k] + h_plus[k]) for k in range(p)]),
        target_center=np.array([[float(t.center[0]), float(t.center[1])] for t in ts]).reshape(m, 2),
        target_beta=np.array([float(t.beta) for t in ts]),
        target_law=np.array([signals.LAW_CODES[t.signal.law] for t in ts], dtype=np.int64),
        target_strength=np.array([float(t.signal.strength) for t in ts]),
        target_scale=np.array([signals.law_numbers(t.signal)[2] for t in ts]),
        target_r_safe=np.array([float(t.r_safe) for t in ts]),
        target_r_encap=np.array([float(t.r_encap) for t in ts]),
        target_required=np.array([t.required for t in ts], dtype=np.int64),
        target_I_safe=t_I, target_laws=tuple(t.signal for t in ts),
        env_shape=shape, edges=edges, disk_radius=R, env_beta=float(env.beta), env_law=env.signal,
        env_r_safe=float(env.r_safe), env_I_safe=e_I, bbox=bbox, quad_x=qx, quad_w=qw,
        options=opts,
        min_step=float(params.controller.get("min_step", 0)),
        run_after_success=bool(params.controller.get("run_after_success", False)),
        noise_level=float(nz.level), noise_mode=nz.mode, noise_trunc=float(nz.truncate),
        noise_trunc_static=float(min(nz.truncate, nz.truncate_static)),
        boundary_sensor_disks=(2 * env.beta) ** 2 < diam2 and rb.radius <= env.r_safe, use_grid=use_grid, cell=max(beta_r + r, float(rb.r_safe), math.sqrt((bbox[2] - bbox[0]) * (bbox[3] - bbox[1]) / max(n, 1))),
    )
    if setup.uses_certificates and p > MAX_CERTIFIED_SENSORS:
        from encapverify.errors import ParamError
        from encapverify.params import key_line, key_lines

        text = params.source_text or ""
        key = "robot.sensor_angles_deg" if ("robot", "sensor_angles_deg") in key_lines(text) else "robot.sensors"
        line = key_line(text, key) if text else None
        given = f"is {p}" if key == "robot.sensors" else f"has {p} sensors"
        raise ParamError(params.path, key, f"{given}; the certificates of the corrected controller compare every "
                         f"pair of the p + 1 disks with every disk, p^3 work per decision, so the simulator takes at most "
                         f"{MAX_CERTIFIED_SENSORS} sensors with a certificate option (about 0.5 s a step for 10 robots there); "
                         "Algorithm 1 without certificates (the paper preset) takes up to 3600", line)
    return setup


def needs_numpy(setup: Setup) -> bool:
    """Whether a law has no compiled form (``expression``), so only the numpy path can run."""
    laws = (setup.robot_law, setup.env_law, *setup.target_laws)
    return any(law.law == "expression" for law in laws)


def scheduled(period: tuple[int, ...], offset: tuple[int, ...], steps: int) -> np.ndarray:
    """``(steps + 1, n)``: whether robot ``i`` senses and decides on the move into step ``t``, for
    update periods ``period`` and start offsets ``offset``. Sec. VI."""
    t = np.arange(steps + 1)[:, None] - 1
    per = np.array(period, dtype=np.int64)[None, :]
    off = np.array(offset, dtype=np.int64)[None, :]
    out = (t >= off) & (((t - off) % per) == 0)
    out[0] = False
    return out


def trace_schedule(params: Params, schedule: tuple[tuple[int, ...], tuple[int, ...]] | None, steps: int) -> np.ndarray:
    """:func:`scheduled` for a trace check: ``schedule`` is an episode's update periods and start
    offsets (``EpisodeResult.update_period``, ``start_offset``); without it the file must be
    synchronous (``update_period = [1]``, ``start_offset = [0]``), else ``ValueError``, since the
    file draws each episode's schedule."""
    if schedule is None:
        sim = params.simulation
        if tuple(sim.update_period) != (1,) or tuple(sim.start_offset) != (0,):
            raise ValueError("this file draws each episode's update periods or start offsets: give the episode's "
                             "schedule (EpisodeResult.update_period, start_offset)")
        n = params.swarm.count
        schedule = ((1,) * n, (0,) * n)
    return scheduled(schedule[0], schedule[1], steps)
