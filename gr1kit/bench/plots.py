"""The batch's plots (matplotlib): time against regions by phase, the
incremental/from-scratch ratio, and the share of expansions that stay
realizable.

Each plot reads the rows of the table; a point is the median over the
steps that synthesized on a map of that many regions, with the 25-75 %
range shaded.  The phases are the explorer's, grouped as the table's
readers ask: *compile* (``map`` + ``compile``: the grown map and the
rewritten task), *solve* (``encode`` + ``fixpoint``), *extract*
(``strategy`` + ``explicit``), *verify* (H1, z3) and *certify* (H2-H5).
"""
from __future__ import annotations

import os
import statistics

from .columns import RUN_KINDS

__all__ = ["draw_plots", "PHASE_GROUPS", "phase_seconds"]

#: Plotted phase -> the explorer's phases it sums.
PHASE_GROUPS = {"compile": ("map", "compile"), "solve": ("encode", "fixpoint"),
                "extract": ("strategy", "explicit"), "verify": ("verify",),
                "certify": ("certify",), "total": ("total",)}


def phase_seconds(row, kind: str, group: str):
    """Return the seconds of ``group`` (:data:`PHASE_GROUPS`) in ``row`` for
    run ``kind``, or None when the row has none (a find never met, a kind
    not run)."""
    values = [row.get(f"{kind}_{p}_s") for p in PHASE_GROUPS[group]]
    if values[0] is None:
        return None
    return sum(v or 0.0 for v in values)


def _by_regions(pairs):
    """``{regions: [values]}`` of ``(regions, value)`` pairs, values not None."""
    out = {}
    for n, v in pairs:
        if v is not None:
            out.setdefault(n, []).append(v)
    return dict(sorted(out.items()))


def _quartiles(vs):
    if len(vs) == 1:
        return vs[0], vs[0], vs[0]
    q = statistics.quantiles(vs, n=4, method="inclusive")
    return q[0], statistics.median(vs), q[2]


def _band(ax, groups, label, style):
    xs = list(groups)
    lo, mid, hi = zip(*(_quartiles(groups[x]) for x in xs)) if xs else ((), (), ())
    (line,) = ax.plot(xs, mid, style, label=label, markersize=3)
    ax.fill_between(xs, lo, hi, color=line.get_color(), alpha=0.15, linewidth=0)


def draw_plots(rows, folder: str) -> tuple:
    """Draw ``phases.png``, ``ratio.png`` and ``realizable.png`` into ``folder``.

    Returns
    -------
    tuple of str
        The files written (none when no row has a time).

    Raises
    ------
    ImportError
        matplotlib is not installed.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(folder, exist_ok=True)
    met = [r for r in rows if r["found"] and r["realizable"] is not None]
    kinds = [k for k in RUN_KINDS if any(r.get(f"{k}_total_s") is not None for r in met)]
    if not kinds:
        return ()
    written = []

    fig, axes = plt.subplots(1, len(kinds), figsize=(6 * len(kinds), 4.2), squeeze=False,
                             sharey=True)
    for ax, kind in zip(axes[0], kinds):
        for group in PHASE_GROUPS:
            groups = _by_regions((r["regions"], phase_seconds(r, kind, group)) for r in met)
            _band(ax, groups, group, "-o" if group == "total" else "-")
        ax.set_yscale("log")
        ax.set_xlabel("regions of the map synthesized on")
        ax.set_title(f"re-synthesis by phase ({'from scratch' if kind == 'scratch' else kind})")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("seconds (median, 25-75 % shaded)")
    axes[0][-1].legend(loc="upper left", fontsize=8)
    written.append(_save(fig, folder, "phases.png"))

    if set(RUN_KINDS) <= set(kinds):
        fig, ax = plt.subplots(figsize=(6, 4.2))
        for group, style in (("solve", "-o"), ("total", "-s")):
            ratios = []
            for r in met:
                a, b = phase_seconds(r, "incremental", group), phase_seconds(r, "scratch", group)
                if a is not None and b:
                    ratios.append((r["regions"], a / b))
            _band(ax, _by_regions(ratios), group, style)
        ax.axhline(1.0, color="grey", linewidth=0.8)
        _label(ax, "incremental / from scratch (median)",
               "re-synthesis time, incremental over from scratch")
        written.append(_save(fig, folder, "ratio.png"))

    fig, ax = plt.subplots(figsize=(6, 4.2))
    for template in sorted({r["template"] for r in met}):
        share = {}
        for r in met:
            if r["template"] == template:
                share.setdefault(r["regions"], []).append(bool(r["realizable"]))
        xs = sorted(share)
        ax.plot(xs, [sum(share[x]) / len(share[x]) for x in xs], "-o", markersize=3,
                label=template)
    ax.set_ylim(-0.05, 1.05)
    _label(ax, "share of expansions still realizable", "expansions that stay realizable")
    written.append(_save(fig, folder, "realizable.png"))
    return tuple(written)


def _label(ax, ylabel: str, title: str) -> None:
    ax.set_xlabel("regions of the map synthesized on")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)


def _save(fig, folder, name) -> str:
    import matplotlib.pyplot as plt
    path = os.path.join(folder, name)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path
