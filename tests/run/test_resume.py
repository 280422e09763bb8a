"""A run killed at any point (SIGKILL, chosen by hypothesis) and resumed
with ``--resume`` ends with the trace and summary of a run never stopped."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest
from hypothesis import given, settings, strategies as st

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
EX = os.path.join(ROOT, "docs", "examples")
TASK = os.path.join(EX, "example1_search_rescue.task.json")
EVENTS = os.path.join(EX, "example1_search_rescue.events.json")
ARGS = ["--steps", "30", "-q"]


def _cmd(out, *extra):
    return [sys.executable, "-m", "gr1kit", "run", TASK, "--events", EVENTS, "--out", out,
            *ARGS, *extra]


def _result(out):
    with open(os.path.join(out, "trace.jsonl")) as fh:
        trace = [json.loads(line) for line in fh]
    with open(os.path.join(out, "summary.json")) as fh:
        summary = json.load(fh)
    for e in summary["resyntheses"]:
        e.pop("seconds")              # wall times differ between runs
    return trace, summary


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("ref") / "run")
    p = subprocess.run(_cmd(out), capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    return _result(out)


@settings(max_examples=8, deadline=None)
@given(early=st.booleans(), delay=st.floats(min_value=0.0, max_value=0.6))
def test_a_killed_run_resumes_to_the_same_end(reference, tmp_path_factory, early, delay):
    """``early``: killed ``delay`` s after the start (while importing and
    synthesizing the first controller); else ``delay`` s after the run
    recorded its inputs (while it steps and re-synthesizes)."""
    out = str(tmp_path_factory.mktemp("killed") / "run")
    proc = subprocess.Popen(_cmd(out), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if not early:
        end = time.monotonic() + 60
        while not os.path.exists(os.path.join(out, "run.json")) and proc.poll() is None:
            assert time.monotonic() < end
            time.sleep(0.005)
    time.sleep(delay)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    if not os.path.exists(os.path.join(out, "run.json")):
        # Killed before it recorded anything: a new run in the same directory.
        extra = ()
    else:
        extra = ("--resume",)
    p = subprocess.run(_cmd(out, *extra), capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    trace, summary = _result(out)
    ref_trace, ref_summary = reference
    assert trace == ref_trace
    assert summary == ref_summary
