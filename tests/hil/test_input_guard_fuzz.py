"""Property-based fuzzing of the node input guard (:class:`~windftc_interfaces.rosio.VectorInput`).

Beside the hand-written drills (test_fuzz.py, test_input_guard.py): hypothesis feeds a
real VectorInput (in this process, messages handed to its callback directly) arbitrary
bytes, arbitrary stamps and arbitrary values.  The guard never raises, answers every
message exactly once, counts every rejection, and accepts exactly the valid samples
that are in sequence (the contract checks and the StampGuard decide, nothing else).
"""
from __future__ import annotations

import math
import struct

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytestmark = pytest.mark.ros
import rclpy  # noqa: E402,F401  (required: an import error fails, it does not skip)

from windftc_interfaces import cdr  # noqa: E402
from windftc_interfaces.contract import TOPICS, check_vector, layout  # noqa: E402
from windftc_interfaces.rosio import StampGuard, VectorInput, WindftcNode  # noqa: E402

KEY = "cmd_pitch"
NAMES = layout(KEY)
SETTINGS = settings(max_examples=400, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def vin(ros):
    node = WindftcNode("guard_fuzz", parameter_overrides=[])
    calls = []
    v = VectorInput(node, KEY, lambda t, values, ok: calls.append((t, values, ok)))
    yield node, v, calls
    node.destroy_node()


def _fresh(v):
    v.guard = StampGuard(1.0 / TOPICS[KEY].rate_hz)
    v.last = v.last_t = None


def _message(sec, nsec, values):
    data = bytearray(cdr.codec(NAMES).encode(0.0, values))
    struct.pack_into("<iI", data, 4, sec, nsec)
    return bytes(data)


@SETTINGS
@given(data=st.binary(max_size=400))
def test_any_bytes_are_answered_once_and_never_raise(vin, data):
    node, v, calls = vin
    n0, r0 = len(calls), node.rejects.total
    v._on_msg(data)
    assert len(calls) == n0 + 1
    t, values, ok = calls[-1]
    if ok:  # random bytes that happen to be a valid sample
        assert check_vector(KEY, values) is None
    else:
        assert node.rejects.total == r0 + 1


@SETTINGS
@given(samples=st.lists(st.tuples(st.integers(-2**31, 2**31 - 1), st.integers(0, 2**32 - 1),
                                  st.lists(st.floats(allow_nan=True, allow_infinity=True),
                                           min_size=3, max_size=3)), min_size=1, max_size=12))
def test_accepted_exactly_when_valid_and_in_sequence(vin, samples):
    """A sample is accepted iff its values pass the contract check and a reference
    StampGuard fed the same valid stamps accepts its stamp; a rejected one moves nothing."""
    node, v, calls = vin
    _fresh(v)
    ref = StampGuard(1.0 / TOPICS[KEY].rate_hz)
    for sec, nsec, values in samples:
        before = (v.last, v.guard.ref_ns)
        v._on_msg(_message(sec, nsec, values))
        t, got, ok = calls[-1]
        valid = check_vector(KEY, values) is None
        ns = cdr.time_ns(sec, nsec)
        # the reference guard sees the same wall time as the node's (set on arrival)
        expect = valid and ref.offer(ns, v.last_msg_wall)[0] == ""
        assert ok == expect
        if ok:
            assert got == tuple(values) and v.guard.ref_ns == ns and math.isfinite(t)
        else:
            assert (v.last, v.guard.ref_ns) == before
