"""The checker on what gr1kit's own solver emits (the solver is not trusted).

Random small specifications (both semantics): the solver's realizability
verdict equals the explicit oracle's, and every explicit strategy and
certificate it produces passes the z3 checker.  Then the realizable slugs
examples of ``../shared/benchmarks`` and small AMBA/GenBuf instances.
"""
from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from conftest import shared_path
from gr1kit.check import verify_certificate, verify_strategy
from gr1kit.tasks import load_spec
from gr1kit.symbolic import certificate, extract_explicit, solve_gr1, synthesize_strategy
from gr1kit.symbolic.backend import export_dag
from gr1kit.symbolic.certificates import certificate_functions
from gr1kit.symbolic.strategy import reachable_states
from gr1kit.testing import small_gr1_specs
from oracle import Game


def _check_both(spec, semantics, max_states=100_000):
    sol = solve_gr1(spec, semantics)
    if not sol.realizable:
        return sol, None, None
    strat = synthesize_strategy(sol)
    explicit = extract_explicit(strat, max_states)
    res_e = verify_strategy(spec, explicit.doc, semantics) if explicit.complete else None
    res_c = verify_certificate(spec, certificate(strat), semantics)
    return sol, res_e, res_c


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(small_gr1_specs(), st.sampled_from(["standard", "robotics"]))
def test_solver_output_verifies_on_random_specs(spec, semantics):
    sol, res_e, res_c = _check_both(spec, semantics)
    assert sol.realizable == Game(spec).realizable(semantics)
    if sol.realizable:
        assert res_e is not None and res_e.ok, res_e.describe()
        assert res_c.ok, res_c.describe()


SLUGS = ["firefighting.slugsin", "multi_robot_scenario.slugsin",
         "simple_safety_example.slugsin", "single_robot_scenario.slugsin",
         "water_reservoir.slugsin", "water_reservoir.structuredslugs",
         "single_robot_scenario.structuredslugs"]


@pytest.mark.parametrize("name", SLUGS)
def test_slugs_examples_verify(name):
    path = shared_path("benchmarks", "slugs_examples", name)
    sol, res_e, res_c = _check_both(load_spec(path), "standard")
    assert sol.realizable
    assert res_e.ok, res_e.describe()
    assert res_c.ok, res_c.describe()


@pytest.mark.parametrize("name", ["amba_synt15/synt15_2.slugsin", "amba_jcss12/jcss12_2.slugsin",
                                  "genbuf/genbuf_2.slugsin", "grid_robot/grid_int_4.slugsin"])
def test_small_amba_genbuf_certificates_verify(name):
    path = shared_path("benchmarks", name)
    sol, res_e, res_c = _check_both(load_spec(path), "standard", max_states=2000)
    assert sol.realizable
    assert res_e is None or res_e.ok
    assert res_c.ok, res_c.describe()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["amba_synt15/synt15_5.slugsin", "genbuf/genbuf_5.slugsin",
                                  "amba_jcss12/jcss12_3.slugsin"])
def test_larger_certificates_verify(name):
    path = shared_path("benchmarks", name)
    sol, res_e, res_c = _check_both(load_spec(path), "standard", max_states=2000)
    assert sol.realizable and res_c.ok, res_c.describe()


def _canonical(cert, intern=None):
    """Each root of a certificate as a canonical key (the DAG hash-consed
    by (bit, primed, low, high) in ``intern``, by default a new table),
    and the number of distinct nodes seen."""
    intern = {} if intern is None else intern
    keys = [0, 1]
    for bit, primed, lo, hi in cert["nodes"]:
        keys.append(intern.setdefault((bit, primed, keys[lo], keys[hi]), len(intern) + 2))
    goals = [([(keys[layer["y"]], [keys[x] for x in layer["x"]]) for layer in g["layers"]],
              {b: keys[u] for b, u in g["outputs"].items()}) for g in cert["goals"]]
    return keys[cert["invariant"]], goals, len(intern)


MULTI_GOAL = ["genbuf/genbuf_3.slugsin", "amba_synt15/synt15_2.slugsin",
              "slugs_examples/multi_robot_scenario.slugsin"]


def _bench_spec(name):
    path = shared_path("benchmarks", name)
    return load_spec(path)


@pytest.mark.parametrize("name", MULTI_GOAL)
def test_parallel_certificate_export_equals_serial(name):
    spec = _bench_spec(name)
    strat = synthesize_strategy(solve_gr1(spec, "standard"))
    serial = certificate(strat, jobs=1)
    messages = []
    strat.outputs.clear()     # the workers compute their goals' functions afresh
    parallel = certificate(strat, jobs=2, progress=messages.append)
    assert len(strat.relations) > 1
    assert len(messages) == len(strat.relations) and "2 processes" in messages[-1]
    assert _canonical(parallel) == _canonical(serial)
    # ... and to one export of the invariant and all output functions at
    # once (no merge involved), in the same variable order.
    with strat.game.mgr.reordering_paused():
        inv = reachable_states(strat)
        roots = {"invariant": inv}
        for j in range(len(strat.relations)):
            roots.update(((j, b), f) for b, f in certificate_functions(strat, inv, j))
        nodes, refs = export_dag(strat.game.bdd, roots)
    intern, keys = {}, [0, 1]
    for name, lo, hi in nodes:
        bit, primed = (name[:-1], True) if name.endswith("'") else (name, False)
        keys.append(intern.setdefault((bit, primed, keys[lo], keys[hi]), len(intern) + 2))
    inv, goals, _ = _canonical(parallel, intern)
    assert inv == keys[refs["invariant"]]
    assert [g[1] for g in goals] == [{b: keys[refs[(j, b)]] for b in g[1]}
                                     for j, g in enumerate(goals)]
    # Every node written once: as many nodes as distinct ones.
    assert len(parallel["nodes"]) == _canonical(parallel)[2]
    res = verify_certificate(spec, parallel, "standard")
    assert res.ok, res.describe()


@pytest.mark.parametrize("name", MULTI_GOAL)
def test_parallel_strategy_relations_equal_serial(name):
    spec = _bench_spec(name)
    sol = solve_gr1(spec, "standard")
    serial = synthesize_strategy(sol, jobs=1)
    messages = []
    parallel = synthesize_strategy(sol, jobs=2, progress=messages.append)
    n = len(serial.relations)
    assert n > 1
    assert parallel.relations == serial.relations
    # Progress counts every goal, this process's and the forked one's.
    assert [m.split()[2] for m in messages] == [f"{k}/{n}" for k in range(1, n + 1)]
    assert "2 processes" in messages[-1]
    res = verify_certificate(spec, certificate(parallel, jobs=1), "standard")
    assert res.ok, res.describe()
    explicit = extract_explicit(parallel, 10_000)    # synt15_2 (23532 states) stops
    if explicit.complete:
        res = verify_strategy(spec, explicit.doc, "standard")
        assert res.ok, res.describe()


def test_parallel_strategy_constants_and_failed_process(monkeypatch, tmp_path):
    """A constant relation comes back as such; goals a forked process failed
    on are computed by the parent, so the relations are still the same."""
    import time

    from gr1kit.symbolic import strategy as mod

    sol = solve_gr1(_bench_spec("genbuf/genbuf_3.slugsin"), "standard")
    serial = synthesize_strategy(sol, jobs=1).relations
    real = mod._goal_relation
    parent = os.getpid()
    bdd = sol.game.bdd

    def in_child(kind, j):
        """Record that the forked process took goal ``j``; slow the parent
        down so that the forked process takes some goals."""
        if os.getpid() == parent:
            time.sleep(0.2)
            return False
        (tmp_path / f"{kind}{j}").write_text("")
        return True

    def constants(game, j, *rest):
        in_child("const", j)
        return bdd.true if j % 2 else bdd.false

    monkeypatch.setattr(mod, "_goal_relation", constants)
    got = synthesize_strategy(sol, jobs=2).relations
    assert got == tuple(bdd.true if j % 2 else bdd.false for j in range(len(serial)))
    assert list(tmp_path.glob("const*")), "the forked process took no goal"

    def fails_when_forked(game, j, *rest):
        if in_child("fail", j):
            raise MemoryError("a forked process runs out of memory")
        return real(game, j, *rest)

    monkeypatch.setattr(mod, "_goal_relation", fails_when_forked)
    assert synthesize_strategy(sol, jobs=2).relations == serial
    assert list(tmp_path.glob("fail*")), "the forked process took no goal"


def test_auto_output_functions_choose_per_goal(monkeypatch):
    # "auto": the small kind for a goal whose relation has fewer nodes than
    # the threshold, the fast kind for the others; a certificate the
    # checker accepts either way.
    from gr1kit.symbolic import certificates as certificate_module
    spec = _bench_spec("genbuf/genbuf_10.slugsin")
    strat = synthesize_strategy(solve_gr1(spec, "standard"))
    sizes = sorted(len(r) for r in strat.relations)
    threshold = sizes[len(sizes) // 2]
    monkeypatch.setattr(certificate_module, "SMALL_FUNCTIONS_NODES", threshold)
    mgr = strat.game.mgr
    with mgr.reordering_paused():
        inv = reachable_states(strat)
        kinds = set()
        for j, rel in enumerate(strat.relations):
            small = certificate_functions(strat, inv, j, "small")
            fast = certificate_functions(strat, inv, j, "fast")
            auto = certificate_functions(strat, inv, j, "auto")
            assert small != fast, j      # else the choice would not show
            want = "small" if len(rel) < threshold else "fast"
            assert auto == (small if want == "small" else fast), j
            assert certificate_module.function_kind(strat, j) == want, j
            assert certificate_module.function_kind(strat, j, "fast") == "fast", j
            kinds.add(want)
    assert kinds == {"small", "fast"}
    res = verify_certificate(spec, certificate(strat), "standard")
    assert res.ok, res.describe()


def test_strategy_from_a_solve_in_two_processes_is_verified():
    # Two processes from the first goal on, some layers from the partner:
    # the strategy built from those layers passes the z3 checker, explicit
    # and as a certificate.
    from gr1kit.symbolic import SolveOptions, encode_spec, solve_game
    spec = _bench_spec("genbuf/genbuf_5.slugsin")
    sol = solve_game(encode_spec(spec), "standard", SolveOptions(jobs=2, fork_after=0.0))
    assert sol.iterations["processes"] == 2 and sol.realizable
    strat = synthesize_strategy(sol)
    explicit = extract_explicit(strat, 100_000)
    assert explicit.complete
    assert verify_strategy(spec, explicit.doc, "standard").ok
    res = verify_certificate(spec, certificate(strat), "standard")
    assert res.ok, res.describe()


def _pipeline_in_a_pool_worker(path):
    # Run in a daemonic multiprocessing worker, which may not have children:
    # every stage asked for two processes must fall back to one.
    from gr1kit.symbolic import SolveOptions, encode_spec, solve_game
    spec = load_spec(path)
    sol = solve_game(encode_spec(spec), "standard", SolveOptions(jobs=2, fork_after=0.0))
    strat = synthesize_strategy(sol, jobs=2)
    cert = certificate(strat, jobs=2)
    res = verify_certificate(spec, cert, "standard", jobs=2)
    return sol.iterations["processes"], sol.realizable, res.ok, dict(res.stats)["jobs"]


def test_pipeline_in_a_pool_worker_stays_in_one_process():
    import multiprocessing
    path = shared_path("benchmarks", "genbuf", "genbuf_5.slugsin")
    with multiprocessing.get_context("fork").Pool(1) as pool:
        processes, realizable, ok, jobs = pool.apply(_pipeline_in_a_pool_worker, (path,))
    assert (processes, realizable, ok, jobs) == (1, True, True, 1)


def test_strategy_workers_are_the_first_to_go_when_memory_runs_out(monkeypatch, tmp_path):
    """A forked strategy worker asks the kernel to pick it before this
    process when memory runs out (its goals would be computed here)."""
    import time

    from gr1kit.symbolic import processes
    from gr1kit.symbolic import strategy as mod
    path = "/proc/self/oom_score_adj"
    if not os.path.exists(path) or processes.no_children():
        pytest.skip("needs Linux's oom_score_adj and fork")
    sol = solve_gr1(_bench_spec("genbuf/genbuf_3.slugsin"), "standard")
    serial = synthesize_strategy(sol, jobs=1).relations
    with open(path) as f:
        mine = f.read().strip()
    parent = os.getpid()
    real = mod._goal_relation

    def record(game, j, *rest):
        if os.getpid() == parent:
            time.sleep(0.2)     # so that the forked worker takes some goals
        else:
            with open(path) as f:
                (tmp_path / f"adj{j}").write_text(f.read().strip())
        return real(game, j, *rest)

    monkeypatch.setattr(mod, "_goal_relation", record)
    got = synthesize_strategy(sol, jobs=2).relations
    seen = [p.read_text() for p in tmp_path.glob("adj*")]
    assert seen and set(seen) == {"1000"}
    with open(path) as f:
        assert f.read().strip() == mine
    assert got == serial
