"""The guarantees of gr1kit.testing's strategies that other tests rely on."""
from hypothesis import given

from gr1kit.logic import parse_formula, to_text
from gr1kit.logic.ast import variables_of
from gr1kit.testing import small_gr1_specs, small_variables


@given(small_variables())
def test_small_variables_are_as_documented(vs):
    env = [v.name for v in vs if v.is_bool and v.owner == "env"]
    sys_ = [v.name for v in vs if v.is_bool and v.owner == "sys"]
    ints = [v for v in vs if not v.is_bool]
    assert env == [f"e{k}" for k in range(len(env))] and 1 <= len(env) <= 2
    assert sys_ == [f"s{k}" for k in range(len(sys_))] and 1 <= len(sys_) <= 3
    assert [v.name for v in vs[:len(env) + len(sys_)]] == env + sys_
    assert len(ints) <= 1 and all(v.name == "n" and v.lo in (-1, 0, 1)
                                  and v.hi - v.lo in (1, 2) for v in ints)


@given(small_gr1_specs(max_conjuncts=3))
def test_small_gr1_specs_round_trip_and_keep_their_scopes(spec):
    env = {v.name for v in spec.env_vars}
    assert spec.name == "random"
    for part in ("env_init", "sys_init", "env_safety", "sys_safety", "env_liveness",
                 "sys_liveness"):
        assert len(spec.part(part)) <= 3
        for k, c in enumerate(spec.part(part), 1):
            assert parse_formula(to_text(c.formula)) == c.formula
            assert c.id.endswith(f":{k}")
    for c in spec.env_init:
        assert {v.name for v in variables_of(c.formula)} <= env
    for c in spec.env_init + spec.sys_init:
        assert not any(v.primed for v in variables_of(c.formula))
    for c in spec.env_safety + spec.env_liveness:
        assert {v.name for v in variables_of(c.formula) if v.primed} <= env



# ------------------------------------------------------------ maps and tasks

import json  # noqa: E402
import os  # noqa: E402

import networkx as nx  # noqa: E402
import pytest  # noqa: E402
from hypothesis import Phase, find, settings  # noqa: E402

from gr1kit.bench import make_instance  # noqa: E402
from gr1kit.formats.structuredslugs import parse_structuredslugs  # noqa: E402
from gr1kit.maps import (adjacency_graph, map_from_json, map_to_json,  # noqa: E402
                         shared_face_length, validate_map)
from gr1kit.run import RunOptions, explore  # noqa: E402
from gr1kit.synthesis import SynthesisOptions, synthesize  # noqa: E402
from gr1kit.tasks import task_from_document  # noqa: E402
from gr1kit.testing import (assert_expansion, assert_history_certified,  # noqa: E402
                            assert_realizable, assert_verified, english_tasks, expansions,
                            maps, partitions)


def _doors(m, width):
    return {frozenset(e) for e in adjacency_graph(m, width).edges()}


@given(maps(max_regions=14))
def test_maps_are_valid_connected_and_exact_through_json(m):
    assert 1 <= len(m.regions) <= 14
    assert validate_map(m, 0.5) is m
    assert nx.is_connected(adjacency_graph(m, 0.5))
    back = map_from_json(map_to_json(m))
    assert back.names == m.names and _doors(back, 0.5) == _doors(m, 0.5)
    # No sliver door: whatever two regions share is a door.
    assert _doors(m, 0.0) == _doors(m, 0.5)


@given(partitions(max_regions=12, min_width=0.75))
def test_partitions_tile_a_rectangle(m):
    from shapely.ops import unary_union
    whole = unary_union([r.polygon for r in m.regions])
    assert whole.equals(whole.envelope)
    assert abs(sum(r.area for r in m.regions) - whole.area) < 1e-9
    for a in m.regions:
        for b in m.regions:
            if a.name < b.name:
                assert shared_face_length(a.polygon, b.polygon) == pytest.approx(
                    shared_face_length(b.polygon, a.polygon))
    assert validate_map(m, 0.75) is m


@given(expansions(max_regions=10, min_known=2))
def test_expansions_are_definition_6(me):
    m, e = me
    assert len(e.known) >= 2 and e.reveals
    assert_expansion(m, e, 0.5)


def _verdict(doc):
    spec = task_from_document(doc).compiled.spec
    return synthesize(spec, SynthesisOptions(until="fixpoint")).realizable


def test_english_tasks_compile_and_meet_both_verdicts():
    first = settings(max_examples=200, phases=[Phase.generate])   # found, not shrunk
    assert _verdict(find(english_tasks(), _verdict, settings=first))
    assert not _verdict(find(english_tasks(), lambda d: not _verdict(d), settings=first))


UNREALIZABLE = "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb' <-> a'\n[SYS_LIVENESS]\n!b\n"


def test_assert_realizable_and_verified_say_why_they_fail():
    spec = parse_structuredslugs(UNREALIZABLE)
    with pytest.raises(AssertionError, match="unrealizable:\n.*livelock"):
        assert_realizable(spec)
    with pytest.raises(AssertionError, match="unrealizable"):
        assert_verified(spec)
    ok = parse_structuredslugs("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb' <-> a'\n")
    assert assert_realizable(ok).realizable
    assert assert_verified(ok).verified
    with pytest.raises(AssertionError, match="nothing was verified"):
        assert_verified(synthesize(ok, SynthesisOptions(until="strategy")))


def test_assert_history_certified_checks_the_run_from_its_files(tmp_path):
    inst = make_instance(5, 3, "patrol", 3)
    (tmp_path / "t.json").write_text(json.dumps(inst.task))
    (tmp_path / "e.json").write_text(json.dumps(dict(inst.events, steps=30)))
    run = explore(str(tmp_path / "t.json"), str(tmp_path / "e.json"), str(tmp_path / "run"),
                  RunOptions())
    assert len(run.summary["resyntheses"]) == 2
    assert assert_history_certified(run).passed
    # A trace step that no controller takes is caught (H5).
    path = tmp_path / "run" / "trace.jsonl"
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    rows[-3]["state"] = max(r["state"] for r in rows) + 1
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    with pytest.raises(AssertionError, match="H5"):
        assert_history_certified(os.path.join(tmp_path, "run"))


def test_the_property_test_in_the_docs_runs_as_printed():
    import re
    text = open(os.path.join(os.path.dirname(__file__), "..", "docs", "testing.md"),
                encoding="utf-8").read()
    (code,) = re.findall(r"```python\n(.*?)```", text, re.S)
    exec(compile(code, "docs/testing.md", "exec"), {})
