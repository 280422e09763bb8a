"""The environment's side: counter-strategies and counter-runs.

Where the system loses (outside ``Z``), the environment wins, and this
module computes how.  The environment's winning set is the dual of the GR(1)
fixpoint, in slugs' transition-based form
(``extensionCounterstrategy.hpp``)::

    W = mu Z. \\/_j nu Y. /\\_i mu X. Epre( (!J_j | Z') & Y' & (X' | J^e_i) )

with the environment's enforceable predecessor (the environment chooses
the next input, then every legal system answer must land in the target)::

    Epre(T) = exists x'. ( rho_e & forall y'. (rho_s -> T) )

so ``Epre(T) = !Cpre(!T)`` and ``W`` is the complement of the system's
``Z``.  A state with a legal input after which the system has no legal move
is in ``Epre(T)`` for every ``T``: deadlock is how the environment wins a
safety conflict.

The strategy keeps a memory ``(j, i)``: the system goal ``j`` it blocks and
the environment goal ``i`` it is working towards.  In a state of rank ``k``
(the least ``k`` with the state in ``W_k``, the ``k``-th iterate of the
outer ``mu``), it keeps ``j`` while the state lies in ``Y[k][j]`` (else it
takes the least ``j`` that does), and picks an input that forces the next
state into ``Y[k][j]`` by a transition that violates ``J_j`` or drops to
``W_(k-1)``, and that either meets ``J^e_i`` (then ``i`` advances) or drops
to a lower ``X`` iterate.  Along any play the rank never grows, so it is
eventually constant; then ``J_j`` never holds again while every ``J^e_i``
holds infinitely often; or the play ends in a deadlock of the system.

The strategy may be computed on one game (e.g. the unrealizable core) and
played against the system moves of another (the full specification) whose
system is more constrained (:func:`counter_run`, :func:`extract_counter`):
every legal move there is legal in the core, so the strategy still wins.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from ..logic.bitblast import value_of_bits
from .backend import let
from .fixpoint import winning_set
from .game import Game
from .strategy import variables_doc
from .unrealizable import SYS_PARTS, subgame

__all__ = ["CounterStrategy", "CounterRun", "RunStep", "ExplicitCounterStrategy",
           "counter_strategy", "losing_initial", "counter_run", "extract_counter",
           "decode", "encode_values", "legal_moves", "matching_move", "env_input",
           "update_memory", "goals_met", "state_key"]


@dataclass(frozen=True, eq=False)
class CounterStrategy:
    """The environment's winning strategy on ``game`` (symbolic).

    Attributes
    ----------
    game : Game
    semantics : str
    levels : tuple
        ``levels[k] = (W_k, per_goal)`` with ``per_goal[j] = (Y[k][j], xs)``
        and ``xs[i]`` the increasing iterates ``X_1, X_2, ...`` of the inner
        ``mu`` for environment goal ``i`` at the final ``Y[k][j]``.
    winning : BDD
        ``W``, the environment's winning states (over ``x, y``).
    seconds : float
    """

    game: Game
    semantics: str
    levels: tuple
    winning: object
    seconds: float = 0.0
    _cache: dict = field(default_factory=dict, repr=False)

    def blocked_goal_id(self, j: int):
        """The conjunct id of system goal ``j`` (None when the game has none)."""
        goals = self.game.spec.sys_liveness
        return goals[j].id if j < len(goals) else None


def _epre(game, target):
    mgr = game.mgr
    forced = mgr.or_forall(~game.sys_trans, target, game.yp)
    return mgr.and_exists(game.env_trans, forced, game.xp)


def counter_strategy(game: Game, semantics: str = "standard") -> CounterStrategy:
    """Compute the environment's winning region and strategy on ``game``.

    Returns
    -------
    CounterStrategy
        Its ``winning`` is the complement of the system's winning set.
    """
    t0 = time.perf_counter()
    mgr = game.mgr
    levels = []
    w_prev = mgr.false
    while True:
        w_new = mgr.false
        per_goal = []
        avoid_base = game.prime(w_prev)
        for goal in game.sys_live:
            avoid = ~goal | avoid_base
            y = mgr.true
            while True:
                live = avoid & game.prime(y)
                y_new = y
                xs_all = []
                for env_goal in game.env_live:
                    x = mgr.false
                    iters = []
                    while True:
                        x_new = _epre(game, live & (game.prime(x) | env_goal))
                        if x_new == x:
                            break
                        iters.append(x_new)
                        x = x_new
                    xs_all.append(tuple(iters))
                    y_new = y_new & x
                if y_new == y:
                    break
                y = y_new
            per_goal.append((y, tuple(xs_all)))
            w_new = w_new | y
        w_new = w_new | w_prev
        if w_new == w_prev:
            break
        levels.append((w_new, tuple(per_goal)))
        w_prev = w_new
    return CounterStrategy(game, semantics, tuple(levels), w_prev,
                           time.perf_counter() - t0)


# -- evaluation at explicit states -----------------------------------------

def _holds(bdd, assignment, u) -> bool:
    return let(bdd, assignment, u) == bdd.true


def decode(game: Game, assignment: dict, primed: bool = False, owner=None) -> dict:
    """Bits (BDD variable names -> bool) to a spec valuation (name -> value).

    ``owner`` ("env" or "sys") restricts to that side's variables.
    """
    suffix = "'" if primed else ""
    out = {}
    for v in game.spec.variables:
        if owner is not None and v.owner != owner:
            continue
        if v.is_bool:
            out[v.name] = bool(assignment[v.name + suffix])
        else:
            bits = [bool(assignment[b + suffix]) for b in game.layout.bits(v.name)]
            out[v.name] = value_of_bits(bits, v.lo)
    return out


def _rank(cs, a) -> int:
    bdd = cs.game.bdd
    for k, (w, _) in enumerate(cs.levels):
        if _holds(bdd, a, w):
            return k
    raise ValueError("state is not winning for the environment")


def _choose_goal(cs, k, a, j):
    bdd = cs.game.bdd
    per_goal = cs.levels[k][1]
    if j < len(per_goal) and _holds(bdd, a, per_goal[j][0]):
        return j
    for jj, (y, _) in enumerate(per_goal):
        if _holds(bdd, a, y):
            return jj
    raise AssertionError("W_k is the union of its Y[k][j]")


def _moves(cs, k, j, i, r):
    """``rho_e & forall y'. (rho_s -> target)`` for rank k, goal j, env goal i, X rank r."""
    key = (k, j, i, r)
    u = cs._cache.get(key)
    if u is None:
        game = cs.game
        mgr = game.mgr
        w_prev = cs.levels[k - 1][0] if k else mgr.false
        y, xs = cs.levels[k][1][j]
        prev = xs[i][r - 1] if r else mgr.false
        target = ((~game.sys_live[j] | game.prime(w_prev)) & game.prime(y)
                  & (game.prime(prev) | game.env_live[i]))
        forced = mgr.or_forall(~game.sys_trans, target, game.yp)
        u = game.env_trans & forced
        cs._cache[key] = u
    return u


def env_input(cs: CounterStrategy, a: dict, memory: tuple):
    """The input the counter-strategy picks at state ``a`` (bits of ``x, y``).

    Parameters
    ----------
    memory : (int, int)
        ``(j, i)``: the blocked system goal and the pursued environment
        goal; ``(0, 0)`` at the start.

    Returns
    -------
    (dict, tuple)
        The primed env bits chosen, and the memory (``j`` re-chosen when the
        state left ``Y[k][j]``).  Pass both to :func:`update_memory` with
        the system's answer.

    Raises
    ------
    ValueError
        If ``a`` is not a winning state of the environment.
    """
    game = cs.game
    bdd = game.bdd
    j, i = memory
    k = _rank(cs, a)
    j = _choose_goal(cs, k, a, j)
    iters = cs.levels[k][1][j][1][i]
    for r, x in enumerate(iters):
        if _holds(bdd, a, x):
            break
    else:
        raise AssertionError("Y[k][j] lies inside every X[k][j][i]")
    u = let(bdd, a, _moves(cs, k, j, i, r))
    xp = bdd.pick(u, care_vars=set(game.xp))
    if xp is None:
        raise AssertionError("Epre promised an input")
    return dict(xp), (j, i)


def update_memory(cs: CounterStrategy, a: dict, xp: dict, yp: dict, memory: tuple) -> tuple:
    """The memory after the transition ``a -> (xp, yp)``: the pursued
    environment goal advances when the transition meets it."""
    j, i = memory
    full = dict(a)
    full.update(xp)
    full.update(yp)
    if _holds(cs.game.bdd, full, cs.game.env_live[i]):
        i = (i + 1) % len(cs.game.env_live)
    return (j, i)


def legal_moves(game: Game, a: dict, xp: dict, limit: int | None = None) -> list:
    """The system's legal answers (primed sys bits) at state ``a`` after input ``xp``.

    At most ``limit`` of them (all when None), in the BDD package's order.
    """
    bdd = game.bdd
    full = dict(a)
    full.update(xp)
    u = let(bdd, full, game.sys_trans)
    out = []
    if u == bdd.false:
        return out
    for yp in bdd.pick_iter(u, care_vars=set(game.yp)):
        out.append(dict(yp))
        if limit is not None and len(out) >= limit:
            break
    return out


def state_key(game: Game, a: dict, memory: tuple = ()) -> tuple:
    """A hashable key of state ``a`` (and a memory)."""
    return (tuple(bool(a[b]) for b in game.x + game.y), tuple(memory))


def encode_values(game: Game, values: dict, primed: bool = False) -> dict:
    """Spec valuation (name -> value, some variables) to bits.

    Raises
    ------
    KeyError
        An unknown variable name.
    ValueError
        A value outside the variable's range, or a Boolean given a number
        other than 0 or 1.
    """
    suffix = "'" if primed else ""
    out = {}
    for name, value in values.items():
        v = game.spec.variable(name)
        if v.is_bool:
            if value not in (0, 1, True, False):
                raise ValueError(f"{name} is Boolean: use 0 or 1")
            out[name + suffix] = bool(value)
            continue
        if not v.lo <= int(value) <= v.hi:
            raise ValueError(f"{name} ranges over {v.lo}..{v.hi}")
        n = int(value) - v.lo
        for k, b in enumerate(game.layout.bits(name)):
            out[b + suffix] = bool((n >> k) & 1)
    return out


def matching_move(game: Game, a: dict, xp: dict, values: dict):
    """A legal system answer whose sys variables agree with ``values``, or None.

    ``values`` (name -> value) may name some of the system's variables only.
    """
    bdd = game.bdd
    full = {**a, **xp, **encode_values(game, values, primed=True)}
    u = let(bdd, full, game.sys_trans)
    yp = bdd.pick(u, care_vars=set(game.yp))
    if yp is None:
        return None
    yp = dict(yp)
    for k, val in full.items():
        if k in yp:
            yp[k] = val
    return yp


def _unprime(d: dict) -> dict:
    return {k[:-1]: v for k, v in d.items()}


def losing_initial(cs: CounterStrategy, play: Game | None = None):
    """A losing initial choice of the environment.

    Returns
    -------
    (x0, states) : (dict, list of dict)
        ``x0`` the environment's initial bits; ``states`` the initial states
        (bits of ``x, y``) the system may then start from in ``play``
        (default ``cs.game``): all of them under the standard semantics
        (the system chooses), one under the robotics semantics.  An empty
        list means no initial output satisfies the initial conditions.

    Raises
    ------
    ValueError
        If every initial state is winning for the system (realizable).
    """
    game = cs.game
    play = play or game
    mgr = game.mgr
    bdd = game.bdd
    xs, ys = set(game.x), set(game.y)
    if cs.semantics == "robotics":
        bad = game.env_init & game.sys_init & cs.winning
        a = bdd.pick(bad, care_vars=xs | ys)
        if a is None:
            raise ValueError("no losing initial state: the game is realizable")
        x0 = {b: a[b] for b in game.x}
        return x0, [dict(a)]
    some = mgr.exist(game.y, game.env_init)
    all_bad = mgr.forall(game.y, ~(game.env_init & game.sys_init) | cs.winning)
    x0 = bdd.pick(some & all_bad, care_vars=xs)
    if x0 is None:
        raise ValueError("no losing initial input: the game is realizable")
    x0 = dict(x0)
    u = let(bdd, x0, play.env_init & play.sys_init)
    states = []
    if u != bdd.false:
        for ya in bdd.pick_iter(u, care_vars=ys):
            s = dict(x0)
            s.update(ya)
            states.append(s)
            if len(states) >= 4096:
                break
    return x0, states


# -- one counter-run --------------------------------------------------------

@dataclass(frozen=True)
class RunStep:
    """One state of a counter-run and what the next transition meets.

    Attributes
    ----------
    env, sys : dict
        Valuations of the environment's and the system's variables.
    env_goals, sys_goals : tuple of str
        Liveness conjunct ids met by the transition from this step to the
        next (for the last step of a loop: back to the loop's start).
    """

    env: dict
    sys: dict
    env_goals: tuple = ()
    sys_goals: tuple = ()


@dataclass(frozen=True)
class CounterRun:
    """A play of the counter-strategy against one system.

    Attributes
    ----------
    steps : tuple of RunStep
    end : str
        ``"deadlock"`` (after the last step the environment picks
        ``final_input`` and the system has no legal move), ``"loop"`` (the
        play returns from the last step to ``steps[loop_start]`` forever),
        ``"no_initial"`` (for the initial input ``final_input`` no initial
        output satisfies the initial conditions), or ``"bound"`` (stopped
        after ``max_steps`` without repeating).
    loop_start : int or None
    final_input : dict or None
    blocked_goals : tuple of str
        For a loop: the system goals met on no transition of the loop.
    goal_ids, env_goal_ids : tuple of str
        The system and environment liveness ids of the played specification.
    """

    steps: tuple
    end: str
    loop_start: int | None = None
    final_input: dict | None = None
    blocked_goals: tuple = ()
    goal_ids: tuple = ()
    env_goal_ids: tuple = ()

    def to_json(self) -> dict:
        return {"end": self.end, "loop_start": self.loop_start,
                "final_input": self.final_input, "blocked_goals": list(self.blocked_goals),
                "steps": [{"env": s.env, "sys": s.sys, "env_goals": list(s.env_goals),
                           "sys_goals": list(s.sys_goals)} for s in self.steps]}


def goals_met(play: Game, full: dict) -> tuple:
    """``(env goal ids, sys goal ids)`` of ``play`` met by transition ``full``
    (bits of ``x, y, x', y'``)."""
    bdd = play.bdd
    spec = play.spec
    sys_ids = tuple(c.id for c in spec.sys_liveness
                    if _holds(bdd, full, play.conjunct_bdds[c.id]))
    env_ids = tuple(c.id for c in spec.env_liveness
                    if _holds(bdd, full, play.conjunct_bdds[c.id]))
    return env_ids, sys_ids


def _sys_safe_set(play):
    """States from which ``play``'s system can keep its safety forever."""
    spec = play.spec
    ids = [c.id for p in ("sys_init", "sys_safety") for c in spec.part(p)]
    return winning_set(subgame(play, ids))


def _approach_layers(play, goal, bound: int = 10_000) -> list:
    """States from which ``goal`` (a transition) is reachable within r + 1
    steps if both players cooperate: ``[L_0, L_1, ...]``, increasing."""
    mgr = play.mgr
    moves = play.env_trans & play.sys_trans
    qvars = play.xp + play.yp
    layer = mgr.and_exists(moves, goal, qvars)
    layers = [layer]
    while len(layers) < bound:
        nxt = layer | mgr.and_exists(moves, play.prime(layer), qvars)
        if nxt == layer:
            break
        layers.append(nxt)
        layer = nxt
    return layers


def _distance(bdd, layers, a) -> int:
    for r, u in enumerate(layers):
        if _holds(bdd, a, u):
            return r
    return len(layers)


def _prefer(play, safe, a, xp, moves, layers):
    """The system's answer a counter-run shows: one that keeps the system
    safe if any does, then one that meets the blocked goal or gets closer
    to it (as if the environment cooperated), then one meeting as many of
    its goals as possible."""
    bdd = play.bdd
    best, best_score = None, None
    for yp in moves:
        full = dict(a)
        full.update(xp)
        full.update(yp)
        nxt = _unprime({**xp, **yp})
        score = (_holds(bdd, nxt, safe), -_distance(bdd, layers, nxt),
                 len(goals_met(play, full)[1]))
        if best_score is None or score > best_score:
            best, best_score = yp, score
    return best


def counter_run(cs: CounterStrategy, play: Game | None = None, max_steps: int = 10_000,
                choices: int = 64) -> CounterRun:
    """Play the counter-strategy against a system that tries its best.

    The environment's inputs are the counter-strategy's; the system answers
    with a legal move of ``play`` (default ``cs.game``) that keeps it able
    to meet its safety if any does, else any, preferring moves that meet
    more of its goals (among the first ``choices`` legal moves).  All
    choices are deterministic, so the run is a lasso or ends in a deadlock.

    Returns
    -------
    CounterRun
    """
    play = play or cs.game
    goal_ids = tuple(c.id for c in play.spec.sys_liveness)
    env_goal_ids = tuple(c.id for c in play.spec.env_liveness)
    x0, states = losing_initial(cs, play)
    if not states:
        return CounterRun((), "no_initial", final_input=decode(play, x0, owner="env"),
                          goal_ids=goal_ids, env_goal_ids=env_goal_ids)
    safe = _sys_safe_set(play)
    bdd = play.bdd
    a = next((s for s in states if _holds(bdd, s, safe)), states[0])
    cur_bits = play.x + play.y
    memory = (0, 0)
    seen = {}
    approach = {}   # blocked goal -> cooperative distance layers
    raw = []     # (a, full transition or None)
    end, loop_start, final = "bound", None, None
    while len(raw) < max_steps:
        key = (tuple(bool(a[b]) for b in cur_bits), memory)
        if key in seen:
            end, loop_start = "loop", seen[key]
            break
        seen[key] = len(raw)
        xp, memory = env_input(cs, a, memory)
        moves = legal_moves(play, a, xp, limit=choices)
        if not moves:
            raw.append((a, None))
            end, final = "deadlock", decode(play, xp, primed=True, owner="env")
            break
        j = memory[0]
        if j not in approach:
            approach[j] = _approach_layers(play, cs.game.sys_live[j])
        yp = _prefer(play, safe, a, xp, moves, approach[j])
        full = {**a, **xp, **yp}
        raw.append((a, full))
        memory = update_memory(cs, a, xp, yp, memory)
        a = _unprime({**xp, **yp})
    steps = []
    for a_t, full in raw:
        env_g, sys_g = goals_met(play, full) if full is not None else ((), ())
        steps.append(RunStep(decode(play, a_t, owner="env"), decode(play, a_t, owner="sys"),
                             env_g, sys_g))
    blocked = ()
    if end == "loop":
        met = {g for s in steps[loop_start:] for g in s.sys_goals}
        blocked = tuple(g for g in goal_ids if g not in met)
    return CounterRun(tuple(steps), end, loop_start, final, blocked, goal_ids, env_goal_ids)


# -- the explicit counter-strategy ------------------------------------------

@dataclass(frozen=True)
class ExplicitCounterStrategy:
    """The counter-strategy as an explicit automaton (``docs/explain.md``).

    ``doc`` is the ``gr1kit-counterstrategy`` JSON document (None when
    ``complete`` is False: ``max_states`` stopped the enumeration).
    """

    doc: dict | None
    complete: bool
    states: int
    seconds: float
    reason: str = ""


def extract_counter(cs: CounterStrategy, play: Game | None = None,
                    max_states: int = 10_000) -> ExplicitCounterStrategy:
    """Enumerate the counter-strategy from a losing initial choice.

    States are pairs of a valuation and the memory ``(j, i)``; each holds
    the input the environment picks there and one successor per legal
    answer of ``play``'s system (default ``cs.game``).  A state whose
    input leaves the system no legal move is marked ``deadlock``.
    """
    t0 = time.perf_counter()
    play = play or cs.game
    x0, initial = losing_initial(cs, play)
    cur_bits = play.x + play.y
    ids, states, queue = {}, [], []

    def intern(a, memory):
        key = (tuple(bool(a[b]) for b in cur_bits), memory)
        sid = ids.get(key)
        if sid is None:
            sid = len(states)
            ids[key] = sid
            states.append({"id": sid, "valuation": decode(play, a), "successors": []})
            queue.append((sid, a, memory))
        return sid

    init_ids = [intern(a, (0, 0)) for a in initial]
    head = 0
    while head < len(queue):
        if len(states) > max_states:
            return ExplicitCounterStrategy(None, False, len(states), time.perf_counter() - t0,
                                           f"more than {max_states} states (--max-states)")
        sid, a, memory = queue[head]
        head += 1
        xp, memory = env_input(cs, a, memory)
        st = states[sid]
        j, i = memory
        st["goal"] = j
        st["blocks"] = cs.blocked_goal_id(j)
        st["env_goal"] = i
        st["input"] = decode(play, xp, primed=True, owner="env")
        moves = legal_moves(play, a, xp)
        st["deadlock"] = not moves
        st["successors"] = [intern(_unprime({**xp, **yp}), update_memory(cs, a, xp, yp, memory))
                            for yp in moves]
    doc = {
        "format": "gr1kit-counterstrategy", "version": 1,
        "spec": play.spec.name, "semantics": cs.semantics,
        "variables": variables_doc(play.spec),
        "core": [c.id for p in SYS_PARTS for c in cs.game.spec.part(p)],
        "goals": [c.id for c in cs.game.spec.sys_liveness],
        "env_goals": [c.id for c in cs.game.spec.env_liveness],
        "initial_input": decode(play, x0, owner="env"),
        "initial": init_ids,
        "states": states,
    }
    return ExplicitCounterStrategy(doc, True, len(states), time.perf_counter() - t0)
