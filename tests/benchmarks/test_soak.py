"""The soak's short version: random specifications run three times over
through the library pipeline and the command line in one process, and as
child processes.  Past the first round (the warm-up) resident memory stays
within 10 %, and nothing is left behind: no file descriptor, no child
process, no temporary file.  (``benchmarks/soak.py`` runs 1000.)"""
import json
import subprocess
import sys
from pathlib import Path

SOAK = Path(__file__).resolve().parents[2] / "benchmarks" / "soak.py"


def test_a_long_lived_process_stays_flat_and_leaves_nothing_behind(tmp_path):
    p = subprocess.run([sys.executable, str(SOAK), "--specs", "40", "--rounds", "3",
                        "--every", "20", "--json"], capture_output=True, text=True,
                       timeout=600, cwd=tmp_path)
    assert p.returncode in (0, 1), p.stderr
    passes = {r["pass"]: r for r in json.loads(p.stdout)}
    assert set(passes) == {"library", "cli", "processes"}
    for r in passes.values():
        assert r["children_left"] == [] and r["fds_after"] <= r["fds_before"], r
    assert passes["processes"]["temporary_files_left"] == []
    assert set(passes["processes"]["outcomes"]) <= {"exit 0", "exit 1"}
    for name in ("library", "cli"):
        assert passes[name]["growth"] <= 0.10, passes[name]
    assert sum(passes["library"]["outcomes"].values()) == 40
    assert p.returncode == 0
