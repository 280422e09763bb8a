"""LTLMoP's .aut files: a verified gr1kit controller written and read back."""
import doctest

import pytest

import gr1kit.formats.aut as aut_module
from gr1kit.errors import SchemaError, SpecSyntaxError
from gr1kit.formats.aut import read_aut, strategy_to_aut
from gr1kit.logic.parser import parse_formula
from gr1kit.logic.spec import Conjunct, GR1Spec, Variable, validate_spec
from gr1kit.synthesis import SynthesisOptions, synthesize


def test_doctests():
    assert doctest.testmod(aut_module).failed == 0


def spec(parts, variables):
    conj = {k: tuple(Conjunct(f"{k}{i}", parse_formula(f)) for i, f in enumerate(v))
            for k, v in parts.items()}
    return validate_spec(GR1Spec(variables=tuple(variables), **conj))


# A robot on a line of five places (a 3-bit region) that visits both ends,
# stops while the environment's 'busy' holds, and raises 'flag' in place 4.
LINE = spec({
    "sys_init": ["region = 0", "!flag"],
    "env_safety": ["busy -> !busy'"],
    "sys_safety": ["region' <= region + 1 & region <= region' + 1", "busy' -> region' = region",
                   "flag' <-> region' = 4"],
    "sys_liveness": ["region = 0", "region = 4"],
}, [Variable("busy", "env"), Variable("region", "sys", 0, 4), Variable("flag", "sys")])


def decode(label, variables):
    """The valuation of a .aut label, decoded by hand: bits most significant first."""
    out = {}
    for v in variables:
        if v["type"] == "bool":
            out[v["name"]] = label.pop(v["name"])
            continue
        stem = "bit" if v["name"] == "region" else v["name"] + "_b"
        bits = [label.pop(f"{stem}{k}") for k in range(3)]
        out[v["name"]] = v["lo"] + sum(b << (2 - k) for k, b in enumerate(bits))
    assert not label, label
    return out


@pytest.mark.parametrize("semantics", ["standard", "robotics"])
def test_round_trip_equals_the_verified_strategy(semantics):
    res = synthesize(LINE, SynthesisOptions(semantics=semantics))
    assert res.realizable and res.verified
    doc = res.explicit_doc
    text = strategy_to_aut(doc)
    states = read_aut(text, "line.aut")
    assert len(states) == len(doc["states"])
    # Initial states come first; the numbering is a bijection onto 0..n-1.
    number = {}
    for st in states[:len(doc["initial"])]:
        assert any(decode(dict(st.label), doc["variables"]) == s["valuation"]
                   for s in doc["states"] if s["id"] in doc["initial"])
    by_id = {s["id"]: s for s in doc["states"]}
    order = list(dict.fromkeys(doc["initial"] + [s["id"] for s in doc["states"]]))
    for st, sid in zip(states, order):
        number[sid] = st.id
    assert sorted(number.values()) == list(range(len(states)))
    for st, sid in zip(states, order):
        s = by_id[sid]
        assert [p for p, _ in st.label] == ["busy", "bit0", "bit1", "bit2", "flag"]
        assert decode(dict(st.label), doc["variables"]) == s["valuation"]
        assert st.rank == str(s["goal"])
        assert st.successors == tuple(number[t] for t in s["successors"])


def test_other_integers_and_offsets():
    doc = {"variables": [{"name": "n", "owner": "env", "type": "int", "lo": 3, "hi": 4},
                         {"name": "go", "owner": "sys", "type": "bool"}],
           "initial": [7],
           "states": [{"id": 5, "valuation": {"n": 3, "go": True}, "goal": 1,
                       "successors": []},
                      {"id": 7, "valuation": {"n": 4, "go": False}, "goal": 0,
                       "successors": [5, 7]}]}
    assert strategy_to_aut(doc) == (
        "State 0 with rank 0 -> <n_b0:1, go:0>\n\tWith successors : 1, 0\n"
        "State 1 with rank 1 -> <n_b0:0, go:1>\n\tWith no successors.\n")
    doc["states"][0]["valuation"]["n"] = 9
    with pytest.raises(SchemaError, match=r"\$\.states\[0\]\.valuation\.n: 9 is not in 3\.\.4"):
        strategy_to_aut(doc)


def test_reads_jtlv_output_with_log_lines_and_counterstrategy_ranks():
    text = ("\nResizing node table from 50021 to 100019\n\n"
            "State 0 with rank (0,-1) -> <a:0, bit0:1>\n\tWith successors : 1\n"
            "State 1 with rank (0,-1) -> <a:1>\n\tWith no successors.\n")
    s0, s1 = read_aut(text)
    assert (s0.id, s0.rank, s0.values, s0.successors) == (0, "(0,-1)", {"a": False, "bit0": True},
                                                          (1,))
    assert (s1.values, s1.successors) == ({"a": True}, ())


@pytest.mark.parametrize("text,line,message", [
    ("State 0 with rank 0 -> <a:2>\n\tWith no successors.", 1, "expected 'State N"),
    ("State 0 with rank 0 -> <a:1>\nState 1 with rank 0 -> <a:1>\n\tWith no successors.", 1,
     "state 0 has no 'With successors'"),
    ("\tWith no successors.", 1, "after a state"),
    ("State 0 with rank 0 -> <a:1>\n\tWith successors : 4", 1, "successor 4, which is not"),
    ("State 0 with rank 0 -> <a:1>\n\tWith no successors.\n"
     "State 0 with rank 0 -> <a:0>\n\tWith no successors.", 3, "given twice"),
    ("State 0 with rank 0 -> <a:1>", 1, "has no 'With successors'"),
])
def test_malformed_files_name_the_line(text, line, message):
    with pytest.raises(SpecSyntaxError, match=message) as e:
        read_aut(text, "x.aut")
    assert (e.value.file, e.value.line) == ("x.aut", line)
