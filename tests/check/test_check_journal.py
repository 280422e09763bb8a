"""The journal of a certificate check: goals verified once are not checked
again, and only by the same check (specification, certificate, checker)."""
from __future__ import annotations

import copy
import json

import pytest

from test_check_cli import SPEC
from gr1kit.check import journal as journal_module
from gr1kit.check import verify_certificate, verify_document
from gr1kit.check.certificate import read_certificate
from gr1kit.check.journal import check_key
from gr1kit.cli import main
from gr1kit.errors import BudgetExceeded, InputError
from gr1kit.logic import GR1Spec, Variable, make_conjuncts, parse_formula
from oracle import Game, certificate_document, strategy_document


def _spec(safety="a' -> n' != n"):
    p = parse_formula
    return GR1Spec(
        variables=(Variable("a", "env"), Variable("n", "sys", 0, 2)),
        sys_init=make_conjuncts("sys_init", [p("n = 0")]),
        sys_safety=make_conjuncts("sys_safety", [p(safety)]),
        env_liveness=make_conjuncts("env_liveness", [p("a")]),
        sys_liveness=make_conjuncts("sys_liveness", [p("n = 2"), p("n = 0")]),
        name="counter")


def _lines(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


@pytest.mark.parametrize("jobs", [1, 2])
def test_recorded_goals_are_not_checked_again(tmp_path, jobs):
    spec = _spec()
    cert = certificate_document(Game(spec), "standard")
    path = tmp_path / "j.jsonl"
    first = verify_certificate(spec, cert, "standard", journal=path, jobs=jobs)
    assert first.ok
    assert first.journal == {"path": str(path), "goals_from_journal": [],
                             "goals_recorded": [0, 1]}
    head, *records = _lines(path)
    assert head["format"] == "gr1kit-verify-journal" and head["goals"] == 2
    assert sorted(r["goal"] for r in records) == [0, 1]
    # Keep goal 1's record only, as if the run had been stopped after it.
    path.write_text("".join(json.dumps(x) + "\n" for x in [head] + [
        r for r in records if r["goal"] == 1]))
    seen = []
    second = verify_certificate(spec, cert, "standard", journal=path, jobs=jobs,
                                progress=seen.append)
    assert second.ok and second.journal["goals_from_journal"] == [1]
    assert second.journal["goals_recorded"] == [0]
    assert seen == ["certificate: goal 2/2 checked, 1 from the journal"]
    assert dict(second.stats)["z3 queries"] < dict(first.stats)["z3 queries"]
    assert "1 of the goals were verified by an earlier run" in second.summary()
    third = verify_certificate(spec, cert, "standard", journal=path)
    assert third.ok and third.journal["goals_from_journal"] == [0, 1]
    assert "journal" in third.to_json()
    assert "journal" not in verify_certificate(spec, cert, "standard").to_json()


def test_failed_goals_are_not_recorded_and_fail_again(tmp_path):
    spec = _spec()
    cert = certificate_document(Game(spec), "standard")
    for b in cert["goals"][1]["outputs"]:
        cert["goals"][1]["outputs"][b] = 0       # n' = 0: breaks safety in goal 1
    path = tmp_path / "j.jsonl"
    plain = verify_certificate(spec, cert, "standard")
    first = verify_certificate(spec, cert, "standard", journal=path)
    assert not first.ok and first.journal["goals_recorded"] == [0]
    assert [r["goal"] for r in _lines(path)[1:]] == [0]
    second = verify_certificate(spec, cert, "standard", journal=path)
    assert not second.ok and second.journal["goals_from_journal"] == [0]
    assert [f.describe() for f in second.failures] == [f.describe() for f in plain.failures]


def test_a_journal_of_another_check_is_refused_and_kept(tmp_path):
    spec = _spec()
    cert = certificate_document(Game(spec), "standard")
    path = tmp_path / "j.jsonl"
    verify_certificate(spec, cert, "standard", journal=path)
    before = path.read_text()
    other = copy.deepcopy(cert)
    other["goals"].reverse()                      # another certificate
    with pytest.raises(InputError, match="belongs to another check"):
        verify_certificate(spec, other, "standard", journal=path)
    with pytest.raises(InputError, match="belongs to another check"):
        verify_certificate(_spec("a' -> n' != n | n = 2"), cert, "standard", journal=path)
    assert path.read_text() == before


def test_the_key_covers_the_checker(monkeypatch):
    spec = _spec()
    cert = read_certificate(certificate_document(Game(spec), "standard"), spec)
    key = check_key(spec, cert)
    assert check_key(spec, cert) == key
    monkeypatch.setattr(journal_module, "_CHECKER_DIGEST", "another checker")
    assert check_key(spec, cert) != key


def test_a_cut_last_line_is_dropped(tmp_path):
    spec = _spec()
    cert = certificate_document(Game(spec), "standard")
    path = tmp_path / "j.jsonl"
    verify_certificate(spec, cert, "standard", journal=path)
    head, first, _ = _lines(path)
    path.write_text(json.dumps(head) + "\n" + json.dumps(first) + "\n" + '{"goal": 1, "que')
    res = verify_certificate(spec, cert, "standard", journal=path)
    assert res.ok and res.journal["goals_from_journal"] == [first["goal"]]
    assert [r["goal"] for r in _lines(path)[1:]] == [first["goal"], 1 - first["goal"]]


@pytest.mark.parametrize("text,message", [
    ('{"format": "gr1kit-certificate"}\n', "line 1: not a gr1kit-verify-journal"),
    ("{\n", "line 1: not a gr1kit-verify-journal"),
    (None, "line 2, column 1: Expecting value"),
    ("goal 7", "line 2: expected a goal number 0..1, got 7"),
])
def test_malformed_journals(tmp_path, text, message):
    spec = _spec()
    cert = certificate_document(Game(spec), "standard")
    path = tmp_path / "j.jsonl"
    if text is None or text == "goal 7":
        verify_certificate(spec, cert, "standard", journal=path)
        head = path.read_text().splitlines()[0]
        text = head + "\n" + ("]\n" if text is None else '{"goal": 7}\n')
    path.write_text(text)
    with pytest.raises(InputError) as err:
        verify_certificate(spec, cert, "standard", journal=path)
    assert message in str(err.value) and str(path) in str(err.value)
    assert path.read_text() == text


def test_no_journal_for_an_explicit_strategy(tmp_path):
    spec = _spec()
    with pytest.raises(InputError, match="certificates only"):
        verify_document(spec, strategy_document(Game(spec), "standard"), "standard",
                        journal=tmp_path / "j.jsonl")
    assert not (tmp_path / "j.jsonl").exists()


def test_cli_journal(tmp_path, capsys, monkeypatch):
    from gr1kit.tasks import load_spec
    spec_path = tmp_path / "follow.structuredslugs"
    spec_path.write_text(SPEC)
    cert = tmp_path / "c.json"
    cert.write_text(json.dumps(certificate_document(Game(load_spec(str(spec_path))), "standard")))
    path = tmp_path / "j.jsonl"
    args = ["verify", str(spec_path), str(cert), "--journal", str(path)]
    assert main(args) == 0
    capsys.readouterr()
    assert main(args + ["--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["journal"]["goals_from_journal"] == [0]
    assert main(args) == 0
    assert "1 of the goals were verified by an earlier run" in capsys.readouterr().out
    # A journal that is not one: exit 2, one line, the file kept.
    assert main(["verify", str(spec_path), str(cert), "--journal", str(cert)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not a gr1kit-verify-journal" in err
    json.loads(cert.read_text())
    # Stopped by the budget: the message says where the goals done are.
    from gr1kit.commands import verify as verify_command

    def over(_args):
        raise BudgetExceeded("over the time budget of 1 s")
    monkeypatch.setattr(verify_command, "_budgeted", over)
    assert main(args) == 3
    err = capsys.readouterr().err
    assert f"the goals verified so far are in the journal {path}" in err


def test_progress_says_how_long_the_rest_will_take():
    from gr1kit.check.certificate import _duration
    assert (_duration(39.6), _duration(725), _duration(7500)) == ("40 s", "12 min",
                                                                   "2 h 5 min")
    spec = _spec()
    seen = []
    cert = certificate_document(Game(spec), "standard")
    assert verify_certificate(spec, cert, "standard", jobs=1, progress=seen.append).ok
    assert seen[0].startswith("certificate: goal 1/2 checked; about ") and seen[0].endswith(
        " left")
    assert seen[1] == "certificate: goal 2/2 checked"
