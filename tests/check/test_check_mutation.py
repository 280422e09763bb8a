"""Mutation tests: the z3 checker agrees with the explicit oracle on broken strategies.

Correct strategies of random small specifications (built by the explicit
oracle of ``tests/oracle``) are accepted; each is then broken by one of
five mutations (drop a transition, flip a valuation bit, redirect an edge,
drop an initial state, change a goal number) and the checker's verdict --
and the set of obligations it names -- must equal the oracle's, which
decides by exhaustive exploration and an Emerson-Lei fixpoint, not z3.
"""
from __future__ import annotations

import contextlib
import copy
import random

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from gr1kit.check import OBLIGATIONS, verify_strategy
from gr1kit.check import explicit as explicit_module
from gr1kit.logic import GR1Spec, Variable, make_conjuncts, parse_formula
from gr1kit.testing import small_gr1_specs
from oracle import Game, judge_strategy, realizable_spec, strategy_document

MUTATIONS = ("drop_transition", "flip_bit", "flip_sys_bit", "redirect_edge",
             "redirect_same_input", "drop_initial", "change_goal")
SEMANTICS = st.sampled_from(["standard", "robotics"])


def mutate(spec, doc, kind, choose):
    """A copy of ``doc`` broken by mutation ``kind`` (None if not applicable).

    ``choose(lo, hi, label)`` picks an integer in ``lo..hi``.
    """
    doc = copy.deepcopy(doc)
    states = doc["states"]
    if not states:
        return None
    pick = lambda seq, label: seq[choose(0, len(seq) - 1, label)]
    if kind == "drop_transition":
        with_succ = [s for s in states if s["successors"]]
        if not with_succ:
            return None
        s = pick(with_succ, "state")
        del s["successors"][choose(0, len(s["successors"]) - 1, "k")]
    elif kind in ("flip_bit", "flip_sys_bit"):
        s = pick(states, "state")
        vs = list(spec.variables) if kind == "flip_bit" else list(spec.sys_vars)
        v = pick(vs, "variable")
        if v.is_bool:
            s["valuation"][v.name] = not s["valuation"][v.name]
        else:
            width = max(1, (v.hi - v.lo).bit_length())
            bit = choose(0, width - 1, "bit")
            s["valuation"][v.name] = v.lo + ((s["valuation"][v.name] - v.lo) ^ (1 << bit))
    elif kind in ("redirect_edge", "redirect_same_input"):
        with_succ = [s for s in states if s["successors"]]
        if not with_succ:
            return None
        s = pick(with_succ, "state")
        k = choose(0, len(s["successors"]) - 1, "k")
        if kind == "redirect_edge":
            s["successors"][k] = pick(states, "target")["id"]
        else:
            # Keep the input: only the system's answer (or the memory) changes,
            # which is what breaks safety and liveness rather than completeness.
            old = next(t for t in states if t["id"] == s["successors"][k])
            env = [v.name for v in spec.env_vars]
            same = [t for t in states if t["id"] != old["id"]
                    and all(t["valuation"][n] == old["valuation"][n] for n in env)]
            if not same:
                return None
            s["successors"][k] = pick(same, "target")["id"]
    elif kind == "drop_initial":
        if not doc["initial"]:
            return None
        del doc["initial"][choose(0, len(doc["initial"]) - 1, "k")]
    elif kind == "change_goal":
        s = pick(states, "state")
        g = choose(0, doc["goals"] - 1, "goal")  # 0..goals except the current one
        s["goal"] = g + 1 if g >= s["goal"] else g
    return doc


@contextlib.contextmanager
def _dense_limit(limit):
    saved = explicit_module._DENSE
    explicit_module._DENSE = limit
    try:
        yield
    finally:
        explicit_module._DENSE = saved


@contextlib.contextmanager
def _no_guards():
    """The checker deciding every implication whole, as before its guards."""
    saved = explicit_module._Checker._guard
    explicit_module._Checker._guard = lambda self, info, k: k
    try:
        yield
    finally:
        explicit_module._Checker._guard = saved


def _shown(f):
    """A failure as compared across checker paths: a z3-chosen input left out."""
    picked = f.obligation in ("initial", "completeness")
    return (f.obligation, f.message, f.states, None if picked else f.input, f.lasso,
            f.conjuncts)


def _hypothesis_choice(data):
    return lambda lo, hi, label: data.draw(st.integers(lo, hi), label=label)


def _categories(judgement) -> set:
    kinds = {r[0] for r in judgement.reasons}
    cats = kinds & {"initial", "safety", "completeness", "liveness"}
    if kinds - cats:
        cats.add("well-formed")
    return cats


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(small_gr1_specs(), SEMANTICS, st.data())
def test_checker_verdict_equals_oracle_on_mutants(spec, semantics, data):
    spec, game = realizable_spec(spec, semantics)
    doc = strategy_document(game, semantics)
    assert judge_strategy(spec, doc, semantics).ok
    result = verify_strategy(spec, doc, semantics)
    assert result.ok, result.describe()
    for kind in MUTATIONS:
        mutant = mutate(spec, doc, kind, _hypothesis_choice(data))
        if mutant is None:
            continue
        oracle = judge_strategy(spec, mutant, semantics)
        got = verify_strategy(spec, mutant, semantics, max_failures=1000)
        assert got.ok == oracle.ok, (kind, oracle.reasons, got.describe())
        # The sorting path for large projection spaces gives the same answer
        # as the dense table used for small ones (up to the witnesses z3
        # picks for initial and completeness failures, which are models).
        with _dense_limit(0):
            sorted_ = verify_strategy(spec, mutant, semantics, max_failures=1000)
        assert [_shown(f) for f in sorted_.failures] == [_shown(f) for f in got.failures]
        # Implications decided antecedent first give the failures deciding
        # them whole gives.
        with _no_guards():
            whole = verify_strategy(spec, mutant, semantics, max_failures=1000)
        assert [_shown(f) for f in whole.failures] == [_shown(f) for f in got.failures]
        if not oracle.behaviour_ok:
            assert not got.ok
        assert {f.obligation for f in got.failures} == _categories(oracle), \
            (kind, oracle.reasons, got.describe())
        for f in got.failures:
            assert f.obligation in OBLIGATIONS and f.message
            assert f.describe().startswith(f"[{f.obligation}]")


def _abc_spec(name, sys_safety, sys_liveness):
    """Env input ``a``, sys variables ``b`` and ``c`` (``c`` false at first),
    env liveness ``a``; the given sys safety and liveness formulas."""
    p = parse_formula
    return GR1Spec(
        variables=(Variable("a", "env"), Variable("b", "sys"), Variable("c", "sys")),
        sys_init=make_conjuncts("sys_init", [p("!c")]),
        sys_safety=make_conjuncts("sys_safety", [p(t) for t in sys_safety]),
        env_liveness=make_conjuncts("env_liveness", [p("a")]),
        sys_liveness=make_conjuncts("sys_liveness", [p(t) for t in sys_liveness]),
        name=name)


def _mutants(spec, doc, seeds):
    """``(kind, mutant)`` for every mutation kind and seed, deterministically."""
    for kind in MUTATIONS:
        for seed in range(seeds):
            rnd = random.Random(seed)
            mutant = mutate(spec, doc, kind, lambda lo, hi, label: rnd.randint(lo, hi))
            if mutant is not None:
                yield kind, mutant


# A specification on which every mutation kind is known to bite: two env
# inputs in the initial condition, a sys variable that must track the
# input, a goal that must be visited, and a transition goal.
def _tracking_spec():
    return _abc_spec("tracking", ["b' <-> a'"], ["c", "!c & c'"])


@pytest.mark.parametrize("semantics", ["standard", "robotics"])
def test_every_mutation_kind_can_break_a_strategy(semantics):
    spec = _tracking_spec()
    game = Game(spec)
    doc = strategy_document(game, semantics)
    assert verify_strategy(spec, doc, semantics).ok
    broke = {}
    for kind, mutant in _mutants(spec, doc, 40):
        oracle = judge_strategy(spec, mutant, semantics)
        got = verify_strategy(spec, mutant, semantics)
        assert got.ok == oracle.ok
        if not oracle.behaviour_ok:
            broke[kind] = broke.get(kind, 0) + 1
    # change_goal never changes behaviour (the successors are explicit); the
    # checker still rejects it as ill-formed, which the loop above checked.
    assert set(broke) >= set(MUTATIONS) - {"change_goal"}, broke


def _guarded_spec():
    # Implications whose antecedent reads fewer variables than the whole,
    # in safety (one inside a conjunction) and in goals.
    return _abc_spec("guarded", ["a' -> b'", "(c -> (b <-> c')) & (!a' -> !b')"],
                     ["b -> c", "!c -> c'"])


@pytest.mark.parametrize("semantics", ["standard", "robotics"])
def test_implications_decided_antecedent_first_give_the_same_failures(semantics):
    spec = _guarded_spec()
    game = Game(spec)
    doc = strategy_document(game, semantics)
    checker = explicit_module._Checker(
        spec, explicit_module.read_strategy(doc, spec), semantics,
        explicit_module.ExtraObligations(), 10, explicit_module.TruthMemo())
    guarded = [piece for part in ("sys_safety", "sys_liveness")
               for info in checker.parts[part] for piece in (info.pieces or (info,))
               if piece.guard is not None]
    assert len(guarded) == 5
    assert verify_strategy(spec, doc, semantics).ok
    failed = 0
    for _, mutant in _mutants(spec, doc, 20):
        oracle = judge_strategy(spec, mutant, semantics)
        got = verify_strategy(spec, mutant, semantics, max_failures=1000)
        with _no_guards():
            whole = verify_strategy(spec, mutant, semantics, max_failures=1000)
        assert got.ok == oracle.ok == whole.ok
        assert [_shown(f) for f in got.failures] == [_shown(f) for f in whole.failures]
        failed += {"safety", "liveness"} <= {f.obligation for f in got.failures}
    assert failed
