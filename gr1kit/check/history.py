"""Certified history: the obligations of a re-synthesis while exploring.

After every re-synthesis (paper Algorithm 1) the explorer asks this module,
which never imports the solver, to prove from the documents alone that:

``H1``
    the new controller satisfies the rewritten specification (its explicit
    strategy verified by :func:`~gr1kit.check.verify_strategy`);
``H2``
    its initial states are exactly the valuation captured at the break
    (the trace's state there with the new-region sensor and re-synthesize
    reset), and the rewritten initial condition allows that valuation and
    no other (z3);
``H3``
    its goal order is Algorithm 2's for the goal number at the break, and
    its goal counter starts at the first goal of that order, so no
    completed goal is demanded before the incomplete and new ones;
``H4``
    the map and the task only grew: the old regions and their adjacency
    unchanged, the new region adjacent (a face at least ``s*D`` wide) to
    the region the robot was in, each group its old members plus the new
    one for the trigger's group, and every sentence of the previous
    specification still present (but the initial conditions, which the
    captured state replaces);
``H5``
    an independent trace monitor: every step of the run, across
    controllers, satisfies the safety part of the specification in force
    (z3), moves only between adjacent regions of the map in force, follows
    its controller, and the goal counters and the run's record of completed
    goals are those the specifications' goals give.

:func:`check_resynthesis` checks one re-synthesis (the explorer calls it
each time); :func:`verify_history` re-checks a whole run directory from
its files (``gr1kit verify --history DIR``).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

import z3
from shapely import unary_union
from shapely.geometry import Polygon
from shapely.ops import linemerge

from ..errors import InputError
from ..formats.jsonspec import spec_from_document
from ..logic.ast import Var, postorder
from ..logic.spec import GR1Spec
from ._solving import is_sat
from .z3_encoding import Closing, IntEncoding
from .explicit import verify_strategy

__all__ = ["HISTORY_OBLIGATIONS", "Obligation", "HistoryResult", "check_resynthesis",
           "verify_history", "algorithm2_order"]

HISTORY_OBLIGATIONS = ("H1", "H2", "H3", "H4", "H5")
_RESYNTHESIZE = "re_synthesize"
_MAX_LISTED = 5


@dataclass
class Obligation:
    """One obligation's outcome: ``passed`` and, if not, why (``failures``)."""

    name: str
    failures: list = field(default_factory=list)
    checked: int = 0

    @property
    def passed(self) -> bool:
        return not self.failures

    def fail(self, text: str) -> None:
        self.failures.append(text)

    @property
    def summary(self) -> str:
        if self.passed:
            return f"{self.name} passed ({self.checked} checked)"
        more = len(self.failures) - _MAX_LISTED
        return (f"{self.name} FAILED: " + "; ".join(self.failures[:_MAX_LISTED])
                + (f"; and {more} more" if more > 0 else ""))

    def to_json(self) -> dict:
        return {"passed": self.passed, "checked": self.checked,
                "failures": self.failures[:50], "summary": self.summary}


@dataclass
class HistoryResult:
    """The obligations H1-H5 of one re-synthesis or of a whole run."""

    obligations: dict

    @property
    def passed(self) -> bool:
        return all(o.passed for o in self.obligations.values())

    def to_json(self) -> dict:
        out = {"passed": self.passed}
        out.update({k: o.to_json() for k, o in self.obligations.items()})
        return out

    def describe(self) -> str:
        lines = [f"history: {'certified' if self.passed else 'FAILED'}"]
        lines += [f"  {o.summary}" for o in self.obligations.values()]
        return "\n".join(lines)


def algorithm2_order(goals, goal_number: int, new, order: str) -> list:
    """Algorithm 2 of the paper, written here again (the checker trusts no
    solver code): completed goals (before ``goal_number``) last; the new
    goals first (``dfs``) or after the incomplete ones (``bfs``)."""
    fresh = [g for g in dict.fromkeys(new)]
    done = [g for g in goals[:goal_number] if g not in fresh]
    todo = [g for g in goals[goal_number:] if g not in fresh]
    return fresh + todo + done if order == "dfs" else todo + fresh + done


# ------------------------------------------------------------------- pieces

class _Monitor:
    """Truth of a specification's formulas on valuations, decided by z3."""

    def __init__(self, spec):
        self.spec = spec
        self.enc = IntEncoding(spec)
        self._closings = {}
        self._cache = {}

    def holds(self, conj, cur: dict, nxt: dict | None = None) -> bool:
        got = self._closings.get(conj.id)
        if got is None:
            vs = sorted({(n.name, n.primed) for n in postorder(conj.formula)
                         if isinstance(n, Var)})
            got = self._closings[conj.id] = (Closing(self.enc, conj.formula, vs), vs)
        truth, vs = got
        values = tuple((nxt if primed else cur)[name] for name, primed in vs)
        key = (conj.id, values)
        hit = self._cache.get(key)
        if hit is None:
            hit = self._cache[key] = truth(values)
        return hit


def _spec(doc):
    """A specification: parsed from its ``gr1kit-spec`` document, or given."""
    return doc if isinstance(doc, GR1Spec) else spec_from_document(doc)


def _polygon(item) -> Polygon:
    return Polygon([tuple(p) for p in item["polygon"]])


def _regions(map_doc) -> dict:
    return {r["name"]: _polygon(r) for r in map_doc["regions"]}


def _door(a: Polygon, b: Polygon) -> float:
    """The longest shared stretch of boundary of ``a`` and ``b``."""
    # The part of a's boundary within a hair of b: coordinates read back
    # from a file rarely put one region's vertex exactly on another's edge.
    hair = 1e-9 * max(1.0, *(abs(c) for c in a.bounds + b.bounds))
    common = a.boundary.intersection(b.buffer(hair, quad_segs=2))
    if common.is_empty:
        return 0.0
    lines = [g for g in getattr(common, "geoms", [common]) if g.geom_type in
             ("LineString", "MultiLineString")]
    if not lines:
        return 0.0
    merged = linemerge(unary_union(lines)) if len(lines) > 1 or \
        lines[0].geom_type == "MultiLineString" else lines[0]
    return max(float(g.length) for g in getattr(merged, "geoms", [merged]))


def _adjacent(regions: dict, width: float) -> set:
    """The pairs of regions sharing a door at least ``width`` wide (only
    pairs whose boxes meet are measured)."""
    from shapely import STRtree
    names = sorted(regions)
    polys = [regions[n] for n in names]
    tree = STRtree(polys)
    out = set()
    for i, p in enumerate(polys):
        for j in tree.query(p.buffer(1e-9 * max(1.0, *(abs(c) for c in p.bounds)))):
            j = int(j)
            if j > i and _door(p, polys[j]) >= width * (1 - 1e-9):
                out.add(frozenset((names[i], names[j])))
    return out


def _sentences(spec) -> set:
    """The user's sentences behind the safety and liveness conjuncts (the
    initial conditions are replaced by the captured state, by design)."""
    return {(c.source.line, c.source.sentence) for part, c in spec.conjuncts()
            if c.source.sentence and part not in ("env_init", "sys_init")}


def _init_allows_only(spec, valuation) -> list:
    """Failures of: env init & sys init hold of ``valuation`` and of no other."""
    enc = IntEncoding(spec)
    init = z3.And([enc.formula(c.formula) for c in spec.env_init + spec.sys_init] or
                  [z3.BoolVal(True)])
    ranges = [enc.types()]
    same = z3.And([enc.var(v.name) == enc.value(v.name, valuation[v.name])
                   for v in spec.variables] or [z3.BoolVal(True)])
    out = []
    s = z3.Solver()
    s.add(init, same)
    if not is_sat(s):
        out.append("the rewritten initial condition does not allow the captured state")
    s = z3.Solver()
    s.add(init, z3.Not(same), *ranges)
    if is_sat(s):
        m = s.model()
        other = {v.name: m.eval(enc.var(v.name), model_completion=True) for v in spec.variables}
        diff = [n for n in other if str(other[n]).lower() != str(valuation[n]).lower()]
        out.append("the rewritten initial condition also allows another state"
                   f" (differing in {', '.join(diff[:5])})")
    return out


# --------------------------------------------------------------- obligations

def check_resynthesis(before: dict, after: dict, entry: dict, trace: list, run: dict,
                      verify: bool = False) -> HistoryResult:
    """Check H1-H5 for one re-synthesis.

    Parameters
    ----------
    before, after : dict
        The controller folders' documents: ``spec``, ``strategy``, ``map``
        and ``controller`` (``docs/formats/run.md``), before and after
        (``spec`` a ``gr1kit-spec`` document or the parsed specification).
    entry : dict
        The summary's record of the re-synthesis.
    trace : list of dict
        The trace of the replaced controller's run, from its first state (or
        earlier) to the resumed controller's first state.
    run : dict
        ``run.json`` (the order, the robot's ``min_width``).
    verify : bool
        Check H1 with z3 here; otherwise H1 is the explorer's own z3
        verification, recorded in ``entry["verified"]``.
    """
    ob = {name: Obligation(name) for name in HISTORY_OBLIGATIONS}
    spec0 = _spec(before["spec"])
    spec1 = _spec(after["spec"])
    meta0, meta1 = before["controller"], after["controller"]
    strat1 = after["strategy"]
    # H1
    if verify:
        res = verify_strategy(spec1, strat1, meta1.get("semantics"))
        ob["H1"].checked = 1
        if not res.ok:
            ob["H1"].fail(res.summary())
    else:
        ob["H1"].checked = 1
        if entry.get("verified") is not True:
            ob["H1"].fail("the new controller was not verified by z3")
    # The break and the resumed state, from the trace.
    rows = {r["step"]: r for r in trace}
    brk, resumed = rows.get(entry["step"]), rows.get(entry["step"] + 1)
    if brk is None or resumed is None:
        ob["H2"].fail(f"the trace has no step {entry['step']} or {entry['step'] + 1}")
        return HistoryResult(ob)
    sensor = entry["sensor"]
    old = dict(brk["valuation"])
    if not old.get(_RESYNTHESIZE, False) or not old.get(sensor, False):
        ob["H2"].fail(f"step {entry['step']} is no break: re-synthesize and {sensor} are not"
                      " both on")
    old[sensor] = False
    if _RESYNTHESIZE in old:
        old[_RESYNTHESIZE] = False
    captured = _captured(old, brk["region"], spec0, spec1, meta0, meta1)
    # H2
    _check_initial(ob["H2"], spec1, strat1, captured, resumed)
    # H3
    goals0 = [c.id for c in spec0.sys_liveness]
    goals1 = [c.id for c in spec1.sys_liveness]
    gamma = brk["goal"]
    new = [g for g in goals1 if g not in goals0]
    want = algorithm2_order(goals0, gamma, new, run["options"]["order"])
    ob["H3"].checked = 1 + len(strat1["initial"])
    if goals1 != want:
        ob["H3"].fail(f"goal order {goals1} is not Algorithm 2's {want} (goal number"
                      f" {gamma}, order {run['options']['order']})")
    if set(goals0) - set(goals1):
        ob["H3"].fail(f"goals lost: {sorted(set(goals0) - set(goals1))}")
    states1 = {s["id"]: s for s in strat1["states"]}
    for i in strat1["initial"]:
        if states1[i]["goal"] != 0:
            ob["H3"].fail(f"initial state {i} has goal counter {states1[i]['goal']}, not 0")
    # H4
    _check_growth(ob["H4"], before, after, entry, spec0, spec1, run)
    # H5 over the trace so far
    _monitor(ob["H5"], trace, {meta0["controller"]: before, meta1["controller"]: after},
             None, run)
    return HistoryResult(ob)


def _captured(old: dict, location: str, spec0, spec1, meta0, meta1) -> dict:
    """The state at the break over the new specification's variables: the
    old variables keep their values, the location is the same place in
    the new encoding, and a variable the old specification did not have
    (a new region's one-hot bit, a memory proposition made for it) is false."""
    var0, var1 = meta0.get("location_variable"), meta1.get("location_variable")
    locs1 = meta1["locations"]
    names0 = {v.name for v in spec0.variables}
    out = {}
    for v in spec1.variables:
        if var1 is not None and v.name == var1:
            out[v.name] = locs1.index(location)
        elif var1 is None and v.name in locs1:
            out[v.name] = v.name == location
        elif v.name in names0 and v.name != var0:
            out[v.name] = old[v.name]
        else:
            out[v.name] = False
    return out


def _check_initial(o, spec1, strat1, captured, resumed) -> None:
    states = {s["id"]: s for s in strat1["states"]}
    o.checked = len(strat1["initial"]) + 2
    if not strat1["initial"]:
        o.fail("the new controller has no initial state")
    for i in strat1["initial"]:
        if states[i]["valuation"] != captured:
            diff = sorted(n for n in captured if states[i]["valuation"].get(n) != captured[n])
            o.fail(f"initial state {i} differs from the captured state in {', '.join(diff)}")
    if resumed["valuation"] != captured:
        o.fail("the run did not resume from the captured state")
    for text in _init_allows_only(spec1, captured):
        o.fail(text)


def _check_growth(o, before, after, entry, spec0, spec1, run) -> None:
    width = run["min_width"]
    r0, r1 = _regions(before["map"]), _regions(after["map"])
    name = entry["region"]
    o.checked = len(r0) + 3
    for n, p in r0.items():
        if n not in r1:
            o.fail(f"region {n} is gone")
        elif not p.equals(r1[n]):
            o.fail(f"region {n} changed shape")
    added = set(r1) - set(r0)
    if added != {name}:
        o.fail(f"the map gained {sorted(added)}, not just {name}")
        return
    a0 = _adjacent(r0, width)
    a1 = {e for e in _adjacent(r1, width) if name not in e}
    if a0 != a1:
        o.fail("the adjacency of the old regions changed: "
               + ", ".join("-".join(sorted(e)) for e in a0 ^ a1))
    here = entry["location"]
    cover = [n for n in r0 if n == here]
    if not any(_door(r0[n], r1[name]) >= width * (1 - 1e-9) for n in cover):
        o.fail(f"{name} shares no door of width >= {width:g} with {here}, where it was found")
    if r1[name].intersection(unary_union(list(r0.values()))).area \
            > 1e-9 * max(1.0, r1[name].area):
        o.fail(f"{name} overlaps the known map")
    g0 = before["controller"]["groups"]
    g1 = after["controller"]["groups"]
    for g, members in g0.items():
        want = members + [name] if g == entry.get("group") else members
        if g1.get(g) != want:
            o.fail(f"group {g} is {g1.get(g)}, not {want}")
    lost = _sentences(spec0) - _sentences(spec1)
    for line, text in sorted(lost, key=str)[:_MAX_LISTED]:
        o.fail(f"sentence lost: line {line}: {text!r}")


def _monitor(o, trace, controllers: dict, summary, run) -> None:
    """H5 over ``trace`` (rows of controllers in ``controllers`` only)."""
    width = run["min_width"]
    cache = {}

    def info(k):
        if k not in cache:
            docs = controllers[k]
            spec = _spec(docs["spec"])
            regions = _regions(docs["map"])
            states = {s["id"]: s for s in docs["strategy"]["states"]}
            cache[k] = (spec, _Monitor(spec), (set(regions), _adjacent(regions, width)),
                        states)
        return cache[k]

    completed = []
    prev = None
    for row in trace:
        k = row["controller"]
        if k not in controllers:
            prev = None
            continue
        spec, mon, adjacent, states = info(k)
        st = states.get(row["state"])
        if st is None or st["valuation"] != row["valuation"] or st["goal"] != row["goal"]:
            o.fail(f"step {row['step']}: not state {row['state']} of controller {k}")
        if prev is not None and prev["controller"] == k:
            o.checked += 1
            cur, nxt = prev["valuation"], row["valuation"]
            if row["state"] not in states.get(prev["state"], {}).get("successors", ()):
                o.fail(f"step {row['step']}: not a transition of controller {k}")
            for c in spec.env_safety:
                if not mon.holds(c, cur, nxt):
                    o.fail(f"step {row['step']}: the sensors broke assumption {c.id}")
            for c in spec.sys_safety:
                if not mon.holds(c, cur, nxt):
                    o.fail(f"step {row['step']}: safety {c.id} violated")
            a, b = prev["region"], row["region"]
            if a != b and not _moves_ok(adjacent, a, b):
                o.fail(f"step {row['step']}: moved {a} -> {b}, which are not adjacent")
            goals = spec.sys_liveness
            j = prev["goal"]
            met = not goals or mon.holds(goals[j], cur, nxt)
            want = (j + 1) % max(1, len(goals)) if met else j
            if row["goal"] != want:
                o.fail(f"step {row['step']}: goal counter {row['goal']}, the goals give {want}")
            if met and goals:
                completed.append({"step": row["step"], "controller": k, "goal": goals[j].id})
        prev = row
    if summary is not None and summary.get("completed_goals") != completed:
        o.fail("the summary's completed goals differ from those the trace meets")


def _moves_ok(doors, a: str, b: str) -> bool:
    """Whether the move ``a -> b`` is along a door (``doors`` = the map's
    region names and adjacent pairs).  When the locations are cells of an
    overlay (locative phrases) rather than the map's regions, the
    strategy's motion constraints decide (H1)."""
    names, adjacent = doors
    if a not in names or b not in names:
        return True
    return frozenset((a, b)) in adjacent


def verify_history(path: str) -> HistoryResult:
    """Re-check a run directory from its files alone (``gr1kit verify --history``).

    H1 for every controller (z3, explicit strategies), H2-H4 for every
    re-synthesis, H5 over the whole trace with the summary's record of
    completed goals.

    Raises
    ------
    InputError
        Not a run directory, or a file missing or malformed.
    """
    from ..files import read_json, read_jsonl

    def load(*parts):
        return read_json(os.path.join(path, *parts))
    if not os.path.isfile(os.path.join(path, "run.json")):
        raise InputError("not a run directory (no run.json)", path)
    run = load("run.json")
    summary = load("summary.json")
    trace = read_jsonl(os.path.join(path, "trace.jsonl"))
    trace = trace[:summary["steps"] + 1]
    controllers = {}
    for c in summary["controllers"]:
        k = c["controller"]
        controllers[k] = {name: load(str(k), f"{name}.json")
                          for name in ("spec", "strategy", "map", "controller")}
    ob = {name: Obligation(name) for name in HISTORY_OBLIGATIONS}
    for k, docs in controllers.items():
        spec = _spec(docs["spec"])
        res = verify_strategy(spec, docs["strategy"], docs["controller"].get("semantics"))
        ob["H1"].checked += 1
        if not res.ok:
            ob["H1"].fail(f"controller {k}: {res.summary()}")
    for e in summary["resyntheses"]:
        if not e.get("realizable"):
            continue
        k0, k1 = e["controller"], e["new_controller"]
        one = check_resynthesis(controllers[k0], controllers[k1], dict(e, verified=True),
                                trace, run)
        for name in ("H2", "H3", "H4"):
            ob[name].checked += one.obligations[name].checked
            ob[name].failures += [f"step {e['step']}: {f}"
                                  for f in one.obligations[name].failures]
    _monitor(ob["H5"], trace, controllers, summary, run)
    return HistoryResult(ob)
