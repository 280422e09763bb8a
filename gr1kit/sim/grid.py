"""The occupancy grid: 10 cm cells, log-odds updates along every beam.

Each scan updates a cell at most once: by ``hit`` where a beam ended in
it, else by ``miss`` where a beam passed through it (sampled every half
cell), then the log-odds are clamped.  A cell reads *free* below
``free_below``, *occupied* above ``occupied_above`` and *unknown*
otherwise (never seen, or seen both ways).

A beam marks cells free only up to its reading less the laser's error
bound, so that a reading that overshoots a wall never frees a cell behind
it.  The new-region sensor uses :meth:`OccupancyGrid.clear`: the free
cells whose eight neighbours are free too.  A cell that straddles a wall
can read free (beams cross its free part), but it always has a neighbour
inside the wall, which no beam enters; so a clear cell holds no wall for
walls at least two cells thick.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["GridParameters", "OccupancyGrid", "FREE", "OCCUPIED", "UNKNOWN"]

FREE, OCCUPIED, UNKNOWN = 0, 1, 2


@dataclass(frozen=True)
class GridParameters:
    """The grid's cell size (metres) and log-odds model."""

    cell: float = 0.1
    hit: float = 0.85
    miss: float = -0.4
    low: float = -2.0
    high: float = 3.5
    free_below: float = -1.0
    occupied_above: float = 0.5


class OccupancyGrid:
    """A log-odds occupancy grid over a rectangle of the plane.

    Parameters
    ----------
    bounds : (minx, miny, maxx, maxy)
        The rectangle to cover; the grid is aligned on multiples of the
        cell size, so walls at round coordinates fall on cell edges.
    params : GridParameters
    """

    def __init__(self, bounds, params: GridParameters = GridParameters()):
        c = params.cell
        self.params = params
        self.x0 = math.floor(bounds[0] / c + 1e-9) * c
        self.y0 = math.floor(bounds[1] / c + 1e-9) * c
        self.width = int(math.ceil((bounds[2] - self.x0) / c - 1e-9))
        self.height = int(math.ceil((bounds[3] - self.y0) / c - 1e-9))
        self.logodds = np.zeros((self.height, self.width), dtype=np.float32)

    @property
    def cell(self) -> float:
        return self.params.cell

    def index(self, x, y) -> tuple:
        """Return the cell ``(row, column)`` of points (arrays or numbers)."""
        c = self.params.cell
        return (np.floor((np.asarray(y) - self.y0) / c).astype(int),
                np.floor((np.asarray(x) - self.x0) / c).astype(int))

    def update(self, scan, error_bound: float = 0.0) -> None:
        """Fold one scan (:class:`~gr1kit.sim.laser.Scan`) into the grid.

        ``error_bound`` is the most a reading can be off: beams free the
        cells up to their reading less that bound.
        """
        p = self.params
        c = p.cell
        ends = scan.endpoints()
        # The window of cells the scan reaches: every sample lies between
        # the robot and its beam's end, so inside their bounding box.
        lo = np.minimum(ends.min(axis=0), (scan.x, scan.y)) - c
        hi = np.maximum(ends.max(axis=0), (scan.x, scan.y)) + c
        r0, c0 = (int(v) for v in self.index(lo[0], lo[1]))
        r1, c1 = (int(v) + 1 for v in self.index(hi[0], hi[1]))
        clipped = r0 < 0 or c0 < 0 or r1 > self.height or c1 > self.width
        r0, c0 = max(r0, 0), max(c0, 0)
        r1, c1 = min(r1, self.height), min(c1, self.width)
        if r1 <= r0 or c1 <= c0:
            return
        h, w = r1 - r0, c1 - c0
        inv = np.float32(1.0 / c)
        step = c / 2.0
        limit = np.where(scan.hit, scan.ranges - error_bound, scan.ranges)
        k = int(math.ceil(float(limit.max()) / step))
        s = ((np.arange(k) + 0.5) * step).astype(np.float32)
        fx = np.multiply.outer((np.cos(scan.angles) * inv).astype(np.float32), s)
        fx += np.float32((scan.x - (self.x0 + c0 * c)) / c)
        fy = np.multiply.outer((np.sin(scan.angles) * inv).astype(np.float32), s)
        fy += np.float32((scan.y - (self.y0 + r0 * c)) / c)
        if clipped:
            out = (fx < 0) | (fx >= w) | (fy < 0) | (fy >= h)
        flat = fy.astype(np.int32)
        flat *= w
        flat += fx.astype(np.int32)
        # Samples not to mark go to one spare slot past the window.
        flat[s[None, :] >= limit[:, None]] = h * w
        if clipped:
            flat[out] = h * w
        seen = np.zeros(h * w + 1, dtype=bool)
        seen[flat.ravel()] = True
        hit = np.zeros(h * w + 1, dtype=bool)
        if scan.hit.any():
            # A hit on a cell's edge belongs to the cell beyond it, in the wall.
            a = scan.angles[scan.hit]
            far = ends[scan.hit] + 1e-6 * c * np.column_stack([np.cos(a), np.sin(a)])
            hr, hc = self.index(far[:, 0], far[:, 1])
            hr, hc = hr - r0, hc - c0
            ok = (hc >= 0) & (hc < w) & (hr >= 0) & (hr < h)
            hit[hr[ok] * w + hc[ok]] = True
        seen, hit = seen[:-1], hit[:-1]
        view = self.logodds[r0:r1, c0:c1].reshape(-1)
        view[seen & ~hit] += p.miss
        view[hit] += p.hit
        np.clip(view, p.low, p.high, out=view)
        self.logodds[r0:r1, c0:c1] = view.reshape(h, w)

    def states(self) -> np.ndarray:
        """Return each cell's state: :data:`FREE`, :data:`OCCUPIED` or :data:`UNKNOWN`."""
        p = self.params
        out = np.full(self.logodds.shape, UNKNOWN, dtype=np.uint8)
        out[self.logodds < p.free_below] = FREE
        out[self.logodds > p.occupied_above] = OCCUPIED
        return out

    def clear(self) -> np.ndarray:
        """Return the cells that are free with their eight neighbours (bool array)."""
        free = self.logodds < self.params.free_below
        out = free.copy()
        out[0, :] = out[-1, :] = False
        out[:, 0] = out[:, -1] = False
        core = out[1:-1, 1:-1]
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if dr or dc:
                    core &= free[1 + dr:free.shape[0] - 1 + dr, 1 + dc:free.shape[1] - 1 + dc]
        return out
