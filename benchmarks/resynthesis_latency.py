"""Re-synthesis latency of the explorer on random maps (docs/running.md).

The robot stands still while it re-synthesizes; this runner measures, in
the explorer itself, the time from the break to the resumed controller
(rewrite, compile, solve, extract, verify with z3, certify H1-H5: the
summary's ``seconds.total``), on random floor plans of ``n + 1`` regions
of which one is hidden and found the first time the robot is next to it
(:func:`gr1kit.bench.make_instance`, the search-and-rescue template of
Example 1: halls and most rooms dangerous, each a goal; the initial room
safe).  Each size is run ``--samples`` times (different maps), from
scratch and incrementally (``RunOptions.incremental``), in one process,
alternating, so that both see the same machine.

Usage::

    python benchmarks/resynthesis_latency.py [--sizes 10,25,50,100,200] [--samples 5]
        [--encoding onehot|int] [--csv OUT.csv] [--plot OUT.png]

Prints one row per size: p50 and p95 of the latency (seconds) from scratch
and incrementally, and their ratio.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from dataclasses import replace  # noqa: E402

from gr1kit.bench import RunStopped, StopAfterFinds, make_instance, write_instance  # noqa: E402
from gr1kit.run import RunOptions, explore  # noqa: E402


def instance(n: int, seed: int, encoding: str, where: str):
    """Write a task and an events file for one random map; return their paths."""
    inst = make_instance(n + 1, n, "search_rescue", seed)
    task = dict(inst.task, options=dict(inst.task["options"], encoding=encoding))
    return write_instance(replace(inst, task=task), os.path.join(where, f"{n}-{seed}"))


def latency(task, events, where, incremental: bool) -> dict:
    out = tempfile.mkdtemp(dir=where)
    try:
        explore(task, events, out, RunOptions(incremental=incremental),
                observer=StopAfterFinds(1))
    except RunStopped:
        pass
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as fh:
        (e,) = json.load(fh)["resyntheses"]
    assert e["realizable"] and e["history"]["passed"], e
    return e["seconds"]


def _pct(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, max(0, int(round(q * (len(xs) - 1)))))]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", default="10,25,50,100,200")
    p.add_argument("--samples", type=int, default=5)
    p.add_argument("--encoding", choices=("onehot", "int"), default="onehot")
    p.add_argument("--csv", default=None, help="write every sample's phases here")
    p.add_argument("--plot", default=None, help="draw p50/p95 against regions (PNG)")
    a = p.parse_args(argv)
    sizes = [int(x) for x in a.sizes.split(",")]
    rows, table = [], []
    with tempfile.TemporaryDirectory(prefix="gr1kit-latency-") as where:
        for n in sizes:
            got = {True: [], False: []}
            for k in range(a.samples):
                task, events = instance(n, 1000 * n + k, a.encoding, where)
                for inc in ((False, True) if k % 2 == 0 else (True, False)):
                    t = time.perf_counter()
                    sec = latency(task, events, where, inc)
                    got[inc].append(sec["total"])
                    rows.append({"regions": n, "sample": k, "incremental": inc,
                                 "wall": round(time.perf_counter() - t, 4), **sec})
            line = {"regions": n, "scratch_p50": _pct(got[False], .5),
                    "scratch_p95": _pct(got[False], .95),
                    "incremental_p50": _pct(got[True], .5),
                    "incremental_p95": _pct(got[True], .95)}
            line["ratio_p50"] = line["incremental_p50"] / line["scratch_p50"]
            table.append(line)
            print(f"{n:4d} regions: from scratch p50 {line['scratch_p50']:.3f} s"
                  f" p95 {line['scratch_p95']:.3f} s; incremental p50"
                  f" {line['incremental_p50']:.3f} s p95 {line['incremental_p95']:.3f} s;"
                  f" ratio {line['ratio_p50']:.2f}", flush=True)
    if a.csv:
        keys = sorted({k for r in rows for k in r}, key=lambda k: (k not in (
            "regions", "sample", "incremental", "wall", "total"), k))
        with open(a.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, keys)
            w.writeheader()
            w.writerows(rows)
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        xs = [r["regions"] for r in table]
        for key, style in (("scratch_p50", "o-"), ("scratch_p95", "o--"),
                           ("incremental_p50", "s-"), ("incremental_p95", "s--")):
            ax.plot(xs, [r[key] for r in table], style, label=key.replace("_", " "))
        ax.set_xlabel("regions")
        ax.set_ylabel("seconds from the break to the resumed controller")
        ax.set_yscale("log")
        ax.axhline(1.0, color="grey", linewidth=0.8)
        ax.legend()
        ax.set_title(f"re-synthesis latency ({a.encoding} encoding)")
        fig.savefig(a.plot, dpi=100, bbox_inches="tight")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
