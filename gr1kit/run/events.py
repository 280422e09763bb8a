"""Events files (``"format": "gr1kit-events"``): a scripted world for a run.

An events file says what the robot's sensors read as it runs and what its
new-region sensor finds (paper Sec. III, V-B), step by step or on entering
a region, so that a run can be replayed exactly.  See
``docs/formats/events.md``; the JSON Schema is :data:`EVENTS_SCHEMA` (also
``docs/schemas/events.schema.json``)::

    {"format": "gr1kit-events", "version": 1, "steps": 60,
     "sensors": {"person": false},
     "events": [
       {"at_step": 12, "set": {"person": true}},
       {"on_entering": "r3", "after_step": 5, "set": {"person": false}},
       {"from_step": 40, "until_step": 50, "hold": {"hazardous": true}},
       {"in_region": "r2", "after_step": 3,
        "discover": {"sensor": "dangerousNewRegion", "region": "danger1",
                     "polygon": [[2, 4], [4, 4], [4, 6], [2, 6]]}}]}

Steps are the states of the run: step 0 is the initial state, and the
sensors' values at step ``k`` are the inputs of the transition into it.

``set``
    From step ``at_step`` on (or from the step after the robot enters
    ``on_entering``, later than ``after_step``), the sensors keep these
    values until another event sets them.
``hold``
    From ``from_step`` to ``until_step`` (inclusive; open-ended without it),
    and only while the robot is in ``in`` when given, the sensors read these
    values; afterwards they read what was last set.
``discover``
    The first step after ``after_step`` that follows a step with the robot
    in ``in_region``: the sensor named reads true, and the new-region
    sensor reports the region ``region`` with its polygon (in the map's
    coordinates).  Each discovery happens once, one per step, in the
    file's order.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError
from ..files import read_json
from ..formats.schemas import validate_document
from ..lang.model import var_name
from ..maps import is_identifier, make_region, validate_region

__all__ = ["EVENTS_FORMAT", "EVENTS_SCHEMA", "Script", "Event", "Discovery", "read_events",
           "script_from_document"]

EVENTS_FORMAT = "gr1kit-events"

_NAME = {"type": "string", "pattern": "^[A-Za-z_][A-Za-z0-9_]*(-[A-Za-z0-9_]+)*$"}
_VALUES = {"type": "object", "minProperties": 1,
           "propertyNames": {"pattern": "^[A-Za-z_][A-Za-z0-9_]*(-[A-Za-z0-9_]+)*$"},
           "additionalProperties": {"type": "boolean"}}
_STEP = {"type": "integer", "minimum": 0}
_POINT = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}

#: JSON Schema (2020-12) of an events file.
EVENTS_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "$id": "https://gr1kit.invalid/schemas/events.schema.json",
    "title": "gr1kit events",
    "description": "What a robot's sensors read during a scripted run, and the regions"
                   " its new-region sensor finds.",
    "type": "object",
    "required": ["format", "version"],
    "additionalProperties": False,
    "properties": {
        "format": {"const": EVENTS_FORMAT},
        "version": {"const": 1},
        "description": {"type": "string"},
        "steps": {"type": "integer", "minimum": 1,
                  "description": "The run's default step bound."},
        "sensors": {"type": "object", "additionalProperties": {"type": "boolean"},
                    "description": "Initial values (every other sensor starts false)."},
        "events": {"type": "array", "items": {"oneOf": [
            {"type": "object", "additionalProperties": False,
             "required": ["at_step", "set"],
             "properties": {"at_step": _STEP, "set": _VALUES, "note": {"type": "string"}}},
            {"type": "object", "additionalProperties": False,
             "required": ["on_entering", "set"],
             "properties": {"on_entering": _NAME, "after_step": _STEP, "set": _VALUES,
                            "note": {"type": "string"}}},
            {"type": "object", "additionalProperties": False,
             "required": ["from_step", "hold"],
             "properties": {"from_step": _STEP, "until_step": _STEP, "in": _NAME,
                            "hold": _VALUES, "note": {"type": "string"}}},
            {"type": "object", "additionalProperties": False,
             "required": ["in_region", "discover"],
             "properties": {
                 "in_region": _NAME, "after_step": _STEP, "note": {"type": "string"},
                 "discover": {"type": "object", "additionalProperties": False,
                              "required": ["sensor", "region", "polygon"],
                              "properties": {"sensor": _NAME, "region": _NAME,
                                             "polygon": {"type": "array", "items": _POINT,
                                                         "minItems": 3}}}}},
        ]}},
    },
}


@dataclass(frozen=True)
class Discovery:
    """A region the new-region sensor finds: the sensor that fires and the
    region (a :class:`~gr1kit.maps.Region`, not yet validated).

    ``details`` is what the sensor knows of the region (JSON values, e.g. a
    simulator's ``class``, ``width`` and ``depth``); the explorer copies it
    into the summary's record of the find.
    """

    sensor: str
    region: object
    details: tuple = ()


@dataclass(frozen=True)
class Event:
    """One item of the file's ``events``, in a normal form.

    ``kind`` is ``"set"``, ``"hold"`` or ``"discover"``; ``index`` its
    place in the file (``$.events[index]``).
    """

    index: int
    kind: str
    values: tuple = ()          # ((sensor variable, value), ...) for set and hold
    at_step: int | None = None
    on_entering: str | None = None
    after_step: int = -1
    from_step: int = 0
    until_step: int | None = None
    within: str | None = None   # hold: only while in this region
    in_region: str | None = None
    discovery: Discovery | None = None


@dataclass(frozen=True)
class Script:
    """A parsed events file.

    Attributes
    ----------
    initial : tuple of (str, bool)
        Every sensor variable's value at step 0.
    events : tuple of Event
    steps : int or None
        The file's default step bound.
    path : str
    """

    initial: tuple
    events: tuple
    steps: int | None
    path: str


def read_events(path: str, task) -> Script:
    """Read the events file ``path`` for the compiled task ``task``.

    Raises
    ------
    InputError
        Not JSON, not this schema (naming the JSON path), a sensor the task
        does not have, a discovery by a sensor that triggers no
        re-synthesis, a region named before the map or an earlier
        discovery has it, a polygon that is not simple.  (Whether a region
        found fits the robot and the map, Definitions 2 and 6, is decided
        when it is found: the run records a refusal and goes on.)
    """
    return script_from_document(read_json(path), task, path)


def script_from_document(doc, task, path: str = "<events>") -> Script:
    """:func:`read_events` of an already decoded document."""
    validate_document(doc, EVENTS_SCHEMA, path,
                      one_of="expected a gr1kit-events object")
    sensors = {var_name(s): s for s in task.vocabulary.sensors}
    triggers = {t.sensor for t in task.resynthesis_triggers}
    regions = set(task.topology.covering())

    def sensor(word, where):
        v = var_name(word)
        if v not in sensors:
            known = ", ".join(task.vocabulary.sensors) or "none"
            raise InputError(f"{where}: {word!r} is not a sensor of the task (sensors:"
                             f" {known})", path)
        return v

    def region(word, where):
        if word not in regions:
            raise InputError(f"{where}: no region {word!r} in the map or found by an"
                             " earlier discovery", path)
        return word

    initial = {v: False for v in sensors}
    for word, value in (doc.get("sensors") or {}).items():
        initial[sensor(word, f"$.sensors.{word}")] = value
    events = []
    for k, item in enumerate(doc.get("events", ())):
        where = f"$.events[{k}]"
        if "discover" in item:
            d = item["discover"]
            s = sensor(d["sensor"], f"{where}.discover.sensor")
            if sensors[s] not in triggers:
                raise InputError(f"{where}.discover.sensor: {d['sensor']!r} triggers no"
                                 " re-synthesis in the task ('If you are sensing"
                                 f" {d['sensor']} then do re-synthesize ...')", path)
            name = d["region"]
            if not is_identifier(name):
                raise InputError(f"{where}.discover.region: {name!r} cannot name a region"
                                 " (letters, digits and '_')", path)
            if name in regions:
                raise InputError(f"{where}.discover.region: {name!r} is already a region",
                                 path)
            try:
                r = validate_region(make_region(name, d["polygon"]))
            except InputError as exc:
                raise InputError(f"{where}.discover.polygon: {exc.message}", path) from None
            events.append(Event(k, "discover", in_region=region(item["in_region"],
                                                                f"{where}.in_region"),
                                after_step=item.get("after_step", -1),
                                discovery=Discovery(sensors[s], r)))
            regions.add(name)
            continue
        key = "set" if "set" in item else "hold"
        values = tuple((sensor(w, f"{where}.{key}.{w}"), bool(v))
                       for w, v in item[key].items())
        if key == "hold":
            until = item.get("until_step")
            if until is not None and until < item["from_step"]:
                raise InputError(f"{where}.until_step: {until} is before from_step"
                                 f" {item['from_step']}", path)
            events.append(Event(k, "hold", values, from_step=item["from_step"],
                                until_step=until,
                                within=region(item["in"], f"{where}.in") if "in" in item
                                else None))
        elif "at_step" in item:
            events.append(Event(k, "set", values, at_step=item["at_step"]))
        else:
            events.append(Event(k, "set", values,
                                on_entering=region(item["on_entering"],
                                                   f"{where}.on_entering"),
                                after_step=item.get("after_step", -1)))
    return Script(tuple(sorted(initial.items())), tuple(events), doc.get("steps"), path)
