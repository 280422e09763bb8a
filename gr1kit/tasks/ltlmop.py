"""LTLMoP projects: ``.spec`` + ``.regions`` -> GR(1).

Reads the project file (``==== SETTINGS ====`` / ``==== SPECIFICATION ====``
with ``Key: # comment`` fields: Sensors and Actions with their enabled
flags, Customs, RegionFile, CompileOptions, Spec) and the region file it
names (the JSON ``Regions`` list of ``poly`` and ``rect`` regions, points
relative to ``position``, or the older tab-separated list; Obstacles;
Transitions), and compiles the text as LTLMoP does
(``specCompiler._writeLTLFile``):

* only enabled sensors and actions are propositions;
* with ``decompose`` (LTLMoP's default) the ``boundary`` region is set
  aside, the regions, the locative regions of the text ("between r1 and
  r2", "near r1", "within 30 of r1") and the free rest of the boundary
  (``others``) are overlaid into disjoint locations, cells inside obstacles
  are dropped, and adjacency comes from shared faces of the locations;
* without ``decompose`` the regions are the locations and adjacency comes
  from ``Transitions`` (or shared edges when there are none);
* ``use_region_bit_encoding`` picks the integer encoding, else one-hot;
* ``parser: structured`` is the English of :mod:`gr1kit.lang`; ``parser: ltl``
  is LTLMoP's LTL dialect (:mod:`gr1kit.lang.ltlmop_ltl`), env and sys parts
  split by a line of dashes, its names resolved here (``e.``/``s.``, region
  names, the region bits ``s.bitK``, the macros ``STAY_THERE``,
  ``TARGET_IS_STATIONARY``, ``FOLLOW_SENSOR_CONSTRAINTS``);
* the initial-condition semantics is LTLMoP's: every initial state allowed
  by both initial conditions must be winning (``robotics``).

With ``convexify`` (LTLMoP's default, with ``decompose`` only), each
location that is not convex is split into convex pieces, as LTLMoP splits
them for its motion controllers (:mod:`gr1kit.tasks.convex` says why the
verdict needs it and how its pieces differ from LTLMoP's).
"""
from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass, replace

import shapely
from shapely.geometry import Polygon

from ..errors import InputError, SpecSemanticError, SpecSyntaxError
from ..lang import (CompiledTask, CompileOptions, Topology, Vocabulary,
                    compile_program, make_encoding, parse_program, var_name)
from ..lang.ltlmop_ltl import LtlLine, parse_ltlmop_formula, parse_ltlmop_ltl
from ..lang.slurp import SlurpContext, generate_slurp
from ..logic.ast import And, Iff, Implies, Temporal, Var, conj, disj, fold, neg
from ..logic.ast import _rebuild  # shared rebuild of a node from new children
from ..logic.spec import Conjunct, Source, validate_spec
from ..maps.regions import Map, Region, adjacency_graph
from ..files import decode_json
from ..formats import read_text
from .task import map_locations

__all__ = ["LtlmopProject", "read_ltlmop_project", "parse_spec_file",
           "parse_regions_file", "region_tags", "region_bits", "decomposed_regions_text",
           "LTLMOP_DEFAULT_OPTIONS"]

#: LTLMoP's ``project.py`` defaults for CompileOptions.
LTLMOP_DEFAULT_OPTIONS = {"convexify": True, "fastslow": False, "decompose": True,
                          "use_region_bit_encoding": True, "parser": "structured",
                          "symbolic": False}

_FIELD = re.compile(r"^([A-Za-z][A-Za-z0-9_ ]*?):\s*(#.*)?$")


@dataclass(frozen=True)
class LtlmopProject:
    """The parts of an LTLMoP project that matter for synthesis."""

    path: str
    sensors: tuple          # enabled only
    actions: tuple          # enabled only
    customs: tuple
    region_file: str | None
    options: tuple          # (key, value) pairs, defaults filled in
    spec_text: str
    spec_first_line: int
    region_mapping: tuple = ()
    current_config: str = ""

    @property
    def option(self) -> dict:
        return dict(self.options)


def _fields(text: str, path: str) -> dict:
    """``{field: [(line_no, raw_line), ...]}`` of an LTLMoP key/value file."""
    out, cur = {}, None
    for no, raw in enumerate(text.splitlines(), start=1):
        line = raw.rstrip("\n")
        if re.match(r"^\s*=+.*=+\s*$", line):
            cur = None
            continue
        m = _FIELD.match(line)
        if m and not line.startswith((" ", "\t")) and (cur != "Spec" or m.group(1) in
                                                        ("RegionMapping",)):
            cur = m.group(1).strip()
            out.setdefault(cur, [])
            continue
        if cur is None:
            if line.strip() and not line.lstrip().startswith("#"):
                raise SpecSyntaxError(f"text outside any field: {line.strip()!r}", path, no, 1)
            continue
        out[cur].append((no, line))
    return out


def _values(lines) -> list:
    return [(no, l.strip()) for no, l in lines if l.strip() and not l.strip().startswith("#")]


def _props(lines, path, field):
    enabled = []
    for no, l in _values(lines):
        parts = [p.strip() for p in l.split(",")]
        if len(parts) == 1:
            enabled.append(parts[0])
        elif len(parts) == 2 and parts[1] in ("0", "1"):
            if parts[1] == "1":
                enabled.append(parts[0])
        else:
            raise SpecSyntaxError(f"{field}: expected 'name, 0|1', got {l!r}", path, no, 1)
    return tuple(enabled)


def _bool(v: str):
    if v.lower() in ("true", "1", "yes"):
        return True
    if v.lower() in ("false", "0", "no"):
        return False
    return v


def parse_spec_file(path: str) -> LtlmopProject:
    """Read an LTLMoP ``.spec`` file.

    Raises
    ------
    SpecSyntaxError
        A malformed field, with line and column.
    """
    text = read_text(path)
    f = _fields(text, path)
    opts = dict(LTLMOP_DEFAULT_OPTIONS)
    for no, l in _values(f.get("CompileOptions", [])):
        if ":" not in l:
            raise SpecSyntaxError(f"CompileOptions: expected 'key: value', got {l!r}", path, no, 1)
        k, v = (x.strip() for x in l.split(":", 1))
        opts[k] = _bool(v)
    rf = _values(f.get("RegionFile", []))
    spec_lines = f.get("Spec", [])
    first = spec_lines[0][0] if spec_lines else 1
    # Keep line numbers: the text starts at the Spec field's first line.
    body = "\n".join(l for _, l in spec_lines)
    mapping = []
    for no, l in _values(f.get("RegionMapping", [])):
        if "=" in l:
            k, v = l.split("=", 1)
            mapping.append((k.strip(), tuple(x.strip() for x in v.split(",") if x.strip())))
    config = _values(f.get("CurrentConfigName", []))
    return LtlmopProject(path, _props(f.get("Sensors", []), path, "Sensors"),
                         _props(f.get("Actions", []), path, "Actions"),
                         tuple(l for _, l in _values(f.get("Customs", []))),
                         rf[0][1] if rf else None, tuple(sorted(opts.items())),
                         body, first, tuple(mapping), config[0][1] if config else "")


def region_tags(proj: LtlmopProject) -> tuple:
    """The ``Region_Tags`` of the project's current configuration (``configs/``).

    Returns ``((tag, (region, ...)), ...)``; empty when the project names
    no configuration.

    Raises
    ------
    InputError
        No configuration of that name, or tags that are not a JSON object of
        region lists.
    """
    if not proj.current_config:
        return ()
    folder = os.path.join(os.path.dirname(os.path.abspath(proj.path)), "configs")
    names = sorted(n for n in os.listdir(folder) if n.endswith(".config")) \
        if os.path.isdir(folder) else []
    for n in names:
        cpath = os.path.join(folder, n)
        f = _fields(read_text(cpath), cpath)
        if [l for _, l in _values(f.get("Name", []))][:1] != [proj.current_config]:
            continue
        raw = "\n".join(l for _, l in _values(f.get("Region_Tags", []))) or "{}"
        try:
            tags = json.loads(raw)
            if not isinstance(tags, dict) or not all(
                    isinstance(v, list) and all(isinstance(x, str) for x in v)
                    for v in tags.values()):
                raise ValueError("expected an object of region lists")
        except ValueError as exc:
            raise InputError(f"Region_Tags: {exc}", cpath) from None
        return tuple((k, tuple(v)) for k, v in tags.items())
    raise InputError(f"CurrentConfigName {proj.current_config!r}: no configuration of that"
                     f" name in {folder}", proj.path)


def _region_polygon(d: dict, path: str) -> Polygon:
    name = d.get("name", "?")
    try:
        px, py = (float(v) for v in d.get("position", (0, 0)))
        if str(d.get("type", "poly")).lower() == "rect":
            w, h = (float(v) for v in d["size"])
            pts = [(0, 0), (w, 0), (w, h), (0, h)]
            holes = []
        else:
            pts = [(float(x), float(y)) for x, y in d["points"]]
            holes = [[(float(x), float(y)) for x, y in hole] for hole in d.get("holeList") or []]
    except (KeyError, TypeError, ValueError, OverflowError) as exc:
        raise InputError(f"region {name!r}: malformed ({exc})", path) from None
    if not all(math.isfinite(c) for p in [(px, py), *pts, *(q for h in holes for q in h)]
               for c in p):
        raise InputError(f"region {name!r}: a coordinate is too large", path)
    shift = lambda ps: [(x + px, y + py) for x, y in ps]  # noqa: E731
    return Polygon(shift(pts), [shift(h) for h in holes])


def parse_regions_file(path: str):
    """Read an LTLMoP ``.regions`` file.

    Returns
    -------
    (regions, obstacles, boundary, transitions)
        ``regions``: tuple of Region (not the boundary, not obstacles);
        ``boundary``: Region or None; ``transitions``: tuple of name pairs.
    """
    text = read_text(path)
    f = _fields(text, path)
    raw = "\n".join(l for _, l in f.get("Regions", []))
    regs = []
    if raw.lstrip().startswith("["):
        try:
            data = decode_json(raw, path)
        except SpecSyntaxError as exc:
            raise SpecSyntaxError(f"Regions: {exc.message}", path) from None
        if not all(isinstance(d, dict) and "name" in d for d in data):
            raise SpecSyntaxError("Regions: expected a list of objects with a name", path)
        for d in data:
            regs.append(Region(str(d["name"]), _region_polygon(d, path)))
    else:
        # The older format: Name, Type, PosX, PosY, Width, Height, R, G, B, x1, y1, ...
        for no, l in _values(f.get("Regions", [])):
            cells = l.split("\t")
            if len(cells) < 9:
                raise SpecSyntaxError(f"Regions: expected tab-separated region data, got {l!r}",
                                      path, no, 1)
            d = {"name": cells[0], "type": cells[1], "position": cells[2:4],
                 "size": cells[4:6],
                 "points": list(zip(cells[9::2], cells[10::2]))}
            regs.append(Region(cells[0], _region_polygon(d, path)))
    obstacles = {l for _, l in _values(f.get("Obstacles", []))}
    boundary = None
    free, obst = [], []
    for r in regs:
        if r.name.lower() == "boundary":
            boundary = r
        elif r.name in obstacles:
            obst.append(r)
        else:
            free.append(r)
    missing = obstacles - {r.name for r in regs}
    if missing:
        raise InputError(f"Obstacles names unknown region(s) {sorted(missing)}", path)
    trans = []
    for no, l in _values(f.get("Transitions", [])):
        cells = l.split("\t")
        if len(cells) >= 2:
            trans.append((cells[0], cells[1]))
    return tuple(free), tuple(obst), boundary, tuple(trans)


def _fix(region: Region, path: str) -> Region:
    """LTLMoP files hold slightly self-touching rings; repair them like Polygon.py does.

    Raises
    ------
    InputError
        Nothing of the region is left a polygon (its points on a line).
    """
    poly = region.polygon
    if poly.is_valid:
        return region
    from shapely import make_valid
    fixed = make_valid(poly)
    parts = [g for g in getattr(fixed, "geoms", [fixed]) if isinstance(g, Polygon)]
    if not parts:
        raise InputError(f"region {region.name!r} is not a polygon: its points enclose no"
                         " area", path)
    return Region(region.name, max(parts, key=lambda g: g.area))


def _project_map(path: str, proj: LtlmopProject):
    """The project's map: (Map, boundary Region or None, transitions, region file)."""
    if not proj.region_file:
        raise InputError("the project names no RegionFile", path)
    rpath = os.path.join(os.path.dirname(os.path.abspath(path)), proj.region_file)
    regs, obst, boundary, trans = parse_regions_file(rpath)
    regs = tuple(_fix(r, rpath) for r in regs)
    obst = tuple(_fix(r, rpath) for r in obst)
    return Map(regs, obst, name=rpath), boundary, trans, rpath


def _project_locations(proj: LtlmopProject, m: Map, boundary, trans, rpath, locatives):
    """(Topology, location Regions or None) as LTLMoP's decomposition makes them."""
    opt = proj.option
    if opt.get("decompose", True) is True:
        if boundary is None:
            raise InputError("decompose needs a region named 'boundary' (as in LTLMoP)", rpath)
        locs, covering = map_locations(m, locatives, _fix(boundary, rpath).polygon,
                                       convexify=opt.get("convexify", True) is True)
        g = adjacency_graph(locs)
        return Topology.from_graph(g, covering, source=rpath), locs
    if trans:
        names = {r.name for r in m.regions}
        edges = tuple((a, b) for a, b in trans if a in names and b in names and a != b)
        return Topology(tuple(r.name for r in m.regions), edges, (), rpath), None
    return Topology.from_graph(adjacency_graph(m), source=rpath), None


def _read(path: str, encoding: str | None):
    proj = parse_spec_file(path)
    opt = proj.option
    m, boundary, trans, rpath = _project_map(path, proj)
    parser = str(opt.get("parser", "structured"))
    if parser not in ("structured", "ltl", "slurp"):
        raise InputError(f"CompileOptions parser {parser!r} is not supported; expected"
                         " 'structured', 'ltl' or 'slurp'", path)
    enc = encoding or ("int" if opt.get("use_region_bit_encoding", True) is True else "onehot")
    vocab = Vocabulary(proj.sensors, proj.actions, proj.customs)
    slurp = None
    if parser == "slurp":
        ctx = SlurpContext(proj.sensors, tuple(r.name for r in m.regions),
                           proj.actions + proj.customs, region_tags(proj))
        slurp = generate_slurp(proj.spec_text, ctx, path, proj.spec_first_line)
        # SLURP's new propositions are LTLMoP's internal ones: robot outputs
        # and (sweep_done) sensors.
        vocab = Vocabulary(proj.sensors + tuple(x for x in slurp.internal_sensors
                                                if x not in proj.sensors),
                           proj.actions, proj.customs + tuple(
                               x for x in slurp.internal_props if x not in proj.customs))
    options = CompileOptions(encoding=enc, semantics="robotics")
    if parser == "structured":
        program = parse_program(proj.spec_text, path, proj.spec_first_line)
    else:
        program = parse_program("", path)
    topo, locs = _project_locations(proj, m, boundary, trans, rpath, program.locatives)
    task = compile_program(program, vocab, topo, options)
    if parser == "ltl":
        task = _add_raw_ltl(task, proj, path)
    elif slurp is not None:
        task = _add_slurp(task, slurp, path)
    return task, locs


def read_ltlmop_project(path: str, encoding: str | None = None) -> CompiledTask:
    """Read and compile an LTLMoP project; return the :class:`CompiledTask`."""
    return _read(path, encoding)[0]


def decomposed_regions_text(path: str) -> str:
    """LTLMoP's ``_decomposed.regions`` file of gr1kit's locations of project ``path``.

    The locations come in the order of gr1kit's region code (the integer
    ``region``, the ``bit0..`` of :func:`gr1kit.formats.aut.strategy_to_aut`),
    which is the order LTLMoP's executor reads the code against; each pair
    of adjacent locations is a transition with its shared faces.

    Raises
    ------
    InputError
        A project that LTLMoP does not decompose (``decompose: False``): its
        executor then counts the region file's boundary and obstacles too.
    """
    task, locs = _read(path, None)
    if locs is None:
        raise InputError("the project has decompose: False: LTLMoP's executor then reads"
                         " the region code against the whole region file", path)
    by_name = {r.name: r for r in locs}
    data = []
    for k, name in enumerate(task.topology.locations):
        poly = by_name[name].polygon
        x0, y0, x1, y1 = poly.bounds
        rel = lambda ring: [[round(x - x0, 6), round(y - y0, 6)]  # noqa: E731
                            for x, y in list(ring.coords)[:-1]]
        data.append({"name": name, "color": list(_COLORS[k % len(_COLORS)]),
                     "holeList": [rel(h) for h in poly.interiors], "height": 0,
                     "points": rel(poly.exterior), "position": [x0, y0], "type": "poly",
                     "size": [x1 - x0, y1 - y0]})
    lines = []
    for a, b in task.topology.edges:
        faces = shapely.line_merge(
            by_name[a].polygon.boundary.intersection(by_name[b].polygon.boundary))
        segs = [g for g in getattr(faces, "geoms", [faces]) if g.geom_type == "LineString"
                and g.length > 0]
        coords = [c for g in segs for pt in (g.coords[0], g.coords[-1]) for c in pt]
        lines.append("\t".join([a, b] + [f"{c:g}" for c in coords]))
    return ("# This is a region definition file for the LTLMoP toolkit.\n"
            "# gr1kit's locations of " + os.path.basename(path) + ", in the order of its"
            " region code.\n\n"
            "Background: # Relative path of background image file\nNone\n\n"
            "CalibrationPoints: # Vertices to use for map calibration: (vertex_region_name,"
            " vertex_index)\n\n"
            "Obstacles: # Names of regions to treat as obstacles\n\n"
            "Regions: # Stored as JSON string\n" + json.dumps(data, indent=4) + "\n\n"
            "Transitions: # Region 1 Name, Region 2 Name, Bidirectional transition faces"
            " (face1_x1, face1_y1, face1_x2, face1_y2, face2_x1, ...)\n"
            + "".join(l + "\n" for l in lines))


_COLORS = ((230, 25, 75), (60, 180, 75), (255, 225, 25), (0, 130, 200), (245, 130, 48),
           (145, 30, 180), (70, 240, 240), (240, 50, 230), (210, 245, 60), (250, 190, 190))


def _add_slurp(task: CompiledTask, slurp, path: str) -> CompiledTask:
    """The LTL SLURP writes, resolved as LTLMoP's LTL dialect."""
    names = _LtlNames(task, path, region_sensors=True)
    parts = {p: list(getattr(task.spec, p)) for p in ("env_init", "sys_init", "env_safety",
                                                        "sys_safety", "env_liveness",
                                                        "sys_liveness")}
    count = {}
    for chunk in slurp.chunks:
        base = f"L{chunk.line}" if chunk.line else "slurp:one-action"
        for text in chunk.lines:
            item = LtlLine(chunk.side, chunk.line or 1, chunk.column or 1, text,
                           parse_ltlmop_formula(text, path, chunk.line or 1))
            f = names.resolve(item)
            src = Source(path, chunk.line or None, chunk.column or None, chunk.explanation,
                         chunk.sentence)
            for g in (f.args if isinstance(f, And) else (f,)):
                kind, body = _classify(g)
                count[base] = count.get(base, 0) + 1
                parts[f"{chunk.side}_{kind}"].append(
                    Conjunct(f"{base}.{count[base]}", body, src))
    return replace(task, spec=validate_spec(task.spec.with_parts(**parts)))


def _add_raw_ltl(task: CompiledTask, proj: LtlmopProject, path: str) -> CompiledTask:
    """LTLMoP's ``parser: ltl``: formulas one a line, env part, dashes, sys part."""
    names = _LtlNames(task, path)
    parts = {p: list(getattr(task.spec, p)) for p in ("env_init", "sys_init", "env_safety",
                                                        "sys_safety", "env_liveness",
                                                        "sys_liveness")}
    for item in parse_ltlmop_ltl(proj.spec_text, path, proj.spec_first_line):
        f = names.resolve(item)
        src = Source(path, item.line, item.column, item.text, item.text)
        items = f.args if isinstance(f, And) else (f,)
        for j, g in enumerate(items):
            kind, body = _classify(g)
            cid = f"L{item.line}" if len(items) == 1 else f"L{item.line}.{j + 1}"
            parts[f"{item.side}_{kind}"].append(Conjunct(cid, body, src))
    spec = validate_spec(task.spec.with_parts(**parts))
    return replace(task, spec=spec)


def region_bits(n: int) -> int:
    """LTLMoP's number of region bits for ``n`` locations (``ceil(log2 n)``)."""
    return max(n - 1, 0).bit_length()


class _LtlNames:
    """Resolve the names of LTLMoP's LTL dialect against a compiled project.

    ``e.p`` is sensor ``p``; ``s.p`` an action, custom or region (a region
    is the disjunction of its locations); a bare region name is the region
    (LTLMoP substitutes region names with or without ``s.``); ``s.bitK``
    is bit ``K`` of LTLMoP's region code (``bit0`` the most significant, the
    code of a location its index); the macros ``STAY_THERE``,
    ``TARGET_IS_STATIONARY`` and ``FOLLOW_SENSOR_CONSTRAINTS`` are what
    ``specCompiler.substituteMacros`` writes, over the sensors
    ``sbit0..`` that carry the target's region code.
    """

    def __init__(self, task: CompiledTask, path: str, region_sensors: bool = False):
        v = task.vocabulary
        self.path = path
        self.region_sensors = region_sensors
        self.locations = task.topology.locations
        self.cover = task.topology.covering()
        self.nb = task.topology.neighbours()
        self.enc = make_encoding(task.region_encoding, self.locations,
                                 {var_name(w) for w in v.sensors + v.actions + v.customs})
        self.sensors = set(v.sensors)
        self.robot = set(v.actions + v.customs)
        self.bits = region_bits(len(self.locations))

    def err(self, msg, item):
        return SpecSemanticError(msg, self.path, item.line, item.column)

    def code(self, loc: str, bit, primed=False):
        """LTLMoP's bit code of ``loc`` over ``bit(k)`` (the conjunction)."""
        i = self.locations.index(loc)
        word = format(i, f"0{self.bits}b") if self.bits else ""
        return conj(*[bit(k, primed) if c == "1" else neg(bit(k, primed))
                      for k, c in enumerate(word)])

    def sensor_bit(self, item):
        def bit(k, primed):
            name = f"sbit{k}"
            if name not in self.sensors:
                raise self.err(f"the macro needs the sensor {name!r} (the target's region"
                               f" code has {self.bits} bits); add it to Sensors", item)
            return Var(var_name(name), primed)
        return bit

    def robot_bit(self, k, primed):
        return disj(*[self.enc.at(l, primed) for i, l in enumerate(self.locations)
                      if (i >> (self.bits - 1 - k)) & 1])

    def macro(self, word, item):
        if word == "STAY_THERE":
            return self.enc.stay()
        bit = self.sensor_bit(item)
        if word == "TARGET_IS_STATIONARY":
            return conj(*[Iff(bit(k, True), bit(k, False)) for k in range(self.bits)])
        # FOLLOW_SENSOR_CONSTRAINTS: the map's topology, for the target.
        valid = disj(*[self.code(l, bit) for l in self.locations])
        moves = [Temporal("G", (Implies(self.code(l, bit), disj(
            self.code(l, bit, True), *[self.code(n, bit, True) for n in self.nb[l]])),))
            for l in self.locations]
        return conj(*moves, Temporal("G", (valid,)), valid)

    def name(self, var: Var, item):
        word = var.name
        prefix, _, base = word.rpartition(".")
        if word in _MACROS:
            if var.primed:
                raise self.err(f"{word} cannot be inside next()", item)
            return self.macro(word, item)
        if prefix == "e":
            if base in self.sensors:
                return Var(var_name(base), var.primed)
            if self.region_sensors and base in self.cover:
                # SLURP's e.R: the target is in R (its code on the sensors sbit0..).
                bit = self.sensor_bit(item)
                return disj(*[self.code(l, bit, var.primed) for l in self.cover[base]])
            raise self.err(f"'e.{base}': {base!r} is not an enabled sensor"
                           + _did_you_mean(base, self.sensors), item)
        if prefix not in ("", "s"):
            raise self.err(f"{word!r}: LTLMoP names are 'e.' sensors and 's.' robot"
                           " propositions", item)
        if base in self.cover:
            return disj(*[self.enc.at(l, var.primed) for l in self.cover[base]])
        m = re.fullmatch(r"bit(\d+)", base)
        if prefix == "s" and m and base not in self.robot:
            k = int(m.group(1))
            if k >= self.bits:
                raise self.err(f"'s.{base}': the map's {len(self.locations)} locations"
                               f" have {self.bits} region bits (bit0..bit{self.bits - 1})",
                               item)
            return self.robot_bit(k, var.primed)
        if base in self.robot or (prefix == "" and base in self.sensors):
            return Var(var_name(base), var.primed)
        if base in self.sensors:
            raise self.err(f"'s.{base}': {base!r} is a sensor; say 'e.{base}'", item)
        raise self.err(f"{word!r} is not a sensor, action, custom proposition or region"
                       + _did_you_mean(base, self.sensors | self.robot | set(self.cover)),
                       item)

    def resolve(self, item):
        def subst(node, kids):
            if isinstance(node, Var):
                return self.name(node, item)
            return _rebuild(node, kids) if kids else node
        return fold(item.formula, subst)


_MACROS = ("STAY_THERE", "TARGET_IS_STATIONARY", "FOLLOW_SENSOR_CONSTRAINTS")


def _did_you_mean(word, names) -> str:
    import difflib
    close = difflib.get_close_matches(word, sorted(names), n=2, cutoff=0.6)
    return ("; did you mean " + " or ".join(repr(c) for c in close) + "?") if close else ""


def _classify(f):
    """(kind, body) of a top-level conjunct: ``[]<>b`` liveness, ``[]b`` safety, else init."""
    if isinstance(f, Temporal) and f.op == "G":
        inner = f.args[0]
        if isinstance(inner, Temporal) and inner.op == "F":
            return "liveness", inner.args[0]
        return "safety", inner
    return "init", f
