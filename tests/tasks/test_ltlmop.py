"""LTLMoP projects: .spec/.regions reading, and every corpus project realizable."""
import glob
import os

import pytest

from conftest import SHARED
from gr1kit.cli import main
from gr1kit.errors import InputError, SpecSemanticError, SpecSyntaxError
from gr1kit.tasks import load_spec
from gr1kit.tasks.ltlmop import parse_regions_file, parse_spec_file, read_ltlmop_project
from gr1kit.logic.printer import to_text
from gr1kit.symbolic import solve_gr1

CORPUS = os.path.join(SHARED, "corpus", "ltlmop")
PROJECTS = sorted(glob.glob(os.path.join(CORPUS, "**", "*.spec"), recursive=True))
needs_corpus = pytest.mark.skipif(not PROJECTS, reason=f"no LTLMoP corpus at {CORPUS}")


@needs_corpus
@pytest.mark.parametrize("path", PROJECTS, ids=[os.path.basename(p) for p in PROJECTS])
@pytest.mark.parametrize("encoding", ["int", "onehot"])
def test_corpus_project_is_realizable(path, encoding):
    t = read_ltlmop_project(path, encoding)
    assert t.semantics == "robotics"
    for sem in ("robotics", "standard"):
        assert solve_gr1(t.spec, semantics=sem).realizable, (path, sem)


@needs_corpus
def test_spec_fields_and_enabled_flags():
    p = parse_spec_file(os.path.join(CORPUS, "CleanRooms", "iRobotCreatewithpickup.spec"))
    assert p.actions == ("pickup", "drop", "goToMarker")          # sing, blink disabled
    assert p.sensors == ("markersNearBy", "hasArrived", "confirm", "abort")
    assert p.customs == ("carrying_marker", "searchmode", "retrievemode", "confirmationmode")
    assert p.region_file == "iRobotCreate.regions"
    assert p.option["use_region_bit_encoding"] is True and p.option["decompose"] is True


@needs_corpus
def test_regions_rect_poly_position_obstacles():
    regs, obst, boundary, trans = parse_regions_file(
        os.path.join(CORPUS, "DeliverMeals", "meals.regions"))
    r1 = [r for r in regs if r.name == "r1"][0]
    assert r1.polygon.bounds == (104.0, 99.0, 275.0, 207.0)    # rect at position + size
    assert boundary is not None and trans == ()
    regs, obst, boundary, trans = parse_regions_file(
        os.path.join(CORPUS, "grocery", "grocery.regions"))    # the older tab format
    assert [o.name for o in obst] == ["shelf1", "shelf2", "shelf3"]
    office = [r for r in regs if r.name == "office"][0]
    assert office.polygon.bounds[:2] == (149.0, 387.0)
    assert ("office", "r4") in trans


@needs_corpus
def test_no_transitions_means_geometry_and_others():
    t = read_ltlmop_project(os.path.join(CORPUS, "DeliverMeals", "meals.spec"))
    # convexify (the project's, LTLMoP's default) splits the non-convex 'others'.
    others = t.topology.covering()["others"]
    assert len(others) > 1 and set(t.topology.locations) == {"kitchen", "r1", "r2", *others}
    edges = {frozenset(e) for e in t.topology.edges}
    rooms = {"kitchen", "r1", "r2"}
    assert not any(e <= rooms for e in edges)      # rooms meet only through 'others'
    assert all(any(frozenset((r, o)) in edges for o in others) for r in rooms)


@needs_corpus
def test_between_locative_in_grocery():
    t = read_ltlmop_project(os.path.join(CORPUS, "grocery", "grocery.spec"))
    cov = t.topology.covering()
    assert cov["between_r1_and_r2"] == ("between_r1_and_r2",)
    # shelves are obstacles: no location inside them
    assert not any(l.startswith("shelf") for l in t.topology.locations)
    c = [c for c in t.spec.sys_safety if c.source.line and "spill_top then always" in
         (c.source.sentence or "")][0]
    i = t.topology.locations.index("between_r1_and_r2")
    from gr1kit.logic.parser import parse_formula
    assert to_text(c.formula) == to_text(parse_formula(f"spill_top' -> !(region' = {i})"))


@needs_corpus
def test_raw_ltl_parser():
    t = read_ltlmop_project(os.path.join(CORPUS, "ltlworkshop", "patrol.spec"))
    deck = t.topology.locations.index("deck")
    assert [to_text(c.formula) for c in t.spec.sys_liveness][0] == f"region = {deck}"
    assert t.spec.sys_liveness[0].source.text == "[]<>(deck)"


@needs_corpus
def test_cli_check_and_compile(tmp_path):
    p = os.path.join(CORPUS, "robotWaiter", "robotWaiter.spec")
    assert main(["check", p]) == 0
    out = tmp_path / "s.json"
    assert main(["compile", p, "-o", str(out)]) == 0
    assert load_spec(str(out)).variables == read_ltlmop_project(p).spec.variables


def write_project(tmp_path, spec_text, regions_json, transitions="", options=""):
    (tmp_path / "m.regions").write_text(
        "Regions: # Stored as JSON string\n" + regions_json + "\n\nTransitions: #\n"
        + transitions + "\n")
    (tmp_path / "p.spec").write_text(
        "======== SETTINGS ========\n\nActions: # x\ngo, 1\nnope, 0\n\n"
        "CompileOptions:\n" + options + "\n\nRegionFile: # x\nm.regions\n\n"
        "Sensors: # x\nsee, 1\n\n======== SPECIFICATION ========\n\nSpec: # x\n"
        + spec_text + "\n")
    return str(tmp_path / "p.spec")


REGS = ('[{"name": "a", "type": "rect", "position": [0, 0], "size": [10, 10]},'
        ' {"name": "b", "type": "rect", "position": [20, 0], "size": [10, 10]}]')


def test_no_decompose_uses_transitions(tmp_path):
    p = write_project(tmp_path, "visit a\nvisit b", REGS, "a\tb\t10\t0\t20\t0",
                      "decompose: False\nuse_region_bit_encoding: False")
    t = read_ltlmop_project(p)
    assert t.topology.edges == (("a", "b"),) and t.region_encoding == "onehot"
    assert solve_gr1(t.spec, semantics="robotics").realizable
    p = write_project(tmp_path, "visit a\nvisit b", REGS, "", "decompose: False")
    t = read_ltlmop_project(p)          # no transitions: shared edges, none here
    assert t.topology.edges == ()
    assert not solve_gr1(t.spec, semantics="robotics").realizable


def test_disabled_action_is_unknown(tmp_path):
    p = write_project(tmp_path, "do nope", REGS, "", "decompose: False")
    with pytest.raises(SpecSemanticError, match="'nope' is not a sensor"):
        read_ltlmop_project(p)


def test_decompose_needs_boundary(tmp_path):
    p = write_project(tmp_path, "visit a", REGS)
    with pytest.raises(InputError, match="boundary"):
        read_ltlmop_project(p)


def follow_project(tmp_path, spec_text, sensors="sbit0, 1"):
    (tmp_path / "m.regions").write_text(
        "Regions: # Stored as JSON string\n" + REGS + "\n\nTransitions: #\na\tb\t10\t0\t20\t0\n")
    (tmp_path / "f.spec").write_text(
        "======== SETTINGS ========\n\nActions: # x\ngo, 1\n\nCompileOptions:\nparser: ltl\n"
        "decompose: False\n\nCustoms: # x\nstat\n\nRegionFile: # x\nm.regions\n\n"
        "Sensors: # x\n" + sensors + "\n\n======== SPECIFICATION ========\n\nSpec: # x\n"
        + spec_text + "\n")
    return str(tmp_path / "f.spec")


FOLLOW = """FOLLOW_SENSOR_CONSTRAINTS
--
a
[](next(s.stat) = TARGET_IS_STATIONARY)
[]<>((s.stat & !e.sbit0) -> !s.bit0)
[]<>((s.stat & e.sbit0) -> s.bit0)"""


def test_ltl_dialect_bits_and_macros_are_ltlmops(tmp_path):
    t = read_ltlmop_project(follow_project(tmp_path, FOLLOW))
    assert t.topology.locations == ("a", "b")          # a has code 0, b code 1: one bit
    from gr1kit.logic.parser import parse_formula
    norm = lambda f: to_text(parse_formula(f))            # noqa: E731
    ours = lambda cs: [to_text(c.formula) for c in cs if c.id.startswith("L")]  # noqa: E731
    assert ours(t.spec.env_safety) == [norm("!sbit0 -> !sbit0' | sbit0'"),
                                       norm("sbit0 -> sbit0' | !sbit0'"), norm("!sbit0 | sbit0")]
    assert ours(t.spec.env_init) == [norm("!sbit0 | sbit0")]
    assert ours(t.spec.sys_init) == [norm("region = 0")]
    assert ours(t.spec.sys_safety) == [norm("stat' <-> (sbit0' <-> sbit0)")]
    assert ours(t.spec.sys_liveness) == [norm("stat & !sbit0 -> !(region = 1)"),
                                         norm("stat & sbit0 -> region = 1")]
    assert solve_gr1(t.spec, semantics="robotics").realizable
    # The same goals under one-hot: bit0 is the disjunction of the locations with code 1.
    t = read_ltlmop_project(follow_project(tmp_path, FOLLOW), "onehot")
    assert ours(t.spec.sys_liveness)[1] == norm("stat & sbit0 -> b")


@pytest.mark.parametrize("line,message", [
    ("[](e.go)", "'e.go': 'go' is not an enabled sensor"),
    ("[](s.bit1)", "2 locations have 1 region bits"),
    ("[]<>(stta)", "did you mean 'stat'"),
    ("[](next(STAY_THERE))", "cannot be inside next"),
    ("[](x.go)", "'e.' sensors and 's.' robot"),
    ("[](s.sbit0)", "'sbit0' is a sensor; say 'e.sbit0'"),
])
def test_ltl_dialect_refusals_name_the_line(tmp_path, line, message):
    p = follow_project(tmp_path, "--\n" + line)
    with pytest.raises(SpecSemanticError, match=message) as e:
        read_ltlmop_project(p)
    assert e.value.line == 23


def test_follow_macro_needs_the_sensor_bits(tmp_path):
    with pytest.raises(SpecSemanticError, match="needs the sensor 'sbit0'"):
        read_ltlmop_project(follow_project(tmp_path, FOLLOW, sensors="other, 1"))


def slurp_project(tmp_path, text, config="c1", tags='{"ends": ["a", "b"]}'):
    p = write_project(tmp_path, text, REGS, "a\tb\t10\t0\t20\t0",
                      "parser: slurp\ndecompose: False")
    body = open(p).read().replace("CompileOptions:", f"CurrentConfigName:\n{config}\n\n"
                                  "CompileOptions:").replace("see, 1", "fire, 1")
    open(p, "w").write(body)
    (tmp_path / "configs").mkdir(exist_ok=True)
    (tmp_path / "configs" / "x.config").write_text(
        "======== General Config ========\n\nName: # Configuration name\nc1\n\n"
        "Region_Tags: # tags\n" + tags + "\n")
    return p


def test_slurp_project_with_region_tags(tmp_path):
    t = read_ltlmop_project(slurp_project(tmp_path, "Patrol all ends rooms.\nIf you see fire,"
                                                    " go to a"))
    assert [c.source.text for c in t.spec.sys_liveness] == [
        "Continuously visit 'a'.", "Continuously visit 'b'.", "To react to 'fire', go to 'a'."]
    assert "react_fire" in t.vocabulary.customs
    assert solve_gr1(t.spec, semantics="robotics").realizable
    t = read_ltlmop_project(slurp_project(tmp_path, "Visit b.\nDon't go to any ends rooms.",
                                          tags='{"ends": ["b"]}'))
    assert not solve_gr1(t.spec, semantics="robotics").realizable


@pytest.mark.parametrize("config,tags,message", [
    ("c2", "{}", "CurrentConfigName 'c2': no configuration of that name"),
    ("c1", '{"ends": "a"}', "Region_Tags: expected an object of region lists"),
    ("c1", "{nope", "Region_Tags: Expecting property name"),
])
def test_slurp_configuration_errors(tmp_path, config, tags, message):
    with pytest.raises(InputError, match=message):
        read_ltlmop_project(slurp_project(tmp_path, "Visit a.", config, tags))


def test_slurp_sentence_outside_the_grammar(tmp_path):
    with pytest.raises(SpecSyntaxError, match="not a sentence of the slurp parser") as e:
        read_ltlmop_project(slurp_project(tmp_path, "Visit a.\nDance in b."))
    assert e.value.line == 24


BOUNDED = ('[{"name": "boundary", "type": "rect", "position": [0, 0], "size": [30, 30]},'
           ' {"name": "a", "type": "rect", "position": [20, 0], "size": [10, 10]},'
           ' {"name": "b", "type": "rect", "position": [0, 20], "size": [10, 10]}]')


def test_the_way_back_aut_and_decomposed_regions(tmp_path):
    """gr1kit check --aut writes a verified controller and the locations its region code
    counts, in LTLMoP's formats; both read back to what gr1kit solved."""
    from gr1kit.formats.aut import read_aut
    from gr1kit.tasks.ltlmop import decomposed_regions_text
    p = write_project(tmp_path, "visit a\nvisit b", BOUNDED)
    out = tmp_path / "p.aut"
    assert main(["check", "-q", p, "--aut", str(out)]) == 0
    t = read_ltlmop_project(p)
    assert len(t.topology.locations) > 3                   # 'others' is split (convexify)
    text = (tmp_path / "p_decomposed.regions").read_text()
    assert text == decomposed_regions_text(p)
    (tmp_path / "d.regions").write_text(text)
    regs, obst, boundary, trans = parse_regions_file(str(tmp_path / "d.regions"))
    assert tuple(r.name for r in regs) == t.topology.locations and not obst and not boundary
    assert {frozenset(e) for e in trans} == {frozenset(e) for e in t.topology.edges}
    cov = t.topology.covering()
    area = {r.name: r.polygon.area for r in regs}
    assert sum(area[l] for l in cov["a"]) == pytest.approx(100.0)
    assert sum(area.values()) == pytest.approx(900.0)
    states = read_aut(out.read_text(), str(out))
    n = len(t.topology.locations)
    bits = max(1, (n - 1).bit_length())
    for st in states:
        v = st.values
        code = sum(v[f"bit{k}"] << (bits - 1 - k) for k in range(bits))
        assert code < n
        assert set(v) == {"see", "go"} | {f"bit{k}" for k in range(bits)}
    # Every goal is met somewhere: the automaton visits a and b.
    seen = {t.topology.locations[sum(s.values[f"bit{k}"] << (bits - 1 - k)
                                     for k in range(bits))] for s in states}
    assert "a" in seen and "b" in seen


def test_decomposed_regions_need_decompose(tmp_path):
    from gr1kit.tasks.ltlmop import decomposed_regions_text
    p = write_project(tmp_path, "visit a", REGS, "a\tb\t10\t0\t20\t0", "decompose: False")
    with pytest.raises(InputError, match="decompose: False"):
        decomposed_regions_text(p)
