"""Bindings: how a running controller meets a robot (paper Sec. II-C).

At each step the explorer reads the sensors through its binding, takes the
controller's transition, sets the actions and tells the motion layer which
region to go to.  A :class:`Binding` is those four things plus a clock; a
user drives a real robot or another simulator by writing one
(``docs/running.md`` shows a custom binding).  :class:`ScriptedBinding`
reads an events file (:mod:`gr1kit.run.events`): the robot moves from
region to region at once, and the sensors read what the script says.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from .events import Discovery, Script

__all__ = ["Binding", "Reading", "ScriptedBinding"]


@dataclass(frozen=True)
class Reading:
    """What the sensors read for the next transition.

    Attributes
    ----------
    values : dict
        Every sensor variable -> bool.
    discovery : Discovery or None
        A region the new-region sensor found (its sensor reads true in
        ``values``).
    """

    values: dict
    discovery: Discovery | None = None


@runtime_checkable
class Binding(Protocol):
    """The robot, as the explorer sees it.

    The explorer calls, in this order: :meth:`start` once, then per step
    :meth:`sense`, :meth:`act`, :meth:`move`; and :meth:`reset` when
    Algorithm 1 resets the new-region sensor after a break.  The region
    names are those of the task's map (and of the regions found).
    """

    def start(self) -> dict:
        """The sensors' values at step 0 (the explorer then picks the
        initial state and calls :meth:`act` and :meth:`move` for it)."""

    def sense(self, step: int, region: str) -> Reading:
        """The sensors' values for the transition into state ``step``, the
        robot being in ``region`` (where state ``step - 1`` put it)."""

    def act(self, step: int, actions: dict) -> None:
        """Set the actions (action variable -> bool) of state ``step``."""

    def move(self, step: int, region: str) -> None:
        """Drive to ``region`` (adjacent to the current one, or the same)."""

    def reset(self, sensor: str) -> None:
        """The new-region sensor ``sensor`` has been handled: read false."""

    def clock(self) -> float:
        """The binding's time, in seconds (simulated or real)."""


class ScriptedBinding:
    """A :class:`Binding` that plays an events file.

    Motion is immediate (the robot is in the region it was sent to at the
    next step) and every step takes one second of the clock.  Deterministic:
    the same script gives the same readings for the same path.
    :meth:`snapshot` and :meth:`restore` carry its state across a
    checkpoint.
    """

    def __init__(self, script: Script):
        self.script = script
        self._latched = dict(script.initial)
        self._fired = set()          # indices of set and discover events done
        self._region = None
        self._previous = None
        self._step = 0
        self._pending = {}           # sensor -> value until reset

    def start(self) -> dict:
        self._step = 0
        return self._values(0)

    def _values(self, step: int) -> dict:
        values = dict(self._latched)
        for e in self.script.events:
            if e.kind == "hold" and e.from_step <= step \
                    and (e.until_step is None or step <= e.until_step) \
                    and (e.within is None or e.within == self._region):
                values.update(e.values)
        values.update(self._pending)
        return values

    def sense(self, step: int, region: str) -> Reading:
        entered = region != self._previous or step == 1
        found = None
        for e in self.script.events:
            if e.index in self._fired:
                continue
            if e.kind == "set":
                due = (e.at_step == step if e.at_step is not None else
                       entered and e.on_entering == region and step > e.after_step)
                if due:
                    self._fired.add(e.index)
                    self._latched.update(e.values)
            elif e.kind == "discover" and found is None and e.in_region == region \
                    and step > e.after_step:
                self._fired.add(e.index)
                found = e.discovery
                self._pending[found.sensor] = True
        self._region = region
        return Reading(self._values(step), found)

    def act(self, step: int, actions: dict) -> None:
        self._step = step

    def move(self, step: int, region: str) -> None:
        if self._region is None:          # placed at step 0
            self._previous = region
        else:
            self._previous = self._region
        self._region = region

    def reset(self, sensor: str) -> None:
        self._pending.pop(sensor, None)

    def clock(self) -> float:
        return float(self._step)

    def snapshot(self) -> dict:
        """The binding's state, as JSON."""
        return {"latched": self._latched, "fired": sorted(self._fired),
                "region": self._region, "previous": self._previous, "step": self._step,
                "pending": self._pending}

    def restore(self, snap: dict) -> None:
        """Go back to a :meth:`snapshot`."""
        self._latched = dict(snap["latched"])
        self._fired = set(snap["fired"])
        self._region, self._previous = snap["region"], snap["previous"]
        self._step = snap["step"]
        self._pending = dict(snap["pending"])
