"""The hard stop of ``--timeout`` (gr1kit.commands._supervise).

Each test runs the supervisor in a fresh interpreter: it forks, blocks
signals and kills the processes below it, none of which belongs in the
test process.
"""
import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from conftest import shared_path
from gr1kit.commands._supervise import _Board, can_supervise, grace

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
EXAMPLE = os.path.join(ROOT, "docs", "examples", "robot_door.structuredslugs")

pytestmark = pytest.mark.skipif(not can_supervise(), reason="the hard stop needs Linux")


def _gone(pid, wait=10.0) -> bool:
    """Whether process ``pid`` has ended (gone, or a zombie) within ``wait`` s."""
    end = time.monotonic() + wait
    while time.monotonic() < end:
        try:
            with open(f"/proc/{pid}/stat") as f:
                state = f.read().rsplit(")", 1)[1].split()[0]
        except OSError:
            return True
        if state in ("Z", "X"):
            return True
        time.sleep(0.05)
    return False


def _env(tmp_path):
    env = dict(os.environ, TMPDIR=str(tmp_path))
    env.pop("GR1KIT_TRACEBACK", None)
    return env


# A command whose soft stop cannot act: SIGALRM blocked, as when CUDD runs
# one long operation.  It starts a helper process and a temporary
# directory, as the fixpoint's rival does, and writes both down.
STUCK = textwrap.dedent("""
    import os, signal, sys, tempfile, time
    from gr1kit.commands import _supervise as s

    def body():
        s.publish("solve", {"over_budget": True, "phase": "solve"})
        d = tempfile.mkdtemp(prefix="gr1kit-rival-")
        helper = os.fork()
        if helper == 0:
            time.sleep(600)
            os._exit(0)
        with open(sys.argv[1], "w") as f:
            f.write(f"{os.getpid()} {helper} {d}")
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM, signal.SIGTERM})
        time.sleep(600)
        return 0

    sys.exit(s.supervised(float(sys.argv[2]), body))
""")


def test_a_command_that_ignores_its_budget_is_stopped_with_its_helpers(tmp_path):
    record = tmp_path / "pids"
    p = subprocess.run([sys.executable, "-c", STUCK, str(record), "0.5"],
                       capture_output=True, text=True, timeout=60, env=_env(tmp_path))
    assert p.returncode == 3, p.stderr
    assert "over the time budget of 0.5 s" in p.stderr and "phase solve" in p.stderr
    doc = json.loads(p.stdout)
    assert doc == {"over_budget": True, "phase": "solve", "hard_stop": True}
    child, helper, d = record.read_text().split()
    assert _gone(int(child)) and _gone(int(helper))
    assert not os.path.exists(d)
    # everything the command made went into one directory, now removed
    assert os.listdir(tmp_path) == ["pids"]


def test_sigterm_stops_the_command_and_its_helpers(tmp_path):
    record = tmp_path / "pids"
    proc = subprocess.Popen([sys.executable, "-c", STUCK, str(record), "500"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=_env(tmp_path))
    end = time.monotonic() + 60
    while not (record.exists() and len(record.read_text().split()) == 3):
        assert time.monotonic() < end and proc.poll() is None
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM
    assert "stopped by SIGTERM" in err
    # The report last published, saying why it stopped (a batch runner's
    # SIGTERM loses nothing the run had to say).
    assert json.loads(out) == {"over_budget": False, "phase": "solve", "hard_stop": True,
                               "stopped_by": "SIGTERM"}
    child, helper, d = record.read_text().split()
    assert _gone(int(child)) and _gone(int(helper)) and not os.path.exists(d)
    assert os.listdir(tmp_path) == ["pids"]


def _start_long_check(tmp_path, **popen):
    """``gr1kit check genbuf_30 --timeout 300`` started, not waited for: a
    solve that races two processes for a few seconds."""
    spec = shared_path("benchmarks", "genbuf", "genbuf_30.slugsin")
    return subprocess.Popen([sys.executable, "-m", "gr1kit", "check", spec, "--timeout",
                             "300", "--no-verify", "-q"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=_env(tmp_path), **popen)


def test_sigterm_during_a_race_leaves_no_rival_behind(tmp_path):
    proc = _start_long_check(tmp_path)

    def rivals():
        return [os.path.join(r, d) for r, ds, _ in os.walk(tmp_path) for d in ds
                if d.startswith("gr1kit-rival-")]

    end = time.monotonic() + 120
    while not rivals():
        if proc.poll() is not None:
            pytest.skip("solved before its rival started")  # not expected on 2 cores
        assert time.monotonic() < end
        time.sleep(0.02)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert os.listdir(tmp_path) == []


def test_a_supervised_run_passes_on_its_output_and_exit_code(tmp_path):
    p = subprocess.run([sys.executable, "-m", "gr1kit", "check", EXAMPLE, "--json",
                        "--timeout", "120"], capture_output=True, text=True, timeout=180,
                       env=_env(tmp_path))
    assert p.returncode == 0, p.stderr
    r = json.loads(p.stdout)
    assert r["realizable"] is True and r["verified"] is True
    assert os.listdir(tmp_path) == []
    bad = subprocess.run([sys.executable, "-m", "gr1kit", "check", str(tmp_path / "none.slugsin"),
                          "--timeout", "120"], capture_output=True, text=True, timeout=180,
                         env=_env(tmp_path))
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "no such file" in bad.stderr


def _as_in_a_terminal():
    # A shell's background job ignores SIGINT, and the ignoring is
    # inherited; a terminal's foreground command has it at its default.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_reaches_the_command_once(tmp_path):
    proc = _start_long_check(tmp_path, start_new_session=True, preexec_fn=_as_in_a_terminal)
    end = time.monotonic() + 120
    while not os.listdir(tmp_path):  # the supervisor's directory: the child has started
        assert time.monotonic() < end and proc.poll() is None
        time.sleep(0.02)
    time.sleep(0.5)
    sent = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)  # what the terminal does: the whole group
    out, err = proc.communicate(timeout=60)
    if proc.returncode == 0 and time.monotonic() - sent < 0.3:
        # (genbuf_30's check takes seconds more: a run that ends well after
        # the interrupt did not hear it)
        pytest.skip("finished as the interrupt came")
    assert proc.returncode == 3 and err.strip().splitlines() == ["gr1kit: interrupted"], err
    assert os.listdir(tmp_path) == []


def test_board_keeps_the_last_complete_message():
    b = _Board()
    assert b.read() is None
    b.write({"phase": "load"})
    b.write({"phase": "solve", "document": {"x": 1}})
    assert b.read() == {"phase": "solve", "document": {"x": 1}}
    # a write cut short (the child frozen mid-way) leaves the previous one
    slot = 1 - b.mem[0]
    at = 1 + slot * (4 + (1 << 15))
    b.mem[at:at + 4] = (999).to_bytes(4, "little")
    assert b.read() == {"phase": "solve", "document": {"x": 1}}


def test_grace_is_a_tenth_of_the_budget_within_1_and_5_seconds():
    assert grace(0.2) == 1.0 and grace(30) == 3.0 and grace(3600) == 5.0


@pytest.mark.parametrize("command", ["verify", "explain"])
def test_verify_and_explain_keep_a_budget_too(tmp_path, command):
    cert = tmp_path / "cert.json"
    made = subprocess.run([sys.executable, "-m", "gr1kit", "check", EXAMPLE, "--no-verify",
                           "--certificate", str(cert), "-q"], capture_output=True, text=True,
                          timeout=180)
    assert made.returncode == 0, made.stderr
    args = [EXAMPLE, str(cert)] if command == "verify" else [EXAMPLE]
    # 10 ms: less than importing z3 or the BDD package takes
    p = subprocess.run([sys.executable, "-m", "gr1kit", command, *args, "--timeout", "0.01",
                        "--json"], capture_output=True, text=True, timeout=180,
                       env=_env(tmp_path))
    assert p.returncode == 3, p.stderr
    assert p.stderr.strip().splitlines() == ["gr1kit: over the time budget of 0.01 s"]
    doc = json.loads(p.stdout)
    assert doc["over_budget"] is True and doc["phase"] == command
    assert os.listdir(tmp_path) == ["cert.json"]
    bad = subprocess.run([sys.executable, "-m", "gr1kit", command, *args, "--timeout", "0"],
                         capture_output=True, text=True, timeout=180)
    assert bad.returncode == 2 and "positive number of seconds" in bad.stderr


def test_without_a_process_to_spare_the_command_runs_unsupervised(tmp_path):
    script = textwrap.dedent("""
        import os, sys
        from gr1kit.commands import _supervise as s
        def no_fork():
            raise BlockingIOError(11, "Resource temporarily unavailable")
        os.fork = no_fork
        sys.exit(s.supervised(60, lambda: 7 if s._board is None else 8))
    """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                       timeout=60, env=_env(tmp_path))
    assert p.returncode == 7 and p.stderr == ""
    assert os.listdir(tmp_path) == []
