"""The encoding's variable groups: each bit sits next to its primed copy
whatever order the bits were declared in, so that one manager can take
on another's order (the solver's rival, :mod:`gr1kit.symbolic.processes`)."""
import os

import pytest

from gr1kit.symbolic.backend import available_backends, make_manager
from gr1kit.symbolic.game import declare_in_order, encode_spec
from gr1kit.tasks import load_spec

pytestmark = pytest.mark.skipif("cudd" not in available_backends(), reason="groups are CUDD's")

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "examples")


def _apart(mgr, game) -> list:
    bdd = mgr.bdd
    return [b for b in game.env_bits + game.sys_bits
            if abs(bdd.level_of_var(b + "'") - bdd.level_of_var(b)) != 1]


@pytest.mark.parametrize("name", ["example1_search_rescue.task.json",
                                  "example2_classroom.task.json"])
@pytest.mark.parametrize("declared", ["reversed", "kept from an earlier game"])
def test_sifting_keeps_each_bit_beside_its_primed_copy(name, declared):
    spec = load_spec(os.path.join(EXAMPLES, name))
    mgr = make_manager("cudd", True)
    if declared == "reversed":        # as the solver's rival declares them
        declare_in_order(mgr, spec, reversed(spec.variables))
    else:
        encode_spec(spec, mgr=mgr)
    game = encode_spec(spec, mgr=mgr)
    mgr._mod.reorder(mgr.bdd)
    assert _apart(mgr, game) == []
