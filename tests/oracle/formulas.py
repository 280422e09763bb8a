"""The oracle's formula evaluator: a fold over the syntax tree with
integers as integers (no bits, no BDDs, no z3), so that the oracle shares
no code with the solver or the checker that it judges."""
from __future__ import annotations

import itertools

from gr1kit.logic.ast import (And, Arith, Compare, Const, Iff, Implies, Not, Num, Or,
                              Var, Xor, fold)

__all__ = ["evaluate", "domain", "holds", "valuations"]


def evaluate(f, cur: dict, nxt: dict | None = None):
    """Return the value of formula/term ``f``; ``cur``/``nxt`` map names to values."""
    nxt = nxt or {}

    def combine(node, kids):
        if isinstance(node, Const):
            return node.value
        if isinstance(node, Var):
            return (nxt if node.primed else cur)[node.name]
        if isinstance(node, Num):
            return node.value
        if isinstance(node, Not):
            return not kids[0]
        if isinstance(node, And):
            return all(kids)
        if isinstance(node, Or):
            return any(kids)
        if isinstance(node, Xor):
            return bool(kids[0]) != bool(kids[1])
        if isinstance(node, Implies):
            return (not kids[0]) or bool(kids[1])
        if isinstance(node, Iff):
            return bool(kids[0]) == bool(kids[1])
        if isinstance(node, Arith):
            return kids[0] + kids[1] if node.op == "+" else kids[0] - kids[1]
        if isinstance(node, Compare):
            a, b = kids
            return {"=": a == b, "!=": a != b, "<": a < b, "<=": a <= b,
                    ">": a > b, ">=": a >= b}[node.op]
        raise TypeError(node)

    return fold(f, combine)


def domain(v) -> list:
    """Return the values of variable ``v``."""
    return [False, True] if v.is_bool else list(range(v.lo, v.hi + 1))


def holds(conjuncts, cur, nxt=None) -> bool:
    """Return whether every conjunct holds on ``cur`` (and ``nxt``)."""
    return all(evaluate(c.formula, cur, nxt) for c in conjuncts)


def valuations(variables) -> list:
    """Return every valuation of ``variables`` as a dict, in ``itertools.product`` order."""
    names = [v.name for v in variables]
    return [dict(zip(names, values))
            for values in itertools.product(*[domain(v) for v in variables])]
