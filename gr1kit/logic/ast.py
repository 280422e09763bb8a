"""Formula syntax trees: frozen dataclasses, shared subterms, iterative walks.

Formulas are trees (or DAGs: slugs' buffers share subformulas) of the node
classes below.  Boolean nodes: :class:`Const`, :class:`Var`, :class:`Not`,
:class:`And`, :class:`Or`, :class:`Xor`, :class:`Implies`, :class:`Iff`,
:class:`Compare`.  Integer terms: :class:`Num`, :class:`Var`, :class:`Arith`.
The next operator is not a node: ``X(f)`` is normalised to ``f`` with every
variable primed, so a primed :class:`Var` is the only way to speak of the
next step.  :class:`Temporal` holds ``G F U W`` only so that the fragment
check can name them in its error; no solver accepts it.

Every walk here is iterative (no recursion limit) and visits a shared
subterm once (memoised by identity), so a slugs formula with buffers costs
its DAG size, not its tree size.

Examples
--------
>>> f = conj(Var("a"), Not(Var("b", primed=True)))
>>> sorted(v.name for v in variables_of(f))
['a', 'b']
"""
from __future__ import annotations

from dataclasses import FrozenInstanceError, dataclass
from typing import Callable, Iterator, Union

__all__ = [
    "Node", "Formula", "Term",
    "Const", "Var", "Not", "And", "Or", "Xor", "Implies", "Iff",
    "Compare", "Num", "Arith", "Temporal",
    "TRUE", "FALSE", "conj", "disj", "neg", "top_conjuncts",
    "children", "postorder", "fold", "variables_of", "prime",
    "has_primed", "is_term", "COMPARE_OPS", "ARITH_OPS",
]

COMPARE_OPS = ("=", "!=", "<", "<=", ">", ">=")
ARITH_OPS = ("+", "-")


class Node:
    """Base of all syntax nodes: immutable, its hash computed once and cached."""

    __slots__ = ()

    def __hash__(self) -> int:  # pragma: no cover - overridden per class
        raise NotImplementedError

    # A frozen dataclass's refusals, with its messages.
    def __setattr__(self, name, value):
        raise FrozenInstanceError(f"cannot assign to field {name!r}")

    def __delattr__(self, name):
        raise FrozenInstanceError(f"cannot delete field {name!r}")

    def __repr__(self) -> str:
        fields = ", ".join(f"{f}={getattr(self, f)!r}" for f in self.__dataclass_fields__)
        return f"{self.__class__.__qualname__}({fields})"


def _node(cls):
    """A syntax node class: a dataclass (its fields for ``dataclasses.fields``,
    ``replace`` and ``match``) whose methods are written here, not generated:
    ``__init__`` (one of the ``_init_*`` below), ``__setattr__`` and
    ``__delattr__`` (:class:`Node`'s, refusing as a frozen dataclass's do),
    ``__eq__`` and ``__hash__`` (:func:`_cached_hash`) and ``__repr__``
    (:class:`Node`'s, the same text as a dataclass's).  A dataclass's
    generated methods are compiled each time the module is imported (a
    third of a millisecond a class), a cost every gr1kit process would pay
    at start-up; these are compiled once, into the module's bytecode file."""
    return dataclass(init=False, eq=False, repr=False)(cls)


_set = object.__setattr__


def _init_value(self, value):
    _set(self, "value", value)


def _init_args(self, args):
    _set(self, "args", args)


def _init_binary(self, left, right):
    _set(self, "left", left)
    _set(self, "right", right)


def _init_op_binary(self, op, left, right):
    _set(self, "op", op)
    _set(self, "left", left)
    _set(self, "right", right)


def _cached_hash(cls):
    """Give a frozen dataclass a hash computed once per instance, and an
    equality that compares field by field; neither recurses, so a formula
    of any depth (a slugs file's chain of a thousand ``|``) hashes and
    compares."""
    fields = tuple(cls.__dataclass_fields__)
    cls._hash_key = staticmethod(
        lambda node: (cls.__name__,) + tuple(getattr(node, f) for f in fields))

    def __hash__(self):
        h = self.__dict__.get("_h")
        if h is None:
            _hash_below(self)
            h = _hash_one(self)
        return h

    def __eq__(self, other):
        if self is other:
            return True
        if other.__class__ is not self.__class__:
            return NotImplemented
        return _equal(self, other)

    cls.__hash__ = __hash__
    cls.__eq__ = __eq__
    return cls


def _hash_one(node) -> int:
    """Hash ``node`` and cache it, its children's hashes being cached."""
    h = hash(node._hash_key(node))
    object.__setattr__(node, "_h", h)
    return h


def _hash_below(root) -> None:
    """Hash, leaves first, every node below ``root`` without a cached hash,
    so that hashing ``root`` looks one level down only."""
    stack = [(k, False) for k in children(root) if "_h" not in k.__dict__]
    while stack:
        node, ready = stack.pop()
        if ready:
            if "_h" not in node.__dict__:
                _hash_one(node)
            continue
        stack.append((node, True))
        stack.extend([(k, False) for k in children(node) if "_h" not in k.__dict__])


def _equal(a, b) -> bool:
    """Structural equality of two nodes of the same class, iteratively."""
    stack = [(a, b)]
    while stack:
        x, y = stack.pop()
        if x is y:
            continue
        if isinstance(x, Node) or isinstance(y, Node):
            if x.__class__ is not y.__class__:
                return False
            hx, hy = x.__dict__.get("_h"), y.__dict__.get("_h")
            if hx is not None and hy is not None and hx != hy:
                return False
            stack.extend((getattr(x, f), getattr(y, f)) for f in x.__dataclass_fields__)
        elif isinstance(x, tuple) and isinstance(y, tuple):
            if len(x) != len(y):
                return False
            stack.extend(zip(x, y))
        elif x != y:
            return False
    return True


@_cached_hash
@_node
class Const(Node):
    """The constant ``true`` or ``false``."""

    value: bool

    __init__ = _init_value


@_cached_hash
@_node
class Var(Node):
    """A variable, Boolean (as a formula) or integer (as a term).

    ``primed`` means its value in the next step (``x'``).
    """

    name: str
    primed: bool = False

    def __init__(self, name, primed=False):
        _set(self, "name", name)
        _set(self, "primed", primed)


@_cached_hash
@_node
class Not(Node):
    """Negation of a formula."""

    arg: "Formula"

    def __init__(self, arg):
        _set(self, "arg", arg)


@_cached_hash
@_node
class And(Node):
    """Conjunction of two or more formulas (flattened by :func:`conj`)."""

    args: tuple

    __init__ = _init_args


@_cached_hash
@_node
class Or(Node):
    """Disjunction of two or more formulas (flattened by :func:`disj`)."""

    args: tuple

    __init__ = _init_args


@_cached_hash
@_node
class Xor(Node):
    """Exclusive or of two formulas."""

    left: "Formula"
    right: "Formula"

    __init__ = _init_binary


@_cached_hash
@_node
class Implies(Node):
    """``left -> right``."""

    left: "Formula"
    right: "Formula"

    __init__ = _init_binary


@_cached_hash
@_node
class Iff(Node):
    """``left <-> right``."""

    left: "Formula"
    right: "Formula"

    __init__ = _init_binary


@_cached_hash
@_node
class Compare(Node):
    """Integer comparison ``left op right``; ``op`` in :data:`COMPARE_OPS`."""

    op: str
    left: "Term"
    right: "Term"

    __init__ = _init_op_binary


@_cached_hash
@_node
class Num(Node):
    """An integer constant (a term)."""

    value: int

    __init__ = _init_value


@_cached_hash
@_node
class Arith(Node):
    """``left + right`` or ``left - right`` (a term)."""

    op: str
    left: "Term"
    right: "Term"

    __init__ = _init_op_binary


@_cached_hash
@_node
class Temporal(Node):
    """``G f``, ``F f``, ``f U g``, ``f W g``: outside the state fragment.

    Only produced by the parser so that fragment checks can reject it with
    a precise message.
    """

    op: str
    args: tuple

    def __init__(self, op, args):
        _set(self, "op", op)
        _set(self, "args", args)


Formula = Union[Const, Var, Not, And, Or, Xor, Implies, Iff, Compare, Temporal]

# What a node's hash is made of, its children's cached hashes read directly
# (``_hash_below`` has made them): a tuple of nodes hashes as the tuple of
# their hashes, so these are the hashes ``_cached_hash``'s generic key
# gives, without a call of each child's ``__hash__`` (a third sooner).
Const._hash_key = staticmethod(lambda n: ("Const", n.value))
Num._hash_key = staticmethod(lambda n: ("Num", n.value))
Var._hash_key = staticmethod(lambda n: ("Var", n.name, n.primed))
Not._hash_key = staticmethod(lambda n: ("Not", n.arg._h))
for _cls in (And, Or):
    _cls._hash_key = staticmethod(lambda n, _name=_cls.__name__:
                                  (_name, tuple([a._h for a in n.args])))
for _cls in (Xor, Implies, Iff):
    _cls._hash_key = staticmethod(lambda n, _name=_cls.__name__:
                                  (_name, n.left._h, n.right._h))
for _cls in (Compare, Arith):
    _cls._hash_key = staticmethod(lambda n, _name=_cls.__name__:
                                  (_name, n.op, n.left._h, n.right._h))
Temporal._hash_key = staticmethod(lambda n: ("Temporal", n.op, tuple([a._h for a in n.args])))
del _cls

Term = Union[Num, Var, Arith]

TRUE = Const(True)
FALSE = Const(False)


def conj(*args: Formula) -> Formula:
    """Conjunction of ``args``, flattened; ``true`` when empty.

    Guaranteed: no :class:`And` child of the result is an :class:`And`.
    """
    flat = []
    for a in args:
        if isinstance(a, And):
            flat.extend(a.args)
        else:
            flat.append(a)
    if not flat:
        return TRUE
    if len(flat) == 1:
        return flat[0]
    return And(tuple(flat))


def top_conjuncts(formula: Formula) -> list:
    """The top-level conjuncts of ``formula``, left to right (nested
    :class:`And` nodes opened, as slugsin's binary ``&`` builds them);
    ``[formula]`` when it is not a conjunction.

    Examples
    --------
    >>> a, b, c = Var("a"), Var("b"), Var("c")
    >>> top_conjuncts(And((a, And((b, c))))) == [a, b, c]
    True
    """
    out, stack = [], [formula]
    while stack:
        f = stack.pop()
        if isinstance(f, And):
            stack.extend(reversed(f.args))
        else:
            out.append(f)
    return out


def disj(*args: Formula) -> Formula:
    """Disjunction of ``args``, flattened; ``false`` when empty."""
    flat = []
    for a in args:
        if isinstance(a, Or):
            flat.extend(a.args)
        else:
            flat.append(a)
    if not flat:
        return FALSE
    if len(flat) == 1:
        return flat[0]
    return Or(tuple(flat))


def neg(f: Formula) -> Formula:
    """Negation of ``f`` (no double negation, constants folded)."""
    if isinstance(f, Not):
        return f.arg
    if isinstance(f, Const):
        return Const(not f.value)
    return Not(f)


def children(node: Node) -> tuple:
    """The direct subterms of ``node``, in order."""
    if isinstance(node, (Const, Var, Num)):
        return ()
    if isinstance(node, Not):
        return (node.arg,)
    if isinstance(node, (And, Or, Temporal)):
        return node.args
    return (node.left, node.right)


def is_term(node: Node) -> bool:
    """True for integer-valued nodes (:class:`Num`, :class:`Arith`)."""
    return isinstance(node, (Num, Arith))


def postorder(root: Node) -> Iterator[Node]:
    """Yield each distinct node (by identity) of ``root`` after its children.

    Iterative, so depth is unbounded; a shared node is yielded once.
    """
    seen = set()
    stack = [(root, False)]
    while stack:
        node, expanded = stack.pop()
        key = id(node)
        if expanded:
            yield node
            continue
        if key in seen:
            continue
        seen.add(key)
        stack.append((node, True))
        kids = children(node)
        for kid in reversed(kids):
            if id(kid) not in seen:
                stack.append((kid, False))


def fold(root: Node, combine: Callable[[Node, list], object],
         memo: dict | None = None) -> object:
    """Evaluate ``root`` bottom-up: ``combine(node, [values of children])``.

    ``memo`` (id(node) -> value) may be shared between calls over formulas
    that share subterms; the caller must keep those formulas alive.
    """
    if memo is None:
        memo = {}
    # postorder's walk, inlined: each node's children listed once (those of
    # the commonest nodes read directly, without children()), a node in
    # ``memo`` (combined, here or in an earlier call) not walked again.
    # A node is never met again while its own children are being walked
    # (it would be below itself), so ``memo`` is the only mark needed.
    stack = [(root, None)]
    pop, push = stack.pop, stack.append
    while stack:
        node, kids = pop()
        if kids is not None:
            memo[id(node)] = combine(node, [memo[id(k)] for k in kids])
            continue
        if id(node) in memo:
            continue
        cls = node.__class__
        if cls is And or cls is Or:
            kids = node.args
        elif cls is Not:
            kids = (node.arg,)
        else:
            kids = children(node)
        push((node, kids))
        for k in reversed(kids):
            if id(k) not in memo:
                push((k, None))
    return memo[id(root)]


def variables_of(root: Node) -> set:
    """The set of :class:`Var` nodes (with their primes) occurring in ``root``."""
    return {n for n in postorder(root) if isinstance(n, Var)}


def has_primed(root: Node) -> bool:
    """True if some variable of ``root`` is primed."""
    return any(isinstance(n, Var) and n.primed for n in postorder(root))


def prime(root: Node) -> Node:
    """``X(root)``: every variable primed.

    Raises
    ------
    ValueError
        If a variable is primed already (``X(x')`` is outside GR(1)).
    """

    def combine(node, kids):
        if isinstance(node, Var):
            if node.primed:
                raise ValueError(f"next applied to primed variable {node.name}'")
            return Var(node.name, True)
        if isinstance(node, (Const, Num)):
            return node
        return _rebuild(node, kids)

    return fold(root, combine)


def _rebuild(node: Node, kids: list) -> Node:
    if isinstance(node, Not):
        return Not(kids[0])
    if isinstance(node, And):
        return And(tuple(kids))
    if isinstance(node, Or):
        return Or(tuple(kids))
    if isinstance(node, Temporal):
        return Temporal(node.op, tuple(kids))
    if isinstance(node, (Compare, Arith)):
        return type(node)(node.op, kids[0], kids[1])
    return type(node)(kids[0], kids[1])
