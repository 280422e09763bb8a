"""A tiny explicit-state GR(1) solver and counter-strategy judge for the
explain tests.  No BDDs, no z3, nothing from gr1kit.symbolic: every state
of a small specification is enumerated and formulas are evaluated by a fold
over the AST.

The game (as slugs and gr1kit): in state ``s`` the environment picks ``x'``
with ``env_safety(s, x')``, then the system picks ``y'`` with
``sys_safety(s, x', y')``; a player without a legal move loses.  Goals are
transition goals ``J(s, s')``.
"""
from __future__ import annotations

import itertools

import networkx as nx

from formula_eval import domain as _domain, evaluate, holds as _holds

__all__ = ["evaluate", "Oracle", "judge_counterstrategy"]


class Oracle:
    """All states of ``spec`` and its game, solved by fixpoints over sets."""

    def __init__(self, spec):
        self.spec = spec
        env = [v for v in spec.variables if v.owner == "env"]
        sys_ = [v for v in spec.variables if v.owner == "sys"]
        self.env_vals = [dict(zip([v.name for v in env], c))
                         for c in itertools.product(*[_domain(v) for v in env])]
        self.sys_vals = [dict(zip([v.name for v in sys_], c))
                         for c in itertools.product(*[_domain(v) for v in sys_])]
        self.states = [(e, s) for e in self.env_vals for s in self.sys_vals]
        self.index = {self.key(e, s): n for n, (e, s) in enumerate(self.states)}
        # moves[n] = list of (input index, [(successor, env goals, sys goals)])
        self.moves = []
        for e, s in self.states:
            cur = {**e, **s}
            opts = []
            for xi, e2 in enumerate(self.env_vals):
                if not _holds(spec.env_safety, cur, {**e2, **s}):
                    continue
                succ = []
                for s2 in self.sys_vals:
                    nxt = {**e2, **s2}
                    if _holds(spec.sys_safety, cur, nxt):
                        succ.append((self.index[self.key(e2, s2)],
                                     tuple(evaluate(c.formula, cur, nxt)
                                           for c in spec.env_liveness) or (True,),
                                     tuple(evaluate(c.formula, cur, nxt)
                                           for c in spec.sys_liveness) or (True,)))
                opts.append((xi, succ))
            self.moves.append(opts)
        self.n_env_goals = max(1, len(spec.env_liveness))
        self.n_sys_goals = max(1, len(spec.sys_liveness))

    @staticmethod
    def key(e, s):
        return tuple(sorted(e.items())) + tuple(sorted(s.items()))

    def _cpre(self, good):
        """States where for every legal input some legal answer is ``good``."""
        out = set()
        for n, opts in enumerate(self.moves):
            if all(any(good(n, t, eg, sg) for t, eg, sg in succ) for _, succ in opts):
                out.add(n)
        return out

    def winning(self) -> set:
        """The system's winning states (Bloem et al. JCSS 2012, transition goals)."""
        z = set(range(len(self.states)))
        while True:
            z_old = set(z)
            for j in range(self.n_sys_goals):
                y = set()
                while True:
                    y_new = set()
                    for i in range(self.n_env_goals):
                        x = set(z)
                        while True:
                            x_new = self._cpre(
                                lambda n, t, eg, sg: (sg[j] and t in z) or t in y
                                or (not eg[i] and t in x))
                            if x_new == x:
                                break
                            x = x_new
                        y_new |= x
                    if y_new == y:
                        break
                    y = y_new
                z &= y
            if z == z_old:
                return z

    def realizable(self, semantics: str = "standard") -> bool:
        z = self.winning()
        spec = self.spec
        if semantics == "robotics":
            return all(n in z for n, (e, s) in enumerate(self.states)
                       if _holds(spec.env_init + spec.sys_init, {**e, **s}))
        for e in self.env_vals:
            ys = [s for s in self.sys_vals if _holds(spec.env_init, {**e, **s})]
            if not ys:
                continue
            if not any(self.index[self.key(e, s)] in z for s in ys
                       if _holds(spec.sys_init, {**e, **s})):
                return False
        return True


def realizable(spec, semantics="standard") -> bool:
    return Oracle(spec).realizable(semantics)


def judge_counterstrategy(spec, doc, semantics="standard") -> str | None:
    """None if the explicit counter-strategy ``doc`` beats every system, else why not.

    Checks, by enumeration and graph algorithms only: the initial states
    are what the semantics lets the system start from; every state's
    input is allowed by env safety; its successors are exactly the
    system's legal answers in ``spec`` (none: a deadlock, the system
    loses); every cycle meets every env goal; no strongly connected part
    meets all system goals.
    """
    states = {st["id"]: st for st in doc["states"]}
    env_names = [v.name for v in spec.variables if v.owner == "env"]
    sys_vars = [v for v in spec.variables if v.owner == "sys"]

    def split(val):
        return ({n: val[n] for n in env_names}, {v.name: val[v.name] for v in sys_vars})

    init = [states[i]["valuation"] for i in doc["initial"]]
    x0 = doc["initial_input"]
    if semantics == "robotics":
        if len(init) != 1 or not _holds(spec.env_init + spec.sys_init, init[0]):
            return "robotics: expected one initial state meeting the initial conditions"
    else:
        sys_domain = [dict(zip([v.name for v in sys_vars], c))
                      for c in itertools.product(*[_domain(v) for v in sys_vars])]
        if not any(_holds(spec.env_init, {**x0, **s}) for s in sys_domain):
            return "the initial input is not allowed by env init"
        want = {Oracle.key(x0, s) for s in sys_domain
                if _holds(spec.env_init + spec.sys_init, {**x0, **s})}
        got = {Oracle.key(*split(v)) for v in init}
        if want != got:
            return f"initial states {sorted(got)} but the system may start in {sorted(want)}"
    sys_domain = [dict(zip([v.name for v in sys_vars], c))
                  for c in itertools.product(*[_domain(v) for v in sys_vars])]
    g = nx.DiGraph()
    labels = {}
    for sid, st in states.items():
        cur = st["valuation"]
        e, s = split(cur)
        x2 = st["input"]
        if not _holds(spec.env_safety, cur, {**x2, **s}):
            return f"state {sid}: the input {x2} violates env safety"
        legal = {Oracle.key(x2, s2) for s2 in sys_domain
                 if _holds(spec.sys_safety, cur, {**x2, **s2})}
        got = {}
        for t in st["successors"]:
            tv = states[t]["valuation"]
            te, ts = split(tv)
            if te != x2:
                return f"state {sid}: successor {t} does not carry the chosen input"
            got.setdefault(Oracle.key(te, ts), []).append(t)
        if set(got) != legal:
            return f"state {sid}: successors do not match the system's legal moves"
        g.add_node(sid)
        for t in st["successors"]:
            nxt = states[t]["valuation"]
            g.add_edge(sid, t)
            labels[(sid, t)] = (
                tuple(evaluate(c.formula, cur, nxt) for c in spec.env_liveness),
                tuple(evaluate(c.formula, cur, nxt) for c in spec.sys_liveness))
    for i in range(len(spec.env_liveness)):
        h = nx.DiGraph()
        h.add_nodes_from(g.nodes)
        h.add_edges_from(e for e in g.edges if not labels[e][0][i])
        if not nx.is_directed_acyclic_graph(h):
            return f"a cycle avoids env goal {spec.env_liveness[i].id}"
    for comp in nx.strongly_connected_components(g):
        inner = [e for e in g.subgraph(comp).edges]
        if not inner:
            continue
        met = [any(labels[e][1][j] for e in inner) for j in range(len(spec.sys_liveness))]
        if all(met):
            return f"a strongly connected part {sorted(comp)} meets every system goal"
    return None
