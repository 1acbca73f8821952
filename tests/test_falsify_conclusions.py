"""``falsify --conclusions``: a corrected campaign narrowed to some of the theorems its monitors
check step by step (T8, T13, T14; T9 to T12) draws cases inside their premises only, checks only them,
and counts only their violations; the counterexample file records the names (in its fingerprint
too), and a replay decides the premises of the same conclusions."""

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
from encapverify.commands.falsify import render_text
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


def test_attacks_keeps_the_named_step_checked_theorems_of_the_lemma_in_declaration_order() -> None:
    assert theory.attacks("deadlock") == theory.ATTACKS["deadlock"]
    assert theory.attacks("deadlock", ()) == theory.ATTACKS["deadlock"]
    assert theory.attacks("deadlock", ["hull_motion"]) == ("hull_motion",)
    assert theory.attacks("deadlock", ["hull_motion", "hull_deadlock", "annulus_keep"]) == ("hull_deadlock", "hull_motion")
    assert theory.attacks("liveness", ["annulus_keep", "target_search"]) == ("target_search", "annulus_keep")
    assert set(theory.STEP_CHECKED["deadlock"]) < set(theory.ATTACKS["deadlock"])
    assert set(theory.STEP_CHECKED["liveness"]) < set(theory.ATTACKS["liveness"])
    with pytest.raises(ValueError, match="names no theorem that the liveness lemma checks step by step; it checks "
                                         "target_approach, target_search, quiet_search, annulus_keep"):
        theory.attacks("liveness", ["hull_motion"])
    with pytest.raises(ValueError, match="safety lemma checks step by step; it checks none"):
        theory.attacks("safety", ["hull_motion"])
    # conclusions without a step-by-step check: a stall, a missed target or a clearance has no
    # theorem behind it whose premises the narrowed cases meet
    for names, first in ((["deadlock"], "deadlock"), (["safety"], "robot_safety"), (["proved"], "robot_safety"),
                         (["hull_motion", "crowd_deadlock"], "crowd_deadlock")):
        with pytest.raises(ValueError, match=f"^{first}.*: not a theorem a monitor checks step by step; a campaign "
                                             "narrows to deadlock hull_deadlock, hull_motion, attract_motion; liveness target_approach"):
            theory.attacks("deadlock", names)
    with pytest.raises(ValueError, match="unknown conclusion 'hull'"):
        theory.attacks("deadlock", ["hull"])


def test_only_the_attacked_theorems_whose_premises_a_case_meets_are_checked() -> None:
    assert checks_theorem(True, "deadlock", (HP,)) == ("hull_motion", "attract_motion")
    assert checks_theorem(True, "deadlock", (), ("hull_motion",)) == ("hull_motion",)
    assert checks_theorem(True, "deadlock", (), ("hull_deadlock", "deadlock")) == ("hull_deadlock",)
    assert checks_theorem(True, "deadlock", (HP,), ("hull_deadlock",)) == ()
    assert checks_theorem(True, "liveness", (), ("target_approach",)) == ("target_approach",)
    assert checks_theorem(False, "deadlock", (), ("hull_motion",)) == ()


def test_a_stalled_episode_is_still_checked_against_the_hull_theorems() -> None:
    """The deliberately wrong controller (the worst-case certificate's frozen 3 x 3 grid of
    tests/test_hull.py) stalls for 1000 steps and breaks T8 at every step: the episode's finding is
    T8's at step 1, not the stall, which it is without the hull check."""
    from encapverify.sim import simulate
    from tests.test_hull import _grid_file

    wrong = _grid_file("certificate")
    res = simulate(wrong, episodes=1, steps=1000, seed=1, trace=True, kernel="numba")
    tr, ep = res.trace, res.episodes[0]
    assert tr is not None
    args = (wrong, tr.positions[0], int(tr.end_step[0]), tr.encapsulated_at[0], ep.update_period, ep.start_offset, 1000, 0,
            ("deadlock",))
    stall = M.check_episode(*args).findings["deadlock"]
    assert stall is not None and not M.theorems_named(stall.what) and stall.step == 1000
    t8 = M.check_episode(*args, headings=tr.headings[0], theorems=("hull_deadlock",), seed=1).findings["deadlock"]
    assert t8 is not None and M.theorems_named(t8.what) == ("hull_deadlock",) and t8.step == 1


def test_narrowed_to_t13_a_crowd_beyond_t7s_premise_meets_the_campaigns_premises(monkeypatch: pytest.MonkeyPatch) -> None:
    """30 robots of the corrected design fail T7's premise and meet T13's: a default deadlock
    campaign says its premises fail (a counterexample would be expected), one narrowed to
    ``hull_motion`` says they hold, draws cases that meet every premise it asks, checks T13 alone on
    every episode and says so."""
    base = crowd()
    kw = dict(lemma="deadlock", examples=2, shards=1, episodes=1, steps=1000, fixed=True, kernel="numba")
    wide = falsify_config(base, **kw)
    narrow = falsify_config(base, conclusions=["hull_motion"], **kw)
    assert narrow.space.named == ("hull_motion",) and wide.space.named == ()
    assert describe_space(narrow.space, ("deadlock",))["conclusions"] == {"deadlock": ["hull_motion"]}
    assert HP in violated_premises(base, corrected=True, conclusions=theory.attacks("deadlock"))
    assert violated_premises(base, corrected=True, conclusions=theory.attacks("deadlock", ["hull_motion"])) == frozenset()
    seen: list[tuple[tuple[str, ...], object]] = []
    real = search.evaluate

    def spy(case, lemma, kernel=None, kinds=M.SAFETY_KINDS, theorem=False):
        seen.append((case.failing_premises, theorem))
        return real(case, lemma, kernel, kinds, theorem)

    monkeypatch.setattr(search, "evaluate", spy)
    res = campaign(base, narrow)
    assert res.premises_hold and res.failing_premises == ()
    assert len(seen) == 2 and all(f == () and t == ("hull_motion",) for f, t in seen)
    s = res.lemmas["deadlock"]
    assert s.examples == 2 and s.t8_episodes == 2 and not s.falsified
    text = render_text(res, {})
    assert "theorem T13 (docs/theory.md) also checked at every step of 2 deadlock episodes" in text
    assert "narrowed by --conclusions to theorems checked step by step" in text and "(deadlock: hull_motion)" in text
    seen.clear()
    campaign(base, replace(wide, examples=1))
    assert seen == [((HP,), ("hull_motion", "attract_motion"))]     # the default: T7's premise fails, T13 and T14 are checked anyway


def test_a_stall_counts_only_in_a_campaign_that_is_not_narrowed(monkeypatch: pytest.MonkeyPatch) -> None:
    """R1's chain at contact across a corridor stalls for good. Narrowed to ``hull_motion`` (whose
    check the chain's end robots, reading the walls above the threshold, are outside), the campaign
    sees the stall (margin 0) and saves no counterexample; the default campaign saves one, without a
    ``conclusions`` record, its premises failing (``corrected.deadlock.corridor``)."""
    chain = P.loads(chain_text(gap=0.0), "chain.toml")
    chain = replace(chain, simulation=replace(chain.simulation, steps=1000, episodes=1))
    outcomes = {}
    for named in (("hull_motion",), ()):
        cfg = falsify_config(chain, lemma="deadlock", examples=1, shards=1, episodes=1, steps=1000, fixed=True,
                             kernel="numba", conclusions=list(named) or None)
        failing = tuple(sorted(violated_premises(chain, corrected=True, conclusions=theory.attacks("deadlock", named))))
        case = Case(chain, ("edge",), (), failing)
        monkeypatch.setattr(search, "cases", lambda base, space, episodes, case=case: st.just(case))
        outcomes[named] = campaign(chain, cfg)
    narrow, whole = outcomes[("hull_motion",)], outcomes[()]
    assert narrow.lemmas["deadlock"].best_margin == 0.0 and narrow.lemmas["deadlock"].counterexamples == ()
    assert not narrow.lemmas["deadlock"].falsified and narrow.lemmas["deadlock"].simulations_to_first is None
    assert whole.lemmas["deadlock"].falsified and "corrected.deadlock.corridor" in whole.failing_premises
    (ce,) = [sh.counterexample for sh in whole.shards if sh.counterexample is not None]
    assert not M.theorems_named(ce.finding.what) and ce.replayed
    assert "conclusions" not in dict(P.loads(ce.text, "ce.toml").counterexample or ())


def grid_counterexample(monkeypatch: pytest.MonkeyPatch, named: str) -> tuple[P.Params, cx.Counterexample]:
    """The worst-case certificate's frozen 3 x 3 grid (docs/theory.md T8's wrong rule), its premises
    taken as met, as the one case of a deadlock campaign narrowed to ``named``: the grid and the one
    counterexample saved."""
    from tests.test_hull import _grid_file

    grid = _grid_file("certificate")
    grid = replace(grid, simulation=replace(grid.simulation, steps=1000, episodes=1))
    cfg = falsify_config(grid, lemma="deadlock", examples=1, shards=1, episodes=1, steps=1000, fixed=True,
                         kernel="numba", conclusions=[named])
    case = Case(grid, ("block",), (), ())
    monkeypatch.setattr(search, "cases", lambda base, space, episodes: st.just(case))
    res = campaign(grid, cfg)
    (ce,) = [sh.counterexample for sh in res.shards if sh.counterexample is not None]
    return grid, ce


def test_a_narrowed_counterexample_records_the_names_and_replays_under_their_premises(monkeypatch: pytest.MonkeyPatch) -> None:
    """The frozen grid's case, its premises taken as met, in a campaign narrowed to
    ``hull_deadlock``: the T8 violation at step 1 is saved with ``conclusions = ["hull_deadlock"]``
    in its record and in its fingerprint, so it replays exactly, and a record edited to another
    name no longer does. Its header names the narrowed theorem."""
    _, ce = grid_counterexample(monkeypatch, "hull_deadlock")
    assert M.theorems_named(ce.finding.what) == ("hull_deadlock",) and ce.finding.step == 1 and ce.replayed
    assert "of the corrected theory's hull_deadlock, holds for this file" in ce.text
    rec = P.loads(ce.text, "ce.toml")
    assert dict(rec.counterexample or ())["conclusions"] == ("hull_deadlock",)
    assert cx.replay(rec).exact
    moved = P.loads(ce.text.replace('conclusions = ["hull_deadlock"]', 'conclusions = ["hull_motion"]'), "ce2.toml")
    assert cx.replay(moved).status == "differs"


def test_the_recorded_names_are_validated_and_decide_the_replays_premises(tmp_path, capsys) -> None:
    """A record of a campaign narrowed to ``hull_motion`` on the 30-robot crowd: replay says every
    premise holds; with the record removed it decides every deadlock conclusion's premises again and
    names T7's as failing. Bad records are refused with the key and what is valid."""
    from encapverify import tomlwrite

    base = crowd()
    table = {"lemma": "deadlock", "seed": 1, "episode": 0, "step": 50, "robots": [0],
             "what": f"{M.T13_WHAT} robot 0 ... did not move at step 50", "conclusions": ["hull_motion"]}
    prm = replace(base, swarm=replace(base.swarm, initial=_ring(base.swarm.count)), simulation=replace(base.simulation, steps=50))
    text = tomlwrite.dumps(prm, extra={"counterexample": table})
    path = tmp_path / "ce.toml"
    path.write_text(text)
    main(["replay", str(path), "--format", "json"])     # a made-up record: whether it replays does not matter here
    assert json.loads(capsys.readouterr().out)["failing_premises"] == []
    path.write_text(text.replace('conclusions = ["hull_motion"]\n', ""))
    main(["replay", str(path), "--format", "json"])
    assert HP in json.loads(capsys.readouterr().out)["failing_premises"]
    valid = "valid: hull_deadlock, hull_motion, attract_motion, target_approach, target_search, quiet_search, annulus_keep"
    for bad, why in (('["hull"]', f"hull: not a theorem the falsifier's monitors check step by step; {valid}"), ("[]", "is empty"),
                     ('["annulus_keep"]', "names no theorem that the deadlock lemma checks"),
                     ('["proved", "robot_safety"]', f"proved, robot_safety: not a theorem the falsifier's monitors check step by step; {valid}"),
                     ('["deadlock"]', "deadlock: not a theorem the falsifier's monitors check"), ("3", "")):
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
    with pytest.raises(UsageError, match="give the corrected preset"):
        falsify_config(P.with_controller_preset(base, "paper"), lemma="deadlock", conclusions=["hull_motion"])
    with pytest.raises(UsageError, match="safety lemma checks step by step; it checks none"):
        falsify_config(base, lemma="safety", conclusions=["hull_motion"])
    # --lemma all: the lemmas that check none of the names are left out
    assert falsify_config(base, lemma="all", conclusions=["hull_motion"]).lemmas == ("deadlock",)
    assert falsify_config(base, lemma="all", conclusions=["annulus_keep", "hull_motion"]).lemmas == ("deadlock", "liveness")
    with pytest.raises(UsageError, match="a sequence of names"):
        falsify_config(base, lemma="deadlock", conclusions="hull_motion")
    with pytest.raises(UsageError, match="conclusions is empty"):
        falsify_config(base, lemma="deadlock", conclusions=[])
    f = str(EXAMPLES / "corrected.toml")
    valid = "valid: hull_deadlock, hull_motion, attract_motion, target_approach, target_search, quiet_search, annulus_keep"
    for names in ("hull", "pair_deadlock", "safety", "hull_motion,,annulus_keep"):
        assert main(["falsify", f, "--lemma", "deadlock", "--conclusions", names, "--examples", "1"]) == 2
        err = capsys.readouterr().err
        assert valid in err and ("an empty name" in err if ",," in names else
                                 f"{names}: not a theorem the falsifier's monitors check step by step" in err)
    assert main(["falsify", f, "--lemma", "safety", "--conclusions", "hull_motion", "--examples", "1"]) == 2
    assert "the safety lemma checks step by step" in capsys.readouterr().err


def test_evaluate_checks_only_the_named_theorem() -> None:
    """The deliberately wrong controller (the worst-case certificate's frozen 3 x 3 grid, as in
    tests/test_hull.py) breaks T8 at step 1; checked for T13 alone, the first finding is T13's."""
    from tests.test_hull import _grid_file

    wrong = _grid_file("certificate")
    wrong = replace(wrong, simulation=replace(wrong.simulation, steps=100, episodes=1))
    case = Case(wrong, (), (), ("corrected.model",))
    t8 = evaluate(case, "deadlock", kernel="numpy", theorem=("hull_deadlock",)).finding
    t13 = evaluate(case, "deadlock", kernel="numpy", theorem=("hull_motion",)).finding
    assert t8 is not None and M.theorems_named(t8.what) == ("hull_deadlock",) and t8.step == 1
    assert t13 is not None and M.theorems_named(t13.what) == ("hull_motion",)


def test_a_theorem_finding_in_one_episode_outranks_a_stall_in_another(monkeypatch: pytest.MonkeyPatch) -> None:
    """Within one case, a T8 violation in episode 1 is the case's finding although episode 0 stalled
    first: a narrowed campaign counts only the former, so it must not be hidden by the latter."""
    from tests.test_hull import _grid_file

    stall = M.Finding("deadlock", 0, 1000, (0, 1), "from step 1 to step 1000 none of the robots moves", 0.0)
    t8 = M.Finding("deadlock", 1, 7, (2,), f"{M.HULL_WHAT} robot 2 ... did not move at step 7", 0.0)
    made = iter((stall, t8))

    def fake(params, positions, end, enc_at, period, offset, steps, episode, *args, **kwargs):
        f = next(made)
        return M.EpisodeCheck(episode, {"deadlock": 0.0}, {"deadlock": f}, False, None, True)

    monkeypatch.setattr(M, "check_episode", fake)
    wrong = _grid_file("certificate")
    wrong = replace(wrong, simulation=replace(wrong.simulation, steps=10, episodes=2))
    ev = evaluate(Case(wrong, (), (), ()), "deadlock", kernel="numpy", theorem=("hull_deadlock",))
    assert ev.finding is t8


def test_a_narrowed_deadlock_campaign_takes_runs_shorter_than_a_stall(capsys, monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    """A stall of 1000 steps is a deadlock only for a campaign that counts it: narrowed to T13, a
    deadlock campaign of 300 steps is accepted, draws runs shorter than its budget too (as a
    safety campaign does), and checks them; without the names it is refused, naming --steps, and
    ``all`` leaves deadlock out."""
    base = P.load(EXAMPLES / "corrected.toml")
    kw = dict(lemma="deadlock", examples=1, shards=1, episodes=1, steps=300, fixed=True, kernel="numba")
    narrow = falsify_config(base, conclusions=["hull_motion"], **kw)
    assert narrow.lemmas == ("deadlock",) and narrow.space.steps == 300
    with pytest.raises(UsageError, match="a deadlock is a stall of 1000"):
        falsify_config(base, **kw)
    assert falsify_config(base, **{**kw, "lemma": "all"}).lemmas == ("safety", "liveness")
    assert falsify_config(base, conclusions=["hull_motion"], **{**kw, "lemma": "all"}).lemmas == ("deadlock",)
    f = str(EXAMPLES / "corrected.toml")
    assert main(["falsify", f, "--lemma", "deadlock", "--steps", "300", "--examples", "1"]) == 2
    assert "--steps 300: a deadlock is a stall of 1000" in capsys.readouterr().err
    assert main(["falsify", f, "--lemma", "deadlock", "--steps", "300", "--examples", "1", "--shards", "1",
                 "--conclusions", "hull_motion", "--out", str(tmp_path), "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["lemmas"]["deadlock"]["t8_episodes"] == 2
    steps: list[int] = []
    real = search.evaluate

    def spy(case, lemma, kernel=None, kinds=M.SAFETY_KINDS, theorem=False):
        steps.append(case.params.simulation.steps)
        return real(case, lemma, kernel, kinds, theorem)

    monkeypatch.setattr(search, "evaluate", spy)
    res = campaign(base, replace(narrow, examples=6))
    s = res.lemmas["deadlock"]
    assert s.examples == 6 and s.t8_episodes == 6 and not s.falsified
    assert all(1 <= x <= 300 for x in steps) and min(steps) < 300
