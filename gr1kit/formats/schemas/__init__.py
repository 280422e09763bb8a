"""JSON schemas of gr1kit's file formats, shipped as package data.

``spec.schema.json`` is the canonical schema of the specification format
(``docs/formats/spec-json.md``); ``docs/schemas/spec.schema.json`` is a copy
for readers of the documentation, and a test keeps the two identical.
"""
from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources

__all__ = ["load_schema", "validate_document", "jsonpath"]


@lru_cache(maxsize=None)
def _load(name: str) -> str:
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def load_schema(name: str) -> dict:
    """Return the schema ``name`` (e.g. ``"spec.schema.json"``) as a new dict.

    Raises
    ------
    FileNotFoundError
        If gr1kit ships no schema of that name.
    """
    return json.loads(_load(name))


def jsonpath(parts) -> str:
    """``$.a[0].b`` for the path parts ``("a", 0, "b")``.

    >>> jsonpath(("events", 2, "set"))
    '$.events[2].set'
    """
    out = "$"
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else f".{p}"
    return out


def validate_document(doc, schema: dict, path: str, one_of: str | None = None) -> None:
    """Check ``doc`` against the JSON Schema ``schema``.

    The error reported is the deepest one (the most specific place), as
    one line: the JSON path and what is wrong there.

    Parameters
    ----------
    one_of : str, optional
        The message for a failed top-level ``oneOf`` (jsonschema's own
        says only that the document matched none or several).

    Raises
    ------
    SchemaError
        Naming ``path`` and the JSON path.
    """
    from jsonschema import Draft202012Validator

    from ...errors import SchemaError
    errors = sorted(Draft202012Validator(schema).iter_errors(doc),
                    key=lambda e: (len(e.absolute_path), list(map(str, e.absolute_path))))
    if not errors:
        return
    e = max(errors, key=lambda e: len(e.absolute_path))
    msg = e.message
    if e.validator == "oneOf" and not e.absolute_path and one_of:
        msg = one_of
    elif e.validator == "additionalProperties":
        allowed = sorted((e.schema.get("properties") or {}))
        msg = f"{e.message}; allowed: {', '.join(allowed)}"
    raise SchemaError(f"{jsonpath(e.absolute_path)}: {msg}", path)
