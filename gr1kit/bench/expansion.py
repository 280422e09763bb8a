"""Expansions of a known map (Definition 6): which regions are known at
first, and the order in which the hidden ones are found.

An :class:`Expansion` of a map starts from a connected known map ``P^0``
holding the robot's initial region, and reveals every other region once,
each next to a region already known, its *site*: the robot finds it from
there (Section V-B: a new region emanates from an edge of the region the
robot is in).  :func:`random_expansion` draws one; :func:`expansion_error`
checks one against the map, region by region, with
:func:`gr1kit.maps.add_region`.

Examples
--------
>>> import random
>>> from gr1kit.bench import floor_plan
>>> plan = floor_plan(6, random.Random(1))
>>> e = random_expansion(plan.map, 2, random.Random(1), min_width=plan.min_width)
>>> len(e.known) + len(e.reveals) == 6 and is_expansion(plan.map, e, plan.min_width)
True
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import networkx as nx

from ..errors import InputError
from ..maps import Map, add_region, adjacency_graph

__all__ = ["Expansion", "Reveal", "random_expansion", "grow_known", "reveal_order",
           "is_expansion", "expansion_error", "expansion_maps"]


@dataclass(frozen=True)
class Reveal:
    """One region found: ``region``, from the known region ``site``."""

    region: str
    site: str


@dataclass(frozen=True)
class Expansion:
    """A known map and the order its hidden regions are found in.

    Attributes
    ----------
    start : str
        The robot's initial region (Definition 3), in ``known``.
    known : tuple of str
        The regions of ``P^0``, in the map's order.
    reveals : tuple of Reveal
        Every other region, once, in the order found.
    """

    start: str
    known: tuple
    reveals: tuple

    @property
    def order(self) -> tuple:
        """The regions found, in order."""
        return tuple(r.region for r in self.reveals)


def random_expansion(m: Map, k: int, rng, *, min_width: float = 0.0, start: str | None = None,
                     sites: Callable[[str], bool] | None = None,
                     prefer: Callable[[list, list], list] | None = None) -> Expansion:
    """Draw a known map of ``k`` regions of ``m`` and an order for the rest.

    :func:`grow_known`, then :func:`reveal_order`.

    Parameters
    ----------
    m : Map
        The whole map; its adjacency graph at ``min_width`` must be connected.
    k : int
        ``1 <= k <= len(m.regions)``.
    rng : random.Random
    min_width : float
        ``s*D``: the narrowest door.
    start : str, optional
        The initial region; drawn when None.
    sites, prefer : callable, optional
        See :func:`reveal_order` and :func:`grow_known`.

    Returns
    -------
    Expansion
        Guaranteed: :func:`is_expansion` holds, and every site satisfies
        ``sites``.

    Raises
    ------
    InputError
        ``k`` out of range, a disconnected map, or hidden regions that no
        site can reach.
    """
    if start is None:
        start = m.names[rng.randrange(len(m.names))] if m.regions else None
    known = grow_known(m, k, rng, start, min_width=min_width, prefer=prefer)
    return Expansion(start, known, reveal_order(m, known, rng, min_width=min_width,
                                                 sites=sites))


def grow_known(m: Map, k: int, rng, start: str, *, min_width: float = 0.0,
               prefer: Callable[[list, list], list] | None = None) -> tuple:
    """Draw a connected known map of ``k`` regions of ``m`` around ``start``.

    It grows from ``start`` one region at a time, each next to one already
    known, all such equally likely.

    Parameters
    ----------
    prefer : callable, optional
        ``prefer(known, candidates)`` narrows the candidates for the next
        known region (a non-empty sub-list; both in the map's order).

    Returns
    -------
    tuple of str
        The known regions, in the map's order.

    Raises
    ------
    InputError
        ``k`` out of range, or ``start`` reaches fewer than ``k`` regions.
    """
    names = list(m.names)
    if not 1 <= k <= len(names):
        raise InputError(f"the known map needs 1 to {len(names)} regions, not {k}", m.name)
    g = adjacency_graph(m, min_width)
    known = [start]
    while len(known) < k:
        near = sorted({b for a in known for b in g.neighbors(a)} - set(known), key=names.index)
        if not near:
            raise InputError(f"the map is not connected: {len(known)} regions reach no"
                             " other", m.name)
        if prefer is not None:
            near = prefer(list(known), near)
        known.append(near[rng.randrange(len(near))])
    return tuple(n for n in names if n in known)


def reveal_order(m: Map, known, rng, *, min_width: float = 0.0,
                 sites: Callable[[str], bool] | None = None) -> tuple:
    """Draw the order in which the regions of ``m`` outside ``known`` are found.

    Each hidden region next to a known *site* is equally likely to be found
    next, from one of its known sites (also drawn).

    Parameters
    ----------
    sites : callable, optional
        ``sites(name)`` says whether a region may be a site (the robot is
        sure to come back to it); every region when None.

    Returns
    -------
    tuple of Reveal

    Raises
    ------
    InputError
        Hidden regions that no site reaches.
    """
    names = list(m.names)
    g = adjacency_graph(m, min_width)
    ok = sites or (lambda name: True)
    reveals = []
    seen = set(known)
    while len(seen) < len(names):
        frontier = [n for n in names if n not in seen
                    and any(s in seen and ok(s) for s in g.neighbors(n))]
        if not frontier:
            rest = ", ".join(n for n in names if n not in seen)
            raise InputError(f"no site reaches {rest}", m.name)
        region = frontier[rng.randrange(len(frontier))]
        where = [s for s in names if s in seen and ok(s) and g.has_edge(s, region)]
        reveals.append(Reveal(region, where[rng.randrange(len(where))]))
        seen.add(region)
    return tuple(reveals)


def expansion_maps(m: Map, e: Expansion) -> list:
    """Return the maps ``P^0, P^1, ...`` of ``e``: the known map, then one
    region more at each step (regions in the order they become known)."""
    byname = {r.name: r for r in m.regions}
    first = Map(tuple(byname[n] for n in e.known), m.obstacles, m.name)
    out = [first]
    for r in e.reveals:
        prev = out[-1]
        out.append(Map(prev.regions + (byname[r.region],), m.obstacles, m.name))
    return out


def expansion_error(m: Map, e: Expansion, min_width: float = 0.0) -> str | None:
    """Say why ``e`` is not an expansion of ``m`` by Definition 6, or None.

    ``e`` is one when ``P^0`` holds ``start`` and is connected, every
    region of ``m`` is known at first or found exactly once, and each
    region found meets Definition 2, overlaps nothing known and shares a
    door at least ``min_width`` wide with its site, a region already known
    (:func:`gr1kit.maps.add_region` accepts it).
    """
    found = [r.region for r in e.reveals]
    if e.start not in e.known:
        return f"the initial region {e.start} is not in the known map"
    everything = sorted(list(e.known) + found)
    if everything != sorted(m.names):
        twice = sorted({n for n in everything if everything.count(n) > 1})
        missing = sorted(set(m.names) - set(everything))
        return ("regions known or found twice: " + ", ".join(twice) if twice else
                "regions never known nor found: " + ", ".join(missing) if missing else
                "regions not in the map: " + ", ".join(sorted(set(everything) - set(m.names))))
    byname = {r.name: r for r in m.regions}
    known = Map(tuple(byname[n] for n in e.known), m.obstacles, m.name)
    if not nx.is_connected(adjacency_graph(known, min_width)):
        return "the known map is not connected"
    for k, r in enumerate(e.reveals, 1):
        if r.site not in known.names:
            return f"find {k}: {r.region}'s site {r.site} is not known yet"
        try:
            known = add_region(known, byname[r.region], min_width, min_width)
        except InputError as exc:
            return f"find {k}: {exc.message}"
        if not adjacency_graph(known, min_width).has_edge(r.site, r.region):
            return f"find {k}: {r.region} shares no door at least {min_width:g} wide with" \
                   f" its site {r.site}"
    return None


def is_expansion(m: Map, e: Expansion, min_width: float = 0.0) -> bool:
    """Whether ``e`` is an expansion of ``m`` by Definition 6 (see
    :func:`expansion_error`)."""
    return expansion_error(m, e, min_width) is None
