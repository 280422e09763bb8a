"""Solving a GR(1) game: the options, the rounds of ``Z``, the result.

:func:`solve_gr1` encodes a specification and solves it; :func:`solve_game`
solves an encoded game.  The mathematics is :mod:`gr1kit.symbolic.fixpoint`;
this module runs its rounds with the techniques that change no result
(``proofs/gr1-fixpoint.md``, section 1): each goal's ``X`` iterations start
from its iterates of the previous round (recycling), a goal that meets the
same ``Z`` again is not recomputed (reuse), and the last round's iterates
are kept for the strategy.  On two CPUs a second process takes part
(:mod:`gr1kit.symbolic.processes`): it shares the goals, or races the solve
from another variable order.  :class:`SolveOptions` chooses; no option
changes ``Z``, the verdict or the layers.
"""
from __future__ import annotations

import dataclasses
import numbers
import os
import time
from dataclasses import dataclass, field
from typing import Callable

from ..logic.spec import GR1Spec
from .backend import BACKENDS, Manager, make_manager
from ..logic.semantics import check_semantics
from .fixpoint import env_vacuous, initial_ok, mu_y
from .game import Game, declare_in_order, encode_spec
from .processes import GoalSharer, OrderRace, no_children

__all__ = ["SolveOptions", "Solution", "solve_gr1", "solve_game", "fixpoint_jobs",
           "race_jobs", "PARALLEL", "PARALLEL_FIXPOINT_SECONDS", "RACE_ENCODING_SECONDS"]

PARALLEL = ("orders", "goals")

PARALLEL_FIXPOINT_SECONDS = 0.25
"""A solve that has run this long forks its second process (default of
:attr:`SolveOptions.fork_after`); shorter solves stay in one process, where
a fork and the transfers back would cost more than they save."""

RACE_ENCODING_SECONDS = 1.0
"""A realizability check of :func:`solve_gr1` (no layers kept, ``parallel``
not given) whose encoding takes this long races two variable orders; a
shorter one shares the goals between two processes: a long encoding is
where the order sifting finds decides the cost."""


@dataclass(frozen=True)
class SolveOptions:
    """How :func:`solve_gr1` and :func:`solve_game` work; none changes the result.

    ``Z``, the verdict and the layers are the same whatever the options;
    they change the time taken, the memory held and the counts in
    :attr:`Solution.iterations`.

    Attributes
    ----------
    backend : {"auto", "cudd", "autoref"}
        The BDD package of the manager :func:`solve_gr1` makes (``auto``:
        ``dd.cudd`` when it imports, else ``dd.autoref``).
    reordering : bool
        CUDD's dynamic reordering (sifting) in that manager.
    jobs : int, optional
        Processes for the rounds of ``Z``: 1, or 2 for any ``jobs`` of 2 or
        more.  Default: 2 on a machine with two CPUs or more when racing
        (:func:`race_jobs`), and when sharing the goals for a solve that
        keeps no layers (:func:`fixpoint_jobs`).  Always 1 on a backend
        other than CUDD (BDDs travel as DDDMP files), without the ``fork``
        start method, in a daemonic process, or for fewer than two goals
        when sharing them.
    parallel : {None, "orders", "goals"}
        How two processes divide a solve.  ``"orders"``: once the solve has
        run ``fork_after`` seconds, a forked rival encodes the specification
        afresh with its variables declared in reverse (so that encoding and
        sifting start from another order, which decides the cost of some
        games) and solves it alone while this process goes on; the first to
        finish gives the result, and when the rival wins this process takes
        on its variable order and loads its ``Z`` and layers
        (``iterations["rival_won"]``; ``proofs/gr1-fixpoint.md`` 1 (h)).
        ``"goals"``: once the solve has run ``fork_after`` seconds with at
        least two goals left in the round, a forked partner takes goals from
        the back of those left while this process takes them from the
        front; each keeps its goals, and their hints, for the rest of the
        solve, and the next ``Z`` is the conjunction of the two processes'
        (1 (g)); after the layers come back, one sifting puts them in one
        order.  A helper that fails leaves its work to this process.
        Default (None): ``"orders"`` where the specification is at hand
        (:func:`solve_gr1`, or ``race_spec`` given) and the layers are kept
        (the two processes slow each other down, so racing pays where the
        order decides the cost, and sharing would send the layers back);
        for a realizability check of :func:`solve_gr1` ``"orders"`` when the
        encoding took ``RACE_ENCODING_SECONDS``, else ``"goals"``.
    keep_layers : bool
        Keep the iterates of the last round (computed at the final ``Z``) in
        :attr:`Solution.layers`, so that a strategy need not recompute them.
    recycle : bool
        Start each ``X`` iteration from the goal's iterate of the previous
        round (1 (c)); off, every ``X`` iteration starts from ``Z``.
    reuse : bool
        Do not recompute a goal's ``mu Y`` in a round where it meets the
        same ``Z`` as in its last computation (1 (d));
        ``iterations["goals_reused"]`` counts them.
    fork_after : float, optional
        Seconds into the solve (for :func:`solve_gr1`, counted from the start
        of the encoding when racing) before the second process is forked;
        default ``PARALLEL_FIXPOINT_SECONDS``.
    wait_for_rival : bool
        Block for a racing rival's answer at the first goal instead of
        polling for it, so that the rival wins (for tests).

    Raises
    ------
    ValueError
        An option out of its range; the message lists the valid choices.

    Examples
    --------
    >>> SolveOptions(parallel="goals", jobs=2).keep_layers
    True
    >>> SolveOptions(parallel="both")
    Traceback (most recent call last):
        ...
    ValueError: unknown parallel 'both'; choose one of None, 'orders', 'goals'
    """

    backend: str = "auto"
    reordering: bool = True
    jobs: int | None = None
    parallel: str | None = None
    keep_layers: bool = True
    recycle: bool = True
    reuse: bool = True
    fork_after: float | None = None
    wait_for_rival: bool = False

    def __post_init__(self):
        if self.backend not in BACKENDS:
            raise ValueError(f"unknown backend {self.backend!r}; choose one of"
                             f" {', '.join(BACKENDS)}")
        if self.parallel is not None and self.parallel not in PARALLEL:
            raise ValueError(f"unknown parallel {self.parallel!r}; choose one of None, "
                             + ", ".join(repr(p) for p in PARALLEL))
        if self.jobs is not None and (isinstance(self.jobs, bool)
                                      or not isinstance(self.jobs, numbers.Integral)
                                      or self.jobs < 1):
            raise ValueError(f"jobs must be None or a positive integer, not {self.jobs!r}")
        if self.fork_after is not None and (isinstance(self.fork_after, bool)
                                            or not isinstance(self.fork_after, numbers.Real)
                                            or not self.fork_after >= 0):
            raise ValueError("fork_after must be None or a number of seconds >= 0,"
                             f" not {self.fork_after!r}")
        for name in ("reordering", "keep_layers", "recycle", "reuse", "wait_for_rival"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, not {getattr(self, name)!r}")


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
        ``Z`` (see :func:`~gr1kit.symbolic.fixpoint.goal_layers`), when the
        solve kept them.
    env_vacuous : bool
        No initial state satisfies env init, or the environment has no
        infinite admissible play from any initial state: the specification
        is realizable only vacuously (a warning, not an error).
    seconds : dict
        Phase -> wall seconds, disjoint: ``encode`` (from
        :func:`solve_gr1`), ``fixpoint`` (the rounds of ``Z``), ``initial``
        (the initial and vacuity checks), ``gather`` (the kept layers
        brought back from a second process).
    iterations : dict
        Fixpoint iteration counts (``Z``, ``Y``, ``X``, ``goals_reused``),
        ``processes`` (1 or 2) and, after a race, ``rival_won`` (0 or 1).
    """

    game: Game
    semantics: str
    winning: object
    realizable: bool
    env_vacuous: bool
    seconds: dict = field(default_factory=dict)
    iterations: dict = field(default_factory=dict)
    layers: tuple | None = None


def solve_game(game: Game, semantics: str = "standard", options: SolveOptions = SolveOptions(),
               *, progress: Callable[[str], None] | None = None,
               race_spec: GR1Spec | None = None,
               rival: OrderRace | None = None) -> Solution:
    """Compute the winning set ``Z`` of ``game`` and decide realizability.

    Parameters
    ----------
    game : Game
    semantics : {"standard", "robotics"}
    options : SolveOptions
        ``backend`` and ``reordering`` are the game's manager's already and
        are not read here.
    progress : callable, optional
        Called with a short message after each goal of each round.
    race_spec : GR1Spec, optional
        The specification ``game`` is ``encode_spec(race_spec)`` of (the
        caller vouches for it; a game changed after encoding, like a core's
        sub-game, must not race).  Needed for ``parallel="orders"``, the
        default with it when the layers are kept.
    rival : OrderRace, optional
        A rival already racing on ``race_spec`` (:func:`solve_gr1` starts it
        while it encodes the game, so that the two encodings overlap); this
        function takes it over, and stops it when it does not win.

    Raises
    ------
    ValueError
        An unknown ``semantics``; ``parallel="orders"`` without
        ``race_spec``; a ``rival`` for a solve that does not race.
    """
    check_semantics(semantics)
    mgr = game.mgr
    t0 = time.perf_counter()
    z = mgr.true
    iters = {"Z": 0, "Y": 0, "X": 0, "goals_reused": 0, "processes": 1}
    n = len(game.sys_live)
    parallel = options.parallel
    if parallel is None:
        parallel = "orders" if race_spec is not None and options.keep_layers else "goals"
    if parallel == "orders" and race_spec is None:
        if rival is not None:
            rival.close()
        raise ValueError('parallel="orders" needs the race_spec the game was encoded from')
    racing = parallel == "orders"
    if racing:
        jobs = race_jobs(mgr, options.jobs)
    else:
        jobs = fixpoint_jobs(mgr, n, options.jobs, options.keep_layers)
    fork_after = PARALLEL_FIXPOINT_SECONDS if options.fork_after is None else options.fork_after
    partner = won = None
    if rival is not None:
        if not racing or jobs < 2:
            rival.close()
            raise ValueError("a rival needs a racing solve (parallel='orders', 2 jobs)")
        iters["processes"] = 2
        iters["rival_won"] = 0
    goals = _Goals(game, list(range(n)), iters, options)
    say = progress or (lambda msg: None)

    def said(j, steps=None):
        extra = (" (2 processes)" if partner is not None
                 else " (racing a second variable order)" if rival is not None else "")
        inside = "" if steps is None else f", Y iteration {steps}"
        say(f"Z iteration {iters['Z']}, goal {j + 1}/{n}{inside}{extra}")

    if progress is not None:
        goals.on_step = said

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
                        rival = _start_rival(race_spec, semantics, options,
                                             mgr.reordering_enabled()
                                             or mgr.reordering_stopped is not None)
                    except OSError:
                        jobs = 1     # no fork: one process, as with a partner
                        continue
                    iters["processes"] = 2
                    iters["rival_won"] = 0
                if rival is not None:
                    won = rival.answer(wait=options.wait_for_rival)
                    if won is not None:
                        break
                if (not racing and jobs > 1 and partner is None and len(goals.mine) - k >= 2
                        and time.perf_counter() - t0 >= fork_after):
                    try:
                        partner = GoalSharer(goals, k, z)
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
        if options.keep_layers and won is None:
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
                    if mgr.reordering_enabled():
                        # One sifting with every layer here: this process's
                        # order suits its own goals only, and the strategy
                        # is built with reordering paused.
                        mgr.reorder()
            kept = tuple(tuple(by_goal[j]) for j in range(n))
    finally:
        if partner is not None:
            partner.close()
        if rival is not None:
            rival.close()
    # Disjoint phases (a runner may sum them): the loop, the initial
    # checks, and the layers brought back (from a partner, or with Z from
    # a rival that won) with the partner stopped.
    seconds = {"fixpoint": t1 - t0, "initial": t2 - t1 - adopting,
               "gather": time.perf_counter() - t2 + adopting}
    return Solution(game=game, semantics=semantics, winning=z, realizable=realizable,
                    env_vacuous=vacuous, seconds=seconds, iterations=iters, layers=kept)


def solve_gr1(spec: GR1Spec, semantics: str = "standard", options: SolveOptions = SolveOptions(),
              *, progress: Callable[[str], None] | None = None,
              encoded: Callable[[], None] | None = None,
              mgr: Manager | None = None) -> Solution:
    """Decide realizability of ``spec``: encode it and :func:`solve_game` it.

    Parameters
    ----------
    spec : GR1Spec
        A validated specification.
    semantics : {"standard", "robotics"}
    options : SolveOptions
        With ``parallel`` None: race a second variable order when the layers
        are kept; for a realizability check (``keep_layers=False``) race if
        the encoding takes ``RACE_ENCODING_SECONDS`` or more, else share the
        goals.  A rival is forked while the game is encoded, once
        ``fork_after`` seconds have passed, so that the two encodings overlap.
    progress : callable, optional
        Called with a short message after each goal of each round.
    encoded : callable, optional
        Called once the game is encoded, before the fixpoint (the benchmark
        driver marks its phases with it).
    mgr : Manager, optional
        A manager of :func:`~gr1kit.symbolic.backend.make_manager` to encode
        the game in (a caller solving many specifications keeps one), in
        place of a new one of ``options.backend`` and ``options.reordering``.
        No rival race is started then, since a rival re-encodes the
        specification in a fresh manager: ``parallel`` None means
        ``"goals"``.

    Returns
    -------
    Solution

    Raises
    ------
    ValueError
        An unknown ``semantics``; with ``mgr``, ``parallel="orders"`` or an
        ``options.backend`` other than ``"auto"`` and the manager's.

    Examples
    --------
    >>> from gr1kit.formats.structuredslugs import parse_structuredslugs
    >>> spec = parse_structuredslugs("[INPUT]\\na\\n[OUTPUT]\\nb\\n[SYS_TRANS]\\nb' <-> a'\\n")
    >>> solve_gr1(spec).realizable
    True
    >>> solve_gr1(spec, options=SolveOptions(jobs=1, keep_layers=False)).layers is None
    True
    """
    check_semantics(semantics)
    t0 = time.perf_counter()
    remember = mgr is not None   # a manager of the caller's, kept for later games
    if mgr is None:
        mgr = make_manager(options.backend, options.reordering)
        mode = options.parallel or ("orders" if options.keep_layers else None)
        race_spec = spec
    else:
        if options.parallel == "orders":
            raise ValueError("parallel='orders' races a fresh encoding in a manager of its"
                             " own; with a given manager choose one of None, 'goals'")
        if options.backend not in ("auto", mgr.name):
            raise ValueError(f"options.backend is {options.backend!r} but the given manager"
                             f" is {mgr.name!r}; choose one of 'auto', {mgr.name!r}")
        mode, race_spec = "goals", None
    fork_after = PARALLEL_FIXPOINT_SECONDS if options.fork_after is None else options.fork_after
    # mode None: a realizability check that races only if the encoding
    # takes RACE_ENCODING_SECONDS or more, else shares the goals.
    rival = None
    forked = False     # tried once; a failed fork leaves rival None for solve_game to retry
    if mode in ("orders", None) and race_jobs(mgr, options.jobs) > 1:
        # Race from the start of the encoding, which sifting dominates on
        # the larger games, once it has run as long as a solve runs
        # before it forks.
        def tick():
            nonlocal rival, forked
            if not forked and time.perf_counter() - t0 >= fork_after:
                forked = True
                try:
                    rival = _start_rival(spec, semantics, options, options.reordering)
                except OSError:
                    pass
    else:
        tick = None
    try:
        game = encode_spec(spec, mgr=mgr, tick=tick, remember=remember)
        t1 = time.perf_counter()
        if encoded is not None:
            encoded()
        if mode is None:
            mode = "orders" if t1 - t0 >= RACE_ENCODING_SECONDS else "goals"
            if mode == "goals" and rival is not None:
                rival.close()
                rival = None
        if tick is not None and mode == "orders":
            # The race's clock started with the encoding.
            fork_after = max(0.0, fork_after - (t1 - t0))
        else:
            fork_after = options.fork_after
        sol = solve_game(game, semantics,
                         dataclasses.replace(options, parallel=mode, fork_after=fork_after),
                         progress=progress, race_spec=race_spec, rival=rival)
    except BaseException:
        if rival is not None:
            rival.close()     # a no-op once solve_game has stopped it
        raise
    sol.seconds["encode"] = t1 - t0
    return sol


def fixpoint_jobs(mgr: Manager, n_goals: int, jobs: int | None = None,
                  keep_layers: bool = True) -> int:
    """Processes :func:`solve_game` uses for ``n_goals`` goals when sharing
    them: 2 when ``jobs`` is at least 2, else 1.  Default (``jobs`` None): 2
    on a machine with two CPUs or more for a solve that keeps no layers (a
    realizability check), 1 for one that keeps them (sending them back and
    sifting them into one order costs about what the second process saves).
    Always 1 for fewer than two goals, on a backend other than CUDD (answers
    travel as DDDMP files), without the ``fork`` start method, or in a
    daemonic process (a worker of a ``multiprocessing`` pool, which may not
    have children)."""
    if n_goals < 2 or mgr.name != "cudd" or no_children():
        return 1
    if jobs is None:
        jobs = 1 if keep_layers else (os.cpu_count() or 1)
    return 2 if int(jobs) >= 2 else 1


def race_jobs(mgr: Manager, jobs: int | None = None) -> int:
    """Processes a racing :func:`solve_game` uses: 2 when ``jobs`` is at
    least 2, or by default on a machine with two CPUs or more; 1 on a
    backend other than CUDD, without the ``fork`` start method, or in a
    daemonic process."""
    if mgr.name != "cudd" or no_children():
        return 1
    if jobs is None:
        jobs = os.cpu_count() or 1
    return 2 if int(jobs) >= 2 else 1


def _start_rival(spec: GR1Spec, semantics: str, options: SolveOptions,
                 reordering: bool) -> OrderRace:
    """Fork a rival solving ``spec`` in one process, in a CUDD manager of
    its own with the variables declared in reverse."""
    alone = dataclasses.replace(options, jobs=1, parallel=None, fork_after=None,
                                wait_for_rival=False)

    def solve():
        mgr = make_manager("cudd", reordering)
        declare_in_order(mgr, spec, reversed(spec.variables))
        return solve_game(encode_spec(spec, mgr=mgr, remember=False), semantics, alone)
    return OrderRace(solve)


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

    def __init__(self, game, mine, iters, options):
        n = len(game.sys_live)
        self.game, self.mine, self.iters = game, mine, iters
        self.recycle, self.keep_layers = options.recycle, options.keep_layers
        self.reuse = options.reuse
        self.z_at, self.y_at, self.held = [None] * n, [None] * n, [None] * n
        self.on_step = None   # on_step(j, Y steps of goal j so far), for progress

    def run(self, j, z):
        """``z & mu Y`` of goal ``j`` at ``z``, computed or reused."""
        game = self.game
        if self.reuse and self.z_at[j] is not None and z == self.z_at[j]:
            self.iters["goals_reused"] += 1
            return z & self.y_at[j]
        hint = self.held[j] if self.recycle else None
        layers = [] if (self.recycle or self.keep_layers) else None
        final_xs = [] if self.recycle else None
        step = None if self.on_step is None else (lambda r: self.on_step(j, r))
        self.y_at[j] = mu_y(game, z, game.sys_live[j], self.iters, layers, hint, final_xs,
                            step)
        del hint
        self.z_at[j] = z
        self.held[j] = (layers, final_xs)
        return z & self.y_at[j]

    def keep_only(self, mine) -> None:
        """Become the holder of the goals ``mine`` only."""
        drop = set(self.mine) - set(mine)
        self.mine = list(mine)
        for j in drop:
            self.z_at[j] = self.y_at[j] = self.held[j] = None

    def adopt(self, j) -> None:
        """Take goal ``j`` over (with nothing held for it)."""
        if j not in self.mine:
            self.mine.append(j)

    def layers(self) -> dict:
        """Goal -> its layers from its last computation, for the goals of
        this process."""
        return {j: tuple(self.held[j][0]) for j in self.mine}
