"""The data of a structured-English task: what the compiler reads and makes.

A :class:`Vocabulary` (sensors, actions, customs) and a :class:`Topology`
(locations, adjacency, region coverage) go in with the parsed text and the
:class:`CompileOptions`; a frozen :class:`CompiledTask` comes out.  Frozen
results pass from stage to stage; nothing here knows geometry or BDDs.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from ..logic.spec import EXPLORATION_ORDERS, GR1Spec
from .parser import Program

__all__ = ["Vocabulary", "Topology", "CompileOptions", "InitialState", "ResynthesisTrigger",
           "CompiledTask", "EXPLORATION_ORDERS", "var_name"]


def var_name(word: str) -> str:
    """The variable a proposition word stands for (``re-synthesize`` -> ``re_synthesize``)."""
    return word.replace("-", "_")


@dataclass(frozen=True)
class Vocabulary:
    """The propositions a text may use: sensors (env), actions and customs (sys)."""

    sensors: tuple = ()
    actions: tuple = ()
    customs: tuple = ()


@dataclass(frozen=True)
class Topology:
    """Locations, their adjacency, and which locations each region covers.

    Parameters
    ----------
    locations : tuple of str
        The places the robot can be, in encoding order.
    edges : tuple of (str, str)
        Undirected adjacency between locations.
    regions : tuple of (str, tuple of str)
        Region proposition -> the locations it covers.  Every location is
        also a region covering itself unless listed otherwise.
    source : str, optional
        The map file, for the sources of motion constraints.
    """

    locations: tuple
    edges: tuple = ()
    regions: tuple = ()
    source: str | None = None

    @classmethod
    def from_graph(cls, graph, members: Mapping | None = None, source=None) -> "Topology":
        """Build from a networkx graph whose nodes are locations."""
        locs = tuple(str(n) for n in graph.nodes())
        edges = tuple((str(a), str(b)) for a, b in graph.edges())
        regs = tuple((k, tuple(v)) for k, v in (members or {}).items())
        return cls(locs, edges, regs, source)

    def covering(self) -> dict:
        out = {l: (l,) for l in self.locations}
        out.update(dict(self.regions))
        return out

    def neighbours(self) -> dict:
        nb = {l: [] for l in self.locations}
        for a, b in self.edges:
            if b not in nb[a]:
                nb[a].append(b)
            if a not in nb[b]:
                nb[b].append(a)
        return nb


@dataclass(frozen=True)
class CompileOptions:
    """How to compile.

    Parameters
    ----------
    encoding : {"onehot", "int"}
    exploration : {"dfs", "bfs"}
        Where re-synthesis puts new goals (paper Algorithm 2).
    semantics : str
        The initial-condition semantics the spec is meant for (passed to
        the solver; ``"robotics"`` is LTLMoP's).
    initial_region : str, optional
        Adds "the robot starts in this region" (the task file's field).
    """

    encoding: str = "onehot"
    exploration: str = "dfs"
    semantics: str = "robotics"
    initial_region: str | None = None


@dataclass(frozen=True)
class InitialState:
    """A state to start from: a location and proposition values (Alg. 1, l. 2-4)."""

    location: str | None = None
    values: tuple = ()

    @classmethod
    def of(cls, location=None, **values) -> "InitialState":
        return cls(location, tuple(sorted(values.items())))


@dataclass(frozen=True)
class ResynthesisTrigger:
    """``If you are sensing <sensor> then do re-synthesize [and add to <group>]``.

    ``group`` is None for the plain form: the region found is added to the
    map only (paper Sec. IV-B).
    """

    sensor: str
    action: str
    group: str | None
    line: int


@dataclass(frozen=True)
class CompiledTask:
    """A compiled structured-English task (a frozen result, stage to stage).

    Attributes
    ----------
    spec : GR1Spec
    groups : tuple of (str, tuple of str)
        Group -> members, as defined (plural names only).
    resynthesis_triggers : tuple of ResynthesisTrigger
    region_encoding : str
    exploration : str
    semantics : str
    topology : Topology
    vocabulary : Vocabulary
    program : Program
    options : CompileOptions
    memory : tuple of str
        Internal memory propositions made by the compiler.
    warnings : tuple of str
    group_overrides : tuple of (str, tuple of str)
        Groups given to the compiler in place of the text's definitions.
    initial_state : InitialState or None
        The state given in place of the text's initial conditions.
    goal_order : tuple of str or None
        The system-goal ids given as the order to pursue them.
    """

    spec: GR1Spec
    groups: tuple
    resynthesis_triggers: tuple
    region_encoding: str
    exploration: str
    semantics: str
    topology: Topology
    vocabulary: Vocabulary
    program: Program
    options: CompileOptions
    memory: tuple = ()
    warnings: tuple = ()
    group_overrides: tuple = ()
    initial_state: "InitialState | None" = None
    goal_order: tuple | None = None

    @property
    def group_map(self) -> dict:
        return dict(self.groups)

    @property
    def goal_ids(self) -> tuple:
        """Ids of the system goals, in the order the solver pursues them."""
        return tuple(c.id for c in self.spec.sys_liveness)

    def trigger(self, sensor: str) -> "ResynthesisTrigger | None":
        """The re-synthesis trigger of ``sensor``, or None when it has none."""
        for t in self.resynthesis_triggers:
            if t.sensor == sensor:
                return t
        return None

    def group_of_sensor(self, sensor: str) -> str | None:
        """The group a region found while ``sensor`` holds is added to."""
        for t in self.resynthesis_triggers:
            if t.sensor == sensor:
                return t.group
        return None


