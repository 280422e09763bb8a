"""``gr1kit simulate`` from the shell: Example 1, its printout and JSON,
and a run stopped part way that ``--resume`` takes to the same end."""
import json
import os
import shutil

import pytest

from gr1kit.check import verify_history
from gr1kit.cli import main
from gr1kit.sim import simulate

from sim_examples import SCENARIO1


@pytest.fixture(scope="module")
def example1(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("example1") / "run")
    return out, main(["simulate", SCENARIO1, "--out", out, "--steps", "30", "-q"])


def test_example1_finds_a_dangerous_and_a_safe_region(example1, capsys):
    out, code = example1
    assert code == 0
    with open(os.path.join(out, "summary.json")) as fh:
        s = json.load(fh)
    found = [(e["region"], e["location"], e["group"], e["details"]["class"])
             for e in s["resyntheses"]]
    assert found == [("danger1", "r2", "Dangerous", "large"), ("safe1", "r3", "Safe", "small")]
    assert all(e["history"]["passed"] for e in s["resyntheses"])
    assert verify_history(out).passed
    with open(os.path.join(out, "simulation.json")) as fh:
        sim = json.load(fh)
    assert sim["format"] == "gr1kit-simulation" and sim["simulated_seconds"] > 0
    assert sim["replay"] == "replay.html" and os.path.isfile(os.path.join(out, "replay.html"))
    assert os.path.isfile(os.path.join(out, "inputs", os.path.basename(SCENARIO1)))
    # The survivor in the rubble: the robot guides from then on.
    with open(os.path.join(out, "trace.jsonl")) as fh:
        rows = [json.loads(line) for line in fh]
    met = next(r["step"] for r in rows if r["inputs"]["person"])
    assert rows[met - 1]["region"] == "danger1" and rows[met]["outputs"]["guide"]


def test_the_printout_and_the_json(example1, tmp_path, capsys):
    out, _ = example1
    capsys.readouterr()
    again = str(tmp_path / "again")
    assert main(["simulate", SCENARIO1, "--out", again, "--steps", "8", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["summary"]["steps"] == doc["simulation"]["steps"] >= 8
    assert main(["simulate", SCENARIO1, "--out", again]) == 2          # not empty
    assert "not empty" in capsys.readouterr().err
    shutil.rmtree(again)
    assert main(["simulate", SCENARIO1, "--out", again, "--steps", "4", "--seed", "3"]) == 0
    text = capsys.readouterr().out
    assert "danger1 found in r2, large" in text and "certified (H1-H5)" in text
    assert "replay:" in text and "x real time" in text


class _Stop:
    """An observer that interrupts the run after step ``at``."""

    def __init__(self, at):
        self.at = at

    def step(self, row):
        if row["step"] == self.at:
            raise KeyboardInterrupt


def _end(out):
    with open(os.path.join(out, "trace.jsonl")) as fh:
        trace = [json.loads(line) for line in fh]
    with open(os.path.join(out, "summary.json")) as fh:
        summary = json.load(fh)
    for e in summary["resyntheses"]:
        e.pop("seconds")
    with open(os.path.join(out, "simulation.json")) as fh:
        found = json.load(fh)["found"]
    return trace, summary, found


def test_a_stopped_simulation_resumes_to_the_same_end(tmp_path):
    ref = str(tmp_path / "ref")
    simulate(SCENARIO1, ref, steps=27, seed=5, pictures=False)
    out = str(tmp_path / "stopped")
    with pytest.raises(KeyboardInterrupt):
        simulate(SCENARIO1, out, steps=27, seed=5, observer=_Stop(26))
    # The last checkpoint is at step 25: the run goes on from there.
    result = simulate(SCENARIO1, out, steps=27, seed=5, resume=True, pictures=False)
    assert result.summary["steps"] == 27
    assert _end(out) == _end(ref)
    assert verify_history(out).passed
