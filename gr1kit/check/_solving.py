"""z3 under the memory budget, and its answers read strictly.

z3 gets the process's memory budget (:mod:`gr1kit.limits`) as its
``memory_max_size``.  Past it, z3 fails a call with ``Z3Exception('out of
memory')`` or answers a satisfiability query ``unknown``; so does a query
that Ctrl-C reaches (z3 takes the first SIGINT itself and cancels).  An
obligation holds only where z3 answered ``unsat``: :func:`is_sat` turns
every ``unknown`` into an exception, so that no check ever reads "could
not decide" as "no counterexample".
"""
from __future__ import annotations

import z3

from ..limits import MemoryExhausted, on_memory_budget, recognise_exhaustion

__all__ = ["is_sat", "answer"]


def is_sat(solver: "z3.Solver", *assumptions) -> bool:
    """``solver.check(*assumptions) == sat``, refusing ``unknown``.

    Raises
    ------
    MemoryExhausted
        z3 ran out of its memory budget.
    KeyboardInterrupt
        The query was interrupted (Ctrl-C).
    RuntimeError
        Any other ``unknown``.
    """
    got = answer(solver, solver.check(*assumptions))
    if got == z3.unknown:
        raise RuntimeError(f"z3 could not decide a query: {solver.reason_unknown()}")
    return got == z3.sat


def answer(solver: "z3.Solver", got):
    """``got``, ``solver``'s last answer, unless z3 gave up for want of
    memory (:class:`MemoryExhausted`) or at Ctrl-C (KeyboardInterrupt); an
    ``unknown`` for another reason (a query's own timeout) is returned."""
    if got == z3.unknown:
        reason = solver.reason_unknown()
        if "memory" in reason:
            raise MemoryExhausted("z3", f"could not decide a query: {reason}")
        if "interrupted" in reason or "canceled" in reason:
            raise KeyboardInterrupt
    return got


def _apply_budget(mb) -> None:
    # The context first: z3 made to create one past its limit crashes.
    z3.main_ctx()
    z3.set_param("memory_max_size", mb or 0)   # 0: no limit


def _exhaustion(exc) -> str | None:
    if isinstance(exc, z3.Z3Exception) and "out of memory" in str(exc):
        return "z3"
    return None


on_memory_budget(_apply_budget)
recognise_exhaustion(_exhaustion)
