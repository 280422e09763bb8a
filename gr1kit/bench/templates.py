"""Task templates over floor plans, each with its re-synthesis sentences.

A :class:`Template` says which group each region of a plan joins (halls
one group, rooms one of the template's room groups), which groups must
have a member in the known map, which sensor finds a region of each group
(its ``If you are sensing S then do re-synthesize and add to G``
sentence), and which groups the robot visits again and again while every
other sensor reads false: only those are *sites*, where regions are found
(the robot is sure to come back to them).  :data:`TEMPLATES` holds:

``search_rescue``
    Example 1: visit all dangerous regions (halls and most rooms), guide a
    person found to any safe room; a region found is safe or dangerous.
``classroom``
    Example 2 (Listing 1): visit all classrooms, all offices once handed
    an assignment, one more room (classroom2's part) unless hazardous;
    here also all halls, and a hall found joins them.
``patrol``
    Patrol all rooms and halls.
``deliver``
    Carry between the groups: from any pickup room to any drop-off room
    and back, patrolling the halls on the way.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..errors import InputError

__all__ = ["Template", "TEMPLATES", "TARGET", "template", "resynthesis_sentences"]

#: The role of a template's one named room (Example 2's classroom2): in no group.
TARGET = "target"


@dataclass(frozen=True)
class Template:
    """A task over a floor plan.

    Attributes
    ----------
    name, title : str
    sensors, actions, customs : tuple of str
        The task's propositions, the new-region sensors included.
    hall_group : str
        The group every hall joins.
    room_groups : tuple of (str, int)
        The groups rooms join, with their weights.
    required : tuple of str
        Room groups (or :data:`TARGET`) that need a member in the known
        map, in the order the known rooms fill them (the initial region
        first).
    patrolled : tuple of str
        The groups the robot keeps visiting while the other sensors read
        false: the sites.
    triggers : tuple of (str, str)
        Group -> the sensor that finds a region of it.
    english : callable
        ``english(groups, target)`` -> the sentences, ``groups`` mapping
        each group to its members and ``target`` the room of role
        :data:`TARGET` (None when the template has none).
    """

    name: str
    title: str
    sensors: tuple
    actions: tuple
    customs: tuple
    hall_group: str
    room_groups: tuple
    required: tuple
    patrolled: tuple
    triggers: tuple
    english: Callable

    @property
    def groups(self) -> tuple:
        """Every group, the hall group first."""
        return tuple(dict.fromkeys((self.hall_group,) + tuple(g for g, _ in self.room_groups)))

    def sensor(self, group: str) -> str:
        """Return the sensor that finds a region of ``group``."""
        return dict(self.triggers)[group]


def _group_line(name, members) -> str:
    return f"Group {name} is {', '.join(members) if members else 'empty'}"


def resynthesis_sentences(triggers, stay: str = "stay there",
                          fair: bool = True) -> list:
    """Return the re-synthesis sentences for ``triggers``, (group, sensor) pairs.

    Each sensor adds to its group and makes the robot stay; without one
    the robot does not re-synthesize; no two sensors fire together; and,
    with ``fair``, they do not all fire forever.
    """
    sensors = [s for _, s in triggers]
    lines = [f"If you are sensing {s} then do re-synthesize and add to {g}"
             for g, s in triggers]
    lines.append("If " + " or ".join(f"you are sensing {s}" for s in sensors)
                 + f" then {stay}")
    lines.append("If " + " and ".join(f"you are not sensing {s}" for s in sensors)
                 + " then do not re-synthesize")
    lines += [f"Always not ({a} and {b})" for i, a in enumerate(sensors)
              for b in sensors[i + 1:]]
    if fair:
        lines.append("Infinitely often " + " and ".join(f"not {s}" for s in sensors))
    return lines


def _search_rescue(g, target) -> list:
    trig = (("Safe", "safeNewRegion"), ("Dangerous", "dangerousNewRegion"))
    return (["Environment starts with false", "Robot starts with false",
             _group_line("Safe", g["Safe"]), _group_line("Dangerous", g["Dangerous"]),
             "If you are activating guide then visit any Safe",
             "If you are not activating guide then visit all Dangerous",
             "guide is set on person and reset on false"]
            + resynthesis_sentences(trig))


def _classroom(g, target) -> list:
    trig = (("Classrooms", "newClassroom"), ("Offices", "newOffice"), ("Halls", "newHall"))
    free = "you are not activating re-synthesize"
    news = " or ".join(s for _, s in trig)
    return (["Environment starts with false", "Robot starts with false",
             f"Always not (({news}) and hazardous)",
             _group_line("Classrooms", g["Classrooms"]), _group_line("Offices", g["Offices"]),
             _group_line("Halls", g["Halls"]),
             "Do flag if and only if you are sensing hazardous"]
            + resynthesis_sentences(trig, stay="stay", fair=False)
            + [f"If you are not sensing assignment and {free} then visit all Classrooms",
               f"If you are sensing assignment and {free} then visit all Offices",
               f"If {free} then visit all Halls",
               f"If you are not sensing hazardous and you are not sensing assignment and"
               f" {free} then visit {target}",
               f"If you are sensing hazardous then always not {target}"])


def _patrol(g, target) -> list:
    trig = (("Rooms", "newRoom"), ("Halls", "newHall"))
    return (["Environment starts with false", "Robot starts with false",
             _group_line("Rooms", g["Rooms"]), _group_line("Halls", g["Halls"]),
             "Visit all Rooms", "Visit all Halls"]
            + resynthesis_sentences(trig))


def _deliver(g, target) -> list:
    trig = (("Pickups", "newPickup"), ("Dropoffs", "newDropoff"), ("Halls", "newHall"))
    return (["Environment starts with false", "Robot starts with false",
             _group_line("Pickups", g["Pickups"]), _group_line("Dropoffs", g["Dropoffs"]),
             _group_line("Halls", g["Halls"]),
             "carrying is set on any Pickups and reset on any Dropoffs",
             "If you are activating carrying then visit any Dropoffs",
             "If you are not activating carrying then visit any Pickups",
             "Visit all Halls"]
            + resynthesis_sentences(trig))


#: The templates by name.
TEMPLATES = {t.name: t for t in (
    Template("search_rescue", "search and rescue (Example 1)",
             ("person", "safeNewRegion", "dangerousNewRegion"), ("guide", "re-synthesize"), (),
             "Dangerous", (("Dangerous", 3), ("Safe", 1)), ("Safe",), ("Dangerous",),
             (("Safe", "safeNewRegion"), ("Dangerous", "dangerousNewRegion")),
             _search_rescue),
    Template("classroom", "classroom assistant (Example 2)",
             ("newClassroom", "newOffice", "newHall", "hazardous", "assignment"),
             ("flag", "re-synthesize"), (),
             "Halls", (("Classrooms", 1), ("Offices", 1)), ("Classrooms", TARGET),
             ("Classrooms", "Halls"),
             (("Classrooms", "newClassroom"), ("Offices", "newOffice"), ("Halls", "newHall")),
             _classroom),
    Template("patrol", "patrol all rooms", ("newRoom", "newHall"), ("re-synthesize",), (),
             "Halls", (("Rooms", 1),), (), ("Rooms", "Halls"),
             (("Rooms", "newRoom"), ("Halls", "newHall")), _patrol),
    Template("deliver", "deliver between groups", ("newPickup", "newDropoff", "newHall"),
             ("re-synthesize",), ("carrying",),
             "Halls", (("Pickups", 1), ("Dropoffs", 1)), ("Pickups", "Dropoffs"), ("Halls",),
             (("Pickups", "newPickup"), ("Dropoffs", "newDropoff"), ("Halls", "newHall")),
             _deliver),
)}


def template(name: str) -> Template:
    """Return the template ``name``.

    Raises
    ------
    InputError
        An unknown name, listing the templates.
    """
    try:
        return TEMPLATES[name]
    except KeyError:
        raise InputError(f"no template {name!r}; choose one of"
                         f" {', '.join(TEMPLATES)}") from None
