"""dd is imported without networkx, and dd's networkx export still works."""
import subprocess
import sys

import pytest

from gr1kit.symbolic import available_backends


def _python(code: str) -> str:
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    return r.stdout.split()


@pytest.mark.parametrize("backend", available_backends())
def test_a_solve_imports_no_networkx(backend):
    out = _python(
        "import sys\n"
        "from gr1kit.formats.structuredslugs import parse_structuredslugs\n"
        "from gr1kit.symbolic import SolveOptions, solve_gr1\n"
        "spec = parse_structuredslugs('[INPUT]\\na\\n[OUTPUT]\\nb\\n[SYS_TRANS]\\nb\\' <-> a\\'\\n')\n"
        f"sol = solve_gr1(spec, options=SolveOptions(backend={backend!r}, jobs=1))\n"
        "print(sol.realizable, 'networkx' in sys.modules)\n"
        # dd's own graph export imports networkx when it is called
        "import dd.bdd, dd.autoref\n"
        "b = dd.autoref.BDD(); b.declare('x')\n"
        "g = dd.bdd.to_nx(b._bdd, [b.var('x').node])\n"
        "print(type(g).__name__, 'networkx' in sys.modules)\n")
    assert out == ["True", "False", "MultiDiGraph", "True"]


def test_networkx_imported_first_is_the_one_dd_uses():
    out = _python("import networkx, sys\n"
                  "from gr1kit.symbolic import make_manager\n"
                  "make_manager()\n"
                  "import dd._utils\n"
                  "print(dd._utils._nx is networkx)\n")
    assert out == ["True"]
