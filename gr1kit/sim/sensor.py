"""The new-region sensor of Sarid, Xu and Kress-Gazit, Section VI-A.

It scans the occupancy grid outward from the edges of the robot's region
that lie on the workspace boundary (Definition 5; a new region can emanate
only from those, Sec. V-B).  Along each such edge it looks for an opening:
a run of clear cells at least ``s*D`` long on the line just outside the
edge.  From an opening it advances parallel lines outward, one cell at a
time, each line keeping the longest clear run within the previous one,
until a line is not ``s*D`` wide; it records each line's start, end and
depth.  The region is then the rectangle on the edge of the chosen line's
width and depth, the line chosen for the largest area, width or depth
among those at least ``s*D`` deep.

Conservative, as the paper's: every cell the rectangle covers is *clear*
(free, with its eight neighbours free: :meth:`OccupancyGrid.clear`), none
lies in the known map, and the rectangle passes Definitions 2 and 6 as the
explorer checks them (a disc of ``s*D`` inside, no overlap, a door at least
``s*D`` wide with the robot's region).  It is *large* when its width or its
depth exceeds the threshold (``2*s*D`` in the paper), else *small*.

GEOS decides whether two edges overlap exactly, so a door on an edge that
is not parallel to an axis is found only where the rectangle's base lands
exactly on the edge; such an opening is otherwise passed over, never
reported wrongly.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.ops import unary_union

from ..errors import InputError
from ..maps import add_region, boundary_edges, make_region, shared_face_length, validate_region

__all__ = ["Line", "Candidate", "find_regions", "MAXIMIZE"]

#: What the region is chosen to maximise among the recorded lines.
MAXIMIZE = ("area", "width", "depth")


@dataclass(frozen=True)
class Line:
    """One scanned line: from ``start`` to ``end`` metres along the edge, at
    ``depth`` metres out from it."""

    start: float
    end: float
    depth: float

    @property
    def width(self) -> float:
        return self.end - self.start


@dataclass(frozen=True)
class Candidate:
    """A region the sensor found (not yet named).

    Attributes
    ----------
    polygon : shapely.geometry.Polygon
        The rectangle, its base on ``edge``.
    width, depth : float
        Along the edge and out from it, metres.
    kind : {"large", "small"}
    edge : ((x, y), (x, y))
        The boundary edge it emanates from.
    lines : tuple of Line
        Every line scanned from the opening.
    """

    polygon: Polygon
    width: float
    depth: float
    kind: str
    edge: tuple
    lines: tuple

    @property
    def area(self) -> float:
        return self.width * self.depth

    def details(self) -> tuple:
        """Return what the explorer records of the find (``Discovery.details``)."""
        return (("class", self.kind), ("width", round(self.width, 3)),
                ("depth", round(self.depth, 3)), ("area", round(self.area, 3)),
                ("edge", [[round(float(v), 6) for v in p] for p in self.edge]))


def _segments(geom) -> list:
    """The straight pieces of a (multi)line, collinear neighbours merged."""
    out = []
    for part in getattr(geom, "geoms", [geom]):
        if part.is_empty or part.geom_type not in ("LineString", "LinearRing"):
            continue
        pts = np.asarray(part.coords, dtype=float)
        run = [pts[0], pts[1]] if len(pts) > 1 else None
        for p in pts[2:]:
            a, b = run[0], run[1]
            d1, d2 = b - a, p - b
            cross = d1[0] * d2[1] - d1[1] * d2[0]
            if abs(cross) <= 1e-12 * max(1.0, np.hypot(*d1) * np.hypot(*d2)) \
                    and d1 @ d2 > 0:
                run[1] = p
            else:
                out.append((tuple(a), tuple(b)))
                run = [b, p]
        if run is not None:
            out.append((tuple(run[0]), tuple(run[1])))
    return [s for s in out if math.dist(*s) > 0]


def _runs(ok: np.ndarray) -> list:
    """``[(first, last), ...]`` of the runs of True in a 1-D bool array."""
    if not ok.any():
        return []
    d = np.diff(np.concatenate([[0], ok.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist()))


def find_regions(grid, known, region: str, min_width: float, threshold: float,
                 maximize: str = "area", max_depth: float = 4.0, name: str = "new") -> list:
    """Find the regions the sensor sees from ``region``, best first (largest area).

    Parameters
    ----------
    grid : OccupancyGrid
    known : Map
        The map the robot knows (the explorer's).
    region : str
        The robot's region.
    min_width : float
        ``s*D``.
    threshold : float
        Width or depth above which a region is *large*.
    maximize : {"area", "width", "depth"}
    max_depth : float
        How far out to scan (the laser's range).
    name : str
        The name the regions are checked under (Definitions 2 and 6).

    Returns
    -------
    list of Candidate
        At most one per opening; each passes Definitions 2 and 6 against
        ``known`` and covers clear cells only.
    """
    if maximize not in MAXIMIZE:
        raise ValueError(f"maximize: one of {', '.join(MAXIMIZE)}")
    here = known.region(region).polygon
    edges = boundary_edges(known).get(region)
    if edges is None or edges.is_empty:
        return []
    clear = grid.clear()
    union = unary_union([r.polygon for r in known.regions])
    shapely.prepare(union)
    h = grid.cell
    delta = h / 2.0
    lines_out = int(math.floor(max_depth / h + 1e-9))
    found = []
    for a, b in _segments(edges):
        a, b = np.asarray(a), np.asarray(b)
        length = float(np.hypot(*(b - a)))
        if length + 1e-9 < min_width:
            continue
        u = (b - a) / length
        n = np.array([-u[1], u[0]])
        mid = (a + b) / 2.0
        if here.contains(shapely.points(mid + 1e-6 * max(1.0, length) * n)):
            n = -n
        t = np.arange(int(math.floor(length / delta + 1e-9)) + 1) * delta
        depth = (np.arange(lines_out) + 0.5) * h
        px = a[0] + t[None, :] * u[0] + depth[:, None] * n[0]
        py = a[1] + t[None, :] * u[1] + depth[:, None] * n[1]
        rows, cols = grid.index(px, py)
        inside = (rows >= 0) & (rows < grid.height) & (cols >= 0) & (cols < grid.width)
        ok = np.zeros(px.shape, dtype=bool)
        ok[inside] = clear[rows[inside], cols[inside]]
        ok &= ~shapely.contains_xy(union, px, py)
        for j0, j1 in _runs(ok[0]):
            if (j1 - j0) * delta + 1e-9 < min_width:
                continue
            lines = _advance(ok, j0, j1, delta, h, min_width, t)
            cand = _choose(grid, clear, known, here, region, name, a, b, u, n, lines,
                           min_width, threshold, maximize)
            if cand is not None:
                found.append(cand)
    found.sort(key=lambda c: -c.area)
    return found


def _advance(ok, j0, j1, delta, h, min_width, t) -> list:
    """Advance lines outward from the opening ``[j0, j1]`` of line 0, each
    the longest clear run within the previous, until one is too narrow."""
    lines = [Line(float(t[j0]), float(t[j1]), h)]
    for k in range(1, ok.shape[0]):
        best = None
        for r0, r1 in _runs(ok[k, j0:j1 + 1]):
            if best is None or r1 - r0 > best[1] - best[0]:
                best = (r0, r1)
        if best is None or (best[1] - best[0]) * delta + 1e-9 < min_width:
            break
        j0, j1 = j0 + best[0], j0 + best[1]
        lines.append(Line(float(t[j0]), float(t[j1]), (k + 1) * h))
    return lines


def _choose(grid, clear, known, here, region, name, a, b, u, n, lines, min_width,
            threshold, maximize):
    """The best rectangle the lines allow that covers clear cells only and
    passes Definitions 2 and 6, or None."""
    deep = [ln for ln in lines if ln.depth + 1e-9 >= min_width]
    key = {"area": lambda ln: (ln.width * ln.depth, ln.depth),
           "width": lambda ln: (ln.width, ln.depth),
           "depth": lambda ln: (ln.depth, ln.width)}[maximize]
    length = float(np.hypot(*(b - a)))
    for ln in sorted(deep, key=key, reverse=True):
        p0 = _on_edge(a, b, u, ln.start, length)
        p1 = _on_edge(a, b, u, ln.end, length)
        poly = Polygon([p0, p1, p1 + ln.depth * n, p0 + ln.depth * n])
        if not _covers_clear_cells(grid, clear, poly):
            continue
        try:
            r = validate_region(make_region(name, list(poly.exterior.coords)[:-1]), min_width)
            add_region(known, r, min_width, min_width)
        except InputError:
            continue
        if shared_face_length(here, r.polygon) + 1e-9 < min_width * (1 - 1e-9):
            continue
        kind = "large" if ln.width > threshold or ln.depth > threshold else "small"
        return Candidate(r.polygon, ln.width, ln.depth, kind,
                         (tuple(map(float, a)), tuple(map(float, b))), tuple(lines))
    return None


def _on_edge(a, b, u, s, length):
    """The point ``s`` metres along the edge, its ends exact."""
    if s <= 0:
        return a.copy()
    if s >= length:
        return b.copy()
    return a + s * u


def _covers_clear_cells(grid, clear, poly) -> bool:
    """Whether every cell ``poly``'s interior meets is clear."""
    minx, miny, maxx, maxy = poly.bounds
    r0, c0 = grid.index(minx, miny)
    r1, c1 = grid.index(maxx, maxy)
    if r0 < 0 or c0 < 0 or r1 >= grid.height or c1 >= grid.width:
        return False
    rows, cols = np.mgrid[int(r0):int(r1) + 1, int(c0):int(c1) + 1]
    rows, cols = rows.ravel(), cols.ravel()
    c = grid.cell
    boxes = shapely.box(grid.x0 + cols * c, grid.y0 + rows * c,
                        grid.x0 + (cols + 1) * c, grid.y0 + (rows + 1) * c)
    core = poly.buffer(-1e-7 * max(1.0, c), join_style="mitre")
    meets = shapely.intersects(boxes, core)
    return bool(clear[rows[meets], cols[meets]].all())
