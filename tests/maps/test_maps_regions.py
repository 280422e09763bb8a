"""Maps: Definition 2 validation, adjacency, Definition 5 boundary, I/O, locatives."""
import json
import random

import pytest
from shapely.geometry import Polygon

from gr1kit.errors import InputError, SchemaError
from gr1kit.maps import (Map, Region, add_region, adjacency_graph, boundary_edges,
                         grid_map, inscribed_diameter, make_region, map_from_json,
                         map_to_geojson, map_to_json, partition, random_convex_partition,
                         read_map, region_between, region_near, shared_face_length,
                         validate_map, workspace_boundary, write_map)


def box(name, x0, y0, x1, y1):
    return Region(name, Polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)]))


@pytest.mark.parametrize("nx,ny", [(1, 1), (2, 1), (3, 3), (4, 2)])
def test_grid_adjacency_is_the_four_neighbourhood(nx, ny):
    m = grid_map(nx, ny)
    g = adjacency_graph(m)
    assert g.number_of_edges() == (nx - 1) * ny + nx * (ny - 1)
    # Corners touch diagonally in a point: never a door.
    if nx > 1 and ny > 1:
        assert not g.has_edge("c0_0", "c1_1")
    assert len(workspace_boundary(m)) == 1
    assert workspace_boundary(m)[0].length == pytest.approx(2 * (nx + ny))


@pytest.mark.parametrize("seed", range(12))
def test_random_partitions_symmetric_and_closed(seed):
    rng = random.Random(seed)
    m = random_convex_partition(rng.randint(2, 9), rng)
    validate_map(m)
    g = adjacency_graph(m)
    for a in m.regions:
        for b in m.regions:
            if a is b:
                continue
            lab, lba = (shared_face_length(a.polygon, b.polygon),
                        shared_face_length(b.polygon, a.polygon))
            assert lab == pytest.approx(lba)
            if lab > 1e-6 or lab < 1e-10:
                assert g.has_edge(a.name, b.name) == (lab > 1e-6)
    # A partition of the 10x10 square: connected, one closed outer ring.
    import networkx as nx
    assert nx.is_connected(g)
    rings = workspace_boundary(m)
    assert len(rings) == 1 and rings[0].is_closed
    assert rings[0].length == pytest.approx(40.0)
    # Definition 5: the edges no two regions share make up exactly that ring.
    total = sum(e.length for e in boundary_edges(m).values())
    assert total == pytest.approx(40.0)


def test_boundary_with_hole_has_two_rings():
    m = Map(tuple(r for r in grid_map(3, 3).regions if r.name != "c1_1"))
    rings = workspace_boundary(m)
    assert len(rings) == 2
    assert sorted(round(r.length, 6) for r in rings) == [4.0, 12.0]
    assert all(r.is_closed for r in rings)


def test_a_gap_narrower_than_the_robot_is_no_door():
    a = box("a", 0, 0, 2, 2)
    b = box("b", 2, 1.5, 4, 3.5)      # shares 0.5 of the edge x = 2
    assert shared_face_length(a.polygon, b.polygon) == pytest.approx(0.5)
    assert adjacency_graph([a, b], min_door=0.4).has_edge("a", "b")
    assert not adjacency_graph([a, b], min_door=0.6).has_edge("a", "b")


def test_validation_names_the_region():
    bow = Region("bow", Polygon([(0, 0), (2, 2), (2, 0), (0, 2)]))
    with pytest.raises(InputError, match="'bow' is not a simple polygon"):
        validate_map(Map((bow,)))
    holed = Region("holed", Polygon([(0, 0), (4, 0), (4, 4), (0, 4)],
                                    [[(1, 1), (2, 1), (2, 2), (1, 2)]]))
    with pytest.raises(InputError, match="'holed' has 1 hole"):
        validate_map(Map((holed,)))
    thin = box("thin", 0, 0, 10, 0.3)
    with pytest.raises(InputError, match="'thin' is too small"):
        validate_map(Map((thin,)), min_diameter=0.5)
    validate_map(Map((thin,)), min_diameter=0.25)
    with pytest.raises(InputError, match="'a' and 'b' overlap"):
        validate_map(Map((box("a", 0, 0, 2, 2), box("b", 1, 1, 3, 3))))
    with pytest.raises(InputError, match="'a' overlaps obstacle 'o'"):
        validate_map(Map((box("a", 0, 0, 2, 2),), (box("o", 1, 1, 3, 3),)))
    with pytest.raises(InputError, match="'a' is defined twice"):
        validate_map(Map((box("a", 0, 0, 1, 1), box("a", 1, 0, 2, 1))))
    with pytest.raises(InputError, match="needs at least 3 points"):
        make_region("x", [(0, 0), (1, 1)])


def test_inscribed_diameter_of_a_square():
    assert inscribed_diameter(box("s", 0, 0, 2, 2).polygon) == pytest.approx(2.0, rel=1e-2)


def test_add_region_checks_adjacency():
    m = grid_map(2, 1)
    m2 = add_region(m, box("new", 2, 0, 3, 1), min_door=0.5)
    assert adjacency_graph(m2).has_edge("c1_0", "new")
    with pytest.raises(InputError, match="'far' is not adjacent"):
        add_region(m, box("far", 5, 5, 6, 6))
    with pytest.raises(InputError, match="overlap"):
        add_region(m, box("over", 0.5, 0, 1.5, 1))


def test_json_and_geojson_round_trip(tmp_path):
    m = Map((box("a", 0, 0, 1, 1), box("b", 1, 0, 2, 1)), (box("o", 0, 1, 1, 2),))
    for geo in (False, True):
        p = tmp_path / f"m{geo}.json"
        write_map(m, str(p), geojson=geo)
        back = read_map(str(p))
        assert back.names == ("a", "b") and [o.name for o in back.obstacles] == ["o"]
        assert all(r.polygon.equals(s.polygon) for r, s in zip(back.regions, m.regions))
    assert map_from_json(map_to_json(m)).names == m.names
    assert map_from_json(map_to_geojson(m)).names == m.names


def test_malformed_map_documents():
    with pytest.raises(SchemaError, match=r"\$.regions: missing"):
        map_from_json({"format": "gr1kit-map"})
    with pytest.raises(SchemaError, match=r"\$.regions\[0\]"):
        map_from_json({"regions": [{"name": "a"}]})
    with pytest.raises(SchemaError, match="Polygon"):
        map_from_json({"type": "FeatureCollection", "features": [
            {"type": "Feature", "properties": {"name": "p"},
             "geometry": {"type": "Point", "coordinates": [0, 0]}}]})


def test_partition_of_disjoint_regions_is_the_map():
    m = grid_map(3, 2)
    p = partition(m.regions)
    assert [l.name for l in p.locations] == list(m.names)
    assert p.covering() == {n: (n,) for n in m.names}


def test_locatives_overlay():
    m = grid_map(3, 1)
    near = region_near(m.region("c0_0"), 0.5, "near_c0_0")
    p = partition(m.regions + (near,), boundary=box("b", 0, 0, 3, 1).polygon)
    cov = p.covering()
    assert cov["c0_0"] == ("c0_0_and_near_c0_0",)
    assert set(cov["near_c0_0"]) == {"c0_0_and_near_c0_0", "c1_0_and_near_c0_0"}
    total = sum(l.polygon.area for l in p.locations)
    assert total == pytest.approx(3.0)      # disjoint and covering, clipped to boundary
    bt = region_between(m.region("c0_0"), m.region("c2_0"))
    assert bt.polygon.area == pytest.approx(1.0)
    with pytest.raises(InputError, match="nothing lies between"):
        region_between(m.region("c0_0"), m.region("c1_0"))


def test_plot_writes_a_png(tmp_path):
    pytest.importorskip("matplotlib")
    from gr1kit.maps.plot import plot_map
    out = plot_map(grid_map(2, 2), str(tmp_path / "m.png"), highlight="c0_0")
    with open(out, "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n"


def test_maps_do_not_import_solvers():
    import ast
    import pathlib
    import gr1kit.maps
    for f in pathlib.Path(gr1kit.maps.__file__).parent.glob("*.py"):
        tree = ast.parse(f.read_text())
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) \
                    else [node.module or ""]
                assert not any(n.split(".")[0] in ("dd", "z3") for n in names), f
                assert not any("symbolic" in n or "lang" in n for n in names if n), f


@pytest.mark.parametrize("seed", range(8))
def test_adjacency_survives_a_round_trip_through_json(seed, tmp_path):
    """Coordinates written and read back put a vertex of one region only
    near (not on) its neighbour's edge: the doors must still be found."""
    import json
    import random as _random
    from gr1kit.maps import map_to_json, read_map
    m = random_convex_partition(12, _random.Random(seed))
    p = tmp_path / "m.json"
    p.write_text(json.dumps(map_to_json(m)))
    back = read_map(str(p))
    assert sorted(adjacency_graph(back, 0.05).edges()) == sorted(adjacency_graph(m, 0.05).edges())
    assert adjacency_graph(back, 0.05).number_of_edges() >= 11     # a partition: connected


def test_a_vertex_computed_on_an_edge_still_makes_a_door():
    # b's corner is 1/3 of the way along a's top edge, in floating point.
    a = Region("a", Polygon([(0, 0), (1, 0), (1, 1), (0, 1)]))
    b = Region("b", Polygon([(1 / 3, 1), (1, 1), (1, 2), (1 / 3, 2)]))
    c = Region("c", Polygon([(1, 1), (2, 1), (2, 2), (1, 2)]))     # touches a at a point
    g = adjacency_graph(Map((a, b, c)), 0.1)
    assert g.has_edge("a", "b") and abs(g["a"]["b"]["length"] - 2 / 3) < 1e-6
    assert not g.has_edge("a", "c") and g.has_edge("b", "c")
