"""Evaluate BDDs on many assignments at once with numpy.

Explicit strategy extraction asks, for every reachable state and every
input, what the strategy answers.  Doing that with one BDD call per
transition costs microseconds of Python each; here a BDD is exported once
to arrays and evaluated on a whole batch of assignments (columns of a 0/1
matrix), one numpy operation per BDD node.
"""
from __future__ import annotations

import numpy as np

from .backend import export_dag

__all__ = ["CompiledBDDs"]


class CompiledBDDs:
    """Several BDDs over named bits, compiled for batch evaluation.

    Parameters
    ----------
    bdd : dd BDD manager
    roots : dict
        Name -> BDD node.
    columns : list of str
        BDD variable names, in the column order of the matrices given to
        :meth:`evaluate`; every variable in the roots' support must be one.
    """

    def __init__(self, bdd, roots: dict, columns):
        nodes, refs = export_dag(bdd, roots)
        index = {name: k for k, name in enumerate(columns)}
        missing = {n for n, _, _ in nodes if n not in index}
        if missing:
            raise ValueError(f"support outside the columns: {sorted(missing)}")
        self.var = np.array([index[n] for n, _, _ in nodes], dtype=np.int64)
        self.low = np.array([lo for _, lo, _ in nodes], dtype=np.int64)
        self.high = np.array([hi for _, _, hi in nodes], dtype=np.int64)
        self.refs = refs
        # Last use of each reference, to free values early.
        last = {}
        for k, (_, lo, hi) in enumerate(nodes):
            last[lo] = k
            last[hi] = k
        for r in refs.values():
            last[r] = len(nodes)
        self._last = last

    def evaluate(self, columns: np.ndarray, names=None) -> dict:
        """Values of the roots on each assignment (bool arrays).

        ``columns`` has one row per variable (in the order given at
        construction) and one column per assignment; C-contiguous rows make
        each node's lookup a contiguous read.
        """
        rows = columns.shape[1]
        vals = {0: np.zeros(rows, dtype=bool), 1: np.ones(rows, dtype=bool)}
        want = set(self.refs.values()) if names is None else {self.refs[n] for n in names}
        frees = {}
        for ref, k in self._last.items():
            frees.setdefault(k, []).append(ref)
        for k in range(len(self.var)):
            ref = k + 2
            col = columns[self.var[k]]
            vals[ref] = np.where(col, vals[self.high[k]], vals[self.low[k]])
            for r in frees.get(k, ()):
                if r > 1 and r not in want:
                    vals.pop(r, None)
        names = self.refs if names is None else names
        return {n: vals[self.refs[n]] for n in names}
