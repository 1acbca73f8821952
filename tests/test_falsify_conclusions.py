"""``falsify --conclusions``: a corrected campaign narrowed to some of the conclusions its lemma
attacks draws cases inside their premises only, checks only their theorems, and counts only the
findings that break one of them; the counterexample file records the names, and a replay decides
the premises of the same conclusions."""

from __future__ import annotations

import json
from dataclasses import replace
from fractions import Fraction

import pytest
from hypothesis import strategies as st

from encapverify import params as P
from encapverify import theory
from encapverify.api import falsify_config
from encapverify.cli import main
from encapverify.errors import ParamError, UsageError
from encapverify.falsifier import campaign, search
from encapverify.falsifier import counterexample as cx
from encapverify.falsifier import monitors as M
from encapverify.falsifier.search import checks_theorem, evaluate
from encapverify.falsifier.strategies import Case, describe_space, violated_premises
from tests.conftest import EXAMPLES
from tests.test_corridor import chain_text

HP = "corrected.deadlock.halfplane"


def crowd(count: int = 30) -> P.Params:
    """``examples/corrected.toml`` with ``count`` robots: from 25 to 38 robots, T13's premise holds
    and T7's does not (docs/theory.md T13), so only T13 of the hull theorems covers its runs."""
    text = (EXAMPLES / "corrected.toml").read_text()
    assert "count = 10 " in text
    return P.loads(text.replace("count = 10 ", f"count = {count} "), "crowd.toml")


def test_attacks_keeps_the_named_conclusions_of_the_lemmas_in_declaration_order() -> None:
    assert theory.attacks("deadlock") == theory.ATTACKS["deadlock"]
    assert theory.attacks("deadlock", ()) == theory.ATTACKS["deadlock"]
    assert theory.attacks("deadlock", ["hull_motion"]) == ("hull_motion",)
    assert theory.attacks("deadlock", ["deadlock", "hull_deadlock", "robot_safety"]) == ("hull_deadlock", "deadlock")
    assert theory.attacks("safety", ["safety"]) == ("robot_safety", "boundary_safety", "target_safety")
    assert theory.attacks("liveness", ["annulus_keep", "target_search"]) == ("target_search", "annulus_keep")
    with pytest.raises(ValueError, match="names no conclusion that the safety lemma attacks; it attacks robot_safety, "
                                         "boundary_safety, target_safety"):
        theory.attacks("safety", ["hull_motion"])
    with pytest.raises(ValueError, match="unknown conclusion 'hull'"):
        theory.attacks("deadlock", ["hull"])


def test_only_the_attacked_theorems_whose_premises_a_case_meets_are_checked() -> None:
    assert checks_theorem(True, "deadlock", (HP,)) == ("hull_motion",)
    assert checks_theorem(True, "deadlock", (), ("hull_motion",)) == ("hull_motion",)
    assert checks_theorem(True, "deadlock", (), ("hull_deadlock", "deadlock")) == ("hull_deadlock",)
    assert checks_theorem(True, "deadlock", (HP,), ("hull_deadlock",)) == ()
    assert checks_theorem(True, "liveness", (), ("target_approach",)) == ("target_approach",)
    assert checks_theorem(False, "deadlock", (), ("hull_motion",)) == ()


def test_a_finding_is_in_scope_when_it_breaks_a_named_conclusion() -> None:
    t13 = M.Finding("deadlock", 0, 5, (3,), f"{M.T13_WHAT} robot 3 ... did not move at step 5", 0.0)
    stall = M.Finding("deadlock", 0, 1000, (0, 1), "robots 0 and 1 did not move for 1000 steps", 0.0)
    target = M.Finding("safety", 0, 2, (1,), "robot 1 is 1.9 from the centre of target t1", -0.1, "target t1")
    assert [M.broken_conclusion(f) for f in (t13, stall, target)] == ["hull_motion", "deadlock", "target_safety"]
    assert cx.in_scope(t13, ("hull_motion",)) and cx.in_scope(t13, ())
    assert not cx.in_scope(stall, ("hull_motion",)) and cx.in_scope(stall, ("deadlock",)) and cx.in_scope(stall, ())
    assert cx.in_scope(target, ("safety",)) and not cx.in_scope(target, ("boundary_safety",))


def test_narrowed_to_t13_a_crowd_beyond_t7s_premise_meets_the_campaigns_premises() -> None:
    """30 robots of the corrected design fail T7's premise and meet T13's: a default deadlock
    campaign says its premises fail (a counterexample would be expected), one narrowed to
    ``hull_motion`` says they hold and checks T13 alone on every episode."""
    base = crowd()
    kw = dict(lemma="deadlock", examples=1, shards=1, episodes=1, steps=1000, fixed=True, kernel="numba")
    wide = falsify_config(base, **kw)
    narrow = falsify_config(base, conclusions=["hull_motion"], **kw)
    assert narrow.space.named == ("hull_motion",) and wide.space.named == ()
    assert describe_space(narrow.space, ("deadlock",))["conclusions"] == {"deadlock": ["hull_motion"]}
    assert HP in violated_premises(base, corrected=True, conclusions=theory.attacks("deadlock"))
    assert violated_premises(base, corrected=True, conclusions=theory.attacks("deadlock", ["hull_motion"])) == frozenset()
    res = campaign(base, narrow)
    assert res.premises_hold and res.failing_premises == ()
    s = res.lemmas["deadlock"]
    assert s.examples == 1 and s.t8_episodes == 1 and not s.falsified


def test_a_stall_outside_the_named_conclusions_is_not_counted(monkeypatch: pytest.MonkeyPatch) -> None:
    """R1's chain at contact across a corridor stalls for good. Narrowed to ``hull_motion`` (whose
    check the chain's end robots, reading the walls above the threshold, are outside), the campaign
    sees the stall (margin 0) but saves no counterexample; narrowed to ``deadlock`` it saves one,
    which records the names and replays exactly, its premises decided for those conclusions."""
    chain = P.loads(chain_text(gap=0.0), "chain.toml")
    chain = replace(chain, simulation=replace(chain.simulation, steps=1000, episodes=1))
    outcomes = {}
    for named in (("hull_motion",), ("deadlock",)):
        cfg = falsify_config(chain, lemma="deadlock", examples=1, shards=1, episodes=1, steps=1000, fixed=True,
                             kernel="numba", conclusions=list(named))
        failing = tuple(sorted(violated_premises(chain, corrected=True, conclusions=theory.attacks("deadlock", named))))
        case = Case(chain, ("edge",), (), failing)
        monkeypatch.setattr(search, "cases", lambda base, space, episodes, case=case: st.just(case))
        outcomes[named] = campaign(chain, cfg)
    narrow, whole = outcomes[("hull_motion",)], outcomes[("deadlock",)]
    assert narrow.lemmas["deadlock"].best_margin == 0.0 and narrow.lemmas["deadlock"].counterexamples == ()
    assert not narrow.lemmas["deadlock"].falsified and narrow.lemmas["deadlock"].simulations_to_first is None
    assert whole.lemmas["deadlock"].falsified and "corrected.deadlock.corridor" in whole.failing_premises
    (ce,) = [sh.counterexample for sh in whole.shards if sh.counterexample is not None]
    assert not M.theorems_named(ce.finding.what) and ce.replayed
    rec = P.loads(ce.text, "ce.toml")
    assert dict(rec.counterexample or ())["conclusions"] == ("deadlock",)
    assert "of the corrected theory's deadlock" not in ce.text      # premises fail: no claim of a finding


def test_the_recorded_names_are_validated_and_decide_the_replays_premises(tmp_path, capsys) -> None:
    """A counterexample of a campaign narrowed to ``hull_motion`` on the 30-robot crowd: replay
    says every premise holds; with the record removed it decides every deadlock conclusion's
    premises again and names T7's as failing. Bad records are refused with the key and what is
    valid."""
    base = crowd()
    from encapverify import tomlwrite

    table = {"lemma": "deadlock", "seed": 1, "episode": 0, "step": 50, "robots": [0],
             "what": f"{M.T13_WHAT} robot 0 ... did not move at step 50",
             "conclusions": ["hull_motion"]}
    prm = replace(base, swarm=replace(base.swarm, initial=_ring(base.swarm.count)), simulation=replace(base.simulation, steps=50))
    text = tomlwrite.dumps(prm, extra={"counterexample": table})
    path = tmp_path / "ce.toml"
    path.write_text(text)
    main(["replay", str(path), "--format", "json"])     # a made-up record: whether it replays does not matter here
    out = json.loads(capsys.readouterr().out)
    assert out["failing_premises"] == []
    path.write_text(text.replace('conclusions = ["hull_motion"]\n', ""))
    main(["replay", str(path), "--format", "json"])
    assert HP in json.loads(capsys.readouterr().out)["failing_premises"]
    for bad, why in (('["hull"]', "unknown conclusion 'hull'"), ("[]", "is empty"),
                     ('["robot_safety"]', "names no conclusion that the deadlock lemma attacks"), ("3", "")):
        with pytest.raises(ParamError) as exc:
            P.loads(text.replace('conclusions = ["hull_motion"]', f"conclusions = {bad}"), "bad.toml")
        assert "counterexample.conclusions" in str(exc.value) and why in str(exc.value)


def _ring(n: int) -> tuple[tuple[Fraction, Fraction, Fraction], ...]:
    """``n`` robots on a circle of radius 8 about the arena's centre (to 6 decimals), headings 0."""
    import math

    def at(v: float) -> Fraction:
        return Fraction(f"{v:.6f}")

    return tuple((at(10 + 8 * math.cos(2 * math.pi * k / n)), at(10 + 8 * math.sin(2 * math.pi * k / n)), Fraction(0))
                 for k in range(n))


def test_the_names_are_refused_where_they_cannot_narrow(capsys) -> None:
    base = crowd()
    with pytest.raises(UsageError, match="give controller='corrected'"):
        falsify_config(P.with_controller_preset(base, "paper"), lemma="deadlock", conclusions=["hull_motion"])
    with pytest.raises(UsageError, match="names no conclusion that the safety lemma attacks"):
        falsify_config(base, lemma="all", conclusions=["hull_motion"])
    with pytest.raises(UsageError, match="a sequence of names"):
        falsify_config(base, lemma="deadlock", conclusions="hull_motion")
    f = str(EXAMPLES / "corrected.toml")
    assert main(["falsify", f, "--lemma", "deadlock", "--conclusions", "hull", "--examples", "1"]) == 2
    assert "unknown conclusion 'hull'" in capsys.readouterr().err
    assert main(["falsify", f, "--conclusions", "hull_motion", "--examples", "1"]) == 2
    assert "the safety lemma attacks" in capsys.readouterr().err


def test_evaluate_checks_only_the_named_theorem() -> None:
    """The deliberately wrong controller (the worst-case certificate's frozen 3 x 3 grid, as in
    tests/test_hull.py) breaks T8 at step 1; checked for T13 alone, the first finding is T13's."""
    from tests.test_hull import _grid_file

    wrong = _grid_file("certificate")
    wrong = replace(wrong, simulation=replace(wrong.simulation, steps=100, episodes=1))
    case = Case(wrong, (), (), ("corrected.model",))
    t8 = evaluate(case, "deadlock", kernel="numpy", theorem=("hull_deadlock",)).finding
    t13 = evaluate(case, "deadlock", kernel="numpy", theorem=("hull_motion",)).finding
    assert t8 is not None and M.broken_conclusion(t8) == "hull_deadlock" and t8.step == 1
    assert t13 is not None and M.broken_conclusion(t13) == "hull_motion"
