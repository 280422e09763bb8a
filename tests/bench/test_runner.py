"""The batch runner: a map's whole re-synthesis sequence, certified, one row
a step; the run it leaves verifies from its files; the table in Parquet and
CSV; the plots; the command's refusals; a batch interrupted and started
again runs only the maps not finished."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from gr1kit.bench import (COLUMNS, MANAGER_COLUMNS, RESULT_COLUMNS, TIMING_COLUMNS, MapJob,
                          map_jobs, read_table, run_map, write_table)
from gr1kit.bench.plots import draw_plots
from gr1kit.cli import main
from gr1kit.testing import assert_history_certified

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")


@pytest.fixture(scope="module")
def kept(tmp_path_factory):
    where = str(tmp_path_factory.mktemp("map") / "map-0000")
    job = MapJob(0, 11, 6, 3, "search_rescue", "dfs", ("incremental", "scratch"), where)
    return job, run_map(job)


def test_every_region_is_found_certified_and_counted_once(kept):
    job, record = kept
    rows = record["rows"]
    assert record["error"] is None
    assert [r["step"] for r in rows] == [1, 2, 3]
    assert [r["regions"] for r in rows] == [4, 5, 6]
    assert sorted(r["region"] for r in rows) == sorted(
        e["discover"]["region"] for e in record["events"]["events"])
    assert [r["run_step"] for r in rows] == sorted(r["run_step"] for r in rows)
    for r in rows:
        assert set(r) == {c for c, _ in COLUMNS}
        assert r["found"] and r["realizable"] and r["verified"] and r["certified"]
        assert r["runs_agree"] and r["strategy_states"] > 0 and r["goals"] >= 1
        assert min(r["bdd_nodes"], r["winning_nodes"], r["strategy_nodes"]) > 0
        assert all(r[c] is not None and r[c] >= 0 for c, _ in TIMING_COLUMNS)
        assert r["incremental_total_s"] >= r["incremental_verify_s"]


def test_the_runs_left_behind_verify_from_their_files(kept):
    job, record = kept
    for kind in job.runs:
        result = assert_history_certified(os.path.join(job.keep, kind))
        assert result.passed
    with open(os.path.join(job.keep, "incremental", "summary.json")) as fh:
        s = json.load(fh)
    assert s["end"] is None and len(s["resyntheses"]) == 3     # stopped after the last find


@pytest.mark.parametrize("ext", ["parquet", "csv"])
def test_the_table_reads_back_as_written(kept, tmp_path, ext):
    if ext == "parquet":
        pytest.importorskip("pyarrow", reason="Parquet needs the bench extra (pyarrow)")
    rows = kept[1]["rows"] + [dict(kept[1]["rows"][0], found=False, realizable=None,
                                   incremental_total_s=None, step=4)]
    path = str(tmp_path / f"t.{ext}")
    write_table(rows, path)
    assert read_table(path) == rows


def test_the_plots_are_drawn(kept, tmp_path):
    pytest.importorskip("matplotlib", reason="the plots need matplotlib")
    files = draw_plots(kept[1]["rows"], str(tmp_path))
    assert [os.path.basename(f) for f in files] == ["phases.png", "ratio.png",
                                                   "realizable.png"]
    assert all(os.path.getsize(f) > 1000 for f in files)


def test_maps_come_round_the_sizes_and_the_templates():
    from gr1kit.bench import BenchOptions
    jobs = map_jobs(BenchOptions(6, (4, 6), 1))
    assert [j.regions for j in jobs] == [4, 5, 6, 4, 5, 6]
    assert [j.template for j in jobs][:4] == ["search_rescue", "classroom", "patrol",
                                              "deliver"]
    assert len({j.seed for j in jobs}) == 6
    assert [j.seed for j in map_jobs(BenchOptions(3, (4, 6), 1))] == [j.seed for j in jobs[:3]]


@pytest.mark.parametrize("args,why", [
    (["--regions", "5..x"], "expected A..B"),
    (["--regions", "9..5"], "A is more than B"),
    (["--regions", "4..6", "--known", "4"], "--known: between 1 and 3"),
    (["--regions", "4..6", "--template", "nope"], "no template 'nope'"),
    (["--regions", "4..6", "--workers", "2", "--scheduler", "tcp://h:1"], "not allowed with"),
])
def test_bad_options_are_one_line_and_exit_2(args, why, tmp_path, capsys):
    try:
        code = main(["bench", "expansions", "--maps", "2", "--out", str(tmp_path / "o")] + args)
    except SystemExit as stop:             # argparse's refusals
        code = stop.code
    err = capsys.readouterr().err
    assert code == 2
    assert why in err and len(err.strip().splitlines()) == 1, err


def test_a_batch_interrupted_and_started_again_runs_only_what_is_left(tmp_path, capsys):
    out = tmp_path / "batch"
    args = ["bench", "expansions", "--maps", "3", "--regions", "4..8", "--seed", "2",
            "--template", "patrol", "--runs", "incremental", "--workers", "1",
            "--format", "csv", "--no-plots", "--out", str(out)]
    first = out / "maps" / "map-0000.json"
    proc = subprocess.Popen([sys.executable, "-m", "gr1kit"] + args, cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not first.exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 3 and "interrupted" in err, err
    done = sorted(os.listdir(out / "maps"))
    assert "map-0000.json" in done and "map-0002.json" not in done
    before = first.read_bytes()
    assert main(args) == 0
    report = capsys.readouterr().out
    assert f"({3 - sum(n.endswith('.json') for n in done)} run now)" in report, report
    assert first.read_bytes() == before                       # not run again
    rows = read_table(str(out / "expansions.csv"))
    assert sorted({r["map"] for r in rows}) == [0, 1, 2]
    assert all(r["certified"] for r in rows)
    # Nothing left to run: the table and the report again, as JSON.
    assert main(args + ["--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["ran"] == 0 and again["steps"] == len(rows) and again["errors"] == []
    # Restarted with other options, the directory is refused.
    assert main(args[:-3] + ["--order", "bfs", "--out", str(out)]) == 2
    assert "other options (order)" in capsys.readouterr().err


def test_the_result_columns_are_the_columns_but_the_measurements():
    assert set(RESULT_COLUMNS) | set(MANAGER_COLUMNS) | set(TIMING_COLUMNS) == set(COLUMNS)
    assert len(RESULT_COLUMNS) + len(MANAGER_COLUMNS) + len(TIMING_COLUMNS) == len(COLUMNS)
    assert not any(c.endswith("_s") for c, _ in RESULT_COLUMNS)
    assert {"winning_nodes", "strategy_nodes"} <= {c for c, _ in RESULT_COLUMNS}
