"""What several commands share: writing outputs, the time and memory budgets."""
from __future__ import annotations

import _thread
import gc
import json
import os
import signal
import sys
import threading
import time
from contextlib import contextmanager

from ..errors import BudgetExceeded, Gr1kitError, InputError
from ..limits import default_memory_mb, exhausted_by, memory_budget
from ..logic.semantics import SEMANTICS
from ._supervise import current_phase, publish

__all__ = ["write_output", "deadline", "add_spec_arguments",
           "positive_int", "positive_float", "dumps_document", "add_timeout_argument",
           "add_memory_argument", "memory_exceeded", "within_budget", "check_output_paths",
           "note_stop", "noted_stop", "asynchronous_stops",
           "plural", "add_run_arguments", "ORDERS"]

ORDERS = ("dfs", "bfs")   # gr1kit.lang.EXPLORATION_ORDERS, without importing the compiler


def plural(n: int, word: str) -> str:
    """``"1 state"``, ``"2 states"``.

    >>> plural(1, "state"), plural(3, "step")
    ('1 state', '3 steps')
    """
    return f"{n} {word}" + ("" if n == 1 else "s")


def warn(message: str) -> None:
    """One warning line on stderr (compiler warnings, as ``gr1kit compile``
    prints them)."""
    sys.stderr.write(f"gr1kit: warning: {message}\n")


def dumps_document(doc: dict, rows=("states",)) -> str:
    """JSON text of ``doc``: indented, except that each item of the lists
    named in ``rows`` is written compactly on a line of its own.

    A strategy's states are most of its file.  ``json.dumps(indent=...)``
    runs json's Python encoder, ``separators`` without indent its C one:
    on genbuf_5's strategy (6800 states) 0.145 s and 4.8 MB against 0.048 s
    and 3.3 MB.  ``json.loads`` of the text gives ``doc`` back.

    >>> print(dumps_document({"format": "x", "states": [{"id": 0}, {"id": 1}]}))
    {
     "format": "x",
     "states": [
      {"id":0},
      {"id":1}
     ]
    }
    """
    items = list(doc.items())
    out = ["{"]
    # One encoder for all the rows: json.dumps with any option builds a new
    # one per call (genbuf_5: 0.052 -> 0.045 s).
    compact = json.JSONEncoder(separators=(",", ":")).encode
    for n, (key, value) in enumerate(items):
        comma = "," if n < len(items) - 1 else ""
        if key in rows and isinstance(value, list) and value:
            body = ",\n  ".join(map(compact, value))
            out.append(f" {json.dumps(key)}: [\n  {body}\n ]{comma}")
        else:
            text = json.dumps(value, indent=1).replace("\n", "\n ")
            out.append(f" {json.dumps(key)}: {text}{comma}")
    out.append("}")
    return "\n".join(out)


def write_output(path: str, text: str) -> None:
    """Write ``text`` to ``path``; an OS error becomes a one-line InputError."""
    try:
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
    except OSError as exc:
        raise InputError(f"cannot write: {exc.strerror}", path) from None


def check_output_paths(*flags) -> None:
    """Fail now, not after the solve, if an output file cannot be written.

    ``flags`` are ``(option, path)`` pairs (path None: not asked for).  A
    path must not be a directory and its directory must exist and be
    writable.  Nothing is created or truncated here: an existing file is
    replaced only when its content is ready.
    """
    for option, path in flags:
        if path is None:
            continue
        where = os.path.dirname(os.path.abspath(path))
        if os.path.isdir(path):
            raise InputError(f"{option}: is a directory, not a file", path)
        if not os.path.isdir(where):
            raise InputError(f"{option}: cannot write: no such directory {where}", path)
        if not os.access(where, os.W_OK) or (os.path.exists(path)
                                             and not os.access(path, os.W_OK)):
            raise InputError(f"{option}: cannot write: permission denied", path)


@contextmanager
def deadline(seconds):
    """Raise :class:`BudgetExceeded` (exit 3) after ``seconds`` (None: never).

    Uses SIGALRM, so it only acts in the main thread.
    """
    if not seconds or threading.current_thread() is not threading.main_thread():
        yield
        return

    def on_alarm(signum, frame):
        raise note_stop(BudgetExceeded(f"over the time budget of {seconds:g} s"))

    old = signal.signal(signal.SIGALRM, on_alarm)
    _armed.append(True)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        _armed.clear()
        signal.signal(signal.SIGALRM, old)


_noted = []   # the asynchronous stop (alarm, Ctrl-C) raised in this command, if any
_armed = []   # non-empty while a deadline's alarm handler is in place


def note_stop(exc: BaseException) -> BaseException:
    """Record ``exc``, raised by a signal handler, as the command's stop; return it.

    A signal handler's exception lands wherever Python is: inside
    ``ctypes`` converting an argument it becomes ``ctypes.ArgumentError``,
    inside a library's own handler something else again.  Whatever error
    the command then ends with, :func:`noted_stop` says what stopped it.
    """
    if not _noted:
        _noted.append(exc)
    return exc


def noted_stop() -> BaseException | None:
    """The stop :func:`note_stop` recorded in this command (None: none)."""
    return _noted[0] if _noted else None


@contextmanager
def asynchronous_stops():
    """A command's extent: no stop noted at its start; Ctrl-C noted
    (:func:`note_stop`) as well as raised, where SIGINT is Python's
    default handler in the main thread (a background job's ignored SIGINT
    stays ignored); a noted stop that Python could not raise (it came
    during a ``__del__``) sent again instead of printed; and after a stop,
    the finalizers of what it cut short run before the command ends,
    without printing their errors."""
    _noted.clear()
    main = threading.current_thread() is threading.main_thread()
    if not main:
        yield
        return
    hook = sys.unraisablehook
    ending = []
    timers = []    # redeliveries of Ctrl-C not yet made

    def redeliver(unraisable):
        stop = noted_stop()
        if stop is None and not ending:
            return hook(unraisable)
        # After a stop a finalizer may fail on what the stop cut short (z3's
        # AstRef.__del__ on an object whose __init__ it interrupted): that
        # is the stop's doing, not news.  The stop itself landed where
        # Python cannot raise (a __del__): send it again.
        if ending or not _is_stop(unraisable.exc_value, stop):
            return
        if isinstance(stop, KeyboardInterrupt):
            # Sent from here, the handler would raise it in this hook, where
            # Python cannot raise it either (and says "Exception ignored in
            # sys.unraisablehook"): a timer thread interrupts the main
            # thread once the hook has returned, as the alarm's timer does.
            timer = threading.Timer(0.01, _thread.interrupt_main, (signal.SIGINT,))
            timer.daemon = True
            timers.append(timer)
            timer.start()
        elif _armed:
            signal.setitimer(signal.ITIMER_REAL, 0.001)

    def on_interrupt(signum, frame):
        raise note_stop(KeyboardInterrupt())

    interrupts = signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if interrupts:
        signal.signal(signal.SIGINT, on_interrupt)
    sys.unraisablehook = redeliver
    try:
        yield
    finally:
        for timer in timers:     # the command ends here: no Ctrl-C after it
            timer.cancel()
        if _noted:
            ending.append(True)
            _noted.clear()   # its traceback holds what it cut short
            gc.collect()
        sys.unraisablehook = hook
        if interrupts:
            signal.signal(signal.SIGINT, signal.default_int_handler)
        _noted.clear()


def _is_stop(exc, stop) -> bool:
    """Whether ``exc`` is ``stop``, as raised or as ctypes wraps it
    (``ArgumentError("argument 2: BudgetExceeded: ...")``)."""
    import ctypes
    return exc is stop or (isinstance(exc, ctypes.ArgumentError)
                           and f": {type(stop).__name__}:" in str(exc))


def add_timeout_argument(p) -> None:
    """``--timeout S`` (see :func:`within_budget`)."""
    p.add_argument("--timeout", type=positive_float, default=None, metavar="S",
                   help="give up after S seconds (exit 3; the run and its helper processes"
                        " are killed at most 5 s later if one operation holds it up)")


def add_memory_argument(p) -> None:
    """``--memory MB``: every command's memory budget (gr1kit.limits)."""
    p.add_argument("--memory", type=positive_int, default=None, metavar="MB",
                   help="give up once CUDD or z3 would pass MB megabytes (exit 3, naming the"
                        " phase; given, the command's processes together are also held to"
                        " it, stopped at most a tenth above it); default: half this"
                        f" machine's memory, {default_memory_mb()} MB")


def memory_exceeded(exc) -> BudgetExceeded | None:
    """The one-line error for ``exc`` if it is a library's refusal to pass
    the memory budget, or a MemoryError (None for any other error)."""
    who = None if isinstance(exc, Gr1kitError) else exhausted_by(exc)
    if who is None:
        return None
    phase = current_phase()
    where = f" in phase {phase}" if phase else ""
    if who == "Python" or memory_budget() is None:
        return BudgetExceeded(f"out of memory{where} ({who})")
    return BudgetExceeded(f"over the memory budget of {memory_budget()} MB ({who} reached"
                          f" it{where})")


def within_budget(args, body, phase: str, document):
    """``body()`` under ``args.timeout`` (:func:`deadline`) and the memory
    budget (:func:`memory_exceeded`).

    ``document()`` is the JSON report of a run stopped in ``phase``
    (printed with ``--json``): printed here when a budget runs out
    between two Python steps, and published first for the supervising
    process (gr1kit.commands._supervise), which prints it if it has to stop
    this one.  A body with phases of its own publishes each (``publish``).
    """
    publish(phase, document() if args.json else None)
    try:
        with deadline(args.timeout):
            try:
                return body()
            except Exception as exc:  # noqa: BLE001 - only the budgets' own are taken
                # Raised from names this frame lets go of: the error's
                # traceback holds the frame, which would hold the error, a
                # cycle keeping every frame below (their BDDs, z3's terms)
                # for the garbage collector, which may free a BDD manager
                # before its functions (dd: "nodes still referenced").
                stop = noted_stop()
                over = None if isinstance(stop, BudgetExceeded) and exc is not stop \
                    else memory_exceeded(exc)
                try:
                    if over is not None:
                        raise over from None
                    if isinstance(stop, BudgetExceeded) and exc is not stop:
                        raise stop from None
                    raise
                finally:
                    stop = over = None
    except BudgetExceeded as exc:
        if args.json:
            print(json.dumps(document(), indent=1))
            publish(current_phase() or phase, None)  # printed: a hard stop prints none
            exc.reported = True   # the report is the JSON output; no error object
        raise


def add_run_arguments(p, steps_from: str, seed_help: str) -> None:
    """The options of the commands that run the explorer (``run``,
    ``simulate``): ``--out``, ``--order``, ``--steps`` (whose default is
    ``steps_from``'s steps), ``--seed``, ``--max-states``, ``--resume``,
    ``--json``, ``--quiet`` and ``--timeout``."""
    p.add_argument("--out", metavar="DIR", required=True,
                   help="the run directory (new or empty; with --resume, the run's)")
    p.add_argument("--order", choices=ORDERS, default=None,
                   help="where new goals go (Algorithm 2): dfs first, bfs after the"
                        " incomplete ones (default: the task's options.exploration)")
    p.add_argument("--steps", type=positive_int, default=None, metavar="N",
                   help=f"the step bound (default: the {steps_from}'s steps, else 100)")
    p.add_argument("--seed", type=int, default=0, help=f"{seed_help} (default 0)")
    p.add_argument("--max-states", type=positive_int, default=100_000,
                   help="bound on each controller's explicit automaton (default 100000)")
    p.add_argument("--resume", action="store_true",
                   help="go on with the run in DIR from its last checkpoint")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress on stderr")
    add_timeout_argument(p)


def add_spec_arguments(p, json_output: bool = True) -> None:
    """The arguments every command on one specification file takes:
    ``FILE``, ``--semantics`` and (optionally) ``--json``."""
    p.add_argument("file", help=".slugsin, .structuredslugs, gr1kit .json spec or task,"
                   " or LTLMoP .spec")
    p.add_argument("--semantics", choices=SEMANTICS, default=None,
                   help="initial-condition semantics (default: standard; LTLMoP and task"
                   " files default to what they say)")
    if json_output:
        p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def positive_int(text: str) -> int:
    """argparse type: a whole number >= 1 (else a one-line usage error)."""
    import argparse
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def positive_float(text: str) -> float:
    """argparse type: a number > 0 (else a one-line usage error)."""
    import argparse
    import math
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value > 0 or math.isinf(value):
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text}")
    return value


#: Seconds between two rewrites of the status line: a fixpoint may report
#: thousands of iterations a second.
PROGRESS_INTERVAL = 0.2


def progress_printer(quiet: bool = False, stream=None, clock=time.perf_counter):
    """A ``say(message)`` that rewrites one status line on ``stream``
    (stderr), at most every :data:`PROGRESS_INTERVAL` seconds (a message
    coming sooner is dropped: the next one tells more); None when ``quiet``
    or the stream is not a terminal.

    >>> import io
    >>> out, now = io.StringIO(), [0.0]
    >>> out.isatty = lambda: True
    >>> say = progress_printer(stream=out, clock=lambda: now[0])
    >>> for t in (0.0, 0.1, 0.3):
    ...     now[0] = t
    ...     say(f"at {t}")
    >>> out.getvalue().count("at 0.1"), out.getvalue().count("at 0.3")
    (0, 1)
    """
    stream = sys.stderr if stream is None else stream
    if quiet or not stream.isatty():
        return None
    start = clock()
    shown = [start - PROGRESS_INTERVAL]

    def say(msg):
        now = clock()
        if now - shown[0] < PROGRESS_INTERVAL:
            return
        shown[0] = now
        stream.write(f"\r[{now - start:7.1f}s] {msg}\x1b[K")
        stream.flush()
    return say


class RunProgress:
    """A run's progress on stderr: a tqdm bar of the steps, with the
    controller, region and goal, and a line per re-synthesis (an observer
    of :func:`gr1kit.run.explore`)."""

    def __init__(self, total):
        from tqdm import tqdm
        self.bar = tqdm(total=total, unit="step", file=sys.stderr, dynamic_ncols=True,
                        mininterval=0.2, leave=False)
        self.done = 0

    def step(self, row):
        if row["step"] > self.done:
            self.bar.update(row["step"] - self.done)
            self.done = row["step"]
        self.bar.set_postfix_str(f"controller {row['controller']}, in {row['region']},"
                                 f" goal {row['goal_id']}", refresh=False)

    def resynthesis(self, e):
        if e["realizable"]:
            self.bar.write(f"step {e['step']}: found {e['region']} in {e['location']};"
                           f" controller {e['new_controller']} in"
                           f" {e['seconds']['total']:.2f} s, goals"
                           f" {' '.join(e['goal_order'])}; history"
                           f" {'certified' if e['history']['passed'] else 'FAILED'}")

    def message(self, text):
        self.bar.write(text)

    def close(self):
        self.bar.close()
