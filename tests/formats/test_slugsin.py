"""slugs' prefix formulas: what a line parses to, and the column of each
error (counted in characters from the line's first, whatever the
whitespace between tokens)."""
import pytest

from gr1kit.errors import SpecSyntaxError
from gr1kit.formats.slugsin import parse_prefix
from gr1kit.logic.ast import And, Not, Or, Var, Xor


def test_a_line_with_buffers_and_repeated_variables():
    a, b = Var("a"), Var("b", True)
    f = parse_prefix("$ 2 & a b' | ? 0 ^ ! a ? 0")
    assert f == Or((And((a, b)), Xor(Not(a), And((a, b)))))
    assert parse_prefix("& a\t\u2003a") == And((a, a))


@pytest.mark.parametrize("line, column, message", [
    ("& a  \t| b", 11, "incomplete formula: operator '|' has 1 of 2 operands"),
    ("& a b c", 11, "extra token 'c' after a complete formula"),
    ("\u2003& a ? 1", 10, "'? 1' outside any '$' buffer"),
    ("$ 0 a", 5, "'$' must be followed by a positive buffer size"),
    ("& a b''", 9, "unexpected token \"b''\""),
    ("", 5, "empty formula"),
    ("   ", 5, "empty formula"),
    ("$ 2 a ? 5 b", 11, "'? 5' refers to buffer entry 5, but only 1 entries"),
    ("& 3x b", 7, "unexpected token '3x'"),
    ("$ 2 a", 5, "incomplete formula: buffer '$ 2' has 1 of 2 operands"),
])
def test_an_error_names_the_column_of_its_token(line, column, message):
    # The line starts at column 5 of line 3 of file f.
    with pytest.raises(SpecSyntaxError) as exc:
        parse_prefix(line, "f", 3, 5)
    assert str(exc.value).startswith(f"f:3:{column}: {message}")
