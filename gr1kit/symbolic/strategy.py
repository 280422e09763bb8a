"""Strategies: the symbolic strategy relation, explicit Mealy automata,
certificates for the independent checker, and their file formats.

For goal ``j`` the strategy relation ``rho_j(x, y, x', y')`` is built from
the iterates of :func:`~gr1kit.symbolic.fixpoint.goal_layers` (Bloem et
al., JCSS 2012, Sec. 5): from a state in least layer ``r`` and least mode
``i`` (the least ``i`` with the state in ``X[r][i]``), the moves that stay
winning and meet goal ``j``, or go into layer ``r - 1``, or stay in
``X[r][i]`` while violating env liveness ``i``.  The goal counter moves to
``j + 1`` exactly when goal ``j`` holds on the transition
(``docs/formats/strategy.md``).
"""
from __future__ import annotations

import json
import multiprocessing
import os
import time
from dataclasses import dataclass, field

from ..errors import InputError
from .backend import export_dag, import_dag, let
from .fixpoint import Solution, expendable, goal_layers, no_children

__all__ = ["SymbolicStrategy", "ExplicitStrategy", "synthesize_strategy",
           "extract_explicit", "certificate", "dump_symbolic_strategy",
           "load_symbolic_strategy", "variables_doc", "output_functions",
           "reachable_states"]


@dataclass(frozen=True, eq=False)
class SymbolicStrategy:
    """Per-goal strategy relations over ``x, y, x', y'`` and the iterates."""

    solution: Solution
    relations: tuple          # rho_j, one per sys goal
    layers: tuple             # per goal: tuple of (Y_r, (X_r_i, ...))
    seconds: float = 0.0
    outputs: dict = field(default_factory=dict, repr=False)   # see output_functions

    @property
    def game(self):
        return self.solution.game


@dataclass(frozen=True)
class ExplicitStrategy:
    """An explicit Mealy automaton (``docs/formats/strategy.md``).

    ``doc`` is the JSON document; ``complete`` is False when ``max_states``
    stopped the enumeration (``doc`` is then None).
    """

    doc: dict | None
    complete: bool
    states: int
    seconds: float
    reason: str = ""


def synthesize_strategy(solution: Solution, jobs: int | None = None,
                        progress=None) -> SymbolicStrategy:
    """Build the symbolic strategy of a realizable ``solution``.

    The goals' relations are independent of each other: with ``jobs`` > 1
    this process and ``jobs - 1`` forked ones take goals from a shared
    counter, and each forked one hands its relations back as DDDMP files
    (CUDD's own format, written and read in C), so the relations are the
    same functions as with one process.  Default: one process per CPU, at
    most ``MAX_BDD_JOBS``, when the iterates have at least
    ``PARALLEL_STRATEGY_NODES`` nodes and there is more than one goal, else
    1; 1 without the ``fork`` start method or on a backend other than
    CUDD.  ``progress`` is called as ``progress(message)`` after each goal
    this process computes.  Dynamic reordering is paused throughout.
    """
    if not solution.realizable:
        raise ValueError("no strategy: the specification is unrealizable")
    t0 = time.perf_counter()
    game = solution.game
    mgr = game.mgr
    say = progress or (lambda msg: None)
    n = len(game.sys_live)
    with mgr.reordering_paused():
        z = solution.winning
        z_next = game.prime(z)
        # Every goal's moves are moves of sys_trans from Z: that conjunction
        # once, before the goals' own state sets (measured cheaper than
        # conjoining Z last: docs/performance.md, "Issue 6, sixth pass").
        allowed = game.sys_trans & z
        layers = [goal_layers(solution, j) for j in range(n)]
        narrow = _narrow_first(game, layers, allowed)
        jobs = _strategy_jobs(mgr, layers, jobs)
        if jobs <= 1:
            relations = []
            for j in range(n):
                relations.append(_goal_relation(game, j, layers[j], z_next, allowed, narrow))
                say(f"strategy: goal {j + 1}/{n}")
        else:
            relations = _relations_in_processes(game, layers, z_next, allowed, narrow,
                                                 jobs, say)
    all_layers = tuple(tuple((y, tuple(xs)) for y, xs in ls) for ls in layers)
    return SymbolicStrategy(solution, tuple(relations), all_layers,
                            time.perf_counter() - t0)


PARALLEL_STRATEGY_NODES = 1_000
"""Strategies whose iterates (``Y_r`` and ``X_r_i`` of all goals, nodes
counted with sharing) have fewer nodes are built in one process by default
(docs/performance.md, "Strategy relations in parallel")."""


def _goal_jobs(jobs, n, big) -> int:
    """Processes for ``n`` per-goal BDD tasks: ``jobs`` if given, else one
    per CPU (at most ``MAX_BDD_JOBS``) when ``big()``, else 1; never more
    than ``n``, and 1 without the ``fork`` start method or in a daemonic
    process (a ``multiprocessing`` pool's worker)."""
    if n < 2 or no_children():
        return 1
    if jobs is None:
        jobs = min(os.cpu_count() or 1, MAX_BDD_JOBS) if big() else 1
    return max(1, min(int(jobs), n))


def _strategy_jobs(mgr, layers, jobs):
    if mgr.name != "cudd":  # the relations come back as DDDMP files
        return 1
    return _goal_jobs(jobs, len(layers), lambda: mgr.shared_size(
        [u for ls in layers for y, xs in ls for u in (y, *xs)]) >= PARALLEL_STRATEGY_NODES)


def _goal_relation(game, j, layers, z_next, allowed, narrow=False):
    """The strategy relation ``rho_j`` of goal ``j`` from its iterates.

    With ``r(s)`` the least layer holding state ``s`` and ``i(s)`` the least
    ``i`` with ``s`` in ``X[r(s)][i]`` (its mode), ``rho_j`` allows from
    ``s`` every move of ``sys_trans`` into ``Z`` that meets goal ``j``, or
    goes into layer ``r(s) - 1``, or stays in ``X[r(s)][i(s)]`` while env
    liveness ``i(s)`` fails (``proofs/gr1-fixpoint.md``, section 3).  The
    layers and modes are sets of states, so the moves are one disjunction
    of state sets and primed state sets, conjoined once with ``allowed``
    (``sys_trans & Z``; ``z_next`` is ``Z'``): no projection of candidate
    moves, which a preference order among them within a (state, input)
    pair would need (docs/performance.md, "Issue 6, sixth pass": in one
    process jcss12_5 24.6 -> 9.9 s, genbuf_40 6.3 -> 1.5 s).  With
    ``narrow`` (:func:`_narrow_first`) each layer is conjoined with
    ``allowed`` before it meets a primed set; the relation is the same.
    """
    mgr = game.mgr
    # The moves reaching the goal, going down a layer, and staying; with
    # many layers the last two are collected apart, each as a balanced
    # disjunction, and joined at the end (each "or" then meets a smaller
    # BDD: grid_int_64, 127 layers, 0.77 -> 0.30 s; basicEvasion's goal 0,
    # 36 layers, 110 -> 71 s as a balanced tree), with few in one
    # disjunction (genbuf_40, 3 layers: 2.0 -> 1.4 s).
    apart = len(layers) > _MANY_LAYERS
    reach = game.sys_live[j] & z_next
    acc = {1: _Disjunction(mgr.false), 2: _Disjunction(mgr.false)} if apart else None

    def add(kind, piece):
        nonlocal reach
        if apart:
            acc[kind].add(piece)
        else:
            reach = reach | piece

    # No waiting for an env liveness that is ``true`` (as when there is
    # none): its X sets need not even be primed.
    not_env = [~g for g in game.env_live]
    prev_y = None
    for y_r, xs in layers:
        exact = y_r if prev_y is None else y_r & ~prev_y
        if narrow:
            exact = allowed & exact
        if prev_y is not None:
            add(1, exact & game.prime(prev_y))
        lower = mgr.false   # states of this layer in a lower mode
        for i, x_ri in enumerate(xs):
            if not_env[i] != mgr.false:
                mode = exact & x_ri & ~lower if i else exact & x_ri
                add(2, mode & (not_env[i] & game.prime(x_ri)))
            if i + 1 < len(xs):
                lower = lower | x_ri
        prev_y = y_r
    if apart:
        reach = reach | acc[1].result() | acc[2].result()
    return allowed & reach


def _narrow_first(game, layers, allowed) -> bool:
    """Whether :func:`_goal_relation` should conjoin each layer with
    ``allowed`` before the primed sets, decided once for all goals on the
    first goal with two layers: whether its first move down a layer is the
    smaller BDD that way.  A layer times a primed set can be far larger
    than the relation (grid_onehot_16, goal 0: 6.5 million nodes for the
    plain moves down, 84194 for the relation; its strategy 41 -> 2.9 s),
    or smaller than the layer's part of ``allowed`` (genbuf_40: 20054
    nodes against 31735, and the narrowed relations 20% slower).  The
    goals of a specification are alike in the families measured; deciding
    per goal cost genbuf_40 0.6 s.  ``_NARROW_FIRST`` overrides it."""
    if _NARROW_FIRST is not None:
        return _NARROW_FIRST
    for ls in layers:
        if len(ls) >= 2:
            (y0, _), (y1, _) = ls[0], ls[1]
            exact, down = y1 & ~y0, game.prime(y0)
            return len((allowed & exact) & down) < len(exact & down)
    return False


_MANY_LAYERS = 8

_NARROW_FIRST = None
"""Whether :func:`_goal_relation` conjoins the layers with ``allowed``
before the primed sets: None lets :func:`_narrow_first` decide, once per
specification (the default); True or False forces one way (the tests check
both)."""


class _Disjunction:
    """A disjunction of many BDDs.  Pieces go into one open BDD until it
    is found to have ``_BALANCED_NODES`` nodes or more (looked at after 1,
    2, 4, 8, ... pieces: a node count walks the BDD); from then on the
    pieces are joined as a balanced tree, holding only a logarithmic number
    of parts: two parts of the same height are joined as soon as both
    exist, so that each "or" on large BDDs joins two of similar size
    instead of adding every piece to one growing BDD."""

    def __init__(self, false):
        self.false = false
        self.open = false
        self.added = 0
        self.look_at = 1
        self.balanced = False
        self.parts = []  # (height, BDD), heights decreasing

    def add(self, u) -> None:
        if not self.balanced:
            self.open = self.open | u
            self.added += 1
            if self.added < self.look_at:
                return
            self.look_at *= 2
            if len(self.open) < _BALANCED_NODES:
                return
            self.balanced = True
            u, self.open = self.open, self.false
        height = 0
        while self.parts and self.parts[-1][0] == height:
            u = u | self.parts.pop()[1]
            height += 1
        self.parts.append((height, u))

    def result(self):
        u = self.open
        for _, v in reversed(self.parts):  # the smallest first
            u = u | v
        return u


_BALANCED_NODES = 50_000
"""From this many nodes a :class:`_Disjunction` joins its pieces as a
balanced tree; below, it adds each to one BDD, which measured faster on
small relations (grid_int_64, 127 layers, relations of 226 nodes:
strategy 0.43 s, against 0.60 s with every disjunction balanced)."""


def _relations_in_processes(game, layers, z_next, allowed, narrow, jobs, say):
    """:func:`_goal_relation` of every goal, in this process and ``jobs - 1``
    forked ones sharing a goal counter.  A forked process writes each
    relation it computes to a DDDMP file (a constant is sent as such) and
    reports its index; any goal whose relation did not arrive (a process
    that failed or died) is computed here after the others."""
    import queue
    import tempfile

    n = len(layers)
    bdd = game.bdd
    ctx = multiprocessing.get_context("fork")
    counter = ctx.Value("i", 0)
    done = ctx.Queue()
    relations = [None] * n

    def take():
        with counter.get_lock():
            j = counter.value
            counter.value = j + 1
        return j

    with tempfile.TemporaryDirectory(prefix="gr1kit-strategy-") as tmp:
        def work():
            expendable()
            code = 0
            try:
                j = take()
                while j < n:
                    rel = _goal_relation(game, j, layers[j], z_next, allowed, narrow)
                    if rel == bdd.false or rel == bdd.true:
                        done.put((j, rel == bdd.true))
                    else:
                        path = os.path.join(tmp, f"goal{j}.dddmp")
                        bdd.dump(path, [rel], filetype="dddmp")
                        done.put((j, path))
                    j = take()
            except BaseException:  # this process computes the goals left
                code = 1
            finally:
                done.close()
                done.join_thread()
            os._exit(code)

        procs = [ctx.Process(target=work, daemon=True) for _ in range(jobs - 1)]
        try:
            for p in procs:
                p.start()
            k = 0
            j = take()
            while j < n:
                relations[j] = _goal_relation(game, j, layers[j], z_next, allowed, narrow)
                k += 1
                say(f"strategy: goal {k}/{n} ({jobs} processes)")
                j = take()
            while any(r is None for r in relations):
                try:
                    j, got = done.get(timeout=0.5)
                except queue.Empty:
                    if not any(p.is_alive() for p in procs) and done.empty():
                        break
                    continue
                if isinstance(got, bool):
                    relations[j] = bdd.true if got else bdd.false
                else:
                    relations[j] = bdd.load(got)[0]
                    os.unlink(got)
                k += 1
                say(f"strategy: goal {k}/{n} ({jobs} processes)")
        finally:
            for p in procs:
                if p.is_alive():
                    p.terminate()
                p.join()
    for j in range(n):
        if relations[j] is None:  # a forked process failed or died
            relations[j] = _goal_relation(game, j, layers[j], z_next, allowed, narrow)
    return relations


def variables_doc(spec) -> list:
    out = []
    for v in spec.variables:
        d = {"name": v.name, "owner": v.owner, "type": "bool" if v.is_bool else "int"}
        if not v.is_bool:
            d.update(lo=v.lo, hi=v.hi)
        out.append(d)
    return out


def _strategy_doc(game, sol, init_ids, states) -> dict:
    return {
        "format": "gr1kit-strategy", "version": 1,
        "spec": game.spec.name, "semantics": sol.semantics,
        "variables": variables_doc(game.spec),
        "goals": len(game.sys_live),
        "initial": init_ids,
        "states": states,
    }


def extract_explicit(strategy: SymbolicStrategy, max_states: int = 100_000,
                     progress=None) -> ExplicitStrategy:
    """Enumerate the reachable part of ``strategy`` as a Mealy automaton.

    Only states reachable from the initial states under the strategy are
    built.  Stops (``complete=False``, with the reason) once more than
    ``max_states`` states or ``50 * max_states`` transitions are found.
    Dynamic reordering is paused throughout (the first BDD operation after
    the strategy would otherwise sift a table full of strategy relations,
    seconds even when the enumeration stops after one state; measured in
    ``docs/performance.md``).
    """
    with strategy.game.mgr.reordering_paused():
        return _extract_explicit(strategy, max_states, progress)


def _extract_explicit(strategy, max_states, progress):
    t0 = time.perf_counter()
    game = strategy.game
    sol = strategy.solution
    mgr = game.mgr
    bdd = mgr.bdd
    cur_bits = game.x + game.y

    if sol.semantics == "robotics":
        init = game.env_init & game.sys_init
        n_init = bdd.count(init, nvars=len(cur_bits)) if init != mgr.false else 0
        if n_init > max_states:
            return ExplicitStrategy(None, False, int(n_init), time.perf_counter() - t0,
                                    f"{int(n_init)} initial states exceed --max-states {max_states}")
        initial = [dict(a) for a in bdd.pick_iter(init, care_vars=set(cur_bits))]
    else:
        env_only = mgr.exist(game.y, game.env_init)
        n_init = bdd.count(env_only, nvars=len(game.x)) if env_only != mgr.false else 0
        if n_init > max_states:
            return ExplicitStrategy(None, False, int(n_init), time.perf_counter() - t0,
                                    f"{int(n_init)} initial inputs exceed --max-states {max_states}")
        initial = []
        good = game.env_init & game.sys_init & sol.winning
        for xa in bdd.pick_iter(env_only, care_vars=set(game.x)):
            u = let(bdd, xa, good)
            ya = bdd.pick(u, care_vars=set(game.y))
            if ya is None:
                raise AssertionError("realizable, yet an env init has no winning sys init")
            a = dict(xa)
            a.update(ya)
            initial.append(a)

    return _extract_batched(strategy, initial, max_states, progress, t0)


_BATCH_MAX_INPUT_BITS = 16
_TRANSITIONS_PER_STATE = 50
_BATCH_ROWS = 1 << 17
_COUNT_ROWS = 1 << 20   # (projection, input) pairs per evaluation of env safety


def _extract_batched(strategy, initial, max_states, progress, t0):
    """Breadth-first enumeration with numpy: a frontier batch's (state,
    admissible input) pairs form one matrix on which the output functions
    and the goals are evaluated a BDD height at a time (:mod:`gr1kit.symbolic.batch`).
    Admissible inputs come from evaluating env safety on every input (at
    most 2^16) or, for more input bits, from its BDD; either way once per
    distinct projection of the state onto env safety's support.  Stops
    beyond ``max_states`` states or ``50 * max_states`` transitions."""
    import numpy as np

    from .batch import CompiledBDDs, minterm_columns, pack_words

    game = strategy.game
    sol = strategy.solution
    bdd = game.bdd
    nx, ny = len(game.x), len(game.y)
    n_goals = len(game.sys_live)
    cols3 = list(game.x) + list(game.y) + list(game.xp)
    cols4 = cols3 + list(game.yp)
    env_c = CompiledBDDs(bdd, {"env": game.env_trans}, cols3)
    # The output functions of goal j cost a pass over its relation per bit:
    # compiled when a state with goal j is first expanded, so that a run
    # stopped early by --max-states pays only for the goals it reached.
    out_c, goal_c = [None] * n_goals, [None] * n_goals

    def compiled(j):
        if out_c[j] is None:
            funcs = output_functions(strategy, j, small=False)
            out_c[j] = (CompiledBDDs(bdd, dict(funcs), cols3), [b for b, _ in funcs])
            goal_c[j] = CompiledBDDs(bdd, {"J": game.sys_live[j]}, cols4)
        return out_c[j], goal_c[j]
    support = bdd.support(game.env_trans)
    env_cols = [k for k, b in enumerate(game.x + game.y) if b in support]
    small_inputs = nx <= _BATCH_MAX_INPUT_BITS
    n_in = (1 << nx) if small_inputs else 64
    inputs_t = (((np.arange(n_in)[None, :] >> np.arange(nx)[:, None]) & 1).astype(bool)
                if small_inputs else None)
    inputs_w = pack_words(inputs_t) if small_inputs and n_in % 64 == 0 else None
    max_transitions = _TRANSITIONS_PER_STATE * max_states
    # Admissible inputs depend on a state only through env safety's support:
    # per distinct projection, their number (known as soon as a state is
    # found) and, when the state is expanded, the inputs themselves.
    n_admissible = {}    # projection key -> number of admissible inputs
    inputs_of = {}       # projection key -> (nx, k) bool matrix, or a BDD to enumerate

    def projections(S):
        """Per row of ``S``, the key of its projection; and one row per key."""
        proj = S[:, env_cols] if env_cols else np.zeros((len(S), 0), dtype=bool)
        pkeys = np.packbits(proj, axis=1) if env_cols else np.zeros((len(S), 1), np.uint8)
        pview = np.ascontiguousarray(pkeys).view(np.dtype((np.void, pkeys.shape[1]))).ravel()
        uniq, p_first, p_inv = np.unique(pview, return_index=True, return_inverse=True)
        keys = [u.tobytes() for u in uniq]
        return keys, p_first, p_inv.ravel()

    def count_inputs(S):
        """Number of admissible inputs of every row of ``S`` (cached by projection)."""
        keys, p_first, p_inv = projections(S)
        new = [k for k, key in enumerate(keys) if key not in n_admissible]
        if small_inputs:
            # Env safety evaluated on every input, a batch's worth of columns
            # at a time, built packed: a state bit is a constant word.
            chunk = max(1, _COUNT_ROWS // n_in)
            for c0 in range(0, len(new), chunk):
                part = new[c0:c0 + chunk]
                reps = S[p_first[part]]
                # (rows, cols): the admissible (projection, input) pairs, in
                # order, for the whole chunk at once (a mask over every
                # input for each projection took genbuf_10 4.7 s).
                if inputs_w is None:
                    E = np.vstack([np.repeat(reps.T, n_in, axis=1),
                                   np.tile(inputs_t, (1, len(part)))])
                    ok = env_c.evaluate(E)["env"]
                    rows, cols = np.nonzero(ok.reshape(len(part), n_in))
                else:
                    W = inputs_w.shape[1]
                    state_w = np.repeat(np.where(reps.T, ~np.uint64(0), np.uint64(0)), W, axis=1)
                    E = np.vstack([state_w, np.tile(inputs_w, (1, len(part)))])
                    ok_w = env_c.evaluate_words(E)["env"]
                    # Few inputs are admissible: only the words with a bit
                    # set are unpacked.
                    nz = np.flatnonzero(ok_w)
                    bits = np.unpackbits(ok_w[nz].view(np.uint8).reshape(-1, 8), axis=1,
                                         bitorder="little")
                    w_i, b_i = np.nonzero(bits)
                    rows, cols = np.divmod(nz[w_i] * 64 + b_i, n_in)
                per = np.bincount(rows, minlength=len(part))
                for k, idx, n_ok in zip(part, np.split(cols, np.cumsum(per)[:-1]), per.tolist()):
                    inputs_of[keys[k]] = inputs_t[:, idx]
                    n_admissible[keys[k]] = n_ok
        else:
            # Counted on the BDD now, enumerated only if the state is expanded.
            for k in new:
                row = S[p_first[k]]
                a = {game.x[c] if c < nx else game.y[c - nx]: bool(row[c]) for c in env_cols}
                u = let(bdd, a, game.env_trans)
                # Capped beyond the budget (any count above it stops the
                # enumeration): 2^nx need not fit the int64 counts below.
                n_admissible[keys[k]] = (min(int(bdd.count(u, nvars=nx)), max_transitions + 1)
                                         if u != bdd.false else 0)
                inputs_of[keys[k]] = u
        per_key = np.array([n_admissible[key] for key in keys], dtype=np.int64)
        return keys, p_inv, per_key[p_inv]

    def admissible(key):
        xs = inputs_of[key]
        if not isinstance(xs, np.ndarray):
            xs = inputs_of[key] = minterm_columns(bdd, xs, game.xp)
        return xs

    def too_many():
        return ExplicitStrategy(None, False, len(bits_of), time.perf_counter() - t0,
                                f"more than {max_transitions} transitions"
                                f" ({_TRANSITIONS_PER_STATE} x --max-states)")

    width = nx + ny
    key_bytes = (width + 7) // 8

    def keys_of(rows, goals):
        """One key per (valuation, goal): the bits packed, then the goal in
        two bytes; a uint64 where that fits in 8 bytes (np.unique sorts
        those far quicker than byte strings), else a byte string."""
        packed = np.packbits(rows, axis=1)
        gbytes = goals.astype(">u2").view(np.uint8).reshape(-1, 2)
        if key_bytes + 2 <= 8:
            buf = np.zeros((len(rows), 8), dtype=np.uint8)
            buf[:, :key_bytes] = packed
            buf[:, key_bytes:key_bytes + 2] = gbytes
            return buf.view(np.uint64).ravel()
        buf = np.ascontiguousarray(np.hstack([packed, gbytes]))
        return buf.view(np.dtype((np.void, buf.shape[1]))).ravel()

    ids = {}
    bits_of = []       # list of bool rows (np arrays) per state
    goal_of = []
    for a in initial:
        row = np.array([bool(a[b]) for b in game.x + game.y], dtype=bool)
        key = keys_of(row[None, :], np.zeros(1, dtype=np.int64)).tolist()[0]
        if key not in ids:
            ids[key] = len(bits_of)
            bits_of.append(row)
            goal_of.append(0)
    init_ids = list(range(len(bits_of)))
    successors = [None] * len(bits_of)
    # Every state found will be expanded, so the transitions of all states
    # found so far are a lower bound of the automaton's: stop as soon as it
    # passes the bound, before paying for the outputs of those transitions.
    # A batch is as many states as have about _BATCH_ROWS transitions in
    # all (their admissible inputs are counted when they are found), not
    # _BATCH_ROWS / 2^nx: GenBuf's states admit a few dozen of 2^14 inputs,
    # and batches of 8 states spent the time in Python per BDD node.
    n_trans = []       # per state: number of admissible inputs
    if bits_of:
        n_trans.extend(count_inputs(np.array(bits_of, dtype=bool)
                                    .reshape(len(bits_of), width))[2].tolist())
    known_transitions = sum(n_trans)
    if known_transitions > max_transitions:
        return too_many()
    head = 0
    while head < len(bits_of):
        if len(bits_of) > max_states:
            return ExplicitStrategy(None, False, len(bits_of), time.perf_counter() - t0,
                                    f"more than {max_states} reachable states (--max-states)")
        end, rows_in = head + 1, n_trans[head]
        while end < len(bits_of) and rows_in + n_trans[end] <= _BATCH_ROWS:
            rows_in += n_trans[end]
            end += 1
        # Sorted by goal, the batch's transitions are one slice per goal
        # (a mask per goal cost genbuf_10 seconds of copies).
        batch = sorted(range(head, end), key=goal_of.__getitem__)
        head = end
        S = np.array([bits_of[i] for i in batch], dtype=bool).reshape(len(batch), width)
        G = np.array([goal_of[i] for i in batch], dtype=np.int64)
        # One column per (state, admissible input); rows x, y, then x'.
        keys, p_inv, counts = count_inputs(S)
        per_proj = [admissible(key) for key in keys]
        state_idx = np.repeat(np.arange(len(batch)), counts)
        X = (np.hstack([per_proj[p] for p in p_inv.ravel()]) if len(batch)
             else np.zeros((nx, 0), dtype=bool))
        M = np.ascontiguousarray(np.vstack([S.T[:, state_idx], X]))
        g = G[state_idx]
        Y = np.zeros((ny, M.shape[1]), dtype=bool)
        g2 = g.copy()
        # Goal j's transitions are the slice starts[j]:starts[j + 1].
        starts = np.searchsorted(g, np.arange(n_goals + 1)).tolist()
        for j in range(n_goals):
            if starts[j] == starts[j + 1]:
                continue
            sel = slice(starts[j], starts[j + 1])
            (comp, order), goal_j = compiled(j)
            Mj = M[:, sel]
            vals = comp.evaluate(Mj)
            Yj = (np.stack([vals[b] for b in order]) if order
                  else np.zeros((0, Mj.shape[1]), dtype=bool))
            Y[:, sel] = Yj
            reached = goal_j.evaluate(np.vstack([Mj, Yj]))["J"]
            g2[sel] = np.where(reached, (j + 1) % n_goals, j)
        nxt = np.vstack([M[width:width + nx], Y]).T
        uniq, first, inv = np.unique(keys_of(nxt, g2), return_index=True, return_inverse=True)
        uid = np.empty(len(uniq), dtype=np.int64)
        n_before = len(bits_of)
        for k, key in enumerate(uniq.tolist()):   # ints, or void scalars -> bytes
            sid = ids.get(key)
            if sid is None:
                sid = len(bits_of)
                if sid >= max_states:
                    return ExplicitStrategy(None, False, sid + 1, time.perf_counter() - t0,
                                            f"more than {max_states} reachable states"
                                            " (--max-states)")
                ids[key] = sid
                bits_of.append(nxt[first[k]].copy())
                goal_of.append(int(g2[first[k]]))
                successors.append(None)
            uid[k] = sid
        fresh = [k for k in range(len(uniq)) if uid[k] >= n_before]
        if fresh:
            rows = nxt[first[fresh]]
            counts_new = count_inputs(rows)[2].tolist()
            n_trans.extend(counts_new)
            known_transitions += sum(counts_new)
            if known_transitions > max_transitions:
                return too_many()
        dst = uid[inv.ravel()].tolist()
        # rows are grouped by source state, in batch order
        bounds = [0] + np.cumsum(counts).tolist()
        for k, sid in enumerate(batch):
            successors[sid] = dst[bounds[k]:bounds[k + 1]]
        if progress is not None:
            progress(f"{head} states expanded, {len(bits_of)} found")
    if len(bits_of) > max_states:
        return ExplicitStrategy(None, False, len(bits_of), time.perf_counter() - t0,
                                f"more than {max_states} reachable states (--max-states)")
    # Valuations decoded column by column: integers LSB first, from lo.
    B = np.array(bits_of, dtype=bool).reshape(len(bits_of), width)
    col = {b: k for k, b in enumerate(game.x + game.y)}
    names, columns = [], []
    for v in game.spec.variables:
        names.append(v.name)
        if v.is_bool:
            columns.append(B[:, col[v.name]].tolist())
        else:
            ks = [col[b] for b in game.layout.bits(v.name)]
            weights = np.int64(1) << np.arange(len(ks), dtype=np.int64)
            columns.append((B[:, ks].astype(np.int64) @ weights + v.lo).tolist())
    rows = zip(*columns) if columns else [()] * len(bits_of)
    states = [{"id": sid, "valuation": dict(zip(names, row)), "goal": goal_of[sid],
               "successors": successors[sid]} for sid, row in enumerate(rows)]
    return ExplicitStrategy(_strategy_doc(game, sol, init_ids, states), True, len(states),
                            time.perf_counter() - t0)


# -- certificates and the symbolic strategy file --------------------------

def _split_prime(name):
    return (name[:-1], True) if name.endswith("'") else (name, False)


def _dag_doc(game, roots):
    nodes, refs = export_dag(game.bdd, roots)
    return _doc_nodes(nodes), refs


def _doc_nodes(nodes):
    """:func:`export_dag` nodes ``[name, low, high]`` as the documents'
    ``[bit, primed, low, high]``."""
    return [[*_split_prime(name), lo, hi] for name, lo, hi in nodes]


def _bits_doc(game):
    return {v.name: ([v.name] if v.is_bool else game.layout.bits(v.name))
            for v in game.spec.variables}


def certificate(strategy: SymbolicStrategy, jobs: int | None = None,
                progress=None, invariant: str = "reachable", start=None,
                functions: str = "auto") -> dict:
    """The ``gr1kit-certificate`` document (``docs/formats/certificate.md``).

    ``invariant`` chooses the certificate's invariant: ``"reachable"`` (the
    default) the states the strategy relations can reach from the initial
    states (:func:`reachable_states`; ``start``, a BDD of states, is added
    to the initial ones), ``"winning"`` the winning set ``Z``.  Each layer
    and output function is written simplified against the invariant or
    against ``Z`` (it is right on both), whichever BDD is smaller, so the
    reachable invariant never has larger ones: jcss12_5's z3 check took
    64.1 s with ``Z`` and 27.9 s with the reachable set, genbuf_20's 12.0
    and 11.6 s (docs/verification.md, "Reachable invariant").
    ``functions`` chooses how each goal's output functions are built
    (:func:`certificate_functions`; ``"auto"``, the default, by the size of
    the goal's relation).

    The output functions of the goals (most of the cost) are computed in
    ``jobs`` forked processes, each exporting its goals' functions as a DAG
    that this process merges node by node (the same variable order, so the
    same shared DAG as one process writes, up to the numbering of its
    nodes).  Default: one process per CPU, at most ``MAX_BDD_JOBS``,
    when the strategy relations have at least ``PARALLEL_EXPORT_NODES``
    nodes and there is more than one goal, else 1; without the ``fork``
    start method, 1.  ``progress`` is called as ``progress(message)`` after
    each goal.  Dynamic reordering is paused throughout (as in
    :func:`extract_explicit`).
    """
    if invariant not in ("reachable", "winning"):
        raise ValueError(f"unknown invariant {invariant!r}; choose reachable or winning")
    if start is not None and invariant != "reachable":
        raise ValueError("start states apply to the reachable invariant only")
    if functions not in FUNCTION_KINDS:
        raise ValueError(f"unknown output functions {functions!r}; choose one of "
                         + ", ".join(FUNCTION_KINDS))
    jobs = _goal_jobs(jobs, len(strategy.relations), lambda: sum(
        len(r) for r in strategy.relations) >= PARALLEL_EXPORT_NODES)
    with strategy.game.mgr.reordering_paused():
        inv = (reachable_states(strategy, start) if invariant == "reachable"
               else strategy.solution.winning)
        return _certificate(strategy, inv, jobs, progress or (lambda msg: None), functions)


def reachable_states(strategy: SymbolicStrategy, start=None):
    """The states the strategy can visit, as a BDD over ``x, y``.

    The least set that holds the initial states inside ``Z`` (``env_init &
    sys_init & Z``, and ``start & Z`` when given) and every move of every
    goal's relation from it under an input env safety allows.  It is closed
    under each goal's strategy whatever goal is being pursued, so it can
    stand for ``Z`` as a certificate's invariant.  Computed by images of the
    frontier under the union of the relations (jcss12_5: 1.0 s, against
    2.9 s for one image per goal).
    """
    game = strategy.game
    mgr = game.mgr
    z = strategy.solution.winning
    seen = game.env_init & game.sys_init & z
    if start is not None:
        seen = seen | (start & z)
    current = list(game.x) + list(game.y)
    frontier = seen
    with mgr.reordering_paused():
        union = mgr.false
        for rel in strategy.relations:
            union = union | rel
        while frontier != mgr.false:
            img = mgr.and_exists(frontier & game.env_trans, union, current)
            frontier = game.unprime(img) & ~seen
            seen = seen | frontier
    return seen


PARALLEL_EXPORT_NODES = 200_000
"""Strategies whose relations have fewer nodes are exported in one process
by default: a worker costs a fork and a pipe, and such output functions take
little time (genbuf_10, 61723 relation nodes: 0.6 s)."""

MAX_BDD_JOBS = 4
"""A forked process (strategy relations, certificate export) may come to
copy every BDD page it touches (on genbuf_50 each export worker's resident
set was about 1 GB, the parent's 1.1 GB), so the default does not grow with
the CPUs beyond this."""

_FORKED_STRATEGY = None  # (strategy, invariant, kind) a forked export worker inherits

FUNCTION_KINDS = ("auto", "small", "fast")

SMALL_FUNCTIONS_NODES = 15_000
"""With ``functions="auto"``, a goal whose relation has fewer nodes gets
the small kind of output functions, a larger one the fast kind.  Measured
(docs/verification.md, "Output functions of the certificate"): export + z3
check, small / fast, genbuf_20 (relations 6.5-14.7 k nodes) 16.1 / 21.7 s,
genbuf_30 (10-25 k) 42.3 / 33.8 s, genbuf_40 152 / 90 s; genbuf_70's
goals took 12-14 s each with the small kind, 2-3 s with the fast."""


def _goal_output_dag(strategy, inv, j, kind):
    """``(bits, nodes, refs)``: goal ``j``'s output functions of ``kind``
    (:func:`certificate_functions`) as a DAG of
    :func:`~gr1kit.symbolic.backend.export_dag`."""
    funcs = certificate_functions(strategy, inv, j, kind)
    return ([b for b, _ in funcs],) + export_dag(strategy.game.bdd, dict(funcs))


def function_kind(strategy: SymbolicStrategy, j: int, kind: str = "auto") -> str:
    """The kind of output functions (``"small"`` or ``"fast"``) that
    :func:`certificate_functions` builds for goal ``j`` when asked for
    ``kind``: ``kind`` itself, or for ``"auto"`` the one the size of the
    goal's relation chooses (``SMALL_FUNCTIONS_NODES``)."""
    if kind not in FUNCTION_KINDS:
        raise ValueError(f"unknown output functions {kind!r}; choose one of "
                         + ", ".join(FUNCTION_KINDS))
    if kind == "auto":
        return "small" if len(strategy.relations[j]) < SMALL_FUNCTIONS_NODES else "fast"
    return kind


def certificate_functions(strategy: SymbolicStrategy, inv, j: int,
                          kind: str = "auto") -> list:
    """The output functions ``[(bit, f)]`` a certificate with invariant
    ``inv`` gives goal ``j``, of kind (``FUNCTION_KINDS``):

    ``"small"``
        :func:`output_functions`, from the whole relation, each one
        simplified once more against ``inv`` (and the inputs env safety
        allows) where that gives a smaller BDD, unless ``inv`` is ``Z``.
    ``"fast"``
        chosen from the relation simplified first against that care set
        (``_skolem_functions(simplify_first=True)``): 4-6x sooner, with
        more nodes on small GenBuf and fewer on large ones.
    ``"auto"``
        ``"small"`` when the relation has fewer than
        ``SMALL_FUNCTIONS_NODES`` nodes, else ``"fast"``.

    All kinds pick one of the relation's moves on ``inv``'s states with an
    input env safety allows, which is all the checker reads.
    """
    game = strategy.game
    kind = function_kind(strategy, j, kind)
    if kind == "fast":
        if inv == strategy.solution.winning:
            return output_functions(strategy, j, small=False)
        rel = strategy.relations[j]
        care = strategy_care_set(game, rel) & inv
        return _skolem_functions(game, rel, care, simplify_first=True)
    funcs = output_functions(strategy, j)
    if inv == strategy.solution.winning:
        return funcs
    # Each function simplified once more, against the invariant's care set
    # (inside the winning set's, so the function is still right there),
    # kept only where that is smaller: computing the functions against the
    # smaller care set from the start gave larger ones on GenBuf
    # (docs/verification.md, "Reachable invariant").
    mgr = game.mgr
    care = inv & strategy_care_set(game, strategy.relations[j])
    out = []
    for b, f in funcs:
        g = mgr.restrict(f, care)
        out.append((b, g if len(g) < len(f) else f))
    return out


def _outputs_in_worker(j):
    strategy, inv, kind = _FORKED_STRATEGY
    return (j,) + _goal_output_dag(strategy, inv, j, kind)


def _goal_output_dags(strategy, inv, jobs, say, kind):
    """:func:`_goal_output_dag` of every goal, in ``jobs`` processes."""
    n = len(strategy.relations)
    out = [None] * n
    if jobs <= 1:
        for j in range(n):
            out[j] = _goal_output_dag(strategy, inv, j, kind)
            say(f"certificate: output functions of goal {j + 1}/{n}")
        return out
    global _FORKED_STRATEGY
    _FORKED_STRATEGY = (strategy, inv, kind)
    try:
        ctx = multiprocessing.get_context("fork")
        with ctx.Pool(jobs) as pool:
            for k, (j, bits, nodes, refs) in enumerate(
                    pool.imap_unordered(_outputs_in_worker, range(n))):
                out[j] = (bits, nodes, refs)
                say(f"certificate: output functions of goal {k + 1}/{n} ({jobs} processes)")
    finally:
        _FORKED_STRATEGY = None
    return out


def _merge_dags(parts):
    """One shared DAG from several :func:`export_dag` results.

    ``parts`` is a list of ``(nodes, refs)``; returns ``(nodes, [refs])``
    with every node ``(var, low, high)`` written once.  Each part is reduced
    and all use one variable order, so structural hashing shares exactly
    the subgraphs one export of all roots would share.
    """
    table = {}
    nodes = []
    all_refs = []
    for part_nodes, refs in parts:
        local = [0, 1]
        for name, lo, hi in part_nodes:
            key = (name, local[lo], local[hi])
            g = table.get(key)
            if g is None:
                nodes.append([name, key[1], key[2]])
                g = table[key] = len(nodes) + 1
            local.append(g)
        all_refs.append({k: local[r] for k, r in refs.items()})
    return nodes, all_refs


def _simplified(mgr, u, inv, z):
    """``u`` simplified against ``inv`` or against ``z`` (which holds
    ``inv``), whichever BDD is smaller: both agree with ``u`` on ``inv``."""
    a = mgr.restrict(u, inv)
    if inv == z:
        return a
    b = mgr.restrict(u, z)
    return a if len(a) <= len(b) else b


def _certificate(strategy, inv, jobs, say, kind):
    game = strategy.game
    z = strategy.solution.winning
    roots = {"invariant": inv}
    n = len(strategy.relations)
    for j in range(n):
        # The checker needs the layers inside the invariant only (it proves
        # closure first and then assumes s' in it), so each is simplified
        # against it: smaller DAGs, measured 35% less z3 time on jcss12_3.
        for r, (y, xs) in enumerate(strategy.layers[j]):
            roots[f"g{j}.y{r}"] = _simplified(game.mgr, y, inv, z)
            for i, x in enumerate(xs):
                roots[f"g{j}.y{r}.x{i}"] = _simplified(game.mgr, x, inv, z)
    sets = export_dag(game.bdd, roots)
    outputs = _goal_output_dags(strategy, inv, jobs, say, kind)
    merged, all_refs = _merge_dags([sets] + [(nodes, refs) for _, nodes, refs in outputs])
    refs = all_refs[0]
    goals = []
    for j in range(n):
        layers = []
        for r, (y, xs) in enumerate(strategy.layers[j]):
            layers.append({"y": refs[f"g{j}.y{r}"],
                           "x": [refs[f"g{j}.y{r}.x{i}"] for i in range(len(xs))]})
        out_refs = all_refs[1 + j]
        goals.append({"layers": layers,
                      "outputs": {b: out_refs[b] for b in outputs[j][0]}})
    return {
        "format": "gr1kit-certificate", "version": 1,
        "spec": game.spec.name,
        "semantics": strategy.solution.semantics,
        "variables": variables_doc(game.spec),
        "bits": _bits_doc(game),
        "nodes": _doc_nodes(merged),
        "invariant": refs["invariant"],
        "goals": goals,
    }


def output_functions(strategy: SymbolicStrategy, j: int, small: bool = True) -> list:
    """The output functions ``[(bit, f)]`` of goal ``j`` (see
    :func:`_skolem_functions`), computed once per strategy and kind.

    Both kinds take the same value wherever the choice matters (a winning
    state and an input env safety allows), so they define one strategy.
    ``small`` (the certificate's) are the smaller BDDs, which z3 checks
    faster; ``small=False`` (explicit extraction's, which only evaluates
    them on that care set) are computed 4-6x sooner (docs/performance.md,
    "Output functions").
    """
    key = j if small else ("fast", j)
    funcs = strategy.outputs.get(key)
    if funcs is None:
        funcs = strategy.outputs[key] = _skolem_functions(
            strategy.game, strategy.relations[j], simplify_first=not small)
    return funcs


def _skolem_functions(game, rel, care=None, simplify_first=False):
    """Output functions ``[(bit, f)]`` choosing one ``y'`` allowed by ``rel``.

    Each function is over ``x, y, x'`` only: the choice made for a bit is
    substituted into the relation (``exists b. rel & (b <-> f)``, one
    relational product) before the next bit is chosen.  A bit is 0
    whenever some completion allows it (the controller does nothing it
    need not).  Where ``rel`` allows nothing the choice is arbitrary, so
    each function is simplified (CUDD's restrict) against ``care``, by
    default the winning states with an admissible input.  With
    ``simplify_first`` the relation itself is first simplified against
    ``care`` (it keeps every move of a pair in ``care``, so the functions
    agree there): much faster, but the functions' BDDs come out larger.
    """
    bdd = game.bdd
    mgr = game.mgr
    if care is None:
        care = strategy_care_set(game, rel)
    yp = list(game.yp)
    out = []
    r = mgr.restrict(rel, care) if simplify_first else rel
    for k, b in enumerate(yp):
        v = bdd.var(b)
        f = ~mgr.and_exists(r, ~v, [b] + yp[k + 1:])
        f = mgr.restrict(f, care)
        out.append((b[:-1], f))
        r = mgr.and_exists(r, bdd.apply("equiv", v, f), [b])
    return out


def strategy_care_set(game, rel):
    """Pairs (state, input) where the choice matters: ``rel`` offers a move
    and env safety allows the input."""
    return game.mgr.exist(game.yp, rel) & game.env_trans


def dump_symbolic_strategy(strategy: SymbolicStrategy) -> str:
    """The symbolic strategy as JSON (``docs/formats/symbolic-strategy.md``)."""
    game = strategy.game
    n = len(strategy.relations)
    roots = {"winning": strategy.solution.winning}
    for j, rel in enumerate(strategy.relations):
        roots[f"goal{j}"] = rel
        roots[f"goal{j}.J"] = game.sys_live[j]
    nodes, refs = _dag_doc(game, roots)
    doc = {
        "format": "gr1kit-symbolic-strategy", "version": 1,
        "spec": game.spec.name, "semantics": strategy.solution.semantics,
        "variables": variables_doc(game.spec),
        "bits": _bits_doc(game),
        "env_bits": list(game.x), "sys_bits": list(game.y),
        "nodes": nodes,
        "winning": refs["winning"],
        "goals": [{"relation": refs[f"goal{j}"], "liveness": refs[f"goal{j}.J"]}
                  for j in range(n)],
    }
    return json.dumps(doc, separators=(",", ":"))


def load_symbolic_strategy(text: str, mgr, path: str = "<strategy>") -> dict:
    """Read :func:`dump_symbolic_strategy` output into manager ``mgr``.

    Returns ``{"winning": u, "relations": [u_j], "liveness": [u_j],
    "doc": header}``; declares the bits (and primed copies) as needed.
    """
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"malformed JSON: {exc.msg}", path, exc.lineno, exc.colno) from None
    if not isinstance(doc, dict) or doc.get("format") != "gr1kit-symbolic-strategy":
        raise InputError('not a gr1kit symbolic strategy ("format" must be'
                         ' "gr1kit-symbolic-strategy")', path)
    bdd = mgr.bdd
    for b in doc["env_bits"] + doc["sys_bits"]:
        if b not in bdd.vars:
            bdd.declare(b, b + "'")
    table = import_dag(bdd, [[bit + ("'" if primed else ""), lo, hi]
                             for bit, primed, lo, hi in doc["nodes"]])
    return {"winning": table[doc["winning"]],
            "relations": [table[g["relation"]] for g in doc["goals"]],
            "liveness": [table[g["liveness"]] for g in doc["goals"]],
            "doc": {k: v for k, v in doc.items() if k != "nodes"}}
