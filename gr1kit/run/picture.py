"""The picture of a run: the map it ended with and the path the robot took.

Regions of the initial map are pale, regions found on the way are
outlined in blue with the step they were found at, regions found but not
added (refused, or making the task unrealizable) are dashed red; the path
goes from region to region through the doors, coloured by controller.
Needs matplotlib (the ``plot`` extra).
"""
from __future__ import annotations

from ..maps import workspace_boundary

__all__ = ["draw_run"]


def draw_run(m, trace: list, summary: dict, path: str, min_width: float = 0.0,
             refused=()) -> str:
    """Draw the run to ``path`` (PNG); return ``path``.

    Raises
    ------
    ImportError
        matplotlib is not installed.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon as Patch

    found = {e["region"]: e["step"] for e in summary.get("resyntheses", ())
             if e.get("realizable")}
    fig, ax = plt.subplots(figsize=(7, 6))
    for r in m.regions:
        xy = list(r.polygon.exterior.coords)
        new = r.name in found
        ax.add_patch(Patch(xy, closed=True, facecolor="#cfe3f7" if new else "#eeeeee",
                           edgecolor="tab:blue" if new else "teal",
                           linewidth=2.0 if new else 1.0))
        c = r.polygon.representative_point()
        label = r.name + (f"\n(found at step {found[r.name]})" if new else "")
        ax.annotate(label, (c.x, c.y), ha="center", va="center", fontsize=8)
    for r in refused:
        xy = list(r.polygon.exterior.coords)
        ax.add_patch(Patch(xy, closed=True, facecolor="none", edgecolor="tab:red",
                           linestyle="--", linewidth=1.5))
        c = r.polygon.representative_point()
        ax.annotate(f"{r.name}\n(not added)", (c.x, c.y), ha="center", va="center",
                    fontsize=8, color="tab:red")
    for ring in workspace_boundary(m):
        xs, ys = ring.xy
        ax.plot(xs, ys, "-", color="goldenrod", linewidth=2.0)
    _path(ax, m, trace)
    ax.set_aspect("equal")
    ax.autoscale_view()
    n = len(summary.get("resyntheses", ()))
    ax.set_title(f"{summary.get('steps', 0)} steps, {n} re-synthes{'is' if n == 1 else 'es'}")
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path


def _path(ax, m, trace) -> None:
    """The robot's path: region centres joined through the doors' midpoints."""
    import matplotlib.pyplot as plt
    names = set(m.names)
    cmap = plt.get_cmap("tab10")
    centre = {r.name: r.polygon.representative_point() for r in m.regions}
    prev = None
    seen = set()
    for row in trace:
        here = row["region"]
        if here not in names:
            prev = None
            continue
        if prev is not None and prev != here:
            a, b = m.region(prev).polygon, m.region(here).polygon
            door = a.boundary.intersection(b.boundary).centroid
            k = row["controller"]
            pts = [centre[prev], door, centre[here]] if not door.is_empty else \
                [centre[prev], centre[here]]
            ax.plot([p.x for p in pts], [p.y for p in pts], "-", color=cmap(k % 10),
                    linewidth=1.5, alpha=0.7,
                    label=f"controller {k}" if k not in seen else None)
            seen.add(k)
        prev = here
    if trace and trace[0]["region"] in centre:
        p = centre[trace[0]["region"]]
        ax.plot([p.x], [p.y], "o", color="black", markersize=8, label="start")
    if seen or trace:
        ax.legend(loc="best", fontsize=7)
