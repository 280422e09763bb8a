"""The new-region sensor (Section VI-A): what it finds in worlds made for
the purpose, and, over random worlds and noise levels, that every region it
reports lies in the true free space and opens onto the region it was found
from through a door at least s*D wide."""
import math

import numpy as np
from hypothesis import example, given, strategies as st
from shapely.geometry import box

from gr1kit.maps import Map, make_region, shared_face_length
from gr1kit.sim import Area, Laser, OccupancyGrid, World, find_regions

SD = 0.69


def _look(world, known, poses, noise=0.0, seed=0):
    """Scan from ``poses`` into a fresh grid; the regions seen from the first region."""
    laser = Laser(noise=noise)
    grid = OccupancyGrid(world.bounds)
    rng = np.random.default_rng(seed)
    for x, y, h in poses:
        grid.update(laser.scan(world.segments(0), x, y, h, rng), laser.error_bound)
    return find_regions(grid, known, known.regions[0].name, SD, 2 * SD)


def _hall(rooms):
    hall = make_region("hall", [(0, 0), (4, 0), (4, 2), (0, 2)])
    world = World(tuple([Area("hall", hall.polygon)]
                        + [Area(f"room{k}", box(*b)) for k, b in enumerate(rooms)]))
    return world, Map(regions=(hall,))


def _spin(x, y, n=12, start=0.0):
    """Scans turning on the spot (a cell reads free after three misses)."""
    return [(x, y, start + 2 * math.pi * k / n) for k in range(n)]


def test_a_room_open_along_its_side_is_found_whole_and_classed_by_size():
    world, known = _hall([(1, 2, 3, 3.2)])
    (c,) = _look(world, known, _spin(2, 1))
    assert c.kind == "large"                      # 1.8 wide > 2 s D = 1.38
    minx, miny, maxx, maxy = c.polygon.bounds
    assert miny == 2 and 1 <= minx < 1.3 and 2.7 < maxx <= 3 and 2.9 < maxy <= 3.2
    assert shared_face_length(known.regions[0].polygon, c.polygon) >= SD
    assert c.lines and all(ln.width >= SD for ln in c.lines)
    assert dict(c.details())["class"] == "large"


def test_a_small_room_is_small_and_a_narrow_gap_is_no_room():
    world, known = _hall([(1, 2, 2.2, 3), (3.2, 2, 3.7, 3.5)])   # 1.2 x 1; 0.5 wide
    found = _look(world, known, _spin(2, 1))
    assert [c.kind for c in found] == ["small"]
    assert found[0].polygon.bounds[2] <= 2.2


def test_unknown_space_is_not_free():
    """Scanned only towards the floor's other side, the room is not seen."""
    world, known = _hall([(1, 2, 3, 3.2)])
    assert _look(world, known, [(2, 1, -math.pi / 2)]) == []


def test_a_closed_door_hides_a_room_until_it_opens():
    from gr1kit.sim import Door
    hall = make_region("hall", [(0, 0), (4, 0), (4, 2), (0, 2)])
    world = World((Area("hall", hall.polygon), Area("room", box(1, 2, 3, 3.2))),
                  doors=(Door("d", box(1, 2, 3, 2.1), 10.0),))
    laser, grid = Laser(), OccupancyGrid(world.bounds)
    for t in (0.0, 5.0):
        grid.update(laser.scan(world.segments(t), 2, 1, math.pi / 2), 0.0)
    assert find_regions(grid, Map(regions=(hall,)), "hall", SD, 2 * SD) == []
    for t in np.arange(10.0, 12.0, 0.1):
        grid.update(laser.scan(world.segments(t), 2, 1, math.pi / 2), 0.0)
    (c,) = find_regions(grid, Map(regions=(hall,)), "hall", SD, 2 * SD)
    assert c.polygon.bounds[3] > 3


@st.composite
def worlds(draw):
    """A hall and up to four rooms, one per side, each opening onto the hall
    along its side or through a door in a wall 0.2 to 0.5 thick; walls and
    rooms off the grid's lines; a pillar in some rooms."""
    off = draw(st.floats(0, 0.1))
    w, h = draw(st.floats(1.5, 4.5)), draw(st.floats(1.5, 3.5))
    hall = make_region("hall", [(off, off), (off + w, off), (off + w, off + h), (off, off + h)])
    areas, solid = [Area("hall", hall.polygon)], []
    for side in range(4):
        if not draw(st.booleans()):
            continue
        length = w if side % 2 == 0 else h
        a = draw(st.floats(0, length - 0.5))
        b = draw(st.floats(a + 0.5, length))
        depth = draw(st.floats(0.4, 3.0))
        wall = draw(st.sampled_from([0.0, 0.2, 0.35, 0.5]))
        d0 = draw(st.floats(a, a + (b - a) / 3))
        d1 = draw(st.floats(d0 + 0.3, b))
        if side == 0:     # below
            room = box(off + a, off - wall - depth, off + b, off - wall)
            door = box(off + d0, off - wall, off + d1, off)
        elif side == 1:   # right
            room = box(off + w + wall, off + a, off + w + wall + depth, off + b)
            door = box(off + w, off + d0, off + w + wall, off + d1)
        elif side == 2:   # above
            room = box(off + a, off + h + wall, off + b, off + h + wall + depth)
            door = box(off + d0, off + h, off + d1, off + h + wall)
        else:             # left
            room = box(off - wall - depth, off + a, off - wall, off + b)
            door = box(off - wall, off + d0, off, off + d1)
        areas.append(Area(f"room{side}", room))
        if wall:
            areas.append(Area(f"door{side}", door))
        if depth > 1.2 and draw(st.booleans()):
            c = room.centroid
            solid.append(Area(f"pillar{side}", box(c.x - 0.15, c.y - 0.15, c.x + 0.15,
                                                   c.y + 0.15)))
    poses = draw(st.lists(st.tuples(st.floats(0.3, w - 0.3), st.floats(0.3, h - 0.3),
                                    st.floats(-math.pi, math.pi)), min_size=1, max_size=6))
    poses = [p for x, y, t in poses for p in _spin(off + x, off + y, 6, t)]
    return World(tuple(areas), tuple(solid)), Map(regions=(hall,)), poses


@given(worlds(), st.sampled_from([0.0, 0.005, 0.02, 0.05]), st.integers(0, 3))
@example(_hall([(1, 2, 3, 3.2)]) + (_spin(2, 1),), 0.05, 0)
def test_every_region_found_is_free_and_opens_onto_its_region(world_map_poses, noise, seed):
    world, known, poses = world_map_poses
    free = world.free_space(0)
    hall = known.regions[0].polygon
    for c in _look(world, known, poses, noise, seed):
        assert c.polygon.difference(free).area <= 1e-9, (c.polygon.wkt, noise)
        assert c.polygon.intersection(hall).area <= 1e-9
        assert shared_face_length(hall, c.polygon) >= SD * (1 - 1e-9)
        assert c.width >= SD - 1e-9 and c.depth >= SD - 1e-9
        assert c.kind == ("large" if max(c.width, c.depth) > 2 * SD else "small")
