"""``gr1kit explain FILE``: why a specification cannot be met.

Prints the class of the failure in plain words, a subset-minimal core of
the user's own lines (``file:line: text``, and the English sentence a line
came from), and a counter-run as a table of steps.  See ``docs/explain.md``.

Exit codes: 0 when it explained the specification, also when there is
nothing to explain (realizable, possibly vacuously: a message says so);
2 bad input; 3 over budget.  1 is not used: ``explain`` answers a question
rather than deciding one (``check`` decides).
"""
from __future__ import annotations

import json

from ..errors import InputError
from ._common import (add_spec_arguments, add_timeout_argument, check_output_paths,
                      dumps_document, warn, within_budget, write_output)

__all__ = ["add_parser", "run"]


def add_parser(sub):
    p = sub.add_parser("explain", help="say why a specification is unrealizable",
                       description="Explain why FILE's specification cannot be met: the"
                       " class of the failure, a minimal core of your lines that already"
                       " conflict, and a counter-run of the environment.")
    add_spec_arguments(p)
    p.add_argument("--counterstrategy", metavar="OUT.json",
                   help="write the explicit counter-strategy (docs/explain.md)")
    p.add_argument("--dot", metavar="OUT.dot", help="write the explicit counter-strategy as DOT")
    p.add_argument("--max-states", type=int, default=10_000,
                   help="bound on the explicit counter-strategy (default 10000)")
    p.add_argument("--max-steps", type=int, default=10_000,
                   help="bound on the counter-run (default 10000)")
    p.add_argument("--backend", choices=("auto", "cudd", "autoref"), default="auto",
                   help="BDD package (default: dd.cudd, else dd.autoref)")
    add_timeout_argument(p)
    p.set_defaults(run=run)


def run(args) -> int:
    """Run the command; see the module docstring for exit codes."""
    return within_budget(args, lambda: _run(args), "explain",
                         lambda: {"file": args.file, "over_budget": True, "phase": "explain"})


def _run(args) -> int:
    from ..explanation import explain, render
    from ..tasks import load_spec
    if args.max_states < 1 or args.max_steps < 1:
        raise InputError("--max-states and --max-steps must be positive")
    check_output_paths(("--counterstrategy", args.counterstrategy), ("--dot", args.dot))
    spec = load_spec(args.file, warn=warn)
    ex = explain(spec, args.semantics, backend=args.backend, max_steps=args.max_steps)
    notes = []
    if args.counterstrategy or args.dot:
        explicit = ex.explicit_counter_strategy(args.max_states)
        if explicit is None:
            notes.append("no counter-strategy written: the specification is realizable")
        elif not explicit.complete:
            notes.append("no counter-strategy written: " + explicit.reason)
        else:
            if args.counterstrategy:
                write_output(args.counterstrategy, dumps_document(explicit.doc))
            if args.dot:
                from ..formats.dot import counterstrategy_to_dot
                write_output(args.dot, counterstrategy_to_dot(explicit.doc))
    if args.json:
        doc = ex.to_json()
        doc["file"] = args.file
        if notes:
            doc["notes"] = notes
        print(json.dumps(doc, indent=1))
    else:
        print(render(ex))
        for n in notes:
            print(f"note: {n}")
    return 0
