"""Every operation against every zoo specification (tests/zoo.py)."""
import json

import pytest

from gr1kit.check import verify_certificate, verify_strategy
from gr1kit.formats.slugsin import dump_slugsin, parse_slugsin
from gr1kit.symbolic import (available_backends, certificate, dump_symbolic_strategy,
                             extract_explicit, load_symbolic_strategy, make_manager,
                             reachable_states, SolveOptions, solve_gr1, synthesize_strategy)
from oracle import Game
from zoo import ZOO, zoo_spec

NAMES = sorted(ZOO)
SEMANTICS = ("standard", "robotics")


def _zoo_strategy(name, semantics="standard"):
    """``(spec, solution, strategy)`` of zoo entry ``name``, or None when
    it is unrealizable under ``semantics``."""
    spec = zoo_spec(name)
    sol = solve_gr1(spec, semantics)
    return (spec, sol, synthesize_strategy(sol)) if sol.realizable else None


def _assert_verified(spec, strat, semantics="standard"):
    """The explicit strategy and the certificate both pass the z3 checker."""
    ex = extract_explicit(strat)
    assert ex.complete
    res = verify_strategy(spec, ex.doc, semantics)
    assert res.ok, res
    # The certificate with either invariant, the reachable set (default)
    # and the winning set, and either kind of output functions.
    for invariant in ("reachable", "winning"):
        for functions in ("small", "fast"):    # "auto" is one of them per goal
            cert = json.loads(json.dumps(certificate(strat, invariant=invariant,
                                                     functions=functions)))
            res = verify_certificate(spec, cert, semantics)
            assert res.ok, (invariant, functions, res)
    return ex


def test_certificate_invariant_choices():
    got = _zoo_strategy("env_held")
    _, sol, strat = got
    with pytest.raises(ValueError, match="unknown invariant"):
        certificate(strat, invariant="all")
    with pytest.raises(ValueError, match="unknown output functions"):
        certificate(strat, functions="tiny")
    with pytest.raises(ValueError, match="start states"):
        certificate(strat, invariant="winning", start=sol.winning)
    # env_held: Z is every state, the strategy reaches those with e = 0 only.
    mgr = sol.game.mgr
    reach = reachable_states(strat)
    assert sol.winning == mgr.true and reach != mgr.true
    assert reachable_states(strat, sol.winning) == mgr.true


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("backend", available_backends())
def test_verdicts(name, backend):
    spec = zoo_spec(name)
    expected = ZOO[name][1]
    options = SolveOptions(backend=backend)
    got = tuple(solve_gr1(spec, sem, options).realizable for sem in SEMANTICS)
    assert got == expected
    oracle = Game(spec)
    assert tuple(oracle.realizable(sem) for sem in SEMANTICS) == expected


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("semantics", SEMANTICS)
def test_strategies_verify(name, semantics):
    spec = zoo_spec(name)
    sol = solve_gr1(spec, semantics)
    if not sol.realizable:
        with pytest.raises(ValueError):
            synthesize_strategy(sol)
        return
    _assert_verified(spec, synthesize_strategy(sol), semantics)


def test_many_layers_verify():
    # A counter the system must drive from 0 to 20 one step at a time, while
    # the environment may hold it back: 21 layers for the goal.
    from gr1kit.formats.structuredslugs import parse_structuredslugs
    from gr1kit.symbolic.fixpoint import goal_layers
    spec = parse_structuredslugs("""
[INPUT]
hold
[OUTPUT]
c:0...20
[SYS_INIT]
c = 0
[SYS_TRANS]
hold' -> c' = c
!hold' & c < 20 -> c' = c + 1
!hold' & c = 20 -> c' = 0
[ENV_LIVENESS]
!hold
[SYS_LIVENESS]
c = 20
""", "counter.structuredslugs")
    sol = solve_gr1(spec)
    assert sol.realizable
    assert len(goal_layers(sol, 0)) >= 21
    ex = _assert_verified(spec, synthesize_strategy(sol))
    assert ex.states >= 21


def _choices_agree(spec, sol, semantics, monkeypatch):
    """The plain enumeration choosing every output at its state from
    ``sys_trans`` and the layers (no relation made; the least move found
    by a walk and bit by bit), the plain one choosing from the output
    functions, and numpy's: one automaton, which z3 checks."""
    from gr1kit.symbolic import explicit
    docs = []
    for per_node, pot, walk in ((1e9, 0, True), (1e9, 0, False), (0.0, 0, True)):
        strat = synthesize_strategy(sol, relations=False)
        monkeypatch.setattr(explicit, "_CHOICE_OPS_PER_NODE", per_node)
        monkeypatch.setattr(explicit, "_CHOICE_POT", pot)
        monkeypatch.setattr(explicit, "_WALK_CHOICES", walk)
        ex = extract_explicit(strat)
        assert ex.complete
        if per_node:
            assert not strat.built      # no relation made
        else:
            assert strat.built or not ex.states
        docs.append(ex.doc)
    docs.append(extract_explicit(strat, plain=False).doc)
    assert docs[0] == docs[1] == docs[2] == docs[3]
    assert verify_strategy(spec, docs[0], semantics).ok


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("semantics", SEMANTICS)
def test_choices_without_relations_are_the_relations_choices(name, semantics, monkeypatch):
    spec = zoo_spec(name)
    sol = solve_gr1(spec, semantics)
    if sol.realizable and not sol.env_vacuous:
        _choices_agree(spec, sol, semantics, monkeypatch)


def test_choices_without_relations_across_layers(monkeypatch):
    # A counter to be driven up past 12 and back to 0, held back at times by
    # the environment, which may also let it jump by three: the layers
    # assume no jump, so a move down from a layer can land several layers
    # lower (the layer a move aims at is only a first guess for the state
    # it finds), and a held state waits in its mode.
    from gr1kit.formats.structuredslugs import parse_structuredslugs
    from gr1kit.symbolic.fixpoint import goal_layers
    spec = parse_structuredslugs("""
[INPUT]
hold
boost
[OUTPUT]
c:0...15
[SYS_INIT]
c = 0
[SYS_TRANS]
hold' -> c' = c
!hold' & boost' -> (c' = c + 3 | c' = c - 1 | c' = c)
!hold' & !boost' -> (c' = c + 1 | c' = c - 1 | c' = c)
[ENV_LIVENESS]
!hold
[SYS_LIVENESS]
c > 12
c = 0
""", "jumps.structuredslugs")
    sol = solve_gr1(spec)
    assert sol.realizable and len(goal_layers(sol, 0)) >= 5
    _choices_agree(spec, sol, "standard", monkeypatch)


@pytest.mark.parametrize("name", NAMES)
def test_cut_off_explicit_then_certificate(name):
    # Output functions are computed per goal as reached and cached: a run
    # stopped early must leave nothing half-done.
    got = _zoo_strategy(name)
    if got is None:
        return
    spec, sol, strat = got
    short = extract_explicit(strat, max_states=1)
    full = extract_explicit(strat)
    assert full.complete
    assert short.complete == (full.states <= 1)
    assert extract_explicit(synthesize_strategy(sol)).doc == full.doc
    res = verify_certificate(spec, json.loads(json.dumps(certificate(strat))), "standard")
    assert res.ok, res


@pytest.mark.parametrize("name", NAMES)
def test_output_function_kinds_agree_where_the_choice_matters(name):
    # Explicit extraction's output functions (relation simplified first)
    # and the certificate's must pick the same move, one of the relation's,
    # on every winning state with an admissible input that has a move.
    # The certificate's with the reachable invariant pick it too on the
    # reachable states.
    from gr1kit.symbolic.certificates import certificate_functions
    from gr1kit.symbolic.strategy import output_functions, strategy_care_set
    got = _zoo_strategy(name)
    if got is None:
        return
    _, sol, strat = got
    bdd = sol.game.bdd
    reach = reachable_states(strat)
    for j, rel in enumerate(strat.relations):
        care = strategy_care_set(sol.game, rel)
        small = output_functions(strat, j)
        fast = output_functions(strat, j, small=False)
        reached = certificate_functions(strat, reach, j, "small")
        quick = certificate_functions(strat, reach, j, "fast")
        assert ([b for b, _ in small] == [b for b, _ in fast] == [b for b, _ in reached]
                == [b for b, _ in quick])
        for (b, f), (_, g), (_, h), (_, q) in zip(small, fast, reached, quick):
            assert bdd.apply("xor", f, g) & care == bdd.false, (j, b)
            assert bdd.apply("xor", h, g) & care & reach == bdd.false, (j, b)
            assert bdd.apply("xor", q, g) & care & reach == bdd.false, (j, b)
        chosen = bdd.let({b + "'": f for b, f in fast}, rel)
        assert care & ~chosen == bdd.false, j


@pytest.mark.parametrize("name", NAMES)
def test_slugsin_round_trip_keeps_verdicts(name):
    spec = zoo_spec(name)
    again = parse_slugsin(dump_slugsin(spec), "round-trip.slugsin")
    for sem in SEMANTICS:
        assert solve_gr1(again, sem).realizable == ZOO[name][1][SEMANTICS.index(sem)]


@pytest.mark.parametrize("name", NAMES)
def test_symbolic_strategy_file_round_trip(name):
    got = _zoo_strategy(name)
    if got is None:
        return
    _, sol, strat = got
    text = dump_symbolic_strategy(strat)
    # Load into the same manager: the BDDs must be the very same nodes.
    loaded = load_symbolic_strategy(text, sol.game.mgr)
    assert loaded["winning"] == sol.winning
    assert loaded["relations"] == list(strat.relations)
    # And into a fresh one: same number of satisfying assignments.
    fresh = make_manager()
    again = load_symbolic_strategy(text, fresh)
    nbits = 2 * len(sol.game.x + sol.game.y)
    for u, v in zip(again["relations"], strat.relations):
        assert fresh.bdd.count(u, nvars=nbits) == sol.game.bdd.count(v, nvars=nbits)


def test_vacuous_environments_are_flagged():
    flagged = {n for n in NAMES if solve_gr1(zoo_spec(n)).env_vacuous}
    assert flagged == {"env_init_false", "env_deadlock", "env_liveness_impossible"}
