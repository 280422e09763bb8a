"""Strategy and certificate documents built by enumeration from a
:class:`~oracle.game.Game`, and the strategy a certificate defines.

The formats are those of ``docs/formats/strategy.md`` and
``docs/formats/certificate.md``; the decision diagrams of a certificate
are built here from full truth tables (the games are small).
"""
from __future__ import annotations

import itertools

from .formulas import evaluate, holds

__all__ = ["strategy_document", "certificate_document", "strategy_from_certificate"]


def strategy_document(game, semantics="standard") -> dict | None:
    """Return the Mealy strategy document of ``game``'s rank rule (None if unrealizable).

    Memory is the goal; from each reachable (state, goal) the strategy
    answers every input env safety allows with :meth:`Game.choose`, and
    the goal counter moves on when the goal holds on the transition.
    """
    init = game.initial_states(semantics)
    if init is None:
        return None
    ids, order, todo = {}, [], []

    def visit(node):
        if node not in ids:
            ids[node] = len(order)
            order.append(node)
            todo.append(node)
        return ids[node]

    for s in init:
        visit((s, 0))
    succ = {}
    while todo:
        s, j = todo.pop()
        out = []
        for _, moves in game.moves[s]:
            t = game.choose(j, s, moves)
            met = next(sg[j] for u, _, sg in moves if u == t)
            out.append(visit((t, (j + 1) % game.n_sys_goals if met else j)))
        succ[(s, j)] = out
    return {
        "format": "gr1kit-strategy", "version": 1, "spec": game.spec.name,
        "semantics": semantics,
        "variables": [_var_json(v) for v in game.vars],
        "goals": game.n_sys_goals,
        "initial": [ids[(s, 0)] for s in init],
        "states": [{"id": n, "valuation": dict(game.dicts[s]), "goal": j,
                    "successors": succ[(s, j)]} for n, (s, j) in enumerate(order)],
    }


def _bit_names(game) -> dict:
    """Return the certificate's bit names of each variable (``n@k`` for integers)."""
    bits = {}
    for v in game.vars:
        bits[v.name] = ([v.name] if v.is_bool
                        else [f"{v.name}@{k}" for k in range(max(1, (v.hi - v.lo).bit_length()))])
    return bits


def _encode(v, value, names) -> dict:
    """Return bits ``names`` of variable ``v`` at ``value`` (offset binary for integers)."""
    if v.is_bool:
        return {names[0]: bool(value)}
    return {b: bool(((value - v.lo) >> k) & 1) for k, b in enumerate(names)}


def _decode(v, bit_values) -> object:
    if v.is_bool:
        return bit_values[0]
    return v.lo + sum(1 << k for k, x in enumerate(bit_values) if x)


def certificate_document(game, semantics="standard", with_initial=True) -> dict | None:
    """Build a certificate document from the fixpoint sets (None if unrealizable).

    The invariant is ``Z``, each goal's layers are :meth:`Game.goal_layers`
    and its outputs the moves of :meth:`Game.choose`; with
    ``with_initial`` (standard semantics), the initial map chooses the
    strategy's initial state for each input.
    """
    init = game.initial_states(semantics)
    if init is None:
        return None
    bits = _bit_names(game)
    order = [(b, i) for i, v in enumerate(game.vars) for b in bits[v.name]]
    dag = _Dag()
    cur_bits = [(b, False) for b, _ in order]
    env_next = [(b, True) for b, i in order if i in game.env]

    def state(assign):
        return tuple(_decode(v, [assign[(b, False)] for b in bits[v.name]]) for v in game.vars)

    def env_next_values(assign):
        return tuple(_decode(game.vars[i], [assign[(b, True)] for b in bits[game.vars[i].name]])
                     for i in game.env)

    def output(s, i, b):
        """Return bit ``b`` of variable ``i`` in state ``s`` (False without ``s``)."""
        if s is None:
            return False
        v = game.vars[i]
        return _encode(v, s[i], bits[v.name])[b]

    def set_ref(states):
        return dag.build(cur_bits, lambda a: state(a) in states)

    z = game.winning()
    goals = []
    for j in range(game.n_sys_goals):
        layers = [{"y": set_ref(y), "x": [set_ref(x) for x in xs]}
                  for y, xs in game.goal_layers(j)]
        table = {(s, x): game.choose(j, s, moves) for s in z for x, moves in game.moves[s]}
        outputs = {
            b: dag.build(cur_bits + env_next,
                         lambda a, i=i, b=b: output(table.get((state(a), env_next_values(a))),
                                                    i, b))
            for b, i in order if i in game.sys}
        goals.append({"layers": layers, "outputs": outputs})
    doc = {
        "format": "gr1kit-certificate", "version": 1, "semantics": semantics,
        "variables": [_var_json(v) for v in game.vars],
        "bits": bits, "invariant": set_ref(z), "goals": goals,
    }
    if with_initial and semantics == "standard":
        chosen = {tuple(s[i] for i in game.env): s for s in init}
        env_cur = [(b, False) for b, i in order if i in game.env]

        def initial(a, i, b):
            full = dict.fromkeys(cur_bits, False)
            full.update(a)
            s = state(full)
            return output(chosen.get(tuple(s[m] for m in game.env)), i, b)

        doc["initial"] = {b: dag.build(env_cur, lambda a, i=i, b=b: initial(a, i, b))
                          for b, i in order if i in game.sys}
    doc["nodes"] = dag.nodes
    return doc


class _Dag:
    """A reduced ordered decision diagram with a unique table."""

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
        """Return the reference of function ``f(assignment dict)`` over bits ``order``."""
        # Bottom-up over the full truth table (order is short in tests).
        level = [1 if f(dict(zip(order, values))) else 0
                 for values in itertools.product([False, True], repeat=len(order))]
        for depth in range(len(order) - 1, -1, -1):
            bit, primed = order[depth]
            level = [self.mk(bit, primed, level[2 * m], level[2 * m + 1])
                     for m in range(len(level) // 2)]
        return level[0]


def _var_json(v) -> dict:
    if v.is_bool:
        return {"name": v.name, "owner": v.owner, "type": "bool"}
    return {"name": v.name, "owner": v.owner, "type": "int", "lo": v.lo, "hi": v.hi}


def strategy_from_certificate(game, cert, semantics="standard") -> dict:
    """Explore the explicit strategy a certificate defines from its initial states.

    Reads the certificate's decision diagrams by evaluating them; memory is
    the goal; the answer is the certificate's output; the goal counter
    advances when the goal holds.  An answer outside a variable's range is
    kept as a state with no successors, for the judge to reject.
    """
    spec, nodes, bits = game.spec, cert["nodes"], cert["bits"]

    def ev(ref, assign):
        # A mutated certificate may have an initial map that reads a bit the
        # initial assignment has no value for (a primed or sys bit; the
        # checker rejects it as ill-formed): read such bits as 0, so the
        # oracle still defines some strategy to judge.
        while ref >= 2:
            b, primed, lo, hi = nodes[ref - 2]
            ref = hi if assign.get((b, primed), False) else lo
        return ref == 1

    def encode(values, indices, primed, out):
        for i, value in zip(indices, values):
            v = game.vars[i]
            out.update(((b, primed), x) for b, x in _encode(v, value, bits[v.name]).items())
        return out

    def read(roots, assign):
        return tuple(_decode(game.vars[i], [ev(roots[b], assign) for b in bits[game.vars[i].name]])
                     for i in game.sys)

    everything = range(len(game.vars))
    if semantics == "robotics":
        init = [s for s in game.states if game.is_initial(s)]
    else:
        init = []
        for x in game.inputs:
            cands = [game.compose(x, y) for y in game.outputs]
            if not any(holds(spec.env_init, game.dicts[s]) for s in cands):
                continue
            init.append(game.compose(x, read(cert["initial"],
                                             encode(cands[0], everything, False, {}))))
    ids, order, todo, succ = {}, [], [], {}

    def visit(node):
        if node not in ids:
            ids[node] = len(order)
            order.append(node)
            if node[0] in game.dicts:
                todo.append(node)
        return ids[node]

    for s in init:
        visit((s, 0))
    while todo:
        s, j = todo.pop()
        out = []
        for x, _ in game.moves[s]:
            assign = encode(x, game.env, True, encode(s, everything, False, {}))
            t = game.compose(x, read(cert["goals"][j]["outputs"], assign))
            met = not spec.sys_liveness or evaluate(spec.sys_liveness[j].formula,
                                                    game.dicts[s], dict(zip(game.names, t)))
            out.append(visit((t, (j + 1) % game.n_sys_goals if met else j)))
        succ[(s, j)] = out
    return {
        "format": "gr1kit-strategy", "version": 1, "semantics": semantics,
        "variables": [_var_json(v) for v in game.vars], "goals": game.n_sys_goals,
        "initial": [ids[(s, 0)] for s in init],
        "states": [{"id": n, "valuation": dict(zip(game.names, s)), "goal": j,
                    "successors": succ.get((s, j), [])} for n, (s, j) in enumerate(order)],
    }
