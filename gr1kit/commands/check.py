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
                      dumps_document, plural, positive_int, progress_printer, warn,
                      within_budget, write_output)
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
    p.add_argument("--aut", metavar="OUT.aut",
                   help="write the explicit strategy as LTLMoP's .aut automaton, for LTLMoP's"
                        " executor and simulator; for an LTLMoP project also"
                        " OUT_decomposed.regions, the locations the region code counts"
                        " (docs/ltlmop.md)")
    p.add_argument("--max-states", type=positive_int, default=100_000,
                   help="bound on the explicit automaton (default 100000)")
    # The choices are gr1kit.symbolic.FUNCTION_KINDS, spelled out (no BDD import here).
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
    return progress_printer(args.quiet)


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
        more = BudgetExceeded(f"{exc}; the certificate is in {args.certificate} and the goals"
                              f" verified so far in the journal {args.journal}: `gr1kit verify"
                              f" {args.file} {args.certificate} --journal {args.journal}` goes"
                              " on from there")
        more.reported = getattr(exc, "reported", False)
        raise more from None


def _over_budget(args, report, seconds) -> dict:
    """The JSON report of a run stopped by its time budget."""
    return {"file": args.file, "over_budget": True, "phase": report.get("phase"),
            "seconds": {k: round(v, 4) for k, v in seconds.items()}}


def _enter(args, report, seconds, phase) -> None:
    """Start ``phase``; tell a supervising process what to print if it has
    to stop this one in it (gr1kit.commands._supervise)."""
    report["phase"] = phase
    publish(phase, _over_budget(args, report, seconds) if args.json else None)


class _Writer:
    """Writes each document ``gr1kit check`` was asked for as soon as the
    pipeline makes it, and tells a supervising process the phase (with the
    phases done, the load first, for the report of a stopped run)."""

    def __init__(self, args, report, seconds):
        self.args, self.report, self.seconds = args, report, seconds

    def phase(self, name, seconds):
        loaded = self.seconds["load"]
        self.seconds.clear()
        self.seconds.update({"load": loaded, **seconds})
        # The report's phases: the encoding and the fixpoint are "solve".
        _enter(self.args, self.report, self.seconds,
               "solve" if name in ("encode", "fixpoint") else name)

    def produced(self, kind, value):
        args = self.args
        if kind == "symbolic_strategy" and args.symbolic_strategy:
            from ..symbolic import dump_symbolic_strategy
            write_output(args.symbolic_strategy, dump_symbolic_strategy(value))
        elif kind == "explicit" and value.complete:
            if args.strategy:
                write_output(args.strategy, dumps_document(value.doc))
            if args.dot:
                from ..formats.dot import strategy_to_dot
                write_output(args.dot, strategy_to_dot(value.doc))
            if args.aut:
                from ..formats.aut import strategy_to_aut
                write_output(args.aut, strategy_to_aut(value.doc))
                if _regions_path(args):
                    from ..tasks.ltlmop import decomposed_regions_text
                    write_output(_regions_path(args), decomposed_regions_text(args.file))
        elif kind == "certificate" and args.certificate:
            write_output(args.certificate, json.dumps(value, separators=(",", ":")))


def _regions_path(args) -> str | None:
    """Where ``--aut`` puts the locations of an LTLMoP project (OUT_decomposed.regions)."""
    if not (args.aut and args.file.lower().endswith(".spec")):
        return None
    stem = args.aut[:-4] if args.aut.lower().endswith(".aut") else args.aut
    return stem + "_decomposed.regions"


def _run(args, report, seconds, say) -> int:
    only = args.realizability_only
    if only:
        given = [flag for flag, value in (("--strategy", args.strategy),
                                          ("--symbolic-strategy", args.symbolic_strategy),
                                          ("--certificate", args.certificate),
                                          ("--dot", args.dot), ("--aut", args.aut))
                 if value]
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
                       ("--aut", args.aut), ("--aut", _regions_path(args)),
                       ("--journal", args.journal))
    # The phase is "load" from the start (run), before these imports,
    # which take a budget's first tenths of a second on a busy machine.
    from ..synthesis import SynthesisOptions, synthesize
    from ..tasks import load_spec
    t = time.perf_counter()
    spec = load_spec(args.file, warn=warn)
    loaded = time.perf_counter() - t
    options = SynthesisOptions(
        semantics=args.semantics, backend=args.backend, jobs=args.jobs,
        parallel=args.parallel, until="fixpoint" if only else "verify",
        max_states=args.max_states,
        functions=args.functions, certificate=args.certificate is not None,
        verify=not args.no_verify, journal=args.journal, progress=say)
    seconds["load"] = loaded
    res = synthesize(spec, options, _Writer(args, report, seconds))
    seconds.clear()
    seconds.update({"load": loaded, **res.seconds})
    report.update(realizable=res.realizable, semantics=res.semantics,
                  env_vacuous=res.env_vacuous,
                  variables={"env": len(spec.env_vars), "sys": len(spec.sys_vars)},
                  iterations=res.iterations)
    if only:
        report["realizability_only"] = True
    explicit = res.explicit
    if explicit is not None:
        report["explicit_complete"] = explicit.complete
        if not explicit.complete:
            report["explicit_stopped"] = explicit.reason
            if args.strategy or args.dot or args.aut:
                report["explicit_note"] = ("no explicit file written: " + explicit.reason
                                           + "; use --symbolic-strategy")
    if res.certificate_functions is not None:
        report["certificate_functions"] = res.certificate_functions
    if res.verification is not None:
        report["verification"] = res.verification.to_json()
    if say:
        sys.stderr.write("\r\x1b[K")
    report["strategy_states"] = explicit.states if explicit is not None and explicit.complete \
        else None
    report["verified"] = res.verified
    report["seconds"] = {k: round(v, 4) for k, v in seconds.items()}
    report["bdd"] = res.bdd
    report.pop("phase", None)
    if args.json:
        print(json.dumps(report, indent=1))
    else:
        _summary(report, spec)
    if res.verified is False:
        raise VerificationFailed("the strategy gr1kit produced failed verification: "
                                 + res.verification.summary)
    return 0 if res.realizable else 1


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
            print(f"strategy: {plural(r['strategy_states'], 'state')} (explicit)")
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
