"""slugs' prefix formulas: what a line parses to, and the column of each
error (counted in characters from the line's first, whatever the
whitespace between tokens)."""
import pytest

from gr1kit.errors import SpecSyntaxError
from gr1kit.formats.slugsin import parse_prefix
from gr1kit.logic.ast import FALSE, And, Not, Or, Var, Xor


def test_a_line_with_buffers_and_repeated_variables():
    a, b = Var("a"), Var("b", True)
    f = parse_prefix("$ 2 & a b' | ? 0 ^ ! a ? 0")
    assert f == Or((And((a, b)), Xor(Not(a), And((a, b)))))
    assert parse_prefix("& a\t\u2003a") == And((a, a))


def test_a_repeated_subformula_is_one_node_of_the_same_tree():
    # slugs' compiler writes the literal ``! a`` as ``$ 1 ! | ^ a 0 | ^ 0 0 0``
    # each time: the repeats are one node, so the encoding meets it once.
    lit = "$ 1 ! | ^ a 0 | ^ 0 0 0"
    f = parse_prefix(f"& {lit} | {lit} ^ b 0")
    left, right = f.args
    assert left is right.args[0]
    zero = Xor(FALSE, FALSE)
    assert left == Not(Or((Xor(Var("a"), FALSE), Or((zero, FALSE)))))
    assert right == Or((left, Xor(Var("b"), FALSE)))
    # Two literals share their constant part, ``| ^ 0 0 0``.
    h = parse_prefix(f"& {lit} {lit.replace('a', 'b')}")
    assert h.args[0].arg.args[1] is h.args[1].arg.args[1]
    assert h.args[0] != h.args[1]
    # Only the same operator on the same operands is shared.
    g = parse_prefix("& & a b & b a")
    assert g.args[0] is not g.args[1] and g.args[0] != g.args[1]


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
