"""The library pipeline (gr1kit.synthesis): phases in order, documents as
they are made, where it stops, and every document it makes verified."""
import pytest
from hypothesis import given, settings

from gr1kit.check import verify_certificate, verify_strategy
from gr1kit.formats.structuredslugs import parse_structuredslugs
from gr1kit.synthesis import PHASES, Observer, SynthesisOptions, synthesize
from gr1kit.testing import small_gr1_specs
from oracle import Game

DOOR = parse_structuredslugs("[INPUT]\na\n[OUTPUT]\nb\nc\n[SYS_TRANS]\nb' <-> a'\n"
                             "[SYS_LIVENESS]\nc\n!c\n", "door")


class Log(Observer):
    def __init__(self):
        self.events = []

    def phase(self, name, seconds):
        self.events.append(("phase", name, tuple(seconds)))

    def produced(self, kind, value):
        self.events.append(("produced", kind))


def test_the_phases_come_in_order_and_each_document_as_it_is_made():
    log = Log()
    r = synthesize(DOOR, SynthesisOptions(certificate=True), log)
    phases = [e[1] for e in log.events if e[0] == "phase"]
    assert phases == [p for p in PHASES if p != "load"]
    made = [e[1] for e in log.events if e[0] == "produced"]
    assert made == ["symbolic_strategy", "explicit", "certificate"]
    # Each phase hears of the phases done before it.
    assert ("phase", "verify", ("fixpoint", "initial", "gather", "encode", "strategy",
                                "explicit", "certificate")) in log.events
    assert r.realizable and r.verified and r.verification.kind == "explicit and certificate"
    assert r.certificate_functions == {"small": 2, "fast": 0}
    assert r.explicit_doc is not None and r.semantics == "standard"


@pytest.mark.parametrize("until,has", [("fixpoint", set()), ("strategy", {"strategy"}),
                                       ("explicit", {"strategy", "explicit"}),
                                       ("verify", {"strategy", "explicit", "verification"})])
def test_until_stops_where_it_says(until, has):
    r = synthesize(DOOR, SynthesisOptions(until=until))
    got = {k for k in ("strategy", "explicit", "verification") if getattr(r, k) is not None}
    assert got == has and r.realizable
    assert r.verified is (True if until == "verify" else None)


def test_options_outside_their_choices_are_refused():
    with pytest.raises(ValueError, match="fixpoint, strategy, explicit, verify"):
        synthesize(DOOR, SynthesisOptions(until="check"))
    with pytest.raises(ValueError, match="standard, robotics"):
        synthesize(DOOR, SynthesisOptions(semantics="ltlmop"))


def test_an_automaton_over_the_bound_is_certified_instead():
    r = synthesize(DOOR, SynthesisOptions(max_states=1))
    assert not r.explicit.complete and r.explicit_doc is None
    assert r.verification.kind == "certificate" and r.verified
    assert verify_certificate(DOOR, r.certificate).ok


@settings(max_examples=25, deadline=None)
@given(small_gr1_specs())
def test_the_verdict_is_the_oracles_and_every_controller_verifies(spec):
    for semantics in ("standard", "robotics"):
        r = synthesize(spec, SynthesisOptions(semantics=semantics, jobs=1))
        assert r.realizable == Game(spec).realizable(semantics)
        if r.realizable:
            assert r.verified is True
            if r.explicit_doc is not None:
                assert verify_strategy(spec, r.explicit_doc, semantics).ok
        else:
            assert r.verification is None and r.strategy is None
