"""The simulated world: a floor plan with walls, obstacles and doors that open.

The free space at time *t* is the union of the floor's areas and of the
doors open at *t*, less the obstacles and the doors still closed; all the
rest of the plane is wall.  The laser sees the boundary of that free space
(:meth:`World.segments`), which changes only when a door opens, so the
segments are computed once per set of open doors.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import unary_union

__all__ = ["Area", "Door", "World"]


@dataclass(frozen=True)
class Area:
    """A named piece of the floor (a polygon of free space) or an obstacle."""

    name: str
    polygon: Polygon


@dataclass(frozen=True)
class Door:
    """A polygon of the floor that is solid until ``opens_at`` seconds."""

    name: str
    polygon: Polygon
    opens_at: float


@dataclass(frozen=True)
class World:
    """The true floor plan (what the robot does not know).

    Parameters
    ----------
    areas : tuple of Area
        Their union is the floor's free space (with the doors, once open).
    obstacles : tuple of Area
        Solid shapes on the floor.
    doors : tuple of Door
    """

    areas: tuple
    obstacles: tuple = ()
    doors: tuple = ()
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def open_doors(self, t: float) -> tuple:
        """Return the names of the doors open at time ``t``."""
        return tuple(d.name for d in self.doors if d.opens_at <= t)

    def free_space(self, t: float):
        """Return the free space at time ``t`` (a shapely (Multi)Polygon)."""
        return self._state(t)[0]

    def segments(self, t: float) -> np.ndarray:
        """Return the walls' edges at time ``t``: an ``(n, 4)`` array ``x1 y1 x2 y2``."""
        return self._state(t)[1]

    def _state(self, t: float):
        key = self.open_doors(t)
        got = self._cache.get(key)
        if got is None:
            floor = unary_union([a.polygon for a in self.areas]
                                + [d.polygon for d in self.doors if d.name in key])
            solid = [o.polygon for o in self.obstacles] + [d.polygon for d in self.doors
                                                          if d.name not in key]
            free = floor.difference(unary_union(solid)) if solid else floor
            rings = shapely.get_rings(shapely.get_parts(free))
            coords = [np.asarray(r.coords) for r in rings]
            segs = np.concatenate([np.hstack([c[:-1], c[1:]]) for c in coords]) \
                if coords else np.zeros((0, 4))
            got = (free, np.ascontiguousarray(segs, dtype=float))
            self._cache[key] = got
        return got

    def sees(self, a, b, t: float) -> bool:
        """Tell whether the straight line from point ``a`` to point ``b``
        runs in the free space at time ``t`` (nothing solid between)."""
        free = self.free_space(t)
        line = LineString([a, b]) if tuple(a) != tuple(b) else Point(a)
        return bool(free.buffer(1e-9).covers(line))

    def area_at(self, point) -> str | None:
        """Return the name of the area holding ``point`` (the first, in order), or None."""
        p = Point(point)
        for a in self.areas:
            if a.polygon.covers(p):
                return a.name
        return None

    @property
    def bounds(self) -> tuple:
        """``(minx, miny, maxx, maxy)`` of the floor."""
        return unary_union([a.polygon for a in self.areas]
                           + [d.polygon for d in self.doors]).bounds
