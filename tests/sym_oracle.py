"""An explicit-state GR(1) solver, written apart from gr1kit.symbolic.

It enumerates every state of a small specification (integers as
integers, no bits), evaluates formulas with its own evaluator over the
parsed syntax tree, and computes the same three nested fixpoints with
Python sets.  It is the oracle the symbolic solver is tested against.
"""
from __future__ import annotations

import itertools

from formula_eval import evaluate

__all__ = ["ExplicitGame", "evaluate"]


def _valuations(variables):
    names = [v.name for v in variables]
    doms = [[False, True] if v.is_bool else list(range(v.lo, v.hi + 1)) for v in variables]
    for combo in itertools.product(*doms):
        yield dict(zip(names, combo))


def _all(conjs, cur, nxt=None):
    return all(evaluate(c.formula, cur, nxt) for c in conjs)


class ExplicitGame:
    """All states of ``spec`` and the GR(1) fixpoints over them."""

    def __init__(self, spec):
        self.spec = spec
        self.xs = [tuple(sorted(d.items())) for d in _valuations(spec.env_vars)]
        self.ys = [tuple(sorted(d.items())) for d in _valuations(spec.sys_vars)]
        self.states = [(x, y) for x in self.xs for y in self.ys]
        self.val = {s: dict(s[0] + s[1]) for s in self.states}
        env_live = spec.env_liveness or None
        sys_live = spec.sys_liveness or None
        self.n_env = len(env_live) if env_live else 1
        self.n_sys = len(sys_live) if sys_live else 1
        # inputs allowed from s; moves (x', y') allowed after (s, x')
        self.inputs = {}
        self.moves = {}
        for s in self.states:
            cur = self.val[s]
            # env safety never reads primed sys variables (validated), so
            # any sys part may fill the next valuation here.
            self.inputs[s] = [x for x in self.xs
                              if _all(spec.env_safety, cur, dict(x + self.ys[0]))]
            for x in self.xs:
                self.moves[s, x] = [y for y in self.ys
                                    if _all(spec.sys_safety, cur, self.val[(x, y)])]

    def goal(self, j, s, t):
        lv = self.spec.sys_liveness
        return True if not lv else evaluate(lv[j].formula, self.val[s], self.val[t])

    def env_goal(self, i, s, t):
        lv = self.spec.env_liveness
        return True if not lv else evaluate(lv[i].formula, self.val[s], self.val[t])

    def cpre(self, target):
        """States where for every allowed input some allowed move has
        ``target(s, t)``."""
        out = set()
        for s in self.states:
            if all(any(target(s, (x, y)) for y in self.moves[s, x]) for x in self.inputs[s]):
                out.add(s)
        return out

    def winning(self):
        z = set(self.states)
        while True:
            z_old = set(z)
            for j in range(self.n_sys):
                y = set()
                while True:
                    y_new = set(y)
                    for i in range(self.n_env):
                        x = set(z)
                        while True:
                            x_new = self.cpre(lambda s, t: (self.goal(j, s, t) and t in z)
                                              or t in y
                                              or (not self.env_goal(i, s, t) and t in x))
                            if x_new == x:
                                break
                            x = x_new
                        y_new |= x
                    if y_new == y:
                        break
                    y = y_new
                z = z & y
            if z == z_old:
                return z

    def goal_layers(self, j, z):
        """``[(Y_r, [X_r_i])]`` of goal ``j`` at winning set ``z``, the
        iterates of its ``mu Y`` (the last ``Y`` is ``z``), each ``X``
        intersected with ``z`` as the layers are defined in
        ``proofs/gr1-fixpoint.md``.  :meth:`winning` keeps the textbook
        iteration, without the intersection, so that the oracle's ``Z``
        does not rest on that argument."""
        layers = []
        y = set()
        while True:
            xs = []
            for i in range(self.n_env):
                x = set(z)
                while True:
                    x_new = z & self.cpre(lambda s, t: (self.goal(j, s, t) and t in z)
                                          or t in y
                                          or (not self.env_goal(i, s, t) and t in x))
                    if x_new == x:
                        break
                    x = x_new
                xs.append(x)
            y_new = y.union(*xs)
            if y_new == y:
                return layers
            layers.append((y_new, xs))
            y = y_new

    def strategy_moves(self, j, z):
        """``{(s, t)}``: the moves the rank rule allows for goal ``j``.

        From ``s`` in ``z`` with least layer ``r`` and least mode ``i``
        (the least ``i`` with ``s`` in ``X_r_i``): the sys-safe moves into
        ``z`` that meet goal ``j``, or go into ``Y_(r-1)``, or stay in
        ``X_r_i`` while env liveness ``i`` fails; for every input, allowed
        by env safety or not.
        """
        layers = self.goal_layers(j, z)
        out = set()
        for s in z:
            r = next(k for k, (y, _) in enumerate(layers) if s in y)
            below = layers[r - 1][0] if r else set()
            xs = layers[r][1]
            i = next(k for k, x in enumerate(xs) if s in x)
            for x in self.xs:
                for y in self.moves[s, x]:
                    t = (x, y)
                    if t in z and (self.goal(j, s, t) or t in below
                                   or (not self.env_goal(i, s, t) and t in xs[i])):
                        out.add((s, t))
        return out

    def reachable(self, z, start=()):
        """States in ``z`` reached from the initial ones in ``z`` (env init
        and sys init, and ``start``) by moves of any goal's rank rule under
        inputs env safety allows."""
        spec = self.spec
        moves = {}
        for j in range(self.n_sys):
            for s, t in self.strategy_moves(j, z):
                moves.setdefault(s, set()).add(t)
        seen = {s for s in z if _all(spec.env_init, self.val[s])
                and _all(spec.sys_init, self.val[s])}
        seen |= {s for s in start if s in z}
        todo = list(seen)
        while todo:
            s = todo.pop()
            for t in moves.get(s, ()):
                if t[0] in self.inputs[s] and t not in seen:
                    seen.add(t)
                    todo.append(t)
        return seen

    def realizable(self, semantics, z=None):
        spec = self.spec
        z = self.winning() if z is None else z
        if semantics == "robotics":
            return all(s in z for s in self.states
                       if _all(spec.env_init, self.val[s]) and _all(spec.sys_init, self.val[s]))
        for x in self.xs:
            states_x = [(x, y) for y in self.ys]
            if not any(_all(spec.env_init, self.val[s]) for s in states_x):
                continue
            if not any(_all(spec.env_init, self.val[s]) and _all(spec.sys_init, self.val[s])
                       and s in z for s in states_x):
                return False
        return True
