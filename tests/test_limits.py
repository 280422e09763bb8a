"""The memory budget (gr1kit.limits): CUDD and z3 hold themselves to it,
their refusals are told from bugs, and z3's "unknown" is never read as a
proof."""
import signal
import threading

import pytest
import z3

from gr1kit.check._solving import answer, is_sat
from gr1kit.limits import (MemoryExhausted, exhausted_by, memory_budget, on_memory_budget,
                           set_memory_budget)
from gr1kit.symbolic.backend import Manager


@pytest.fixture
def budget():
    """Set a budget for one test; the process has none again after it."""
    before = memory_budget()
    yield set_memory_budget
    set_memory_budget(before)


def _hard_query():
    # Nonlinear bit-vector equations: z3 works (and allocates) for seconds.
    xs = [z3.BitVec(f"h{i}", 64) for i in range(40)]
    s = z3.Solver()
    for a, b in zip(xs, xs[1:]):
        s.add(a * b + a == b * 7 + 13)
    s.add(z3.Distinct(*xs))
    return s


def test_a_budget_reaches_the_appliers_now_and_later(budget):
    heard = []
    on_memory_budget(heard.append)
    assert heard == [memory_budget()]
    budget(123)
    assert heard[-1] == 123 and z3.get_param("memory_max_size") == "123"
    with pytest.raises(ValueError):
        set_memory_budget(0)


def test_cudd_refuses_to_pass_the_budget_and_is_recognised(budget):
    budget(40)
    mgr = Manager("cudd", reordering=False)
    assert mgr.max_memory == 40 * 2**20
    bdd = mgr.bdd
    n = 60
    bdd.declare(*[f"x{i}" for i in range(n)], *[f"y{i}" for i in range(n)])
    u = bdd.true
    who = None
    # (No pytest.raises: its record of the frame would keep the BDDs alive
    # past the manager's end.)
    try:
        # x_i <-> y_(7i mod n) in this order: exponential in n
        for i in range(n):
            u &= bdd.add_expr(f"x{i} <-> y{(i * 7) % n}")
    except (ValueError, RuntimeError, MemoryError) as exc:
        who = exhausted_by(exc)
    del u
    assert who == "CUDD"
    # Said once: a later, unrelated error is not taken for the budget.
    assert exhausted_by(ValueError("another")) is None


def test_a_manager_without_a_budget_has_no_limit(budget):
    budget(None)
    assert Manager("cudd").max_memory is None


def test_z3_out_of_its_budget_is_an_exhaustion_not_an_answer(budget):
    budget(30)
    s = _hard_query()
    with pytest.raises(MemoryExhausted) as got:
        is_sat(s)
    assert exhausted_by(got.value) == "z3"


def test_z3_unknown_for_another_reason_is_no_answer_either():
    s = _hard_query()
    s.set("timeout", 50)
    with pytest.raises(RuntimeError, match="could not decide"):
        is_sat(s)
    assert answer(s, z3.unknown) == z3.unknown   # a query's own timeout: the caller's


def test_ctrl_c_during_a_z3_query_interrupts_the_check():
    # z3 takes the first SIGINT itself and answers unknown; that is no
    # proof that the claim holds.
    s = _hard_query()
    timer = threading.Timer(0.3, signal.raise_signal, (signal.SIGINT,))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            is_sat(s)
    finally:
        timer.cancel()


def test_other_errors_are_not_memory():
    assert exhausted_by(KeyError("x")) is None
    assert exhausted_by(MemoryError()) == "Python"
