"""Formulas of any depth hash, compare and encode: a slugs file's chain of a
thousand ``|`` (grid_onehot_32's one-hot constraint) is no recursion."""
import sys

from gr1kit.cli import main
from gr1kit.logic.ast import Not, Or, Var

DEPTH = 4 * sys.getrecursionlimit()


def _chain(n, last="a0"):
    u = Var(last)
    for i in range(1, n):
        u = Or((Not(Var(f"a{i % 7}")), u))
    return u


def test_a_deep_formula_hashes_and_compares():
    a, b = _chain(DEPTH), _chain(DEPTH)
    assert a is not b
    assert hash(a) == hash(b) and a == b
    assert a != _chain(DEPTH, last="a1") and a != _chain(DEPTH - 1)
    assert {a: 1}[b] == 1


def test_a_deep_slugs_formula_is_checked(tmp_path, capsys):
    chain = " ".join(["| x'"] * DEPTH) + " y'"
    path = tmp_path / "deep.slugsin"
    path.write_text("[INPUT]\ne\n\n[OUTPUT]\nx\ny\n\n[SYS_TRANS]\n" + chain
                    + "\n\n[SYS_LIVENESS]\nx\n")
    assert main(["check", str(path), "--quiet"]) == 0, capsys.readouterr().err
