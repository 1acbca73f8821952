"""Params written back to TOML round-trip exactly."""

from dataclasses import replace
from fractions import Fraction

import pytest
from hypothesis import given

from encapverify import params, tomlwrite
from tests.conftest import EXAMPLES
from tests.strategies import parameter_texts


def _same(a: params.Params, b: params.Params) -> None:
    assert replace(a, path="x", source_text="") == replace(b, path="x", source_text="")


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("**/*.toml")), ids=lambda p: p.stem)
def test_examples_round_trip(path) -> None:
    p = params.load(path)
    _same(p, params.loads(tomlwrite.dumps(p), "rt.toml"))


@given(parameter_texts())
def test_generated_round_trip(case) -> None:
    p = params.loads(case[0], "g.toml")
    _same(p, params.loads(tomlwrite.dumps(p), "rt.toml"))


def test_decimal_text() -> None:
    assert tomlwrite.decimal_text(Fraction(7, 100)) == "0.07"
    assert tomlwrite.decimal_text(Fraction(-1, 8)) == "-0.125"
    assert tomlwrite.decimal_text(3) == "3.0"
    with pytest.raises(ValueError, match="no finite decimal"):
        tomlwrite.decimal_text(Fraction(1, 3))
    assert tomlwrite.round_inside(Fraction(1, 3), 3, "down") == Fraction(333, 1000)
    assert tomlwrite.round_inside(Fraction(1, 3), 3, "up") == Fraction(334, 1000)


def test_extra_tables_and_initial() -> None:
    p = params.load(EXAMPLES / "broken" / "safety-initial-clearance.toml")
    text = tomlwrite.dumps(p, header="a counterexample", extra={"counterexample": {"lemma": "safety", "seed": 1, "episode": 0, "step": 5, "robots": [0, 1], "what": "robots 0 and 1"}})
    q = params.loads(text, "cx.toml")
    assert q.swarm.initial == p.swarm.initial
    assert dict(q.counterexample)["robots"] == (0, 1)
    assert text.startswith("# a counterexample\n")


# --- edit: only the named keys change; comments and layout are kept -----------------------

EDITED = """# my design, with notes
name = "mine"   # its name

[robot]
radius = 0.5        # r_r
sensor_angles_deg = [0, 90, 180, 270]
d_max = 0.07        # keep this comment
r_safe = 1.3
beta = 1.38

[swarm]
count = 2
initial = [[3.0, 3.0, 0.0], [6.0, 3.0, 0.0]]   # voided by a new count

[environment]
shape = "rectangle"
width = 20.0
height = 20.0
r_safe = 1.0
beta = 2.0

[target_defaults]
radius = 1.0
r_safe = 2.0
r_encap = 2.14      # default
beta = 8.0
required = 6

[[targets]]
name = "a"
center = [10.0, 10.0]

[[targets]]
name = "b"
center = [15.0, 15.0]
r_encap = 2.5       # its own
"""


def _lines_changed(a: str, b: str) -> list[tuple[str, str]]:
    return [(x, y) for x, y in zip(a.splitlines(), b.splitlines(), strict=False) if x != y]


def test_edit_changes_only_the_named_keys_and_keeps_comments() -> None:
    out = tomlwrite.edit(EDITED, [("robot.d_max", Fraction(26, 100)), ("environment.beta", Fraction(5, 2))])
    assert _lines_changed(EDITED, out) == [("d_max = 0.07        # keep this comment", "d_max = 0.26        # keep this comment"),
                                           ("beta = 2.0", "beta = 2.5")]
    p = params.loads(out, "e.toml")
    assert p.robot.d_max == Fraction(26, 100) and p.environment.beta == Fraction(5, 2)


def test_edit_writes_the_exact_decimal() -> None:
    v = Fraction(260187073, 10**9)
    out = tomlwrite.edit(EDITED, [("robot.d_max", v)])
    assert "d_max = 0.260187073" in out
    assert params.loads(out, "e.toml").robot.d_max == v


def test_edit_target_keys() -> None:
    out = tomlwrite.edit(EDITED, [("targets.b.required", 4)])
    p = params.loads(out, "e.toml")
    assert [t.required for t in p.targets][1] == 4 and "# its own" in out
    both = params.loads(tomlwrite.edit(EDITED, [("target_defaults.r_encap", Fraction(3))]), "e.toml")
    assert [t.r_encap for t in both.targets] == [3, 3]  # the default and the target's own value
    with pytest.raises(ValueError, match="no single"):
        tomlwrite.edit(EDITED, [("targets.zz.required", 4)])


def test_edit_count_and_sensors_drop_what_they_void() -> None:
    out = tomlwrite.edit(EDITED, [("swarm.count", 5), ("robot.sensors", 8)])
    p = params.loads(out, "e.toml")
    assert p.swarm.count == 5 and p.swarm.initial is None
    assert p.robot.p == 8 and p.robot.symmetric and "sensor_angles_deg" not in out
    assert "# my design, with notes" in out


def test_edit_header_goes_on_top() -> None:
    out = tomlwrite.edit(EDITED, [], header="first\n\nsecond")
    assert out.startswith("# first\n#\n# second\n# my design")
