"""An independent evaluator of the checker's formula trees, in mpmath."""

from __future__ import annotations

import mpmath


def mp_eval(tree: tuple, env: dict[str, mpmath.mpf]) -> mpmath.mpf:
    """Evaluate a cache tree with mpmath, following the documented node set only."""
    tag = tree[0]
    if tag == "sym":
        return env[tree[1]]
    if tag == "rat":
        return mpmath.mpf(tree[1]) / tree[2]
    if tag == "pi":
        return +mpmath.pi
    if tag == "add":
        return mpmath.fsum(mp_eval(t, env) for t in tree[1:])
    if tag == "mul":
        return mpmath.fprod(mp_eval(t, env) for t in tree[1:])
    if tag == "pow":
        return mp_eval(tree[1], env) ** tree[2]
    if tag == "sqrt":
        return mpmath.sqrt(mp_eval(tree[1], env))
    if tag == "acos":
        return mpmath.acos(mp_eval(tree[1], env))
    raise AssertionError(f"node {tag!r} is not in the documented tree format")
