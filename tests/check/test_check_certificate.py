"""The certificate checker against the explicit oracle.

Certificates built from the oracle's fixpoint iterates must be accepted;
broken certificates (a state dropped from a set, an output bit flipped,
layers removed) must be rejected whenever the strategy they define is
wrong (the oracle runs that strategy explicitly), and a certificate the
checker accepts must always define a correct strategy (soundness).
"""
from __future__ import annotations

import copy

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from gr1kit.check import verify_certificate
from gr1kit.check.certificate import read_certificate
from gr1kit.errors import SchemaError
from gr1kit.logic import GR1Spec, Variable, make_conjuncts, parse_formula
from gr1kit.testing import small_gr1_specs
from oracle import (Game, certificate_document, judge_strategy, realizable_spec,
                    strategy_from_certificate)


def _mutate(cert, rnd):
    """Break one node or root of ``cert``; returns (kind, mutant)."""
    cert = copy.deepcopy(cert)
    kind = rnd.choice(["node", "output", "layers", "invariant"])
    if kind == "node" and cert["nodes"]:
        k = rnd.randrange(len(cert["nodes"]))
        nd = cert["nodes"][k]
        side = rnd.choice([2, 3])
        nd[side] = rnd.randrange(0, k + 2)
    elif kind == "output":
        g = rnd.choice(cert["goals"])
        if g["outputs"]:
            b = rnd.choice(sorted(g["outputs"]))
            g["outputs"][b] = 1 - g["outputs"][b] if g["outputs"][b] < 2 else rnd.choice([0, 1])
    elif kind == "layers":
        g = rnd.choice(cert["goals"])
        if g["layers"]:
            g["layers"].pop(rnd.randrange(len(g["layers"])))
    else:
        cert["invariant"] = 1
    return kind, cert


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(small_gr1_specs(), st.sampled_from(["standard", "robotics"]),
       st.randoms(use_true_random=False))
def test_certificates_accepted_and_mutants_judged(spec, semantics, rnd):
    spec, game = realizable_spec(spec, semantics)
    cert = certificate_document(game, semantics)
    res = verify_certificate(spec, cert, semantics)
    assert res.ok, res.describe()
    # Without the initial map z3 decides forall-exists with quantifiers.
    plain = certificate_document(game, semantics, with_initial=False)
    assert verify_certificate(spec, plain, semantics).ok
    for _ in range(3):
        kind, mutant = _mutate(cert, rnd)
        got = verify_certificate(spec, mutant, semantics)
        strategy = strategy_from_certificate(game, mutant, semantics)
        oracle = judge_strategy(spec, strategy, semantics)
        if got.ok:   # soundness: an accepted certificate defines a winning strategy
            assert oracle.behaviour_ok, (kind, oracle.reasons)
        if not oracle.behaviour_ok:
            assert not got.ok, kind
        for f in got.failures:
            assert f.describe().startswith(f"[{f.obligation}]")


def _spec():
    p = parse_formula
    return GR1Spec(
        variables=(Variable("a", "env"), Variable("n", "sys", 0, 2)),
        sys_init=make_conjuncts("sys_init", [p("n = 0")]),
        sys_safety=make_conjuncts("sys_safety", [p("a' -> n' != n")]),
        env_liveness=make_conjuncts("env_liveness", [p("a")]),
        sys_liveness=make_conjuncts("sys_liveness", [p("n = 2"), p("n = 0")]),
        name="counter")


@pytest.mark.parametrize("semantics", ["standard", "robotics"])
def test_named_failures(semantics):
    spec = _spec()
    game = Game(spec)
    cert = certificate_document(game, semantics)
    assert verify_certificate(spec, cert, semantics).ok
    # An empty invariant breaks the initial obligation.
    bad = copy.deepcopy(cert)
    bad["invariant"] = 0
    res = verify_certificate(spec, bad, semantics)
    assert "initial" in {f.obligation for f in res.failures}
    # A constant output n' = 0 breaks safety (when a' holds and n = 0) and progress.
    bad = copy.deepcopy(cert)
    for g in bad["goals"]:
        for b in g["outputs"]:
            g["outputs"][b] = 0
    res = verify_certificate(spec, bad, semantics)
    obl = {f.obligation for f in res.failures}
    assert "safety" in obl
    f = next(f for f in res.failures if f.obligation == "safety")
    assert [c.id for c in f.conjuncts] == ["SYS_TRANS:1"]
    assert len(f.states) == 2 and f.input is not None
    # No layers: no rank, so progress fails.
    bad = copy.deepcopy(cert)
    bad["goals"][0]["layers"] = []
    res = verify_certificate(spec, bad, semantics)
    assert {f.obligation for f in res.failures} == {"liveness"}


@pytest.mark.parametrize("mutate,path", [
    (lambda d: d["nodes"].append(["zz", False, 0, 1]), "$.nodes["),
    (lambda d: d["nodes"].append(["a", False, 0, 10 ** 6]), "$.nodes["),
    (lambda d: d.update(invariant=10 ** 6), "$.invariant"),
    (lambda d: d["bits"].update(n=["n@0"]), "$.bits.n"),
    (lambda d: d["goals"][0]["outputs"].pop("n@1"), "$.goals[0].outputs: missing sys bit"),
    (lambda d: d.pop("goals"), "$: missing key 'goals'"),
])
def test_malformed_certificate(mutate, path):
    spec = _spec()
    cert = certificate_document(Game(spec), "standard")
    mutate(cert)
    with pytest.raises(SchemaError) as err:
        read_certificate(cert, spec)
    assert path in str(err.value)


def test_sets_must_not_read_primed_bits():
    spec = _spec()
    cert = certificate_document(Game(spec), "standard")
    cert["nodes"].append(["a", True, 0, 1])
    cert["invariant"] = len(cert["nodes"]) + 1
    res = verify_certificate(spec, cert, "standard")
    assert any("reads a primed bit" in f.message for f in res.failures)


def _split_spec():
    """Like :func:`_spec` with sys safety as one conjunct of two parts."""
    p = parse_formula
    return GR1Spec(
        variables=(Variable("a", "env"), Variable("n", "sys", 0, 2)),
        sys_init=make_conjuncts("sys_init", [p("n = 0")]),
        sys_safety=make_conjuncts("sys_safety", [p("(a' -> n' != n) & (n = 2 -> n' != 2)")]),
        env_liveness=make_conjuncts("env_liveness", [p("a")]),
        sys_liveness=make_conjuncts("sys_liveness", [p("n = 2"), p("n = 0")]),
        name="counter2")


def test_safety_failures_name_the_part_of_a_conjunction():
    spec = _split_spec()
    cert = certificate_document(Game(spec), "standard")
    assert verify_certificate(spec, cert, "standard").ok
    bad = copy.deepcopy(cert)
    for g in bad["goals"]:
        for b in g["outputs"]:
            g["outputs"][b] = 0          # n' = 0 always: violates the first part only
    res = verify_certificate(spec, bad, "standard")
    safety = [f for f in res.failures if f.obligation == "safety"]
    assert safety and all([c.id for c in f.conjuncts] == ["SYS_TRANS:1"] for f in safety)
    assert all("its part a' -> n' != n" in f.message for f in safety), safety[0].message
    assert not any("n = 2 -> n' != 2" in f.message for f in safety)


@pytest.mark.parametrize("broken", [False, True])
def test_goals_in_parallel_give_the_same_result(broken):
    spec = _spec()
    cert = certificate_document(Game(spec), "standard")
    if broken:
        for b in cert["goals"][1]["outputs"]:
            cert["goals"][1]["outputs"][b] = 0
        cert["goals"][0]["layers"] = []
    one = verify_certificate(spec, cert, "standard", jobs=1)
    seen = []
    two = verify_certificate(spec, cert, "standard", jobs=2, progress=seen.append)
    assert one.ok == two.ok == (not broken)
    assert [f.describe() for f in one.failures] == [f.describe() for f in two.failures]
    assert dict(one.stats)["z3 queries"] == dict(two.stats)["z3 queries"]
    assert dict(two.stats)["jobs"] == 2 and len(seen) == len(cert["goals"])
    if broken:
        assert {f.obligation for f in two.failures} >= {"safety", "liveness"}
