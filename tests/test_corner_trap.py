"""R2 (docs/theory.md): in a sharp corner a lone robot of the corrected controller never moves.

Its boundary certificate knows only that the arena, being convex, holds the hull of the robot's
own disk of radius ``r_e^safe`` and of one disk per sensor whose radius the sensor's reading
bounds as if a single straight wall gave it. In the tip of a 10 degree corner the two walls both
add to every reading, the disks shrink, and no step of any heading fits the hull, whatever the
robot's orientation, although the real walls leave room along the bisector. Every premise of the
proved theorems holds, so this is a state the open liveness link (``corrected.open.liveness``)
must exclude; it is not a counterexample to any proved theorem.
"""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pytest

from encapverify.cli import main
from encapverify.params import loads
from encapverify.sim import numpy_path as NP
from encapverify.sim import simulate
from encapverify.sim.setup import build
from tests.conftest import EXAMPLES

APEX_X, APEX_Y = 59.088465, 10.41889          # the third vertex: a corner of 10 degrees at the origin

CORNER = (EXAMPLES / "sharp-corner.toml").read_text()
START = "initial = [[11.479863, 1.004358, 0.0]]"
assert START in CORNER and CORNER.rstrip().endswith('preset = "corrected"')

TIP = (11.479863, 1.004358)        # 0.05 beyond the point r_e^safe from both walls, on the bisector
OUTSIDE = (11.728911, 1.026147)    # 0.3 beyond it


def _file(tmp_path: Path, at: tuple[float, float], preset: str = "corrected", heading: float = 0.0) -> Path:
    """examples/sharp-corner.toml with the robot at ``at`` and the given preset, on the numpy path."""
    text = CORNER.replace(START, f"initial = [[{at[0]}, {at[1]}, {heading}]]").replace('preset = "corrected"', f'preset = "{preset}"')
    path = tmp_path / "corner.toml"
    path.write_text(text + 'kernel = "numpy"\n')
    return path


def _clearance(x: float, y: float) -> float:
    """Distance from (x, y) to the nearer of the corner's two walls (y = 0 and the line through
    the origin and the third vertex)."""
    return min(y, (x * APEX_Y - y * APEX_X) / math.hypot(APEX_X, APEX_Y))


def _run(*argv: str) -> int:
    return main(list(argv), out=io.StringIO(), err=io.StringIO())


def test_every_proved_premise_holds_and_the_robot_starts_clear(tmp_path: Path) -> None:
    path = _file(tmp_path, TIP)
    assert _run("check", "--theory", "corrected", "--conclusions", "proved", str(path)) == 0
    assert _run("check", "--theory", "corrected", str(path)) == 3          # liveness stays open
    assert _clearance(*TIP) >= 1.0


@pytest.mark.parametrize("heading", [0.0, 95.0])
def test_a_lone_robot_in_the_tip_never_moves(tmp_path: Path, heading: float) -> None:
    prm = loads(_file(tmp_path, TIP, heading=heading).read_text(), "corner.toml")
    out = simulate(prm, episodes=1, steps=500, seed=3, trace=True)
    assert out.trace is not None
    pos = out.trace.positions
    assert np.all(pos == pos[:, :1])
    assert not any(e.success for e in out.episodes)
    assert len(set(np.round(out.trace.headings[0, :, 0], 9))) > 100     # it turns at random, and still stands


def _certified_orientations(prm_text: str, at: tuple[float, float], orientations: int = 360,
                            headings: int = 720) -> np.ndarray:
    """For each orientation of the robot at ``at``: how many of ``headings`` steps of ``d_max / 8``
    the boundary certificate passes."""
    su = build(loads(prm_text, "corner.toml"))
    G = np.linspace(0, 2 * np.pi, orientations, endpoint=False)
    sx, sy = NP.sensor_points(su, np.full(orientations, at[0]), np.full(orientations, at[1]), G)
    bg = NP.boundary_geometry(su, NP.boundary_readings(su, sx, sy))
    th = np.linspace(0, 2 * np.pi, headings, endpoint=False)
    d = su.d_max / 8
    ri = np.repeat(np.arange(orientations), headings)
    ok = NP.boundary_margin(su, bg, ri, np.tile(d * np.cos(th), orientations), np.tile(d * np.sin(th), orientations)) >= su.boundary_eps
    return np.asarray(ok.reshape(orientations, headings).sum(axis=1))


def test_the_boundary_certificate_passes_no_step_there_in_any_orientation(tmp_path: Path) -> None:
    text = _file(tmp_path, TIP).read_text()
    assert not _certified_orientations(text, TIP).any()
    # The real walls leave room: a full step along the bisector, away from the vertex, gains clearance.
    half = math.atan2(APEX_Y, APEX_X) / 2
    assert _clearance(TIP[0] + 0.07 * math.cos(half), TIP[1] + 0.07 * math.sin(half)) > _clearance(*TIP)
    # 0.3 beyond the tip point the certificate passes steps in every orientation: the check can fail.
    assert _certified_orientations(text, OUTSIDE).min() > 0


def test_outside_the_tip_or_under_the_paper_preset_it_moves(tmp_path: Path) -> None:
    out = simulate(loads(_file(tmp_path, OUTSIDE).read_text(), "corner.toml"), episodes=1, steps=50, seed=3, trace=True)
    assert out.trace is not None and np.any(out.trace.positions[0, -1] != out.trace.positions[0, 0])
    paper = simulate(loads(_file(tmp_path, TIP, preset="paper").read_text(), "corner.toml"), episodes=1, steps=50, seed=3,
                     trace=True)
    assert paper.trace is not None and np.any(paper.trace.positions[0, -1] != paper.trace.positions[0, 0])
