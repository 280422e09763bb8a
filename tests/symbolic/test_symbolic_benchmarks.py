"""Every file in shared/benchmarks loads; the small ones get their verdicts."""
import glob
import os

import pytest

from conftest import SHARED
from gr1kit.symbolic import solve_gr1
from gr1kit.tasks import load_spec

ROOT = os.environ.get("GR1KIT_BENCHMARKS", os.path.join(SHARED, "benchmarks"))
FILES = sorted(glob.glob(os.path.join(ROOT, "*", "*.slugsin"))
               + glob.glob(os.path.join(ROOT, "*", "*.structuredslugs")))
UNREALIZABLE = {"unrealizable1.slugsin", "example_outermost_fixed_point_unrealizability.slugsin"}
SMALL = {"simple_safety_example.slugsin", "unrealizable1.slugsin",
         "example_outermost_fixed_point_unrealizability.slugsin", "firefighting.slugsin",
         "single_robot_scenario.slugsin", "single_robot_scenario.structuredslugs",
         "multi_robot_scenario.slugsin", "multi_robot_scenario.structuredslugs",
         "water_reservoir.slugsin", "water_reservoir.structuredslugs",
         "synt15_2.slugsin", "synt15_3.slugsin", "jcss12_2.slugsin", "genbuf_2.slugsin",
         "genbuf_3.slugsin", "grid_int_8.slugsin", "grid_onehot_3.slugsin"}

pytestmark = pytest.mark.skipif(not FILES, reason=f"no benchmarks at {ROOT}")


@pytest.mark.parametrize("path", FILES, ids=os.path.basename)
def test_loads(path):
    spec = load_spec(path)
    assert spec.sys_vars


@pytest.mark.parametrize("path", [f for f in FILES if os.path.basename(f) in SMALL],
                         ids=os.path.basename)
@pytest.mark.parametrize("semantics", ["standard", "robotics"])
def test_known_verdicts(path, semantics):
    expected = os.path.basename(path) not in UNREALIZABLE
    assert solve_gr1(load_spec(path), semantics).realizable == expected
