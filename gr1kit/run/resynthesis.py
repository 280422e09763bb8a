"""Algorithm 1 of the paper, the parts that rewrite the task.

When the controller activates *re-synthesize*, the explorer breaks and,
with the functions here: captures the robot's state as the new initial
condition with the new-region sensor and the action reset (lines 1-4,
:func:`capture`), adds the region found to the map after checking
Definitions 2 and 6 (line 5, :func:`grow`), and rewrites the task: the
trigger's group re-expanded with the new member, the motion constraints
regenerated, the goals in Algorithm 2's order for the recorded goal
number (lines 6-7, :func:`rewrite`).  Synthesis and certification (lines
8-9) are the explorer's (:mod:`gr1kit.run.explorer`).
"""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError
from ..lang import InitialState, order_goals, recompile
from ..lang.compiler import RESYNTHESIZE
from ..lang.model import var_name
from ..maps import add_region, shared_face_length, validate_region
from ..tasks import map_topology

__all__ = ["RegionRefused", "Growth", "capture", "grow", "rewrite", "captured_valuation",
           "location_variable", "in_new_terms"]


class RegionRefused(Exception):
    """A region found that the map cannot take (Definitions 2 and 6);
    ``reason`` says why in one line."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


@dataclass(frozen=True)
class Growth:
    """The map and topology with one region more.

    Attributes
    ----------
    map : Map
    topology : Topology
    region : str
        The new region's name.
    """

    map: object
    topology: object
    region: str


def captured_valuation(valuation: dict, sensor: str) -> dict:
    """``valuation`` with the new-region ``sensor`` and the re-synthesize
    action reset to false (Algorithm 1, line 1)."""
    out = dict(valuation)
    out[sensor] = False
    if RESYNTHESIZE in out:
        out[RESYNTHESIZE] = False
    return out


def capture(task, valuation: dict, location: str, sensor: str) -> InitialState:
    """The state at the break as an initial condition (Algorithm 1, lines 2-4).

    Every sensor, action, custom and memory proposition keeps its value in
    ``valuation`` but ``sensor`` and re-synthesize, which are reset; the
    robot is at ``location``.
    """
    v = task.vocabulary
    names = [var_name(w) for w in v.sensors + v.actions + v.customs] + list(task.memory)
    values = captured_valuation({n: valuation[n] for n in names}, sensor)
    return InitialState.of(location, **values)


def grow(loaded, m, region, location: str, task) -> Growth:
    """``m`` with ``region`` added, checked as the paper asks (line 5).

    The region must be a region by Definition 2 (simple, no holes, holding
    a disc of diameter ``s*D``), overlap no region or obstacle, and share a
    face at least ``s*D`` wide with the region the robot is in (the
    new-region sensor looks out from the current region, Sec. V-B; so the
    region is adjacent to the known map, Definition 6).

    Raises
    ------
    RegionRefused
        With the reason, naming the region.
    """
    width = loaded.min_width
    try:
        validate_region(region, width)
        grown = add_region(m, region, width, width)
    except InputError as exc:
        raise RegionRefused(exc.message) from None
    here = task.topology.covering().get(location, (location,))
    touching = [r for r in m.regions if r.name == location or r.name in here]
    if not any(shared_face_length(r.polygon, region.polygon) >= width * (1 - 1e-9)
               for r in touching):
        raise RegionRefused(f"new region {region.name!r} shares no face of at least s*D ="
                            f" {width:g} with {location!r}, where the robot found it"
                            " (Sec. V-B, Definition 6)")
    topo = map_topology(grown, width, task.program.locatives)
    return Growth(grown, topo, region.name)


def rewrite(task, growth: Growth | None, group: str | None, initial: InitialState,
            goal_number: int, order: str):
    """The task for the new controller (Algorithm 1, lines 5-7; Algorithm 2).

    Parameters
    ----------
    task : CompiledTask
        The running controller's task; its goal order is the controller's.
    growth : Growth or None
        The grown map, or None when no region is added.
    group : str or None
        The trigger's group, which gets the new region as a member.
    initial : InitialState
        The captured state.
    goal_number : int
        ``gamma_r(q)`` at the break.
    order : {"dfs", "bfs"}

    Returns
    -------
    (CompiledTask, tuple of str, tuple of str)
        The rewritten task, the ids of its new goals, and its goal order.
    """
    groups = None
    if growth is not None and group is not None:
        groups = {group: tuple(task.group_map.get(group, ())) + (growth.region,)}
    expanded = recompile(task, topology=growth.topology if growth is not None else None,
                         groups=groups, initial_state=initial)
    old = task.goal_ids
    new = tuple(g for g in expanded.goal_ids if g not in old)
    goal_order = order_goals(old, goal_number, new, order)
    return recompile(expanded, goal_order=goal_order), new, goal_order


def location_variable(task) -> str | None:
    """The integer variable of the robot's location (``int`` encoding), or
    None (``onehot``: one Boolean per location, named as the location)."""
    if task.region_encoding != "int":
        return None
    return next(v.name for v in task.spec.sys_vars if not v.is_bool)


def in_new_terms(captured: dict, task, location: str) -> dict:
    """The captured valuation over the rewritten task's variables.

    Old variables keep their values; the robot's location is ``location``
    in the new encoding (a new one-hot variable is false, the integer is
    the location's index among the new locations); a memory proposition
    made for the new region starts false.
    """
    locs = task.topology.locations
    var = location_variable(task)
    out = {}
    for v in task.spec.variables:
        if v.name == var:
            out[v.name] = locs.index(location)
        elif var is None and v.name in locs:
            out[v.name] = v.name == location
        elif v.name in captured:
            out[v.name] = captured[v.name]
        else:
            out[v.name] = False
    return out
