"""Draw explicit strategies and counter-strategies as Graphviz DOT.

The input is the explicit strategy JSON of ``docs/formats/strategy.md``
(already decoded, a dict).  Each state is a box labelled with its id, its
goal number, the environment's true propositions and integer values on one
line and the system's on the next; false propositions are left out.
Initial states are entered by an arrow from a small point.  A state without
successors (the environment is stuck) is drawn with a dashed border.

The output is deterministic (states and successors in document order), so
it can be compared in tests and diffed between runs.

Examples
--------
>>> doc = {"format": "gr1kit-strategy", "version": 1, "goals": 1,
...        "variables": [{"name": "a", "owner": "env", "type": "bool"},
...                      {"name": "n", "owner": "sys", "type": "int", "lo": 0, "hi": 3}],
...        "initial": [0],
...        "states": [{"id": 0, "valuation": {"a": True, "n": 2}, "goal": 0,
...                    "successors": [0]}]}
>>> print(strategy_to_dot(doc), end="")
digraph strategy {
  node [shape=box, fontname="monospace"];
  __init [shape=point, label=""];
  s0 [label="q0  goal 0\\nenv: a\\nsys: n=2"];
  __init -> s0;
  s0 -> s0;
}
"""
from __future__ import annotations

import json

from ..errors import SchemaError

__all__ = ["strategy_to_dot", "counterstrategy_to_dot"]


def strategy_to_dot(strategy_doc: dict, *, counter: bool | None = None,
                    name: str | None = None) -> str:
    """Return the DOT text of an explicit strategy or counter-strategy.

    Parameters
    ----------
    strategy_doc : dict
        A decoded ``gr1kit-strategy`` document (or a counter-strategy with
        the same ``variables``/``initial``/``states`` layout).
    counter : bool, optional
        Draw as a counter-strategy (the graph is named ``counterstrategy``
        and the goal is labelled as the system goal the environment blocks).
        By default, true when ``"format"`` is ``"gr1kit-counterstrategy"``.
    name : str, optional
        The graph's name (default ``strategy`` or ``counterstrategy``).

    Raises
    ------
    SchemaError
        A document without the keys drawn here, naming the JSON path.
    """
    if not isinstance(strategy_doc, dict):
        raise SchemaError("$: expected a strategy object")
    if counter is None:
        counter = strategy_doc.get("format") == "gr1kit-counterstrategy"
    owners = _owners(strategy_doc)
    states = strategy_doc.get("states")
    if not isinstance(states, list):
        raise SchemaError("$.states: expected a list of states")
    graph = name or ("counterstrategy" if counter else "strategy")
    lines = [f"digraph {_quote_id(graph)} {{", '  node [shape=box, fontname="monospace"];']
    initial = strategy_doc.get("initial", [])
    if not isinstance(initial, list):
        raise SchemaError("$.initial: expected a list of state ids")
    if initial:
        lines.append('  __init [shape=point, label=""];')
    ids = set()
    edges = []
    for i, state in enumerate(states):
        where = f"$.states[{i}]"
        if not isinstance(state, dict) or "id" not in state:
            raise SchemaError(f"{where}: expected an object with \"id\"")
        sid = state["id"]
        ids.add(sid)
        succ = state.get("successors", [])
        if not isinstance(succ, list):
            raise SchemaError(f"{where}.successors: expected a list of state ids")
        label = _label(state, owners, counter, where)
        style = ", style=dashed" if not succ else ""
        lines.append(f"  {_node(sid)} [label={_quote(label)}{style}];")
        edges.extend((sid, t) for t in succ)
    for k, sid in enumerate(initial):
        if sid not in ids:
            raise SchemaError(f"$.initial[{k}]: no state with id {json.dumps(sid)}")
        lines.append(f"  __init -> {_node(sid)};")
    for sid, t in edges:
        if t not in ids:
            raise SchemaError(f"$.states: state {json.dumps(sid)} has successor"
                              f" {json.dumps(t)}, which is not a state")
        lines.append(f"  {_node(sid)} -> {_node(t)};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def counterstrategy_to_dot(doc: dict, *, name: str | None = None) -> str:
    """Return the DOT text of a counter-strategy (see :func:`strategy_to_dot`)."""
    return strategy_to_dot(doc, counter=True, name=name)


def _owners(doc: dict) -> dict:
    """name -> (owner, is_bool), in declaration order."""
    out = {}
    variables = doc.get("variables", [])
    if not isinstance(variables, list):
        raise SchemaError("$.variables: expected a list of variables")
    for i, v in enumerate(variables):
        if not isinstance(v, dict) or "name" not in v:
            raise SchemaError(f"$.variables[{i}]: expected an object with \"name\"")
        out[v["name"]] = (v.get("owner", "sys"), v.get("type", "bool") == "bool")
    return out


def _label(state: dict, owners: dict, counter: bool, where: str) -> str:
    valuation = state.get("valuation", {})
    if not isinstance(valuation, dict):
        raise SchemaError(f"{where}.valuation: expected an object of variable values")
    head = f"q{state['id']}"
    if "goal" in state:
        head += f"  {'blocks goal' if counter else 'goal'} {state['goal']}"
    rows = {"env": [], "sys": []}
    names = list(owners) + [n for n in valuation if n not in owners]
    for n in names:
        if n not in valuation:
            continue
        owner = owners.get(n, ("sys", None))[0]
        value = valuation[n]
        if isinstance(value, bool):
            if value:
                rows.setdefault(owner, []).append(n)
        else:
            rows.setdefault(owner, []).append(f"{n}={value}")
    lines = [head] + [f"{owner}: {' '.join(vals)}" for owner, vals in rows.items() if vals]
    return "\n".join(lines)


def _node(sid) -> str:
    return f"s{sid}" if isinstance(sid, int) else _quote(f"s{sid}")


def _quote(text: str) -> str:
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def _quote_id(text: str) -> str:
    return text if text.isidentifier() else _quote(text)
