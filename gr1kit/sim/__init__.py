"""Simulation: the paper's Section VI experiment without a robot.

A scenario (:mod:`.scenario`) holds a task and a world: the true floor
plan with doors that open (:mod:`.world`), a laser ray-cast against its
walls (:mod:`.laser`), an occupancy grid of log-odds cells (:mod:`.grid`),
the new-region sensor of Section VI-A on that grid (:mod:`.sensor`), and a
disc robot driven from region to region (:mod:`.motion`).
:class:`SimBinding` is that robot as the explorer sees it; :func:`simulate`
runs a scenario through the explorer and adds Fig.-4-like pictures
(:mod:`.figures`) and a self-contained replay page (:mod:`.replay`).  See
``docs/simulation.md``.
"""
from .binding import SimBinding
from .grid import FREE, OCCUPIED, UNKNOWN, GridParameters, OccupancyGrid
from .laser import Laser, Scan, cast
from .motion import Drive, Pose, Robot, plan, target_point
from .scenario import (SCENARIO_FORMAT, SCENARIO_SCHEMA, RegionSensor, Scenario, SensorEvent,
                       read_scenario, scenario_from_document)
from .sensor import Candidate, Line, find_regions
from .simulation import SIMULATION_FORMAT, SimResult, simulate
from .world import Area, Door, World

__all__ = ["simulate", "SimResult", "SimBinding", "read_scenario", "scenario_from_document",
           "Scenario", "SensorEvent", "RegionSensor", "SCENARIO_FORMAT", "SCENARIO_SCHEMA",
           "SIMULATION_FORMAT", "World", "Area", "Door", "Laser", "Scan", "cast",
           "OccupancyGrid", "GridParameters", "FREE", "OCCUPIED", "UNKNOWN", "find_regions",
           "Candidate", "Line", "Robot", "Pose", "Drive", "plan", "target_point"]
