"""Hand-written unrealizable variants of the shipped examples, each with the
explanation a person would give, and the ``explain``/``play`` commands.
"""
import json

import pytest

from conftest import shared_path
from gr1kit.check.unsat import env_init_core, env_step_core, init_core, init_witness
from gr1kit.cli import main
from gr1kit.formats.structuredslugs import parse_structuredslugs
from oracle import judge_counterstrategy

pytestmark = pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")


def _bench(name):
    return shared_path("benchmarks", "slugs_examples", name)


def explain(capsys, *argv):
    code = main(["explain", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def explain_json(capsys, path, *more):
    code, out, err = explain(capsys, "--json", path, *more)
    assert code == 0, err
    return json.loads(out)


def variant(tmp_path, name, source, edit):
    text = open(_bench(source)).read()
    new = edit(text)
    assert new != text
    p = tmp_path / name
    p.write_text(new)
    return str(p)


# -- the shipped unrealizable examples ----------------------------------------

def test_unrealizable1_env_alternates_so_a_and_b_never_hold(capsys):
    # A person: "the environment may satisfy its goals a&!b and b&!a by
    # alternating, never raising a and b together, so the goal a & b fails."
    doc = explain_json(capsys, _bench("unrealizable1.slugsin"))
    assert doc["class"] == "liveness"
    assert doc["core"] == ["SYS_LIVENESS:1"]
    assert doc["core_lines"][0]["where"].endswith("unrealizable1.slugsin:24")
    assert doc["core_lines"][0]["text"] == "& a b"
    run = doc["counter_run"]
    assert run["end"] == "loop" and run["blocked_goals"] == ["SYS_LIVENESS:1"]
    loop = run["steps"][run["loop_start"]:]
    assert not any(s["env"]["a"] and s["env"]["b"] for s in run["steps"])
    assert any(s["env"]["a"] for s in loop) and any(s["env"]["b"] for s in loop)


def test_outermost_fixed_point_example_is_a_forced_deadlock(capsys):
    doc = explain_json(capsys, _bench("example_outermost_fixed_point_unrealizability.slugsin"))
    assert doc["class"] == "safety"
    assert all(c.startswith(("SYS_INIT", "SYS_TRANS")) for c in doc["core"])
    assert doc["counter_run"]["end"] == "deadlock"


# -- variants of the realizable examples --------------------------------------

def test_reservoir_without_outflow_overflows(tmp_path, capsys):
    # A person: "if the outflow may never open, the inflows keep raising the
    # level until it leaves its allowed band: a forced safety violation."
    path = variant(tmp_path, "no_outflow.structuredslugs", "water_reservoir.structuredslugs",
                   lambda t: t.replace("(level'>=10)\n", "(level'>=10)\n!outflow'\n"))
    doc = explain_json(capsys, path)
    assert doc["class"] == "safety"
    texts = [c["text"] for c in doc["core_lines"]]
    assert "!outflow'" in texts
    assert all("!outflow" in t for t in texts)     # only the no-outflow rules matter
    run = doc["counter_run"]
    assert run["end"] == "deadlock"
    levels = [s["sys"]["level"] for s in run["steps"]]
    assert levels == sorted(levels) and levels[-1] > 95
    assert not any(s["sys"]["outflow"] for s in run["steps"])


def test_reservoir_initial_outflow_contradiction(tmp_path, capsys):
    # A person: "the outflow must start closed, but must be open whenever
    # inflow 1 starts on, and the environment may start with inflow 1 on."
    path = variant(tmp_path, "init.structuredslugs", "water_reservoir.structuredslugs",
                   lambda t: t.replace("[ENV_INIT]\n! inflow1\n", "[ENV_INIT]\n")
                   .replace("level = 10\n", "level = 10\ninflow1 -> outflow\n"))
    doc = explain_json(capsys, path)
    assert doc["class"] == "unsatisfiable_init"
    assert [c["text"] for c in doc["core_lines"]] == ["! outflow", "inflow1 -> outflow"]
    assert doc["init_input"]["inflow1"] is True
    assert doc["counter_run"]["end"] == "no_initial"


def test_reservoir_contradictory_assumptions_are_vacuous(tmp_path, capsys):
    path = variant(tmp_path, "vac.structuredslugs", "water_reservoir.structuredslugs",
                   lambda t: t.replace("[ENV_INIT]\n! inflow1\n",
                                       "[ENV_INIT]\n! inflow1\n! inflow2 -> inflow1\n"))
    doc = explain_json(capsys, path)
    assert doc["class"] == "vacuous" and doc["realizable"] and doc["env_vacuous"]
    assert doc["env_core"] == ["ENV_INIT:1", "ENV_INIT:2", "ENV_INIT:3"]
    assert doc["env_core_by"] == "z3"
    assert doc["core"] == [] and doc["counter_run"] is None


def test_robot_door_kept_closed(tmp_path, capsys):
    # A person: "the robot must visit the cell of door 1, may enter it only
    # while the door is open, and nothing promises the door ever opens."
    def edit(t):
        t = t.replace("## Door1 is infinitely often open\ndoor1'\n\n", "")
        return t.replace("[SYS_LIVENESS]\n", "[SYS_LIVENESS]\nmrx'=3 & mry'=5\n")
    path = variant(tmp_path, "door1.structuredslugs", "single_robot_scenario.structuredslugs",
                   edit)
    doc = explain_json(capsys, path)
    assert doc["class"] == "liveness"
    assert [c["text"] for c in doc["core_lines"]] == ["mry'!=5 | mrx'!=3 | door1'",
                                                       "mrx'=3 & mry'=5"]
    run = doc["counter_run"]
    assert run["end"] == "loop" and "SYS_LIVENESS:1" in run["blocked_goals"]
    assert not any(s["env"]["door1"] for s in run["steps"][run["loop_start"]:])
    code, out, _ = explain(capsys, path)
    assert "keep the goal SYS_LIVENESS:1" in out and "door1.structuredslugs:31" in out


def test_sentences_are_shown(tmp_path, capsys):
    # Conjuncts compiled from English carry their sentence; explain prints it.
    import gr1kit.explanation as ex_mod
    from gr1kit.logic.spec import Source
    spec = parse_structuredslugs("[INPUT]\na\n[OUTPUT]\nb\n[SYS_LIVENESS]\na & b\n", "s.x")
    c = spec.sys_liveness[0]
    spec = spec.with_parts(sys_liveness=[type(c)(c.id, c.formula, Source(
        "robot.txt", 3, 1, "a & b", "Always eventually be in the kitchen with the door open"))])
    e = ex_mod.explain(spec)
    text = ex_mod.render(e)
    assert "robot.txt:3: a & b" in text and "kitchen with the door open" in text


# -- command line ---------------------------------------------------------------

def test_explain_realizable_exits_0_with_a_message(capsys):
    code, out, _ = explain(capsys, _bench("simple_safety_example.slugsin"))
    assert code == 0 and "nothing to explain" in out


def test_explain_bad_input_is_one_line_exit_2(tmp_path, capsys):
    p = tmp_path / "bad.structuredslugs"
    p.write_text("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb' & & a\n")
    code, out, err = explain(capsys, str(p))
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "bad.structuredslugs:6:" in err and "Traceback" not in err
    code, _, err = explain(capsys, str(tmp_path / "missing.slugsin"))
    assert code == 2 and "no such file" in err


def test_explain_writes_counterstrategy_json_and_dot(tmp_path, capsys):
    js, dot = str(tmp_path / "c.json"), str(tmp_path / "c.dot")
    code, out, err = explain(capsys, _bench("unrealizable1.slugsin"), "--counterstrategy", js,
                             "--dot", dot)
    assert code == 0, err
    doc = json.load(open(js))
    assert doc["format"] == "gr1kit-counterstrategy" and doc["core"] == ["SYS_LIVENESS:1"]
    assert open(dot).read().startswith("digraph counterstrategy {")
    from gr1kit.tasks import load_spec
    assert judge_counterstrategy(load_spec(_bench("unrealizable1.slugsin")), doc) is None


def test_check_points_to_explain(capsys):
    code = main(["check", _bench("unrealizable1.slugsin")])
    out, _ = capsys.readouterr()
    assert code == 1 and "gr1kit explain" in out


def test_play_scripted_deadlock(capsys):
    code = main(["play", _bench("example_outermost_fixed_point_unrealizability.slugsin"),
                 "--moves", "1;1;1;1;1;1;1;1"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "You have no legal move" in out


def test_play_scripted_loop_and_values(capsys):
    code = main(["play", _bench("unrealizable1.slugsin"), "--moves", "1; x=1 y=0; 1; 1; q"])
    out, _ = capsys.readouterr()
    assert code == 0
    assert "> x=1 y=0" in out and "step 2: env a=0 b=0 | sys x=1 y=0" in out
    assert "never: SYS_LIVENESS:1" in out


def test_play_rejects_bad_scripted_move(capsys):
    code = main(["play", _bench("unrealizable1.slugsin"), "--moves", "nope=1"])
    _, err = capsys.readouterr()
    assert code == 2 and "not a system variable" in err


def test_play_reads_stdin(monkeypatch, capsys):
    import io
    monkeypatch.setattr("sys.stdin", io.StringIO("1\n1\n"))
    code = main(["play", _bench("unrealizable1.slugsin")])
    out, _ = capsys.readouterr()
    assert code == 0 and out.count("> 1") == 2 and "(stopped after 2 steps)" in out


# -- z3 unsat cores -------------------------------------------------------------

def test_unsat_cores():
    spec = parse_structuredslugs("""[INPUT]
a
n:0...3
[OUTPUT]
b
m:1...2
[ENV_INIT]
n > 1
!a | a
[ENV_TRANS]
n' = n
[SYS_INIT]
b
a -> !b
m = n
""")
    w = init_witness(spec)
    assert w is not None and w["n"] in (2, 3)
    core = init_core(spec, w)
    assert core in (("SYS_INIT:1", "SYS_INIT:2"), ("SYS_INIT:3",))
    assert init_core(spec) is None              # a=0, n=2, m=2, b=1 meets everything
    assert env_init_core(spec) is None and env_step_core(spec) is None
    bad = spec.with_parts(env_safety=list(spec.env_safety) + [
        type(spec.env_safety[0])("ENV_TRANS:2", parse_structuredslugs(
            "[INPUT]\nn:0...3\n[ENV_TRANS]\nn' < 2\n").env_safety[0].formula)])
    assert env_step_core(bad) == ("ENV_INIT:1", "ENV_TRANS:1", "ENV_TRANS:2")
