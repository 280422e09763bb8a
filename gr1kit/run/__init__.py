"""The explorer: run a controller on a partly known map, re-synthesize as
regions are found, certify every new controller and the task's history
(paper Section V, Algorithms 1 and 2).

:func:`explore` runs a task against an events file into a run directory
(:mod:`.record`); :class:`Binding` is the protocol a robot or simulator
implements (:mod:`.binding`); :class:`ScriptedBinding` plays an events
file (:mod:`.events`).  See ``docs/running.md``.
"""
from .binding import Binding, Reading, ScriptedBinding
from .events import EVENTS_FORMAT, EVENTS_SCHEMA, Discovery, Script, read_events
from .explorer import (AssumptionBroken, CertificationFailed, Explorer, RunOptions,
                       RunResult, explore)

__all__ = ["explore", "Explorer", "RunOptions", "RunResult", "Binding", "Reading",
           "ScriptedBinding", "Script", "Discovery", "read_events", "EVENTS_FORMAT",
           "EVENTS_SCHEMA", "CertificationFailed", "AssumptionBroken"]
