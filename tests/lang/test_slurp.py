"""The slurp parser's sentences against the LTL SLURP's generator writes for them."""
import pytest

from gr1kit.errors import SpecSemanticError, SpecSyntaxError
from gr1kit.lang.slurp import SlurpContext, generate_slurp

CTX = SlurpContext(("fire", "sweep_done"), ("porch", "deck", "kitchen"), ("sweep",),
                   (("outside", ("porch", "deck")),))


def lines(text, ctx=CTX, side="sys"):
    return [l for c in generate_slurp(text, ctx, "t.spec").chunks if c.side == side
            for l in c.lines]


@pytest.mark.parametrize("text,expected", [
    ("Go to the porch.", ["!s.mem_visit_porch",
                          "([]((next(s.mem_visit_porch) <-> (s.mem_visit_porch | next(s.porch)))))",
                          "([]<>(s.mem_visit_porch))"]),
    ("Avoid the porch.", ["([](!s.porch))", "!s.porch"]),
    ("Don't go into any outside rooms.", ["([](!s.deck))", "!s.deck", "([](!s.porch))", "!s.porch"]),
    ("never visit kitchen", ["([](!s.kitchen))", "!s.kitchen"]),
    ("Patrol all outside rooms", ["([]<>(s.deck))", "([]<>(s.porch))"]),
    ("Search the deck.", ["!s.mem_sweep_deck",
                          "([]((next(s.mem_sweep_deck) <-> (s.mem_sweep_deck |"
                          " (s.sweep & next(e.sweep_done) & s.deck)))))",
                          "([]<>(s.mem_sweep_deck))"]),
    ("Start in the kitchen.", ["s.kitchen"]),
    ("Stay there.", ["([]<>(STAY_THERE))"]),
    ("Always activate sweep.", ["([](s.sweep))"]),
    ("Don't activate your sweep in the deck", ["([]((s.deck -> !s.sweep)))"]),
    ("deactivate sweep", ["([](!s.sweep))"]),
    ("If you see fire, go to the deck",
     ["([]<>((s.react_fire -> s.deck)))",
      "([]((next(s.react_fire) <-> (s.react_fire | next(e.fire)))))",
      "([](((!s.react_fire & next(s.react_fire)) -> STAY_THERE)))"]),
    ("If you see fire then avoid the deck", ["([]((next(e.fire) -> !next(s.deck))))"]),
    ("If you are in the deck then activate sweep",
     ["([]((next(s.deck) <-> next(s.react_deck))))", "([]((next(s.react_deck) -> next(s.sweep))))",
      "([](((s.react_deck | next(s.react_deck)) -> STAY_THERE)))"]),
    ("If you see fire, stay there",
     ["([]((next(e.fire) <-> next(s.react_fire))))",
      "([](((s.react_fire | next(s.react_fire)) -> STAY_THERE)))"]),
])
def test_forms(text, expected):
    assert lines(text) == expected


def test_search_assumes_searches_complete_once():
    assert lines("Search the porch and the deck\nsearch the kitchen", side="env") == \
        ["([]<>(e.sweep_done))"]
    assert generate_slurp("search the deck", CTX).internal_sensors == ("sweep_done",)


def test_reactions_excuse_the_other_goals():
    assert lines("Patrol the deck\nIf you see fire, stay there")[0] == \
        "([]<>((s.react_fire) | s.deck))"
    spec = generate_slurp("Patrol the deck\nIf you see fire, stay there", CTX)
    assert spec.internal_props == ("react_fire",)


def test_follow_me():
    got = lines("Follow me", SlurpContext(("sbit0",), ("a", "b"), ()))
    assert got == ["([]((next(s.env_stationary) <-> TARGET_IS_STATIONARY)))",
                   "([]((!next(s.env_stationary) -> STAY_THERE)))",
                   "([]<>(((s.env_stationary & e.a) -> s.a)))",
                   "([]<>(((s.env_stationary & e.b) -> s.b)))"]
    assert lines("Follow me", side="env") == ["FOLLOW_SENSOR_CONSTRAINTS"]


def test_one_action_at_a_time_and_carry():
    ctx = SlurpContext((), ("kitchen", "r1"), ("drop", "pickup"))
    got = lines("Carry meals from the kitchen to r1.", ctx)
    assert got == [
        "((s.drop & !s.pickup) | (s.pickup & !s.drop) | (!s.drop & !s.pickup))",
        "([](((s.drop & !s.pickup) | (s.pickup & !s.drop) | (!s.drop & !s.pickup))))",
        "(!s.pickup & !s.drop & !s.mem_deliver_r1 & !s.holding)",
        "([]((next(s.holding) -> !next(s.pickup))))",
        "([]((!next(s.holding) -> !next(s.drop))))",
        "([](((s.pickup | s.drop) -> STAY_THERE)))",
        "([](((((s.kitchen & s.pickup) | s.holding) & !s.drop) <-> next(s.holding))))",
        "([]((next(s.mem_deliver_r1) <-> (s.mem_deliver_r1 | (next(s.r1) & next(s.drop))))))",
        "([]<>(s.mem_deliver_r1))"]
    assert generate_slurp("carry x from kitchen to r1", ctx).internal_props == \
        ("mem_deliver_r1", "holding")


@pytest.mark.parametrize("text,kind,message", [
    ("Fly to the moon", SpecSyntaxError, "not a sentence of the slurp parser: 'Fly to the moon'"),
    ("Go to any outside room", SpecSemanticError, "'any outside'.*say 'all outside'"),
    ("Go to the attic", SpecSemanticError, "'attic' is not a region of the map"),
    ("Patrol all inside rooms", SpecSemanticError, "'inside' is not a region tag"),
    ("If you see smoke, stay", SpecSemanticError, "'smoke' is not an enabled sensor"),
    ("If you see fire, patrol the deck", SpecSemanticError, "no reaction 'patrol'"),
    ("Carry x from porch to deck", SpecSemanticError, "needs the action 'pickup'"),
    ("activate radio", SpecSemanticError, "'radio' is not an enabled action"),
])
def test_refusals_name_the_line(text, kind, message):
    with pytest.raises(kind, match=message) as e:
        generate_slurp("# header\n\n" + text, CTX, "t.spec", 10)
    assert (e.value.file, e.value.line) == ("t.spec", 12)


def test_names_match_case_insensitively_unless_ambiguous():
    assert lines("avoid the Porch") == ["([](!s.porch))", "!s.porch"]
    with pytest.raises(SpecSemanticError, match="could be any of"):
        generate_slurp("avoid porch", SlurpContext((), ("Porch", "PORCH"), ()))
