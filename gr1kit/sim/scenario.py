"""Scenario files (``"format": "gr1kit-scenario"``): a world for ``gr1kit simulate``.

A scenario names a task file (its path relative to the scenario) and holds
the world the task's robot runs in: the true floor plan (areas of free
space, obstacles, doors that open at given times), the robot's start pose
and speeds, the laser, the occupancy grid, the new-region sensor's classes
and what the other sensors read.  See ``docs/simulation.md``; the JSON
Schema is :data:`SCENARIO_SCHEMA` (also ``docs/schemas/scenario.schema.json``)::

    {"format": "gr1kit-scenario", "version": 1,
     "task": "example1_search_rescue.task.json", "steps": 40,
     "world": {"areas": [{"name": "hall", "polygon": [[0, 0], [6, 0], [6, 4], [0, 4]]}],
               "doors": [{"name": "d", "polygon": [...], "opens_at": 30}]},
     "robot": {"start": [1, 1], "heading": 0},
     "laser": {"noise": 0.01},
     "new_region_sensor": {"large": "dangerousNewRegion", "small": "safeNewRegion"},
     "events": [{"sensor": "person", "set": true, "in": "rubble", "after": 60}]}

Times are seconds of simulated time.  An event ``set`` latches a sensor's
value at a time (``at``) or when the robot, at a step's end, is in an area
(``in``, not before ``after``); an event ``sees`` makes a sensor read true
while an object is there (``from``, ``until``) and in view (within
``within`` metres, nothing solid between).
"""
from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass

from shapely.geometry import Point

from ..errors import InputError
from ..files import read_json
from ..formats.schemas import validate_document
from ..lang.model import var_name
from ..maps import make_region
from ..tasks import read_task
from .grid import GridParameters
from .laser import Laser
from .motion import Pose, Robot
from .sensor import MAXIMIZE
from .world import Area, Door, World

__all__ = ["SCENARIO_FORMAT", "SCENARIO_SCHEMA", "Scenario", "SensorEvent", "RegionSensor",
           "read_scenario", "scenario_from_document"]

SCENARIO_FORMAT = "gr1kit-scenario"

_NAME = {"type": "string", "pattern": "^[A-Za-z_][A-Za-z0-9_]*(-[A-Za-z0-9_]+)*$"}
_POINT = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
_POLYGON = {"type": "array", "items": _POINT, "minItems": 3}
_SHAPE = {"type": "object", "additionalProperties": False, "required": ["name", "polygon"],
          "properties": {"name": _NAME, "polygon": _POLYGON, "note": {"type": "string"}}}
_TIME = {"type": "number", "minimum": 0}
_PREFIX = {"type": "string", "pattern": "^[A-Za-z_][A-Za-z0-9_]*$"}
_POSITIVE = {"type": "number", "exclusiveMinimum": 0}

#: JSON Schema (2020-12) of a scenario file.
SCENARIO_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "$id": "https://gr1kit.invalid/schemas/scenario.schema.json",
    "title": "gr1kit scenario",
    "description": "A task and the world it is simulated in: floor plan, doors, robot,"
                   " laser, occupancy grid, new-region sensor and what the other sensors"
                   " read.",
    "type": "object",
    "required": ["format", "version", "task", "world", "robot", "new_region_sensor"],
    "additionalProperties": False,
    "properties": {
        "format": {"const": SCENARIO_FORMAT},
        "version": {"const": 1},
        "description": {"type": "string"},
        "task": {"type": "string", "minLength": 1,
                 "description": "The task file, relative to the scenario file."},
        "steps": {"type": "integer", "minimum": 1,
                  "description": "The run's default step bound."},
        "world": {
            "type": "object", "additionalProperties": False, "required": ["areas"],
            "properties": {
                "areas": {"type": "array", "items": _SHAPE, "minItems": 1,
                          "description": "Free space: the floor is their union."},
                "obstacles": {"type": "array", "items": _SHAPE,
                              "description": "Solid shapes on the floor."},
                "doors": {"type": "array", "items": {
                    "type": "object", "additionalProperties": False,
                    "required": ["name", "polygon", "opens_at"],
                    "properties": {"name": _NAME, "polygon": _POLYGON, "opens_at": _TIME,
                                   "note": {"type": "string"}}},
                          "description": "Solid until opens_at seconds, free after."},
            }},
        "robot": {
            "type": "object", "additionalProperties": False, "required": ["start"],
            "properties": {
                "diameter": {**_POSITIVE, "description": "D, metres: the task's robot.size"},
                "safety_factor": {"type": "number", "minimum": 1,
                                  "description": "s: the task's robot.safety_factor"},
                "start": _POINT,
                "heading": {"type": "number", "description": "degrees, 0 along +x"},
                "speed": {**_POSITIVE, "description": "metres per second (0.5)"},
                "turn_rate": {**_POSITIVE, "description": "degrees per second (90)"},
                "dwell": {**_POSITIVE, "description": "seconds a step that stays lasts (1)"},
            }},
        "laser": {
            "type": "object", "additionalProperties": False,
            "properties": {
                "fov": {"type": "number", "exclusiveMinimum": 0, "maximum": 360,
                        "description": "degrees (240)"},
                "step": {**_POSITIVE, "description": "degrees between beams (0.36)"},
                "range": {**_POSITIVE, "description": "metres (4)"},
                "rate": {**_POSITIVE, "description": "scans per second (10)"},
                "noise": {"type": "number", "minimum": 0,
                          "description": "range noise's standard deviation, metres (0)"},
            }},
        "grid": {
            "type": "object", "additionalProperties": False,
            "properties": {"cell": {**_POSITIVE, "description": "metres (0.1)"}}},
        "new_region_sensor": {
            "type": "object", "additionalProperties": False, "required": ["large", "small"],
            "properties": {
                "large": {**_NAME, "description": "the sensor a large region raises"},
                "small": {**_NAME, "description": "the sensor a small region raises"},
                "threshold": {**_POSITIVE,
                              "description": "large above this width or depth (2*s*D)"},
                "maximize": {"enum": list(MAXIMIZE)},
                "names": {"oneOf": [
                    _PREFIX,
                    {"type": "object", "additionalProperties": False,
                     "required": ["large", "small"],
                     "properties": {"large": _PREFIX, "small": _PREFIX}}],
                          "description": "regions are named this (per class, if an"
                                         " object) and a number (new)"},
                "defer_while": {"type": "array", "items": _NAME, "uniqueItems": True,
                                "description": "sensors while which no region is reported"},
            }},
        "sensors": {"type": "object", "additionalProperties": {"type": "boolean"},
                    "description": "Values at step 0 (every other sensor starts false)."},
        "events": {"type": "array", "items": {"oneOf": [
            {"type": "object", "additionalProperties": False,
             "required": ["sensor", "set", "at"],
             "properties": {"sensor": _NAME, "set": {"type": "boolean"}, "at": _TIME,
                            "note": {"type": "string"}}},
            {"type": "object", "additionalProperties": False,
             "required": ["sensor", "set", "in"],
             "properties": {"sensor": _NAME, "set": {"type": "boolean"}, "in": _NAME,
                            "after": _TIME, "note": {"type": "string"}}},
            {"type": "object", "additionalProperties": False,
             "required": ["sensor", "sees"],
             "properties": {
                 "sensor": _NAME, "from": _TIME, "until": _TIME, "note": {"type": "string"},
                 "sees": {"type": "object", "additionalProperties": False,
                          "required": ["at"],
                          "properties": {"at": _POINT, "within": _POSITIVE}}}},
        ]}},
    },
}


@dataclass(frozen=True)
class SensorEvent:
    """One item of the scenario's ``events`` (``index`` is its place).

    ``kind`` is ``"set"`` (latch ``value`` at time ``at``, or on being in
    area ``area`` not before ``after``) or ``"sees"`` (read true while the
    object at ``point`` is there, from ``start`` to ``until``, and within
    ``within`` metres in plain view).
    """

    index: int
    sensor: str
    kind: str
    value: bool = True
    at: float | None = None
    area: str | None = None
    after: float = 0.0
    point: tuple | None = None
    within: float = 3.0
    start: float = 0.0
    until: float | None = None


@dataclass(frozen=True)
class RegionSensor:
    """The new-region sensor's settings: the sensor variables a large and a
    small region raise, the size threshold, what the region maximises, the
    names it gives (a prefix per class, then a number), and the sensors
    while which it reports nothing."""

    large: str
    small: str
    threshold: float
    maximize: str = "area"
    names: tuple = (("large", "new"), ("small", "new"))
    defer_while: tuple = ()

    def prefix(self, kind: str) -> str:
        """Return the name prefix of a region of class ``kind``."""
        return dict(self.names)[kind]


@dataclass(frozen=True)
class Scenario:
    """A scenario file, read and checked against its task.

    Attributes
    ----------
    path, task_path : str
    loaded : LoadedTask
    steps : int or None
    world : World
    robot : Robot
    start : Pose
    laser : Laser
    grid : GridParameters
    sensor : RegionSensor
    initial : tuple of (str, bool)
        Every sensor variable's value at step 0.
    events : tuple of SensorEvent
    sha256 : str
        Of the scenario file's bytes.
    """

    path: str
    task_path: str
    loaded: object
    steps: int | None
    world: World
    robot: Robot
    start: Pose
    laser: Laser
    grid: GridParameters
    sensor: RegionSensor
    initial: tuple
    events: tuple
    sha256: str

    @property
    def min_width(self) -> float:
        return self.loaded.min_width


def read_scenario(path: str) -> Scenario:
    """Read the scenario file ``path`` and the task it names.

    Raises
    ------
    InputError
        One line naming the file and the JSON path: not JSON, not this
        schema, a bad polygon, a task that cannot be read, a sensor the
        task does not have, a known region that is not free in the world,
        a start pose outside the map, and the like.
    """
    doc = read_json(path)
    with open(path, "rb") as fh:
        sha = hashlib.sha256(fh.read()).hexdigest()
    return scenario_from_document(doc, path, sha)


def _polygon(item, where, path):
    try:
        r = make_region(item["name"], item["polygon"])
    except InputError as exc:
        raise InputError(f"{where}.polygon: {exc.message}", path) from None
    p = r.polygon
    if not p.is_valid or p.area <= 0 or not p.exterior.is_simple:
        raise InputError(f"{where}.polygon: not a simple polygon with an area", path)
    return p


def scenario_from_document(doc, path: str = "<scenario>", sha256: str = "") -> Scenario:
    """Check an already decoded scenario document (:func:`read_scenario`)."""
    validate_document(doc, SCENARIO_SCHEMA, path, one_of="expected a gr1kit-scenario object")
    task_path = os.path.join(os.path.dirname(path), doc["task"])
    try:
        loaded = read_task(task_path)
    except InputError as exc:
        raise InputError(f"$.task: {exc}", path) from None
    task = loaded.compiled
    m = loaded.map
    if set(task.topology.locations) != set(m.names):
        raise InputError("$.task: the task's locations are not its map's regions (a"
                         " locative phrase such as 'near r1'); the simulator drives"
                         " between map regions", path)
    world = _world(doc["world"], path)
    robot, start = _robot(doc["robot"], loaded, m, world, path)
    lz = doc.get("laser", {})
    laser = Laser(fov=float(lz.get("fov", 240.0)), step=float(lz.get("step", 0.36)),
                  range=float(lz.get("range", 4.0)), rate=float(lz.get("rate", 10.0)),
                  noise=float(lz.get("noise", 0.0)))
    if laser.range <= loaded.min_width:
        raise InputError(f"$.laser.range: {laser.range:g} m does not exceed s*D ="
                         f" {loaded.min_width:g} m (Sec. III: the sensor must see a whole"
                         " region's width)", path)
    grid = GridParameters(cell=float(doc.get("grid", {}).get("cell", 0.1)))
    if grid.cell * 2 > loaded.min_width:
        raise InputError(f"$.grid.cell: {grid.cell:g} m is too coarse for s*D ="
                         f" {loaded.min_width:g} m (at most half of it)", path)
    _check_grid_size(world, grid.cell, path)
    sensors = {var_name(s): s for s in task.vocabulary.sensors}

    def sensor(word, where):
        v = var_name(word)
        if v not in sensors:
            known = ", ".join(task.vocabulary.sensors) or "none"
            raise InputError(f"{where}: {word!r} is not a sensor of the task (sensors:"
                             f" {known})", path)
        return v

    rs = doc["new_region_sensor"]
    triggers = {var_name(t.sensor) for t in task.resynthesis_triggers}
    large = sensor(rs["large"], "$.new_region_sensor.large")
    small = sensor(rs["small"], "$.new_region_sensor.small")
    for key, v in (("large", large), ("small", small)):
        if v not in triggers:
            raise InputError(f"$.new_region_sensor.{key}: {rs[key]!r} triggers no"
                             " re-synthesis in the task ('If you are sensing"
                             f" {rs[key]} then do re-synthesize ...')", path)
    region_sensor = RegionSensor(
        large=large, small=small,
        threshold=float(rs.get("threshold", 2.0 * loaded.min_width)),
        maximize=rs.get("maximize", "area"), names=_names(rs.get("names", "new")),
        defer_while=tuple(sensor(w, f"$.new_region_sensor.defer_while[{k}]")
                          for k, w in enumerate(rs.get("defer_while", ()))))
    initial = {v: False for v in sensors}
    for word, value in (doc.get("sensors") or {}).items():
        initial[sensor(word, f"$.sensors.{word}")] = value
    events = _events(doc.get("events", ()), sensor, {large, small}, world, path)
    steps = doc.get("steps")
    return Scenario(path, task_path, loaded, steps, world, robot, start, laser, grid,
                    region_sensor, tuple(sorted(initial.items())), events, sha256)


def _names(names) -> tuple:
    if isinstance(names, str):
        return (("large", names), ("small", names))
    return (("large", names["large"]), ("small", names["small"]))



#: The most cells the occupancy grid may have (float32 log-odds: 200 MB).
MAX_GRID_CELLS = 50_000_000


def _check_grid_size(world, cell, path):
    """The occupancy grid over ``world`` at ``cell`` metres fits in memory."""
    minx, miny, maxx, maxy = world.bounds
    pad = 4 * cell       # the simulator pads the floor by two cells a side
    cells = ((maxx - minx + pad) / cell + 1) * ((maxy - miny + pad) / cell + 1)
    if not math.isfinite(cells) or cells > MAX_GRID_CELLS:
        raise InputError(f"$.grid.cell: a grid of {cell:g} m cells over the world"
                         f" ({maxx - minx:g} m by {maxy - miny:g} m) has more than"
                         f" {MAX_GRID_CELLS:,} cells; give a larger cell or a smaller"
                         " world", path)

def _world(w, path) -> World:
    names = set()

    def named(item, where):
        if item["name"] in names:
            raise InputError(f"{where}.name: {item['name']!r} is used twice", path)
        names.add(item["name"])
        return item["name"]

    areas = tuple(Area(named(a, f"$.world.areas[{k}]"), _polygon(a, f"$.world.areas[{k}]",
                                                                   path))
                  for k, a in enumerate(w["areas"]))
    obstacles = tuple(Area(named(a, f"$.world.obstacles[{k}]"),
                           _polygon(a, f"$.world.obstacles[{k}]", path))
                      for k, a in enumerate(w.get("obstacles", ())))
    doors = tuple(Door(named(d, f"$.world.doors[{k}]"), _polygon(d, f"$.world.doors[{k}]",
                                                                   path),
                       float(d["opens_at"]))
                  for k, d in enumerate(w.get("doors", ())))
    return World(areas, obstacles, doors)


def _robot(r, loaded, m, world, path):
    for key, have in (("diameter", loaded.robot_size), ("safety_factor", loaded.safety_factor)):
        if key in r and abs(float(r[key]) - have) > 1e-12:
            raise InputError(f"$.robot.{key}: {r[key]:g} is not the task's {have:g}; give"
                             " the task's value or leave it out", path)
    robot = Robot(diameter=loaded.robot_size, speed=float(r.get("speed", 0.5)),
                  turn_rate=math.radians(float(r.get("turn_rate", 90.0))),
                  dwell=float(r.get("dwell", 1.0)))
    free = world.free_space(0.0)
    for region in m.regions:
        outside = region.polygon.difference(free).area
        if outside > 1e-9 * max(1.0, region.polygon.area):
            raise InputError(f"$.world: region {region.name!r} of the task's map is not"
                             f" free space in the world ({outside:.3g} m² of it is wall, an"
                             " obstacle or a closed door); the known map must be free"
                             " (Definition 2)", path)
    x, y = map(float, r["start"])
    disc = Point(x, y).buffer(robot.radius)
    holder = [g for g in m.regions if g.polygon.buffer(1e-9).covers(disc)]
    if not holder:
        raise InputError(f"$.robot.start: the robot (diameter {robot.diameter:g}) at"
                         f" [{x:g}, {y:g}] is not wholly inside a region of the task's map",
                         path)
    start_region = loaded.compiled.options.initial_region
    if start_region is not None and holder[0].name != start_region:
        raise InputError(f"$.robot.start: [{x:g}, {y:g}] is in {holder[0].name!r}, but the"
                         f" task starts in {start_region!r}", path)
    return robot, Pose(x, y, math.radians(float(r.get("heading", 0.0))))


def _events(items, sensor, region_sensors, world, path) -> tuple:
    areas = {a.name for a in world.areas}
    out = []
    kinds = {}
    for k, item in enumerate(items):
        where = f"$.events[{k}]"
        v = sensor(item["sensor"], f"{where}.sensor")
        if v in region_sensors:
            raise InputError(f"{where}.sensor: {item['sensor']!r} is the new-region"
                             " sensor's; the grid decides what it reads", path)
        kind = "sees" if "sees" in item else "set"
        if kinds.setdefault(v, kind) != kind:
            raise InputError(f"{where}: {item['sensor']!r} is both set and seen; give it"
                             " events of one kind", path)
        if kind == "sees":
            until = item.get("until")
            if until is not None and until < item.get("from", 0.0):
                raise InputError(f"{where}.until: {until:g} is before from"
                                 f" {item.get('from', 0.0):g}", path)
            s = item["sees"]
            out.append(SensorEvent(k, v, "sees", point=tuple(map(float, s["at"])),
                                   within=float(s.get("within", 3.0)),
                                   start=float(item.get("from", 0.0)),
                                   until=None if until is None else float(until)))
        elif "at" in item:
            out.append(SensorEvent(k, v, "set", value=item["set"], at=float(item["at"])))
        else:
            if item["in"] not in areas:
                known = ", ".join(sorted(areas))
                raise InputError(f"{where}.in: no area {item['in']!r} in the world (areas:"
                                 f" {known})", path)
            out.append(SensorEvent(k, v, "set", value=item["set"], area=item["in"],
                                   after=float(item.get("after", 0.0))))
    return tuple(out)
