"""The guarantees of gr1kit.testing's strategies that other tests rely on."""
from hypothesis import given

from gr1kit.logic import parse_formula, to_text
from gr1kit.logic.ast import variables_of
from gr1kit.testing import small_gr1_specs, small_variables


@given(small_variables())
def test_small_variables_are_as_documented(vs):
    env = [v.name for v in vs if v.is_bool and v.owner == "env"]
    sys_ = [v.name for v in vs if v.is_bool and v.owner == "sys"]
    ints = [v for v in vs if not v.is_bool]
    assert env == [f"e{k}" for k in range(len(env))] and 1 <= len(env) <= 2
    assert sys_ == [f"s{k}" for k in range(len(sys_))] and 1 <= len(sys_) <= 3
    assert [v.name for v in vs[:len(env) + len(sys_)]] == env + sys_
    assert len(ints) <= 1 and all(v.name == "n" and v.lo in (-1, 0, 1)
                                  and v.hi - v.lo in (1, 2) for v in ints)


@given(small_gr1_specs(max_conjuncts=3))
def test_small_gr1_specs_round_trip_and_keep_their_scopes(spec):
    env = {v.name for v in spec.env_vars}
    assert spec.name == "random"
    for part in ("env_init", "sys_init", "env_safety", "sys_safety", "env_liveness",
                 "sys_liveness"):
        assert len(spec.part(part)) <= 3
        for k, c in enumerate(spec.part(part), 1):
            assert parse_formula(to_text(c.formula)) == c.formula
            assert c.id.endswith(f":{k}")
    for c in spec.env_init:
        assert {v.name for v in variables_of(c.formula)} <= env
    for c in spec.env_init + spec.sys_init:
        assert not any(v.primed for v in variables_of(c.formula))
    for c in spec.env_safety + spec.env_liveness:
        assert {v.name for v in variables_of(c.formula) if v.primed} <= env

