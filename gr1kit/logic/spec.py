"""The GR(1) specification model.

A :class:`GR1Spec` is ``env => sys`` with six parts (env init, sys init,
env safety, sys safety, env liveness, sys liveness), each a tuple of
:class:`Conjunct`.  Every conjunct has an ``id`` (``SECTION:N``, N counting
from 1 within the section, e.g. ``SYS_TRANS:3``, unless the input names it)
and a :class:`Source` (file, line, column, text; later the English sentence),
so that every result points back to what the user wrote.

Construction does not validate; :func:`validate_spec` does (names declared,
types, the GR(1) fragment) and every reader calls it.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Iterator

from ..errors import FragmentError, SpecSemanticError
from .ast import (And, Arith, Compare, Const, Iff, Implies, Not, Num, Or, Temporal, Var,
                  Xor, children, is_term)
from .semantics import SEMANTICS

__all__ = [
    "Variable", "Source", "Conjunct", "GR1Spec", "Exploration", "EXPLORATION_ORDERS", "PARTS", "SECTION_OF_PART",
    "PART_OF_SECTION", "validate_spec", "make_conjuncts", "whole_number", "MAX_DIGITS",
]

#: The most digits a number in a specification may have (a bound, a
#: constant, a buffer size): already a 330-bit integer, and well inside
#: what Python converts from text.
MAX_DIGITS = 100


def whole_number(digits: str) -> int:
    """``int(digits)`` for a number a reader found in a specification.

    Raises
    ------
    ValueError
        More than :data:`MAX_DIGITS` digits (the message says so; the
        reader adds where).

    >>> whole_number("42")
    42
    >>> whole_number("9" * 101)
    Traceback (most recent call last):
    ...
    ValueError: a number of 101 digits: at most 100 are read
    """
    n = len(digits.lstrip("+-"))
    if n > MAX_DIGITS:
        raise ValueError(f"a number of {n} digits: at most {MAX_DIGITS} are read")
    return int(digits)

PARTS = ("env_init", "sys_init", "env_safety", "sys_safety",
         "env_liveness", "sys_liveness")
SECTION_OF_PART = {
    "env_init": "ENV_INIT", "sys_init": "SYS_INIT",
    "env_safety": "ENV_TRANS", "sys_safety": "SYS_TRANS",
    "env_liveness": "ENV_LIVENESS", "sys_liveness": "SYS_LIVENESS",
}
PART_OF_SECTION = {v: k for k, v in SECTION_OF_PART.items()}


#: The orders in which an explorer pursues the goals a new region brings
#: (Algorithm 2): depth first (the new goals first) or breadth first.
EXPLORATION_ORDERS = ("dfs", "bfs")


@dataclass(frozen=True)
class Exploration:
    """What a compiled task tells an explorer beyond its formulas.

    Parameters
    ----------
    groups : tuple of (str, tuple of str)
        Each group and its members, as the task defines them.
    triggers : tuple of (str, str, str or None)
        Each re-synthesis trigger: its sensor, its action and the group a
        region found joins (None for a plain ``do re-synthesize``).
    order : {"dfs", "bfs"}
        The exploration order (:data:`EXPLORATION_ORDERS`).
    """

    groups: tuple = ()
    triggers: tuple = ()
    order: str = "dfs"


@dataclass(frozen=True)
class Variable:
    """A variable owned by the environment (``"env"``) or system (``"sys"``).

    Boolean when ``lo`` and ``hi`` are None, else an integer in ``lo..hi``.
    """

    name: str
    owner: str
    lo: int | None = None
    hi: int | None = None

    @property
    def is_bool(self) -> bool:
        return self.lo is None

    @property
    def domain(self) -> range:
        """The values the variable may take (``range(0, 2)`` for Booleans)."""
        if self.is_bool:
            return range(0, 2)
        return range(self.lo, self.hi + 1)

    def describe(self) -> str:
        return self.name if self.is_bool else f"{self.name}:{self.lo}..{self.hi}"


@dataclass(frozen=True)
class Source:
    """Where a conjunct came from."""

    file: str | None = None
    line: int | None = None
    column: int | None = None
    text: str | None = None
    sentence: str | None = None

    def where(self) -> str:
        parts = [str(p) for p in (self.file, self.line) if p is not None]
        return ":".join(parts) if parts else "<input>"


@dataclass(frozen=True)
class Conjunct:
    """One formula of one part, with its id and source."""

    id: str
    formula: object
    source: Source = field(default_factory=Source)


@dataclass(frozen=True)
class GR1Spec:
    """A GR(1) specification ``env => sys``.

    Parameters
    ----------
    variables : tuple of Variable
        Env and sys variables, in declaration order.
    env_init, sys_init, env_safety, sys_safety, env_liveness, sys_liveness
        Tuples of :class:`Conjunct`.  Safety conjuncts are implicitly under
        ``[]``; liveness conjuncts under ``[]<>`` and may use primes
        (transition goals).
    name : str
        For messages (usually the file name).
    semantics : str or None
        The initial-condition semantics the specification is written for
        (:data:`~gr1kit.logic.semantics.SEMANTICS`), when its file says so
        (a task, an LTLMoP project, a spec JSON with ``"semantics"``);
        None when it does not (slugs' formats).
    exploration : Exploration or None
        What the task compiled into this specification tells an explorer
        (its groups, re-synthesis triggers and exploration order); None
        for a specification that no task made.
    """

    variables: tuple = ()
    env_init: tuple = ()
    sys_init: tuple = ()
    env_safety: tuple = ()
    sys_safety: tuple = ()
    env_liveness: tuple = ()
    sys_liveness: tuple = ()
    name: str = "<spec>"
    semantics: str | None = None
    exploration: "Exploration | None" = None

    @property
    def env_vars(self) -> tuple:
        return tuple(v for v in self.variables if v.owner == "env")

    @property
    def sys_vars(self) -> tuple:
        return tuple(v for v in self.variables if v.owner == "sys")

    def variable(self, name: str) -> Variable:
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    def part(self, name: str) -> tuple:
        """The conjuncts of part ``name`` (one of :data:`PARTS`)."""
        return getattr(self, name)

    def conjuncts(self) -> Iterator[tuple]:
        """Yield ``(part, conjunct)`` for every conjunct, parts in order."""
        for p in PARTS:
            for c in getattr(self, p):
                yield p, c

    def conjunct(self, cid: str) -> Conjunct:
        for _, c in self.conjuncts():
            if c.id == cid:
                return c
        raise KeyError(cid)

    def with_parts(self, **parts) -> "GR1Spec":
        """A copy with some parts replaced."""
        return replace(self, **{k: tuple(v) for k, v in parts.items()})

    def without(self, ids) -> "GR1Spec":
        """A copy without the conjuncts whose ids are in ``ids``."""
        ids = set(ids)
        return replace(self, **{p: tuple(c for c in getattr(self, p) if c.id not in ids)
                                for p in PARTS})


def make_conjuncts(part: str, formulas, sources=None, ids=None) -> tuple:
    """Number formulas of ``part`` as ``SECTION:1``, ``SECTION:2``, ..."""
    section = SECTION_OF_PART[part]
    out = []
    for i, f in enumerate(formulas):
        src = sources[i] if sources is not None else Source()
        cid = ids[i] if ids is not None and ids[i] else f"{section}:{i + 1}"
        out.append(Conjunct(cid, f, src))
    return tuple(out)


def _err(kind, message, conj: Conjunct, spec_name: str | None = None):
    s = conj.source
    file = s.file
    if file is None and spec_name is not None and spec_name != "<spec>":
        file = spec_name
    return kind(f"{conj.id}: {message}", file, s.line, s.column)


def validate_spec(spec: GR1Spec) -> GR1Spec:
    """Check declarations, types and the GR(1) fragment; return ``spec``.

    Raises
    ------
    SpecSemanticError
        Duplicate or undeclared names, a Boolean used as an integer or the
        reverse, an empty integer range, a duplicate conjunct id.
    FragmentError
        A temporal operator inside a part, a prime in an init part, a
        primed system variable in env safety.
    """
    if spec.semantics is not None and spec.semantics not in SEMANTICS:
        raise SpecSemanticError(f"unknown semantics {spec.semantics!r}; choose one of"
                                f" {', '.join(SEMANTICS)}", spec.name)
    by_name = {}
    for v in spec.variables:
        if v.owner not in ("env", "sys"):
            raise SpecSemanticError(f"variable {v.name}: owner must be env or sys", spec.name)
        if v.name in by_name:
            raise SpecSemanticError(f"variable {v.name} is declared twice", spec.name)
        if (v.lo is None) != (v.hi is None):
            raise SpecSemanticError(f"variable {v.name}: an integer needs both lo and hi"
                                    f" (got {v.lo}..{v.hi})", spec.name)
        if not v.is_bool and v.lo > v.hi:
            raise SpecSemanticError(f"variable {v.name}: empty range {v.lo}..{v.hi}", spec.name)
        by_name[v.name] = v
    ids = set()
    for part, conj in spec.conjuncts():
        if conj.id in ids:
            raise _err(SpecSemanticError, f"duplicate conjunct id {conj.id}", conj, spec.name)
        ids.add(conj.id)
        _check_formula(conj, part, by_name, spec.name)
    return spec


_TEMPORAL_NAMES = {"G": "always ([])", "F": "eventually (<>)", "U": "until (U)",
                   "W": "weak until (W)"}


def _check_formula(conj: Conjunct, part: str, by_name: dict, spec_name: str) -> None:
    if not _well_formed(conj.formula, part, by_name):
        _raise_first_error(conj, part, by_name, spec_name)


def _no_error(kind, message):
    return kind


def _var_fine(node: Var, as_term: bool, fine: set, part: str, by_name: dict) -> bool:
    """Whether variable ``node`` is fine as a term (``as_term``) or a
    formula; ``fine`` holds the ids already found so in that place."""
    if id(node) in fine:
        return True
    if _var_error(node, as_term, part, by_name, _no_error) is not None:
        return False
    fine.add(id(node))
    return True


def _well_formed(f, part: str, by_name: dict) -> bool:
    """True when :func:`_raise_first_error` would find nothing: every node
    of a class this module knows, in a place of its kind, every variable
    declared and fine there, no temporal node.  In no order, so about three
    times quicker; False sends ``f`` to the ordered walk, which names the
    first error (a node of a class not listed here, a subclass, also goes
    there)."""
    seen = set()
    as_formula, as_term = set(), set()   # ids of variables fine in that place
    formulas, terms = [f], []            # nodes still to see, by their place
    while formulas or terms:
        if formulas:
            node = formulas.pop()
            cls = node.__class__
            if cls is Var:
                if not _var_fine(node, False, as_formula, part, by_name):
                    return False
                continue
            if cls is Arith or cls is Num:
                return False   # a term in a formula's place
            if id(node) in seen:
                continue
            seen.add(id(node))
            if cls is And or cls is Or:
                formulas.extend(node.args)
            elif cls is Not:
                formulas.append(node.arg)
            elif cls is Xor or cls is Implies or cls is Iff:
                formulas.extend((node.left, node.right))
            elif cls is Compare:
                terms.extend((node.left, node.right))
            elif cls is not Const:
                return False   # a temporal node, a class not listed
        else:
            node = terms.pop()
            cls = node.__class__
            if cls is Var:
                if not _var_fine(node, True, as_term, part, by_name):
                    return False
                continue
            if cls is Num:
                continue
            if cls is not Arith:
                return False
            if id(node) not in seen:
                seen.add(id(node))
                terms.extend((node.left, node.right))
    return True


def _raise_first_error(conj: Conjunct, part: str, by_name: dict, spec_name: str) -> None:
    f = conj.formula

    def fail(kind, message):
        return _err(kind, message, conj, spec_name)

    # Type-check every edge (parent, child) rather than every node: a shared
    # Var object (a DAG from slugs' buffers) may sit in a Boolean position
    # under one parent and an integer position under another.  One pass,
    # depth first and left to right: each edge is checked once, each node
    # expanded once.  A temporal operator is reported before a type error.
    seen = set()
    stack = [(None, f)]
    temporal = None   # the first temporal node met: it has no temporal ancestor
    error = None      # the first ill-typed edge's error
    while stack:
        parent, node = stack.pop()
        if error is None:
            error = _edge_error(parent, node, part, by_name, fail)
        key = id(node)
        if key in seen:
            continue
        seen.add(key)
        if temporal is None and isinstance(node, Temporal):
            temporal = node
        kids = children(node)
        for kid in reversed(kids):
            stack.append((node, kid))
    if temporal is not None:
        raise fail(FragmentError,
                   f"temporal operator {_TEMPORAL_NAMES.get(temporal.op, temporal.op)} is"
                   f" outside GR(1) here: {SECTION_OF_PART[part]} formulas are state"
                   " formulas (safety is implicitly [], liveness []<>)")
    if error is not None:
        raise error


def _edge_error(parent, node, part: str, by_name: dict, fail):
    """The error of ``node`` in its place under ``parent``, or None."""
    want_term = isinstance(parent, (Compare, Arith))
    if isinstance(node, Var):
        return _var_error(node, want_term, part, by_name, fail)
    if want_term and not is_term(node):
        return fail(SpecSemanticError, f"'{parent.op}' needs integer terms, got a formula")
    if not want_term and is_term(node):
        if parent is None:
            return fail(SpecSemanticError, "is an integer term, not a formula")
        return fail(SpecSemanticError, "an integer term is used as a formula")
    return None


def _var_error(node: Var, as_term: bool, part: str, by_name: dict, fail):
    """The error of variable ``node`` used as a term (``as_term``) or a
    formula in ``part``, or None."""
    v = by_name.get(node.name)
    if v is None:
        return fail(SpecSemanticError, f"undeclared variable {node.name!r}"
                    + _did_you_mean(node.name, by_name))
    if as_term and v.is_bool:
        return fail(SpecSemanticError, f"{node.name} is Boolean but used as an integer")
    if not as_term and not v.is_bool:
        return fail(SpecSemanticError, f"{node.name} is an integer ({v.lo}..{v.hi}) but used"
                    f" as a Boolean; compare it, e.g. {node.name} = {v.lo}")
    if node.primed and part in ("env_init", "sys_init"):
        return fail(FragmentError, f"primed variable {node.name}' in an initial condition"
                    " (init formulas speak of the first state only)")
    if node.primed and part == "env_safety" and v.owner == "sys":
        return fail(FragmentError, f"primed system variable {node.name}' in an environment"
                    " assumption: the environment moves first and cannot see the"
                    " system's next move")
    return None


def _did_you_mean(name: str, by_name: dict) -> str:
    import difflib   # only for an error message: not at every start-up
    close = difflib.get_close_matches(name, list(by_name), n=3)
    if not close:
        return ""
    return "; did you mean " + " or ".join(repr(c) for c in close) + "?"
