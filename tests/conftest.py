"""Shared test setup: make tests/ importable (zoo, oracle), find ``../shared``
and set hypothesis profiles (``HYPOTHESIS_PROFILE=ci`` is the default;
``dev`` runs more examples)."""
import gc
import os
import signal
import sys

import pytest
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

# A shell's background job (``bash .ci/run &``) starts with SIGINT ignored,
# and the ignoring is inherited by every process it starts: the tests that
# send Ctrl-C, to this process or to a command they start, need it as a
# terminal's foreground command has it.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

#: The repository root, and beside it ``shared/``: the benchmarks and corpora.
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(os.path.dirname(ROOT), "shared")


def shared_path(*parts: str) -> str:
    """Return the path of ``../shared/<parts>``; skip the calling test when it is absent.

    Parameters
    ----------
    *parts : str
        Path components below ``shared/``, e.g. ``"benchmarks", "genbuf"``.
    """
    path = os.path.join(SHARED, *parts)
    if not os.path.exists(path):
        pytest.skip(f"{path} is absent (the benchmarks and corpora live in shared/ "
                    "beside the repository)")
    return path


@pytest.fixture
def collected_after():
    """Collect garbage after the test, inside it.

    hypothesis keeps a test's frames, and with them the BDDs of the games
    it built, in reference cycles; when the collector frees a ``dd.autoref``
    manager in such a cycle before its functions, dd reports "nodes still
    referenced" as an unraisable exception.  Collected here, that happens
    in the test that made the cycle, under its module's warning filters,
    instead of in whichever later test the collector happens to run."""
    yield
    gc.collect()
