"""The gr1kit-spec JSON format: round trip, sources, schema errors, positions."""
import json
import pathlib

import pytest
from hypothesis import given, settings

from gr1kit.errors import FragmentError, SchemaError, SpecSemanticError, SpecSyntaxError
from gr1kit.tasks import load_spec
from gr1kit.formats.jsonspec import (dump_spec_json, parse_spec_json,
                                     spec_from_document, spec_to_document, write_spec_json)
from gr1kit.formats.schemas import load_schema
from gr1kit.logic import Source, Var, Variable, parse_formula
from gr1kit.testing import gr1_specs

ROOT = pathlib.Path(__file__).resolve().parents[2]

DOOR = """{
  "format": "gr1kit-spec",
  "version": 1,
  "name": "door",
  "variables": {"env": ["person"], "sys": ["open", {"name": "speed", "type": "int", "lo": 0, "hi": 3}]},
  "sys_init": ["!open"],
  "sys_safety": [
    "person -> open'",
    {"id": "slow", "formula": "open -> speed <= 1",
     "source": {"file": "door.txt", "line": 2, "sentence": "Go slowly through the door."}}
  ],
  "sys_liveness": ["open", "!open"]
}
"""


def doc(**parts):
    base = {"format": "gr1kit-spec", "version": 1,
            "variables": {"env": ["a"], "sys": ["b", "n:0..3"]}}
    base.update(parts)
    return json.dumps(base, indent=1)


def error(text, kind=SchemaError):
    with pytest.raises(kind) as info:
        parse_spec_json(text, "spec.json")
    assert "\n" not in str(info.value)
    return info.value


# ------------------------------------------------------------ reading

def test_read_example():
    s = parse_spec_json(DOOR, "door.json")
    assert s.name == "door"
    assert [v.describe() for v in s.variables] == ["person", "open", "speed:0..3"]
    assert [c.id for c in s.sys_safety] == ["SYS_TRANS:1", "slow"]
    assert [c.id for c in s.sys_liveness] == ["SYS_LIVENESS:1", "SYS_LIVENESS:2"]
    assert s.sys_safety[0].formula == parse_formula("person -> X(open)")
    # A string conjunct's source is its place in this file ...
    assert s.sys_safety[0].source == Source("door.json", 8, 6, "person -> open'")
    # ... an explicit source is kept as written.
    assert s.sys_safety[1].source == Source("door.txt", 2, None, None,
                                            "Go slowly through the door.")
    assert s.env_init == () and s.env_safety == () and s.env_liveness == ()


def test_load_spec_dispatches_on_extension(tmp_path):
    path = tmp_path / "door.json"
    path.write_text(DOOR)
    assert load_spec(str(path)) == parse_spec_json(DOOR, str(path))


def test_integer_shorthand_and_object_agree():
    one = parse_spec_json(doc(variables={"sys": ["n:-2..5"]}))
    two = parse_spec_json(doc(variables={"sys": [{"name": "n", "type": "int", "lo": -2, "hi": 5}]}))
    assert one.variables == two.variables == (Variable("n", "sys", -2, 5),)
    b = parse_spec_json(doc(variables={"sys": [{"name": "b", "type": "bool"}]}))
    assert b.variables == (Variable("b", "sys"),)


def test_name_defaults_to_the_path():
    assert parse_spec_json(doc(), "here.json").name == "here.json"


# ------------------------------------------------------------ round trip

@settings(max_examples=60, deadline=None)
@given(gr1_specs(sources=True))
def test_round_trip_keeps_everything(s):
    assert parse_spec_json(dump_spec_json(s), "x.json") == s


@settings(max_examples=30, deadline=None)
@given(gr1_specs())
def test_round_trip_without_sources_keeps_formulas_and_ids(s):
    back = parse_spec_json(dump_spec_json(s, sources=False), "x.json")
    assert back.variables == s.variables
    for (p1, c1), (p2, c2) in zip(s.conjuncts(), back.conjuncts()):
        assert (p1, c1.id, c1.formula) == (p2, c2.id, c2.formula)
        assert c2.source.file == "x.json" and c2.source.line is not None


def test_round_trip_of_example_and_custom_ids(tmp_path):
    s = parse_spec_json(DOOR, "door.json")
    path = tmp_path / "out.json"
    write_spec_json(s, str(path))
    assert load_spec(str(path)) == s
    d = spec_to_document(s)
    assert d["sys_safety"][1]["id"] == "slow"
    assert "id" not in d["sys_safety"][0]  # default ids are not written
    assert spec_from_document(json.loads(path.read_text()), "ignored.json") == s


def test_dump_refuses_unspellable_names():
    from gr1kit.logic import GR1Spec
    with pytest.raises(Exception, match="cannot be written"):
        dump_spec_json(GR1Spec(variables=(Variable("G", "sys"),)))


# ------------------------------------------------------------ errors

def test_malformed_json_has_line_and_column():
    err = error('{\n  "format": "gr1kit-spec",\n  "version": 1,\n}', SpecSyntaxError)
    assert (err.file, err.line, err.column) == ("spec.json", 4, 1)
    assert "malformed JSON" in str(err)
    assert str(error("[NaN]", SpecSyntaxError)).endswith("NaN is not a JSON value")


@pytest.mark.parametrize("parts, expected", [
    (dict(sys_safety=["b", 3]),
     '$.sys_safety[1]: expected a string or an object with "formula", got the number 3'),
    (dict(sys_safety=["b", {"formul": "b"}]),
     '$.sys_safety[1].formul: unknown key "formul"; did you mean "formula"?'),
    (dict(sys_safety=[{"id": "x"}]), '$.sys_safety[0]: missing "formula"'),
    (dict(sys_safety=[{"formula": "b", "source": {"line": 0}}]),
     "$.sys_safety[0].source.line: expected a line number"),
    (dict(sys_safty=[]), '$.sys_safty: unknown key "sys_safty"; did you mean "sys_safety"?'),
    (dict(version=2), "$.version: expected 1 (this gr1kit reads version 1), got the number 2"),
    (dict(variables={"env": ["a:3..x"]}), "$.variables.env[0]: expected a variable:"),
    (dict(variables={"env": [{"name": "m", "type": "int", "lo": 0}]}),
     '$.variables.env[0]: missing "hi"'),
    (dict(variables={"env": ["G"]}), '$.variables.env[0]: "G" is a reserved word'),
    (dict(variables={"env": ["n:3..1"]}), "$.variables.env[0]: variable n: empty range 3..1"),
    (dict(variables={"env": ["a"], "sys": ["a"]}),
     "$.variables.sys[0]: variable a is declared twice (also at $.variables.env[0])"),
    (dict(format="gr1kit-strategy"), '$.format: unknown format "gr1kit-strategy"'),
])
def test_schema_errors_name_the_json_path(parts, expected):
    err = error(doc(**parts))
    assert expected in str(err)
    assert str(err).startswith("spec.json:")
    assert err.line is not None


def test_schema_error_points_at_the_offending_value():
    text = doc(sys_safety=["b", 3])
    err = error(text)
    line = text.splitlines()[err.line - 1]
    assert line[err.column - 1:].startswith("3")


def test_missing_keys_and_wrong_documents():
    assert "$: missing \"variables\"" in str(error('{"format": "gr1kit-spec", "version": 1}'))
    assert "$: missing \"format\"" in str(error('{"version": 1}'))
    assert "got a list" in str(error("[1, 2]"))
    with pytest.raises(SchemaError, match='expected one of "gr1kit-spec"$'):
        parse_spec_json('{"format": "slugs"}', "x.json")


def test_duplicate_keys_are_refused():
    err = error('{"format": "gr1kit-spec", "version": 1, "variables": {},'
                ' "sys_safety": [], "sys_safety": ["b"]}')
    assert 'key "sys_safety" appears twice' in str(err)


def test_formula_syntax_error_points_into_the_json_string():
    text = '{"format": "gr1kit-spec", "version": 1,\n "variables": {"sys": ["b"]},\n' \
           ' "sys_safety": ["b", "b & & b"]}'
    err = error(text, SpecSyntaxError)
    assert str(err).startswith("spec.json:3:27: $.sys_safety[1]: unexpected '&'")
    assert text.splitlines()[2][err.column - 1:].startswith("& b")


def test_formula_position_counts_escapes():
    # \u0021 is '!' and \n a newline inside the formula: the second '&' is
    # on the same line of the file, after the escapes.
    text = ('{"format": "gr1kit-spec", "version": 1, "variables": {"sys": ["b"]},'
            ' "sys_safety": [{"formula": "\\u0021b &\\n& b"}]}')
    err = error(text, SpecSyntaxError)
    assert "$.sys_safety[0].formula:" in str(err)
    assert err.line == 1 and text[err.column - 1:].startswith("& b")


def test_semantic_errors_point_at_the_formula_even_with_an_english_source():
    text = doc(sys_safety=["b", {"formula": "bb", "source": {"file": "e.txt", "line": 9}}])
    err = error(text, SpecSemanticError)
    assert "SYS_TRANS:2: undeclared variable 'bb'; did you mean 'b'?" in str(err)
    assert err.file == "spec.json"
    assert text.splitlines()[err.line - 1][err.column - 1:].startswith('bb"')
    with pytest.raises(FragmentError, match="ENV_TRANS:1: primed system variable b'"):
        parse_spec_json(doc(env_safety=["b'"]))


# ------------------------------------------------------------ schema file

def test_schema_copies_are_identical():
    shipped = ROOT / "gr1kit" / "formats" / "schemas" / "spec.schema.json"
    documented = ROOT / "docs" / "schemas" / "spec.schema.json"
    assert shipped.read_bytes() == documented.read_bytes()


def test_schema_is_valid_draft_2020_12_and_accepts_the_example():
    from jsonschema import Draft202012Validator
    schema = load_schema("spec.schema.json")
    Draft202012Validator.check_schema(schema)
    Draft202012Validator(schema).validate(json.loads(DOOR))
    example = (ROOT / "docs" / "formats" / "spec-json.md").read_text()
    block = example.split("```json\n", 1)[1].split("```", 1)[0]
    assert parse_spec_json(block, "example.json").name == "door"


def test_generated_documents_follow_the_schema():
    from jsonschema import Draft202012Validator
    validator = Draft202012Validator(load_schema("spec.schema.json"))
    s = parse_spec_json(DOOR, "door.json")
    validator.validate(json.loads(dump_spec_json(s)))
    validator.validate(json.loads(dump_spec_json(s, sources=False)))
    assert Var("open") == s.sys_liveness[0].formula
