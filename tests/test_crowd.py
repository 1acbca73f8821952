"""Evidence for the open deadlock link for crowds (docs/theory.md T7), not a proof: the hull
reduction, and the half-plane lemma it rests on, measured on random crowds in open space with the
simulator's robot certificate and certificate fall-back (in open space the boundary and target
certificates pass every step of ``d_max``: ``wall.free_step``, ``target.free_step``)."""

from __future__ import annotations

import math

import numpy as np

from encapverify import params as P
from encapverify.checker import check_params
from encapverify.sim import numpy_path as NP
from encapverify.sim.setup import FALLBACK_HEADINGS, build
from encapverify.verdict import Verdict
from tests.conftest import EXAMPLES, reciprocal_excess

CORRECTED = EXAMPLES / "corrected.toml"
SLOTS = 90           # robots in the setup; the ones a sample does not use stand far away
HOME = np.array([60.0, 60.0])
EPS = math.pi / 4032   # T7: how far behind the perpendicular HP asks the heard robots to be
# the counts docs/theory.md T7 quotes (fixed seeds; a borderline sample may round the other way)
SUMMED_EPS, BLOCKED_FRONT, BLOCKED_P7, BLOCKED_WIDE = 282, 98, 39, 44


def _design(**swap: str) -> str:
    """``examples/corrected.toml`` in a 400 x 400 arena (open space around ``HOME``), with
    ``SLOTS`` robots and the keys ``swap`` (``sensors``, ``beta`` of the robot, ``r_encap``) replaced."""
    text = CORRECTED.read_text()
    for old, new in (("width = 20.0", "width = 400.0"), ("height = 20.0", "height = 400.0"),
                     ("center = [10.0, 10.0]", "center = [390.0, 390.0]"), ("count = 10 ", f"count = {SLOTS} ")):
        assert old in text
        text = text.replace(old, new)
    for key, value in swap.items():
        old = {"sensors": "sensors = 8 ", "beta": "beta = 1.38 ", "r_encap": "r_encap = 2.2 "}[key]
        assert old in text
        text = text.replace(old, f"{key} = {value} ")
    return text.replace('preset = "corrected"', 'preset = "corrected"\nkernel = "numpy"')


def _readings(su, rel: np.ndarray, gam: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Robot 0 at ``HOME`` with heading ``gam``, the others at ``HOME + rel`` (random headings),
    the unused slots 10 apart far away: robot 0's readings ``(1, p)`` and its sensors' distances to
    every other robot ``(p, n)``."""
    m = len(rel) + 1
    far = np.c_[200.0 + 10.0 * np.arange(SLOTS - m), np.full(SLOTS - m, 200.0)]
    pos = np.r_[HOME[None], HOME + rel, far]
    gams = np.r_[gam, rng.uniform(0, 2 * np.pi, SLOTS - 1)]
    st = NP.new_state(su, pos[None].copy(), gams[None].copy(), np.ones((1, SLOTS)), np.zeros((1, SLOTS)))
    sx, sy = NP.sensor_points(su, pos[:1, 0], pos[:1, 1], gams[:1])
    zr = NP.robot_readings(su, st.pos, np.zeros(1, dtype=int), np.zeros(1, dtype=int), sx, sy)
    dist = np.hypot(sx[0][:, None] - pos[None, 1:, 0], sy[0][:, None] - pos[None, 1:, 1])
    return zr, dist


def _one_sided(rng: np.random.Generator, mu: float, rs: float, reach: float) -> np.ndarray:
    """Robots at bearings ``[pi/2 + mu, 3 pi/2 - mu]`` from the x axis (all at least ``mu`` behind
    the perpendicular to heading 0 when ``mu >= 0``; up to ``-mu`` in front of it when ``mu < 0``),
    at least ``rs (1 + 1e-6)`` from each other and ``rs`` from the origin, within ``reach``. Each
    edge of the range gets a robot with probability 0.8, at contact spacing (``rs`` exactly, or up
    to ``1e-3 rs`` farther) with probability 0.7: the worst place for the lemma."""
    pts: list[np.ndarray] = []
    for edge in (math.pi / 2 + mu, -math.pi / 2 - mu):
        if rng.random() < 0.8:
            r = rs * (1 + rng.choice([0.0, rng.uniform(0, 1e-3)])) if rng.random() < 0.7 else rng.uniform(rs, rs + 0.5)
            q = r * np.array([math.cos(edge), math.sin(edge)])
            if all(np.hypot(*(q - x)) >= rs * (1 + 1e-6) for x in pts):  # the two edges meet for mu near pi / 2
                pts.append(q)
    for _ in range(400):
        b = rng.uniform(math.pi / 2 + mu, 3 * math.pi / 2 - mu)
        r = rs * (1 + rng.uniform(0, 1e-3)) if rng.random() < 0.4 else rng.uniform(rs, reach)
        q = r * np.array([math.cos(b), math.sin(b)])
        if len(pts) < SLOTS - 1 and all(np.hypot(*(q - x)) >= rs * (1 + 1e-6) for x in pts):
            pts.append(q)
    return np.array(pts)


def _forward(text: str, mu: float, samples: int, seed: int) -> tuple[list[float], int, object]:
    """``SafeStep(0, d_max)`` (heading 0, world frame) of robot 0 over ``samples`` one-sided crowds,
    the number of samples in which one of its sensors hears two or more robots, and the file."""
    prm = P.loads(text, "crowd.toml")
    su = build(prm)
    rs, rr, beta = float(prm.robot.r_safe), float(prm.robot.radius), float(prm.robot.beta)
    rng = np.random.default_rng(seed)
    steps, summed = [], 0
    for _ in range(samples):
        rel = _one_sided(rng, mu, rs, rs + beta + rr)
        gam = float(rng.uniform(0, 2 * np.pi))
        zr, dist = _readings(su, rel, gam, rng)
        summed += int(((dist < beta).sum(axis=1) >= 2).any())
        geo = NP.cert_geometry(su, zr)
        d = float(NP.safe_step(su, geo, np.zeros(1, dtype=int), np.array([-gam]), np.array([su.d_max]))[0])
        if d > 0:  # a certified step approaches no real robot by more than its share (T1)
            assert reciprocal_excess(d, 0.0, rel[:, 0], rel[:, 1], rs).max() <= 1e-12
        steps.append(d)
    return steps, summed, prm


def test_a_robot_whose_heard_robots_all_lie_behind_it_steps_forward() -> None:
    """The half-plane lemma of docs/theory.md T7, measured for ``examples/corrected.toml``: every
    robot robot 0 hears lies at least ``EPS`` behind the perpendicular to heading 0, robots at
    contact on that edge included, and its robot certificate passes the full ``d_max`` along
    heading 0 in every one of 300 samples, although in most of them a sensor hears two or more
    robots at once (the figures of docs/theory.md T7, to within rounding of borderline samples)."""
    steps, summed, _ = _forward(_design(), EPS, 300, seed=11)
    assert min(steps) == 0.07
    assert abs(summed - SUMMED_EPS) <= 3


def test_the_half_plane_samples_have_power_robots_just_in_front_block_the_step() -> None:
    """The same sampler with robots up to 3 degrees in front of the perpendicular: a contact
    neighbour there blocks heading 0 (T5), and the samples find that in most cases; so the silence
    of the test above is not the sampler's."""
    steps, _, _ = _forward(_design(), math.radians(-3.0), 120, seed=12)
    assert abs(sum(d == 0 for d in steps) - BLOCKED_FRONT) <= 3 and BLOCKED_FRONT >= 60


def test_the_half_plane_lemma_depends_on_the_design() -> None:
    """With ``p = 7`` and ``beta_r = 1.03`` (just above T2's bound) and ``r_g^encap = 2.25`` (above
    this design's corrected annulus bound), every premise of both theories holds, yet a silent
    sensor reaches only 47.5 degrees round the contact circle, less than the sensor spacing of 51.4:
    points of ``F`` beside a neighbour at the edge of the half-plane then block heading 0 in some
    samples. With every heard robot at least 10 degrees behind the perpendicular, none does. So the
    lemma needs a premise on the design: ``corrected.deadlock.halfplane`` fails for this design with
    24 robots (``e`` = 4.69 degrees) and holds with 16 (``e`` = 8.44), T13's (``e = (63/64) pi/m``)
    holds up to 22 robots, and every other premise of both theories holds but R5's ring premise, which 24
    robots fail."""
    text = _design(sensors="7", beta="1.03", r_encap="2.25")
    res = check_params(P.loads(text, "crowd.toml"))
    assert dict(res.verdicts) == {"paper": Verdict.HOLDS, "corrected": Verdict.VIOLATED}
    assert {c.id for c in (*res.checks, *res.corrected, *res.audit) if c.verdict != Verdict.HOLDS} == {
        "corrected.open.deadlock", "corrected.open.liveness", "corrected.deadlock.halfplane", "corrected.deadlock.halfplane_random",
        "corrected.liveness.ring.t1"}   # R5: 24 robots do not fit evenly spaced on the outer circle
    for count, verdict, random in ((24, Verdict.VIOLATED, Verdict.VIOLATED), (23, Verdict.VIOLATED, Verdict.VIOLATED),
                                   (22, Verdict.VIOLATED, Verdict.HOLDS), (16, Verdict.HOLDS, Verdict.HOLDS)):
        swarm = check_params(P.loads(text.replace(f"count = {SLOTS} ", f"count = {count} "), "crowd.toml"))
        got = {c.id: c.verdict for c in swarm.corrected}
        assert (got["corrected.deadlock.halfplane"], got["corrected.deadlock.halfplane_random"]) == (verdict, random), count
    edge, _, _ = _forward(text, EPS, 200, seed=13)
    assert abs(sum(d == 0 for d in edge) - BLOCKED_P7) <= 3 and BLOCKED_P7 >= 10
    inner, _, _ = _forward(text, math.radians(10.0), 200, seed=13)
    assert min(inner) > 0


def test_the_half_plane_lemma_fails_when_front_sensors_hear_several_robots() -> None:
    """The other end: with ``beta_r = 1.7`` (``p = 8``) every premise of T7 but
    ``corrected.deadlock.halfplane`` holds, and of the deadlock conclusion every one but the same
    condition at T13's margin (``corrected.deadlock.halfplane_random``); a silent sensor would reach 137 degrees, but each
    sensor hears two or three robots in every sample; their signals add, ``delta_k`` falls below the
    distance to the nearest of them, and points of ``F`` block heading 0 in about a third of the
    samples. The half-plane premise sees it: it holds for this design only up to 3 robots."""
    from encapverify import theory

    text = _design(beta="1.7", r_encap="2.25")
    res = check_params(P.loads(text, "crowd.toml"))
    dead, crowd = theory.resolve(["deadlock"])[0], theory.resolve(["crowd_deadlock"])[0]
    failing = {c.id for c in (*res.checks, *res.corrected, *res.audit) if c.verdict != Verdict.HOLDS}
    assert "corrected.open.deadlock" in failing
    assert {f for f in failing if theory.covers([crowd], f)} == {"corrected.deadlock.halfplane"}
    assert {f for f in failing if theory.covers([dead], f)} == {"corrected.open.deadlock", "corrected.deadlock.halfplane_random"}
    steps, summed, _ = _forward(text, EPS, 120, seed=21)
    assert summed == 120 and abs(sum(d == 0 for d in steps) - BLOCKED_WIDE) <= 3 and BLOCKED_WIDE >= 20


def _hull(pts: np.ndarray) -> list[int]:
    """Indices of the convex hull's vertices, counter-clockwise (monotone chain; collinear points
    dropped)."""
    order = sorted(range(len(pts)), key=lambda i: (pts[i, 0], pts[i, 1]))

    def cross(o: int, a: int, b: int) -> float:
        return float((pts[a, 0] - pts[o, 0]) * (pts[b, 1] - pts[o, 1]) - (pts[a, 1] - pts[o, 1]) * (pts[b, 0] - pts[o, 0]))

    lower: list[int] = []
    upper: list[int] = []
    for i in order:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], i) <= 0:
            lower.pop()
        lower.append(i)
    for i in reversed(order):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], i) <= 0:
            upper.pop()
        upper.append(i)
    return lower[:-1] + upper[:-1]


def _round_pack(rng: np.random.Generator, m: int, rs: float) -> np.ndarray:
    """A dense round crowd: ``m`` robots on a circle, adjacent ones ``rs (1 + 1e-4 .. 1e-2)`` apart
    and each pushed out by up to ``0.02 rs`` (so the hull has about ``m`` vertices of exterior
    angles near ``360 / m``), a second ring nestled inside, and the interior filled at random."""
    s = rs * (1 + rng.uniform(1e-4, 1e-2))
    radius = s / (2 * math.sin(math.pi / m))
    a = 2 * np.pi * np.arange(m) / m + rng.uniform(0, 2 * np.pi)
    rad = radius + rng.uniform(0, 0.02 * rs, m)
    pts = list(np.c_[rad * np.cos(a), rad * np.sin(a)])
    inner = radius * math.cos(math.pi / m) - s * math.sqrt(3) / 2
    cand = [inner * np.array([math.cos(b), math.sin(b)]) for b in a + math.pi / m]
    cand += [radius * math.sqrt(rng.random()) * np.array([math.cos(b), math.sin(b)]) for b in rng.uniform(0, 2 * np.pi, 400)]
    for q in cand:
        if len(pts) < SLOTS and min(np.hypot(*(q - x)) for x in pts) >= rs:
            pts.append(q)
    return np.array(pts)


def _widest_vertex_steps(text: str, crowds: int, seed: int) -> list[tuple[float, int, int, float]]:
    """For each of ``crowds`` round packs (6 to 40 robots on the outer circle, up to ``SLOTS`` in
    all) in open space: check the hull's geometry (exterior angles positive, adding up to 360
    degrees, the widest at least ``360 / h`` and so ``360 / 63`` (T7), every other robot behind both edges
    at the widest vertex) and return the step the certificate fall-back of that vertex takes, with
    the crowd's size, its number of hull vertices and the widest exterior angle (degrees)."""
    prm = P.loads(text, "crowd.toml")
    su = build(prm)
    rs = float(prm.robot.r_safe)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(crowds):
        pts = _round_pack(rng, int(rng.integers(6, 41)), rs)
        hull = _hull(pts)
        h = len(hull)
        ext = []
        for k in range(h):
            u, v = pts[hull[k]] - pts[hull[k - 1]], pts[hull[(k + 1) % h]] - pts[hull[k]]
            ext.append(math.atan2(u[0] * v[1] - u[1] * v[0], float(u @ v)))
        assert min(ext) > 0 and math.isclose(sum(ext), 2 * math.pi, rel_tol=1e-9)
        k = int(np.argmax(ext))
        assert h <= FALLBACK_HEADINGS - 1 and ext[k] >= 2 * math.pi / h - 1e-12 >= 2 * math.pi / (FALLBACK_HEADINGS - 1) - 1e-12
        i = hull[k]
        others = np.delete(pts, i, axis=0) - pts[i]
        for edge in (pts[i] - pts[hull[k - 1]], pts[hull[(k + 1) % h]] - pts[i]):
            normal = np.array([edge[1], -edge[0]])            # outward: the hull runs counter-clockwise
            assert (others @ normal).max() <= 1e-9 * float(np.linalg.norm(normal))
        gam = float(rng.uniform(0, 2 * np.pi))
        zr, dist = _readings(su, others, gam, rng)
        assert ((dist < float(prm.robot.beta)).sum(axis=1) >= 2).any() or h < 8
        geo = NP.cert_geometry(su, zr)
        th, d = NP.cert_fallback(su, geo, np.zeros(1, dtype=int), zr, np.array([0.5]))
        if d[0] > 0:
            step = d[0] * np.array([math.cos(th[0] + gam), math.sin(th[0] + gam)])
            assert reciprocal_excess(step[0], step[1], others[:, 0], others[:, 1], rs).max() <= 1e-12
        out.append((float(d[0]), len(pts), h, math.degrees(ext[k])))
    return out


def test_the_hull_vertex_with_the_widest_exterior_angle_moves() -> None:
    """The reduction of T7 on ``examples/corrected.toml``: in 40 dense round crowds of up to 90
    robots in open space, whose hull vertices have exterior angles of about 11 to 60 degrees and
    hear two or more robots on one sensor, the fall-back of the vertex with the widest exterior
    angle finds a certified step. Under the worst-case rule (``cert.contact``), the deliberately
    wrong variant, the same vertex is stuck in most of the same crowds."""
    crowds = _widest_vertex_steps(_design(), 40, seed=14)
    assert min(d for d, *_ in crowds) > 0
    assert max(n for _, n, _, _ in crowds) >= 60 and min(w for *_, w in crowds) < 15
    worst = _design().replace('kernel = "numpy"', 'kernel = "numpy"\nrobot_avoidance = "certificate"')
    assert sum(d == 0 for d, *_ in _widest_vertex_steps(worst, 40, seed=14)) >= 30
