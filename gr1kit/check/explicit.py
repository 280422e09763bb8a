"""Verify an explicit (Mealy) strategy against a specification, with z3.

The obligations (``proofs/README.md`` argues that together they imply that
every admissible run of the strategy satisfies the specification):

1. ``initial``: under ``standard``, for every env valuation ``x`` with
   ``exists y. env_init(x, y)`` some initial state has env part ``x``;
   under ``robotics``, every ``(x, y)`` with env init and sys init is the
   valuation of an initial state.  Both are one z3 query over the formulas.
   Every initial state meeting env init meets sys init (and its ranges).
2. ``safety``: every admissible transition of a reachable state satisfies
   every sys safety conjunct and the sys ranges.
3. ``completeness``: from every reachable state, every env input allowed
   by env safety (and the env ranges) has a successor -- one z3 query per
   distinct (state, successor inputs).
4. ``liveness``: no run on which every env liveness holds infinitely often
   misses a sys liveness forever: per sys goal, a strongly connected
   component (networkx) of the transitions not meeting it in which every
   env liveness labels some transition is a violation, reported as a lasso.
5. ``well-formed``: values in range, at most one successor per input, no
   successor for an input env safety forbids, goal counters as in
   ``docs/formats/strategy.md``.

"Reachable" means: from an initial state that meets env init (a run from
another one is won vacuously), along transitions whose input env safety
allows (others never happen).  Every truth value of a formula on a state
or transition is decided by z3 (:class:`~gr1kit.check.z3_encoding.IntEncoding`),
memoised on the values of the variables the conjunct mentions; a
conjunct that is a conjunction is decided part by part (each part reads
fewer variables, so fewer distinct values) and reported as the whole
conjunct.  The per-transition work is
array code (numpy) over the transitions: z3 decides each distinct
projection once, and arrays map the answers back to the transitions.
"""
from __future__ import annotations

import itertools
import time
from collections import deque

import networkx as nx
import numpy as np
import z3

from ..errors import InputError
from ..logic.ast import Implies, Var, postorder, top_conjuncts
from ._solving import is_sat
from .z3_encoding import Closing, IntEncoding
from .result import (CheckResult, ConjunctRef, ExtraObligations, Failure, Lasso,
                     StateView, conjunct_ref)
from .strategy_io import SEMANTICS, ExplicitStrategy, read_strategy

__all__ = ["verify_strategy", "resolve_semantics", "TruthMemo"]


def resolve_semantics(requested: str | None, written: str | None) -> str:
    """The semantics to check: the requested one, else the written one, else standard.

    Raises
    ------
    InputError
        An unknown semantics name.
    """
    sem = requested or written or "standard"
    if sem not in SEMANTICS:
        raise InputError(f"unknown semantics {sem!r}; expected one of {', '.join(SEMANTICS)}")
    return sem


def verify_strategy(spec, strategy, semantics: str | None = None, *,
                    extra: ExtraObligations | None = None,
                    max_failures: int = 10, progress=None,
                    memo: "TruthMemo | None" = None) -> CheckResult:
    """Check obligations 1-5 for an explicit strategy of ``spec``.

    Parameters
    ----------
    spec : GR1Spec
        The parsed specification (the only thing trusted).
    strategy : dict, str, path or ExplicitStrategy
        A ``gr1kit-strategy`` document (``docs/formats/strategy.md``).
    semantics : {"standard", "robotics"}, optional
        Default: the document's, else ``"standard"``.
    extra : ExtraObligations, optional
        Further initial states and a goal order (re-synthesis).
    max_failures : int
        Failures listed per obligation; the rest are counted in ``omitted``.
    progress : callable, optional
        Called as ``progress(message)`` as each obligation starts.
    memo : TruthMemo, optional
        z3's truth values of formulas on values of their variables and the
        z3 expressions of formulas, kept by the caller across checks (a run
        re-synthesizing many times keeps one): each is a function of the
        formula, its variables and the values alone, so a later check
        reuses what an earlier one decided.

    Returns
    -------
    CheckResult
        ``ok`` iff every obligation holds.  Never raises for a wrong
        strategy; call :meth:`CheckResult.raise_if_failed` for exit code 4.

    Raises
    ------
    SchemaError
        A malformed document (exit code 2).

    Examples
    --------
    >>> from gr1kit.logic import GR1Spec, Variable, make_conjuncts, parse_formula
    >>> spec = GR1Spec(variables=(Variable("a", "env"), Variable("b", "sys")),
    ...                sys_safety=make_conjuncts("sys_safety", [parse_formula("b' <-> a'")]))
    >>> states = [{"id": i, "valuation": {"a": bool(i), "b": bool(i)}, "goal": 0,
    ...            "successors": [0, 1]} for i in (0, 1)]
    >>> doc = {"format": "gr1kit-strategy", "version": 1, "goals": 1,
    ...        "variables": [{"name": "a", "owner": "env", "type": "bool"},
    ...                      {"name": "b", "owner": "sys", "type": "bool"}],
    ...        "initial": [0, 1], "states": states}
    >>> verify_strategy(spec, doc).ok
    True
    """
    strat = strategy if isinstance(strategy, ExplicitStrategy) else read_strategy(strategy, spec)
    sem = resolve_semantics(semantics, strat.semantics)
    checker = _Checker(spec, strat, sem, extra or ExtraObligations(), max_failures,
                       memo if memo is not None else TruthMemo())
    checker.progress = progress
    return checker.run()


class _ConjInfo:
    """A conjunct with its z3 expression and the variable positions it reads.

    The expression and the :class:`Closing` that decides the conjunct on
    values are made when first asked for: a guarded implication's whole
    (:meth:`_Checker._guard`) is seldom decided whole."""

    __slots__ = ("conj", "formula", "names", "cur", "nxt", "key", "pieces", "guard",
                 "_enc", "_memo", "_z3")

    def __init__(self, conj, enc, pos, key, formula=None, memo=None):
        self.conj = conj
        formula = conj.formula if formula is None else formula
        self.formula = formula
        vs = {n for n in postorder(formula) if isinstance(n, Var)}
        self.cur = tuple(sorted(pos[v.name] for v in vs if not v.primed))
        self.nxt = tuple(sorted(pos[v.name] for v in vs if v.primed))
        names = list(pos)
        self.names = tuple([(names[i], False) for i in self.cur]
                           + [(names[i], True) for i in self.nxt])
        self._enc = enc
        self._memo = memo if memo is not None else TruthMemo()
        self._z3 = None
        self.key = key
        self.pieces = None   # for a conjunction: one _ConjInfo per part
        self.guard = None    # for some implications: (antecedent, consequent) infos

    def _encoded(self):
        got = self._z3
        if got is None:
            got = self._z3 = self._memo.encoded(self._enc, self.formula, self.names)
        return got

    @property
    def expr(self):
        """The conjunct's z3 expression."""
        return self._encoded()[0]

    @property
    def truth(self):
        """The conjunct's :class:`Closing`: its truth value on values of ``names``."""
        return self._encoded()[1]


class TruthMemo:
    """What the z3 checker decided and built, kept by a caller across checks.

    A run that re-synthesizes many times checks many strategies of
    specifications that share most of their formulas.  The truth value of
    a formula on values of its variables, and the z3 expression of a
    formula, depend on the formula and on its variables' names and kinds
    alone (z3 constants are named by the variables), not on the strategy or
    the rest of the specification; this memo keeps both.
    """

    def __init__(self):
        self.truths = {}
        self._encoded = {}

    def encoded(self, enc, formula, names):
        """``(z3 expression, Closing)`` of ``formula`` over ``names``."""
        kinds = tuple(enc.variables[n].is_bool for n, _ in names)
        key = (formula, names, kinds)
        got = self._encoded.get(key)
        if got is None:
            got = self._encoded[key] = (enc.formula(formula), Closing(enc, formula, names))
        return got


class _Checker:
    def __init__(self, spec, strat, semantics, extra, max_failures, memo):
        self.memo = memo
        self.spec = spec
        self.s = strat
        self.semantics = semantics
        self.extra = extra
        self.max_failures = max_failures
        self.enc = IntEncoding(spec)
        self.names = strat.names
        self.pos = {n: i for i, n in enumerate(self.names)}
        self.vars = [spec.variable(n) for n in self.names]
        self.env_idx = tuple(i for i, v in enumerate(self.vars) if v.owner == "env")
        self.sys_idx = tuple(i for i, v in enumerate(self.vars) if v.owner == "sys")
        k = 0
        self.parts = {}
        for part in ("env_init", "sys_init", "env_safety", "sys_safety",
                     "env_liveness", "sys_liveness"):
            infos = []
            for c in spec.part(part):
                info = _ConjInfo(c, self.enc, self.pos, k, memo=self.memo)
                k += 1
                pieces = top_conjuncts(c.formula)
                if len(pieces) > 1 and part not in ("env_init", "sys_init"):
                    # Labels of transitions are decided part by part: each part
                    # reads fewer variables (a slugsin section is often one big
                    # conjunction; grid goals are x = a & y = b).
                    info.pieces = []
                    for f in pieces:
                        info.pieces.append(_ConjInfo(c, self.enc, self.pos, k, f, self.memo))
                        k += 1
                if part not in ("env_init", "sys_init"):
                    for piece in info.pieces or (info,):
                        k = self._guard(piece, k)
                infos.append(info)
            self.parts[part] = infos
        self._cache = {}
        self._proj = {}      # positions -> (per-state projection ids, number of ids)
        self._pair = {}      # conjunct key -> {pair code: truth}
        n = len(strat)
        try:
            val = np.array(strat.valuations, dtype=np.int64).reshape(n, len(self.names))
            self.huge = None
        except OverflowError:
            # A value past 64 bits is outside every range: it is kept as
            # the nearest 64-bit one, and marked so, for the masks below;
            # the messages read the document's own values.
            lim = 2**63 - 1
            self.huge = np.array([[not -lim <= x <= lim for x in row]
                                  for row in strat.valuations], dtype=bool).reshape(
                                      n, len(self.names))
            val = np.array([[min(max(x, -lim), lim) for x in row]
                            for row in strat.valuations],
                           dtype=np.int64).reshape(n, len(self.names))
        # The values a variable at a time, each contiguous: a projection
        # gathers whole columns, not a value from every row.
        self.columns = np.ascontiguousarray(val.T)
        lens = np.fromiter((len(x) for x in strat.successors), dtype=np.int64, count=n)
        self.off = np.concatenate(([0], np.cumsum(lens))).astype(np.int64)
        self.src_all = np.repeat(np.arange(n, dtype=np.int64), lens)
        self.dst_all = np.fromiter(itertools.chain.from_iterable(strat.successors),
                                   dtype=np.int64, count=int(lens.sum()))
        self.failures = {o: [] for o in ("initial", "safety", "completeness",
                                         "liveness", "well-formed")}
        self.omitted = 0
        self.queries = 0
        self.timings = []

    def _guard(self, info, k) -> int:
        """Give ``info`` an antecedent and a consequent to decide apart when
        it is an implication whose antecedent reads fewer variables than
        the whole; return the next key.  ``A -> B`` holds on a transition
        where ``A`` does not, and elsewhere where ``B`` does: ``A`` is
        decided once per distinct value of its own variables (a motion
        constraint's ``region = r``: once per region, not once per move of
        the automaton), ``B`` only where ``A`` holds; both by z3."""
        f = info.formula
        if not isinstance(f, Implies):
            return k
        a = _ConjInfo(info.conj, self.enc, self.pos, k, f.left, self.memo)
        if len(a.cur) + len(a.nxt) >= len(info.cur) + len(info.nxt):
            return k
        b = _ConjInfo(info.conj, self.enc, self.pos, k + 1, f.right, self.memo)
        info.guard = (a, b)
        return k + 2

    # ---------------------------------------------------------------- helpers
    def holds(self, info, cur, nxt=None) -> bool:
        """Truth of a conjunct on (cur, nxt) value tuples, decided by z3."""
        ck = tuple(cur[i] for i in info.cur)
        nk = tuple(nxt[i] for i in info.nxt) if info.nxt else ()
        key = (info.key, ck, nk)
        got = self._cache.get(key)
        if got is None:
            # The caller's memo outlives this check (the explorer keeps one
            # per run): a formula's truth on values is the formula's, whatever
            # the strategy or the specification around it.
            truths = self.memo.truths
            mkey = (info.formula, info.names, ck + nk)
            got = truths.get(mkey)
            if got is None:
                got = truths[mkey] = info.truth(ck + nk)
            self._cache[key] = got
        return got

    def proj(self, positions):
        """Per state, a small int naming its values at ``positions``; and how many."""
        got = self._proj.get(positions)
        if got is None:
            n = len(self.s)
            if not positions or n == 0:
                got = (np.zeros(n, dtype=np.int64), 1)
            else:
                got = _row_ids(self.columns[list(positions)].T)
            self._proj[positions] = got
        return got

    def _codes(self, info, src, dst):
        cur, _ = self.proj(info.cur)
        nxt, n_nxt = self.proj(info.nxt)
        return cur[src] * n_nxt + nxt[dst]

    def edge_truth(self, info, src, dst) -> np.ndarray:
        """:meth:`holds` on the transitions ``src[k] -> dst[k]``, as a Boolean array.

        Transitions with equal values on the variables the conjunct reads
        share one entry, so each distinct pair is decided by z3 once.
        """
        if len(src) == 0:
            return np.zeros(0, dtype=bool)
        if info.pieces is not None:
            return self._all_true(info.pieces, src, dst)
        if info.guard is not None:
            a, b = info.guard
            out = ~self.edge_truth(a, src, dst)
            idx = np.flatnonzero(~out)
            if len(idx):
                out[idx] = self.edge_truth(b, src[idx], dst[idx])
            return out
        codes = self._codes(info, src, dst)
        memo = self._pair.setdefault(info.key, {})
        vals = self.s.valuations

        def decide(c, e):
            got = memo.get(c)
            if got is None:
                got = memo[c] = self.holds(info, vals[int(src[e])], vals[int(dst[e])])
            return got

        space = self.proj(info.cur)[1] * self.proj(info.nxt)[1]
        if space <= _DENSE:
            # A table over every (cur id, nxt id) code: no sorting.
            where = np.full(space, -1, dtype=np.int64)
            where[codes] = np.arange(len(codes), dtype=np.int64)
            table = np.zeros(space, dtype=bool)
            for c in np.flatnonzero(where >= 0).tolist():
                table[c] = decide(c, where[c])
            return table[codes]
        uniq, first, inv = np.unique(codes, return_index=True, return_inverse=True)
        truth = np.empty(len(uniq), dtype=bool)
        for k, (c, e) in enumerate(zip(uniq.tolist(), first.tolist())):
            truth[k] = decide(c, e)
        return truth[inv.reshape(-1)]

    def all_hold(self, part, src, dst) -> np.ndarray:
        """Per transition: every conjunct of ``part`` holds."""
        return self._all_true(self.parts[part], src, dst)

    def _all_true(self, infos, src, dst) -> np.ndarray:
        """Per transition: every one of ``infos`` holds (each decided only
        where the earlier ones held)."""
        ok = np.ones(len(src), dtype=bool)
        for info in infos:
            idx = np.flatnonzero(ok)
            if len(idx) == 0:
                break
            if len(idx) == len(ok):       # nothing failed yet: no gather needed
                ok &= self.edge_truth(info, src, dst)
            else:
                ok[idx[~self.edge_truth(info, src[idx], dst[idx])]] = False
        return ok

    def holds_qt(self, info, q, t) -> bool:
        """:meth:`holds` on the transition from state ``q`` to state ``t`` (memoised)."""
        return bool(self.edge_truth(info, np.array([q]), np.array([t]))[0])

    def violated_qt(self, part, q, t) -> list:
        return [i for i in self.parts[part] if not self.holds_qt(i, q, t)]

    def out_of_range_mask(self, idx) -> np.ndarray:
        """Per state: some variable at positions ``idx`` is out of its range."""
        bad = np.zeros(len(self.s), dtype=bool)
        for i in idx:
            v = self.vars[i]
            if not v.is_bool:
                col = self.columns[i]
                bad |= (col < v.lo) | (col > v.hi)
                if self.huge is not None:
                    bad |= self.huge[:, i]
        return bad

    def edges_from(self, states) -> np.ndarray:
        """Indices (into the transition arrays) of every transition from ``states``."""
        starts = self.off[states]
        lens = self.off[states + 1] - starts
        total = int(lens.sum())
        if total == 0:
            return np.zeros(0, dtype=np.int64)
        return np.arange(total, dtype=np.int64) + np.repeat(starts - (np.cumsum(lens) - lens),
                                                            lens)

    def violated(self, part, cur, nxt=None) -> list:
        return [i for i in self.parts[part] if not self.holds(i, cur, nxt)]

    def out_of_range(self, val, idx) -> list:
        bad = []
        for i in idx:
            v = self.vars[i]
            if not v.is_bool and not (v.lo <= val[i] <= v.hi):
                bad.append(f"{v.name}={val[i]} is outside {v.lo}..{v.hi}")
        return bad

    def view(self, q) -> StateView:
        return StateView(self.s.ids[q], self.s.goal[q],
                         tuple(zip(self.names, self.s.valuations[q])))

    def env_input(self, val) -> tuple:
        return tuple((self.names[i], val[i]) for i in self.env_idx)

    def fail(self, obligation, message, states=(), input=None, lasso=None, conjuncts=()):
        bucket = self.failures[obligation]
        if len(bucket) >= self.max_failures:
            self.omitted += 1
            return
        bucket.append(Failure(obligation, message, tuple(states), input, lasso,
                              tuple(conjunct_ref(i.conj) if not isinstance(i, ConjunctRef)
                                    else i for i in conjuncts)))

    def room(self, obligation) -> int:
        """How many more failures of ``obligation`` will be listed."""
        return max(0, self.max_failures - len(self.failures[obligation]))

    progress = None

    def timed(self, name, fn):
        if self.progress is not None:
            self.progress(f"verifying {len(self.s)} states: {name}")
        t = time.perf_counter()
        out = fn()
        self.timings.append((name, time.perf_counter() - t))
        return out

    def goal_formula(self, goal: int):
        """The sys liveness conjunct of strategy goal ``goal`` (None: ``true``)."""
        lives = self.parts["sys_liveness"]
        if not lives:
            return None
        order = self.extra.goal_order
        return lives[order[goal]] if order is not None else lives[goal]

    # ----------------------------------------------------------------- phases
    def run(self) -> CheckResult:
        live = self.timed("initial", self.check_initial)
        reach, src, dst = self.timed("reachability", lambda: self.explore(live))
        self.timed("safety", lambda: self.check_transitions(reach, src, dst))
        self.timed("completeness", lambda: self.check_completeness(reach))
        self.timed("liveness", lambda: self.check_liveness(live, src, dst))
        failures = tuple(f for o in self.failures.values() for f in o)
        n_edges = len(src)
        stats = (("states", len(self.s)), ("reachable", int(np.count_nonzero(reach))),
                 ("transitions", n_edges), ("z3 queries", self.queries),
                 ("z3 evaluations", len(self._cache)))
        return CheckResult(ok=not failures and not self.omitted, kind="strategy",
                           semantics=self.semantics, failures=failures,
                           omitted=self.omitted,
                           checked=("initial", "safety", "completeness", "liveness",
                                    "well-formed"),
                           stats=stats, timings=tuple(self.timings))

    def check_initial(self) -> list:
        """Obligation 1, and goal 0 of initial states; return the live initial states."""
        s, enc = self.s, self.enc
        live = []
        for q in dict.fromkeys(s.initial):
            val = s.valuations[q]
            if self.out_of_range(val, self.env_idx) or self.violated("env_init", val):
                continue  # env init fails: the run is won vacuously
            live.append(q)
            bad = self.out_of_range(val, self.sys_idx)
            if bad:
                self.fail("initial", "initial state has a system value out of range: "
                          + "; ".join(bad), [self.view(q)])
            viol = self.violated("sys_init", val)
            if viol:
                self.fail("initial", "initial state meets env init but violates sys init",
                          [self.view(q)], conjuncts=viol)
            if s.goal[q] != 0:
                self.fail("well-formed", f"initial state has goal {s.goal[q]}, not 0",
                          [self.view(q)])
        for k, want in enumerate(self.extra.initial):
            row = tuple(want[n] for n in self.names)
            hits = [q for q in s.initial if _same(s.valuations[q], row)]
            if not hits:
                self.fail("initial", "required initial state (extra obligation"
                          f" {k}) is not an initial state of the strategy",
                          [StateView(None, None, tuple(zip(self.names, row)))])
            for q in hits:
                if q not in live:
                    live.append(q)
        # Coverage, decided by z3 over the formulas.
        solver = z3.Solver()
        solver.add(enc.types())
        solver.add(*[i.expr for i in self.parts["env_init"]])
        idx = self.env_idx
        if self.semantics == "robotics":
            solver.add(*[i.expr for i in self.parts["sys_init"]])
            idx = tuple(range(len(self.names)))
        for q in s.initial:
            val = s.valuations[q]
            solver.add(z3.Not(_conj([enc.var(self.names[i]) == enc.value(self.names[i], val[i])
                                     for i in idx])))
        self.queries += 1
        if is_sat(solver):
            m = solver.model()
            row = [_model_value(m, enc.var(n), self.vars[i]) for i, n in enumerate(self.names)]
            shown = tuple((self.names[i], row[i]) for i in idx)
            if self.semantics == "robotics":
                self.fail("initial", "a valuation meeting env init and sys init is not an"
                          " initial state (robotics semantics)",
                          [StateView(None, None, shown)],
                          conjuncts=self.parts["env_init"] + self.parts["sys_init"])
            else:
                self.fail("initial", "an env valuation allowed by env init has no initial"
                          " state (standard semantics)", [],
                          input=shown, conjuncts=self.parts["env_init"])
        return live

    def explore(self, live):
        """Reachable states and their admissible transitions (well-formedness of inputs).

        Returns ``(reach, src, dst)``: a Boolean array over states, and the
        admissible transitions of reachable states as two index arrays
        (sorted by source).
        """
        s = self.s
        n = len(s)
        src_all, dst_all = self.src_all, self.dst_all
        env_bad = self.out_of_range_mask(self.env_idx)
        adm = ~env_bad[dst_all]
        idx = np.flatnonzero(adm)
        adm[idx[~self.all_hold("env_safety", src_all[idx], dst_all[idx])]] = False
        reach = np.zeros(n, dtype=bool)
        frontier = np.unique(np.array(live, dtype=np.int64))
        reach[frontier] = True
        while len(frontier):
            es = self.edges_from(frontier)
            new = np.zeros(n, dtype=bool)
            new[dst_all[es[adm[es]]]] = True
            new &= ~reach
            reach |= new
            frontier = np.flatnonzero(new)
        from_reach = reach[src_all]

        def inadmissible(e):
            q, t = int(src_all[e]), int(dst_all[e])
            nval = s.valuations[t]
            bad = self.out_of_range(nval, self.env_idx)
            viol = [] if bad else self.violated_qt("env_safety", q, t)
            why = "; ".join(bad) if bad else "env safety forbids this input"
            return (f"successor for an input the environment cannot give ({why})",
                    [self.view(q), self.view(t)], self.env_input(nval), None, viol)
        self.report("well-formed", from_reach & ~adm, inadmissible)
        keep = from_reach & adm
        return reach, src_all[keep], dst_all[keep]

    def report(self, obligation, mask, make) -> None:
        """``make(k)`` -> fail() arguments, for the first listed ``k`` with ``mask[k]``;
        the others are counted as omitted."""
        hits = np.flatnonzero(mask)
        room = self.room(obligation)
        for k in hits[:room].tolist():
            self.fail(obligation, *make(k))
        self.omitted += max(0, len(hits) - room)

    def check_transitions(self, reach, src, dst) -> None:
        """Obligation 2 and the well-formedness of states and goal counters."""
        s = self.s
        n_goals = max(1, len(self.parts["sys_liveness"]))
        order = self.extra.goal_order
        if order is not None and sorted(order) != list(range(len(self.parts["sys_liveness"]))):
            raise InputError(f"goal order {list(order)} is not a permutation of the"
                             f" {len(self.parts['sys_liveness'])} sys liveness goals")
        counters = s.goals == n_goals
        if not counters:
            self.fail("well-formed", f"strategy has {s.goals} goals, the specification"
                      f" {n_goals} (max(1, number of sys liveness conjuncts))")
        states = np.flatnonzero(reach)
        goal = np.array(s.goal, dtype=np.int64)
        oob = self.out_of_range_mask(range(len(self.names)))
        self.report("well-formed", oob[states], lambda k: (
            "value out of range: " + "; ".join(self.out_of_range(s.valuations[states[k]],
                                                                 range(len(self.names)))),
            [self.view(int(states[k]))]))
        goal_ok = np.zeros(len(s), dtype=bool)
        if counters:
            goal_ok = (goal >= 0) & (goal < n_goals)
            self.report("well-formed", ~goal_ok[states], lambda k: (
                f"goal {s.goal[states[k]]} is not in 0..{n_goals - 1}",
                [self.view(int(states[k]))]))
        # At most one successor per input: sort the transitions by (source, input).
        env_id, n_env = self.proj(self.env_idx)
        key = src * n_env + env_id[dst]
        order_ = np.argsort(key, kind="stable")
        dup = np.zeros(len(src), dtype=bool)
        firsts = np.empty(len(src), dtype=np.int64)
        if len(src):
            same = key[order_][1:] == key[order_][:-1]
            dup[order_[1:][same]] = True
            group_start = np.maximum.accumulate(np.where(
                np.concatenate(([True], ~same)), np.arange(len(src)), 0))
            firsts[order_] = order_[group_start]
        self.report("well-formed", dup, lambda k: (
            "two successors for the same env input",
            [self.view(int(src[k])), self.view(int(dst[firsts[k]])), self.view(int(dst[k]))],
            self.env_input(s.valuations[int(dst[k])])))
        sys_oob = self.out_of_range_mask(self.sys_idx)
        self.report("safety", sys_oob[dst], lambda k: (
            "the system answers with a value out of range: "
            + "; ".join(self.out_of_range(s.valuations[int(dst[k])], self.sys_idx)),
            [self.view(int(src[k])), self.view(int(dst[k]))],
            self.env_input(s.valuations[int(dst[k])])))
        safe = self.all_hold("sys_safety", src, dst)
        self.report("safety", ~safe, lambda k: (
            "transition violates sys safety", [self.view(int(src[k])), self.view(int(dst[k]))],
            self.env_input(s.valuations[int(dst[k])]), None,
            self.violated_qt("sys_safety", int(src[k]), int(dst[k]))))
        if not counters:
            return
        g = goal[src]
        want = np.full(len(src), -1, dtype=np.int64)
        met = np.zeros(len(src), dtype=bool)
        for j in range(n_goals):
            sel = np.flatnonzero(goal_ok[src] & (g == j))
            info = self.goal_formula(j)
            m = (np.ones(len(sel), dtype=bool) if info is None
                 else self.edge_truth(info, src[sel], dst[sel]))
            met[sel] = m
            want[sel] = np.where(m, (j + 1) % n_goals, j)
        wrong = goal_ok[src] & (goal[dst] != want)

        def counter(k):
            j = int(g[k])
            info = self.goal_formula(j)
            what = f"goal {j} is met" if met[k] else f"goal {j} is not met"
            return (f"goal counter: on this transition {what}, so the successor's goal"
                    f" must be {want[k]}, not {s.goal[int(dst[k])]}",
                    [self.view(int(src[k])), self.view(int(dst[k]))], None, None,
                    [info] if info is not None else [])
        self.report("well-formed", wrong, counter)

    def check_completeness(self, reach) -> None:
        """Obligation 3: z3 looks for an allowed env input without successor."""
        s, enc = self.s, self.enc
        safety = self.parts["env_safety"]
        solver = z3.Solver()
        solver.add(enc.types("env", primed=True))
        solver.add(*[i.expr for i in safety])
        cur_idx = tuple(sorted({i for info in safety for i in info.cur}))
        cur_id, _ = self.proj(cur_idx)
        env_id, _ = self.proj(self.env_idx)
        blocked = {}     # env input id -> "x' is not this input"
        done = set()
        for q in np.flatnonzero(reach).tolist():
            ids = env_id[self.dst_all[self.off[q]:self.off[q + 1]]]
            key = (int(cur_id[q]), frozenset(ids.tolist()))
            if key in done:
                continue
            done.add(key)
            val = s.valuations[q]
            # The state and the covered inputs are assumptions, not assertions,
            # so the solver keeps what it learnt about env safety between states.
            assume = [enc.var(self.names[i]) == enc.value(self.names[i], val[i])
                      for i in cur_idx]
            for k in key[1]:
                lit = blocked.get(k)
                if lit is None:
                    t = int(self.dst_all[self.off[q] + int(np.flatnonzero(ids == k)[0])])
                    inp = s.valuations[t]
                    lit = blocked[k] = z3.Not(_conj([enc.var(self.names[i], True)
                                                     == enc.value(self.names[i], inp[i])
                                                     for i in self.env_idx]))
                assume.append(lit)
            self.queries += 1
            if is_sat(solver, *assume):
                m = solver.model()
                shown = tuple((self.names[i], _model_value(m, enc.var(self.names[i], True),
                                                           self.vars[i]))
                              for i in self.env_idx)
                self.fail("completeness", "an env input allowed by env safety has no"
                          " successor", [self.view(q)], input=shown, conjuncts=safety)

    def check_liveness(self, live, src, dst) -> None:
        """Obligation 4: a fair SCC avoiding a sys goal is a counterexample."""
        goals = self.parts["sys_liveness"]
        assumptions = self.parts["env_liveness"]
        if not goals:
            return
        n = len(self.s)
        for goal in goals:
            miss = np.flatnonzero(~self.edge_truth(goal, src, dst))
            # Only transitions on a cycle can be inner to a component.
            miss = miss[_on_cycles(src[miss], dst[miss], n)]
            bs, bd = src[miss], dst[miss]
            comp, n_comps = _components(bs, bd, n)
            inner = np.flatnonzero((comp[bs] == comp[bd]) & (comp[bs] >= 0))
            if len(inner) == 0:
                continue
            ic = comp[bs[inner]]
            # Per env liveness, the components with an inner transition meeting it.
            fair = np.zeros(n_comps, dtype=bool)
            fair[ic] = True
            hits = []
            for a in assumptions:
                ok = self.edge_truth(a, bs[inner], bd[inner])
                has = np.zeros(n_comps, dtype=bool)
                has[ic[ok]] = True
                fair &= has
                hits.append(ok)
            found = np.flatnonzero(fair)
            if len(found) == 0:
                continue
            k = int(found[0])
            mine = ic == k
            if hits:
                chosen = [(int(bs[inner][e]), int(bd[inner][e]))
                          for e in (int(np.flatnonzero(mine & ok)[0]) for ok in hits)]
            else:
                e = int(np.flatnonzero(mine)[0])
                chosen = [(int(bs[inner][e]), int(bd[inner][e]))]
            inside = nx.DiGraph()
            inside.add_edges_from(zip(bs[inner][mine].tolist(), bd[inner][mine].tolist()))
            lasso = self.lasso(live, src, dst, inside, chosen)
            self.fail("liveness", f"a run on which every env liveness holds infinitely"
                      f" often but sys liveness {goal.conj.id} never holds again",
                      lasso=lasso, conjuncts=[goal] + list(assumptions))

    def lasso(self, live, src, dst, comp_graph, chosen) -> Lasso:
        """Stem from an initial state to the component; a cycle through ``chosen``."""
        start = chosen[0][0]
        succ = {}
        for q, t in zip(src.tolist(), dst.tolist()):
            succ.setdefault(q, []).append(t)
        parent = {q: None for q in live}
        todo = deque(live)
        while todo:
            q = todo.popleft()
            if q == start:
                break
            for t in succ.get(q, ()):
                if t not in parent:
                    parent[t] = q
                    todo.append(t)
        stem = []
        q = start
        while q is not None:
            stem.append(q)
            q = parent[q]
        stem.reverse()
        stem.pop()  # the cycle starts at `start`
        cycle = [start]
        here = start
        for a, b in chosen:
            path = nx.shortest_path(comp_graph, here, a)
            cycle.extend(path[1:])
            cycle.append(b)
            here = b
        if here == start and len(cycle) > 1:
            cycle.pop()  # the last chosen transition closes the cycle
        back = nx.shortest_path(comp_graph, here, start)
        cycle.extend(back[1:-1])
        return Lasso(tuple(self.view(q) for q in stem), tuple(self.view(q) for q in cycle))


def _components(src: np.ndarray, dst: np.ndarray, n: int):
    """The strongly connected components of the graph of the transitions
    ``src[k] -> dst[k]`` (states below ``n``): per state its component's
    number (-1 for a state on no transition), and the number of
    components.  Tarjan's algorithm without recursion, over the successor
    lists in one array (CSR): no graph object is built, which took networkx
    longer than the components themselves on a map's automaton."""
    order = np.argsort(src, kind="stable")
    succ = dst[order].tolist()
    first = np.searchsorted(src[order], np.arange(n + 1)).tolist()
    index = [-1] * n        # discovery order
    low = [0] * n           # least discovery order reachable on the stack
    on_stack = [False] * n
    comp = [-1] * n
    stack, count, n_comps = [], 0, 0
    for root in np.unique(np.concatenate([src, dst])).tolist():
        if index[root] >= 0:
            continue
        index[root] = low[root] = count
        count += 1
        stack.append(root)
        on_stack[root] = True
        calls = [[root, first[root]]]      # (state, its next successor's position)
        while calls:
            top = calls[-1]
            v, i = top
            if i < first[v + 1]:
                top[1] = i + 1
                w = succ[i]
                if index[w] < 0:
                    index[w] = low[w] = count
                    count += 1
                    stack.append(w)
                    on_stack[w] = True
                    calls.append([w, first[w]])
                elif on_stack[w] and index[w] < low[v]:
                    low[v] = index[w]
                continue
            calls.pop()
            if calls and low[v] < low[calls[-1][0]]:
                low[calls[-1][0]] = low[v]
            if low[v] == index[v]:
                while True:
                    w = stack.pop()
                    on_stack[w] = False
                    comp[w] = n_comps
                    if w == v:
                        break
                n_comps += 1
    return np.array(comp, dtype=np.int64), n_comps


_DENSE = 1 << 22
"""Projection code spaces up to this size are looked up in a dense table."""


def _on_cycles(src: np.ndarray, dst: np.ndarray, n: int) -> np.ndarray:
    """A mask of the transitions ``src[k] -> dst[k]`` (states below ``n``)
    left when states without an incoming or without an outgoing transition
    are taken away, with their transitions, round by round: every
    transition on a cycle is left, the strongly connected components'
    inner ones among them.  A round is a sweep of numpy over the
    transitions left, some hundred times cheaper per transition than
    putting it in a networkx graph; the rounds stop when one takes away
    none, or fewer than a 64th of those it swept (a long path loses a state
    at each end per round), so that all the rounds together sweep at most
    about 64 times the transitions given."""
    keep = np.ones(len(src), dtype=bool)
    while True:
        s, d = src[keep], dst[keep]
        has_in = np.bincount(d, minlength=n) > 0
        has_out = np.bincount(s, minlength=n) > 0
        gone = ~(has_in[s] & has_out[d])
        removed = int(np.count_nonzero(gone))
        keep[np.flatnonzero(keep)[gone]] = False
        if removed * 64 <= len(s):
            return keep


def _row_ids(rows: np.ndarray):
    """``(ids, count)``: per row of the integer array ``rows``, a number in
    ``0..count-1``, equal for equal rows and different for different ones.

    Columns are folded in one at a time as mixed-radix digits (``id *
    size + digit``), and the ids renumbered densely (a one-dimensional
    ``np.unique``) before a product could overflow: exact, and much faster
    than ``np.unique(rows, axis=0)``, which sorts rows as opaque records.
    """
    n = rows.shape[0]
    ids = np.zeros(n, dtype=np.int64)
    count = 1
    for col in rows.T:
        low = int(col.min())
        size = int(col.max()) - low + 1
        if size > n:
            # Fewer values than the span: the column's values numbered
            # densely first, so that no digit or product passes 64 bits.
            _, col = np.unique(col, return_inverse=True)
            col = col.reshape(-1).astype(np.int64)
            low, size = 0, int(col.max()) + 1
        if count * size >= 1 << 62:
            _, ids = np.unique(ids, return_inverse=True)
            ids = ids.reshape(-1).astype(np.int64)
            count = int(ids.max()) + 1
        ids = ids * size + (col.astype(np.int64) - low)
        count *= size
    _, ids = np.unique(ids, return_inverse=True)
    ids = ids.reshape(-1).astype(np.int64)
    return ids, int(ids.max()) + 1


def _conj(items):
    return z3.And(*items) if items else z3.BoolVal(True)


def _same(a, b) -> bool:
    return all(type(x) is type(y) and x == y for x, y in zip(a, b))


def _model_value(model, const, variable):
    val = model.eval(const, model_completion=True)
    if variable.is_bool:
        return bool(z3.is_true(val))
    return val.as_long()
