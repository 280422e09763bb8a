"""Evaluate BDDs on many assignments at once with numpy.

Explicit strategy extraction asks, for every reachable state and every
input, what the strategy answers.  Doing that with one BDD call per
transition costs microseconds of Python each; here a BDD is exported once
to arrays and evaluated on a whole batch of assignments (columns of a 0/1
matrix), one numpy step for all the nodes of a height (the longest path
from a node down to a constant): its nodes' children are all lower.
"""
from __future__ import annotations

import numpy as np

from .backend import export_dag

__all__ = ["CompiledBDDs", "pack_words", "unpack_words", "minterm_columns"]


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
        self.n_refs = len(nodes) + 2
        # Nodes by height (the longest path down to a constant): a node's
        # children are lower, so one numpy step evaluates a whole height.
        # export_dag lists children first, so one pass finds the heights.
        height = [0, 0]
        for _, lo, hi in nodes:
            height.append(1 + max(height[lo], height[hi]))
        h = np.array(height[2:], dtype=np.int64)
        by_height = np.argsort(h, kind="stable")
        cuts = np.flatnonzero(np.diff(h[by_height])) + 1
        self._heights = [(k + 2, self.var[k], self.low[k], self.high[k])
                         for k in np.split(by_height, cuts) if len(k)]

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
            vals = np.empty((self.n_refs, rows), dtype=bool)
            vals[0], vals[1] = False, True
            self._run(columns, vals, _select_bool)
            return {n: vals[self.refs[n]] for n in names}
        words = pack_words(columns)
        vals = self.evaluate_words(words, names)
        return {n: unpack_words(w, rows) for n, w in vals.items()}

    def evaluate_words(self, words: np.ndarray, names=None) -> dict:
        """:meth:`evaluate` on packed assignments: ``words`` has one row of
        ``uint64`` per variable, bit ``k`` of word ``w`` being assignment
        ``64 w + k`` (:func:`pack_words`); returns packed values.  The
        values of all nodes on a slice of the words are held at once, so
        the words go in slices of at most ``_EVALUATION_BYTES`` of values."""
        names = self.refs if names is None else names
        n_words = words.shape[1]
        out = {n: np.empty(n_words, dtype=np.uint64) for n in names}
        step = max(1, _EVALUATION_BYTES // (8 * self.n_refs))
        for w0 in range(0, n_words, step):
            part = words[:, w0:w0 + step]
            vals = np.empty((self.n_refs, part.shape[1]), dtype=np.uint64)
            vals[0], vals[1] = 0, ~np.uint64(0)
            self._run(part, vals, _select_words)
            for n in names:
                out[n][w0:w0 + step] = vals[self.refs[n]]
        return out

    def _run(self, cols, vals, select):
        # vals: one row per reference, 0 and 1 set; filled height by height
        for refs, var, lo, hi in self._heights:
            vals[refs] = select(cols[var], vals[hi], vals[lo])


_EVALUATION_BYTES = 1 << 25
"""The most bytes of node values :meth:`CompiledBDDs.evaluate_words` holds
at once (32 MiB)."""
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


def minterm_columns(bdd, u, names) -> np.ndarray:
    """Every assignment to ``names`` that satisfies ``u`` (whose support
    they must cover), as a bool matrix with one row per name and one column
    per assignment, in increasing order of the number whose bit ``k`` is
    ``names[k]``.

    The BDD's paths to true are cubes; each is widened with numpy over the
    names it leaves free: a few cubes can stand for many thousands of
    assignments, which ``pick_iter`` would build as one dict each.
    """
    n = len(names)
    nodes, refs = export_dag(bdd, {"u": u})
    index = {name: k for k, name in enumerate(names)}
    missing = {v for v, _, _ in nodes if v not in index}
    if missing:
        raise ValueError(f"support outside the names: {sorted(missing)}")
    blocks = []
    # Depth first over the paths: (reference, the path's fixed bits so far).
    stack = [(refs["u"], {})]
    while stack:
        r, fixed = stack.pop()
        if r == 0:
            continue
        if r == 1:
            free = [k for k in range(n) if k not in fixed]
            block = np.empty((n, 1 << len(free)), dtype=bool)
            for k, value in fixed.items():
                block[k] = value
            if free:
                block[free] = (np.arange(1 << len(free))[None, :]
                               >> np.arange(len(free))[:, None]) & 1
            blocks.append(block)
            continue
        var, lo, hi = nodes[r - 2]
        k = index[var]
        stack.append((lo, {**fixed, k: False}))
        stack.append((hi, {**fixed, k: True}))
    if not blocks:
        return np.zeros((n, 0), dtype=bool)
    out = np.hstack(blocks)
    # np.lexsort's last key is the primary one: names[n - 1], the top bit.
    return out[:, np.lexsort(out)] if n else out
