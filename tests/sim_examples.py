"""The shipped scenarios the simulator's tests run (tests/sim/)."""
import os

import pytest

ROOT = os.path.join(os.path.dirname(__file__), "..")
EX = os.path.join(ROOT, "docs", "examples")
SCENARIO2 = os.path.join(EX, "example2_classroom.scenario.json")
SCENARIO1 = os.path.join(EX, "example1_search_rescue.scenario.json")


@pytest.fixture(scope="session")
def example2(tmp_path_factory):
    """Example 2 to step 72: the four rooms, the assignment and the cone
    (run once per test session; a module that needs it imports it)."""
    from gr1kit.sim import simulate
    out = str(tmp_path_factory.mktemp("example2") / "run")
    return simulate(SCENARIO2, out, steps=72)
