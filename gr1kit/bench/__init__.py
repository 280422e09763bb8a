"""Batch runs over random map expansions (``gr1kit bench expansions``).

A seeded generator of floor plans (:mod:`.floorplan`), known maps and the
order their hidden regions are found in (:mod:`.expansion`, Definition 6),
task templates with their re-synthesis sentences (:mod:`.templates`), the
task and events files of one instance (:mod:`.instance`), and the runner
that takes every map through the explorer, serially, on a process pool or
on Dask, into a table and plots (:mod:`.runner`, :mod:`.table`,
:mod:`.plots`).  See ``docs/bench.md``.
"""
from .columns import (COLUMNS, MANAGER_COLUMNS, PHASES, RESULT_COLUMNS, RUN_KINDS,
                      TIMING_COLUMNS)
from .expansion import (Expansion, Reveal, expansion_error, expansion_maps, grow_known,
                        is_expansion, random_expansion, reveal_order)
from .floorplan import HALL, ROOM, FloorPlan, floor_plan
from .instance import ROBOT, Instance, make_instance, write_instance
from .runner import (BenchOptions, BenchResult, MapJob, RunStopped, StopAfterFinds,
                     explore_instance, map_jobs, read_records, run_bench, run_map)
from .table import read_table, write_table
from .templates import TARGET, TEMPLATES, Template, resynthesis_sentences, template

__all__ = ["FloorPlan", "floor_plan", "HALL", "ROOM",
           "Expansion", "Reveal", "random_expansion", "grow_known", "reveal_order",
           "is_expansion", "expansion_error", "expansion_maps",
           "Template", "TEMPLATES", "TARGET", "template", "resynthesis_sentences",
           "Instance", "make_instance", "write_instance", "ROBOT",
           "BenchOptions", "BenchResult", "MapJob", "map_jobs", "run_map", "run_bench",
           "read_records", "read_table", "write_table", "StopAfterFinds", "RunStopped",
           "explore_instance",
           "COLUMNS", "RESULT_COLUMNS", "MANAGER_COLUMNS", "TIMING_COLUMNS", "RUN_KINDS", "PHASES"]
