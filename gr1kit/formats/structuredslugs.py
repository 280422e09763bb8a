"""slugs' ``.structuredslugs`` format: infix formulas, integer variables.

Sections as in ``.slugsin``; a variable is ``name`` or ``name:lo...hi``;
each line of a formula section is one conjunct (id ``SECTION:N``), parsed
with gr1kit's infix grammar, which follows slugs' operator precedence; a
line in slugsin's prefix notation is accepted as slugs' compiler does.
"""
from __future__ import annotations

import re

from ..errors import SpecSyntaxError
from ..logic.parser import parse_formula
from ..logic.spec import GR1Spec, Variable, validate_spec, whole_number
from ._sections import read_parts, split_sections

__all__ = ["parse_structuredslugs", "looks_structured"]

_INT_DECL = re.compile(r"^([A-Za-z_][A-Za-z0-9_@.]*)\s*:\s*(-?\d+)\s*\.\.\.?\s*(-?\d+)$")
_BOOL_DECL = re.compile(r"^[A-Za-z_][A-Za-z0-9_@.]*$")


def looks_structured(text: str) -> bool:
    """Guess: infix operators or integer declarations mean structured slugs."""
    return bool(re.search(r"^\s*[A-Za-z_][\w@.]*\s*:\s*-?\d+\s*\.\.", text, re.M)
                or re.search(r"(->|<->|[=<>]|\w\s*[&|]\s*\w)", text))


def _parse_line(line, path, no, col):
    """Infix first; like slugs' compiler, a line in slugsin's prefix
    notation is accepted too (``| ! a b``)."""
    try:
        return parse_formula(line, path, no, col)
    except SpecSyntaxError as infix_error:
        if line.split()[0] in ("!", "&", "|", "^", "$"):
            from .slugsin import parse_prefix
            try:
                return parse_prefix(line, path, no, col)
            except SpecSyntaxError:
                pass
        raise infix_error


def parse_structuredslugs(text: str, path: str = "<structuredslugs>") -> GR1Spec:
    """Read a ``.structuredslugs`` document into a validated :class:`GR1Spec`."""
    sections = split_sections(text, path)
    variables = []
    for section, owner in (("INPUT", "env"), ("OUTPUT", "sys")):
        for no, col, line in sections.get(section, []):
            m = _INT_DECL.match(line)
            if m:
                try:
                    lo, hi = whole_number(m.group(2)), whole_number(m.group(3))
                except ValueError as exc:
                    raise SpecSyntaxError(str(exc), path, no, col) from None
                if lo > hi:
                    raise SpecSyntaxError(f"empty range {lo}...{hi} for {m.group(1)}",
                                          path, no, col)
                variables.append(Variable(m.group(1), owner, lo, hi))
            elif _BOOL_DECL.match(line):
                variables.append(Variable(line, owner))
            else:
                raise SpecSyntaxError(f"expected a variable 'name' or 'name:lo...hi', got"
                                      f" {line!r}", path, no, col)
    parts = read_parts(sections, path, _parse_line)
    return validate_spec(GR1Spec(variables=tuple(variables), name=path, **parts))
