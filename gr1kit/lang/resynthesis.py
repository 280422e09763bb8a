"""Rewriting a compiled task for re-synthesis (paper Algorithms 1 and 2).

:func:`recompile` compiles a task's text again with a grown map (the
motion constraints regenerated), re-expanded groups, the state at the
break as the initial condition and a goal order; :func:`order_goals` is
Algorithm 2's order.  The explorer (:mod:`gr1kit.run`) calls both.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Mapping, Sequence

from ..errors import SpecSemanticError
from .compiler import _hint, compile_program
from .model import EXPLORATION_ORDERS, CompiledTask, InitialState, Topology

__all__ = ["recompile", "order_goals", "reorder_goals"]


def reorder_goals(task: CompiledTask, goal_order) -> CompiledTask:
    """``task`` with its system goals in ``goal_order`` (ids; goals not
    listed follow in their order).

    Raises
    ------
    SpecSemanticError
        An id that names no system goal.
    """
    goals = list(task.spec.sys_liveness)
    by_id = {c.id: c for c in goals}
    for g in goal_order:
        if g not in by_id:
            raise SpecSemanticError(f"goal order names unknown goal {g!r}"
                                    + _hint(g, by_id), task.spec.name)
    listed = [by_id[g] for g in dict.fromkeys(goal_order)]
    rest = [c for c in goals if c.id not in set(goal_order)]
    spec = task.spec.with_parts(sys_liveness=listed + rest)
    return replace(task, spec=spec, goal_order=tuple(dict.fromkeys(goal_order)))


def recompile(task: CompiledTask, *, topology: Topology | None = None,
              groups: Mapping | None = None, initial_state: InitialState | None = None,
              goal_order: Sequence[str] | None = None) -> CompiledTask:
    """Compile ``task``'s text again with a new map, groups, state or goal order.

    This is the re-synthesis step of the paper (Algorithm 1, lines 4-7):
    groups are re-expanded, motion constraints regenerated from
    ``topology``, the initial condition replaced by ``initial_state`` and
    the goals put in ``goal_order``.  What is not given is kept: the
    topology, the groups given before (a group given here replaces the
    same group given before), the initial state and the goal order of the
    task being recompiled.

    Raises
    ------
    SpecSemanticError
        As :func:`~gr1kit.lang.compile_program`; a goal order naming a goal
        the recompiled task does not have.
    """
    g = dict(task.group_overrides)
    if groups is not None:
        g.update(groups)
    state = initial_state if initial_state is not None else task.initial_state
    order = goal_order if goal_order is not None else task.goal_order
    return compile_program(task.program, task.vocabulary, topology or task.topology,
                           task.options, groups=g or None, initial_state=state,
                           goal_order=order)


def order_goals(goals: Sequence[str], goal_number: int, new: Sequence[str],
                order: str = "dfs") -> tuple:
    """Order goal ids after a new region is found (paper Algorithm 2).

    Parameters
    ----------
    goals : sequence of str
        The goal ids in the order the controller pursued them.
    goal_number : int
        The goal the controller was heading to at the break (``gamma_r(q)``,
        Alg. 1 l. 6): goals before it are complete (Alg. 2 l. 1), the rest
        incomplete (l. 2).
    new : sequence of str
        The ids of the new goals: the liveness of the re-expanded group
        sentences that mention the new region (l. 3-5).  An id in ``new``
        counts as new even when ``goals`` lists it too.
    order : {"dfs", "bfs"}
        Depth first puts the new goals first (l. 6-8); breadth first after
        the incomplete ones (l. 9-11).  Completed goals go last either way.

    Returns
    -------
    tuple of str
        Every id of ``goals`` and ``new``, each once.

    Raises
    ------
    ValueError
        An unknown order, or a goal number outside ``0..len(goals)``.

    Examples
    --------
    Example 1 of the paper: the robot found danger1 when heading to r3
    (goal 1), having visited r2 (goal 0):

    >>> order_goals(["r2", "r3", "guide"], 1, ["danger1"], "dfs")
    ('danger1', 'r3', 'guide', 'r2')
    >>> order_goals(["r2", "r3", "guide"], 1, ["danger1"], "bfs")
    ('r3', 'guide', 'danger1', 'r2')
    """
    if order not in EXPLORATION_ORDERS:
        raise ValueError(f"unknown exploration order {order!r}; choose one of"
                         f" {', '.join(EXPLORATION_ORDERS)}")
    if not 0 <= goal_number <= len(goals):
        raise ValueError(f"goal number {goal_number} is outside 0..{len(goals)}")
    fresh = list(dict.fromkeys(new))
    comp = [g for g in goals[:goal_number] if g not in fresh]
    incomp = [g for g in goals[goal_number:] if g not in fresh]
    if order == "dfs":
        return tuple(fresh + incomp + comp)
    return tuple(incomp + fresh + comp)
