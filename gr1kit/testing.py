"""Hypothesis strategies and assertions for users' own property tests.

Needs hypothesis (``pip install gr1kit[test]``).  Specifications: the
strategies build formulas with the flattening constructors
(:func:`~gr1kit.logic.ast.conj`, :func:`~gr1kit.logic.ast.disj`), so what
they produce round-trips through the printer and parser, and
specifications that pass :func:`~gr1kit.logic.spec.validate_spec`.  Maps
and tasks: :func:`maps` (polygon maps meeting Definition 2),
:func:`expansions` (a known map and the order the rest is found in,
Definition 6), :func:`english_tasks` (random structured English over a
map) and :func:`template_tasks` (the bench's templates with their
re-synthesis sentences and events files).  Assertions:
:func:`assert_realizable`, :func:`assert_verified`,
:func:`assert_history_certified`, :func:`assert_expansion`.
``docs/testing.md`` shows a property test written with them.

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
import os

from hypothesis import reject, strategies as st
from shapely.geometry import box
from shapely.ops import unary_union

from .bench import (TEMPLATES, expansion_error, floor_plan, make_instance, random_expansion,
                    template)
from .check import verify_history
from .errors import InputError
from .explanation import explain, render
from .files import read_json
from .formats.jsonspec import spec_from_document
from .logic.ast import (ARITH_OPS, COMPARE_OPS, FALSE, TRUE, Arith, Compare,
                        Iff, Implies, Not, Num, Temporal, Var, Xor, conj, disj,
                        neg)
from .logic.parser import is_name
from .logic.spec import GR1Spec, PARTS, Source, Variable, make_conjuncts, validate_spec
from .maps import Map, Region, map_to_json
from .synthesis import SynthesisOptions, SynthesisResult, synthesize
from .tasks import load_spec, task_from_document

__all__ = ["names", "formulas", "terms", "variables", "gr1_specs", "bits_of",
           "small_variables", "small_gr1_specs",
           "maps", "floor_plans", "partitions", "expansions", "sentences", "english_tasks",
           "template_tasks", "SENTENCE_FORMS",
           "assert_realizable", "assert_verified", "assert_history_certified",
           "assert_expansion"]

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


# ---------------------------------------------------------------- maps

#: Map coordinates are multiples of this (exact in binary floating point).
_GRID = 0.25


def floor_plans(min_regions: int = 1, max_regions: int = 10,
                min_width: float = 0.5) -> st.SearchStrategy:
    """Floor plans (:class:`gr1kit.bench.FloorPlan`): halls and rooms with doors.

    Guaranteed: what :func:`gr1kit.bench.floor_plan` guarantees (every
    region meets Definition 2 at ``min_width``, the doors are exactly the
    adjacency at ``min_width``, which is connected, every room opens onto
    a hall); ``min_regions <= len(plan.map.regions) <= max_regions``.
    The draws go through ``randoms()``, so failing plans shrink.

    Parameters
    ----------
    min_width : float
        ``s*D``, at most 1.5 (the widest door).
    """
    return st.builds(lambda n, rng: floor_plan(n, rng, min_width=min_width),
                     st.integers(min_regions, max_regions),
                     st.randoms(use_true_random=False))


def _units(x: float) -> int:
    return math.ceil(x / _GRID - 1e-9)


@st.composite
def partitions(draw, min_regions: int = 1, max_regions: int = 10,
               min_width: float = 0.5) -> Map:
    """Partitions of a rectangle into regions ``r0``, ``r1``, ...

    Guillotine cuts along a grid of cells ``min_width`` (rounded up to a
    quarter) wide split the rectangle into rectangles; a few pairs of
    rectangles that share a side are then merged into one L- or T-shaped
    region.

    Guaranteed: ``validate_map(m, min_width)`` passes; every piece of
    boundary two regions share is at least one cell long (no sliver door),
    so the adjacency at ``min_width`` is connected; the regions tile the
    rectangle; coordinates are multiples of 1/4.
    """
    cell = _units(min_width) * _GRID
    n = draw(st.integers(min_regions, max_regions))
    merges = draw(st.integers(0, max(0, min(2, n - 1))))
    total = n + merges
    width = draw(st.integers(1, 12))
    height = max(-(-total // width), draw(st.integers(1, 12)))
    cells = [(0, 0, width, height)]
    while len(cells) < total:
        k = draw(st.integers(0, len(cells) - 1))
        x, y, w, h = cells[k]
        axes = [a for a, side in (("x", w), ("y", h)) if side >= 2]
        if not axes:
            cells.append(cells.pop(k))       # a single cell: split another one
            continue
        axis = draw(st.sampled_from(axes))
        at = draw(st.integers(1, (w if axis == "x" else h) - 1))
        cells[k:k + 1] = ([(x, y, at, h), (x + at, y, w - at, h)] if axis == "x" else
                          [(x, y, w, at), (x, y + at, w, h - at)])
    boxes = [_box(c, cell) for c in cells]
    shapes = [[b] for b in boxes]
    for _ in range(merges):
        pairs = [(i, j) for i in range(len(shapes)) for j in range(i + 1, len(shapes))
                 if len(shapes[i]) == len(shapes[j]) == 1
                 and shapes[i][0].boundary.intersection(shapes[j][0].boundary).length > 0]
        if not pairs:
            break
        i, j = draw(st.sampled_from(pairs))
        shapes[i] = shapes[i] + shapes.pop(j)
    regions = tuple(Region(f"r{k}", unary_union(s).simplify(0)) for k, s in enumerate(shapes))
    return Map(regions, name=f"partition{len(regions)}")


def _box(c, cell):
    x, y, w, h = c
    return box(x * cell, y * cell, (x + w) * cell, (y + h) * cell)


def maps(min_regions: int = 1, max_regions: int = 10, min_width: float = 0.5,
         kinds=("floor_plan", "partition")) -> st.SearchStrategy:
    """Maps (:class:`gr1kit.maps.Map`) meeting Definition 2 at ``min_width``.

    Parameters
    ----------
    min_regions, max_regions : int
    min_width : float
        ``s*D``: every region holds a circle this wide, every door is at
        least this wide.
    kinds : sequence of str
        ``floor_plan`` (:func:`floor_plans`, halls and rooms apart but for
        their doors; ``min_width`` at most 1.5) and ``partition``
        (:func:`partitions`, regions that tile a rectangle).

    Guaranteed: ``validate_map(m, min_width)`` passes; the adjacency graph
    at ``min_width`` is connected; names are identifiers; coordinates are
    multiples of 1/4, so ``map_from_json(map_to_json(m))`` has the same
    regions and doors; ``min_regions <= len(m.regions) <= max_regions``.

    Examples
    --------
    >>> from hypothesis import given
    >>> from gr1kit.maps import validate_map
    >>> @given(maps(max_regions=6))
    ... def test_valid(m):
    ...     assert validate_map(m, 0.5) is m
    >>> test_valid()
    """
    made = {"floor_plan": lambda: floor_plans(min_regions, max_regions, min_width).map(
                lambda p: p.map),
            "partition": lambda: partitions(min_regions, max_regions, min_width)}
    bad = [k for k in kinds if k not in made]
    if bad or not kinds:
        raise ValueError(f"kinds: choose from {', '.join(made)}, not {bad or 'none'}")
    return st.one_of([made[k]() for k in kinds])


@st.composite
def expansions(draw, min_regions: int = 2, max_regions: int = 10, min_width: float = 0.5,
               kinds=("floor_plan", "partition"), min_known: int = 1) -> tuple:
    """A map and an expansion of it: ``(m, e)``, ``e`` a :class:`gr1kit.bench.Expansion`.

    The known map ``P^0`` has ``min_known`` to all but one of the map's
    regions and grows around a drawn initial region; every other region
    is then found next to one already known (Definition 6), in a drawn
    order, from a drawn site.

    Guaranteed: ``assert_expansion(m, e, min_width)`` passes; at least one
    region is found.
    """
    m = draw(maps(max(min_regions, min_known + 1, 2), max_regions, min_width, kinds))
    k = draw(st.integers(min_known, len(m.regions) - 1))
    rng = draw(st.randoms(use_true_random=False))
    return m, random_expansion(m, k, rng, min_width=min_width)


# ------------------------------------------------------------- tasks

#: The sentence forms :func:`sentences` draws from; ``{r}`` a region, ``{s}``
#: and ``{t}`` sensors, ``{a}`` an action, ``{c}`` a custom proposition.
SENTENCE_FORMS = (
    "Visit {r}", "Always not {r}", "If you are sensing {s} then go to {r}",
    "If you are sensing {s} then always not {r}", "If you were in {r} then do {a}",
    "If you are activating {a} then visit {r}", "Do {a} if and only if you are in {r}",
    "If you are sensing {t} then stay there", "Infinitely often not {s}",
    "Go to {r} and stay there", "{c} is set on {s} and reset on {r}",
    "If you are activating {c} then visit {r}", "Always not {s} and {t}",
    "If you are sensing {s} then visit {r} at least once",
    "After each time you are sensing {t}, visit {r}",
)


@st.composite
def sentences(draw, regions, sensors=("s", "t"), actions=("a",), customs=("c",),
              min_size: int = 1, max_size: int = 6) -> list:
    """Lists of structured-English sentences over ``regions``.

    Each is one of :data:`SENTENCE_FORMS` with names drawn from the pools
    (``sensors`` needs at least one name, ``actions`` and ``customs`` too).

    Guaranteed: the text compiles with any vocabulary holding the pools'
    names over any map holding ``regions``; the specification may be
    realizable or not.
    """
    names = {"r": list(regions), "s": list(sensors), "t": list(sensors),
             "a": list(actions), "c": list(customs)}
    n = draw(st.integers(min_size, max_size))
    out = []
    for _ in range(n):
        form = draw(st.sampled_from(SENTENCE_FORMS))
        out.append(form.format(**{k: draw(st.sampled_from(v)) for k, v in names.items()}))
    return out


@st.composite
def english_tasks(draw, min_regions: int = 1, max_regions: int = 6,
                  kinds=("floor_plan", "partition"), sensors=("s", "t"), actions=("a",),
                  customs=("c",), max_sentences: int = 6) -> dict:
    """Task documents (``gr1kit-task``) of random :func:`sentences` over a drawn map.

    The map is inline, the robot as wide as the narrowest door (``s*D`` =
    0.5), the encoding one-hot or integer (drawn), the semantics robotics.

    Guaranteed: :func:`gr1kit.tasks.task_from_document` compiles it; both
    verdicts occur.
    """
    m = draw(maps(min_regions, max_regions, 0.5, kinds))
    lines = draw(sentences(m.names, sensors, actions, customs, 1, max_sentences))
    return {"format": "gr1kit-task", "version": 1, "name": "random",
            "map": map_to_json(m), "robot": {"size": 0.5, "safety_factor": 1.0},
            "sensors": list(sensors), "actions": list(actions), "customs": list(customs),
            "english": lines,
            "options": {"encoding": draw(st.sampled_from(["onehot", "int"])),
                        "semantics": "robotics"}}


@st.composite
def template_tasks(draw, templates=None, min_regions: int = 4, max_regions: int = 8,
                   known: int = 3, orders=("dfs", "bfs")):
    """Instances of the bench's templates (:class:`gr1kit.bench.Instance`).

    Each is a floor plan, a known map of ``known`` regions, the order its
    other regions are found in, and the task (``instance.task``) and
    events (``instance.events``) documents ``gr1kit run`` plays.

    Parameters
    ----------
    templates : sequence of str, optional
        Names from :data:`gr1kit.bench.TEMPLATES` (default all that fit
        ``known``: ``classroom`` and ``deliver`` need 3 known regions,
        ``search_rescue`` 2).

    Guaranteed: the task compiles and is realizable on its known map; the
    events file reads against it; every region not known is found from a
    site the robot keeps visiting; ``instance.expansion`` passes
    :func:`assert_expansion`.
    """
    names = list(templates) if templates is not None else list(TEMPLATES)
    fit = [n for n in names if _needs(template(n)) <= known]
    if not fit:
        raise ValueError(f"no template of {', '.join(names)} fits {known} known regions")
    name = draw(st.sampled_from(fit))
    n = draw(st.integers(max(min_regions, known + 1), max(max_regions, known + 1)))
    order = draw(st.sampled_from(list(orders)))
    rng = draw(st.randoms(use_true_random=False))
    try:
        return make_instance(n, known, name, 0, order, rng=rng)
    except InputError:
        reject()        # this plan's hall has too few rooms for the template's groups


def _needs(t) -> int:
    """Known regions a template needs: its rooms and the initial room's hall."""
    return len(t.required) + 1 if t.required else 1


# ---------------------------------------------------------- assertions

def _spec_of(task):
    """The GR(1) specification of ``task``: a GR1Spec, a compiled or loaded
    task, a task or specification document, or the path of any file
    ``gr1kit check`` reads."""
    if isinstance(task, GR1Spec):
        return task
    if hasattr(task, "compiled"):          # LoadedTask
        return task.compiled.spec
    if hasattr(task, "spec") and isinstance(task.spec, GR1Spec):
        return task.spec
    if isinstance(task, dict):
        if task.get("format") == "gr1kit-task":
            return task_from_document(task).compiled.spec
        return spec_from_document(task)
    if isinstance(task, (str, os.PathLike)):
        return load_spec(os.fspath(task))
    raise TypeError(f"not a task or specification: {type(task).__name__}")


def assert_realizable(task, semantics: str | None = None) -> SynthesisResult:
    """Assert that ``task`` is realizable; return the synthesis result.

    Parameters
    ----------
    task : GR1Spec, LoadedTask, CompiledTask, dict or path
        A specification, a task (compiled or a ``gr1kit-task`` document),
        a ``gr1kit-spec`` document, or a file ``gr1kit check`` reads.
    semantics : {"standard", "robotics"}, optional
        Default: the specification's.

    Raises
    ------
    AssertionError
        Unrealizable: the message is ``gr1kit explain``'s (the class, a
        minimal core in the task's sentences, a counter-run).
    """
    spec = _spec_of(task)
    res = synthesize(spec, SynthesisOptions(semantics=semantics, until="strategy"))
    if not res.realizable:
        raise AssertionError(f"{spec.name or 'the specification'} is unrealizable:\n"
                             + render(explain(spec, semantics)))
    return res


def assert_verified(result, semantics: str | None = None) -> SynthesisResult:
    """Assert that a controller was made and z3 verified it; return the result.

    ``result`` is a :class:`~gr1kit.synthesis.SynthesisResult`, or anything
    :func:`assert_realizable` takes (then synthesized here, verified).

    Raises
    ------
    AssertionError
        Unrealizable (with the explanation), nothing verified, or a
        verification that failed (with z3's findings).
    """
    if not isinstance(result, SynthesisResult):
        assert_realizable(result, semantics)
        result = synthesize(_spec_of(result), SynthesisOptions(semantics=semantics))
    if not result.realizable:
        raise AssertionError(f"{result.spec.name or 'the specification'} is unrealizable:"
                             " no controller to verify")
    if result.verification is None:
        raise AssertionError("nothing was verified (SynthesisOptions(until='verify',"
                             " verify=True) verifies)")
    if not result.verification.ok:
        raise AssertionError(f"verification failed: {result.verification.summary}")
    return result


def assert_history_certified(run):
    """Assert that an explorer run's history is certified (H1-H5); return it.

    ``run`` is a :class:`gr1kit.run.RunResult` or a run directory.  Every
    re-synthesis the summary records must have passed its obligations,
    and :func:`gr1kit.check.verify_history` must certify the directory
    again from its files alone (H1 for every controller, H2-H4 for every
    re-synthesis, H5 over the trace): that result is returned.

    Raises
    ------
    AssertionError
        Naming the re-synthesis and the obligations that failed.
    """
    path = getattr(run, "directory", run)
    summary = read_json(os.path.join(os.fspath(path), "summary.json"))
    for e in summary["resyntheses"]:
        h = e.get("history")
        if e["realizable"] and not (h and h.get("passed")):
            failed = [k for k, v in (h or {}).items() if isinstance(v, dict)
                      and not v.get("passed")]
            raise AssertionError(f"{path}: the re-synthesis at step {e['step']} failed"
                                 f" {', '.join(failed) or 'its certification'}")
    result = verify_history(os.fspath(path))
    if not result.passed:
        raise AssertionError(f"{path}: verify_history: {result.describe()}")
    return result


def assert_expansion(m: Map, e, min_width: float = 0.0) -> None:
    """Assert that ``e`` is an expansion of ``m`` by Definition 6
    (:func:`gr1kit.bench.expansion_error`).

    Raises
    ------
    AssertionError
        Saying which find breaks it and why.
    """
    why = expansion_error(m, e, min_width)
    if why is not None:
        raise AssertionError(f"not an expansion of {m.name}: {why}")
