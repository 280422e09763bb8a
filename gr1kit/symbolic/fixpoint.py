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

import multiprocessing
import os
import time
from dataclasses import dataclass, field
from typing import Callable

from ..logic.spec import GR1Spec
from .backend import make_manager
from .game import Game, encode_spec

__all__ = ["Solution", "solve_gr1", "solve_game", "cpre", "goal_layers",
           "initial_ok", "env_vacuous", "SEMANTICS"]

SEMANTICS = ("standard", "robotics")
PARALLEL = ("orders", "goals")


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
        Phase -> wall seconds, disjoint: ``fixpoint`` (the rounds of
        ``Z``), ``initial`` (the initial and vacuity checks), ``gather``
        (the kept layers brought back from a partner process or a side
        store; see :func:`solve_game`).
    iterations : dict
        Fixpoint iteration counts (``Z``, ``Y``, ``X``, ``goals_reused``),
        ``processes`` (1 or 2) and, when the iterates went to a side
        store, ``offloaded`` = 1.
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
        # for the bits rho_s does not read (jcss12_4: 2 of 20 bits).  AMBA's
        # fixpoints 11-38% faster, the rest level (docs/performance.md,
        # "Issue 6, fourteenth pass").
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
               reuse: bool = True, offload: float | None = None,
               jobs: int | None = None, fork_after: float | None = None,
               race_spec: GR1Spec | None = None, parallel: str | None = None,
               rival: "_Rival | None" = None) -> Solution:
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
    jobs : int, optional
        Processes for the rounds of ``Z``: 1 or 2 (:func:`fixpoint_jobs`
        says how many, and the default).  With 2, once the solve has run
        ``fork_after`` seconds (default ``PARALLEL_FIXPOINT_SECONDS``)
        with at least two goals left in the round, a forked partner takes
        goals from the back of those left while this process takes them
        from the front; each keeps the goals it took for the rest of the
        solve, so a goal's hints stay where they were made.  In a round
        each process runs its own goals from the round's ``Z``, tightening
        its own copy after each; the next ``Z`` is the conjunction of the
        two (``proofs/gr1-fixpoint.md``, section 1 (g)).  ``Z``, the
        partner's answers and its kept layers go between the processes as
        DDDMP files, and after the layers come back one sifting puts all
        of them into one order.  A partner that fails leaves its goals to
        this process.  Changes no result (``Z`` and the layers are the
        same sets), only the counts in :attr:`Solution.iterations`.
    race_spec : GR1Spec, optional
        The specification ``game`` is ``encode_spec(race_spec)`` of (the
        caller vouches for it).  Given, two processes may race instead of
        sharing the goals (``parallel="orders"``, the default then for a
        solve that keeps its layers): once
        the solve has run ``fork_after`` seconds (or, from
        :func:`solve_gr1`, once the encoding and the solve together have
        run ``PARALLEL_FIXPOINT_SECONDS``: it starts the rival while it
        encodes and hands it over as ``rival``), a forked rival encodes
        ``race_spec`` afresh with its variables declared in reverse (so
        that encoding and sifting start from another order, which decides
        the cost of some games: docs/performance.md, "Issue 6, eleventh
        pass") and solves it in one process, while this process goes on
        alone.  The first to finish gives the result; when the rival
        wins, this process drops its iterates, takes on the rival's
        variable order and loads its ``Z`` and layers (DDDMP files).
        Either way ``Z`` and the layers are the same sets; the rival
        failing changes nothing.  ``iterations["rival_won"]`` says which
        finished first.  With ``jobs`` None, two processes on a machine
        with two CPUs or more, whether or not the layers are kept.
    parallel : {"orders", "goals"}, optional
        How two processes divide a solve: race two variable orders (needs
        ``race_spec``) or share the goals.  Default: ``orders`` when
        ``race_spec`` is given and the layers are kept (the two processes
        slow each other down, so racing pays where the order decides the
        cost, and sharing the goals would have to send the layers back),
        else ``goals`` (docs/performance.md, "Issue 6, eleventh pass").
    rival : _Rival, optional
        A rival already racing on ``race_spec`` (:func:`solve_gr1` starts
        it while it encodes the game, so that the two encodings overlap);
        this function takes it over, and stops it when it does not win.
    """
    _check_semantics(semantics)
    mgr = game.mgr
    t0 = time.perf_counter()
    z = mgr.true
    iters = {"Z": 0, "Y": 0, "X": 0, "goals_reused": 0, "processes": 1}
    n = len(game.sys_live)
    if parallel is None:
        parallel = "orders" if race_spec is not None and keep_layers else "goals"
    if parallel not in PARALLEL:
        raise ValueError(f"unknown parallel {parallel!r}; choose one of {', '.join(PARALLEL)}")
    if parallel == "orders" and race_spec is None:
        raise ValueError('parallel="orders" needs the race_spec the game was encoded from')
    racing = parallel == "orders"
    if racing:
        jobs = race_jobs(mgr, jobs)
    else:
        jobs = fixpoint_jobs(mgr, n, jobs, keep_layers)
    if fork_after is None:
        fork_after = PARALLEL_FIXPOINT_SECONDS
    partner = won = None
    if rival is not None:
        if not racing or jobs < 2:
            rival.close()
            raise ValueError("a rival needs a racing solve (parallel='orders', 2 jobs)")
        iters["processes"] = 2
        iters["rival_won"] = 0
    goals = _Goals(game, list(range(n)), iters, recycle, keep_layers, reuse, offload)
    say = progress or (lambda msg: None)

    def said(j):
        extra = (" (2 processes)" if partner is not None
                 else " (racing a second variable order)" if rival is not None else "")
        say(f"Z iteration {iters['Z']}, goal {j + 1}/{n}{extra}")

    try:
        while won is None:
            iters["Z"] += 1
            z_old = z
            if partner is not None:
                partner.start_round(z)
            k = 0
            while k < len(goals.mine):
                if (racing and jobs > 1 and rival is None
                        and time.perf_counter() - t0 >= fork_after):
                    try:
                        rival = _Rival(race_spec, semantics, keep_layers, recycle, reuse,
                                       mgr.reordering_enabled()
                                       or mgr.reordering_stopped is not None)
                    except OSError:
                        jobs = 1     # no fork: one process, as with a partner
                        continue
                    iters["processes"] = 2
                    iters["rival_won"] = 0
                if rival is not None:
                    won = rival.answer(wait=_WAIT_FOR_RIVAL)
                    if won is not None:
                        break
                if (not racing and jobs > 1 and partner is None and len(goals.mine) - k >= 2
                        and time.perf_counter() - t0 >= fork_after):
                    try:
                        partner = _Partner(goals, k, z)
                    except OSError:
                        # The fork failed (no memory, no process slot): one
                        # process.  (A daemonic process never gets here:
                        # fixpoint_jobs gives it 1.)
                        jobs = 1
                        continue
                    iters["processes"] = 2
                    z = partner.share(goals, z, said)
                    break
                j = goals.mine[k]
                z = goals.run(j, z)
                said(j)
                k += 1
            if partner is not None:
                got = partner.end_round(iters)
                if got is None:    # it failed: its goals are this process's now
                    for j in partner.goals:
                        goals.adopt(j)
                        z = goals.run(j, z)
                    partner = None
                else:
                    z = z & got
            if won is None and z == z_old:
                break
        t1 = time.perf_counter()
        kept = None
        adopting = 0.0
        if won is not None:
            # This process's iterates go first, so that taking on the
            # rival's order moves only the game's own BDDs.
            del z, z_old
            goals.keep_only([])
            z, kept, counts = rival.adopt(game)
            iters = {**counts, "processes": 2, "rival_won": 1}
            adopting = time.perf_counter() - t1
        elif rival is not None:
            rival.close()
            rival = None
        realizable = initial_ok(game, z, semantics)
        vacuous = env_vacuous(game)
        t2 = time.perf_counter()
        if keep_layers and won is None:
            by_goal = goals.layers()
            if partner is not None:
                got = partner.layers()
                if got is None:    # recomputed here at the final Z
                    for j in partner.goals:
                        goals.adopt(j)     # nothing held for j here: computed
                        goals.run(j, z)
                    by_goal = goals.layers()
                else:
                    by_goal.update(got)
                    if _GATHER == "sift" and mgr.reordering_enabled():
                        # One sifting with every layer here: this process's
                        # order suits its own goals only, and the strategy
                        # runs with reordering paused (genbuf_40: strategy
                        # 1.7 s after it, 6.1 s without; docs/performance.md,
                        # "Issue 6, ninth pass").
                        mgr.reorder()
            kept = tuple(tuple(by_goal[j]) for j in range(n))
    finally:
        if partner is not None:
            partner.close()
        if rival is not None:
            rival.close()
    # Disjoint phases (a runner may sum them): the loop, the initial
    # checks, and the layers brought back (from a partner, from the store,
    # or with Z from a rival that won) with the partner stopped.
    seconds = {"fixpoint": t1 - t0, "initial": t2 - t1 - adopting,
               "gather": time.perf_counter() - t2 + adopting}
    if goals.store is not None:
        iters["offloaded"] = 1
    return Solution(game=game, semantics=semantics, winning=z, realizable=realizable,
                    env_vacuous=vacuous, seconds=seconds, iterations=iters, layers=kept)


PARALLEL_FIXPOINT_SECONDS = 0.25
"""A solve that has run this long forks its partner (``solve_game(jobs=2)``);
shorter solves stay in one process (docs/performance.md, "Issue 6, ninth
pass")."""


RACE_ENCODING_SECONDS = 1.0
"""A realizability check of :func:`solve_gr1` (no layers kept, ``parallel``
not given) whose encoding takes this long races two variable orders;
a shorter one shares the goals between two processes (docs/performance.md,
"Issue 6, twelfth pass")."""


def fixpoint_jobs(mgr, n_goals: int, jobs: int | None = None,
                  keep_layers: bool = True) -> int:
    """Processes :func:`solve_game` uses for ``n_goals`` goals: 2 when
    ``jobs`` is at least 2, else 1.  Default (``jobs`` None): 2 on a
    machine with two CPUs or more for a solve that keeps no layers (a
    realizability check), 1 for one that keeps them (sending them back and
    sifting them into one order costs about what the second process saves:
    docs/performance.md, "Issue 6, ninth pass").  Always 1 for fewer than
    two goals, on a backend other than CUDD (answers travel as DDDMP files),
    without the ``fork`` start method, or in a daemonic process (a worker
    of a ``multiprocessing`` pool, which may not have children)."""
    if (n_goals < 2 or mgr.name != "cudd" or no_children()):
        return 1
    if jobs is None:
        jobs = 1 if keep_layers else (os.cpu_count() or 1)
    return 2 if int(jobs) >= 2 else 1


def race_jobs(mgr, jobs: int | None = None) -> int:
    """Processes a racing :func:`solve_game` (``race_spec`` given) uses: 2
    when ``jobs`` is at least 2, or by default on a machine with two CPUs
    or more; 1 on a backend other than CUDD, without the ``fork`` start
    method, or in a daemonic process."""
    if mgr.name != "cudd" or no_children():
        return 1
    if jobs is None:
        jobs = os.cpu_count() or 1
    return 2 if int(jobs) >= 2 else 1


def no_children() -> bool:
    """Whether this process may not fork workers: no ``fork`` start
    method, or a daemonic process (multiprocessing refuses it children)."""
    return ("fork" not in multiprocessing.get_all_start_methods()
            or multiprocessing.current_process().daemon)


class _Goals:
    """The goals one process computes, with what it holds for each.

    Per goal ``j``: ``z_at[j]``, the ``Z`` its last ``mu Y`` was computed
    at, and ``y_at[j]``, what it gave.  ``mu Y`` (and its iterates) is a
    function of ``Z`` alone (a hint changes only where the ``X``
    iterations start), so a goal that meets the same ``Z`` again in the
    next round gives the same again and is not recomputed.  In the last
    round every goal meets the final ``Z``.  ``held[j]``: goal ``j``'s
    iterates ``(layers, final X sets)`` from its last computation, the next
    round's hint and, at the end, its layers.
    """

    def __init__(self, game, mine, iters, recycle, keep_layers, reuse, offload):
        n = len(game.sys_live)
        self.game, self.mine, self.iters = game, mine, iters
        self.recycle, self.keep_layers, self.reuse = recycle, keep_layers, reuse
        self.offload = OFFLOAD_NODES if offload is None else offload
        self.z_at, self.y_at, self.held = [None] * n, [None] * n, [None] * n
        self.held_nodes = [0] * n   # per goal, the nodes of held[j] (while in the manager)
        self.store = None

    def run(self, j, z):
        """``z & mu Y`` of goal ``j`` at ``z``, computed or reused."""
        game, mgr = self.game, self.game.mgr
        if self.reuse and self.z_at[j] is not None and z == self.z_at[j]:
            self.iters["goals_reused"] += 1
            return z & self.y_at[j]
        if self.store is None and sum(self.held_nodes) >= self.offload:
            self.store = mgr.side_store()
            if self.store is None:      # the backend has none: do not ask again
                self.offload = float("inf")
            else:
                self.held = [_map_held(self.store.put, h) for h in self.held]
        hint = self.held[j] if self.recycle else None
        if self.store is not None:
            hint = _map_held(self.store.get, hint)
        layers = [] if (self.recycle or self.keep_layers) else None
        final_xs = [] if self.recycle else None
        self.y_at[j] = _mu_y(game, z, game.sys_live[j], self.iters, layers, hint, final_xs)
        del hint
        self.z_at[j] = z
        self.held[j] = (layers, final_xs)
        if self.store is not None:
            self.held[j] = _map_held(self.store.put, self.held[j])
        elif self.offload != float("inf"):
            self.held_nodes[j] = mgr.shared_size(_held_bdds(self.held[j]))
        return z & self.y_at[j]

    def keep_only(self, mine) -> None:
        """Become the holder of the goals ``mine`` only."""
        drop = set(self.mine) - set(mine)
        self.mine = list(mine)
        for j in drop:
            self.z_at[j] = self.y_at[j] = self.held[j] = None
            self.held_nodes[j] = 0

    def adopt(self, j) -> None:
        """Take goal ``j`` over (with nothing held for it)."""
        if j not in self.mine:
            self.mine.append(j)

    def layers(self) -> dict:
        """Goal -> its layers from its last computation, for the goals of
        this process (copied back from the side store, if any, last: with
        them alive a sifting in the initial checks cost genbuf_50 8 s)."""
        get = self.store.get if self.store is not None else (lambda u: u)
        return {j: tuple(_map_held(get, self.held[j])[0]) for j in self.mine}


class _Partner:
    """A forked process computing some goals for the rest of a solve.

    Forked at goal ``k`` of a round with ``goals.mine[k:]`` still to do:
    in that round this process takes goals from the front of those
    (:meth:`share`) and the partner from the back (starting with the last,
    its own from the start), until they meet (a shared pair of counters),
    each tightening its own ``Z``; the partner
    keeps the goals it took (:attr:`goals`), with their hints, for the
    rest of the solve.  Then each round :meth:`start_round` sends the
    round's ``Z`` and :meth:`end_round` receives the partner's own
    tightened ``Z`` (None if it failed; the caller then computes its
    goals).  :meth:`layers` fetches the goals' layers at the end.
    Messages go through a pipe, BDDs as DDDMP files in a private directory.
    """

    def __init__(self, goals, k, z):
        import tempfile
        self.k = k
        self.left = list(goals.mine[k:])
        self.goals = []
        self.mgr = goals.game.mgr
        self.tmp = tempfile.mkdtemp(prefix="gr1kit-fixpoint-")
        self.alive = True
        self._rounds = 0
        ctx = multiprocessing.get_context("fork")
        # ends[0]: the next index this process takes; ends[1]: the next the
        # partner takes (counting down).  Done when they cross.  The last
        # goal is the partner's from the start, so that it has one even if
        # this process would be quicker to take them all.
        self.ends = ctx.Array("i", [0, len(self.left) - 2])
        self.conn, self.proc = _fork(_partner_main, (goals, self.left, self.ends, z),
                                     self.tmp)

    def share(self, goals, z, said):
        """This process's side of the round the partner was forked in."""
        taken = []
        while True:
            i = _take(self.ends, 0)
            if i is None:
                break
            j = self.left[i]
            z = goals.run(j, z)
            taken.append(j)
            said(j)
        mine = set(taken)
        self.goals = [j for j in self.left if j not in mine]
        goals.keep_only(goals.mine[:self.k] + taken)
        return z

    def _send(self, msg) -> None:
        try:
            self.conn.send(msg)
        except (OSError, EOFError, ValueError):
            self.close()

    def _receive(self):
        """The next reply, or None when the process failed or died."""
        if self.alive:
            try:
                got = self.conn.recv()
                if got[0] != "error":
                    return got
            except (OSError, EOFError):
                pass
            self.close()
        return None

    def start_round(self, z) -> None:
        if self.alive:
            self._rounds += 1
            path = os.path.join(self.tmp, f"z{self._rounds}.dddmp")
            self._send(("round", _put(self.mgr.bdd, z, path)))

    def end_round(self, iters):
        """The partner's ``Z`` at the end of the round; its iteration counts
        are added to ``iters``."""
        got = self._receive()
        if got is None:
            return None
        _, ref, counts = got
        for key, value in counts.items():
            iters[key] += value
        return _get(self.mgr.bdd, ref)

    def layers(self):
        """Goal -> layers, loaded here; None if the partner failed."""
        if self.alive:
            self._send(("layers",))
        got = self._receive()
        if got is None:
            return None
        get = _loader(self.mgr.bdd)
        with self.mgr.reordering_paused():
            # The shape of _Goals.layers: a tuple of (Y, [X ...]).
            return {j: tuple((get(y), [get(x) for x in xs]) for y, xs in ls)
                    for j, ls in got[1].items()}

    def close(self) -> None:
        """Stop the process (asked first, if still answering) and remove its
        directory."""
        proc, self.proc = self.proc, None
        _stop(proc, self.conn, self.tmp, ask=self.alive)
        self.alive = False


class _Rival:
    """A forked process solving the same specification from another
    variable order: it encodes the specification in a manager of its own
    with the variables declared in reverse (each bit still next to its
    primed copy), runs the fixpoint in one process and, when done, sends
    ``Z``, the layers (if kept), its variable order and its iteration
    counts back, BDDs as DDDMP files in a private directory.  The parent
    asks for the answer between goals (:meth:`answer`) and, when there is
    one, takes it with :meth:`adopt`.
    """

    def __init__(self, spec, semantics, keep_layers, recycle, reuse, reordering):
        import tempfile
        self.tmp = tempfile.mkdtemp(prefix="gr1kit-rival-")
        self.alive = True
        self.got = None
        self.conn, self.proc = _fork(
            _rival_main, (spec, semantics, keep_layers, recycle, reuse, reordering),
            self.tmp, duplex=False)

    def answer(self, wait: bool = False):
        """The rival's answer if it has finished (None while it runs, and
        for good once it failed).  With ``wait``, block until it has one
        (tests use it to make the rival win)."""
        if self.got is None and self.alive:
            try:
                if wait or self.conn.poll():
                    got = self.conn.recv()
                    if got[0] == "done":
                        self.got = got
                    else:
                        self.close()
            except (OSError, EOFError):
                self.close()
        return self.got

    def adopt(self, game):
        """``(Z, layers or None, iteration counts)`` of the answer, loaded
        into ``game``'s manager after it takes on the rival's order."""
        _, z_ref, layer_refs, order, counts = self.got
        mgr = game.mgr
        bdd = mgr.bdd
        if sorted(order) == sorted(bdd.vars):
            mgr._mod.reorder(bdd, {v: k for k, v in enumerate(order)})
        get = _loader(bdd)
        with mgr.reordering_paused():
            z = get(z_ref)
            layers = None
            if layer_refs is not None:
                layers = tuple(tuple((get(y), [get(x) for x in xs]) for y, xs in ls)
                               for ls in layer_refs)
        return z, layers, counts

    def close(self) -> None:
        """Stop the process (if still running) and remove its directory."""
        proc, self.proc = self.proc, None
        _stop(proc, self.conn, self.tmp, ask=False)
        self.alive = False


def _rival_main(conn, parent_end, spec, semantics, keep_layers, recycle, reuse,
                reordering, tmp):
    """The forked side of :class:`_Rival`."""
    parent_end.close()
    code = 0
    try:
        from .backend import Manager
        mgr = Manager("cudd", reordering)
        declare_in_order(mgr, spec, reversed(spec.variables))
        game = encode_spec(spec, mgr=mgr)
        sol = solve_game(game, semantics, recycle=recycle, keep_layers=keep_layers,
                         reuse=reuse, jobs=1)
        bdd = mgr.bdd
        ref = _writer(bdd, tmp, "r")
        layers = None
        if sol.layers is not None:
            layers = [[(ref(y), [ref(x) for x in xs]) for y, xs in ls] for ls in sol.layers]
        order = sorted(bdd.vars, key=bdd.level_of_var)
        counts = {k: v for k, v in sol.iterations.items() if k != "processes"}
        conn.send(("done", ref(sol.winning), layers, order, counts))
    except BaseException as e:  # noqa: BLE001 - reported; the parent goes on alone
        code = 1
        _send_error(conn, e)
    finally:
        os._exit(code)


def declare_in_order(mgr, spec, variables) -> None:
    """Declare the bits of ``spec``'s ``variables`` in ``mgr`` in that order
    (a variable's bits, each followed by its primed copy, in their own
    order), before :func:`encode_spec` declares them again (a no-op) and
    groups each bit with its primed copy.  The rival declares them in
    reverse; ``benchmarks/order_probe.py`` tries other orders."""
    from ..logic.bitblast import IntLayout
    layout = IntLayout(spec.variables)
    for v in variables:
        for b in ([v.name] if v.is_bool else layout.bits(v.name)):
            mgr.bdd.declare(b, b + "'")


def _fork(target, args, tmp, duplex=True):
    """Start a forked daemon process running ``target(its end, this end,
    *args, tmp)`` (it closes this end; a one-way pipe towards this process
    unless ``duplex``), and return ``(this end, process)``.  If it cannot
    start, the pipe is closed, the directory ``tmp`` removed and the error
    raised."""
    ctx = multiprocessing.get_context("fork")
    conn, child = ctx.Pipe(duplex)
    proc = ctx.Process(target=_expendable_main, args=(target, child, conn, *args, tmp),
                       daemon=True)
    try:
        proc.start()
    except BaseException:
        import shutil
        child.close()
        conn.close()
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    child.close()
    return conn, proc


def _expendable_main(target, *args):
    expendable()
    target(*args)


def expendable() -> None:
    """Ask the kernel to pick this process first when the machine runs out
    of memory (Linux's ``oom_score_adj``; elsewhere nothing).  For forked
    helpers whose loss the parent survives (a partner, a rival, a strategy
    worker): racing holds two copies of a game, and the parent should not
    be the one lost."""
    try:
        with open("/proc/self/oom_score_adj", "w") as f:
            f.write("1000")
    except OSError:
        pass


def _stop(proc, conn, tmp, ask) -> None:
    """Stop forked process ``proc`` (None: already stopped) and close this
    end of its pipe: with ``ask``, send it ``("stop",)`` and give it a
    second to exit; then terminate it.  Remove its directory ``tmp``."""
    import shutil
    if proc is not None:
        if ask:
            try:
                conn.send(("stop",))
            except (OSError, EOFError, ValueError):
                pass
            proc.join(timeout=1.0)
        if proc.is_alive():
            proc.terminate()
        proc.join()
        conn.close()
    shutil.rmtree(tmp, ignore_errors=True)


def _writer(bdd, tmp, prefix):
    """A function writing a BDD of ``bdd`` as a message (:func:`_put`) into
    ``tmp`` (files ``prefix0.dddmp``, ...), once however often it is sent."""
    names = {}

    def ref(u):
        if u not in names:
            names[u] = _put(bdd, u, os.path.join(tmp, f"{prefix}{len(names)}.dddmp"))
        return names[u]
    return ref


def _loader(bdd):
    """A function loading a message's BDD (:func:`_put`) into ``bdd``, once
    per file however often it is named."""
    loaded = {}

    def get(ref):
        if ref not in loaded:
            loaded[ref] = _get(bdd, ref)
        return loaded[ref]
    return get


def _take(ends, side):
    """The next index for ``side`` (0 front, 1 back) of the shared
    ``ends``, or None once the two have met."""
    with ends.get_lock():
        lo, hi = ends[0], ends[1]
        if lo > hi:
            return None
        if side == 0:
            ends[0] = lo + 1
            return lo
        ends[1] = hi - 1
        return hi


def _put(bdd, u, path):
    """``u`` as a message: a constant as a bool, else the DDDMP file ``path``."""
    if u == bdd.true or u == bdd.false:
        return u == bdd.true
    bdd.dump(path, [u], filetype="dddmp")
    return path


def _get(bdd, ref):
    if isinstance(ref, bool):
        return bdd.true if ref else bdd.false
    u = bdd.load(ref)[0]
    os.unlink(ref)
    return u


def _partner_main(conn, parent_end, goals, left, ends, z, tmp):
    """The forked side of :class:`_Partner`."""
    parent_end.close()
    code = 0
    try:
        bdd = goals.game.mgr.bdd
        goals.iters = {"Y": 0, "X": 0, "goals_reused": 0}
        mine = [left[-1]]
        z = goals.run(left[-1], z)
        while True:
            i = _take(ends, 1)
            if i is None:
                break
            z = goals.run(left[i], z)
            mine.append(left[i])
        mine.reverse()
        goals.keep_only(mine)
        rounds = 0
        while True:
            rounds += 1
            counts, goals.iters = goals.iters, {"Y": 0, "X": 0, "goals_reused": 0}
            conn.send(("z", _put(bdd, z, os.path.join(tmp, f"c{rounds}.dddmp")), counts))
            msg = conn.recv()
            if msg[0] != "round":
                break
            z = _get(bdd, msg[1])
            for j in mine:
                z = goals.run(j, z)
        if msg[0] == "layers":
            refs, ref = {}, _writer(bdd, tmp, "l")

            for j, ls in goals.layers().items():
                refs[j] = [(ref(y), [ref(x) for x in xs]) for y, xs in ls]
            conn.send(("layers", refs))
            conn.recv()   # "stop"
    except (EOFError, KeyboardInterrupt):
        code = 1
    except BaseException as e:  # noqa: BLE001 - reported; the parent takes the goals over
        code = 1
        _send_error(conn, e)
    finally:
        os._exit(code)


def _send_error(conn, e) -> None:
    """A forked process's last message: its error, if the pipe still takes it."""
    try:
        conn.send(("error", f"{type(e).__name__}: {e}"))
    except BaseException:  # noqa: BLE001 - exiting anyway
        pass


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
_PREQUANTIFY = True  # variant ``no_prequantify`` clears it
_REUSE_PRIMES = True  # variant ``rename_primes`` clears it
_GATHER = "sift"  # variant ``gather_none``: "none"
_WAIT_FOR_RIVAL = False  # tests set it: the parent waits for a racing rival's answer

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
              recycle: bool = True, keep_layers: bool = True,
              jobs: int | None = None, parallel: str | None = None,
              encoded: Callable[[], None] | None = None) -> Solution:
    """Decide realizability of ``spec``.

    Parameters
    ----------
    spec : GR1Spec
        A validated specification.
    semantics : {"standard", "robotics"}
    backend : {"auto", "cudd", "autoref"}
    progress : callable, optional
        Called with a short message after each goal of each Z iteration.
    jobs : int, optional
        Processes for the fixpoint (:func:`solve_game`).
    parallel : {"orders", "goals"}, optional
        How two processes divide the fixpoint: race a second variable
        order or share the goals.  Default: ``orders`` when the layers
        are kept; for a realizability check (``keep_layers=False``)
        ``orders`` if the encoding takes ``RACE_ENCODING_SECONDS`` or
        more, else ``goals``.
    encoded : callable, optional
        Called once the game is encoded, before the fixpoint (the
        benchmark driver marks its phases with it).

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
    mgr = make_manager(backend, reordering)
    # None: a realizability check (no layers kept) that races only if the
    # encoding takes RACE_ENCODING_SECONDS or more, else shares the goals.
    mode = parallel or ("orders" if keep_layers else None)
    rival = None
    forked = False     # tried once; a failed fork leaves rival None for solve_game to retry
    if mode in ("orders", None) and race_jobs(mgr, jobs) > 1:
        # Race from the start of the encoding, which sifting dominates on
        # the larger games (genbuf_40: 1.4 s, the rival's as long), once
        # it has run as long as a solve runs before it forks.
        def tick():
            nonlocal rival, forked
            if not forked and time.perf_counter() - t0 >= PARALLEL_FIXPOINT_SECONDS:
                forked = True
                try:
                    rival = _Rival(spec, semantics, keep_layers, recycle, True, reordering)
                except OSError:
                    pass
    else:
        tick = None
    try:
        game = encode_spec(spec, mgr=mgr, tick=tick)
        t1 = time.perf_counter()
        if encoded is not None:
            encoded()
        if mode is None:
            mode = "orders" if t1 - t0 >= RACE_ENCODING_SECONDS else "goals"
            if mode == "goals" and rival is not None:
                rival.close()
                rival = None
        # The race's clock started with the encoding.
        sol = solve_game(game, semantics, progress, recycle=recycle, keep_layers=keep_layers,
                         jobs=jobs, race_spec=spec, parallel=mode, rival=rival,
                         fork_after=None if tick is None or mode == "goals"
                         else max(0.0, PARALLEL_FIXPOINT_SECONDS - (t1 - t0)))
    except BaseException:
        if rival is not None:
            rival.close()     # a no-op once solve_game has stopped it
        raise
    sol.seconds["encode"] = t1 - t0
    return sol
