"""Incremental re-synthesis reuses one BDD manager (its bits, its order, the
BDDs of unchanged conjuncts, its priming map) and the checker's memo; what
it computes must be what a solve from scratch computes (proofs/resynthesis.md).

Random maps grow by one region at a time, under both region encodings:
after each growth the winning set (as a set of valuations), the verdict
and the z3 verification of the controller are those of a fresh manager.
The whole suite runs with every direct CUDD call cross-checked against
dd's own (tests/conftest.py), so a stale priming map would fail here too.
"""
import random

import pytest
from hypothesis import given, settings, strategies as st

from gr1kit.check import TruthMemo, verify_strategy
from gr1kit.lang import CompileOptions, InitialState, Topology, Vocabulary, compile_english
from gr1kit.lang.resynthesis import order_goals, recompile
from gr1kit.maps import adjacency_graph, random_convex_partition
from gr1kit.symbolic import SolveOptions, make_manager, solve_gr1
from gr1kit.symbolic.counter import decode
from gr1kit.synthesis import SynthesisOptions, synthesize

ONE = SolveOptions(jobs=1, parallel="goals")


def winning_valuations(sol) -> frozenset:
    game = sol.game
    bits = set(game.x + game.y)
    return frozenset(tuple(sorted(decode(game, a).items()))
                     for a in game.mgr.bdd.pick_iter(sol.winning, care_vars=bits))


def growth_sequence(seed: int, encoding: str):
    """A random map, revealed one region at a time (each adjacent to the
    known ones), and the task over each known map."""
    rng = random.Random(seed)
    m = random_convex_partition(rng.randint(4, 7), rng)
    g = adjacency_graph(m)
    order = [m.regions[0].name]
    while len(order) < len(m.regions):
        frontier = sorted({n for r in order for n in g.neighbors(r)} - set(order))
        order.append(rng.choice(frontier))
    vocab = Vocabulary(("person", "found"), ("guide", "re-synthesize"))
    text_of = lambda known: "\n".join([  # noqa: E731
        "Environment starts with false", "Robot starts with false",
        f"Group Rooms is {', '.join(known)}",
        "If you are not activating guide then visit all Rooms",
        f"If you are activating guide then visit {order[0]}",
        "guide is set on person and reset on false",
        "If you are sensing found then do re-synthesize and add to Rooms",
        "If you are sensing found then stay there",
        "If you are not sensing found then do not re-synthesize",
        "Infinitely often not found"])
    sub = g.subgraph(order[:2])
    base = compile_english(text_of(order[:2]), vocab, Topology(tuple(order[:2]),
                                                                tuple(sub.edges())),
                           CompileOptions(encoding=encoding, semantics="robotics"))
    yield base
    for k in range(3, len(order) + 1):
        known = order[:k]
        sub = g.subgraph(known)
        topo = Topology(tuple(known), tuple(sub.edges()))
        # What the explorer does: the group re-expanded, the state captured
        # (somewhere known), the goals by Algorithm 2.
        grown = recompile(base, topology=topo, groups={"Rooms": tuple(known)},
                          initial_state=InitialState.of(rng.choice(known[:-1])))
        new = [x for x in grown.goal_ids if x not in base.goal_ids]
        grown = recompile(grown, goal_order=order_goals(base.goal_ids,
                                                        rng.randrange(len(base.goal_ids) + 1),
                                                        new, rng.choice(("dfs", "bfs"))))
        base = grown
        yield grown


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10_000), encoding=st.sampled_from(["onehot", "int"]))
def test_a_kept_manager_solves_each_growth_as_a_fresh_one(seed, encoding):
    mgr = make_manager("cudd")
    for task in growth_sequence(seed, encoding):
        kept = solve_gr1(task.spec, "robotics", ONE, mgr=mgr)
        fresh = solve_gr1(task.spec, "robotics", ONE)
        assert kept.realizable == fresh.realizable
        assert winning_valuations(kept) == winning_valuations(fresh)


def test_the_pipeline_with_a_kept_manager_and_memo_gives_verified_controllers():
    mgr, memo = make_manager("cudd"), TruthMemo()
    tasks = list(growth_sequence(7, "onehot"))
    assert len(tasks) >= 3
    for task in tasks:
        kept = synthesize(task.spec, SynthesisOptions(jobs=1), manager=mgr, memo=memo)
        fresh = synthesize(task.spec, SynthesisOptions(jobs=1))
        assert kept.realizable == fresh.realizable
        if kept.realizable:
            assert kept.verified is True and fresh.verified is True
            # The memo's truth values are z3's: a check with a fresh memo of
            # the kept manager's controller agrees.
            assert verify_strategy(task.spec, kept.explicit_doc, "robotics").ok
    assert memo.truths


def test_formulas_of_an_earlier_game_are_reused_only_with_the_same_bits(monkeypatch):
    """A conjunct's BDD is reused when its formula and its integers' bit
    layout are the earlier game's; a location range that needs another bit
    (the integer encoding, one more region) makes a new one."""
    import gr1kit.symbolic.game as game_module
    encoded = []
    real = game_module.formula_to_bdd

    def counting(mgr, formula, layout, tick=None):
        encoded.append(formula)
        return real(mgr, formula, layout, tick)
    monkeypatch.setattr(game_module, "formula_to_bdd", counting)
    mgr = make_manager("cudd")
    onehot = list(growth_sequence(3, "onehot"))
    first = solve_gr1(onehot[0].spec, "robotics", ONE, mgr=mgr).game
    encoded.clear()
    second = solve_gr1(onehot[1].spec, "robotics", ONE, mgr=mgr).game
    again = {c.formula for _, c in onehot[0].spec.conjuncts()}
    assert again & {c.formula for _, c in onehot[1].spec.conjuncts()}
    assert not again & set(encoded)     # none of the first game's encoded again
    # "If you are activating guide then visit <first region>": the same formula
    guide = onehot[0].spec.sys_liveness[-1].id
    assert onehot[1].spec.conjunct(guide).formula == onehot[0].spec.conjunct(guide).formula
    assert first.conjunct_bdds[guide] == second.conjunct_bdds[guide]
    ints = list(growth_sequence(3, "int"))     # 2 locations (1 bit), then 3 (2 bits)
    mgr = make_manager("cudd")
    a = solve_gr1(ints[0].spec, "robotics", ONE, mgr=mgr).game
    b = solve_gr1(ints[1].spec, "robotics", ONE, mgr=mgr).game
    assert len(a.layout.bits("region")) == 1 and len(b.layout.bits("region")) == 2
    assert ints[0].spec.conjunct(guide).formula == ints[1].spec.conjunct(guide).formula
    assert a.conjunct_bdds[guide] != b.conjunct_bdds[guide]
    assert winning_valuations(solve_gr1(ints[1].spec, "robotics", ONE)) == \
        winning_valuations(solve_gr1(ints[1].spec, "robotics", ONE, mgr=mgr))


def test_a_solve_in_its_own_manager_remembers_no_formulas():
    """Remembering a game's conjuncts hashes every formula; a manager made
    for one solve (and its rival's) ends with it, so nothing is recorded,
    and the game is the same."""
    task = next(growth_sequence(5, "onehot"))
    own = solve_gr1(task.spec, "robotics", ONE)
    assert own.game.mgr.formulas == {}
    mgr = make_manager("cudd")
    kept = solve_gr1(task.spec, "robotics", ONE, mgr=mgr)
    assert len(mgr.formulas) == len({c.formula for _, c in task.spec.conjuncts()}) > 0
    assert winning_valuations(own) == winning_valuations(kept)


@pytest.mark.parametrize("incremental", [True, False])
def test_the_explorer_runs_the_same_task_either_way(tmp_path, incremental):
    import os
    from gr1kit.run import RunOptions, explore
    ex = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "examples")
    s = explore(os.path.join(ex, "example1_search_rescue.task.json"),
                os.path.join(ex, "example1_search_rescue.events.json"),
                str(tmp_path / "run"), RunOptions(steps=12, incremental=incremental)).summary
    assert [(e["region"], e["goal_order"], e["history"]["passed"])
            for e in s["resyntheses"]] == [
        ("danger1", ["L7[danger1]", "L7[r3]", "L6", "L7[r2]"], True),
        ("safe1", ["L6", "L7[r2]", "L7[danger1]", "L7[r3]"], True)]
