"""Parse structured English into sentence trees (lark, Earley).

:func:`parse_program` reads a text one sentence per line (``#`` starts a
comment, blank lines are skipped; a line that stops before its sentence is
complete goes on on the next) and returns a frozen :class:`Program`.
Each :class:`Sentence` keeps its line, column and text, so that every
conjunct made from it can point back to it.  Parsing knows no proposition
names; :mod:`gr1kit.lang.compiler` resolves them.

Errors are :class:`~gr1kit.errors.SpecSyntaxError` naming the file, line
and column and what was expected there.

Examples
--------
>>> p = parse_program("visit r1\\n# a comment\\nalways not r2")
>>> [(s.line, s.text) for s in p.sentences]
[(1, 'visit r1'), (3, 'always not r2')]
"""
from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput

from ..errors import SpecSyntaxError

__all__ = ["Sentence", "Program", "Locative", "parse_program", "parse_sentence",
           "KEYWORDS", "locatives_of"]

_GRAMMAR = resources.files(__package__).joinpath("english.lark").read_text("utf-8")

#: Reserved words: never proposition names.
KEYWORDS = tuple(sorted({m.group(2).lower() for m in re.finditer(
    r"^([A-Z]+)\.2: /([a-z]+)\(", _GRAMMAR, re.M)}, key=lambda w: (-len(w), w)))

_FRIENDLY = {
    "NAME": "a name", "NUMBER": "a number", "PHRASE": "a condition such as 'you are sensing'",
    "EDGE": "'start of' or 'end of'", "COMMA": "','", "LPAR": "'('", "RPAR": "')'",
    "VBAR": "'|'", "AMPERSAND": "'&'", "BANG": "'!'", "$END": "end of sentence",
}


@dataclass(frozen=True)
class Sentence:
    """One parsed sentence: where it is, what it says, and its tree."""

    line: int
    column: int
    text: str
    tree: Tree


@dataclass(frozen=True)
class Locative:
    """A locative phrase needing a new region: ``near``, ``within`` or ``between``.

    ``name`` is the region proposition the phrase stands for.
    """

    kind: str
    args: tuple
    name: str


@dataclass(frozen=True)
class Program:
    """A parsed structured-English text."""

    sentences: tuple
    file: str | None = None
    text: str = ""

    @property
    def locatives(self) -> tuple:
        """The distinct locative phrases used, in order of appearance."""
        out = {}
        for s in self.sentences:
            for loc in locatives_of(s.tree):
                out.setdefault(loc.name, loc)
        return tuple(out.values())


def locative_name(kind: str, args) -> str:
    """The proposition name of a locative region, e.g. ``between_r1_and_r2``."""
    if kind == "near":
        return f"near_{args[0]}"
    if kind == "within":
        d = f"{args[0]:g}".replace(".", "p")
        return f"within_{d}_of_{args[1]}"
    return f"between_{args[0]}_and_{args[1]}"


def locatives_of(tree: Tree):
    """Yield the :class:`Locative` of each locative phrase in ``tree``."""
    for t in tree.iter_subtrees_topdown():
        if t.data == "near":
            args = (str(t.children[1]),)
        elif t.data == "within":
            args = (float(t.children[1]), str(t.children[3]))
        elif t.data == "between":
            args = (str(t.children[1]), str(t.children[3]))
        else:
            continue
        yield Locative(t.data, args, locative_name(t.data, args))


@lru_cache(maxsize=1)
def _parser() -> Lark:
    words = "|".join(re.escape(k) for k in KEYWORDS)
    grammar = _GRAMMAR.replace("RESERVED", words)
    return Lark(grammar, parser="earley", lexer="dynamic", start="start",
                propagate_positions=True, maybe_placeholders=False)


def _expected(exc: UnexpectedInput) -> str:
    names = set()
    for t in getattr(exc, "allowed", None) or getattr(exc, "expected", None) or ():
        names.add(_FRIENDLY.get(t, f"'{t.lower()}'" if t.isupper() else t))
    if not names:
        return ""
    names = sorted(names)
    if len(names) > 8:
        names = names[:8] + ["..."]
    return "; expected " + ", ".join(names)


def _suggest(text: str, upto: int) -> str:
    """A 'did you mean' for a misspelt keyword before column ``upto``."""
    for m in re.finditer(r"[A-Za-z][A-Za-z\-]*", text[:upto + 1]):
        w = m.group(0).lower()
        if w in KEYWORDS:
            continue
        close = difflib.get_close_matches(w, KEYWORDS, n=1, cutoff=0.8)
        if close:
            return f" (is {m.group(0)!r} a misspelt {close[0]!r}?)"
    return ""


class _EndsEarly(SpecSyntaxError):
    """A sentence that stops before it is complete (it may go on on the next line)."""


def parse_sentence(text: str, file: str | None = None, line: int = 1,
                   column: int = 1) -> Tree:
    """Parse one sentence; return its lark tree.

    Raises
    ------
    SpecSyntaxError
        With the file, line and column of the first word that does not fit.
    """
    try:
        return _parser().parse(text)
    except UnexpectedEOF as exc:
        col = len(text.rstrip()) + 1
        raise _EndsEarly(f"the sentence ends too early{_expected(exc)}"
                              f"{_suggest(text, col)}: {text.strip()!r}",
                              file, line, column + col - 1) from None
    except UnexpectedCharacters as exc:
        col = exc.column
        word = re.match(r"\S+", text[col - 1:])
        got = repr(word.group(0)) if word else "end of sentence"
        raise SpecSyntaxError(f"unexpected {got}{_expected(exc)}{_suggest(text, col)}:"
                              f" {text.strip()!r}", file, line, column + col - 1) from None
    except UnexpectedInput as exc:  # pragma: no cover - other lark errors
        col = getattr(exc, "column", 1) or 1
        raise SpecSyntaxError(f"cannot parse{_expected(exc)}: {text.strip()!r}",
                              file, line, column + col - 1) from None


def _clean(line: str) -> tuple:
    """Strip a comment and a final period; return (text, first column) or None."""
    code = line.split("#", 1)[0].rstrip()
    if not code.strip():
        return None
    if code.endswith("."):
        code = code[:-1]
    lead = len(code) - len(code.lstrip())
    body = code.strip()
    # LTLMoP drops commas outside group definitions and 'after each time'.
    if not re.match(r"(?i)(group|after\s+each\s+time)\b", body):
        body = body.replace(",", " ")
    return body, lead + 1


def parse_program(text: str, file: str | None = None, first_line: int = 1) -> Program:
    """Parse a structured-English text, one sentence per line.

    Parameters
    ----------
    text : str
        The sentences.
    file : str, optional
        For messages and sources.
    first_line : int
        The line number of the text's first line in ``file``.

    Raises
    ------
    SpecSyntaxError
        At the first sentence that does not parse.
    """
    out, pending = [], None          # (line, text so far) of an unfinished sentence
    lines = text.splitlines()
    for k, raw in enumerate(lines):
        if pending is None:
            if _clean(raw) is None:
                continue
            pending = (first_line + k, raw.split("#", 1)[0].rstrip())
        elif _clean(raw) is not None:
            pending = (pending[0], pending[1] + " " + raw.split("#", 1)[0].strip())
        else:
            continue
        line, code = pending
        body, col = _clean(code)
        try:
            tree = parse_sentence(body, file, line, col)
        except _EndsEarly:
            # A sentence may go on over several lines: a line that stops
            # before its sentence is complete (and not at a period) continues.
            if not code.endswith(".") and any(_clean(r) for r in lines[k + 1:]):
                continue
            raise
        out.append(Sentence(line, col, body, tree))
        pending = None
    return Program(tuple(out), file, text)
