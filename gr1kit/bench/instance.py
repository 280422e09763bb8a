"""One random map expansion with its task: a floor plan, a known map, the
order its other regions are found in, and the task and events files that
the explorer runs (``docs/bench.md``).

:func:`make_instance` draws everything from one seed: the plan
(:func:`~gr1kit.bench.floorplan.floor_plan`), each region's group (the
template's), the known map around a room the robot starts in, and the
order of the finds, each from a site of the template
(:func:`~gr1kit.bench.expansion.reveal_order`).  The task file holds the
known map inline; the events file lists the finds in that order, each
``in_region`` its site.  The robot finds a region the first time it is in
its site after the site is known, so when two finds wait on sites known
at once the run may meet them in the other order; each is adjacent to the
known map when found either way (Definition 6).

Examples
--------
>>> inst = make_instance(8, 3, "patrol", seed=2)
>>> len(inst.expansion.known), len(inst.expansion.reveals)
(3, 5)
>>> inst.task["initial_region"] == inst.expansion.start
True
"""
from __future__ import annotations

import json
import os
import random
from dataclasses import dataclass

import networkx as nx

from ..errors import InputError
from ..maps import Map, adjacency_graph, map_to_json
from .expansion import Expansion, grow_known, reveal_order
from .floorplan import HALL, ROOM, FloorPlan, floor_plan
from .templates import TARGET, Template, template

__all__ = ["Instance", "make_instance", "write_instance", "ROBOT", "steps_bound"]

#: The robot of every instance: ``D`` and ``s`` (``s*D`` = 0.5, the plans' narrowest door).
ROBOT = {"size": 0.4, "safety_factor": 1.25}


@dataclass(frozen=True)
class Instance:
    """A map expansion and its task.

    Attributes
    ----------
    seed : int
    plan : FloorPlan
    expansion : Expansion
    template : Template
    order : {"dfs", "bfs"}
    groups : tuple of (str, tuple of str)
        Each group's members in the known map.
    roles : tuple of (str, str)
        Each region's group, in the map's order.
    task, events : dict
        The ``gr1kit-task`` and ``gr1kit-events`` documents.
    """

    seed: int
    plan: FloorPlan
    expansion: Expansion
    template: Template
    order: str
    groups: tuple
    roles: tuple
    task: dict
    events: dict

    @property
    def regions(self) -> int:
        """The number of regions of the whole map."""
        return len(self.plan.map.regions)


def steps_bound(plan: FloorPlan, expansion: Expansion) -> int:
    """Return a step bound that leaves the robot time to meet every find.

    After each re-synthesis the robot's goals take it round the known map
    in at most about two steps per known region (a tour of a tree), and
    each site is on that round; twice that, plus a margin.
    """
    known = len(expansion.known)
    return 10 + sum(4 * (known + i) for i in range(len(expansion.reveals) + 1))


def make_instance(regions: int, known: int, template_name: str, seed: int,
                  order: str = "dfs", rng=None) -> Instance:
    """Draw the instance of ``seed``: ``regions`` regions, ``known`` of them known.

    ``rng`` (a :class:`random.Random`, or hypothesis's ``randoms()``) makes
    every choice instead of ``random.Random(seed)``; ``seed`` then only
    names the task.

    Raises
    ------
    InputError
        ``known`` out of ``1..regions``, an unknown template or order, or
        a known map too small for the template's groups.
    """
    t = template(template_name)
    if order not in ("dfs", "bfs"):
        raise InputError(f"no order {order!r}; choose dfs or bfs")
    if not 1 <= known <= regions:
        raise InputError(f"the known map needs 1 to {regions} regions, not {known}")
    rng = random.Random(seed) if rng is None else rng
    plan = floor_plan(regions, rng)
    need = max(1, len(t.required))   # the initial region is a room
    start = _start(plan, need, rng)
    known_names = grow_known(plan.map, known, rng, start, min_width=plan.min_width,
                             prefer=lambda k, near: _prefer(plan, start, k, near, need))
    roles = _roles(plan, t, known_names, start, rng)
    patrolled = set(t.patrolled)
    reveals = reveal_order(plan.map, known_names, rng, min_width=plan.min_width,
                           sites=lambda name: roles[name] in patrolled)
    e = Expansion(start, known_names, reveals)
    groups = tuple((g, tuple(n for n in known_names if roles[n] == g)) for g in t.groups)
    target = next((n for n in known_names if roles[n] == TARGET), None)
    return Instance(seed, plan, e, t, order, groups,
                    tuple((n, roles[n]) for n in plan.map.names),
                    _task(plan, e, t, groups, target, order, seed), _events(plan, e, t, roles))


def _start(plan: FloorPlan, need: int, rng) -> str:
    """A room to start in; with ``need`` > 1, one whose hall has another
    room when there is one (so that a small known map holds ``need`` rooms)."""
    rooms = plan.names(ROOM)
    if not rooms:
        return plan.names(HALL)[0]
    if need > 1:
        shared = [r for r in rooms
                  if sum(plan.hall_of(m) == plan.hall_of(r) for m in rooms) > 1]
        rooms = shared or rooms
    return rooms[rng.randrange(len(rooms))]


def _prefer(plan, start, known, near, need):
    """The next known region: first the hall the initial room opens onto;
    only rooms whose hall is known (so the known map never needs a room
    to pass through); while the known map has fewer than ``need`` rooms, a
    room, else a hall that leads to an unknown room."""
    if plan.kind(start) == ROOM and plan.hall_of(start) in near:
        return [plan.hall_of(start)]
    near = [n for n in near if plan.kind(n) == HALL or plan.hall_of(n) in known] or near
    if sum(plan.kind(n) == ROOM for n in known) >= need:
        return near
    rooms = [n for n in near if plan.kind(n) == ROOM]
    if rooms:
        return rooms
    leads = [n for n in near if any(plan.kind(m) == ROOM and m not in known
                                    for m in plan.neighbours(n))]
    return leads or near


def _roles(plan: FloorPlan, t: Template, known, start, rng) -> dict:
    """Each region's group: halls the hall group; the initial room, then
    other known rooms, fill the template's required roles (the target a
    room the known map does not need to pass through: it may be closed);
    every other room drawn by the template's weights."""
    roles = {n: t.hall_group for n in plan.names(HALL)}
    groups = [g for g, _ in t.room_groups]
    weights = [w for _, w in t.room_groups]
    wanted = list(t.required)
    if plan.kind(start) == ROOM:
        roles[start] = wanted.pop(0) if wanted else rng.choices(groups, weights)[0]
    cut = set(nx.articulation_points(adjacency_graph(
        Map(tuple(plan.map.region(n) for n in known)), plan.min_width)))
    for role in wanted:
        free = [n for n in known if plan.kind(n) == ROOM and n not in roles
                and (role != TARGET or n not in cut)]
        if not free:
            raise InputError(f"template {t.name} needs rooms for {', '.join(t.required)} in"
                             f" the known map; this one ({', '.join(known)}) has too few:"
                             " know more regions")
        roles[free[rng.randrange(len(free))]] = role
    for name in plan.names(ROOM):
        if name not in roles:
            roles[name] = rng.choices(groups, weights)[0]
    return roles


def _task(plan, e, t, groups, target, order, seed) -> dict:
    doc = map_to_json(plan.map)
    doc["regions"] = [r for r in doc["regions"] if r["name"] in e.known]
    g = dict(groups)
    return {"format": "gr1kit-task", "version": 1,
            "name": f"{t.name}-{len(plan.map.regions)}-{seed}",
            "description": f"{t.title} on a random floor plan of {len(plan.map.regions)}"
                           f" regions, {len(e.known)} known (gr1kit.bench, seed {seed})",
            "map": doc, "robot": dict(ROBOT),
            "sensors": list(t.sensors), "actions": list(t.actions), "customs": list(t.customs),
            "initial_region": e.start, "english": t.english(g, target),
            "options": {"encoding": "onehot", "semantics": "robotics", "exploration": order}}


def _events(plan, e, t, roles) -> dict:
    rings = {r["name"]: r["polygon"] for r in map_to_json(plan.map)["regions"]}
    return {"format": "gr1kit-events", "version": 1, "steps": steps_bound(plan, e),
            "events": [{"in_region": r.site,
                        "discover": {"sensor": t.sensor(roles[r.region]), "region": r.region,
                                     "polygon": rings[r.region]}}
                       for r in e.reveals]}


def write_instance(inst: Instance, folder: str) -> tuple:
    """Write ``task.json`` and ``events.json`` into ``folder``; return their paths."""
    os.makedirs(folder, exist_ok=True)
    paths = (os.path.join(folder, "task.json"), os.path.join(folder, "events.json"))
    for doc, path in zip((inst.task, inst.events), paths):
        with open(path, "w", encoding="utf-8") as fh:
            json.dump(doc, fh, indent=1)
            fh.write("\n")
    return paths
