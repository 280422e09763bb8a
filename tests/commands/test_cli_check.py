"""``gr1kit check``: exit codes, one-line errors, JSON report, outputs."""
import json
import os
import subprocess
import sys

import pytest
from hypothesis import given, strategies as st

from conftest import shared_path
from gr1kit.check import verify_strategy
from gr1kit.cli import main
from gr1kit.commands._common import dumps_document
from gr1kit.tasks import load_spec

HERE = os.path.dirname(__file__)
EXAMPLE = os.path.join(HERE, "..", "..", "docs", "examples", "robot_door.structuredslugs")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_realizable_json_report(capsys, tmp_path):
    strat = str(tmp_path / "s.json")
    dot = str(tmp_path / "s.dot")
    code, out, err = run(capsys, "check", EXAMPLE, "--json", "--strategy", strat, "--dot", dot)
    assert code == 0
    r = json.loads(out)
    assert r["realizable"] is True and r["semantics"] == "standard"
    assert r["verified"] is True
    assert r["strategy_states"] > 0
    assert {"encode", "fixpoint", "strategy", "explicit", "verify"} <= set(r["seconds"])
    assert r["bdd"]["nodes"] > 0
    doc = json.load(open(strat))
    assert len(doc["states"]) == r["strategy_states"]
    # One state per line (dumps_document).
    rows = [line for line in open(strat) if line.startswith('  {"id":')]
    assert len(rows) == len(doc["states"])
    # The file written is itself checked independently once more.
    assert verify_strategy(load_spec(EXAMPLE), doc, "standard").ok
    assert open(dot).read().lstrip().startswith("digraph")


def test_unrealizable_exit_1_and_pointer_to_explain(capsys, tmp_path):
    f = write(tmp_path, "u.structuredslugs", "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb <-> a'\n")
    code, out, err = run(capsys, "check", f)
    assert code == 1
    assert "UNREALIZABLE" in out and "gr1kit explain" in out


def test_semantics_flag_changes_verdict(capsys, tmp_path):
    f = write(tmp_path, "i.structuredslugs",
              "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb -> b'\n[SYS_LIVENESS]\n!b\n")
    assert run(capsys, "check", f, "--semantics", "standard")[0] == 0
    assert run(capsys, "check", f, "--semantics", "robotics")[0] == 1


@pytest.mark.parametrize("name,text,where,words", [
    ("syn.structuredslugs", "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb & & a\n", ":6:5:", "unexpected"),
    ("undeclared.structuredslugs", "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb -> c\n", ":6:",
     "undeclared variable 'c'"),
    ("frag.structuredslugs", "[INPUT]\na\n[OUTPUT]\nb\n[ENV_TRANS]\na' -> b'\n", ":6:",
     "primed system variable"),
    ("temporal.structuredslugs", "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nG (a -> b)\n", ":6:",
     "outside GR(1)"),
    ("prefix.slugsin", "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n& a\n", ":6:", "incomplete formula"),
    ("section.slugsin", "[INPUTS]\na\n", ":1:", "unknown section"),
    ("bad.json", "{\"format\": \"gr1kit-spec\",\n  \"version\": 1,,}", ":2:", "malformed JSON"),
    ("what.txt", "hello", "what.txt", "unknown file kind"),
])
def test_bad_input_one_line_exit_2(capsys, tmp_path, name, text, where, words):
    f = write(tmp_path, name, text)
    code, out, err = run(capsys, "check", f)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert where in lines[0] and words in lines[0], lines[0]
    assert "Traceback" not in err


def test_missing_file_and_bad_usage(capsys):
    code, out, err = run(capsys, "check", "/no/such/file.slugsin")
    assert code == 2 and "no such file" in err
    with pytest.raises(SystemExit) as exc:
        main(["check", EXAMPLE, "--semantics", "bogus"])
    assert exc.value.code == 2


def test_timeout_exit_3():
    # In a fresh interpreter: inside pytest, hypothesis's gc callbacks can
    # swallow the alarm's exception.
    bench = shared_path("benchmarks", "genbuf", "genbuf_20.slugsin")
    p = subprocess.run([sys.executable, "-m", "gr1kit", "check", bench, "--timeout", "0.2",
                        "--json"], capture_output=True, text=True)
    assert p.returncode == 3 and "time budget" in p.stderr
    report = json.loads(p.stdout)
    assert report["over_budget"] is True
    assert report["phase"] in ("load", "solve", "strategy", "explicit", "certificate", "verify")


def test_max_states_bound_falls_back_to_certificate(capsys):
    code, out, err = run(capsys, "check", EXAMPLE, "--json", "--max-states", "3")
    r = json.loads(out)
    assert code == 0 and r["explicit_complete"] is False
    assert "max-states" in r["explicit_stopped"]
    assert r["verification"]["kind"] == "certificate" and r["verified"] is True


@pytest.mark.parametrize("functions", ["small", "fast", "auto"])
def test_functions_option_chooses_the_certificates_output_functions(capsys, tmp_path, functions):
    cert = str(tmp_path / "c.json")
    code, out, err = run(capsys, "check", EXAMPLE, "--json", "--max-states", "3",
                         "--functions", functions, "--certificate", cert)
    r = json.loads(out)
    assert code == 0 and r["verified"] is True and r["verification"]["kind"] == "certificate"
    n_goals = len(json.load(open(cert))["goals"])
    # robot_door's relations are tiny: auto takes the small kind for every goal
    want = {"small": n_goals, "fast": 0} if functions != "fast" else {"small": 0, "fast": n_goals}
    assert r["certificate_functions"] == want


def test_functions_option_offers_exactly_the_solvers_kinds():
    # The CLI spells the choices out (building the parser imports no BDD
    # code); they must stay the solver's.
    import argparse
    from gr1kit.cli import build_parser
    from gr1kit.symbolic.certificates import FUNCTION_KINDS
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    opt = next(a for a in sub.choices["check"]._actions if a.dest == "functions")
    assert tuple(opt.choices) == FUNCTION_KINDS and opt.default == "auto"


def test_functions_option_rejects_an_unknown_kind(capsys):
    with pytest.raises(SystemExit) as e:
        main(["check", EXAMPLE, "--functions", "quick"])
    assert e.value.code == 2
    assert "--functions" in capsys.readouterr().err


def test_console_script_runs_without_traceback(tmp_path):
    f = write(tmp_path, "x.structuredslugs", "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb' = 3\n")
    p = subprocess.run([sys.executable, "-m", "gr1kit", "check", f],
                       capture_output=True, text=True)
    assert p.returncode == 2
    assert "Traceback" not in p.stderr and p.stderr.count("\n") == 1


@pytest.mark.parametrize("flag,value", [("--max-states", "0"), ("--max-states", "-5"),
                                        ("--max-states", "many"), ("--timeout", "-1"),
                                        ("--timeout", "0"), ("--timeout", "soon")])
def test_bad_numeric_options_are_usage_errors(capsys, flag, value):
    with pytest.raises(SystemExit) as exc:
        main(["check", EXAMPLE, flag, value])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and flag in err


def test_command_line_is_built_without_the_heavy_packages():
    """`gr1kit --version`, `--help` and every command's parser import neither
    z3, networkx, dd nor the language compiler (they load when a command runs)."""
    import subprocess
    import sys
    code = ("import sys, gr1kit.cli; gr1kit.cli.build_parser(); "
            "print(sorted(m for m in ('z3', 'networkx', 'dd', 'gr1kit.lang', 'shapely')"
            " if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "[]"


def test_top_level_help_describes_the_program_and_its_exit_codes(capsys):
    # The description is written for users (it was the module docstring's
    # first line, reST markup and all); the epilog gives every exit code.
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "``" not in out and "argument parsing" not in out
    for code in range(6):
        assert f" {code} " in out.split("Exit codes:")[1]
    from gr1kit.cli import COMMANDS
    assert all(f" {name} " in out for name in COMMANDS)


def test_compile_command_encodings_match_the_language():
    from gr1kit.commands import compile as compile_command
    from gr1kit.lang import ENCODINGS
    assert tuple(compile_command.ENCODINGS) == tuple(ENCODINGS)


def test_internal_error_one_line_exit_5(capsys, monkeypatch):
    # A bug of gr1kit's (here: the solver raising) is not "unrealizable"
    # (exit 1, Python's code for an uncaught exception): one line, exit 5.
    import gr1kit.symbolic

    def broken(*args, **kw):
        raise OverflowError("Python int too large to convert to C long")

    monkeypatch.setattr(gr1kit.symbolic, "solve_gr1", broken)
    monkeypatch.delenv("GR1KIT_TRACEBACK", raising=False)
    code, out, err = run(capsys, "check", EXAMPLE)
    assert code == 5
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("gr1kit: internal error") and "OverflowError" in err
    assert "test_cli_check.py" in err and "in broken" in err
    monkeypatch.setenv("GR1KIT_TRACEBACK", "1")
    with pytest.raises(OverflowError):
        main(["check", EXAMPLE])


_JSON = st.recursive(st.none() | st.booleans() | st.integers() | st.text(max_size=6),
                     lambda kids: st.lists(kids, max_size=3)
                     | st.dictionaries(st.text(max_size=4), kids, max_size=3),
                     max_leaves=12)


@given(st.dictionaries(st.text(max_size=6), _JSON, max_size=4), st.lists(_JSON, max_size=4))
def test_dumps_document_gives_the_document_back_with_a_row_per_state(doc, states):
    doc = dict(doc, states=states)
    text = dumps_document(doc)
    assert json.loads(text) == doc
    lines = text.split("\n")
    if states:
        start = lines.index(' "states": [')
        assert [json.loads(line.strip().rstrip(",")) for line in
                lines[start + 1:start + 1 + len(states)]] == states


def test_realizability_only_decides_and_stops(capsys, tmp_path):
    code, out, err = run(capsys, "check", EXAMPLE, "--json", "--realizability-only")
    r = json.loads(out)
    assert code == 0 and r["realizable"] is True and r["realizability_only"] is True
    assert r["verified"] is None and r["strategy_states"] is None
    assert "strategy" not in r["seconds"] and "verify" not in r["seconds"]
    code, out, err = run(capsys, "check", EXAMPLE, "--realizability-only")
    assert code == 0 and "REALIZABLE" in out and "--realizability-only" in out
    f = write(tmp_path, "u.structuredslugs", "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb <-> a'\n")
    code, out, err = run(capsys, "check", f, "--realizability-only", "--jobs", "2")
    assert code == 1 and "UNREALIZABLE" in out


@pytest.mark.parametrize("flag", ["--strategy", "--symbolic-strategy", "--certificate", "--dot"])
def test_realizability_only_refuses_outputs(capsys, tmp_path, flag):
    code, out, err = run(capsys, "check", EXAMPLE, "--realizability-only", flag,
                         str(tmp_path / "out"))
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0] and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_parallel_reaches_the_solver(capsys, monkeypatch):
    """``--parallel`` goes to the fixpoint as given (default: the solver's
    own choice); a bad value is one line and exit 2."""
    import gr1kit.symbolic as symbolic
    seen = []
    real = symbolic.solve_gr1

    def spy(spec, semantics, options, **kw):
        seen.append(options.parallel)
        return real(spec, semantics, options, **kw)
    monkeypatch.setattr(symbolic, "solve_gr1", spy)
    for extra in ([], ["--parallel", "goals"], ["--parallel", "orders"]):
        code, out, err = run(capsys, "check", EXAMPLE, "--json", *extra)
        assert code == 0 and json.loads(out)["verified"] is True
    assert seen == [None, "goals", "orders"]
    with pytest.raises(SystemExit) as e:
        main(["check", EXAMPLE, "--parallel", "both"])
    out, err = capsys.readouterr()
    assert e.value.code == 2 and "--parallel" in err and "Traceback" not in err


@pytest.mark.parametrize("goal, command, code", [("1", "check", 0), ("0", "check", 1),
                                                 ("0", "explain", 0)])
def test_a_spec_without_variables_prints_nothing_of_the_bdd_library(tmp_path, goal,
                                                                    command, code):
    # With no env (or sys) variables some substitutions are empty, and dd
    # logs a warning for those unless gr1kit skips them.  In a fresh
    # interpreter, as a user runs it (pytest would capture the log record).
    f = write(tmp_path, "none.slugsin", f"[SYS_LIVENESS]\n{goal}\n")
    got = subprocess.run([sys.executable, "-m", "gr1kit", command, f], capture_output=True,
                         text=True)
    assert got.returncode == code, got.stderr
    assert got.stderr == ""
    if command == "check" and code == 0:
        assert "verification (explicit): passed" in got.stdout
    if command == "explain":
        assert "(counter-run: 1 step)" in got.stdout


@pytest.mark.parametrize("command", ["check", "explain", "compile"])
def test_compiler_warnings_reach_every_command(tmp_path, capsys, command):
    # Example 2's map with one more room that touches nothing: every command
    # reading the task says once that the robot cannot get there.
    examples = os.path.join(HERE, "..", "..", "docs", "examples")
    with open(os.path.join(examples, "example2_classroom.map.json")) as f:
        m = json.load(f)
    m["regions"].append({"name": "shed", "polygon": [[50, 50], [52, 50], [52, 52], [50, 52]]})
    (tmp_path / "m.map.json").write_text(json.dumps(m))
    with open(os.path.join(examples, "example2_classroom.task.json")) as f:
        task = json.load(f)
    task["map"] = "m.map.json"
    (tmp_path / "t.task.json").write_text(json.dumps(task))
    argv = [command, str(tmp_path / "t.task.json")]
    argv += {"check": ["--json", "-q"], "explain": ["--json"],
             "compile": ["-o", str(tmp_path / "out.json")]}[command]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    want = "the robot cannot reach 'shed' from its initial region 'classroom1'"
    assert err.count(want) == 1 and f"gr1kit: warning: {tmp_path / 't.task.json'}: {want}" in err
    if command == "check":
        assert json.loads(out)["verified"] is True


def test_a_certificate_written_beside_a_complete_strategy_is_verified_too(capsys, tmp_path):
    cert = str(tmp_path / "c.json")
    code, out, err = run(capsys, "check", EXAMPLE, "--json", "--certificate", cert)
    r = json.loads(out)
    assert code == 0 and r["explicit_complete"] is True and r["verified"] is True
    assert r["verification"]["kind"] == "explicit and certificate"
    assert r["verification"]["summary"].count("verified (") == 2


def test_the_check_journal_is_the_one_verify_goes_on_from(capsys, tmp_path):
    cert, journal = str(tmp_path / "c.json"), str(tmp_path / "j.jsonl")
    code, out, err = run(capsys, "check", EXAMPLE, "--json", "--max-states", "3",
                         "--certificate", cert, "--journal", journal)
    assert code == 0 and json.loads(out)["verification"]["kind"] == "certificate"
    n_goals = len(json.load(open(cert))["goals"])
    code, out, err = run(capsys, "verify", EXAMPLE, cert, "--journal", journal, "--json")
    assert code == 0
    assert json.loads(out)["journal"]["goals_from_journal"] == list(range(n_goals))
    # A second check would make a new certificate over the one the journal is about.
    before = open(cert).read()
    code, out, err = run(capsys, "check", EXAMPLE, "--max-states", "3", "--certificate", cert,
                         "--journal", journal)
    assert code == 2 and "already records a verification" in err and "gr1kit verify" in err
    assert open(cert).read() == before


@pytest.mark.parametrize("extra", [[], ["--certificate", "C", "--no-verify"],
                                   ["--realizability-only"]])
def test_a_check_journal_needs_a_verified_certificate(capsys, tmp_path, extra):
    extra = [str(tmp_path / "c.json") if a == "C" else a for a in extra]
    code, out, err = run(capsys, "check", EXAMPLE, "--journal", str(tmp_path / "j"), *extra)
    assert code == 2 and err.count("\n") == 1 and "--journal records" in err
    assert not (tmp_path / "j").exists()


@pytest.mark.parametrize("command,flag", [("check", "--strategy"), ("check", "--certificate"),
                                          ("check", "--symbolic-strategy"), ("check", "--dot"),
                                          ("explain", "--counterstrategy"), ("explain", "--dot")])
def test_an_output_that_cannot_be_written_fails_before_the_solve(capsys, tmp_path,
                                                                  monkeypatch, command, flag):
    import gr1kit.symbolic

    def no_solve(*a, **k):
        raise AssertionError("solved before the output paths were checked")
    monkeypatch.setattr(gr1kit.symbolic, "solve_gr1", no_solve)
    monkeypatch.setattr("gr1kit.explanation.explain", no_solve)
    missing = str(tmp_path / "no" / "out.json")
    code, out, err = run(capsys, command, EXAMPLE, flag, missing)
    assert code == 2 and err.count("\n") == 1, err
    assert f"{flag}: cannot write: no such directory" in err and missing in err
    code, out, err = run(capsys, command, EXAMPLE, flag, str(tmp_path))
    assert code == 2 and f"{flag}: is a directory, not a file" in err


def test_a_journal_that_cannot_be_written_fails_before_the_solve(capsys, tmp_path):
    missing = str(tmp_path / "no" / "j")
    code, out, err = run(capsys, "check", EXAMPLE, "--certificate", str(tmp_path / "c.json"),
                         "--journal", missing)
    assert code == 2 and "--journal: cannot write: no such directory" in err
    assert not (tmp_path / "c.json").exists()


def _on_a_terminal(*argv):
    """Run ``gr1kit check`` with stderr on a pseudo-terminal and stdout on a
    pipe (``gr1kit check F --json > out.json`` typed at a terminal): what
    each received."""
    import pty
    try:
        master, slave = pty.openpty()
    except OSError as e:
        pytest.skip(f"no pseudo-terminal here: {e}")
    try:
        r = subprocess.run([sys.executable, "-m", "gr1kit", "check", *argv], stdout=subprocess.PIPE,
                           stderr=slave, text=True, timeout=120)
        os.close(slave)
        slave = None
        err = b""
        while True:
            try:
                chunk = os.read(master, 65536)
            except OSError:      # the terminal's other end is closed: all read
                break
            if not chunk:
                break
            err += chunk
    finally:
        if slave is not None:
            os.close(slave)
        os.close(master)
    return r.returncode, r.stdout, err.decode()


def test_json_on_stdout_keeps_the_progress_on_a_terminals_stderr():
    # A long check with --json shows where it is on the terminal; the status
    # line is cleared before the report, which goes whole to stdout.
    bench = shared_path("benchmarks", "genbuf", "genbuf_5.slugsin")
    code, out, err = _on_a_terminal(bench, "--realizability-only", "--no-verify", "--json")
    assert code == 0 and json.loads(out)["realizable"] is True
    assert "Z iteration 1, goal 1/" in err and err.endswith("\r\x1b[K")
    code, out, err = _on_a_terminal(bench, "--realizability-only", "--no-verify", "--json",
                                    "--quiet")
    assert (code, json.loads(out)["realizable"], err) == (0, True, "")
