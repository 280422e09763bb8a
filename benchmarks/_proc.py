"""Run one child process with a wall-clock limit; measure its time and peak memory.

Shared by ``run_benchmarks.py`` and ``compare_peers.py``.  Each measured run
is a fresh process, so one instance's BDD manager, caches and garbage never
reach the next one.  Peak memory is the child's own ``ru_maxrss`` as returned
by ``os.wait4`` for that pid (not a ``RUSAGE_CHILDREN`` total, which would be
the maximum over every child so far).
"""
from __future__ import annotations

import os
import signal
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass

__all__ = ["ChildResult", "run_child", "last_json_line"]


@dataclass(frozen=True)
class ChildResult:
    """What one child run did.

    Attributes
    ----------
    returncode : int
        Exit code, or ``-signal`` when killed by a signal.
    wall : float
        Seconds from start to exit (including interpreter start-up).
    peak_rss_mb : float
        The child's peak resident set size, MiB.
    stdout, stderr : str
    killed : bool
        The wall-clock limit ran out and the child was killed.
    """

    returncode: int
    wall: float
    peak_rss_mb: float
    stdout: str
    stderr: str
    killed: bool


def run_child(cmd, timeout: float | None, env=None, cwd=None) -> ChildResult:
    """Run ``cmd``; kill its process group after ``timeout`` seconds.

    Guaranteed to return (never raises for a failing or hanging child); a
    command that cannot start raises ``OSError``.
    """
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                env=env, cwd=cwd, start_new_session=True)
        box = {}

        def reap():
            _, status, usage = os.wait4(proc.pid, 0)
            box["t"] = time.perf_counter()
            box["status"] = status
            box["usage"] = usage

        th = threading.Thread(target=reap, daemon=True)
        th.start()
        try:
            th.join(timeout)
        except BaseException:  # interrupted: do not leave the child running
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            th.join()
            proc.returncode = os.waitstatus_to_exitcode(box["status"])
            raise
        killed = th.is_alive()
        if killed:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            th.join()
        # os.wait4 reaped the child; tell Popen so it does not try again.
        proc.returncode = os.waitstatus_to_exitcode(box["status"])
        out.seek(0)
        err.seek(0)
        return ChildResult(
            returncode=proc.returncode,
            wall=box["t"] - t0,
            peak_rss_mb=box["usage"].ru_maxrss / 1024.0,  # Linux: KiB
            stdout=out.read().decode("utf-8", "replace"),
            stderr=err.read().decode("utf-8", "replace"),
            killed=killed)


def last_json_line(text: str):
    """Parse the JSON object a child printed: the whole text, else its last line."""
    import json
    text = text.strip()
    if not text:
        return None
    try:
        return json.loads(text)
    except ValueError:
        pass
    for line in reversed(text.splitlines()):
        line = line.strip()
        if line.startswith("{"):
            try:
                return json.loads(line)
            except ValueError:
                return None
    return None
