"""What a tired user meets: closed pipes, unwritable outputs, --json on
errors, files a task names that are not UTF-8, an empty file, plurals."""
import json
import os
import subprocess
import sys

import pytest

from gr1kit.cli import EXIT_READER_GONE, main

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
EX = os.path.join(ROOT, "docs", "examples")
TASK = os.path.join(EX, "example1_search_rescue.task.json")


@pytest.mark.parametrize("args", [
    ["check", os.path.join(EX, "example2_classroom.task.json")],
    ["explain", os.path.join(EX, "robot_door.structuredslugs")],
    ["check", os.path.join(EX, "example2_classroom.task.json"), "--json", "--timeout", "60"],
])
@pytest.mark.parametrize("stderr_too", [False, True])
def test_a_closed_pipe_ends_the_command_as_a_unix_tool(args, stderr_too):
    """``gr1kit ... | head`` (and ``2>&1 | head``): no traceback, no internal
    error, the exit code of a writer stopped by SIGPIPE, whatever the verdict."""
    p = subprocess.Popen([sys.executable, "-m", "gr1kit", *args], stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT if stderr_too else subprocess.PIPE)
    p.stdout.close()
    err = b"" if stderr_too else p.stderr.read()
    p.wait(timeout=120)
    if not stderr_too:
        p.stderr.close()
    assert p.returncode == EXIT_READER_GONE, err
    assert err == b""


def test_json_prints_an_input_error_as_json_too(capsys, tmp_path):
    code = main(["check", str(tmp_path / "none.slugsin"), "--json"])
    out, err = capsys.readouterr()
    assert code == 2 and err.count("\n") == 1
    assert json.loads(out) == {"error": f"{tmp_path / 'none.slugsin'}: no such file",
                               "exit_code": 2}


def test_compile_checks_every_output_before_it_works(capsys, tmp_path):
    code = main(["compile", TASK, "-o", "-", "--plot", str(tmp_path / "no" / "x.png")])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and "--plot: cannot write: no such directory" in err


def test_compile_writes_what_the_suffix_says(capsys, tmp_path):
    from gr1kit.tasks import load_spec
    out = tmp_path / "t.slugsin"
    assert main(["compile", TASK, "-o", str(out)]) == 0
    assert out.read_text().startswith("[INPUT]")
    err = capsys.readouterr().err
    assert "records no semantics" in err and "records no groups" in err
    spec = load_spec(str(out))
    assert spec.semantics is None and len(spec.variables) == len(load_spec(TASK).variables)
    assert main(["compile", TASK, "-o", str(tmp_path / "t.txt")]) == 2
    assert "expected one of .json" in capsys.readouterr().err


def test_a_map_that_is_not_utf8_is_one_line(capsys, tmp_path):
    doc = json.load(open(TASK))
    doc["map"] = "bad.map.json"
    (tmp_path / "t.json").write_text(json.dumps(doc))
    (tmp_path / "bad.map.json").write_bytes(b'{"regions": [\xff]}')
    code = main(["check", str(tmp_path / "t.json")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "bad.map.json: not UTF-8 text" in err


def test_a_compiled_spec_names_the_map_as_the_task_does(capsys, tmp_path, monkeypatch):
    """Relative to where the task was named, not an absolute path."""
    monkeypatch.chdir(ROOT)
    out = tmp_path / "s.json"
    assert main(["compile", "docs/examples/example1_search_rescue.task.json", "-o",
                 str(out)]) == 0
    doc = json.load(open(out))
    files = {c["source"].get("file") for c in doc["sys_safety"] if isinstance(c, dict)}
    assert os.path.join("docs", "examples", "example1_search_rescue.map.json") in files


def test_an_empty_file_is_warned_about_and_plurals_agree(capsys, tmp_path):
    p = tmp_path / "empty.slugsin"
    p.write_text("")
    assert main(["check", str(p)]) == 0
    out, err = capsys.readouterr()
    assert "no variables and no conjuncts" in err
    assert "strategy: 1 state (explicit)" in out


def test_a_verification_summary_counts_one_in_the_singular(capsys, tmp_path):
    p = tmp_path / "empty.slugsin"
    p.write_text("")
    cert, strat = tmp_path / "c.json", tmp_path / "s.json"
    assert main(["check", str(p), "--certificate", str(cert), "--strategy", str(strat)]) == 0
    capsys.readouterr()
    assert main(["verify", str(p), str(cert), "--jobs", "1"]) == 0
    out = capsys.readouterr().out
    assert "1 goal," in out and "1 job;" in out and "goals" not in out and "jobs" not in out
    assert main(["verify", str(p), str(strat)]) == 0
    out = capsys.readouterr().out
    assert "1 state," in out and " 1 states" not in out


class _SlowInt:
    """A ctypes argument type whose conversion is Python code taking 10 ms:
    a signal handler's exception raised in it reaches the caller as
    ``ctypes.ArgumentError``, as inside z3's and CUDD's bindings."""

    @classmethod
    def from_param(cls, obj):
        import ctypes
        import time
        end = time.perf_counter() + 0.01
        while time.perf_counter() < end:
            pass
        return ctypes.c_int(obj)


def _busy_in_ctypes(args):
    """Call through ctypes until stopped; a stop lost returns 0 (after 60 s)
    rather than hang the test run."""
    import ctypes
    import time
    f = ctypes.CDLL(None).abs
    f.argtypes = [_SlowInt]
    end = time.monotonic() + 60
    while time.monotonic() < end:
        f(-3)
    return 0


@pytest.mark.parametrize("stop", ["alarm", "ctrl-c"])
def test_a_stop_raised_inside_ctypes_is_still_that_stop(capsys, stop):
    import argparse
    import signal
    import threading

    from gr1kit.cli import _dispatch
    from gr1kit.commands._common import within_budget

    if stop == "alarm":
        args = argparse.Namespace(timeout=0.05, json=False)
        args.run = lambda a: within_budget(a, lambda: _busy_in_ctypes(a), "solve", dict)
    else:
        args = argparse.Namespace(json=False, run=_busy_in_ctypes)
        threading.Timer(0.05, signal.raise_signal, (signal.SIGINT,)).start()
    code = _dispatch(args)
    err = capsys.readouterr().err
    assert code == 3
    assert err == ("gr1kit: over the time budget of 0.05 s\n" if stop == "alarm"
                   else "gr1kit: interrupted\n")


class _SlowToDie:
    def __del__(self):
        _spin(0.1)


def _spin(seconds):
    import time
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        pass


class _SlowToDieInCtypes:
    def __del__(self):
        import ctypes
        f = ctypes.CDLL(None).abs
        f.argtypes = [_SlowInt]
        for _ in range(10):
            f(-3)


@pytest.mark.parametrize("finalized", [_SlowToDie, _SlowToDieInCtypes])
def test_an_alarm_during_a_finalizer_still_stops_the_command(capsys, finalized):
    # Python prints an exception raised in __del__ and drops it; z3's
    # objects have finalizers that run throughout a check.  z3's
    # AstRef.__del__ calls Z3_dec_ref through ctypes: the alarm there is an
    # ArgumentError that Python prints and drops.
    import argparse

    from gr1kit.cli import _dispatch
    from gr1kit.commands._common import within_budget

    def body():
        finalized()          # the alarm comes while this one is finalized
        for _ in range(200):
            _spin(0.01)
        return 0

    args = argparse.Namespace(timeout=0.05, json=False)
    args.run = lambda a: within_budget(a, body, "verify", dict)
    assert _dispatch(args) == 3
    assert capsys.readouterr().err == "gr1kit: over the time budget of 0.05 s\n"


@pytest.mark.parametrize("finalized", [_SlowToDie, _SlowToDieInCtypes])
def test_ctrl_c_during_a_finalizer_still_stops_the_command(capsys, finalized):
    # The KeyboardInterrupt raised in __del__ is dropped by Python and sent
    # again; sent from the hook that hears of it, it would be raised in that
    # hook and dropped once more, and the command would run to its end.
    import argparse
    import signal
    import threading

    from gr1kit.cli import _dispatch

    def body(a):
        finalized()          # Ctrl-C comes while this one is finalized
        for _ in range(200):
            _spin(0.01)
        return 0

    args = argparse.Namespace(json=False, run=body)
    threading.Timer(0.05, signal.raise_signal, (signal.SIGINT,)).start()
    assert _dispatch(args) == 3
    assert capsys.readouterr().err == "gr1kit: interrupted\n"


class _CutShort:
    """An object whose __init__ the alarm interrupts before ``ready`` is
    set, kept alive by a cycle until a garbage collection (as z3's AstRef
    whose __init__ is cut before ``self.ctx``)."""

    def __init__(self):
        self.me = self
        _spin(0.1)
        self.ready = True

    def __del__(self):
        self.ready.bit_length()   # AttributeError when cut short


def test_what_a_stop_cut_short_is_finalized_quietly(capsys):
    import argparse
    import gc
    import sys

    from gr1kit.cli import _dispatch
    from gr1kit.commands._common import within_budget

    args = argparse.Namespace(timeout=0.05, json=False)
    args.run = lambda a: within_budget(a, _CutShort, "verify", dict)
    heard, hook = [], sys.unraisablehook
    sys.unraisablehook = heard.append
    try:
        assert _dispatch(args) == 3
        gc.collect()
    finally:
        sys.unraisablehook = hook
    assert heard == []
    assert capsys.readouterr().err == "gr1kit: over the time budget of 0.05 s\n"
