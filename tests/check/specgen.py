"""Hypothesis strategies for small random GR(1) specifications.

2-5 Boolean bits, maybe one small integer, primes where each section
allows them (transition goals included), empty sections allowed.
:func:`realizable_spec` weakens a drawn spec (drops system conjuncts from
the end) until it is realizable, so every example yields a strategy.
"""
from __future__ import annotations

from hypothesis import strategies as st

from gr1kit.logic.ast import (And, Arith, Compare, Const, Iff, Implies, Not, Num, Or,
                              Var, Xor)
from gr1kit.logic.spec import GR1Spec, Variable, make_conjuncts, validate_spec

from explicit_game import Game

__all__ = ["specs", "realizable_spec"]


@st.composite
def variables(draw):
    n_env = draw(st.integers(1, 2))
    n_sys = draw(st.integers(1, 3))
    vs = [Variable(f"e{k}", "env") for k in range(n_env)]
    vs += [Variable(f"s{k}", "sys") for k in range(n_sys)]
    if draw(st.booleans()):
        lo = draw(st.integers(-1, 1))
        hi = lo + draw(st.integers(1, 2))
        owner = draw(st.sampled_from(["env", "sys"]))
        vs.append(Variable("n", owner, lo, hi))
    return tuple(vs)


def _atoms(vs, allow_cur, allow_next):
    bools = [v for v in vs if v.is_bool]
    ints = [v for v in vs if not v.is_bool]
    out = []
    for v in bools:
        if allow_cur(v):
            out.append(st.just(Var(v.name)))
        if allow_next(v):
            out.append(st.just(Var(v.name, True)))
    for v in ints:
        terms = []
        if allow_cur(v):
            terms.append(Var(v.name))
        if allow_next(v):
            terms.append(Var(v.name, True))
        for t in terms:
            out.append(st.builds(lambda op, c, t=t: Compare(op, t, Num(c)),
                                 st.sampled_from(["=", "!=", "<", "<=", ">", ">="]),
                                 st.integers(v.lo - 1, v.hi + 1)))
        if allow_cur(v) and allow_next(v):
            out.append(st.builds(
                lambda op, d, v=v: Compare(op, Var(v.name, True),
                                           Arith("+" if d >= 0 else "-", Var(v.name),
                                                 Num(abs(d)))),
                st.sampled_from(["=", "<=", ">="]), st.integers(-1, 1)))
    return st.one_of(out) if out else st.just(Const(True))


def _formula(atoms):
    return st.recursive(
        atoms,
        lambda kids: st.one_of(
            st.builds(Not, kids),
            st.builds(lambda a, b: And((a, b)), kids, kids),
            st.builds(lambda a, b: Or((a, b)), kids, kids),
            st.builds(Implies, kids, kids),
            st.builds(Iff, kids, kids),
            st.builds(Xor, kids, kids)),
        max_leaves=4)


@st.composite
def specs(draw, max_conjuncts=2):
    """A random small :class:`GR1Spec` (possibly unrealizable)."""
    vs = draw(variables())
    env = lambda v: v.owner == "env"
    yes = lambda v: True
    no = lambda v: False
    sections = {
        "env_init": (env, no),
        "sys_init": (yes, no),
        "env_safety": (yes, env),
        "sys_safety": (yes, yes),
        "env_liveness": (yes, env),
        "sys_liveness": (yes, yes),
    }
    parts = {}
    for part, (cur, nxt) in sections.items():
        lo = 1 if part == "sys_liveness" and draw(st.booleans()) else 0
        n = draw(st.integers(lo, max_conjuncts))
        fs = [draw(_formula(_atoms(vs, cur, nxt))) for _ in range(n)]
        parts[part] = make_conjuncts(part, fs)
    spec = GR1Spec(variables=vs, name="random", **parts)
    return validate_spec(spec)


def realizable_spec(spec, semantics):
    """``spec`` with system conjuncts dropped from the end until realizable.

    Returns (spec, game).  Terminates: without system conjuncts every
    specification is realizable.
    """
    while True:
        game = Game(spec)
        if game.is_realizable(semantics):
            return spec, game
        for part in ("sys_safety", "sys_init", "sys_liveness"):
            cs = spec.part(part)
            if cs:
                spec = spec.with_parts(**{part: cs[:-1]})
                break
        else:  # pragma: no cover - an empty system always wins
            raise AssertionError("spec without system conjuncts is unrealizable")
