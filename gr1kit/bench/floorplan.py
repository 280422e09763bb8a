"""Random floor plans: halls and rooms as polygons, joined by doors.

A plan is drawn on a grid of square cells.  Halls are whole cells (or two
cells in a row) and form one connected corridor; every room fills one cell
inside a wall and opens onto a hall through a door, a tab of the room's
polygon across the wall; some rooms also open onto a neighbouring room.
So each hall is a rectangle, each room a simple non-convex polygon, and
the doors are the only faces two regions share (a wall keeps the other
sides apart).  Every coordinate is a multiple of a quarter of a unit,
exact in binary floating point, so that the shared faces survive a trip
through JSON exactly.

The guarantees (for the default sizes and ``min_width`` up to 0.75):
every region meets Definition 2 for ``s*D = min_width``; no two regions
overlap; the adjacency graph at ``min_width`` is connected and its edges
are exactly :attr:`FloorPlan.doors`; every room is adjacent to at least
one hall; the halls alone are connected.  The same ``rng`` state gives the
same plan.

Examples
--------
>>> import random
>>> from gr1kit.maps import adjacency_graph, validate_map
>>> plan = floor_plan(8, random.Random(3))
>>> len(plan.map.regions), validate_map(plan.map, plan.min_width) is plan.map
(8, True)
>>> sorted(map(tuple, map(sorted, adjacency_graph(plan.map, plan.min_width).edges()))) \\
...     == sorted((a, b) for a, b, _ in plan.doors)
True
"""
from __future__ import annotations

from dataclasses import dataclass

from shapely.geometry import Polygon, box
from shapely.ops import unary_union

from ..errors import InputError
from ..maps import Map, Region

__all__ = ["FloorPlan", "floor_plan", "HALL", "ROOM"]

HALL = "hall"
ROOM = "room"

#: The cell's side, the wall's thickness, the door widths (all multiples of 1/4).
CELL = 4.0
WALL = 0.25
DOOR_WIDTHS = (0.75, 1.0, 1.5)
_GRID = 0.25
_STEPS = ((1, 0), (0, 1), (-1, 0), (0, -1))


@dataclass(frozen=True)
class FloorPlan:
    """A floor plan: its map, what each region is, and its doors.

    Attributes
    ----------
    map : gr1kit.maps.Map
        Halls first (``hall1``, ``hall2``, ...), then rooms (``room1``, ...).
    kinds : tuple of (str, str)
        Each region's name and :data:`HALL` or :data:`ROOM`, in map order.
    doors : tuple of (str, str, float)
        Each door: the two regions (in map order) and its width.
    min_width : float
        The ``s*D`` the plan is drawn for: every door is at least this wide.
    """

    map: Map
    kinds: tuple
    doors: tuple
    min_width: float

    def kind(self, name: str) -> str:
        """Return :data:`HALL` or :data:`ROOM` for the region ``name``."""
        return dict(self.kinds)[name]

    def names(self, kind: str) -> tuple:
        """Return the names of the regions of ``kind``, in map order."""
        return tuple(n for n, k in self.kinds if k == kind)

    def hall_of(self, room: str) -> str:
        """Return the hall the door of ``room`` opens onto."""
        return next(a for a, b, _ in self.doors if b == room and self.kind(a) == HALL)

    def neighbours(self, name: str) -> tuple:
        """Return the regions a door joins to ``name``, in map order."""
        near = {b for a, b, _ in self.doors if a == name} | {
            a for a, b, _ in self.doors if b == name}
        return tuple(n for n in self.map.names if n in near)


def floor_plan(n: int, rng, *, hall_share: tuple = (0.25, 0.4), inner_doors: float = 0.15,
               long_halls: float = 0.3, min_width: float = 0.5) -> FloorPlan:
    """Draw a floor plan of ``n`` regions.

    Parameters
    ----------
    n : int
        The number of regions (halls and rooms), at least 1.
    rng : random.Random
        The source of every choice (``hypothesis.strategies.randoms()``
        works too, and shrinks).
    hall_share : (float, float)
        The share of halls among the regions is drawn from this range (at
        least one hall).
    inner_doors : float
        The chance that two rooms side by side share a door.
    long_halls : float
        The chance that a hall grows a second cell in a row.
    min_width : float
        ``s*D``: doors narrower than this are not drawn.

    Raises
    ------
    InputError
        ``n < 1``, or ``min_width`` wider than the widest door.
    """
    if n < 1:
        raise InputError(f"a floor plan needs at least one region, not {n}")
    widths = tuple(w for w in DOOR_WIDTHS if w >= min_width)
    if not widths:
        raise InputError(f"min_width {min_width:g} is wider than every door"
                         f" ({max(DOOR_WIDTHS):g})")
    lo, hi = hall_share
    want_halls = max(1, min(n, round(n * (lo + (hi - lo) * rng.random()))))
    halls, cell_hall = _grow_halls(n, want_halls, rng, long_halls)
    rooms = _place_rooms(n - len(halls), halls, cell_hall, rng)
    return _build(halls, rooms, cell_hall, rng, widths, inner_doors, min_width)


def _free_sides(cell_hall, occupied):
    """Cells next to a hall cell and not taken, in a fixed order."""
    out = []
    for (i, j) in sorted(cell_hall):
        for di, dj in _STEPS:
            c = (i + di, j + dj)
            if c not in occupied and c not in out:
                out.append(c)
    return out


def _grow_halls(n, want, rng, long_halls):
    """Hall regions (lists of cells) grown as one corridor from (0, 0), until
    there are ``want`` of them and room for the ``n - want`` rooms."""
    halls = [[(0, 0)]]
    cell_hall = {(0, 0): 0}
    heading = {0: _STEPS[rng.randrange(4)]}
    while True:
        rooms = n - len(halls)
        if len(halls) >= want and len(_free_sides(cell_hall, cell_hall)) >= rooms:
            return halls, cell_hall
        for _ in range(64):
            h = rng.randrange(len(halls))
            end = halls[h][-1]
            # Corridors mostly run straight on; sometimes they turn or branch.
            step = heading[h] if rng.random() < 0.6 else _STEPS[rng.randrange(4)]
            c = (end[0] + step[0], end[1] + step[1])
            if c in cell_hall or _crowded(c, cell_hall):
                continue
            if len(halls[h]) == 1 and step == heading[h] and len(halls) > 1 \
                    and rng.random() < long_halls:
                halls[h].append(c)                 # a long hall: two cells in a row
                cell_hall[c] = h
            else:
                halls.append([c])
                cell_hall[c] = len(halls) - 1
                heading[len(halls) - 1] = step
            break
        else:   # every end is boxed in: branch from any hall cell instead
            cells = sorted(cell_hall)
            i, j = cells[rng.randrange(len(cells))]
            di, dj = _STEPS[rng.randrange(4)]
            c = (i + di, j + dj)
            if c not in cell_hall and not _crowded(c, cell_hall):
                halls.append([c])
                cell_hall[c] = len(halls) - 1
                heading[len(halls) - 1] = (di, dj)


def _crowded(c, cell_hall) -> bool:
    """Whether a hall at ``c`` would close a 2 x 2 block of hall cells
    (corridors stay one cell wide, so that rooms line them)."""
    i, j = c
    for di in (-1, 1):
        for dj in (-1, 1):
            if {(i + di, j), (i, j + dj), (i + di, j + dj)} <= cell_hall.keys():
                return True
    return False


def _place_rooms(count, halls, cell_hall, rng):
    """``count`` room cells, each beside a hall; each with the hall cell its
    door opens onto."""
    taken = set(cell_hall)
    rooms = []
    while len(rooms) < count:
        free = _free_sides(cell_hall, taken)
        c = free[rng.randrange(len(free))]
        onto = [(c[0] + di, c[1] + dj) for di, dj in _STEPS
                if (c[0] + di, c[1] + dj) in cell_hall]
        rooms.append((c, onto[rng.randrange(len(onto))]))
        taken.add(c)
    return rooms


def _snap(x: float) -> float:
    return round(x / _GRID) * _GRID


def _tab(cell, toward, width, rng, reach):
    """The door from the room in ``cell`` toward the neighbouring cell
    ``toward``: a rectangle ``width`` wide across the wall, reaching
    ``reach`` beyond the room's side (the wall, or the wall and the
    neighbour's wall)."""
    (i, j), (ti, tj) = cell, toward
    x0, y0 = i * CELL + WALL, j * CELL + WALL
    side = CELL - 2 * WALL
    at = _snap(rng.random() * (side - width)) + width / 2   # along the side
    half = width / 2
    if ti != i:                     # east or west
        y = y0 + at
        x = x0 + side if ti > i else x0
        lo, hi = (x, x + reach) if ti > i else (x - reach, x)
        return box(lo, y - half, hi, y + half)
    x = x0 + at
    y = y0 + side if tj > j else y0
    lo, hi = (y, y + reach) if tj > j else (y - reach, y)
    return box(x - half, lo, x + half, hi)


def _build(halls, rooms, cell_hall, rng, widths, inner_doors, min_width) -> FloorPlan:
    hall_names = [f"hall{k + 1}" for k in range(len(halls))]
    room_names = [f"room{k + 1}" for k in range(len(rooms))]
    shapes = {}
    for name, cells in zip(hall_names, halls):
        shapes[name] = unary_union([box(i * CELL, j * CELL, (i + 1) * CELL, (j + 1) * CELL)
                                    for i, j in cells])
    doors = []
    for (i, j), h in sorted(cell_hall.items()):     # halls side by side: open
        for di, dj in _STEPS[:2]:
            other = cell_hall.get((i + di, j + dj))
            if other is not None and other != h and not any(
                    {a, b} == {hall_names[h], hall_names[other]} for a, b, _ in doors):
                doors.append((hall_names[h], hall_names[other], CELL))
    room_at = {c: name for name, (c, _) in zip(room_names, rooms)}
    parts = {}
    for name, (c, onto) in zip(room_names, rooms):
        i, j = c
        body = box(i * CELL + WALL, j * CELL + WALL, (i + 1) * CELL - WALL,
                   (j + 1) * CELL - WALL)
        w = widths[rng.randrange(len(widths))]
        parts[name] = [body, _tab(c, onto, w, rng, WALL)]
        doors.append((hall_names[cell_hall[onto]], name, w))
    # Doors between rooms side by side: the first room's tab crosses both walls.
    for name, (c, _) in zip(room_names, rooms):
        for di, dj in _STEPS[:2]:
            other = room_at.get((c[0] + di, c[1] + dj))
            if other is not None and rng.random() < inner_doors:
                w = widths[rng.randrange(len(widths))]
                parts[name].append(_tab(c, (c[0] + di, c[1] + dj), w, rng, 2 * WALL))
                doors.append((name, other, w))
    for name in room_names:
        shapes[name] = unary_union(parts[name])
    order = hall_names + room_names
    regions = tuple(Region(name, _polygon(shapes[name])) for name in order)
    rank = {n: k for k, n in enumerate(order)}
    doors = tuple(sorted(((a, b, w) if rank[a] < rank[b] else (b, a, w) for a, b, w in doors),
                         key=lambda d: (rank[d[0]], rank[d[1]])))
    kinds = tuple((n, HALL) for n in hall_names) + tuple((n, ROOM) for n in room_names)
    return FloorPlan(Map(regions, name=f"floorplan{len(order)}"), kinds, doors, min_width)


def _polygon(shape) -> Polygon:
    """``shape`` as one polygon without the collinear vertices a union leaves."""
    assert isinstance(shape, Polygon) and not shape.interiors, shape.wkt
    return Polygon(shape.exterior.coords).simplify(0)
