"""Readers and writers of specification files.

:func:`load_spec` picks the reader from the file's extension or content:

``.slugsin``            slugs' prefix format
``.structuredslugs``    slugs' infix format with integers
``.json``               gr1kit specification JSON (``"format": "gr1kit-spec"``)
                        or a gr1kit task file (``"format": "gr1kit-task"``)
``.spec``               an LTLMoP project
"""
from __future__ import annotations

import json
import os

from ..errors import InputError

__all__ = ["load_spec", "read_text", "spec_semantics"]


def read_text(path: str) -> str:
    """Read a UTF-8 text file; a missing or unreadable file is an InputError."""
    try:
        with open(path, encoding="utf-8") as fh:
            return fh.read()
    except FileNotFoundError:
        raise InputError("no such file", path) from None
    except IsADirectoryError:
        raise InputError("is a directory, not a file", path) from None
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start})", path) from None
    except OSError as exc:
        raise InputError(exc.strerror or str(exc), path) from None


def load_spec(path: str, warn=None):
    """Load the GR(1) specification in ``path``, whatever its format.

    ``warn``, if given, is called with each warning of the structured-English
    compiler (task files and LTLMoP projects), so that a command can show
    them as ``gr1kit compile`` does, and then with each warning of
    :func:`gr1kit.formats.lint.spec_warnings` (constant comparisons).

    Raises
    ------
    InputError
        Unknown format, or any error of the reader (with file, line, column).
    """
    spec = _load_spec(path, warn)
    if warn is not None:
        from .lint import spec_warnings
        for w in spec_warnings(spec):
            warn(w)
    return spec


def _load_spec(path: str, warn):
    ext = os.path.splitext(path)[1].lower()
    text = read_text(path)
    if ext == ".slugsin":
        from .slugsin import parse_slugsin
        return parse_slugsin(text, path)
    if ext == ".structuredslugs":
        from .structuredslugs import parse_structuredslugs
        return parse_structuredslugs(text, path)
    if ext == ".spec":
        from .ltlmop import load_ltlmop_project
        return load_ltlmop_project(path, warn=warn)
    if ext == ".json" or text.lstrip().startswith("{"):
        from .jsonspec import load_json_document
        return load_json_document(text, path, warn=warn)
    if text.lstrip().startswith("[") and "[INPUT]" in text or "[OUTPUT]" in text:
        # Section headers without a known extension: slugs, by content.
        from .structuredslugs import looks_structured, parse_structuredslugs
        from .slugsin import parse_slugsin
        if looks_structured(text):
            return parse_structuredslugs(text, path)
        return parse_slugsin(text, path)
    raise InputError("unknown file kind; expected .slugsin, .structuredslugs, .json"
                     " (gr1kit spec or task) or .spec (LTLMoP)", path)


def spec_semantics(path: str):
    """The initial-condition semantics a file asks for, or None.

    LTLMoP projects use the robotics semantics; a task file may say.
    """
    ext = os.path.splitext(path)[1].lower()
    if ext == ".spec":
        return "robotics"
    if ext == ".json":
        try:
            with open(path, encoding="utf-8") as fh:
                doc = json.load(fh)
        except (OSError, ValueError):
            return None
        if isinstance(doc, dict):
            opts = doc.get("options") if isinstance(doc.get("options"), dict) else {}
            sem = opts.get("semantics") or doc.get("semantics")
            return sem if sem in ("standard", "robotics") else None
    return None
