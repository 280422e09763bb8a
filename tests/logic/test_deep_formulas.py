"""Formulas of any depth hash, compare and encode: a slugs file's chain of a
thousand ``|`` (grid_onehot_32's one-hot constraint) is no recursion."""
import sys

from hypothesis import given, settings
from hypothesis import strategies as st

from gr1kit.cli import main
from gr1kit.logic.ast import Not, Or, Var
from gr1kit.testing import formulas

DEPTH = 4 * sys.getrecursionlimit()


def _chain(n, last="a0"):
    u = Var(last)
    for i in range(1, n):
        u = Or((Not(Var(f"a{i % 7}")), u))
    return u


def test_a_deep_formula_hashes_and_compares():
    a, b = _chain(DEPTH), _chain(DEPTH)
    assert a is not b
    assert hash(a) == hash(b) and a == b
    assert a != _chain(DEPTH, last="a1") and a != _chain(DEPTH - 1)
    assert {a: 1}[b] == 1


def test_a_deep_slugs_formula_is_checked(tmp_path, capsys):
    chain = " ".join(["| x'"] * DEPTH) + " y'"
    path = tmp_path / "deep.slugsin"
    path.write_text("[INPUT]\ne\n\n[OUTPUT]\nx\ny\n\n[SYS_TRANS]\n" + chain
                    + "\n\n[SYS_LIVENESS]\nx\n")
    assert main(["check", str(path), "--quiet"]) == 0, capsys.readouterr().err


def _rebuilt(f, share):
    """A copy of ``f`` made of new nodes; with ``share``, equal subterms
    are one node (a DAG, as the readers may build)."""
    import dataclasses

    from gr1kit.logic.ast import Node, postorder
    made, by_value = {}, {}
    for n in postorder(f):
        fields = {}
        for fld in dataclasses.fields(n):
            v = getattr(n, fld.name)
            if isinstance(v, Node):
                v = made[id(v)]
            elif isinstance(v, tuple):
                v = tuple(made[id(w)] if isinstance(w, Node) else w for w in v)
            fields[fld.name] = v
        new = type(n)(**fields)
        made[id(n)] = by_value.setdefault(new, new) if share else new
    return made[id(f)]


def _generic_hash(n):
    """The hash of ``n`` as the dataclass fields give it: the class name and
    the fields, nodes by this same hash (what the cached hashes stand for)."""
    import dataclasses

    from gr1kit.logic.ast import Node

    def value(v):
        if isinstance(v, Node):
            return _generic_hash(v)
        if isinstance(v, tuple):
            return tuple(value(w) for w in v)
        return v
    return hash((type(n).__name__,) + tuple(value(getattr(n, f.name))
                                            for f in dataclasses.fields(n)))


@settings(max_examples=200, deadline=None)
@given(formulas(allow_primes=True, max_leaves=12, temporal=True), st.booleans())
def test_every_node_hashes_as_its_fields(f, share):
    # The cached hashes (each class's key reads its children's) are the
    # hashes of the class name and fields, on a tree and on a DAG alike,
    # and equal formulas made apart hash and compare alike.
    g = _rebuilt(f, share)
    assert hash(g) == _generic_hash(f) == hash(f)
    assert g == f and {f: 1}[g] == 1


def test_fold_combines_each_shared_node_once_after_its_children():
    from gr1kit.logic.ast import And, children, fold
    x = Var("x")
    s = And((x, Not(x)))
    f = Or((s, Not(s), s))
    seen = []

    def combine(node, values):
        assert values == [seen.index(k) for k in children(node)]
        seen.append(node)
        return len(seen) - 1
    assert fold(f, combine) == 4
    assert [id(n) for n in seen] == [id(x), id(seen[1]), id(s), id(seen[3]), id(f)]
    # A memo kept from an earlier call: only the nodes it lacks are combined.
    memo, seen[:] = {}, []
    fold(s, combine, memo)
    assert len(seen) == 3
    fold(f, combine, memo)
    assert len(seen) == 5 and seen[3] == Not(s) and seen[4] is f


@settings(max_examples=200, deadline=None)
@given(formulas(allow_primes=True, max_leaves=12, temporal=True))
def test_every_node_is_a_frozen_dataclass_made_from_its_fields(f):
    # The node classes' written methods do what a frozen dataclass's
    # generated ones would: a node is made again from its fields by
    # position, by keyword and by dataclasses.replace, prints as a
    # dataclass prints, and refuses a new value for any field.
    import dataclasses

    import pytest

    from gr1kit.logic.ast import postorder

    for node in postorder(f):
        names = [fl.name for fl in dataclasses.fields(node)]
        values = [getattr(node, n) for n in names]
        assert names and type(node).__match_args__ == tuple(names)
        assert type(node)(*values) == node == type(node)(**dict(zip(names, values)))
        assert dataclasses.replace(node) == node
        assert repr(node) == f"{type(node).__qualname__}(" + ", ".join(
            f"{n}={v!r}" for n, v in zip(names, values)) + ")"
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(node, names[0], values[0])
        with pytest.raises(dataclasses.FrozenInstanceError):
            delattr(node, names[-1])
    assert Var("x") == Var("x", False) == Var(name="x") != Var("x", primed=True)
