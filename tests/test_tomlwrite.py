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
