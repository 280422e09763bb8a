"""Strategies on BDDs: the strategy relations, their output functions, the
states they reach, and the symbolic strategy file.

For goal ``j`` the strategy relation ``rho_j(x, y, x', y')`` is built from
the iterates of :func:`~gr1kit.symbolic.fixpoint.goal_layers` (Bloem et
al., JCSS 2012, Sec. 5): from a state in least layer ``r`` and least mode
``i`` (the least ``i`` with the state in ``X[r][i]``), the moves that stay
winning and meet goal ``j``, or go into layer ``r - 1``, or stay in
``X[r][i]`` while violating env liveness ``i``.  The goal counter moves to
``j + 1`` exactly when goal ``j`` holds on the transition
(``docs/formats/strategy.md``).  The explicit automaton is
:mod:`gr1kit.symbolic.explicit`, the certificate
:mod:`gr1kit.symbolic.certificates`.
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass, field

from ..errors import InputError
from .backend import export_dag, import_dag
from .fixpoint import goal_layers
from .processes import bdds_in_processes, goal_jobs
from .solver import Solution

__all__ = ["SymbolicStrategy", "synthesize_strategy", "output_functions",
           "skolem_functions", "strategy_care_set", "reachable_states",
           "dump_symbolic_strategy", "load_symbolic_strategy", "variables_doc", "bits_doc",
           "doc_nodes", "PARALLEL_STRATEGY_NODES",
           "PARALLEL_STRATEGY_SECONDS"]


@dataclass(frozen=True, eq=False)
class SymbolicStrategy:
    """The iterates of every goal at the final ``Z``, and the per-goal
    strategy relations over ``x, y, x', y'`` made from them on first use.

    A relation is a function of its goal's iterates alone, so it is built
    when something first asks for it: :meth:`relation` builds one goal's,
    :attr:`relations` every goal's not built yet (in several processes
    where that pays, see :func:`synthesize_strategy`).  A small game's
    explicit automaton is enumerated from the iterates and ``sys_trans``
    without them (:mod:`gr1kit.symbolic.explicit`); the output functions,
    the certificate, the symbolic strategy file and the reachable states
    read them.  Either way the relations are the same functions.
    """

    solution: Solution
    layers: tuple             # per goal: tuple of (Y_r, (X_r_i, ...))
    seconds: float = 0.0      # the iterates' time (the relations': relation_seconds)
    outputs: dict = field(default_factory=dict, repr=False)   # see output_functions
    jobs: int | None = field(default=None, repr=False)
    progress: object = field(default=None, repr=False)
    built: dict = field(default_factory=dict, repr=False)      # goal -> rho_j
    _parts: dict = field(default_factory=dict, repr=False)

    @property
    def game(self):
        return self.solution.game

    @property
    def relation_seconds(self) -> float:
        """Seconds spent building relations so far."""
        return self._parts.get("seconds", 0.0)

    def relation(self, j: int):
        """The strategy relation ``rho_j`` of goal ``j`` (built once)."""
        rel = self.built.get(j)
        if rel is None:
            t = time.perf_counter()
            with self.game.mgr.reordering_paused():
                rel = self.built[j] = _goal_relation(self.game, j, self.layers[j],
                                                     *self.relation_inputs())
            self._parts["seconds"] = self.relation_seconds + time.perf_counter() - t
        return rel

    @property
    def relations(self) -> tuple:
        """Every goal's relation, ``rho_0, rho_1, ...``."""
        n = len(self.layers)
        if len(self.built) < n:
            t = time.perf_counter()
            self._build_all()
            self._parts["seconds"] = self.relation_seconds + time.perf_counter() - t
        return tuple(self.built[j] for j in range(n))

    def relation_inputs(self):
        """What every goal's relation is made from: ``Z'``, ``sys_trans &
        Z``, and :func:`_narrow_first`'s choice (made once, with the
        sizes it compares)."""
        got = self._parts.get("inputs")
        if got is None:
            game = self.game
            z = self.solution.winning
            # Every goal's moves are moves of sys_trans from Z: that
            # conjunction once, before the goals' own state sets, which
            # then meet a BDD already cut down to Z.
            allowed = game.sys_trans & z
            sizes = self._parts["middle"] = _middle_moves(game, self.layers, allowed)
            got = self._parts["inputs"] = (game.prime(z), allowed, _narrow_first(sizes))
        return got

    def relation_estimate(self) -> int:
        """A cheap forecast of the relations' cost, in BDD nodes: the move
        down from the middle layer of the goal with the most layers (the
        smaller of :func:`_narrow_first`'s two ways) times the number of
        layers of all goals.  Within a few times the relations' build
        time per node across the benchmark families; 0 with one layer."""
        self.relation_inputs()
        sizes = self._parts["middle"]
        return min(sizes) * sum(len(ls) for ls in self.layers) if sizes else 0

    def _build_all(self) -> None:
        game = self.game
        mgr = game.mgr
        say = self.progress or (lambda msg: None)
        n = len(self.layers)
        with mgr.reordering_paused():
            z_next, allowed, narrow = self.relation_inputs()
            chosen = self.jobs is None
            jobs = _strategy_jobs(mgr, self.layers, self.jobs)

            def relation(j):
                return _goal_relation(game, j, self.layers[j], z_next, allowed, narrow)
            todo = [j for j in range(n) if j not in self.built]
            if chosen and jobs > 1 and len(todo) > 2:
                # The first goal, timed, tells whether the others are worth a
                # fork (the goals of a specification cost alike).
                t = time.perf_counter()
                j = todo.pop(0)
                self.built[j] = relation(j)
                say(f"strategy: goal {j + 1}/{n}")
                if (time.perf_counter() - t) * len(todo) < PARALLEL_STRATEGY_SECONDS:
                    jobs = 1
            if jobs <= 1 or len(todo) < 2:
                for j in todo:
                    self.built[j] = relation(j)
                    say(f"strategy: goal {j + 1}/{n}")
            else:
                made = bdds_in_processes(
                    game.bdd, len(todo), lambda k: relation(todo[k]), min(jobs, len(todo)),
                    lambda k: say(f"strategy: goal {n - len(todo) + k}/{n} ({jobs} processes)"))
                self.built.update(zip(todo, made))


def synthesize_strategy(solution: Solution, jobs: int | None = None,
                        progress=None, relations: bool = True) -> SymbolicStrategy:
    """The symbolic strategy of a realizable ``solution``: its goals'
    iterates at the final ``Z`` and, with ``relations`` (the default),
    every goal's strategy relation; without, each relation is built when
    first asked for (:class:`SymbolicStrategy`).

    The goals' relations are independent of each other: with ``jobs`` > 1
    this process and ``jobs - 1`` forked ones take goals from a shared
    counter (:func:`~gr1kit.symbolic.processes.bdds_in_processes`), so the
    relations are the same functions as with one process.  Default: one
    process per CPU, at most ``MAX_BDD_JOBS``, when the iterates have at
    least ``PARALLEL_STRATEGY_NODES`` nodes and there is more than one
    goal, else 1; with more than two goals, 1 as well when the first goal's
    relation says the rest would take under ``PARALLEL_STRATEGY_SECONDS``;
    1 without the ``fork`` start method or on a backend other than CUDD.
    ``progress`` is called as ``progress(message)`` after each goal's
    relation.  Dynamic reordering is paused throughout.

    Raises
    ------
    ValueError
        If ``solution`` is unrealizable.
    """
    if not solution.realizable:
        raise ValueError("no strategy: the specification is unrealizable")
    t0 = time.perf_counter()
    n = len(solution.game.sys_live)
    with solution.game.mgr.reordering_paused():
        layers = tuple(tuple((y, tuple(xs)) for y, xs in goal_layers(solution, j))
                       for j in range(n))
    strategy = SymbolicStrategy(solution, layers, time.perf_counter() - t0,
                                jobs=jobs, progress=progress)
    if relations:
        strategy.relations
    return strategy


PARALLEL_STRATEGY_NODES = 1_000
"""Strategies whose iterates (``Y_r`` and ``X_r_i`` of all goals, nodes
counted with sharing) have fewer nodes are built in one process by default:
below, a fork and the transfer back cost more than the second process saves."""

PARALLEL_STRATEGY_SECONDS = 0.2
"""With more than two goals and no ``jobs`` given, the first goal's relation
is built here first: when it took so little that all the others would take
less than this many seconds in this process, they are built here too (a fork
and the transfer back would cost about what a second process saves)."""


def _strategy_jobs(mgr, layers, jobs):
    if mgr.name != "cudd":  # the relations come back as DDDMP files
        return 1
    return goal_jobs(jobs, len(layers), lambda: mgr.shared_size(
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
    pair would need.  With ``narrow`` (:func:`_narrow_first`) each layer is
    conjoined with ``allowed`` before it meets a primed set, so that only
    the moves reaching the goal need that conjunction and the disjunction
    is not conjoined with ``allowed`` again; the relation is the same.
    """
    mgr = game.mgr
    # The moves reaching the goal, going down a layer, and staying; with
    # many layers the last two are collected apart, each as a balanced
    # disjunction, and joined at the end, so that each "or" meets a smaller
    # BDD; with few, one disjunction costs less.
    apart = len(layers) > _MANY_LAYERS
    reach = game.sys_live[j] & z_next
    if narrow:
        reach = allowed & reach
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
    return reach if narrow else allowed & reach


def _narrow_first(sizes) -> bool:
    """Whether :func:`_goal_relation` should conjoin each layer with
    ``allowed`` before the primed sets, decided once for all goals on the
    goal with the most layers: whether its move down from the middle layer
    is the smaller BDD that way.  A layer times a primed set can be far
    larger than the relation, or smaller than the layer's part of
    ``allowed``; the middle layer stands for the many (the first and the
    last are small on a robot's grid, where the layers are rings of
    distance around the goal); the goals of a specification are alike, and
    deciding per goal costs more than it saves.  ``sizes``: that move's
    nodes both ways (:func:`_middle_moves`)."""
    return bool(sizes) and sizes[0] < sizes[1]


def _middle_moves(game, layers, allowed):
    """The nodes of the move down from the middle layer of the goal with
    the most layers, conjoined with ``allowed`` first and not (None with
    fewer than two layers)."""
    ls = max(layers, key=len, default=())
    if len(ls) < 2:
        return None
    k = len(ls) // 2
    (y0, _), (y1, _) = ls[k - 1], ls[k]
    exact, down = y1 & ~y0, game.prime(y0)
    return len((allowed & exact) & down), len(exact & down)


_MANY_LAYERS = 8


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
balanced tree; below, adding each to one BDD is faster."""


# -- output functions ------------------------------------------------------------

def output_functions(strategy: SymbolicStrategy, j: int, small: bool = True) -> list:
    """The output functions ``[(bit, f)]`` of goal ``j`` (see
    :func:`skolem_functions`), computed once per strategy and kind.

    Both kinds take the same value wherever the choice matters (a winning
    state and an input env safety allows), so they define one strategy.
    ``small`` (the certificate's) are the smaller BDDs, which z3 checks
    faster; ``small=False`` (explicit extraction's, which only evaluates
    them on that care set) are computed several times sooner.
    """
    key = j if small else ("fast", j)
    funcs = strategy.outputs.get(key)
    if funcs is None:
        funcs = strategy.outputs[key] = skolem_functions(
            strategy.game, strategy.relation(j), simplify_first=not small)
    return funcs


def skolem_functions(game, rel, care=None, simplify_first=False):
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


def reachable_states(strategy: SymbolicStrategy, start=None):
    """The states the strategy can visit, as a BDD over ``x, y``.

    The least set that holds the initial states inside ``Z`` (``env_init &
    sys_init & Z``, and ``start & Z`` when given) and every move of every
    goal's relation from it under an input env safety allows.  It is closed
    under each goal's strategy whatever goal is being pursued, so it can
    stand for ``Z`` as a certificate's invariant.  Computed by images of the
    frontier under the union of the relations (one image per step instead
    of one per goal).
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


# -- documents ---------------------------------------------------------------------

def variables_doc(spec) -> list:
    """The ``variables`` entry of gr1kit's strategy and certificate documents."""
    out = []
    for v in spec.variables:
        d = {"name": v.name, "owner": v.owner, "type": "bool" if v.is_bool else "int"}
        if not v.is_bool:
            d.update(lo=v.lo, hi=v.hi)
        out.append(d)
    return out


def bits_doc(game) -> dict:
    """The ``bits`` entry of the BDD documents: variable -> its bit names."""
    return {v.name: ([v.name] if v.is_bool else game.layout.bits(v.name))
            for v in game.spec.variables}


def doc_nodes(nodes) -> list:
    """:func:`~gr1kit.symbolic.backend.export_dag` nodes ``[name, low,
    high]`` as the documents' ``[bit, primed, low, high]``."""
    return [[*_split_prime(name), lo, hi] for name, lo, hi in nodes]


def _split_prime(name):
    return (name[:-1], True) if name.endswith("'") else (name, False)


def dump_symbolic_strategy(strategy: SymbolicStrategy) -> str:
    """The symbolic strategy as JSON (``docs/formats/symbolic-strategy.md``)."""
    game = strategy.game
    n = len(strategy.relations)
    roots = {"winning": strategy.solution.winning}
    for j, rel in enumerate(strategy.relations):
        roots[f"goal{j}"] = rel
        roots[f"goal{j}.J"] = game.sys_live[j]
    nodes, refs = export_dag(game.bdd, roots)
    doc = {
        "format": "gr1kit-symbolic-strategy", "version": 1,
        "spec": game.spec.name, "semantics": strategy.solution.semantics,
        "variables": variables_doc(game.spec),
        "bits": bits_doc(game),
        "env_bits": list(game.x), "sys_bits": list(game.y),
        "nodes": doc_nodes(nodes),
        "winning": refs["winning"],
        "goals": [{"relation": refs[f"goal{j}"], "liveness": refs[f"goal{j}.J"]}
                  for j in range(n)],
    }
    return json.dumps(doc, separators=(",", ":"))


def load_symbolic_strategy(text: str, mgr, path: str = "<strategy>") -> dict:
    """Read :func:`dump_symbolic_strategy` output into manager ``mgr``.

    Returns ``{"winning": u, "relations": [u_j], "liveness": [u_j],
    "doc": header}``; declares the bits (and primed copies) as needed.

    Raises
    ------
    InputError
        Malformed JSON, or not a gr1kit symbolic strategy.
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
