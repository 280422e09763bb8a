"""The explorer (gr1kit.run): Algorithms 1 and 2 through the run loop, the
paper's Examples 1 and 2 end to end, certified history (H1-H5), refusals,
unrealizable growth.  Every controller a run emits is verified by the z3
checker inside the run (H1), and again by ``verify_history``."""
import json
import os
import shutil

import pytest

from gr1kit.check import verify_history
from gr1kit.cli import main
from gr1kit.errors import InputError
from gr1kit.logic.printer import to_text
from gr1kit.logic.parser import parse_formula
from gr1kit.run import RunOptions, explore

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
EX = os.path.join(ROOT, "docs", "examples")
TASK1 = os.path.join(EX, "example1_search_rescue.task.json")
EVENTS1 = os.path.join(EX, "example1_search_rescue.events.json")
TASK2 = os.path.join(EX, "example2_classroom.task.json")
EVENTS2 = os.path.join(EX, "example2_classroom.events.json")


def norm(text):
    return to_text(parse_formula(text))


def spec_of(run_dir, k):
    with open(os.path.join(run_dir, str(k), "spec.json")) as fh:
        return json.load(fh)


def trace_of(run_dir):
    with open(os.path.join(run_dir, "trace.jsonl")) as fh:
        return [json.loads(line) for line in fh]


def formulas(doc, part):
    return [norm(c if isinstance(c, str) else c["formula"]) for c in doc[part]]


def conjunct(doc, cid):
    for part in ("sys_safety", "env_safety", "sys_liveness", "sys_init"):
        for c in doc[part]:
            if isinstance(c, dict) and c.get("id") == cid:
                return norm(c["formula"])
    raise KeyError(cid)


@pytest.fixture(scope="module")
def example1(tmp_path_factory):
    """Example 1 under both orders (12 steps each: both regions found)."""
    out = {}
    for order in ("dfs", "bfs"):
        d = str(tmp_path_factory.mktemp(f"ex1-{order}") / "run")
        res = explore(TASK1, EVENTS1, d, RunOptions(order=order, steps=12))
        out[order] = (d, res.summary)
    return out


def test_example1_motion_constraints_are_section_V_B(example1):
    d, s = example1["dfs"]
    first, second = spec_of(d, 1), spec_of(d, 2)
    assert conjunct(first, "topology:r2") == norm("r2 -> r2' | r0' | r1' | r3' | danger1'")
    assert conjunct(first, "topology:danger1") == norm("danger1 -> danger1' | r2'")
    # After safe1 too: the paper's whole updated motion formula.
    paper = {"r0": "r0 -> r0' | r2'", "r1": "r1 -> r1' | r2'",
             "r2": "r2 -> r2' | r0' | r1' | r3' | danger1'",
             "r3": "r3 -> r3' | r2' | safe1'", "danger1": "danger1 -> danger1' | r2'",
             "safe1": "safe1 -> safe1' | r3'"}
    for region, text in paper.items():
        assert conjunct(second, f"topology:{region}") == norm(text), region


def test_example1_goal_orders_are_algorithm_2(example1):
    """danger1 is found in r2 when the guide goal and r2 are done (goal
    number 2, heading to r3): depth first puts it first, breadth first
    after r3; the completed goals go last (Section V-C)."""
    want = {"dfs": ["!guide -> danger1", "!guide -> r3", "guide -> r0 | r1", "!guide -> r2"],
            "bfs": ["!guide -> r3", "!guide -> danger1", "guide -> r0 | r1", "!guide -> r2"]}
    for order, (d, s) in example1.items():
        e = s["resyntheses"][0]
        assert (e["region"], e["location"], e["goal_number"]) == ("danger1", "r2", 2)
        assert e["completed"] == ["L6", "L7[r2]"] and e["incomplete"] == ["L7[r3]"]
        assert e["new_goals"] == ["L7[danger1]"]
        assert formulas(spec_of(d, 1), "sys_liveness") == [norm(x) for x in want[order]]
        assert e["history"]["passed"] and e["verified"] and e["realizable"]


def test_example1_the_robot_pursues_the_new_order(example1):
    """The trace after the break: depth first enters danger1 before r3,
    breadth first r3 before danger1; both resume in r2 with the captured
    state, the sensor and re-synthesize reset."""
    for order, first in (("dfs", "danger1"), ("bfs", "r3")):
        d, s = example1[order]
        rows = trace_of(d)
        brk = s["resyntheses"][0]["step"]
        assert rows[brk]["valuation"]["re_synthesize"] and rows[brk]["event"]["found"] == "danger1"
        resumed = rows[brk + 1]
        assert resumed["event"] == {"resumed": True, "after_step": brk}
        assert resumed["region"] == "r2" and resumed["controller"] == 1
        assert not resumed["valuation"]["re_synthesize"]
        assert not resumed["valuation"]["dangerousNewRegion"]
        later = [r["region"] for r in rows[brk + 1:] if r["region"] in ("danger1", "r3")]
        assert later[0] == first, (order, later)
        assert verify_history(d).passed


def test_example1_safe1_joins_safe_without_a_new_goal(example1):
    d, s = example1["dfs"]
    e = s["resyntheses"][1]
    assert (e["region"], e["group"], e["new_goals"]) == ("safe1", "Safe", [])
    with open(os.path.join(d, "2", "controller.json")) as fh:
        meta = json.load(fh)
    assert meta["groups"]["Safe"] == ["r0", "r1", "safe1"]
    assert meta["groups"]["Dangerous"] == ["r2", "r3", "danger1"]
    assert conjunct(spec_of(d, 2), "L6") == norm("guide -> r0 | r1 | safe1")


def test_example2_follows_section_VI_B(tmp_path):
    d = str(tmp_path / "run")
    s = explore(TASK2, EVENTS2, d).summary
    found = [(e["region"], e["group"], e["location"]) for e in s["resyntheses"]]
    assert found == [("new1", "Classrooms", "hall1"), ("new2", "Classrooms", "hall2"),
                     ("new3", "Offices", "hall2"), ("new4", "Offices", "hall2")]
    assert all(e["realizable"] and e["history"]["passed"] for e in s["resyntheses"])
    rows = trace_of(d)
    assert rows[0]["region"] == "classroom1"
    handed = next(r["step"] for r in rows if r["inputs"]["assignment"])
    assert rows[handed - 1]["region"] == "new2"          # the student in new2
    delivered = next(r["step"] for r in rows[handed:] if not r["inputs"]["assignment"])
    assert rows[delivered - 1]["region"] == "new4"       # the professor in new4
    # With the assignment the robot searches offices, new3 and office1 among them.
    searched = {r["region"] for r in rows[handed:delivered]}
    assert {"new3", "office1", "new4"} <= searched
    # The flag is up exactly while the cone is sensed, and classroom2 is
    # never entered while it is.
    for r in rows:
        assert r["outputs"]["flag"] == r["inputs"]["hazardous"]
        if r["inputs"]["hazardous"]:
            assert r["region"] != "classroom2"
    cone = [r for r in rows if r["inputs"]["hazardous"]]
    assert cone and rows[cone[0]["step"] - 1]["region"] == "hall2"
    assert verify_history(d).passed


# ------------------------------------------------------------- mutations

@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    d = str(tmp_path_factory.mktemp("ex1") / "run")
    explore(TASK1, EVENTS1, d, RunOptions(steps=12))
    assert verify_history(d).passed
    return d


def _tampered(finished, tmp_path, edit):
    d = str(tmp_path / "copy")
    shutil.copytree(finished, d)
    edit(d)
    return verify_history(d)


def _edit_json(d, rel, fn):
    path = os.path.join(d, *rel.split("/"))
    with open(path) as fh:
        doc = json.load(fh)
    fn(doc)
    with open(path, "w") as fh:
        json.dump(doc, fh)


def _edit_trace(d, fn):
    rows = trace_of(d)
    fn(rows)
    with open(os.path.join(d, "trace.jsonl"), "w") as fh:
        for r in rows:
            fh.write(json.dumps(r) + "\n")


def _flip_initial(doc):
    st = next(s for s in doc["states"] if s["id"] in doc["initial"])
    st["valuation"]["guide"] = not st["valuation"]["guide"]


def _swap_goals(doc):
    doc["sys_liveness"][0], doc["sys_liveness"][1] = doc["sys_liveness"][1], \
        doc["sys_liveness"][0]


def _move_r3(doc):
    r3 = next(r for r in doc["regions"] if r["name"] == "r3")
    r3["polygon"] = [[x + 0.5, y] for x, y in r3["polygon"]]


def _drop_sentence(doc):
    doc["sys_liveness"] = [c for c in doc["sys_liveness"]
                           if not (isinstance(c, dict) and c.get("id") == "L6")]


def _jump(rows):
    k = next(i for i, r in enumerate(rows) if r["region"] == "r2" and i > 3)
    rows[k]["region"] = "safe1" if rows[k]["controller"] == 2 else "r0"


@pytest.mark.parametrize("name,edit,caught", [
    ("initial state", lambda d: _edit_json(d, "1/strategy.json", _flip_initial), "H2"),
    ("goal order", lambda d: _edit_json(d, "1/spec.json", _swap_goals), "H3"),
    ("topology", lambda d: _edit_json(d, "1/map.json", _move_r3), "H4"),
    ("dropped sentence", lambda d: _edit_json(d, "1/spec.json", _drop_sentence), "H4"),
    ("group", lambda d: _edit_json(d, "1/controller.json",
                                   lambda m: m["groups"]["Dangerous"].remove("r3")), "H4"),
    ("trace step", lambda d: _edit_trace(d, _jump), "H5"),
    ("completed goals", lambda d: _edit_json(
        d, "summary.json", lambda s: s["completed_goals"].pop()), "H5"),
])
def test_a_tampered_run_is_caught_by_the_obligation_that_names_it(finished, tmp_path, name,
                                                                  edit, caught):
    res = _tampered(finished, tmp_path, edit)
    assert not res.passed, name
    assert not res.obligations[caught].passed, (name, res.describe())


def test_a_tampered_strategy_fails_h1(finished, tmp_path):
    def cut(doc):
        doc["states"][0]["successors"] = []
    res = _tampered(finished, tmp_path, lambda d: _edit_json(d, "1/strategy.json", cut))
    assert not res.obligations["H1"].passed


# ------------------------------------------------- growth that cannot be taken

LOCKED = {
    "format": "gr1kit-task", "version": 1, "name": "locked_rooms",
    "map": {"regions": [{"name": "a", "polygon": [[0, 0], [2, 0], [2, 2], [0, 2]]},
                        {"name": "b", "polygon": [[2, 0], [4, 0], [4, 2], [2, 2]]}]},
    "robot": {"size": 0.5, "safety_factor": 1.0},
    "sensors": ["locked", "newRoom"], "actions": ["re-synthesize"],
    "initial_region": "a",
    "english": ["Environment starts with false", "Robot starts with false",
                "Group Rooms is empty",
                "Visit all Rooms", "Visit b",
                "If you are sensing locked then always not any Rooms",
                "If you are sensing newRoom then do re-synthesize and add to Rooms",
                "If you are sensing newRoom then stay there",
                "If you are not sensing newRoom then do not re-synthesize",
                "Always not (newRoom and locked)",
                "Infinitely often not newRoom"],
}


def _write(tmp_path, name, doc):
    p = tmp_path / name
    p.write_text(json.dumps(doc))
    return str(p)


def test_a_growth_that_makes_the_task_unrealizable_keeps_the_robot_safe(tmp_path):
    """The room found may stay locked forever (no assumption says it opens):
    visiting it cannot be guaranteed.  The robot goes on with the controller
    of the old map and never enters the room; the explanation, in the
    task's sentences, is in the run directory."""
    task = _write(tmp_path, "t.json", LOCKED)
    events = _write(tmp_path, "e.json", {
        "format": "gr1kit-events", "version": 1,
        "events": [{"in_region": "b", "discover": {
            "sensor": "newRoom", "region": "c",
            "polygon": [[4, 0], [6, 0], [6, 2], [4, 2]]}}]})
    d = str(tmp_path / "run")
    s = explore(task, events, d, RunOptions(steps=15)).summary
    (e,) = s["resyntheses"]
    assert e["realizable"] is False and e["kept_controller"] == 0
    assert e["explanation_class"] == "liveness"
    text = open(os.path.join(d, e["explanation"])).read()
    assert "UNREALIZABLE" in text and "Visit all Rooms" in text
    rows = trace_of(d)
    assert len(rows) == 16 and all(r["region"] != "c" for r in rows)
    assert all(r["controller"] == 0 for r in rows)
    assert s["controllers"] == [s["controllers"][0]]
    assert verify_history(d).passed


def test_a_region_that_breaks_definition_2_or_6_is_refused_and_the_run_goes_on(tmp_path):
    task = _write(tmp_path, "t.json", dict(LOCKED, english=[
        s for s in LOCKED["english"] if "locked" not in s]))
    events = _write(tmp_path, "e.json", {
        "format": "gr1kit-events", "version": 1, "events": [
            {"in_region": "b", "discover": {"sensor": "newRoom", "region": "tiny",
                                            "polygon": [[4, 0], [4.3, 0], [4.3, 0.3], [4, 0.3]]}},
            {"in_region": "a", "discover": {"sensor": "newRoom", "region": "far",
                                            "polygon": [[8, 0], [10, 0], [10, 2], [8, 2]]}},
            {"in_region": "a", "discover": {"sensor": "newRoom", "region": "west",
                                            "polygon": [[-2, 0], [0, 0], [0, 2], [-2, 2]]}}]})
    d = str(tmp_path / "run")
    s = explore(task, events, d, RunOptions(steps=20)).summary
    reasons = {r["region"]: r["reason"] for r in s["refused"]}
    assert "too small for the robot" in reasons["tiny"]
    assert "not adjacent" in reasons["far"]
    assert [e["region"] for e in s["resyntheses"]] == ["west"]
    assert any(r["region"] == "west" for r in trace_of(d))   # visit all Rooms
    assert verify_history(d).passed


def test_plain_re_synthesize_adds_the_region_to_the_map_only(tmp_path):
    doc = dict(LOCKED, sensors=["found"], english=[
        "Environment starts with false", "Robot starts with false", "Visit b",
        "If you are sensing found then do re-synthesize",
        "If you are sensing found then stay there",
        "If you are not sensing found then do not re-synthesize",
        "Infinitely often not found"])
    task = _write(tmp_path, "t.json", doc)
    events = _write(tmp_path, "e.json", {
        "format": "gr1kit-events", "version": 1, "events": [
            {"in_region": "b", "discover": {"sensor": "found", "region": "c",
                                            "polygon": [[4, 0], [6, 0], [6, 2], [4, 2]]}}]})
    d = str(tmp_path / "run")
    s = explore(task, events, d, RunOptions(steps=8)).summary
    (e,) = s["resyntheses"]
    assert e["group"] is None and e["new_goals"] == [] and e["history"]["passed"]
    assert conjunct(spec_of(d, 1), "topology:c") == norm("c -> c' | b'")


# ----------------------------------------------------------- command line

def test_the_command_writes_the_run_and_verify_reads_it(tmp_path, capsys):
    d = str(tmp_path / "run")
    assert main(["run", TASK1, "--events", EVENTS1, "--out", d, "--steps", "10", "-q"]) == 0
    out = capsys.readouterr().out
    assert "2 re-syntheses certified (H1-H5)" in out and "danger1 found in r2" in out
    for f in ("run.json", "summary.json", "trace.jsonl", "checkpoint.json", "final_map.png",
              "0/spec.json", "1/strategy.json", "2/map.json", "inputs/"
              "example1_search_rescue.events.json"):
        assert os.path.exists(os.path.join(d, f)), f
    assert main(["verify", "--history", d]) == 0
    assert "history: certified" in capsys.readouterr().out
    # A new run never writes into a directory that holds something.
    assert main(["run", TASK1, "--events", EVENTS1, "--out", d]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not empty" in err


@pytest.mark.parametrize("events,message", [
    ({"format": "gr1kit-events", "version": 1, "events": [{"at_step": 1}]},
     "$.events[0]"),
    ({"format": "gr1kit-events", "version": 1, "events": [{"at_step": 1, "set": {"smoke": True}}]},
     "$.events[0].set.smoke: 'smoke' is not a sensor"),
    ({"format": "gr1kit-events", "version": 1, "events": [
        {"in_region": "r2", "discover": {"sensor": "person", "region": "x",
                                         "polygon": [[0, 0], [1, 0], [1, 1]]}}]},
     "triggers no re-synthesis"),
    ({"format": "gr1kit-events", "version": 1, "events": [
        {"in_region": "r2", "discover": {"sensor": "safeNewRegion", "region": "bow",
                                         "polygon": [[0, 0], [2, 2], [2, 0], [0, 2]]}}]},
     "$.events[0].discover.polygon: region 'bow' is not a simple polygon"),
    ({"format": "gr1kit-events", "version": 1, "events": [
        {"in_region": "r9", "discover": {"sensor": "safeNewRegion", "region": "x",
                                         "polygon": [[0, 0], [1, 0], [1, 1]]}}]},
     "no region 'r9'"),
    ({"format": "gr1kit-events", "version": 1, "sensors": {"person": True}},
     "not allowed by the task's initial conditions"),
])
def test_bad_events_are_one_line_naming_the_file_and_item(tmp_path, capsys, events, message):
    p = _write(tmp_path, "bad.events.json", events)
    code = main(["run", TASK1, "--events", p, "--out", str(tmp_path / "run")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert message in err, err


def test_events_the_assumptions_forbid_stop_the_run_with_exit_2(tmp_path, capsys):
    # Example 1 assumes the two new-region sensors never fire together.
    p = _write(tmp_path, "e.json", {"format": "gr1kit-events", "version": 1, "events": [
        {"at_step": 3, "set": {"person": True}},
        {"from_step": 4, "hold": {"safeNewRegion": True, "dangerousNewRegion": True}}]})
    code = main(["run", TASK1, "--events", p, "--out", str(tmp_path / "run"), "-q"])
    err = capsys.readouterr().err
    assert code == 2 and "step 4: the sensors read" in err and p in err
