"""How fast `gr1kit simulate` is: simulated time against wall time, and
the cost of one laser scan and its occupancy-grid update (docs/simulation.md).

Two measurements on Example 2's scenario (docs/examples/example2_classroom.scenario.json):

1. the whole run, `--repeat` times, without figures or replay page: the
   simulated seconds over the wall seconds of the explorer's run
   (re-synthesis, z3 verification and H1-H5 certification included; the
   loop alone, the explorer's end-of-run picture, and the CPU time apart);
2. one scan and one grid update, timed call by call, from every
   `--stride`-th pose of that run (the robot's real poses, so the beams
   meet the real walls).

Usage::

    python benchmarks/sim_speed.py [--repeat 3] [--stride 4] [--steps N]

Prints the medians; targets: a scan and its update under 2 ms, the whole
run at least 50 times faster than real time.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from gr1kit.sim import OccupancyGrid, read_scenario, simulate  # noqa: E402

SCENARIO = os.path.join(os.path.dirname(HERE), "docs", "examples",
                        "example2_classroom.scenario.json")


def whole_runs(repeat: int, steps):
    """``repeat`` simulations; the results' ``simulation.json`` and logs."""
    out = []
    with tempfile.TemporaryDirectory() as where:
        for k in range(repeat):
            r = simulate(SCENARIO, os.path.join(where, f"run{k}"), steps=steps,
                         pictures=False)
            out.append(r)
    return out


def scan_costs(log, stride: int):
    """Per-call seconds of a scan and of a grid update at the run's poses."""
    sc = read_scenario(SCENARIO)
    laser, world = sc.laser, sc.world
    b = world.bounds
    grid = OccupancyGrid((b[0] - 0.2, b[1] - 0.2, b[2] + 0.2, b[3] + 0.2), sc.grid)
    rng = np.random.default_rng(0)
    scans, updates = [], []
    for t, x, y, h, _ in log["ticks"][::stride]:
        segs = world.segments(t)
        t0 = time.perf_counter()
        s = laser.scan(segs, x, y, h, rng)
        t1 = time.perf_counter()
        grid.update(s, laser.error_bound)
        t2 = time.perf_counter()
        scans.append(t1 - t0)
        updates.append(t2 - t1)
    return np.array(scans), np.array(updates)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--stride", type=int, default=4)
    p.add_argument("--steps", type=int, default=None)
    a = p.parse_args(argv)
    runs = whole_runs(a.repeat, a.steps)
    sims = [r.simulation for r in runs]
    sim_s = sims[0]["simulated_seconds"]
    wall = statistics.median(s["wall_seconds"] for s in sims)
    loop = statistics.median(s["loop_seconds"] for s in sims)
    cpu = statistics.median(s["cpu_seconds"] for s in sims)
    resyn = statistics.median(s["resynthesis_seconds"] for s in sims)
    print(f"Example 2, {sims[0]['steps']} steps, {sims[0]['ticks']} ticks,"
          f" {sim_s:.1f} s simulated; median of {a.repeat} runs:")
    print(f"  explore() wall {wall:.2f} s -> {sim_s / wall:.1f}x real time"
          f" (of which re-syntheses {resyn:.2f} s)")
    print(f"  run loop to the step bound {loop:.2f} s -> {sim_s / loop:.1f}x real time;"
          f" the explorer's final picture {wall - loop:.2f} s")
    print(f"  explore() CPU {cpu:.2f} s -> {sim_s / cpu:.1f}x real time (what a busy"
          " machine's wall time hides)")
    scans, updates = scan_costs(runs[0].log, a.stride)
    both = scans + updates
    ms = lambda v: f"{1e3 * v:.3f} ms"  # noqa: E731
    print(f"  one scan ({len(read_scenario(SCENARIO).laser.angles)} beams):"
          f" median {ms(np.median(scans))}, p95 {ms(np.percentile(scans, 95))}")
    print(f"  one grid update: median {ms(np.median(updates))},"
          f" p95 {ms(np.percentile(updates, 95))}")
    print(f"  scan + update: median {ms(np.median(both))}, p95 {ms(np.percentile(both, 95))}"
          f" over {len(both)} poses")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
