"""Frozen results of the checker: :class:`CheckResult`, :class:`Failure`.

A failure names its obligation (one of :data:`OBLIGATIONS`), shows the
states involved as valuations, the env input, a lasso for liveness, and
the conjuncts involved with their ids and sources, so that a person can
read what went wrong without the strategy file at hand.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import VerificationFailed
from ..logic.printer import to_text

__all__ = ["OBLIGATIONS", "StateView", "ConjunctRef", "Lasso", "Failure",
           "CheckResult", "ExtraObligations", "conjunct_ref"]

#: The obligations, in the order they are reported (see proofs/README.md).
OBLIGATIONS = ("initial", "safety", "completeness", "liveness", "well-formed")


@dataclass(frozen=True)
class StateView:
    """A state of a strategy, for messages: id, goal, valuation."""

    id: object
    goal: int | None
    valuation: tuple  # ((name, value), ...) in declaration order

    def describe(self) -> str:
        vals = ", ".join(f"{n}={_show(v)}" for n, v in self.valuation)
        head = f"state {self.id}" if self.id is not None else "state"
        if self.goal is not None:
            head += f" (goal {self.goal})"
        return f"{head}: {vals}"

    def to_json(self) -> dict:
        return {"id": self.id, "goal": self.goal, "valuation": dict(self.valuation)}


@dataclass(frozen=True)
class ConjunctRef:
    """A conjunct of the specification, by id, with where it came from."""

    id: str
    where: str
    text: str

    def describe(self) -> str:
        return f"{self.id} ({self.where}): {self.text}"

    def to_json(self) -> dict:
        return {"id": self.id, "source": self.where, "text": self.text}


def conjunct_ref(conj) -> ConjunctRef:
    """The :class:`ConjunctRef` of a :class:`~gr1kit.logic.spec.Conjunct`."""
    src = conj.source
    text = src.text if src.text else None
    if text is None:
        try:
            text = to_text(conj.formula)
        except Exception:  # pragma: no cover - printer covers every node
            text = repr(conj.formula)
    if len(text) > 200:
        text = text[:197] + "..."
    return ConjunctRef(conj.id, src.where(), text)


@dataclass(frozen=True)
class Lasso:
    """A run ``stem`` then ``cycle`` repeated forever (state views)."""

    stem: tuple
    cycle: tuple

    def describe(self) -> str:
        lines = ["  stem:"] + [f"    {s.describe()}" for s in self.stem]
        lines += ["  cycle (repeats forever):"] + [f"    {s.describe()}" for s in self.cycle]
        return "\n".join(lines)

    def to_json(self) -> dict:
        return {"stem": [s.to_json() for s in self.stem],
                "cycle": [s.to_json() for s in self.cycle]}


@dataclass(frozen=True)
class Failure:
    """One violated obligation.

    Attributes
    ----------
    obligation : str
        One of :data:`OBLIGATIONS`.
    message : str
        One line: what is violated.
    states : tuple of StateView
        The state(s) involved (for a transition: source, then target).
    input : tuple or None
        The env input ``((name, value), ...)`` involved, if any.
    lasso : Lasso or None
        For liveness: a run of the strategy violating the specification.
    conjuncts : tuple of ConjunctRef
        The conjuncts involved (violated, or relied on).
    """

    obligation: str
    message: str
    states: tuple = ()
    input: tuple | None = None
    lasso: Lasso | None = None
    conjuncts: tuple = ()

    def describe(self) -> str:
        """A few lines a person can read."""
        lines = [f"[{self.obligation}] {self.message}"]
        for s in self.states:
            lines.append(f"  {s.describe()}")
        if self.input is not None:
            vals = ", ".join(f"{n}'={_show(v)}" for n, v in self.input)
            lines.append(f"  env input: {vals if vals else '(no env variables)'}")
        if self.lasso is not None:
            lines.append(self.lasso.describe())
        for c in self.conjuncts:
            lines.append(f"  conjunct {c.describe()}")
        return "\n".join(lines)

    def to_json(self) -> dict:
        return {"obligation": self.obligation, "message": self.message,
                "states": [s.to_json() for s in self.states],
                "input": dict(self.input) if self.input is not None else None,
                "lasso": self.lasso.to_json() if self.lasso is not None else None,
                "conjuncts": [c.to_json() for c in self.conjuncts]}


@dataclass(frozen=True)
class CheckResult:
    """The verdict of a check.

    Attributes
    ----------
    ok : bool
        True iff no obligation failed.
    kind : str
        ``"strategy"`` (explicit) or ``"certificate"``.
    semantics : str
        ``"standard"`` or ``"robotics"``.
    failures : tuple of Failure
        Empty iff ``ok``; at most a bounded number per obligation.
    omitted : int
        Failures found but not listed (over the per-obligation bound).
    checked : tuple of str
        The obligations that were checked.
    stats : tuple of (str, int)
        Sizes: states, reachable states, transitions, z3 queries, ...
    timings : tuple of (str, float)
        Seconds per phase (wall time).
    z3_seconds : tuple of (str, float)
        Seconds z3 spent per obligation, summed over queries (and over
        processes when goals were checked in parallel).
    journal : dict or None
        Certificates checked with a journal: its ``path``, the goals an
        earlier run verified (``goals_from_journal``, not checked again;
        the counts and seconds above are this run's) and the goals this run
        verified and recorded (``goals_recorded``).
    """

    ok: bool
    kind: str
    semantics: str
    failures: tuple = ()
    omitted: int = 0
    checked: tuple = ()
    stats: tuple = ()
    timings: tuple = ()
    z3_seconds: tuple = ()
    journal: dict | None = None

    @property
    def seconds(self) -> float:
        """Total time of the check."""
        return sum(t for _, t in self.timings)

    def summary(self) -> str:
        """One line: verdict and size."""
        st = dict(self.stats)
        size = ", ".join(_counted(v, k) for k, v in st.items())
        if self.ok:
            reused = ""
            if self.journal and self.journal["goals_from_journal"]:
                reused = (f"; {len(self.journal['goals_from_journal'])} of the goals were"
                          f" verified by an earlier run (journal {self.journal['path']})")
            return (f"verified ({self.kind}, {self.semantics}): "
                    f"{' '.join(self.checked)}; {size}; {self.seconds:.2f} s{reused}")
        by = {}
        for f in self.failures:
            by[f.obligation] = by.get(f.obligation, 0) + 1
        what = ", ".join(f"{n} {k}" for k, n in by.items())
        more = f" (+{self.omitted} more)" if self.omitted else ""
        return f"FAILED verification ({self.kind}, {self.semantics}): {what}{more}"

    def describe(self) -> str:
        """The summary and every listed failure."""
        return "\n".join([self.summary()] + [f.describe() for f in self.failures])

    def raise_if_failed(self) -> "CheckResult":
        """Return ``self`` if ok, else raise :class:`VerificationFailed`.

        Raises
        ------
        VerificationFailed
            Exit code 4: the message is the summary and the first failure.
        """
        if not self.ok:
            first = self.failures[0].describe().replace("\n", "; ") if self.failures else ""
            raise VerificationFailed(f"{self.summary()}: {first}")
        return self

    def to_json(self) -> dict:
        return {"ok": self.ok, "kind": self.kind, "semantics": self.semantics,
                "checked": list(self.checked), "stats": dict(self.stats),
                "timings": dict(self.timings), "z3_seconds": dict(self.z3_seconds),
                "omitted": self.omitted,
                "failures": [f.to_json() for f in self.failures]} \
            | ({"journal": self.journal} if self.journal is not None else {})


@dataclass(frozen=True)
class ExtraObligations:
    """Obligations beyond the specification's, for re-synthesis.

    Attributes
    ----------
    initial : tuple of dict
        Valuations (every variable) each of which must be the valuation of
        an initial state of the strategy (whatever the spec's init says);
        runs from them are checked like all others.
    goal_order : tuple of int or None
        Strategy goal ``k`` means sys liveness ``goal_order[k]`` (a
        permutation of ``range(len(sys_liveness))``); None is the identity.
        Only the goal-counter check depends on it.
    """

    initial: tuple = ()
    goal_order: tuple | None = None


def _show(v) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    return str(v)


def _counted(n, noun: str) -> str:
    """``"1 z3 query"``, ``"2 z3 queries"``: a statistic, its plural name
    made singular for one.

    >>> _counted(1, "z3 queries"), _counted(1, "jobs"), _counted(3, "states")
    ('1 z3 query', '1 job', '3 states')
    """
    if n == 1:
        if noun.endswith("ies"):
            noun = noun[:-3] + "y"
        elif noun.endswith("s"):
            noun = noun[:-1]
    return f"{n} {noun}"
