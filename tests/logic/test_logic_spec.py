"""validate_spec: declarations, types and the GR(1) fragment."""
import pytest
from hypothesis import given, settings, strategies as st

from gr1kit.errors import FragmentError, SpecSemanticError
from gr1kit.logic import (And, Compare, Conjunct, GR1Spec, Num, Or, Source, Var,
                          Variable, make_conjuncts, parse_formula, validate_spec,
                          variables_of)
from gr1kit.testing import bits_of, gr1_specs

VARS = (Variable("req", "env"), Variable("n", "env", 0, 3),
        Variable("grant", "sys"), Variable("pos", "sys", -2, 2))


def spec(variables=VARS, **parts):
    """A spec whose parts are given as lists of formula texts."""
    built = {p: make_conjuncts(p, [parse_formula(t) for t in texts],
                               [Source("s.txt", i + 1, 1, t) for i, t in enumerate(texts)])
             for p, texts in parts.items()}
    return GR1Spec(variables=tuple(variables), name="s.txt", **built)


def test_a_good_spec_passes_and_is_returned():
    s = spec(env_init=["!req & n = 0"], sys_init=["!grant & pos = 0"],
             env_safety=["req -> req' | grant", "n' <= n + 1"],
             sys_safety=["req' -> grant'", "pos' - pos <= 1 & pos - pos' <= 1"],
             env_liveness=["!req"], sys_liveness=["grant", "pos = 2 & pos' = -2"])
    assert validate_spec(s) is s


def test_ids_are_section_and_number():
    s = spec(sys_safety=["grant", "!grant"], env_safety=["req"])
    assert [c.id for c in s.sys_safety] == ["SYS_TRANS:1", "SYS_TRANS:2"]
    assert s.env_safety[0].id == "ENV_TRANS:1"


def test_undeclared_name_with_did_you_mean():
    with pytest.raises(SpecSemanticError) as info:
        validate_spec(spec(sys_safety=["grant", "grnt -> req"]))
    assert str(info.value) == ("s.txt:2:1: SYS_TRANS:2: undeclared variable 'grnt';"
                               " did you mean 'grant'?")


def test_undeclared_name_without_close_match():
    with pytest.raises(SpecSemanticError, match=r"undeclared variable 'zzz'$"):
        validate_spec(spec(sys_liveness=["zzz"]))


@pytest.mark.parametrize("text, message", [
    ("req + 1 = 2", "req is Boolean but used as an integer"),
    ("grant < pos", "grant is Boolean but used as an integer"),
    ("n", r"n is an integer \(0..3\) but used as a Boolean; compare it, e.g. n = 0"),
    ("pos & grant", r"pos is an integer \(-2..2\) but used as a Boolean"),
    ("3 + 1", "is an integer term, not a formula"),
])
def test_boolean_integer_misuse(text, message):
    with pytest.raises(SpecSemanticError, match=message):
        validate_spec(spec(sys_safety=[text]))


def test_shared_variable_node_is_checked_in_every_position():
    # One Var object under a comparison and as a Boolean (a DAG, as slugs'
    # buffers produce): the Boolean use of an integer must still be caught.
    n = Var("n")
    f = And((n, Compare("=", n, Num(1))))
    s = GR1Spec(variables=VARS, sys_safety=make_conjuncts("sys_safety", [f]))
    with pytest.raises(SpecSemanticError, match="n is an integer"):
        validate_spec(s)


def test_shared_variable_node_is_checked_in_every_position_either_order():
    n = Var("n")
    f = And((Compare("=", n, Num(1)), Or((n, Var("grant")))))
    s = GR1Spec(variables=VARS, sys_safety=make_conjuncts("sys_safety", [f]))
    with pytest.raises(SpecSemanticError, match="n is an integer"):
        validate_spec(s)


def test_temporal_operator_is_reported_before_an_undeclared_name():
    with pytest.raises(FragmentError, match="temporal operator eventually"):
        validate_spec(spec(sys_liveness=["nosuch & F grant"]))


def test_first_error_in_reading_order():
    with pytest.raises(SpecSemanticError, match="undeclared variable 'first'"):
        validate_spec(spec(sys_safety=["grant & (first | second)"]))


def test_hand_built_term_under_a_boolean_operator():
    f = And((Var("grant"), Num(1)))
    s = GR1Spec(variables=VARS, sys_safety=make_conjuncts("sys_safety", [f]))
    with pytest.raises(SpecSemanticError, match="integer term is used as a formula"):
        validate_spec(s)


@pytest.mark.parametrize("part", ["env_init", "sys_init"])
def test_primes_in_init(part):
    with pytest.raises(FragmentError, match=r"primed variable req' in an initial condition"):
        validate_spec(spec(**{part: ["req'"]}))


def test_primed_sys_variable_in_env_safety():
    with pytest.raises(FragmentError) as info:
        validate_spec(spec(env_safety=["req -> req'", "grant' -> req'"]))
    assert "ENV_TRANS:2: primed system variable grant'" in str(info.value)
    assert info.value.line == 2
    # ... but primed env variables are fine there, and sys primes in sys safety.
    validate_spec(spec(env_safety=["req'", "n' = n"], sys_safety=["grant' & pos' = 0"]))


@pytest.mark.parametrize("text, name", [
    ("G req", "always"), ("F grant", "eventually"), ("[]<> grant", "always"),
    ("req U grant", "until"), ("req W grant", "weak until"),
])
def test_temporal_operators_rejected_naming_the_conjunct(text, name):
    with pytest.raises(FragmentError) as info:
        validate_spec(spec(sys_liveness=["grant", text]))
    msg = str(info.value)
    assert msg.startswith("s.txt:2:1: SYS_LIVENESS:2: temporal operator " + name)
    assert "outside GR(1)" in msg


def test_duplicate_conjunct_id():
    c = Conjunct("mine", Var("grant"))
    s = GR1Spec(variables=VARS, sys_safety=(c,), sys_liveness=(c,))
    with pytest.raises(SpecSemanticError, match="duplicate conjunct id mine"):
        validate_spec(s)


@pytest.mark.parametrize("variables, message", [
    ((Variable("a", "env"), Variable("a", "sys")), "variable a is declared twice"),
    ((Variable("a", "robot"),), "owner must be env or sys"),
    ((Variable("n", "sys", 3, 1),), "empty range 3..1"),
    ((Variable("n", "sys", 0, None),), "needs both lo and hi"),
])
def test_bad_declarations(variables, message):
    with pytest.raises(SpecSemanticError, match=message):
        validate_spec(GR1Spec(variables=variables, name="decl.json"))


def test_error_without_source_names_the_spec():
    s = GR1Spec(variables=VARS, name="robot.json",
                sys_safety=make_conjuncts("sys_safety", [Var("nope")]))
    with pytest.raises(SpecSemanticError, match=r"^robot.json: SYS_TRANS:1: undeclared"):
        validate_spec(s)


@settings(max_examples=50, deadline=None)
@given(gr1_specs(max_bits=5))
def test_generated_specs_are_valid_and_small(s):
    assert validate_spec(s) is s
    assert sum(bits_of(v) for v in s.variables) <= 5
    assert s.env_vars and s.sys_vars
    env = {v.name for v in s.env_vars}
    for c in s.env_init:
        assert {v.name for v in variables_of(c.formula)} <= env


def _shared(f, draw_index):
    """``f`` with some subterms replaced by earlier equal-class nodes: the
    same object in several places (and kinds of place), as slugs' buffers
    and the readers' one Var per name make."""
    from gr1kit.logic.ast import fold, _rebuild, Arith, Compare, Xor, Implies, Iff, Temporal
    pool = []

    def combine(node, kids):
        if kids:
            if isinstance(node, Compare):
                node = Compare(node.op, kids[0], kids[1])
            elif isinstance(node, Arith):
                node = Arith(node.op, kids[0], kids[1])
            elif isinstance(node, (Xor, Implies, Iff)):
                node = type(node)(kids[0], kids[1])
            elif isinstance(node, Temporal):
                node = Temporal(node.op, tuple(kids))
            else:
                node = _rebuild(node, kids)
        pool.append(node)
        k = draw_index(len(pool))
        return pool[k] if k < len(pool) else node
    return fold(f, combine)


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_the_quick_check_agrees_with_the_ordered_walk(data):
    """_well_formed is the shortcut for valid conjuncts: it must say True
    exactly where the walk that names the first error finds none, on
    formulas well typed or not, with variables declared or not, Boolean or
    integer, env or sys, primed, shared between places of both kinds, in
    every part."""
    from gr1kit.logic.ast import postorder
    from gr1kit.logic.spec import PARTS, _raise_first_error, _well_formed
    from gr1kit.testing import formulas
    f = data.draw(formulas(allow_primes=True, max_leaves=8, temporal=data.draw(st.booleans())))
    if data.draw(st.booleans()):
        f = _shared(f, lambda n: data.draw(st.integers(0, 2 * n)))
    names = sorted({n.name for n in postorder(f) if isinstance(n, Var)})
    by_name = {}
    for name in names:
        kind = data.draw(st.sampled_from(["undeclared", "bool", "int"]))
        owner = data.draw(st.sampled_from(["env", "sys"]))
        if kind == "bool":
            by_name[name] = Variable(name, owner)
        elif kind == "int":
            by_name[name] = Variable(name, owner, 0, 3)
    part = data.draw(st.sampled_from(PARTS))
    conj = Conjunct("C:1", f, Source("t", 1, 1, "t"))
    try:
        _raise_first_error(conj, part, by_name, "t")
        walk_ok = True
    except (SpecSemanticError, FragmentError):
        walk_ok = False
    assert _well_formed(f, part, by_name) == walk_ok
