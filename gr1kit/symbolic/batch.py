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

__all__ = ["CompiledBDDs", "pack_words", "unpack_words"]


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
        # Last use of each reference, to free values early; roots are never
        # freed.  One tuple per node: (column, low, high, refs to free).
        last = {}
        for k, (_, lo, hi) in enumerate(nodes):
            last[lo] = k
            last[hi] = k
        for r in refs.values():
            last[r] = len(nodes)
        frees = [[] for _ in nodes]
        for r, k in last.items():
            if r > 1 and k < len(nodes):
                frees[k].append(r)
        self._plan = [(index[n], lo, hi, tuple(f))
                      for (n, lo, hi), f in zip(nodes, frees)]

    def evaluate(self, columns: np.ndarray, names=None) -> dict:
        """Values of the roots on each assignment (bool arrays).

        ``columns`` has one row per variable (in the order given at
        construction) and one column per assignment.  From
        ``_PACK_ROWS`` assignments on, 64 assignments are packed into each
        machine word, so that a node costs three word-wise operations on
        an eighth of the bytes.
        """
        rows = columns.shape[1]
        names = self.refs if names is None else names
        if rows < _PACK_ROWS:
            vals = self._run(list(columns), np.zeros(rows, dtype=bool),
                             np.ones(rows, dtype=bool), _select_bool)
            return {n: vals[self.refs[n]] for n in names}
        words = pack_words(columns)
        vals = self.evaluate_words(words, names)
        return {n: unpack_words(w, rows) for n, w in vals.items()}

    def evaluate_words(self, words: np.ndarray, names=None) -> dict:
        """:meth:`evaluate` on packed assignments: ``words`` has one row of
        ``uint64`` per variable, bit ``k`` of word ``w`` being assignment
        ``64 w + k`` (:func:`pack_words`); returns packed values."""
        names = self.refs if names is None else names
        zero = np.zeros(words.shape[1], dtype=np.uint64)
        vals = self._run(list(words), zero, ~zero, _select_words)
        return {n: vals[self.refs[n]] for n in names}

    def _run(self, cols, false, true, select):
        vals = [None] * (len(self._plan) + 2)
        vals[0] = false
        vals[1] = true
        ref = 2
        for v, lo, hi, frees in self._plan:
            vals[ref] = select(cols[v], vals[hi], vals[lo])
            for r in frees:
                vals[r] = None
            ref += 1
        return vals


_PACK_ROWS = 64


def pack_words(columns: np.ndarray) -> np.ndarray:
    """Bool rows packed 64 to a ``uint64`` word (little-endian bits), padded."""
    packed = np.packbits(columns, axis=1, bitorder="little")
    pad = (-packed.shape[1]) % 8
    if pad:
        packed = np.pad(packed, ((0, 0), (0, pad)))
    return np.ascontiguousarray(packed).view(np.uint64)


def unpack_words(words: np.ndarray, rows: int) -> np.ndarray:
    """The first ``rows`` bits of packed ``words``, as bools."""
    bits = np.unpackbits(np.ascontiguousarray(words).view(np.uint8), bitorder="little")
    return bits[:rows].astype(bool)


def _select_bool(c, hi, lo):
    return np.where(c, hi, lo)


def _select_words(c, hi, lo):
    # lo where c is 0, hi where it is 1, bit by bit
    return lo ^ (c & (hi ^ lo))
