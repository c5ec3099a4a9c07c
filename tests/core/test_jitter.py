"""The scheduling-floor arithmetic of windftc.jitter against closed forms (no timing)."""
from __future__ import annotations

import math

import pytest

from windftc.jitter import Floor


def floor(lateness, period=0.01):
    x = tuple(sorted(lateness))
    return Floor(period, period / 4, len(x), sum(v > period / 4 for v in x) / len(x),
                 0.0, 0.0, max(x) * 1e3, x)


def test_miss_fraction_is_the_chance_that_four_hops_add_up_past_the_period():
    assert floor([0.002] * 10).miss_fraction() == 0.0  # 4 x 2 ms < 10 ms
    assert floor([0.003] * 10).miss_fraction() == 1.0  # 4 x 3 ms > 10 ms
    # half on time, half 6 ms late: a miss needs 2 or more late hops of 4:
    # 1 - (C(4,0) + C(4,1)) / 2**4 = 11/16
    f = floor([0.0] * 50 + [0.006] * 50)
    p = 11 / 16
    sigma = math.sqrt(p * (1 - p) / 20000)
    assert f.miss_fraction() == pytest.approx(p, abs=5 * sigma)
    q = 1 / 16  # a 20 ms period: only 4 late hops of 4 (24 ms) pass it
    assert f.miss_fraction(0.02) == pytest.approx(q, abs=5 * math.sqrt(q * (1 - q) / 20000))
    assert f.late_for(0.005) == 0.5


def test_realtime_factor_is_the_fastest_that_keeps_the_period():
    assert floor([0.0005] * 20).realtime_factor(0.01) == 1.0
    assert floor([0.004] * 20).realtime_factor(0.01) == 0.5   # 16 ms > 10, < 20
    assert floor([0.006] * 20).realtime_factor(0.01) == 0.25  # 24 ms > 20, < 40
    assert floor([0.5] * 20).realtime_factor(0.01) == 0.25    # none keeps it: the slowest
