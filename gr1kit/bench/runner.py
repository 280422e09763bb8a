"""Run every map's whole re-synthesis sequence through the explorer.

:func:`run_map` is one map, start to end, in one process: it draws the
instance of its seed (:func:`~gr1kit.bench.instance.make_instance`), runs
the explorer on its task and events files once per *run kind*
(``incremental``: ``RunOptions.incremental`` on; ``scratch``: off), and
returns one row per expansion step (:data:`COLUMNS`).  It needs nothing
but its :class:`MapJob`, and returns plain data: a process pool or a Dask
worker on another machine runs it as well as this process does.

:func:`run_bench` runs the maps of :class:`BenchOptions` that ``DIR`` does
not hold yet (serially, on a process pool, or on a Dask scheduler), writes
each map's record as soon as it is back (atomically: a map is either
finished or not there), then the table and the plots.  Started again on
the same ``DIR`` it runs only the maps missing.

Each explorer run stops once the robot has met its last find and the
explorer has checkpointed after it (what is left of the run is the robot
going round its goals): the run directory is then a run stopped at its
last checkpoint, which ``gr1kit verify --history`` checks as it stands.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
import time
from dataclasses import asdict, dataclass, replace

from ..errors import Gr1kitError, InputError
from ..files import read_json, write_text_atomic
from ..formats.jsonspec import spec_from_document
from ..run import CertificationFailed, RunOptions, explore
from ..synthesis import SynthesisOptions, synthesize
from .columns import COLUMNS, PHASES, RUN_KINDS
from .instance import make_instance, write_instance
from .plots import draw_plots
from .table import require_pyarrow, table_path, write_table
from .templates import TEMPLATES, template

__all__ = ["BenchOptions", "MapJob", "BenchResult", "BENCH_FORMAT", "REDRAWS", "map_jobs",
           "run_map", "run_bench", "read_records", "StopAfterFinds", "RunStopped",
           "explore_instance"]

BENCH_FORMAT = "gr1kit-bench"

@dataclass(frozen=True)
class BenchOptions:
    """What a batch run covers.

    Parameters
    ----------
    maps : int
        How many maps (numbered from 0).
    regions : (int, int)
        The smallest and largest map; map ``i`` has ``lo + i mod (hi - lo + 1)``
        regions, so the sizes come round evenly and do not depend on ``maps``.
    seed : int
        The batch's seed; each map's own seed is drawn from it and the
        map's number.
    known : int
        Regions in each initial known map.
    order : {"dfs", "bfs"}
        Algorithm 2's order.
    template : str, optional
        One of :data:`~gr1kit.bench.templates.TEMPLATES`; when None, map
        ``i`` takes the ``i mod 4``-th.
    runs : tuple of str
        Which of :data:`RUN_KINDS` to run.
    keep_runs : bool
        Keep each explorer run directory in ``DIR/maps/map-NNNN/`` (else
        only the task and events files are kept).  With a Dask scheduler,
        ``DIR`` must be a path every worker sees.
    """

    maps: int
    regions: tuple
    seed: int
    known: int = 3
    order: str = "dfs"
    template: str | None = None
    runs: tuple = RUN_KINDS
    keep_runs: bool = False

    def __post_init__(self):
        lo, hi = self.regions
        if self.maps < 1:
            raise InputError(f"--maps: at least 1, not {self.maps}")
        if not 2 <= lo <= hi:
            raise InputError(f"--regions: expected A..B with 2 <= A <= B, not {lo}..{hi}")
        if not 1 <= self.known < lo:
            raise InputError(f"--known: between 1 and {lo - 1} (fewer than the smallest"
                             f" map's {lo} regions), not {self.known}")
        if self.order not in ("dfs", "bfs"):
            raise InputError(f"--order: dfs or bfs, not {self.order!r}")
        if self.template is not None:
            template(self.template)
        bad = [r for r in self.runs if r not in RUN_KINDS]
        if bad or not self.runs:
            raise InputError(f"runs: choose from {', '.join(RUN_KINDS)}, not"
                             f" {', '.join(bad) or 'none'}")

    def identity(self) -> dict:
        """Return what a ``DIR`` started with must match to go on (``maps``
        and ``keep_runs`` may differ: they change no result)."""
        d = asdict(self)
        d.pop("maps")
        d.pop("keep_runs")
        d["regions"] = list(self.regions)
        d["runs"] = list(self.runs)
        return d


@dataclass(frozen=True)
class MapJob:
    """One map of a batch: everything :func:`run_map` needs.

    ``keep`` is the folder to run in and keep, or None for a temporary one.
    """

    index: int
    seed: int
    regions: int
    known: int
    template: str
    order: str
    runs: tuple
    keep: str | None = None


@dataclass(frozen=True)
class BenchResult:
    """A batch run: ``rows`` of every finished map (:data:`COLUMNS`), the
    maps that ended in an error, and what this invocation ran."""

    directory: str
    rows: list
    errors: list
    ran: int
    steps: int
    seconds: float
    table: str
    plots: tuple


def _map_seed(seed: int, index: int) -> int:
    """Map ``index``'s seed: independent of the other maps and of ``maps``."""
    digest = hashlib.sha256(f"gr1kit-bench:{seed}:{index}".encode()).digest()
    return int.from_bytes(digest[:6], "big")


def map_jobs(options: BenchOptions, out: str | None = None) -> list:
    """Return the jobs of ``options``, map 0 first (``out``: the batch's
    ``DIR``, for ``keep_runs``)."""
    lo, hi = options.regions
    names = list(TEMPLATES)
    jobs = []
    for i in range(options.maps):
        keep = None
        if options.keep_runs and out is not None:
            keep = os.path.abspath(_map_folder(out, i))
        jobs.append(MapJob(i, _map_seed(options.seed, i), lo + i % (hi - lo + 1),
                           options.known, options.template or names[i % len(names)],
                           options.order, tuple(options.runs), keep))
    return jobs


# ----------------------------------------------------------------- one map

class RunStopped(Exception):
    """Raised by :class:`StopAfterFinds` to end an explorer run."""


class StopAfterFinds:
    """An explorer observer that ends the run once ``finds`` regions are found.

    It raises :class:`RunStopped` at the first step after the last find
    that follows the explorer's checkpoint of it (the step after the
    resumed state, or after the find itself when the region was refused
    or made the task unrealizable), so the run directory holds the whole
    re-synthesis sequence as a run stopped at its last checkpoint.

    Examples
    --------
    >>> stop = StopAfterFinds(1)
    >>> stop.step({"step": 4, "event": {"found": "room2", "sensor": "newRoom"}})
    >>> stop.step({"step": 5, "event": {"resumed": True, "after_step": 4}})
    >>> stop.step({"step": 6})
    Traceback (most recent call last):
    ...
    gr1kit.bench.runner.RunStopped
    """

    def __init__(self, finds: int):
        self.left = finds
        self.armed = finds == 0

    def step(self, row) -> None:
        """Hear of a step of the run; raise :class:`RunStopped` once it may end."""
        event = row.get("event") or {}
        if self.armed and not event.get("resumed"):
            raise RunStopped()
        if "found" in event:
            self.left -= 1
            self.armed = self.left == 0


def run_map(job: MapJob) -> dict:
    """Run one map's whole re-synthesis sequence; return its record.

    Returns
    -------
    dict
        ``map``, ``seed``, ``template``, ``regions``, ``known``, ``order``;
        ``task`` and ``events`` (the documents run); ``rows`` (one per
        expansion step, in the order the robot met them, then the finds it
        never met; :data:`COLUMNS`); ``error`` and ``error_kind`` (None,
        or the one line a map ended with and what it was: ``instance``, no
        plan of :data:`REDRAWS` holds the template's groups; ``certification``,
        a re-synthesis failed H1-H5; ``run``, any other error of a run);
        ``wall_seconds`` and ``run_steps`` per run kind.  A map that fails
        raises nothing: the record says so, and the batch goes on.
    """
    record = {"map": job.index, "seed": job.seed, "template": job.template,
              "regions": job.regions, "known": job.known, "order": job.order,
              "task": None, "events": None, "error": None, "error_kind": None,
              "rows": [], "wall_seconds": {}, "run_steps": {}}
    try:
        inst = _instance(job)
    except InputError as exc:
        record.update(error=str(exc), error_kind="instance")
        return record
    job = replace(job, seed=inst.seed)
    record.update(seed=inst.seed, task=inst.task, events=inst.events)
    where = job.keep or tempfile.mkdtemp(prefix="gr1kit-bench-")
    try:
        os.makedirs(where, exist_ok=True)
        summaries, sizes = {}, {}
        for kind in job.runs:
            out = os.path.join(where, kind)
            shutil.rmtree(out, ignore_errors=True)    # an attempt cut short before
            t = time.perf_counter()
            error = _explore(inst, where, kind)
            record["wall_seconds"][kind] = round(time.perf_counter() - t, 3)
            if error is not None and record["error"] is None:
                record.update(error=f"{kind} run: {error[1]}", error_kind=error[0])
            summaries[kind] = read_json(os.path.join(out, "summary.json")) \
                if os.path.exists(os.path.join(out, "summary.json")) else None
            record["run_steps"][kind] = summaries[kind]["steps"] if summaries[kind] else 0
            if not sizes and summaries[kind] is not None:
                sizes = _bdd_sizes(out, summaries[kind])
        record["rows"] = _rows(inst, job, summaries, sizes)
    finally:
        if job.keep is None:
            shutil.rmtree(where, ignore_errors=True)
    return record


#: How many plans :func:`run_map` draws (from seeds ``seed``, ``seed + 1``, ...)
#: before it gives up on a template whose groups the known map cannot hold.
REDRAWS = 16


def _instance(job: MapJob):
    """The job's instance: from its seed, or the first of the next seeds
    whose known map can hold the template's groups."""
    for k in range(REDRAWS):
        try:
            return make_instance(job.regions, job.known, job.template, job.seed + k, job.order)
        except InputError as exc:
            why = exc
    raise InputError(f"map {job.index}: {REDRAWS} plans from seed {job.seed} on: {why}")


def explore_instance(inst, folder: str, options: RunOptions = RunOptions(),
                     run: str = "run") -> str:
    """Run the explorer on an instance until its last find; return the run directory.

    Writes the instance's ``task.json`` and ``events.json`` into ``folder``
    and runs them into ``folder/run``, stopping once every region the
    events file holds has been found (:class:`StopAfterFinds`).

    Raises
    ------
    CertificationFailed
        A re-synthesis failed one of H1-H5.
    InputError
        ``folder/run`` is not empty; the world broke the task's assumptions.
    """
    task, events = write_instance(inst, folder)
    out = os.path.join(folder, run)
    try:
        explore(task, events, out, options,
                observer=StopAfterFinds(len(inst.expansion.reveals)))
    except RunStopped:
        pass
    return out


def _explore(inst, where, kind) -> tuple | None:
    """Run the explorer for ``kind``; return ``(kind of error, line)`` when
    it did not end well: ``certification`` (a failed obligation) or ``run``
    (any other error)."""
    try:
        explore_instance(inst, where, RunOptions(incremental=kind == "incremental"), run=kind)
    except CertificationFailed as exc:
        return ("certification", f"certification failed: {exc}")
    except Gr1kitError as exc:
        return ("run", str(exc))
    return None


def _bdd_sizes(run_dir, summary) -> dict:
    """BDD sizes of each re-synthesized specification, solved from scratch:
    ``{new controller: (manager nodes, peak nodes, Z's nodes, the strategy
    relations' nodes)}``."""
    out = {}
    for e in summary["resyntheses"]:
        k = e.get("new_controller")
        if k is None:
            continue
        spec = spec_from_document(read_json(os.path.join(run_dir, str(k), "spec.json")))
        meta = read_json(os.path.join(run_dir, str(k), "controller.json"))
        res = synthesize(spec, SynthesisOptions(semantics=meta["semantics"], until="strategy",
                                                jobs=1))
        mgr = res.solution.game.mgr
        out[k] = (res.bdd.get("nodes"), res.bdd.get("peak_nodes"),
                  mgr.shared_size([res.solution.winning]),
                  mgr.shared_size(res.strategy.relations) if res.strategy else None)
    return out


def _finds(summary) -> dict:
    """``{region: (step, entry, refused reason)}`` of a run's finds."""
    got = {}
    if summary is None:
        return got
    for e in summary["resyntheses"]:
        got[e["region"]] = (e["step"], e, None)
    for r in summary["refused"]:
        got[r["region"]] = (r["step"], None, r["reason"])
    return got


def _outcome(find) -> tuple:
    """What both run kinds must agree on for a find."""
    step, e, refused = find
    if e is None:
        return (refused,)
    return (e["realizable"], e.get("verified"), (e.get("history") or {}).get("passed"),
            e.get("goal_order"), e.get("new_controller"))


def _rows(inst, job, summaries, sizes) -> list:
    first = next((s for s in summaries.values() if s is not None), None)
    finds = {kind: _finds(s) for kind, s in summaries.items()}
    main = _finds(first)
    states = {c["controller"]: c["states"] for c in (first or {}).get("controllers", ())}
    planned = {r.region: r for r in inst.expansion.reveals}
    roles = dict(inst.roles)
    met = sorted(main, key=lambda name: main[name][0])
    order = met + [r.region for r in inst.expansion.reveals if r.region not in main]
    rows = []
    regions = len(inst.expansion.known)
    for k, name in enumerate(order, 1):
        reveal = planned[name]
        row = {c: None for c, _ in COLUMNS}
        row.update(map=job.index, seed=job.seed, template=job.template, order=job.order,
                   map_regions=job.regions, known=job.known, step=k, regions=regions + 1,
                   region=name, kind=inst.plan.kind(name), group=roles[name],
                   sensor=inst.template.sensor(roles[name]), site=reveal.site,
                   found=name in main)
        if name in main:
            step, e, refused = main[name]
            row.update(run_step=step, refused=refused)
            if e is not None:
                goals = e.get("goal_order") or []
                nc = e.get("new_controller")
                row.update(realizable=e["realizable"], verified=e.get("verified"),
                           certified=(e.get("history") or {}).get("passed"),
                           goals=len(goals) if e["realizable"] else None,
                           new_goals=len(e.get("new_goals") or ()),
                           strategy_states=states.get(nc))
                if nc in sizes:
                    row.update(zip(("bdd_nodes", "bdd_peak_nodes", "winning_nodes",
                                    "strategy_nodes"), sizes[nc]))
                if e["realizable"]:
                    regions += 1
            row["runs_agree"] = all(name in f and _outcome(f[name]) == _outcome(main[name])
                                    for f in finds.values())
            for kind, f in finds.items():
                entry = f.get(name, (None, None, None))[1]
                for phase in PHASES:
                    value = (entry or {}).get("seconds", {}).get(phase)
                    row[f"{kind}_{phase}_s"] = value
        rows.append(row)
    return rows


# ----------------------------------------------------------------- a batch

def _map_folder(out: str, index: int) -> str:
    return os.path.join(out, "maps", f"map-{index:04d}")


def _map_record_path(out: str, index: int) -> str:
    return os.path.join(out, "maps", f"map-{index:04d}.json")


def read_records(out: str, maps: int | None = None) -> list:
    """Return the records of the finished maps in ``out`` (all, or maps
    ``0..maps-1``)."""
    folder = os.path.join(out, "maps")
    if not os.path.isdir(folder):
        return []
    names = sorted(n for n in os.listdir(folder) if n.startswith("map-") and n.endswith(".json"))
    records = [read_json(os.path.join(folder, n)) for n in names]
    return [r for r in records if maps is None or r["map"] < maps]


def _prepare(out: str, options: BenchOptions) -> None:
    """Create ``out`` or check that it holds a batch of these options."""
    path = os.path.join(out, "bench.json")
    doc = {"format": BENCH_FORMAT, "version": 1, "options": options.identity()}
    if os.path.exists(path):
        old = read_json(path)
        if old.get("format") != BENCH_FORMAT or old.get("options") != doc["options"]:
            theirs = old.get("options", {})
            diff = sorted(k for k in set(theirs) | set(doc["options"])
                          if theirs.get(k) != doc["options"].get(k))
            raise InputError(f"--out holds a batch run with other options"
                             f" ({', '.join(diff) or 'format'}); give a new directory or the"
                             " same options", out)
        return
    if os.path.exists(out) and (not os.path.isdir(out) or os.listdir(out)):
        raise InputError("--out: not empty and no batch run in it; give a new directory",
                         out)
    try:
        os.makedirs(os.path.join(out, "maps"), exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out: cannot create: {exc.strerror}", out) from None
    write_text_atomic(path, json.dumps(doc, indent=1) + "\n")


def _save(out: str, record: dict) -> None:
    """Write a map's inputs, then its record (last: the record says it is done)."""
    folder = _map_folder(out, record["map"])
    os.makedirs(folder, exist_ok=True)
    for name in ("task", "events"):
        if record[name] is not None:
            write_text_atomic(os.path.join(folder, f"{name}.json"),
                              json.dumps(record[name], indent=1) + "\n")
    slim = {k: v for k, v in record.items() if k not in ("task", "events")}
    write_text_atomic(_map_record_path(out, record["map"]), json.dumps(slim) + "\n")


def _serial(jobs):
    for job in jobs:
        yield run_map(job)


def _pool(jobs, workers: int):
    import multiprocessing
    # spawn: a forked child would share the parent's CUDD and z3 state.
    pool = multiprocessing.get_context("spawn").Pool(workers)
    try:
        yield from pool.imap_unordered(run_map, jobs)
        pool.close()
    finally:
        pool.terminate()        # at once, on an interrupt too: the maps running are lost
        pool.join()


def _distributed():
    """Return the ``distributed`` module, or say which extra to install."""
    try:
        import distributed
    except ImportError:
        raise InputError("--scheduler needs dask distributed: pip install"
                         " 'gr1kit[bench]'") from None
    return distributed


def _dask(jobs, address: str):
    distributed = _distributed()
    Client, as_completed = distributed.Client, distributed.as_completed
    try:
        client = Client(address, timeout=30)
    except (OSError, TimeoutError) as exc:
        raise InputError(f"--scheduler: cannot connect to {address}: {exc}") from None
    with client:
        futures = [client.submit(run_map, job, pure=False, key=f"gr1kit-bench-map-{job.index}"
                                 f"-{job.seed}") for job in jobs]
        try:
            for f in as_completed(futures):
                yield f.result()
        except BaseException:
            client.cancel(futures)
            raise


def run_bench(options: BenchOptions, out: str, *, workers: int | None = None,
              scheduler: str | None = None, table_format: str = "parquet",
              plots: bool = True, progress=None) -> BenchResult:
    """Run the maps of ``options`` that ``out`` does not hold yet; write the
    table and the plots of all of them.

    Parameters
    ----------
    options : BenchOptions
    out : str
        The batch's directory: new, or one started with the same options.
    workers : int, optional
        Processes of the pool (default: one per CPU); 1 runs the maps in
        this process, one after the other.
    scheduler : str, optional
        A Dask scheduler's address (``tcp://host:8786``): run the maps on
        its workers instead.
    table_format : {"parquet", "csv"}
    plots : bool
        Draw the plots (needs matplotlib).
    progress : callable, optional
        ``progress(record)`` after each map (its record, as :func:`run_map`
        returns it).

    Returns
    -------
    BenchResult

    Raises
    ------
    InputError
        Bad options, a ``out`` that holds something else, a scheduler that
        cannot be reached, a missing optional package.
    """
    if table_format not in ("parquet", "csv"):
        raise InputError(f"--format: parquet or csv, not {table_format!r}")
    if table_format == "parquet":
        require_pyarrow()
    if scheduler is not None:
        _distributed()
    _prepare(out, options)
    done = {r["map"] for r in read_records(out, options.maps)}
    jobs = [j for j in map_jobs(options, out) if j.index not in done]
    t0 = time.perf_counter()
    steps = 0
    if scheduler is not None:
        source = _dask(jobs, scheduler)
    elif (workers or os.cpu_count() or 1) <= 1 or len(jobs) <= 1:
        source = _serial(jobs)
    else:
        source = _pool(jobs, min(workers or os.cpu_count() or 1, len(jobs)))
    for record in source:
        _save(out, record)
        steps += sum(1 for r in record["rows"] if r["found"])
        if progress is not None:
            progress(record)
    seconds = time.perf_counter() - t0
    records = read_records(out, options.maps)
    rows = [row for r in sorted(records, key=lambda r: r["map"]) for row in r["rows"]]
    errors = [{"map": r["map"], "kind": r["error_kind"], "error": r["error"]}
              for r in records if r["error"]]
    table = table_path(out, table_format)
    write_table(rows, table)
    drawn = ()
    if plots:
        drawn = draw_plots(rows, os.path.join(out, "plots"))
    return BenchResult(out, rows, errors, len(jobs), steps, seconds, table, drawn)
