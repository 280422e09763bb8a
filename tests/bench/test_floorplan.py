"""Floor plans: Definition 2, doors exactly the adjacency, halls connected,
every room on a hall, exact through JSON, the same plan for the same seed."""
import random

import networkx as nx
import pytest
from hypothesis import given

from gr1kit.bench import HALL, ROOM, floor_plan
from gr1kit.errors import InputError
from gr1kit.maps import adjacency_graph, map_from_json, map_to_json, validate_map
from gr1kit.testing import floor_plans


def _edges(g):
    return {frozenset(e) for e in g.edges()}


@given(floor_plans(max_regions=24))
def test_a_plan_is_a_valid_connected_map_whose_doors_are_its_adjacency(plan):
    m = plan.map
    assert validate_map(m, plan.min_width) is m
    g = adjacency_graph(m, plan.min_width)
    assert nx.is_connected(g)
    assert _edges(g) == {frozenset(d[:2]) for d in plan.doors}
    assert all(w >= plan.min_width for _, _, w in plan.doors)
    # No face shorter than the robot joins two regions: walls keep them apart.
    assert _edges(adjacency_graph(m, 0.0)) == _edges(g)
    halls = plan.names(HALL)
    assert halls and nx.is_connected(g.subgraph(halls))
    for room in plan.names(ROOM):
        assert plan.kind(plan.hall_of(room)) == HALL
    assert [n for n, _ in plan.kinds] == list(m.names)
    # Every coordinate is a multiple of 1/4: the doors survive JSON exactly.
    back = map_from_json(map_to_json(m))
    assert _edges(adjacency_graph(back, plan.min_width)) == _edges(g)


def test_the_same_seed_draws_the_same_plan():
    a, b = floor_plan(17, random.Random(5)), floor_plan(17, random.Random(5))
    assert map_to_json(a.map) == map_to_json(b.map) and a.doors == b.doors
    assert map_to_json(floor_plan(17, random.Random(6)).map) != map_to_json(a.map)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_small_plans(n):
    plan = floor_plan(n, random.Random(0))
    assert len(plan.map.regions) == n and plan.names(HALL)
    assert len(plan.doors) >= n - 1


def test_plans_have_long_halls_doors_between_rooms_and_non_convex_rooms():
    plans = [floor_plan(24, random.Random(s)) for s in range(10)]
    assert any(r.polygon.area > 16 for p in plans for r in p.map.regions)   # two cells
    assert any(p.kind(a) == p.kind(b) == ROOM for p in plans for a, b, _ in p.doors)
    rooms = [p.map.region(n).polygon for p in plans for n in p.names(ROOM)]
    assert all(not poly.equals(poly.convex_hull) for poly in rooms)        # the door tab


@pytest.mark.parametrize("n,width,why", [(0, 0.5, "at least one region"),
                                         (3, 2.0, "wider than every door")])
def test_impossible_plans_are_refused(n, width, why):
    with pytest.raises(InputError, match=why):
        floor_plan(n, random.Random(0), min_width=width)
