"""Mutated inputs through every reader: the contract of issue 44.

Each file kind gr1kit reads (tests/fuzzing.py's targets) is mutated as a
tired user or a broken disk would: truncated, a byte flipped, a line
deleted, repeated or swapped, nested very deep, a number made huge, bytes
that are not UTF-8.  The command that reads it must end with exit 0-4,
one line for an error, no traceback, never exit 5, within its budgets.
Every input the coverage-guided fuzzer (benchmarks/fuzz_readers.py) found
breaking that is kept in ``fuzz_crashers/`` (named ``TARGET-what.bin``)
and replayed here.
"""
import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fuzzing

CRASHERS = Path(__file__).parent / "fuzz_crashers"


@pytest.fixture(scope="module")
def seeds(tmp_path_factory):
    return fuzzing.make_seeds(tmp_path_factory.mktemp("fuzz") / "seeds")


def _targets():
    return [t.name for t in fuzzing.available_targets()]


def _keeps_the_contract(target, data, seeds, work):
    outcome = fuzzing.run_target(fuzzing.BY_NAME[target], data, seeds, work)
    assert fuzzing.violation(outcome) is None, (data[:300], outcome)
    return outcome


def _lines(data):
    return data.split(b"\n")


def truncate(data, k):
    return data[:k % (len(data) + 1)]


def flip(data, k, bit):
    if not data:
        return data
    k %= len(data)
    return data[:k] + bytes([data[k] ^ (1 << bit)]) + data[k + 1:]


def delete_line(data, k):
    ls = _lines(data)
    del ls[k % len(ls)]
    return b"\n".join(ls)


def repeat_line(data, k, times):
    ls = _lines(data)
    k %= len(ls)
    return b"\n".join(ls[:k] + [ls[k]] * times + ls[k:])


def swap_lines(data, k, j):
    ls = _lines(data)
    k, j = k % len(ls), j % len(ls)
    ls[k], ls[j] = ls[j], ls[k]
    return b"\n".join(ls)


def nest(data, k, depth):
    """Wrap the value or formula at byte ``k`` in ``depth`` brackets (JSON
    lists or formula parentheses, whichever the byte sits in)."""
    k %= len(data) + 1
    if data.lstrip().startswith((b"{", b"[{")):
        return data[:k] + b"[" * depth + b"0" + b"]" * depth + data[k:]
    return data[:k] + b"(" * depth + data[k:k + 1] + b")" * depth + data[k + 1:]


def huge(data, k, digits):
    """Make the ``k``-th number of the file ``digits`` digits long."""
    numbers = list(re.finditer(rb"\d+", data))
    if not numbers:
        return data + b"9" * digits
    m = numbers[k % len(numbers)]
    return data[:m.start()] + b"9" * digits + data[m.end():]


def not_utf8(data, k):
    k %= len(data) + 1
    return data[:k] + b"\xff\xfe\xc3" + data[k:]


_K = st.integers(0, 10**6)
MUTATIONS = st.one_of(
    st.tuples(st.just(truncate), _K),
    st.tuples(st.just(flip), _K, st.integers(0, 7)),
    st.tuples(st.just(delete_line), _K),
    st.tuples(st.just(repeat_line), _K, st.integers(2, 50)),
    st.tuples(st.just(swap_lines), _K, _K),
    st.tuples(st.just(nest), _K, st.sampled_from([50, 5000, 200_000])),
    st.tuples(st.just(huge), _K, st.sampled_from([19, 40, 400, 5000])),
    st.tuples(st.just(not_utf8), _K),
)


@settings(max_examples=50)
@given(target=st.sampled_from(_targets()), mutation=MUTATIONS)
def test_a_mutated_file_keeps_the_contract(seeds, tmp_path_factory, target, mutation):
    fn, *args = mutation
    data = fn((seeds / fuzzing.BY_NAME[target].file).read_bytes(), *args)
    _keeps_the_contract(target, data, seeds, tmp_path_factory.mktemp("run"))


@pytest.mark.parametrize("target", _targets())
def test_bytes_that_are_not_utf8_name_the_file_in_one_line(seeds, tmp_path, target):
    t = fuzzing.BY_NAME[target]
    out = _keeps_the_contract(target, not_utf8((seeds / t.file).read_bytes(), 10**6), seeds,
                              tmp_path / "run")
    assert out.code == 2 and t.file in out.stderr and "not UTF-8" in out.stderr, out


@pytest.mark.parametrize("target", _targets())
def test_the_seeds_themselves_are_accepted(seeds, tmp_path, target):
    t = fuzzing.BY_NAME[target]
    out = _keeps_the_contract(target, (seeds / t.file).read_bytes(), seeds, tmp_path / "run")
    assert out.code in (0, 1), out


@pytest.mark.parametrize("crasher", sorted(CRASHERS.glob("*.bin")), ids=lambda p: p.stem)
def test_every_crasher_found_is_fixed(seeds, tmp_path, crasher):
    target = next(t for t in sorted(fuzzing.BY_NAME, key=len, reverse=True)
                  if crasher.stem.startswith(t + "-"))
    if target not in _targets():
        pytest.skip(f"{target}'s seeds need ../shared")
    out = _keeps_the_contract(target, crasher.read_bytes(), seeds, tmp_path / "run")
    assert out.code == 2, out
