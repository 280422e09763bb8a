"""Judges of strategy and counter-strategy documents, by enumeration and
graph search alone.

:func:`judge_strategy` explores a (possibly broken) strategy against every
environment behaviour and decides liveness by an Emerson-Lei fixpoint (not
by strongly connected components, as the checker does);
:func:`judge_counterstrategy` checks that an environment strategy beats
every system, by strongly connected components.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import networkx as nx

from .formulas import domain, evaluate, holds, valuations

__all__ = ["Judgement", "judge_strategy", "judge_counterstrategy"]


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
        return in_range(d, env) and holds(spec.env_init, d)

    def sys_init(d):
        return in_range(d, sys_) and holds(spec.sys_init, d)

    def adm(d, e):
        return in_range(e, env) and holds(spec.env_safety, d, e)

    # Initial.
    init = list(dict.fromkeys(doc["initial"]))
    all_vals = list(itertools.product(*[domain(v) for v in vars_]))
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
            if not (in_range(e, sys_) and holds(spec.sys_safety, d, e)):
                reasons.append(("safety", q, t))
            if gok:
                met = not spec.sys_liveness or evaluate(spec.sys_liveness[g].formula, d, e)
                want = (g + 1) % n_goals if met else g
                if states[t]["goal"] != want:
                    wf.append(("counter", q, t))
        # Completeness: every allowed input has a successor.
        for xs in itertools.product(*[domain(spec.variable(n)) for n in env]):
            e = dict(zip(env, xs))
            if holds(spec.env_safety, d, e) and xs not in {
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


def judge_counterstrategy(spec, doc, semantics="standard") -> str | None:
    """Return None if counter-strategy ``doc`` beats every system, else why not.

    Checks, by enumeration and graph algorithms only: the initial states
    are what the semantics lets the system start from; every state's
    input is allowed by env safety; its successors are exactly the
    system's legal answers in ``spec`` (none: a deadlock, the system
    loses); every cycle meets every env goal; no strongly connected part
    meets all system goals.
    """
    names = [v.name for v in spec.variables]
    env_names = [v.name for v in spec.env_vars]
    outputs = valuations(spec.sys_vars)

    def key(val):
        return tuple(val[n] for n in names)

    states = {st["id"]: st for st in doc["states"]}
    init = [states[i]["valuation"] for i in doc["initial"]]
    x0 = doc["initial_input"]
    if semantics == "robotics":
        if len(init) != 1 or not holds(spec.env_init + spec.sys_init, init[0]):
            return "robotics: expected one initial state meeting the initial conditions"
    else:
        if not any(holds(spec.env_init, {**x0, **y}) for y in outputs):
            return "the initial input is not allowed by env init"
        want = {key({**x0, **y}) for y in outputs
                if holds(spec.env_init + spec.sys_init, {**x0, **y})}
        got = {key(v) for v in init}
        if want != got:
            return f"initial states {sorted(got)} but the system may start in {sorted(want)}"
    g = nx.DiGraph()
    labels = {}
    for sid, st in states.items():
        cur = st["valuation"]
        x2 = st["input"]
        if not holds(spec.env_safety, cur, {**cur, **x2}):
            return f"state {sid}: the input {x2} violates env safety"
        legal = {key({**x2, **y}) for y in outputs if holds(spec.sys_safety, cur, {**x2, **y})}
        got = set()
        for t in st["successors"]:
            tv = states[t]["valuation"]
            if {n: tv[n] for n in env_names} != x2:
                return f"state {sid}: successor {t} does not carry the chosen input"
            got.add(key(tv))
        if got != legal:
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
        inner = list(g.subgraph(comp).edges)
        if not inner:
            continue
        met = [any(labels[e][1][j] for e in inner) for j in range(len(spec.sys_liveness))]
        if all(met):
            return f"a strongly connected part {sorted(comp)} meets every system goal"
    return None
