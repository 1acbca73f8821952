"""R5 (docs/theory.md R5): fourteen robots of ``examples/corrected.toml`` evenly spaced on a circle of
radius 3 about the target, facing it, never encapsulate it: the ring can shrink only to the radius at
which neighbours are ``r_r^safe`` apart, outside the annulus, and the swarm repeats a cycle of three
steps, on both simulator paths, and so do starts moved by up to 1e-5 (two drawn here). Every other
premise of the liveness conclusion holds for it; premise corrected.liveness.ring rejects it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from encapverify import params as P
from encapverify.sim import simulate
from encapverify.sim.result import Trace
from tests.conftest import EXAMPLES

N, RADIUS = 14, 3.0


def ring(jitter: float = 0.0, seed: int = 0) -> P.Params:
    """The ring start, each coordinate moved by up to ``jitter`` (uniform, seeded)."""
    return P.loads(ring_text(jitter, seed), "ring.toml")


def ring_text(jitter: float = 0.0, seed: int = 0) -> str:
    """:func:`ring`'s file."""
    rng = np.random.default_rng(seed)
    pts = []
    for i in range(N):
        a = 2 * math.pi * i / N
        x, y = (10 + RADIUS * c + jitter * rng.uniform(-1, 1) for c in (math.cos(a), math.sin(a)))
        pts.append(f"[{x:.7f}, {y:.7f}, {math.degrees(a + math.pi) % 360:.4f}]")
    text = (EXAMPLES / "corrected.toml").read_text()
    assert "count = 10 " in text
    return text.replace("count = 10 ", f"count = {N}\ninitial = [{', '.join(pts)}]\n#", 1)


def test_the_ring_meets_every_premise_liveness_declares_but_the_ring_premise_and_cannot_reach_the_annulus() -> None:
    """Every premise of the ``liveness`` conclusion holds for the ring but ``corrected.liveness.ring``, which R5
    adds: neighbours would come within ``r_r^safe`` below radius ``r_r^safe / (2 sin(pi/14))``, which lies outside
    the annulus, and its repair's radius is one at which the premise holds."""
    from encapverify import theory
    from encapverify.checker import check_params
    from encapverify.verdict import Verdict

    prm = ring()
    res = check_params(prm, theory="corrected")
    declared = next(c for c in theory.CONCLUSIONS if c.id == "liveness").premises
    every = (*res.checks, *res.audit, *res.corrected)
    for q in declared:      # each declared premise is decided, and holds but the ring's
        mine = [c for c in every if c.id == q or c.id.startswith(q + ".")]
        assert mine and all(c.verdict == (Verdict.VIOLATED if q == "corrected.liveness.ring" else Verdict.HOLDS)
                            for c in mine), q
    shrink = float(prm.robot.r_safe) / (2 * math.sin(math.pi / N))
    assert float(prm.targets[0].r_encap) < shrink < RADIUS
    found = next(c for c in every if c.id == "corrected.liveness.ring.t1")
    room = 2 * math.pi / math.acos(1 - 1.3 ** 2 / (2 * 2.2 ** 2))
    assert found.values == (("n", "14"), ("ring", f"{room:.5f}")) and math.floor(room) == 10
    assert found.margin == pytest.approx(room - 14)
    assert found.repair is not None and "has room for 10 of the swarm's 14 robots" in found.repair
    # the spacing that would fit 14, 2 r_encap sin(pi/14) = 0.97909, is below 2 r_r = 1 (model.geometry): not offered
    assert ("raise r_encap to at least 2.92108 (r_r^safe / (2 sin(pi/14)), rounded up) (lowering robot.r_safe will not do: "
            "2 r_encap sin(pi/14) = 0.97909 is below 2 r_r = 1, which model.geometry asks of it), or use at most 10 robots "
            "(swarm.count)") in found.repair
    for r_encap, verdict in (("2.92107", Verdict.VIOLATED), ("2.92108", Verdict.HOLDS)):
        moved = P.loads(ring_text().replace("r_encap = 2.2 ", f"r_encap = {r_encap} ", 1), "ring.toml")
        assert next(c for c in check_params(moved, theory="corrected").corrected
                    if c.id == "corrected.liveness.ring.t1").verdict == verdict
    assert shrink == pytest.approx(2.9210734848327076, abs=1e-15)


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


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
@pytest.mark.parametrize("preset", ["corrected", "paper"])
def test_a_ring_in_a_disk_about_its_target_stays_symmetric_and_out_of_the_annulus(kernel: str, preset: str) -> None:
    """live.ring's block orbit on the simulator: in ``examples/corrected-disk.toml`` (the target at the disk's
    centre) the ring of 14 stays mapped onto itself by the rotation by 2 pi/14 about the target, to rounding, at
    every step of both presets and both paths, and so never reaches the annulus."""
    steps = 150 if kernel == "numpy" else 1500
    prm, tr = _disk_ring_trace(N, f'preset = "{preset}"', 5, steps, kernel)
    assert prm.targets[0].center == (0, 0) and prm.environment.shape == "disk"
    assert (tr.encapsulated_at < 0).all()
    pos, hd, w = tr.positions, tr.headings, 2 * math.pi / N
    assert _turn_error(pos, N) < 1e-11          # robot i turned is robot i + 1
    assert np.abs((hd + w - np.roll(hd, -1, axis=2) + math.pi) % (2 * math.pi) - math.pi).max() < 1e-11
    moved = np.hypot(*(pos[0, 1:] - pos[0, :-1]).transpose(2, 0, 1))
    assert moved.max() > 0.06                                                 # the ring moves: not a standstill
    assert np.hypot(pos[..., 0], pos[..., 1]).min() > float(prm.targets[0].r_encap) + 0.7


def test_the_ring_premise_counts_the_whole_swarm_at_every_target() -> None:
    """Every target's premise counts all ``n`` robots (a ring of the whole swarm about one target, out of hearing
    of the rest, is R5's start too), each verdict against the comparison ``n <= 2 pi / acos(1 - s^2 / (2 E^2))``
    computed here (no ties in the files)."""
    from encapverify.checker import check_params
    from encapverify.verdict import Verdict

    for name in ("three-targets.toml", "corrected.toml", "corridor.toml", "asymmetric.toml"):
        prm = P.load(EXAMPLES / name)
        res = {c.id: c for c in check_params(prm, theory="corrected").corrected}
        s = float(prm.robot.r_safe)
        for t in prm.targets:
            got = res[f"corrected.liveness.ring.{t.name}"]
            n = prm.swarm.count
            room = 2 * math.pi / math.acos(1 - s * s / (2 * float(t.r_encap) ** 2))
            assert dict(got.values) == {"n": str(n), "ring": f"{room:.5f}"}
            assert abs(room - n) > 1e-6 and (got.verdict == Verdict.HOLDS) == (n <= room), (name, t.name, n, room)
            if got.verdict == Verdict.HOLDS:
                continue
            need = sum(o.required for o in prm.targets)       # fewer robots are offered only if the targets allow
            offer = f"use at most {math.floor(room)} robots" if math.floor(room) >= need else f"the targets need {need}"
            assert offer in (got.repair or ""), (name, got.repair)

def _disk_ring_trace(count: int, controller: str, seed: int, steps: int, kernel: str | None = None) -> tuple[P.Params, Trace]:
    """``count`` robots evenly spaced at radius 3 about the target of ``examples/corrected-disk.toml`` (the disk's
    centre), facing it, with ``controller`` for its ``[controller]`` preset line: the file and the trace of
    episode 0."""
    rows = [[RADIUS * math.cos(2 * math.pi * i / count), RADIUS * math.sin(2 * math.pi * i / count),
             math.degrees(2 * math.pi * i / count + math.pi) % 360] for i in range(count)]
    text = (EXAMPLES / "corrected-disk.toml").read_text().replace("count = 10 ", f"count = {count}\n#", 1)
    prm = P.loads(text.replace('preset = "corrected"', controller, 1), "ring-disk.toml")
    tr = simulate(prm, [0], steps, seed=seed, initial=np.array(rows), trace=True, kernel=kernel).trace
    assert tr is not None
    return prm, tr


def _turn_error(pos: np.ndarray, count: int) -> float:
    """The largest distance between robot ``i`` turned by ``2 pi / count`` about the origin and robot ``i + 1``."""
    w = 2 * math.pi / count
    turned = np.stack([math.cos(w) * pos[..., 0] - math.sin(w) * pos[..., 1],
                       math.sin(w) * pos[..., 0] + math.cos(w) * pos[..., 1]], -1)
    return float(np.abs(turned - np.roll(pos, -1, axis=2)).max())


def _disk_ring(count: int, extra: str, seed: int, steps: int = 600) -> tuple[np.ndarray, np.ndarray, float]:
    """:func:`_disk_ring_trace` of the corrected preset with ``extra`` added to ``[controller]``: the positions, the
    encapsulation steps and :func:`_turn_error`."""
    _, tr = _disk_ring_trace(count, 'preset = "corrected"\n' + extra, seed, steps)
    return tr.positions, tr.encapsulated_at, _turn_error(tr.positions, count)


@pytest.mark.parametrize("count", [12, 13])
def test_the_corrected_presets_random_argmax_ties_break_rings_of_12_and_13_and_fixed_ties_keep_them(count: int) -> None:
    """live.ring covers deterministic rules; the corrected preset draws its argmax ties (``argmax_ties = "random"``),
    and a robot facing the target sees a mirror-symmetric neighbourhood, so ties arise: the rings of 12 and 13, which
    the outer circle cannot hold, encapsulate, differently for two seeds. With ``argmax_ties = "first"`` the rule is
    deterministic there, and as the theorem says the ring stays symmetric and out of the annulus."""
    fixed = [_disk_ring(count, 'argmax_ties = "first"', seed) for seed in (13, 99)]
    assert all((enc < 0).all() and sym < 1e-11 for _, enc, sym in fixed)
    assert np.array_equal(fixed[0][0], fixed[1][0])
    drawn = [_disk_ring(count, "", seed) for seed in (13, 99)]
    assert all((enc >= 0).all() and sym > 0.1 for _, enc, sym in drawn)
    assert not np.array_equal(drawn[0][0], drawn[1][0])


@pytest.mark.parametrize("preset", ["corrected", "paper"])
def test_the_14_ring_meets_no_tie_so_its_draws_change_nothing(preset: str) -> None:
    """The 14-ring of ``examples/corrected.toml`` is trapped under either preset although their ties are drawn:
    along its cycle no decision is a tie, and two seeds give the same trace."""
    prm = P.loads(ring_text().replace('preset = "corrected"', f'preset = "{preset}"', 1), "ring.toml")
    assert prm.controller.preset == preset
    a, b = (simulate(prm, [0], 300, seed=s, trace=True).trace for s in (13, 99))
    assert a is not None and b is not None and np.array_equal(a.positions, b.positions)
    assert (a.encapsulated_at < 0).all()


def test_the_room_on_a_wide_circle_keeps_its_digits() -> None:
    """``1 - s^2 / (2 E^2)`` cancels in doubles for a wide circle (E = 10^5, s = 1.3: about 483,322 robots fit); the
    room is computed as ``pi / asin(s / (2 E))``, so the message, the margin and the most robots that fit agree with
    the exact verdicts at the last count that fits and the first that does not, and Eq. 18's ``n_0`` with it."""
    from fractions import Fraction

    from encapverify.checker import check_params
    from encapverify.verdict import Verdict

    room = math.pi / math.asin(1.3 / 2e5)
    last = math.floor(room)
    text = ring_text().replace("r_encap = 2.2 ", "r_encap = 100000 ", 1)
    text = text.replace("width = 20.0", "width = 1000000").replace("height = 20.0", "height = 1000000")
    for count, verdict in ((last, Verdict.HOLDS), (last + 1, Verdict.VIOLATED)):
        prm = P.loads(text.replace(f"count = {N}\n", f"count = {count}\n", 1).replace("initial = [", "# initial = [", 1),
                      "wide.toml")
        res = check_params(prm, theory="corrected")
        got = next(c for c in res.corrected if c.id == "corrected.liveness.ring.t1")
        assert got.verdict == verdict and dict(got.values)["ring"] == f"{room:.5f}"
        assert got.margin == pytest.approx(room - count, abs=1e-6)
        assert verdict == Verdict.HOLDS or f"or use at most {last} robots" in (got.repair or "")
    beta_r, r_r = Fraction(str(prm.robot.beta)), Fraction(str(prm.robot.radius))
    assert res.derived.n0["t1"] == pytest.approx(math.pi / math.asin(float((beta_r + r_r) / 200000)), rel=1e-13)


def _room_minus(spacing: str, radius: str, k: int) -> float:
    """``2 pi / acos(1 - s^2 / (2 R^2)) - k`` at 400 digits: the form ring_slack does not compute."""
    import mpmath

    with mpmath.workdps(400):
        s, r = mpmath.mpf(spacing), mpmath.mpf(radius)
        return float(2 * mpmath.pi / mpmath.acos(1 - s * s / (2 * r * r)) - k)


@pytest.mark.parametrize(("radius", "count", "holds"), [("188701.34208", 912035, False),
                                                          ("188701.34208", 912034, True),
                                                          ("2.2", 10, True)])
def test_the_ring_margin_keeps_its_digits_at_a_near_tie(radius: str, count: int, holds: bool) -> None:
    """At r_encap = 188701.34208 the room is 912034.99999983...: doubles get ``room - 912035`` right to three digits
    only (-1.6904e-07 against -1.6895e-07); the margin is the difference to double precision, with the verdict's sign."""
    from fractions import Fraction

    from encapverify.checker import check_params, ring_slack
    from encapverify.verdict import Verdict

    text = ring_text().replace("r_encap = 2.2 ", f"r_encap = {radius} ", 1)
    prm = P.loads(text.replace(f"count = {N}\n", f"count = {count}\n", 1).replace("initial = [", "# initial = [", 1), "tie.toml")
    got = next(c for c in check_params(prm, theory="corrected").corrected if c.id == "corrected.liveness.ring.t1")
    want = _room_minus("1.3", radius, count)
    assert got.verdict == (Verdict.HOLDS if holds else Verdict.VIOLATED) and got.margin == pytest.approx(want, rel=1e-12)
    assert (want > 0) == holds
    assert ring_slack(Fraction(1), Fraction(1, 2), 2) == 0.0    # the exact tie: two robots on a circle of diameter s
    with pytest.raises(ValueError, match="more than twice the radius"):
        ring_slack(Fraction(3), Fraction(1), 2)


@pytest.mark.parametrize(("spacing", "radius", "k"), [
    ("4.4", "2.2" + "0" * 61 + "37", 2),     # two robots just inside a diameter: asin near 1 is ill conditioned
    ("4.4", "2.2000000000000000001", 2), ("1.3", "188701.34208", 912035), ("1.3", "188701.34208", 912034),
    ("0.000000000001", "1000000000000", 6283185307179586476925286), ("1", "1.0000000000000000000001", 6),
    ("1.3", "2.2", 10), ("2.5", "2.2", 3)])
def test_ring_slack_is_the_room_minus_the_count_to_double_precision(spacing: str, radius: str, k: int) -> None:
    from fractions import Fraction

    from encapverify.checker import ring_slack

    assert ring_slack(Fraction(spacing), Fraction(radius), k) == pytest.approx(_room_minus(spacing, radius, k), rel=1e-14)
