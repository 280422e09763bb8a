"""Draw a map to an image file with matplotlib.

Regions are filled and labelled, obstacles hatched, adjacency drawn as
dotted lines between region centres and the workspace boundary
(Definition 5) in bold, like the paper's Fig. 4b.
"""
from __future__ import annotations

from .regions import Map, adjacency_graph, workspace_boundary

__all__ = ["plot_map"]


def plot_map(m: Map, path: str, min_door: float = 0.0, title: str | None = None,
             highlight: str | None = None) -> str:
    """Draw ``m`` to ``path`` (PNG, SVG, ... by extension); return ``path``.

    Parameters
    ----------
    highlight : str, optional
        A region name to draw in a stronger colour (e.g. the robot's).

    Raises
    ------
    ImportError
        matplotlib is not installed (it is an optional dependency).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon as Patch

    fig, ax = plt.subplots(figsize=(6, 6))
    cmap = plt.get_cmap("tab20")
    for k, r in enumerate(m.regions):
        xy = list(r.polygon.exterior.coords)
        face = "tab:orange" if r.name == highlight else cmap(k % 20)
        ax.add_patch(Patch(xy, closed=True, facecolor=face, alpha=0.5,
                           edgecolor="teal", linewidth=1))
        c = r.polygon.representative_point()
        ax.annotate(r.name, (c.x, c.y), ha="center", va="center", fontsize=9)
    for r in m.obstacles:
        ax.add_patch(Patch(list(r.polygon.exterior.coords), closed=True, facecolor="grey",
                           hatch="//", alpha=0.6, edgecolor="black"))
    g = adjacency_graph(m, min_door)
    for a, b in g.edges():
        pa = m.region(a).polygon.representative_point()
        pb = m.region(b).polygon.representative_point()
        ax.plot([pa.x, pb.x], [pa.y, pb.y], ":", color="black", linewidth=0.8)
    for ring in workspace_boundary(m):
        xs, ys = ring.xy
        ax.plot(xs, ys, "-", color="goldenrod", linewidth=2.5)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_title(title or m.name)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path
