"""A 2-D laser range finder, ray-cast against the world's walls with numpy.

The paper's robot carried a Hokuyo URG-04LX (Section VI-A): 240 degrees
of field of view, a beam every 0.36 degrees, about 4 m of range, 10 scans
a second.  :func:`cast` intersects every beam with every wall segment in
one vectorised step; range noise is Gaussian, truncated at three standard
deviations so that a reading is never off by more than a known bound (the
occupancy grid relies on that bound, :mod:`gr1kit.sim.grid`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Laser", "Scan", "cast", "NOISE_BOUND"]

#: How many standard deviations the range noise is truncated at.
NOISE_BOUND = 3.0


@dataclass(frozen=True)
class Laser:
    """The laser's parameters.

    Attributes
    ----------
    fov : float
        Field of view, degrees, centred on the robot's heading.
    step : float
        Angle between beams, degrees.
    range : float
        Maximum range, metres.
    rate : float
        Scans per second.
    noise : float
        Standard deviation of the range noise, metres (0: exact).
    """

    fov: float = 240.0
    step: float = 0.36
    range: float = 4.0
    rate: float = 10.0
    noise: float = 0.0

    @property
    def angles(self) -> np.ndarray:
        """The beams' angles relative to the heading, radians: every ``step``
        degrees across the field of view, symmetric about the heading."""
        n = int(math.floor(self.fov / self.step + 1e-9)) + 1
        return np.radians(self.step * (np.arange(n) - (n - 1) / 2.0))

    @property
    def error_bound(self) -> float:
        """The most a reading can be off, metres."""
        return NOISE_BOUND * self.noise

    def scan(self, segments: np.ndarray, x: float, y: float, heading: float,
             rng: np.random.Generator | None = None) -> "Scan":
        """Scan once from pose ``(x, y, heading)`` (heading in radians)."""
        angles = heading + self.angles
        ranges, hit = cast(segments, x, y, angles, self.range)
        if self.noise > 0 and rng is not None and hit.any():
            e = np.clip(rng.standard_normal(int(hit.sum())), -NOISE_BOUND, NOISE_BOUND)
            ranges[hit] = np.clip(ranges[hit] + self.noise * e, 0.0, self.range)
        return Scan(x, y, angles, ranges, hit)


@dataclass(frozen=True)
class Scan:
    """What one scan read: for each beam its world angle (radians), its
    range and whether it hit a wall (else it read the maximum range)."""

    x: float
    y: float
    angles: np.ndarray
    ranges: np.ndarray
    hit: np.ndarray

    def endpoints(self) -> np.ndarray:
        """Return the beams' end points, ``(n, 2)``."""
        return np.column_stack([self.x + self.ranges * np.cos(self.angles),
                                self.y + self.ranges * np.sin(self.angles)])


def cast(segments: np.ndarray, x: float, y: float, angles: np.ndarray,
         max_range: float) -> tuple:
    """Cast beams from ``(x, y)`` along ``angles`` (radians) against walls.

    Parameters
    ----------
    segments : ndarray, shape (n, 4)
        Wall edges ``x1 y1 x2 y2``.

    Returns
    -------
    (ndarray, ndarray)
        Each beam's distance to the nearest wall it meets within
        ``max_range`` (``max_range`` if none), and whether it met one.

    Examples
    --------
    >>> walls = np.array([[1.0, -1.0, 1.0, 1.0]])
    >>> r, hit = cast(walls, 0.0, 0.0, np.array([0.0, np.pi]), 4.0)
    >>> [round(float(v), 6) for v in r], hit.tolist()
    ([1.0, 4.0], [True, False])
    """
    angles = np.asarray(angles, dtype=float)
    ranges = np.full(angles.shape, float(max_range))
    if len(segments) == 0:
        return ranges, np.zeros(angles.shape, bool)
    s = segments
    # Only walls that come within range can be hit.
    near = ((np.minimum(s[:, 0], s[:, 2]) <= x + max_range)
            & (np.maximum(s[:, 0], s[:, 2]) >= x - max_range)
            & (np.minimum(s[:, 1], s[:, 3]) <= y + max_range)
            & (np.maximum(s[:, 1], s[:, 3]) >= y - max_range))
    s = s[near]
    if len(s) == 0:
        return ranges, np.zeros(angles.shape, bool)
    dx, dy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    ex, ey = (s[:, 2] - s[:, 0])[None, :], (s[:, 3] - s[:, 1])[None, :]
    qx, qy = (s[:, 0] - x)[None, :], (s[:, 1] - y)[None, :]
    denom = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = (qx * ey - qy * ex) / denom
        u = (qx * dy - qy * dx) / denom
    ok = (np.abs(denom) > 1e-12) & (t >= 0.0) & (u >= -1e-12) & (u <= 1.0 + 1e-12)
    t = np.where(ok, t, np.inf)
    nearest = t.min(axis=1)
    hit = nearest <= max_range
    ranges[hit] = nearest[hit]
    return ranges, hit
