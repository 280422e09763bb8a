"""``gr1kit bench expansions``: batch runs over random map expansions.

For each of ``--maps`` random floor plans, the whole re-synthesis sequence
through the explorer, once with incremental re-synthesis and once from
scratch; one table row per expansion step, plots, a progress bar; on a
process pool, or on a Dask scheduler's workers with ``--scheduler``
(docs/bench.md).  Started again on the same ``--out`` it runs only the
maps not finished.  Exit codes: 0 every map ran, 2 bad input (also: a
known map too small for a template), 3 interrupted, 4 a certification
failed, 5 a run failed otherwise (a bug of gr1kit's).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import sys

from ._common import plural, positive_int

__all__ = ["add_parser", "run", "parse_range"]


def parse_range(text: str) -> tuple:
    """Read ``A..B`` (or a single ``N``) as ``(A, B)``.

    >>> parse_range("5..30"), parse_range("12")
    ((5, 30), (12, 12))
    """
    m = re.fullmatch(r"\s*(\d+)\s*(?:\.\.\s*(\d+)\s*)?", text)
    if not m:
        raise ValueError(f"expected A..B (such as 5..30), not {text!r}")
    lo = int(m.group(1))
    hi = int(m.group(2)) if m.group(2) is not None else lo
    if lo > hi:
        raise ValueError(f"{text!r}: A is more than B")
    return lo, hi


def _range_type(text):
    try:
        return parse_range(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


_RUNS = {"both": ("incremental", "scratch"), "incremental": ("incremental",),
         "scratch": ("scratch",)}


#: The templates' names, for the help (gr1kit.bench.TEMPLATES; importing the
#: bench here would slow every command's start).
TEMPLATE_NAMES = ("search_rescue", "classroom", "patrol", "deliver")


def add_parser(sub):
    p = sub.add_parser("bench", help="batch benchmark runs (random map expansions)",
                       description="Batch benchmark runs.")
    kinds = p.add_subparsers(dest="bench", metavar="KIND", parser_class=type(p))
    kinds.required = True
    e = kinds.add_parser(
        "expansions", help="the explorer over random floor plans, every expansion step timed",
        description="Draw MAPS random floor plans (halls and rooms with doors) of A to B"
        " regions, a known map of each and the order its other regions are found in"
        " (Definition 6), and a task over it (a template); run the explorer through the"
        " whole re-synthesis sequence, with incremental re-synthesis and from scratch; write"
        " one row per expansion step (times by phase, BDD sizes, strategy states,"
        " realizable, certified) to DIR/expansions.parquet (or .csv) and plots to"
        " DIR/plots/.  Run again on the same DIR, it goes on with the maps not finished.")
    e.add_argument("--maps", type=positive_int, required=True, metavar="N",
                   help="how many maps")
    e.add_argument("--regions", type=_range_type, required=True, metavar="A..B",
                   help="map sizes: map i has A + (i mod (B - A + 1)) regions")
    e.add_argument("--seed", type=int, default=0, metavar="S",
                   help="the batch's seed (default 0): the same seed, the same maps and"
                        " results, serial, pooled or on Dask")
    e.add_argument("--known", type=positive_int, default=3, metavar="K",
                   help="regions of each initial known map (default 3)")
    e.add_argument("--order", choices=("dfs", "bfs"), default="dfs",
                   help="where Algorithm 2 puts new goals (default dfs)")
    e.add_argument("--template", metavar="NAME", default=None,
                   help=f"the task template: {', '.join(TEMPLATE_NAMES)} (default: each in"
                        " turn)")
    e.add_argument("--runs", choices=tuple(_RUNS), default="both",
                   help="run the explorer with incremental re-synthesis, from scratch, or"
                        " both (default)")
    e.add_argument("--out", metavar="DIR", required=True,
                   help="the batch's directory (new, or one to go on with)")
    where = e.add_mutually_exclusive_group()
    where.add_argument("--workers", type=positive_int, default=None, metavar="K",
                       help="processes of the local pool (default: one per CPU; 1 runs"
                            " the maps one after the other in this process)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on a Dask distributed scheduler's workers"
                            " (tcp://HOST:8786)")
    e.add_argument("--format", choices=("parquet", "csv"), default="parquet",
                   help="the table's format (default parquet, through pyarrow)")
    e.add_argument("--keep-runs", action="store_true",
                   help="keep every explorer run directory under DIR/maps/")
    e.add_argument("--no-plots", action="store_true", help="draw no plots")
    e.add_argument("--json", action="store_true", help="print the summary as JSON")
    e.add_argument("--quiet", action="store_true", help="no progress bar")
    e.set_defaults(run=run)


class _Progress:
    """A bar of maps on stderr (tqdm), with the steps run and the share
    certified."""

    def __init__(self, total: int, done: int):
        from tqdm import tqdm
        self.bar = tqdm(total=total, initial=done, unit="map", file=sys.stderr,
                        dynamic_ncols=True, mininterval=0.2, leave=False)
        self.steps = self.certified = 0

    def __call__(self, record):
        self.bar.update(1)
        rows = [r for r in record["rows"] if r["found"]]
        self.steps += len(rows)
        self.certified += sum(1 for r in rows if r["certified"])
        self.bar.set_postfix_str(f"{plural(self.steps, 'step')}, {self.certified} certified",
                                 refresh=False)
        if record["error"]:
            self.bar.write(f"map {record['map']}: {record['error']}")

    def close(self):
        self.bar.close()


def _median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def run(args) -> int:
    from ..bench import BenchOptions, read_records, run_bench
    options = BenchOptions(maps=args.maps, regions=args.regions, seed=args.seed,
                           known=args.known, order=args.order, template=args.template,
                           runs=_RUNS[args.runs], keep_runs=args.keep_runs)
    progress = None
    if not args.quiet and sys.stderr.isatty():
        done = len(read_records(args.out, args.maps)) if os.path.isdir(args.out) else 0
        progress = _Progress(args.maps, done)
    try:
        result = run_bench(options, args.out, workers=args.workers, scheduler=args.scheduler,
                           table_format=args.format, plots=not args.no_plots,
                           progress=progress)
    finally:
        if progress is not None:
            progress.close()
    report = _report(result, options)
    if args.json:
        print(json.dumps(report, indent=1))
    else:
        _print(report, result)
    kinds = {e["kind"] for e in result.errors}
    return 4 if "certification" in kinds else 5 if "run" in kinds else \
        2 if "instance" in kinds else 0


def _report(result, options) -> dict:
    met = [r for r in result.rows if r["found"]]
    total = {k: _median([r[f"{k}_total_s"] for r in met]) for k in options.runs}
    return {"out": result.directory, "maps": options.maps, "ran": result.ran,
            "steps": len(met), "not_met": len(result.rows) - len(met),
            "realizable": sum(1 for r in met if r["realizable"]),
            "certified": sum(1 for r in met if r["certified"]),
            "steps_run_now": result.steps, "seconds": round(result.seconds, 1),
            "steps_per_minute": round(60 * result.steps / result.seconds, 1)
            if result.steps and result.seconds else None,
            "median_total_seconds": total, "table": result.table,
            "plots": list(result.plots), "errors": result.errors}


def _print(report, result) -> None:
    print(f"{report['out']}: {plural(report['maps'], 'map')} ({report['ran']} run now),"
          f" {plural(report['steps'], 'expansion step')}, {report['realizable']} realizable,"
          f" {report['certified']} certified (H1-H5)"
          + (f"; {report['not_met']} regions never met" if report["not_met"] else ""))
    if report["steps_per_minute"] is not None:
        print(f"  this run: {plural(report['steps_run_now'], 'step')} in"
              f" {report['seconds']:g} s, {report['steps_per_minute']:g} steps a minute")
    med = report["median_total_seconds"]
    if med:
        shown = ", ".join(f"{k} {v:.3f} s" for k, v in med.items() if v is not None)
        if shown:
            print(f"  median re-synthesis (break to resumed controller): {shown}")
    print(f"  table: {report['table']}"
          + (f"; plots: {', '.join(report['plots'])}" if report["plots"] else ""))
    for e in report["errors"]:
        print(f"  map {e['map']}: {e['error']}")
