"""The columns of the batch's table: one row per expansion step.

A row says which step of which map it is (the map, its seed and template,
the region found, from where, into which group), what came of it (found
at all, refused, realizable, verified by z3, its history certified, the
new controller's goals and states, BDD sizes), and the explorer's seconds
by phase for each run kind.  :data:`RESULT_COLUMNS` are the same for the
same seed on any machine, serial, pooled or on Dask; the
:data:`TIMING_COLUMNS` are measurements.
"""
from __future__ import annotations

__all__ = ["RUN_KINDS", "PHASES", "RESULT_COLUMNS", "TIMING_COLUMNS", "COLUMNS"]

#: The explorer runs of each map: re-synthesis with and without reuse.
RUN_KINDS = ("incremental", "scratch")

#: The explorer's phases of a re-synthesis (``summary.json``'s ``seconds``).
PHASES = ("map", "compile", "encode", "fixpoint", "strategy", "explicit", "verify",
          "certify", "total")

#: The columns that describe the step and its outcome, with their types.
RESULT_COLUMNS = (
    ("map", "int"), ("seed", "int"), ("template", "str"), ("order", "str"),
    ("map_regions", "int"), ("known", "int"), ("step", "int"), ("regions", "int"),
    ("region", "str"), ("kind", "str"), ("group", "str"), ("sensor", "str"),
    ("site", "str"), ("found", "bool"), ("run_step", "int"), ("refused", "str"),
    ("realizable", "bool"), ("verified", "bool"), ("certified", "bool"),
    ("goals", "int"), ("new_goals", "int"), ("strategy_states", "int"),
    ("bdd_nodes", "int"), ("bdd_peak_nodes", "int"), ("winning_nodes", "int"),
    ("strategy_nodes", "int"), ("runs_agree", "bool"),
)

#: Seconds by phase, per run kind: ``incremental_verify_s``, ...
TIMING_COLUMNS = tuple((f"{kind}_{phase}_s", "float") for kind in RUN_KINDS
                       for phase in PHASES)

#: Every column of the table, in order.
COLUMNS = RESULT_COLUMNS + TIMING_COLUMNS
