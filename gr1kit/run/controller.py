"""A controller: an explicit strategy run step by step (paper Sec. II-C).

The automaton's states carry a valuation of every variable and a goal
number (``docs/formats/strategy.md``); from a state, each input the
environment may give leads to one successor.  :class:`Controller` indexes
the successors by input and reads a state as the robot sees it: its
location, its actions and the goal it is heading to.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError

__all__ = ["Controller", "StateView"]


@dataclass(frozen=True)
class StateView:
    """A state of a controller as the robot sees it.

    Attributes
    ----------
    id : int or str
        The state's id in the strategy document.
    valuation : dict
        Every variable's value.
    location : str
        Where the robot is.
    goal : int
        The goal number ``gamma_r(q)``: the index, in the controller's goal
        order, of the system goal the state is heading to.
    """

    id: object
    valuation: dict
    location: str
    goal: int


class Controller:
    """Step through an explicit strategy of a compiled task.

    Parameters
    ----------
    doc : dict
        A ``gr1kit-strategy`` document.
    task : CompiledTask
        The task the strategy was synthesized for (its variables, location
        encoding and goals).
    """

    def __init__(self, doc: dict, task):
        self.doc = doc
        self.task = task
        spec = task.spec
        self.env = tuple(v.name for v in spec.env_vars)
        self._states = {s["id"]: s for s in doc["states"]}
        self._by_input = {}
        for s in doc["states"]:
            table = {}
            for t in s["successors"]:
                v = self._states[t]["valuation"]
                table[tuple(v[n] for n in self.env)] = t
            self._by_input[s["id"]] = table
        self.locations = task.topology.locations
        self._location_of = _location_reader(task)
        self.goal_ids = tuple(c.id for c in spec.sys_liveness) or ("true",)

    def view(self, sid) -> StateView:
        """The state ``sid`` as a :class:`StateView`."""
        s = self._states[sid]
        val = s["valuation"]
        return StateView(sid, dict(val), self._location_of(val), s["goal"])

    def initial(self, inputs: dict, choose=min):
        """The initial state whose inputs are ``inputs``; ``choose`` picks
        among several (by default the least id).

        Raises
        ------
        InputError
            No initial state has these inputs: the task's initial
            conditions do not allow them.
        """
        key = tuple(inputs[n] for n in self.env)
        ok = [i for i in self.doc["initial"]
              if tuple(self._states[i]["valuation"][n] for n in self.env) == key]
        if not ok:
            shown = ", ".join(f"{n}={int(inputs[n])}" for n in self.env) or "none"
            raise InputError(f"the sensors' values at step 0 ({shown}) are not allowed by"
                             " the task's initial conditions")
        return choose(ok, key=str) if choose is min else choose(ok)

    def successor(self, sid, inputs: dict):
        """The state after ``sid`` on ``inputs``, or None when the
        environment's assumptions do not allow these inputs there."""
        return self._by_input[sid].get(tuple(inputs[n] for n in self.env))

    def outputs(self, sid) -> dict:
        """The actions and custom propositions of state ``sid`` (no location
        variables, no memory)."""
        val = self._states[sid]["valuation"]
        return {n: val[n] for n in _robot_props(self.task)}

    def goal_id(self, goal: int) -> str:
        return self.goal_ids[goal]

    def __len__(self) -> int:
        return len(self._states)


def _robot_props(task) -> tuple:
    from ..lang.model import var_name
    v = task.vocabulary
    return tuple(var_name(w) for w in v.actions + v.customs)


def _location_reader(task):
    """A function from a valuation to the robot's location."""
    locs = task.topology.locations
    if task.region_encoding == "int":
        var = next(v.name for v in task.spec.sys_vars if not v.is_bool
                   and v.name not in {m for m in task.memory})

        def read(val):
            return locs[val[var]]
        return read

    def read_onehot(val):
        for loc in locs:
            if val.get(loc):
                return loc
        raise AssertionError("a state in no location")  # location:init forbids it
    return read_onehot
