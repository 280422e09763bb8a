"""Split slugs-style files into ``[SECTION]`` blocks of numbered lines."""
from __future__ import annotations

from ..errors import SpecSyntaxError
from ..logic.spec import PART_OF_SECTION, Conjunct, Source

__all__ = ["split_sections", "read_parts", "SLUGS_SECTIONS"]

SLUGS_SECTIONS = ("INPUT", "OUTPUT", "ENV_INIT", "SYS_INIT", "ENV_TRANS",
                  "SYS_TRANS", "ENV_LIVENESS", "SYS_LIVENESS")


def split_sections(text: str, path: str):
    """Return ``{section: [(line_no, column, text), ...]}``.

    Comment lines (``#`` first) and blank lines are dropped; a ``#`` later
    in a line starts a comment.  A section may appear more than once (its
    lines are appended, as slugs does).

    Raises
    ------
    SpecSyntaxError
        A line before the first section, or an unknown section name.
    """
    sections = {}
    current = None
    for no, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0]
        stripped = line.strip()
        if not stripped:
            continue
        col = len(line) - len(line.lstrip()) + 1
        if stripped.startswith("[") and stripped.endswith("]"):
            name = stripped[1:-1].strip().upper()
            if name not in SLUGS_SECTIONS:
                raise SpecSyntaxError(
                    f"unknown section [{stripped[1:-1]}]; expected one of "
                    + ", ".join(f"[{s}]" for s in SLUGS_SECTIONS), path, no, col)
            current = name
            sections.setdefault(name, [])
            continue
        if current is None:
            raise SpecSyntaxError("text before the first [SECTION] header", path, no, col)
        sections[current].append((no, col, stripped))
    return sections


def read_parts(sections: dict, path: str, parse_line) -> dict:
    """The six parts from :func:`split_sections` output: each line of a
    formula section is one conjunct, id ``SECTION:N`` (N from 1), parsed by
    ``parse_line(text, path, line, column)``."""
    parts = {}
    for section, part in PART_OF_SECTION.items():
        parts[part] = tuple(
            Conjunct(f"{section}:{k}", parse_line(line, path, no, col),
                     Source(path, no, col, line))
            for k, (no, col, line) in enumerate(sections.get(section, []), start=1))
    return parts
