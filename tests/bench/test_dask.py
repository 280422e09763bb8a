"""The batch runner on a real Dask cluster over loopback (a scheduler and two
workers started here, each its own process), and the same seed's results
serially, on the process pool and on Dask, all alike but for the measurements
(the timings and the CUDD manager's node counts)."""
import json
import os
import subprocess
import sys
import time

import pytest

pytest.importorskip("distributed", reason="the bench extra (dask[distributed]) is not"
                                          " installed: pip install 'gr1kit[bench]'")

from gr1kit.bench import RESULT_COLUMNS, BenchOptions, run_bench  # noqa: E402

OPTIONS = BenchOptions(maps=4, regions=(4, 6), seed=5, runs=("incremental",))


def _start(args, log):
    return subprocess.Popen([sys.executable, "-m"] + args, stdout=log,
                            stderr=subprocess.STDOUT)


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """The address of a scheduler with two single-threaded workers."""
    from distributed import Client
    where = tmp_path_factory.mktemp("dask")
    file = str(where / "scheduler.json")
    log = open(where / "cluster.log", "w")
    procs = [_start(["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
                     "--no-dashboard", "--scheduler-file", file], log)]
    try:
        deadline = time.monotonic() + 60
        while not os.path.exists(file) and time.monotonic() < deadline:
            time.sleep(0.1)
        for k in (1, 2):
            procs.append(_start(["distributed.cli.dask_worker", "--scheduler-file", file,
                                 "--nthreads", "1", "--no-nanny", "--no-dashboard",
                                 "--name", f"worker{k}",
                                 "--local-directory", str(where / f"w{k}")], log))
        with open(file) as fh:
            address = json.load(fh)["address"]
        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in procs[::-1]:
            p.terminate()
        for p in procs[::-1]:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        log.close()


def _results(result):
    # Not the timings, nor the manager's node counts (MANAGER_COLUMNS): those
    # count all a process holds, and a Dask worker's profiler, sampling the
    # task's frames, now and then keeps a few BDDs alive a moment longer.
    keys = [c for c, _ in RESULT_COLUMNS]
    return [{k: r[k] for k in keys} for r in result.rows]


def test_serial_pool_and_dask_give_the_same_results(scheduler, tmp_path):
    def batch(name, **where):
        return run_bench(OPTIONS, str(tmp_path / name), table_format="csv", plots=False,
                         **where)
    serial, pooled, dask = batch("serial", workers=1), batch("pool", workers=2), \
        batch("dask", scheduler=scheduler)
    assert serial.ran == pooled.ran == dask.ran == OPTIONS.maps
    assert not serial.errors and not pooled.errors and not dask.errors
    assert len(serial.rows) >= OPTIONS.maps and all(r["certified"] for r in serial.rows)
    assert _results(pooled) == _results(serial)
    assert _results(dask) == _results(serial)
    # The timings are measurements, each run its own.
    assert all(r["incremental_total_s"] > 0 for r in dask.rows)
