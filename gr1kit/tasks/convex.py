"""Convex pieces of non-convex locations: LTLMoP's ``convexify`` option.

LTLMoP (``parseLP.decomp``, the MP5 algorithm) splits every decomposed
region that is not convex, or has holes, into convex pieces, because its
motion controllers drive the robot straight across one convex piece at a
time.  The pieces are locations of their own, so crossing a non-convex
region takes several steps of the game, and the environment moves at
each: a specification can be realizable on the unsplit map and not on the
split one (a sensor that forces the robot out of a region at once, met
while the robot is in a piece that touches no other region).  Honouring
the option therefore splits here too.

The pieces are Hertel and Mehlhorn's: a constrained Delaunay triangulation
of the polygon, then neighbouring pieces merged while their union stays
convex, in a fixed order (at most four times the minimum number of convex
pieces).  They are not MP5's pieces, so the adjacency of the pieces can
differ from LTLMoP's; the regions they make up and which regions touch are
the same.
"""
from __future__ import annotations

import shapely
from shapely.geometry import Polygon
from shapely.ops import unary_union

__all__ = ["is_convex", "convex_pieces"]


def _tol(poly: Polygon) -> float:
    return 1e-9 * max(poly.area, 1.0)


def is_convex(poly: Polygon) -> bool:
    """Whether ``poly`` is convex (no holes, as large as its convex hull)."""
    return not poly.interiors and poly.convex_hull.area - poly.area <= _tol(poly)


def convex_pieces(poly: Polygon) -> list:
    """Split ``poly`` into convex polygons that tile it.

    Guaranteed: every piece is convex (:func:`is_convex`), pieces meet only
    along their boundaries, their union is ``poly`` (up to rounding), and a
    convex ``poly`` is returned whole.  The result is the same for the same
    polygon (pieces ordered by their lower-left corner).
    """
    if is_convex(poly):
        return [poly]
    tol = _tol(poly)
    tris = [t for t in shapely.constrained_delaunay_triangles(poly).geoms if t.area > tol]
    pieces = sorted(tris, key=lambda p: (p.bounds[0], p.bounds[1], p.bounds[2], p.bounds[3]))
    merged = True
    while merged:
        merged = False
        for i in range(len(pieces)):
            for j in range(i + 1, len(pieces)):
                a, b = pieces[i], pieces[j]
                if a.intersection(b).length <= tol:
                    continue            # no shared edge
                u = unary_union([a, b])
                if isinstance(u, Polygon) and is_convex(u):
                    pieces[i] = u
                    del pieces[j]
                    merged = True
                    break
            if merged:
                break
    return sorted((shapely.normalize(p) for p in pieces),
                  key=lambda p: (p.bounds[0], p.bounds[1], p.bounds[2], p.bounds[3]))
