"""The gr1c writer: the text it writes decides the game it was given.

The text is read back here (gr1c's formula syntax is a subset of gr1kit's
infix one, but for ``True``/``False``) and solved by gr1kit beside the
original; where gr1c itself is installed (``benchmarks/install_peers.sh``)
it is run on the text too.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from hypothesis import assume, example, given, strategies as st

from gr1kit.errors import SpecSemanticError
from gr1kit.formats.gr1c import dump_gr1c
from gr1kit.formats.slugsin import parse_slugsin
from gr1kit.formats.structuredslugs import parse_structuredslugs
from gr1kit.logic.ast import variables_of
from gr1kit.logic.parser import parse_formula
from gr1kit.logic.spec import GR1Spec, Variable, make_conjuncts, validate_spec
from gr1kit.symbolic import SolveOptions, solve_gr1
from gr1kit.testing import gr1_specs

SECTIONS = {"ENVINIT": "env_init", "SYSINIT": "sys_init", "ENVTRANS": "env_safety",
            "SYSTRANS": "sys_safety", "ENVGOAL": "env_liveness", "SYSGOAL": "sys_liveness"}


def read_back(text: str) -> GR1Spec:
    """The specification a gr1c text states, as gr1kit reads formulas."""
    found = dict(re.findall(r"^(\w+): ?(.*?);$", text, re.M))
    variables = tuple(Variable(n, owner) for owner, key in (("env", "ENV"), ("sys", "SYS"))
                      for n in found[key].split())
    parts = {}
    for key, part in SECTIONS.items():
        body = found[key].replace("True", "TRUE").replace("False", "FALSE")
        if key.endswith("INIT"):
            pieces = [body]
        else:
            op = "[]<> " if key.endswith("GOAL") else "[] "
            pieces = [p[len(op):] for p in re.split(r" & (?=\[\])", body)]
            assert all(p for p in pieces), body
        parts[part] = make_conjuncts(part, [parse_formula(p) for p in pieces])
    return validate_spec(GR1Spec(variables=variables, **parts))


def _reads_only(spec, part, owner):
    own = {v.name for v in spec.variables if v.owner == owner}
    return all({v.name for v in variables_of(c.formula)} <= own for c in spec.part(part))


def _verdict(spec, semantics):
    return solve_gr1(spec, semantics, SolveOptions(jobs=1)).realizable


@given(gr1_specs(max_bits=5), st.sampled_from(["standard", "robotics"]))
@example(parse_structuredslugs(
    "[INPUT]\na\n[OUTPUT]\nb\nn:1...2\n[SYS_TRANS]\nb' <-> !a'\n"
    "[ENV_LIVENESS]\na & !a'\n[SYS_LIVENESS]\nb & n' = 2\n"), "standard")
def test_the_text_decides_the_same_game(spec, semantics):
    if semantics == "standard":
        assume(_reads_only(spec, "sys_init", "sys"))
    out = dump_gr1c(spec, semantics)
    back = read_back(out.text)
    assert _verdict(back, semantics) == _verdict(spec, semantics)
    assert out.init == {"standard": "ALL_ENV_EXIST_SYS_INIT", "robotics": "ALL_INIT"}[semantics]


def test_transition_goals_become_recorded_steps():
    spec = parse_slugsin("[INPUT]\na\n[OUTPUT]\nb\n[ENV_LIVENESS]\n& a ! a'\n"
                         "[SYS_LIVENESS]\n^ b b'\nb\n")
    out = dump_gr1c(spec)
    assert out.goal_vars == ("_goal0", "_goal1")
    assert "SYS: b _goal0 _goal1;" in out.text
    assert "[] (_goal0' <-> (a & !a'))" in out.text
    assert "ENVGOAL: []<> _goal0;" in out.text and "SYSGOAL: []<> _goal1 & []<> b;" in out.text


def test_names_outside_gr1c_identifiers_are_renamed():
    spec = parse_slugsin("[INPUT]\nTrue\nx_1\n[OUTPUT]\nx@0.0.5\nx@1\n[SYS_TRANS]\n& x@1' True'\n")
    out = dump_gr1c(spec)
    assert out.names == {"True_1": "True", "x_1": "x_1", "x_0.0.5": "x@0.0.5",
                         "x_1_1": "x@1"}
    assert "ENV: True_1 x_1;" in out.text and "SYS: x_0.0.5 x_1_1;" in out.text
    assert "SYSTRANS: [] (x_1_1' & True_1');" in out.text
    ints = dump_gr1c(parse_structuredslugs("[OUTPUT]\nn:-1...1\n[SYS_TRANS]\nn' = -1\n"))
    assert "SYS: n_0 n_1;" in ints.text


def test_standard_semantics_refuses_mixed_initial_conditions():
    spec = parse_slugsin("[INPUT]\na\n[OUTPUT]\nb\n[SYS_INIT]\n| a b\n", "m.slugsin")
    with pytest.raises(SpecSemanticError, match=r"SYS_INIT:1: .* reads a") as err:
        dump_gr1c(spec)
    assert str(err.value).startswith("m.slugsin:")
    assert dump_gr1c(spec, "robotics").init == "ALL_INIT"


def _gr1c():
    peers = Path(os.environ.get("PEERS_DIR") or Path(__file__).resolve().parents[3] / "peers")
    built = peers / "bin" / "gr1c"
    return str(built) if built.is_file() else shutil.which("gr1c")


@pytest.mark.skipif(_gr1c() is None, reason="gr1c not installed (benchmarks/install_peers.sh)")
@pytest.mark.parametrize("text,realizable", [
    ("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n! ^ b' a'\n[ENV_LIVENESS]\na\n[SYS_LIVENESS]\nb\n", True),
    ("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n! ^ b' a'\n[SYS_LIVENESS]\n& b ! b'\n", False),
    ("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n! ^ b' a'\n[ENV_LIVENESS]\n& a ! a'\n"
     "[SYS_LIVENESS]\n& b ! b'\n", True),
])
def test_gr1c_agrees(tmp_path, text, realizable):
    spec = parse_slugsin(text)
    assert _verdict(spec, "standard") is realizable
    out = dump_gr1c(spec)
    (tmp_path / "s.spc").write_text(out.text)
    r = subprocess.run([_gr1c(), "-r", "-n", out.init, str(tmp_path / "s.spc")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == (0 if realizable else 3), r.stdout + r.stderr
