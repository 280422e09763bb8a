"""DOT drawings of explicit strategies."""
import pytest

from gr1kit.errors import SchemaError
from gr1kit.formats.dot import counterstrategy_to_dot, strategy_to_dot

DOC = {
    "format": "gr1kit-strategy", "version": 1, "goals": 2, "semantics": "standard",
    "variables": [{"name": "a", "owner": "env", "type": "bool"},
                  {"name": "b", "owner": "env", "type": "bool"},
                  {"name": "n", "owner": "sys", "type": "int", "lo": 0, "hi": 5},
                  {"name": "go", "owner": "sys", "type": "bool"}],
    "initial": [0, 1],
    "states": [
        {"id": 0, "valuation": {"a": False, "b": True, "n": 0, "go": True}, "goal": 0,
         "successors": [1, 2]},
        {"id": 1, "valuation": {"a": True, "b": False, "n": 3, "go": False}, "goal": 1,
         "successors": [0]},
        {"id": 2, "valuation": {"a": False, "b": False, "n": 5, "go": False}, "goal": 1,
         "successors": []},
    ],
}


def test_states_edges_and_initial_marks():
    dot = strategy_to_dot(DOC)
    lines = dot.splitlines()
    assert lines[0] == "digraph strategy {" and lines[-1] == "}"
    assert '  s0 [label="q0  goal 0\\nenv: b\\nsys: n=0 go"];' in lines
    assert '  s1 [label="q1  goal 1\\nenv: a\\nsys: n=3"];' in lines
    assert '  s2 [label="q2  goal 1\\nsys: n=5", style=dashed];' in lines
    assert lines.count("  __init -> s0;") == 1 and "  __init -> s1;" in lines
    assert "  __init -> s2;" not in lines
    assert [ln for ln in lines if "->" in ln and "__init" not in ln] == [
        "  s0 -> s1;", "  s0 -> s2;", "  s1 -> s0;"]


def test_deterministic():
    assert strategy_to_dot(DOC) == strategy_to_dot(dict(DOC))


def test_counterstrategy_flag_and_format():
    counter = dict(DOC, format="gr1kit-counterstrategy")
    assert strategy_to_dot(counter).startswith("digraph counterstrategy {")
    assert "blocks goal 0" in counterstrategy_to_dot(DOC)
    assert strategy_to_dot(counter, counter=False).startswith("digraph strategy {")


def test_quotes_are_escaped():
    doc = dict(DOC, variables=[{"name": 'we"ird', "owner": "sys", "type": "bool"}],
               states=[{"id": 0, "valuation": {'we"ird': True}, "goal": 0, "successors": []}],
               initial=[0])
    assert '\\"' in strategy_to_dot(doc, name="my graph")
    assert strategy_to_dot(doc, name="my graph").startswith('digraph "my graph" {')


@pytest.mark.parametrize("doc, message", [
    (dict(DOC, states=None), r"\$.states: expected a list"),
    (dict(DOC, initial=[7]), r"\$.initial\[0\]: no state with id 7"),
    (dict(DOC, states=[{"valuation": {}}]), r"\$.states\[0\]: expected an object with \"id\""),
    (dict(DOC, states=[{"id": 0, "successors": [9]}], initial=[]), "successor 9"),
])
def test_bad_documents(doc, message):
    with pytest.raises(SchemaError, match=message):
        strategy_to_dot(doc)
