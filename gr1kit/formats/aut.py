"""LTLMoP's ``.aut`` automaton files (JTLV's explicit strategy format).

LTLMoP's executor and simulator run a controller from a ``.aut`` file
(``fsa.FSAStrategy``); :func:`strategy_to_aut` writes one from gr1kit's
explicit strategy (``docs/formats/strategy.md``) and :func:`read_aut`
reads one back.  A state is two lines::

    State 0 with rank 0 -> <fire:0, person:1, radio:0, bit0:0, bit1:1>
    	With successors : 1, 2

``rank`` is the system goal the state pursues (gr1kit's ``goal``); the
label gives every proposition ``0`` or ``1``, the environment's first; a
state without successors says ``With no successors.``.

An integer variable becomes bits, the most significant first, of its value
minus its lower bound, ``max(1, ceil(log2 n))`` bits for ``n`` values
(LTLMoP's ``strategy.Domain`` with ``B0_IS_MSB``): the region variable as
``bit0``, ``bit1``, ... (JTLV's names, which LTLMoP reads as the region's
code: the index of the location in the map's region list), any other
integer ``v`` as ``v_b0``, ``v_b1``, ....  States are numbered from 0,
the initial states first (LTLMoP starts from the first state that matches
the robot's sensors and place; the format has no mark for initial states).

Examples
--------
>>> doc = {"variables": [{"name": "s", "owner": "env", "type": "bool"},
...                      {"name": "region", "owner": "sys", "type": "int", "lo": 0, "hi": 2}],
...        "initial": ["a"],
...        "states": [{"id": "a", "valuation": {"s": False, "region": 2}, "goal": 0,
...                    "successors": ["a"]}]}
>>> strategy_to_aut(doc).splitlines()
['State 0 with rank 0 -> <s:0, bit0:1, bit1:0>', '\\tWith successors : 0']
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass

from ..errors import SchemaError, SpecSyntaxError

__all__ = ["AutState", "strategy_to_aut", "read_aut", "aut_bits"]


@dataclass(frozen=True)
class AutState:
    """One state of a ``.aut`` file: its number, rank, label and successors."""

    id: int
    rank: str
    label: tuple        # ((proposition, bool), ...) in the file's order
    successors: tuple
    line: int = 0

    @property
    def values(self) -> dict:
        return dict(self.label)


def aut_bits(lo: int, hi: int) -> int:
    """How many bits an integer in ``lo..hi`` takes in a ``.aut`` label."""
    return max(1, (hi - lo).bit_length())


def _columns(doc: dict, region: str) -> list:
    """(variable, [(proposition, bit or None)]) in the label's order: env first."""
    variables = doc.get("variables")
    if not isinstance(variables, list):
        raise SchemaError("$.variables: expected a list of variables")
    cols = []
    for owner in ("env", "sys"):
        for i, v in enumerate(variables):
            if not isinstance(v, dict) or "name" not in v:
                raise SchemaError(f"$.variables[{i}]: expected an object with \"name\"")
            if v.get("owner", "sys") != owner:
                continue
            name = v["name"]
            if v.get("type", "bool") == "bool":
                cols.append((v, [(name, None)]))
                continue
            n = aut_bits(v["lo"], v["hi"])
            stem = "bit" if name == region else f"{name}_b"
            cols.append((v, [(f"{stem}{k}", n - 1 - k) for k in range(n)]))
    return cols


def strategy_to_aut(strategy_doc: dict, *, region: str = "region") -> str:
    """Return the ``.aut`` text of an explicit strategy.

    Parameters
    ----------
    strategy_doc : dict
        A decoded ``gr1kit-strategy`` document.
    region : str
        The integer variable written as LTLMoP's region bits ``bit0...``
        (gr1kit's integer region encoding names it ``region``).

    Raises
    ------
    SchemaError
        A document without the keys used here, or a value out of its
        variable's range, naming the JSON path.
    """
    if not isinstance(strategy_doc, dict):
        raise SchemaError("$: expected a strategy object")
    cols = _columns(strategy_doc, region)
    states = strategy_doc.get("states")
    initial = strategy_doc.get("initial", [])
    if not isinstance(states, list) or not isinstance(initial, list):
        raise SchemaError("$.states, $.initial: expected lists")
    by_id = {}
    for i, st in enumerate(states):
        if not isinstance(st, dict) or "id" not in st:
            raise SchemaError(f"$.states[{i}]: expected an object with \"id\"")
        by_id[st["id"]] = i
    for k, sid in enumerate(initial):
        if sid not in by_id:
            raise SchemaError(f"$.initial[{k}]: no state with id {json.dumps(sid)}")
    order = list(dict.fromkeys([by_id[s] for s in initial] + list(range(len(states)))))
    number = {states[i]["id"]: n for n, i in enumerate(order)}
    out = []
    for i in order:
        st, where = states[i], f"$.states[{i}]"
        val = st.get("valuation", {})
        cells = []
        for v, props in cols:
            if v["name"] not in val:
                raise SchemaError(f"{where}.valuation: no value for {v['name']!r}")
            x = val[v["name"]]
            if props[0][1] is None:
                cells.append(f"{props[0][0]}:{int(bool(x))}")
                continue
            if not (isinstance(x, int) and v["lo"] <= x <= v["hi"]):
                raise SchemaError(f"{where}.valuation.{v['name']}: {x!r} is not in"
                                  f" {v['lo']}..{v['hi']}")
            cells += [f"{p}:{((x - v['lo']) >> b) & 1}" for p, b in props]
        try:
            succ = [number[t] for t in st.get("successors", [])]
        except (KeyError, TypeError):
            raise SchemaError(f"{where}.successors: a successor is not a state") from None
        out.append(f"State {number[st['id']]} with rank {st.get('goal', 0)} ->"
                   f" <{', '.join(cells)}>")
        out.append("\tWith successors : " + ", ".join(map(str, succ)) if succ
                   else "\tWith no successors.")
    return "\n".join(out) + "\n"


_STATE = re.compile(r"State (\d+) with rank ([\d(),-]+) -> <((?:\w+:[01](?:, )?)*)>\s*$")
_SUCC = re.compile(r"\s*With (?:successors : (\d+(?:, \d+)*)|no successors\.)\s*$")


def read_aut(text: str, path: str | None = None) -> tuple:
    """Read the states of a ``.aut`` file (JTLV's, LTLMoP's or gr1kit's).

    Lines that are neither a state nor its successors (JTLV's log lines,
    blank lines) are skipped, as LTLMoP does.

    Returns
    -------
    tuple of AutState
        In the file's order.

    Raises
    ------
    SpecSyntaxError
        A malformed state or successor line, a state without its successor
        line, a number given twice or a successor that is no state; with the
        line.
    """
    states, pending = [], None
    for no, raw in enumerate(text.splitlines(), start=1):
        line = raw.rstrip()
        if line.startswith("State "):
            m = _STATE.match(line)
            if m is None:
                raise SpecSyntaxError("expected 'State N with rank R -> <p:0, q:1, ...>'",
                                      path, no, 1)
            if pending is not None:
                raise SpecSyntaxError(f"state {pending[0]} has no 'With successors' line",
                                      path, pending[-1], 1)
            label = tuple((p, v == "1") for p, v in
                          (c.split(":") for c in m.group(3).split(", ") if c))
            pending = (int(m.group(1)), m.group(2), label, no)
        elif line.lstrip().startswith("With"):
            m = _SUCC.match(line)
            if m is None or pending is None:
                raise SpecSyntaxError("expected 'With successors : N, M' or 'With no"
                                      " successors.' after a state", path, no, 1)
            succ = tuple(int(x) for x in m.group(1).split(", ")) if m.group(1) else ()
            sid, rank, label, at = pending
            states.append(AutState(sid, rank, label, succ, at))
            pending = None
    if pending is not None:
        raise SpecSyntaxError(f"state {pending[0]} has no 'With successors' line", path,
                              pending[-1], 1)
    ids = {}
    for st in states:
        if st.id in ids:
            raise SpecSyntaxError(f"state {st.id} is given twice", path, st.line, 1)
        ids[st.id] = st
    for st in states:
        for t in st.successors:
            if t not in ids:
                raise SpecSyntaxError(f"state {st.id} has successor {t}, which is not a"
                                      " state", path, st.line, 1)
    return tuple(states)
