"""The GR(1) fixpoints on BDDs.

Implements the three nested fixpoints of Piterman, Pnueli and Sa'ar (VMCAI
2006) and Bloem et al. (JCSS 2012), in slugs' transition-based form so that
liveness formulas may use primes (transition goals)::

    Z = nu Z. /\\_j mu Y. \\/_i nu X. Z & Cpre( (J_j & Z') | Y' | (!J^e_i & X') )

with the controllable predecessor (the system moves after seeing the
environment's next input, slugs' default)::

    Cpre(T) = forall x'. ( rho_e -> exists y'. (rho_s & T) )

``Z`` is the winning set; the iterates ``Y[j][r]`` and ``X[j][r][i]`` are
recomputed for strategy extraction and certificates by
:func:`goal_layers` (keeping every iterate during the solve is the largest
memory cost).  See ``proofs/gr1-fixpoint.md`` for why the certificate built
from them proves the strategy.

Initial conditions (``semantics``):

``standard``
    ``forall x. (exists y. env_init) -> exists y. (env_init & sys_init & Z)``
    (slugs' default when env init speaks of inputs only).
``robotics``
    ``forall x, y. (env_init & sys_init) -> Z`` (slugs'
    ``--sysInitRoboticsSemantics``).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

from ..logic.spec import GR1Spec
from .encoding import Game, encode_spec

__all__ = ["Solution", "solve_gr1", "solve_game", "cpre", "goal_layers",
           "initial_ok", "env_vacuous", "SEMANTICS"]

SEMANTICS = ("standard", "robotics")


@dataclass(frozen=True, eq=False)
class Solution:
    """The result of solving a GR(1) game.

    Attributes
    ----------
    game : Game
    semantics : str
    winning : BDD
        ``Z``, over unprimed bits.
    realizable : bool
    layers : tuple or None
        Per sys goal, the iterates ``(Y_r, (X_r_i, ...))`` at the final
        ``Z`` (see :func:`goal_layers`), when the solve kept them.
    env_vacuous : bool
        No initial state satisfies env init, or the environment has no
        infinite admissible play from any initial state: the specification
        is realizable only vacuously (a warning, not an error).
    seconds : dict
        Phase -> wall seconds.
    iterations : dict
        Fixpoint iteration counts.
    """

    game: Game
    semantics: str
    winning: object
    realizable: bool
    env_vacuous: bool
    seconds: dict = field(default_factory=dict)
    iterations: dict = field(default_factory=dict)
    layers: tuple | None = None


def cpre(game: Game, target):
    """States from which the system can force the next transition into ``target``.

    ``target`` is over ``x, y, x', y'``; the result over ``x, y``.
    """
    mgr = game.mgr
    if _PREQUANTIFY and game.yp_free:
        # exists y'. rho_s & T = exists y'_bound. rho_s & (exists y'_free. T)
        # for the bits rho_s does not read (jcss12_4: 2 of 20 bits).  Off
        # by default: measured mixed (docs/performance.md, "Issue 6,
        # seventh pass").
        target = mgr.exist(game.yp_free, target)
        moves = mgr.and_exists(game.sys_trans, target, game.yp_bound)
    else:
        moves = mgr.and_exists(game.sys_trans, target, game.yp)
    return mgr.or_forall(~game.env_trans, moves, game.xp)


def _check_semantics(semantics):
    if semantics not in SEMANTICS:
        raise ValueError(f"unknown semantics {semantics!r}; choose one of {', '.join(SEMANTICS)}")


def initial_ok(game: Game, winning, semantics: str) -> bool:
    """Whether the initial condition holds for winning set ``winning``."""
    _check_semantics(semantics)
    mgr = game.mgr
    if semantics == "robotics":
        bad = game.env_init & game.sys_init & ~winning
        return bad == mgr.false
    some_env = mgr.exist(game.y, game.env_init)
    good = mgr.exist(game.y, game.env_init & game.sys_init & winning)
    return (some_env & ~good) == mgr.false


def solve_game(game: Game, semantics: str = "standard",
               progress: Callable[[str], None] | None = None,
               recycle: bool = True, keep_layers: bool = True,
               reuse: bool = True, offload: float | None = None) -> Solution:
    """Compute the winning set ``Z`` of ``game`` and decide realizability.

    Parameters
    ----------
    recycle : bool
        Start each ``X`` iteration from the same iterate of the previous
        ``Z`` round instead of from ``Z`` (fixpoint recycling; sound
        because the iterates only shrink as ``Z`` shrinks, see
        ``proofs/gr1-fixpoint.md``).
    keep_layers : bool
        Keep the iterates of the last ``Z`` round (computed at the final
        ``Z``) in :attr:`Solution.layers`, so that strategy extraction need
        not recompute them.
    reuse : bool
        Do not recompute a goal's ``mu Y`` in a round where it meets the
        same ``Z`` as in its last computation (the result is the same;
        ``proofs/gr1-fixpoint.md``, section 1 (d)).  Counted in
        ``iterations["goals_reused"]``.
    offload : float, optional
        Once the iterates held for later (each goal's hint for the next
        round and layers for the strategy) have this many nodes (summed
        over the goals), keep them in a
        :class:`~gr1kit.symbolic.backend.SideStore`, out of the way of
        CUDD's sifting.  Default ``OFFLOAD_NODES`` (never, for now); ``0``
        from the start; ``float("inf")`` never.  Changes no result.
    """
    _check_semantics(semantics)
    mgr = game.mgr
    t0 = time.perf_counter()
    z = mgr.true
    iters = {"Z": 0, "Y": 0, "X": 0, "goals_reused": 0}
    n = len(game.sys_live)
    # Per goal, the Z its last mu Y was computed at, and what it gave:
    # mu Y (and its iterates) is a function of Z alone (a hint changes only
    # where the X iterations start), so a goal that meets the same Z again
    # in the next round gives the same again and is not recomputed.  In
    # the last round every goal meets the final Z; a goal after the last
    # one that shrank Z in the round before meets the Z it had then.
    # ``held[j]``: goal j's iterates ``(layers, final X sets)`` from its last
    # computation, the next round's hint and, at the end, its layers.
    z_at, y_at, held = [None] * n, [None] * n, [None] * n
    if offload is None:
        offload = OFFLOAD_NODES
    held_nodes = [0] * n   # per goal, the nodes of held[j] (while in the manager)
    store = None
    while True:
        iters["Z"] += 1
        z_old = z
        for j, goal in enumerate(game.sys_live):
            if reuse and z_at[j] is not None and z == z_at[j]:
                iters["goals_reused"] += 1
            else:
                if store is None and sum(held_nodes) >= offload:
                    store = mgr.side_store()
                    if store is None:      # the backend has none: do not ask again
                        offload = float("inf")
                    else:
                        held = [_map_held(store.put, h) for h in held]
                hint = held[j] if recycle else None
                if store is not None:
                    hint = _map_held(store.get, hint)
                layers = [] if (recycle or keep_layers) else None
                final_xs = [] if recycle else None
                y_at[j] = _mu_y(game, z, goal, iters, layers, hint, final_xs)
                del hint
                z_at[j] = z
                held[j] = (layers, final_xs)
                if store is not None:
                    held[j] = _map_held(store.put, held[j])
                elif offload != float("inf"):
                    held_nodes[j] = mgr.shared_size(_held_bdds(held[j]))
                del layers, final_xs
            z = z & y_at[j]
            if progress is not None:
                progress(f"Z iteration {iters['Z']}, goal {j + 1}/{n}")
        if z == z_old:
            break
    t1 = time.perf_counter()
    realizable = initial_ok(game, z, semantics)
    vacuous = env_vacuous(game)
    t2 = time.perf_counter()
    if store is not None and keep_layers:
        # Copied back last (with reordering paused, SideStore._copy): with
        # them alive a sifting in the checks above cost genbuf_50 8 s.
        held = [_map_held(store.get, h) for h in held]
    kept = tuple(tuple(h[0]) for h in held) if keep_layers else None
    seconds = {"fixpoint": t1 - t0, "initial": t2 - t1}
    if store is not None:
        seconds["offload"] = store.seconds
    return Solution(game=game, semantics=semantics, winning=z, realizable=realizable,
                    env_vacuous=vacuous, seconds=seconds, iterations=iters, layers=kept)


def _held_bdds(held) -> list:
    """The BDDs of ``held = (layers, final X sets)``."""
    layers, final_xs = held
    out = [u for y, xs in (layers or ()) for u in (y, *xs)]
    return out + [x for x in (final_xs or ()) if x is not None]


def _map_held(fn, held):
    """``held = (layers, final X sets)`` (either may be None, and so may
    a final X set) with ``fn`` applied to every BDD."""
    if held is None:
        return None
    layers, final_xs = held
    return ([(fn(y), [fn(x) for x in xs]) for y, xs in layers] if layers is not None else None,
            [fn(x) for x in final_xs] if final_xs is not None else None)


def _mu_y(game, z, goal, iters, layers=None, hint=None, final_xs=None):
    """``mu Y. \\/_i nu X. Cpre((J & Z') | Y' | (!J^e_i & X'))``.

    With ``layers`` a list, append ``(Y_r, [X_r_i ...])`` for r = 1, 2, ...
    With ``hint = (layers, final_xs)`` of the previous, larger ``Z``, start
    the ``X`` iteration of step ``r`` from ``Z & X_i`` of that round's step
    ``r`` (or of its last step, computed with its final ``Y``, beyond its
    length): an upper bound of the greatest fixpoint.  ``final_xs``, when a
    list, receives the ``X`` sets of the last (unchanging) step.
    """
    mgr = game.mgr
    # Renaming to primed bits is a homomorphism, so primes already known are
    # reused instead of renaming again (_REUSE_PRIMES): ``Z'`` for an X
    # iteration that starts at ``Z``, the prime an iteration computed for
    # its last iterate, and ``Y_(r+1)' = Y_r' | X_r_1' | ...``.
    z_p = game.prime(z)
    reach = goal & z_p
    y, y_p = mgr.false, mgr.false
    step = 0
    while True:
        iters["Y"] += 1
        start = reach | y_p
        y_new = y
        xs, xs_p = [], []
        for i, env_goal in enumerate(game.env_live):
            not_env = ~env_goal
            if hint is not None:
                old_layers, old_final = hint
                bound = old_layers[step][1][i] if step < len(old_layers) else old_final[i]
                x = z if bound is None else z & bound
            else:
                x = z
            x_p = None
            if not_env == mgr.false:
                # Env liveness i is ``true``: the iterate does not read X, so
                # its first step is the fixpoint (not a second one to see it).
                iters["X"] += 1
                x = z & cpre(game, start)
                mgr.check_reordering_budget()
            else:
                x_p = z_p if (x is z and _REUSE_PRIMES) else game.prime(x)
                while True:
                    iters["X"] += 1
                    # Intersected with Z so that the iteration decreases from
                    # its start (proofs/gr1-fixpoint.md, section 1).
                    x_new = z & cpre(game, start | (not_env & x_p))
                    mgr.check_reordering_budget()
                    if x_new == x:
                        break
                    x = x_new
                    if x == y and _STOP_AT_Y:
                        # The greatest fixpoint holds Y (section 1 (f)), and
                        # the iteration never goes below it: this is it.
                        x_p = y_p
                        break
                    x_p = game.prime(x)
            xs.append(x)
            xs_p.append(x_p)
            y_new = y_new | x
        if y_new == y:
            if final_xs is not None:
                final_xs.extend(xs)
            return y
        if layers is not None:
            layers.append((y_new, xs))
        if y_new == z and _STOP_AT_Z:
            # Y cannot grow past Z (every X is inside it), so Y = Z is the
            # fixpoint: no step to see it (proofs/gr1-fixpoint.md, section
            # 1 (e)).  That step's X sets are not computed, so the next
            # round, if any, starts those from Z.
            if final_xs is not None:
                final_xs.extend([None] * len(xs))
            return y_new
        if _REUSE_PRIMES and all(p is not None for p in xs_p):
            for x_p in xs_p:
                y_p = y_p | x_p
        else:
            y_p = game.prime(y_new)
        y = y_new
        step += 1


# benchmarks/speed_variants.py variants ``no_y_stop`` and ``no_x_stop`` clear these
_STOP_AT_Z = True
_STOP_AT_Y = True
_PREQUANTIFY = False  # variant ``prequantify`` sets it
_REUSE_PRIMES = True  # variant ``rename_primes`` clears it

OFFLOAD_NODES = float("inf")
"""Nodes of the iterates a solve holds for later (each goal's own shared
size, summed over the goals) from which they move to a side store
(``solve_game(offload=...)``).  Off by default (docs/performance.md,
"Issue 6, eighth pass"): at 50000 genbuf_50's fixpoint took 19.6 s against
29.2 and genbuf_70's 34.5 against 40.8, but the order sifting then found
made genbuf_40's strategy 4.9 s against 1.3 and grid_onehot_16's fixpoint
and strategy twice as slow."""


def goal_layers(solution: Solution, j: int) -> list:
    """Recompute the iterates of goal ``j`` at the final ``Z``.

    Returns ``[(Y_1, [X_1_i]), (Y_2, [X_2_i]), ...]`` with ``Y_r`` the
    states that reach goal ``j`` within rank ``r``; the last ``Y`` is ``Z``
    (for a winning set that is a fixpoint).
    """
    if solution.layers is not None:
        return list(solution.layers[j])
    game = solution.game
    layers = []
    iters = {"Y": 0, "X": 0}
    _mu_y(game, solution.winning, game.sys_live[j], iters, layers)
    return layers


def env_vacuous(game: Game) -> bool:
    """Whether the environment assumptions cannot be met from any initial state.

    True when env init is empty, or no initial state lets the environment
    keep moving within its safety forever while meeting each of its
    liveness goals infinitely often (even with a cooperating system).  Then
    every system wins by default: the specification holds vacuously.
    """
    mgr = game.mgr
    if game.env_init == mgr.false:
        return True
    qvars = game.xp + game.yp

    def pre(t):
        return mgr.and_exists(game.env_trans, t, qvars)

    w = mgr.true
    while True:
        w_old = w
        for goal in game.env_live:
            target = goal & game.prime(w)
            y = mgr.false
            while True:
                y_new = pre(target | game.prime(y))
                if y_new == y:
                    break
                y = y_new
            w = w & y
        if w == w_old:
            break
    return (game.env_init & w) == mgr.false


def solve_gr1(spec: GR1Spec, semantics: str = "standard", backend: str = "auto",
              reordering: bool = True,
              progress: Callable[[str], None] | None = None,
              recycle: bool = True, keep_layers: bool = True) -> Solution:
    """Decide realizability of ``spec``.

    Parameters
    ----------
    spec : GR1Spec
        A validated specification.
    semantics : {"standard", "robotics"}
    backend : {"auto", "cudd", "autoref"}
    progress : callable, optional
        Called with a short message after each goal of each Z iteration.

    Returns
    -------
    Solution

    Examples
    --------
    >>> from gr1kit.formats.structuredslugs import parse_structuredslugs
    >>> spec = parse_structuredslugs("[INPUT]\\na\\n[OUTPUT]\\nb\\n[SYS_TRANS]\\nb' <-> a'\\n")
    >>> solve_gr1(spec).realizable
    True
    """
    t0 = time.perf_counter()
    game = encode_spec(spec, backend=backend, reordering=reordering)
    t1 = time.perf_counter()
    sol = solve_game(game, semantics, progress, recycle=recycle, keep_layers=keep_layers)
    sol.seconds["encode"] = t1 - t0
    return sol
