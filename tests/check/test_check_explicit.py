"""The explicit checker on hand-made cases: each obligation, its message, bad input."""
from __future__ import annotations

import copy
import json

import pytest
from hypothesis import given, settings, strategies as st

from gr1kit.check import ExtraObligations, verify_document, verify_strategy
from gr1kit.errors import SchemaError, VerificationFailed
from gr1kit.logic import GR1Spec, Source, Variable, make_conjuncts, parse_formula
from oracle import Game, strategy_document


def spec_of(variables, **parts):
    """A spec whose conjuncts carry a source line (to check messages)."""
    out = {}
    for part, texts in parts.items():
        fs = [parse_formula(t) for t in texts]
        srcs = [Source("t.spec", 10 + k, 1, t) for k, t in enumerate(texts)]
        out[part] = make_conjuncts(part, fs, srcs)
    return GR1Spec(variables=tuple(variables), name="t.spec", **out)


A, B, C = Variable("a", "env"), Variable("b", "sys"), Variable("c", "sys")
N = Variable("n", "sys", 0, 2)


def follow_spec():
    return spec_of([A, B], sys_safety=["b' <-> a'"], env_liveness=["a"],
                   sys_liveness=["b"])


def good(spec, semantics="standard"):
    doc = strategy_document(Game(spec), semantics)
    assert doc is not None
    return doc


def state_of(doc, **val):
    return next(s for s in doc["states"] if all(s["valuation"][k] == v for k, v in val.items()))


def test_correct_strategy_passes_every_obligation():
    spec = follow_spec()
    res = verify_strategy(spec, good(spec))
    assert res.ok and not res.failures
    assert res.checked == ("initial", "safety", "completeness", "liveness", "well-formed")
    assert dict(res.stats)["reachable"] == len(good(spec)["states"])
    assert res.summary().startswith("verified (strategy, standard)")
    assert res.raise_if_failed() is res


def test_safety_failure_names_transition_and_conjunct():
    spec = follow_spec()
    doc = good(spec)
    for s in doc["states"]:
        s["valuation"]["b"] = not s["valuation"]["a"]  # answers the opposite
    res = verify_strategy(spec, doc)
    assert not res.ok
    f = next(f for f in res.failures if f.obligation == "safety")
    assert [c.id for c in f.conjuncts] == ["SYS_TRANS:1"]
    assert f.conjuncts[0].where == "t.spec:10"
    text = f.describe()
    assert "[safety] transition violates sys safety" in text
    assert "SYS_TRANS:1 (t.spec:10): b' <-> a'" in text
    assert "env input: a'=" in text
    with pytest.raises(VerificationFailed) as err:
        res.raise_if_failed()
    assert err.value.exit_code == 4


def test_completeness_failure_gives_the_missing_input():
    spec = follow_spec()
    doc = good(spec)
    st = doc["states"][0]
    keep = [t for t in st["successors"]
            if doc["states"][t]["valuation"]["a"] is True]
    st["successors"] = keep
    res = verify_strategy(spec, doc)
    f = next(f for f in res.failures if f.obligation == "completeness")
    assert dict(f.input) == {"a": False}
    assert f.states[0].id == st["id"]


def test_liveness_failure_is_a_lasso():
    # The system may keep b low forever while a is high infinitely often.
    spec = spec_of([A, B], env_liveness=["a"], sys_liveness=["b"])
    states = [{"id": i, "valuation": {"a": bool(i), "b": False}, "goal": 0,
               "successors": [0, 1]} for i in (0, 1)]
    doc = {"format": "gr1kit-strategy", "version": 1, "goals": 1, "initial": [0, 1],
           "variables": [{"name": "a", "owner": "env", "type": "bool"},
                         {"name": "b", "owner": "sys", "type": "bool"}],
           "states": states}
    res = verify_strategy(spec, doc)
    [f] = res.failures
    assert f.obligation == "liveness"
    assert [c.id for c in f.conjuncts] == ["SYS_LIVENESS:1", "ENV_LIVENESS:1"]
    cycle = [dict(s.valuation) for s in f.lasso.cycle]
    assert any(v["a"] for v in cycle) and not any(v["b"] for v in cycle)
    assert "cycle (repeats forever)" in f.describe()


def test_liveness_needs_env_fairness():
    # Same strategy, but the env assumption (a) is never met on the b-less
    # cycle when the environment keeps a low: with []<>a assumed and only an
    # a-low cycle available, there is no fair violating run.
    spec = spec_of([A, B], env_safety=["!a'"], env_init=["!a"], env_liveness=["a"],
                   sys_liveness=["b"])
    states = [{"id": 0, "valuation": {"a": False, "b": False}, "goal": 0, "successors": [0]}]
    doc = {"format": "gr1kit-strategy", "version": 1, "goals": 1, "initial": [0],
           "variables": [{"name": "a", "owner": "env", "type": "bool"},
                         {"name": "b", "owner": "sys", "type": "bool"}],
           "states": states}
    assert verify_strategy(spec, doc).ok


def test_transition_goal_is_read_on_the_transition():
    # Goal "b & !b'": the strategy toggles b, meeting it every other step.
    spec = spec_of([A, B], sys_liveness=["b & !b'"])
    states = []
    for i, (a, b) in enumerate([(x, y) for x in (False, True) for y in (False, True)]):
        states.append({"id": i, "valuation": {"a": a, "b": b}, "goal": 0, "successors": []})
    for s in states:
        s["successors"] = [t["id"] for t in states
                           if t["valuation"]["b"] != s["valuation"]["b"]]
    doc = {"format": "gr1kit-strategy", "version": 1, "goals": 1, "initial": [0, 2],
           "variables": [{"name": "a", "owner": "env", "type": "bool"},
                         {"name": "b", "owner": "sys", "type": "bool"}],
           "states": states}
    assert verify_strategy(spec, doc).ok
    for s in states:  # now b never changes: the goal is never met
        s["successors"] = [t["id"] for t in states
                           if t["valuation"]["b"] == s["valuation"]["b"]]
    res = verify_strategy(spec, doc)
    assert {f.obligation for f in res.failures} == {"liveness"}


@pytest.mark.parametrize("semantics", ["standard", "robotics"])
def test_initial_coverage_per_semantics(semantics):
    spec = spec_of([A, B], sys_safety=["b' <-> a'"])
    doc = good(spec, semantics)
    # Drop an initial state: standard needs one per x, robotics one per (x, y).
    doc["initial"] = doc["initial"][1:]
    res = verify_strategy(spec, doc, semantics)
    [f] = [f for f in res.failures if f.obligation == "initial"]
    assert semantics in f.message


def test_standard_accepts_one_initial_state_per_input():
    spec = spec_of([A, B], sys_safety=["b' <-> a'"])
    std = good(spec, "standard")
    assert len(std["initial"]) == 2
    assert verify_strategy(spec, std, "standard").ok
    assert not verify_strategy(spec, std, "robotics").ok  # (a, !b) etc. missing


def test_initial_state_violating_sys_init():
    spec = spec_of([A, B], sys_init=["!b"])
    doc = good(spec)
    doc["states"][doc["initial"][0]]["valuation"]["b"] = True
    res = verify_strategy(spec, doc)
    f = next(f for f in res.failures if f.obligation == "initial")
    assert f.conjuncts[0].id == "SYS_INIT:1"


def test_integer_out_of_range_is_reported():
    spec = spec_of([A, N], sys_safety=["n' <= 2"])
    doc = good(spec)
    st = doc["states"][-1]
    st["valuation"]["n"] = 3
    res = verify_strategy(spec, doc)
    msgs = " ".join(f.message for f in res.failures)
    assert "n=3 is outside 0..2" in msgs


@pytest.mark.parametrize("value", [10**30, -10**30, 2**63, -2**63 - 1])
def test_a_value_past_64_bits_is_out_of_range_not_an_error(value):
    # Found by the readers' fuzzing: such a value overflowed the checker's
    # 64-bit arrays (an internal error) where it is a failed obligation.
    spec = spec_of([A, N], sys_safety=["n' <= 2"])
    doc = good(spec)
    doc["states"][-1]["valuation"]["n"] = value
    res = verify_strategy(spec, doc)
    assert not res.ok
    assert f"n={value} is outside 0..2" in " ".join(f.message for f in res.failures)


def test_goal_counter_is_checked():
    spec = spec_of([A, B, C], sys_liveness=["b", "c"])
    doc = good(spec)
    assert verify_strategy(spec, doc).ok
    bad = copy.deepcopy(doc)
    s = next(s for s in bad["states"] if s["id"] not in bad["initial"])
    s["goal"] = 1 - s["goal"]
    res = verify_strategy(spec, bad)
    assert any("goal counter" in f.message for f in res.failures)


def test_goal_order_extra_obligation():
    spec = spec_of([A, B, C], sys_liveness=["b", "c"])
    doc = good(spec)
    assert verify_strategy(spec, doc, extra=ExtraObligations(goal_order=(0, 1))).ok
    res = verify_strategy(spec, doc, extra=ExtraObligations(goal_order=(1, 0)))
    # Swapping the goals makes the counters wrong unless both goals are met together.
    met_together = all(s["valuation"]["b"] == s["valuation"]["c"] for s in doc["states"])
    assert res.ok == met_together


def test_extra_initial_state():
    spec = follow_spec()
    doc = good(spec)
    have = doc["states"][doc["initial"][0]]["valuation"]
    assert verify_strategy(spec, doc, extra=ExtraObligations(initial=(have,))).ok
    missing = {"a": have["a"], "b": not have["b"]}
    res = verify_strategy(spec, doc, extra=ExtraObligations(initial=(missing,)))
    assert any("extra obligation 0" in f.message for f in res.failures)


def test_env_deadlock_is_won():
    spec = spec_of([A, B], env_safety=["false"], sys_liveness=["b"])
    doc = good(spec)
    assert all(not s["successors"] for s in doc["states"])
    assert verify_strategy(spec, doc).ok


@pytest.mark.parametrize("mutate,path", [
    (lambda d: d.pop("states"), "$: missing key 'states'"),
    (lambda d: d.update(format="x"), "$.format"),
    (lambda d: d["states"][0]["valuation"].pop("b"), "$.states[0].valuation: missing"),
    (lambda d: d["states"][0]["valuation"].update(b=1), "$.states[0].valuation.b: expected a Boolean"),
    (lambda d: d["states"][0]["successors"].append(99), "$.states[0].successors[2]: no state"),
    (lambda d: d["initial"].append("zz"), "$.initial[2]"),
    (lambda d: d["variables"].pop(), "$.variables: missing b"),
    (lambda d: d["variables"][0].update(owner="sys"), "$.variables[0].owner"),
    (lambda d: d.update(goals="1"), "$.goals: expected an integer"),
    (lambda d: d.update(semantics="weird"), "$.semantics"),
])
def test_malformed_strategy_is_a_schema_error(mutate, path):
    spec = follow_spec()
    doc = good(spec)
    doc["states"][0]["successors"] = doc["states"][0]["successors"][:2]
    mutate(doc)
    with pytest.raises(SchemaError) as err:
        verify_strategy(spec, doc)
    assert str(err.value).startswith(path) or path in str(err.value)
    assert err.value.exit_code == 2
    assert "\n" not in str(err.value)


def test_not_json_is_a_schema_error(tmp_path):
    p = tmp_path / "s.json"
    p.write_text("{ not json")
    with pytest.raises(SchemaError) as err:
        verify_document(follow_spec(), str(p))
    assert "not JSON" in str(err.value) and str(p) in str(err.value)


def test_document_dispatch_and_json_roundtrip(tmp_path):
    spec = follow_spec()
    p = tmp_path / "s.json"
    p.write_text(json.dumps(good(spec)))
    res = verify_document(spec, str(p))
    assert res.ok and res.kind == "strategy"
    json.dumps(res.to_json())


#: Small directed graphs: (states, transitions between them).
_GRAPHS = st.integers(1, 12).flatmap(lambda n: st.tuples(
    st.just(n), st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)),
                         max_size=40)))


def _arrays(edges):
    """The transitions as the checker holds them: source and target arrays."""
    import numpy as np
    return (np.array([u for u, _ in edges], dtype=np.int64),
            np.array([v for _, v in edges], dtype=np.int64))


@settings(max_examples=300, deadline=None)
@given(_GRAPHS)
def test_trimming_keeps_every_transition_on_a_cycle(graph):
    # What the liveness check trims before its strongly connected
    # components: every transition inside a component (on a cycle) stays,
    # and a graph without cycles trimmed to the end has none left.
    import networkx as nx

    from gr1kit.check.explicit import _on_cycles
    n, edges = graph
    src, dst = _arrays(edges)
    keep = _on_cycles(src, dst, n)
    g = nx.DiGraph(edges)
    g.add_nodes_from(range(n))
    comp = {v: k for k, c in enumerate(nx.strongly_connected_components(g)) for v in c}
    for (u, v), kept in zip(edges, keep.tolist()):
        if comp[u] == comp[v] and (u != v or g.has_edge(u, u)):
            assert kept, (u, v)
    if nx.is_directed_acyclic_graph(g) and len(edges) <= 4:
        assert not keep.any()


@settings(max_examples=300, deadline=None)
@given(_GRAPHS)
def test_the_liveness_checks_components_are_networkxs(graph):
    # The strongly connected components the liveness check finds are
    # networkx's, as a partition of the states on some transition; a state
    # on none has -1.
    import networkx as nx

    from gr1kit.check.explicit import _components
    n, edges = graph
    src, dst = _arrays(edges)
    comp, n_comps = _components(src, dst, n)
    g = nx.DiGraph(edges)
    want = {frozenset(c) for c in nx.strongly_connected_components(g)}
    got = {}
    for v, c in enumerate(comp.tolist()):
        assert (c >= 0) == (v in g)
        if c >= 0:
            got.setdefault(c, set()).add(v)
    assert {frozenset(c) for c in got.values()} == want
    assert sorted(got) == list(range(n_comps))


def test_the_liveness_checks_components_on_a_long_cycle():
    # 200,000 states in one cycle, with a chord: no recursion to run out of.
    import numpy as np

    from gr1kit.check.explicit import _components
    n = 200_000
    src = np.concatenate([np.arange(n), [5]])
    dst = np.concatenate([(np.arange(n) + 1) % n, [n // 2]])
    comp, n_comps = _components(src, dst, n)
    assert n_comps == 1 and (comp == 0).all()


def test_trimming_stops_on_a_long_path_and_keeps_its_cycle():
    # A path of 1,000 states into a cycle of three loses a state at each
    # end per round: the rounds stop early, and what is left holds the cycle.
    import numpy as np

    from gr1kit.check.explicit import _on_cycles
    src = np.array(list(range(1000)) + [1000, 1001, 1002], dtype=np.int64)
    dst = np.array(list(range(1, 1001)) + [1001, 1002, 1000], dtype=np.int64)
    keep = _on_cycles(src, dst, 1003)
    assert keep[-3:].all() and 0 < np.count_nonzero(~keep) < 100


def _corruptions():
    """Ways to break one state of a strategy document (k: its index)."""
    def value(k, new):
        return lambda d: d["states"][k]["valuation"].update(new)
    return [
        lambda d, k: None,
        lambda d, k: value(k, {"b": 1})(d),
        lambda d, k: value(k, {"n": True})(d),
        lambda d, k: value(k, {"n": "1"})(d),
        lambda d, k: value(k, {"n": 1.0})(d),
        lambda d, k: value(k, {"zz": 0})(d),
        lambda d, k: d["states"][k]["valuation"].pop("a"),
        lambda d, k: d["states"][k].pop("goal"),
        lambda d, k: d["states"][k].update(goal=False),
        lambda d, k: d["states"][k].update(id=True),
        lambda d, k: d["states"][k].update(id=d["states"][0]["id"]),
        lambda d, k: d["states"][k].update(id=str(d["states"][k]["id"])),
        lambda d, k: d["states"][k].update(successors=tuple(d["states"][k]["successors"])),
        lambda d, k: d["states"][k]["successors"].append(True),
        lambda d, k: d["states"][k]["successors"].append(10**6),
        lambda d, k: d["states"].__setitem__(k, []),
        lambda d, k: d["initial"].append(-1),
        lambda d, k: d["states"][k].update(valuation=[]),
    ]


@pytest.mark.parametrize("which", range(len(_corruptions())))
@settings(max_examples=6, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from(["standard", "robotics"]))
def test_a_strategy_read_at_once_is_read_as_state_by_state(which, where, semantics):
    # The column-wise reading of a document gives what the state-by-state
    # one gives, and on a malformed document the same error (the first
    # problem, by its JSON path); both on the same document.
    from gr1kit.check import strategy_io
    spec = spec_of([A, B, N], sys_safety=["b' <-> a'", "n' = 0 | n' = 1 | n' = 2"],
                   env_liveness=["a"], sys_liveness=["b", "n = 2"])
    doc = good(spec, semantics)
    k = where % len(doc["states"])
    _corruptions()[which](doc, k)

    def outcome(read):
        try:
            return read(copy.deepcopy(doc), spec)
        except SchemaError as err:
            return str(err)
    at_once = outcome(strategy_io.read_strategy)
    real = strategy_io._states_at_once
    try:
        strategy_io._states_at_once = lambda *a: None
        one_by_one = outcome(strategy_io.read_strategy)
    finally:
        strategy_io._states_at_once = real
    assert at_once == one_by_one
    if which == 0:
        assert not isinstance(at_once, str) and verify_strategy(spec, doc, semantics).ok
