"""Pitch actuator, eq. GrindEQ__4-6_ with the limits of Remark 4-2."""
import math
import random

import pytest

from windftc_plant.pitch import PitchActuator

DEG = math.pi / 180
LO, HI, RATE = -3 * DEG, 90 * DEG, 8 * DEG

# Table 4-FF2 (l.1855-1870): fault free, hydraulic pressure drop f = 0.1 .. 1.0, high air content
TABLE_4_FF2 = [
    (11.1100, 0.600), (10.5952, 0.5953), (10.0541, 0.5916), (9.4822, 0.5895),
    (8.8734, 0.5895), (8.2197, 0.5927), (7.5094, 0.6010), (6.7244, 0.6178),
    (5.8347, 0.6505), (4.7823, 0.7187), (3.4200, 0.9000), (5.7300, 0.4500),
]


def _step_response(wn, zeta, h, amplitude=0.5 * DEG, start=10 * DEG, duration=None):
    a = PitchActuator(wn, zeta, LO, HI, RATE)
    a.reset(start)
    duration = duration or 12.0 / (zeta * wn)
    n = int(round(duration / h))
    ys = []
    for _ in range(n):
        ys.append((a.step(start + amplitude, h) - start) / amplitude)
    return ys, a


@pytest.mark.parametrize("wn, zeta", TABLE_4_FF2)
def test_step_overshoot_and_peak_time_match_second_order_formulas(wn, zeta):
    h = 1e-3
    ys, _ = _step_response(wn, zeta, h)
    k = max(range(len(ys)), key=ys.__getitem__)
    mp, tp = PitchActuator.step_response_peak(wn, zeta)
    assert mp == pytest.approx(math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2)))
    assert ys[k] - 1.0 == pytest.approx(mp, abs=2e-6)
    assert (k + 1) * h == pytest.approx(tp, abs=1.5 * h)
    assert ys[-1] == pytest.approx(1.0, abs=1e-4)


@pytest.mark.parametrize("wn, zeta", [TABLE_4_FF2[0], TABLE_4_FF2[10], TABLE_4_FF2[11]])
def test_trajectory_at_plant_step_matches_analytic_response(wn, zeta):
    # At the plant's h = 0.01 s the sampled response is the exact one to ~1e-6.
    h = 0.01
    ys, _ = _step_response(wn, zeta, h, duration=3.0)
    wd = wn * math.sqrt(1 - zeta ** 2)
    for k, y in enumerate(ys, 1):
        t = k * h
        exact = 1 - math.exp(-zeta * wn * t) * (math.cos(wd * t) + zeta * wn / wd * math.sin(wd * t))
        assert y == pytest.approx(exact, abs=2e-6)


@pytest.mark.parametrize("zeta", [1.0, 1.5, 5.0])
def test_no_overshoot_for_zeta_at_least_one(zeta):
    ys, _ = _step_response(5.0, zeta, 1e-3)
    assert max(ys) <= 1.0 + 1e-12
    assert PitchActuator.step_response_peak(5.0, zeta) == (0.0, math.inf)


@pytest.mark.parametrize("wn, zeta", [(11.11, 0.6), (3.42, 0.9), (100.0, 0.05), (50.0, 0.01)])
def test_limits_never_exceeded_under_saturating_commands(wn, zeta):
    rng = random.Random(7)
    a = PitchActuator(wn, zeta, LO, HI, RATE)
    a.reset(0.0)
    h = 0.01
    prev = a.beta
    for k in range(6000):
        if k % 150 == 0:  # bang-bang far beyond both stops, plus random jumps
            ref = rng.choice([-90 * DEG, 180 * DEG, rng.uniform(-10, 100) * DEG])
        b = a.step(ref, h)
        assert LO <= b <= HI
        assert abs(a.beta_dot) <= RATE
        assert abs(b - prev) <= RATE * h * (1 + 1e-12)
        for s in a.stage_beta:
            assert LO <= s <= HI
        prev = b
    # Both stops were reached and held.
    a.reset(10 * DEG)
    for _ in range(3000):
        a.step(200 * DEG, h)
    assert a.beta == HI and a.beta_dot == 0.0
    for _ in range(3000):
        a.step(-200 * DEG, h)
    assert a.beta == LO and a.beta_dot == 0.0


def test_large_step_moves_at_the_rate_limit():
    a = PitchActuator(11.11, 0.6, LO, HI, RATE)
    a.reset(0.0)
    h, n, rates = 0.01, 0, []
    while a.beta < 19.99 * DEG:
        a.step(20 * DEG, h)
        rates.append(a.beta_dot)
        n += 1
    # 20 deg at 8 deg/s takes at least 2.5 s; the linear model alone would take ~0.3 s.
    assert 2.5 <= n * h <= 2.9
    assert rates[n // 2] == RATE  # pressed against the rate limit mid-way


def test_set_dynamics_changes_one_actuator_and_reset_restores():
    a = PitchActuator(11.11, 0.6, LO, HI, RATE)
    a.set_dynamics(3.42, 0.9)
    assert (a.omega_n, a.zeta) == (3.42, 0.9)
    a.reset(0.1)
    assert (a.omega_n, a.zeta) == (11.11, 0.6)
    with pytest.raises(ValueError):
        a.set_dynamics(0.0, 0.6)


def test_resting_fast_path_is_exact():
    a = PitchActuator(11.11, 0.6, LO, HI, RATE)
    a.reset(5 * DEG)
    a.step(5 * DEG, 0.01)
    assert (a.beta, a.beta_dot) == (5 * DEG, 0.0)


# ----------------------------------------------------------------- exact (ZOH) step
def _expm(m):
    """exp of a 2x2 matrix by scaling and squaring of its Taylor series in 60-digit decimal
    arithmetic (independent of the closed form under test, and free of its rounding)."""
    from decimal import Decimal, localcontext

    with localcontext() as ctx:
        ctx.prec = 60
        s = 24
        a = [[Decimal(x) / Decimal(2) ** s for x in row] for row in m]

        def mul(p, q):
            return [[p[i][0] * q[0][j] + p[i][1] * q[1][j] for j in range(2)] for i in range(2)]

        out = [[Decimal(1), Decimal(0)], [Decimal(0), Decimal(1)]]
        term = [row[:] for row in out]
        for k in range(1, 30):
            term = [[x / k for x in row] for row in mul(term, a)]
            out = [[out[i][j] + term[i][j] for j in range(2)] for i in range(2)]
        for _ in range(s):
            out = mul(out, out)
        return [float(x) for row in out for x in row]


@pytest.mark.parametrize("wn, zeta", TABLE_4_FF2 + [(5.0, 1.0), (5.0, 1.0 + 1e-7), (5.0, 1.5),
                                                     (5.0, 5.0), (100.0, 0.05), (50.0, 0.01)])
@pytest.mark.parametrize("t", [1e-3, 5e-3, 0.01, 0.1])
def test_transition_matrix_is_the_matrix_exponential(wn, zeta, t):
    """Phi(t) of the closed form (cos/sin, cosh/sinh, series near zeta = 1) == e^{A t}."""
    from windftc_plant.pitch import zoh_transition

    phi = zoh_transition(wn, zeta, t)
    ref = _expm([[0.0, t], [-wn * wn * t, -2.0 * zeta * wn * t]])  # the float entries of A t
    scale = max(abs(x) for x in ref)
    for got, want in zip(phi, ref):
        assert got == pytest.approx(want, abs=1e-14 * scale)


@pytest.mark.parametrize("wn, zeta", TABLE_4_FF2)
def test_exact_step_is_the_closed_form_response_and_rk4_lies_within_its_error(wn, zeta):
    """At the plant's h = 0.01 s: the ZOH step follows the analytic step response of eq.
    GrindEQ__4-6_ to rounding; the saturated RK4 (the earlier method) differs from it by
    at most the sum of its local truncation bounds ||A h||^5/5! e^{||A h||} ||x||."""
    import numpy as np

    from windftc_plant.pitch import pitch_coefficients, pitch_rk4

    h, start, amp = 0.01, 10 * DEG, 0.5 * DEG
    ys, _ = _step_response(wn, zeta, h, amplitude=amp, start=start, duration=3.0)
    w2, c = pitch_coefficients(wn, zeta)
    wd = wn * math.sqrt(1 - zeta ** 2)
    na = max(1.0, w2 + c) * h  # inf-norm of A h
    local = na ** 5 / 120.0 * math.exp(na)
    b, v, bound, worst_rk4 = start, 0.0, 0.0, 0.0
    for k, y in enumerate(ys, 1):
        t = k * h
        exact = 1 - math.exp(-zeta * wn * t) * (math.cos(wd * t) + zeta * wn / wd * math.sin(wd * t))
        # rounding: 10 deg + 0.5 deg in radians carries ~3e-17 absolute, ~4e-15 of the amplitude
        assert y == pytest.approx(exact, abs=5e-14)
        e_prev = max(abs(b - start - amp), abs(v))  # ||x|| of the RK4 state before the step
        bound += local * e_prev
        b, v = pitch_rk4(b, v, start + amp, h, w2, c, RATE, LO, HI)[:2]
        err = abs(b - start - amp * (1.0 - (1.0 - exact)))
        assert err <= bound + 1e-16
        worst_rk4 = max(worst_rk4, abs((b - start) / amp - exact))
    # RK4's old error is real (not rounding): what the exact step removes
    assert worst_rk4 > 100 * 5e-14


def test_exact_step_falls_back_to_saturated_rk4_where_a_limit_is_active():
    import numpy as np

    from windftc_plant.pitch import N_ZOH, pitch_coefficients, pitch_rk4, pitch_step, zoh_load

    rng = random.Random(11)
    wn, zeta = 11.11, 0.6
    w2, c = pitch_coefficients(wn, zeta)
    z = zoh_load(wn, zeta, 0.01, np.zeros(N_ZOH), 0)
    n_exact = n_rk4 = 0
    for _ in range(3000):
        b0 = rng.choice([LO, HI, rng.uniform(LO, HI)])
        v0 = rng.uniform(-1.2 * RATE, 1.2 * RATE)
        ref = b0 + rng.choice([rng.uniform(-1e-2, 1e-2), rng.uniform(-1.0, 1.0)])
        out = pitch_step(b0, v0, ref, 0.01, z, RATE, LO, HI)
        rk = pitch_rk4(b0, v0, ref, 0.01, w2, c, RATE, LO, HI)
        assert LO <= out[0] <= HI and abs(out[1]) <= RATE
        if out == rk:
            n_rk4 += 1
        else:
            n_exact += 1
            # exact: no limit reached at the three check points, and RK4 agrees to its error
            assert abs(v0) <= RATE and abs(out[1]) <= RATE and out[2] == b0 and out[3] == out[4]
            assert out[0] == pytest.approx(rk[0], abs=1e-6 * (abs(b0 - ref) + abs(v0)) + 1e-15)
    assert n_exact > 0 and n_rk4 > 0


def test_cache_follows_a_change_of_dynamics():
    """A fault changing (omega_n, zeta) mid-run refreshes the transition matrices: the
    actuator then steps as a fresh one with the new parameters."""
    a = PitchActuator(11.11, 0.6, LO, HI, RATE)
    a.reset(5 * DEG)
    for _ in range(20):
        a.step(6 * DEG, 0.01)
    a.set_dynamics(3.42, 0.9)
    fresh = PitchActuator(3.42, 0.9, LO, HI, RATE)
    fresh.reset(a.beta, a.beta_dot)
    for _ in range(50):
        assert a.step(4 * DEG, 0.01) == fresh.step(4 * DEG, 0.01)
        assert a.beta_dot == fresh.beta_dot
