"""What several commands share: writing outputs, the time budget."""
from __future__ import annotations

import json
import os
import signal
import sys
import threading
import time
from contextlib import contextmanager

from ..errors import BudgetExceeded, InputError
from ..logic.semantics import SEMANTICS
from ._supervise import publish

__all__ = ["write_output", "deadline", "add_spec_arguments",
           "positive_int", "positive_float", "dumps_document", "add_timeout_argument",
           "within_budget", "check_output_paths", "plural", "add_run_arguments", "ORDERS"]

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
        raise BudgetExceeded(f"over the time budget of {seconds:g} s")

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def add_timeout_argument(p) -> None:
    """``--timeout S`` (see :func:`within_budget`)."""
    p.add_argument("--timeout", type=positive_float, default=None, metavar="S",
                   help="give up after S seconds (exit 3; the run and its helper processes"
                        " are killed at most 5 s later if one operation holds it up)")


def within_budget(args, body, phase: str, document):
    """``body()`` under ``args.timeout`` (:func:`deadline`).

    ``document()`` is the JSON report of a run stopped in ``phase``
    (printed with ``--json``): printed here when the budget runs out
    between two Python steps, and published first for the supervising
    process (gr1kit.commands._supervise), which prints it if it has to stop
    this one.  A body with phases of its own publishes each (``publish``).
    """
    publish(phase, document() if args.json else None)
    try:
        with deadline(args.timeout):
            return body()
    except BudgetExceeded as exc:
        if args.json:
            print(json.dumps(document(), indent=1))
            publish(phase, None)  # printed: a hard stop prints none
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


def progress_printer(quiet: bool = False):
    """A ``say(message)`` that rewrites one status line on stderr, or None
    when ``quiet`` or stderr is not a terminal."""
    if quiet or not sys.stderr.isatty():
        return None
    start = time.perf_counter()

    def say(msg):
        sys.stderr.write(f"\r[{time.perf_counter() - start:7.1f}s] {msg}\x1b[K")
        sys.stderr.flush()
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
