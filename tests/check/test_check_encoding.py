"""The checker's z3 connectives are z3's own: the expressions its encodings
make through z3's C functions are the ones ``z3.Not``, ``z3.And``,
``z3.Or``, ``z3.Xor``, ``z3.Implies`` and ``==`` make (the same AST, which
z3 shares within its context), in both encodings, for random typed
formulas."""
import pytest
import z3
from hypothesis import given, settings, strategies as st

from gr1kit.check.z3_encoding import BitEncoding, IntEncoding
from gr1kit.logic.ast import And, Const, Iff, Implies, Not, Or, Var, Xor, fold
from gr1kit.logic.spec import GR1Spec
from gr1kit.testing import formulas, variables


def _by_z3s_functions(enc, f):
    """``f``'s expression with z3's Python connectives; each atom (a
    variable, a comparison) as ``enc`` encodes it."""
    def combine(node, kids):
        if isinstance(node, Const):
            return z3.BoolVal(node.value)
        if isinstance(node, Not):
            return z3.Not(kids[0])
        if isinstance(node, And):
            return z3.And(*kids)
        if isinstance(node, Or):
            return z3.Or(*kids)
        if isinstance(node, Xor):
            return z3.Xor(*kids)
        if isinstance(node, Implies):
            return z3.Implies(*kids)
        if isinstance(node, Iff):
            return kids[0] == kids[1]
        return enc.formula(node)
    return fold(f, combine)


@st.composite
def typed_formulas(draw):
    vs = draw(variables(max_bits=6, min_env=1, min_sys=1))
    return vs, draw(formulas(vs, allow_primes=True, max_leaves=12))


@pytest.mark.parametrize("encoding", [IntEncoding, BitEncoding])
@settings(max_examples=80, deadline=None)
@given(typed_formulas())
def test_the_connectives_are_z3s(encoding, case):
    vs, f = case
    enc = encoding(GR1Spec(variables=vs))
    got = enc.formula(f)
    assert got.eq(_by_z3s_functions(encoding(GR1Spec(variables=vs)), f)), (f, got)
    assert z3.is_bool(got)


def test_a_connective_on_a_term_is_refused_by_z3():
    # The C functions do not check sorts in Python; z3 does.
    from gr1kit.check.z3_encoding import _bool_combine
    n = z3.Int("n")
    with pytest.raises(z3.Z3Exception):
        _bool_combine(Not(Var("n")), [n])
    with pytest.raises(z3.Z3Exception):
        _bool_combine(And((Var("n"), Var("b"))), [n, z3.Bool("b")])


@settings(max_examples=80, deadline=None)
@given(typed_formulas(), st.data())
def test_a_closing_decides_as_the_encodings_evaluation(case, data):
    # Closing (the explicit checker's and the history check's truth of a
    # formula on values) against IntEncoding.evaluate (z3's substitute
    # and simplify of the expression).
    from gr1kit.check.z3_encoding import Closing
    from gr1kit.logic.ast import postorder
    vs, f = case
    enc = IntEncoding(GR1Spec(variables=vs))
    used = sorted({(n.name, n.primed) for n in postorder(f) if isinstance(n, Var)})
    kinds = {v.name: v for v in vs}

    def value(name):
        v = kinds[name]
        return data.draw(st.booleans() if v.is_bool else st.integers(v.lo, v.hi))
    values = [value(name) for name, _ in used]
    cur = {name: x for (name, primed), x in zip(used, values) if not primed}
    nxt = {name: x for (name, primed), x in zip(used, values) if primed}
    assert Closing(enc, f, used)(values) == enc.evaluate(f, cur, nxt)
