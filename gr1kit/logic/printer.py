"""Print formulas in the infix language, with the fewest parentheses.

Guaranteed: ``parse_formula(to_text(f)) == f`` for every formula built with
the flattening constructors (:func:`~gr1kit.logic.ast.conj`,
:func:`~gr1kit.logic.ast.disj`), which is what the parsers produce.
"""
from __future__ import annotations

from .ast import (And, Arith, Compare, Const, Iff, Implies, Not, Num, Or,
                  Temporal, Var, Xor, fold)

__all__ = ["to_text"]

# Binding strength of each construct; must match grammar.lark.
_IFF, _IMP, _XOR, _OR, _AND, _UNTIL, _UNARY, _CMP, _SUM, _NEG, _ATOM = range(1, 12)


def _wrap(part, need):
    text, level = part
    return text if level >= need else f"({text})"


def to_text(f) -> str:
    """Return the infix text of formula or term ``f``.

    Examples
    --------
    >>> from gr1kit.logic.parser import parse_formula
    >>> to_text(parse_formula("(a | b) & !X(c)"))
    "(a | b) & !c'"
    """

    def combine(node, kids):
        if isinstance(node, Const):
            return ("true" if node.value else "false"), _ATOM
        if isinstance(node, Var):
            return node.name + ("'" if node.primed else ""), _ATOM
        if isinstance(node, Num):
            return (str(node.value), _ATOM) if node.value >= 0 else (str(node.value), _NEG)
        if isinstance(node, Not):
            return "!" + _wrap(kids[0], _UNARY), _UNARY
        if isinstance(node, And):
            return " & ".join(_wrap(k, _UNTIL) for k in kids), _AND
        if isinstance(node, Or):
            return " | ".join(_wrap(k, _AND) for k in kids), _OR
        if isinstance(node, Xor):
            return f"{_wrap(kids[0], _XOR)} ^ {_wrap(kids[1], _OR)}", _XOR
        if isinstance(node, Implies):
            return f"{_wrap(kids[0], _XOR)} -> {_wrap(kids[1], _IMP)}", _IMP
        if isinstance(node, Iff):
            return f"{_wrap(kids[0], _IFF)} <-> {_wrap(kids[1], _IMP)}", _IFF
        if isinstance(node, Compare):
            return f"{_wrap(kids[0], _SUM)} {node.op} {_wrap(kids[1], _SUM)}", _CMP
        if isinstance(node, Arith):
            return f"{_wrap(kids[0], _SUM)} {node.op} {_wrap(kids[1], _NEG)}", _SUM
        if isinstance(node, Temporal):
            if node.op in ("U", "W"):
                return f"{_wrap(kids[0], _UNARY)} {node.op} {_wrap(kids[1], _UNARY)}", _UNTIL
            return f"{node.op} {_wrap(kids[0], _UNARY)}", _UNARY
        raise TypeError(f"not a formula node: {node!r}")

    return fold(f, combine)[0]
