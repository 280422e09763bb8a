"""``gr1kit verify``: exit codes 0 (verified), 4 (failed), 2 (bad input)."""
from __future__ import annotations

import json

import pytest

from gr1kit.cli import main
from oracle import Game, certificate_document, strategy_document

SPEC = """[INPUT]
a
[OUTPUT]
b
[SYS_TRANS]
b' <-> a'
[ENV_LIVENESS]
a
[SYS_LIVENESS]
b
"""


def _files(tmp_path, broken=False):
    from gr1kit.tasks import load_spec
    spec_path = tmp_path / "follow.structuredslugs"
    spec_path.write_text(SPEC)
    spec = load_spec(str(spec_path))
    doc = strategy_document(Game(spec), "standard")
    if broken:
        for s in doc["states"]:
            s["valuation"]["b"] = not s["valuation"]["a"]
    strat = tmp_path / "s.json"
    strat.write_text(json.dumps(doc))
    return str(spec_path), str(strat), spec


def test_verify_ok(tmp_path, capsys):
    spec, strat, _ = _files(tmp_path)
    assert main(["verify", spec, strat]) == 0
    assert capsys.readouterr().out.startswith("verified (strategy, standard)")


def test_verify_failed_exit_4(tmp_path, capsys):
    spec, strat, _ = _files(tmp_path, broken=True)
    assert main(["verify", spec, strat]) == 4
    out = capsys.readouterr()
    assert "[safety]" in out.out and "SYS_TRANS:1" in out.out
    assert out.err.startswith("gr1kit: FAILED verification")


def test_verify_json(tmp_path, capsys):
    spec, strat, _ = _files(tmp_path, broken=True)
    assert main(["verify", "--json", spec, strat]) == 4
    doc = json.loads(capsys.readouterr().out)
    assert doc["ok"] is False and doc["failures"][0]["obligation"]


def test_verify_certificate(tmp_path, capsys):
    spec, _, parsed = _files(tmp_path)
    cert = tmp_path / "c.json"
    cert.write_text(json.dumps(certificate_document(Game(parsed), "robotics")))
    assert main(["verify", spec, str(cert)]) == 0
    assert "certificate, robotics" in capsys.readouterr().out


def test_verify_certificate_jobs(tmp_path, capsys):
    spec_path = tmp_path / "two.structuredslugs"
    spec_path.write_text(SPEC + "b | !a\n")        # two sys goals: two goals to share out
    from gr1kit.tasks import load_spec
    cert = tmp_path / "c.json"
    cert.write_text(json.dumps(certificate_document(Game(load_spec(str(spec_path))), "standard")))
    assert main(["verify", "--json", "--jobs", "2", str(spec_path), str(cert)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["ok"] and doc["stats"]["jobs"] == 2 and doc["stats"]["goals"] == 2
    assert set(doc["z3_seconds"]) >= {"safety", "completeness", "liveness"}
    # An explicit strategy ignores --jobs.
    spec, strat, _ = _files(tmp_path)
    assert main(["verify", "--jobs", "2", spec, strat]) == 0
    capsys.readouterr()
    with pytest.raises(SystemExit) as usage:
        main(["verify", "--jobs", "0", spec, strat])
    assert usage.value.code == 2
    assert "must be at least 1" in capsys.readouterr().err


def test_verify_bad_input_exit_2(tmp_path, capsys):
    spec, strat, _ = _files(tmp_path)
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "gr1kit-strategy", "version": 1}')
    assert main(["verify", spec, str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "$: missing key 'variables'" in err
    assert main(["verify", spec, str(tmp_path / "none.json")]) == 2
