"""Throughput of ``gr1kit bench expansions``: expansion steps a minute.

Runs the command (a fresh process each time, on the local process pool)
for each band of map sizes and reports the expansion steps it finished a
minute of wall time, the whole command included (start-up, the pool, the
table and the plots): every step is a re-synthesis through the explorer,
certification (H1-H5) included, once per run kind.  The target is at
least 1000 a minute for maps of up to 30 regions.

Usage::

    python benchmarks/expansion_throughput.py [--bands 5..10,11..20,21..30,5..30]
        [--maps 20] [--seed 1] [--workers K] [--runs both|incremental|scratch]
        [--tmpdir DIR]

``--tmpdir`` sets TMPDIR for the command, where its explorer runs go (a
RAM disk takes the explorer's fsyncs off the clock).  Prints one line per
band: maps, steps, wall seconds, steps a minute, and the median seconds
of a re-synthesis by phase group, per run kind.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)

from gr1kit.bench import RUN_KINDS, read_table  # noqa: E402
from gr1kit.bench.plots import PHASE_GROUPS, phase_seconds  # noqa: E402

TARGET = 1000


def band(text: str, args, where: str) -> dict:
    out = os.path.join(where, f"bench-{text.replace('..', '-')}")
    cmd = [sys.executable, "-m", "gr1kit", "bench", "expansions", "--maps", str(args.maps),
           "--regions", text, "--seed", str(args.seed), "--runs", args.runs, "--out", out,
           "--quiet"]
    if args.workers:
        cmd += ["--workers", str(args.workers)]
    env = dict(os.environ)
    if args.tmpdir:
        env["TMPDIR"] = args.tmpdir
    t = time.perf_counter()
    subprocess.run(cmd, check=True, cwd=REPO, env=env, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    rows = [r for r in read_table(os.path.join(out, "expansions.parquet")) if r["found"]]
    kinds = [k for k in RUN_KINDS if any(r[f"{k}_total_s"] is not None for r in rows)]
    phases = {k: {g: statistics.median(phase_seconds(r, k, g) for r in rows)
                  for g in PHASE_GROUPS} for k in kinds}
    return {"band": text, "maps": args.maps, "steps": len(rows), "wall": wall,
            "per_minute": 60 * len(rows) / wall, "phases": phases,
            "certified": sum(1 for r in rows if r["certified"])}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--bands", default="5..10,11..20,21..30,5..30")
    p.add_argument("--maps", type=int, default=20)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--runs", choices=("both", "incremental", "scratch"), default="both")
    p.add_argument("--tmpdir", default=None)
    a = p.parse_args(argv)
    print(f"{os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}; runs: {a.runs};"
          f" TMPDIR {a.tmpdir or 'default'}; target {TARGET} steps a minute", flush=True)
    with tempfile.TemporaryDirectory(prefix="gr1kit-throughput-") as where:
        for text in a.bands.split(","):
            r = band(text, a, where)
            shown = "; ".join(f"{k}: " + " ".join(f"{g} {v:.3f}" for g, v in ph.items())
                              for k, ph in r["phases"].items())
            print(f"{r['band']:>7} regions: {r['maps']} maps, {r['steps']} steps"
                  f" ({r['certified']} certified) in {r['wall']:.1f} s ="
                  f" {r['per_minute']:.0f} steps a minute"
                  f" ({'meets' if r['per_minute'] >= TARGET else 'below'} the target);"
                  f" median s by phase, {shown}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
