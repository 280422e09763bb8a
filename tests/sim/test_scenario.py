"""Scenario files: the schema documented is the code's, the shipped
scenarios validate, and bad input ends in one line naming the file and the
item (exit 2, no traceback)."""
import copy
import json
import os

import pytest

from gr1kit.cli import main
from gr1kit.errors import InputError
from gr1kit.sim import SCENARIO_SCHEMA, read_scenario, scenario_from_document

from sim_examples import EX, ROOT, SCENARIO1, SCENARIO2


def test_the_documented_schema_is_the_one_in_the_code():
    with open(os.path.join(ROOT, "docs", "schemas", "scenario.schema.json")) as fh:
        assert json.load(fh) == SCENARIO_SCHEMA


def test_the_shipped_scenarios_read():
    two = read_scenario(SCENARIO2)
    assert two.min_width == pytest.approx(0.69)
    assert two.sensor.threshold == pytest.approx(1.38)          # 2 s D, the paper's
    assert (two.laser.fov, two.laser.step, two.laser.range, two.laser.rate) == \
        (240, 0.36, 4, 10)
    assert two.grid.cell == 0.1
    one = read_scenario(SCENARIO1)
    assert one.sensor.prefix("large") == "danger" and one.sensor.prefix("small") == "safe"


def _doc():
    with open(SCENARIO2) as fh:
        return json.load(fh)


def _set(path, value):
    def edit(doc):
        *head, last = path
        node = doc
        for k in head:
            node = node[k]
        if value is _DELETE:
            del node[last]
        else:
            node[last] = value
    return edit


_DELETE = object()

BAD = [
    ("format", _set(["format"], "gr1kit-events"), "$.format"),
    ("no task", _set(["task"], _DELETE), "'task' is a required property"),
    ("missing task file", _set(["task"], "nowhere.task.json"), "$.task: "),
    ("unknown key", _set(["robot", "wheels"], 3), "$.robot: Additional properties"),
    ("bad polygon", _set(["world", "areas", 0, "polygon"], [[0, 0], [1, 1], [0, 1], [1, 0]]),
     "$.world.areas[0].polygon: not a simple polygon"),
    ("name twice", _set(["world", "areas", 1, "name"], "hall1"),
     "$.world.areas[1].name: 'hall1' is used twice"),
    ("known region in a wall", _set(["world", "areas", 0, "polygon"],
                                    [[0, 0], [7, 0], [7, 2], [0, 2]]),
     "$.world: region 'hall1' of the task's map is not free space"),
    ("start outside", _set(["robot", "start"], [20, 20]), "$.robot.start: the robot"),
    ("start elsewhere", _set(["robot", "start"], [9, 5]),
     "$.robot.start: [9, 5] is in 'hall2', but the task starts in 'classroom1'"),
    ("diameter", _set(["robot", "diameter"], 0.5), "$.robot.diameter: 0.5 is not the task's"),
    ("laser too short", _set(["laser", "range"], 0.5), "$.laser.range: 0.5 m does not exceed"),
    ("coarse grid", _set(["grid", "cell"], 0.5), "$.grid.cell: 0.5 m is too coarse"),
    ("grid past memory", _set(["grid", "cell"], 1e-5),
     "$.grid.cell: a grid of 1e-05 m cells over the world"),
    ("not a sensor", _set(["new_region_sensor", "large"], "newLab"),
     "$.new_region_sensor.large: 'newLab' is not a sensor of the task"),
    ("not a trigger", _set(["new_region_sensor", "small"], "assignment"),
     "$.new_region_sensor.small: 'assignment' triggers no re-synthesis"),
    ("event on the region sensor", _set(["events", 0, "sensor"], "newOffice"),
     "$.events[0].sensor: 'newOffice' is the new-region sensor's"),
    ("no such area", _set(["events", 0, "in"], "kitchen"),
     "$.events[0].in: no area 'kitchen' in the world"),
    ("until before from", _set(["events", 2, "until"], 100),
     "$.events[2].until: 100 is before from 250"),
    ("set and seen", _set(["events", 0, "sensor"], "hazardous"),
     "$.events[2]: 'hazardous' is both set and seen"),
    ("event of no kind", _set(["events", 1], {"sensor": "assignment"}),
     "$.events[1]"),
]


@pytest.mark.parametrize("name,edit,message", BAD, ids=[b[0] for b in BAD])
def test_a_bad_scenario_is_one_line_naming_the_file_and_item(tmp_path, capsys, name, edit,
                                                              message):
    doc = copy.deepcopy(_doc())
    edit(doc)
    doc["task"] = os.path.join(EX, doc["task"]) if "task" in doc else None
    if doc["task"] is None:
        del doc["task"]
    path = tmp_path / "bad.scenario.json"
    path.write_text(json.dumps(doc))
    code = main(["simulate", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"gr1kit: {path}: "), err
    assert message in err, err
    assert not (tmp_path / "out").exists()


def test_malformed_json_names_the_line(tmp_path, capsys):
    path = tmp_path / "bad.scenario.json"
    path.write_text('{"format": "gr1kit-scenario",\n "version": }')
    assert main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 2
    assert f"{path}:2:" in capsys.readouterr().err


def test_a_scenario_document_needs_no_file():
    doc = _doc()
    doc["task"] = os.path.join(EX, doc["task"])
    sc = scenario_from_document(doc, "<mine>")
    assert sc.path == "<mine>" and len(sc.events) == 3
    with pytest.raises(InputError, match="<mine>"):
        scenario_from_document({**doc, "steps": 0}, "<mine>")


def test_a_world_that_breaks_the_tasks_assumptions_stops_with_exit_2(tmp_path, capsys):
    """Listing 1 assumes no room is found while the cone is seen; without
    ``defer_while`` and with a cone in hall1, new1 is found under it."""
    doc = _doc()
    doc["task"] = os.path.join(EX, doc["task"])
    del doc["new_region_sensor"]["defer_while"]
    doc["events"][2] = {"sensor": "hazardous", "sees": {"at": [4, 0.5], "within": 3.0}}
    path = tmp_path / "cone.scenario.json"
    path.write_text(json.dumps(doc))
    assert main(["simulate", str(path), "--out", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"gr1kit: {path}: the world breaks")
    assert "hazardous=1, newClassroom=1" in err
