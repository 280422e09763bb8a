"""Pictures of a simulation, like the paper's Fig. 4.

At every region the new-region sensor found, two panels: on the left the
occupancy grid as the robot had it (free white, occupied black, unknown
grey), the path so far, the robot, the lines the sensor scanned and the
region it defined; on the right the map after the region was added, the
regions separated by turquoise lines and the workspace boundary in yellow
(Fig. 4b, 4d), and the actions on (the paper's flag) in red.
:func:`draw_final` draws the end of the run the same way.  Needs matplotlib
(the ``plot`` extra).
"""
from __future__ import annotations

import numpy as np

from ..maps import workspace_boundary
from .grid import FREE, OCCUPIED

__all__ = ["draw_frame", "draw_final"]

_GREY = 0.72


def _grid_image(states: np.ndarray) -> np.ndarray:
    img = np.full(states.shape, _GREY)
    img[states == FREE] = 1.0
    img[states == OCCUPIED] = 0.0
    return img


def _grid_panel(ax, grid, states, world, ticks, upto, radius, actions):
    from matplotlib.patches import Circle
    extent = (grid.x0, grid.x0 + grid.width * grid.cell, grid.y0,
              grid.y0 + grid.height * grid.cell)
    ax.imshow(_grid_image(states), cmap="gray", vmin=0, vmax=1, origin="lower",
              extent=extent, interpolation="nearest")
    for a in world.areas:
        xs, ys = a.polygon.exterior.xy
        ax.plot(xs, ys, "-", color="#7fa7c9", linewidth=0.5)
    path = np.asarray(ticks[:upto + 1])
    if len(path):
        ax.plot(path[:, 1], path[:, 2], "-", color="tab:orange", linewidth=1.0)
        x, y, h = path[-1, 1], path[-1, 2], path[-1, 3]
        ax.add_patch(Circle((x, y), radius, facecolor="tab:red" if actions else "tab:orange",
                            edgecolor="black", linewidth=0.8, zorder=5))
        ax.plot([x, x + 1.6 * radius * np.cos(h)], [y, y + 1.6 * radius * np.sin(h)], "-",
                color="black", linewidth=1.0, zorder=6)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")


def _map_panel(ax, regions, new_name, robot_xy, radius, actions):
    from matplotlib.patches import Circle
    from matplotlib.patches import Polygon as Patch
    for r in regions:
        xy = list(r.polygon.exterior.coords)
        new = r.name == new_name
        ax.add_patch(Patch(xy, closed=True, facecolor="#cfe3f7" if new else "#f2f2f2",
                           edgecolor="turquoise", linewidth=1.5))
        c = r.polygon.representative_point()
        ax.annotate(r.name, (c.x, c.y), ha="center", va="center", fontsize=7,
                    fontweight="bold" if new else "normal")
    for ring in workspace_boundary(regions):
        xs, ys = ring.xy
        ax.plot(xs, ys, "-", color="gold", linewidth=2.2)
    if robot_xy is not None:
        ax.add_patch(Circle(robot_xy, radius, facecolor="tab:red" if actions else "tab:orange",
                            edgecolor="black", linewidth=0.8, alpha=0.6, zorder=5))
    if actions:
        ax.annotate("on: " + ", ".join(actions), (0.02, 0.97), xycoords="axes fraction",
                    ha="left", va="top", color="tab:red", fontsize=8, fontweight="bold")
    ax.set_aspect("equal")
    ax.autoscale_view()


def draw_frame(frame: dict, grid, world, regions, ticks, path: str, radius: float,
               actions=()) -> str:
    """Draw one region found (a frame of :attr:`SimBinding.log`) to ``path``.

    ``regions`` are the map's regions after the find (the found one among
    them when it was added).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon as Patch

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 5.2))
    _grid_panel(left, grid, frame["states"], world, ticks, frame["tick"], radius, actions)
    (ax0, ay0), (ax1, ay1) = frame["edge"]
    left.plot([ax0, ax1], [ay0, ay1], "-", color="gold", linewidth=2.5)
    u = np.array([ax1 - ax0, ay1 - ay0])
    u = u / np.linalg.norm(u)
    ring = np.asarray(frame["polygon"])
    # The outward normal: from the edge towards the region's far side.
    n = np.array([-u[1], u[0]])
    if (ring.mean(axis=0) - np.array([ax0, ay0])) @ n < 0:
        n = -n
    for start, end, depth in frame["lines"][::2]:
        p0 = np.array([ax0, ay0]) + start * u + (depth - grid.cell / 2) * n
        p1 = np.array([ax0, ay0]) + end * u + (depth - grid.cell / 2) * n
        left.plot([p0[0], p1[0]], [p0[1], p1[1]], "-", color="tab:green", linewidth=0.6)
    left.add_patch(Patch(ring, closed=True, facecolor="none", edgecolor="tab:blue",
                         linewidth=1.8, linestyle="--"))
    fate = frame.get("fate") or "reported"
    left.set_title(f"step {frame['step']}, t = {frame['t']:.1f} s: {frame['region']} found"
                   f" in {frame['from']}\n{frame['kind']} ({frame['sensor']}),"
                   f" {frame['width']:.2f} x {frame['depth']:.2f} m", fontsize=9)
    pose = ticks[frame["tick"]] if ticks else None
    _map_panel(right, regions, frame["region"] if fate == "added" else None,
               None if pose is None else (pose[1], pose[2]), radius, actions)
    right.set_title(f"the map after {frame['region']}: {fate}"
                    + (f", controller {frame['controller']}" if frame.get("controller")
                       is not None else ""), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def draw_final(grid, states, world, regions, ticks, path: str, radius: float, title: str,
               actions=()) -> str:
    """Draw the end of a run (grid, path, final map) to ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 5.2))
    _grid_panel(left, grid, states, world, ticks, len(ticks) - 1, radius, actions)
    left.set_title(title, fontsize=9)
    pose = ticks[-1] if ticks else None
    _map_panel(right, regions, None, None if pose is None else (pose[1], pose[2]), radius,
               actions)
    right.set_title("the map at the end", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


