"""The direct CUDD calls (gr1kit/symbolic/_cudd_direct.py) against dd's own,
on random BDDs, with the suite-wide cross-check (``CHECK``) off so that each
comparison is the test's own."""
import contextlib

import pytest
from hypothesis import given, strategies as st

from gr1kit.symbolic import _cudd_direct, available_backends, make_manager

pytestmark = pytest.mark.skipif("cudd" not in available_backends(), reason="dd.cudd not installed")

BITS = ("a", "b", "c", "d")
TO_P = {b: b + "'" for b in BITS}
TO_C = {v: k for k, v in TO_P.items()}


@contextlib.contextmanager
def _unchecked():
    was, _cudd_direct.CHECK = _cudd_direct.CHECK, False
    try:
        yield
    finally:
        _cudd_direct.CHECK = was


@pytest.fixture
def unchecked():
    with _unchecked():
        yield


def _manager():
    m = make_manager("cudd")
    for b in BITS:
        m.bdd.declare(b, b + "'")
    return m


def _formula(names):
    leaf = st.sampled_from(names).map(lambda n: ("var", n)) | st.sampled_from([("true",), ("false",)])
    return st.recursive(leaf, lambda kids: st.tuples(st.sampled_from(["and", "or", "xor"]), kids, kids)
                        | st.tuples(st.just("not"), kids), max_leaves=10)


def _build(bdd, f):
    op = f[0]
    if op == "var":
        return bdd.var(f[1])
    if op in ("true", "false"):
        return bdd.true if op == "true" else bdd.false
    if op == "not":
        return ~_build(bdd, f[1])
    return bdd.apply(op, _build(bdd, f[1]), _build(bdd, f[2]))


ALL = BITS + tuple(TO_P.values())


def test_the_probe_finds_the_manager():
    # If dd's objects change shape the probe says no and the backend keeps
    # dd's calls; this test says so loudly instead of letting it pass unseen.
    assert _manager()._direct is not None


@given(_formula(ALL), _formula(ALL), st.sets(st.sampled_from(ALL)))
def test_products_agree_with_dd(f, g, qvars):
    with _unchecked():
        _products_agree(f, g, qvars)


def _products_agree(f, g, qvars):
    m = _manager()
    u, v = _build(m.bdd, f), _build(m.bdd, g)
    q = tuple(sorted(qvars))
    assert m._direct.and_exists(u, v, q) == m._mod.and_exists(u, v, set(q))
    assert m._direct.or_forall(u, v, q) == m._mod.or_forall(u, v, set(q))
    assert m._direct.and_exists(u, v, set(q)) == m.bdd.exist(q, u & v)   # a set, not a tuple
    assert m._direct.exist(q, u) == m.bdd.exist(set(q), u)
    assert m._direct.forall(list(q), u) == m.bdd.forall(set(q), u)      # a list
    assert m._direct.exist(iter(q), u) == m.bdd.exist(set(q), u)       # an iterator


@given(_formula(BITS), _formula(tuple(TO_P.values())))
def test_swap_agrees_with_renaming_on_one_side(f, g):
    with _unchecked():
        m = _manager()
        u, w = _build(m.bdd, f), _build(m.bdd, g)
        assert m._direct.swap(u, TO_P, TO_C) == m.bdd.let(TO_P, u)
        assert m._direct.swap(w, TO_C, TO_P) == m.bdd.let(TO_C, w)


def test_swap_registers_one_map_and_extends_it_for_new_variables(unchecked):
    m = _manager()
    b = m.bdd
    assert m._direct.swap(b.var("a"), TO_P, TO_C) == b.var("a'")
    b.declare("e", "e'")                       # the manager grows: the map is set again
    assert m._direct.swap(b.var("a") & b.var("e"), TO_P, TO_C) == b.var("a'") & b.var("e")
    other = {"e": "e'"}                        # another map falls back to dd's renaming
    assert m._direct.swap(b.var("e") & b.var("a"), other, {"e'": "e"}) == b.var("e'") & b.var("a")
    assert m._direct.swap(b.var("b"), TO_P, TO_C) == b.var("b'")
    part = {"a": "a'"}                         # a part of the map: the swap would move b too
    assert m._direct.swap(b.var("a") & b.var("b"), part, {"a'": "a"}) == b.var("a'") & b.var("b")
    same = dict(TO_P)                          # an equal dict, another object: the map
    assert m._direct.swap(b.var("c"), same, dict(TO_C)) == b.var("c'")
    assert m._direct.swap(b.var("c'"), dict(TO_C), same) == b.var("c")


def test_the_check_catches_a_swap_outside_its_contract(monkeypatch):
    monkeypatch.setattr(_cudd_direct, "CHECK", True)
    m = _manager()
    b = m.bdd
    both = b.var("a") & ~b.var("a'")           # the swap gives a' & ~a, the renaming false
    with pytest.raises(AssertionError, match="one side only"):
        m._direct.swap(both, TO_P, TO_C)


def test_operands_of_another_manager_are_refused():
    m, other = _manager(), _manager()
    with pytest.raises(ValueError):
        m._direct.and_exists(m.bdd.var("a"), other.bdd.var("a"), ("a",))
    with pytest.raises(ValueError):
        m._direct.swap(other.bdd.var("a"), TO_P, TO_C)


def test_a_layout_not_found_means_dd_calls(monkeypatch):
    # Where the probe does not find dd's manager pointer (another dd,
    # another platform), the backend keeps dd's own calls.
    monkeypatch.setattr(_cudd_direct, "_manager_pointer", lambda bdd: None)
    m = _manager()
    assert m._direct is None
    b = m.bdd
    assert m.and_exists(b.var("a"), b.var("a'"), ("a'",)) == b.var("a")
    assert m.swap(b.var("a"), TO_P, TO_C) == b.var("a'")


def test_a_foreign_object_is_refused():
    class Fake:
        vars = {}
        true = false = 0
    assert _cudd_direct.probe(None, Fake()) is None


# An interrupt handled as a CUDD call returns, before its result is
# referenced: the result is lost with its children's references counted,
# and dd's __dealloc__ would print "Still N nodes referenced upon
# shutdown" (a Ctrl-C during a solve).  Each operation is interrupted
# there in a fresh interpreter, whose stderr must stay empty.
INTERRUPTED = """
import sys
from gr1kit.symbolic import _cudd_direct, make_manager
m = make_manager("cudd")
names = [f"{c}{k}" for k in range(6) for c in "ab"]
m.bdd.declare(*names, *(n + "'" for n in names))
v = m.bdd.var
u = w = m.bdd.false
for k in range(6):  # results with inner nodes, whose references CUDD counts
    u = u | (v(f"a{k}") & v(f"b{(k + 1) % 6}'")) | (v(f"b{k}") & ~v(f"a{(k + 2) % 6}"))
    w = (w & ~(v(f"a{k}") & v(f"b{k}"))) | (~w & v(f"a{k}") & v(f"b{k}"))
RETURNS_A_NODE = {"Cudd_bddAndAbstract", "Cudd_bddExistAbstract", "Cudd_bddUnivAbstract",
                  "Cudd_bddVarMap"}

real = m._direct._lib


class Lib:  # the real call, then the interrupt, as a signal handler would raise it
    def __getattr__(self, name):
        fn = getattr(real, name)
        if name not in RETURNS_A_NODE:
            return fn
        def call(*args):
            fn(*args)
            raise KeyboardInterrupt
        return call

op = sys.argv[1]
prime = {n: n + "'" for n in names}
calls = {"and_exists": lambda d: d.and_exists(u, w, ("a0", "b3")),
         "or_forall": lambda d: d.or_forall(u, w, ("a0", "b3")),
         "exist": lambda d: d.exist(("a0",), u),
         "forall": lambda d: d.forall(("b0",), u),
         "swap": lambda d: d.swap(w, prime, {p: n for n, p in prime.items()})}
m._direct._lib = Lib()
try:
    calls[op](m._direct)
except KeyboardInterrupt:
    pass
m._direct._lib = real
assert _cudd_direct.is_retired(m.bdd)
# the manager still works after the interrupt
assert m.and_exists(v("a0"), v("b0"), ("a0",)) == v("b0")
del m, u, w, v, calls
"""


@pytest.mark.parametrize("op", ["and_exists", "or_forall", "exist", "forall", "swap"])
def test_an_interrupted_call_leaves_no_complaint_at_exit(op):
    import subprocess
    import sys
    p = subprocess.run([sys.executable, "-c", INTERRUPTED, op], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0 and p.stderr == "", p.stderr


def test_an_uninterrupted_manager_is_freed(unchecked):
    m = _manager()
    b = m.bdd
    m._direct.and_exists(b.var("a"), b.var("b"), ("a",))
    assert not _cudd_direct.is_retired(b)


# ---------------------------------------------------------------- pacing

def _grown(m, n=6):
    names = [f"p{i}" for i in range(n)]
    m.bdd.declare(*names)
    u = m.bdd.false
    for i in range(n - 1):
        u |= m.bdd.var(names[i]) & m.bdd.var(names[i + 1])
    return u


class _Clock:
    """A CPU clock for the pacing hooks: ``step`` seconds per reading."""

    def __init__(self, step):
        self.t, self.step = 0.0, step

    def __call__(self):
        self.t += self.step
        return self.t


@pytest.fixture
def unpaced(monkeypatch):
    """Managers whose own pacing (process CPU time) never postpones a
    sifting, so that only the hooks a test adds, on its clock, do."""
    from gr1kit.symbolic import backend
    monkeypatch.setattr(backend, "REORDERING_SHARE", float("inf"))
    monkeypatch.setattr(backend, "REORDERING_FIRST_SHARE", float("inf"))


def _sifted(m, clock=None, **pace):
    """Sift ``m`` once under pacing hooks (on a clock 1 s a reading unless
    given): the live nodes before and after, and the next threshold."""
    m._direct.pace_reordering(clock=clock or _Clock(1.0), **pace)
    found = m._direct.live_nodes()
    m.reorder()
    return found, m._direct.live_nodes(), m._direct.next_reordering()


def test_sifting_that_costs_more_than_its_share_is_postponed(unpaced):
    m = make_manager("cudd")
    keep = _grown(m)
    # Every reading 1 s later: the sifting took 1 s, everything else as much.
    _, left, nxt = _sifted(m, share=0.5, allowance=0.0, backoff=8.0)
    assert nxt >= 8 * left
    assert keep != m.bdd.false


def test_sifting_that_pays_keeps_cudds_threshold(unpaced):
    m = make_manager("cudd")
    keep = _grown(m)
    # A clock that stands still: the sifting took no time at all.
    _, left, nxt = _sifted(m, share=1.0, allowance=0.0, backoff=8.0, clock=_Clock(0.0))
    assert nxt < 4 * left    # CUDD's: twice what sifting left
    assert keep != m.bdd.false


@pytest.mark.parametrize("first_share, postponed", [(0.75, True), (1.5, False)])
def test_a_first_sifting_is_weighed_against_the_work_before_it(unpaced, first_share,
                                                                postponed):
    m = make_manager("cudd")
    keep = _grown(m)
    # Each reading 1 s later: the first sifting took 1 s after 1 s of other
    # work, less than half of it plus the allowance; more than 0.75 of it,
    # less than 1.5 of it.
    _, left, nxt = _sifted(m, share=0.5, allowance=5.0, backoff=8.0, first_share=first_share)
    assert nxt >= 8 * left if postponed else nxt < 4 * left
    # The second (2 s of sifting against 2 s of work) is within the allowance.
    m.reorder()
    assert m._direct.next_reordering() < 4 * m._direct.live_nodes()
    assert keep != m.bdd.false


def _interleaving_badly(m, n=8):
    # (x0 & y0) | ... | (x{n-1} & y{n-1}) in the order x0..x{n-1} y0..y{n-1}:
    # about 2**(n+1) nodes, 3n + 2 after sifting pairs each x with its y.
    xs, ys = [f"x{i}" for i in range(n)], [f"y{i}" for i in range(n)]
    m.bdd.declare(*xs, *ys)
    u = m.bdd.false
    for x, y in zip(xs, ys):
        u |= m.bdd.var(x) & m.bdd.var(y)
    return u


def test_a_sifting_that_shrank_the_game_waits_for_backoff_times_what_it_found(unpaced):
    m = make_manager("cudd")
    keep = _interleaving_badly(m)
    m.bdd.configure(reordering=False)
    import gc
    gc.collect()
    found, left, nxt = _sifted(m, share=0.5, allowance=0.0, backoff=4.0)
    assert 4 * left < found                       # sifting shrank it more than 4-fold
    assert nxt >= 4 * found
    assert keep != m.bdd.false


def test_a_sifting_that_shrank_the_game_less_backs_off_from_what_it_left(unpaced):
    m = make_manager("cudd")
    keep = _grown(m)
    found, left, nxt = _sifted(m, share=0.5, allowance=0.0, backoff=4.0)
    assert 4 * left >= found
    assert 4 * left <= nxt < 4 * found + 4
    assert keep != m.bdd.false


def test_a_failing_pacing_hook_does_not_fail_the_sifting():
    readings = []

    def broken():
        readings.append(1)
        if len(readings) > 1:
            raise RuntimeError("clock")
        return 0.0
    m = make_manager("cudd")
    u = _grown(m)
    count = m.bdd.count(u, nvars=6)
    m._direct.pace_reordering(share=1.0, allowance=0.0, backoff=8.0, clock=broken)
    m.reorder()
    assert m.bdd.count(u, nvars=6) == count
    assert m.cudd_statistics()["n_reorderings"] >= 1
    assert len(readings) >= 2


def test_a_manager_keeps_its_hooks_while_it_lives():
    m = make_manager("cudd")
    hooks = _cudd_direct._HOOKS[m._direct._mgr]
    m._direct.pace_reordering(share=1.0, allowance=0.0, backoff=8.0, clock=_Clock(0.0))
    assert len(_cudd_direct._HOOKS[m._direct._mgr]) == len(hooks) == 4


def _soft_word(direct):
    """The index of the word after ``memused`` and before ``maxmemhard``
    in ``direct``'s manager, and the words."""
    import ctypes
    lib, mgr = direct._lib, direct._mgr
    words = (ctypes.c_size_t * _cudd_direct._SCAN_WORDS).from_address(mgr)
    used, hard = lib.Cudd_ReadMemoryInUse(mgr), lib.Cudd_ReadMaxMemory(mgr)
    hits = [k for k in range(1, len(words) - 1) if words[k - 1] == used and words[k + 1] == hard]
    return hits, words


def test_a_manager_gets_the_soft_memory_target_of_the_full_estimate():
    # Made from a small estimate (a quick Cudd_Init), then given the target
    # a manager made from the full estimate has: nine tenths of it.
    from gr1kit.symbolic import backend
    from gr1kit.symbolic._dd_import import import_dd
    cudd = import_dd("dd.cudd")
    raw = _cudd_direct.probe(cudd, cudd.BDD(memory_estimate=backend._INITIAL_MEMORY),
                             backend._INITIAL_MEMORY)
    hits, words = _soft_word(raw)
    full = [k for k in hits if words[k] == backend._INITIAL_MEMORY // 10 * 9]
    assert len(full) == 1
    m = make_manager("cudd")
    expected = min(backend._INITIAL_MEMORY, backend._memory_estimate()) // 10 * 9
    _, words = _soft_word(m._direct)
    assert words[full[0]] == expected
    # the small start's own target is gone
    small = _cudd_direct.probe(cudd, cudd.BDD(memory_estimate=backend._SMALL_ESTIMATE),
                               backend._SMALL_ESTIMATE)
    _, words = _soft_word(small)
    assert words[full[0]] == backend._SMALL_ESTIMATE // 10 * 9 != expected


def test_the_soft_target_is_written_only_where_the_probe_is_sure():
    from gr1kit.symbolic._dd_import import import_dd
    cudd = import_dd("dd.cudd")
    d = _cudd_direct.probe(cudd, cudd.BDD(memory_estimate=2**26), 2**26 + 4096)  # wrong
    assert d.set_soft_memory(2**30) is False
    hits, words = _soft_word(d)
    assert 2**30 // 10 * 9 not in list(words)                 # not written anywhere
    assert [words[k] for k in hits].count(2**26 // 10 * 9) == 1   # Cudd_Init's target stays
    unknown = _cudd_direct.probe(cudd, cudd.BDD(memory_estimate=2**26))
    assert unknown.set_soft_memory(2**30) is False


def test_a_manager_is_made_again_with_the_full_estimate_where_the_target_cannot_be_set(
        monkeypatch):
    from gr1kit.symbolic import backend
    made = []
    real = backend.Manager._new_cudd

    def spy(self, estimate, total, reordering):
        made.append(estimate)
        return real(self, estimate, total, reordering)
    monkeypatch.setattr(backend.Manager, "_new_cudd", spy)
    monkeypatch.setattr(_cudd_direct.Direct, "set_soft_memory", lambda self, e: False)
    m = make_manager("cudd")
    full = min(backend._INITIAL_MEMORY, backend._memory_estimate())
    assert made == [backend._SMALL_ESTIMATE, full]
    hits, words = _soft_word(m._direct)
    assert any(words[k] == full // 10 * 9 for k in hits)
    m.bdd.declare("x")
    assert m.bdd.var("x") != m.false      # the second manager works
