"""The columns of the batch's table: one row per expansion step.

A row says which step of which map it is (the map, its seed and template,
the region found, from where, into which group), what came of it (found
at all, refused, realizable, verified by z3, its history certified, the
new controller's goals and states, BDD sizes), and the explorer's seconds
by phase for each run kind.  :data:`RESULT_COLUMNS` are the same for the
same seed on any machine, serial, pooled or on Dask; the
:data:`MANAGER_COLUMNS` and :data:`TIMING_COLUMNS` are measurements.
"""
from __future__ import annotations

__all__ = ["RUN_KINDS", "PHASES", "RESULT_COLUMNS", "MANAGER_COLUMNS", "TIMING_COLUMNS",
           "COLUMNS"]

#: The explorer runs of each map: re-synthesis with and without reuse.
RUN_KINDS = ("incremental", "scratch")

#: The explorer's phases of a re-synthesis (``summary.json``'s ``seconds``).
PHASES = ("map", "compile", "encode", "fixpoint", "strategy", "explicit", "verify",
          "certify", "total")

#: The columns that describe the step, its outcome and its BDDs, in order,
#: with their types.
_STEP_COLUMNS = (
    ("map", "int"), ("seed", "int"), ("template", "str"), ("order", "str"),
    ("map_regions", "int"), ("known", "int"), ("step", "int"), ("regions", "int"),
    ("region", "str"), ("kind", "str"), ("group", "str"), ("sensor", "str"),
    ("site", "str"), ("found", "bool"), ("run_step", "int"), ("refused", "str"),
    ("realizable", "bool"), ("verified", "bool"), ("certified", "bool"),
    ("goals", "int"), ("new_goals", "int"), ("strategy_states", "int"),
    ("bdd_nodes", "int"), ("bdd_peak_nodes", "int"), ("winning_nodes", "int"),
    ("strategy_nodes", "int"), ("runs_agree", "bool"),
)

#: The CUDD manager's nodes at the end of the step's solve from scratch and
#: its peak: counts of all the process holds at that moment, not only of the
#: game's BDDs, so they can differ between runs of the same seed.  (They do
#: now and then on a Dask worker, whose profiler samples the running task's
#: frames and so can keep a few BDDs alive a moment longer; the shared sizes
#: of Z and of the strategy, ``winning_nodes`` and ``strategy_nodes``, do not.)
MANAGER_COLUMNS = (("bdd_nodes", "int"), ("bdd_peak_nodes", "int"))

#: The columns that describe the step and its outcome: the same for the same
#: seed, serial, pooled or on Dask.
RESULT_COLUMNS = tuple(c for c in _STEP_COLUMNS if c not in MANAGER_COLUMNS)

#: Seconds by phase, per run kind: ``incremental_verify_s``, ...
TIMING_COLUMNS = tuple((f"{kind}_{phase}_s", "float") for kind in RUN_KINDS
                       for phase in PHASES)

#: Every column of the table, in order.
COLUMNS = _STEP_COLUMNS + TIMING_COLUMNS
