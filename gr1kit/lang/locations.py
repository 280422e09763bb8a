"""Region encodings: one-hot propositions or one bounded integer.

The robot is in exactly one *location* (a region of the map, or a piece of
one after an overlay).  :class:`OneHot` gives each location a Boolean
system variable and adds mutual exclusion; :class:`IntegerEncoding` gives
one integer ``region`` in ``0..n-1`` (what LTLMoP's bit encoding
amounts to, without invalid codes).  Both answer the same questions --
"is the robot in location l (now / next)?", "does it stay?", "exactly one
location" -- so the rest of the compiler is the same for both, and a
specification is realizable under one iff it is under the other.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..logic.ast import (Compare, Iff, Implies, Num, TRUE, Var, conj, disj, neg)
from ..logic.spec import Variable

__all__ = ["OneHot", "IntegerEncoding", "make_encoding", "ENCODINGS"]

ENCODINGS = ("onehot", "int")


@dataclass(frozen=True)
class OneHot:
    """One Boolean system variable per location, mutually exclusive."""

    locations: tuple
    name: str = "onehot"

    def variables(self) -> tuple:
        return tuple(Variable(l, "sys") for l in self.locations)

    def at(self, loc: str, primed: bool = False):
        """The formula "the robot is in ``loc``" (next step when ``primed``)."""
        return Var(loc, primed)

    def stay(self):
        """The robot's location does not change."""
        return conj(*[Iff(Var(l, True), Var(l)) for l in self.locations])

    def exactly_one(self, primed: bool = False):
        """Exactly one location holds (TRUE for the integer encoding)."""
        vs = [Var(l, primed) for l in self.locations]
        if len(vs) <= 1:
            return conj(*vs)
        excl = [Implies(v, conj(*[neg(w) for w in vs if w is not v])) for v in vs]
        return conj(disj(*vs), *excl)


@dataclass(frozen=True)
class IntegerEncoding:
    """One integer system variable ``var`` in ``0..n-1``; location i is ``var = i``."""

    locations: tuple
    var: str = "region"
    name: str = "int"

    def variables(self) -> tuple:
        return (Variable(self.var, "sys", 0, max(len(self.locations) - 1, 0)),)

    def index(self, loc: str) -> int:
        return self.locations.index(loc)

    def at(self, loc: str, primed: bool = False):
        return Compare("=", Var(self.var, primed), Num(self.index(loc)))

    def stay(self):
        return Compare("=", Var(self.var, True), Var(self.var))

    def exactly_one(self, primed: bool = False):
        return TRUE


def make_encoding(kind: str, locations, taken=()):
    """The encoding ``kind`` (one of :data:`ENCODINGS`) of ``locations``.

    ``taken`` are names the integer variable must avoid.

    Raises
    ------
    ValueError
        Unknown ``kind`` (the message lists the valid ones).
    """
    locations = tuple(locations)
    if kind == "onehot":
        return OneHot(locations)
    if kind == "int":
        var = "region"
        while var in taken or var in locations:
            var += "_"
        return IntegerEncoding(locations, var)
    raise ValueError(f"unknown region encoding {kind!r}; expected one of {', '.join(ENCODINGS)}")
