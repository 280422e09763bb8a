"""Regions, maps, adjacency and boundary (Sarid, Xu, Kress-Gazit 2012, Sec. III).

A :class:`Region` is a named simple polygon; a :class:`Map` is a set of
pairwise non-overlapping regions (the workspace, Definition 4) plus
optional obstacles.  The functions here are the map's algebra:

* :func:`validate_region` / :func:`validate_map` -- Definition 2 (simple,
  no holes, free of obstacles, holds a circle of diameter ``s*D``) and no
  overlaps;
* :func:`adjacency_graph` -- a :mod:`networkx` graph whose edges are the
  shared faces of positive length at least the door width (a gap
  narrower than the robot is no door);
* :func:`workspace_boundary` / :func:`boundary_edges` -- Definition 5:
  the edges not shared by two regions, as closed rings;
* :func:`add_region` -- Definition 6: a new region must be valid, must not
  overlap and must be adjacent to the known map;
* :func:`partition` -- overlay of possibly overlapping regions (LTLMoP's
  decomposition, and locative regions such as "near r1") into disjoint
  *locations*, each mapped to the regions that contain it;
* :func:`region_near`, :func:`region_between` -- LTLMoP's locative
  phrases as polygon operations.

This module knows geometry only; it imports nothing from the logic and no
BDD or SMT library.

Examples
--------
>>> m = grid_map(2, 1)
>>> sorted(adjacency_graph(m).edges())
[('c0_0', 'c1_0')]
>>> len(workspace_boundary(m))
1
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field, replace
from typing import Iterable, Mapping, Sequence

import networkx as nx
import shapely
from shapely.geometry import (GeometryCollection, LinearRing, LineString,
                              MultiLineString, MultiPolygon, Polygon, mapping,
                              shape)
from shapely.ops import linemerge, polygonize, unary_union

from ..errors import InputError, SchemaError
from ..files import read_json

__all__ = [
    "Region", "Map", "Partition", "AREA_TOLERANCE",
    "make_region", "validate_region", "validate_map", "inscribed_diameter",
    "adjacency_graph", "shared_face_length", "workspace_boundary",
    "boundary_edges", "add_region", "partition",
    "region_near", "region_between", "grid_map", "random_convex_partition",
    "map_from_json", "map_to_json", "map_from_geojson", "map_to_geojson",
    "read_map", "write_map", "is_identifier",
]

#: Relative area (of the map's bounding box) below which an overlap or a
#: sliver is taken for rounding noise.
AREA_TOLERANCE = 1e-9

_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def is_identifier(name: str) -> bool:
    """True if ``name`` can be a proposition (letters, digits, ``_``)."""
    return bool(_IDENT.match(name))


@dataclass(frozen=True)
class Region:
    """A named polygon of the plane.

    Parameters
    ----------
    name : str
        The region's proposition name.
    polygon : shapely.geometry.Polygon
        Its shape; validity is checked by :func:`validate_region`, not here.
    """

    name: str
    polygon: Polygon

    @property
    def area(self) -> float:
        return float(self.polygon.area)


@dataclass(frozen=True)
class Map:
    """A workspace: regions (free, disjoint) and obstacles.

    Parameters
    ----------
    regions : tuple of Region
        In order; the order fixes the integer encoding of locations.
    obstacles : tuple of Region
        Occupied areas; a region must not overlap one.
    name : str
        For messages (usually the file name).
    """

    regions: tuple = ()
    obstacles: tuple = ()
    name: str = "<map>"

    @property
    def names(self) -> tuple:
        return tuple(r.name for r in self.regions)

    def region(self, name: str) -> Region:
        for r in self.regions:
            if r.name == name:
                return r
        raise KeyError(name)


@dataclass(frozen=True)
class Partition:
    """Disjoint locations and which regions cover them.

    Attributes
    ----------
    locations : tuple of Region
        Pairwise disjoint polygons, the places the robot can be.
    members : tuple of (str, tuple of str)
        For each region name, the names of the locations it covers.
    """

    locations: tuple
    members: tuple

    def covering(self) -> dict:
        """``{region name: tuple of location names}``."""
        return dict(self.members)


def make_region(name: str, points: Sequence, holes: Sequence = ()) -> Region:
    """Build a :class:`Region` from a list of ``(x, y)`` points.

    Raises
    ------
    InputError
        Fewer than three points, or coordinates that are not numbers.
    """
    try:
        pts = [(float(p[0]), float(p[1])) for p in points]
        hls = [[(float(p[0]), float(p[1])) for p in h] for h in holes]
    except (TypeError, ValueError, IndexError):
        raise InputError(f"region {name!r}: points must be [x, y] number pairs") from None
    if len(pts) < 3:
        raise InputError(f"region {name!r}: a polygon needs at least 3 points, got {len(pts)}")
    return Region(name, Polygon(pts, hls))


def inscribed_diameter(poly: Polygon) -> float:
    """Diameter of the largest circle inside ``poly`` (to 0.1% accuracy)."""
    if poly.is_empty or poly.area <= 0:
        return 0.0
    minx, miny, maxx, maxy = poly.bounds
    tol = max(maxx - minx, maxy - miny) * 1e-3
    mic = getattr(shapely, "maximum_inscribed_circle", None)
    if mic is not None:
        return 2.0 * float(mic(poly, tol).length)
    from shapely.ops import polylabel
    c = polylabel(poly, tol)
    return 2.0 * float(poly.exterior.distance(c) if not poly.interiors
                       else poly.boundary.distance(c))


def validate_region(region: Region, min_diameter: float = 0.0) -> Region:
    """Check Definition 2 for one region; return it.

    Guaranteed on return: the polygon is valid, its exterior ring does not
    cross itself, it has no holes, positive area, and it contains a
    circle of diameter at least ``min_diameter`` (``s*D``).

    Raises
    ------
    InputError
        Naming the region and what is wrong.
    """
    p = region.polygon
    if not is_identifier(region.name):
        raise InputError(f"region {region.name!r}: a name must be letters, digits"
                         " and '_' and not start with a digit")
    if not isinstance(p, Polygon) or p.is_empty:
        raise InputError(f"region {region.name!r}: not a polygon")
    if len(p.interiors):
        raise InputError(f"region {region.name!r} has {len(p.interiors)} hole(s);"
                         " a region must be simply connected (Definition 2)")
    if not p.exterior.is_simple or not p.is_valid:
        why = shapely.is_valid_reason(p)
        raise InputError(f"region {region.name!r} is not a simple polygon: its edges"
                         f" cross ({why})")
    if p.area <= 0:
        raise InputError(f"region {region.name!r} has no area")
    if min_diameter > 0:
        d = inscribed_diameter(p)
        if d + 1e-9 * max(1.0, min_diameter) < min_diameter * (1 - 1e-3):
            raise InputError(f"region {region.name!r} is too small for the robot: its"
                             f" largest inscribed circle has diameter {d:.4g} < s*D ="
                             f" {min_diameter:.4g} (Definition 2)")
    return region


def _tol_area(polys) -> float:
    u = unary_union([p for p in polys])
    if u.is_empty:
        return 0.0
    minx, miny, maxx, maxy = u.bounds
    return AREA_TOLERANCE * max((maxx - minx) * (maxy - miny), 1e-12)


def validate_map(m: Map, min_diameter: float = 0.0) -> Map:
    """Check every region (Definition 2), unique names, no overlaps; return ``m``.

    Raises
    ------
    InputError
        Naming the region (or the two regions) at fault.
    """
    if not m.regions:
        raise InputError("the map has no regions", m.name)
    seen = set()
    for r in m.regions + m.obstacles:
        if r.name in seen:
            raise InputError(f"region {r.name!r} is defined twice", m.name)
        seen.add(r.name)
    for r in m.regions:
        try:
            validate_region(r, min_diameter)
        except InputError as exc:
            raise exc.located(m.name) from None
    for r in m.obstacles:
        if not r.polygon.is_valid or r.polygon.area <= 0:
            raise InputError(f"obstacle {r.name!r} is not a valid polygon", m.name)
    tol = _tol_area([r.polygon for r in m.regions + m.obstacles])
    tree = shapely.STRtree([r.polygon for r in m.regions])
    for i, r in enumerate(m.regions):
        for j in tree.query(r.polygon):
            j = int(j)
            if j <= i:
                continue
            a = r.polygon.intersection(m.regions[j].polygon).area
            if a > tol:
                raise InputError(f"regions {r.name!r} and {m.regions[j].name!r} overlap"
                                 f" (area {a:.4g}); regions must be disjoint", m.name)
        for o in m.obstacles:
            a = r.polygon.intersection(o.polygon).area
            if a > tol:
                raise InputError(f"region {r.name!r} overlaps obstacle {o.name!r}"
                                 f" (area {a:.4g}); a region must be free (Definition 2)",
                                 m.name)
    return m


def _longest_piece(geom) -> float:
    """Length of the longest connected piece of a (multi)line geometry."""
    lines = [g for g in getattr(geom, "geoms", [geom])
             if isinstance(g, (LineString, MultiLineString)) and not g.is_empty]
    if not lines:
        return 0.0
    u = unary_union(lines)
    merged = linemerge(u) if isinstance(u, MultiLineString) else u
    parts = getattr(merged, "geoms", [merged])
    return max(float(p.length) for p in parts)


def shared_face_length(a: Polygon, b: Polygon, longest: bool = True) -> float:
    """Length of the boundary ``a`` and ``b`` share.

    With ``longest`` the longest connected piece (one door), else the total.

    Measured as the part of ``a``'s boundary within a hair (``1e-9`` of the
    maps' extent) of ``b``, not as the exact intersection of the two
    boundaries: coordinates written to a file and read back, or a vertex of
    one region computed to lie on another's edge, rarely fall exactly on
    the other polygon, and the exact intersection is then a few points
    instead of the door.
    """
    minx = min(a.bounds[0], b.bounds[0])
    miny = min(a.bounds[1], b.bounds[1])
    maxx = max(a.bounds[2], b.bounds[2])
    maxy = max(a.bounds[3], b.bounds[3])
    hair = 1e-9 * max(1.0, maxx - minx, maxy - miny)
    common = a.boundary.intersection(b.buffer(hair, quad_segs=2))
    if common.is_empty:
        return 0.0
    if longest:
        return _longest_piece(common)
    return float(sum(g.length for g in getattr(common, "geoms", [common])))


def adjacency_graph(m: Map | Sequence[Region], min_door: float = 0.0) -> nx.Graph:
    """The region adjacency graph (paper Sec. II-B).

    Two regions are adjacent when they share a connected piece of boundary
    of positive length at least ``min_door`` (give ``s*D``: a gap narrower
    than the robot is no door).  Points of contact never count.

    Returns
    -------
    networkx.Graph
        Nodes are region names in map order; each edge has ``length``, the
        longest shared piece.  Guaranteed undirected (symmetric).
    """
    regions = m.regions if isinstance(m, Map) else tuple(m)
    g = nx.Graph()
    g.add_nodes_from(r.name for r in regions)
    if not regions:
        return g
    polys = [r.polygon for r in regions]
    scale = max(max(p.bounds[2] - p.bounds[0], p.bounds[3] - p.bounds[1]) for p in polys)
    eps = 1e-9 * max(scale, 1.0)
    tree = shapely.STRtree(polys)
    for i, r in enumerate(regions):
        for j in tree.query(r.polygon.buffer(eps)):
            j = int(j)
            if j <= i:
                continue
            length = shared_face_length(r.polygon, polys[j])
            # A point of contact measures a few hairs (shared_face_length).
            if length > 1e3 * eps and length + eps >= min_door:
                g.add_edge(r.name, regions[j].name, length=length)
    return g


def _workspace(regions):
    """The union of the regions, on a grid of a hair (``1e-9`` of the
    extent): neighbours whose shared edges do not meet exactly in floating
    point leave no sliver of a gap between them."""
    polys = [r.polygon for r in regions]
    if not polys:
        return Polygon()
    minx = min(p.bounds[0] for p in polys)
    miny = min(p.bounds[1] for p in polys)
    maxx = max(p.bounds[2] for p in polys)
    maxy = max(p.bounds[3] for p in polys)
    hair = 1e-9 * max(1.0, maxx - minx, maxy - miny)
    return shapely.unary_union(polys, grid_size=hair)


def workspace_boundary(m: Map | Sequence[Region]) -> tuple:
    """The boundary of the workspace (Definition 5) as closed rings.

    Returns
    -------
    tuple of shapely.geometry.LinearRing
        For each connected piece of the workspace its outer ring, then one
        ring per hole.  A simple workspace gives one ring.
    """
    regions = m.regions if isinstance(m, Map) else tuple(m)
    u = _workspace(regions)
    polys = list(u.geoms) if isinstance(u, MultiPolygon) else [u]
    rings = []
    for p in polys:
        if p.is_empty:
            continue
        rings.append(LinearRing(p.exterior.coords))
        rings.extend(LinearRing(h.coords) for h in p.interiors)
    return tuple(rings)


def boundary_edges(m: Map | Sequence[Region]) -> dict:
    """For each region, the parts of its edges on the workspace boundary.

    These are the edges not shared with another region (Definition 5), the
    only places a new region can emanate from (Sec. V-B).

    Returns
    -------
    dict
        ``{region name: shapely (Multi)LineString}``, empty geometry when a
        region is enclosed.
    """
    regions = m.regions if isinstance(m, Map) else tuple(m)
    if not regions:
        return {}
    u = _workspace(regions)
    minx, miny, maxx, maxy = u.bounds
    eps = 1e-9 * max(maxx - minx, maxy - miny, 1.0)
    # Robust to T-junctions: keep the parts of each region's boundary lying
    # on the workspace's boundary (Definition 5), within rounding.
    outer = u.boundary.buffer(eps)
    return {r.name: r.polygon.boundary.intersection(outer) for r in regions}


def add_region(m: Map, region: Region, min_diameter: float = 0.0,
               min_door: float = 0.0) -> Map:
    """Return ``m`` with ``region`` added (Definition 6).

    Raises
    ------
    InputError
        The region is invalid (Definition 2), its name is taken, it
        overlaps a region or obstacle, or it is adjacent (door at least
        ``min_door``) to no region of the map.
    """
    new = replace(m, regions=m.regions + (region,))
    validate_map(new, min_diameter)
    g = adjacency_graph(new, min_door)
    if m.regions and g.degree(region.name) == 0:
        raise InputError(f"new region {region.name!r} is not adjacent to the known map"
                         f" (no shared face of length >= {min_door:g}); Definition 6",
                         m.name)
    return new


def _components(geom, tol):
    polys = []
    for g in getattr(geom, "geoms", [geom]):
        if isinstance(g, Polygon) and g.area > tol:
            polys.append(g)
        elif isinstance(g, (MultiPolygon, GeometryCollection)):
            polys.extend(_components(g, tol))
    return polys


def partition(regions: Sequence[Region], boundary: Polygon | None = None,
              obstacles: Sequence[Region] = (), others: str = "others") -> Partition:
    """Overlay possibly overlapping regions into disjoint locations.

    This is LTLMoP's decomposition (``parseLP.checkOverLapping``): every
    non-empty cell of the arrangement of the regions (and of the free part
    of ``boundary`` not in any region, called ``others``) becomes a
    location; each region covers the locations inside it.  Cells inside an
    obstacle are dropped.  A location that lies in exactly one region and
    is its only piece takes the region's name, so a map of disjoint regions
    partitions into itself.

    Guaranteed: locations are pairwise disjoint (up to
    :data:`AREA_TOLERANCE`), and each region is the union of its locations
    minus obstacles.
    """
    allp = [r.polygon for r in regions] + [o.polygon for o in obstacles]
    if boundary is not None:
        allp.append(boundary)
    tol = _tol_area(allp)
    names = [r.name for r in regions]
    obst = unary_union([o.polygon for o in obstacles]) if obstacles else None
    # Cells of the arrangement: polygonize all the boundary lines.
    lines = unary_union([p.boundary for p in allp])
    cells = [c for c in polygonize(lines) if c.area > tol]
    groups: dict = {}
    for c in cells:
        pt = c.representative_point()
        if obst is not None and obst.contains(pt):
            continue
        if boundary is not None and not boundary.contains(pt):
            continue
        inside = tuple(n for n, r in zip(names, regions) if r.polygon.contains(pt))
        if not inside and boundary is None:
            continue
        groups.setdefault(inside, []).append(c)
    taken = set(names) | {o.name for o in obstacles}
    locations, members = [], {n: [] for n in names}
    used = set()

    order = sorted(groups, key=lambda k: (len(k) == 0, [names.index(n) for n in k]))
    pieces = [(key, _components(unary_union(groups[key]), tol)) for key in order]
    count = {n: sum(len(c) for k, c in pieces if n in k) for n in names}
    for key, comps in pieces:
        comps.sort(key=lambda p: (p.bounds[0], p.bounds[1]))
        if len(key) == 1 and count[key[0]] == len(comps) == 1:
            bases = [key[0]]           # the region is one location: same name
        else:
            base = "_and_".join(key) if len(key) > 1 else (
                f"{key[0]}_rest" if key else others)
            bases = [base] if len(comps) == 1 else [f"{base}_{k + 1}"
                                                    for k in range(len(comps))]
        for name, poly in zip(bases, comps):
            while name in used or (name in taken and name not in key):
                name += "_"
            used.add(name)
            locations.append(Region(name, poly))
            for n in key:
                members[n].append(name)
    return Partition(tuple(locations), tuple((n, tuple(v)) for n, v in members.items()))


def region_near(region: Region, distance: float, name: str | None = None) -> Region:
    """The area within ``distance`` of ``region`` (LTLMoP's "near R").

    The region itself is included (LTLMoP's ``overEstimate`` mode offsets
    each edge outward; mitred joins here do the same).
    """
    if distance < 0:
        raise InputError(f"near {region.name}: the distance cannot be negative")
    poly = region.polygon.buffer(distance, join_style="mitre", mitre_limit=4.0)
    return Region(name or f"near${region.name}${distance:g}", poly)


def region_between(a: Region, b: Region, name: str | None = None) -> Region:
    """The convex hull of ``a`` and ``b`` minus both (LTLMoP's "between A and B").

    Raises
    ------
    InputError
        When nothing lies between them.
    """
    hull = unary_union([a.polygon, b.polygon]).convex_hull
    diff = hull.difference(a.polygon).difference(b.polygon)
    parts = _components(diff, _tol_area([hull]))
    if not parts:
        raise InputError(f"nothing lies between {a.name!r} and {b.name!r}")
    poly = max(parts, key=lambda p: p.area)
    return Region(name or f"between${a.name}$and${b.name}$", poly)


# ----------------------------------------------------------------- generators

def grid_map(nx_: int, ny: int, cell: float = 1.0, prefix: str = "c") -> Map:
    """An ``nx_`` by ``ny`` grid of square regions named ``c{i}_{j}``."""
    regs = []
    for j in range(ny):
        for i in range(nx_):
            x, y = i * cell, j * cell
            regs.append(Region(f"{prefix}{i}_{j}", Polygon(
                [(x, y), (x + cell, y), (x + cell, y + cell), (x, y + cell)])))
    return Map(tuple(regs), name=f"grid{nx_}x{ny}")


def random_convex_partition(n: int, rng, size: float = 10.0, prefix: str = "r") -> Map:
    """A random partition of a square into ``n`` convex regions.

    Cuts the largest cell by a random line through an interior point until
    there are ``n`` cells; ``rng`` is a :class:`random.Random`.
    """
    cells = [Polygon([(0, 0), (size, 0), (size, size), (0, size)])]
    while len(cells) < n:
        cells.sort(key=lambda p: p.area)
        big = cells.pop()
        minx, miny, maxx, maxy = big.bounds
        for _ in range(50):
            c = big.centroid
            cx = c.x + (rng.random() - 0.5) * 0.5 * (maxx - minx)
            cy = c.y + (rng.random() - 0.5) * 0.5 * (maxy - miny)
            th = rng.random() * math.pi
            dx, dy = math.cos(th) * 4 * size, math.sin(th) * 4 * size
            # The half-plane left of the line, as a big polygon.
            nxv, nyv = -dy, dx
            half = Polygon([(cx - dx, cy - dy), (cx + dx, cy + dy),
                            (cx + dx + nxv, cy + dy + nyv), (cx - dx + nxv, cy - dy + nyv)])
            a, b = big.intersection(half), big.difference(half)
            if (isinstance(a, Polygon) and isinstance(b, Polygon)
                    and min(a.area, b.area) > 0.05 * big.area):
                # Coordinates on a 1e-9 grid, without the grid kept on the
                # polygons (a kept precision model rounds every later
                # operation, and a map read back from a file has none).
                cells += [Polygon(shapely.set_precision(p, 1e-9).exterior.coords)
                          for p in (a, b)]
                break
        else:
            cells.append(big)
            break
    cells.sort(key=lambda p: (round(p.centroid.x, 6), round(p.centroid.y, 6)))
    return Map(tuple(Region(f"{prefix}{i}", p) for i, p in enumerate(cells)),
               name=f"random{n}")


# ---------------------------------------------------------------- JSON/GeoJSON

def _ring(poly: Polygon) -> list:
    return [[float(x), float(y)] for x, y in list(poly.exterior.coords)[:-1]]


def map_to_json(m: Map) -> dict:
    """The gr1kit map document (``"format": "gr1kit-map"``) of ``m``."""
    return {
        "format": "gr1kit-map",
        "version": 1,
        "regions": [{"name": r.name, "polygon": _ring(r.polygon)} for r in m.regions],
        "obstacles": [{"name": r.name, "polygon": _ring(r.polygon)} for r in m.obstacles],
    }


def _region_items(items, where, source):
    out = []
    if not isinstance(items, list):
        raise SchemaError(f"{where}: expected a list of regions", source)
    for k, item in enumerate(items):
        if not isinstance(item, dict) or "name" not in item or "polygon" not in item:
            raise SchemaError(f"{where}[{k}]: expected {{'name': ..., 'polygon': [[x, y], ...]}}",
                              source)
        if not isinstance(item["name"], str):
            raise SchemaError(f"{where}[{k}].name: expected a string", source)
        try:
            out.append(make_region(item["name"], item["polygon"], item.get("holes", ())))
        except InputError as exc:
            raise SchemaError(f"{where}[{k}]: {exc.message}", source) from None
    return tuple(out)


def map_from_json(doc: Mapping, source: str = "<map>") -> Map:
    """Read a gr1kit map document or a GeoJSON FeatureCollection (unvalidated).

    Raises
    ------
    SchemaError
        A malformed document, naming the JSON path.
    """
    if not isinstance(doc, Mapping):
        raise SchemaError("$: a map must be a JSON object", source)
    if doc.get("type") == "FeatureCollection":
        return map_from_geojson(doc, source)
    if doc.get("format") not in (None, "gr1kit-map"):
        raise SchemaError(f"$.format: expected 'gr1kit-map', got {doc.get('format')!r}", source)
    if "regions" not in doc:
        raise SchemaError("$.regions: missing", source)
    regs = _region_items(doc["regions"], "$.regions", source)
    obs = _region_items(doc.get("obstacles", []), "$.obstacles", source)
    return Map(regs, obs, name=source)


def map_to_geojson(m: Map) -> dict:
    """``m`` as a GeoJSON FeatureCollection (``properties.name``, ``.obstacle``)."""
    feats = []
    for r, obst in [(r, False) for r in m.regions] + [(r, True) for r in m.obstacles]:
        feats.append({"type": "Feature", "properties": {"name": r.name, "obstacle": obst},
                      "geometry": mapping(r.polygon)})
    return {"type": "FeatureCollection", "features": feats}


def map_from_geojson(doc: Mapping, source: str = "<map>") -> Map:
    """Read a GeoJSON FeatureCollection of Polygon features.

    Each feature needs ``properties.name``; ``properties.obstacle: true``
    makes it an obstacle.
    """
    regs, obs = [], []
    feats = doc.get("features")
    if not isinstance(feats, list):
        raise SchemaError("$.features: expected a list", source)
    for k, f in enumerate(feats):
        where = f"$.features[{k}]"
        try:
            name = f["properties"]["name"]
            geom = shape(f["geometry"])
        except (KeyError, TypeError, ValueError, AttributeError,
                shapely.errors.ShapelyError) as exc:
            raise SchemaError(f"{where}: expected a Feature with properties.name and a"
                              f" Polygon geometry ({exc})", source) from None
        if not isinstance(geom, Polygon):
            raise SchemaError(f"{where}.geometry: expected a Polygon, got {geom.geom_type}",
                              source)
        (obs if f["properties"].get("obstacle") else regs).append(Region(str(name), geom))
    return Map(tuple(regs), tuple(obs), name=source)


def read_map(path: str) -> Map:
    """Read a map file (gr1kit map JSON or GeoJSON); not yet validated.

    Raises
    ------
    InputError
        Unreadable, not UTF-8, not JSON (with line and column), or not a map.
    """
    return map_from_json(read_json(path), path)


def write_map(m: Map, path: str, geojson: bool = False) -> None:
    """Write ``m`` as gr1kit map JSON (or GeoJSON with ``geojson``)."""
    doc = map_to_geojson(m) if geojson else map_to_json(m)
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")
