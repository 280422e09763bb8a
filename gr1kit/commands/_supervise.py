"""The hard stop behind ``--timeout`` and ``--memory``.

:func:`~gr1kit.commands._common.deadline` stops a command with ``SIGALRM``,
whose handler runs between two Python steps: a BDD operation that runs for
minutes inside CUDD delays it by minutes (docs/performance.md, jcss12_20).
So the ``gr1kit`` command, given a time budget, runs the command in a forked
child and waits.  If the child has not ended :func:`grace` seconds after the
budget, this process freezes and kills the child and every process it
started, removes the temporary files they made, prints what the child last
published (the JSON report it would have printed) and exits 3.  ``SIGTERM``
or ``SIGHUP`` sent to this process does the same with exit ``128 + signal``,
the report then saying ``"over_budget": false`` and ``"stopped_by"``.

Given a memory budget, the supervising process also reads the memory of
the child and of every process below it (their proportional set sizes,
so that pages a fork shares are counted once) twice a second, and stops
them the same way once they hold :func:`memory_grace` more than the
budget: CUDD and z3 each refuse to pass the budget themselves
(:mod:`gr1kit.limits`), but the processes together, and Python's own
heap, are only held here.

Only the command-line entry point supervises (:func:`gr1kit.cli.entry`);
``main()`` called from Python runs the command in the calling process.
Linux only (it reads ``/proc``); elsewhere the command runs unsupervised.
"""
from __future__ import annotations

import json
import os
import signal
import struct
import sys
import time

__all__ = ["supervised", "publish", "current_phase", "grace", "memory_grace",
           "can_supervise", "tree_memory_mb", "say_line", "flush_standard_streams"]

_SLOT = 1 << 15
_board = None  # the child's _Board while supervised
_phase = None  # what publish() last said
_MEMORY_POLL = 0.5   # seconds between two readings of the processes' memory


def grace(seconds: float) -> float:
    """Seconds past the budget before the hard stop: a tenth of the budget,
    at least 1 and at most 5 (room for the soft stop to close its helpers
    and print its report)."""
    return min(5.0, max(1.0, 0.1 * seconds))


def memory_grace(mb: int) -> int:
    """MB past the memory budget before the hard stop: a tenth of the
    budget, at least 64 (room for the soft stop, CUDD's or z3's refusal,
    to end the command with its own report)."""
    return max(64, mb // 10)


def can_supervise() -> bool:
    return sys.platform.startswith("linux") and hasattr(os, "fork") \
        and os.path.isdir("/proc/self")


class _Board:
    """A page shared with the forked child: two slots and the index of the
    one last written, flipped only after the slot is complete, so a child
    stopped while writing leaves the previous message readable."""

    def __init__(self):
        import mmap
        self.mem = mmap.mmap(-1, 1 + 2 * (4 + _SLOT))

    def write(self, obj) -> None:
        data = json.dumps(obj).encode()
        if len(data) > _SLOT:
            return
        slot = 1 - self.mem[0]
        at = 1 + slot * (4 + _SLOT)
        self.mem[at:at + 4] = struct.pack("<I", len(data))
        self.mem[at + 4:at + 4 + len(data)] = data
        self.mem[0] = slot

    def read(self):
        at = 1 + self.mem[0] * (4 + _SLOT)
        (n,) = struct.unpack("<I", self.mem[at:at + 4])
        if n == 0:
            return None
        try:
            return json.loads(self.mem[at + 4:at + 4 + n])
        except ValueError:
            return None


def publish(phase: str, document=None) -> None:
    """Tell the supervising process (if any) the phase the command is in and
    the JSON ``document`` to print (None: none) if it has to stop it."""
    global _phase
    _phase = phase
    if _board is not None:
        _board.write({"phase": phase, "document": document})


def current_phase() -> str | None:
    """The phase :func:`publish` last named in this process."""
    return _phase


def flush_standard_streams() -> None:
    """Flush stdout and stderr before ``os._exit``, which does not; a
    stream whose reader is gone or that is closed is left as it is."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass


def supervised(seconds: float | None, body, memory_mb: int | None = None) -> int:
    """Run ``body() -> exit code`` in a forked child with a hard stop
    :func:`grace` seconds after ``seconds`` (None: no time limit) and once
    the processes hold :func:`memory_grace` more than ``memory_mb`` MB
    (None: not watched); return its exit code."""
    global _board
    if not can_supervise():
        return body()
    # Imported here, not with the module: a command run without a budget
    # (most of them) does not start slower for them.
    import shutil
    import tempfile
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    try:
        base = tempfile.mkdtemp(prefix="gr1kit-run-")
    except OSError:
        return body()  # no private directory (TMPDIR unwritable): the SIGALRM alone
    board = _Board()
    _subreaper()
    start = time.monotonic()
    try:
        pid = os.fork()
    except OSError:  # no process to spare: the SIGALRM alone
        shutil.rmtree(base, ignore_errors=True)
        return body()
    if pid == 0:  # the child: run the command, never return
        code = 5
        try:
            os.environ["TMPDIR"] = base
            tempfile.tempdir = base
            _board = board
            code = body()
        except SystemExit as exc:
            code = 0 if exc.code is None else exc.code if isinstance(exc.code, int) else 2
        except BaseException:  # noqa: BLE001 - body() reports its own errors
            code = 5
        finally:
            flush_standard_streams()
            os._exit(code)
    hard_at = None if seconds is None else start + seconds + grace(seconds)
    return _wait(pid, hard_at, seconds, board, base, memory_mb)


def _wait(pid, hard_at, seconds, board, base, memory_mb=None) -> int:
    import shutil
    waited = {signal.SIGCHLD, signal.SIGINT, signal.SIGTERM, signal.SIGHUP}
    old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, waited)
    limit = None if memory_mb is None else memory_mb + memory_grace(memory_mb)
    try:
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                code = os.waitstatus_to_exitcode(status)
                _kill_tree()  # anything the child left running
                return code if code >= 0 else 128 - code
            left = _MEMORY_POLL if hard_at is None else hard_at - time.monotonic()
            if left <= 0:
                return _hard_stop(pid, seconds, board)
            if limit is not None:
                held = tree_memory_mb(os.getpid())
                if held > limit:
                    return _memory_stop(pid, memory_mb, held, board)
                left = min(left, _MEMORY_POLL)
            info = signal.sigtimedwait(waited, left)
            if info is None or info.si_signo in (signal.SIGCHLD, signal.SIGINT):
                # SIGINT: the terminal sends it to the child and its
                # helpers too; they stop themselves and the child's exit
                # code says so.
                continue
            name = signal.Signals(info.si_signo).name
            _stop(pid, board, over_budget=False, stopped_by=name)
            say_line(f"gr1kit: stopped by {name}")
            return 128 + info.si_signo
    finally:
        _reap_orphans()
        # A second Ctrl-C that came after the last wait would otherwise be
        # raised here, on unblocking, as a KeyboardInterrupt.
        while signal.sigpending() & waited:
            signal.sigtimedwait(waited, 0)
        signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)
        shutil.rmtree(base, ignore_errors=True)


def _stop(pid, board, **note) -> str:
    """Kill the child and its helpers; print the report it last published
    (if any) with ``hard_stop`` and ``note`` added; return its phase."""
    _kill_tree()
    _reap(pid)
    said = board.read() or {}
    doc = said.get("document")
    if doc is not None:
        doc = dict(doc, hard_stop=True, **note)
        try:
            sys.stdout.write(json.dumps(doc, indent=1) + "\n")
            sys.stdout.flush()
        except (OSError, ValueError):
            pass
    return said.get("phase") or "load"


def _hard_stop(pid, seconds, board) -> int:
    phase = _stop(pid, board)
    say_line(f"gr1kit: over the time budget of {seconds:g} s (stopped"
             f" {grace(seconds):g} s later in phase {phase}: one operation did"
             " not return)")
    return 3


def say_line(text: str) -> None:
    """Write ``text`` as one line on stderr; on a terminal, over the status
    line a progress printer may have left (``_common.progress_printer``)."""
    try:
        clear = "\r\x1b[K" if sys.stderr.isatty() else ""
        sys.stderr.write(f"{clear}{text}\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


def _memory_stop(pid, memory_mb, held, board) -> int:
    phase = _stop(pid, board)
    say_line(f"gr1kit: over the memory budget of {memory_mb} MB (stopped in phase {phase}:"
             f" its processes held {held:.0f} MB)")
    return 3


def tree_memory_mb(root: int) -> float:
    """The memory, in MB, of the processes below ``root``: the sum of their
    proportional set sizes (Linux's ``smaps_rollup``; the resident set
    where that cannot be read)."""
    total_kb = 0
    for p in _descendants(root):
        total_kb += _memory_kb(p)
    return total_kb / 1024


def _memory_kb(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/smaps_rollup", "rb") as f:
            for line in f:
                if line.startswith(b"Pss:"):
                    return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        pass
    try:
        with open(f"/proc/{pid}/statm", "rb") as f:
            return int(f.read().split()[1]) * (os.sysconf("SC_PAGE_SIZE") // 1024)
    except (OSError, ValueError, IndexError):
        return 0


def _reap(pid) -> None:
    try:
        os.waitpid(pid, 0)
    except ChildProcessError:
        pass


def _reap_orphans() -> None:
    """Reap the helpers that ended as this process's children (it is their
    subreaper once the child is gone)."""
    while True:
        try:
            done, _ = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if not done:
            return


def _subreaper() -> None:
    """Become the subreaper of the processes the child starts, so that
    helpers outliving it are found here (Linux's PR_SET_CHILD_SUBREAPER;
    without it they are only found while the child lives)."""
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        pass


def _descendants(root: int) -> set:
    """The processes below ``root``, from the parent ids in ``/proc``."""
    children = {}
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat", "rb") as f:
                stat = f.read()
        except OSError:
            continue
        ppid = int(stat[stat.rindex(b")") + 2:].split()[1])
        children.setdefault(ppid, []).append(int(name))
    found, todo = set(), [root]
    while todo:
        for c in children.get(todo.pop(), ()):
            if c not in found:
                found.add(c)
                todo.append(c)
    return found


def _kill_tree() -> None:
    """Freeze every process below this one (again, until no new one
    appears: a frozen process cannot fork), then kill them all."""
    frozen = set()
    while True:
        new = _descendants(os.getpid()) - frozen
        if not new:
            break
        for p in new:
            try:
                os.kill(p, signal.SIGSTOP)
            except ProcessLookupError:
                pass
        frozen |= new
    for p in frozen:
        try:
            os.kill(p, signal.SIGKILL)
        except ProcessLookupError:
            pass
