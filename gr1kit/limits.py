"""The memory budget of a gr1kit process: one number every allocator honours.

The command line sets it (``--memory MB``, by default :func:`default_memory_mb`);
a library caller may set it too.  Each package that allocates outside
Python's heap holds itself to it: :mod:`gr1kit.symbolic` gives every new
CUDD manager the budget as its hard limit (``Cudd_SetMaxMemory``), and
:mod:`gr1kit.check` gives it to z3 (``memory_max_size``), each through
:func:`on_memory_budget`.  A library that reaches the limit refuses the
allocation, and its error reaches the caller as whatever that library
raises (dd's ``NULL pointer`` ValueError, a ``Z3Exception``, a
``MemoryError``); :func:`exhausted_by` tells such an error from a bug, by
asking each package's recogniser (:func:`recognise_exhaustion`).

This module imports nothing from gr1kit.
"""
from __future__ import annotations

import os
from typing import Callable

__all__ = ["MemoryExhausted", "default_memory_mb", "memory_budget", "set_memory_budget",
           "on_memory_budget", "recognise_exhaustion", "exhausted_by"]

#: The share of the machine's physical memory a command may use by default.
DEFAULT_FRACTION = 0.5

_budget_mb: int | None = None
_appliers: list = []
_recognisers: list = []


class MemoryExhausted(MemoryError):
    """A library refused to allocate past the memory budget.

    Parameters
    ----------
    library : str
        Who refused (``"CUDD"``, ``"z3"``).
    message : str
    """

    def __init__(self, library: str, message: str):
        super().__init__(f"{library}: {message}")
        self.library = library


def default_memory_mb() -> int:
    """Half the machine's physical memory in MB (4096 where it cannot be read).

    >>> default_memory_mb() > 0
    True
    """
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 4096
    return max(1, int(total * DEFAULT_FRACTION) // 2**20)


def memory_budget() -> int | None:
    """The budget in MB, None when none is set."""
    return _budget_mb


def set_memory_budget(mb: int | None) -> None:
    """Set the process's memory budget to ``mb`` MB (None: no budget).

    Every applier registered with :func:`on_memory_budget` hears of it; a
    CUDD manager made from now on gets it (managers that exist keep theirs).

    Raises
    ------
    ValueError
        ``mb`` is not a positive whole number.
    """
    global _budget_mb
    if mb is not None and (not isinstance(mb, int) or mb < 1):
        raise ValueError(f"a memory budget is a positive number of MB, not {mb!r}")
    _budget_mb = mb
    for apply in _appliers:
        apply(mb)


def on_memory_budget(apply: Callable[[int | None], None]) -> None:
    """Call ``apply(mb)`` now and whenever the budget is set."""
    _appliers.append(apply)
    apply(_budget_mb)


def recognise_exhaustion(test: Callable[[BaseException], "str | None"]) -> None:
    """Register ``test(exc)``: the name of the library whose memory limit
    ``exc`` comes from, or None when it does not."""
    _recognisers.append(test)


def exhausted_by(exc: BaseException) -> str | None:
    """Which allocator's memory ran out when ``exc`` was raised.

    ``"CUDD"`` or ``"z3"`` (their recognisers decide), ``"Python"`` for any
    other :class:`MemoryError`, None for an error that is not about memory.

    >>> exhausted_by(MemoryExhausted("z3", "out of memory")), exhausted_by(ValueError("x"))
    ('z3', None)
    """
    if isinstance(exc, MemoryExhausted):
        return exc.library
    for test in _recognisers:
        who = test(exc)
        if who is not None:
            return who
    return "Python" if isinstance(exc, MemoryError) else None
