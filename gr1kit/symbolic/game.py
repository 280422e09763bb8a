"""A :class:`GR1Spec` as BDDs: bits, primes, the six parts, type constraints.

Variable order: each bit is followed by its primed copy (``b``, ``b'``),
variables in declaration order; CUDD's dynamic reordering (sifting) then
moves them, each pair ``b``, ``b'`` as one group (``group_pairs``, on by
default: a bit and its primed copy are used together, so sifting them
apart only costs).  Integers use the ``offset`` bit layout of
:mod:`gr1kit.logic.bitblast`; their range constraint joins env init and env
safety (both copies) for env variables and sys init and sys safety for sys
variables, so out-of-range patterns are never reachable.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ..logic.ast import And, Const, Iff, Implies, Not, Or, Var, Xor, fold, postorder
from ..logic.bitblast import IntLayout, blast_formula, range_constraint
from ..logic.spec import GR1Spec, PARTS
from .backend import Manager, make_manager

__all__ = ["Game", "encode_spec", "formula_to_bdd", "declare_in_order"]


@dataclass(frozen=True, eq=False)
class Game:
    """The symbolic game of a specification.

    Attributes
    ----------
    spec : GR1Spec
    mgr : Manager
    env_bits, sys_bits : tuple of str
        Unprimed bit names; the primed copy of ``b`` is ``b + "'"``.
    env_init, sys_init, env_trans, sys_trans : BDD
        Conjunctions of the parts (with type constraints).
    env_live, sys_live : tuple of BDD
        Liveness goals; ``(true,)`` when the part is empty (as slugs).
    conjunct_bdds : dict
        Conjunct id -> its BDD (for cores and explanations).
    """

    spec: GR1Spec
    mgr: Manager
    layout: IntLayout
    env_bits: tuple
    sys_bits: tuple
    env_init: object
    sys_init: object
    env_trans: object
    sys_trans: object
    env_live: tuple
    sys_live: tuple
    env_type: object
    sys_type: object
    conjunct_bdds: dict = field(default_factory=dict)

    @property
    def bdd(self):
        return self.mgr.bdd

    @property
    def x(self) -> tuple:
        return self.env_bits

    @property
    def y(self) -> tuple:
        return self.sys_bits

    @property
    def xp(self) -> tuple:
        return self._cached("_xp", lambda: tuple(b + "'" for b in self.env_bits))

    @property
    def yp(self) -> tuple:
        # Cached: the fixpoint asks for it on every Cpre.
        return self._cached("_yp", lambda: tuple(b + "'" for b in self.sys_bits))

    @property
    def yp_free(self) -> tuple:
        """The primed sys bits ``sys_trans`` does not read (``Cpre`` may
        quantify them from its target before the relational product)."""
        return self._yp_split[0]

    @property
    def yp_bound(self) -> tuple:
        """The primed sys bits ``sys_trans`` reads."""
        return self._yp_split[1]

    @property
    def cpre_parts(self) -> tuple:
        """``(yp_free, the primed sys bits quantified with sys_trans,
        ~env_trans, xp)``: what every ``Cpre`` reads, found once (a small
        game's fixpoint makes thousands: grid_int_border_16, 4728)."""
        parts = self.__dict__.get("_cpre")
        if parts is None:
            parts = (self.yp_free, self.yp_bound if self.yp_free else self.yp,
                     ~self.env_trans, self.xp)
            object.__setattr__(self, "_cpre", parts)
        return parts

    @property
    def _yp_split(self) -> tuple:
        def make():
            read = self.sys_trans.support
            return (tuple(b for b in self.yp if b not in read),
                    tuple(b for b in self.yp if b in read))
        return self._cached("_yps", make)

    def _cached(self, key, make):
        d = self.__dict__.get(key)
        if d is None:
            d = make()
            object.__setattr__(self, key, d)
        return d

    def prime(self, u):
        """``u`` over current bits (only), moved to the primed bits."""
        d = self.__dict__   # the maps read directly: the fixpoint primes every iterate
        if "_tc" in d and "_tp" in d:
            return self.mgr.swap(u, d["_tp"], d["_tc"])
        return self.mgr.swap(u, self._to_primed, self._to_current)

    def unprime(self, u):
        """``u`` over primed bits (only), moved to the current bits."""
        return self.mgr.swap(u, self._to_current, self._to_primed)

    @property
    def _to_primed(self) -> dict:
        return self._cached("_tp", lambda: {b: b + "'" for b in self.env_bits + self.sys_bits})

    @property
    def _to_current(self) -> dict:
        return self._cached("_tc", lambda: {b + "'": b for b in self.env_bits + self.sys_bits})


def _bits_of(formula, layout: IntLayout) -> tuple:
    """What a formula's BDD depends on besides the formula: the bits of the
    integer variables it reads (their widths and offsets)."""
    if not layout.ints:     # booleans only: nothing to look for
        return (layout.raw,)
    ints = sorted({n.name for n in postorder(formula) if isinstance(n, Var)
                   and n.name in layout.ints})
    return (layout.raw,) + tuple((name, layout.ints[name].lo, layout.ints[name].hi)
                                 for name in ints)


def formula_to_bdd(mgr: Manager, formula, layout: IntLayout, tick=None):
    """The BDD of ``formula`` (integers bit-blasted per ``layout``);
    ``tick()``, if given, is called where the reordering budget is checked
    (after each conjunction and disjunction)."""
    bdd = mgr.bdd
    check = _checker(mgr, tick)
    f = blast_formula(formula, layout)

    def combine(node, kids):
        # The commonest nodes first, by their exact class; any other node
        # (or a subclass) goes through the isinstance tests below.
        cls = node.__class__
        if cls is And and len(kids) == 2:
            u = kids[0] & kids[1]
            check()
            return u
        if cls is Not:
            return ~kids[0]
        if cls is Or and len(kids) == 2:
            u = kids[0] | kids[1]
            check()
            return u
        if isinstance(node, Const):
            return bdd.true if node.value else bdd.false
        if isinstance(node, Var):
            return bdd.var(node.name + ("'" if node.primed else ""))
        if isinstance(node, Not):
            return ~kids[0]
        if isinstance(node, And):
            u = kids[0]
            for k in kids[1:]:
                u = u & k
            check()
            return u
        if isinstance(node, Or):
            u = kids[0]
            for k in kids[1:]:
                u = u | k
            check()
            return u
        if isinstance(node, Xor):
            return bdd.apply("xor", kids[0], kids[1])
        if isinstance(node, Implies):
            return ~kids[0] | kids[1]
        if isinstance(node, Iff):
            return bdd.apply("equiv", kids[0], kids[1])
        raise TypeError(f"cannot encode {type(node).__name__} as a BDD")

    return fold(f, combine)


def _checker(mgr, tick):
    if tick is None:
        return mgr.check_reordering_budget

    def check():
        mgr.check_reordering_budget()
        tick()
    return check


def encode_spec(spec: GR1Spec, mgr: Manager | None = None, backend: str = "auto",
                reordering: bool = True, group_pairs: bool = True, tick=None,
                remember: bool | None = None) -> Game:
    """Build the :class:`Game` of ``spec`` (which must be validated).

    With ``group_pairs`` (CUDD only) each bit and its primed copy form a
    group that dynamic reordering moves as one block, so they stay
    adjacent.  ``tick()``, if given, is called every so often (where the
    reordering budget is checked); :func:`~gr1kit.symbolic.solver.solve_gr1`
    uses it to start a rival while the encoding runs.

    On a manager kept from an earlier game (the explorer keeps one for a
    run), bits already declared are reused, and so is the BDD of every
    conjunct whose formula and integer bit layout are the earlier game's:
    a BDD is a function of the two, so the game is the one a fresh
    encoding gives (``proofs/resynthesis.md``).  ``remember`` (default:
    whether ``mgr`` was given) says whether this game's conjuncts are
    recorded for a later game and looked up there: that hashes every
    formula, which on a manager that ends with this game (a one-off
    check, a rival) is pure cost, a fifth of a mid-size slugsin game's
    encoding.
    """
    if remember is None:
        remember = mgr is not None
    if mgr is None:
        mgr = make_manager(backend, reordering)
    bdd = mgr.bdd
    layout = IntLayout(spec.variables)
    env_bits, sys_bits = [], []
    # Bits a kept manager declared and grouped for an earlier game are
    # neither declared nor grouped again; bits only declared (in an order
    # of the caller's, :func:`declare_in_order`) are grouped here.
    grouped = mgr.grouped_bits
    for v in spec.variables:
        bits = [v.name] if v.is_bool else layout.bits(v.name)
        for b in bits:
            if b in grouped:
                continue
            bdd.declare(b, b + "'")
            if group_pairs and mgr.name == "cudd" \
                    and bdd.level_of_var(b + "'") == bdd.level_of_var(b) + 1:
                bdd.group({b: 2})
            grouped.add(b)
        (env_bits if v.owner == "env" else sys_bits).extend(bits)
    env_type, sys_type = bdd.true, bdd.true
    env_type_p, sys_type_p = bdd.true, bdd.true
    for v in spec.variables:
        if v.is_bool:
            continue
        c = formula_to_bdd(mgr, range_constraint(v.name, v.lo, v.hi), layout, tick)
        cp = formula_to_bdd(mgr, range_constraint(v.name, v.lo, v.hi, primed=True), layout,
                            tick)
        if v.owner == "env":
            env_type, env_type_p = env_type & c, env_type_p & cp
        else:
            sys_type, sys_type_p = sys_type & c, sys_type_p & cp
    conj_bdds = {}
    parts = {}
    known = mgr.formulas if remember else {}  # the BDDs of an earlier game here
    made = {}
    for part in PARTS:
        us = []
        for c in spec.part(part):
            # Remembered by formula and bits (equal formulas are one BDD),
            # else by the formula object.
            key = (c.formula, _bits_of(c.formula, layout)) if remember else id(c.formula)
            u = made.get(key)
            if u is None:
                u = known.get(key)
            if u is None:
                u = formula_to_bdd(mgr, c.formula, layout, tick)
            made[key] = u
            conj_bdds[c.id] = u
            us.append(u)
        parts[part] = us
    if remember:
        mgr.formulas = made

    check = _checker(mgr, tick)

    def conj_all(us, start):
        u = start
        for w in us:
            u = u & w
            check()
        return u

    return Game(
        spec=spec, mgr=mgr, layout=layout,
        env_bits=tuple(env_bits), sys_bits=tuple(sys_bits),
        env_init=conj_all(parts["env_init"], env_type),
        sys_init=conj_all(parts["sys_init"], sys_type),
        env_trans=conj_all(parts["env_safety"], env_type & env_type_p),
        sys_trans=conj_all(parts["sys_safety"], sys_type & sys_type_p),
        env_live=tuple(parts["env_liveness"]) or (bdd.true,),
        sys_live=tuple(parts["sys_liveness"]) or (bdd.true,),
        env_type=env_type, sys_type=sys_type,
        conjunct_bdds=conj_bdds,
    )


def declare_in_order(mgr: Manager, spec: GR1Spec, variables) -> None:
    """Declare the bits of ``spec``'s ``variables`` in ``mgr`` in that order.

    A variable's bits, each followed by its primed copy, in their own
    order; :func:`encode_spec` then declares them again (a no-op) and
    groups each bit with its primed copy.  The solver's rival declares
    them in reverse, so that encoding and sifting start from another order.
    """
    layout = IntLayout(spec.variables)
    for v in variables:
        for b in ([v.name] if v.is_bool else layout.bits(v.name)):
            mgr.bdd.declare(b, b + "'")
