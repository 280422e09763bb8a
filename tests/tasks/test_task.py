"""gr1kit task files: schema, map checks, compile command."""
import json
import os
import shutil

import pytest

from gr1kit.cli import main
from gr1kit.errors import InputError, SchemaError, SpecSemanticError, SpecSyntaxError
from gr1kit.tasks import load_spec
from gr1kit.tasks import TASK_SCHEMA, read_task, task_from_document

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
EX1 = os.path.join(ROOT, "docs", "examples", "example1_search_rescue.task.json")

MAP = {"regions": [{"name": "a", "polygon": [[0, 0], [2, 0], [2, 2], [0, 2]]},
                   {"name": "b", "polygon": [[2, 0], [4, 0], [4, 2], [2, 2]]}]}


def doc(**kw):
    d = {"format": "gr1kit-task", "map": MAP, "robot": {"size": 0.5},
         "sensors": ["s"], "actions": ["x"], "english": ["visit a", "visit b"]}
    d.update(kw)
    return d


def test_docs_schema_is_the_code_schema():
    with open(os.path.join(ROOT, "docs", "schemas", "task.schema.json")) as fh:
        assert json.load(fh) == TASK_SCHEMA


def test_inline_task_compiles():
    t = task_from_document(doc(), "t.json").compiled
    assert [c.id for c in t.spec.sys_liveness] == ["L1", "L2"]
    assert t.spec.sys_liveness[0].source.file == "t.json"


@pytest.mark.parametrize("change,path", [
    ({"robot": {}}, r"\$.robot"),
    ({"options": {"encoding": "bits"}}, r"\$.options.encoding"),
    ({"sensors": ["bad name"]}, r"\$.sensors\[0\]"),
    ({"extra": 1}, r"\$"),
    ({"format": "gr1kit-spec"}, r"\$.format"),
])
def test_schema_errors_name_the_json_path(change, path):
    with pytest.raises(SchemaError, match=path):
        task_from_document(doc(**change), "t.json")


def test_english_and_english_file_exclusive():
    with pytest.raises(SchemaError, match="exactly one of 'english' and 'english_file'"):
        task_from_document(doc(english_file="x.txt"), "t.json")


def test_map_errors_name_the_region():
    bad = {"regions": [{"name": "a", "polygon": [[0, 0], [2, 2], [2, 0], [0, 2]]}]}
    with pytest.raises(InputError, match="'a' is not a simple polygon"):
        task_from_document(doc(map=bad, english=["visit a"]), "t.json")
    with pytest.raises(InputError, match="'a' is too small"):
        task_from_document(doc(robot={"size": 1.5, "safety_factor": 2}), "t.json")


def test_english_errors_point_into_the_text():
    with pytest.raises(SpecSemanticError) as info:
        task_from_document(doc(english=["visit a", "visit c"]), "t.json")
    assert (info.value.line, info.value.column) == (2, 7)
    with pytest.raises(SpecSyntaxError):
        task_from_document(doc(english=["visit a then"]), "t.json")


def test_empty_locative_is_an_error():
    with pytest.raises(InputError, match="nothing lies between 'a' and 'b'"):
        task_from_document(doc(english=["visit between a and b"]), "t.json")


def test_locative_region_is_made_from_the_map():
    m = {"regions": [{"name": "a", "polygon": [[0, 0], [2, 0], [2, 2], [0, 2]]},
                     {"name": "h", "polygon": [[2, 0], [6, 0], [6, 1], [2, 1]]},
                     {"name": "b", "polygon": [[6, 0], [8, 0], [8, 2], [6, 2]]}]}
    t = task_from_document(doc(map=m, english=["visit near a", "always not between a and b"]),
                           "t.json").compiled
    cov = t.topology.covering()
    assert set(cov["near_a"]) >= set(cov["a"])
    # hull of a and b minus both, clipped to the map: exactly the hall h
    assert set(cov["between_a_and_b"]) == set(cov["h"])


def test_load_task_and_spec_dispatch(tmp_path):
    for name in ("example1_search_rescue.task.json", "example1_search_rescue.map.json"):
        shutil.copy(os.path.join(ROOT, "docs", "examples", name), tmp_path / name)
    p = str(tmp_path / "example1_search_rescue.task.json")
    spec = read_task(p).compiled.spec
    assert load_spec(p) == spec and spec.semantics == "robotics"


def test_compile_command_writes_spec_with_sources(tmp_path, capsys):
    out = tmp_path / "spec.json"
    png = tmp_path / "map.png"
    assert main(["compile", EX1, "-o", str(out), "--encoding", "int", "--plot", str(png)]) == 0
    spec = load_spec(str(out))
    assert any(v.name == "region" and v.hi == 3 for v in spec.variables)
    c = [c for _, c in spec.conjuncts() if c.id.startswith("L7")][0]
    assert c.source.sentence == "If you are not activating guide then visit all Dangerous"
    assert png.exists()
    assert "compiled" in capsys.readouterr().err


def test_compile_command_bad_input_exit_2(tmp_path, capsys):
    p = tmp_path / "t.json"
    p.write_text(json.dumps(doc(english=["visit zz"])))
    assert main(["compile", str(p), "-o", str(tmp_path / "o.json")]) == 2
    err = capsys.readouterr().err
    assert "t.json:1:7" in err and "not a sensor" in err and "Traceback" not in err


def test_load_spec_names_both_json_formats_when_refusing_one(tmp_path):
    p = tmp_path / "x.json"
    p.write_text('{"format": "slugs"}')
    with pytest.raises(SchemaError, match='expected one of "gr1kit-spec", "gr1kit-task"'):
        load_spec(str(p))


def test_a_compiled_task_keeps_its_semantics(tmp_path):
    out = tmp_path / "spec.json"
    assert main(["compile", EX1, "-o", str(out)]) == 0
    assert load_spec(str(out)).semantics == load_spec(EX1).semantics == "robotics"


def test_a_compiled_task_keeps_its_groups_triggers_and_exploration_order(tmp_path):
    out = tmp_path / "spec.json"
    assert main(["compile", EX1, "-o", str(out)]) == 0
    written, compiled = load_spec(str(out)).exploration, load_spec(EX1).exploration
    assert written == compiled
    assert written.groups == (("Safe", ("r0", "r1")), ("Dangerous", ("r2", "r3")))
    assert written.triggers == (("safeNewRegion", "re_synthesize", "Safe"),
                                ("dangerousNewRegion", "re_synthesize", "Dangerous"))
    assert written.order == "dfs"


@pytest.mark.parametrize("edit, message", [
    (lambda e: e["triggers"][0].update(sensor="nothing"), "'nothing' is not a declared env"),
    (lambda e: e["triggers"][0].update(action="safeNewRegion"),
     "'safeNewRegion' is not a declared sys"),
    (lambda e: e["triggers"][0].update(group="Nowhere"), "'Nowhere' is not one of the block"),
    (lambda e: e.update(order="sideways"), "exploration.order"),
])
def test_an_exploration_block_names_only_what_the_spec_declares(tmp_path, edit, message):
    out = tmp_path / "spec.json"
    assert main(["compile", EX1, "-o", str(out)]) == 0
    doc = json.loads(out.read_text())
    edit(doc["exploration"])
    out.write_text(json.dumps(doc))
    with pytest.raises(SchemaError, match=message):
        load_spec(str(out))
