"""A whole simulation: the explorer run in a scenario's world, then its pictures.

:func:`simulate` reads the scenario, runs its task through the explorer
(:func:`gr1kit.run.explore`) with a :class:`~gr1kit.sim.binding.SimBinding`
for the world, and adds to the run directory::

    DIR/
      (the explorer's run directory: run.json, trace.jsonl, summary.json, 0/ 1/ ...)
      inputs/SCENARIO.json   a copy of the scenario
      simulation.json        the simulation: times, the regions found, the grid's size
      figures/               fig4-K-NAME.png at every region found, final.png
      replay.html            the replay page (self-contained)
"""
from __future__ import annotations

import importlib.util
import json
import os
import time
from dataclasses import dataclass

from ..errors import InputError
from ..files import read_text, write_text_atomic
from ..lang.compiler import RESYNTHESIZE
from ..run import AssumptionBroken, RunOptions, explore
from .binding import SimBinding
from .scenario import read_scenario

__all__ = ["simulate", "SimResult", "SIMULATION_FORMAT"]

SIMULATION_FORMAT = "gr1kit-simulation"


@dataclass(frozen=True)
class SimResult:
    """How a simulation ended.

    Attributes
    ----------
    directory : str
    summary : dict
        The explorer's ``summary.json``.
    simulation : dict
        ``simulation.json``'s content.
    figures : tuple of str
    replay : str or None
        The replay page's path.
    log : dict
        What the binding recorded (:attr:`SimBinding.log`): ticks, steps,
        the grid's changes, scans, the regions found.
    """

    directory: str
    summary: dict
    simulation: dict
    figures: tuple
    replay: str | None
    log: dict


class _Clock:
    """When the run's last step was recorded (the end of the run loop, before
    the explorer draws its picture)."""

    def __init__(self):
        self.last = None

    def step(self, row):
        self.last = time.perf_counter()


class _Both:
    """Tell the binding and the user's observer both."""

    def __init__(self, *observers):
        self.observers = [o for o in observers if o is not None]

    def __getattr__(self, name):
        fns = [getattr(o, name) for o in self.observers if hasattr(o, name)]
        if not fns:
            raise AttributeError(name)

        def call(arg):
            for fn in fns:
                fn(arg)
        return call


def simulate(scenario_path: str, out: str, steps: int | None = None, seed: int = 0,
             order: str | None = None, max_states: int = 100_000, resume: bool = False,
             observer=None, pictures: bool = True) -> SimResult:
    """Simulate the scenario ``scenario_path`` into the run directory ``out``.

    Parameters
    ----------
    steps : int, optional
        The step bound; default the scenario's ``steps``, else 100.
    seed : int
        Seeds the explorer's choices and the laser's noise.
    order : {"dfs", "bfs"}, optional
    resume : bool
        Go on with the run in ``out`` from its last checkpoint.
    observer : object, optional
        Hears of the run as :func:`gr1kit.run.explore`'s does.
    pictures : bool
        Draw the figures and write the replay page.

    Raises
    ------
    InputError
        Bad input, or a world whose sensors break the task's assumptions.
    CertificationFailed
        A re-synthesis failed an obligation of its certificate.
    """
    sc = read_scenario(scenario_path)
    binding = SimBinding(sc, seed=seed)
    options = RunOptions(order=order, steps=steps or sc.steps or 100, seed=seed,
                         max_states=max_states)
    clock = _Clock()
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        result = explore(sc.task_path, binding, out, options, resume=resume,
                         observer=_Both(binding, clock, observer))
    except AssumptionBroken as exc:
        raise InputError(f"the world breaks the task's assumptions: {exc.message}",
                         scenario_path) from None
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    loop = (clock.last or t0) - t0
    doc = _simulation(sc, binding, result.summary, (wall, loop, cpu), seed, resume)
    os.makedirs(os.path.join(out, "inputs"), exist_ok=True)
    write_text_atomic(os.path.join(out, "inputs", os.path.basename(scenario_path)),
                      read_text(scenario_path))
    figures, replay = (), None
    if pictures:
        figures = _figures(sc, binding, out)
        from .replay import write_replay
        replay = write_replay(sc, binding, out)
    doc["figures"] = [os.path.relpath(f, out) for f in figures]
    doc["replay"] = None if replay is None else os.path.relpath(replay, out)
    write_text_atomic(os.path.join(out, "simulation.json"), json.dumps(doc, indent=1) + "\n")
    return SimResult(out, result.summary, doc, tuple(figures), replay, binding.log)


def _simulation(sc, binding, summary, seconds, seed, resumed) -> dict:
    wall, loop, cpu = seconds
    times = {e["step"]: e for e in binding.log["steps"]}
    found = []
    for f in binding.log["frames"]:
        found.append({"region": f["region"], "step": f["step"], "t": f["t"],
                      "from": f["from"], "class": f["kind"], "sensor": f["sensor"],
                      "width": f["width"], "depth": f["depth"], "polygon": f["polygon"],
                      "lines": len(f["lines"]), "fate": f["fate"] or "reported"})
    resynth = sum(e["seconds"]["total"] for e in summary["resyntheses"])
    return {"format": SIMULATION_FORMAT, "version": 1, "scenario": sc.path,
            "scenario_sha256": sc.sha256, "seed": seed, "steps": summary["steps"],
            "simulated_seconds": round(binding.t, 3), "wall_seconds": round(wall, 3),
            "loop_seconds": round(loop, 3), "cpu_seconds": round(cpu, 3),
            "resynthesis_seconds": round(resynth, 3),
            "resumed": resumed,
            # A resumed run's wall time covers its last part only.
            "speed": round(binding.t / wall, 1) if wall > 0 and not resumed else None,
            "ticks": len(binding.log["ticks"]),
            "grid": {"cell": binding.grid.cell, "width": binding.grid.width,
                     "height": binding.grid.height, "x0": binding.grid.x0,
                     "y0": binding.grid.y0},
            "found": found, "step_times": [times[k]["t"] for k in sorted(times)]}


def _figures(sc, binding, out) -> list:
    if importlib.util.find_spec("matplotlib") is None:      # the plot extra
        return []
    from .figures import draw_final, draw_frame
    folder = os.path.join(out, "figures")
    os.makedirs(folder, exist_ok=True)
    base = sc.loaded.map
    added = dict(binding.added)
    ticks = binding.log["ticks"]
    acts = _actions(binding)
    paths = []
    grown = list(base.regions)
    from ..maps import make_region
    for k, f in enumerate(binding.log["frames"], 1):
        if f["region"] in added:
            grown.append(make_region(f["region"], added[f["region"]]))
        p = os.path.join(folder, f"fig4-{k}-{f['region']}.png")
        paths.append(draw_frame(f, binding.grid, sc.world, list(grown), ticks, p,
                                sc.robot.radius, actions=acts.get(f["step"], ())))
    last = binding.log["steps"][-1]["step"] if binding.log["steps"] else 0
    states = binding.grid.states()
    paths.append(draw_final(binding.grid, states, sc.world, grown, ticks,
                            os.path.join(folder, "final.png"), sc.robot.radius,
                            f"step {last}, t = {binding.t:.1f} s",
                            actions=acts.get(last, ())))
    return paths


def _actions(binding) -> dict:
    """Step -> the actions on in its state (re-synthesize aside)."""
    return {s["step"]: tuple(sorted(a for a, v in (s.get("actions") or {}).items()
                                    if v and a != RESYNTHESIZE))
            for s in binding.log["steps"]}
