"""Proof obligations: the geometric claims of Sec. IV-V as SMT-LIB 2, decided by z3 (Lemmas V.1-V.5).

Each obligation is one claim with its paper reference, its category (:data:`CATEGORIES`: the paper
states it, its proofs rely on it, the algorithm needs it while the paper is silent, a stronger
reading kept as a remark, or the project's own corrected statement or tightness result), its
quantifiers in words and its encoding: hypotheses plus the NEGATION of the claim, so `unsat`
proves it and `sat` refutes it. A refuted obligation quotes the paper's words it tests and names
what would go wrong (:data:`SEVERITIES`).

Obligations are written with :class:`Term`, a tiny builder whose text is SMT-LIB 2. A file is
decided by the z3 executable (or z3's own SMT-LIB front end when the executable is missing) in a
subprocess, so the wall-clock limit is ours. Every ``sat`` answer is re-checked: the file's
assertions are evaluated at the model with exact rationals and real algebraic numbers (sympy),
never with z3's arithmetic, because nlsat has had soundness bugs.

One module per concern, every name re-exported here: :mod:`.terms` (the term builder and
blocks), :mod:`.smt` (s-expressions, running z3), :mod:`.evaluation` (the exact re-check),
:mod:`.paper_claims` and :mod:`.corrected_claims` (the encodings), :mod:`.catalogue` (the
obligations with their prose), :mod:`.decide` (deciding one) and :mod:`.artefacts` (the files of
``proofs/``; ``python -m encapverify.proofs --write | --check``).
"""

from __future__ import annotations

from encapverify.proofs.artefacts import (
    FAMILY,
    artefacts,
    comparable,
    default_dir,
    index_markdown,
    main,
    markdown,
    stale_files,
    status_json,
)
from encapverify.proofs.catalogue import (
    AGAINST_THE_PAPER,
    BY_ID,
    CATEGORIES,
    OBLIGATIONS,
    SEVERITIES,
    STATUSES,
    Obligation,
)
from encapverify.proofs.decide import (
    BlockResult,
    Result,
    check_witness,
    decide,
    decide_text,
    recheck,
    witness_values,
)
from encapverify.proofs.evaluation import (
    EvalError,
    evaluate,
    holds_at,
    model_values,
    show_value,
    sign,
)
from encapverify.proofs.paper_claims import cos_pi_over
from encapverify.proofs.smt import (
    Answer,
    ScriptBlock,
    parse_answers,
    parse_sexprs,
    run_z3,
    split_script,
    z3_executable,
)
from encapverify.proofs.terms import (
    And,
    Block,
    Iff,
    Implies,
    Not,
    Number,
    Or,
    Term,
    eq,
    lift,
    num,
    poly,
    script,
)

__all__ = [
    "Number",
    "Term",
    "num",
    "lift",
    "eq",
    "And",
    "Or",
    "Not",
    "Implies",
    "Iff",
    "poly",
    "Block",
    "script",
    "parse_sexprs",
    "ScriptBlock",
    "split_script",
    "Answer",
    "z3_executable",
    "run_z3",
    "parse_answers",
    "EvalError",
    "model_values",
    "sign",
    "evaluate",
    "holds_at",
    "show_value",
    "cos_pi_over",
    "CATEGORIES",
    "AGAINST_THE_PAPER",
    "STATUSES",
    "SEVERITIES",
    "Obligation",
    "OBLIGATIONS",
    "BY_ID",
    "BlockResult",
    "Result",
    "recheck",
    "decide_text",
    "decide",
    "witness_values",
    "check_witness",
    "FAMILY",
    "markdown",
    "status_json",
    "index_markdown",
    "artefacts",
    "default_dir",
    "comparable",
    "stale_files",
    "main",
]
