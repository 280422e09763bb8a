"""``gr1kit run TASK.json --events EVENTS.json --out DIR``: explore with re-synthesis.

Runs the task's controller against the events file's world, adds the
regions found to the map, re-synthesizes and certifies every new
controller and the task's history (H1-H5), and writes the run directory
(docs/running.md).  Exit codes: 0 the run reached its step bound, 2 bad
input, 3 over the --timeout budget or interrupted, 4 a certification
failed.
"""
from __future__ import annotations

import json
import sys

from ._common import RunProgress, add_run_arguments, within_budget

__all__ = ["add_parser", "run"]


def add_parser(sub):
    p = sub.add_parser("run", help="run a task while exploring, re-synthesizing as regions"
                                   " are found",
                       description="Run TASK's controller in the world of EVENTS: when the"
                       " new-region sensor finds a region, add it to the map, rewrite the"
                       " task (Algorithms 1 and 2 of Sarid, Xu and Kress-Gazit), re-synthesize,"
                       " certify the new controller and the task's history with z3, and"
                       " resume.  Writes the trace, a summary, each controller and a picture"
                       " to DIR.")
    p.add_argument("task", metavar="TASK.json", help="a gr1kit task file")
    p.add_argument("--events", metavar="EVENTS.json", required=True,
                   help="the scripted world (docs/formats/events.md)")
    add_run_arguments(p, "events file", "picks among equally allowed initial states")
    p.set_defaults(run=run)


def run(args) -> int:
    return within_budget(args, lambda: _run(args), "run",
                         lambda: {"out": args.out, "over_budget": True, "phase": "run"})


def _run(args) -> int:
    from ..run import RunOptions, explore
    options = RunOptions(order=args.order, steps=args.steps, seed=args.seed,
                         max_states=args.max_states)
    progress = None
    if not args.quiet and sys.stderr.isatty():
        progress = RunProgress(args.steps or 100)
    try:
        result = explore(args.task, args.events, args.out, options, resume=args.resume,
                         observer=progress)
    finally:
        if progress is not None:
            progress.close()
    s = result.summary
    if args.json:
        print(json.dumps(s, indent=1))
        return 0
    ok = [e for e in s["resyntheses"] if e["realizable"]]
    bad = [e for e in s["resyntheses"] if not e["realizable"]]
    print(f"{args.out}: {s['steps']} steps, {len(s['controllers'])} controllers,"
          f" {len(ok)} re-syntheses certified (H1-H5)"
          + (f", {len(bad)} unrealizable (explained)" if bad else "")
          + (f", {len(s['refused'])} regions refused" if s["refused"] else ""))
    for e in s["resyntheses"]:
        if e["realizable"]:
            print(f"  step {e['step']}: {e['region']} found in {e['location']}"
                  f" ({e['group'] or 'no group'}): goals {' '.join(e['goal_order'])}"
                  f" [{e['seconds']['total']:.2f} s]")
        else:
            print(f"  step {e['step']}: {e['region']} makes the task unrealizable"
                  f" ({e['explanation_class']}); kept controller {e['kept_controller']}:"
                  f" {e['explanation']}")
    for r in s["refused"]:
        print(f"  step {r['step']}: {r['region']} refused: {r['reason']}")
    print(f"  goals completed: {len(s['completed_goals'])}; trace: {args.out}/trace.jsonl;"
          f" picture: {args.out}/final_map.png")
    return 0
