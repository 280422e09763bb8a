"""Counter-strategies and counter-runs (gr1kit.symbolic.counter).

The explicit counter-strategy is judged by enumeration and graph algorithms
(``oracle.judge_counterstrategy``): against every system strategy
of the *full* specification it forces a deadlock or a violation of
``GF env -> GF sys``.
"""
import copy

import pytest
from hypothesis import HealthCheck, assume, given, settings

from gr1kit.formats.structuredslugs import parse_structuredslugs
from gr1kit.symbolic import encode_spec, solve_game
from gr1kit.symbolic.unrealizable import diagnose, subgame
from gr1kit.symbolic.counter import (counter_run, counter_strategy, encode_values,
                                     extract_counter, losing_initial)
from gr1kit.testing import gr1_specs
from oracle import Game, evaluate, judge_counterstrategy, valuations

BACKEND = "autoref"   # see test_explain_core.py
pytestmark = [pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning"),
              pytest.mark.usefixtures("collected_after")]
SMALL = gr1_specs(max_bits=4, max_conjuncts=3, max_leaves=5)
SETTINGS = settings(max_examples=30, deadline=None,
                    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])


@SETTINGS
@given(SMALL)
def test_env_winning_set_is_the_complement(spec):
    for sem in ("standard", "robotics"):
        game = encode_spec(spec, backend=BACKEND)
        z = solve_game(game, sem).winning
        assert counter_strategy(game, sem).winning == ~z
        # and the complement of the oracle's winning set, state by state
        oracle = Game(spec)
        zo = oracle.winning()
        w = counter_strategy(game, sem).winning
        for s in oracle.states:
            a = encode_values(game, oracle.dicts[s])
            assert (game.bdd.let(a, w) == game.bdd.true) == (s not in zo)


def _check_run(spec, run):
    """A counter-run is a real play of ``spec`` that the system loses."""
    steps = [{**s.env, **s.sys} for s in run.steps]
    if run.end == "no_initial":
        return
    assert all(evaluate(c.formula, steps[0]) for c in spec.env_init)
    assert all(evaluate(c.formula, steps[0]) for c in spec.sys_init)
    pairs = list(zip(steps, steps[1:]))
    if run.end == "loop":
        pairs.append((steps[-1], steps[run.loop_start]))
    for cur, nxt in pairs:
        assert all(evaluate(c.formula, cur, nxt) for c in spec.env_safety)
        assert all(evaluate(c.formula, cur, nxt) for c in spec.sys_safety)
    if run.end == "deadlock":
        cur = steps[-1]
        nxt_env = run.final_input
        assert all(evaluate(c.formula, cur, {**nxt_env, **run.steps[-1].sys})
                   for c in spec.env_safety)
        for s2 in valuations(spec.sys_vars):
            assert not all(evaluate(c.formula, cur, {**nxt_env, **s2}) for c in spec.sys_safety)
    else:
        assert run.end == "loop"
        loop = pairs[run.loop_start:]
        for c in spec.env_liveness:
            assert any(evaluate(c.formula, a, b) for a, b in loop)
        missed = [c.id for c in spec.sys_liveness
                  if not any(evaluate(c.formula, a, b) for a, b in loop)]
        assert missed and tuple(missed) == run.blocked_goals


@pytest.mark.parametrize("semantics", ["standard", "robotics"])
def test_counterstrategy_beats_every_system(semantics):
    @SETTINGS
    @given(SMALL)
    def check(spec):
        game = encode_spec(spec, backend=BACKEND)
        assume(not solve_game(game, semantics).realizable)
        d = diagnose(game, semantics)
        for strat_game in (game, subgame(game, d.core + d.background)):
            cs = counter_strategy(strat_game, semantics)
            ex = extract_counter(cs, game, max_states=5000)
            assert ex.complete
            why = judge_counterstrategy(spec, ex.doc, semantics)
            assert why is None, why
            _check_run(spec, counter_run(cs, game))
    check()


def test_judge_rejects_broken_counterstrategies():
    # The judge must be able to fail: mutate a correct counter-strategy.
    spec = parse_structuredslugs("""[INPUT]
a
b
[OUTPUT]
x
[ENV_LIVENESS]
a
[SYS_LIVENESS]
x & b
""")
    game = encode_spec(spec, backend=BACKEND)
    cs = counter_strategy(game)
    doc = extract_counter(cs, game).doc
    assert judge_counterstrategy(spec, doc) is None
    dropped = copy.deepcopy(doc)
    st = next(s for s in dropped["states"] if len(s["successors"]) > 1)
    st["successors"].pop()
    assert "legal moves" in judge_counterstrategy(spec, dropped)
    lazy = copy.deepcopy(doc)       # the env stops meeting its goal a
    for s in lazy["states"]:
        s["input"] = {**s["input"], "a": False}
        for t in s["successors"]:
            lazy["states"][t]["valuation"]["a"] = False
    assert judge_counterstrategy(spec, lazy) is not None


def test_deadlock_run_and_losing_initial():
    spec = parse_structuredslugs("""[INPUT]
a
[OUTPUT]
b
[SYS_TRANS]
a' -> !b'
a' -> b'
""")
    game = encode_spec(spec, backend=BACKEND)
    cs = counter_strategy(game)
    x0, starts = losing_initial(cs)
    assert len(starts) == 2                  # the system may start with b or !b
    run = counter_run(cs)
    assert run.end == "deadlock" and run.final_input == {"a": True}
    assert len(run.steps) == 1


def test_realizable_has_no_losing_initial():
    spec = parse_structuredslugs("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb' <-> a'\n")
    cs = counter_strategy(encode_spec(spec, backend=BACKEND))
    with pytest.raises(ValueError):
        losing_initial(cs)
