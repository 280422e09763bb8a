"""SolveOptions and solve_gr1 with a manager kept across solves."""
import pytest
from hypothesis import given, settings, strategies as st

from gr1kit.symbolic import SolveOptions, available_backends, make_manager, solve_gr1
from gr1kit.testing import gr1_specs
from oracle import Game
from test_symbolic_oracle import symbolic_winning_states
from zoo import zoo_spec


@settings(max_examples=20, deadline=None)
@given(st.lists(gr1_specs(max_bits=4), min_size=2, max_size=4),
       st.sampled_from(["standard", "robotics"]))
def test_a_kept_manager_solves_each_spec_as_a_fresh_one(specs, semantics):
    """One manager for several specifications in turn (as the explorer
    keeps one for a run): each solve is encoded in it, gives the oracle's
    Z and the fresh manager's verdict, and races no rival."""
    mgr = make_manager()
    for spec in specs:
        sol = solve_gr1(spec, semantics, SolveOptions(jobs=2, fork_after=0.0), mgr=mgr)
        assert sol.game.mgr is mgr
        assert "rival_won" not in sol.iterations
        assert symbolic_winning_states(sol) == Game(spec).winning()
        fresh = solve_gr1(spec, semantics, SolveOptions(jobs=1))
        assert sol.realizable == fresh.realizable
        assert sol.env_vacuous == fresh.env_vacuous


def test_a_kept_manager_shares_goals_but_never_races():
    spec = zoo_spec("integer_counter")
    mgr = make_manager()
    shared = solve_gr1(spec, options=SolveOptions(jobs=2, fork_after=0.0, keep_layers=False,
                                                  parallel="goals"), mgr=mgr)
    if mgr.name == "cudd":
        assert shared.iterations["processes"] == 2
    with pytest.raises(ValueError, match="parallel='orders'.*choose one of None, 'goals'"):
        solve_gr1(spec, options=SolveOptions(parallel="orders"), mgr=mgr)
    other = "autoref" if mgr.name == "cudd" else "cudd"
    with pytest.raises(ValueError, match=f"given manager is {mgr.name!r}"):
        solve_gr1(spec, options=SolveOptions(backend=other), mgr=mgr)


@pytest.mark.skipif("autoref" not in available_backends(), reason="needs dd.autoref")
def test_the_options_backend_makes_the_manager():
    sol = solve_gr1(zoo_spec("integer_counter"), options=SolveOptions(backend="autoref"))
    assert sol.game.mgr.name == "autoref"


@pytest.mark.parametrize("field, value, choices", [
    ("backend", "sylvan", "choose one of auto, cudd, autoref"),
    ("parallel", "both", "choose one of None, 'orders', 'goals'"),
    ("jobs", 0, "None or a positive integer"),
    ("jobs", 1.5, "None or a positive integer"),
    ("jobs", True, "None or a positive integer"),
    ("fork_after", -1.0, "None or a number of seconds >= 0"),
    ("fork_after", float("nan"), "None or a number of seconds >= 0"),
    ("keep_layers", "yes", "True or False"),
    ("recycle", 1, "True or False"),
    ("reuse", None, "True or False"),
    ("reordering", 0, "True or False"),
    ("wait_for_rival", "no", "True or False"),
])
def test_bad_options_name_the_valid_choices(field, value, choices):
    with pytest.raises(ValueError) as e:
        SolveOptions(**{field: value})
    assert choices in str(e.value) and repr(value) in str(e.value)


def test_options_are_frozen_and_good_values_pass():
    opts = SolveOptions(backend="cudd", jobs=3, parallel="goals", fork_after=0, keep_layers=False)
    assert (opts.jobs, opts.parallel, opts.fork_after) == (3, "goals", 0)
    with pytest.raises(AttributeError):
        opts.jobs = 1


def test_an_unknown_semantics_is_refused_before_encoding():
    with pytest.raises(ValueError, match="choose one of standard, robotics"):
        solve_gr1(zoo_spec("integer_counter"), "slugs")
