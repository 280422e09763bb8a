"""Classification and unrealizable cores (gr1kit.symbolic.unrealizable).

The core is checked three ways: by the lead's solver on the re-encoded
sub-specification, by the explicit-state oracle (tests/oracle: enumeration,
no BDDs), and against the class the oracle assigns.
"""
import gc
import itertools
import weakref

import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

from gr1kit.formats.structuredslugs import parse_structuredslugs
from gr1kit.symbolic import SolveOptions, encode_spec, solve_game, solve_gr1
from gr1kit.symbolic.fixpoint import env_vacuous, winning_set
from gr1kit.symbolic.unrealizable import RealizabilityOracle, diagnose, quickxplain, subgame
from gr1kit.testing import gr1_specs
from oracle import Game

# dd.autoref: a CUDD manager costs ~0.1 s to allocate, and these tests build
# hundreds; the backends agree (tests/symbolic/test_symbolic_backends.py) and
# the benchmark tests below use CUDD.
BACKEND = "autoref"
OPTIONS = SolveOptions(backend=BACKEND)
# dd's manager can report "nodes still referenced" when the collector frees
# it in a cycle with its BDDs (hypothesis keeps such cycles); it is noise, not
# a failure, and collected after each test (conftest.collected_after) it comes
# out here, under this filter.
pytestmark = [pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning"),
              pytest.mark.usefixtures("collected_after")]
SMALL = gr1_specs(max_bits=4, max_conjuncts=3, max_leaves=5)
SETTINGS = settings(max_examples=30, deadline=None,
                    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])


def sys_ids(spec):
    return [c.id for p in ("sys_init", "sys_safety", "sys_liveness") for c in spec.part(p)]


def keep_only(spec, ids):
    """The spec with every env conjunct and only the sys conjuncts ``ids``."""
    return spec.without([c for c in sys_ids(spec) if c not in set(ids)])


# -- QuickXplain on its own -------------------------------------------------

@given(st.lists(st.frozensets(st.integers(0, 7), min_size=1, max_size=3), min_size=1,
                max_size=4),
       st.permutations(range(8)))
def test_quickxplain_finds_a_minimal_conflict(family, order):
    def fails(s):
        return any(m <= set(s) for m in family)

    core = quickxplain((), tuple(order), fails)
    assert fails(core)
    for c in core:
        assert not fails([d for d in core if d != c])
    assert set(core) <= set(order)


def test_quickxplain_refuses_when_nothing_fails():
    with pytest.raises(ValueError):
        quickxplain((), (1, 2), lambda s: False)


def test_quickxplain_leaves_no_cycle_holding_its_predicate():
    # What fails holds (in a diagnosis: the oracle, its game and every BDD
    # of it) goes with the last reference, not at the next collection.
    class Held:
        pass
    held = Held()
    gone = weakref.ref(held)

    def fails(s, held=held):
        return {2, 4} <= set(s)
    was = gc.isenabled()
    gc.disable()
    try:
        assert quickxplain((), (1, 2, 3, 4, 5), fails) == (2, 4)
        del fails, held
        assert gone() is None
    finally:
        if was:
            gc.enable()


def test_quickxplain_background_alone():
    assert quickxplain((9,), (1, 2), lambda s: 9 in s) == ()


# -- sub-games and warm starts ----------------------------------------------

@SETTINGS
@given(SMALL, st.data())
def test_subgame_is_the_reencoded_subspec(spec, data):
    ids = sys_ids(spec)
    chosen = data.draw(st.lists(st.sampled_from(ids), unique=True) if ids else st.just([]))
    game = encode_spec(spec, backend=BACKEND)
    sub = subgame(game, chosen)
    z = winning_set(sub)
    again = solve_gr1(keep_only(spec, chosen), options=OPTIONS)
    n = len(game.x) + len(game.y)
    assert sub.bdd.count(z, nvars=n) == again.game.bdd.count(again.winning, nvars=n)
    for sem in ("standard", "robotics"):
        oracle = RealizabilityOracle(game, sem)
        assert oracle.is_realizable(chosen) == solve_gr1(keep_only(spec, chosen), sem, OPTIONS).realizable


@SETTINGS
@given(SMALL)
def test_warm_start_reaches_the_same_fixpoint(spec):
    game = encode_spec(spec, backend=BACKEND)
    z = solve_game(game).winning
    ids = sys_ids(spec)
    looser = winning_set(subgame(game, ids[: len(ids) // 2]))   # a superset of Z
    assert winning_set(game, looser) == z
    assert winning_set(game) == z


def test_monotonicity_saves_fixpoints():
    # Two conflicting safety lines and three harmless ones: QuickXplain asks
    # more questions than it runs fixpoints (answers by monotonicity), and
    # warm starts never change an answer.
    spec = parse_structuredslugs("""[INPUT]
a
[OUTPUT]
b
c
[SYS_TRANS]
c' -> a'
b'
!b'
c -> c'
a' -> c'
""")
    d = diagnose(encode_spec(spec, backend=BACKEND))
    assert d.class_ == "safety"
    assert d.core == ("SYS_TRANS:2", "SYS_TRANS:3")
    assert d.solves < d.queries


# -- the core, on random unrealizable specifications -------------------------

@pytest.mark.parametrize("semantics", ["standard", "robotics"])
def test_random_cores(semantics):
    @SETTINGS
    @given(SMALL)
    def check(spec):
        game = encode_spec(spec, backend=BACKEND)
        assume(not solve_game(game, semantics).realizable)
        d = diagnose(game, semantics)
        assert not d.realizable
        assert set(d.core) <= set(sys_ids(spec))
        kept = d.core + d.background
        # By the solver, on the re-encoded sub-specification ...
        assert not solve_gr1(keep_only(spec, kept), semantics, OPTIONS).realizable
        for c in d.core:
            assert solve_gr1(keep_only(spec, [k for k in kept if k != c]), semantics,
                             OPTIONS).realizable
        # ... and by the explicit oracle.
        assert not Game(keep_only(spec, kept)).realizable(semantics)
        for c in d.core:
            assert Game(keep_only(spec, [k for k in kept if k != c])).realizable(semantics)
        # The class is what enumeration says.
        init = [c.id for c in spec.sys_init]
        safety = [c.id for c in spec.sys_safety]
        if semantics == "standard" and not Game(keep_only(spec, init)).realizable(semantics):
            want = "unsatisfiable_init"
        elif not Game(keep_only(spec, init + safety)).realizable(semantics):
            want = "safety"
        else:
            want = "liveness"
        assert d.class_ == want
        if want == "liveness":
            assert any(c in {x.id for x in spec.sys_liveness} for c in d.core)
        else:
            assert not any(c in {x.id for x in spec.sys_liveness} for c in d.core)
    check()


@SETTINGS
@given(SMALL)
def test_realizable_specs_have_no_core(spec):
    game = encode_spec(spec, backend=BACKEND)
    sol = solve_game(game)
    assume(sol.realizable)
    d = diagnose(game)
    assert d.class_ == ("vacuous" if sol.env_vacuous else "realizable")
    assert d.core == ()
    assert d.env_vacuous == sol.env_vacuous == env_vacuous(game)


@SETTINGS
@given(SMALL)
def test_env_core_is_minimal(spec):
    game = encode_spec(spec, backend=BACKEND)
    assume(env_vacuous(game))
    d = diagnose(game)
    sys_all = sys_ids(spec)
    env_all = [c.id for p in ("env_init", "env_safety", "env_liveness") for c in spec.part(p)]
    assert set(d.env_core) <= set(env_all)
    assert env_vacuous(subgame(game, sys_all, d.env_core))
    for c in d.env_core:
        assert not env_vacuous(subgame(game, sys_all, [e for e in d.env_core if e != c]))


# -- the zoo of named specifications -----------------------------------------

ZOO_CLASSES = {
    # name: (standard class, core), (robotics class, core)
    "trivial": (("realizable", ()), ("realizable", ())),
    "sys_init_false": (("unsatisfiable_init", ("SYS_INIT:1",)), ("vacuous", ())),
    "env_init_false": (("vacuous", ()), ("vacuous", ())),
    "sys_deadlock": (("safety", ("SYS_INIT:1", "SYS_TRANS:1")), ("safety", ("SYS_TRANS:1",))),
    "env_deadlock": (("vacuous", ()), ("vacuous", ())),
    "unrealizable_liveness": (("liveness", ("SYS_LIVENESS:1",)),
                              ("liveness", ("SYS_LIVENESS:1",))),
    "moore_predict": (("safety", ("SYS_TRANS:1",)), ("safety", ("SYS_TRANS:1",))),
    "init_choice": (("realizable", ()), ("liveness", ("SYS_TRANS:1", "SYS_LIVENESS:1"))),
}


@pytest.mark.parametrize("name", sorted(ZOO_CLASSES))
def test_zoo_classes(name):
    from zoo import zoo_spec
    spec = zoo_spec(name)
    for sem, (cls, core) in zip(("standard", "robotics"), ZOO_CLASSES[name]):
        game = encode_spec(spec, backend=BACKEND)
        d = diagnose(game, sem)
        if cls == "vacuous" and name == "sys_init_false":
            # Robotics: no initial state at all, so the obligation is empty;
            # realizable, and the environment *can* play: not env-vacuous.
            assert d.realizable and d.class_ == "realizable"
            continue
        assert (d.class_, d.core) == (cls, core), sem
