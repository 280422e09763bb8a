"""The GR(1) fixpoints on BDDs: ``Cpre``, ``Z``, ``Y[j][r]`` and ``X[j][r][i]``.

Implements the three nested fixpoints of Piterman, Pnueli and Sa'ar (VMCAI
2006) and Bloem et al. (JCSS 2012), in slugs' transition-based form so that
liveness formulas may use primes (transition goals)::

    Z = nu Z. /\\_j mu Y. \\/_i nu X. Z & Cpre( (J_j & Z') | Y' | (!J^e_i & X') )

with the controllable predecessor (the system moves after seeing the
environment's next input, slugs' default)::

    Cpre(T) = forall x'. ( rho_e -> exists y'. (rho_s & T) )

``Z`` is the winning set.  For goal ``j`` the iterates are
``Y[j][r]`` (the states that reach goal ``j`` within rank ``r``) and
``X[j][r][i]`` (the ``nu X`` of env liveness ``i`` in step ``r``);
:func:`mu_y` computes one goal's ``mu Y`` with them, :func:`goal_layers`
gives them at the final ``Z`` for strategies and certificates.
``proofs/gr1-fixpoint.md`` argues why the early stops and warm starts of
:func:`mu_y` change no result and why the certificate built from the
iterates proves the strategy.

Initial conditions (``semantics``, :mod:`gr1kit.logic.semantics`):

``standard``
    ``forall x. (exists y. env_init) -> exists y. (env_init & sys_init & Z)``
    (slugs' default when env init speaks of inputs only).
``robotics``
    ``forall x, y. (env_init & sys_init) -> Z`` (slugs'
    ``--sysInitRoboticsSemantics``).

This module is the mathematics alone; :mod:`gr1kit.symbolic.solver` runs
the rounds of ``Z`` (keeping hints, reusing goals, sharing the work with a
second process) and returns a :class:`~gr1kit.symbolic.solver.Solution`.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from ..logic.semantics import check_semantics
from .game import Game

if TYPE_CHECKING:
    from .solver import Solution

__all__ = ["cpre", "mu_y", "winning_set", "initial_ok", "env_vacuous", "goal_layers"]


def cpre(game: Game, target):
    """States from which the system can force the next transition into ``target``.

    ``target`` is over ``x, y, x', y'``; the result over ``x, y``.
    """
    mgr = game.mgr
    free, bound, not_env, xp = game.cpre_parts
    if free:
        # exists y'. rho_s & T = exists y'_bound. rho_s & (exists y'_free. T):
        # the bits rho_s does not read leave T before the relational product,
        # which then meets a smaller BDD.
        target = mgr.exist(free, target)
    moves = mgr.and_exists(game.sys_trans, target, bound)
    return mgr.or_forall(not_env, moves, xp)


def mu_y(game: Game, z, goal, iters: dict | None = None, layers: list | None = None,
         hint: tuple | None = None, final_xs: list | None = None, progress=None):
    """Compute ``mu Y. \\/_i nu X. Z & Cpre((J & Z') | Y' | (!J^e_i & X'))`` for goal ``J``.

    Parameters
    ----------
    game : Game
    z : BDD
        The current ``Z``; any superset of the winning set.
    goal : BDD
        The system liveness goal ``J`` (may use primes).
    iters : dict, optional
        Its ``"Y"`` and ``"X"`` counts are increased by the iterations run.
    layers : list, optional
        Receives ``(Y_r, [X_r_i ...])`` for r = 1, 2, ...
    hint : tuple, optional
        ``(layers, final_xs)`` of the same goal at a previous, larger ``Z``:
        the ``X`` iteration of step ``r`` starts from ``Z & X_i`` of that
        computation's step ``r`` (or, beyond its length, of its last step,
        computed with its final ``Y``): an upper bound of the greatest
        fixpoint, so the result is the same (``proofs/gr1-fixpoint.md``,
        section 1 (c)).
    final_xs : list, optional
        Receives the ``X`` sets of the last (unchanging) step, None for each
        when ``Y`` reached ``Z`` and that step was not run.
    progress : callable, optional
        Called with the number of ``Y`` steps done after each step that
        grew ``Y`` (a goal far away takes one step per move towards it).

    Returns
    -------
    BDD
        The least fixpoint ``Y``, inside ``z``.
    """
    mgr = game.mgr
    if iters is None:
        iters = {"Y": 0, "X": 0}
    # Renaming to primed bits is a homomorphism, so primes already known are
    # reused instead of renaming again: ``Z'`` for an X iteration that
    # starts at ``Z``, the prime an iteration computed for its last iterate,
    # and ``Y_(r+1)' = Y_r' | X_r_1' | ...``.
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
                x_p = z_p if x is z else game.prime(x)
                while True:
                    iters["X"] += 1
                    # Intersected with Z so that the iteration decreases from
                    # its start (proofs/gr1-fixpoint.md, section 1).
                    x_new = z & cpre(game, start | (not_env & x_p))
                    mgr.check_reordering_budget()
                    if x_new == x:
                        break
                    x = x_new
                    if x == y:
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
        if y_new == z:
            # Y cannot grow past Z (every X is inside it), so Y = Z is the
            # fixpoint: no step to see it (proofs/gr1-fixpoint.md, section
            # 1 (e)).  That step's X sets are not computed, so the next
            # round, if any, starts those from Z.
            if final_xs is not None:
                final_xs.extend([None] * len(xs))
            return y_new
        if all(p is not None for p in xs_p):
            for x_p in xs_p:
                y_p = y_p | x_p
        else:
            y_p = game.prime(y_new)
        y = y_new
        step += 1
        if progress is not None:
            progress(step)


def winning_set(game: Game, start=None, iters: dict | None = None):
    """Compute the system's winning set ``Z`` of ``game``, iterated down from ``start``.

    Each round runs :func:`mu_y` for every goal in order, each at the ``Z``
    the previous goal tightened, until a round changes nothing.

    Parameters
    ----------
    start : BDD, optional
        Any superset of the greatest fixpoint (default ``true``); the result
        is the same, reached in fewer iterations when ``start`` is close
        (``proofs/gr1-fixpoint.md``, section 1 (g): every ``Z`` computed
        from a superset of the winning set contains it).
    iters : dict, optional
        Its ``"Y"`` and ``"X"`` counts are increased by the iterations run.
    """
    mgr = game.mgr
    z = mgr.true if start is None else start
    if iters is None:
        iters = {"Y": 0, "X": 0}
    while True:
        z_old = z
        for goal in game.sys_live:
            z = z & mu_y(game, z, goal, iters)
        if z == z_old:
            return z


def initial_ok(game: Game, winning, semantics: str) -> bool:
    """Whether the initial condition holds for winning set ``winning``."""
    check_semantics(semantics)
    mgr = game.mgr
    if semantics == "robotics":
        bad = game.env_init & game.sys_init & ~winning
        return bad == mgr.false
    some_env = mgr.exist(game.y, game.env_init)
    good = mgr.exist(game.y, game.env_init & game.sys_init & winning)
    return (some_env & ~good) == mgr.false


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


def goal_layers(solution: Solution, j: int) -> list:
    """Return the iterates of goal ``j`` at the final ``Z``.

    Returns ``[(Y_1, [X_1_i]), (Y_2, [X_2_i]), ...]`` with ``Y_r`` the
    states that reach goal ``j`` within rank ``r``; the last ``Y`` is ``Z``
    (for a winning set that is a fixpoint).  Taken from
    ``solution.layers`` when the solve kept them, else recomputed.
    """
    if solution.layers is not None:
        return list(solution.layers[j])
    game = solution.game
    layers = []
    mu_y(game, solution.winning, game.sys_live[j], None, layers)
    return layers
