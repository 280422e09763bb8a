"""The value of a formula on a state or a transition (integers as integers).

For the explorer's bookkeeping (which goal a step met); the z3 checker
decides its own truth values (:mod:`gr1kit.check`) and never uses this.
"""
from __future__ import annotations

from .ast import And, Arith, Compare, Const, Iff, Implies, Not, Num, Or, Var, Xor, fold

__all__ = ["evaluate"]

_COMPARE = {"=": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
            "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b}


def evaluate(f, cur: dict, nxt: dict | None = None):
    """The value of formula or term ``f``: unprimed variables from ``cur``,
    primed ones from ``nxt``.

    Raises
    ------
    KeyError
        A variable without a value.
    TypeError
        A temporal operator (not a state or transition formula).

    Examples
    --------
    >>> from gr1kit.logic import parse_formula
    >>> evaluate(parse_formula("a -> n' = n + 1"), {"a": True, "n": 2}, {"n": 3})
    True
    """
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
            return _COMPARE[node.op](kids[0], kids[1])
        raise TypeError(f"not a state or transition formula: {node!r}")

    return fold(f, combine)
