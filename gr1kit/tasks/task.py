"""gr1kit task files (``"format": "gr1kit-task"``): map + English -> GR(1).

A task file names a map (a path or an inline map document), the robot's
size ``D`` and safety factor ``s``, the sensors, actions and custom
propositions, the structured-English text and options.  See
``docs/task-format.md``; the JSON Schema is :data:`TASK_SCHEMA` (also
``docs/schemas/task.schema.json``).

:func:`load_task` validates the map (Definition 2 with ``s*D``), makes the
regions of any locative phrases ("near r1", "between r1 and r2"), builds
the adjacency of the resulting locations (doors at least ``s*D`` wide) and
compiles the English.  :func:`map_topology` is the same map-to-topology
step on its own, for re-synthesis after a region is added.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

from ..errors import InputError
from ..lang import (CompiledTask, CompileOptions, Topology, Vocabulary,
                    compile_program, parse_program)
from ..lang.parser import Program
from ..logic.spec import GR1Spec
from ..maps.regions import (Map, Region, adjacency_graph, map_from_json,
                            partition, read_map, region_between, region_near,
                            validate_map)
from shapely.ops import unary_union

from ..formats import read_text
from ..formats.jsonspec import decode_json
from ..formats.schemas import validate_document
from ..lang.model import EXPLORATION_ORDERS
from ..logic.semantics import SEMANTICS
from . import TASK_FORMAT
from .convex import convex_pieces

__all__ = ["TASK_FORMAT", "TASK_SCHEMA", "LoadedTask", "read_task", "task_from_document",
           "map_topology", "map_locations", "locative_region"]


_NAMES = {"type": "array", "items": {"type": "string",
                                     "pattern": "^[A-Za-z_][A-Za-z0-9_]*(-[A-Za-z0-9_]+)*$"},
          "uniqueItems": True}

#: JSON Schema (2020-12) of a task file.
TASK_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "$id": "https://gr1kit.invalid/schemas/task.schema.json",
    "title": "gr1kit task",
    "description": "A robot task: a map, propositions and structured English.",
    "type": "object",
    "required": ["format", "map", "robot"],
    "additionalProperties": False,
    "properties": {
        "format": {"const": TASK_FORMAT},
        "version": {"const": 1},
        "name": {"type": "string"},
        "description": {"type": "string"},
        "map": {
            "description": "A path to a map file (relative to the task file) or an inline map.",
            "oneOf": [{"type": "string"}, {"type": "object"}],
        },
        "robot": {
            "type": "object", "required": ["size"], "additionalProperties": False,
            "properties": {
                "size": {"type": "number", "exclusiveMinimum": 0,
                         "description": "D, the robot's size (Definition 1)."},
                "safety_factor": {"type": "number", "minimum": 1, "default": 1,
                                  "description": "s >= 1 (Definition 1)."},
            },
        },
        "sensors": _NAMES,
        "actions": _NAMES,
        "customs": _NAMES,
        "initial_region": {"type": "string"},
        "english": {
            "description": "The structured English: one string, or one string per line.",
            "oneOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}}],
        },
        "english_file": {"type": "string",
                         "description": "A text file with the English (relative path)."},
        "options": {
            "type": "object", "additionalProperties": False,
            "properties": {
                "encoding": {"enum": ["onehot", "int"], "default": "onehot"},
                "semantics": {"enum": list(SEMANTICS), "default": "robotics"},
                "exploration": {"enum": list(EXPLORATION_ORDERS), "default": "dfs"},
            },
        },
    },
    "oneOf": [{"required": ["english"]}, {"required": ["english_file"]}],
}


@dataclass(frozen=True)
class LoadedTask:
    """A task file read and compiled, with the map it used."""

    compiled: CompiledTask
    map: Map
    robot_size: float
    safety_factor: float
    path: str

    @property
    def min_width(self) -> float:
        """``s*D``: the smallest region diameter and door width."""
        return self.robot_size * self.safety_factor


def _check_schema(doc, path):
    validate_document(doc, TASK_SCHEMA, path,
                      one_of="give exactly one of 'english' and 'english_file'")


def locative_region(m: Map, kind: str, args, name: str, clip=None) -> Region:
    """The region of a locative phrase on map ``m`` (clipped to ``clip``).

    ``near R`` uses LTLMoP's default distance of 50 map units.  ``R`` may
    be an obstacle (LTLMoP: "between Tree and Wall" with both obstacles).
    """
    def named(n):
        for r in tuple(m.regions) + tuple(m.obstacles):
            if r.name == n:
                return r
        raise KeyError(n)
    try:
        if kind == "near":
            r = region_near(named(args[0]), 50.0, name)
        elif kind == "within":
            r = region_near(named(args[1]), float(args[0]), name)
        else:
            r = region_between(named(args[0]), named(args[1]), name)
    except KeyError as exc:
        raise InputError(f"locative {name}: no region {exc.args[0]!r} in the map", m.name) from None
    if clip is not None:
        poly = r.polygon.intersection(clip)
        if poly.is_empty or poly.area <= 0:
            raise InputError(f"locative region {name!r} lies outside the map", m.name)
        if poly.geom_type != "Polygon":
            poly = max(getattr(poly, "geoms", [poly]),
                       key=lambda g: getattr(g, "area", 0.0))
        r = Region(name, poly)
    return r


def map_topology(m: Map, min_door: float = 0.0, locatives=(), boundary=None,
                 others: str = "others", convexify: bool = False) -> Topology:
    """The :class:`~gr1kit.lang.Topology` of map ``m``.

    Without locatives the locations are the regions and the adjacency is
    :func:`~gr1kit.maps.adjacency_graph` with doors at least ``min_door``.
    Locative phrases (:class:`~gr1kit.lang.Locative`) add regions that
    overlap the map; the map is then overlaid (:func:`~gr1kit.maps.partition`)
    and each region covers several locations.  With ``convexify`` (and a
    ``boundary``: LTLMoP's decomposition), each location that is not convex
    is split into convex pieces (:func:`~gr1kit.tasks.convex.convex_pieces`)
    named ``<location>_1``, ``<location>_2``, ...; the location's name
    then covers its pieces.
    """
    locations, covering = map_locations(m, locatives, boundary, others, convexify)
    g = adjacency_graph(locations, min_door)
    return Topology.from_graph(g, covering, source=m.name)


def map_locations(m: Map, locatives=(), boundary=None, others: str = "others",
                  convexify: bool = False) -> tuple:
    """The locations of :func:`map_topology` as polygons, and the covering.

    Returns
    -------
    (tuple of Region, dict)
        The locations in the topology's order, and ``{region: locations}``
        for the regions that are not one location of the same name.
    """
    extra = []
    if locatives:
        clip = boundary if boundary is not None else unary_union([r.polygon for r in m.regions])
        extra = [locative_region(m, l.kind, l.args, l.name, clip) for l in locatives]
    if not extra and boundary is None:
        return tuple(m.regions), {}
    part = partition(tuple(m.regions) + tuple(extra), boundary, m.obstacles, others)
    locations, covering = part.locations, part.covering()
    if convexify:
        locations, covering = _convexified(locations, covering)
    return tuple(locations), covering


def _convexified(locations, covering):
    """Split the non-convex ``locations``; the covering, in terms of the pieces."""
    taken = {l.name for l in locations} | set(covering)
    out, pieces = [], {}
    for loc in locations:
        polys = convex_pieces(loc.polygon)
        if len(polys) == 1:
            out.append(loc)
            pieces[loc.name] = (loc.name,)
            continue
        names = []
        for k, poly in enumerate(polys, start=1):
            name = f"{loc.name}_{k}"
            while name in taken:
                name += "_"
            taken.add(name)
            names.append(name)
            out.append(Region(name, poly))
        pieces[loc.name] = tuple(names)
    cov = {r: tuple(p for l in ls for p in pieces[l]) for r, ls in covering.items()}
    for l, ps in pieces.items():
        if len(ps) > 1 and l not in cov:
            cov[l] = ps
    return tuple(out), cov


def _load_json(path):
    return decode_json(read_text(path), path)


def _beside(path: str, ref: str) -> str:
    """``ref`` (relative to the task file ``path``) as a path like ``path``
    (not made absolute), for messages and sources."""
    if os.path.isabs(ref) or not path or path.startswith("<"):
        return ref
    return os.path.normpath(os.path.join(os.path.dirname(path), ref))


def _renamed(m: Map, name: str) -> Map:
    from dataclasses import replace
    return replace(m, name=name)


def task_from_document(doc, path: str = "<task>") -> LoadedTask:
    """Compile a task document (already parsed from JSON).

    Raises
    ------
    SchemaError
        The document does not follow :data:`TASK_SCHEMA` (names the JSON path).
    InputError
        An invalid map (names the region), bad English (file:line:col).
    """
    _check_schema(doc, path)
    base = os.path.dirname(os.path.abspath(path)) if path and not path.startswith("<") else "."
    mref = doc["map"]
    if isinstance(mref, str):
        m = _renamed(read_map(os.path.join(base, mref)), _beside(path, mref))
    else:
        m = map_from_json(mref, f"{path}#map")
    D = float(doc["robot"]["size"])
    s = float(doc["robot"].get("safety_factor", 1.0))
    validate_map(m, s * D)
    if "english" in doc:
        eng = doc["english"]
        text = eng if isinstance(eng, str) else "\n".join(eng)
        efile = path
    else:
        efile = _beside(path, doc["english_file"])
        text = read_text(os.path.join(base, doc["english_file"]))
    program = parse_program(text, efile)
    topo = map_topology(m, s * D, program.locatives)
    opts = doc.get("options", {})
    options = CompileOptions(encoding=opts.get("encoding", "onehot"),
                             exploration=opts.get("exploration", "dfs"),
                             semantics=opts.get("semantics", "robotics"),
                             initial_region=doc.get("initial_region"))
    vocab = Vocabulary(tuple(doc.get("sensors", ())), tuple(doc.get("actions", ())),
                       tuple(doc.get("customs", ())))
    compiled = compile_program(program, vocab, topo, options)
    name = doc.get("name")
    if name:
        from dataclasses import replace
        compiled = replace(compiled, spec=replace(compiled.spec, name=name))
    return LoadedTask(compiled, m, D, s, path)


def read_task(path: str) -> LoadedTask:
    """Read and compile the task file ``path`` (see :func:`task_from_document`)."""
    return task_from_document(_load_json(path), path)
