"""Why a specification fails: classification and unrealizable cores.

One :class:`~gr1kit.symbolic.game.Game` is encoded once; every question
about a sub-specification (a subset of the system's conjuncts, or of the
environment's) is answered on a *sub-game* built by :func:`subgame` from the
cached conjunct BDDs, without re-encoding any formula.

Realizability is monotone in the system's conjuncts: adding a safety or
liveness guarantee (or, under the ``standard`` semantics, an initial
condition) can only shrink the winning set ``Z`` and the initial states the
system may choose from.  :class:`RealizabilityOracle` uses that twice:

- verdicts: a subset of a known realizable set is realizable, a superset of
  a known unrealizable set is unrealizable, with no fixpoint run;
- warm starts: ``Z`` is a greatest fixpoint, and ``Z(S) <= Z(S')`` when
  ``S' <= S``, so the iteration for ``S`` starts from the intersection of
  the winning sets of the subsets already solved instead of from ``true``
  (any start above the greatest fixpoint converges to it, Knaster-Tarski).

Under the ``robotics`` semantics (``forall x, y. init -> Z``) an extra
system initial condition makes the obligation *weaker*, so realizability is
not monotone in the initial conditions; there they are kept as background
(always present) and the core is searched among safety and liveness.

The core is computed by QuickXplain (Junker, AAAI 2004): a subset-minimal
(irreducible) set ``C`` of system conjuncts such that all environment
assumptions plus ``C`` (plus the background) are unrealizable, while
dropping any single element of ``C`` makes them realizable.  It is minimal
for inclusion, not necessarily of least size.

Examples
--------
>>> from gr1kit.formats.structuredslugs import parse_structuredslugs
>>> from gr1kit.symbolic import encode_spec
>>> spec = parse_structuredslugs('''[INPUT]
... a
... [OUTPUT]
... b
... [SYS_TRANS]
... b'
... !b'
... [SYS_LIVENESS]
... b
... ''')
>>> d = diagnose(encode_spec(spec))
>>> d.class_, d.core
('safety', ('SYS_TRANS:1', 'SYS_TRANS:2'))
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

from ..logic.semantics import check_semantics
from .fixpoint import env_vacuous, initial_ok, winning_set
from .game import Game

__all__ = ["CLASSES", "SYS_PARTS", "ENV_PARTS", "Diagnosis", "RealizabilityOracle",
           "subgame", "quickxplain", "diagnose"]

#: The failure classes, in the order they are tested.
CLASSES = ("realizable", "vacuous", "unsatisfiable_init", "safety", "liveness")
SYS_PARTS = ("sys_init", "sys_safety", "sys_liveness")
ENV_PARTS = ("env_init", "env_safety", "env_liveness")


def subgame(game: Game, sys_ids=None, env_ids=None) -> Game:
    """The game of ``game``'s specification restricted to some conjuncts.

    Built from ``game.conjunct_bdds`` (no formula is re-encoded); the type
    constraints of integer variables are always kept.

    Parameters
    ----------
    game : Game
    sys_ids, env_ids : iterable of str, optional
        The system (environment) conjunct ids to keep; all when None.

    Returns
    -------
    Game
        Same manager and bits; ``spec`` is ``game.spec`` without the dropped
        conjuncts, so its parts list exactly the kept ones.

    Raises
    ------
    KeyError
        An id that is not a conjunct of that side of ``game.spec``.
    """
    spec = game.spec
    mgr = game.mgr
    keep = {}
    for side, ids, parts in (("sys", sys_ids, SYS_PARTS), ("env", env_ids, ENV_PARTS)):
        have = {c.id for p in parts for c in spec.part(p)}
        chosen = have if ids is None else set(ids)
        unknown = chosen - have
        if unknown:
            raise KeyError(f"not {side} conjuncts of {spec.name}: {sorted(unknown)}")
        keep[side] = chosen
    kept = keep["sys"] | keep["env"]
    bdds = game.conjunct_bdds

    def conj_part(part, start):
        u = start
        for c in spec.part(part):
            if c.id in kept:
                u = u & bdds[c.id]
        return u

    def live_part(part):
        return tuple(bdds[c.id] for c in spec.part(part) if c.id in kept) or (mgr.true,)

    env_type_p, sys_type_p = game.prime(game.env_type), game.prime(game.sys_type)
    dropped = [c.id for _, c in spec.conjuncts() if c.id not in kept]
    return dataclasses.replace(
        game, spec=spec.without(dropped),
        env_init=conj_part("env_init", game.env_type),
        sys_init=conj_part("sys_init", game.sys_type),
        env_trans=conj_part("env_safety", game.env_type & env_type_p),
        sys_trans=conj_part("sys_safety", game.sys_type & sys_type_p),
        env_live=live_part("env_liveness"), sys_live=live_part("sys_liveness"),
        conjunct_bdds={k: v for k, v in bdds.items() if k in kept})


def quickxplain(background: tuple, candidates: tuple, fails) -> tuple:
    """A subset-minimal ``C`` of ``candidates`` with ``fails(background + C)``.

    QuickXplain (Junker 2004) for a monotone predicate ``fails`` (true of a
    set implies true of its supersets).  Elements earlier in ``candidates``
    are preferred.  Guaranteed: ``fails(background + C)`` and, for every
    ``c`` in ``C``, not ``fails(background + C - {c})``; at most
    ``O(|C| log(|candidates| / |C|))`` calls of ``fails``.

    Raises
    ------
    ValueError
        If ``fails(background + candidates)`` is false (nothing to explain).

    Examples
    --------
    >>> quickxplain((), (1, 2, 3, 4, 5), lambda s: {2, 4} <= set(s))
    (2, 4)
    """
    background, candidates = tuple(background), tuple(candidates)
    if not fails(background + candidates):
        raise ValueError("the full set does not fail: no core")
    if fails(background):
        return ()
    found = set(_qx(fails, background, False, candidates))
    return tuple(c for c in candidates if c in found)


def _qx(fails, base, added, cs):
    """QuickXplain's recursion.  A module function, not one nested in
    :func:`quickxplain`: a nested function that calls itself holds itself
    through its closure, and that cycle would keep ``fails`` (with the
    oracle, its game and every BDD of it) alive until the garbage
    collector ran."""
    if added and fails(base):
        return ()
    if len(cs) == 1:
        return cs
    k = len(cs) // 2
    c1, c2 = cs[:k], cs[k:]
    d2 = _qx(fails, base + c1, bool(c1), c2)
    d1 = _qx(fails, base + d2, bool(d2), c1)
    return d1 + d2


class RealizabilityOracle:
    """Realizability of sub-specifications of one game, reusing work.

    Parameters
    ----------
    game : Game
        The full game; its conjunct BDDs are reused by every query.
    semantics : {"standard", "robotics"}

    Attributes
    ----------
    solves : int
        Fixpoints actually run (the rest were answered by monotonicity).
    queries : int
        Calls of :meth:`is_realizable`.
    """

    def __init__(self, game: Game, semantics: str = "standard"):
        check_semantics(semantics)
        self.game = game
        self.semantics = semantics
        self._init_ids = frozenset(c.id for c in game.spec.sys_init)
        self._verdicts = []    # (frozenset of sys ids, realizable)
        self._winning = []     # (frozenset of non-init sys ids, Z)
        self.solves = 0
        self.queries = 0
        self.seconds = 0.0

    def is_realizable(self, sys_ids) -> bool:
        """Whether all env assumptions with the sys conjuncts ``sys_ids`` are realizable."""
        self.queries += 1
        key = frozenset(sys_ids)
        for s, r in self._verdicts:
            if (r and key <= s) or (not r and s <= key):
                return r
        t0 = time.perf_counter()
        sub = subgame(self.game, key)
        z = self.winning(key - self._init_ids, sub)
        r = initial_ok(sub, z, self.semantics)
        self._verdicts.append((key, r))
        self.seconds += time.perf_counter() - t0
        return r

    def winning(self, trans_ids, sub: Game | None = None):
        """``Z`` of the sub-game with sys safety and liveness ``trans_ids``."""
        key = frozenset(trans_ids)
        start = self.game.mgr.true
        for s, z in self._winning:
            if s == key:
                return z
            if s <= key:
                start = start & z
        if sub is None:
            sub = subgame(self.game, key | self._init_ids)
        z = winning_set(sub, start)
        self.solves += 1
        self._winning.append((key, z))
        return z


@dataclass(frozen=True)
class Diagnosis:
    """What is wrong with a specification, as decided on its BDD game.

    Attributes
    ----------
    class_ : str
        One of :data:`CLASSES`.
    semantics : str
    realizable : bool
    env_vacuous : bool
        The environment assumptions cannot be met (a warning in any class).
    core : tuple of str
        System conjunct ids of a subset-minimal unrealizable core (empty when
        realizable).  Together with every environment assumption (and, under
        the robotics semantics, every system initial condition) they are
        unrealizable; without any one of them, realizable.
    background : tuple of str
        Sys conjunct ids held fixed during the search (robotics: sys init).
    env_core : tuple of str
        When ``env_vacuous``: a subset-minimal set of environment conjuncts
        that already cannot be met.
    solves, queries : int
        Fixpoints run and realizability questions asked for the core.
    seconds : dict
    """

    class_: str
    semantics: str
    realizable: bool
    env_vacuous: bool
    core: tuple = ()
    background: tuple = ()
    env_core: tuple = ()
    solves: int = 0
    queries: int = 0
    seconds: dict = field(default_factory=dict)


def _ids(spec, parts):
    return tuple(c.id for p in parts for c in spec.part(p))


def diagnose(game: Game, semantics: str = "standard", hint=None) -> Diagnosis:
    """Classify why ``game``'s specification fails and find a core.

    Classes, tested in this order (see ``docs/explain.md``):

    ``realizable`` / ``vacuous``
        Realizable; ``vacuous`` when the environment assumptions cannot be
        met at all (:func:`env_vacuous`), so it holds by default.
    ``unsatisfiable_init``
        (standard semantics) For some initial input allowed by env init, no
        initial value of the outputs satisfies the system's initial
        conditions: unrealizable with the initial conditions alone.
    ``safety``
        Initial conditions and safety alone are unrealizable: the
        environment can force, in finitely many steps, a state and a legal
        input after which the system has no legal move.
    ``liveness``
        Only the liveness guarantees make it unrealizable: the environment
        can, while meeting all its assumptions, keep some system goal from
        ever holding again.

    The core is searched among the conjuncts of the class (initial
    conditions; initial conditions and safety; all), so it shows the class.

    Parameters
    ----------
    game : Game
        The encoded full specification.
    semantics : {"standard", "robotics"}
    hint : iterable of str, optional
        System conjunct ids believed unrealizable by themselves (e.g. a z3
        unsat core of the initial conditions).  Used as the candidates when
        they do fail; ignored otherwise.  The result is minimal either way.

    Returns
    -------
    Diagnosis
    """
    t0 = time.perf_counter()
    spec = game.spec
    oracle = RealizabilityOracle(game, semantics)
    init = _ids(spec, ("sys_init",))
    safety = _ids(spec, ("sys_safety",))
    live = _ids(spec, ("sys_liveness",))
    vac = env_vacuous(game)
    t1 = time.perf_counter()
    env_core = _vacuity_core(game) if vac else ()
    t2 = time.perf_counter()
    seconds = {"vacuity": t1 - t0, "vacuity_core": t2 - t1}
    full = init + safety + live
    if oracle.is_realizable(full):
        seconds["core"] = time.perf_counter() - t2
        return Diagnosis("vacuous" if vac else "realizable", semantics, True, vac,
                         env_core=env_core, solves=oracle.solves, queries=oracle.queries,
                         seconds=seconds)
    background = init if semantics == "robotics" else ()
    free_init = () if semantics == "robotics" else init
    if free_init and not oracle.is_realizable(init):
        cls, candidates = "unsatisfiable_init", free_init
    elif not oracle.is_realizable(init + safety):
        cls, candidates = "safety", free_init + safety
    else:
        cls, candidates = "liveness", free_init + safety + live
    if hint is not None:
        hinted = tuple(c for c in candidates if c in set(hint))
        if hinted and not oracle.is_realizable(background + hinted):
            candidates = hinted
    core = quickxplain(background, candidates, lambda s: not oracle.is_realizable(s))
    seconds["core"] = time.perf_counter() - t2
    return Diagnosis(cls, semantics, False, vac, core=core, background=background,
                     env_core=env_core, solves=oracle.solves, queries=oracle.queries,
                     seconds=seconds)


def _vacuity_core(game: Game) -> tuple:
    """A subset-minimal set of env conjuncts that cannot be met (env init kept
    separate: an empty env init is its own reason)."""
    spec = game.spec
    all_sys = _ids(spec, SYS_PARTS)
    candidates = _ids(spec, ENV_PARTS)
    memo = {}

    def fails(ids):
        key = frozenset(ids)
        if key not in memo:
            memo[key] = env_vacuous(subgame(game, all_sys, key))
        return memo[key]

    if not fails(candidates):  # only the type constraints are to blame
        return ()
    return quickxplain((), candidates, fails)
