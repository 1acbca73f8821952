"""``encapverify falsify FILE``: search the simulator for runs that break Lemmas V.2, V.3, V.5.

docs/interface.md section 5. Exit 0 when nothing was falsified within the budget, 1 when a
counterexample was found, replayed and saved, 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path
from typing import Any, TextIO

from encapverify.commands import _args
from encapverify.errors import ParamError, UsageError

LEMMA_CHOICES = ("safety", "deadlock", "liveness", "all")


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help="parameter file (TOML)")
    p.add_argument("--lemma", choices=LEMMA_CHOICES, default="all", help="which lemma's conclusion to attack (default: all)")
    p.add_argument("--examples", type=_args.count, metavar="N",
                   help="cases per lemma, split over the shards (default: 20 unless --budget is given)")
    p.add_argument("--budget", type=_args.seconds, metavar="SECONDS", help="wall-clock budget for the whole campaign")
    p.add_argument("--out", default="counterexamples", metavar="DIR", help="where counterexample files go (default: counterexamples)")
    p.add_argument("--format", choices=("text", "json"), default="text", help="output format (default: text)")
    p.add_argument("--seed", type=_args.seed, metavar="S", help="campaign seed (default: simulation.seed); same seed, same campaign")
    p.add_argument("--shards", type=_args.count, default=4, metavar="K",
                   help="independent searches per lemma (default: 4); results do not depend on --workers")
    p.add_argument("--episodes", type=_args.count, default=2, metavar="E", help="episodes simulated per case (default: 2)")
    p.add_argument("--steps", type=_args.count, metavar="T", help="step budget of a run (default: simulation.steps)")
    p.add_argument("--explore", action="store_true", help="draw parameters across the whole feasible region, not only around the file's values")
    p.add_argument("--fixed", action="store_true", help="keep the file's parameters; vary only initial states, seeds and schedules")
    p.add_argument("--async", dest="schedules", action="store_true",
                   help="also draw asynchronous schedules (update periods from {1,2,3,4}, start offsets from {0..5})")
    p.add_argument("--kind", type=_args.safety_kinds, default=None, metavar="KINDS",
                   help="safety: which clearances to attack, a comma-separated subset of robot,target,boundary "
                        "(default: all three); a search then goes on past violations of the others")
    p.add_argument("--kernel", choices=("auto", "numba", "numpy"), default=None, help="simulator implementation (default: auto)")
    _args.add_controller(p)
    _args.add_conclusions(p, _args.step_checked_names,
                          "corrected preset: attack only these theorems of docs/theory.md that the monitors check step "
                          "by step (comma-separated: hull_deadlock, hull_motion, attract_motion for deadlock; target_approach, "
                          "target_search, quiet_search, annulus_keep, crowd_approach for liveness), leaving out a lemma that checks "
                          "none: of the corrected premises cases need meet only theirs, only they are checked and only "
                          "their violations count, so a theorem is attacked where the other conclusions' premises fail "
                          "(default: every conclusion each lemma attacks)")
    _args.add_cluster(p, "the shards")


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    _args.tell_compiles(err)
    from encapverify.api import falsify_config
    from encapverify.falsifier import campaign
    from encapverify.falsifier.monitors import DEADLOCK_HOLD, SAFETY_KINDS, deadlock_too_short
    from encapverify.outputs import check_output_dir
    from encapverify.params import key_line, load

    base = _args.controller_params(load(args.file), args, err)
    if args.explore and args.fixed:
        raise UsageError("--explore and --fixed contradict each other; give one of them")
    if args.kind is not None and args.lemma not in ("safety", "all"):
        raise UsageError(f"--kind {','.join(args.kind)}: it chooses the clearances a safety campaign attacks, and --lemma {args.lemma} "
                         "attacks none; leave --kind out, or give --lemma safety or all")
    steps = args.steps or base.simulation.steps
    named = _args.conclusions_given(args)
    if steps < DEADLOCK_HOLD and args.lemma == "deadlock" and not named:  # refused here with the option or the file's line
        why = deadlock_too_short(steps)
        if args.steps is not None:
            raise UsageError(f"--steps {args.steps}: {why}; give --steps {DEADLOCK_HOLD} or more")
        raise ParamError(args.file, "simulation.steps", f"{steps}: {why}; raise it to {DEADLOCK_HOLD} or more, "
                         f"or give --steps {DEADLOCK_HOLD}", key_line(Path(args.file).read_text(), "simulation.steps"))
    config = falsify_config(base, lemma=args.lemma, budget=args.budget, seed=args.seed, shards=args.shards,
                            examples=args.examples if args.examples is not None else (None if args.budget is not None else 20),
                            episodes=args.episodes, steps=args.steps, explore=args.explore, fixed=args.fixed,
                            schedules=args.schedules, kinds=args.kind if args.kind is not None else SAFETY_KINDS,
                            kernel=args.kernel,
                            conclusions=named)
    lemmas = config.lemmas
    if args.lemma == "all" and "deadlock" not in lemmas and steps < DEADLOCK_HOLD and not named:  # falsify_config left it out
        err.write(f"warning: {deadlock_too_short(steps)}: this campaign does not attack deadlock (Lemma V.3)\n")
    check_output_dir(args.out, names=file_names(base.name, lemmas, args.shards), option="--out", inputs=(args.file,))
    from encapverify.commands._progress import bar

    best: dict[str, float] = {}
    falsified: set[str] = set()

    def shard_done(r: Any, b: Any) -> None:
        best[r.lemma] = min(best.get(r.lemma, math.inf), r.best_margin)
        if r.counterexample is not None and r.counterexample.refutes:
            falsified.add(r.lemma)
        b.advance(1, "best margin so far: " + ", ".join(
            f"{k} {'falsified' if k in falsified else f'{v:+.4g}'}" for k, v in best.items()))

    with _args.dask_client(args) as client, bar(err, "falsifying", len(lemmas) * args.shards, "shards") as b:
        result = campaign(base, config, client=client, progress=lambda r: shard_done(r, b))
    paths = save(result, args.out)
    payload = result.to_json()
    for entry in payload["lemmas"].values():
        for key in ("counterexamples", "evidence"):
            if key in entry:
                entry[key] = [paths[name] for name in entry[key]]
    if args.format == "json":
        json.dump(payload, out, indent=1, allow_nan=False)
        out.write("\n")
    else:
        out.write(render_text(result, paths))
    if result.falsified:
        return 1
    # a lemma asked for that drew no case at all: the campaign says nothing about it
    return 3 if any(s.examples == 0 for s in result.lemmas.values()) else 0


def file_names(name: str, lemmas: Any, shards: int) -> list[str]:
    """The names of every file a campaign may write into ``--out``: ``NAME.LEMMA.SHARD.toml``."""
    return [f"{name}.{lemma}.{shard}.toml" for lemma in lemmas for shard in range(shards)]


def save(result: Any, directory: str) -> dict[str, str]:
    """Write every counterexample of a campaign into the directory of outputs ``directory``
    (created when there is one to write; :mod:`encapverify.outputs`: atomically, listed in its
    manifest, never over a file encapverify did not write there); returns name -> path."""
    from encapverify.outputs import write_in

    paths: dict[str, str] = {}
    for ce in (s.counterexample for s in result.shards if s.counterexample is not None):
        write_in(directory, ce.name + ".toml", ce.text, option="--out")
        paths[ce.name] = os.path.join(directory, ce.name + ".toml")
    return paths


def _margin(x: float | None) -> str:
    return "-" if x is None else f"{x:+.5f}"


def _labels(space: Any, lemma: str) -> str:
    """The theorems (``theorems T8, T13 and T14``) that a campaign in ``space`` checks step by step for ``lemma``:
    those of its monitors among the conclusions it attacks (``--conclusions`` narrows them)."""
    from encapverify.falsifier.monitors import WHAT_OF
    from encapverify.theory import STEP_CHECKED, attacks

    mine = [WHAT_OF[c].split(" ", 1)[0] for c in STEP_CHECKED[lemma] if c in attacks(lemma, space.named)]
    return "theorems " + ", ".join(mine[:-1]) + " and " + mine[-1] if len(mine) > 1 else "theorem " + "".join(mine)


def render_text(result: Any, paths: dict[str, str]) -> str:
    """The campaign summary: per lemma, ARCH-COMP style, then what each counterexample shows."""
    from encapverify.falsifier.monitors import DEADLOCK_HOLD, PAPER
    from encapverify.falsifier.strategies import FORMATIONS, describe_space

    c = result.config
    space = describe_space(c.space, c.lemmas)
    lines = [f"falsify {result.path}: seed {c.seed}, {c.shards} shards x {len(c.lemmas)} lemmas, "
             f"{c.episodes} episodes per case, {space['steps']} steps, {result.seconds:.1f} s on {result.workers} worker(s)"]
    bound = ("the paper's premises and those of the corrected conclusions each lemma attacks"
             + (" (narrowed by --conclusions to theorems checked step by step: only their violations count; "
                "the lemmas' own monitors only guide the search)" if c.space.named else "") + " ("
             + "; ".join(f"{lemma}: {', '.join(ids)}" for lemma, ids in space["conclusions"].items()) + ")"
             if c.space.corrected else "the paper's premises")
    if not result.premises_hold:
        bound += " that this file meets"
    lines.append(f"search space: parameters {space['region']}, inside {bound}; "
                 f"schedules {space['schedules']}; noise "
                 + ("as the file sets it (the lemmas assume noiseless sensors)" if result.noise else "off"))
    if "safety" in c.lemmas and tuple(c.kinds) != ("robot", "target", "boundary"):
        lines.append("safety clearances attacked: " + ", ".join(c.kinds) + " (the others are not monitored)")
    against = "the corrected theory" if c.space.corrected else "the paper"
    if result.premises_hold:
        lines.append("premises: every check holds" + (" (the paper's, and the corrected theory's that the lemmas' "
                                                       "conclusions declare: the corrected preset's cases meet both)"
                                                       if c.space.corrected else "")
                     + f", so a counterexample below is a finding against {against}")
    else:
        verb = "fails" if len(result.failing_premises) == 1 else "fail"
        lines.append("premises: " + ", ".join(result.failing_premises) + f" {verb} for this file, so counterexamples are "
                     f"expected here and are not findings against {against}")
    starved = sorted({s.lemma for s in result.shards if s.stopped == "unsatisfiable"})
    if starved:
        if c.space.explore:
            hint = ("no design that --explore draws for this file meets every premise the file meets; `encapverify check"
                    + (" --theory corrected" if c.space.corrected else "") + "` on the file says which premise binds")
        elif c.space.perturb:
            hint = "the region around the file's values may be too thin: try --explore or --fixed"
        else:
            hint = "no start the search draws fits the file's arena and clearances: try fewer robots or a larger arena"
        few = {lemma: result.lemmas[lemma].examples for lemma in starved if lemma in result.lemmas and result.lemmas[lemma].examples}
        none = [lemma for lemma in starved if lemma not in few]
        if none:
            lines.append("warning: no case inside the accepted region could be drawn for " + ", ".join(none)
                         + f" ({hint}); the campaign is no evidence for " + ("it" if len(none) == 1 else "them"))
        for lemma, n in few.items():
            stopped = sum(1 for sh in result.shards if sh.lemma == lemma and sh.stopped == "unsatisfiable")
            lines.append(f"warning: only {n} case{'s' if n != 1 else ''} could be drawn for {lemma}: {stopped} of its shards "
                         f"found none inside the accepted region ({hint}); weigh the campaign by its {n}, not by its budget")
    unchecked = [lemma for lemma, st in result.lemmas.items() if st.examples == 0 and lemma not in starved]
    if unchecked:
        lines.append("warning: the budget ran out before any case of " + ", ".join(unchecked) + " was checked; the campaign "
                     "is no evidence for " + ("it" if len(unchecked) == 1 else "them") + " (give a larger --budget, or "
                     "fewer lemmas)")
    lines.append("")
    head = f"{'lemma':<10} {'paper':<10} {'examples':>8} {'sims':>6} {'falsified':>10} {'sims to 1st':>11} {'best margin':>12}"
    lines.append(head)
    lines.append("-" * len(head))
    for lemma, s in result.lemmas.items():
        fals = "yes" if s.falsified else ("no*" if lemma == "liveness" else "no")
        first = "-" if s.simulations_to_first is None else str(s.simulations_to_first)
        lines.append(f"{lemma:<10} {PAPER[lemma]:<10} {s.examples:>8} {s.simulations:>6} {fals:>10} {first:>11} {_margin(s.best_margin):>12}")
    lines.append("")
    for lemma, s in result.lemmas.items():
        if s.examples:
            drawn = ", ".join(f"{k} {n}" for k, n in zip(FORMATIONS, s.starts, strict=True))
            lines.append(f"starts of the {lemma} examples: {drawn}; up to {s.largest_swarm} robots")
            if lemma == "deadlock" and s.t8_episodes:
                lines.append(f"{_labels(c.space, lemma)} (docs/theory.md) also checked at every step of "
                             f"{s.t8_episodes} deadlock episodes")
            if lemma == "liveness" and s.t9_t10_episodes:
                lines.append(f"{_labels(c.space, lemma)} (docs/theory.md) also checked at every decision of "
                             f"{s.t9_t10_episodes} liveness episodes"
                             + (f"; broken in {', '.join(s.theorem_counterexamples)}" if s.theorem_counterexamples else ""))
    lines.append("best margin: safety, smallest clearance minus r_s^safe (file units); deadlock, smallest share of "
                 "unfinished robots that moved at their latest update (0 without a deadlock: a stall shorter than "
                 f"{DEADLOCK_HOLD} steps); liveness, share of the step budget left (negative: targets missed)"
                 + ("; under --conclusions these guide the search and are no finding (a named theorem's violation "
                    "is a counterexample, listed below)" if c.space.named else ""))
    if "liveness" in result.lemmas:
        s = result.lemmas["liveness"]
        if s.runs:
            lo, hi = s.ci95
            lines.append(f"* liveness cannot be refuted by a finite run: {s.failures} of {s.runs} runs missed a target within "
                         f"{space['steps']} steps, failure rate {100 * s.failures / s.runs:.1f} % "
                         f"(95 % Wilson interval {100 * lo:.1f} %-{100 * hi:.1f} %); evidence, not proof"
                         + (" (and, under --conclusions, not about the corrected theory's liveness: its premises "
                            "were not asked of the cases)" if c.space.named else ""))
    for shard in result.shards:
        ce = shard.counterexample
        if ce is None:
            continue
        kind = "evidence" if ce.lemma == "liveness" and not ce.refutes else "counterexample"
        lines.append("")
        lines.append(f"{kind} ({PAPER[ce.lemma]}, shard {shard.shard}): {paths.get(ce.name, ce.name)}")
        lines.append(f"  {ce.finding.what}")
        lines.append(f"  case: {ce.description}")
        lines.append(f"  episode {ce.finding.episode}, step {ce.finding.step}; "
                     + ("replays exactly" if ce.replayed else "DID NOT REPLAY EXACTLY (simulator not deterministic?)"))
    return "\n".join(lines) + "\n"
