"""Expansions (Definition 6): drawn ones hold, and a zoo of maps whose
would-be finds break it (a region touching at a point, a sliver door, a
room inside a room, a hole, a site not yet known) is refused, each saying why."""
import random

import pytest
from hypothesis import given
from shapely.geometry import Polygon, box

from gr1kit.bench import (Expansion, Reveal, expansion_error, expansion_maps, grow_known,
                          is_expansion, random_expansion, reveal_order)
from gr1kit.errors import InputError
from gr1kit.maps import Map, Region, adjacency_graph
from gr1kit.testing import assert_expansion, expansions


def _map(*regions):
    return Map(tuple(Region(n, p) for n, p in regions), name="zoo")


HALL = ("hall", box(0, 0, 4, 2))


@given(expansions(max_regions=14))
def test_drawn_expansions_hold_and_grow_one_region_at_a_time(me):
    m, e = me
    assert_expansion(m, e, 0.5)
    steps = expansion_maps(m, e)
    assert [len(p.regions) for p in steps] == list(range(len(e.known), len(m.regions) + 1))
    for before, after, r in zip(steps, steps[1:], e.reveals):
        assert adjacency_graph(after, 0.5).has_edge(r.site, r.region)
        assert r.site in before.names


@pytest.mark.parametrize("room,why", [
    (box(4, 2, 6, 4), "not adjacent"),                        # touches the hall at a point
    (box(4, 1.8, 6, 4), "not adjacent"),                      # a door 0.2 wide: a sliver
    (box(1, 0.5, 2, 1.5), "overlap"),                         # a room inside the hall
    (Polygon(box(4, 0, 8, 4).exterior, [box(5, 1, 7, 3).exterior.coords]), "hole"),
])
def test_a_zoo_of_finds_that_are_no_expansion(room, why):
    m = _map(HALL, ("room", room))
    e = Expansion("hall", ("hall",), (Reveal("room", "hall"),))
    assert why in expansion_error(m, e, 0.5)
    assert not is_expansion(m, e, 0.5)
    with pytest.raises(AssertionError, match="find 1"):
        assert_expansion(m, e, 0.5)


def test_a_find_from_a_site_not_known_yet_is_no_expansion():
    m = _map(HALL, ("a", box(4, 0, 6, 2)), ("b", box(6, 0, 8, 2)))
    assert is_expansion(m, Expansion("hall", ("hall",), (Reveal("a", "hall"),
                                                         Reveal("b", "a"))), 0.5)
    bad = Expansion("hall", ("hall",), (Reveal("b", "a"), Reveal("a", "hall")))
    assert "not known yet" in expansion_error(m, bad, 0.5)
    twice = Expansion("hall", ("hall", "a"), (Reveal("a", "hall"), Reveal("b", "a")))
    assert "twice" in expansion_error(m, twice, 0.5)
    apart = Expansion("hall", ("hall", "b"), (Reveal("a", "hall"),))
    assert expansion_error(m, apart, 0.5) == "the known map is not connected"
    assert "not in the known map" in expansion_error(
        m, Expansion("b", ("hall",), (Reveal("a", "hall"), Reveal("b", "a"))), 0.5)


def test_sites_are_only_the_regions_allowed():
    m = _map(HALL, ("a", box(4, 0, 6, 2)), ("b", box(0, 2, 4, 4)), ("c", box(4, 2, 6, 4)))
    known = grow_known(m, 1, random.Random(0), "hall")
    for seed in range(10):
        reveals = reveal_order(m, known, random.Random(seed), sites=lambda n: n != "a")
        assert all(r.site != "a" for r in reveals)
    with pytest.raises(InputError, match="no site reaches"):
        reveal_order(m, known, random.Random(0), sites=lambda n: False)


def test_a_disconnected_map_or_a_known_map_too_big_is_refused():
    m = _map(HALL, ("far", box(10, 0, 12, 2)))
    with pytest.raises(InputError, match="not connected"):
        random_expansion(m, 2, random.Random(0), start="hall")
    with pytest.raises(InputError, match="1 to 2 regions"):
        random_expansion(m, 3, random.Random(0))
