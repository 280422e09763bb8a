"""Integer variables as bits: terms to bit-vectors, formulas to Boolean ones.

An integer variable ``v`` in ``lo..hi`` is stored in ``w = width(lo, hi)``
bits, least significant first.  Two layouts:

``offset`` (gr1kit's own, used by the BDD encoding and certificates)
    bits named ``v@0 .. v@(w-1)``, value ``lo + sum(2^k * v@k)``,
    ``w = max(1, ceil(log2(hi - lo + 1)))``.
``raw`` (slugs' ``.slugsin`` convention)
    bits named ``v@0.lo.hi, v@1, ..``, value ``sum(2^k * bit_k)``,
    ``w = max(1, ceil(log2(hi + 1)))``; needs ``lo >= 0``.

Bit patterns whose value lies outside ``lo..hi`` are excluded by
:func:`range_constraint`, which the encodings add to the owner's init and
safety (so they are never reachable).  Arithmetic is exact: every term gets
a two's-complement width wide enough for its interval, so no overflow.

See ``proofs/`` for the z3 proof that this encoding agrees with integer
semantics for all values of bounded width.
"""
from __future__ import annotations

import math

from .ast import (And, Arith, Compare, Const, FALSE, Not, Num, Or, TRUE, Var, Xor,
                  _rebuild, fold)

__all__ = ["IntLayout", "layout_of", "width", "bit_names", "blast_formula",
           "range_constraint", "value_of_bits"]


def width(lo: int, hi: int, raw: bool = False) -> int:
    """Number of bits for ``lo..hi`` (see module docstring)."""
    span = hi + 1 if raw else hi - lo + 1
    return max(1, math.ceil(math.log2(span))) if span > 1 else 1


class IntLayout:
    """How the integer variables of a spec are laid out in bits."""

    def __init__(self, variables, raw: bool = False):
        self.raw = raw
        self.ints = {v.name: v for v in variables if not v.is_bool}
        self.bools = {v.name for v in variables if v.is_bool}
        for v in self.ints.values():
            if raw and v.lo < 0:
                raise ValueError(f"slugs' bit layout needs lo >= 0: {v.describe()}")

    def bits(self, name: str) -> list:
        v = self.ints[name]
        return bit_names(name, v.lo, v.hi, self.raw)

    def offset(self, name: str) -> int:
        return 0 if self.raw else self.ints[name].lo


def layout_of(spec, raw: bool = False) -> IntLayout:
    return IntLayout(spec.variables, raw)


def bit_names(name: str, lo: int, hi: int, raw: bool = False) -> list:
    w = width(lo, hi, raw)
    if raw:
        return [f"{name}@0.{lo}.{hi}"] + [f"{name}@{k}" for k in range(1, w)]
    return [f"{name}@{k}" for k in range(w)]


def value_of_bits(bits, lo: int, raw: bool = False) -> int:
    """The integer stored in ``bits`` (LSB first, Booleans)."""
    value = sum(1 << k for k, b in enumerate(bits) if b)
    return value if raw else lo + value


# -- Boolean helpers with constant folding -------------------------------

def _not(a):
    if isinstance(a, Const):
        return Const(not a.value)
    if isinstance(a, Not):
        return a.arg
    return Not(a)


def _and(a, b):
    if a == FALSE or b == FALSE:
        return FALSE
    if a == TRUE:
        return b
    if b == TRUE:
        return a
    return And((a, b))


def _or(a, b):
    if a == TRUE or b == TRUE:
        return TRUE
    if a == FALSE:
        return b
    if b == FALSE:
        return a
    return Or((a, b))


def _xor(a, b):
    if isinstance(a, Const):
        return _not(b) if a.value else b
    if isinstance(b, Const):
        return _not(a) if b.value else a
    return Xor(a, b)


# -- bit-vectors: (bits LSB first, signed two's complement) ---------------

class _BV:
    __slots__ = ("bits", "lo", "hi")

    def __init__(self, bits, lo, hi):
        self.bits = bits      # list of formulas, two's complement, len >= 1
        self.lo = lo          # interval of values
        self.hi = hi


def _signed_width(lo, hi):
    w = 1
    while not (-(1 << (w - 1)) <= lo and hi <= (1 << (w - 1)) - 1):
        w += 1
    return w


def _const(value):
    w = _signed_width(value, value)
    return _BV([Const(bool((value >> k) & 1)) for k in range(w)], value, value)


def _extend(bv, w):
    sign = bv.bits[-1]
    return bv.bits + [sign] * (w - len(bv.bits))


def _add(a, b, subtract=False):
    lo = a.lo - b.hi if subtract else a.lo + b.lo
    hi = a.hi - b.lo if subtract else a.hi + b.hi
    w = max(_signed_width(lo, hi), len(a.bits), len(b.bits))
    xs = _extend(a, w)
    ys = _extend(b, w)
    if subtract:
        ys = [_not(y) for y in ys]
    carry = TRUE if subtract else FALSE
    out = []
    for x, y in zip(xs, ys):
        t = _xor(x, y)
        out.append(_xor(t, carry))
        carry = _or(_and(x, y), _and(carry, t))
    return _BV(out, lo, hi)


def _compare(op, a, b):
    if op in ("=", "!="):
        w = max(len(a.bits), len(b.bits))
        xs, ys = _extend(a, w), _extend(b, w)
        eq = TRUE
        for x, y in zip(xs, ys):
            eq = _and(eq, _not(_xor(x, y)))
        return eq if op == "=" else _not(eq)
    if op in (">", ">="):
        a, b = b, a
        op = "<" if op == ">" else "<="
    # a < b  iff  a - b < 0;  a <= b  iff  a - b - 1 < 0
    d = _add(a, b, subtract=True)
    if op == "<=":
        d = _add(d, _const(1), subtract=True)
    return d.bits[-1]


def _unsigned(bits, offset):
    """Bit-vector for ``offset + unsigned(bits)``."""
    n = len(bits)
    bv = _BV(list(bits) + [FALSE], 0, (1 << n) - 1)
    if offset:
        bv = _add(bv, _const(offset))
    return bv


def range_constraint(name: str, lo: int, hi: int, raw: bool = False,
                     primed: bool = False):
    """Formula over the bits of ``name`` true exactly for values in ``lo..hi``."""
    bits = [Var(b, primed) for b in bit_names(name, lo, hi, raw)]
    value = _unsigned(bits, 0)
    top = hi if raw else hi - lo
    bottom = lo if raw else 0
    c = TRUE
    if value.hi > top:
        c = _compare("<=", value, _const(top))
    if bottom > 0:
        c = _and(c, _compare("<=", _const(bottom), value))
    return c


def blast_formula(f, layout: IntLayout):
    """``f`` with integer comparisons replaced by Boolean formulas over bits.

    Boolean variables are kept; integer variables become their bits
    (primes kept).  Shared subterms stay shared.  Temporal nodes are kept.
    """
    bit_vars = {}

    def var_bits(name, primed):
        key = (name, primed)
        if key not in bit_vars:
            bits = [Var(b, primed) for b in layout.bits(name)]
            bit_vars[key] = _unsigned(bits, layout.offset(name))
        return bit_vars[key]

    def combine(node, kids):
        if isinstance(node, Num):
            return _const(node.value)
        if isinstance(node, Var):
            if node.name in layout.ints:
                return var_bits(node.name, node.primed)
            return node
        if isinstance(node, Arith):
            return _add(kids[0], kids[1], subtract=node.op == "-")
        if isinstance(node, Compare):
            return _compare(node.op, kids[0], kids[1])
        if isinstance(node, Const):
            return node
        return _rebuild(node, kids)

    if not layout.ints:
        return f
    return fold(f, combine)
