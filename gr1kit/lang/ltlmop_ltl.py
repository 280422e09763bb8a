"""LTLMoP's LTL dialect: the text of a project with ``parser: ltl``.

LTLMoP (``specCompiler._writeLTLFile``) deletes ``#`` comments, splits the
text at the first line of dashes into the environment's part and the
system's, and conjoins the lines of each part.  Each formula is in the
grammar of LTLMoP's LTL parser (``LTLParser/grammar.wi``, here
``ltlmop_ltl.lark``): ``[]``, ``<>``, ``next``, ``!``/``~``, ``&`` (``&&``,
``*``, ``/\\``), ``|`` (``||``, ``+``, ``\\/``), ``^``, ``->`` (``-->``), and
``<->`` (``<-->``, ``=``: equivalence between formulas, the loosest
operator), ``TRUE`` and ``FALSE``; names may carry LTLMoP's ``e.``/``s.``
prefixes and are kept as written (``Var("e.sbit0")``), for the project
reader to resolve against its propositions and map.

Where gr1kit is stricter: ``U`` and ``W`` are refused (not GR(1)), and so
is a chain ``a -> b -> c`` without parentheses (LTLMoP's grammar reads it
``(a -> b) -> c``, most LTL tools ``a -> (b -> c)``).  Where it is more
lenient: a formula may go on over several lines; a line that ends before
its formula does (an open parenthesis, a trailing operator) continues on
the next.

Examples
--------
>>> from gr1kit.logic.printer import to_text
>>> to_text(parse_ltlmop_formula("[](next(s.a) = (e.b = next(e.b)))"))
"G (s.a' <-> (e.b <-> e.b'))"
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import lark
from lark import Lark, Transformer

from ..errors import FragmentError, SpecSyntaxError
from ..logic.ast import (FALSE, TRUE, Iff, Implies, Not, Temporal, Var, Xor, conj, disj,
                         prime)

__all__ = ["LtlLine", "parse_ltlmop_formula", "parse_ltlmop_ltl"]

_TOKENS = {"BIIMP": "'<->'", "IMP": "'->'", "XOR": "'^'", "OR": "'|'", "AND": "'&'",
           "NOT": "'!'", "NEXT": "'next'", "ALWAYS": "'[]'", "EVENTUALLY": "'<>'",
           "UNTIL": "'U'", "TRUE": "'TRUE'", "FALSE": "'FALSE'", "NAME": "a name",
           "LPAR": "'('", "RPAR": "')'", "$END": "end of formula"}


@dataclass(frozen=True)
class LtlLine:
    """One formula of the text: where it starts, what it says, its formula."""

    side: str           # "env" or "sys"
    line: int
    column: int
    text: str
    formula: object


class _Refused(Exception):
    def __init__(self, message, token, kind=SpecSyntaxError):
        super().__init__(message)
        self.message, self.token, self.kind = message, token, kind


class _Build(Transformer):
    def biimp_chain(self, items):
        out = items[0]
        for k in range(2, len(items), 2):
            out = Iff(out, items[k])
        return out

    def imp_chain(self, items):
        if len(items) > 3:
            raise _Refused("a chain of '->' without parentheses: LTLMoP's grammar reads"
                           " 'a -> b -> c' as '(a -> b) -> c', other tools as"
                           " 'a -> (b -> c)'; add parentheses", items[3])
        return Implies(items[0], items[2]) if len(items) == 3 else items[0]

    def xor_chain(self, items):
        out = items[0]
        for k in range(2, len(items), 2):
            out = Xor(out, items[k])
        return out

    def or_chain(self, items):
        return disj(*items[0::2])

    def and_chain(self, items):
        return conj(*items[0::2])

    def until_chain(self, items):
        if len(items) == 1:
            return items[0]
        raise _Refused(f"'{items[1]}' (until) is not GR(1)", items[1], FragmentError)

    def not_op(self, items):
        return Not(items[1])

    def next_op(self, items):
        try:
            return prime(items[1])
        except ValueError as exc:
            raise _Refused(f"{exc}: next may be applied at most once (GR(1))", items[0],
                           FragmentError) from None

    def always_op(self, items):
        return Temporal("G", (items[1],))

    def eventually_op(self, items):
        return Temporal("F", (items[1],))

    def true_(self, items):
        return TRUE

    def false_(self, items):
        return FALSE

    def name(self, items):
        return Var(str(items[0]))


@lru_cache(maxsize=1)
def _parser() -> Lark:
    grammar = resources.files(__package__).joinpath("ltlmop_ltl.lark").read_text("utf-8")
    return Lark(grammar, parser="lalr", lexer="contextual", transformer=_Build(),
                maybe_placeholders=False)


class _EndsEarly(SpecSyntaxError):
    """The formula ends before it is complete (it may go on on the next line)."""


def parse_ltlmop_formula(text: str, file: str | None = None, line: int = 1,
                         column: int = 1):
    """Parse one formula of LTLMoP's LTL dialect.

    Returns
    -------
    Formula
        Names as written (with their ``e.``/``s.`` prefix); ``next(f)``
        primes the variables of ``f``.

    Raises
    ------
    SpecSyntaxError
        With the line and column of the token that does not fit (counted
        from ``line``, ``column`` for text that starts inside a file).
    FragmentError
        ``U``, ``W``, or ``next`` inside ``next``.
    """
    def place(tok):
        tl, tc = getattr(tok, "line", None), getattr(tok, "column", None)
        if tl is None or tl == -1:
            lines = text.split("\n")
            tl, tc = len(lines), len(lines[-1].rstrip()) + 1
        return (line, column + tc - 1) if tl == 1 else (line + tl - 1, tc)

    try:
        return _parser().parse(text)
    except _Refused as exc:
        raise exc.kind(exc.message, file, *place(exc.token)) from None
    except lark.exceptions.UnexpectedToken as exc:
        expected = sorted({_TOKENS.get(t, t) for t in exc.accepts or exc.expected})
        if exc.token.type == "$END":
            raise _EndsEarly("the formula ends too early; expected " + ", ".join(expected),
                             file, *place(None)) from None
        raise SpecSyntaxError(f"unexpected {str(exc.token)!r}; expected "
                              + ", ".join(expected), file, *place(exc.token)) from None
    except lark.exceptions.UnexpectedCharacters as exc:
        ln, col = place(exc)
        raise SpecSyntaxError(f"unexpected character {exc.char!r}", file, ln, col) from None
    except lark.exceptions.UnexpectedEOF:
        raise _EndsEarly("the formula ends too early", file, *place(None)) from None


_DASHES = re.compile(r"^\s*-+\s*$")


def parse_ltlmop_ltl(text: str, file: str | None = None, first_line: int = 1) -> tuple:
    """Parse the text of a ``parser: ltl`` project.

    Parameters
    ----------
    text : str
        Environment formulas, a line of dashes, system formulas; ``#``
        starts a comment.
    file : str, optional
    first_line : int
        The line of ``file`` the text starts on.

    Returns
    -------
    tuple of LtlLine
        In text order, each with its side.

    Raises
    ------
    SpecSyntaxError
        No line of dashes, a second one, or a formula that does not parse
        (a formula still open at the end of its part is reported where it
        starts).
    """
    out, side, seen_dash = [], "env", False
    pending = None          # (line, column, text so far) of an unfinished formula
    lines = text.split("\n")
    for k, raw in enumerate(lines):
        no = first_line + k
        code = raw.split("#", 1)[0]
        if _DASHES.match(code):
            if pending is not None:
                parse_ltlmop_formula(pending[2], file, pending[0], pending[1])
            if seen_dash:
                raise SpecSyntaxError("a second line of dashes", file, no, 1)
            side, seen_dash = "sys", True
            continue
        if not code.strip():
            continue
        if pending is None:
            col = len(code) - len(code.lstrip()) + 1
            pending = (no, col, code.strip())
        else:
            pending = (pending[0], pending[1], pending[2] + "\n" + code.strip())
        start, col, body = pending
        try:
            f = parse_ltlmop_formula(body, file, start, col)
        except _EndsEarly:
            continue
        out.append(LtlLine(side, start, col, " ".join(body.split()), f))
        pending = None
    if pending is not None:
        parse_ltlmop_formula(pending[2], file, pending[0], pending[1])
    if not seen_dash:
        raise SpecSyntaxError("parser 'ltl' needs a line of dashes between the"
                              " environment and the system formulas", file, first_line, 1)
    return tuple(out)
