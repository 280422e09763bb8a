"""A zoo of named GR(1) specifications with their verdicts, written by hand.

Every operation of the toolkit is run against all of them
(``tests/symbolic/test_symbolic_zoo.py``).  Each entry: structured-slugs
text and the expected verdict under (standard, robotics) semantics.
"""
from gr1kit.formats.structuredslugs import parse_structuredslugs

__all__ = ["ZOO", "zoo_spec"]

ZOO = {
    # Nothing asked of anyone.
    "trivial": ("""
[INPUT]
a
[OUTPUT]
b
""", (True, True)),
    # No liveness on either side, a safety the system can keep.
    "no_goals": ("""
[INPUT]
a
[OUTPUT]
b
[SYS_TRANS]
b' <-> a'
""", (True, True)),
    "sys_init_false": ("""
[INPUT]
a
[OUTPUT]
b
[SYS_INIT]
b & !b
""", (False, True)),
    # Env init unsatisfiable: realizable, vacuously.
    "env_init_false": ("""
[INPUT]
a
[OUTPUT]
b
[ENV_INIT]
a & !a
[SYS_INIT]
b & !b
""", (True, True)),
    # From b the system has no legal move at all.
    "sys_deadlock": ("""
[INPUT]
a
[OUTPUT]
b
[SYS_INIT]
b
[SYS_TRANS]
b -> false
""", (False, False)),
    # The environment cannot move from a: every play is finite, sys wins.
    "env_deadlock": ("""
[INPUT]
a
[OUTPUT]
b
[ENV_INIT]
a
[ENV_TRANS]
!a
[SYS_LIVENESS]
b & !b
""", (True, True)),
    # The env can keep a false forever, so sys goal 'a & b' never holds.
    "unrealizable_liveness": ("""
[INPUT]
a
[OUTPUT]
b
[SYS_LIVENESS]
a & b
""", (False, False)),
    # ... unless the env promises a infinitely often.
    "realizable_with_assumption": ("""
[INPUT]
a
[OUTPUT]
b
[ENV_LIVENESS]
a
[SYS_LIVENESS]
a & b
""", (True, True)),
    # Mealy: the system sees the next input before it moves (copying works).
    "mealy_copy": ("""
[INPUT]
a
[OUTPUT]
b
[SYS_INIT]
!b
[ENV_INIT]
!a
[SYS_TRANS]
b' <-> a'
""", (True, True)),
    # The system would have to predict the next input: impossible.
    "moore_predict": ("""
[INPUT]
a
[OUTPUT]
b
[SYS_TRANS]
b <-> a'
""", (False, False)),
    # Standard lets the system choose its initial value; robotics does not.
    "init_choice": ("""
[INPUT]
a
[OUTPUT]
b
[SYS_TRANS]
b -> b'
[SYS_LIVENESS]
!b
""", (True, False)),
    # A transition goal: infinitely often b changes.
    "transition_goal": ("""
[INPUT]
a
[OUTPUT]
b
[SYS_LIVENESS]
b' <-> !b
""", (True, True)),
    # Integer counter with offset range; must reach the top and the bottom.
    "integer_counter": ("""
[INPUT]
go
[OUTPUT]
n:2...6
[ENV_LIVENESS]
go
[SYS_INIT]
n = 2
[SYS_TRANS]
!go' -> n' = n
go' -> (n' = n + 1 | n' = n - 1 | n' = n)
[SYS_LIVENESS]
n = 6
n = 2
""", (True, True)),
    # Env integer with a non power-of-two range chases the system: with no
    # env liveness the env may sit on 0 forever, so goal s = 0 is lost.
    "integer_chase": ("""
[INPUT]
e:0...2
[OUTPUT]
s:0...2
[ENV_TRANS]
e' = e | e' = e + 1 | e' = e - 1
[SYS_TRANS]
s' != e'
[SYS_LIVENESS]
s = 0
s = 2
""", (False, False)),
    # Two env livenesses: while the env offers neither a' nor b' the system
    # must wait, and every state is in both waiting sets; the strategy may
    # wait only in the least one (for a' to fail), so the move that keeps
    # g off while a' holds and b' does not is not the strategy's.
    "two_waits": ("""
[INPUT]
a
b
[OUTPUT]
g
[SYS_TRANS]
g' -> a' | b'
[ENV_LIVENESS]
a'
b'
[SYS_LIVENESS]
g
""", (True, True)),
    # Two env livenesses, only one of which helps: the counter moves up
    # only while b' holds, so the waiting set of liveness a (wait while a'
    # fails) is Y itself at every step while that of b adds the next value;
    # the fixpoint's X iteration for a stops at Y (section 1 (f)) with more
    # Y steps to come.
    "one_helpful_wait": ("""
[INPUT]
a
b
[OUTPUT]
n:0...3
[SYS_INIT]
n = 0
[SYS_TRANS]
n' = n | (b' & n' = n + 1) | (n = 3 & n' = 0)
[ENV_LIVENESS]
a'
b'
[SYS_LIVENESS]
n = 3
""", (True, True)),
    # Env safety holds the input where env init put it, so the strategy
    # reaches only the states with e = 0, while Z holds every state.
    "env_held": ("""
[INPUT]
e:0...2
[OUTPUT]
s
[ENV_INIT]
e = 0
[ENV_TRANS]
e' = e
[SYS_LIVENESS]
s
""", (True, True)),
    # sys_trans reads g' but not h': Cpre may quantify h' from its target
    # first (fixpoint.cpre, game.yp_free), never g'.  The env keeps a false, so
    # the goal is lost everywhere.
    "free_output": ("""
[INPUT]
a
[OUTPUT]
g
h
[SYS_TRANS]
g' -> a'
[SYS_LIVENESS]
g & h
""", (False, False)),
    # Env liveness that the env itself cannot meet (vacuous realizability).
    "env_liveness_impossible": ("""
[INPUT]
a
[OUTPUT]
b
[ENV_INIT]
!a
[ENV_TRANS]
!a'
[ENV_LIVENESS]
a
[SYS_LIVENESS]
b & !b
""", (True, True)),
    # Only the last of two goals makes states losing: once s holds it holds
    # for ever, so !s is lost from there.  With the fixpoint in two
    # processes that goal is the partner's (it takes the last goal), so
    # its answer must reach Z.
    "late_goal": ("""
[INPUT]
e
[OUTPUT]
s
[SYS_TRANS]
s -> s'
[SYS_LIVENESS]
e | !e
!s
""", (True, False)),
}


def zoo_spec(name):
    """The parsed :class:`GR1Spec` of zoo entry ``name``."""
    return parse_structuredslugs(ZOO[name][0], f"zoo:{name}")
