"""Read and validate explicit strategy JSON (``docs/formats/strategy.md``).

Structural problems (not JSON, a missing key, a wrong type, an unknown
state id, a strategy for other variables) are input errors: a
:class:`~gr1kit.errors.SchemaError` whose one-line message starts with the
JSON path (``$.states[3].valuation.n``).  Everything that is about the
*behaviour* of the strategy -- values out of range, goals, successors --
is left to the checker, which reports it as a failed obligation.
"""
from __future__ import annotations

import operator
from dataclasses import dataclass

from ..errors import SchemaError, SpecSyntaxError
from ..files import decode_json
from ..logic.semantics import SEMANTICS

__all__ = ["ExplicitStrategy", "read_strategy", "load_json_document",
           "check_variables"]



@dataclass(frozen=True)
class ExplicitStrategy:
    """A parsed explicit strategy, states by index (not id).

    Attributes
    ----------
    names : tuple of str
        Variable names, in the specification's declaration order.
    semantics : str or None
        As written in the document.
    goals : int
    ids : tuple
        State ids, by index.
    valuations : tuple of tuple
        Per state, values in the order of ``names`` (bool or int).
    goal : tuple of int
        Per state, its goal field.
    successors : tuple of tuple of int
        Per state, indices of its successors.
    initial : tuple of int
        Indices of the initial states.
    """

    names: tuple
    semantics: str | None
    goals: int
    ids: tuple
    valuations: tuple
    goal: tuple
    successors: tuple
    initial: tuple

    def __len__(self) -> int:
        return len(self.ids)


def load_json_document(source, what: str = "document"):
    """Return the parsed JSON of ``source`` (a dict, JSON text, or a path).

    Raises
    ------
    InputError
        The file cannot be read.
    SchemaError
        Not JSON (with line and column), or not an object.
    """
    if isinstance(source, dict):
        return source, None
    text, path = source, None
    if not (isinstance(source, str) and source.lstrip().startswith("{")):
        from ..formats import read_text
        path = str(source)
        text = read_text(path)
    try:
        doc = decode_json(text, path)
    except SpecSyntaxError as exc:   # JSON's own errors, and numbers no float holds
        why = exc.message.removeprefix("malformed JSON: ")
        raise SchemaError(f"$: not JSON: {why}", path, exc.line, exc.column) from None
    if not isinstance(doc, dict):
        raise SchemaError(f"$: a {what} is a JSON object", path)
    return doc, path


def _need(doc, key, kinds, path, file):
    if key not in doc:
        raise SchemaError(f"{path}: missing key {key!r}", file)
    val = doc[key]
    if not _is(val, kinds):
        raise SchemaError(f"{path}.{key}: expected {_kind_name(kinds)},"
                          f" got {_json_type(val)}", file)
    return val


def _is(val, kinds) -> bool:
    for k in kinds:
        if k is int and isinstance(val, int) and not isinstance(val, bool):
            return True
        if k is not int and isinstance(val, k):
            return True
    return False


def _kind_name(kinds) -> str:
    names = {int: "an integer", bool: "a Boolean", str: "a string", list: "an array",
             dict: "an object", type(None): "null"}
    return " or ".join(names[k] for k in kinds)


def _json_type(val) -> str:
    if isinstance(val, bool):
        return "a Boolean"
    if isinstance(val, int):
        return "an integer"
    if isinstance(val, float):
        return "a number"
    if isinstance(val, str):
        return "a string"
    if isinstance(val, list):
        return "an array"
    if isinstance(val, dict):
        return "an object"
    return "null"


def check_variables(doc, spec, file=None) -> None:
    """Check that ``doc["variables"]`` declares exactly the spec's variables.

    Raises
    ------
    SchemaError
        A malformed entry, or a variable missing, extra, or of another
        owner, type or range than in the specification.
    """
    decl = _need(doc, "variables", (list,), "$", file)
    spec_vars = {v.name: v for v in spec.variables}
    seen = set()
    for k, entry in enumerate(decl):
        p = f"$.variables[{k}]"
        if not isinstance(entry, dict):
            raise SchemaError(f"{p}: expected an object, got {_json_type(entry)}", file)
        name = _need(entry, "name", (str,), p, file)
        owner = _need(entry, "owner", (str,), p, file)
        typ = _need(entry, "type", (str,), p, file)
        if typ not in ("bool", "int"):
            raise SchemaError(f"{p}.type: expected 'bool' or 'int', got {typ!r}", file)
        v = spec_vars.get(name)
        if v is None:
            raise SchemaError(f"{p}.name: variable {name!r} is not in the specification"
                              f" (it has {', '.join(sorted(spec_vars)) or 'none'})", file)
        if name in seen:
            raise SchemaError(f"{p}.name: variable {name!r} is declared twice", file)
        seen.add(name)
        if owner != v.owner:
            raise SchemaError(f"{p}.owner: {name} is owned by {v.owner} in the"
                              f" specification, not {owner}", file)
        if (typ == "bool") != v.is_bool:
            raise SchemaError(f"{p}.type: {name} is {v.describe()} in the specification", file)
        if typ == "int":
            lo = _need(entry, "lo", (int,), p, file)
            hi = _need(entry, "hi", (int,), p, file)
            if (lo, hi) != (v.lo, v.hi):
                raise SchemaError(f"{p}: {name} is {lo}..{hi} here but {v.lo}..{v.hi}"
                                  " in the specification", file)
    missing = [n for n in spec_vars if n not in seen]
    if missing:
        raise SchemaError(f"$.variables: missing {', '.join(missing)} of the specification",
                          file)


def read_strategy(source, spec) -> ExplicitStrategy:
    """Parse and validate an explicit strategy for ``spec``.

    Parameters
    ----------
    source : dict, str or path
        The document, its JSON text, or its file.
    spec : GR1Spec

    Returns
    -------
    ExplicitStrategy

    Raises
    ------
    SchemaError
        With the JSON path of the first structural problem.
    InputError
        The file cannot be read.
    """
    doc, file = load_json_document(source, "strategy")
    fmt = doc.get("format")
    if fmt != "gr1kit-strategy":
        raise SchemaError(f"$.format: expected 'gr1kit-strategy', got {fmt!r}", file)
    version = _need(doc, "version", (int,), "$", file)
    if version != 1:
        raise SchemaError(f"$.version: this gr1kit reads version 1, got {version}", file)
    semantics = doc.get("semantics")
    if semantics is not None and semantics not in SEMANTICS:
        raise SchemaError(f"$.semantics: expected one of {', '.join(SEMANTICS)},"
                          f" got {semantics!r}", file)
    check_variables(doc, spec, file)
    goals = _need(doc, "goals", (int,), "$", file)
    states = _need(doc, "states", (list,), "$", file)
    initial = _need(doc, "initial", (list,), "$", file)
    names = tuple(v.name for v in spec.variables)
    is_bool = {v.name: v.is_bool for v in spec.variables}
    fast = _states_at_once(states, initial, names, is_bool)
    if fast is not None:
        return ExplicitStrategy(names, semantics, goals, *fast)
    # Something is wrong: state by state, to name the first problem.
    index = {}
    ids, vals, goal, raw_succ = [], [], [], []
    for k, st in enumerate(states):
        p = f"$.states[{k}]"
        if not isinstance(st, dict):
            raise SchemaError(f"{p}: expected an object, got {_json_type(st)}", file)
        sid = _need(st, "id", (int, str), p, file)
        if sid in index:
            raise SchemaError(f"{p}.id: duplicate state id {sid!r}", file)
        index[sid] = k
        val = _need(st, "valuation", (dict,), p, file)
        row = []
        for n in names:
            if n not in val:
                raise SchemaError(f"{p}.valuation: missing variable {n!r}", file)
            x = val[n]
            if is_bool[n] and not isinstance(x, bool):
                raise SchemaError(f"{p}.valuation.{n}: expected a Boolean,"
                                  f" got {_json_type(x)}", file)
            if not is_bool[n] and not _is(x, (int,)):
                raise SchemaError(f"{p}.valuation.{n}: expected an integer,"
                                  f" got {_json_type(x)}", file)
            row.append(x)
        extra = [n for n in val if n not in is_bool]
        if extra:
            raise SchemaError(f"{p}.valuation.{extra[0]}: not a variable of the"
                              " specification", file)
        vals.append(tuple(row))
        ids.append(sid)
        goal.append(_need(st, "goal", (int,), p, file))
        succ = _need(st, "successors", (list,), p, file)
        raw_succ.append(succ)
    succs = []
    for k, succ in enumerate(raw_succ):
        row = []
        for m, t in enumerate(succ):
            if not _is(t, (int, str)) or t not in index:
                raise SchemaError(f"$.states[{k}].successors[{m}]: no state with id {t!r}",
                                  file)
            row.append(index[t])
        succs.append(tuple(row))
    init = []
    for m, t in enumerate(initial):
        if not _is(t, (int, str)) or t not in index:
            raise SchemaError(f"$.initial[{m}]: no state with id {t!r}", file)
        init.append(index[t])
    return ExplicitStrategy(names, semantics, goals, tuple(ids), tuple(vals),
                            tuple(goal), tuple(succs), tuple(init))


def _states_at_once(states, initial, names, is_bool):
    """``read_strategy``'s (ids, valuations, goal, successors, initial) of a
    well-formed document, or None if anything in it is not as the
    state-by-state reading would accept (which then names the first
    problem).  Each test here takes a whole column of the document in
    C (``map``, ``zip``, ``set``), not a value at a time in Python: a map's
    automaton has thousands of states of a hundred variables."""
    if not names or any(type(st) is not dict for st in states):
        return None
    try:
        ids = [st["id"] for st in states]
        vals = [st["valuation"] for st in states]
        goal = [st["goal"] for st in states]
        raw_succ = [st["successors"] for st in states]
    except KeyError:
        return None
    keys = set(names)
    if (not set(map(type, ids)) <= {int, str} or len(set(ids)) != len(ids)
            or set(map(type, vals)) - {dict} or any(v.keys() != keys for v in vals)
            or set(map(type, goal)) - {int} or set(map(type, raw_succ)) - {list}):
        return None
    rows = list(map(operator.itemgetter(*names), vals)) if len(names) > 1 else \
        [(v[names[0]],) for v in vals]
    for n, column in zip(names, zip(*rows) if rows else [()] * len(names)):
        if set(map(type, column)) - {bool if is_bool[n] else int}:
            return None
    index = {sid: k for k, sid in enumerate(ids)}
    targets = [t for succ in raw_succ for t in succ] + list(initial)
    if not set(map(type, targets)) <= {int, str}:
        return None
    try:
        succs = tuple(tuple(map(index.__getitem__, succ)) for succ in raw_succ)
        init = tuple(map(index.__getitem__, initial))
    except KeyError:
        return None
    return tuple(ids), tuple(rows), tuple(goal), succs, init
