"""The paper's examples: Sec. IV-A translation, realizability, re-synthesis (Alg. 1, 2)."""
import os

import pytest
from hypothesis import Phase, find, given, settings, strategies as st

from gr1kit.tasks import map_topology, read_task
from gr1kit.lang import (CompileOptions, InitialState, Topology, Vocabulary,
                         compile_english, order_goals, recompile)
from gr1kit.logic.parser import parse_formula
from gr1kit.logic.printer import to_text
from gr1kit.maps import Region, add_region, adjacency_graph
from gr1kit.symbolic import solve_gr1
from gr1kit.testing import maps, sentences
from shapely.geometry import Polygon

EX = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "examples")
EX1 = os.path.join(EX, "example1_search_rescue.task.json")
EX2 = os.path.join(EX, "example2_classroom.task.json")


def norm(t):
    return to_text(parse_formula(t))


def test_example1_quantifiers_are_section_IV_A():
    t = read_task(EX1).compiled
    live = [to_text(c.formula) for c in t.spec.sys_liveness]
    # []<>(guide -> (r0 | r1))  /\  /\_{i in {2,3}} []<>(!guide -> r_i): the task
    # writes the guide sentence first (docs/running.md, Example 1)
    assert live == [norm("guide -> r0 | r1"), norm("!guide -> r2"), norm("!guide -> r3")]
    assert t.group_map == {"Safe": ("r0", "r1"), "Dangerous": ("r2", "r3")}
    assert {(x.sensor, x.group) for x in t.resynthesis_triggers} == {
        ("safeNewRegion", "Safe"), ("dangerousNewRegion", "Dangerous")}


@pytest.mark.parametrize("path", [EX1, EX2])
@pytest.mark.parametrize("encoding", ["onehot", "int"])
def test_examples_realizable(path, encoding):
    loaded = read_task(path)
    t = recompile(loaded.compiled) if encoding == "onehot" else None
    from dataclasses import replace
    task = loaded.compiled
    if encoding != task.region_encoding:
        task = recompile(replace(task, options=replace(task.options, encoding=encoding)))
    for sem in ("standard", "robotics"):
        assert solve_gr1(task.spec, semantics=sem).realizable


def test_example2_is_listing_1():
    t = read_task(EX2).compiled
    assert len(t.program.sentences) == 15
    c = t.spec.conjunct("L7")
    assert c.source.sentence == "Do flag if and only if you are sensing hazardous"
    assert to_text(c.formula) == norm("hazardous' <-> flag'")
    assert to_text(t.spec.conjunct("L15").formula) == norm("hazardous' -> !classroom2'")
    assert {(x.sensor, x.group) for x in t.resynthesis_triggers} == {
        ("newClassroom", "Classrooms"), ("newOffice", "Offices")}


def test_example1_resynthesis_section_V():
    """danger1 found next to r2: motion of Sec. V-B, goals of Alg. 2 (dfs and bfs)."""
    loaded = read_task(EX1)
    t = loaded.compiled
    danger1 = Region("danger1", Polygon([(2, 4), (4, 4), (4, 6), (2, 6)]))
    m = add_region(loaded.map, danger1, loaded.min_width, loaded.min_width)
    group = t.group_of_sensor("dangerousNewRegion")
    groups = {group: t.group_map[group] + ("danger1",)}
    topo = map_topology(m, loaded.min_width)
    new = recompile(t, topology=topo, groups=groups,
                    initial_state=InitialState.of("r2", person=False, guide=False))
    assert to_text(new.spec.conjunct("topology:r2").formula) == \
        norm("r2 -> r2' | r0' | r1' | r3' | danger1'")
    assert to_text(new.spec.conjunct("topology:danger1").formula) == \
        norm("danger1 -> danger1' | r2'")
    ids = dict(zip([to_text(c.formula) for c in new.spec.sys_liveness], new.goal_ids))
    g_r2, g_r3 = ids[norm("!guide -> r2")], ids[norm("!guide -> r3")]
    g_d1, g_safe = ids[norm("!guide -> danger1")], ids[norm("guide -> r0 | r1")]
    old = list(t.goal_ids)
    assert old == [g_safe, g_r2, g_r3]
    # Found in r2 heading to r3 (goal number 2): the guide goal and r2 are
    # complete (Alg. 2 l. 1), r3 is not.
    dfs = recompile(new, goal_order=order_goals(old, 2, [g_d1], "dfs"))
    bfs = recompile(new, goal_order=order_goals(old, 2, [g_d1], "bfs"))
    fm = lambda task: [to_text(c.formula) for c in task.spec.sys_liveness]  # noqa: E731
    assert fm(dfs) == [norm(x) for x in ("!guide -> danger1", "!guide -> r3",
                                          "guide -> r0 | r1", "!guide -> r2")]
    assert fm(bfs) == [norm(x) for x in ("!guide -> r3", "!guide -> danger1",
                                          "guide -> r0 | r1", "!guide -> r2")]
    # The state given to the first recompile stays when only the order changes.
    assert dfs.initial_state == new.initial_state is not None
    assert [c.id for c in dfs.spec.sys_init] == [c.id for c in new.spec.sys_init]
    assert solve_gr1(dfs.spec, semantics="robotics").realizable


VOCABULARY = Vocabulary(("s", "t"), ("a",), ("c",))


def _compiled(m, lines, encoding="onehot"):
    return compile_english("\n".join(lines), VOCABULARY, Topology.from_graph(adjacency_graph(m)),
                           CompileOptions(encoding=encoding))


@settings(max_examples=20)
@given(maps(max_regions=6), st.data())
def test_encodings_give_the_same_verdict(m, data):
    lines = data.draw(sentences(m.names))
    verdicts = {solve_gr1(_compiled(m, lines, enc).spec, semantics="robotics").realizable
                for enc in ("onehot", "int")}
    assert len(verdicts) == 1, lines


def test_random_tasks_cover_both_verdicts():
    pairs = maps(max_regions=6).flatmap(lambda m: st.tuples(st.just(m), sentences(m.names)))

    def verdict(pair):
        return solve_gr1(_compiled(*pair).spec, semantics="robotics").realizable
    first = settings(max_examples=200, phases=[Phase.generate])   # found, not shrunk
    assert verdict(find(pairs, verdict, settings=first))
    assert not verdict(find(pairs, lambda p: not verdict(p), settings=first))
