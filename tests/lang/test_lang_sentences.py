"""Each structured-English sentence form against its LTL, written by hand."""
import pytest

from gr1kit.errors import SpecSemanticError, SpecSyntaxError
from gr1kit.lang import (CompileOptions, InitialState, Topology, Vocabulary,
                         compile_english, order_goals, parse_program, recompile)
from gr1kit.logic.parser import parse_formula
from gr1kit.logic.printer import to_text

VOCAB = Vocabulary(("s", "t"), ("a", "b", "re-synthesize"), ("c",))
TOPO = Topology(("r1", "r2", "r3"), (("r1", "r2"), ("r2", "r3")))
STAY = "(r1' <-> r1) & (r2' <-> r2) & (r3' <-> r3)"


def comp(text, encoding="onehot", topo=TOPO):
    return compile_english(text, VOCAB, topo, CompileOptions(encoding=encoding), file="t.txt")


def sentence_parts(task):
    """(part, id, formula text) of the conjuncts made from sentences."""
    return [(p, c.id, to_text(c.formula)) for p, c in task.spec.conjuncts()
            if c.id.startswith("L")]


def norm(text):
    return to_text(parse_formula(text))


def in_part_order(items):
    """Stable-sort (part, ...) tuples by the spec's part order (init, safety, liveness)."""
    from gr1kit.logic.spec import PARTS
    return sorted(items, key=lambda i: PARTS.index(i[0]))


CASES = [
    ("Environment starts with false", [("env_init", "!s & !t")]),
    ("Environment starts with s and not t", [("env_init", "s & !t")]),
    ("Robot starts in r1 with false", [("sys_init", "r1"), ("sys_init", "!a & !b & !re_synthesize & !c")]),
    ("Robot starts with true", [("sys_init", "a & b & re_synthesize & c")]),
    ("you start in r2", [("sys_init", "r2")]),
    ("Always not r1", [("sys_safety", "!r1'")]),
    ("Always not s", [("env_safety", "!s'")]),
    ("Always s or t", [("env_safety", "s' | t'")]),
    ("Do a", [("sys_safety", "a'")]),
    ("do not a and b", [("sys_safety", "!a' & b'")]),
    ("Always do a", [("sys_safety", "a'")]),
    ("Visit r1", [("sys_liveness", "r1")]),
    ("Go to r2", [("sys_liveness", "r2")]),
    ("Infinitely often s", [("env_liveness", "s")]),
    ("Infinitely often not s and t", [("env_liveness", "!s & t")]),
    ("infinitely often do a", [("sys_liveness", "a")]),
    ("Go to r3 and stay there", [("sys_liveness", "r3"), ("sys_safety", f"r3 -> {STAY}")]),
    ("stay there", [("sys_safety", STAY)]),
    ("If you are sensing s then do a", [("sys_safety", "s' -> a'")]),
    ("If you were sensing s then do a", [("sys_safety", "s -> a'")]),
    ("If you sensed s then do a", [("sys_safety", "s -> a'")]),
    ("If you are not sensing s then do a", [("sys_safety", "!s' -> a'")]),
    ("If you are in r1 then do a", [("sys_safety", "r1' -> a'")]),
    ("If you were in r1 then do a", [("sys_safety", "r1 -> a'")]),
    ("If you are activating b then do a", [("sys_safety", "b' -> a'")]),
    ("If you were activating b then do a", [("sys_safety", "b -> a'")]),
    ("If b then do a", [("sys_safety", "b -> a'")]),
    ("If you are sensing s then visit r2", [("sys_liveness", "s -> r2")]),
    ("If you are in r1 then visit r2", [("sys_liveness", "r1 -> r2")]),
    ("If you are sensing s then always not t", [("env_safety", "s' -> !t'")]),
    ("If you are in r1 then always not t", [("env_safety", "r1 -> !t'")]),
    ("If you are sensing s then stay there", [("sys_safety", f"s' -> {STAY}")]),
    ("Do a unless you are sensing s", [("sys_safety", "a' | s'")]),
    ("Visit r1 unless you are sensing s", [("sys_liveness", "r1 | s")]),
    ("Do a if and only if you are sensing s", [("sys_safety", "s' <-> a'")]),
    ("Do a iff you were in r2", [("sys_safety", "r2 <-> a'")]),
    ("If start of s then do a", [("sys_safety", "!s & s' -> a'")]),
    ("If end of s then do a", [("sys_safety", "s & !s' -> a'")]),
    ("If you were activating start of b then stay there", [("sys_safety", f"!b & b' -> {STAY}")]),
    ("If you are sensing s and you are not in r1 or you are activating b then do a",
     [("sys_safety", "s' & !r1' | b' -> a'")]),
    ("If you are not sensing s or t and you were in r3 then do a",
     [("sys_safety", "!(s' | t') & r3 -> a'")]),
    ("c is set on s and a and reset on t",
     [("sys_safety", "s' & a & !t' -> c'"), ("sys_safety", "t' -> !c'"),
      ("sys_safety", "c & !t' -> c'"), ("sys_safety", "!c & !(s' & a) -> !c'")]),
    ("c is set on r1 and reset on false",
     [("sys_safety", "r1 -> c'"), ("sys_safety", "c -> c'"), ("sys_safety", "!c & !r1 -> !c'")]),
    ("c is toggled when you are sensing s",
     [("sys_safety", "c & s' -> !c'"), ("sys_safety", "!c & s' -> c'"),
      ("sys_safety", "c & !s' -> c'"), ("sys_safety", "!c & !s' -> !c'")]),
    ("If you are sensing s then visit r1 at least once",
     [("sys_safety", "m_L1' <-> m_L1 | r1'"), ("sys_liveness", "s -> m_L1"),
      ("sys_init", "!m_L1")]),
    ("After each time you are sensing s, visit r2",
     [("sys_safety", "m_L1' <-> (s' | m_L1) & !r2'"), ("sys_safety", f"!m_L1 & m_L1' -> {STAY}"),
      ("sys_liveness", "m_L1 -> r2"), ("sys_init", "!m_L1")]),
    ("If you are sensing s then go to r1 and stay there",
     [("sys_liveness", "s -> r1"), ("sys_safety", f"s -> (r1 -> {STAY})")]),
    ("If you are sensing s then do re-synthesize", [("sys_safety", "s' -> re_synthesize'")]),
]


@pytest.mark.parametrize("text,expected", CASES, ids=[c[0] for c in CASES])
def test_sentence_forms(text, expected):
    got = [(p, f) for p, _, f in sentence_parts(comp(text))]
    assert got == in_part_order([(p, norm(f)) for p, f in expected])


GROUPED = [
    ("visit all G", [("sys_liveness", "L2[r1]", "r1"), ("sys_liveness", "L2[r2]", "r2")]),
    ("If you are sensing s then visit all G",
     [("sys_liveness", "L2[r1]", "s -> r1"), ("sys_liveness", "L2[r2]", "s -> r2")]),
    ("visit any G", [("sys_liveness", "L2", "r1 | r2")]),
    ("Group Gs is r1, r2\nvisit any G", None),   # singular of a plural group, below
    ("always not any G", [("sys_safety", "L2", "!(r1' | r2')")]),   # LTLMoP refused this
    ("If you are in any G then do a", [("sys_safety", "L2", "r1' | r2' -> a'")]),
    ("If you are in all G then do a", [("sys_safety", "L2", "r1' & r2' -> a'")]),
    ("always not all G", [("sys_safety", "L2[r1]", "!r1'"), ("sys_safety", "L2[r2]", "!r2'")]),
    ("Robot starts in any G", [("sys_init", "L2", "r1 | r2")]),
    ("c is set on s and any G and reset on false",
     [("sys_safety", "L2.1", "s' & (r1 | r2) -> c'"), ("sys_safety", "L2.2", "c -> c'"),
      ("sys_safety", "L2.3", "!c & !(s' & (r1 | r2)) -> !c'")]),
]


@pytest.mark.parametrize("text,expected", [g for g in GROUPED if g[1]],
                         ids=[g[0] for g in GROUPED if g[1]])
def test_groups_and_quantifiers(text, expected):
    got = sentence_parts(comp("Group G is r1, r2\n" + text))
    assert got == [(p, i, norm(f)) for p, i, f in expected]


def test_plural_group_has_a_singular():
    got = sentence_parts(comp("Group Corners is r1, r3\nvisit any Corner"))
    assert got == [("sys_liveness", "L2", "r1 | r3")]


def test_empty_group():
    got = sentence_parts(comp("Group E is empty\nvisit any E\nvisit all E"))
    assert got == [("sys_liveness", "L2", "false")]
    assert comp("Group E is empty").groups == (("E", ()),)


# A map whose overlay made locative regions (as map_topology does).
LOC_TOPO = Topology(("r1", "r2", "r3", "p"), (("r1", "p"), ("p", "r2"), ("r2", "r3")),
                    (("between_r1_and_r2", ("p",)), ("near_r3", ("r3", "p")),
                     ("within_30_of_r1", ("r1",))))


@pytest.mark.parametrize("text,expected", [
    ("Group G is r3, between r1 and r2\nvisit all G",
     [("sys_liveness", "L2[r3]", "r3"), ("sys_liveness", "L2[between_r1_and_r2]", "p")]),
    ("Group G is near r3, (within 30 of r1)\ngo to any G",
     [("sys_liveness", "L2", "(r3 | p) | r1")]),
    ("Group G is between r1 and r2\nIf you are in (any G or r3) then do a",
     [("sys_safety", "L2", "p' | r3' -> a'")]),
])
def test_group_members_may_be_locative_regions(text, expected):
    got = sentence_parts(comp(text, topo=LOC_TOPO))
    assert got == [(p, i, norm(f)) for p, i, f in expected]
    assert comp(text, topo=LOC_TOPO).group_map["G"][-1].startswith(("between", "within"))


def test_a_locative_member_must_be_in_the_map():
    with pytest.raises(SpecSemanticError, match="'between_r1_and_r3' is not in the map") as e:
        comp("Group G is r2, between r1 and r3", topo=LOC_TOPO)
    assert (e.value.line, e.value.column) == (1, 16)
    with pytest.raises(SpecSemanticError, match="'s' is a sensor, not a region"):
        comp("Group G is near s", topo=LOC_TOPO)


def test_a_sentence_may_span_lines():
    p = parse_program("If you are sensing s\n  # why\n\n  then do a\nvisit r1 and\n r2\nvisit r3")
    assert [(x.line, x.text) for x in p.sentences] == [
        (1, "If you are sensing s then do a"), (5, "visit r1 and r2"), (7, "visit r3")]
    got = sentence_parts(comp("If you are sensing s\nthen do a"))
    assert got == [("sys_safety", "L1", norm("s' -> a'"))]


@pytest.mark.parametrize("text", ["visit r1 and.\nvisit r2", "visit r1 and\n# a comment"])
def test_a_sentence_ends_at_a_period_or_the_text(text):
    with pytest.raises(SpecSyntaxError, match="ends too early") as e:
        parse_program(text, "t.txt")
    assert (e.value.line, e.value.column) == (1, 13)


def test_resynthesis_trigger_is_recorded():
    t = comp("Group G is r1\nIf you are sensing s then do re-synthesize and add to G")
    assert [(x.sensor, x.action, x.group, x.line) for x in t.resynthesis_triggers] == \
        [("s", "re-synthesize", "G", 2)]
    assert sentence_parts(t) == [("sys_safety", "L2", norm("s' -> re_synthesize'"))]
    assert t.group_of_sensor("s") == "G" and t.group_of_sensor("t") is None
    t2 = comp("Group G is r1\nIf s then do re-synthesize and add it into G")
    assert t2.resynthesis_triggers[0].sensor == "s"


def test_sources_keep_the_sentence():
    t = comp("# comment\n\n   Visit r2   # trailing\nAlways not r1.")
    c = t.spec.conjunct("L3")
    assert (c.source.file, c.source.line, c.source.column, c.source.sentence) == \
        ("t.txt", 3, 4, "Visit r2")
    assert t.spec.conjunct("L4").source.sentence == "Always not r1"


def test_integer_encoding():
    got = sentence_parts(comp("Visit r2\nIf you are in r3 then stay there", encoding="int"))
    assert got == [("sys_safety", "L2", norm("region' = 2 -> region' = region")),
                   ("sys_liveness", "L1", "region = 1")]
    t = comp("Visit r2", encoding="int")
    assert to_text(t.spec.conjunct("topology:r2").formula) == \
        norm("region = 1 -> region' = 1 | region' = 0 | region' = 2")


def test_motion_constraints_from_the_graph():
    t = comp("Visit r2")
    assert to_text(t.spec.conjunct("topology:r2").formula) == norm("r2 -> r2' | r1' | r3'")
    assert to_text(t.spec.conjunct("topology:r1").formula) == norm("r1 -> r1' | r2'")
    assert "location:mutex" in [c.id for c in t.spec.sys_safety]


def test_regions_covering_several_locations():
    topo = Topology(("p1", "p2", "p3"), (("p1", "p2"), ("p2", "p3")),
                    (("hall", ("p1", "p2")), ("between_p1_and_p3", ("p2",))))
    t = compile_english("visit hall\nalways not between p1 and p3", VOCAB, topo)
    assert sentence_parts(t) == [("sys_safety", "L2", norm("!p2'")),
                                 ("sys_liveness", "L1", "p1 | p2")]
    prog = parse_program("visit near r1\nvisit within 2.5 of r2\nvisit between r1 and r3")
    assert [l.name for l in prog.locatives] == ["near_r1", "within_2p5_of_r2",
                                               "between_r1_and_r3"]
    with pytest.raises(SpecSemanticError, match="'near_r1' is not in the map"):
        comp("visit near r1")


@pytest.mark.parametrize("text,exc,where,msg", [
    ("vist r1", SpecSyntaxError, (1, 6), "misspelt 'visit'"),
    ("visit r1 and", SpecSyntaxError, (1, 13), "ends too early"),
    ("if you are sensing s visit r1", SpecSyntaxError, (1, 22), "expected"),
    ("visit r4", SpecSemanticError, (1, 7), "did you mean 'r3' or 'r2' or 'r1'"),
    ("Group G is r1\nvisit G", SpecSemanticError, (2, 7), "is a group; say 'any G'"),
    ("visit all H", SpecSemanticError, (1, 11), "no group 'H'"),
    ("if start of s then visit r1", SpecSemanticError, (1, 4), "liveness"),
    ("if start of a then always not s", SpecSemanticError, (1, 13), "robot proposition"),
    ("s is set on a and reset on false", SpecSemanticError, (1, 1), "is a sensor"),
    ("Robot starts in s", SpecSemanticError, (1, 17), "not a region"),
    ("Environment starts with a", SpecSemanticError, (1, 25), "sensor"),
    ("Group G is r1\nIf you are sensing s or t then do re-synthesize and add to G",
     SpecSemanticError, (2, 4), "exactly one sensor"),
    ("Group G is r1\ndo re-synthesize and add to G", SpecSemanticError, (2, 1), "condition"),
    ("do a iff you are sensing s\nvisit r1 and stay there iff s", SpecSemanticError,
     (2, 1), "stay there"),
])
def test_errors_name_line_and_column(text, exc, where, msg):
    with pytest.raises(exc, match=msg) as info:
        comp(text)
    assert (info.value.file, info.value.line, info.value.column) == ("t.txt",) + where


def test_initial_region_option_conflicts():
    with pytest.raises(SpecSemanticError, match="given twice"):
        compile_english("Robot starts in r1", VOCAB, TOPO,
                        CompileOptions(initial_region="r2"))
    t = compile_english("visit r3", VOCAB, TOPO, CompileOptions(initial_region="r2"))
    assert to_text(t.spec.conjunct("location:start").formula) == "r2"


def test_locations_out_of_reach_of_the_initial_region_are_warned_about():
    topo = Topology(("r1", "r2", "r3", "far", "farther"),
                    (("r1", "r2"), ("r2", "r3"), ("far", "farther")))
    t = compile_english("visit r3", VOCAB, topo, CompileOptions(initial_region="r2"),
                        file="t.txt")
    assert t.warnings == ("t.txt: the robot cannot reach 'far', 'farther' from its initial"
                          " region 'r2': no chain of adjacent regions leads there",)
    assert compile_english("visit r3", VOCAB, TOPO,
                           CompileOptions(initial_region="r2")).warnings == ()
    # Without an initial region nothing is known to be out of reach.
    assert compile_english("visit r3", VOCAB, topo).warnings == ()
    # At re-synthesis the run goes on from the robot's location.
    t2 = recompile(t, initial_state=InitialState.of("far"))
    assert t2.warnings == ("t.txt: the robot cannot reach 'r1', 'r2', 'r3' from its location"
                           " 'far' at re-synthesis: no chain of adjacent regions leads there",)
    assert recompile(t, initial_state=InitialState.of(None, s=True)).warnings == ()


def test_the_list_of_locations_out_of_reach_is_cut_after_five():
    names = tuple(f"room{k}" for k in range(8))
    topo = Topology(("r1", "r2", "r3") + names, (("r1", "r2"), ("r2", "r3")))
    t = compile_english("visit r3", VOCAB, topo, CompileOptions(initial_region="r2"))
    assert t.warnings == ("the robot cannot reach 'room0', 'room1', 'room2', 'room3',"
                          " 'room4' and 3 more from its initial region 'r2': no chain of"
                          " adjacent regions leads there",)


def test_present_tense_robot_proposition_in_an_assumption_is_warned_about():
    # LTLMoP reads "activating a" in an env assumption unprimed; gr1kit
    # does the same and says so.
    t = comp("If you are activating a then do not s")
    assert to_text(t.spec.env_safety[0].formula) == "a -> !s'"
    assert t.warnings == ("t.txt:1: a robot proposition in the present tense in an"
                          " environment assumption is not primed (LTLMoP)",)


def test_recompile_with_state_groups_and_goal_order():
    text = "Group G is r1\nvisit all G\nvisit r3"
    t = comp(text)
    assert t.goal_ids == ("L2[r1]", "L3")
    topo = Topology(("r1", "r2", "r3", "n"), (("r1", "r2"), ("r2", "r3"), ("n", "r2")))
    t2 = recompile(t, topology=topo, groups={"G": ("r1", "n")},
                   initial_state=InitialState.of("r2", s=True, a=False),
                   goal_order=order_goals(t.goal_ids, 1, ["L2[n]"], "bfs"))
    assert t2.goal_ids == ("L3", "L2[n]", "L2[r1]")
    assert to_text(t2.spec.conjunct("topology:r2").formula) == norm("r2 -> r2' | r1' | r3' | n'")
    assert [to_text(c.formula) for c in t2.spec.env_init] == ["s"]
    assert [c.id for c in t2.spec.sys_init] == ["location:init", "state:location", "state:a"]
    assert t2.group_map == {"G": ("r1", "n")}
    # Groups given once stay in force at the next re-synthesis.
    assert recompile(t2).group_map == {"G": ("r1", "n")}


def test_a_recompile_keeps_what_it_is_not_given():
    t = comp("Group G is r1\nvisit all G\nvisit r3")
    topo = Topology(("r1", "r2", "r3", "n"), (("r1", "r2"), ("r2", "r3"), ("n", "r2")))
    state = InitialState.of("r2", s=True, a=False)
    t2 = recompile(t, topology=topo, groups={"G": ("r1", "n")}, initial_state=state)
    t3 = recompile(t2, goal_order=("L3", "L2[n]", "L2[r1]"))
    assert t3.initial_state == state and t3.spec.sys_init == t2.spec.sys_init
    assert t3.spec.env_init == t2.spec.env_init and t3.topology == topo
    assert recompile(t3).goal_ids == ("L3", "L2[n]", "L2[r1]")


def test_new_goals_listed_among_the_goals_still_count_as_new():
    # Algorithm 2 with the new goal already in the list (as when the ids are
    # read off the recompiled task): it is placed as new, not as incomplete.
    goals = ("L2[r1]", "L2[n]", "L3")
    assert order_goals(goals, 1, ["L2[n]"], "dfs") == ("L2[n]", "L3", "L2[r1]")
    assert order_goals(goals, 1, ["L2[n]"], "bfs") == ("L3", "L2[n]", "L2[r1]")
    assert order_goals(goals, 0, [], "dfs") == goals
    with pytest.raises(ValueError, match="outside 0..3"):
        order_goals(goals, 4, [], "dfs")
    with pytest.raises(ValueError, match="dfs, bfs"):
        order_goals(goals, 0, [], "depth")


def test_plain_re_synthesize_records_a_trigger_without_a_group():
    v = Vocabulary(("found", "other"), ("re-synthesize", "a"))
    topo = Topology(("r1", "r2"), (("r1", "r2"),))
    t = compile_english("If you are sensing found then do re-synthesize\n"
                        "If you are not sensing found then do not re-synthesize\n"
                        "If you are sensing other then do a\nvisit r1", v, topo)
    (trig,) = t.resynthesis_triggers
    assert (trig.sensor, trig.action, trig.group, trig.line) == ("found", "re-synthesize",
                                                                  None, 1)
    assert t.trigger("found") == trig and t.trigger("other") is None
