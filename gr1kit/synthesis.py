"""The pipeline: a GR(1) specification to a verified controller, in one call.

:func:`synthesize` decides realizability on BDDs (:mod:`gr1kit.symbolic`),
extracts the strategy, enumerates it as an explicit automaton where it
fits, builds a certificate where it does not (or when asked), and checks
what it produced with z3 (:mod:`gr1kit.check`, which never sees the BDDs:
only the specification and the documents).  Its result is one frozen
:class:`SynthesisResult`.  ``gr1kit check``, the benchmark driver and the
explorer (:mod:`gr1kit.run`) all call it.

The phases, in order, are :data:`PHASES`; an :class:`Observer` hears of
each as it starts and of each document as soon as it exists, so that a
caller can write files or report progress while the rest goes on.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

from .logic.semantics import resolve_semantics
from .logic.spec import GR1Spec

__all__ = ["SynthesisOptions", "SynthesisResult", "Verification", "Observer", "PHASES",
           "UNTIL", "synthesize"]

#: The phases of :func:`synthesize`, in order (``load`` is the caller's).
PHASES = ("load", "encode", "fixpoint", "strategy", "explicit", "certificate", "verify")

#: Where :func:`synthesize` may stop (``SynthesisOptions.until``).
UNTIL = ("fixpoint", "strategy", "explicit", "verify")


@dataclass(frozen=True)
class SynthesisOptions:
    """What :func:`synthesize` does, and how.

    Parameters
    ----------
    semantics : {"standard", "robotics"}, optional
        The initial-condition semantics; default the specification's
        (``GR1Spec.semantics``), else ``standard``.
    backend : {"auto", "cudd", "autoref"}
        The BDD package.
    jobs : int, optional
        Processes for the fixpoint, the strategy relations, the
        certificate and its check (the solver's default: forked for large
        games only).
    parallel : {"orders", "goals"}, optional
        How a fixpoint in two processes divides its work (docs/solver.md).
    until : {"fixpoint", "strategy", "explicit", "verify"}
        The last phase to run: ``fixpoint`` decides realizability alone
        (keeping no iterates for a strategy, so nothing to verify);
        ``strategy`` stops at the symbolic strategy (every relation
        built), ``explicit`` after the explicit automaton (and the
        certificate, when asked for);
        ``verify`` (the default) goes on to check them.
    max_states : int
        Bound on the explicit automaton; beyond it the strategy stays
        symbolic and a certificate is verified instead.
    functions : {"auto", "small", "fast"}
        How a certificate's output functions are built (docs/verification.md).
    certificate : bool
        Build (and verify) a certificate even when the explicit automaton
        is complete.
    verify : bool
        Check every document produced with z3 (with ``until="verify"``).
    journal : str, optional
        Record the certificate's verification goal by goal in this file
        (``gr1kit verify --journal`` goes on from it).
    progress : callable, optional
        Called with a short message as the phases go on.
    """

    semantics: str | None = None
    backend: str = "auto"
    jobs: int | None = None
    parallel: str | None = None
    until: str = "verify"
    max_states: int = 100_000
    functions: str = "auto"
    certificate: bool = False
    verify: bool = True
    journal: str | None = None
    progress: Callable[[str], None] | None = None


@dataclass(frozen=True, eq=False)
class Verification:
    """The z3 checks of what :func:`synthesize` produced.

    Attributes
    ----------
    results : tuple of (str, CheckResult)
        ``("explicit", ...)`` for the explicit automaton and
        ``("certificate", ...)`` for the certificate, each checked.
    """

    results: tuple

    @property
    def ok(self) -> bool:
        """Whether every document checked passed."""
        return all(r.ok for _, r in self.results)

    @property
    def kind(self) -> str:
        """``explicit``, ``certificate`` or ``explicit and certificate``."""
        return " and ".join(k for k, _ in self.results)

    @property
    def summary(self) -> str:
        """One line per document, joined by ``; ``."""
        return "; ".join(r.summary() for _, r in self.results)

    def to_json(self) -> dict:
        return {"kind": self.kind, "ok": self.ok, "summary": self.summary}


@dataclass(frozen=True, eq=False)
class SynthesisResult:
    """What :func:`synthesize` found.

    Attributes
    ----------
    spec : GR1Spec
    semantics : str
    realizable : bool
    env_vacuous : bool
        The environment assumptions cannot be met: realizable only vacuously.
    solution : gr1kit.symbolic.Solution
        The game and its winning set ``Z`` (``solution.winning``).
    strategy : gr1kit.symbolic.SymbolicStrategy or None
        None when unrealizable or ``until="fixpoint"``.
    explicit : gr1kit.symbolic.ExplicitStrategy or None
        The explicit automaton attempt (``explicit.complete`` says whether
        it fitted in ``max_states``).
    certificate : dict or None
        The ``gr1kit-certificate`` document, when one was built.
    certificate_functions : dict or None
        With a certificate: how many goals' output functions were built
        each way (``{"small": n, "fast": m}``).
    verification : Verification or None
        None when nothing was verified (``verify=False``, unrealizable, or
        ``until`` before ``verify``).
    seconds : dict
        Phase -> wall seconds (the solver's own phases: ``encode``,
        ``fixpoint``, ``initial``, ``gather``; then ``strategy``,
        ``explicit``, ``certificate``, ``verify``).
    iterations : dict
        The fixpoint's counts.
    bdd : dict
        The BDD manager's statistics at the end.
    """

    spec: GR1Spec
    semantics: str
    realizable: bool
    env_vacuous: bool
    solution: object
    strategy: object = None
    explicit: object = None
    certificate: dict | None = None
    certificate_functions: dict | None = None
    verification: Verification | None = None
    seconds: dict = field(default_factory=dict)
    iterations: dict = field(default_factory=dict)
    bdd: dict = field(default_factory=dict)

    @property
    def verified(self) -> bool | None:
        """True or False when checked, None when nothing was."""
        return None if self.verification is None else self.verification.ok

    @property
    def explicit_doc(self) -> dict | None:
        """The ``gr1kit-strategy`` document, when the automaton is complete."""
        e = self.explicit
        return e.doc if e is not None and e.complete else None


class Observer:
    """Hears of :func:`synthesize`'s progress; every method does nothing here.

    Subclass and override what you need.
    """

    def phase(self, name: str, seconds: dict) -> None:
        """Phase ``name`` (one of :data:`PHASES`) starts; ``seconds`` holds
        the phases done so far (a copy)."""

    def produced(self, kind: str, value) -> None:
        """A document exists: ``"symbolic_strategy"`` (a SymbolicStrategy),
        ``"explicit"`` (an ExplicitStrategy, complete or not) or
        ``"certificate"`` (the certificate document)."""


def synthesize(spec: GR1Spec, options: SynthesisOptions = SynthesisOptions(),
               observer: Observer | None = None, *, manager=None,
               memo=None) -> SynthesisResult:
    """Decide, extract, check: the whole pipeline on ``spec``.

    Parameters
    ----------
    spec : GR1Spec
        A validated specification (:func:`gr1kit.tasks.load_spec`).
    options : SynthesisOptions
    observer : Observer, optional
    manager : optional
        A BDD manager (:func:`gr1kit.symbolic.make_manager`) to solve in,
        kept by a caller that synthesizes many related specifications (the
        explorer, one per run): its variables, variable order and the BDDs
        of unchanged conjuncts are reused (``proofs/resynthesis.md``).
    memo : gr1kit.check.TruthMemo, optional
        What the z3 checker decided and built, kept across calls
        (:func:`gr1kit.check.verify_strategy`).

    Returns
    -------
    SynthesisResult
        Guarantees: when ``options.verify`` and the specification is
        realizable (and ``until="verify"``), every document produced
        (the complete explicit automaton, and the certificate whenever one
        was built, which it is when the automaton is not complete) was
        checked by z3, and ``verified`` says whether all passed.  The
        pipeline does not raise on a failed check: the caller decides.

    Raises
    ------
    ValueError
        An option outside its choices.
    BudgetExceeded, KeyboardInterrupt
        From the caller's budget; nothing is left running.

    Examples
    --------
    >>> from gr1kit.formats.structuredslugs import parse_structuredslugs
    >>> spec = parse_structuredslugs("[INPUT]\\na\\n[OUTPUT]\\nb\\n[SYS_TRANS]\\nb' <-> a'\\n")
    >>> r = synthesize(spec)
    >>> r.realizable, r.verified, r.verification.kind
    (True, True, 'explicit')
    """
    from .symbolic import SolveOptions, solve_gr1   # the rest when a phase needs it
    if options.until not in UNTIL:
        raise ValueError(f"unknown until {options.until!r}; choose one of {', '.join(UNTIL)}")
    obs = observer or Observer()
    semantics = resolve_semantics(options.semantics, spec.semantics)
    say = options.progress
    seconds = {}
    stop = UNTIL.index(options.until)
    obs.phase("encode", dict(seconds))
    backend = options.backend if manager is None or options.backend != "auto" \
        else manager.name
    sol = solve_gr1(spec, semantics, SolveOptions(backend=backend, jobs=options.jobs,
                                                  keep_layers=stop > 0,
                                                  parallel=options.parallel),
                    progress=say, encoded=lambda: obs.phase("fixpoint", dict(seconds)),
                    mgr=manager)
    seconds.update(sol.seconds)
    strat = explicit = cert = kinds = verification = None
    if sol.realizable and stop > 0:
        obs.phase("strategy", dict(seconds))
        t = time.perf_counter()
        from .symbolic import synthesize_strategy
        # Going on, each goal's relation is made when first needed (a small
        # game's explicit automaton needs none; its time counts as the
        # strategy's); stopping here, the symbolic strategy is the result.
        strat = synthesize_strategy(sol, jobs=options.jobs, progress=say,
                                    relations=stop == 1)
        seconds["strategy"] = time.perf_counter() - t
        obs.produced("symbolic_strategy", strat)
    if strat is not None and stop > 1:
        obs.phase("explicit", dict(seconds))
        t = time.perf_counter()
        from .symbolic import extract_explicit
        built = strat.relation_seconds
        explicit = extract_explicit(strat, options.max_states, progress=say)
        seconds["explicit"] = time.perf_counter() - t - (strat.relation_seconds - built)
        obs.produced("explicit", explicit)
        checking = options.verify and stop > 2
        if options.certificate or (checking and not explicit.complete):
            obs.phase("certificate", dict(seconds))
            t = time.perf_counter()
            from .symbolic import certificate, function_kind
            built = strat.relation_seconds
            cert = certificate(strat, jobs=options.jobs, progress=say,
                               functions=options.functions)
            seconds["certificate"] = time.perf_counter() - t - (strat.relation_seconds - built)
            made = [function_kind(strat, j, options.functions)
                    for j in range(len(strat.relations))]
            kinds = {k: made.count(k) for k in ("small", "fast")}
            obs.produced("certificate", cert)
        if checking:
            obs.phase("verify", dict(seconds))
            t = time.perf_counter()
            verification = _verify(spec, semantics, explicit, cert, options, memo)
            seconds["verify"] = time.perf_counter() - t
    if strat is not None:
        seconds["strategy"] += strat.relation_seconds
    return SynthesisResult(spec=spec, semantics=semantics, realizable=sol.realizable,
                           env_vacuous=sol.env_vacuous, solution=sol, strategy=strat,
                           explicit=explicit, certificate=cert, certificate_functions=kinds,
                           verification=verification,
                           seconds=seconds, iterations=dict(sol.iterations),
                           bdd=sol.game.mgr.statistics())


def _verify(spec, semantics, explicit, cert, options, memo) -> Verification:
    from .check import verify_certificate, verify_strategy
    results = []
    if explicit is not None and explicit.complete:
        results.append(("explicit", verify_strategy(spec, explicit.doc, semantics,
                                                    progress=options.progress, memo=memo)))
    if cert is not None:
        results.append(("certificate", verify_certificate(
            spec, cert, semantics, jobs=options.jobs, progress=options.progress,
            journal=options.journal)))
    return Verification(tuple(results))
