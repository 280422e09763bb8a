"""Robot tasks compiled to GR(1), and the one reader of every specification file.

A task is structured English (:mod:`gr1kit.lang`) over a polygonal map
(:mod:`gr1kit.maps`): a gr1kit task file (:mod:`.task`) or an LTLMoP
project (:mod:`.ltlmop`).  :func:`compile_file` gives the
:class:`~gr1kit.lang.CompiledTask` (groups, re-synthesis triggers, what
re-synthesis needs) with its map; :func:`load_spec` reads any
specification file, compiling tasks here and reading the other formats
through :mod:`gr1kit.formats`:

``.slugsin``            slugs' prefix format
``.structuredslugs``    slugs' infix format with integers
``.json``               gr1kit specification JSON (``"format": "gr1kit-spec"``)
                        or a gr1kit task file (``"format": "gr1kit-task"``)
``.spec``               an LTLMoP project
"""
from __future__ import annotations

import os
from dataclasses import replace

from ..errors import InputError
from ..formats import read_text

TASK_FORMAT = "gr1kit-task"

# Loaded on first use: the English compiler and the geometry (lark,
# shapely, jsonschema) are not needed to read a slugs file.
_FROM_TASK = ("TASK_SCHEMA", "LoadedTask", "locative_region", "map_topology", "read_task",
              "task_from_document")


def __getattr__(name):
    if name in _FROM_TASK:
        from . import task
        return getattr(task, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["load_spec", "compile_file", "read_task", "task_from_document", "LoadedTask",
           "map_topology", "locative_region", "TASK_FORMAT", "TASK_SCHEMA",
           "SPEC_FILE_KINDS"]

#: What :func:`load_spec` reads, for messages.
SPEC_FILE_KINDS = (".slugsin, .structuredslugs, .json (gr1kit spec or task) or .spec"
                   " (LTLMoP)")


def load_spec(path: str, warn=None):
    """Load the GR(1) specification in ``path``, whatever its format.

    Parameters
    ----------
    path : str
    warn : callable, optional
        Called with each warning of the structured-English compiler (task
        files and LTLMoP projects), then with each warning of
        :func:`gr1kit.formats.lint.spec_warnings` (constant comparisons).

    Returns
    -------
    GR1Spec
        Validated; its ``semantics`` is what the file says (a task's
        options, LTLMoP's robotics, a spec document's ``"semantics"``),
        None for slugs' formats.

    Raises
    ------
    InputError
        Unknown format, or any error of the reader (with file, line, column).
    """
    spec = _load(path, warn)
    if warn is not None:
        from ..formats.lint import spec_warnings
        for w in spec_warnings(spec):
            warn(w)
    return spec


def _load(path: str, warn):
    ext = os.path.splitext(path)[1].lower()
    if ext == ".spec":
        return _warned(_ltlmop().read_ltlmop_project(path), warn).spec
    text = read_text(path)
    if ext == ".slugsin":
        from ..formats.slugsin import parse_slugsin
        return parse_slugsin(text, path)
    if ext == ".structuredslugs":
        from ..formats.structuredslugs import parse_structuredslugs
        return parse_structuredslugs(text, path)
    if ext == ".json" or text.lstrip().startswith("{"):
        from ..formats.jsonspec import SPEC_FORMAT, decode_json, parse_spec_json
        doc = decode_json(text, path)
        if isinstance(doc, dict) and doc.get("format") == TASK_FORMAT:
            from .task import task_from_document
            return _warned(task_from_document(doc, path).compiled, warn).spec
        return parse_spec_json(text, path, accepted=(SPEC_FORMAT, TASK_FORMAT))
    if text.lstrip().startswith("[") and "[INPUT]" in text or "[OUTPUT]" in text:
        # Section headers without a known extension: slugs, by content.
        from ..formats.slugsin import parse_slugsin
        from ..formats.structuredslugs import looks_structured, parse_structuredslugs
        if looks_structured(text):
            return parse_structuredslugs(text, path)
        return parse_slugsin(text, path)
    raise InputError(f"unknown file kind; expected {SPEC_FILE_KINDS}", path)


def _warned(task, warn):
    for w in task.warnings if warn is not None else ():
        warn(w)
    return task


def _ltlmop():
    from . import ltlmop
    return ltlmop


def compile_file(path: str, encoding: str | None = None):
    """Compile the task file or LTLMoP project ``path``.

    Parameters
    ----------
    path : str
        A gr1kit task file (``.json``) or an LTLMoP project (``.spec``).
    encoding : {"onehot", "int"}, optional
        The region encoding, instead of the file's.

    Returns
    -------
    (CompiledTask, Map or None)
        The map for task files (LTLMoP's map is the project's region file).

    Raises
    ------
    InputError
        Neither kind of file, or any error of its reader.
    """
    ext = os.path.splitext(path)[1].lower()
    if ext == ".spec":
        return _ltlmop().read_ltlmop_project(path, encoding), None
    if ext == ".json":
        from ..lang import recompile
        from .task import read_task
        loaded = read_task(path)
        task = loaded.compiled
        if encoding is not None and encoding != task.region_encoding:
            task = recompile(replace(task, options=replace(task.options, encoding=encoding)))
            task = replace(task, spec=replace(task.spec, name=loaded.compiled.spec.name))
        return task, loaded.map
    raise InputError("expected a gr1kit task file (.json) or an LTLMoP project (.spec)", path)
