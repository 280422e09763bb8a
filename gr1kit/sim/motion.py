"""The robot's motion: a disc on differential-drive wheels, and the
controller that drives it from region to region (paper Sec. II-C).

:func:`plan` gives the shortest path from the robot's position to the
target point of the next region that keeps the whole disc inside the union
of the two regions: the union shrunk by the robot's radius, and a path in
it found on the visibility graph of its corners.  The robot follows the
path by turning on the spot towards each corner and then driving straight
to it, so it never leaves the path.  Arrival is reaching the target: the
region's centroid, or the centre of its largest inscribed circle when the
centroid is too close to a wall.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString, Point
from shapely.ops import unary_union

from ..errors import InputError

__all__ = ["Pose", "Robot", "plan", "target_point", "Drive"]


@dataclass(frozen=True)
class Pose:
    """Position (metres) and heading (radians)."""

    x: float
    y: float
    heading: float


@dataclass(frozen=True)
class Robot:
    """The robot's size and speeds.

    Attributes
    ----------
    diameter : float
        ``D``, metres.
    speed : float
        Top speed, metres per second.
    turn_rate : float
        Top turning speed, radians per second.
    dwell : float
        How long a step that stays in its region lasts, seconds.
    """

    diameter: float
    speed: float = 0.5
    turn_rate: float = math.radians(90.0)
    dwell: float = 1.0

    @property
    def radius(self) -> float:
        return self.diameter / 2.0


def _shrunk(polygon, radius):
    return polygon.buffer(-radius, join_style="mitre", mitre_limit=10.0)


def target_point(polygon, radius: float) -> tuple:
    """Choose where the robot goes in a region: its centroid if the disc
    fits there with room to spare, else the centre of the largest
    inscribed circle."""
    c = polygon.centroid
    if polygon.contains(c) and polygon.exterior.distance(c) >= 1.5 * radius:
        return (float(c.x), float(c.y))
    mic = shapely.maximum_inscribed_circle(polygon, 1e-3 * math.sqrt(polygon.area))
    x, y = mic.coords[0]
    return (float(x), float(y))


def plan(here, there, start: tuple, goal: tuple, radius: float) -> list:
    """Plan the path from ``start`` to ``goal`` for a disc of ``radius``
    inside the union of polygons ``here`` and ``there``.

    Returns
    -------
    list of (x, y)
        The corners to drive to, ``goal`` last (``start`` not included).

    Raises
    ------
    InputError
        No such path (the regions' door is narrower than the robot, or a
        region pinches it off).
    """
    room = unary_union([here, there]).buffer(1e-9)
    free = _shrunk(room, radius)
    a, b = Point(start), Point(goal)
    tol = free.buffer(1e-7)
    if not tol.covers(a) or not tol.covers(b):
        raise InputError(f"the robot (radius {radius:g}) does not fit at"
                         f" {start if not tol.covers(a) else goal}")
    if tol.covers(LineString([start, goal])):
        return [tuple(goal)]
    corners = [tuple(p) for ring in shapely.get_rings(shapely.get_parts(free))
               for p in np.asarray(ring.coords)[:-1]]
    nodes = [tuple(start), tuple(goal)] + corners
    shapely.prepare(tol)
    g = nx.Graph()
    g.add_nodes_from(range(len(nodes)))
    pairs = [(i, j) for i in range(len(nodes)) for j in range(i + 1, len(nodes))]
    lines = shapely.linestrings([[nodes[i], nodes[j]] for i, j in pairs])
    fits = shapely.covers(tol, lines)
    for (i, j), ok in zip(pairs, fits):
        if ok:
            g.add_edge(i, j, weight=math.dist(nodes[i], nodes[j]))
    try:
        path = nx.shortest_path(g, 0, 1, weight="weight")
    except nx.NetworkXNoPath:
        raise InputError(f"no path for the robot (radius {radius:g}) from {start} to"
                         f" {goal} inside the two regions") from None
    return [nodes[k] for k in path[1:]]


class Drive:
    """Follow a path: turn on the spot to face the next corner, then drive
    straight to it, at most ``speed`` and ``turn_rate``; one tick at a time."""

    def __init__(self, robot: Robot, pose: Pose, path: list):
        self.robot = robot
        self.pose = pose
        self.path = list(path)

    @property
    def arrived(self) -> bool:
        return not self.path

    def tick(self, dt: float) -> Pose:
        """Advance ``dt`` seconds; return the new pose."""
        if not self.path:
            return self.pose
        p = self.pose
        gx, gy = self.path[0]
        dx, dy = gx - p.x, gy - p.y
        dist = math.hypot(dx, dy)
        if dist <= 1e-9:
            self.path.pop(0)
            self.pose = Pose(gx, gy, p.heading)
            return self.tick(dt)
        want = math.atan2(dy, dx)
        turn = (want - p.heading + math.pi) % (2 * math.pi) - math.pi
        if abs(turn) > 1e-9:
            most = self.robot.turn_rate * dt
            heading = want if abs(turn) <= most else p.heading + math.copysign(most, turn)
            self.pose = Pose(p.x, p.y, _wrap(heading))
            return self.pose
        step = self.robot.speed * dt
        if step >= dist:
            self.path.pop(0)
            self.pose = Pose(gx, gy, want)
        else:
            self.pose = Pose(p.x + dx / dist * step, p.y + dy / dist * step, want)
        return self.pose


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi
