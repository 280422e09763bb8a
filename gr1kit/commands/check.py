"""``gr1kit check FILE``: realizability, strategy, verification.

Exit codes: 0 realizable, 1 unrealizable, 2 bad input, 3 over budget,
4 a produced strategy failed independent verification.
"""
from __future__ import annotations

import json
import os
import sys
import time

from ..errors import BudgetExceeded, InputError, VerificationFailed
from ._common import (add_spec_arguments, add_timeout_argument, check_output_paths,
                      dumps_document, positive_int, progress_printer, warn, within_budget,
                      write_output)
from ._supervise import publish

__all__ = ["add_parser", "run"]


def add_parser(sub):
    p = sub.add_parser("check", help="decide realizability and extract a verified controller",
                       description="Decide whether FILE's GR(1) specification is realizable;"
                       " if it is, extract a strategy and verify it independently with z3.")
    add_spec_arguments(p)
    p.add_argument("--strategy", metavar="OUT.json",
                   help="write the explicit strategy (docs/formats/strategy.md)")
    p.add_argument("--symbolic-strategy", metavar="OUT.json",
                   help="write the symbolic strategy (docs/formats/symbolic-strategy.md)")
    p.add_argument("--certificate", metavar="OUT.json",
                   help="write the symbolic certificate (docs/formats/certificate.md)")
    p.add_argument("--dot", metavar="OUT.dot", help="write the explicit strategy as DOT")
    p.add_argument("--max-states", type=positive_int, default=100_000,
                   help="bound on the explicit automaton (default 100000)")
    # The choices are strategy.FUNCTION_KINDS, spelled out (no BDD import here).
    p.add_argument("--functions", choices=("auto", "small", "fast"), default="auto",
                   help="how the certificate's output functions are built: small (from the"
                        " whole strategy relation; smaller, slower to build), fast (from the"
                        " relation simplified against the invariant first) or auto (per goal,"
                        " small for small relations, else fast; the default)")
    p.add_argument("--journal", metavar="J", default=None,
                   help="with --certificate, when the certificate is verified: record each"
                        " goal verified in J, so that a check stopped in its verification"
                        " goes on with `gr1kit verify FILE OUT.json --journal J`")
    p.add_argument("--no-verify", action="store_true",
                   help="skip the independent z3 verification")
    p.add_argument("--realizability-only", action="store_true",
                   help="decide realizability and stop: no strategy, so nothing for z3 to"
                        " verify (the fixpoint then shares its goals between two processes on"
                        " a machine with two CPUs, docs/performance.md)")
    add_timeout_argument(p)
    p.add_argument("--jobs", type=positive_int, default=None, metavar="N",
                   help="processes for the fixpoint (at most 2; by default 2 on a machine"
                        " with two CPUs, but with --parallel goals only with"
                        " --realizability-only), the strategy relations, the certificate's"
                        " output functions and its verification (default: one per CPU for"
                        " large games, at most 4 for the relations and the functions)")
    p.add_argument("--parallel", choices=("orders", "goals"), default=None,
                   help="how a fixpoint in two processes divides the work: 'orders' races a"
                        " second process that encodes the game with the variables declared"
                        " in reverse, and the first to finish gives the result; 'goals'"
                        " shares the goals between the two.  Default: 'goals' with"
                        " --realizability-only, else 'orders'.  The result is the same")
    p.add_argument("--backend", choices=("auto", "cudd", "autoref"), default="auto",
                   help="BDD package (default: dd.cudd, else dd.autoref)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress on stderr")
    p.set_defaults(run=run)


def _progress(args):
    return progress_printer(args.quiet or args.json)


def run(args) -> int:
    report = {"file": args.file, "phase": "load"}
    seconds = {}
    say = _progress(args)
    # The report of a run stopped by its budget says how far it got: the
    # phase it was in and the phases done.
    try:
        return within_budget(args, lambda: _run(args, report, seconds, say), "load",
                             lambda: _over_budget(args, report, seconds))
    except BudgetExceeded as exc:
        if args.journal is None or report.get("phase") != "verify":
            raise
        raise BudgetExceeded(f"{exc}; the certificate is in {args.certificate} and the goals"
                             f" verified so far in the journal {args.journal}: `gr1kit verify"
                             f" {args.file} {args.certificate} --journal {args.journal}` goes"
                             " on from there") from None


def _over_budget(args, report, seconds) -> dict:
    """The JSON report of a run stopped by its time budget."""
    return {"file": args.file, "over_budget": True, "phase": report.get("phase"),
            "seconds": {k: round(v, 4) for k, v in seconds.items()}}


def _enter(args, report, seconds, phase) -> None:
    """Start ``phase``; tell a supervising process what to print if it has
    to stop this one in it (gr1kit.commands._supervise)."""
    report["phase"] = phase
    publish(phase, _over_budget(args, report, seconds) if args.json else None)


def _run(args, report, seconds, say) -> int:
    only = args.realizability_only
    if only:
        given = [flag for flag, value in (("--strategy", args.strategy),
                                          ("--symbolic-strategy", args.symbolic_strategy),
                                          ("--certificate", args.certificate),
                                          ("--dot", args.dot)) if value]
        if given:
            raise InputError(f"--realizability-only extracts no strategy, so {given[0]}"
                             " has nothing to write")
    if args.journal is not None and (args.certificate is None or args.no_verify or only):
        drop = " and ".join(f for f, on in (("--no-verify", args.no_verify),
                                            ("--realizability-only", only)) if on)
        raise InputError("--journal records the verification of the certificate written by"
                         " --certificate OUT.json, so that `gr1kit verify FILE OUT.json"
                         " --journal` can go on from it; give --certificate"
                         + (f" without {drop}" if drop else ""))
    if args.journal is not None and os.path.exists(args.journal) \
            and os.path.getsize(args.journal) > 0:
        # A new check makes a new certificate, which the journal's records
        # are not about; and --certificate would overwrite the one they are.
        raise InputError(f"--journal: {args.journal} already records a verification; to go"
                         f" on with it run `gr1kit verify {args.file}"
                         f" {args.certificate or 'CERTIFICATE'} --journal"
                         f" {args.journal}`, or remove it to start a new check")
    check_output_paths(("--strategy", args.strategy),
                       ("--symbolic-strategy", args.symbolic_strategy),
                       ("--certificate", args.certificate), ("--dot", args.dot),
                       ("--journal", args.journal))
    # The phase is "load" from the start (run), before these imports,
    # which take a budget's first tenths of a second on a busy machine.
    from ..formats import load_spec, spec_semantics
    from ..symbolic import (certificate, dump_symbolic_strategy, extract_explicit,
                            solve_gr1, synthesize_strategy)
    from ..symbolic.strategy import function_kind
    t = time.perf_counter()
    spec = load_spec(args.file, warn=warn)
    seconds["load"] = time.perf_counter() - t
    semantics = args.semantics or spec_semantics(args.file) or "standard"
    _enter(args, report, seconds, "solve")
    sol = solve_gr1(spec, semantics, backend=args.backend, progress=say, jobs=args.jobs,
                    keep_layers=not only, parallel=args.parallel)
    seconds.update(sol.seconds)
    report.update(realizable=sol.realizable, semantics=semantics,
                  env_vacuous=sol.env_vacuous,
                  variables={"env": len(spec.env_vars), "sys": len(spec.sys_vars)},
                  iterations=sol.iterations)
    strategy_states = None
    verified = None
    explicit = None
    if only:
        report["realizability_only"] = True
    if sol.realizable and not only:
        _enter(args, report, seconds, "strategy")
        t = time.perf_counter()
        strat = synthesize_strategy(sol, jobs=args.jobs, progress=say)
        seconds["strategy"] = time.perf_counter() - t
        if args.symbolic_strategy:
            write_output(args.symbolic_strategy, dump_symbolic_strategy(strat))
        _enter(args, report, seconds, "explicit")
        t = time.perf_counter()
        explicit = extract_explicit(strat, args.max_states, progress=say)
        seconds["explicit"] = time.perf_counter() - t
        report["explicit_complete"] = explicit.complete
        if explicit.complete:
            strategy_states = explicit.states
            if args.strategy:
                write_output(args.strategy, dumps_document(explicit.doc))
            if args.dot:
                from ..formats.dot import strategy_to_dot
                write_output(args.dot, strategy_to_dot(explicit.doc))
        else:
            report["explicit_stopped"] = explicit.reason
            if args.strategy or args.dot:
                report["explicit_note"] = ("no explicit file written: " + explicit.reason
                                           + "; use --symbolic-strategy")
        cert = None
        if args.certificate or (not args.no_verify and not explicit.complete):
            _enter(args, report, seconds, "certificate")
            t = time.perf_counter()
            cert = certificate(strat, jobs=args.jobs, progress=say, functions=args.functions)
            seconds["certificate"] = time.perf_counter() - t
            kinds = [function_kind(strat, j, args.functions)
                     for j in range(len(strat.relations))]
            report["certificate_functions"] = {k: kinds.count(k) for k in ("small", "fast")}
            if args.certificate:
                write_output(args.certificate, json.dumps(cert, separators=(",", ":")))
        if not args.no_verify:
            _enter(args, report, seconds, "verify")
            t = time.perf_counter()
            verified, vreport = _verify(spec, semantics, explicit, cert,
                                        jobs=args.jobs, progress=say, journal=args.journal)
            seconds["verify"] = time.perf_counter() - t
            report["verification"] = vreport
    if say:
        sys.stderr.write("\r\x1b[K")
    report["strategy_states"] = strategy_states
    report["verified"] = verified
    report["seconds"] = {k: round(v, 4) for k, v in seconds.items()}
    report["bdd"] = sol.game.mgr.statistics()
    report.pop("phase", None)
    if args.json:
        print(json.dumps(report, indent=1))
    else:
        _summary(report, spec)
    if verified is False:
        raise VerificationFailed("the strategy gr1kit produced failed verification: "
                                 + report["verification"].get("summary", ""))
    return 0 if sol.realizable else 1


def _verify(spec, semantics, explicit, cert, jobs=None, progress=None, journal=None):
    """Run the z3 checker on what was produced; returns (verified or None, report dict).

    The explicit strategy when it is complete, and the certificate whenever
    one was built (it is built without a complete explicit strategy, or to
    be written by ``--certificate``): every document the check writes is
    verified.
    """
    try:
        from ..check import verify_strategy, verify_certificate
    except ImportError:
        return None, {"summary": "checker not available"}
    results = []
    if explicit is not None and explicit.complete:
        results.append(("explicit", verify_strategy(spec, explicit.doc, semantics,
                                                    progress=progress)))
    if cert is not None:
        results.append(("certificate", verify_certificate(
            spec, cert, semantics, jobs=jobs, progress=progress, journal=journal)))
    ok = all(res.ok for _, res in results)
    d = {"kind": " and ".join(k for k, _ in results), "ok": ok,
         "summary": "; ".join(res.summary() for _, res in results)}
    return ok, d


def _summary(r, spec):
    name = os.path.basename(r["file"])
    verdict = "REALIZABLE" if r["realizable"] else "UNREALIZABLE"
    print(f"{name}: {verdict} ({r['semantics']} semantics; {r['variables']['env']} env,"
          f" {r['variables']['sys']} sys variables)")
    if r.get("env_vacuous"):
        print("warning: the environment assumptions cannot be met from any initial state;"
              " the specification holds vacuously (see `gr1kit explain`).")
    if r["realizable"]:
        if r["strategy_states"] is not None:
            print(f"strategy: {r['strategy_states']} states (explicit)")
        elif r.get("explicit_stopped"):
            print(f"strategy: symbolic only ({r['explicit_stopped']})")
        if r.get("explicit_note"):
            print(f"note: {r['explicit_note']}")
        v = r["verified"]
        if r.get("realizability_only"):
            print("strategy: not extracted (--realizability-only), so nothing verified")
        elif v is None:
            print("verification: skipped" + (f" ({r['verification']['summary']})"
                                            if r.get("verification") else " (--no-verify)"))
        else:
            print(f"verification ({r['verification']['kind']}): "
                  + ("passed" if v else "FAILED"))
    else:
        print("The environment can prevent the system from meeting its guarantees."
              f" Run `gr1kit explain {r['file']}` for the reason, a minimal core of"
              " conflicting requirements and a counter-run.")
    secs = ", ".join(f"{k} {v:.2f}s" for k, v in r["seconds"].items())
    print(f"time: {secs}")
