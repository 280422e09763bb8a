"""The memory budget on the command line: ``--memory`` on every command, a
library's refusal to pass it ends in one line and exit 3 naming the phase,
and the supervisor holds the processes together to it."""
import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from gr1kit.cli import COMMANDS, build_parser, main
from gr1kit.commands._supervise import can_supervise, memory_grace
from gr1kit.limits import default_memory_mb, memory_budget


def _counter(path, top):
    """The issue's reproducer, ``top`` steps long: one variable counting up
    to a goal; its certificate is checked with z3 goal layer by layer."""
    path.write_text(f"[INPUT]\n\n[OUTPUT]\nx:0...{top}\n\n[SYS_INIT]\nx = 0\n\n[SYS_TRANS]\n"
                    f"x' = x | x' = x+1\n\n[SYS_LIVENESS]\nx = {top}\n")
    return str(path)


def test_every_command_takes_a_memory_budget():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name in COMMANDS:
        assert "--memory" in sub.choices[name].format_help(), name
    assert f"{default_memory_mb()} MB" in " ".join(sub.choices["check"].format_help().split())


def test_z3_over_the_budget_is_one_line_and_exit_3_naming_the_phase(tmp_path, capsys):
    spec = _counter(tmp_path / "count.structuredslugs", 1000)
    code = main(["check", spec, "--max-states", "10", "--memory", "40", "--json"])
    out, err = capsys.readouterr()
    assert code == 3
    assert err.splitlines() == ["gr1kit: over the memory budget of 40 MB (z3 reached it in"
                                " phase verify)"]
    doc = json.loads(out)
    assert doc["over_budget"] is True and doc["phase"] == "verify"
    assert memory_budget() is None     # main() leaves the process as it found it


def test_a_check_with_room_passes_under_its_budget(tmp_path, capsys):
    spec = _counter(tmp_path / "count.structuredslugs", 20)
    assert main(["check", spec, "--memory", "2000"]) == 0
    assert "verification (explicit): passed" in capsys.readouterr().out


@pytest.mark.skipif(not can_supervise(), reason="the hard stop needs Linux")
def test_the_supervisor_stops_processes_that_hold_too_much(tmp_path):
    # Python's own heap: no library refuses it, the supervisor does.
    script = textwrap.dedent("""
        import sys, time
        from gr1kit.commands import _supervise as s

        def body():
            s.publish("grow", {"over_budget": True, "phase": "grow"})
            held = []
            for _ in range(400):
                held.append(bytearray(8 * 2**20))
                time.sleep(0.02)
            return 0

        sys.exit(s.supervised(None, body, memory_mb=int(sys.argv[1])))
    """)
    env = dict(os.environ, TMPDIR=str(tmp_path))
    p = subprocess.run([sys.executable, "-c", script, "150"], capture_output=True, text=True,
                       timeout=120, env=env)
    assert p.returncode == 3, p.stderr
    (line,) = p.stderr.splitlines()
    assert line.startswith("gr1kit: over the memory budget of 150 MB (stopped in phase grow:")
    held = float(line.rsplit("held ", 1)[1].split()[0])
    assert 150 + memory_grace(150) < held < 1000
    assert json.loads(p.stdout) == {"over_budget": True, "phase": "grow", "hard_stop": True}
    assert os.listdir(tmp_path) == []


def test_ctrl_c_while_z3_checks_is_an_interrupt_not_a_proof(tmp_path):
    # z3 takes the first SIGINT itself and answers "unknown"; read as "no
    # counterexample", the check would go on to report a verified strategy.
    spec = _counter(tmp_path / "count.structuredslugs", 3000)
    proc = subprocess.Popen([sys.executable, "-m", "gr1kit", "check", spec, "--max-states",
                             "10", "--jobs", "1"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    time.sleep(4)   # past the solve, into the certificate's z3 check
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 3, (out, err)
    assert err.strip().splitlines() == ["gr1kit: interrupted"] and "passed" not in out


def test_a_budget_error_leaves_nothing_for_the_garbage_collector():
    # Raised from a name its frame kept, the error would be held by the
    # frame its traceback holds: a cycle keeping every frame below, with
    # their BDDs, for a later collection (which may free a BDD manager
    # before its functions).  Freed with the error, they go at once.
    import argparse
    import gc
    import weakref

    from gr1kit.commands._common import within_budget
    from gr1kit.errors import BudgetExceeded

    class Held:
        pass

    refs = []

    def body():
        held = Held()
        refs.append(weakref.ref(held))
        raise MemoryError

    args = argparse.Namespace(timeout=None, json=False)
    gc.disable()
    try:
        try:
            within_budget(args, body, "solve", dict)
        except BudgetExceeded:
            pass
        else:
            raise AssertionError("no BudgetExceeded")
        assert refs[0]() is None
    finally:
        gc.enable()
