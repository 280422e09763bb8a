"""Convex pieces (LTLMoP's convexify): convex, disjoint, tiling, deterministic."""
import pytest
from hypothesis import given, settings, strategies as st
from shapely.geometry import Polygon, box
from shapely.ops import unary_union

from gr1kit.maps import Map, Region
from gr1kit.tasks import map_topology
from gr1kit.tasks.convex import convex_pieces, is_convex

L_SHAPE = Polygon([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)])
RING = box(0, 0, 3, 3).difference(box(1, 1, 2, 2))


def tiles(poly, pieces):
    assert all(is_convex(p) for p in pieces)
    assert abs(sum(p.area for p in pieces) - poly.area) < 1e-6
    assert unary_union(pieces).symmetric_difference(poly).area < 1e-6
    for i, a in enumerate(pieces):
        for b in pieces[i + 1:]:
            assert a.intersection(b).area < 1e-9


# Hertel-Mehlhorn: at most four times the fewest convex pieces (1, 2 and 4 here).
@pytest.mark.parametrize("poly,most", [(box(0, 0, 1, 1), 1), (L_SHAPE, 8), (RING, 16)])
def test_zoo(poly, most):
    got = convex_pieces(poly)
    tiles(poly, got)
    assert 1 <= len(got) <= most
    assert [p.wkt for p in convex_pieces(poly)] == [p.wkt for p in got]
    assert is_convex(poly) == (poly.equals(box(0, 0, 1, 1)))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6)), min_size=1, max_size=6))
def test_unions_of_unit_squares_are_tiled(cells):
    poly = unary_union([box(x, y, x + 1, y + 1) for x, y in cells])
    for part in getattr(poly, "geoms", [poly]):
        tiles(part, convex_pieces(part))


def test_map_topology_splits_non_convex_locations():
    m = Map((Region("a", box(2, 0, 3, 1)), Region("b", box(0, 2, 1, 3))), ())
    boundary = box(0, 0, 3, 3)
    whole = map_topology(m, 0.0, (), boundary)
    split = map_topology(m, 0.0, (), boundary, convexify=True)
    assert whole.locations == ("a", "b", "others")
    cov = split.covering()
    assert cov["others"] == tuple(l for l in split.locations if l.startswith("others_"))
    assert len(cov["others"]) >= 2 and cov["a"] == ("a",)
    # The pieces of 'others' are connected, and each region touches some piece.
    nb = split.neighbours()
    seen, todo = {cov["others"][0]}, [cov["others"][0]]
    while todo:
        for n in nb[todo.pop()]:
            if n in cov["others"] and n not in seen:
                seen.add(n)
                todo.append(n)
    assert seen == set(cov["others"])
    assert all(any(n in cov["others"] for n in nb[r]) for r in ("a", "b"))
