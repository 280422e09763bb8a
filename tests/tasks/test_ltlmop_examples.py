"""All twenty example projects of LTLMoP (src/examples), against LTLMoP's verdicts.

The projects are other people's work (VerifiableRobotics/LTLMoP, GPL) and
are not in this repository: set LTLMOP_EXAMPLES to a copy of LTLMoP's
``src/examples``; without it the eight in ``../shared/corpus/ltlmop`` run.
LTLMoP's verdicts are those of LTLMoP's own compiler and JTLV (docs/ltlmop.md
says how they were obtained); the two projects LTLMoP fails on have
gr1kit's verdict, with its verified controller.
"""
import os

import pytest

from conftest import SHARED
from gr1kit.synthesis import SynthesisOptions, synthesize
from gr1kit.tasks import load_spec

DIRS = [d for d in (os.environ.get("LTLMOP_EXAMPLES"), os.path.join(SHARED, "corpus", "ltlmop"))
        if d]

#: project -> LTLMoP's verdict (True realizable), None where LTLMoP fails.
VERDICTS = {
    "CleanRooms/iRobotCreatewithpickup.spec": True,
    "DeliverMeals/meals.spec": True,
    "FollowInLTL/followtest.spec": True,
    "ScareTheRobot/SpiderAndNao.spec": True,
    "firefighting/firefighting.spec": True,
    "grocery/grocery.spec": True,
    "hideandseek/hideandseek.spec": True,
    "lineFollower/linefollower.spec": True,
    "ltlworkshop/patrol.spec": True,
    "robotWaiter/robotWaiter.spec": True,
    "slurp_unsynth/camera.spec": False,
    "slurp_unsynth/follow.spec": False,
    "slurp_unsynth/meals.spec": False,
    "slurptest/slurptest.spec": True,
    "slurptest/slurptest_unreal.spec": False,
    "testing/OMPL/final_demo.spec": True,
    "testing/bears/bears.spec": None,       # LTLMoP: TypeError in findRegionNear
    "testing/taxi/Taxi.spec": None,         # LTLMoP: its decomposition does not end
    "unsynth/unsynth_counter.spec": False,
    "unsynth/unsynth_simple.spec": False,
}
GR1KIT_WHERE_LTLMOP_FAILS = {"testing/bears/bears.spec": True, "testing/taxi/Taxi.spec": True}


def _find(rel):
    for d in DIRS:
        p = os.path.join(d, rel)
        if os.path.exists(p):
            return p
    return None


def test_the_table_is_the_twenty_projects():
    assert len(VERDICTS) == 20
    assert {k for k, v in VERDICTS.items() if v is None} == set(GR1KIT_WHERE_LTLMOP_FAILS)


@pytest.mark.parametrize("rel", sorted(VERDICTS))
def test_example_gets_ltlmops_verdict(rel):
    path = _find(rel)
    if path is None:
        pytest.skip(f"{rel}: LTLMoP's example projects are not here; set LTLMOP_EXAMPLES to"
                    " LTLMoP's src/examples (github.com/VerifiableRobotics/LTLMoP)")
    expected = VERDICTS[rel]
    if expected is None:
        expected = GR1KIT_WHERE_LTLMOP_FAILS[rel]
    res = synthesize(load_spec(path), SynthesisOptions())
    assert res.semantics == "robotics"
    assert res.realizable is expected
    if expected:
        assert res.verified is True, res.verification.summary
