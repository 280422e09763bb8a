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
    """The robot's path: region centres joined through the doors' midpoints,
    one colour per controller, drawn slightly apart so that the passes of
    different controllers stay visible; stars where a region was found."""
    import matplotlib.pyplot as plt
    names = set(m.names)
    cmap = plt.get_cmap("tab10")
    centre = {r.name: r.polygon.representative_point() for r in m.regions}
    bounds = m.regions[0].polygon.bounds if m.regions else (0, 0, 1, 1)
    for r in m.regions[1:]:
        b = r.polygon.bounds
        bounds = (min(bounds[0], b[0]), min(bounds[1], b[1]), max(bounds[2], b[2]),
                  max(bounds[3], b[3]))
    shift = 0.008 * max(bounds[2] - bounds[0], bounds[3] - bounds[1])
    prev = None
    seen = set()
    for row in trace:
        here = row["region"]
        if here not in names:
            prev = None
            continue
        k = row["controller"]
        if prev is not None and prev != here:
            a, b = m.region(prev).polygon, m.region(here).polygon
            door = a.boundary.intersection(b.boundary).centroid
            pts = [centre[prev]] + ([door] if not door.is_empty else []) + [centre[here]]
            d = shift * (k % 5 - 2)
            xs = [p.x + d for p in pts]
            ys = [p.y + d for p in pts]
            ax.plot(xs, ys, "-", color=cmap(k % 10), linewidth=1.4, alpha=0.75,
                    label=f"controller {k}" if k not in seen else None)
            ax.annotate("", xy=(xs[-1], ys[-1]), xytext=(xs[-2], ys[-2]),
                        arrowprops={"arrowstyle": "->", "color": cmap(k % 10), "lw": 1.0})
            seen.add(k)
        if "found" in (row.get("event") or {}):
            p = centre[here]
            ax.plot([p.x], [p.y], "*", color="tab:red", markersize=12,
                    label="a region found" if "found" not in seen else None)
            seen.add("found")
        prev = here
    if trace and trace[0]["region"] in centre:
        p = centre[trace[0]["region"]]
        ax.plot([p.x], [p.y], "o", color="black", markersize=8, label="start")
    if seen or trace:
        ax.legend(loc="best", fontsize=7)
