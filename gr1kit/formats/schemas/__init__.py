"""JSON schemas of gr1kit's file formats, shipped as package data.

``spec.schema.json`` is the canonical schema of the specification format
(``docs/formats/spec-json.md``); ``docs/schemas/spec.schema.json`` is a copy
for readers of the documentation, and a test keeps the two identical.
"""
from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources

__all__ = ["load_schema"]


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
