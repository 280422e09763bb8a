"""The simulator's parts: the laser against the walls, the occupancy grid,
the region-to-region motion controller."""
import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point, box
from shapely.ops import unary_union

from gr1kit.errors import InputError
from gr1kit.sim import (FREE, OCCUPIED, UNKNOWN, Area, Door, Drive, Laser, OccupancyGrid, Pose,
                        Robot, World, cast, plan, target_point)

ROOM = World((Area("room", box(0, 0, 4, 3)),), doors=(Door("d", box(1, 2.8, 2, 3), 5.0),))


def test_beams_meet_the_nearest_wall():
    angles = np.radians([0, 90, 180, 270, 45])
    r, hit = cast(ROOM.segments(0), 1.0, 1.0, angles, 10.0)
    assert np.allclose(r, [3.0, 1.8, 1.0, 1.0, 2 * math.sqrt(2)])   # 45: past the door
    assert hit.all()
    # Past the open door the beam goes on to the room's far wall.
    r, hit = cast(ROOM.segments(6), 1.5, 1.0, np.radians([90]), 10.0)
    assert np.isclose(r[0], 2.0) and hit[0]
    r, hit = cast(ROOM.segments(0), 1.0, 1.0, np.radians([0]), 2.0)
    assert r[0] == 2.0 and not hit[0]


def test_the_laser_is_the_papers_and_its_noise_is_bounded_and_seeded():
    laser = Laser(noise=0.02)
    assert len(laser.angles) == 667
    assert np.isclose(np.degrees(laser.angles[-1]), 666 * 0.36 / 2)      # centred
    assert np.allclose(laser.angles, -laser.angles[::-1])
    exact = Laser().scan(ROOM.segments(0), 2, 1.5, 0.3)
    a = laser.scan(ROOM.segments(0), 2, 1.5, 0.3, np.random.default_rng(7))
    b = laser.scan(ROOM.segments(0), 2, 1.5, 0.3, np.random.default_rng(7))
    c = laser.scan(ROOM.segments(0), 2, 1.5, 0.3, np.random.default_rng(8))
    assert np.array_equal(a.ranges, b.ranges) and not np.array_equal(a.ranges, c.ranges)
    err = np.abs(a.ranges - exact.ranges)
    assert err.max() <= laser.error_bound + 1e-12 and err.max() > 0


def test_the_grid_reads_free_occupied_and_unknown():
    laser, grid = Laser(), OccupancyGrid((-1, -1, 5, 4))
    for k in range(12):
        grid.update(laser.scan(ROOM.segments(0), 2, 1.5, k * math.pi / 6), 0.0)

    def at(x, y):
        r, c = grid.index(x, y)
        return grid.states()[int(r), int(c)]
    assert at(2.05, 1.55) == FREE and at(0.35, 2.65) == FREE
    assert at(-0.05, 1.55) == OCCUPIED and at(4.05, 0.55) == OCCUPIED   # the walls
    assert at(1.55, 2.85) == OCCUPIED                                     # the closed door
    assert at(-0.55, 1.55) == UNKNOWN and at(1.55, 3.45) == UNKNOWN      # behind them
    clear = grid.clear()
    r, c = grid.index(0.05, 1.55)
    assert at(0.05, 1.55) == FREE and not clear[int(r), int(c)]   # next to a wall
    # The door opens: its cells read free after a few scans, the space beyond is seen.
    for k in range(15):
        grid.update(laser.scan(ROOM.segments(6), 1.5, 1.5, math.pi / 2), 0.0)
    assert at(1.55, 2.85) == FREE and at(1.55, 2.95) == FREE


def test_a_noisy_beam_frees_no_cell_behind_its_wall():
    laser, grid = Laser(noise=0.05), OccupancyGrid((-1, -1, 5, 4))
    rng = np.random.default_rng(0)
    for k in range(200):
        grid.update(laser.scan(ROOM.segments(0), 2, 1.5, k * 0.1, rng), laser.error_bound)
    rows, cols = np.nonzero(grid.states() == FREE)
    c = grid.cell
    cells = [box(grid.x0 + j * c, grid.y0 + i * c, grid.x0 + (j + 1) * c, grid.y0 + (i + 1) * c)
             for i, j in zip(rows, cols)]
    outside = unary_union(cells).difference(box(0, 0, 4, 3))
    assert outside.area == 0


L_SHAPE = (box(0, 0, 6, 1.5), box(4.5, 1.5, 6, 5))


def test_the_robot_drives_through_the_door_and_never_leaves_the_two_regions():
    robot = Robot(diameter=0.46, speed=0.5, turn_rate=math.radians(90))
    here, there = L_SHAPE
    goal = target_point(there, robot.radius)
    path = plan(here, there, (0.5, 0.5), goal, robot.radius)
    assert len(path) >= 2 and path[-1] == goal          # it turns the corner
    union = unary_union(L_SHAPE)
    drive = Drive(robot, Pose(0.5, 0.5, math.pi), path)
    poses = [drive.pose]
    while not drive.arrived:
        poses.append(drive.tick(0.1))
        assert len(poses) < 1000
    for a, b in zip(poses, poses[1:]):
        moved = math.dist((a.x, a.y), (b.x, b.y))
        turned = abs((b.heading - a.heading + math.pi) % (2 * math.pi) - math.pi)
        assert moved <= 0.05 + 1e-9 and turned <= math.radians(9) + 1e-9
        assert not (moved > 1e-12 and turned > 1e-12)       # turn on the spot, then drive
        seg = LineString([(a.x, a.y), (b.x, b.y)]) if moved else Point(a.x, a.y)
        assert union.buffer(1e-6).covers(seg.buffer(robot.radius))
    assert (poses[-1].x, poses[-1].y) == goal and there.contains(Point(goal))


def test_a_door_narrower_than_the_robot_stops_it():
    here, there = box(0, 0, 2, 2), box(2, 1.8, 4, 4)       # 0.2 of shared edge
    with pytest.raises(InputError, match="no path"):
        plan(here, there, (1, 1), target_point(there, 0.23), 0.23)


def test_the_target_is_the_centroid_unless_it_is_near_a_wall():
    assert target_point(box(0, 0, 4, 2), 0.23) == (2.0, 1.0)
    ell = unary_union([box(0, 0, 4, 0.8), box(0, 0, 0.8, 4)])   # centroid near the corner
    x, y = target_point(ell, 0.23)
    assert ell.exterior.distance(Point(x, y)) >= 0.35
