"""S-expressions of SMT-LIB 2 scripts, and running z3 on them in a subprocess (the executable, or
z3's own SMT-LIB front end when it is missing), so the wall-clock limit is ours."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

# --------------------------------------------------------------------------------------
# S-expressions


_TOKEN = re.compile(r"\s*(?:(;[^\n]*)|(\()|(\))|(\"(?:[^\"]|\"\")*\")|(\|[^|]*\|)|([^\s()\";|]+))")


def parse_sexprs(text: str) -> list[Any]:
    """S-expressions of a script or solver output (comments dropped; ``; block:`` kept)."""
    stack: list[list[Any]] = [[]]
    pos = 0
    while True:
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            break
        pos = m.end()
        comment, lp, rp, string, quoted, atom = m.groups()
        if comment is not None:
            if comment.startswith("; block:") and len(stack) == 1:
                stack[0].append(("block", comment[len("; block:"):].strip()))
            continue
        if lp:
            stack.append([])
        elif rp:
            if len(stack) == 1:
                raise ValueError("unbalanced ')'")
            done = stack.pop()
            stack[-1].append(done)
        elif string is not None:
            stack[-1].append(("str", string[1:-1]))
        elif quoted is not None:
            stack[-1].append(quoted[1:-1])
        else:
            stack[-1].append(atom)
    if len(stack) != 1:
        raise ValueError("unbalanced '('")
    return stack[0]


@dataclass(frozen=True)
class ScriptBlock:
    """One check-sat of a script: its label, declarations and assertions."""

    label: str
    decls: tuple[str, ...]
    funs: tuple[str, ...]
    asserts: tuple[Any, ...]


def split_script(text: str) -> list[ScriptBlock]:
    blocks: list[ScriptBlock] = []
    label = ""
    decls: list[str] = []
    funs: list[str] = []
    asserts: list[Any] = []
    for cmd in parse_sexprs(text):
        if isinstance(cmd, tuple) and cmd[0] == "block":
            label = cmd[1]
            continue
        if not isinstance(cmd, list) or not cmd:
            continue
        head = cmd[0]
        if head == "declare-fun":
            (funs if cmd[2] else decls).append(cmd[1])
        elif head == "declare-const":
            decls.append(cmd[1])
        elif head == "assert":
            asserts.append(cmd[1])
        elif head == "check-sat":
            blocks.append(ScriptBlock(label, tuple(decls), tuple(funs), tuple(asserts)))
        elif head == "reset":
            label, decls, funs, asserts = "", [], [], []
    return blocks


# --------------------------------------------------------------------------------------
# Running z3


@dataclass(frozen=True)
class Answer:
    """z3's answer to one check-sat, with its model (raw s-expressions) when sat."""

    status: str  # sat | unsat | unknown | timeout | error
    model: tuple[Any, ...] = ()
    detail: str = ""


def z3_executable() -> str | None:
    cand = Path(sys.executable).parent / "z3"
    if cand.exists():
        return str(cand)
    return shutil.which("z3")


_PY_RUNNER = (
    "import sys, z3\n"
    "text = sys.stdin.read()\n"
    "try:\n"
    "    out = z3.Z3_eval_smtlib2_string(z3.main_ctx().ref(), text)\n"
    "except z3.Z3Exception as exc:\n"
    "    out = exc.value.decode() if isinstance(exc.value, bytes) else str(exc.value)\n"
    "sys.stdout.write(out if isinstance(out, str) else out.decode())\n"
)


def run_z3(text: str, timeout: float) -> tuple[list[Answer], bool]:
    """Decide every check-sat of ``text``; returns the answers and whether time ran out."""
    exe = z3_executable()
    cmd = [exe, "-in", "-smt2"] if exe else [sys.executable, "-c", _PY_RUNNER]
    try:
        proc = subprocess.run(cmd, input=text, capture_output=True, text=True, timeout=timeout)
        out, timed_out = proc.stdout, False
    except subprocess.TimeoutExpired as exc:
        raw = exc.stdout or ""
        out = raw.decode() if isinstance(raw, bytes) else raw
        timed_out = True
    return parse_answers(out), timed_out


def parse_answers(out: str) -> list[Answer]:
    answers: list[Answer] = []
    for item in parse_sexprs(out):
        if item in ("sat", "unsat", "unknown"):
            answers.append(Answer(item))
        elif isinstance(item, list) and answers and answers[-1].status == "sat" and not answers[-1].model:
            if item and item[0] == "error":
                continue
            body = item[1:] if item and item[0] == "model" else item
            answers[-1] = Answer("sat", tuple(body))
    return answers
