"""Shared test setup: make tests/ importable (zoo, oracle) and set
hypothesis profiles (``HYPOTHESIS_PROFILE=ci`` is the default; ``dev``
runs more examples)."""
import os
import sys

from hypothesis import HealthCheck, settings

sys.path.insert(0, os.path.dirname(__file__))

settings.register_profile("ci", max_examples=60, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", max_examples=300, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

# Every direct CUDD call (gr1kit/symbolic/_cudd_direct.py) is recomputed
# with dd's own call and compared, in the whole test run.
from gr1kit.symbolic import _cudd_direct  # noqa: E402

_cudd_direct.CHECK = True
