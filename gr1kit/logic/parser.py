"""Parse the infix formula language (see ``docs/formulas.md``) with lark.

The grammar is in ``grammar.lark`` beside this module.  Parsing is LALR
with the transformer applied during the parse, so no parse tree is built
and long chains (``a & b & ... & z``) cost no recursion.

Errors are :class:`~gr1kit.errors.SpecSyntaxError` with the line and column
of the offending token (relative to the text given, shifted by
``line``/``column`` so that callers parsing one line of a file get the
file's coordinates) and what was expected there.
"""
from __future__ import annotations

import re
from functools import lru_cache
from importlib import resources

import lark
from lark import Lark, Transformer, Token

from ..errors import SpecSyntaxError, FragmentError
from .ast import (Arith, Compare, Const, FALSE, Iff, Implies, Not, Num,
                  Temporal, TRUE, Var, Xor, conj, disj, is_term, prime)
from .spec import whole_number

__all__ = ["parse_formula", "RESERVED_WORDS", "is_name"]

#: Words that cannot be variable names: constants and temporal operators.
#: ``X`` and ``next`` are the next operator when followed by ``(``; they are
#: reserved everywhere so that ``X (a)`` never means two different things.
RESERVED_WORDS = frozenset({"true", "false", "TRUE", "FALSE", "G", "F", "GF",
                            "U", "W", "X", "next"})

_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_@.]*\Z")


def is_name(text: str) -> bool:
    """True if ``text`` can be a variable name in the formula language.

    A name starts with a letter or ``_`` and continues with letters, digits,
    ``_``, ``@`` and ``.``; it is not one of :data:`RESERVED_WORDS`.
    Guaranteed: for such names ``parse_formula(to_text(Var(name)))`` is
    ``Var(name)``.

    Examples
    --------
    >>> is_name("door.open"), is_name("G"), is_name("2x")
    (True, False, False)
    """
    return bool(_NAME_RE.match(text)) and text not in RESERVED_WORDS

_TOKEN_NAMES = {
    "IFF": "'<->'", "IMPLIES": "'->'", "XOR": "'^'", "OR": "'|'", "AND": "'&'",
    "NOT": "'!'", "CMP": "a comparison", "ADDOP": "'+' or '-'", "MINUS": "'-'",
    "NEXT": "'X('", "TRUE": "'true'", "FALSE": "'false'", "NUMBER": "a number",
    "NAME": "a name", "PRIME": "a prime (')", "LPAR": "'('", "RPAR": "')'",
    "TEMPORAL": "a temporal operator", "UNTIL": "'U' or 'W'", "$END": "end of formula",
}


class _Located(Exception):
    """Internal: a semantic problem found during the parse, at a token."""

    def __init__(self, message, token, kind=SpecSyntaxError):
        super().__init__(message)
        self.message = message
        self.token = token
        self.kind = kind


def _need_formula(value, token, what):
    if is_term(value):
        raise _Located(f"{what} needs a formula, got an integer term", token)
    return value


def _need_term(value, token, what):
    if not (is_term(value) or isinstance(value, Var)):
        raise _Located(f"{what} needs an integer term, got a formula", token)
    return value


class _Build(Transformer):
    """Build :mod:`gr1kit.logic.ast` nodes while parsing."""

    def iff_chain(self, items):
        if len(items) == 1:
            return items[0]
        result = _need_formula(items[0], items[1], "'<->'")
        for i in range(1, len(items), 2):
            result = Iff(result, _need_formula(items[i + 1], items[i], "'<->'"))
        return result

    def implies_op(self, items):
        if len(items) == 1:
            return items[0]
        left, op, right = items
        return Implies(_need_formula(left, op, "'->'"), _need_formula(right, op, "'->'"))

    def xor_chain(self, items):
        if len(items) == 1:
            return items[0]
        result = _need_formula(items[0], items[1], "'^'")
        for i in range(1, len(items), 2):
            result = Xor(result, _need_formula(items[i + 1], items[i], "'^'"))
        return result

    def or_chain(self, items):
        if len(items) == 1:
            return items[0]
        ops = items[1::2]
        return disj(*[_need_formula(x, ops[0], "'|'") for x in items[0::2]])

    def and_chain(self, items):
        if len(items) == 1:
            return items[0]
        ops = items[1::2]
        return conj(*[_need_formula(x, ops[0], "'&'") for x in items[0::2]])

    def until_op(self, items):
        if len(items) == 1:
            return items[0]
        left, op, right = items
        return Temporal(str(op), (_need_formula(left, op, str(op)),
                                  _need_formula(right, op, str(op))))

    def not_op(self, items):
        op, arg = items
        return Not(_need_formula(arg, op, "'!'"))

    def temporal_op(self, items):
        op, arg = items
        name = {"[]": "G", "<>": "F", "[]<>": "GF", "<>[]": "FG"}.get(str(op), str(op))
        arg = _need_formula(arg, op, f"'{op}'")
        if name == "GF":
            return Temporal("G", (Temporal("F", (arg,)),))
        if name == "FG":
            return Temporal("F", (Temporal("G", (arg,)),))
        return Temporal(name, (arg,))

    def cmp_op(self, items):
        if len(items) == 1:
            return items[0]
        left, op, right = items
        return Compare(str(op), _need_term(left, op, f"'{op}'"),
                       _need_term(right, op, f"'{op}'"))

    def sum_chain(self, items):
        result = items[0]
        if len(items) > 1:
            _need_term(result, items[1], f"'{items[1]}'")
        for i in range(1, len(items), 2):
            result = Arith(str(items[i]), result,
                           _need_term(items[i + 1], items[i], f"'{items[i]}'"))
        return result

    def minus_op(self, items):
        op, arg = items
        arg = _need_term(arg, op, "'-'")
        if isinstance(arg, Num):
            return Num(-arg.value)
        return Arith("-", Num(0), arg)

    def next_op(self, items):
        op, arg = items
        try:
            return prime(arg)
        except ValueError as exc:
            raise _Located(f"{exc}: a variable may be primed at most once (GR(1))",
                           op, FragmentError) from None

    def true_(self, items):
        return TRUE

    def false_(self, items):
        return FALSE

    def number(self, items):
        try:
            return Num(whole_number(items[0]))
        except ValueError as exc:
            raise _Located(str(exc), items[0], SpecSyntaxError) from None

    def name(self, items):
        tok = items[0]
        primes = len(items) - 1
        if primes > 1:
            raise _Located(f"{tok}{''.join(map(str, items[1:]))}: a variable may be primed"
                           " at most once (GR(1))", items[2], FragmentError)
        return Var(str(tok), primes == 1)


@lru_cache(maxsize=1)
def _parser() -> Lark:
    grammar = resources.files(__package__).joinpath("grammar.lark").read_text()
    return Lark(grammar, parser="lalr", lexer="contextual", transformer=_Build(),
                maybe_placeholders=False)


def parse_formula(text: str, file: str | None = None, line: int = 1,
                  column: int = 1):
    """Parse ``text`` into a formula or term.

    Parameters
    ----------
    text : str
        The formula, in the language of ``docs/formulas.md``.
    file : str, optional
        Named in error messages.
    line, column : int
        Where ``text`` starts in ``file`` (1-based), so that errors point into
        the file.

    Returns
    -------
    Formula or Term
        ``X(f)`` is returned with its variables primed.

    Raises
    ------
    SpecSyntaxError
        With line, column and what was expected.
    FragmentError
        For a variable primed twice.

    Examples
    --------
    >>> parse_formula("a & X(b | !c)")
    And(args=(Var(name='a', primed=False), Or(args=(Var(name='b', primed=True), Not(arg=Var(name='c', primed=True))))))
    """

    def place(tok_line, tok_col):
        if tok_line is None:
            return line, column
        if tok_line == 1:
            return line, column + tok_col - 1
        return line + tok_line - 1, tok_col

    try:
        return _parser().parse(text)
    except _Located as exc:
        tok = exc.token
        ln, col = place(getattr(tok, "line", None), getattr(tok, "column", None))
        raise exc.kind(exc.message, file, ln, col) from None
    except lark.exceptions.UnexpectedToken as exc:
        tok = exc.token
        ln, col = place(exc.line if exc.line != -1 else None,
                        exc.column if exc.column != -1 else None)
        if tok.type == "$END":
            ln, col = place(*_end_position(text))
        expected = sorted({_TOKEN_NAMES.get(t, t) for t in _acceptable(exc)})
        found = "end of formula" if tok.type == "$END" else repr(str(tok))
        raise SpecSyntaxError(f"unexpected {found}; expected {_one_of(expected)}",
                              file, ln, col) from None
    except lark.exceptions.UnexpectedCharacters as exc:
        ln, col = place(exc.line, exc.column)
        raise SpecSyntaxError(f"unexpected character {exc.char!r}", file, ln, col) from None
    except lark.exceptions.UnexpectedEOF as exc:
        ln, col = place(*_end_position(text))
        raise SpecSyntaxError("unexpected end of formula", file, ln, col) from None


def _acceptable(exc):
    """The tokens that would really continue the parse at ``exc``.

    LALR's table for a state over-approximates (it lists ``')'`` after
    ``a`` even when no parenthesis is open, and omits the end of input);
    the interactive parser tries each candidate, so its answer is exact.
    """
    parser = getattr(exc, "interactive_parser", None)
    if parser is not None:
        try:
            return parser.accepts()
        except Exception:  # pragma: no cover - fall back to the table
            pass
    return exc.expected


def _end_position(text):
    lines = text.split("\n")
    return len(lines), len(lines[-1]) + 1


def _one_of(items):
    if len(items) == 1:
        return items[0]
    return "one of " + ", ".join(items)
