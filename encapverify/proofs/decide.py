"""Deciding an obligation: z3 on its script, every `sat` model re-checked exactly, and the
witnesses of refuted obligations evaluated."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from encapverify.proofs.catalogue import BY_ID, Obligation
from encapverify.proofs.evaluation import EvalError, holds_at, model_values, show_value
from encapverify.proofs.smt import Answer, ScriptBlock, run_z3, split_script

# --------------------------------------------------------------------------------------
# Deciding


@dataclass(frozen=True)
class BlockResult:
    label: str
    status: str  # proved | refuted | unknown
    counterexample: dict[str, str] | None = None
    detail: str = ""


@dataclass(frozen=True)
class Result:
    """The decision of one obligation (docs/interface.md section 7)."""

    id: str
    paper: str
    status: str  # proved | refuted | unknown
    counterexample: dict[str, Any] | None
    seconds: float
    blocks: tuple[BlockResult, ...] = ()
    detail: str = ""
    category: str | None = None  # the obligation's category; None for a file the package does not know

    def as_json(self) -> dict[str, Any]:
        return {"id": self.id, "paper": self.paper, "category": self.category, "status": self.status,
                "counterexample": self.counterexample, "seconds": round(self.seconds, 3)}


def _complete(block: ScriptBlock, values: dict[str, Any]) -> dict[str, Any]:
    """Variables z3 left out of a model are unconstrained: give them 0."""
    import sympy as sp

    out = dict(values)
    for d in block.decls:
        out.setdefault(d, sp.Integer(0))
    for f in block.funs:
        out.setdefault(f, lambda *a: sp.Integer(0))
    return out


def recheck(block: ScriptBlock, model: Iterable[Any]) -> tuple[bool, dict[str, str], str]:
    """Evaluate a sat answer's model exactly against the block's own assertions."""
    try:
        values = _complete(block, model_values(model))
    except EvalError as exc:
        return False, {}, f"model not understood: {exc}"
    ok, why = holds_at(block, values)
    shown = {k: show_value(v) for k, v in values.items() if k in block.decls}
    return ok, shown, why


def decide_text(text: str, timeout: float = 60.0) -> tuple[str, dict[str, Any] | None, tuple[BlockResult, ...], str]:
    """Decide every block of an SMT-LIB script and combine: refuted if any block is refuted
    (with an exactly re-checked model), proved if every block is unsat, unknown otherwise."""
    blocks = split_script(text)
    answers, timed_out = run_z3(text, timeout)
    results = []
    for i, blk in enumerate(blocks):
        ans = answers[i] if i < len(answers) else Answer("timeout" if timed_out else "error")
        if ans.status == "unsat":
            results.append(BlockResult(blk.label, "proved"))
        elif ans.status == "sat":
            ok, shown, why = recheck(blk, ans.model)
            if ok:
                results.append(BlockResult(blk.label, "refuted", shown))
            else:
                results.append(BlockResult(blk.label, "unknown", shown, f"z3's model fails the exact re-check: {why}"))
        else:
            results.append(BlockResult(blk.label, "unknown", None, f"z3 answered {ans.status}"))
    refuted = [b for b in results if b.status == "refuted"]
    if refuted:
        first = refuted[0]
        cx: dict[str, Any] = dict(first.counterexample or {})
        if first.label:
            cx = {"block": first.label, **cx}
        return "refuted", cx, tuple(results), ""
    if results and all(b.status == "proved" for b in results):
        return "proved", None, tuple(results), ""
    detail = "; ".join(f"{b.label or 'block'}: {b.detail}" for b in results if b.status == "unknown")
    return "unknown", None, tuple(results), detail or "no answer"


def decide(ob: Obligation, text: str | None = None, timeout: float = 60.0) -> Result:
    """Decide one obligation from its SMT-LIB text (generated when not given)."""
    import time

    text = ob.smt2() if text is None else text
    t0 = time.monotonic()
    status, cx, blocks, detail = decide_text(text, timeout)
    category = ob.category if BY_ID.get(ob.id) is ob else None
    return Result(ob.id, ob.paper, status, cx, time.monotonic() - t0, blocks, detail, category)


def witness_values(ob: Obligation) -> tuple[str, dict[str, Any]]:
    """The witness's block label and its values, restricted to that block's variables."""
    if ob.witness is None:
        return "", {}
    values = ob.witness()
    label = str(values.pop("block", ""))
    blocks = split_script(ob.smt2())
    blk = next((b for b in blocks if b.label == label), blocks[0])
    names = set(blk.decls) | set(blk.funs)
    return label, {k: v for k, v in values.items() if k in names}


def check_witness(ob: Obligation) -> tuple[bool, str]:
    """Whether the obligation's exact counterexample satisfies its hypotheses and violates its
    claim (every assertion of the block named by the witness, or the first)."""
    if ob.witness is None:
        return False, "no witness"
    values = ob.witness()
    label = str(values.pop("block", ""))
    blocks = split_script(ob.smt2())
    blk = next((b for b in blocks if b.label == label), blocks[0])
    return holds_at(blk, values)
