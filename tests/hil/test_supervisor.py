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
