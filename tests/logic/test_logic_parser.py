"""The formula parser and printer: round trip, precedence, spellings, errors."""
import pytest
from hypothesis import example, given, settings

from gr1kit.errors import FragmentError, SpecSyntaxError
from gr1kit.logic import (FALSE, TRUE, And, Arith, Compare, Iff, Implies, Not,
                          Num, Or, RESERVED_WORDS, Temporal, Var, Xor, conj,
                          disj, is_name, neg, parse_formula, to_text)
from gr1kit.testing import formulas, terms

a, b, c, d = (Var(n) for n in "abcd")
x, y = Var("x"), Var("y")


def P(name):
    return Var(name, primed=True)


# ------------------------------------------------------------ round trip

@settings(max_examples=300, deadline=None)
@given(formulas(temporal=True))
@example(Xor(a, disj(b, c)))            # printed without parentheses since the fix
@example(Xor(a, Xor(b, c)))             # ^ is left-associative
@example(Implies(Implies(a, b), c))     # -> is right-associative
@example(Iff(a, Iff(b, c)))
@example(Not(Not(a)))
@example(Compare("<", Arith("-", x, Num(-3)), Num(-1)))
@example(Temporal("G", (Temporal("F", (a,)),)))
@example(Not(Temporal("U", (a, b))))
def test_parse_inverts_print(f):
    assert parse_formula(to_text(f)) == f


@settings(max_examples=100, deadline=None)
@given(terms(max_leaves=6))
def test_parse_inverts_print_for_terms(t):
    assert parse_formula(to_text(t)) == t


@settings(max_examples=100, deadline=None)
@given(formulas(temporal=True))
def test_print_is_a_fixpoint(f):
    text = to_text(f)
    assert to_text(parse_formula(text)) == text


# ------------------------------------------------------------ precedence

@pytest.mark.parametrize("text, tree", [
    ("a & b | c", disj(conj(a, b), c)),
    ("a | b & c", disj(a, conj(b, c))),
    ("a | b ^ c", Xor(disj(a, b), c)),
    ("a ^ b | c", Xor(a, disj(b, c))),
    ("a ^ b -> c", Implies(Xor(a, b), c)),
    ("a -> b ^ c", Implies(a, Xor(b, c))),
    ("a -> b -> c", Implies(a, Implies(b, c))),
    ("a <-> b -> c", Iff(a, Implies(b, c))),
    ("a -> b <-> c", Iff(Implies(a, b), c)),
    ("a <-> b <-> c", Iff(Iff(a, b), c)),
    ("a ^ b ^ c", Xor(Xor(a, b), c)),
    ("!a & b", conj(Not(a), b)),
    ("!(a & b)", Not(conj(a, b))),
    ("!!a", Not(Not(a))),
    ("x = 1 & a", conj(Compare("=", x, Num(1)), a)),
    ("!x = 1", Not(Compare("=", x, Num(1)))),
    ("x + 1 <= y - 2", Compare("<=", Arith("+", x, Num(1)), Arith("-", y, Num(2)))),
    ("x - 1 + 2 > 0", Compare(">", Arith("+", Arith("-", x, Num(1)), Num(2)), Num(0))),
    ("x - (1 + 2) >= -3", Compare(">=", Arith("-", x, Arith("+", Num(1), Num(2))), Num(-3))),
    ("-x != 0", Compare("!=", Arith("-", Num(0), x), Num(0))),
    ("a U b & c", conj(Temporal("U", (a, b)), c)),
    ("G a & b", conj(Temporal("G", (a,)), b)),
    ("((a))", a),
    ("a & (b | c) & d", conj(a, disj(b, c), d)),
    ("a & b & c & d", And((a, b, c, d))),
    ("a | (b | c)", Or((a, b, c))),
])
def test_precedence_and_associativity(text, tree):
    assert parse_formula(text) == tree


@pytest.mark.parametrize("text, printed", [
    ("(a & b) | c", "a & b | c"),
    ("a ^ (b | c)", "a ^ b | c"),
    ("(a ^ b) | c", "(a ^ b) | c"),
    ("a -> (b -> c)", "a -> b -> c"),
    ("(a -> b) -> c", "(a -> b) -> c"),
    ("X(a & !b)", "a' & !b'"),
    ("x - (y - 1) < 3", "x - (y - 1) < 3"),
])
def test_printer_uses_fewest_parentheses(text, printed):
    assert to_text(parse_formula(text)) == printed


# ------------------------------------------------------------ spellings

@pytest.mark.parametrize("alternative, canonical", [
    ("~a", "!a"),
    ("a && b", "a & b"), ("a /\\ b", "a & b"),
    ("a || b", "a | b"), ("a \\/ b", "a | b"),
    ("a --> b", "a -> b"),
    ("a <--> b", "a <-> b"),
    ("TRUE", "true"), ("FALSE", "false"),
    ("next(a)", "a'"), ("X(a)", "a'"), ("X (a)", "a'"),
    ("X(x = 2)", "x' = 2"), ("next(x + y) > 1", "x' + y' > 1"),
    ("[] a", "G a"), ("<> a", "F a"), ("[]<> a", "G F a"), ("GF a", "G F a"),
    ("<>[] a", "F G a"),
    ("a # a comment\n & b", "a & b"),
    ("a&b", "a & b"), ("x<=-1", "x <= -1"),
])
def test_alternative_spellings(alternative, canonical):
    assert parse_formula(alternative) == parse_formula(canonical)


def test_constants_and_names():
    assert parse_formula("true") == TRUE
    assert parse_formula("false & a") == conj(FALSE, a)
    # Names may contain @ and . and may start like a keyword.
    assert parse_formula("door.open & r@0 & true_x & Gx & FG & nextstep") == conj(
        Var("door.open"), Var("r@0"), Var("true_x"), Var("Gx"), Var("FG"), Var("nextstep"))
    assert parse_formula("a'") == P("a")


def test_next_primes_every_variable():
    assert parse_formula("X(a -> !b)") == Implies(P("a"), Not(P("b")))
    assert parse_formula("X(x) = x + 1") == Compare("=", P("x"), Arith("+", x, Num(1)))
    assert parse_formula("X(true)") == TRUE


@pytest.mark.parametrize("text", ["a''", "X(a')", "X(X(a))", "next(a & b')"])
def test_a_variable_is_primed_at_most_once(text):
    with pytest.raises(FragmentError, match="primed at most once"):
        parse_formula(text)


def test_reserved_words_and_names():
    for word in RESERVED_WORDS:
        assert not is_name(word)
    assert is_name("door.open") and is_name("_x1") and is_name("r@0")
    assert not is_name("2x") and not is_name("a b") and not is_name("")
    # G and F as names would be operators:
    with pytest.raises(SpecSyntaxError):
        parse_formula("G")


# ------------------------------------------------------------ errors

def test_error_position_and_expectation():
    with pytest.raises(SpecSyntaxError) as info:
        parse_formula("a & & b", "spec.txt", 7, 3)
    err = info.value
    assert (err.file, err.line, err.column) == ("spec.txt", 7, 7)
    assert str(err).startswith("spec.txt:7:7: unexpected '&'; expected one of")
    assert "a name" in str(err) and "'('" in str(err)


def test_error_on_later_line_uses_that_lines_column():
    with pytest.raises(SpecSyntaxError) as info:
        parse_formula("a &\n  ) b", "f", 10, 5)
    assert (info.value.line, info.value.column) == (11, 3)


def test_expected_tokens_are_exact():
    # LALR's table would also offer ')' here, with no parenthesis open, and
    # would not offer the end of the formula.
    with pytest.raises(SpecSyntaxError) as info:
        parse_formula("a b")
    assert "end of formula" in str(info.value)
    assert "')'" not in str(info.value)
    assert info.value.column == 3
    with pytest.raises(SpecSyntaxError, match=r"expected '\)'"):
        parse_formula("(a | b")


def test_end_of_formula_points_past_the_text():
    with pytest.raises(SpecSyntaxError) as info:
        parse_formula("a &", "f", 2, 10)
    assert (info.value.line, info.value.column) == (2, 13)
    assert "unexpected end of formula" in str(info.value)


def test_unexpected_character():
    with pytest.raises(SpecSyntaxError, match=r"^f:1:3: unexpected character '\$'$"):
        parse_formula("a $ b", "f")


@pytest.mark.parametrize("text, message, column", [
    ("3 & a", "'&' needs a formula, got an integer term", 3),
    ("a -> 1", "'->' needs a formula", 3),
    ("!(x + 1)", "'!' needs a formula", 1),
    ("(a & b) + 1", "needs an integer term, got a formula", 9),
    ("(a | b) < 3", "'<' needs an integer term", 9),
])
def test_type_errors_during_parse(text, message, column):
    with pytest.raises(SpecSyntaxError, match=message) as info:
        parse_formula(text)
    assert info.value.column == column


def test_errors_are_one_line():
    for text in ["a & & b", "a\n&\n)", "(a", "x = = 1", "a''"]:
        with pytest.raises((SpecSyntaxError, FragmentError)) as info:
            parse_formula(text, "f")
        assert "\n" not in str(info.value)


def test_long_chains_do_not_recurse():
    text = " & ".join(f"v{i}" for i in range(5000))
    f = parse_formula(text)
    assert isinstance(f, And) and len(f.args) == 5000
    assert to_text(f) == text
    assert neg(neg(f)) == f


def test_documented_grammar_is_the_grammar():
    import pathlib
    root = pathlib.Path(__file__).resolve().parents[2]
    doc = (root / "docs" / "formulas.md").read_text()
    block = doc.split("```lark\n", 1)[1].split("```", 1)[0]
    assert block == (root / "gr1kit" / "logic" / "grammar.lark").read_text()


@pytest.mark.parametrize("text", ["0 <= x <= 3", "a b", "x = = 1"])
def test_documented_refusals(text):
    with pytest.raises(SpecSyntaxError):
        parse_formula(text)
