"""What several commands share: writing outputs, the time budget."""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

from ..errors import BudgetExceeded, InputError

__all__ = ["write_output", "deadline", "run_releasing_games"]


def write_output(path: str, text: str) -> None:
    """Write ``text`` to ``path``; an OS error becomes a one-line InputError."""
    try:
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
    except OSError as exc:
        raise InputError(f"cannot write: {exc.strerror}", path) from None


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


def run_releasing_games(body, args) -> int:
    """Run ``body(args, keep)``; afterwards free what it kept in ``keep``.

    Objects appended to ``keep`` (with a ``game`` attribute) may hold BDDs
    in reference cycles; they are collected while their BDD manager is
    still alive, else ``dd.cudd`` complains that nodes are still referenced
    when the manager goes first.
    """
    import gc
    keep = []
    try:
        return body(args, keep)
    finally:
        managers = [k.game.mgr for k in keep if getattr(k, "game", None) is not None]
        keep.clear()
        gc.collect()
        del managers
