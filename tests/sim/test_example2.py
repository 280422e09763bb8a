"""Example 2 in simulation (Section VI-B): the new-region sensor finds the
four rooms from the laser's grid, in the narrative's order and classes, the
assignment goes from the student's room to the professor's office, and the
cone keeps the robot out of classroom2 with its flag up; every re-synthesis
is certified by the explorer (H1-H5) and again from the run's files."""
import json
import os

from shapely.geometry import Point, Polygon

from gr1kit.check import verify_history
from gr1kit.sim import read_scenario

from sim_examples import SCENARIO2, example2  # noqa: F401 - a fixture


def _trace(d):
    with open(os.path.join(d, "trace.jsonl")) as fh:
        return [json.loads(line) for line in fh]


def test_four_rooms_found_in_the_narratives_order(example2):
    s = example2.summary
    found = [(e["region"], e["location"], e["details"]["class"], e["group"])
             for e in s["resyntheses"]]
    assert found == [("new1", "hall1", "large", "Classrooms"),
                     ("new2", "hall2", "large", "Classrooms"),
                     ("new3", "hall2", "small", "Offices"),
                     ("new4", "hall2", "small", "Offices")]
    assert all(e["realizable"] and e["verified"] and e["history"]["passed"]
               for e in s["resyntheses"])
    assert not s["refused"]
    steps = [e["step"] for e in s["resyntheses"]]
    assert steps[2] - steps[1] == 2                  # new3 right after new2
    sim = example2.simulation
    door = next(d for d in read_scenario(SCENARIO2).world.doors)
    assert sim["found"][3]["t"] >= door.opens_at      # new4 once its door opened
    for e, f in zip(s["resyntheses"], sim["found"]):
        d = e["details"]
        assert (d["width"], d["depth"]) == (f["width"], f["depth"])
        big = max(d["width"], d["depth"]) > 2 * 1.5 * 0.46
        assert d["class"] == ("large" if big else "small")


def test_the_rooms_found_are_in_the_rooms_of_the_world(example2):
    sc = read_scenario(SCENARIO2)
    areas = {a.name: a.polygon for a in sc.world.areas}
    rooms = {"new1": "lecture_room", "new2": "seminar_room", "new3": "copy_room",
             "new4": "professor_office"}
    for e in example2.summary["resyntheses"]:
        region = Polygon(e["polygon"])
        room = areas[rooms[e["region"]]]
        assert region.difference(room).area < 1e-9
        assert region.area > 0.4 * room.area


def test_the_assignment_goes_from_the_student_to_the_professor(example2):
    rows = _trace(example2.directory)
    handed = next(r["step"] for r in rows if r["inputs"]["assignment"])
    assert rows[handed - 1]["region"] == "new2"
    delivered = next(r["step"] for r in rows[handed:] if not r["inputs"]["assignment"])
    assert rows[delivered - 1]["region"] == "new4"
    # The robot searched the offices known then, new3 and office1, before new4 was found.
    new4 = example2.summary["resyntheses"][3]["step"]
    assert {"new3", "office1"} <= {r["region"] for r in rows[handed:new4]}
    sc = read_scenario(SCENARIO2)
    office = next(a.polygon for a in sc.world.areas if a.name == "professor_office")
    # The robot stood in the professor's office, in the world, when it read them.
    ticks = [x for x in example2.log["ticks"] if x[4] == delivered - 1]
    assert office.contains(Point(ticks[-1][1], ticks[-1][2]))


def test_the_cone_keeps_the_robot_out_of_classroom2_with_its_flag_up(example2):
    rows = _trace(example2.directory)
    for r in rows:
        assert r["outputs"]["flag"] == r["inputs"]["hazardous"]
        if r["inputs"]["hazardous"]:
            assert r["region"] != "classroom2"
    coned = [r["step"] for r in rows if r["inputs"]["hazardous"]]
    assert coned
    # Sensed in hall2 on the way to classroom2, which the robot then skips.
    assert any(rows[k - 1]["region"] == "hall2" and rows[k - 1]["goal_id"] == "L14"
               for k in coned)
    # Nor does the robot's body enter classroom2 on a step that senses the cone.
    sc = read_scenario(SCENARIO2)
    room = sc.loaded.map.region("classroom2").polygon
    for x in example2.log["ticks"]:
        if x[4] in coned:
            assert not room.intersects(Point(x[1], x[2]).buffer(sc.robot.radius - 1e-6))


def test_the_run_is_certified_from_its_files_and_pictured(example2):
    assert verify_history(example2.directory).passed
    names = sorted(os.path.basename(f) for f in example2.figures)
    assert names == ["fig4-1-new1.png", "fig4-2-new2.png", "fig4-3-new3.png",
                     "fig4-4-new4.png", "final.png"]
    for f in example2.figures:
        with open(f, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    page = open(example2.replay, encoding="utf-8").read()
    assert "<script" in page and "http" not in page        # no network
