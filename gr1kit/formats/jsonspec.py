"""The gr1kit specification JSON format (``gr1kit-spec``, version 1), in and out.

The format is described in ``docs/formats/spec-json.md`` and its schema is
``schemas/spec.schema.json`` beside this module.  In short::

    {"format": "gr1kit-spec", "version": 1, "name": "door",
     "variables": {"env": ["person"], "sys": ["open", "speed:0..3"]},
     "sys_safety": ["person -> open'",
                    {"id": "slow", "formula": "open -> speed <= 1",
                     "source": {"file": "door.txt", "line": 2,
                                "sentence": "Go slowly through the door."}}],
     "sys_liveness": ["open"]}

Guarantees
----------
- ``parse_spec_json(dump_spec_json(spec), path) == spec`` for every
  valid ``spec`` whose formulas are built with the flattening constructors
  (what every reader produces) and whose environment variables come before
  its system variables (the document lists them apart).  Ids, names and
  sources are kept.
- Every error is one line: the file, the line and column in the JSON text,
  the JSON path (``$.sys_safety[2]``) and what was expected there.  A
  formula's syntax error points at the offending character inside the JSON
  string, escapes (``\\n``, ``\\u0041``) taken into account.
- A conjunct written without ``"source"`` gets the JSON file as its source
  (file, line and column of the formula's first character, and its text),
  so later errors and unrealizable cores point into the file.
"""
from __future__ import annotations

import bisect
import difflib
import json
import os
import re
from functools import lru_cache

from jsonschema import Draft202012Validator

from ..errors import InputError, SchemaError, SpecSyntaxError
from ..files import decode_json, write_text_atomic
from ..logic.parser import RESERVED_WORDS, is_name, parse_formula
from ..logic.printer import to_text
from ..logic.spec import (PARTS, SECTION_OF_PART, Exploration, GR1Spec, Source, whole_number,
                          Variable, make_conjuncts, validate_spec)
from .schemas import load_schema

__all__ = [
    "SPEC_FORMAT", "SPEC_VERSION", "decode_json", "parse_spec_json", "load_spec_json",
    "spec_from_document", "spec_to_document", "dump_spec_json",
    "write_spec_json",
]

SPEC_FORMAT = "gr1kit-spec"
SPEC_VERSION = 1

_SHORTHAND = re.compile(r"([A-Za-z_][A-Za-z0-9_@.]*)(?::(-?[0-9]+)\.\.(-?[0-9]+))?\Z")
_SOURCE_FIELDS = ("file", "line", "column", "text", "sentence")


# ---------------------------------------------------------------- reading

def parse_spec_json(text: str, path: str = "<string>", *,
                    accepted: tuple = (SPEC_FORMAT,)) -> GR1Spec:
    """Read the ``gr1kit-spec`` document ``text``.

    Parameters
    ----------
    text : str
        The content of the file.
    path : str
        The file's name, for messages and sources.
    accepted : tuple of str
        The ``"format"`` values a refusal names as valid (a caller that
        also reads other documents, as :func:`gr1kit.tasks.load_spec` does
        task files, lists them).

    Returns
    -------
    GR1Spec
        Validated (:func:`~gr1kit.logic.spec.validate_spec`).

    Raises
    ------
    SpecSyntaxError
        Malformed JSON (with line and column), or a formula that does not
        parse (pointing into the JSON string).
    SchemaError
        A document that does not follow the schema, or whose ``"format"``
        is not ``gr1kit-spec``.
    SpecSemanticError, FragmentError
        From validation.

    Examples
    --------
    >>> spec = parse_spec_json('{"format": "gr1kit-spec", "version": 1,'
    ...     ' "variables": {"sys": ["a"]}, "sys_liveness": ["a"]}', "a.json")
    >>> spec.sys_liveness[0].id
    'SYS_LIVENESS:1'
    """
    doc = decode_json(text, path)
    locator = _Locator(text)
    if isinstance(doc, dict) and doc.get("format") == SPEC_FORMAT:
        return _read_spec(doc, path, locator)
    _refuse_format(doc, path, locator, valid=accepted)


def load_spec_json(path: str) -> GR1Spec:
    """Read the ``gr1kit-spec`` file ``path`` (see :func:`parse_spec_json`)."""
    from . import read_text
    return parse_spec_json(read_text(path), path)


def spec_from_document(doc, path: str | None = None) -> GR1Spec:
    """Build a validated spec from an already decoded ``gr1kit-spec`` document.

    Errors name the JSON path but, without the text, no line or column.
    """
    if not (isinstance(doc, dict) and doc.get("format") == SPEC_FORMAT):
        _refuse_format(doc, path, None, valid=(SPEC_FORMAT,))
    return _read_spec(doc, path, None)


def _refuse_format(doc, path, locator, valid=(SPEC_FORMAT,)):
    choices = ", ".join(json.dumps(f) for f in valid)
    if not isinstance(doc, dict):
        raise _schema_error(path, locator, (), f"expected an object with \"format\": one of"
                            f" {choices}, got {_kind(doc)}")
    if "format" not in doc:
        raise _schema_error(path, locator, (), f"missing \"format\"; expected one of {choices}")
    raise _schema_error(path, locator, ("format",),
                        f"unknown format {json.dumps(doc['format'])}; expected one of {choices}")


def _read_spec(doc: dict, path: str | None, locator: "_Locator | None") -> GR1Spec:
    _check_schema(doc, path, locator)
    variables = _read_variables(doc["variables"], path, locator)
    parts = {}
    located = {}
    for part in PARTS:
        formulas, sources, ids, json_sources = [], [], [], []
        for i, item in enumerate(doc.get(part, [])):
            jpath = (part, i)
            if isinstance(item, str):
                item = {"formula": item}
                fpath = jpath
            else:
                fpath = jpath + ("formula",)
            formula_text = item["formula"]
            formulas.append(_parse(formula_text, path, locator, fpath))
            here = _formula_source(formula_text, path, locator, fpath)
            json_sources.append(here)
            if "source" in item:
                sources.append(Source(**{k: item["source"].get(k) for k in _SOURCE_FIELDS}))
            else:
                sources.append(here)
            ids.append(item.get("id"))
        parts[part] = make_conjuncts(part, formulas, sources, ids)
        located[part] = make_conjuncts(part, formulas, json_sources, ids)
    name = doc.get("name", path if path is not None else "<spec>")
    semantics = doc.get("semantics")
    exploration = _read_exploration(doc.get("exploration"), variables, path, locator)
    spec = GR1Spec(variables=variables, name=name, semantics=semantics,
                   exploration=exploration, **parts)
    # Validate a twin whose sources are positions in this file, so that a
    # type or fragment error points at the JSON string the user can edit,
    # even for conjuncts whose recorded source is an English sentence.
    validate_spec(GR1Spec(variables=variables, name=name, **located))
    return spec


def _read_exploration(block, variables, path, locator) -> "Exploration | None":
    """The ``"exploration"`` block (schema-checked), its names checked
    against the variables: a trigger's sensor is an env variable, its
    action a sys variable, its group one of the block's groups."""
    if block is None:
        return None
    owners = {v.name: v.owner for v in variables}
    for i, t in enumerate(block["triggers"]):
        for key, owner in (("sensor", "env"), ("action", "sys")):
            if owners.get(t[key]) != owner:
                raise _schema_error(path, locator, ("exploration", "triggers", i, key),
                                    f"{t[key]!r} is not a declared {owner} variable")
        if t["group"] is not None and t["group"] not in block["groups"]:
            raise _schema_error(path, locator, ("exploration", "triggers", i, "group"),
                                f"{t['group']!r} is not one of the block's groups")
    return Exploration(
        groups=tuple((g, tuple(members)) for g, members in block["groups"].items()),
        triggers=tuple((t["sensor"], t["action"], t["group"]) for t in block["triggers"]),
        order=block["order"])


def _read_variables(block: dict, path, locator) -> tuple:
    out = []
    seen = {}
    for owner in ("env", "sys"):
        for i, item in enumerate(block.get(owner, [])):
            jpath = ("variables", owner, i)
            if isinstance(item, str):
                m = _SHORTHAND.match(item)
                name = m.group(1)
                try:
                    lo = None if m.group(2) is None else whole_number(m.group(2))
                    hi = None if m.group(3) is None else whole_number(m.group(3))
                except ValueError as exc:
                    raise _schema_error(path, locator, jpath, str(exc)) from None
            else:
                name = item["name"]
                lo = int(item["lo"]) if item["type"] == "int" else None
                hi = int(item["hi"]) if item["type"] == "int" else None
            if name in RESERVED_WORDS:
                raise _schema_error(path, locator, jpath,
                                    f"{json.dumps(name)} is a reserved word and cannot name a variable"
                                    f" (reserved: {', '.join(sorted(RESERVED_WORDS))})")
            if lo is not None and lo > hi:
                raise _schema_error(path, locator, jpath,
                                    f"variable {name}: empty range {lo}..{hi} (lo must be <= hi)")
            if name in seen:
                raise _schema_error(path, locator, jpath,
                                    f"variable {name} is declared twice (also at"
                                    f" {_jsonpath(seen[name])})")
            seen[name] = jpath
            out.append(Variable(name, owner, lo, hi))
    return tuple(out)


def _parse(formula_text: str, path, locator, jpath):
    try:
        return parse_formula(formula_text)
    except InputError as exc:
        line, column = None, None
        if locator is not None and exc.line is not None:
            index = _index_in(formula_text, exc.line, exc.column or 1)
            line, column = locator.in_string(jpath, index)
        raise type(exc)(f"{_jsonpath(jpath)}: {exc.message}", path, line, column) from None


def _formula_source(formula_text, path, locator, jpath) -> Source:
    if locator is None:
        return Source(file=path, text=formula_text)
    line, column = locator.in_string(jpath, 0)
    return Source(file=path, line=line, column=column, text=formula_text)


def _index_in(text: str, line: int, column: int) -> int:
    """The index in ``text`` of 1-based ``line``, ``column``."""
    start = 0
    for _ in range(line - 1):
        nl = text.find("\n", start)
        if nl < 0:
            break
        start = nl + 1
    return min(start + column - 1, len(text))


# ---------------------------------------------------------------- schema

@lru_cache(maxsize=1)
def _validator() -> Draft202012Validator:
    return Draft202012Validator(load_schema("spec.schema.json"))


def _check_schema(doc, path, locator) -> None:
    if locator is not None and locator.duplicates:
        jpath = locator.duplicates[0]
        raise _schema_error(path, locator, jpath,
                            f"key {json.dumps(jpath[-1])} appears twice in one object")
    errors = list(_validator().iter_errors(doc))
    if not errors:
        return

    def order(err):
        where = locator.offset(tuple(err.absolute_path)) if locator is not None else 0
        return (where, len(err.absolute_path))

    err = _most_specific(min(errors, key=order))
    jpath, message = _explain(err)
    raise _schema_error(path, locator, jpath, message)


def _most_specific(err):
    """Descend through ``oneOf`` to the branch the instance was meant for."""
    while err.validator in ("oneOf", "anyOf") and err.context:
        branches = {}
        for sub in err.context:
            branches.setdefault(sub.schema_path[0], []).append(sub)
        plausible = [subs for subs in branches.values() if not any(_rules_out(s) for s in subs)]
        if len(plausible) != 1:
            return err
        err = min(plausible[0], key=lambda s: (len(s.absolute_path), list(s.schema_path)))
    return err


def _rules_out(sub) -> bool:
    """True if ``sub`` shows that its branch is the wrong one altogether.

    The wrong JSON type at the instance itself, or the wrong value of a
    discriminating constant (``"type": "int"`` vs ``"bool"``).
    """
    depth = len(sub.relative_path)
    return (sub.validator == "type" and depth == 0) or (sub.validator == "const" and depth == 1)


def _explain(err) -> tuple:
    jpath = tuple(err.absolute_path)
    schema = err.schema if isinstance(err.schema, dict) else {}
    if err.validator == "required":
        missing = [k for k in err.validator_value if k not in err.instance]
        return jpath, "missing " + ", ".join(json.dumps(k) for k in missing)
    if err.validator == "additionalProperties":
        known = list(schema.get("properties", {}))
        extra = [k for k in err.instance if k not in known]
        key = extra[0]
        close = difflib.get_close_matches(key, known, n=1)
        hint = (f"did you mean {json.dumps(close[0])}?" if close else
                "expected one of " + ", ".join(json.dumps(k) for k in known))
        return jpath + (key,), f"unknown key {json.dumps(key)}; {hint}"
    if "x-expected" in schema:
        return jpath, f"expected {schema['x-expected']}, got {_kind(err.instance)}"
    return jpath, err.message.splitlines()[0][:200]


def _kind(value) -> str:
    if isinstance(value, bool) or value is None:
        return json.dumps(value)
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, str):
        shown = value if len(value) <= 40 else value[:37] + "..."
        return f"the string {json.dumps(shown)}"
    if isinstance(value, list):
        return "a list"
    return "an object"


def _jsonpath(jpath) -> str:
    out = "$"
    for step in jpath:
        if isinstance(step, int):
            out += f"[{step}]"
        elif re.fullmatch(r"[A-Za-z_$][A-Za-z0-9_$]*", step):
            out += f".{step}"
        else:
            out += f"[{json.dumps(step)}]"
    return out


def _schema_error(path, locator, jpath, message) -> SchemaError:
    line = column = None
    if locator is not None:
        line, column = locator.position(locator.offset(tuple(jpath)))
    return SchemaError(f"{_jsonpath(jpath)}: {message}", path, line, column)


class _Locator:
    """Where each value of a (valid) JSON text starts.

    ``offsets`` maps a JSON path (a tuple of keys and indices) to the
    character offset of its value; ``duplicates`` lists the paths of keys
    that occur twice in one object (``json.loads`` silently keeps the last).
    """

    _WS = re.compile(r"[ \t\n\r]*")
    _SCALAR = re.compile(r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?|true|false|null")

    def __init__(self, text: str):
        self.text = text
        self.offsets = {}
        self.duplicates = []
        self._lines = [0] + [m.end() for m in re.finditer("\n", text)]
        try:
            self._value(0, ())
        except (IndexError, AttributeError, ValueError):  # pragma: no cover
            pass  # not valid JSON: json.loads reports it first

    def _skip(self, i: int) -> int:
        return self._WS.match(self.text, i).end()

    def _value(self, i: int, path: tuple) -> int:
        text = self.text
        i = self._skip(i)
        self.offsets[path] = i
        c = text[i]
        if c == "{":
            i = self._skip(i + 1)
            if text[i] == "}":
                return i + 1
            seen = set()
            while True:
                key, i = json.decoder.scanstring(text, self._skip(i) + 1)
                if key in seen:
                    self.duplicates.append(path + (key,))
                seen.add(key)
                i = self._skip(i) + 1  # the colon
                i = self._skip(self._value(i, path + (key,)))
                if text[i] == "}":
                    return i + 1
                i += 1  # the comma
        if c == "[":
            i = self._skip(i + 1)
            if text[i] == "]":
                return i + 1
            n = 0
            while True:
                i = self._skip(self._value(i, path + (n,)))
                n += 1
                if text[i] == "]":
                    return i + 1
                i += 1
        if c == '"':
            return json.decoder.scanstring(text, i + 1)[1]
        return self._SCALAR.match(text, i).end()

    def offset(self, jpath: tuple) -> int:
        """Offset of the value at ``jpath``, or of its nearest ancestor."""
        while jpath not in self.offsets and jpath:
            jpath = jpath[:-1]
        return self.offsets.get(jpath, 0)

    def position(self, offset: int) -> tuple:
        """1-based (line, column) of ``offset``."""
        line = bisect.bisect_right(self._lines, offset)
        return line, offset - self._lines[line - 1] + 1

    def in_string(self, jpath: tuple, index: int) -> tuple:
        """(line, column) of character ``index`` of the string at ``jpath``.

        Escapes are one character of the string but several of the text.
        """
        text = self.text
        i = self.offset(jpath) + 1  # past the opening quote
        k = 0
        while k < index and text[i] != '"':
            if text[i] == "\\":
                if text[i + 1] == "u":
                    code = int(text[i + 2:i + 6], 16)
                    i += 6
                    if 0xD800 <= code < 0xDC00 and text[i:i + 2] == "\\u":
                        i += 6  # a surrogate pair is one character
                else:
                    i += 2
            else:
                i += 1
            k += 1
        return self.position(i)


# ---------------------------------------------------------------- writing

def spec_to_document(spec: GR1Spec, *, sources: bool = True) -> dict:
    """The ``gr1kit-spec`` document of ``spec``, as a dict.

    Parameters
    ----------
    spec : GR1Spec
    sources : bool
        Write each conjunct's source (``"source": {}`` when it has none), so
        that reading the document back gives ``spec``.  Without sources a
        conjunct with its default id is a plain formula string.

    Raises
    ------
    InputError
        A variable name that the formula language cannot spell (see
        :func:`~gr1kit.logic.parser.is_name`).
    """
    variables = {"env": [], "sys": []}
    for v in spec.variables:
        if not is_name(v.name):
            raise InputError(f"variable {v.name!r} cannot be written in a gr1kit-spec"
                             " document: not a name of the formula language", spec.name)
        variables[v.owner].append(v.describe())
    doc = {"format": SPEC_FORMAT, "version": SPEC_VERSION, "name": spec.name}
    if spec.semantics is not None:
        doc["semantics"] = spec.semantics
    if spec.exploration is not None:
        e = spec.exploration
        doc["exploration"] = {
            "groups": {g: list(members) for g, members in e.groups},
            "triggers": [{"sensor": s, "action": a, "group": g} for s, a, g in e.triggers],
            "order": e.order}
    doc["variables"] = variables
    for part in PARTS:
        items = []
        for i, c in enumerate(spec.part(part)):
            item = {}
            if c.id != f"{SECTION_OF_PART[part]}:{i + 1}":
                item["id"] = c.id
            item["formula"] = to_text(c.formula)
            if sources:
                item["source"] = {k: getattr(c.source, k) for k in _SOURCE_FIELDS
                                  if getattr(c.source, k) is not None}
            items.append(item if len(item) > 1 else item["formula"])
        doc[part] = items
    return doc


def dump_spec_json(spec: GR1Spec, *, sources: bool = True) -> str:
    """The ``gr1kit-spec`` text of ``spec`` (see :func:`spec_to_document`).

    Examples
    --------
    >>> from gr1kit.logic import Var, Variable, make_conjuncts
    >>> spec = GR1Spec(variables=(Variable("a", "sys"),),
    ...                sys_liveness=make_conjuncts("sys_liveness", [Var("a")]),
    ...                name="tiny")
    >>> print(dump_spec_json(spec, sources=False), end="")
    {
      "format": "gr1kit-spec",
      "version": 1,
      "name": "tiny",
      "variables": {"env": [], "sys": ["a"]},
      "env_init": [],
      "sys_init": [],
      "env_safety": [],
      "sys_safety": [],
      "env_liveness": [],
      "sys_liveness": [
        "a"
      ]
    }
    >>> parse_spec_json(dump_spec_json(spec)) == spec
    True
    """
    doc = spec_to_document(spec, sources=sources)
    lines = ["{"]
    items = list(doc.items())
    for n, (key, value) in enumerate(items):
        comma = "," if n + 1 < len(items) else ""
        if key in PARTS and value:
            lines.append(f"  {json.dumps(key)}: [")
            for m, item in enumerate(value):
                sep = "," if m + 1 < len(value) else ""
                lines.append(f"    {json.dumps(item, ensure_ascii=False)}{sep}")
            lines.append(f"  ]{comma}")
        else:
            lines.append(f"  {json.dumps(key)}: {json.dumps(value, ensure_ascii=False)}{comma}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def write_spec_json(spec: GR1Spec, path: str, *, sources: bool = True) -> None:
    """Write ``spec`` to ``path`` as ``gr1kit-spec`` JSON, atomically.

    The file is replaced only once the whole text is written, so a reader
    never sees half a specification.

    Raises
    ------
    InputError
        The directory cannot be written, or see :func:`spec_to_document`.
    """
    write_text_atomic(path, dump_spec_json(spec, sources=sources), _file_mode(path))


def _file_mode(path: str) -> int:
    """The mode ``open(path, "w")`` would give: the old file's, else by umask."""
    try:
        return os.stat(path).st_mode & 0o777
    except OSError:
        mask = os.umask(0o022)
        os.umask(mask)
        return 0o666 & ~mask
