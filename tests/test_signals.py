"""Signal laws, the line source and the arc reading against independent quadrature (Eq. 2)."""

from __future__ import annotations

import math
from fractions import Fraction as F

import numpy as np
import pytest
from scipy.integrate import quad

from encapverify import expression, readings, signals
from encapverify.params import SignalLaw

LAWS = [
    SignalLaw("inverse_square", F(1)),
    SignalLaw("linear", F(2)),
    SignalLaw("exponential", F(3, 2), F(1, 2)),
]


def expr_law(text: str) -> SignalLaw:
    return SignalLaw("expression", F(1), None, text, expression.parse(text))


def point(law: SignalLaw, beta: float, d: float) -> float:
    """The law of docs/interface.md section 1, written out independently."""
    if d >= beta:
        return 0.0
    s = float(law.strength)
    if law.law == "inverse_square":
        return s * (1 / d**2 - 1 / beta**2)
    if law.law == "linear":
        return s * (1 - d / beta)
    sc = float(law.scale or 1)
    return s * (math.exp(-d / sc) - math.exp(-beta / sc))


@pytest.mark.parametrize("law", LAWS, ids=lambda x: x.law)
def test_point_law_and_cutoff(law: SignalLaw) -> None:
    d = np.array([0.1, 0.5, 1.0, 1.99, 2.0, 3.0])
    got = signals.B(law, 2.0, d)
    want = [point(law, 2.0, x) for x in d]
    np.testing.assert_allclose(got, want, rtol=1e-14, atol=0)
    assert got[-1] == 0 and got[-2] == 0


@pytest.mark.parametrize("law", LAWS, ids=lambda x: x.law)
def test_inverse_round_trip(law: SignalLaw) -> None:
    d = np.linspace(0.05, 1.95, 40)
    back = signals.B_inverse(law, 2.0, signals.B(law, 2.0, d))
    np.testing.assert_allclose(back, d, rtol=1e-9)
    assert np.all(signals.B_inverse(law, 2.0, np.array([0.0, -1.0])) == 2.0)


def test_expression_law_matches_builtin() -> None:
    e = expr_law("strength*(1/d^2 - 1/beta^2)")
    d = np.linspace(0.1, 3.0, 30)
    np.testing.assert_allclose(signals.B(e, 2.0, d), signals.B(LAWS[0], 2.0, d), rtol=1e-12)
    z = signals.B(LAWS[0], 2.0, np.array([0.3, 1.0, 1.7]))
    np.testing.assert_allclose(signals.B_inverse(e, 2.0, z), [0.3, 1.0, 1.7], rtol=1e-9)


def line_quad(law: SignalLaw, beta: float, h: float, t0: float, t1: float) -> float:
    return quad(lambda t: point(law, beta, math.hypot(h, t)), t0, t1, points=[0.0] if t0 < 0 < t1 else None,
                epsabs=0, epsrel=1e-13, limit=400)[0]


@pytest.mark.parametrize("law", [*LAWS, expr_law("(beta-d)^3")], ids=lambda x: x.expr or x.law)
@pytest.mark.parametrize("h", [1e-3, 0.05, 0.6, 1.5, 1.99])
def test_line_source_against_quadrature(law: SignalLaw, h: float) -> None:
    beta = 2.0
    T = math.sqrt(beta**2 - h**2)
    if law.law == "expression":
        want = quad(lambda t: (beta - math.hypot(h, t)) ** 3, -T, T, points=[0.0], epsrel=1e-13, limit=400)[0]
    else:
        want = line_quad(law, beta, h, -T, T)
    got = float(signals.line_source(law, beta, np.array([h]))[0])
    assert got == pytest.approx(want, rel=1e-11)
    assert float(signals.line_source(law, beta, np.array([beta]))[0]) == 0.0


@pytest.mark.parametrize("law", LAWS, ids=lambda x: x.law)
def test_clipped_segment_does_not_assume_the_foot_inside(law: SignalLaw) -> None:
    beta, h = 2.0, 0.4
    for t0, t1 in ((0.3, 1.1), (-1.5, -0.2), (-0.7, 1.9)):
        got = float(signals.segment_integral(law, beta, np.array([h]), np.array([t0]), np.array([t1]))[0])
        assert got == pytest.approx(line_quad(law, beta, h, t0, t1), rel=1e-11)


def test_polygon_corner_reads_both_edges() -> None:
    law, beta = LAWS[0], 2.0
    square = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]
    p = np.array([[0.7, 0.5]])
    got = float(signals.polygon_reading(law, beta, p, square)[0])
    # the two edges through the corner, each clipped at the corner and at beta
    T1 = math.sqrt(beta**2 - 0.5**2)
    T2 = math.sqrt(beta**2 - 0.7**2)
    want = line_quad(law, beta, 0.5, -0.7, T1) + line_quad(law, beta, 0.7, -T2, 0.5)
    assert got == pytest.approx(want, rel=1e-11)
    far = np.array([[5.0, 5.0]])
    assert float(signals.polygon_reading(law, beta, far, square)[0]) == 0.0


@pytest.mark.parametrize("law", LAWS, ids=lambda x: x.law)
@pytest.mark.parametrize(("beta", "rho"), [(2.0, 1.5), (2.0, 2.95), (7.0, 0.3), (7.0, 2.5)])
def test_disk_arc_against_quadrature(law: SignalLaw, beta: float, rho: float) -> None:
    R = 3.0
    a = 0.7
    p = np.array([[rho * math.cos(a), rho * math.sin(a)]])
    want = quad(lambda ph: R * point(law, beta, math.hypot(R * math.cos(ph) - p[0, 0], R * math.sin(ph) - p[0, 1])),
                a - math.pi, a + math.pi, points=[a], epsabs=0, epsrel=1e-13, limit=1000)[0]
    got = float(signals.disk_reading(law, beta, R, p)[0])
    assert got == pytest.approx(want, rel=1e-11, abs=1e-300)


def test_line_source_inverse_round_trip() -> None:
    law = LAWS[0]
    h = np.array([0.2, 0.9, 1.6])
    back = signals.line_source_inverse(law, 2.0, signals.line_source(law, 2.0, h))
    np.testing.assert_allclose(back, h, rtol=1e-9)


def test_threshold_is_eq10_of_the_reference() -> None:
    # docs/interface.md section 3: I_safe of the reference file (robot 0.63203, target 0.36545, boundary 2.93534)
    a = math.pi / 8
    assert signals.safe_threshold(LAWS[0], 1.38, 1.3, 0.5, 0.07, a) == pytest.approx(0.63203, abs=1e-5)
    assert signals.safe_threshold(LAWS[0], 8.0, 2.0, 0.5, 0.07, a) == pytest.approx(0.36545, abs=1e-5)
    assert signals.safe_threshold(LAWS[0], 2.0, 1.0, 0.5, 0.07, a, line=True) == pytest.approx(2.93534, abs=1e-5)


def test_libm_functions_are_the_c_library() -> None:
    x = np.linspace(-3, 3, 101)
    assert all(signals.exp(x)[i] == math.exp(v) for i, v in enumerate(x))
    assert all(signals.atan(x)[i] == math.atan(v) for i, v in enumerate(x))


@pytest.mark.parametrize("law", [*LAWS, expr_law("strength*(beta - d)^2")], ids=lambda x: x.law)
def test_scalar_readings_are_the_array_ones(law: SignalLaw) -> None:
    rng = np.random.default_rng(3)
    for beta in (0.7, 2.0, 8.0):
        for d in [0.0, beta, beta * 1.5, *rng.uniform(1e-3, beta, 40)]:
            d = float(d)
            if d > 0:
                assert readings.reading(law, beta, d) == float(signals.B(law, beta, d))
            assert readings.line_reading(law, beta, d) == float(signals.line_source(law, beta, d))
            assert readings.line_reading(law, beta, -d) == float(signals.line_source(law, beta, -d))
