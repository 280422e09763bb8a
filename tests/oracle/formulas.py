"""What the oracle knows of formulas and variables: the value of a formula
(gr1kit.logic's fold over the syntax tree, integers as integers: no bits,
no BDDs, no z3, so nothing shared with the solver or the checker that the
oracle judges), the domain of a variable, every valuation."""
from __future__ import annotations

import itertools

from gr1kit.logic.evaluate import evaluate

__all__ = ["evaluate", "domain", "holds", "valuations"]


def domain(v) -> list:
    """Return the values of variable ``v``."""
    return [False, True] if v.is_bool else list(range(v.lo, v.hi + 1))


def holds(conjuncts, cur, nxt=None) -> bool:
    """Return whether every conjunct holds on ``cur`` (and ``nxt``)."""
    return all(evaluate(c.formula, cur, nxt) for c in conjuncts)


def valuations(variables) -> list:
    """Return every valuation of ``variables`` as a dict, in ``itertools.product`` order."""
    names = [v.name for v in variables]
    return [dict(zip(names, values))
            for values in itertools.product(*[domain(v) for v in variables])]
