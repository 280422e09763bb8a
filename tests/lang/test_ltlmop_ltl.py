"""LTLMoP's LTL dialect (parser: ltl) against its grammar, written by hand."""
import pytest

from gr1kit.errors import FragmentError, SpecSyntaxError
from gr1kit.lang.ltlmop_ltl import parse_ltlmop_formula, parse_ltlmop_ltl
from gr1kit.logic.parser import parse_formula


@pytest.mark.parametrize("text,meaning", [
    ("a = b", "a <-> b"),
    ("next(s.x) = (e.y = next(e.y))", "s.x' <-> (e.y <-> e.y')"),
    ("a = b & c", "a <-> (b & c)"),          # '=' is the loosest operator
    ("a <--> b -> c", "a <-> (b -> c)"),
    ("a --> b | c", "a -> (b | c)"),
    ("a ^ b | c", "a ^ (b | c)"),
    ("a + b * c", "a | (b & c)"),
    ("a || b && c", "a | (b & c)"),
    ("a \\/ b /\\ c", "a | (b & c)"),
    ("~a & !b", "!a & !b"),
    ("next a & b", "a' & b"),
    ("next(a & !b)", "a' & !b'"),
    ("[]<>(TRUE)", "G F true"),
    ("[](a -> next(b))", "G (a -> b')"),
    ("<>FALSE", "F false"),
])
def test_operators_and_precedence(text, meaning):
    assert parse_ltlmop_formula(text) == parse_formula(meaning)


@pytest.mark.parametrize("text,kind,col,message", [
    ("a -> b -> c", SpecSyntaxError, 8, "chain of '->'"),
    ("a U b", FragmentError, 3, "until"),
    ("a W b", FragmentError, 3, "until"),
    ("next(next(a))", FragmentError, 1, "at most once"),
    ("a b", SpecSyntaxError, 3, "unexpected 'b'"),
    ("a $ b", SpecSyntaxError, 3, "unexpected character"),
    ("(a &", SpecSyntaxError, 5, "ends too early"),
])
def test_refusals_name_line_and_column(text, kind, col, message):
    with pytest.raises(kind, match=message) as e:
        parse_ltlmop_formula(text, "p.spec", 7, 1)
    assert (e.value.file, e.value.line, e.value.column) == ("p.spec", 7, col)


def test_text_splits_at_dashes_drops_comments_and_joins_unfinished_lines():
    text = "e.a  # env\n\n----\n[](s.b &\n   next(e.a))   # goes on\n# note\n[]<>(s.b)"
    got = parse_ltlmop_ltl(text, "p.spec", 20)
    assert [(i.side, i.line, i.column, i.text) for i in got] == [
        ("env", 20, 1, "e.a"), ("sys", 23, 1, "[](s.b & next(e.a))"), ("sys", 26, 1, "[]<>(s.b)")]
    assert got[1].formula == parse_formula("G (s.b & e.a')")


@pytest.mark.parametrize("text,line,message", [
    ("a\nb", 1, "needs a line of dashes"),
    ("a\n--\nb\n--\nc", 4, "a second line of dashes"),
    ("--\n[](a &\n\n# c", 2, "ends too early"),
    ("(a &\n--\nb", 1, "ends too early"),
])
def test_text_refusals(text, line, message):
    with pytest.raises(SpecSyntaxError, match=message) as e:
        parse_ltlmop_ltl(text, "p.spec", 1)
    assert e.value.line == line
