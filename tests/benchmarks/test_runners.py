"""The benchmark runners on tiny instances: CSV rows, statuses, exit codes.

No timing is asserted: speed lives in ``benchmarks/`` as measured ratios.
The instances are written here (small slugsin games), so the test needs
neither ``shared/benchmarks`` nor a peer tool.
"""
from __future__ import annotations

import csv
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
RUNNER = REPO / "benchmarks" / "run_benchmarks.py"
PEERS = REPO / "benchmarks" / "compare_peers.py"

# Realizable: the system copies the input, with a goal it can meet.
COPY = """[INPUT]
a
[OUTPUT]
b
[SYS_TRANS]
| & b' a' & ! b' ! a'
[ENV_LIVENESS]
a
[SYS_LIVENESS]
b
"""
# Unrealizable: the system must keep b equal to the next input, yet also
# visit !b infinitely often while the environment may keep a true forever
# (no environment liveness).
NEVER = """[INPUT]
a
[OUTPUT]
b
[SYS_TRANS]
| & b' a' & ! b' ! a'
[SYS_LIVENESS]
! b
"""


def _bench(tmp_path):
    root = tmp_path / "bench"
    (root / "toy").mkdir(parents=True)
    (root / "toy" / "copy_1.slugsin").write_text(COPY)
    (root / "toy" / "copy_2.slugsin").write_text(COPY)
    (root / "slugs_examples").mkdir()
    # named like the README's known-unrealizable example, so the built-in
    # expectation applies to it
    (root / "slugs_examples" / "unrealizable1.slugsin").write_text(NEVER)
    return root


def _run(script, *args):
    return subprocess.run([sys.executable, str(script), *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def _rows(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return {r["file"]: r for r in csv.DictReader(fh)}


def test_runner_records_each_instance(tmp_path):
    root = _bench(tmp_path)
    out = tmp_path / "out"
    r = _run(RUNNER, "--benchmarks", root, "--out", out, "--tag", "t", "--timeout", 60,
             "--no-plot")
    assert r.returncode == 0, r.stderr
    rows = _rows(out / "t.csv")
    assert set(rows) == {"toy/copy_1.slugsin", "toy/copy_2.slugsin",
                         "slugs_examples/unrealizable1.slugsin"}
    copy1 = rows["toy/copy_1.slugsin"]
    assert (copy1["family"], copy1["series"], copy1["param"]) == ("toy", "copy", "1")
    assert copy1["verdict"] == copy1["expected"] == "realizable"
    assert copy1["status"] == "ok"
    assert copy1["verified"] == "True"
    assert int(copy1["strategy_states"]) >= 1
    assert float(copy1["peak_rss_mb"]) > 0
    for col in ("wall_s", "synthesis_s", "verify_s", "fixpoint_s", "z3_check_s"):
        assert float(copy1[col]) >= 0
    # verify_s is the export plus the z3 check, each also in its own column.
    assert float(copy1["verify_s"]) == pytest.approx(
        float(copy1["certificate_s"] or 0) + float(copy1["z3_check_s"]), abs=2e-4)
    with open(out / "t.csv", newline="") as fh:
        header = next(csv.reader(fh))
    assert len(header) == len(set(header)), "duplicate CSV columns"
    unreal = rows["slugs_examples/unrealizable1.slugsin"]
    assert unreal["param"] == ""
    assert unreal["verdict"] == unreal["expected"] == "unrealizable"
    assert unreal["status"] == "ok"
    assert unreal["verify_s"] == ""  # nothing to verify


def test_runner_flags_a_wrong_verdict(tmp_path):
    root = _bench(tmp_path)
    out = tmp_path / "out"
    r = _run(RUNNER, "--benchmarks", root, "--out", out, "--tag", "w", "--timeout", 60,
             "--no-plot", "--no-verify", "--families", "toy",
             "--expect", "copy_2=unrealizable")
    assert r.returncode == 1
    assert "WRONG VERDICT: toy/copy_2.slugsin" in r.stderr
    rows = _rows(out / "w.csv")
    assert rows["toy/copy_2.slugsin"]["status"] == "WRONG VERDICT"
    assert rows["toy/copy_1.slugsin"]["status"] == "ok"
    assert rows["toy/copy_1.slugsin"]["verified"] == ""  # --no-verify


def test_runner_refuses_bad_options(tmp_path):
    root = _bench(tmp_path)
    r = _run(RUNNER, "--benchmarks", root, "--families", "nosuch", "--out", tmp_path)
    assert r.returncode != 0 and "unknown families" in r.stderr
    r = _run(RUNNER, "--benchmarks", root, "--expect", "copy_1=maybe", "--out", tmp_path)
    assert r.returncode != 0 and "realizable|unrealizable|unknown" in r.stderr


def test_compare_peers_times_gr1kit_alone(tmp_path):
    root = _bench(tmp_path)
    out = tmp_path / "out"
    doc = tmp_path / "docs" / "performance.md"   # a folder not there yet
    r = _run(PEERS, "--benchmarks", root, "--families", "toy", "--tools", "gr1kit",
             "--repeats", 2, "--timeout", 60, "--out", out, "--tag", "p", "--docs", doc)
    assert r.returncode == 0, r.stderr
    with open(out / "p-runs.csv", newline="", encoding="utf-8") as fh:
        runs = list(csv.DictReader(fh))
    # 2 files x 2 modes x 2 repeats
    assert len(runs) == 8
    assert {r["status"] for r in runs} == {"ok"}
    assert {r["verdict"] for r in runs} == {"realizable"}
    with open(out / "p-summary.csv", newline="", encoding="utf-8") as fh:
        summary = list(csv.DictReader(fh))
    assert len(summary) == 4
    for s in summary:
        assert float(s["min_s"]) <= float(s["median_s"]) <= float(s["max_s"])
        assert s["ratio_vs_fastest_peer"] == ""  # no peer ran
    text = doc.read_text()
    assert text.startswith("# Performance")   # a missing page is made whole
    assert "### Measured: gr1kit and its peers" in text and "| copy_2 |" in text
    # the plot is written next to the page and shown on it (matplotlib is in .[plot])
    pytest.importorskip("matplotlib")
    picture = tmp_path / "docs" / "performance-peers.png"
    assert picture.stat().st_size > 0
    assert "](performance-peers.png)" in text
    # The command shown reproduces the measurement; where it wrote (--out,
    # --tag, --docs: paths of this machine's) is not part of it.
    shown = [ln for ln in text.splitlines()
             if ln.startswith(".venv/bin/python benchmarks/compare_peers.py")]
    assert len(shown) == 1 and "--repeats 2 --timeout 60" in shown[0], shown
    for where in ("--out", "--tag", "--docs", str(out), str(doc)):
        assert where not in shown[0], shown[0]
    # A second run rewrites the marked section only: the hand-written text
    # around it stays.
    doc.write_text("# Mine\n\nHAND BEFORE\n\n" + text[text.index("<!-- compare_peers:begin"):]
                   + "\nHAND AFTER\n")
    r = _run(PEERS, "--benchmarks", root, "--families", "toy", "--tools", "gr1kit",
             "--repeats", 1, "--match", "copy_1", "--out", out, "--tag", "q", "--docs", doc)
    assert r.returncode == 0, r.stderr
    again = doc.read_text()
    assert again.startswith("# Mine\n\nHAND BEFORE\n\n<!-- compare_peers:begin")
    assert again.endswith("<!-- compare_peers:end -->\n\nHAND AFTER\n"), again[-200:]
    assert "| copy_1 |" in again and "| copy_2 |" not in again
    # A page without the markers is refused, one line naming it, and left
    # as it is, picture included.
    doc.write_text("# Someone else's page\n")
    drawn = picture.read_bytes()
    r = _run(PEERS, "--benchmarks", root, "--families", "toy", "--tools", "gr1kit",
             "--repeats", 1, "--match", "copy_1", "--out", out, "--tag", "s", "--docs", doc)
    assert r.returncode == 2, r
    assert r.stderr.strip().splitlines()[-1].startswith(f"{doc}: expected one"), r.stderr
    assert doc.read_text() == "# Someone else's page\n"
    assert picture.read_bytes() == drawn


def test_compare_peers_times_the_pipeline_in_process_too(tmp_path):
    """gr1kit-lib beside gr1kit: its time is the driver's pipeline, the
    controller mode writes the controller, the table has a row per mode."""
    root = _bench(tmp_path)
    out = tmp_path / "out"
    r = _run(PEERS, "--benchmarks", root, "--families", "toy", "--match", "copy_1",
             "--tools", "gr1kit,gr1kit-lib", "--repeats", 1, "--timeout", 60, "--out", out,
             "--tag", "p", "--no-docs")
    assert r.returncode == 0, r.stderr
    with open(out / "p-runs.csv", newline="", encoding="utf-8") as fh:
        runs = {(r["tool"], r["mode"]): r for r in csv.DictReader(fh)}
    assert set(runs) == {(t, m) for t in ("gr1kit", "gr1kit-lib")
                         for m in ("realizability", "controller")}
    assert {r["status"] for r in runs.values()} == {"ok"}
    lib = runs["gr1kit-lib", "controller"]
    assert "write=" in lib["phases"] and float(lib["time_s"]) < float(lib["wall_s"])
    whole = runs["gr1kit", "realizability"]
    assert whole["time_s"] == whole["wall_s"]
    assert "| copy_1 | realizability |" in r.stdout and "| copy_1 | controller |" in r.stdout


def test_compare_peers_targets():
    """The page's target column: a ratio above a second's peer or 0.3 s,
    an absolute bound (and the in-process ratio) below."""
    sys.path.insert(0, str(REPO / "benchmarks"))
    try:
        import compare_peers as cp
    finally:
        sys.path.pop(0)
    assert cp.target(0.9, None, 2.0)[0] is True and cp.target(1.1, None, 2.0)[0] is False
    assert cp.target(0.5, None, 0.5)[0] is True and cp.target(0.6, None, 0.5)[0] is False
    assert cp.target(0.14, 0.02, 0.01)[0] is True
    assert cp.target(0.16, 0.02, 0.01)[0] is False      # whole process over 0.15 s
    assert cp.target(0.14, 0.03, 0.01)[0] is False      # in process over 2x the peer
    assert cp.target(None, 0.01, 0.01)[0] is None       # not measured: no verdict


def test_compare_peers_writes_bytecode_first(tmp_path, monkeypatch):
    """The runs time gr1kit as installed from a wheel: its modules'
    bytecode written, even where PYTHONDONTWRITEBYTECODE is set."""
    import importlib.util
    sys.path.insert(0, str(REPO / "benchmarks"))
    try:
        import compare_peers as cp
    finally:
        sys.path.pop(0)
    monkeypatch.setenv("PYTHONDONTWRITEBYTECODE", "1")
    (tmp_path / "pkg" / "sub").mkdir(parents=True)
    mods = [tmp_path / "pkg" / "__init__.py", tmp_path / "pkg" / "sub" / "m.py"]
    for m in mods:
        m.write_text("X = 1\n", encoding="utf-8")
    assert cp.compile_gr1kit(tmp_path / "pkg")
    assert all(Path(importlib.util.cache_from_source(str(m))).is_file() for m in mods)


def test_omega_driver_reads_slugsin():
    """The omega driver's own slugsin reading, without omega installed."""
    sys.path.insert(0, str(REPO / "benchmarks"))
    try:
        import _omega_driver as drv
    finally:
        sys.path.pop(0)
    sec = drv.read_slugsin(COPY + "# a comment\n")
    assert sec["INPUT"] == ["a"] and sec["OUTPUT"] == ["b"]
    assert drv._rename("| & b' a' x", {"a": "v0", "b": "v1"}) == "| & v1' v0' x"
    assert drv._primed(sec["SYS_TRANS"]) and not drv._primed(sec["SYS_LIVENESS"])


def test_gr1kit_driver_jobs_and_workers_memory():
    """``--jobs 2`` forks for the strategy relations of a two-goal game (the
    workers' peak is reported), ``--jobs 1`` does not; same verdict."""
    spec = os.path.join(REPO, "..", "shared", "benchmarks", "slugs_examples",
                        "multi_robot_scenario.slugsin")
    if not os.path.exists(spec):
        pytest.skip("benchmarks not present")
    got = {}
    for jobs in (1, 2):
        r = _run(REPO / "benchmarks" / "_gr1kit_driver.py", spec, "--jobs", jobs)
        assert r.returncode == 0, r.stderr
        got[jobs] = json.loads(r.stdout.strip().splitlines()[-1])
    assert got[1]["realizable"] is got[2]["realizable"] is True
    assert got[1]["workers_peak_rss_mb"] == 0 < got[2]["workers_peak_rss_mb"]


def _repo_files():
    """The repository's files that git does not ignore, tracked or not."""
    r = subprocess.run(["git", "-C", str(REPO), "ls-files", "--cached", "--others",
                        "--exclude-standard"], capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip("not a git checkout")
    return set(r.stdout.splitlines())


def test_verify_scale_goes_on_from_its_journal(tmp_path):
    script = REPO / "benchmarks" / "verify_scale.py"
    bench, out = _bench(tmp_path), tmp_path / "scale"
    args = ["toy/copy_1", "--benchmarks", bench, "--out", out, "--budget", 100]
    before = _repo_files()
    first = _run(script, *args)
    assert first.returncode == 0, first.stderr
    assert "toy/copy_1: synthesis and certificate (gr1kit check " in first.stdout, first.stdout
    assert "toy/copy_1: verified; 1/1 goals recorded" in first.stdout
    assert first.stdout.rstrip().endswith("(summed over processes)"), first.stdout
    cert, journal = out / "toy__copy_1.certificate.json", out / "toy__copy_1.journal"
    assert json.loads(cert.read_text())["goals"] and journal.exists()
    assert _repo_files() == before                  # nothing written into the tree
    status = _run(script, "--status", *args)
    assert status.returncode == 0 and status.stdout.strip().startswith(
        "toy/copy_1: 1/1 goals recorded"), status.stdout
    assert "; verified (the verify step logged at " in status.stdout, status.stdout
    # A journal edited by hand: one line on stderr naming it, exit 2, no traceback.
    kept = journal.read_text()
    for bad in (kept.replace('"at":"', '"at":"x', 1), kept + "{not json\n",
                kept + "[1]\n"):
        journal.write_text(bad)
        broken = _run(script, "--status", *args)
        assert broken.returncode == 2 and broken.stdout == "", broken
        assert broken.stderr.startswith(f"{journal}: not a journal gr1kit wrote ("), broken
        assert len(broken.stderr.strip().splitlines()) == 1, broken.stderr
    journal.write_text(kept)
    # The next sitting takes the certificate and the journal from the folder.
    made = cert.stat().st_mtime_ns
    again = _run(script, *args)
    assert again.returncode == 0 and "synthesis" not in again.stdout, again.stdout
    assert "toy/copy_1: verified; 1/1 goals recorded" in again.stdout
    assert cert.stat().st_mtime_ns == made             # the certificate is kept
    with open(out / "log.csv", newline="") as fh:
        steps = [(r["step"], r["exit"], r["goals_recorded"]) for r in csv.DictReader(fh)]
    assert steps == [("certificate", "0", ""), ("verify", "0", "1"), ("verify", "0", "1")]
    # A journal of another checker is moved aside, not overwritten.
    lines = journal.read_text().splitlines()
    head = json.loads(lines[0])
    head["key"] = "0" * 64
    journal.write_text("\n".join([json.dumps(head)] + lines[1:]) + "\n")
    moved = _run(script, *args)
    assert moved.returncode == 1 and "moved to" in moved.stdout
    assert (out / "toy__copy_1.journal.000000000000").exists() and not journal.exists()
    status = _run(script, "--status", *args)
    assert "toy/copy_1: no journal yet" in status.stdout
    only = _run(script, "toy/copy_2", "--certificate-only", *args[1:])
    assert only.returncode == 0 and "toy/copy_2: certificate" in only.stdout
    assert (out / "toy__copy_2.certificate.json").exists()
    assert not (out / "toy__copy_2.journal").exists()
    # --remake: the certificate and its journal are renamed aside, and a new
    # certificate is made and verified.
    _run(script, *args)
    old = hashlib.sha256(cert.read_bytes()).hexdigest()[:12]
    remade = _run(script, "--remake", *args)
    assert remade.returncode == 0, remade.stdout + remade.stderr
    assert "set aside" in remade.stdout and "synthesis" in remade.stdout
    assert "toy/copy_1: verified; 1/1 goals recorded" in remade.stdout
    for name in ("toy__copy_1.certificate.json", "toy__copy_1.journal"):
        assert (out / f"{name}.replaced-{old}").exists(), name
    assert cert.exists() and journal.exists()
    assert _repo_files() == before


def test_verify_scale_writes_outside_the_repository(tmp_path):
    """By default into the temporary directory; an ``--out`` inside the
    repository is refused in one line, exit 2, before anything runs."""
    script = REPO / "benchmarks" / "verify_scale.py"
    bench = _bench(tmp_path)
    env = dict(os.environ, TMPDIR=str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    r = subprocess.run([sys.executable, str(script), "toy/copy_1", "--benchmarks", str(bench),
                        "--certificate-only"], capture_output=True, text=True, timeout=120,
                       env=env)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "tmp" / "gr1kit-verify-scale" / "toy__copy_1.certificate.json").exists()
    inside = REPO / "benchmarks" / "results" / "scale"
    refused = _run(script, "toy/copy_1", "--benchmarks", bench, "--out", inside)
    assert refused.returncode == 2 and refused.stdout == "", refused
    assert refused.stderr == (f"{inside}: inside the repository; --out must be a folder"
                              " outside it\n")
    assert not inside.exists() or not any(inside.glob("toy__copy_1*"))


def test_verify_scale_passes_on_gr1kit_refusing_a_journal(tmp_path):
    script = REPO / "benchmarks" / "verify_scale.py"
    bench, out = _bench(tmp_path), tmp_path / "scale"
    args = ["toy/copy_1", "--benchmarks", bench, "--out", out, "--budget", 100]
    assert _run(script, *args).returncode == 0
    journal = out / "toy__copy_1.journal"
    kept = journal.read_text()
    for bad, where in ((kept + "{not json\n", "line 3, column 2: "),
                       (kept + "[1]\n", "line 3: ")):
        journal.write_text(bad)
        broken = _run(script, "--status", *args)
        assert f"gr1kit wrote ({where}" in broken.stderr, broken.stderr
        # A sitting on it: gr1kit verify refuses the journal; the runner
        # passes its one line on, exit 2, and logs the step.
        sitting = _run(script, *args)
        assert sitting.returncode == 2, sitting
        lines = sitting.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(
            f"toy/copy_1: verify step exit 2: gr1kit: {journal}: {where}"), sitting.stderr
        assert journal.read_text() == bad
        with open(out / "log.csv", newline="", encoding="utf-8") as fh:
            assert list(csv.DictReader(fh))[-1]["exit"] == "2"


def test_verify_scale_status_estimates_what_is_left(tmp_path):
    sys.path.insert(0, str(REPO / "benchmarks"))
    try:
        import verify_scale
    finally:
        sys.path.pop(0)
    journal = tmp_path / "j"
    rows = [{"format": "gr1kit-verify-journal", "version": 1, "key": "k", "goals": 5},
            {"goal": 0, "seconds": 100.0}, {"goal": 3, "seconds": 300.0},
            {"goal": 1, "seconds": 200.0}]
    journal.write_text("".join(json.dumps(r) + "\n" for r in rows))
    assert verify_scale._status("g/g_5", str(journal)) == (
        "g/g_5: 3/5 goals recorded, 10.0 min of goal checks (summed over processes)"
        " so far; median goal 200 s, so about 0.1 h of one process for the other 2")
    rows += [{"goal": 2, "seconds": 1.0, "at": "2026-01-02T03:00:00+00:00"},
             {"goal": 4, "seconds": 1.0, "at": "2026-01-02T03:04:05+00:00"}]
    journal.write_text("".join(json.dumps(r) + "\n" for r in rows))
    assert verify_scale._status("g/g_5", str(journal)).endswith("so far")
    # With the folder's log: all goals recorded is not yet verified; a
    # verify step that exited 0 after the last goal, with every goal, is.
    log = tmp_path / "log.csv"
    head = "utc,instance,step,exit,wall_s,peak_rss_mib,goals_recorded,goals\n"
    log.write_text(head
                   + "2026-01-02T03:04:06+00:00,g/g_5,verify,3,9.0,1.0,5,5\n"
                   + "2026-01-02T03:04:06+00:00,g/other,verify,0,9.0,1.0,5,5\n"
                   + "2026-01-02T03:04:04+00:00,g/g_5,verify,0,9.0,1.0,5,5\n")
    left = verify_scale._status("g/g_5", str(journal), str(log))
    assert left.endswith("(summed over processes); the initial obligation is left to the"
                         " next sitting"), left
    assert verify_scale._status("g/g_5", str(journal), str(tmp_path / "none.csv")) == left
    log.write_text(log.read_text() + "2026-01-02T03:09:00+00:00,g/g_5,verify,0,9.0,1.0,5,5\n"
                   + "not,a,row\n")
    assert verify_scale._status("g/g_5", str(journal), str(log)).endswith(
        "; verified (the verify step logged at 2026-01-02T03:09:00+00:00 exited 0)")
