"""The input stamp guard (:class:`~windftc_interfaces.rosio.StampGuard`), pure: no ROS.

Hand-written cases are the issue-20 drills (a nanosecond bit flip, three samples
stamped +1e5 s, a restarted lockstep plant); the hypothesis properties state the
contract of ``docs/ros2.md`` for any history: one sample never moves the
timeline, and a consistent stream is always followed again within
``resync_after`` samples (no freeze).
"""
from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from windftc_interfaces.rosio import STAMP_RATE_MAX, StampGuard

P = 10_000_000  # ns, the 100 Hz contract period
T30 = 30 * 10**9


def flip_nsec(ns: int, bit: int) -> int:
    """``ns`` with bit ``bit`` of its ``header.stamp.nanosec`` field flipped."""
    sec, nsec = divmod(ns, 10**9)
    return sec * 10**9 + (nsec ^ (1 << bit))


def lockstep(g: StampGuard, k0: int, n: int, wall0: float = 0.0, dw: float = 1e-4):
    """Feed a lockstep stream k0..k0+n-1 (dw wall seconds per step); return the reasons."""
    return [g.offer((k0 + j) * P, wall0 + j * dw)[0] for j in range(n)]


def test_bit29_flip_in_lockstep_is_rejected_and_resends_go_on():
    """Item 1: a copy of sample 30.00 s with nanosecond bit 29 set (+0.537 s) is rejected,
    and the next sample and any re-send of it are accepted (the run cannot freeze)."""
    g = StampGuard(period=0.01, max_jump=1.0)
    assert lockstep(g, 2990, 11) == [""] * 11          # up to 30.00 s
    flipped = flip_nsec(T30, 29)
    assert flipped - T30 == 536_870_912
    reason, resynced = g.offer(flipped, 0.0011)
    assert "after the last accepted 30.000000" in reason and not resynced
    assert g.ref_ns == T30
    assert g.offer(T30 + P, 0.0012) == ("", False)     # 30.01 s: in sequence
    for w in (0.03, 0.06, 0.12):                        # lockstep re-sends of 30.01 s
        assert g.offer(T30 + P, w) == ("", False)


def test_bit27_flip_in_wall_clock_is_ahead_of_the_local_clock():
    """Item 2: in wall-clock mode (100 Hz in real time) a +0.134 s flip arriving 5 ms after
    the last sample exceeds 2 periods + STAMP_RATE_MAX x 5 ms and is rejected."""
    g = StampGuard(period=0.01)
    for k in range(10):
        assert g.offer(1_000_000_000 + k * P, k * 0.01) == ("", False)
    last = 1_000_000_000 + 9 * P
    assert 2 * P + STAMP_RATE_MAX * 0.005 * 1e9 < (1 << 27)
    assert flip_nsec(last, 27) - last == 134_217_728
    assert g.offer(flip_nsec(last, 27), 0.095)[0]
    assert g.offer(last + P, 0.10) == ("", False)
    # a real gap (4 lost samples) in real time is accepted
    assert g.offer(last + 6 * P, 0.15) == ("", False)


def test_three_future_samples_then_the_real_stream_comes_back():
    """Item 3: three consistent samples at +1e5 s are a new timeline (a re-based driver) and
    adopted; the real stream is then re-adopted after 3 samples, so output resumes."""
    g = StampGuard(period=0.01, resync_after=3)
    lockstep(g, 100, 5, dw=0.01)
    far = 10**14
    out = [g.offer(far + j * P, 0.05 + 0.01 * j) for j in range(3)]
    assert [r == "" for r, _ in out] == [False, False, True] and out[2][1]
    assert g.ref_ns == far + 2 * P
    back = [g.offer((105 + j) * P, 0.08 + 0.01 * j) for j in range(3)]
    assert back[2] == ("", True) and g.ref_ns == 107 * P
    assert g.resyncs == 2


def test_restarted_lockstep_plant_is_followed_from_its_resends():
    """A lockstep plant restarted at t = 0 re-sends sample 0 while nobody answers: three
    copies of the same stamp are consistent, so the node follows the new run."""
    g = StampGuard(period=0.01)
    lockstep(g, 500, 3)
    assert [g.offer(0, w)[1] for w in (1.0, 1.03, 1.09)] == [False, False, True]
    assert g.ref_ns == 0


def test_accepted_sample_clears_the_candidates():
    g = StampGuard(period=0.01)
    lockstep(g, 0, 3)
    far = 10**12
    assert g.offer(far, 0.01)[0] and g.offer(far + P, 0.02)[0]
    assert g.offer(3 * P, 0.021) == ("", False)        # the real stream goes on
    assert g.offer(far + 2 * P, 0.03)[0]               # the 3rd far sample does not re-sync
    assert g.ref_ns == 3 * P


stamps = st.integers(min_value=-(2**62), max_value=2**62)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(k=st.integers(0, 10**6), bad=stamps, dw=st.floats(1e-5, 2e-3))
def test_one_bad_sample_never_moves_the_timeline(k, bad, dw):
    """Any single stamp between two samples of a lockstep stream changes nothing that follows:
    every later sample is accepted, exactly as without it."""
    g = StampGuard(period=0.01)
    assert lockstep(g, k, 5, dw=dw) == [""] * 5
    reason, _ = g.offer(bad, 5 * dw)
    if reason:
        assert g.ref_ns == (k + 4) * P
    elif bad != (k + 4) * P:  # accepted only if in sequence: at most 2 periods ahead
        assert 0 < bad - (k + 4) * P <= 2 * P
        return
    assert lockstep(g, k + 5, 5, wall0=6 * dw, dw=dw) == [""] * 5


@settings(max_examples=300, deadline=None, derandomize=True)
@given(history=st.lists(st.tuples(stamps, st.floats(0.0, 5.0)), max_size=30),
       k=st.integers(0, 10**6), resync=st.integers(1, 5))
def test_any_history_then_a_consistent_stream_is_followed(history, k, resync):
    """Liveness: whatever came before (garbage, jumps, repeats), a lockstep stream of
    ``resync_after`` samples is followed from then on (no stream is rejected for good)."""
    g = StampGuard(period=0.01, resync_after=resync)
    wall = 0.0
    for ns, dw in history:
        wall += dw
        g.offer(ns, wall)
    out = lockstep(g, k, resync + 3, wall0=wall + 0.01, dw=1e-4)
    assert out[resync - 1:] == [""] * 4
    assert g.ref_ns == (k + resync + 2) * P
