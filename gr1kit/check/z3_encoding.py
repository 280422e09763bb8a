"""Specification formulas as z3 expressions: the checker's own encoding.

Two encodings of the same formulas, both built here from the parsed AST
(:mod:`gr1kit.logic.ast`) and nothing else:

:class:`IntEncoding`
    One z3 constant per variable and step: a ``Bool`` for a Boolean
    variable, an ``Int`` (mathematical integer) for an integer one.  This is
    the *reference semantics* of a formula; the explicit checker uses it.
:class:`BitEncoding`
    The bit layout of ``docs/formats/certificate.md``: a Boolean variable is
    one bit, an integer ``v`` in ``lo..hi`` is ``w`` bits ``v@0..v@(w-1)``
    with value ``lo + sum 2^k v@k``.  Integer terms are evaluated in
    two's-complement bit-vectors wide enough that no sum or difference can
    overflow (an interval analysis picks the width per comparison), so the
    formula means the same as under :class:`IntEncoding` for every bit
    pattern.  The certificate checker uses it; ``proofs/encoding.md`` and
    ``proofs/test_encoding_lemmas.py`` prove the agreement.

A primed :class:`~gr1kit.logic.ast.Var` is the variable's copy in the next
state, so priming is a renaming of z3 constants (see
``proofs/test_encoding_lemmas.py::test_priming_is_renaming``).

Both encoders memoise by node identity, so a formula DAG (slugs buffers)
becomes a z3 DAG of the same size, and every walk is iterative.

Examples
--------
>>> from gr1kit.logic import parse_formula, Variable, GR1Spec
>>> spec = GR1Spec(variables=(Variable("a", "env"), Variable("n", "sys", 0, 5)))
>>> enc = IntEncoding(spec)
>>> enc.evaluate(parse_formula("a -> n' = n + 1"), {"a": True, "n": 2}, {"n": 3})
True
"""
from __future__ import annotations

import z3

from ..logic.ast import (And, Arith, Compare, Const, Iff, Implies, Not, Num, Or,
                         Temporal, Var, Xor, fold, postorder)

__all__ = ["IntEncoding", "Closing", "BitEncoding", "bit_names", "int_width",
           "signed_width", "term_interval"]


def int_width(lo: int, hi: int) -> int:
    """Number of bits of an integer variable in ``lo..hi`` (at least 1).

    ``max(1, ceil(log2(hi - lo + 1)))``, as in ``docs/formats/certificate.md``.

    Examples
    --------
    >>> [int_width(0, h) for h in (0, 1, 2, 3, 4, 7, 8)]
    [1, 1, 2, 2, 3, 3, 4]
    """
    return max(1, (hi - lo).bit_length())


def bit_names(variable) -> list:
    """The default bit names of ``variable`` (``v`` or ``v@0..v@(w-1)``)."""
    if variable.is_bool:
        return [variable.name]
    return [f"{variable.name}@{k}" for k in range(int_width(variable.lo, variable.hi))]


def signed_width(lo: int, hi: int) -> int:
    """Least ``W`` such that every integer of ``lo..hi`` fits in W-bit two's complement.

    Examples
    --------
    >>> signed_width(0, 1), signed_width(-1, 0), signed_width(-4, 3), signed_width(0, 4)
    (2, 1, 3, 4)
    """
    w = 1
    while not (-(1 << (w - 1)) <= lo and hi <= (1 << (w - 1)) - 1):
        w += 1
    return w


def term_interval(term, variables: dict, raw: bool = False) -> tuple:
    """Interval ``(lo, hi)`` containing every value of ``term``.

    Parameters
    ----------
    term : Term
    variables : dict
        Name -> :class:`~gr1kit.logic.spec.Variable`.
    raw : bool
        If true, an integer variable ranges over every bit pattern of its
        width (``lo .. lo + 2^w - 1``), not only ``lo..hi``.
    """
    def combine(node, kids):
        if isinstance(node, Num):
            return node.value, node.value
        if isinstance(node, Var):
            v = variables[node.name]
            hi = v.lo + (1 << int_width(v.lo, v.hi)) - 1 if raw else v.hi
            return v.lo, hi
        if isinstance(node, Arith):
            (a, b), (c, d) = kids
            if node.op == "+":
                return a + c, b + d
            return a - d, b - c
        raise TypeError(f"not an integer term: {node!r}")

    return fold(term, combine)


def _bool_combine(node, kids):
    """The Boolean connectives, shared by both encodings.

    Made by z3's C functions (``Z3_mk_not``, ``Z3_mk_and``, ...) on the
    operands' ASTs: the expressions ``z3.Not``, ``z3.And`` and the rest
    make, without their checks and coercions of every operand in Python,
    which are most of the cost of encoding a large formula.  The operands
    are Boolean expressions of one context (this module's); z3 itself
    rejects any other sort (``Z3Exception``)."""
    if isinstance(node, Const):
        return z3.BoolVal(node.value)
    if isinstance(node, Not):
        a = kids[0]
        return z3.BoolRef(z3.Z3_mk_not(a.ctx_ref(), a.as_ast()), a.ctx)
    if isinstance(node, And):
        return _nary(z3.Z3_mk_and, kids)
    if isinstance(node, Or):
        return _nary(z3.Z3_mk_or, kids)
    if isinstance(node, Xor):
        a, b = kids
        return z3.BoolRef(z3.Z3_mk_xor(a.ctx_ref(), a.as_ast(), b.as_ast()), a.ctx)
    if isinstance(node, Implies):
        a, b = kids
        return z3.BoolRef(z3.Z3_mk_implies(a.ctx_ref(), a.as_ast(), b.as_ast()), a.ctx)
    if isinstance(node, Iff):
        a, b = kids
        return z3.BoolRef(z3.Z3_mk_eq(a.ctx_ref(), a.as_ast(), b.as_ast()), a.ctx)
    if isinstance(node, Temporal):
        raise ValueError(f"temporal operator {node.op} is outside the state fragment")
    return None


def _nary(mk, kids):
    """``mk`` (``Z3_mk_and``, ``Z3_mk_or``) of the Boolean expressions ``kids``."""
    arr = (z3.Ast * len(kids))(*[k.as_ast() for k in kids])
    return z3.BoolRef(mk(kids[0].ctx_ref(), len(kids), arr), kids[0].ctx)


def _compare(op, a, b):
    if op == "=":
        return a == b
    if op == "!=":
        return a != b
    if op == "<":
        return a < b
    if op == "<=":
        return a <= b
    if op == ">":
        return a > b
    if op == ">=":
        return a >= b
    raise ValueError(f"unknown comparison {op!r}")


class IntEncoding:
    """Formulas over one z3 ``Bool``/``Int`` per variable and step.

    Parameters
    ----------
    spec : GR1Spec
        Supplies the variables (names, owners, ranges).

    Notes
    -----
    The z3 constant of ``v`` is named ``v`` and that of ``v'`` is ``v'``;
    integer arithmetic is unbounded (``Int``), range constraints are
    separate (:meth:`types`).
    """

    def __init__(self, spec):
        self.spec = spec
        self.variables = {v.name: v for v in spec.variables}
        self._consts = {}
        self._memo = {}
        self._keep = []   # formulas whose ids are in _memo stay alive

    def var(self, name: str, primed: bool = False):
        """The z3 constant of variable ``name`` (primed: its next value)."""
        key = (name, primed)
        c = self._consts.get(key)
        if c is None:
            v = self.variables[name]
            label = name + ("'" if primed else "")
            c = z3.Bool(label) if v.is_bool else z3.Int(label)
            self._consts[key] = c
        return c

    def formula(self, f):
        """The z3 expression of formula or term ``f`` (memoised)."""
        def combine(node, kids):
            out = _bool_combine(node, kids)
            if out is not None:
                return out
            if isinstance(node, Var):
                return self.var(node.name, node.primed)
            if isinstance(node, Num):
                return z3.IntVal(node.value)
            if isinstance(node, Arith):
                return kids[0] + kids[1] if node.op == "+" else kids[0] - kids[1]
            if isinstance(node, Compare):
                return _compare(node.op, kids[0], kids[1])
            raise TypeError(f"not a formula node: {node!r}")

        self._keep.append(f)
        return fold(f, combine, self._memo)

    def types(self, owner: str | None = None, primed: bool = False):
        """Range constraints ``lo <= v <= hi`` of the integer variables.

        Parameters
        ----------
        owner : {"env", "sys", None}
            Only that owner's variables (None: all).
        primed : bool
            Of the next-state copies.
        """
        cs = []
        for v in self.spec.variables:
            if v.is_bool or (owner is not None and v.owner != owner):
                continue
            c = self.var(v.name, primed)
            cs.append(z3.And(c >= v.lo, c <= v.hi))
        return z3.And(*cs) if cs else z3.BoolVal(True)

    def value(self, name: str, value):
        """The z3 literal for ``value`` of variable ``name``."""
        if self.variables[name].is_bool:
            return z3.BoolVal(bool(value))
        return z3.IntVal(int(value))

    def substitution(self, cur: dict | None, nxt: dict | None) -> list:
        """Pairs (constant, literal) replacing variables by the given values."""
        pairs = []
        for primed, vals in ((False, cur), (True, nxt)):
            if not vals:
                continue
            for name, value in vals.items():
                pairs.append((self.var(name, primed), self.value(name, value)))
        return pairs

    def evaluate(self, f, cur: dict, nxt: dict | None = None):
        """Truth value of ``f`` under ``cur`` (and ``nxt`` for primed variables).

        Decided by z3 (substitution and simplification).  Every variable of
        ``f`` must have a value.

        Raises
        ------
        KeyError
            If a variable of ``f`` has no value.
        """
        expr = self.formula(f) if not isinstance(f, z3.ExprRef) else f
        return self.evaluate_expr(expr, cur, nxt)

    def evaluate_expr(self, expr, cur: dict, nxt: dict | None = None) -> bool:
        """Truth value of z3 expression ``expr`` (over :meth:`var` constants)."""
        got = z3.simplify(z3.substitute(expr, *self.substitution(cur, nxt))) \
            if (cur or nxt) else z3.simplify(expr)
        if z3.is_true(got):
            return True
        if z3.is_false(got):
            return False
        raise KeyError(f"formula not closed by the valuation: {got}")


class Closing:
    """Truth values of one formula on values of its variables, decided by z3.

    The formula's z3 expression (:class:`IntEncoding`) is made once into a
    pattern whose variables are z3's de Bruijn variables, in the order of
    ``variables``; each truth value is then one substitution of literals
    for them (``Z3_substitute_vars``, no per-variable work in Python) and
    one simplification, which is ``true`` or ``false`` since every variable
    has a value.  Both are z3's C functions called on the ASTs, each result
    held by a z3 expression as z3's own ``substitute_vars`` and
    ``simplify`` hold theirs, without those functions' checks of every
    argument in Python (called once per distinct valuation, they were most
    of a check's time on a large map).

    Parameters
    ----------
    enc : IntEncoding
    formula : Node
    variables : sequence of (str, bool)
        The formula's variables as ``(name, primed)``, every one it reads.
    """

    __slots__ = ("pattern", "_literal")

    def __init__(self, enc: IntEncoding, formula, variables):
        expr = enc.formula(formula)
        kinds = [enc.variables[name].is_bool for name, _ in variables]
        self._literal = [_BOOLS if b else _ints for b in kinds]
        n = len(variables)
        if not n:
            self.pattern = expr
            return
        # The pattern: z3's Z3_substitute of the holes (de Bruijn variables,
        # made once per position and sort) for the constants, as
        # z3.substitute does it, without its checks of every pair.
        ctx = expr.ctx
        consts = (z3.Ast * n)(*[enc.var(name, primed).as_ast() for name, primed in variables])
        holes = (z3.Ast * n)(*[_hole(i, b).as_ast() for i, b in enumerate(kinds)])
        self.pattern = z3.BoolRef(z3.Z3_substitute(ctx.ref(), expr.as_ast(), n, consts, holes),
                                  ctx)

    def __call__(self, values) -> bool:
        """The truth value for ``values``, in the order of the variables."""
        pattern = self.pattern
        ctx = pattern.ctx
        if values:
            n = len(values)
            lits = (z3.Ast * n)(*[lit(v).as_ast() for lit, v in zip(self._literal, values)])
            pattern = z3.BoolRef(z3.Z3_substitute_vars(ctx.ref(), pattern.as_ast(), n, lits),
                                 ctx)
        got = z3.BoolRef(z3.Z3_simplify(ctx.ref(), pattern.as_ast()), ctx)
        value = z3.Z3_get_bool_value(ctx.ref(), got.as_ast())
        if value == z3.Z3_L_TRUE:
            return True
        if value == z3.Z3_L_FALSE:
            return False
        raise AssertionError(f"formula not closed by its values: {got}")


_HOLES = {}


def _hole(i: int, is_bool: bool):
    """z3's de Bruijn variable ``i`` of sort Bool or Int (made once)."""
    got = _HOLES.get((i, is_bool))
    if got is None:
        got = _HOLES[i, is_bool] = z3.Var(i, z3.BoolSort() if is_bool else z3.IntSort())
    return got


def _BOOLS(value):
    return _TRUE if value else _FALSE


_TRUE, _FALSE = z3.BoolVal(True), z3.BoolVal(False)
_INTS = {}


def _ints(value):
    got = _INTS.get(value)
    if got is None:
        if len(_INTS) > 100_000:
            _INTS.clear()
        got = _INTS[value] = z3.IntVal(int(value))
    return got


class BitEncoding:
    """Formulas over the bits of ``docs/formats/certificate.md``.

    Parameters
    ----------
    spec : GR1Spec
    bits : dict, optional
        Variable name -> list of bit names (least significant first).  The
        default is :func:`bit_names` of each variable.

    Notes
    -----
    The z3 constant of bit ``b`` is ``Bool("b")`` and of ``b'`` is
    ``Bool("b'")``.  A comparison ``s op t`` is evaluated in signed
    bit-vectors of width ``W`` = the least width holding every
    intermediate value of ``s`` and ``t`` over *all* bit patterns of the
    variables (:func:`term_interval` with ``raw=True``); thus no operation
    overflows and signed comparison is integer comparison.
    """

    def __init__(self, spec, bits: dict | None = None):
        self.spec = spec
        self.variables = {v.name: v for v in spec.variables}
        self.bits = {v.name: list(bits[v.name]) if bits and v.name in bits else bit_names(v)
                     for v in spec.variables}
        self._consts = {}
        self._memo = {}
        self._keep = []
        self._decoded = {}

    def bit(self, bit_name: str, primed: bool = False):
        """The z3 Bool of bit ``bit_name`` (primed: next state)."""
        key = (bit_name, primed)
        c = self._consts.get(key)
        if c is None:
            c = z3.Bool(bit_name + ("'" if primed else ""))
            self._consts[key] = c
        return c

    def var_bits(self, name: str, primed: bool = False) -> list:
        """The z3 Bools of the bits of variable ``name``."""
        return [self.bit(b, primed) for b in self.bits[name]]

    def bv_value(self, name: str, primed: bool, width: int):
        """Value of integer variable ``name`` as a ``width``-bit vector.

        ``lo + sum 2^k b_k``; ``width`` must exceed the variable's bit count
        and hold ``lo .. lo + 2^w - 1`` in two's complement.
        """
        key = (name, primed, width)
        got = self._decoded.get(key)
        if got is None:
            v = self.variables[name]
            bs = self.var_bits(name, primed)
            one, zero = z3.BitVecVal(1, 1), z3.BitVecVal(0, 1)
            parts = [z3.If(b, one, zero) for b in reversed(bs)]
            raw = parts[0] if len(parts) == 1 else z3.Concat(*parts)
            got = z3.ZeroExt(width - len(bs), raw) + z3.BitVecVal(v.lo, width)
            self._decoded[key] = got
        return got

    def int_value(self, name: str, primed: bool = False):
        """Value of integer variable ``name`` as a z3 ``Int`` (for the lemmas)."""
        v = self.variables[name]
        bs = self.var_bits(name, primed)
        return z3.IntVal(v.lo) + z3.Sum([z3.If(b, z3.IntVal(1 << k), z3.IntVal(0))
                                         for k, b in enumerate(bs)])

    def types(self, owner: str | None = None, primed: bool = False):
        """The bit patterns that are values: ``value(v) <= hi`` per integer ``v``."""
        cs = []
        for v in self.spec.variables:
            if v.is_bool or (owner is not None and v.owner != owner):
                continue
            span = v.hi - v.lo
            w = len(self.bits[v.name])
            if span == (1 << w) - 1:
                continue
            bs = self.var_bits(v.name, primed)
            one, zero = z3.BitVecVal(1, 1), z3.BitVecVal(0, 1)
            parts = [z3.If(b, one, zero) for b in reversed(bs)]
            raw = parts[0] if len(parts) == 1 else z3.Concat(*parts)
            cs.append(z3.ULE(raw, z3.BitVecVal(span, w)))
        return z3.And(*cs) if cs else z3.BoolVal(True)

    def formula(self, f):
        """The z3 expression of formula ``f`` over bits (memoised)."""
        def term(node, width):
            # Terms are encoded per comparison width; iterative and memoised.
            def tcomb(n, kids):
                if isinstance(n, Num):
                    return z3.BitVecVal(n.value, width)
                if isinstance(n, Var):
                    return self.bv_value(n.name, n.primed, width)
                if isinstance(n, Arith):
                    return kids[0] + kids[1] if n.op == "+" else kids[0] - kids[1]
                raise TypeError(f"not an integer term: {n!r}")
            return fold(node, tcomb, tmemo.setdefault(width, {}))

        tmemo: dict = {}

        def combine(node, kids):
            out = _bool_combine(node, kids)
            if out is not None:
                return out
            if isinstance(node, Var):
                return self.bit(self.bits[node.name][0], node.primed)
            if isinstance(node, (Num, Arith)):
                return None  # a term: encoded by its comparison
            if isinstance(node, Compare):
                width = 1
                for side in (node.left, node.right):
                    for sub in postorder(side):
                        lo, hi = term_interval(sub, self.variables, raw=True)
                        width = max(width, signed_width(lo, hi))
                        if isinstance(sub, Var):
                            width = max(width, len(self.bits[sub.name]) + 1)
                return _compare(node.op, term(node.left, width), term(node.right, width))
            raise TypeError(f"not a formula node: {node!r}")

        def guarded(node, kids):
            # Vars under a Compare are terms; they are re-encoded there, so
            # a term-position Var must not be looked up as a Boolean bit.
            if isinstance(node, Var) and not self.variables[node.name].is_bool:
                return None
            return combine(node, kids)

        self._keep.append(f)
        return fold(f, guarded, self._memo)
