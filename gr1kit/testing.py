"""Hypothesis strategies for users' own property tests.

Needs hypothesis (``pip install gr1kit[test]``).  The strategies build
formulas with the flattening constructors (:func:`~gr1kit.logic.ast.conj`,
:func:`~gr1kit.logic.ast.disj`), so what they produce round-trips through
the printer and parser, and specifications that pass
:func:`~gr1kit.logic.spec.validate_spec`.

Examples
--------
>>> from hypothesis import given
>>> from gr1kit.logic import parse_formula, to_text
>>> @given(formulas())
... def test_round_trip(f):
...     assert parse_formula(to_text(f)) == f
>>> test_round_trip()
"""
from __future__ import annotations

import math

from hypothesis import strategies as st

from .logic.ast import (ARITH_OPS, COMPARE_OPS, FALSE, TRUE, Arith, Compare,
                        Iff, Implies, Not, Num, Temporal, Var, Xor, conj, disj,
                        neg)
from .logic.parser import is_name
from .logic.spec import GR1Spec, PARTS, Source, Variable, make_conjuncts, validate_spec

__all__ = ["names", "formulas", "terms", "variables", "gr1_specs", "bits_of",
           "small_variables", "small_gr1_specs"]

_NAME_PATTERN = r"[A-Za-z_][A-Za-z0-9_@.]{0,5}"


def names() -> st.SearchStrategy:
    """Variable names of the formula language (never a reserved word).

    Guaranteed: ``is_name(n)`` for every ``n`` drawn; short names, so that
    lists of them collide and shrink well.
    """
    return st.from_regex(_NAME_PATTERN, fullmatch=True).filter(is_name)


def bits_of(v: Variable) -> int:
    """How many bits variable ``v`` takes in a binary encoding (1 for a Boolean)."""
    if v.is_bool:
        return 1
    return max(1, math.ceil(math.log2(v.hi - v.lo + 1)))


def _split(variables):
    """Boolean and integer names of ``variables`` (a Variable or a name each)."""
    vs = [Variable(v, "sys") if isinstance(v, str) else v for v in variables]
    return [v.name for v in vs if v.is_bool], [v.name for v in vs if not v.is_bool]


def _may_prime(name, allow_primes) -> bool:
    return allow_primes is True or (allow_primes not in (False, None)
                                    and name in allow_primes)


def _draw_var(draw, pool, allow_primes) -> Var:
    name = draw(names() if pool is None else st.sampled_from(pool))
    return Var(name, draw(st.booleans()) if _may_prime(name, allow_primes) else False)


def _draw_term(draw, int_names, allow_primes, size) -> object:
    # False shrinks first, so False means "a leaf": counterexamples shrink small.
    if size > 1 and draw(st.booleans()):
        k = draw(st.integers(1, size - 1))
        return Arith(draw(st.sampled_from(ARITH_OPS)),
                     _draw_term(draw, int_names, allow_primes, k),
                     _draw_term(draw, int_names, allow_primes, size - k))
    if int_names != [] and draw(st.booleans()):
        return _draw_var(draw, int_names, allow_primes)
    return Num(draw(st.integers(-4, 20)))


_UNARY = ("not", "neg", "G", "F")
_BINARY = ("xor", "implies", "iff", "U", "W")
_NARY = ("and", "or")


def _draw_formula(draw, ctx, size) -> object:
    bool_names, int_names, allow_primes, temporal = ctx
    if size <= 1 or not draw(st.booleans()):
        choices = ["const"]
        if bool_names != []:
            choices.append("var")
        if int_names != []:
            choices.append("compare")
        kind = draw(st.sampled_from(choices))
        if kind == "const":
            return draw(st.sampled_from([TRUE, FALSE]))
        if kind == "var":
            return _draw_var(draw, bool_names, allow_primes)
        k = draw(st.integers(1, 3))
        return Compare(draw(st.sampled_from(COMPARE_OPS)),
                       _draw_term(draw, int_names, allow_primes, k),
                       _draw_term(draw, int_names, allow_primes, 4 - k))
    kinds = ("not", "neg") + _BINARY[:3] + _NARY
    if temporal:
        kinds += ("G", "F", "U", "W")
    kind = draw(st.sampled_from(kinds))
    if kind in _UNARY:
        arg = _draw_formula(draw, ctx, size - 1)
        if kind == "not":
            return Not(arg)
        if kind == "neg":
            return neg(arg)
        return Temporal(kind, (arg,))
    if kind in _NARY:
        n = draw(st.integers(2, max(2, min(4, size))))
        args = [_draw_formula(draw, ctx, max(1, size // n)) for _ in range(n)]
        return conj(*args) if kind == "and" else disj(*args)
    k = draw(st.integers(1, size - 1))
    left, right = _draw_formula(draw, ctx, k), _draw_formula(draw, ctx, size - k)
    if kind in ("U", "W"):
        return Temporal(kind, (left, right))
    return {"xor": Xor, "implies": Implies, "iff": Iff}[kind](left, right)


def terms(int_names=None, *, allow_primes=False, max_leaves: int = 4) -> st.SearchStrategy:
    """Integer terms: numbers, integer variables, ``+`` and ``-``.

    Parameters
    ----------
    int_names : sequence of str, optional
        The integer variables to use; any names when None, none when empty.
    allow_primes : bool or collection of str
        Which variables may appear primed (all when True).
    max_leaves : int
        Size bound of each term.
    """
    pool = None if int_names is None else list(int_names)
    return st.composite(lambda draw: _draw_term(draw, pool, allow_primes, max_leaves))()


def formulas(variables=None, *, allow_primes=False, max_leaves: int = 10,
             temporal: bool = False) -> st.SearchStrategy:
    """Formulas over ``variables``, well typed.

    Parameters
    ----------
    variables : sequence of Variable or str, optional
        Booleans appear as formulas, integers only inside comparisons; a
        string is a Boolean.  When None, any names are used in both places
        (enough for syntax tests, not typed).
    allow_primes : bool or collection of str
        Which variables may appear primed (all when True, none when False).
    max_leaves : int
        Size bound (about the number of leaves).
    temporal : bool
        Also build ``G F U W`` nodes (outside GR(1); for parser tests).

    Guaranteed: every node class of :mod:`gr1kit.logic.ast` can occur;
    ``And``/``Or`` are flattened; ``parse_formula(to_text(f)) == f``;
    counterexamples shrink towards single atoms.
    """
    if variables is None:
        ctx = (None, None, allow_primes, temporal)
    else:
        bool_names, int_names = _split(variables)
        ctx = (bool_names, int_names, allow_primes, temporal)
    return st.composite(lambda draw: _draw_formula(draw, ctx, max_leaves))()


@st.composite
def variables(draw, max_bits: int = 6, integers: bool = True, min_env: int = 0,
              min_sys: int = 0) -> tuple:
    """Env and sys variables (env first) with at most ``max_bits`` bits in all.

    Integer ranges may start below zero.  Names are distinct.
    """
    budget = max_bits
    out = []
    if max_bits <= 0:
        return ()
    taken = draw(st.lists(names(), min_size=max_bits, max_size=max_bits, unique=True))
    owners = (["env"] * min_env + ["sys"] * min_sys)[:max_bits]
    extra = draw(st.integers(0, max(0, max_bits - len(owners))))
    owners += draw(st.lists(st.sampled_from(["env", "sys"]), min_size=extra, max_size=extra))
    owners.sort()  # env before sys, the order every reader produces
    for index, (name, owner) in enumerate(zip(taken, owners)):
        room = budget - (len(owners) - index - 1)  # each later variable needs a bit
        v = Variable(name, owner)
        if integers and draw(st.booleans()):
            lo = draw(st.integers(-3, 3))
            width = draw(st.integers(1, min(room, 3)))
            hi = lo + draw(st.integers(0, 2 ** width - 1))
            v = Variable(name, owner, lo, hi)
        budget -= bits_of(v)
        out.append(v)
    return tuple(out)


@st.composite
def gr1_specs(draw, max_bits: int = 6, integers: bool = True,
              transition_goals: bool = True, max_conjuncts: int = 3,
              max_leaves: int = 6, sources: bool = False) -> GR1Spec:
    """Random GR(1) specifications that pass ``validate_spec``.

    Parameters
    ----------
    max_bits : int
        Bound on the bits of all variables (so explicit-state oracles stay
        small: at most ``2 ** max_bits`` states).
    integers : bool
        Allow integer variables (and comparisons, ``+``, ``-``).
    transition_goals : bool
        Let liveness conjuncts use primes (system goals any variable,
        environment goals environment variables).
    max_conjuncts : int
        Per part.
    max_leaves : int
        Size bound of each formula.
    sources : bool
        Give conjuncts random sources (file, line, column, text, sentence)
        instead of empty ones.

    Guaranteed: env init speaks of env variables only; env safety primes
    env variables only; no prime in init parts; at least one env and one sys
    variable when ``max_bits >= 2``; default ids ``SECTION:N``.
    """
    vs = draw(variables(max_bits=max_bits, integers=integers,
                        min_env=1 if max_bits >= 2 else 0, min_sys=1 if max_bits >= 1 else 0))
    env = [v for v in vs if v.owner == "env"]
    env_names = {v.name for v in env}
    every = {v.name for v in vs}
    scope = {
        "env_init": (env, False),
        "sys_init": (vs, False),
        "env_safety": (vs, env_names),
        "sys_safety": (vs, True),
        "env_liveness": (vs, env_names if transition_goals else False),
        "sys_liveness": (vs, every if transition_goals else False),
    }
    parts = {}
    for part in PARTS:
        over, primes = scope[part]
        fs = draw(st.lists(formulas(over, allow_primes=primes, max_leaves=max_leaves),
                           max_size=max_conjuncts))
        srcs = draw(st.lists(_sources(), min_size=len(fs), max_size=len(fs))) if sources else None
        parts[part] = make_conjuncts(part, fs, srcs)
    name = draw(st.from_regex(r"[a-z][a-z0-9_-]{0,8}", fullmatch=True))
    return validate_spec(GR1Spec(variables=vs, name=name, **parts))



@st.composite
def small_variables(draw) -> tuple:
    """Variables named as in a hand-written game: ``e0``, ``e1``, ``s0``, ...

    Guaranteed: one or two env Booleans ``e0``, ``e1``, then one to three
    sys Booleans ``s0``, ``s1``, ``s2``, then in about half the draws one
    integer ``n`` of two or three values from ``-1``, ``0`` or ``1`` on,
    owned by either player (so an env variable may follow the sys ones);
    at most 7 bits in all.
    """
    n_env = draw(st.integers(1, 2))
    n_sys = draw(st.integers(1, 3))
    vs = [Variable(f"e{k}", "env") for k in range(n_env)]
    vs += [Variable(f"s{k}", "sys") for k in range(n_sys)]
    if draw(st.booleans()):
        lo = draw(st.integers(-1, 1))
        hi = lo + draw(st.integers(1, 2))
        vs.append(Variable("n", draw(st.sampled_from(["env", "sys"])), lo, hi))
    return tuple(vs)


def _small_atoms(vs, current, primed) -> st.SearchStrategy:
    """Atoms over the names ``current`` unprimed and ``primed`` primed:
    Booleans; an integer against a constant from one below its range to
    one above; an integer's next value against its value plus -1, 0 or 1."""
    out = []
    for v in vs:
        if v.is_bool:
            out += [st.just(Var(v.name, p)) for p, names in ((False, current), (True, primed))
                    if v.name in names]
    for v in vs:
        if v.is_bool:
            continue
        for t in [Var(v.name, p) for p, names in ((False, current), (True, primed))
                  if v.name in names]:
            out.append(st.builds(lambda op, c, t=t: Compare(op, t, Num(c)),
                                 st.sampled_from(COMPARE_OPS), st.integers(v.lo - 1, v.hi + 1)))
        if v.name in current and v.name in primed:
            out.append(st.builds(
                lambda op, d, v=v: Compare(op, Var(v.name, True),
                                           Arith("+" if d >= 0 else "-", Var(v.name),
                                                 Num(abs(d)))),
                st.sampled_from(["=", "<=", ">="]), st.integers(-1, 1)))
    return st.one_of(out) if out else st.just(TRUE)


def _small_formulas(atoms) -> st.SearchStrategy:
    return st.recursive(
        atoms,
        lambda kids: st.one_of(
            st.builds(Not, kids),
            st.builds(conj, kids, kids),
            st.builds(disj, kids, kids),
            st.builds(Implies, kids, kids),
            st.builds(Iff, kids, kids),
            st.builds(Xor, kids, kids)),
        max_leaves=4)


@st.composite
def small_gr1_specs(draw, max_conjuncts: int = 2) -> GR1Spec:
    """Small games over :func:`small_variables`, named ``random``.

    Their formulas have at most 4 atoms each: Booleans, integer bounds
    just inside and just outside the range, and unit steps such as
    ``n' = n + 1`` (where a part may read both copies of ``n``).  Small
    enough for an explicit-state oracle that enumerates every state.

    Parameters
    ----------
    max_conjuncts : int
        Per part; each part may be empty.

    Guaranteed: the spec passes ``validate_spec``; env init speaks of env
    variables only; no prime in init parts; env safety and env liveness
    prime env variables only; in about half the draws at least one system
    goal; default ids ``SECTION:N``; ``parse_formula(to_text(f)) == f``
    for every formula ``f``.

    Examples
    --------
    >>> from hypothesis import given
    >>> @given(small_gr1_specs())
    ... def test_small(spec):
    ...     assert len(spec.variables) <= 6 and spec.name == "random"
    >>> test_small()
    """
    vs = draw(small_variables())
    every = {v.name for v in vs}
    env = {v.name for v in vs if v.owner == "env"}
    scope = {   # part: (names read unprimed, names read primed)
        "env_init": (env, ()),
        "sys_init": (every, ()),
        "env_safety": (every, env),
        "sys_safety": (every, every),
        "env_liveness": (every, env),
        "sys_liveness": (every, every),
    }
    parts = {}
    for part, (current, primed) in scope.items():
        least = 1 if part == "sys_liveness" and draw(st.booleans()) else 0
        n = draw(st.integers(least, max_conjuncts))
        fs = [draw(_small_formulas(_small_atoms(vs, current, primed))) for _ in range(n)]
        parts[part] = make_conjuncts(part, fs)
    return validate_spec(GR1Spec(variables=vs, name="random", **parts))

def _sources() -> st.SearchStrategy:
    text = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=20)
    maybe = lambda s: st.none() | s  # noqa: E731
    return st.builds(Source, file=maybe(text), line=maybe(st.integers(1, 10 ** 4)),
                     column=maybe(st.integers(1, 200)), text=maybe(text),
                     sentence=maybe(text))
