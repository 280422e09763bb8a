"""Batch evaluation of BDDs (explicit extraction's inner loop) against the BDD
package, on both code paths (bool rows, and 64 assignments per word)."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from gr1kit.check import verify_strategy
from gr1kit.testing import gr1_specs

from gr1kit.symbolic import make_manager
from gr1kit.symbolic.batch import _PACK_ROWS, CompiledBDDs, minterm_columns

NAMES = ["a", "b", "c", "d", "e"]


def _formulas():
    leaf = st.sampled_from(NAMES + ["T", "F"])
    return st.recursive(
        leaf,
        lambda kids: st.one_of(st.tuples(st.just("not"), kids),
                               st.tuples(st.sampled_from(["and", "or", "xor"]), kids, kids)),
        max_leaves=12)


def _bdd(bdd, f):
    if f == "T":
        return bdd.true
    if f == "F":
        return bdd.false
    if isinstance(f, str):
        return bdd.var(f)
    if f[0] == "not":
        return ~_bdd(bdd, f[1])
    u, v = _bdd(bdd, f[1]), _bdd(bdd, f[2])
    return u & v if f[0] == "and" else u | v if f[0] == "or" else bdd.apply("xor", u, v)


def _assert_values(bdd, roots, columns, got):
    """``got`` holds each root's value on each column of ``columns``."""
    for name, u in roots.items():
        assert got[name].dtype == bool and got[name].shape == (columns.shape[1],)
        for k in range(columns.shape[1]):
            value = bdd.let({n: bool(columns[i, k]) for i, n in enumerate(NAMES)}, u)
            assert got[name][k] == (value == bdd.true)


@settings(max_examples=60, deadline=None)
@given(st.lists(_formulas(), min_size=1, max_size=4),
       st.sampled_from([1, 7, _PACK_ROWS - 1, _PACK_ROWS, 3 * _PACK_ROWS + 5]),
       st.integers(0, 2**32 - 1))
def test_evaluate_matches_bdd(formulas, rows, seed):
    mgr = make_manager()
    bdd = mgr.bdd
    bdd.declare(*NAMES)
    roots = {f"r{k}": _bdd(bdd, f) for k, f in enumerate(formulas)}
    columns = np.random.default_rng(seed).random((len(NAMES), rows)) < 0.5
    got = CompiledBDDs(bdd, roots, NAMES).evaluate(np.ascontiguousarray(columns))
    _assert_values(bdd, roots, columns, got)


@settings(max_examples=80, deadline=None)
@given(_formulas(), st.permutations(NAMES + ["f"]), st.sampled_from(["cudd", "autoref"]))
def test_minterm_columns_are_the_satisfying_assignments_in_order(f, names, backend):
    # ``names`` in any order, and one name ("f") that no formula reads
    mgr = make_manager(backend)
    bdd = mgr.bdd
    bdd.declare(*NAMES, "f")
    u = _bdd(bdd, f)
    got = minterm_columns(bdd, u, names)
    want = [k for k in range(1 << len(names))
            if bdd.let({n: bool(k >> i & 1) for i, n in enumerate(names)}, u) == bdd.true]
    assert got.dtype == bool and got.shape == (len(names), len(want))
    weights = 1 << np.arange(len(names))
    assert (weights @ got.astype(np.int64)).tolist() == want


def test_minterm_columns_need_every_name_of_the_support():
    bdd = make_manager().bdd
    bdd.declare("a", "b")
    with pytest.raises(ValueError, match="support outside"):
        minterm_columns(bdd, bdd.add_expr("a & b"), ["a"])
    assert minterm_columns(bdd, bdd.false, ["a"]).shape == (1, 0)
    assert minterm_columns(bdd, bdd.true, []).shape == (0, 1)


@pytest.mark.parametrize("plain", [True, False], ids=["plain", "numpy"])
@pytest.mark.parametrize("n_env", [5, 6, 7])
def test_explicit_extraction_counts_admissible_inputs(n_env, plain):
    # 2^n_env inputs: below 64 env safety is evaluated on bool rows, from 64
    # on on packed words (and batches are sized by admissible inputs).  Every
    # state must have one successor per input env safety allows from it,
    # counted here by brute force over the constraints written in Python.
    from itertools import product

    from gr1kit.check import verify_strategy
    from gr1kit.formats.structuredslugs import parse_structuredslugs
    from gr1kit.symbolic import extract_explicit, solve_gr1, synthesize_strategy

    env = [f"e{k}" for k in range(n_env)]
    text = "\n".join(["[INPUT]", *env, "[OUTPUT]", "s", "t",
                      "[ENV_TRANS]", "e0' -> !e1'", "s -> !e2'", "t -> (e4' | !e3')",
                      "[SYS_TRANS]", "s' <-> e0'", "t' <-> !t",
                      "[ENV_LIVENESS]", "e0", "[SYS_LIVENESS]", "s", ""])
    spec = parse_structuredslugs(text, "batch.structuredslugs")
    ex = extract_explicit(synthesize_strategy(solve_gr1(spec)), plain=plain)
    assert ex.complete
    res = verify_strategy(spec, ex.doc)
    assert res.ok, res

    def allowed(state, nxt):
        return ((not nxt[0] or not nxt[1]) and (not state["s"] or not nxt[2])
                and (not state["t"] or nxt[4] or not nxt[3]))

    for st_ in ex.doc["states"]:
        want = sum(allowed(st_["valuation"], x) for x in product([False, True], repeat=n_env))
        assert len(st_["successors"]) == want


def test_explicit_extraction_stops_on_more_inputs_than_int64():
    # 70 unconstrained inputs: 2^70 admissible inputs per state, more than an
    # int64 holds (one initial state); the enumeration stops on the
    # transitions budget.
    from gr1kit.formats.structuredslugs import parse_structuredslugs
    from gr1kit.symbolic import extract_explicit, solve_gr1, synthesize_strategy

    env = [f"e{k}" for k in range(70)]
    text = "\n".join(["[INPUT]", *env, "[OUTPUT]", "s", "[ENV_INIT]", *(f"!{e}" for e in env),
                      "[SYS_TRANS]", "s' <-> e0'", "[SYS_LIVENESS]", "s | !s", ""])
    spec = parse_structuredslugs(text, "wide.structuredslugs")
    ex = extract_explicit(synthesize_strategy(solve_gr1(spec)), max_states=10)
    assert not ex.complete and ex.doc is None
    assert "more than 500 transitions" in ex.reason


@settings(max_examples=25, deadline=None)
@given(st.lists(_formulas(), min_size=1, max_size=4), st.integers(0, 2**32 - 1),
       st.sampled_from([1, 8 * 7, 8 * 40]))
def test_evaluate_in_slices_of_words(formulas, seed, budget):
    # With room for the values of one, a few or many words at a time, the
    # packed evaluation goes through the words in slices: the same values.
    from gr1kit.symbolic import batch
    mgr = make_manager()
    bdd = mgr.bdd
    bdd.declare(*NAMES)
    roots = {f"r{k}": _bdd(bdd, f) for k, f in enumerate(formulas)}
    rows = 5 * _PACK_ROWS + 3
    columns = np.random.default_rng(seed).random((len(NAMES), rows)) < 0.5
    compiled = CompiledBDDs(bdd, roots, NAMES)
    was = batch._EVALUATION_BYTES
    batch._EVALUATION_BYTES = budget * compiled.n_refs
    try:
        got = compiled.evaluate(np.ascontiguousarray(columns))
    finally:
        batch._EVALUATION_BYTES = was
    _assert_values(bdd, roots, columns, got)


def test_explicit_extraction_of_a_wide_game():
    # 52 state bits and the goal do not fit in a 64-bit key: the states are
    # told apart by byte strings (narrower games use integers).  The
    # automaton is checked by z3 and against its known shape: e2..e49 stay
    # false, e0 and e1 are free, s copies e0 and t alternates.
    from gr1kit.check import verify_strategy
    from gr1kit.formats.structuredslugs import parse_structuredslugs
    from gr1kit.symbolic import extract_explicit, solve_gr1, synthesize_strategy

    env = [f"e{k}" for k in range(50)]
    text = "\n".join(["[INPUT]", *env, "[OUTPUT]", "s", "t", "[ENV_INIT]", *(f"!{e}" for e in env),
                      "[ENV_TRANS]", *(f"{e}' <-> {e}" for e in env[2:]),
                      "[SYS_TRANS]", "s' <-> e0'", "t' <-> !t", "[SYS_LIVENESS]", "t", ""])
    spec = parse_structuredslugs(text, "wide.structuredslugs")
    ex = extract_explicit(synthesize_strategy(solve_gr1(spec)))
    assert ex.complete
    res = verify_strategy(spec, ex.doc)
    assert res.ok, res
    states = ex.doc["states"]
    assert all(not st_["valuation"][e] for st_ in states for e in env[2:])
    assert all(len(st_["successors"]) == 4 for st_ in states)
    vals = [tuple(st_["valuation"][v] for v in ("e0", "e1", "s", "t")) for st_ in states]
    assert len(set(vals)) == len(vals)     # no two states alike
    # after the first step: every e0 = s, with each e1 and t
    later = {v for v in vals if v[0] == v[2]}
    assert {(e0, e1, t) for e0, e1, _, t in later} == {(a, b, c) for a in (False, True)
                                                      for b in (False, True)
                                                      for c in (False, True)}


@settings(max_examples=60, deadline=None)
@given(gr1_specs(max_bits=6), st.sampled_from(["standard", "robotics"]),
       st.sampled_from([3, 10, 100_000]),
       st.sampled_from([(0.0, 0), (0.0, 0.05), (0.15, 1.0), (1e9, 0)]),
       st.sampled_from([0, 10**9]))
def test_both_enumerations_make_the_same_automaton(spec, semantics, max_states, choosing,
                                                   merged_rows):
    # The plain enumeration of a small strategy and numpy's, state for
    # state; past max_states both give the batched report.  The plain one
    # chooses outputs at each state from sys_trans and the goal's layers,
    # with no relation made (choosing (1e9, 0)), from the output functions
    # ((0, 0)), or from the one and then the other; numpy's evaluates the
    # functions of each goal apart (merged_rows 0) or a batch's goals
    # together.
    from gr1kit.symbolic import explicit, extract_explicit, solve_gr1, synthesize_strategy
    sol = solve_gr1(spec, semantics)
    if not sol.realizable:
        return
    strat = synthesize_strategy(sol, relations=False)
    was = explicit._CHOICE_OPS_PER_NODE, explicit._CHOICE_POT
    explicit._CHOICE_OPS_PER_NODE, explicit._CHOICE_POT = choosing
    try:
        a = extract_explicit(strat, max_states)
    finally:
        explicit._CHOICE_OPS_PER_NODE, explicit._CHOICE_POT = was
    if choosing[0] == 1e9 and a.complete:
        assert not strat.built      # chosen without any relation
    was = explicit._MERGED_ROWS
    explicit._MERGED_ROWS = merged_rows
    try:
        b = extract_explicit(strat, max_states, plain=False)
    finally:
        explicit._MERGED_ROWS = was
    assert (a.doc, a.complete, a.states, a.reason) == (b.doc, b.complete, b.states, b.reason)
    if a.complete:
        assert verify_strategy(spec, a.doc, semantics).ok


@settings(max_examples=30, deadline=None)
@given(gr1_specs(max_bits=6), st.sampled_from(["standard", "robotics"]))
def test_relations_made_on_demand_are_the_relations(spec, semantics):
    # A strategy made without its relations builds each when asked: goal by
    # goal or all at once, the same functions as made at once.
    from gr1kit.symbolic import solve_gr1, synthesize_strategy
    sol = solve_gr1(spec, semantics)
    if not sol.realizable:
        return
    eager = synthesize_strategy(sol)
    lazy = synthesize_strategy(sol, relations=False)
    assert not lazy.built and lazy.relation_seconds == 0.0
    last = len(eager.relations) - 1
    assert lazy.relation(last) == eager.relations[last]
    assert list(lazy.built) == [last]
    assert lazy.relations == eager.relations
    assert lazy.relation_seconds > 0


def test_the_plain_enumeration_tells_wide_states_apart():
    # 52 state bits and the goal: the keys are byte strings, ordered as
    # numpy orders them, so that both number the states alike.
    from gr1kit.symbolic import extract_explicit
    from gr1kit.symbolic.explicit import _extract_plain
    _, strat = _fifty_outputs()
    a = extract_explicit(strat)
    b = extract_explicit(strat, plain=False)
    assert a.complete and a.doc == b.doc and a.states > 8
    assert _extract_plain(strat, [_all_false(strat)], 100, None, 0.0)


def _fifty_outputs():
    """A specification of 2 inputs and 50 outputs, each copying an input,
    and its strategy."""
    from gr1kit.formats.structuredslugs import parse_structuredslugs
    from gr1kit.symbolic import solve_gr1, synthesize_strategy
    sys_ = [f"s{k}" for k in range(50)]
    text = "\n".join(["[INPUT]", "a", "b", "[OUTPUT]", *sys_, "[SYS_TRANS]",
                      *(f"{v}' <-> {'a' if k % 3 else 'b'}'" for k, v in enumerate(sys_)),
                      "[ENV_LIVENESS]", "b", "!a", "[SYS_LIVENESS]", "s0", "!s1", ""])
    spec = parse_structuredslugs(text, "wide")
    return spec, synthesize_strategy(solve_gr1(spec))


def _all_false(strat) -> dict:
    return dict.fromkeys(strat.game.x + strat.game.y, False)


def test_the_plain_enumeration_counts_the_outputs_it_chooses_in_its_budget(monkeypatch):
    # Choosing a state's outputs from its moves costs a BDD operation an
    # output bit; on a wide game with many states that is most of the
    # plain enumeration's work, so it gives up within its budget and the
    # numpy one starts (a wide map of the explorer: 100 one-hot regions).
    from gr1kit.symbolic import explicit, extract_explicit
    spec, strat = _fifty_outputs()
    one_choice = len(strat.game.yp) + 1
    chosen, real_let = [], explicit.let
    inputs = set(strat.game.xp)

    def counted(bdd, mapping, u):
        if set(mapping) == inputs:      # a choice at a state and input
            chosen.append(mapping)
        return real_let(bdd, mapping, u)
    monkeypatch.setattr(explicit, "let", counted)
    monkeypatch.setattr(explicit, "_CHOICE_OPS_PER_NODE", 1e9)   # every output chosen
    monkeypatch.setattr(explicit, "_PLAIN_MAX_STEPS", 4 * one_choice)
    assert explicit._extract_plain(strat, [_all_false(strat)], 100, None, 0.0) is None
    assert 0 < len(chosen) <= 4
    # The numpy enumeration then makes the automaton, which z3 checks.
    ex = extract_explicit(strat)
    assert ex.complete and verify_strategy(spec, ex.doc).ok


@settings(max_examples=40, deadline=None)
@given(st.lists(st.lists(_formulas(), min_size=1, max_size=3), min_size=1, max_size=4),
       st.sampled_from([5, _PACK_ROWS + 3]), st.integers(0, 2**32 - 1))
def test_a_shared_dag_compiles_each_part_as_alone(groups, rows, seed):
    # BDDs added to one SharedDAG group by group (sharing nodes across
    # groups) evaluate as each group compiled alone, and so does a part
    # made of several groups' references; each part holds only the nodes
    # its roots reach.
    from gr1kit.symbolic.batch import SharedDAG
    mgr = make_manager()
    bdd = mgr.bdd
    bdd.declare(*NAMES)
    columns = np.ascontiguousarray(np.random.default_rng(seed).random((len(NAMES), rows)) < 0.5)
    dag = SharedDAG(bdd, NAMES)
    all_refs, all_roots = {}, {}
    for g, formulas in enumerate(groups):
        roots = {(g, k): _bdd(bdd, f) for k, f in enumerate(formulas)}
        alone = CompiledBDDs(bdd, roots, NAMES)
        refs = dag.add(roots)
        part = dag.part(refs)
        assert part.n_refs == alone.n_refs
        want = alone.evaluate(columns)
        got = part.evaluate(columns)
        assert all((got[n] == want[n]).all() for n in roots)
        all_refs.update(refs)
        all_roots.update(roots)
    got = dag.part(all_refs).evaluate(columns)
    want = CompiledBDDs(bdd, all_roots, NAMES).evaluate(columns)
    assert all((got[n] == want[n]).all() for n in all_roots)


def test_a_shared_dag_refuses_a_part_outside_its_width():
    from gr1kit.symbolic.batch import SharedDAG
    mgr = make_manager()
    bdd = mgr.bdd
    bdd.declare(*NAMES)
    dag = SharedDAG(bdd, NAMES)
    dag.compile({"u": bdd.var("a") & bdd.var("b")}, 2)
    with pytest.raises(ValueError, match="support outside the columns: \\['e'\\]"):
        dag.compile({"v": bdd.var("a") | bdd.var("e")}, 4)
    with pytest.raises(ValueError, match="outside the columns"):
        SharedDAG(bdd, NAMES[:2]).compile({"w": bdd.var("c")})


def test_a_batchs_goals_evaluated_together_give_each_its_own_outputs(monkeypatch):
    # A robot on a ring of 8 cells with three goals, the environment free to
    # hold it and to meet two of the goals itself (``e``), so that states
    # reach them at different steps: a breadth-first batch holds states of
    # several goals, whose
    # outputs and goal counters are evaluated together on all the goals'
    # DAG; the automaton is the plain enumeration's and each goal apart's,
    # and z3 checks it.
    from gr1kit.formats.structuredslugs import parse_structuredslugs
    from gr1kit.symbolic import explicit, extract_explicit, solve_gr1, synthesize_strategy
    from gr1kit.symbolic.batch import SharedDAG
    spec = parse_structuredslugs("""
[INPUT]
hold
e
[OUTPUT]
pos:0...7
[SYS_INIT]
pos = 0
[SYS_TRANS]
hold' -> pos' = pos
!hold' & pos < 7 -> (pos' = pos + 1 | pos' = pos)
!hold' & pos > 0 & pos < 7 -> (pos' = pos - 1 | pos' = pos + 1 | pos' = pos)
!hold' & pos = 7 -> (pos' = 0 | pos' = 6)
[ENV_LIVENESS]
!hold
[SYS_LIVENESS]
pos = 2 | e
pos = 5 | e
pos = 7
""", "ring.structuredslugs")
    strat = synthesize_strategy(solve_gr1(spec))
    parts = []
    real_part = SharedDAG.part

    def part(self, refs, width=None):
        parts.append({name[0] for name in refs if isinstance(name, tuple)})
        return real_part(self, refs, width)
    monkeypatch.setattr(SharedDAG, "part", part)
    together = extract_explicit(strat, plain=False)
    assert any(len(goals) >= 2 for goals in parts)      # the goals were evaluated together
    monkeypatch.setattr(explicit, "_MERGED_ROWS", 0)
    apart = extract_explicit(strat, plain=False)
    plain = extract_explicit(strat)
    assert together.complete and together.doc == apart.doc == plain.doc
    assert len({st_["goal"] for st_ in together.doc["states"]}) == 3
    assert verify_strategy(spec, together.doc).ok


def test_goals_are_evaluated_together_only_where_that_costs_less():
    # Two small parts of a DAG that also holds a large BDD: evaluated apart
    # (the whole DAG stands for their union); two parts that are most of
    # the DAG: together.
    from functools import reduce
    from gr1kit.symbolic.batch import SharedDAG
    mgr = make_manager()
    bdd = mgr.bdd
    names = [f"v{k}" for k in range(24)]
    bdd.declare(*names)
    v = [bdd.var(n) for n in names]
    dag = SharedDAG(bdd, names)
    a = dag.compile({"a": v[0] & v[1]})
    b = dag.compile({"b": v[0] | v[2]})
    assert dag.merging_pays([(a, 10), (b, 10)])
    # a parity of 24 bits: 47 nodes without complement edges, 24 heights
    dag.compile({"big": reduce(lambda x, y: bdd.apply("xor", x, y), v)})
    assert not dag.merging_pays([(a, 10), (b, 10)])
    big = dag.compile({"big2": reduce(lambda x, y: bdd.apply("xor", x, y), v[1:])})
    assert dag.merging_pays([(big, 10), (big, 10)])
