"""``gr1kit verify SPEC STRATEGY.json``: check a strategy or certificate with z3.

Exit codes: 0 verified, 4 the strategy failed verification (a bug of
gr1kit's solver, never a user error), 2 bad input (unreadable spec, or a
document that is not a strategy/certificate for this spec), 3 over the
``--timeout`` budget.
"""
from __future__ import annotations

import json
import sys

from ..errors import BudgetExceeded, InputError
from ..logic.semantics import SEMANTICS
from ._common import add_timeout_argument, positive_int, progress_printer, warn, within_budget

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> None:
    """Add the ``verify`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "verify", help="check a strategy or certificate against a specification with z3",
        description="Check an explicit strategy (gr1kit-strategy JSON) or a symbolic"
                    " certificate (gr1kit-certificate JSON) against SPEC, independently of"
                    " the solver.  Exit 0 verified, 4 failed, 2 bad input.")
    p.add_argument("spec", metavar="SPEC", nargs="?", help="the specification file")
    p.add_argument("strategy", metavar="STRATEGY.json", nargs="?",
                   help="a gr1kit-strategy or gr1kit-certificate document")
    p.add_argument("--history", metavar="DIR", default=None,
                   help="instead: re-check the run directory DIR of `gr1kit run` from its"
                        " files alone (every controller with z3, and obligations H1-H5 of"
                        " every re-synthesis, docs/running.md)")
    p.add_argument("--semantics", choices=SEMANTICS, default=None,
                   help="initial-state semantics (default: the document's, else standard)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--max-failures", type=int, default=10, metavar="N",
                   help="failures listed per obligation (default 10)")
    p.add_argument("--jobs", type=positive_int, default=None, metavar="N",
                   help="certificates: goals checked in N processes (default: one per CPU"
                        " for large certificates)")
    p.add_argument("--journal", metavar="FILE", default=None,
                   help="certificates: record each goal verified in FILE as soon as it is"
                        " done, and skip the goals FILE records for this check, so that a"
                        " stopped run can be resumed (created if missing)")
    add_timeout_argument(p)
    p.add_argument("--quiet", "-q", action="store_true", help="no progress on stderr")
    p.set_defaults(run=run)


def run(args) -> int:
    """Verify; print the verdict; return 0 (verified) or 4 (failed)."""
    try:
        return _budgeted(args)
    except BudgetExceeded as exc:
        if args.journal is None:
            raise
        more = BudgetExceeded(f"{exc}; the goals verified so far are in the journal"
                              f" {args.journal}, and the same command goes on from there")
        more.reported = getattr(exc, "reported", False)
        raise more from None


def _budgeted(args) -> int:
    return within_budget(args, lambda: _run(args), "verify",
                         lambda: {"spec": args.spec, "strategy": args.strategy,
                                  "over_budget": True, "phase": "verify"}
                         | ({"journal": args.journal} if args.journal else {}))


def _history(args) -> int:
    from ..check import verify_history
    if args.spec is not None or args.strategy is not None:
        raise InputError("--history DIR checks a run directory; give no SPEC or STRATEGY")
    result = verify_history(args.history)
    if args.json:
        sys.stdout.write(json.dumps(result.to_json(), indent=2) + "\n")
    else:
        sys.stdout.write(f"{args.history}: " + result.describe() + "\n")
    if not result.passed:
        sys.stderr.write(f"gr1kit: {args.history}: the run's history failed certification\n")
        return 4
    return 0


def _run(args) -> int:
    if args.history is not None:
        return _history(args)
    if args.spec is None or args.strategy is None:
        raise InputError("give SPEC and STRATEGY.json, or --history DIR")
    from ..check import verify_document   # z3 and networkx: only when verifying
    from ..tasks import load_spec
    spec = load_spec(args.spec, warn=warn)
    options = {"max_failures": args.max_failures}
    say = progress_printer(args.quiet)
    if say is not None:
        options["progress"] = say
    if args.journal is not None:
        options["journal"] = args.journal
    result = verify_document(spec, args.strategy, args.semantics, jobs=args.jobs, **options)
    if say is not None:
        sys.stderr.write("\r\x1b[K")
    if args.json:
        sys.stdout.write(json.dumps(result.to_json(), indent=2) + "\n")
    else:
        sys.stdout.write(result.describe() + "\n")
    if not result.ok:
        sys.stderr.write(f"gr1kit: {result.summary()}\n")
        return 4
    return 0
