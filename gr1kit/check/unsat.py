"""z3 unsat cores for the unsatisfiable parts of a specification.

Three questions that need no game, only satisfiability of state (or
one-step) formulas, decided on the checker's own reference encoding
(:class:`~gr1kit.check.z3_encoding.IntEncoding`, integers as mathematical
integers within their declared ranges):

- :func:`env_init_core`: the environment's initial conditions contradict
  each other (the specification then holds vacuously);
- :func:`env_step_core`: from no initial state can the environment make a
  single move allowed by its safety assumptions (vacuous too);
- :func:`init_core`: the system's initial conditions contradict the
  environment's (for every initial input, or for one given input);
  :func:`init_witness` finds an initial input (allowed by env init) after
  which no initial output meets sys init, the standard semantics' reason
  for unrealizability by initial conditions alone.

Each returns the ids of a subset-minimal unsatisfiable set of conjuncts
(z3's core, then shrunk by deletion so that dropping any one id makes the
rest satisfiable), or None when the formulas are satisfiable.  Like all of
:mod:`gr1kit.check`, this module never imports :mod:`gr1kit.symbolic`.

Examples
--------
>>> from gr1kit.formats.structuredslugs import parse_structuredslugs
>>> spec = parse_structuredslugs('''[INPUT]
... a
... [OUTPUT]
... b
... [SYS_INIT]
... b
... a | b
... a -> !b
... ''')
>>> init_core(spec) is None          # a = false, b = true meets all three
True
>>> init_core(spec, {"a": True})     # but not after the input a = true
('SYS_INIT:1', 'SYS_INIT:3')
"""
from __future__ import annotations

import z3

from ._solving import answer
from .z3_encoding import IntEncoding

__all__ = ["env_init_core", "env_step_core", "init_core", "init_witness", "minimal_core"]


def minimal_core(hard, soft: dict, timeout_ms: int = 60_000):
    """A subset-minimal set of keys of ``soft`` inconsistent with ``hard``.

    Parameters
    ----------
    hard : list of z3 BoolRef
        Constraints always present.
    soft : dict
        Key -> z3 BoolRef; the keys of the result, in ``soft``'s order.
    timeout_ms : int
        Per z3 call.

    Returns
    -------
    tuple or None
        None when ``hard`` with all of ``soft`` is satisfiable.

    Raises
    ------
    RuntimeError
        If z3 answers unknown (timeout).
    """
    solver = z3.Solver()
    solver.set("timeout", timeout_ms)
    solver.add(*hard)
    tracks = {}
    for n, (key, f) in enumerate(soft.items()):
        t = z3.Bool(f"__core_{n}")
        tracks[key] = t
        solver.add(z3.Implies(t, f))

    def check(keys):
        r = answer(solver, solver.check(*[tracks[k] for k in keys]))
        if r == z3.unknown:
            raise RuntimeError(f"z3 gave up: {solver.reason_unknown()}")
        return r

    keys = list(soft)
    if check(keys) == z3.sat:
        return None
    by_track = {str(t): k for k, t in tracks.items()}
    core = [by_track[str(t)] for t in solver.unsat_core()]
    core = [k for k in keys if k in set(core)]
    # Deletion: z3's core need not be minimal.
    i = 0
    while i < len(core):
        trial = core[:i] + core[i + 1:]
        if check(trial) == z3.unsat:
            core = trial
        else:
            i += 1
    return tuple(core)


def env_init_core(spec):
    """Ids of a minimal contradictory set of env init conjuncts, or None."""
    enc = IntEncoding(spec)
    hard = [enc.types()]
    soft = {c.id: enc.formula(c.formula) for c in spec.env_init}
    return minimal_core(hard, soft)


def env_step_core(spec):
    """Ids of a minimal set of env init and env safety conjuncts that leave
    the environment no first move from any initial state, or None.

    The question: is there a state ``s`` meeting env init and an input
    ``x'`` with ``(s, x')`` meeting env safety?  (System variables of ``s``
    are free: no system initial condition is assumed.)
    """
    enc = IntEncoding(spec)
    hard = [enc.types(), enc.types("env", primed=True)]
    soft = {c.id: enc.formula(c.formula) for c in spec.env_init + spec.env_safety}
    return minimal_core(hard, soft)


def init_core(spec, env_values: dict | None = None):
    """Ids of a minimal set of sys init conjuncts contradicting env init, or None.

    Parameters
    ----------
    spec : GR1Spec
    env_values : dict, optional
        Name -> value of the environment's variables: ask about this one
        initial input (the standard semantics lets the system choose its
        initial outputs *after* seeing the input).  When None, ask whether
        any initial state at all meets both.

    Notes
    -----
    Env init is hard (an assumption); only system conjuncts enter the core.
    """
    enc = IntEncoding(spec)
    hard = [enc.types()] + [enc.formula(c.formula) for c in spec.env_init]
    if env_values:
        hard += [enc.var(n) == enc.value(n, v) for n, v in env_values.items()]
    soft = {c.id: enc.formula(c.formula) for c in spec.sys_init}
    return minimal_core(hard, soft)


def init_witness(spec, timeout_ms: int = 60_000):
    """An initial input after which no initial output meets the initial conditions.

    Decides ``exists x, y1. env_init(x, y1) & forall y. !(env_init(x, y) &
    sys_init(x, y))`` (within the declared ranges) with z3.

    Returns
    -------
    dict or None
        Env variable name -> value, or None if every allowed initial input
        has a matching initial output (or z3 gave up).
    """
    enc = IntEncoding(spec)
    env = [v for v in spec.variables if v.owner == "env"]
    sys_ = [v for v in spec.variables if v.owner == "sys"]
    env_init = z3.And(*[enc.formula(c.formula) for c in spec.env_init]) \
        if spec.env_init else z3.BoolVal(True)
    both = z3.And(env_init, enc.types("sys"),
                  *[enc.formula(c.formula) for c in spec.sys_init])
    # A second copy of the system's variables for the witness of env init.
    copies = {enc.var(v.name): (z3.Bool if v.is_bool else z3.Int)(f"__y1_{v.name}")
              for v in sys_}
    env_init_1 = z3.substitute(env_init, *copies.items()) if copies else env_init
    ranges_1 = [z3.And(c >= v.lo, c <= v.hi) for v in sys_ if not v.is_bool
                for c in [copies[enc.var(v.name)]]]
    solver = z3.Solver()
    solver.set("timeout", timeout_ms)
    solver.add(enc.types("env"), env_init_1, *ranges_1)
    sys_consts = [enc.var(v.name) for v in sys_]
    solver.add(z3.ForAll(sys_consts, z3.Not(both)) if sys_consts else z3.Not(both))
    if answer(solver, solver.check()) != z3.sat:
        return None
    model = solver.model()
    out = {}
    for v in env:
        val = model.eval(enc.var(v.name), model_completion=True)
        out[v.name] = z3.is_true(val) if v.is_bool else val.as_long()
    return out
