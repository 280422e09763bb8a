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
or transition is decided by z3 (:class:`~gr1kit.check.encode.IntEncoding`),
memoised on the values of the variables the conjunct mentions.
"""
from __future__ import annotations

import time
from collections import deque

import networkx as nx
import z3

from ..errors import InputError
from ..logic.ast import Var, postorder
from .encode import IntEncoding
from .result import (CheckResult, ConjunctRef, ExtraObligations, Failure, Lasso,
                     StateView, conjunct_ref)
from .strategy_io import SEMANTICS, ExplicitStrategy, read_strategy

__all__ = ["verify_strategy", "resolve_semantics"]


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
                    max_failures: int = 10) -> CheckResult:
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
    return _Checker(spec, strat, sem, extra or ExtraObligations(), max_failures).run()


class _ConjInfo:
    """A conjunct with its z3 expression and the variable positions it reads."""

    __slots__ = ("conj", "expr", "cur", "nxt", "cur_consts", "nxt_consts", "key")

    def __init__(self, conj, enc, pos, key):
        self.conj = conj
        self.expr = enc.formula(conj.formula)
        vs = {n for n in postorder(conj.formula) if isinstance(n, Var)}
        self.cur = tuple(sorted(pos[v.name] for v in vs if not v.primed))
        self.nxt = tuple(sorted(pos[v.name] for v in vs if v.primed))
        names = list(pos)
        self.cur_consts = [enc.var(names[i], False) for i in self.cur]
        self.nxt_consts = [enc.var(names[i], True) for i in self.nxt]
        self.key = key


class _Checker:
    def __init__(self, spec, strat, semantics, extra, max_failures):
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
                infos.append(_ConjInfo(c, self.enc, self.pos, k))
                k += 1
            self.parts[part] = infos
        self._cache = {}
        self._proj = {}      # conjunct key -> (ids of cur projections, of nxt projections)
        self._pair = {}      # conjunct key -> {(cur id, nxt id): truth}
        self._env_key = None
        self.failures = {o: [] for o in ("initial", "safety", "completeness",
                                         "liveness", "well-formed")}
        self.omitted = 0
        self.queries = 0
        self.timings = []

    # ---------------------------------------------------------------- helpers
    def holds(self, info, cur, nxt=None) -> bool:
        """Truth of a conjunct on (cur, nxt) value tuples, decided by z3."""
        ck = tuple(cur[i] for i in info.cur)
        nk = tuple(nxt[i] for i in info.nxt) if info.nxt else ()
        key = (info.key, ck, nk)
        got = self._cache.get(key)
        if got is None:
            pairs = [(c, self.enc.value(self.names[i], cur[i]))
                     for c, i in zip(info.cur_consts, info.cur)]
            pairs += [(c, self.enc.value(self.names[i], nxt[i]))
                      for c, i in zip(info.nxt_consts, info.nxt)]
            e = z3.substitute(info.expr, *pairs) if pairs else info.expr
            e = z3.simplify(e)
            if z3.is_true(e):
                got = True
            elif z3.is_false(e):
                got = False
            else:  # pragma: no cover - every variable was substituted
                raise AssertionError(f"{info.conj.id} not closed: {e}")
            self._cache[key] = got
        return got

    def _ids(self, positions):
        """Per state, a small int naming its values at ``positions``."""
        table, out = {}, []
        for val in self.s.valuations:
            k = tuple(val[i] for i in positions)
            got = table.get(k)
            if got is None:
                got = table[k] = len(table)
            out.append(got)
        return out

    def holds_qt(self, info, q, t) -> bool:
        """:meth:`holds` on the transition from state ``q`` to state ``t`` (memoised).

        States with equal values on the variables the conjunct reads share
        one entry, so each distinct pair is decided by z3 once.
        """
        proj = self._proj.get(info.key)
        if proj is None:
            proj = self._proj[info.key] = (self._ids(info.cur), self._ids(info.nxt))
            self._pair[info.key] = {}
        memo = self._pair[info.key]
        k = (proj[0][q], proj[1][t])
        got = memo.get(k)
        if got is None:
            vals = self.s.valuations
            got = memo[k] = self.holds(info, vals[q], vals[t])
        return got

    def violated_qt(self, part, q, t) -> list:
        return [i for i in self.parts[part] if not self.holds_qt(i, q, t)]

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

    def timed(self, name, fn):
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
        reach, edges = self.timed("reachability", lambda: self.explore(live))
        self.timed("safety", lambda: self.check_transitions(reach, edges))
        self.timed("completeness", lambda: self.check_completeness(reach))
        self.timed("liveness", lambda: self.check_liveness(live, reach, edges))
        failures = tuple(f for o in self.failures.values() for f in o)
        n_edges = sum(len(v) for v in edges.values())
        stats = (("states", len(self.s)), ("reachable", len(reach)),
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
        if solver.check() == z3.sat:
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
        """Reachable states and their admissible successors (well-formedness of inputs)."""
        s = self.s
        seen = set(live)
        todo = deque(live)
        edges = {}
        env_bad = [None] * len(s.valuations)
        while todo:
            q = todo.popleft()
            val = s.valuations[q]
            ok = []
            for t in s.successors[q]:
                nval = s.valuations[t]
                bad = env_bad[t]
                if bad is None:
                    bad = env_bad[t] = self.out_of_range(nval, self.env_idx)
                viol = [] if bad else self.violated_qt("env_safety", q, t)
                if bad or viol:
                    why = "; ".join(bad) if bad else "env safety forbids this input"
                    self.fail("well-formed", f"successor for an input the environment cannot"
                              f" give ({why})", [self.view(q), self.view(t)],
                              input=self.env_input(nval), conjuncts=viol)
                    continue
                ok.append(t)
                if t not in seen:
                    seen.add(t)
                    todo.append(t)
            edges[q] = ok
        return seen, edges

    def check_transitions(self, reach, edges) -> None:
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
        sys_bad = [None] * len(s.valuations)
        env_key = self.env_keys()
        for q in sorted(reach):
            val = s.valuations[q]
            bad = self.out_of_range(val, range(len(self.names)))
            if bad:
                self.fail("well-formed", "value out of range: " + "; ".join(bad),
                          [self.view(q)])
            g = s.goal[q]
            goal_ok = counters and 0 <= g < n_goals
            if counters and not goal_ok:
                self.fail("well-formed", f"goal {g} is not in 0..{n_goals - 1}", [self.view(q)])
            inputs = {}
            for t in edges[q]:
                nval = s.valuations[t]
                key = env_key[t]
                if key in inputs:
                    self.fail("well-formed", "two successors for the same env input",
                              [self.view(q), self.view(inputs[key]), self.view(t)],
                              input=self.env_input(nval))
                else:
                    inputs[key] = t
                bad = sys_bad[t]
                if bad is None:
                    bad = sys_bad[t] = self.out_of_range(nval, self.sys_idx)
                if bad:
                    self.fail("safety", "the system answers with a value out of range: "
                              + "; ".join(bad), [self.view(q), self.view(t)],
                              input=self.env_input(nval))
                viol = self.violated_qt("sys_safety", q, t)
                if viol:
                    self.fail("safety", "transition violates sys safety",
                              [self.view(q), self.view(t)], input=self.env_input(nval),
                              conjuncts=viol)
                if goal_ok:
                    info = self.goal_formula(g)
                    met = info is None or self.holds_qt(info, q, t)
                    want = (g + 1) % n_goals if met else g
                    if s.goal[t] != want:
                        what = (f"goal {g} is met" if met else f"goal {g} is not met")
                        self.fail("well-formed", f"goal counter: on this transition {what},"
                                  f" so the successor's goal must be {want}, not {s.goal[t]}",
                                  [self.view(q), self.view(t)],
                                  conjuncts=[info] if info is not None else [])

    def env_keys(self) -> list:
        """Per state, the tuple of its env values (its input)."""
        if self._env_key is None:
            self._env_key = [tuple(val[i] for i in self.env_idx) for val in self.s.valuations]
        return self._env_key

    def check_completeness(self, reach) -> None:
        """Obligation 3: z3 looks for an allowed env input without successor."""
        s, enc = self.s, self.enc
        safety = self.parts["env_safety"]
        solver = z3.Solver()
        solver.add(enc.types("env", primed=True))
        solver.add(*[i.expr for i in safety])
        cur_idx = sorted({i for info in safety for i in info.cur})
        env_key = self.env_keys()
        done = set()
        for q in sorted(reach):
            val = s.valuations[q]
            succ_inputs = frozenset([env_key[t] for t in s.successors[q]])
            key = (tuple(val[i] for i in cur_idx), succ_inputs)
            if key in done:
                continue
            done.add(key)
            # The state and the covered inputs are assumptions, not assertions,
            # so the solver keeps what it learnt about env safety between states.
            assume = [enc.var(self.names[i]) == enc.value(self.names[i], val[i])
                      for i in cur_idx]
            assume += [z3.Not(_conj([enc.var(self.names[i], True)
                                     == enc.value(self.names[i], x)
                                     for i, x in zip(self.env_idx, inp)]))
                       for inp in succ_inputs]
            self.queries += 1
            if solver.check(*assume) == z3.sat:
                m = solver.model()
                shown = tuple((self.names[i], _model_value(m, enc.var(self.names[i], True),
                                                           self.vars[i]))
                              for i in self.env_idx)
                self.fail("completeness", "an env input allowed by env safety has no"
                          " successor", [self.view(q)], input=shown, conjuncts=safety)

    def check_liveness(self, live, reach, edges) -> None:
        """Obligation 4: a fair SCC avoiding a sys goal is a counterexample."""
        s = self.s
        goals = self.parts["sys_liveness"]
        assumptions = self.parts["env_liveness"]
        if not goals:
            return
        graph = nx.DiGraph()
        graph.add_nodes_from(reach)
        graph.add_edges_from((q, t) for q in reach for t in edges[q])
        for goal in goals:
            bad = nx.DiGraph()
            bad.add_edges_from((u, v) for u, v in graph.edges
                               if not self.holds_qt(goal, u, v))
            comp_of = {}
            comps = list(nx.strongly_connected_components(bad))
            for k, comp in enumerate(comps):
                for u in comp:
                    comp_of[u] = k
            inner = {}
            for u, v in bad.edges:
                if comp_of[u] == comp_of[v]:
                    inner.setdefault(comp_of[u], []).append((u, v))
            for k, es in inner.items():
                chosen = []
                for a in assumptions:
                    hit = next((e for e in es if self.holds_qt(a, e[0], e[1])), None)
                    if hit is None:
                        break
                    chosen.append(hit)
                else:
                    if not chosen:
                        chosen = [es[0]]
                    lasso = self.lasso(live, graph, bad.subgraph(comps[k]), chosen)
                    self.fail("liveness", f"a run on which every env liveness holds infinitely"
                              f" often but sys liveness {goal.conj.id} never holds again",
                              lasso=lasso, conjuncts=[goal] + list(assumptions))
                    break

    def lasso(self, live, graph, comp_graph, chosen) -> Lasso:
        """Stem from an initial state to the component; a cycle through ``chosen``."""
        start = chosen[0][0]
        parent = {q: None for q in live}
        todo = deque(live)
        while todo:
            q = todo.popleft()
            if q == start:
                break
            for t in graph.successors(q):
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


def _conj(items):
    return z3.And(*items) if items else z3.BoolVal(True)


def _same(a, b) -> bool:
    return all(type(x) is type(y) and x == y for x, y in zip(a, b))


def _model_value(model, const, variable):
    val = model.eval(const, model_completion=True)
    if variable.is_bool:
        return bool(z3.is_true(val))
    return val.as_long()
