"""When the strategy relations are built in forked processes by default."""
import pytest

from gr1kit.formats.structuredslugs import parse_structuredslugs
from gr1kit.symbolic import SolveOptions, available_backends, solve_gr1, synthesize_strategy
from gr1kit.symbolic import strategy as strategy_module

# Four goals, each a corner of a 4x4 grid the robot walks.
GRID = """[INPUT]
stop
[OUTPUT]
x:0...3
y:0...3
[SYS_TRANS]
stop' -> (x' = x & y' = y)
x' = x | x' = x + 1 | x' + 1 = x
y' = y | y' = y + 1 | y' + 1 = y
[ENV_LIVENESS]
!stop
[SYS_LIVENESS]
x = 0 & y = 0
x = 3 & y = 0
x = 0 & y = 3
x = 3 & y = 3
"""


@pytest.mark.skipif("cudd" not in available_backends(), reason="forks need dd.cudd")
@pytest.mark.parametrize("seconds,forks", [(10.0, False), (0.0, True)])
def test_the_first_goal_decides_whether_the_others_fork(monkeypatch, seconds, forks):
    sol = solve_gr1(parse_structuredslugs(GRID), options=SolveOptions(jobs=1, keep_layers=True))
    alone = synthesize_strategy(sol, jobs=1)
    calls = []
    real = strategy_module.bdds_in_processes

    def spy(bdd, n, compute, jobs, done=None):
        calls.append((n, jobs))
        return real(bdd, n, compute, jobs, done)
    monkeypatch.setattr(strategy_module, "bdds_in_processes", spy)
    monkeypatch.setattr(strategy_module, "PARALLEL_STRATEGY_NODES", 0)
    monkeypatch.setattr(strategy_module, "PARALLEL_STRATEGY_SECONDS", seconds)
    monkeypatch.setattr("os.cpu_count", lambda: 2)
    strat = synthesize_strategy(sol)
    assert calls == ([(3, 2)] if forks else [])
    assert strat.relations == alone.relations
    # Asked for, processes are forked whatever the first goal cost.
    calls.clear()
    monkeypatch.setattr(strategy_module, "PARALLEL_STRATEGY_SECONDS", 10.0)
    assert synthesize_strategy(sol, jobs=2).relations == alone.relations
    assert calls == [(4, 2)]
