"""The exact boundary clearance of a convex polygon (``geometry.clearance_at_least``) against an independent
computation in rationals, with and without the double-precision screen many-edged polygons get."""

from __future__ import annotations

import math
from fractions import Fraction as F

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from encapverify import geometry, params
from tests.conftest import RECTANGLE, edited


def _polygon(n: int, radius: int) -> params.Environment:
    """The environment of ``examples/reference.toml`` as a regular ``n``-gon of the given radius about the origin."""
    vs = ", ".join(f"[{round(radius * math.cos(2 * math.pi * k / n), 6)}, {round(radius * math.sin(2 * math.pi * k / n), 6)}]"
                   for k in range(n))
    return params.loads(edited("reference.toml", [(RECTANGLE, f'shape = "polygon"\nvertices = [{vs}]'),
                                                  ("center = [10.0, 10.0]", "center = [0.0, 0.0]")]), f"poly{n}.toml").environment


def _reference(vertices: tuple[tuple[F, F], ...], point: tuple[F, F], r: F) -> bool:
    """Inside the convex polygon, at distance >= r from every edge's line, in rationals."""
    x, y = point
    for (ax, ay), (bx, by) in zip(vertices, vertices[1:] + vertices[:1], strict=True):
        ex, ey = bx - ax, by - ay
        cross = ex * (y - ay) - ey * (x - ax)  # |e| times the signed distance, positive inside
        if cross < 0 or cross * cross < r * r * (ex * ex + ey * ey):
            return False
    return True


_ENVS = {n: _polygon(n, 1000) for n in (6, 31, 32, 200)}


def _near(vertices: tuple[tuple[F, F], ...], k: int, t: F, depth: F) -> tuple[F, F]:
    """A rational point about ``depth`` inside edge ``k``, at the fraction ``t`` along it."""
    (ax, ay), (bx, by) = vertices[k], vertices[(k + 1) % len(vertices)]
    ex, ey = bx - ax, by - ay
    length = F(math.hypot(float(ex), float(ey)))
    return ax + t * ex - depth * ey / length, ay + t * ey + depth * ex / length


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(sorted(_ENVS)), st.integers(0, 10**6), st.fractions(0, 1), st.fractions(-3, 30),
       st.sampled_from([F(0), F(1), F(5, 2)]), st.integers(-2, 2))
def test_clearance_matches_an_independent_rational_computation(n: int, edge: int, t: F, depth: F, r: F, tie: int) -> None:
    """Points near an edge, with ``r`` placed at the point's exact distance to that edge's line or a part in 10^20 to
    either side of it (the screen's allowance is 10^-12 of the magnitudes, so those edges go to the exact test),
    agree with the rational computation; 6 and 31 edges are tested exactly only, 32 and 200 are screened first."""
    env = _ENVS[n]
    vs = env.vertices
    k = edge % len(vs)
    p = _near(vs, k, t, depth)
    if tie:
        (ax, ay), (bx, by) = vs[k], vs[(k + 1) % len(vs)]
        ex, ey = bx - ax, by - ay
        d2 = (ex * (p[1] - ay) - ey * (p[0] - ax)) ** 2 / (ex * ex + ey * ey)
        root = F(math.isqrt(d2.numerator * 10**40 // d2.denominator), 10**20)  # sqrt(d2) to 10^-20, from below
        r = max(F(0), root + F(tie - 1, 10**20))
    assert geometry.clearance_at_least(env, p, r) == _reference(vs, p, r)


@pytest.mark.parametrize("n", [32, 200])
def test_the_screen_defers_every_edge_it_cannot_decide(n: int) -> None:
    """The midpoint of an edge lies on it: the screen hands that edge to the exact test, which holds it at r = 0 and
    fails it a part in 10^30 further in."""
    env = _ENVS[n]
    vs = env.vertices
    mid = ((vs[0][0] + vs[1][0]) / 2, (vs[0][1] + vs[1][1]) / 2)
    near = geometry._screen(vs, mid, F(0))
    assert near is not None and 0 in near and len(near) <= 3
    assert geometry.clearance_at_least(env, mid, F(0)) and _reference(vs, mid, F(0))
    assert not geometry.clearance_at_least(env, mid, F(1, 10**30)) and not _reference(vs, mid, F(1, 10**30))
