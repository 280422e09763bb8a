"""``gr1kit simulate SCENARIO.json --out DIR``: the explorer in a simulated world.

Runs the scenario's task with a simulated robot (laser, occupancy grid,
the new-region sensor of Section VI) through the explorer, as ``gr1kit
run`` does with an events file, and adds a figure at every region found
and a replay page to DIR (docs/simulation.md).  Exit codes as ``gr1kit
run``'s: 0 the run reached its step bound, 2 bad input, 3 over the
--timeout budget or interrupted, 4 a certification failed.
"""
from __future__ import annotations

import json
import sys

from ._common import RunProgress, add_run_arguments, plural, within_budget

__all__ = ["add_parser", "run"]


def add_parser(sub):
    p = sub.add_parser("simulate", help="run a task in a simulated world: laser, occupancy"
                                        " grid, new-region sensor, re-synthesis",
                       description="Simulate SCENARIO (a gr1kit-scenario file naming a task"
                       " and holding its world): the robot drives from region to region,"
                       " scans with its laser into an occupancy grid, and its new-region"
                       " sensor finds rooms as Section VI of Sarid, Xu and Kress-Gazit"
                       " describes; the explorer re-synthesizes and certifies every new"
                       " controller.  Writes the run directory, a figure per region found"
                       " and a replay page (replay.html) to DIR.")
    p.add_argument("scenario", metavar="SCENARIO.json", help="a gr1kit scenario file")
    add_run_arguments(p, "scenario", "seeds the laser's noise and the explorer's choices")
    p.set_defaults(run=run)


def run(args) -> int:
    return within_budget(args, lambda: _simulate(args), "simulate",
                         lambda: {"out": args.out, "over_budget": True, "phase": "simulate"})


def _simulate(args) -> int:
    from ..sim import simulate
    progress = None
    if not args.quiet and sys.stderr.isatty():
        progress = RunProgress(args.steps or 100)
    try:
        result = simulate(args.scenario, args.out, steps=args.steps, seed=args.seed,
                          order=args.order, max_states=args.max_states, resume=args.resume,
                          observer=progress)
    finally:
        if progress is not None:
            progress.close()
    s, sim = result.summary, result.simulation
    if args.json:
        print(json.dumps({"summary": s, "simulation": sim}, indent=1))
        return 0
    ok = [e for e in s["resyntheses"] if e["realizable"]]
    speed = (f" in {sim['wall_seconds']:.1f} s ({sim['speed']:g}x real time)"
             if sim["speed"] is not None else " (resumed)")
    print(f"{args.out}: {plural(s['steps'], 'step')}, {sim['simulated_seconds']:.1f} s"
          f" simulated{speed}, {len(ok)} re-synthes{'is' if len(ok) == 1 else 'es'}"
          " certified (H1-H5)")
    entries = {e["region"]: e for e in s["resyntheses"]}
    for f in sim["found"]:
        e = entries.get(f["region"])
        what = (f"controller {e['new_controller']}, goals {' '.join(e['goal_order'])}"
                if e is not None and e["realizable"] else
                f"unrealizable, see {e['explanation']}" if e is not None else f["fate"])
        print(f"  step {f['step']} (t = {f['t']:.1f} s): {f['region']} found in {f['from']},"
              f" {f['class']} {f['width']:.2f} x {f['depth']:.2f} m ({f['sensor']}): {what}")
    for r in s["refused"]:
        print(f"  step {r['step']}: {r['region']} refused: {r['reason']}")
    print(f"  goals completed: {len(s['completed_goals'])}; trace: {args.out}/trace.jsonl")
    if result.figures:
        print(f"  figures: {args.out}/figures/ ({plural(len(result.figures), 'picture')});"
              f" replay: {result.replay}")
    elif result.replay:
        print(f"  replay: {result.replay} (no figures: matplotlib is not installed)")
    return 0
