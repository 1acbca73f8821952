"""R5 (docs/theory.md R5): fourteen robots of ``examples/corrected.toml`` evenly spaced on a circle of
radius 3 about the target, facing it, never encapsulate it: the ring can shrink only to the radius at
which neighbours are ``r_r^safe`` apart, outside the annulus, and the swarm repeats a cycle of three
steps, on both simulator paths, and so do starts moved by up to 1e-5 (two drawn here). Liveness is
refuted there, though every premise the conclusion declares holds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from encapverify import params as P
from encapverify.sim import simulate
from tests.conftest import EXAMPLES

N, RADIUS = 14, 3.0


def ring(jitter: float = 0.0, seed: int = 0) -> P.Params:
    """The ring start, each coordinate moved by up to ``jitter`` (uniform, seeded)."""
    rng = np.random.default_rng(seed)
    pts = []
    for i in range(N):
        a = 2 * math.pi * i / N
        x, y = (10 + RADIUS * c + jitter * rng.uniform(-1, 1) for c in (math.cos(a), math.sin(a)))
        pts.append(f"[{x:.7f}, {y:.7f}, {math.degrees(a + math.pi) % 360:.4f}]")
    text = (EXAMPLES / "corrected.toml").read_text()
    assert "count = 10 " in text
    return P.loads(text.replace("count = 10 ", f"count = {N}\ninitial = [{', '.join(pts)}]\n#", 1), "ring.toml")


def test_the_ring_meets_every_premise_liveness_declares_and_cannot_reach_the_annulus() -> None:
    """Every premise of the ``liveness`` conclusion holds for the ring (its verdict is ``unknown`` only by
    its open link); neighbours would come within ``r_r^safe`` below radius ``r_r^safe / (2 sin(pi/14))``,
    which lies outside the annulus."""
    from encapverify import theory
    from encapverify.checker import check_params
    from encapverify.verdict import Verdict

    prm = ring()
    res = check_params(prm, theory="corrected")
    declared = next(c for c in theory.CONCLUSIONS if c.id == "liveness").premises
    every = (*res.checks, *res.audit, *res.corrected)
    for q in declared:      # each declared premise is decided, and holds
        mine = [c for c in every if c.id == q or c.id.startswith(q + ".")]
        assert mine and all(c.verdict == Verdict.HOLDS for c in mine), q
    shrink = float(prm.robot.r_safe) / (2 * math.sin(math.pi / N))
    assert float(prm.targets[0].r_encap) < shrink < RADIUS


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
def test_the_ring_repeats_a_three_step_cycle_and_never_encapsulates(kernel: str) -> None:
    prm = ring()
    steps = 300 if kernel == "numpy" else 3000
    res = simulate(prm, [0, 1], steps, seed=13, trace=True, kernel=kernel)
    tr = res.trace
    assert tr is not None and (tr.encapsulated_at < 0).all()
    pos = tr.positions
    assert np.abs(pos[:, -30:] - pos[:, -33:-3]).max() < 1e-12        # period 3, to rounding
    d = np.hypot(pos[..., 0] - 10, pos[..., 1] - 10)
    assert d.min() > float(prm.targets[0].r_encap) + 0.7
    step = np.hypot(*(pos[0, -3:, 0] - pos[0, -4:-1, 0]).T) / float(prm.robot.d_max)
    assert sorted(np.round(step, 9)) == [0.125, 0.875, 1.0]        # in, in, and the fall-back's d_max out


def test_starts_within_1e5_of_the_ring_are_trapped_too_and_larger_moves_escape() -> None:
    """Not an artefact of exact symmetry or of rounding: an open set of starts."""
    for seed in (1, 2):
        res = simulate(ring(1e-5, seed), [0, 1], 1500, seed=13)
        assert all(e.encapsulated_at == {"t1": None} for e in res.episodes)
    res = simulate(ring(1e-3, 3), [0, 1], 1500, seed=13)
    assert all(e.encapsulated_at["t1"] is not None for e in res.episodes)
