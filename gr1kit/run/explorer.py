"""The explorer: run a controller, find regions, re-synthesize, certify, resume.

This is Sarid, Xu and Kress-Gazit's Section V.  At each step the explorer
reads the sensors through its binding (:mod:`gr1kit.run.binding`), takes
the controller's transition, sets the actions and sends the robot to the
next region.  When the controller activates *re-synthesize*, Algorithm 1
runs (:func:`Explorer._resynthesize`):

1. break; reset the new-region sensor and the action;
2-4. capture the robot's state (region, actions, memory) and the sensors
   as the new initial condition;
5. add the region found to the map (Definitions 2 and 6; a region refused
   is recorded with its reason and the run goes on without it);
6. record the goal number ``gamma_r(q)``;
7. rewrite the goals by Algorithm 2 (depth or breadth first);
8. re-synthesize (:func:`gr1kit.synthesis.synthesize`, verified by z3);
9. load the new controller and resume from the captured state,

after which the z3 checker certifies the task history
(:func:`gr1kit.check.history.check_resynthesis`, obligations H1-H5); a
failed obligation stops the run.  When the grown map makes the task
unrealizable, the robot goes on with the last controller on the old map
(still correct there; the new region is never entered) and the
explanation, in the user's sentences, goes into the run directory.
"""
from __future__ import annotations

import hashlib
import os
import random
import time
from dataclasses import dataclass, replace

from ..errors import Gr1kitError, InputError
from ..formats.jsonspec import spec_to_document
from ..lang.compiler import RESYNTHESIZE
from ..lang.model import InitialState
from ..logic.evaluate import evaluate
from ..maps import map_from_json, map_to_json
from ..synthesis import SynthesisOptions, synthesize
from ..tasks import map_topology, read_task
from .binding import ScriptedBinding
from .controller import Controller
from .events import read_events
from .record import RUN_FORMAT, SUMMARY_FORMAT, RunDirectory
from .resynthesis import (RegionRefused, capture, captured_valuation, grow, in_new_terms,
                          location_variable, rewrite)

__all__ = ["RunOptions", "RunResult", "Explorer", "explore", "CertificationFailed",
           "AssumptionBroken"]


class CertificationFailed(Gr1kitError):
    """A re-synthesized controller failed an obligation H1-H5 (exit 4)."""

    exit_code = 4


class AssumptionBroken(InputError):
    """The sensors read inputs the task's assumptions do not allow."""


@dataclass(frozen=True)
class RunOptions:
    """How the explorer runs.

    Parameters
    ----------
    order : {"dfs", "bfs"}, optional
        Where Algorithm 2 puts new goals; default the task's
        ``options.exploration``.
    steps : int, optional
        The step bound; default the events file's ``steps``, else 100.
    seed : int
        Picks among equally allowed initial states (the run is otherwise
        deterministic for a deterministic binding).
    max_states : int
        Bound on each controller's explicit automaton.
    backend : {"auto", "cudd", "autoref"}
    checkpoint_every : int
        Steps between checkpoints (there is one after every re-synthesis too).
    incremental : bool
        Re-synthesize reusing what a growth by one region leaves valid (one
        BDD manager for the run, its variable order, the truth values the
        checker already decided); off, every re-synthesis starts from
        scratch.  The result is the same either way.
    """

    order: str | None = None
    steps: int | None = None
    seed: int = 0
    max_states: int = 100_000
    backend: str = "auto"
    checkpoint_every: int = 25
    incremental: bool = True


@dataclass(frozen=True)
class RunResult:
    """How a run ended: ``summary`` is ``summary.json``'s content."""

    directory: str
    summary: dict


def _ring(region) -> list:
    return [[float(x), float(y)] for x, y in list(region.polygon.exterior.coords)[:-1]]


def _sha256(path: str) -> str:
    try:
        with open(path, "rb") as fh:
            return hashlib.sha256(fh.read()).hexdigest()
    except OSError as exc:
        raise InputError(exc.strerror or str(exc), path) from None


def _same_file(given: str, path: str) -> str:
    """The path as the user gave it when it still names the file (so that
    sources read the same as in the run's first part), else the absolute one."""
    try:
        return given if os.path.samefile(given, path) else path
    except OSError:
        return path


def explore(task_path: str, world, out: str, options: RunOptions = RunOptions(),
            resume: bool = False, observer=None) -> RunResult:
    """Run the task file ``task_path`` in ``world`` and record it in ``out``.

    Parameters
    ----------
    task_path : str
        A gr1kit task file.
    world : str or Binding
        The path of an events file (played by :class:`ScriptedBinding`), or
        a binding of your own (:class:`~gr1kit.run.binding.Binding`).
    out : str
        The run directory: new or empty, or with ``resume`` the run to go
        on with from its last checkpoint (the task and events files must be
        unchanged; a binding of your own needs ``snapshot`` and ``restore``).
    options : RunOptions
    observer : object, optional
        Hears of the steps and re-syntheses (see :class:`Explorer`).

    Returns
    -------
    RunResult

    Raises
    ------
    InputError
        Bad input (files, events, an assumption the world breaks).
    CertificationFailed
        A re-synthesis failed an obligation of its certificate.
    """
    record = RunDirectory(out, resume=resume)
    scripted = isinstance(world, str)
    if resume:
        run = record.read_json("run.json")
        keys = ("task", "events") if scripted else ("task",)
        paths = {k: _same_file(run[k]["given"], run[k]["path"]) for k in keys}
        for key, path in paths.items():
            if _sha256(path) != run[key]["sha256"]:
                raise InputError(f"--resume: {key} file changed since the run started",
                                 path)
        task_path = paths["task"]
        if scripted:
            world = paths["events"]
        elif not hasattr(world, "restore"):
            raise InputError("--resume: this binding cannot restore its state (no"
                             " snapshot/restore)", out)
        options = RunOptions(**run["options"])
    loaded = read_task(task_path)
    if scripted:
        script = read_events(world, loaded.compiled)
        binding = ScriptedBinding(script)
        default_steps = script.steps
    else:
        binding, default_steps = world, None
    if options.order is None:
        options = replace(options, order=loaded.compiled.exploration)
    if options.steps is None:
        options = replace(options, steps=default_steps or 100)
    if not resume:
        doc = {"format": RUN_FORMAT, "version": 1,
               "task": _input(task_path),
               "events": _input(world) if scripted else None,
               "binding": type(binding).__name__,
               "options": {"order": options.order, "steps": options.steps,
                           "seed": options.seed, "max_states": options.max_states,
                           "backend": options.backend,
                           "checkpoint_every": options.checkpoint_every},
               "min_width": loaded.min_width}
        record.write_json(doc, "run.json")
        record.copy_input(task_path, os.path.basename(task_path))
        if scripted:
            record.copy_input(world, os.path.basename(world))
    explorer = Explorer(loaded, binding, options, record, observer)
    try:
        return explorer.run(resume=resume)
    finally:
        record.close()


def _input(path: str) -> dict:
    return {"path": os.path.abspath(path), "given": path, "sha256": _sha256(path)}


class Explorer:
    """The run loop (see the module docstring).

    Parameters
    ----------
    loaded : LoadedTask
        The task as read (its map, robot size and safety factor).
    binding : Binding
    options : RunOptions
    record : RunDirectory
    observer : object, optional
        With any of ``step(row)``, ``resynthesis(entry)``, ``message(text)``:
        called as the run goes (progress on the terminal).
    """

    def __init__(self, loaded, binding, options: RunOptions, record: RunDirectory,
                 observer=None):
        self.loaded = loaded
        self.binding = binding
        self.options = options
        self.record = record
        self.observer = observer
        self.summary = {"format": SUMMARY_FORMAT, "version": 1, "steps": 0,
                        "completed_goals": [], "resyntheses": [], "refused": [],
                        "warnings": [], "controllers": [], "end": None}
        self.rng = random.Random(options.seed)
        self._rows = []        # the trace of the running controller
        self._docs = {}        # the documents of the running controller's folder
        self._run_doc = record.read_json("run.json")
        # What incremental re-synthesis reuses (proofs/resynthesis.md): one
        # BDD manager for the run, and the checker's truth values.
        self._reuse = {}
        if options.incremental:
            from ..check import TruthMemo
            from ..symbolic import make_manager
            self._reuse = {"manager": make_manager(options.backend), "memo": TruthMemo()}

    # -- the loop ----------------------------------------------------------
    def run(self, resume: bool = False) -> RunResult:
        if resume and os.path.exists(self.record.file("checkpoint.json")):
            self._restore()
        else:
            # A run stopped before its first checkpoint recorded nothing
            # but its inputs: it starts again.
            self._start()
        while self.step < self.options.steps:
            self._advance()
            if self.step % self.options.checkpoint_every == 0:
                self._checkpoint()
        self.summary["end"] = "step bound"
        self._checkpoint()
        self._picture()
        return RunResult(self.record.path, self.summary)

    def _start(self) -> None:
        self.task = self.loaded.compiled
        self.map = self.loaded.map
        self.k = 0
        self._synthesize_first()
        self.record.open_trace(keep_lines=0)
        inputs = self.binding.start()
        sid = self.controller.initial(inputs, choose=self._choose)
        self.state = sid
        self.step = 0
        view = self.controller.view(sid)
        self.binding.act(0, self.controller.outputs(sid))
        self.binding.move(0, view.location)
        self._trace(view, event=None)
        self._checkpoint()

    def _choose(self, ids):
        return sorted(ids, key=str)[self.rng.randrange(len(ids))]

    def _synthesize_first(self) -> None:
        t = time.perf_counter()
        res = synthesize(self.task.spec, self._synthesis_options(), **self._reuse)
        if not res.realizable:
            from ..explanation import explain, render
            ex = explain(self.task.spec)
            raise InputError("the task is unrealizable on its initial map: "
                             + render(ex).splitlines()[2], self.task.spec.name)
        self._check_verified(res, "the initial controller")
        self.controller = self._load(res)
        self._write_controller(0, res, from_step=0, seconds=time.perf_counter() - t)

    def _synthesis_options(self) -> SynthesisOptions:
        return SynthesisOptions(semantics=self.task.semantics, backend=self.options.backend,
                                max_states=self.options.max_states, jobs=1)

    def _check_verified(self, res, what) -> None:
        if res.verified is not True:
            raise CertificationFailed(f"{what} failed its z3 verification (H1): "
                                      + (res.verification.summary if res.verification
                                         else "not verified"))
        if res.explicit_doc is None:
            raise InputError(f"{what} has more than --max-states"
                             f" {self.options.max_states} states; the explorer runs"
                             " explicit controllers (raise --max-states)",
                             self.task.spec.name)

    def _load(self, res) -> Controller:
        return Controller(res.explicit_doc, self.task)

    def _advance(self) -> None:
        view = self.controller.view(self.state)
        step = self.step + 1
        reading = self.binding.sense(step, view.location)
        nxt = self.controller.successor(self.state, reading.values)
        if nxt is None:
            raise AssumptionBroken(self._broken(step, reading.values), self._events_path())
        before = view.goal
        cur = view.valuation
        self.state, self.step = nxt, step
        view = self.controller.view(nxt)
        if self._met(before, view.goal, cur, view.valuation):
            self.summary["completed_goals"].append(
                {"step": step, "controller": self.k, "goal": self.controller.goal_id(before)})
        self.binding.act(step, self.controller.outputs(nxt))
        self.binding.move(step, view.location)
        found = reading.discovery
        self._trace(view, event=None if found is None else
                    {"found": found.region.name, "sensor": found.sensor})
        if view.valuation.get(RESYNTHESIZE):
            if found is None:
                self._warn_once(f"step {step}: the controller activates re-synthesize with"
                                " no region found; nothing to add, so no break")
            else:
                self._resynthesize(view, found)

    def _met(self, before: int, after: int, cur: dict, nxt: dict) -> bool:
        """Whether the step met the goal it was heading to: the goal
        counter moved on, or, with a single goal (whose counter never
        moves), its formula held on the transition."""
        goals = self.task.spec.sys_liveness
        if len(goals) != 1:
            return bool(goals) and after != before
        return bool(evaluate(goals[0].formula, cur, nxt))

    def _broken(self, step, values) -> str:
        shown = ", ".join(f"{n}={int(v)}" for n, v in sorted(values.items()))
        return (f"step {step}: the sensors read {shown}, which the task's assumptions do not"
                " allow here (an 'Always' or 'Infinitely often' about sensors)")

    def _events_path(self) -> str | None:
        script = getattr(self.binding, "script", None)
        return script.path if script is not None else None

    def _warn_once(self, text) -> None:
        if text not in self.summary["warnings"]:
            self.summary["warnings"].append(text)
            self._tell("message", f"warning: {text}")

    def _tell(self, what, arg) -> None:
        fn = getattr(self.observer, what, None)
        if fn is not None:
            fn(arg)

    # -- Algorithm 1 -------------------------------------------------------
    def _resynthesize(self, view, found) -> None:
        t0 = time.perf_counter()
        seconds = {}
        step = self.step
        trigger = self.task.trigger(self._word(found.sensor))
        self.binding.reset(found.sensor)                                   # line 1
        initial = capture(self.task, view.valuation, view.location, found.sensor)  # 2-4
        entry = {"step": step, "controller": self.k, "region": found.region.name,
                 "polygon": _ring(found.region), "details": dict(found.details),
                 "sensor": found.sensor, "group": trigger.group, "location": view.location,
                 "goal_number": view.goal, "order": self.options.order,
                 "captured": captured_valuation(view.valuation, found.sensor)}
        t = time.perf_counter()
        try:
            growth = grow(self.loaded, self.map, found.region, view.location, self.task)  # 5
        except RegionRefused as r:
            self.summary["refused"].append({"step": step, "region": found.region.name,
                                            "polygon": _ring(found.region),
                                            "details": dict(found.details),
                                            "reason": r.reason})
            self._tell("message", f"step {step}: region {found.region.name} refused:"
                                  f" {r.reason}")
            self._checkpoint()
            return
        seconds["map"] = time.perf_counter() - t
        t = time.perf_counter()
        task, new_goals, order = rewrite(self.task, growth, trigger.group, initial,   # 6-7
                                         view.goal, self.options.order)
        seconds["compile"] = time.perf_counter() - t
        entry["captured"] = in_new_terms(entry["captured"], task, view.location)
        entry.update(new_goals=list(new_goals), goal_order=list(order),
                     completed=list(self.task.goal_ids[:view.goal]),
                     incomplete=list(self.task.goal_ids[view.goal:]))
        res = synthesize(task.spec, replace(self._synthesis_options(),           # 8
                                            semantics=task.semantics), **self._reuse)
        seconds.update({k: v for k, v in res.seconds.items()
                        if k in ("encode", "fixpoint", "strategy", "explicit", "verify")})
        entry["realizable"] = res.realizable
        if not res.realizable:
            self._unrealizable(task, growth, entry, seconds, t0)
            return
        self._check_verified(res, f"the controller re-synthesized at step {step}")
        previous = (self.k, self.task, self.controller, self.map)
        self.task, self.map = task, growth.map
        self.controller = self._load(res)
        self.k += 1
        sid = self.controller.initial(
            {n: entry["captured"][n] for n in self.controller.env}, choose=self._choose)  # 9
        self.state = sid
        self.step = step + 1
        new = self.controller.view(sid)
        self.binding.act(self.step, self.controller.outputs(sid))
        self.binding.move(self.step, new.location)
        replaced, self._rows = self._rows, []
        resumed = self._trace(new, event={"resumed": True, "after_step": step})
        t = time.perf_counter()
        self._write_controller(self.k, res, from_step=self.step, seconds=0.0)
        entry["verified"] = True
        entry["history"] = self._certify(previous, entry, replaced + [resumed])
        self._docs.pop(previous[0], None)
        seconds["certify"] = time.perf_counter() - t
        seconds["total"] = time.perf_counter() - t0
        entry["seconds"] = {k: round(v, 4) for k, v in seconds.items()}
        entry["new_controller"] = self.k
        self.summary["resyntheses"].append(entry)
        self._tell("resynthesis", entry)
        if not entry["history"]["passed"]:
            self._checkpoint()
            failed = [k for k, v in entry["history"].items()
                      if isinstance(v, dict) and not v.get("passed")]
            raise CertificationFailed(f"the re-synthesis at step {step} failed"
                                      f" {', '.join(failed)}: "
                                      + "; ".join(entry["history"][k]["summary"]
                                                  for k in failed))
        self._checkpoint()

    def _word(self, sensor_var: str) -> str:
        from ..lang.model import var_name
        for w in self.task.vocabulary.sensors:
            if var_name(w) == sensor_var:
                return w
        return sensor_var

    def _unrealizable(self, task, growth, entry, seconds, t0) -> None:
        """Keep the robot safe on the old map; explain why in the user's words."""
        from ..explanation import explain, render
        n = sum(1 for e in self.summary["resyntheses"] if not e["realizable"]) + 1
        folder = f"unrealizable-{n}"
        t = time.perf_counter()
        ex = explain(task.spec)
        seconds["explain"] = time.perf_counter() - t
        self.record.write_json(spec_to_document(task.spec), folder, "spec.json")
        self.record.write_json(map_to_json(growth.map), folder, "map.json")
        self.record.write_text(render(ex) + "\n", folder, "explanation.txt")
        self.record.write_json(ex.to_json(), folder, "explanation.json")
        entry.update(verified=None, explanation=f"{folder}/explanation.txt",
                     explanation_class=ex.class_, kept_controller=self.k)
        seconds["total"] = time.perf_counter() - t0
        entry["seconds"] = {k: round(v, 4) for k, v in seconds.items()}
        self.summary["resyntheses"].append(entry)
        self._tell("resynthesis", entry)
        self._tell("message", f"step {entry['step']}: with {entry['region']} the task is"
                              f" unrealizable ({ex.class_}); going on with controller"
                              f" {self.k} on the old map; see {folder}/explanation.txt")
        self._checkpoint()

    def _certify(self, previous, entry, rows) -> dict:
        """H1-H5 of the re-synthesis just made, on the documents as written
        (kept in memory; ``gr1kit verify --history`` reads them from the
        files) and ``rows``, the trace from the replaced controller's first
        state to the new one's (earlier steps were certified before)."""
        from ..check import check_resynthesis
        return check_resynthesis(self._docs[previous[0]], self._docs[self.k], entry, rows,
                                 self._run_doc).to_json()

    def _controller_documents(self, k) -> dict:
        return {name: self.record.read_json(str(k), f"{name}.json")
                for name in ("spec", "strategy", "map", "controller")}

    # -- records -----------------------------------------------------------
    def _trace(self, view, event) -> None:
        c = self.controller
        val = view.valuation
        row = {"step": self.step, "controller": self.k, "state": view.id,
               "inputs": {n: val[n] for n in c.env},
               "outputs": c.outputs(view.id), "region": view.location,
               "goal": view.goal, "goal_id": c.goal_id(view.goal), "valuation": val}
        if event is not None:
            row["event"] = event
        self.record.trace(row)
        self._rows.append(row)
        self.summary["steps"] = self.step
        self._tell("step", row)
        return row

    def _write_controller(self, k, res, from_step, seconds) -> None:
        t = self.task
        folder = str(k)
        self.record.write_json(spec_to_document(t.spec), folder, "spec.json")
        self.record.write_json(res.explicit_doc, folder, "strategy.json", compact=True)
        self.record.write_json(map_to_json(self.map), folder, "map.json")
        state = t.initial_state
        meta = {"controller": k, "from_step": from_step, "goal_order": list(t.goal_ids),
                "groups": {g: list(m) for g, m in t.groups},
                "group_overrides": {g: list(m) for g, m in t.group_overrides},
                "initial_state": None if state is None else
                {"location": state.location, "values": dict(state.values)},
                "locations": list(t.topology.locations),
                "region_encoding": t.region_encoding,
                "location_variable": location_variable(t), "semantics": res.semantics,
                "min_width": self.loaded.min_width,
                "states": res.explicit.states, "synthesis_seconds":
                    {k: round(v, 4) for k, v in res.seconds.items()}}
        self.record.write_json(meta, folder, "controller.json")
        self._docs[k] = {"spec": t.spec, "strategy": res.explicit_doc,
                         "map": map_to_json(self.map), "controller": meta}
        self.summary["controllers"].append({"controller": k, "from_step": from_step,
                                            "states": res.explicit.states,
                                            "goals": list(t.goal_ids)})

    def _checkpoint(self) -> None:
        self.record.sync()
        snap = getattr(self.binding, "snapshot", None)
        self.record.write_json(self.summary, "summary.json")
        self.record.write_json({"step": self.step, "controller": self.k,
                                "state": self.state, "trace_lines": self.step + 1,
                                "binding": snap() if snap is not None else None,
                                "summary": self.summary, "rng": list(self.rng.getstate()[1]),
                                "rng_version": self.rng.getstate()[0],
                                "rng_gauss": self.rng.getstate()[2]},
                               "checkpoint.json")

    def _restore(self) -> None:
        cp = self.record.read_json("checkpoint.json")
        self.summary = cp["summary"]
        self.k = cp["controller"]
        meta = self.record.read_json(str(self.k), "controller.json")
        base = self.loaded.compiled
        self.map = map_from_json(self.record.read_json(str(self.k), "map.json"),
                                 self.loaded.map.name)
        if self.k == 0:
            self.task = base
        else:
            from ..lang import recompile
            topo = map_topology(self.map, self.loaded.min_width, base.program.locatives)
            st = meta["initial_state"]
            self.task = recompile(base, topology=topo,
                                  groups={g: tuple(m) for g, m in
                                          meta["group_overrides"].items()} or None,
                                  initial_state=InitialState(st["location"],
                                                             tuple(sorted(st["values"].items()))),
                                  goal_order=tuple(meta["goal_order"]))
        if list(self.task.goal_ids) != meta["goal_order"]:
            raise InputError("--resume: the task no longer compiles to the controller's"
                             " specification", self.record.file(str(self.k)))
        self.controller = Controller(self.record.read_json(str(self.k), "strategy.json"),
                                     self.task)
        self.state, self.step = cp["state"], cp["step"]
        self.rng.setstate((cp["rng_version"], tuple(cp["rng"]), cp["rng_gauss"]))
        if cp["binding"] is not None:
            self.binding.restore(cp["binding"])
        self.record.open_trace(keep_lines=cp["trace_lines"])
        self._docs[self.k] = self._controller_documents(self.k)
        self._rows = [r for r in self.record.read_trace() if r["controller"] == self.k]
        # The summary's controllers and re-syntheses are those of the
        # checkpoint; folders written after it are written again.

    def _picture(self) -> None:
        try:
            from .picture import draw_run
        except ImportError:       # pragma: no cover - matplotlib is optional
            return
        try:
            draw_run(self.map, self.record.read_trace(), self.summary,
                     self.record.file("final_map.png"), self.loaded.min_width,
                     refused=self._refused_regions())
        except ImportError:
            self._warn_once("matplotlib is not installed: no final_map.png")

    def _refused_regions(self) -> list:
        """The regions found but not added (refused, or unrealizable)."""
        from ..maps import make_region
        items = self.summary["refused"] + [e for e in self.summary["resyntheses"]
                                           if not e["realizable"]]
        return [make_region(e["region"], e["polygon"]) for e in items]
