"""The plant-side supervisor in-process (pure NumPy) (the stamp guard: test_stamp_guard.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from windftc_plant.supervisor import (NO_COMMANDS, NONE, OVERSPEED, PITCH_TIMEOUT, TORQUE_TIMEOUT,
                                      Supervisor, age_in_periods)

DT, BMAX, WNOM = 0.01, math.radians(90.0), 162.0
CMD = np.array([0.1, 0.1, 0.1])


def sup(**kw):
    return Supervisor(DT, BMAX, WNOM, **kw)


def test_starts_safe_and_arms_on_first_fresh_commands():
    s = sup()
    beta, tau = s.step(0.0, 1 << 30, 1 << 30, 150.0, None, None, 20000.0)
    assert s.safe and s.cause == NO_COMMANDS
    assert np.all(beta == BMAX) and tau[0] == pytest.approx(20000.0 - 3000.0 * DT)
    beta, tau = s.step(0.01, 0, 0, 150.0, CMD, 25000.0, 20000.0)
    assert not s.safe and s.cause == NONE
    assert np.array_equal(beta, CMD) and tau[0] == 25000.0


@pytest.mark.parametrize("which,cause", [("pitch", PITCH_TIMEOUT), ("torque", TORQUE_TIMEOUT)])
def test_command_timeout_trips_after_n_periods_and_ramps_torque(which, cause):
    s = sup(timeout_periods=3)
    s.step(0.0, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    for age in (1, 2):  # late: held, still armed
        s.step(age * DT, age if which == "pitch" else 0, age if which == "torque" else 0,
               150.0, CMD, 25000.0, 25000.0)
        assert not s.safe
    beta, tau = s.step(3 * DT, 3 if which == "pitch" else 0, 3 if which == "torque" else 0,
                       150.0, CMD, 25000.0, 25000.0)
    assert s.safe and s.cause == cause and s.trips == 1
    assert np.all(beta == BMAX)
    taus = [tau[0]]
    for k in range(4, 2000):
        taus.append(s.step(k * DT, 1000, 1000, 150.0, CMD, 25000.0, 25000.0)[1][0])
    assert taus[0] == pytest.approx(25000.0 - 30.0)
    assert np.all(np.diff(taus) <= 0) and taus[-1] == 0.0  # ramped down, never below zero


def test_overspeed_trips_and_rearms_only_with_reset_and_fresh_commands():
    s = sup()
    s.step(0.0, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    s.step(0.01, 0, 0, 1.1 * WNOM + 0.01, CMD, 25000.0, 25000.0)
    assert s.safe and s.cause == OVERSPEED
    s.step(0.02, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    assert s.safe  # fresh commands alone do not re-arm
    s.request_reset()
    s.step(0.03, 2, 0, 150.0, CMD, 25000.0, 25000.0)
    assert s.safe and s.reset_pending  # commands not fresh: the reset waits
    beta, _ = s.step(0.04, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    assert not s.safe and not s.reset_pending and np.array_equal(beta, CMD)


def test_nan_speed_counts_as_overspeed_and_age_helper():
    s = sup()
    s.step(0.0, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    s.step(0.01, 0, 0, float("nan"), CMD, 25000.0, 25000.0)
    assert s.safe and s.cause == OVERSPEED
    assert age_in_periods(1.0, 1.0, DT) == 0
    assert age_in_periods(1.03, 1.0, DT) == 3
    assert age_in_periods(1.0, None, DT) > 1000


def _ages(lost):
    """Command age per period for a loss pattern: consecutive losses ending at each period."""
    age, out = 1 << 30, []
    for k, gone in enumerate(lost):
        age = age + 1 if gone else 0
        out.append(age)
    return out


def _runs_at_least(lost, n):
    """Maximal runs of ``n`` or more consecutive losses (computed apart from the supervisor)."""
    runs, cur = 0, 0
    for gone in list(lost) + [False]:
        if gone:
            cur += 1
        else:
            runs += cur >= n
            cur = 0
    return runs


def test_default_timeout_rides_through_nine_lost_periods_and_trips_on_the_tenth():
    s = sup()
    assert s.timeout_periods == 10  # the SCHEMA default (issue 20, item 11)
    s.step(0.0, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    for age in range(1, 10):  # the plant holds the last command; the supervisor passes it
        beta, tau = s.step(age * DT, age, 0, 150.0, CMD, 25000.0, 25000.0)
        assert not s.safe and np.array_equal(beta, CMD) and tau[0] == 25000.0
    s.step(10 * DT, 10, 0, 150.0, CMD, 25000.0, 25000.0)
    assert s.safe and s.cause == PITCH_TIMEOUT and s.trips == 1


@pytest.mark.parametrize("timeout", [3, 10])
def test_bernoulli_loss_trips_once_per_run_of_timeout_losses(timeout):
    """10 % independent loss over 1e5 periods (seeded): with re-arm after 1 period the trips
    are exactly the loss runs of ``timeout`` or more (about p**n per period)."""
    rng = np.random.default_rng(20)
    lost = rng.random(100_000) < 0.1
    lost[0] = False
    s = sup(timeout_periods=timeout, rearm_periods=1)
    for k, age in enumerate(_ages(lost)):
        s.step(k * DT, age, 0, 150.0, CMD, 25000.0, 25000.0)
    expected = _runs_at_least(lost, timeout)
    print(f"timeout {timeout}: {s.trips} trips, {expected} loss runs >= {timeout} in 1e5 periods "
          f"(p**n x N = {0.1 ** timeout * 1e5:.3g})")
    assert s.trips == expected and s.rearms == expected
    if timeout == 3:
        assert expected > 10  # the old default trips every ~10 s of a 10 % lossy link


def test_timeout_trip_rearms_by_itself_after_rearm_periods_of_flowing_commands():
    s = sup(timeout_periods=3, rearm_periods=20)
    s.step(0.0, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    s.step(0.03, 3, 0, 150.0, CMD, 25000.0, 25000.0)
    assert s.safe and s.cause == PITCH_TIMEOUT
    # commands back, with isolated losses (ages 0/1/2 stay within the timeout)
    pattern = [0, 1, 0, 0, 2, 0] * 10
    armed_at = None
    for i, age in enumerate(pattern, start=1):
        beta, _ = s.step(0.03 + i * DT, age, 0, 150.0, CMD, 25000.0, 25000.0)
        if not s.safe:
            armed_at = i
            break
        assert np.all(beta == BMAX)
    # the 20th flowing period has age 1; the first fresh one at or after it is the 21st
    assert armed_at == 21 and pattern[armed_at - 1] == 0
    assert s.cause == NONE and s.rearms == 1 and s.trips == 1
    # a run of timeout losses inside the window starts the count again
    s.step(1.0, 3, 0, 150.0, CMD, 25000.0, 25000.0)
    for i in range(19):
        s.step(1.01 + i * DT, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    s.step(1.2, 3, 0, 150.0, CMD, 25000.0, 25000.0)
    for i in range(19):
        s.step(1.21 + i * DT, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    assert s.safe and s.trips == 2
    s.step(1.4, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    assert not s.safe and s.rearms == 2


@pytest.mark.parametrize("how", ["overspeed", "trip", "rearm off"])
def test_overspeed_trip_command_and_rearm_off_need_reset(how):
    s = sup(timeout_periods=3, rearm_periods=0 if how == "rearm off" else 5)
    s.step(0.0, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    if how == "overspeed":
        s.step(0.01, 0, 0, 1.2 * WNOM, CMD, 25000.0, 25000.0)
    elif how == "trip":
        s.force_trip()
    else:
        s.step(0.01, 3, 0, 150.0, CMD, 25000.0, 25000.0)
    assert s.safe
    for k in range(2, 500):  # fresh commands, speed normal, for 5 s: still safe
        s.step(k * DT, 0, 0, 150.0, CMD, 25000.0, 25000.0)
        assert s.safe
    s.request_reset()
    s.step(5.0, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    assert not s.safe and s.rearms == 0


def test_rearm_waits_for_speed_below_the_limit():
    s = sup(timeout_periods=3, rearm_periods=2)
    s.step(0.0, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    s.step(0.01, 3, 0, 150.0, CMD, 25000.0, 25000.0)
    s.step(0.02, 0, 0, 1.2 * WNOM, CMD, 25000.0, 25000.0)  # overspeed while safe: needs reset now
    assert s.cause == OVERSPEED
    for k in range(3, 50):
        s.step(k * DT, 0, 0, 150.0, CMD, 25000.0, 25000.0)
    assert s.safe and s.rearms == 0


def test_schema_documents_the_loss_policy():
    from windftc_plant.supervisor import SCHEMA

    by = dict(SCHEMA)
    assert by["timeout_periods"].default == 10 and by["rearm_periods"].default == 100
    assert by["rearm_periods"].low == 0 and "reset" in by["rearm_periods"].doc
