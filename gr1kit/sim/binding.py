"""The simulated robot as the explorer sees it (:class:`gr1kit.run.Binding`).

One explorer step is one drive: :meth:`SimBinding.move` drives the robot
to the commanded region at the laser's rate, a scan and a grid update at
every tick, and returns on arrival (a step that stays in its region lasts
the robot's ``dwell``).  :meth:`SimBinding.sense` then reads the sensors
where the robot stopped: the scenario's events, and the new-region sensor
(:func:`gr1kit.sim.sensor.find_regions`) on the grid so far.

The binding keeps its own copy of the map the robot knows; it hears of each
re-synthesis as an observer of the run (``explore(..., observer=binding)``,
:meth:`resynthesis`): a region added joins its map, a region the explorer
did not add (refused, or making the task unrealizable) is not reported
again.  Everything it records for the pictures and the replay page is in
:attr:`SimBinding.log`; :meth:`snapshot` and :meth:`restore` carry all of
it across a checkpoint.
"""
from __future__ import annotations

import base64
import json
import math
from dataclasses import replace

import numpy as np
from shapely.geometry import Point, Polygon

from ..errors import InputError
from ..maps import make_region
from ..run import Discovery, Reading
from .grid import OccupancyGrid
from .motion import Drive, Pose, plan, target_point
from .sensor import find_regions

__all__ = ["SimBinding"]

#: Every how many beams a scan is kept for the replay page.
_REPLAY_BEAMS = 6


def _pack(a: np.ndarray) -> dict:
    a = np.ascontiguousarray(a)
    return {"dtype": str(a.dtype), "shape": list(a.shape),
            "data": base64.b64encode(a.tobytes()).decode("ascii")}


def _unpack(d: dict) -> np.ndarray:
    return np.frombuffer(base64.b64decode(d["data"]),
                         dtype=d["dtype"]).reshape(d["shape"]).copy()


class SimBinding:
    """A :class:`~gr1kit.run.Binding` driving a simulated robot in a scenario.

    Parameters
    ----------
    scenario : Scenario
    seed : int
        Seeds the laser's noise.

    Attributes
    ----------
    log : dict
        ``ticks`` (one row per tick: time, x, y, heading, step), ``steps``
        (per step: when and where the sensors were read, their values, the
        region found, the actions, the drive), ``grid`` (per step, the cells
        whose state changed), ``scans`` (per step, the last scan's end
        points, thinned), ``frames`` (at each region found: the grid, the
        robot, the region and the lines scanned, what became of it).
    """

    def __init__(self, scenario, seed: int = 0):
        self.scenario = scenario
        self.world = scenario.world
        self.laser = scenario.laser
        self.robot = scenario.robot
        self.min_width = scenario.min_width
        bounds = self.world.bounds
        pad = 2 * scenario.grid.cell
        self.grid = OccupancyGrid((bounds[0] - pad, bounds[1] - pad, bounds[2] + pad,
                                   bounds[3] + pad), scenario.grid)
        self.rng = np.random.default_rng(seed)
        self.seed = seed
        self.map = scenario.loaded.map
        self.added = []                  # (name, ring) of the regions the explorer added
        self.pose = scenario.start
        self.t = 0.0
        self.latched = dict(scenario.initial)
        self.fired = set()
        self.pending = {}                # new-region sensor -> True until reset
        self.rejected = []               # rings of regions reported but not added
        self.awaiting = None             # the region reported, until the explorer decides
        self.actions = {}
        self._grid_states = self.grid.states()
        self.log = {"ticks": [], "steps": [], "grid": [], "scans": [], "frames": []}
        self._last_scan = None

    # -- the Binding protocol ---------------------------------------------
    def start(self) -> dict:
        self._scan(step=0)
        return self._values(0, None)

    def sense(self, step: int, region: str) -> Reading:
        where = self.region_of(self.pose)
        if where != region:
            raise RuntimeError(f"step {step}: the robot is in {where}, not {region}")
        for e in self.scenario.events:
            if e.kind == "set" and e.index not in self.fired and self.t >= e.after:
                due = (e.at is not None and self.t >= e.at) or \
                      (e.area is not None and self.world.area_at((self.pose.x, self.pose.y))
                       == e.area)
                if due:
                    self.fired.add(e.index)
                    self.latched[e.sensor] = e.value
        values = self._values(step, region)
        found = None
        deferred = any(values.get(v) for v in self.scenario.sensor.defer_while)
        if not self.pending and not deferred:
            found = self._look(step, region)
            if found is not None:
                values[found.sensor] = True
        self.log["steps"].append({"step": step, "t": round(self.t, 3), "region": region,
                                  "values": dict(values),
                                  "found": None if found is None else found.region.name})
        return Reading(values, found)

    def act(self, step: int, actions: dict) -> None:
        self.actions = dict(actions)
        if self.log["steps"] and self.log["steps"][-1]["step"] == step:
            self.log["steps"][-1]["actions"] = dict(actions)
        else:
            self.log["steps"].append({"step": step, "t": round(self.t, 3),
                                      "region": self.region_of(self.pose),
                                      "values": None, "found": None,
                                      "actions": dict(actions)})

    def move(self, step: int, region: str) -> None:
        here = self.region_of(self.pose)
        rec = self.log["steps"][-1] if self.log["steps"] else {}
        rec.update({"to": region, "left": round(self.t, 3)})
        if step == 0 and not self.log["ticks"]:
            if here != region:
                raise InputError(f"$.robot.start: the robot starts in {here}, but the"
                                 f" controller starts in {region}", self.scenario.path)
            self._tick(step)
            rec["arrived"] = round(self.t, 3)
            self._end_step()
            return
        dt = 1.0 / self.laser.rate
        if region == here:
            for _ in range(max(1, int(round(self.robot.dwell * self.laser.rate)))):
                self.t += dt
                self._tick(step)
        else:
            a, b = self.map.region(here).polygon, self.map.region(region).polygon
            goal = target_point(b, self.robot.radius)
            try:
                path = plan(a, b, (self.pose.x, self.pose.y), goal, self.robot.radius)
            except InputError as exc:
                raise InputError(f"step {step}, from {here} to {region}: {exc.message}",
                                 self.scenario.path) from None
            drive = Drive(self.robot, self.pose, path)
            while not drive.arrived:
                self.pose = drive.tick(dt)
                self.t += dt
                self._tick(step)
        rec["arrived"] = round(self.t, 3)
        self._end_step()

    def reset(self, sensor: str) -> None:
        self.pending.pop(sensor, None)

    def clock(self) -> float:
        return self.t

    # -- the run's observer ------------------------------------------------
    def resynthesis(self, entry: dict) -> None:
        """Hear of a re-synthesis: a region added joins the map the robot
        knows; one that made the task unrealizable is not reported again."""
        ring = [tuple(p) for p in entry["polygon"]]
        if entry.get("realizable"):
            region = make_region(entry["region"], ring)
            self.map = replace(self.map, regions=self.map.regions + (region,))
            self.added.append((entry["region"], [list(p) for p in ring]))
            fate = "added"
        else:
            self.rejected.append([list(p) for p in ring])
            fate = "unrealizable"
        if self.awaiting is not None and self.awaiting == entry["region"]:
            self.awaiting = None
        for f in self.log["frames"]:
            if f["region"] == entry["region"] and f["fate"] is None:
                f["fate"] = fate
                f["controller"] = entry.get("new_controller")
                f["seconds"] = entry.get("seconds", {}).get("total")

    # -- checkpoints -------------------------------------------------------
    def snapshot(self) -> dict:
        """Return the binding's state as JSON (the log as one compact JSON
        string: the explorer writes checkpoints indented, a line per list item)."""
        log = dict(self.log)
        log["ticks"] = _pack(np.asarray(self.log["ticks"], dtype=np.float64).reshape(-1, 5))
        log["frames"] = [{**f, "states": _pack(f["states"])} for f in self.log["frames"]]
        return {"scenario_sha256": self.scenario.sha256, "seed": self.seed, "t": self.t,
                "pose": [self.pose.x, self.pose.y, self.pose.heading],
                "logodds": _pack(self.grid.logodds), "rng": self.rng.bit_generator.state,
                "latched": self.latched, "fired": sorted(self.fired),
                "pending": self.pending, "rejected": self.rejected,
                "awaiting": self.awaiting, "added": self.added, "actions": self.actions,
                "log": json.dumps(log, separators=(",", ":"))}

    def restore(self, snap: dict) -> None:
        """Go back to a :meth:`snapshot`.

        Raises
        ------
        InputError
            The scenario file changed since the snapshot.
        """
        if snap["scenario_sha256"] != self.scenario.sha256:
            raise InputError("--resume: scenario file changed since the run started",
                             self.scenario.path)
        self.seed = snap["seed"]
        self.t = snap["t"]
        self.pose = Pose(*snap["pose"])
        self.grid.logodds = _unpack(snap["logodds"])
        self._grid_states = self.grid.states()
        self.rng = np.random.default_rng()
        self.rng.bit_generator.state = snap["rng"]
        self.latched = dict(snap["latched"])
        self.fired = set(snap["fired"])
        self.pending = dict(snap["pending"])
        self.rejected = [list(r) for r in snap["rejected"]]
        self.awaiting = snap["awaiting"]
        self.actions = dict(snap["actions"])
        self.added = [(n, r) for n, r in snap["added"]]
        base = self.scenario.loaded.map
        self.map = replace(base, regions=base.regions + tuple(
            make_region(n, r) for n, r in self.added))
        log = json.loads(snap["log"])
        log["ticks"] = _unpack(log["ticks"]).tolist()
        log["frames"] = [{**f, "states": _unpack(f["states"])} for f in log["frames"]]
        self.log = log
        self._last_scan = None

    # -- the world ---------------------------------------------------------
    def region_of(self, pose) -> str | None:
        """Return the region of the known map that holds the robot's centre."""
        p = Point(pose.x, pose.y)
        for r in self.map.regions:
            if r.polygon.covers(p):
                return r.name
        return None

    def _values(self, step, region) -> dict:
        values = dict(self.latched)
        seen = {}
        for e in self.scenario.events:
            if e.kind == "sees":
                there = self.t >= e.start and (e.until is None or self.t <= e.until)
                near = math.dist((self.pose.x, self.pose.y), e.point) <= e.within
                if there and near and self.world.sees((self.pose.x, self.pose.y), e.point,
                                                      self.t):
                    seen[e.sensor] = True
                else:
                    seen.setdefault(e.sensor, False)
        values.update(seen)
        values.update(self.pending)
        return values

    def _tick(self, step: int) -> None:
        self._scan(step)
        p = self.pose
        self.log["ticks"].append([round(self.t, 4), p.x, p.y, p.heading, step])

    def _scan(self, step: int) -> None:
        segs = self.world.segments(self.t)
        scan = self.laser.scan(segs, self.pose.x, self.pose.y, self.pose.heading, self.rng)
        self.grid.update(scan, self.laser.error_bound)
        self._last_scan = scan

    def _end_step(self) -> None:
        states = self.grid.states()
        changed = np.flatnonzero(states.ravel() != self._grid_states.ravel())
        self.log["grid"].append({"cells": changed.tolist(),
                                 "states": states.ravel()[changed].tolist()})
        self._grid_states = states
        s = self._last_scan
        if s is not None:
            ends = s.endpoints()[::_REPLAY_BEAMS]
            self.log["scans"].append([[round(float(x), 2), round(float(y), 2)]
                                      for x, y in ends])
        else:
            self.log["scans"].append([])

    def _look(self, step: int, region: str):
        """Run the new-region sensor; report the best region not reported before."""
        sc = self.scenario.sensor
        if self.awaiting is not None:
            # The explorer neither added nor failed it: it was refused.
            self._fate(self.awaiting, "refused")
            self.rejected.append(self._frame_ring(self.awaiting))
            self.awaiting = None
        # Checked under a placeholder name: the class, hence the name, comes after.
        cands = find_regions(self.grid, self.map, region, self.min_width, sc.threshold,
                             sc.maximize, max_depth=self.laser.range, name="_found")
        for c in cands:
            if any(_mostly_inside(c.polygon, r) for r in self.rejected):
                continue
            name = self._next_name(sc.prefix(c.kind))
            sensor = sc.large if c.kind == "large" else sc.small
            ring = [[float(x), float(y)] for x, y in list(c.polygon.exterior.coords)[:-1]]
            self.pending[sensor] = True
            self.awaiting = name
            self.log["frames"].append({
                "step": step, "t": round(self.t, 3), "tick": len(self.log["ticks"]) - 1,
                "region": name, "from": region, "sensor": sensor, "kind": c.kind,
                "width": round(c.width, 3), "depth": round(c.depth, 3), "polygon": ring,
                "edge": [list(p) for p in c.edge],
                "lines": [[ln.start, ln.end, ln.depth] for ln in c.lines],
                "states": self.grid.states(), "fate": None, "controller": None,
                "seconds": None})
            return Discovery(sensor, make_region(name, ring), c.details())
        return None

    def _next_name(self, prefix: str) -> str:
        """``prefix`` and the first number no region (known or reported) has."""
        taken = set(self.map.names) | {f["region"] for f in self.log["frames"]}
        k = 1
        while f"{prefix}{k}" in taken:
            k += 1
        return f"{prefix}{k}"

    def _fate(self, name, fate) -> None:
        for f in self.log["frames"]:
            if f["region"] == name and f["fate"] is None:
                f["fate"] = fate

    def _frame_ring(self, name) -> list:
        for f in reversed(self.log["frames"]):
            if f["region"] == name:
                return f["polygon"]
        return []


def _mostly_inside(poly, ring) -> bool:
    """Whether most of ``poly`` lies in the polygon ``ring`` (a region seen
    again, a little larger or smaller, as the grid fills in)."""
    if len(ring) < 3:
        return False
    other = Polygon(ring)
    return poly.intersection(other).area >= 0.5 * min(poly.area, other.area)
