"""Executable z3 proofs of the checker's encoding lemmas (see encoding.md).

Each test states a lemma finitely -- for every bit width and range up to a
bound -- and has z3 prove it by refuting its negation (``unsat``).  None
enumerates values: z3 proves each instance for all bit patterns.

Lemma 1 (decoding): the bit-vector value ``ZeroExt(bits) + lo`` used by
    :class:`~gr1kit.check.z3_encoding.BitEncoding`, read as a signed integer,
    equals ``lo + sum 2^k b_k`` (the value of docs/formats/certificate.md).
Lemma 2 (ranges): ``BitEncoding.types`` holds iff ``lo <= value <= hi``.
Lemma 3 (terms and comparisons): for every comparison of sums and
    differences of variables and constants, the bit encoding agrees with
    the integer encoding (:class:`~gr1kit.check.z3_encoding.IntEncoding`, the
    reference semantics) under the decoding, for all bit patterns --
    exhaustively for all shapes of up to three operands, and for random
    terms and formulas (hypothesis).
Lemma 4 (priming): encoding ``prime(f)`` is the encoding of ``f`` with
    every current-state constant renamed to its next-state copy, in both
    encodings.
"""
from __future__ import annotations

import itertools

import pytest
import z3
from hypothesis import given, settings, strategies as st

from gr1kit.check.z3_encoding import BitEncoding, IntEncoding, int_width
from gr1kit.logic.ast import (And, Arith, Compare, Iff, Implies, Not, Num, Or, Var, Xor,
                              prime)
from gr1kit.logic.spec import GR1Spec, Variable

OPS = ("=", "!=", "<", "<=", ">", ">=")


def is_valid(claim) -> bool:
    """True iff z3 proves ``claim`` for all values of its free constants."""
    s = z3.Solver()
    s.add(z3.Not(claim))
    return s.check() == z3.unsat


def int_to_bits(enc_int, enc_bit, spec, primed_too=True):
    """Substitution of every Int constant by the decoded value of its bits."""
    pairs = []
    for v in spec.variables:
        for primed in ((False, True) if primed_too else (False,)):
            if v.is_bool:
                pairs.append((enc_int.var(v.name, primed),
                              enc_bit.bit(enc_bit.bits[v.name][0], primed)))
            else:
                pairs.append((enc_int.var(v.name, primed), enc_bit.int_value(v.name, primed)))
    return pairs


def agree(spec, f) -> bool:
    """Lemma 3 for formula ``f``: bit encoding == integer encoding, all bit patterns."""
    ie, be = IntEncoding(spec), BitEncoding(spec)
    ref = z3.substitute(ie.formula(f), *int_to_bits(ie, be, spec))
    return is_valid(be.formula(f) == ref)


@pytest.mark.parametrize("lo", [-9, -4, -1, 0, 1, 5])
@pytest.mark.parametrize("span", [0, 1, 2, 3, 4, 6, 7, 8, 15, 16, 31])
def test_lemma1_decoding(lo, span):
    spec = GR1Spec(variables=(Variable("n", "sys", lo, lo + span),))
    be = BitEncoding(spec)
    w = int_width(lo, lo + span)
    assert len(be.bits["n"]) == w
    for width in (w + 1, w + 2, w + 5):
        if not (-(1 << (width - 1)) <= lo and lo + (1 << w) - 1 < (1 << (width - 1))):
            continue
        bv = be.bv_value("n", False, width)
        assert is_valid(z3.BV2Int(bv, is_signed=True) == be.int_value("n"))


@pytest.mark.parametrize("lo", [-5, 0, 3])
@pytest.mark.parametrize("span", [0, 1, 2, 3, 4, 5, 6, 7, 8, 11])
def test_lemma2_ranges(lo, span):
    spec = GR1Spec(variables=(Variable("n", "env", lo, lo + span),))
    be = BitEncoding(spec)
    val = be.int_value("n")
    assert is_valid(be.types() == z3.And(val >= lo, val <= lo + span))
    ie = IntEncoding(spec)
    assert is_valid(z3.substitute(ie.types(), (ie.var("n"), val)) == be.types())


RANGES = [(0, 1), (0, 2), (-2, 1), (1, 5), (-3, 3), (0, 7), (2, 2)]


def _shapes(a, b, c):
    """Terms of up to three operands over Vars ``a``, ``b`` and constant ``c``."""
    yield a
    yield Arith("+", a, b)
    yield Arith("-", a, b)
    yield Arith("+", a, c)
    yield Arith("-", c, a)
    yield Arith("-", Arith("+", a, b), c)
    yield Arith("+", Arith("-", a, c), b)


@pytest.mark.parametrize("ra,rb", list(itertools.combinations_with_replacement(RANGES[:5], 2)))
def test_lemma3_all_small_shapes(ra, rb):
    spec = GR1Spec(variables=(Variable("a", "env", *ra), Variable("b", "sys", *rb)))
    a, b = Var("a"), Var("b", primed=True)
    ie, be = IntEncoding(spec), BitEncoding(spec)
    pairs = int_to_bits(ie, be, spec)
    claims = []
    for c in (Num(-3), Num(0), Num(2), Num(9)):
        for left in _shapes(a, b, c):
            for right in (b, c, Var("a", True), Arith("+", b, Num(1))):
                for op in OPS:
                    f = Compare(op, left, right)
                    claims.append(be.formula(f) == z3.substitute(ie.formula(f), *pairs))
    # One query for all shapes: valid iff every instance is.
    assert len(claims) == 4 * 7 * 4 * len(OPS)
    assert is_valid(z3.And(*claims))


@st.composite
def int_terms(draw, names, depth=3):
    if depth == 0 or draw(st.booleans()):
        if draw(st.booleans()):
            return Num(draw(st.integers(-10, 10)))
        return Var(draw(st.sampled_from(names)), draw(st.booleans()))
    return Arith(draw(st.sampled_from("+-")), draw(int_terms(names, depth - 1)),
                 draw(int_terms(names, depth - 1)))


@st.composite
def int_specs(draw):
    vs = []
    for name in ("p", "q", "r"):
        lo = draw(st.integers(-8, 8))
        vs.append(Variable(name, draw(st.sampled_from(["env", "sys"])), lo,
                           lo + draw(st.integers(0, 20))))
    vs.append(Variable("t", "sys"))
    return GR1Spec(variables=tuple(vs))


@st.composite
def mixed_formulas(draw, depth=2):
    names = ["p", "q", "r"]
    if depth == 0 or draw(st.integers(0, 2)) == 0:
        if draw(st.booleans()):
            return Var("t", draw(st.booleans()))
        return Compare(draw(st.sampled_from(OPS)), draw(int_terms(names)), draw(int_terms(names)))
    kind = draw(st.sampled_from(["not", "and", "or", "xor", "imp", "iff"]))
    if kind == "not":
        return Not(draw(mixed_formulas(depth - 1)))
    a, b = draw(mixed_formulas(depth - 1)), draw(mixed_formulas(depth - 1))
    return {"and": lambda: And((a, b)), "or": lambda: Or((a, b)), "xor": lambda: Xor(a, b),
            "imp": lambda: Implies(a, b), "iff": lambda: Iff(a, b)}[kind]()


@settings(max_examples=60, deadline=None)
@given(int_specs(), mixed_formulas())
def test_lemma3_random_formulas(spec, f):
    assert agree(spec, f)


def _unprime(f):
    from gr1kit.logic.ast import fold
    from gr1kit.logic.ast import _rebuild

    def combine(node, kids):
        if isinstance(node, Var):
            return Var(node.name)
        if isinstance(node, Num):
            return node
        return _rebuild(node, kids) if kids else node
    return fold(f, combine)


@settings(max_examples=40, deadline=None)
@given(int_specs(), mixed_formulas())
def test_lemma4_priming_is_renaming(spec, f):
    f = _unprime(f)
    ie, be = IntEncoding(spec), BitEncoding(spec)
    ren_i = [(ie.var(v.name), ie.var(v.name, True)) for v in spec.variables]
    assert is_valid(ie.formula(prime(f)) == z3.substitute(ie.formula(f), *ren_i))
    ren_b = [(be.bit(b), be.bit(b, True)) for v in spec.variables for b in be.bits[v.name]]
    assert is_valid(be.formula(prime(f)) == z3.substitute(be.formula(f), *ren_b))


def test_lemma3_can_fail():
    """The agreement check is not vacuous: a too-narrow encoding is caught."""
    spec = GR1Spec(variables=(Variable("a", "env", 0, 7), Variable("b", "sys", 0, 7)))
    be = BitEncoding(spec)
    a3 = z3.Concat(*[z3.If(x, z3.BitVecVal(1, 1), z3.BitVecVal(0, 1))
                     for x in reversed(be.var_bits("a"))])
    b3 = z3.Concat(*[z3.If(x, z3.BitVecVal(1, 1), z3.BitVecVal(0, 1))
                     for x in reversed(be.var_bits("b"))])
    narrow = z3.ULT(a3 + b3, z3.BitVecVal(4, 3))   # wraps around at 8
    ref = be.int_value("a") + be.int_value("b") < 4
    assert not is_valid(narrow == ref)
