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

from .backend import DagExport, export_dag

__all__ = ["CompiledBDDs", "SharedDAG", "pack_words", "minterm_columns"]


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
        var, low, high, height = _arrays(nodes, index, [0, 0])
        self._set(var, low, high, height, refs)

    @classmethod
    def _of(cls, var, low, high, height, refs):
        self = cls.__new__(cls)
        self._set(var, low, high, height, refs)
        return self

    def _set(self, var, low, high, height, refs):
        # height: of each node (the longest path down to a constant); a
        # node's children are lower, so one numpy step evaluates a whole
        # height.
        self.var, self.low, self.high = var, low, high
        self.refs = refs
        self.n_refs = len(var) + 2
        by_height = np.argsort(height, kind="stable")
        cuts = np.flatnonzero(np.diff(height[by_height])) + 1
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
        names = list(self.refs if names is None else names)
        values = self.evaluate_rows(columns, names)
        return {n: values[k] for k, n in enumerate(names)}

    def evaluate_rows(self, columns: np.ndarray, names) -> np.ndarray:
        """:meth:`evaluate`'s values of the roots ``names``, as the rows of
        one bool matrix (unpacked at once)."""
        rows = columns.shape[1]
        idx = np.array([self.refs[n] for n in names], dtype=np.int64)
        if rows < _PACK_ROWS:
            vals = np.empty((self.n_refs, rows), dtype=bool)
            vals[0], vals[1] = False, True
            self._run(columns, vals, _select_bool)
            return vals[idx]
        packed = np.ascontiguousarray(self._words(pack_words(columns), idx))
        bits = np.unpackbits(packed.view(np.uint8), axis=1, bitorder="little")
        return bits[:, :rows].astype(bool)

    def evaluate_words(self, words: np.ndarray, names=None) -> dict:
        """:meth:`evaluate` on packed assignments: ``words`` has one row of
        ``uint64`` per variable, bit ``k`` of word ``w`` being assignment
        ``64 w + k`` (:func:`pack_words`); returns packed values."""
        names = list(self.refs if names is None else names)
        out = self._words(words, np.array([self.refs[n] for n in names], dtype=np.int64))
        return {n: out[k] for k, n in enumerate(names)}

    def _words(self, words, idx):
        """The packed values of references ``idx``, one row each.  The
        values of all nodes on a slice of the words are held at once, so
        the words go in slices of at most ``_EVALUATION_BYTES`` of values."""
        n_words = words.shape[1]
        out = np.empty((len(idx), n_words), dtype=np.uint64)
        step = max(1, _EVALUATION_BYTES // (8 * self.n_refs))
        for w0 in range(0, n_words, step):
            part = words[:, w0:w0 + step]
            vals = np.empty((self.n_refs, part.shape[1]), dtype=np.uint64)
            vals[0], vals[1] = 0, ~np.uint64(0)
            self._run(part, vals, _select_words)
            out[:, w0:w0 + step] = vals[idx]
        return out

    def _run(self, cols, vals, select):
        # vals: one row per reference, 0 and 1 set; filled height by height
        for refs, var, lo, hi in self._heights:
            vals[refs] = select(cols[var], vals[hi], vals[lo])


def _arrays(nodes, index, height):
    """``export_dag`` nodes as numpy arrays (variable column, low, high,
    height); ``height`` lists the heights of the references before
    ``nodes`` (the constants' and an earlier part's) and is extended."""
    missing = {n for n, _, _ in nodes if n not in index}
    if missing:
        raise ValueError(f"support outside the columns: {sorted(missing)}")
    # export_dag lists children first, so one pass finds the heights.
    first = len(height)
    for _, lo, hi in nodes:
        height.append(1 + max(height[lo], height[hi]))
    return (np.array([index[n] for n, _, _ in nodes], dtype=np.int64),
            np.array([lo for _, lo, _ in nodes], dtype=np.int64),
            np.array([hi for _, _, hi in nodes], dtype=np.int64),
            np.array(height[first:], dtype=np.int64))


class SharedDAG:
    """BDDs compiled for batch evaluation from one DAG that grows as they
    are asked for (:class:`~gr1kit.symbolic.backend.DagExport`): BDDs that
    share nodes, as a strategy's output functions of different goals do,
    are read from the BDD package once between them, and each
    :meth:`compile` evaluates only the nodes its roots reach.

    ``columns`` are as :class:`CompiledBDDs`'s, for every BDD compiled; a
    compiled BDD may be evaluated on a prefix of them that holds its
    support (:meth:`compile`'s ``width``).
    """

    def __init__(self, bdd, columns):
        self._export = DagExport(bdd)
        self._index = {name: k for k, name in enumerate(columns)}
        self._columns = list(columns)
        self._height = [0, 0]       # per reference
        empty = np.zeros(0, dtype=np.int64)
        self._dag = (empty, empty, empty, empty)    # var, low, high, height per node
        self._by_height = []

    def compile(self, roots: dict, width: int | None = None) -> CompiledBDDs:
        """``CompiledBDDs(bdd, roots, columns[:width])``, the same values."""
        return self.part(self.add(roots), width)

    def add(self, roots: dict) -> dict:
        """Export ``roots`` (name -> BDD); their references in this DAG,
        for :meth:`part`."""
        refs = self._export.add(roots)
        new = self._export.nodes[len(self._height) - 2:]
        if new:
            self._dag = tuple(np.concatenate([old, part]) for old, part in
                              zip(self._dag, _arrays(new, self._index, self._height)))
            h = self._dag[3]
            by_height = np.argsort(h, kind="stable")
            cuts = np.flatnonzero(np.diff(h[by_height])) + 1
            self._by_height = np.split(by_height, cuts)[::-1]   # highest first
        return refs

    def merging_pays(self, parts) -> bool:
        """Whether evaluating the parts ``[(CompiledBDDs, columns)]`` (made
        by :meth:`part`) as one part of the whole DAG would cost less than
        each apart, by :func:`_evaluation_cost`: a numpy step per height
        and a share of one per node and 64 columns, the whole DAG standing
        for the parts' union (at most that)."""
        apart = sum(_evaluation_cost(len(p._heights), p.n_refs, n) for p, n in parts)
        whole = _evaluation_cost(len(self._by_height), len(self._dag[0]) + 2,
                                 sum(n for _, n in parts))
        return whole < apart

    def part(self, refs: dict, width: int | None = None) -> CompiledBDDs:
        """The BDDs of ``refs`` (name -> reference from :meth:`add`)
        compiled, on the first ``width`` columns (default all)."""
        var, low, high, height = self._dag
        # The nodes the roots reach: marked height by height, from the top.
        keep = np.zeros(len(var) + 2, dtype=bool)
        keep[list(refs.values())] = True
        for k in self._by_height:
            k = k[keep[k + 2]]
            keep[low[k]] = True
            keep[high[k]] = True
        sub = np.flatnonzero(keep[2:])      # in order: children first still
        local = np.zeros(len(var) + 2, dtype=np.int64)
        local[1] = 1
        local[sub + 2] = np.arange(2, len(sub) + 2)
        sub_var = var[sub]
        width = len(self._columns) if width is None else width
        if len(sub) and int(sub_var.max()) >= width:
            outside = sorted({self._columns[c] for c in sub_var.tolist() if c >= width})
            raise ValueError(f"support outside the columns: {outside}")
        return CompiledBDDs._of(sub_var, local[low[sub]], local[high[sub]], height[sub],
                                {name: int(local[r]) for name, r in refs.items()})


def _evaluation_cost(heights: int, nodes: int, columns: int) -> float:
    """:meth:`CompiledBDDs.evaluate`'s cost in numpy steps: one per height,
    and a node on 64 columns (a word) costs ``_NODES_PER_STEP``-th of one."""
    return heights + nodes * max(1, -(-columns // 64)) / _NODES_PER_STEP


#: A height's numpy step (a handful of calls) costs about what that many
#: nodes' share of the element-wise work on one word each does.
_NODES_PER_STEP = 1000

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
