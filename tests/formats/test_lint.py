"""Warnings about comparisons made constant by a constant out of range."""
from __future__ import annotations

import pytest

from gr1kit.cli import main
from gr1kit.tasks import load_spec
from gr1kit.formats.lint import spec_warnings
from gr1kit.formats.structuredslugs import parse_structuredslugs

HEAD = "[INPUT]\na\n[OUTPUT]\nn:0...3\n[SYS_TRANS]\n"


@pytest.mark.parametrize("formula,want", [
    ("n = 7", "'n = 7' compares n (0...3) with 7, outside its range: it is always false"),
    ("n' != -1", "'n' != -1' compares n (0...3) with -1, outside its range: it is always true"),
    ("n > 3", "'n > 3' never holds: n is in 0...3"),
    ("4 <= n", "'4 <= n' never holds: n is in 0...3"),
    ("n < 0", "'n < 0' never holds: n is in 0...3"),
    ("a -> n = 4", "'n = 4' compares n (0...3) with 4, outside its range"),
])
def test_constant_comparisons_are_reported(formula, want):
    spec = parse_structuredslugs(HEAD + formula + "\n", "w.structuredslugs")
    got = spec_warnings(spec)
    assert len(got) == 1 and got[0].startswith("w.structuredslugs:6:1: SYS_TRANS:1: "), got
    assert want in got[0]


@pytest.mark.parametrize("formula", ["n = 3", "n != 0", "n < 4", "n >= 0", "n <= 3",
                                     "n > 0", "n + 1 = 7", "a"])
def test_meaningful_comparisons_are_not(formula):
    assert spec_warnings(parse_structuredslugs(HEAD + formula + "\n", "w")) == []


def test_the_warning_reaches_the_command_and_changes_nothing(tmp_path, capsys):
    path = tmp_path / "w.structuredslugs"
    path.write_text(HEAD + "a -> n = 7\n[SYS_LIVENESS]\nn = 1\n")
    assert main(["check", str(path), "-q"]) == 1       # a -> false: unrealizable
    err = capsys.readouterr().err
    assert err.count("gr1kit: warning:") == 1
    assert f"{path}:6:1: SYS_TRANS:1: 'n = 7' compares n (0...3) with 7" in err
    # The specification is read as written.
    spec = load_spec(str(path))
    assert "7" in str(spec.sys_safety[0].formula)
