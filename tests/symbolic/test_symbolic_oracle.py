"""The symbolic solver against the explicit-state oracle on random games."""
import os
import random
from dataclasses import replace

import pytest
from hypothesis import example, given, settings, strategies as st

from conftest import shared_path
from gr1kit.logic.bitblast import value_of_bits
from gr1kit.symbolic import (SolveOptions, extract_explicit, reachable_states, solve_gr1,
                             synthesize_strategy)
from gr1kit.symbolic.certificates import certificate_functions
from gr1kit.testing import gr1_specs
from oracle import Game, evaluate
from zoo import zoo_spec

ONE = SolveOptions(jobs=1)
TWO_AT_ONCE = SolveOptions(jobs=2, fork_after=0.0)   # the second process from the first goal


def _oracle_state(game, a, prime=""):
    """The oracle state (values in declaration order) of assignment ``a``
    (its primed bits with ``prime="'"``), or None when a value is out of
    range."""
    state = []
    for v in game.spec.variables:
        if v.is_bool:
            state.append(a[v.name + prime])
        else:
            value = value_of_bits([a[b + prime] for b in game.layout.bits(v.name)], v.lo)
            if not v.lo <= value <= v.hi:
                return None
            state.append(value)
    return tuple(state)


def symbolic_states(game, u):
    """A BDD over ``x, y`` as a set of oracle states (in range only)."""
    out = set()
    for a in game.bdd.pick_iter(u, care_vars=set(game.x + game.y)):
        s = _oracle_state(game, a)
        if s is not None:
            out.add(s)
    return out


def symbolic_winning_states(sol):
    """Z as a set of oracle states (in-range valuations only)."""
    return symbolic_states(sol.game, sol.winning)


def symbolic_moves(game, rel):
    """A relation over ``x, y, x', y'`` as a set of oracle (state, state)
    pairs (in-range valuations only)."""
    out = set()
    care = set(game.x + game.y + game.xp + game.yp)
    for a in game.bdd.pick_iter(rel, care_vars=care):
        s, t = _oracle_state(game, a), _oracle_state(game, a, "'")
        if s is not None and t is not None:
            out.add((s, t))
    return out


@settings(max_examples=80)
@given(gr1_specs(max_bits=5), st.sampled_from(["standard", "robotics"]))
@example(zoo_spec("integer_chase"), "standard")
@example(zoo_spec("init_choice"), "robotics")
def test_verdict_and_winning_set_match_oracle(spec, semantics):
    oracle = Game(spec)
    sol = solve_gr1(spec, semantics)
    assert symbolic_winning_states(sol) == oracle.winning()
    assert sol.realizable == oracle.realizable(semantics)


@settings(max_examples=60)
@given(gr1_specs(max_bits=5))
@example(zoo_spec("integer_chase"))
@example(zoo_spec("integer_counter"))
@example(zoo_spec("two_waits"))
def test_strategy_relation_is_the_rank_rule(spec):
    # Each goal's relation allows exactly the moves of the rank rule
    # (proofs/gr1-fixpoint.md, section 3), computed by the oracle from its
    # own iterates; every way of collecting the moves (one disjunction, or
    # three apart above strategy._MANY_LAYERS layers, each added up one
    # piece at a time or, above strategy._BALANCED_NODES, as a balanced
    # tree; the layers conjoined with the allowed moves first or not, the
    # choice strategy._narrow_first makes per specification) is checked.
    from gr1kit.symbolic import goal_layers
    from gr1kit.symbolic import strategy as m
    sol = solve_gr1(spec)
    if not sol.realizable:
        return
    strat = synthesize_strategy(sol)
    game = sol.game
    saved = m._MANY_LAYERS, m._BALANCED_NODES
    ways = []
    try:
        with game.mgr.reordering_paused():
            z_next = game.prime(sol.winning)
            allowed = game.sys_trans & sol.winning
            layers = [goal_layers(sol, j) for j in range(len(game.sys_live))]
            for narrow in (True, False):
                for m._MANY_LAYERS, m._BALANCED_NODES in (
                        saved, (0, saved[1]), (0, 0)):
                    ways.append(tuple(m._goal_relation(game, j, ls, z_next, allowed, narrow)
                                      for j, ls in enumerate(layers)))
    finally:
        m._MANY_LAYERS, m._BALANCED_NODES = saved
    assert ways == [strat.relations] * len(ways)
    oracle = Game(spec)
    for j, rel in enumerate(strat.relations):
        assert symbolic_moves(sol.game, rel) == oracle.strategy_moves(j), j


def _solved_with_oracle(spec):
    """``(solution, strategy, oracle)`` of a realizable ``spec``
    (standard semantics), else None."""
    sol = solve_gr1(spec)
    if not sol.realizable:
        return None
    return sol, synthesize_strategy(sol), Game(spec)


@settings(max_examples=60)
@given(gr1_specs(max_bits=5), st.randoms(use_true_random=False))
@example(zoo_spec("two_waits"), random.Random(0))
@example(zoo_spec("env_held"), random.Random(0))
def test_reachable_states_match_oracle(spec, rnd):
    # The certificate's invariant: the states the strategy relations reach
    # from the initial states inside Z (and from extra start states).
    got = _solved_with_oracle(spec)
    if got is None:
        return
    sol, strat, oracle = got
    game = sol.game
    assert symbolic_states(game, reachable_states(strat)) == oracle.reachable()
    start = rnd.sample(oracle.states, min(2, len(oracle.states)))
    bdd = game.mgr.false
    for s in start:
        bdd = bdd | _state_bdd(game, s)
    assert symbolic_states(game, reachable_states(strat, bdd)) == oracle.reachable(start)


@settings(max_examples=60)
@given(gr1_specs(max_bits=5))
@example(zoo_spec("env_held"))
@example(zoo_spec("two_waits"))
def test_certificate_functions_pick_oracle_moves(spec):
    # Every kind of the certificate's output functions, with either
    # invariant, picks exactly one move at each invariant state and input
    # env safety allows, and it is a move of the oracle's rank rule.
    got = _solved_with_oracle(spec)
    if got is None:
        return
    sol, strat, oracle = got
    game = sol.game
    bdd = game.bdd
    reach = reachable_states(strat)
    for inv, states in ((reach, oracle.reachable()), (sol.winning, oracle.winning())):
        asked = sorted((s, x) for s in states for x, _ in oracle.moves[s])
        for j in range(len(strat.relations)):
            allowed = oracle.strategy_moves(j)
            for kind in ("small", "fast"):
                chosen = inv & game.env_trans
                for b, f in certificate_functions(strat, inv, j, kind):
                    chosen = chosen & bdd.apply("equiv", bdd.var(b + "'"), f)
                picked = symbolic_moves(game, chosen)
                assert picked <= allowed, (j, kind)
                assert sorted((s, _input(oracle, t)) for s, t in picked) == asked, (j, kind)


def _input(oracle, t):
    """The env values of oracle state ``t``."""
    return tuple(t[i] for i in oracle.env)


def _state_bdd(game, s):
    """The BDD of oracle state ``s``."""
    bits = {}
    for v, value in zip(game.spec.variables, s):
        if v.is_bool:
            bits[v.name] = value
        else:
            bits.update((b, bool(((value - v.lo) >> k) & 1))
                        for k, b in enumerate(game.layout.bits(v.name)))
    return game.bdd.cube(bits)


@pytest.mark.parametrize("plain", [True, False], ids=["plain", "numpy"])
@settings(max_examples=40)
@given(gr1_specs(max_bits=5), st.sampled_from(["standard", "robotics"]),
       st.randoms(use_true_random=False))
def test_explicit_strategy_never_violates_safety_nor_gets_stuck(plain, spec, semantics, rnd):
    sol = solve_gr1(spec, semantics)
    if not sol.realizable:
        return
    ex = extract_explicit(synthesize_strategy(sol), plain=plain)
    assert ex.complete
    doc = ex.doc
    oracle = Game(spec)
    states = doc["states"]
    env_names = [v.name for v in spec.env_vars]
    for _ in range(5):
        if not doc["initial"]:
            break
        q = states[rnd.choice(doc["initial"])]
        for _step in range(15):
            cur = q["valuation"]
            # Every admissible input has exactly one successor.
            allowed = {tuple(sorted(zip(oracle.env_names, x)))
                       for x, _ in oracle.moves[tuple(cur[v.name] for v in spec.variables)]}
            offered = [tuple(sorted((n, states[s]["valuation"][n]) for n in env_names))
                       for s in q["successors"]]
            assert sorted(offered) == sorted(allowed)
            if not q["successors"]:
                break
            nxt = states[rnd.choice(q["successors"])]
            for c in spec.sys_safety:
                assert evaluate(c.formula, cur, nxt["valuation"]), c.id
            q = nxt


@settings(max_examples=40)
@given(gr1_specs(max_bits=5))
@example(zoo_spec("integer_counter"))
def test_fixpoint_recycling_changes_nothing(spec):
    """Warm-started X iterations, reused goals and kept layers give the same
    Z and the same iterates as the textbook iteration (and as the oracle)."""
    from gr1kit.symbolic import encode_spec, goal_layers, solve_game
    game = encode_spec(spec)
    plain = solve_game(game, options=SolveOptions(recycle=False, keep_layers=False,
                                                  reuse=False))
    warm = solve_game(game, options=SolveOptions(recycle=True, keep_layers=True))
    assert plain.winning == warm.winning
    assert plain.iterations["goals_reused"] == 0
    assert warm.iterations["X"] <= plain.iterations["X"]
    for j in range(len(game.sys_live)):
        assert goal_layers(warm, j) == goal_layers(plain, j)
    assert symbolic_winning_states(warm) == Game(spec).winning()
    for recycle in (False, True):   # reuse alone, and reuse without recycling
        other = solve_game(game, options=SolveOptions(recycle=recycle, keep_layers=True,
                                                      reuse=not recycle))
        assert other.winning == plain.winning
        for j in range(len(game.sys_live)):
            assert goal_layers(other, j) == goal_layers(plain, j)


def _textbook_layers(game, z, goal):
    """``mu Y. \\/_i nu X. Z & Cpre((J & Z') | Y' | (!J^e_i & X'))`` as
    written: every iterate renamed to primes afresh, each ``X`` from ``Z``
    until unchanged, ``Y`` until unchanged; the layers ``(Y_r, [X_r_i])``
    up to the first ``Y_r`` equal to ``Z`` (where the solver stops)."""
    from gr1kit.symbolic.fixpoint import cpre
    mgr = game.mgr
    layers, y = [], mgr.false
    while True:
        xs = []
        for env_goal in game.env_live:
            x = z
            while True:
                x_new = z & cpre(game, (goal & game.prime(z)) | game.prime(y)
                                 | (~env_goal & game.prime(x)))
                if x_new == x:
                    break
                x = x_new
            xs.append(x)
        y_new = y
        for x in xs:
            y_new = y_new | x
        if y_new == y:
            return layers
        layers.append((y_new, xs))
        if y_new == z:
            return layers
        y = y_new


@settings(max_examples=60)
@given(gr1_specs(max_bits=5))
@example(zoo_spec("one_helpful_wait"))
@example(zoo_spec("two_waits"))
def test_layers_are_the_textbook_iterates(spec):
    """The solver's kept iterates (early stops, primes reused rather than
    renamed, recycled X starts) are the textbook iteration's, at its Z, and
    that Z is the oracle's."""
    from gr1kit.symbolic import encode_spec, goal_layers, solve_game
    game = encode_spec(spec)
    sol = solve_game(game)
    assert symbolic_winning_states(sol) == Game(spec).winning()
    for j, goal in enumerate(game.sys_live):
        assert goal_layers(sol, j) == _textbook_layers(game, sol.winning, goal)


def test_one_helpful_wait_stops_an_x_at_y():
    """The zoo game above reaches the X = Y stop in a step after which Y
    still grows (so the prime kept for that X is used)."""
    from gr1kit.symbolic import encode_spec, goal_layers, solve_game
    game = encode_spec(zoo_spec("one_helpful_wait"))
    sol = solve_game(game)
    layers = goal_layers(sol, 0)
    stopped = [r for r, (y_r, xs) in enumerate(layers[1:], 1)
               if xs[0] == layers[r - 1][0] and y_r != sol.winning]
    assert stopped


@settings(max_examples=40)
@given(gr1_specs(max_bits=5))
@example(zoo_spec("free_output"))
def test_cpre_is_the_textbook_cpre_and_matches_oracle(spec):
    # cpre quantifies the primed sys bits sys_trans does not read from its
    # target first: the same set as forall x'. (rho_e -> exists y'.
    # (rho_s & T)) on the targets of the X iterations, and the oracle's Z.
    from gr1kit.symbolic import encode_spec, goal_layers, solve_game
    from gr1kit.symbolic.fixpoint import cpre
    game = encode_spec(spec)
    mgr = game.mgr
    sol = solve_game(game)
    assert symbolic_winning_states(sol) == Game(spec).winning()
    z_p = game.prime(sol.winning)
    targets = [z_p, mgr.true, mgr.false]
    for j, goal in enumerate(game.sys_live):
        targets.append(goal & z_p)
        for y, xs in goal_layers(sol, j):
            targets += [(goal & z_p) | game.prime(y)]
            targets += [~env & game.prime(x) for env, x in zip(game.env_live, xs)]
    for t in targets:
        textbook = mgr.forall(game.xp, ~game.env_trans
                              | mgr.exist(game.yp, game.sys_trans & t))
        assert cpre(game, t) == textbook


@settings(max_examples=40)
@given(gr1_specs(max_bits=5), st.integers(0, 3))
@example(zoo_spec("integer_counter"), 1)
def test_recycled_x_without_final_sets_starts_from_z(spec, keep):
    # A goal whose Y reached Z stops without the unchanging step, so its
    # hint for the next round has no X sets beyond its length (None): those
    # X iterations start from Z.  Hint: the goal's iterates at Z = true, cut
    # to ``keep`` layers (an upper bound, proofs/gr1-fixpoint.md 1 (c)).
    from gr1kit.symbolic import encode_spec, solve_game
    from gr1kit.symbolic.fixpoint import mu_y
    game = encode_spec(spec)
    z = solve_game(game).winning
    mgr = game.mgr
    n_env = len(game.env_live)
    for goal in game.sys_live:
        first = []
        mu_y(game, mgr.true, goal, {"Y": 0, "X": 0}, first)
        plain, warm = [], []
        want = mu_y(game, z, goal, {"Y": 0, "X": 0}, plain)
        got = mu_y(game, z, goal, {"Y": 0, "X": 0}, warm,
                    hint=(first[:keep], [None] * n_env))
        assert got == want and warm == plain


@pytest.mark.parametrize("name", ["integer_counter", "integer_chase"])
def test_reused_goals_are_exercised(name):
    """These zoo games reuse a goal (so the property test above exercises
    reuse on them), and give the oracle's Z and the textbook iterates."""
    from gr1kit.symbolic import encode_spec, goal_layers, solve_game
    spec = zoo_spec(name)
    game = encode_spec(spec)
    sol = solve_game(game)
    plain = solve_game(game, options=SolveOptions(recycle=False, keep_layers=False,
                                                  reuse=False))
    assert sol.iterations["goals_reused"] >= 1
    assert sol.winning == plain.winning
    assert symbolic_winning_states(sol) == Game(spec).winning()
    for j in range(len(game.sys_live)):
        assert goal_layers(sol, j) == goal_layers(plain, j)


@settings(max_examples=40)
@given(gr1_specs(max_bits=5), st.sampled_from(["standard", "robotics"]))
@example(zoo_spec("integer_counter"), "standard")
def test_grouped_bit_pairs_and_paused_reordering_change_nothing(spec, semantics):
    """Grouping each bit with its primed copy for reordering (the default)
    gives the same verdict and Z as ungrouped bits, and as the oracle; the
    strategy relations built with reordering paused are the same functions
    as with dynamic reordering left on."""
    from gr1kit.symbolic import encode_spec, solve_game
    grouped = solve_game(encode_spec(spec, group_pairs=True), semantics)
    plain = solve_game(encode_spec(spec, group_pairs=False), semantics)
    assert grouped.realizable == plain.realizable
    z = symbolic_winning_states(grouped)
    assert z == symbolic_winning_states(plain) == Game(spec).winning()
    if grouped.realizable:
        game = grouped.game
        paused = synthesize_strategy(grouped)
        import contextlib
        game.mgr.reordering_paused = contextlib.nullcontext
        live = synthesize_strategy(grouped)
        assert paused.relations == live.relations


def _solve_with_budget_firing(spec):
    """Solve with the reordering budget firing at its first check."""
    import gr1kit.symbolic.backend as backend
    from gr1kit.symbolic import encode_spec, solve_game
    saved = (backend._BUDGET_CHECK_SECONDS, backend.REORDERING_BUDGET_MIN_SECONDS,
             backend.REORDERING_BUDGET_FRACTION)
    backend._BUDGET_CHECK_SECONDS, backend.REORDERING_BUDGET_MIN_SECONDS = 0.0, 0.0
    backend.REORDERING_BUDGET_FRACTION = -1.0
    try:
        return solve_game(encode_spec(spec))
    finally:
        (backend._BUDGET_CHECK_SECONDS, backend.REORDERING_BUDGET_MIN_SECONDS,
         backend.REORDERING_BUDGET_FRACTION) = saved


@settings(max_examples=25)
@given(gr1_specs(max_bits=5))
def test_reordering_budget_changes_nothing(spec):
    """With the budget firing at once (reordering off from the first check
    on, wherever that falls) the solver gives the oracle's Z."""
    sol = _solve_with_budget_firing(spec)
    assert symbolic_winning_states(sol) == Game(spec).winning()


def test_reordering_budget_fires_in_the_encoding_and_fixpoint():
    sol = _solve_with_budget_firing(zoo_spec("integer_counter"))
    if sol.game.mgr.name == "cudd":
        assert sol.game.mgr.reordering_stopped is not None
    assert symbolic_winning_states(sol) == Game(zoo_spec("integer_counter")).winning()


@settings(max_examples=30, deadline=None)
@given(gr1_specs(max_bits=5))
@example(zoo_spec("integer_counter"))
@example(zoo_spec("integer_chase"))
@example(zoo_spec("late_goal"))
def test_two_processes_change_nothing(spec):
    """With a partner process forked before the first goal (jobs=2,
    fork_after=0), Z, the verdict and every goal's layers (some computed
    in the partner and sent back as DDDMP files) are the textbook
    iteration's, and Z is the oracle's."""
    from gr1kit.symbolic import encode_spec, goal_layers, solve_game
    game = encode_spec(spec)
    sol = solve_game(game, options=TWO_AT_ONCE)
    n = len(game.sys_live)
    assert sol.iterations["processes"] == (2 if n >= 2 else 1)
    plain = solve_game(game, options=ONE)
    assert plain.iterations["processes"] == 1
    assert sol.winning == plain.winning and sol.realizable == plain.realizable
    for j, goal in enumerate(game.sys_live):
        assert goal_layers(sol, j) == _textbook_layers(game, sol.winning, goal)
    assert symbolic_winning_states(sol) == Game(spec).winning()
    # Without layers to send back, the same Z.
    bare = solve_game(game, options=SolveOptions(jobs=2, fork_after=0.0, keep_layers=False))
    assert bare.winning == plain.winning and bare.layers is None


def _failing_partner(when):
    """A stand-in for ``processes._partner_main`` that fails at ``when``:
    ``"start"`` (exits before any goal), ``"round"`` (an error at its first
    goal of the second round) or ``"layers"`` (an error when asked for the
    layers)."""
    from gr1kit.symbolic import processes
    real = processes._partner_main

    class Conn:
        """The partner's end of the pipe, noting when a round message came."""
        def __init__(self, conn):
            self._conn, self.rounds = conn, 0

        def recv(self):
            msg = self._conn.recv()
            self.rounds += msg[0] == "round"
            return msg

        def __getattr__(self, name):
            return getattr(self._conn, name)

    def main(conn, parent_end, goals, left, ends, z, tmp):
        if when == "start":
            os._exit(1)
        conn = Conn(conn)
        run = goals.run

        def failing_run(j, z):
            if when == "round" and conn.rounds:
                raise MemoryError("out of memory (a test)")
            return run(j, z)
        goals.run = failing_run
        if when == "layers":
            goals.layers = lambda: 1 / 0
        real(conn, parent_end, goals, left, ends, z, tmp)
    return main


@pytest.mark.parametrize("when", ["start", "round", "layers"])
def test_a_failed_partner_leaves_its_goals_here(monkeypatch, when):
    from gr1kit.symbolic import encode_spec, goal_layers, processes, solve_game
    from gr1kit.tasks import load_spec
    spec = load_spec(shared_path("benchmarks", "genbuf", "genbuf_5.slugsin"))
    game = encode_spec(spec)
    plain = solve_game(game, options=ONE)
    assert plain.iterations["Z"] >= 2     # so that there is a second round
    monkeypatch.setattr(processes, "_partner_main", _failing_partner(when))
    sol = solve_game(game, options=TWO_AT_ONCE)
    assert sol.iterations["processes"] == 2
    assert sol.winning == plain.winning and sol.realizable
    for j in range(len(game.sys_live)):
        assert goal_layers(sol, j) == goal_layers(plain, j)


def test_fixpoint_jobs():
    from gr1kit.symbolic import encode_spec
    from gr1kit.symbolic.solver import fixpoint_jobs
    two = encode_spec(zoo_spec("integer_counter"))
    one = encode_spec(zoo_spec("one_helpful_wait"))
    assert fixpoint_jobs(two.mgr, 2, 2) == 2
    assert fixpoint_jobs(two.mgr, 2, 8) == 2
    assert fixpoint_jobs(two.mgr, 2, 1) == 1
    assert fixpoint_jobs(one.mgr, 1, 2) == 1
    # By default two processes only for a solve that keeps no layers.
    assert fixpoint_jobs(two.mgr, 2) == 1
    cpus = os.cpu_count() or 1
    assert fixpoint_jobs(two.mgr, 2, keep_layers=False) == (2 if cpus >= 2 else 1)
    slow = encode_spec(zoo_spec("integer_counter"), backend="autoref")
    assert fixpoint_jobs(slow.mgr, 2, 2) == 1


@pytest.mark.parametrize("race", [False, True])
def test_no_fork_means_one_process(monkeypatch, tmp_path, race):
    # Where the fork fails (no memory, no process slot), the solve goes on
    # in one process and leaves no directory, with a partner or a rival.
    import multiprocessing
    import tempfile
    from gr1kit.symbolic import encode_spec, goal_layers, solve_game
    real = multiprocessing.get_context

    class NoFork:
        def __init__(self, ctx):
            self._ctx = ctx

        def __getattr__(self, name):
            return getattr(self._ctx, name)

        def Process(self, *args, **kw):
            proc = self._ctx.Process(*args, **kw)

            def start():
                raise OSError(11, "Resource temporarily unavailable")
            proc.start = start
            return proc

    monkeypatch.setattr(multiprocessing, "get_context", lambda m: NoFork(real(m)))
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    spec = zoo_spec("late_goal")
    game = encode_spec(spec)
    sol = solve_game(game, options=TWO_AT_ONCE, race_spec=spec if race else None)
    assert sol.iterations["processes"] == 1 and "rival_won" not in sol.iterations
    assert list(tmp_path.iterdir()) == []
    plain = solve_game(game, options=ONE)
    assert sol.winning == plain.winning
    for j in range(len(game.sys_live)):
        assert goal_layers(sol, j) == goal_layers(plain, j)


def _report_oom_score(conn, parent_end, tmp):
    parent_end.close()
    with open("/proc/self/oom_score_adj") as f:
        conn.send(int(f.read()))
    os._exit(0)


def test_forked_helpers_are_the_first_to_go_when_memory_runs_out(tmp_path):
    """A partner or a rival (forked by ``_fork``) asks the kernel to pick
    it before this process when memory runs out; this process is left
    as it was."""
    from gr1kit.symbolic import processes
    path = "/proc/self/oom_score_adj"
    if not os.path.exists(path) or processes.no_children():
        pytest.skip("needs Linux's oom_score_adj and fork")
    with open(path) as f:
        mine = int(f.read())
    conn, proc = processes._fork(_report_oom_score, (), str(tmp_path), duplex=False)
    try:
        assert conn.recv() == 1000
    finally:
        processes._stop(proc, conn, str(tmp_path), ask=False)
    with open(path) as f:
        assert int(f.read()) == mine


# The parent waits for a racing rival's answer, so that the rival wins.
RIVAL_FIRST = SolveOptions(jobs=2, fork_after=0.0, wait_for_rival=True)


@settings(max_examples=30, deadline=None)
@given(gr1_specs(max_bits=5), st.sampled_from(["standard", "robotics"]))
@example(zoo_spec("integer_counter"), "standard")
@example(zoo_spec("integer_chase"), "standard")
@example(zoo_spec("init_choice"), "robotics")
def test_a_rival_that_wins_the_race_changes_nothing(spec, semantics):
    """With a rival forked before the first goal and let win (it encodes
    the spec afresh with the variables declared in reverse), Z, the
    verdict and every goal's layers, loaded here from its DDDMP files
    after this manager takes on its order, are the textbook iteration's,
    and Z is the oracle's."""
    from gr1kit.symbolic import encode_spec, goal_layers, solve_game
    game = encode_spec(spec)
    sol = solve_game(game, semantics, RIVAL_FIRST, race_spec=spec)
    bare = solve_game(game, semantics, replace(RIVAL_FIRST, keep_layers=False, parallel="orders"),
                      race_spec=spec)
    if game.mgr.name != "cudd":
        assert sol.iterations["processes"] == 1
        return
    assert sol.iterations["processes"] == 2 and sol.iterations["rival_won"] == 1
    assert bare.iterations["rival_won"] == 1 and bare.layers is None
    plain = solve_game(game, semantics, ONE)
    assert sol.winning == plain.winning == bare.winning
    assert sol.realizable == plain.realizable == bare.realizable
    assert sol.env_vacuous == plain.env_vacuous
    for j, goal in enumerate(game.sys_live):
        assert goal_layers(sol, j) == _textbook_layers(game, sol.winning, goal)
    assert symbolic_winning_states(sol) == Game(spec).winning()


class _SeeRival:
    """Record whether ``solve_gr1`` handed ``solve_game`` a rival started
    while the game was encoded (a context manager: hypothesis runs many
    examples per test)."""

    def __enter__(self):
        from gr1kit.symbolic import solver
        self.handed = []
        real = self._real = solver.solve_game

        def spy(*args, **kw):
            self.handed.append(kw.get("rival") is not None)
            return real(*args, **kw)
        solver.solve_game = spy
        return self

    def __exit__(self, *exc):
        from gr1kit.symbolic import solver
        solver.solve_game = self._real


@settings(max_examples=25, deadline=None)
@given(gr1_specs(max_bits=5), st.sampled_from(["standard", "robotics"]))
@example(zoo_spec("integer_counter"), "standard")
@example(zoo_spec("init_choice"), "robotics")
def test_a_rival_started_while_encoding_changes_nothing(spec, semantics):
    """``solve_gr1`` starts its rival during the encoding (here at its
    first tick, fork_after=0; a spec with no conjunction to tick on forks
    it before the first goal); let win, it gives the oracle's Z and
    verdict, and every goal's layers are the textbook iteration's in the
    order taken on."""
    from gr1kit.symbolic import goal_layers
    with _SeeRival() as race:
        sol = solve_gr1(spec, semantics, RIVAL_FIRST)
    game = sol.game
    if game.mgr.name != "cudd":
        assert sol.iterations["processes"] == 1 and race.handed == [False]
        return
    assert sol.iterations["processes"] == 2 and sol.iterations["rival_won"] == 1
    assert symbolic_winning_states(sol) == Game(spec).winning()
    plain = solve_gr1(spec, semantics, ONE)
    assert sol.realizable == plain.realizable and sol.env_vacuous == plain.env_vacuous
    for j, goal in enumerate(game.sys_live):
        assert goal_layers(sol, j) == _textbook_layers(game, sol.winning, goal)


def test_the_rival_starts_during_the_encoding(monkeypatch, tmp_path):
    """On a spec with conjunctions the rival is forked while encoding
    (handed to solve_game), and only when the layers are kept; no process
    and no directory is left."""
    import multiprocessing
    import tempfile
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    before = set(multiprocessing.active_children())
    spec = zoo_spec("integer_counter")
    with _SeeRival() as race:
        kept = solve_gr1(spec, options=RIVAL_FIRST)
        bare = solve_gr1(spec, options=replace(RIVAL_FIRST, keep_layers=False))
        one = solve_gr1(spec, options=replace(RIVAL_FIRST, jobs=1))
    if kept.game.mgr.name != "cudd":
        pytest.skip("racing needs dd.cudd")
    assert race.handed == [True, False, False]
    assert kept.iterations["rival_won"] == 1
    assert set(multiprocessing.active_children()) <= before
    assert list(tmp_path.iterdir()) == []
    assert "rival_won" not in bare.iterations and "rival_won" not in one.iterations


@pytest.mark.parametrize("long_encoding", [True, False])
def test_a_realizability_check_races_only_after_a_long_encoding(
        monkeypatch, tmp_path, long_encoding):
    """Without layers and without ``parallel``, ``solve_gr1`` races when
    the encoding took ``RACE_ENCODING_SECONDS`` (here 0: always) and else
    shares the goals (here: never races), stopping a rival it forked
    during the encoding.  The verdict and Z are the oracle's either way;
    no process and no directory is left."""
    import multiprocessing
    import tempfile
    from gr1kit.symbolic import solver
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.setattr(solver, "RACE_ENCODING_SECONDS",
                        0.0 if long_encoding else float("inf"))
    before = set(multiprocessing.active_children())
    spec = zoo_spec("integer_counter")
    with _SeeRival() as race:
        sol = solve_gr1(spec, options=replace(RIVAL_FIRST, keep_layers=False))
        goals = solve_gr1(spec, options=replace(RIVAL_FIRST, keep_layers=False,
                                                parallel="goals"))
    assert set(multiprocessing.active_children()) <= before
    assert list(tmp_path.iterdir()) == []
    assert symbolic_winning_states(sol) == Game(spec).winning()
    assert sol.realizable == goals.realizable and sol.layers is None
    if sol.game.mgr.name != "cudd":
        return
    assert race.handed == [long_encoding, False]
    assert sol.iterations["processes"] == 2 == goals.iterations["processes"]
    assert ("rival_won" in sol.iterations) == long_encoding
    assert "rival_won" not in goals.iterations
    if long_encoding:
        assert sol.iterations["rival_won"] == 1


@pytest.mark.parametrize("where", ["encoding", "solve"])
def test_a_failure_after_the_rival_started_stops_it(monkeypatch, tmp_path, where):
    """An error (a timeout's, say) in the encoding after the rival was
    forked, or in the solve it was handed to, stops the rival: no process
    and no directory is left, and the error reaches the caller."""
    import multiprocessing
    import tempfile
    from gr1kit.symbolic import encode_spec, processes, solver
    if encode_spec(zoo_spec("late_goal")).mgr.name != "cudd":
        pytest.skip("racing needs dd.cudd")
    monkeypatch.setattr(processes, "_rival_main", _rival_stand_in("slow"))
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    real_encode = solver.encode_spec
    started = []

    class Stop(Exception):
        pass

    def encode(spec, mgr=None, tick=None, **kw):
        game = real_encode(spec, mgr=mgr, tick=tick, **kw)
        tick()
        started.append(len(multiprocessing.active_children()))
        if where == "encoding":
            raise Stop
        return game

    def solve(*args, **kw):
        raise Stop
    monkeypatch.setattr(solver, "encode_spec", encode)
    if where == "solve":
        monkeypatch.setattr(solver, "solve_game", solve)
    before = set(multiprocessing.active_children())
    with pytest.raises(Stop):
        solve_gr1(zoo_spec("late_goal"), options=SolveOptions(jobs=2, fork_after=0.0))
    assert started and started[0] >= 1          # the rival was running
    assert set(multiprocessing.active_children()) <= before
    assert list(tmp_path.iterdir()) == []


def test_a_rival_handed_to_a_solve_that_does_not_race_is_stopped(monkeypatch, tmp_path):
    import multiprocessing
    import tempfile
    from gr1kit.symbolic import encode_spec, processes, solve_game
    spec = zoo_spec("late_goal")
    game = encode_spec(spec)
    if game.mgr.name != "cudd":
        pytest.skip("racing needs dd.cudd")
    monkeypatch.setattr(processes, "_rival_main", _rival_stand_in("slow"))
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    before = set(multiprocessing.active_children())
    rival = processes.OrderRace(lambda: None)
    with pytest.raises(ValueError, match="racing solve"):
        solve_game(game, options=SolveOptions(jobs=2, parallel="goals"), race_spec=spec,
                   rival=rival)
    assert set(multiprocessing.active_children()) <= before
    assert list(tmp_path.iterdir()) == []


def test_encoding_ticks_change_nothing():
    """``encode_spec(tick=...)`` calls it and builds the same BDDs."""
    from gr1kit.symbolic import encode_spec
    spec = zoo_spec("integer_counter")
    plain = encode_spec(spec)
    ticks = []
    again = encode_spec(spec, mgr=plain.mgr, tick=lambda: ticks.append(1))
    assert ticks
    for name in ("env_init", "sys_init", "env_trans", "sys_trans", "env_live", "sys_live"):
        assert getattr(again, name) == getattr(plain, name)


def test_a_rival_that_wins_gives_a_verified_strategy():
    """The strategy built on a rival's Z and layers, in the order taken
    from it, is verified by z3 and matches the plain solve's automaton."""
    from gr1kit.check import verify_strategy
    spec = zoo_spec("integer_counter")
    sol = solve_gr1(spec, options=RIVAL_FIRST)
    if sol.game.mgr.name == "cudd":
        assert sol.iterations["rival_won"] == 1
    ex = extract_explicit(synthesize_strategy(sol))
    assert ex.complete
    res = verify_strategy(spec, ex.doc)
    assert res.ok, res
    plain = extract_explicit(synthesize_strategy(solve_gr1(spec, options=ONE)))
    assert len(ex.doc["states"]) == len(plain.doc["states"])


def _rival_stand_in(how):
    """A stand-in for ``processes._rival_main``: ``"slow"`` never answers
    (the parent wins), ``"exit"`` dies at once, ``"error"`` reports an
    error."""
    import time as _time

    def main(conn, parent_end, *args):
        parent_end.close()
        if how == "slow":
            _time.sleep(600)
        elif how == "error":
            conn.send(("error", "MemoryError: a test"))
        os._exit(1)
    return main


@pytest.mark.parametrize("how", ["slow", "exit", "error"])
def test_a_rival_that_loses_or_fails_changes_nothing(monkeypatch, tmp_path, how):
    """The parent finishes alone and stops the rival; no process and no
    directory is left."""
    import multiprocessing
    import tempfile
    from gr1kit.symbolic import encode_spec, goal_layers, processes, solve_game
    spec = zoo_spec("late_goal")
    game = encode_spec(spec)
    if game.mgr.name != "cudd":
        pytest.skip("racing needs dd.cudd")
    monkeypatch.setattr(processes, "_rival_main", _rival_stand_in(how))
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    before = set(multiprocessing.active_children())
    sol = solve_game(game, options=TWO_AT_ONCE, race_spec=spec)
    assert sol.iterations["processes"] == 2 and sol.iterations["rival_won"] == 0
    assert set(multiprocessing.active_children()) <= before
    assert list(tmp_path.iterdir()) == []
    plain = solve_game(game, options=ONE)
    assert sol.winning == plain.winning and sol.realizable == plain.realizable
    for j in range(len(game.sys_live)):
        assert goal_layers(sol, j) == goal_layers(plain, j)


def test_race_defaults_and_bad_arguments():
    from gr1kit.symbolic import encode_spec, solve_game
    from gr1kit.symbolic.solver import race_jobs
    spec = zoo_spec("integer_counter")
    game = encode_spec(spec)
    cpus = os.cpu_count() or 1
    if game.mgr.name == "cudd":
        assert race_jobs(game.mgr) == (2 if cpus >= 2 else 1)
        assert race_jobs(game.mgr, 1) == 1 and race_jobs(game.mgr, 5) == 2
    assert race_jobs(encode_spec(spec, backend="autoref").mgr, 2) == 1
    # The default: race when the layers are kept, share the goals when not
    # (forked at once, the rival made to win: visible in the counts).
    kept = solve_game(game, options=RIVAL_FIRST, race_spec=spec)
    bare = solve_game(game, options=replace(RIVAL_FIRST, keep_layers=False), race_spec=spec)
    if game.mgr.name == "cudd":
        assert kept.iterations["rival_won"] == 1
        assert "rival_won" not in bare.iterations and bare.iterations["processes"] == 2
    with pytest.raises(ValueError, match="race_spec"):
        solve_game(game, options=SolveOptions(parallel="orders"))
    with pytest.raises(ValueError, match="unknown parallel"):
        solve_game(game, options=SolveOptions(parallel="both"), race_spec=spec)
