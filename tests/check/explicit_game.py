"""An explicit-state GR(1) oracle for testing the checker (no z3, no BDDs).

Everything here enumerates: all states of a small specification, the
winning set by the three nested fixpoints over Python sets (Bloem et al.,
JCSS 2012, with transition goals as in slugs), a Mealy strategy in the
format of ``docs/formats/strategy.md``, a certificate in the format of
``docs/formats/certificate.md``, and an independent judgement of any
(possibly broken) strategy: :func:`judge_strategy` explores the strategy
against all environment behaviours and decides liveness by an
Emerson-Lei fixpoint (not by SCCs as the checker does).

Formulas are evaluated by :func:`evaluate`, a small fold over the AST.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

from formula_eval import domain as _domain, evaluate, holds as _all

__all__ = ["evaluate", "Game", "judge_strategy", "Judgement", "strategy_from_certificate"]


class Game:
    """All states of ``spec`` and its GR(1) game, solved explicitly.

    Attributes
    ----------
    states : list of tuple
        Valuations in declaration order (env and sys values).
    Z : set
        The winning states (indices into ``states``).
    """

    def __init__(self, spec):
        self.spec = spec
        self.vars = list(spec.variables)
        self.names = [v.name for v in self.vars]
        self.env = [i for i, v in enumerate(self.vars) if v.owner == "env"]
        self.sys = [i for i, v in enumerate(self.vars) if v.owner == "sys"]
        self.states = list(itertools.product(*[_domain(v) for v in self.vars]))
        self.index = {s: k for k, s in enumerate(self.states)}
        self.dicts = [dict(zip(self.names, s)) for s in self.states]
        self.inputs = list(itertools.product(*[_domain(self.vars[i]) for i in self.env]))
        self.outputs = list(itertools.product(*[_domain(self.vars[i]) for i in self.sys]))
        n = len(self.states)
        # adm[s] = [(x', [t, ...])]: allowed env inputs and the safe successors t.
        self.adm = []
        self.jsys = [dict() for _ in spec.sys_liveness]
        self.jenv = [dict() for _ in spec.env_liveness]
        for k in range(n):
            cur = self.dicts[k]
            row = []
            for x in self.inputs:
                xd = {self.names[i]: x[m] for m, i in enumerate(self.env)}
                if not _all(spec.env_safety, cur, xd):
                    continue
                ts = []
                for y in self.outputs:
                    t = self.compose(x, y)
                    if _all(spec.sys_safety, cur, self.dicts[t]):
                        ts.append(t)
                        for g, c in enumerate(spec.sys_liveness):
                            self.jsys[g][(k, t)] = bool(evaluate(c.formula, cur, self.dicts[t]))
                        for g, c in enumerate(spec.env_liveness):
                            self.jenv[g][(k, t)] = bool(evaluate(c.formula, cur, self.dicts[t]))
                row.append((x, ts))
            self.adm.append(row)
        self.solve()

    def compose(self, x, y) -> int:
        val = [None] * len(self.vars)
        for m, i in enumerate(self.env):
            val[i] = x[m]
        for m, i in enumerate(self.sys):
            val[i] = y[m]
        return self.index[tuple(val)]

    def cpre(self, pred) -> set:
        """States where every allowed input has a safe answer t with pred(s, t)."""
        return {k for k in range(len(self.states))
                if all(any(pred(k, t) for t in ts) for _, ts in self.adm[k])}

    def jsys_holds(self, g, k, t) -> bool:
        return True if not self.spec.sys_liveness else self.jsys[g][(k, t)]

    def jenv_holds(self, i, k, t) -> bool:
        return True if not self.spec.env_liveness else self.jenv[i][(k, t)]

    def goal_layers(self, Z, g):
        """Layers of goal ``g`` given ``Z``: list of (Y_r, [X_r_i ...])."""
        n_env = max(1, len(self.spec.env_liveness))
        layers = []
        Y = set()
        while True:
            start = lambda k, t, Y=Y: (self.jsys_holds(g, k, t) and t in Z) or t in Y
            Xs = []
            for i in range(n_env):
                X = set(range(len(self.states)))
                while True:
                    Xn = self.cpre(lambda k, t, X=X: start(k, t)
                                   or (not self.jenv_holds(i, k, t) and t in X))
                    if Xn == X:
                        break
                    X = Xn
                Xs.append(X)
            Yn = set().union(*Xs) | Y
            if Yn == Y:
                return layers
            layers.append((Yn, Xs))
            Y = Yn

    def solve(self):
        Z = set(range(len(self.states)))
        n_goals = max(1, len(self.spec.sys_liveness))
        while True:
            Zn = set(Z)
            for g in range(n_goals):
                layers = self.goal_layers(Z, g)
                Zn &= layers[-1][0] if layers else set()
            if Zn == Z:
                break
            Z = Zn
        self.Z = Z
        self.layers = [self.goal_layers(Z, g) for g in range(n_goals)]

    # -------------------------------------------------------------- results
    def initial_states(self, semantics):
        """Initial states (indices) of the strategy, or None if unrealizable."""
        spec = self.spec
        if semantics == "robotics":
            init = [k for k in range(len(self.states))
                    if _all(spec.env_init, self.dicts[k]) and _all(spec.sys_init, self.dicts[k])]
            return init if all(k in self.Z for k in init) else None
        init = []
        for x in self.inputs:
            cands = [self.compose(x, y) for y in self.outputs]
            if not any(_all(spec.env_init, self.dicts[k]) for k in cands):
                continue
            good = [k for k in cands if _all(spec.env_init, self.dicts[k])
                    and _all(spec.sys_init, self.dicts[k]) and k in self.Z]
            if not good:
                return None
            init.append(good[0])
        return init

    def is_realizable(self, semantics) -> bool:
        return self.initial_states(semantics) is not None

    def rank(self, g, k):
        for r, (Y, _) in enumerate(self.layers[g]):
            if k in Y:
                return r
        raise AssertionError("state outside Z")

    def choose(self, g, k, ts):
        """The strategy's answer from state k (goal g) among safe successors ts."""
        r = self.rank(g, k)
        Y, Xs = self.layers[g][r]
        for t in ts:
            if self.jsys_holds(g, k, t) and t in self.Z:
                return t
        if r > 0:
            for t in ts:
                if t in self.layers[g][r - 1][0]:
                    return t
        i = next(i for i, X in enumerate(Xs) if k in X)
        for t in ts:
            if not self.jenv_holds(i, k, t) and t in Xs[i]:
                return t
        raise AssertionError("no move in the winning set")

    def strategy(self, semantics="standard") -> dict | None:
        """A Mealy strategy document (None if unrealizable)."""
        init = self.initial_states(semantics)
        if init is None:
            return None
        n_goals = max(1, len(self.spec.sys_liveness))
        ids, order, todo = {}, [], []
        for k in init:
            if (k, 0) not in ids:
                ids[(k, 0)] = len(order)
                order.append((k, 0))
                todo.append((k, 0))
        succ = {}
        while todo:
            k, g = todo.pop()
            out = []
            for _, ts in self.adm[k]:
                t = self.choose(g, k, ts)
                g2 = (g + 1) % n_goals if self.jsys_holds(g, k, t) else g
                if (t, g2) not in ids:
                    ids[(t, g2)] = len(order)
                    order.append((t, g2))
                    todo.append((t, g2))
                out.append(ids[(t, g2)])
            succ[(k, g)] = out
        return {
            "format": "gr1kit-strategy", "version": 1, "spec": self.spec.name,
            "semantics": semantics,
            "variables": [_var_json(v) for v in self.vars],
            "goals": n_goals,
            "initial": [ids[(k, 0)] for k in init],
            "states": [{"id": n, "valuation": dict(self.dicts[k]), "goal": g,
                        "successors": succ[(k, g)]} for n, (k, g) in enumerate(order)],
        }

    # ---------------------------------------------------------- certificate
    def certificate(self, semantics="standard", with_initial=True) -> dict | None:
        """A certificate document built from the fixpoint sets (None if unrealizable)."""
        init = self.initial_states(semantics)
        if init is None:
            return None
        bits = {}
        order = []  # (bit name, var index, k)
        for i, v in enumerate(self.vars):
            if v.is_bool:
                names = [v.name]
            else:
                w = max(1, (v.hi - v.lo).bit_length())
                names = [f"{v.name}@{k}" for k in range(w)]
            bits[v.name] = names
            order.extend((b, i, k) for k, b in enumerate(names))
        dag = _Dag()
        cur_bits = [(b, False) for b, _, _ in order]
        env_next = [(b, True) for b, i, _ in order if self.vars[i].owner == "env"]

        def decode(assign, primed):
            val = []
            for i, v in enumerate(self.vars):
                bs = [assign[(b, primed)] for b in bits[v.name]]
                if v.is_bool:
                    val.append(bs[0])
                else:
                    val.append(v.lo + sum(1 << k for k, x in enumerate(bs) if x))
            return val

        def decode_env_next(assign):
            out = []
            for i in self.env:
                v = self.vars[i]
                bs = [assign[(b, True)] for b in bits[v.name]]
                out.append(bs[0] if v.is_bool
                           else v.lo + sum(1 << k for k, x in enumerate(bs) if x))
            return out

        def set_ref(S):
            def f(a):
                val = tuple(decode(a, False))
                return self.index.get(val) in S if val in self.index else False
            return dag.build(cur_bits, f)

        goals = []
        for g, layers in enumerate(self.layers):
            lay = [{"y": set_ref(Y), "x": [set_ref(X) for X in Xs]} for Y, Xs in layers]
            # outputs: per sys bit, a function of (x, y, x').
            table = {}
            for k in self.Z:
                for x, ts in self.adm[k]:
                    table[(k, x)] = self.choose(g, k, ts)
            outputs = {}
            for b, i, kbit in order:
                if self.vars[i].owner != "sys":
                    continue

                def f(a, i=i, kbit=kbit):
                    val = tuple(decode(a, False))
                    k = self.index.get(val)
                    xn = tuple(decode_env_next(a))
                    t = table.get((k, xn))
                    if t is None:
                        return False
                    value = self.states[t][i]
                    v = self.vars[i]
                    if v.is_bool:
                        return bool(value)
                    return bool(((value - v.lo) >> kbit) & 1)
                outputs[b] = dag.build(cur_bits + env_next, f)
            goals.append({"layers": lay, "outputs": outputs})
        doc = {
            "format": "gr1kit-certificate", "version": 1, "semantics": semantics,
            "variables": [_var_json(v) for v in self.vars],
            "bits": bits, "invariant": set_ref(self.Z), "goals": goals,
        }
        if with_initial and semantics == "standard":
            chosen = {tuple(self.states[k][i] for i in self.env): k for k in init}
            env_cur = [(b, False) for b, i, _ in order if self.vars[i].owner == "env"]
            initial = {}
            for b, i, kbit in order:
                if self.vars[i].owner != "sys":
                    continue

                def f(a, i=i, kbit=kbit):
                    full = {key: False for key in cur_bits}
                    full.update(a)
                    x = tuple(decode(full, False)[m] for m in self.env)
                    k = chosen.get(x)
                    if k is None:
                        return False
                    value, v = self.states[k][i], self.vars[i]
                    return bool(value) if v.is_bool else bool(((value - v.lo) >> kbit) & 1)
                initial[b] = dag.build(env_cur, f)
            doc["initial"] = initial
        doc["nodes"] = dag.nodes
        return doc


class _Dag:
    """A reduced ordered decision diagram with a unique table (tests only)."""

    def __init__(self):
        self.nodes = []
        self.unique = {}

    def mk(self, bit, primed, lo, hi):
        if lo == hi:
            return lo
        key = (bit, primed, lo, hi)
        got = self.unique.get(key)
        if got is None:
            self.nodes.append([bit, primed, lo, hi])
            got = len(self.nodes) + 1
            self.unique[key] = got
        return got

    def build(self, order, f):
        """Reference of the function ``f(assignment dict)`` over bits ``order``."""
        # Bottom-up over the full truth table (order is short in tests).
        n = len(order)
        level = []
        for bits in itertools.product([False, True], repeat=n):
            a = dict(zip(order, bits))
            level.append(1 if f(a) else 0)
        for depth in range(n - 1, -1, -1):
            bit, primed = order[depth]
            level = [self.mk(bit, primed, level[2 * m], level[2 * m + 1])
                     for m in range(len(level) // 2)]
        return level[0]


def _var_json(v) -> dict:
    if v.is_bool:
        return {"name": v.name, "owner": v.owner, "type": "bool"}
    return {"name": v.name, "owner": v.owner, "type": "int", "lo": v.lo, "hi": v.hi}


@dataclass(frozen=True)
class Judgement:
    """The oracle's verdict on a strategy document."""

    behaviour_ok: bool
    wellformed_ok: bool
    reasons: tuple

    @property
    def ok(self) -> bool:
        return self.behaviour_ok and self.wellformed_ok


def judge_strategy(spec, doc, semantics="standard") -> Judgement:
    """Decide explicitly whether strategy ``doc`` is correct for ``spec``.

    Behaviour: every admissible run from an initial state satisfies the
    spec (initial coverage per semantics, sys init, safety and ranges,
    completeness, liveness).  Well-formedness: the structural conditions of
    ``docs/formats/strategy.md`` on reachable states.
    """
    vars_ = list(spec.variables)
    names = [v.name for v in vars_]
    env = [v.name for v in vars_ if v.owner == "env"]
    sys_ = [v.name for v in vars_ if v.owner == "sys"]
    states = {st["id"]: st for st in doc["states"]}
    val = {sid: st["valuation"] for sid, st in states.items()}
    reasons = []
    wf = []

    def in_range(d, which):
        return all(spec.variable(n).is_bool or spec.variable(n).lo <= d[n] <= spec.variable(n).hi
                   for n in which)

    def env_init(d):
        return in_range(d, env) and _all(spec.env_init, d)

    def sys_init(d):
        return in_range(d, sys_) and _all(spec.sys_init, d)

    def adm(d, e):
        return in_range(e, env) and _all(spec.env_safety, d, e)

    # Initial.
    init = list(dict.fromkeys(doc["initial"]))
    all_vals = list(itertools.product(*[_domain(v) for v in vars_]))
    if semantics == "robotics":
        have = {tuple(val[q][n] for n in names) for q in init}
        for t in all_vals:
            d = dict(zip(names, t))
            if env_init(d) and sys_init(d) and t not in have:
                reasons.append(("initial", "missing", d))
                break
    else:
        have = {tuple(val[q][n] for n in env) for q in init}
        for t in all_vals:
            d = dict(zip(names, t))
            if env_init(d) and tuple(d[n] for n in env) not in have:
                reasons.append(("initial", "missing x", d))
                break
    live = [q for q in init if env_init(val[q])]
    for q in live:
        if not sys_init(val[q]):
            reasons.append(("initial", "sys init", q))
        if states[q]["goal"] != 0:
            wf.append(("goal0", q))
    # Reachability over admissible edges.
    reach = set(live)
    todo = list(live)
    edges = {}
    while todo:
        q = todo.pop()
        out = []
        for t in states[q]["successors"]:
            if adm(val[q], val[t]):
                out.append(t)
                if t not in reach:
                    reach.add(t)
                    todo.append(t)
            else:
                wf.append(("inadmissible", q, t))
        edges[q] = out
    n_goals = max(1, len(spec.sys_liveness))
    counters = doc["goals"] == n_goals
    if not counters:
        wf.append(("goals", doc["goals"]))
    for q in reach:
        d = val[q]
        if not in_range(d, names):
            wf.append(("range", q))
        g = states[q]["goal"]
        gok = counters and 0 <= g < n_goals
        if counters and not gok:
            wf.append(("goal range", q))
        seen = set()
        for t in edges[q]:
            e = val[t]
            key = tuple(e[n] for n in env)
            if key in seen:
                wf.append(("duplicate", q))
            seen.add(key)
            if not (in_range(e, sys_) and _all(spec.sys_safety, d, e)):
                reasons.append(("safety", q, t))
            if gok:
                met = not spec.sys_liveness or evaluate(spec.sys_liveness[g].formula, d, e)
                want = (g + 1) % n_goals if met else g
                if states[t]["goal"] != want:
                    wf.append(("counter", q, t))
        # Completeness: every allowed input has a successor.
        for xs in itertools.product(*[_domain(spec.variable(n)) for n in env]):
            e = dict(zip(env, xs))
            if _all(spec.env_safety, d, e) and xs not in {
                    tuple(val[t][n] for n in env) for t in states[q]["successors"]}:
                reasons.append(("completeness", q, e))
                break
    # Liveness: Emerson-Lei greatest fixpoint per sys goal.
    for jc in spec.sys_liveness:
        bad = {q: [t for t in edges[q] if not evaluate(jc.formula, val[q], val[t])]
               for q in reach}
        S = set(reach)
        while True:
            Sn = set(S)
            goals_e = spec.env_liveness or [None]
            for ec in goals_e:
                # states of S that can reach, inside S, an E-edge with both ends in S.
                targets = {q for q in S for t in bad[q]
                           if t in S and (ec is None or evaluate(ec.formula, val[q], val[t]))}
                can = set(targets)
                changed = True
                while changed:
                    changed = False
                    for q in S:
                        if q not in can and any(t in can for t in bad[q] if t in S):
                            can.add(q)
                            changed = True
                Sn &= can
            if Sn == S:
                break
            S = Sn
        if S:
            reasons.append(("liveness", jc.id, sorted(S, key=str)[:3]))
    return Judgement(not reasons, not wf, tuple(reasons + wf))


def strategy_from_certificate(spec, game, cert, semantics="standard") -> dict:
    """The explicit strategy a certificate defines (explored from its initial states).

    Reads the certificate's decision diagram by evaluating it; memory is the
    goal; the answer is the certificate's output; the goal counter advances
    when the goal holds.
    """
    nodes = cert["nodes"]
    bits = cert["bits"]

    def ev(ref, assign):
        # A mutated certificate may have an initial map that reads a bit the
        # initial assignment has no value for (a primed or sys bit; the
        # checker rejects it as ill-formed): read such bits as 0, so the
        # oracle still defines some strategy to judge.
        while ref >= 2:
            b, primed, lo, hi = nodes[ref - 2]
            ref = hi if assign.get((b, primed), False) else lo
        return ref == 1

    def encode(k, primed, out):
        for i, v in enumerate(game.vars):
            value = game.states[k][i]
            for kbit, b in enumerate(bits[v.name]):
                out[(b, primed)] = bool(value) if v.is_bool else bool(((value - v.lo) >> kbit) & 1)
        return out

    n_goals = max(1, len(spec.sys_liveness))
    if semantics == "robotics":
        init = [k for k in range(len(game.states))
                if _all(spec.env_init, game.dicts[k]) and _all(spec.sys_init, game.dicts[k])]
    else:
        init = []
        for x in game.inputs:
            cands = [game.compose(x, y) for y in game.outputs]
            if not any(_all(spec.env_init, game.dicts[k]) for k in cands):
                continue
            a = {}
            for k in cands:
                encode(k, False, a)
                break
            ys = []
            for i in game.sys:
                v = game.vars[i]
                bs = [ev(cert["initial"][b], a) for b in bits[v.name]]
                ys.append(bs[0] if v.is_bool else v.lo + sum(1 << m for m, x in enumerate(bs) if x))
            val = [None] * len(game.vars)
            for m, i in enumerate(game.env):
                val[i] = x[m]
            for m, i in enumerate(game.sys):
                val[i] = ys[m]
            init.append(game.index.get(tuple(val), tuple(val)))
    ids, order, todo, succ = {}, [], [], {}
    raw_vals = {}
    for k in init:
        if (k, 0) not in ids:
            ids[(k, 0)] = len(order)
            order.append((k, 0))
            todo.append((k, 0))
    while todo:
        k, g = todo.pop()
        out = []
        if isinstance(k, int):
            for x, _ in [(x, None) for x in game.inputs
                         if _all(spec.env_safety, game.dicts[k],
                                 {game.names[i]: x[m] for m, i in enumerate(game.env)})]:
                a = encode(k, False, {})
                val = [None] * len(game.vars)
                for m, i in enumerate(game.env):
                    val[i] = x[m]
                    v = game.vars[i]
                    for kbit, b in enumerate(bits[v.name]):
                        a[(b, True)] = bool(x[m]) if v.is_bool else \
                            bool(((x[m] - v.lo) >> kbit) & 1)
                for i in game.sys:
                    v = game.vars[i]
                    bs = [ev(cert["goals"][g]["outputs"][b], a) for b in bits[v.name]]
                    val[i] = bs[0] if v.is_bool else v.lo + sum(1 << m for m, y in enumerate(bs) if y)
                t = game.index.get(tuple(val), tuple(val))
                d, e = game.dicts[k], dict(zip(game.names, val))
                met = not spec.sys_liveness or evaluate(spec.sys_liveness[g].formula, d, e)
                g2 = (g + 1) % n_goals if met else g
                if (t, g2) not in ids:
                    ids[(t, g2)] = len(order)
                    order.append((t, g2))
                    if isinstance(t, int):
                        todo.append((t, g2))
                    else:
                        raw_vals[t] = t
                out.append(ids[(t, g2)])
        succ[(k, g)] = out

    def valuation(k):
        return dict(game.dicts[k]) if isinstance(k, int) else dict(zip(game.names, k))

    return {
        "format": "gr1kit-strategy", "version": 1, "semantics": semantics,
        "variables": [_var_json(v) for v in game.vars], "goals": n_goals,
        "initial": [ids[(k, 0)] for k in init],
        "states": [{"id": n, "valuation": valuation(k), "goal": g,
                    "successors": succ.get((k, g), [])} for n, (k, g) in enumerate(order)],
    }
