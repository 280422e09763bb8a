"""One conformance suite for every BDD backend (dd.cudd, dd.autoref)."""
import subprocess
import sys

import pytest

from conftest import shared_path
from gr1kit.symbolic import available_backends, make_manager
from gr1kit.symbolic.backend import export_dag, import_dag


class BackendConformance:
    backend = None

    @pytest.fixture
    def mgr(self):
        if self.backend not in available_backends():
            pytest.skip(f"{self.backend} not installed")
        m = make_manager(self.backend)
        m.bdd.declare("a", "a'", "b", "b'", "c", "c'")
        return m

    def test_and_exists_is_exists_of_and(self, mgr):
        b = mgr.bdd
        u = b.var("a") | b.var("b'")
        v = ~b.var("b'") | b.var("c")
        assert mgr.and_exists(u, v, ["b'"]) == mgr.exist(["b'"], u & v)

    def test_or_forall_is_forall_of_or(self, mgr):
        b = mgr.bdd
        u = b.var("a") & b.var("b'")
        v = ~b.var("b'") & b.var("c")
        assert mgr.or_forall(u, v, ["b'"]) == mgr.forall(["b'"], u | v)

    def test_rename_moves_support(self, mgr):
        b = mgr.bdd
        u = b.var("a") & ~b.var("b")
        w = mgr.rename(u, {"a": "a'", "b": "b'"})
        assert w == b.var("a'") & ~b.var("b'")

    def test_swap_is_rename_for_one_side(self, mgr):
        b = mgr.bdd
        to_p = {"a": "a'", "b": "b'", "c": "c'"}
        to_c = {v: k for k, v in to_p.items()}
        u = (b.var("a") & ~b.var("b")) | b.var("c")
        w = mgr.swap(u, to_p, to_c)
        assert w == mgr.rename(u, to_p) == (b.var("a'") & ~b.var("b'")) | b.var("c'")
        assert mgr.swap(w, to_c, to_p) == u
        assert mgr.swap(b.true, to_p, to_c) == b.true

    def test_dag_round_trip(self, mgr):
        b = mgr.bdd
        u = b.apply("xor", b.var("a"), b.var("b")) | (b.var("c") & ~b.var("a'"))
        nodes, refs = export_dag(b, {"u": u, "t": b.true, "f": b.false, "n": ~u})
        table = import_dag(b, nodes)
        assert table[refs["u"]] == u
        assert table[refs["n"]] == ~u
        assert table[refs["t"]] == b.true and table[refs["f"]] == b.false
        for name, lo, hi in nodes:  # children first, no complement edges
            assert isinstance(name, str) and 0 <= lo < len(table) and 0 <= hi < len(table)

    def test_shared_size_counts_shared_nodes_once(self, mgr):
        b = mgr.bdd
        u = b.var("a") & b.var("b") & b.var("c")
        v = b.var("a'") & b.var("b") & b.var("c")     # shares the b & c part
        exact = len(export_dag(b, {"u": u, "v": v})[0])
        got = mgr.shared_size([u, v])
        if mgr.name == "cudd":
            assert got == exact + 1            # CUDD counts its constant node
            assert mgr.shared_size([u, u]) == mgr.shared_size([u])
        else:
            assert got >= exact                # an upper bound elsewhere

    def test_pick_iter_enumerates_care_vars(self, mgr):
        b = mgr.bdd
        u = b.var("a") | b.var("b")
        got = list(b.pick_iter(u, care_vars={"a", "b"}))
        assert len(got) == 3 and all(set(d) == {"a", "b"} for d in got)


class TestCudd(BackendConformance):
    backend = "cudd"


class TestAutoref(BackendConformance):
    backend = "autoref"


def test_reordering_budget_counts_cpu_time_from_this_process(monkeypatch):
    """The budget compares CUDD's sifting (CPU seconds) with this process's
    CPU seconds: a wall clock that ran far ahead (a busy machine) does not
    hide that sifting took nearly all of it; a forked process counts from
    the fork."""
    import os
    from gr1kit.symbolic import backend
    if "cudd" not in available_backends():
        pytest.skip("dd.cudd not installed")
    mgr = make_manager("cudd")
    clock = {"cpu": 10.0, "sift": 0.0}
    monkeypatch.setattr(backend.time, "process_time", lambda: clock["cpu"])
    monkeypatch.setattr(type(mgr), "cudd_statistics",
                        lambda self: {"reordering_time": clock["sift"]})
    monkeypatch.setattr(backend, "_BUDGET_CHECK_SECONDS", 0.0)
    monkeypatch.setattr(backend, "REORDERING_BUDGET_MIN_SECONDS", 1.0)
    mgr._started -= 100.0                      # 100 s of wall clock so far
    mgr._next_budget_check = 0.0
    mgr.check_reordering_budget()              # the base: 10 s CPU, no sifting
    assert mgr._cpu_base == (os.getpid(), 10.0, 0.0)
    clock.update(cpu=11.0, sift=0.9)
    mgr.check_reordering_budget()
    assert mgr.reordering_stopped is None      # under the minimum
    mgr._cpu_base = (os.getpid() + 1, 0.0, 0.0)  # made before a fork: counted afresh
    mgr.check_reordering_budget()
    assert mgr._cpu_base == (os.getpid(), 11.0, 0.9)
    clock.update(cpu=13.0, sift=2.8)           # 1.9 of 2 CPU seconds sifting
    mgr.check_reordering_budget()
    assert mgr.reordering_stopped is not None and mgr.reordering_stopped >= 100.0
    assert mgr.bdd.configure()["reordering"] is False


def test_a_forked_child_knows_its_own_process_id():
    """The budget's process id is kept, not asked for at every check: a
    forked child must see its own, or it would count from its parent's
    base (the rival and the goal partner are forked)."""
    import os
    from gr1kit.symbolic import backend
    assert backend._pid == os.getpid()
    r, w = os.pipe()
    child = os.fork()
    if child == 0:
        ok = backend._pid == os.getpid() and backend._pid != os.getppid()
        os.write(w, b"1" if ok else b"0")
        os._exit(0)
    os.close(w)
    got = os.read(r, 1)
    os.close(r)
    os.waitpid(child, 0)
    assert got == b"1"


def test_reordering_budget_turns_reordering_off_for_good(monkeypatch):
    from gr1kit.symbolic import backend
    if "cudd" not in available_backends():
        pytest.skip("dd.cudd not installed")
    mgr = make_manager("cudd")
    mgr.check_reordering_budget()
    assert mgr.reordering_stopped is None      # not due yet, nothing spent
    monkeypatch.setattr(backend, "_BUDGET_CHECK_SECONDS", 0.0)
    monkeypatch.setattr(backend, "REORDERING_BUDGET_MIN_SECONDS", 0.0)
    monkeypatch.setattr(backend, "REORDERING_BUDGET_FRACTION", -1.0)
    mgr._next_budget_check = 0.0
    mgr.check_reordering_budget()
    assert mgr.reordering_stopped is not None
    assert mgr.bdd.configure()["reordering"] is False
    with mgr.reordering_paused():               # restores "off", not "on"
        pass
    assert mgr.bdd.configure()["reordering"] is False
    assert mgr.statistics()["reordering_stopped_at"] == mgr.reordering_stopped


def test_computed_table_starts_small_and_grows():
    # The manager starts with a small computed table (start-up cost) and
    # relies on CUDD to grow it under load: a conjunction of random
    # clauses makes enough distinct subproblems.
    import random

    from gr1kit.symbolic import backend
    if "cudd" not in available_backends():
        pytest.skip("dd.cudd not installed")
    mgr = make_manager("cudd")
    b = mgr.bdd

    def cache_size():
        return mgr.cudd_statistics()["cache_size"]

    assert cache_size() == backend._INITIAL_CACHE
    n = 40
    b.declare(*[f"v{k}" for k in range(n)])
    rnd = random.Random(1)
    u = b.true
    for _ in range(120):
        clause = b.false
        for k in rnd.sample(range(n), 3):
            v = b.var(f"v{k}")
            clause = clause | (v if rnd.random() < 0.5 else ~v)
        u = u & clause
    assert u != b.false
    assert cache_size() > backend._INITIAL_CACHE


_KEEPS_TO_THE_END = '''
import sys
from gr1kit.formats.slugsin import parse_slugsin
from gr1kit.symbolic.game import encode_spec
from gr1kit.symbolic import fixpoint
path = sys.argv[1]
spec = parse_slugsin(open(path).read(), path)
game = encode_spec(spec)
layers = []
for goal in game.sys_live:
    fixpoint.mu_y(game, game.mgr.true, goal, None, layers)
def kept():
    return layers
print("ok", len(layers))
'''


def test_a_script_that_keeps_its_bdds_to_the_end_exits_quietly(tmp_path):
    # At exit Python collects the namespaces in no set order, and dd could
    # free the manager before the functions of this script (the collector
    # drops a function's hold on its manager first) and print an error from
    # its __dealloc__: "Error in sys.excepthook" here before the managers
    # were kept to the end (backend._keep_at_exit).
    if "cudd" not in available_backends():
        pytest.skip("dd.cudd not installed")
    path = shared_path("benchmarks", "amba_jcss12", "jcss12_2.slugsin")
    script = tmp_path / "keeps.py"
    script.write_text(_KEEPS_TO_THE_END)
    r = subprocess.run([sys.executable, str(script), path], capture_output=True, text=True,
                       timeout=120)
    assert (r.returncode, r.stdout.split()[:1], r.stderr) == (0, ["ok"], "")
