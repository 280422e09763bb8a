"""Every state of a small specification and its GR(1) game, solved with
Python sets.

The game is the solver's (docs/solver.md): in a state the environment
picks an input ``x'`` that env safety allows, then the system picks an
output ``y'`` that sys safety allows; a player without a legal move
loses.  Goals are transition goals ``J(s, s')``; an empty liveness part is
the single goal ``true``.  An integer takes only the values of its range
(the solver adds the range to its owner's init and safety).

A state is the tuple of its values in the order of ``spec.variables``.
"""
from __future__ import annotations

import itertools

from .formulas import domain, evaluate, holds

__all__ = ["Game", "realizable_spec"]


class Game:
    """All states of ``spec``, its moves and its GR(1) fixpoints.

    Attributes
    ----------
    states : list of tuple
        Every state, in ``itertools.product`` order of the domains.
    inputs, outputs : list of tuple
        Every value tuple of the env (sys) variables, in the same order.
    dicts : dict
        Each state's valuation as a dict of names.
    moves : dict
        ``moves[s]``: ``[(x, successors(s, x))]`` for each input ``x``
        that env safety allows from ``s``.
    """

    def __init__(self, spec):
        self.spec = spec
        self.vars = tuple(spec.variables)
        self.names = tuple(v.name for v in self.vars)
        self.env = tuple(i for i, v in enumerate(self.vars) if v.owner == "env")
        self.sys = tuple(i for i, v in enumerate(self.vars) if v.owner == "sys")
        self.env_names = tuple(self.names[i] for i in self.env)
        self.states = list(itertools.product(*[domain(v) for v in self.vars]))
        self.inputs = list(itertools.product(*[domain(self.vars[i]) for i in self.env]))
        self.outputs = list(itertools.product(*[domain(self.vars[i]) for i in self.sys]))
        self.dicts = {s: dict(zip(self.names, s)) for s in self.states}
        self.n_env_goals = max(1, len(spec.env_liveness))
        self.n_sys_goals = max(1, len(spec.sys_liveness))
        self.moves = {s: [(x, self.successors(s, x)) for x in self.inputs if self.allows(s, x)]
                      for s in self.states}
        self._winning = None
        self._layers = {}

    # ------------------------------------------------------------ the moves
    def compose(self, x, y) -> tuple:
        """Return the state with env values ``x`` and sys values ``y``."""
        val = [None] * len(self.vars)
        for m, i in enumerate(self.env):
            val[i] = x[m]
        for m, i in enumerate(self.sys):
            val[i] = y[m]
        return tuple(val)

    def allows(self, s, x) -> bool:
        """Return whether env safety allows input ``x`` from state ``s``."""
        # Env safety reads no primed sys variable (validate_spec).
        return holds(self.spec.env_safety, self.dicts[s], dict(zip(self.env_names, x)))

    def successors(self, s, x) -> list:
        """Return ``[(t, env_goals, sys_goals)]``: the states sys safety allows
        from ``s`` after input ``x``, with the goals each transition meets (a
        tuple of Booleans per liveness part, ``(True,)`` for an empty one)."""
        spec, cur = self.spec, self.dicts[s]
        out = []
        for y in self.outputs:
            t = self.compose(x, y)
            nxt = self.dicts[t]
            if holds(spec.sys_safety, cur, nxt):
                out.append((t, _goals(spec.env_liveness, cur, nxt),
                            _goals(spec.sys_liveness, cur, nxt)))
        return out

    def is_initial(self, s) -> bool:
        """Return whether ``s`` meets env init and sys init."""
        return (holds(self.spec.env_init, self.dicts[s])
                and holds(self.spec.sys_init, self.dicts[s]))

    def cpre(self, good) -> set:
        """Return the states from which, for every input env safety allows,
        some move ``(t, env_goals, sys_goals)`` the system may make is
        ``good``."""
        return {s for s, row in self.moves.items()
                if all(any(good(t, eg, sg) for t, eg, sg in succ) for _, succ in row)}

    # ------------------------------------------------------- the fixpoints
    def _iterates(self, j, z, bound):
        """Return ``[(Y_r, [X_r_i])]``: goal ``j``'s ``mu Y`` at ``z``, every
        ``X`` the greatest fixpoint below ``bound``, up to the first ``Y``
        that does not grow."""
        layers, y = [], frozenset()
        while True:
            xs = []
            for i in range(self.n_env_goals):
                x = bound
                while True:
                    x_new = bound & self.cpre(lambda t, eg, sg: (sg[j] and t in z) or t in y
                                              or (not eg[i] and t in x))
                    if x_new == x:
                        break
                    x = x_new
                xs.append(x)
            y_new = y.union(*xs)
            if y_new == y:
                return layers
            layers.append((y_new, xs))
            y = y_new

    def winning(self) -> frozenset:
        """Return the system's winning states, by the fixpoint of Bloem et al.
        (JCSS 2012) with transition goals as written: each goal's ``Y`` at
        the same ``Z``, each ``X`` from every state.

        The solver intersects each ``X`` with ``Z`` (docs/solver.md); that
        gives the same ``Z`` (proofs/gr1-fixpoint.md, section 1a), and this
        iteration does not rest on that argument.
        """
        if self._winning is None:
            everything = frozenset(self.states)
            z = everything
            while True:
                z_new = everything
                for j in range(self.n_sys_goals):
                    layers = self._iterates(j, z, everything)
                    z_new &= layers[-1][0] if layers else frozenset()
                if z_new == z:
                    break
                z = z_new
            self._winning = z
        return self._winning

    def goal_layers(self, j) -> list:
        """Return ``[(Y_r, [X_r_i])]`` of goal ``j`` at the winning set ``Z``,
        each ``X`` intersected with ``Z`` as docs/solver.md defines them
        (the last ``Y`` is ``Z``)."""
        if j not in self._layers:
            z = self.winning()
            self._layers[j] = self._iterates(j, z, z)
        return self._layers[j]

    # ---------------------------------------------------- the rank rule
    def rank(self, j, s) -> int:
        """Return the least layer of goal ``j`` that holds winning state ``s``."""
        return next(r for r, (y, _) in enumerate(self.goal_layers(j)) if s in y)

    def rank_moves(self, j, s, succ) -> tuple:
        """Return the moves among ``succ`` that the rank rule allows from
        winning state ``s`` for goal ``j`` (docs/solver.md, "Strategies"), as three
        lists in the order of ``succ``: those into ``Z`` that meet the goal,
        those into layer ``r - 1``, and those that stay in ``X[r][i]`` while
        env liveness ``i`` fails (``r`` the rank of ``s``, ``i`` its mode:
        the least ``i`` with ``s`` in ``X[r][i]``)."""
        z, layers = self.winning(), self.goal_layers(j)
        r = self.rank(j, s)
        below = layers[r - 1][0] if r else frozenset()
        xs = layers[r][1]
        i = next(k for k, x in enumerate(xs) if s in x)
        return ([t for t, _, sg in succ if sg[j] and t in z],
                [t for t, _, _ in succ if t in below],
                [t for t, eg, _ in succ if not eg[i] and t in xs[i]])

    def strategy_moves(self, j) -> set:
        """Return ``{(s, t)}``: every move the rank rule allows for goal ``j``,
        from every winning state, under every input (allowed by env safety
        or not)."""
        out = set()
        for s in self.winning():
            for x in self.inputs:
                for kind in self.rank_moves(j, s, self.successors(s, x)):
                    out.update((s, t) for t in kind)
        return out

    def choose(self, j, s, succ):
        """Return the one move a Mealy strategy makes from ``s`` for goal ``j``
        among ``succ``: the first that meets the goal, else the first down
        a layer, else the first that waits."""
        goal, down, wait = self.rank_moves(j, s, succ)
        return (goal + down + wait)[0]

    def reachable(self, start=()) -> set:
        """Return the winning states reached from the initial ones in ``Z`` (and from
        ``start``) by moves of any goal's rank rule under inputs env safety
        allows."""
        z = self.winning()
        moves = {}
        for j in range(self.n_sys_goals):
            for s, t in self.strategy_moves(j):
                moves.setdefault(s, set()).add(t)
        seen = {s for s in z if self.is_initial(s)} | {s for s in start if s in z}
        todo = list(seen)
        while todo:
            s = todo.pop()
            for t in moves.get(s, ()):
                if t not in seen and self.allows(s, tuple(t[i] for i in self.env)):
                    seen.add(t)
                    todo.append(t)
        return seen

    # ------------------------------------------------- the initial states
    def initial_states(self, semantics) -> list | None:
        """Return the states a strategy starts from, or None when unrealizable.

        ``robotics``: every state meeting env init and sys init, all of
        which must be winning.  ``standard``: for every input some state
        meets env init, the first winning state with it that meets both
        inits (docs/solver.md, "Semantics of initial conditions").
        """
        z = self.winning()
        if semantics == "robotics":
            init = [s for s in self.states if self.is_initial(s)]
            return init if all(s in z for s in init) else None
        init = []
        for x in self.inputs:
            cands = [self.compose(x, y) for y in self.outputs]
            if not any(holds(self.spec.env_init, self.dicts[s]) for s in cands):
                continue
            good = [s for s in cands if self.is_initial(s) and s in z]
            if not good:
                return None
            init.append(good[0])
        return init

    def realizable(self, semantics="standard") -> bool:
        """Return whether the system wins under ``semantics``."""
        return self.initial_states(semantics) is not None


def _goals(conjuncts, cur, nxt) -> tuple:
    return tuple(bool(evaluate(c.formula, cur, nxt)) for c in conjuncts) or (True,)


def realizable_spec(spec, semantics) -> tuple:
    """Return ``(spec, game)``: ``spec`` with system conjuncts dropped from
    the end (safety, then init, then liveness) until it is realizable.

    Terminates: without system conjuncts every specification is realizable.
    """
    while True:
        game = Game(spec)
        if game.realizable(semantics):
            return spec, game
        for part in ("sys_safety", "sys_init", "sys_liveness"):
            cs = spec.part(part)
            if cs:
                spec = spec.with_parts(**{part: cs[:-1]})
                break
        else:  # pragma: no cover - an empty system always wins
            raise AssertionError("spec without system conjuncts is unrealizable")
