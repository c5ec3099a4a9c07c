"""TorqueController: region II MPPT, region III constant power, smooth switch."""
from __future__ import annotations

import math

import numpy as np
import pytest

from windftc_control.torque import (TorqueController, band_pass, crossover_speed,
                                    default_config_path, load_torque_params, speed_low_pass)
from windftc_interfaces.config import ConfigError
from windftc_interfaces.contract import DEG

K, PR, ETA = 1.2171, 4.8e6, 0.98


def est(omega_g, beta=0.0):
    return (beta, beta, beta, omega_g / 95.0, omega_g, 0.0, 0.0, 15.0)


def test_k_opt_is_a_generator_side_gain():
    """Table 4-4 K_opt vs rho*pi*R^5*Cp_max/(2*lambda^3) (seed Cp_max 0.4797, lambda 8.2)."""
    k_rotor = 0.5 * 1.225 * math.pi * 57.5**5 * 0.4797 / 8.2**3
    assert k_rotor / 95**3 == pytest.approx(K, rel=0.01)  # generator convention matches
    assert k_rotor == pytest.approx(1.052e6, rel=1e-3)  # rotor convention: 6 orders off


def test_region_values():
    c = TorqueController.from_config()
    for w in (90.0, 120.0, 150.0):
        c.reset()
        assert c.step(est(w))[0] == pytest.approx(K * w * w, rel=1e-12)
    c.reset()
    for _ in range(300):  # blend time 1 s, then pure region III
        tau = c.step(est(165.0, 5 * DEG))[0]
    assert tau == pytest.approx(PR / (ETA * 165.0), rel=1e-12)
    assert ETA * tau * 165.0 == pytest.approx(PR, rel=1e-12)


def test_curves_meet_at_the_entry_speed():
    wx = crossover_speed(K, PR, ETA)
    assert wx == pytest.approx(159.06, abs=0.01) and wx < 162.0
    t2, t3 = TorqueController().region_torques(wx)
    assert t2 == pytest.approx(t3, rel=1e-12)


def test_switch_is_continuous_both_ways():
    """Slow speed sweep through both switches, no rate limit: the per-step torque
    change stays at curve-slope + blend level; an instantaneous switch would jump
    by |T_III - T_II| = 7.3 kN*m at the exit speed 147 rad/s."""
    c = TorqueController(tau_rate_max=math.inf, tau_max=1e5)
    up = np.arange(130.0, 170.0, 0.02)
    ws = np.concatenate([up, up[::-1]])
    taus, regions = [], []
    for w in ws:
        beta = max(0.0, (w - 162.0) * 2.0) * DEG  # pitch active above nominal speed
        taus.append(c.step(est(w, beta))[0])
        regions.append(c.region3)
    d = np.abs(np.diff(taus))
    t2, t3 = c.region_torques(c.omega_exit)
    assert t3 - t2 > 7000.0
    # bound: curve slopes + blend rate x the largest gap met while blending
    # (the speed keeps falling 0.02 rad/s per step for t_blend/dt steps)
    t2e, t3e = c.region_torques(c.omega_exit - 0.02 * c.t_blend / c.dt)
    slope = 2 * K * 170 * 0.02
    assert d.max() < slope + (t3e - t2e) * c.dt / c.t_blend
    assert d.max() < 0.02 * (t3 - t2)  # i.e. no jump
    assert any(regions) and not regions[0] and not regions[-1]
    # hysteresis: one entry and one exit
    assert np.count_nonzero(np.diff(np.asarray(regions, int))) == 2


def test_no_chatter_near_the_switching_speed():
    rng = np.random.default_rng(0)
    c = TorqueController()
    regions = [c.step(est(159.0 + rng.normal(0, 2.0)))[0] and c.region3 for _ in range(5000)]
    assert np.count_nonzero(np.diff(np.asarray(regions, int))) <= 1


def test_rate_and_magnitude_limits():
    c = TorqueController.from_config()
    rng = np.random.default_rng(1)
    w = np.clip(150 + np.cumsum(rng.normal(0, 3, 5000)), 5.0, 300.0)
    taus = np.array([c.step(est(x, rng.uniform(0, 5) * DEG))[0] for x in w])
    assert taus.min() >= c.tau_min and taus.max() <= c.tau_max
    assert np.max(np.abs(np.diff(taus))) <= c.tau_rate_max * c.dt * (1 + 1e-12)
    c.reset()
    c.step(est(100.0))
    assert c.step(est(165.0))[0] - K * 100.0**2 == pytest.approx(c.tau_rate_max * c.dt)


def test_config_values_and_errors(tmp_path):
    p = load_torque_params()
    assert p["k_opt"] == K and p["p_rated"] == PR and p["eta_g"] == ETA
    assert p["beta_active"] == pytest.approx(0.5 * DEG)
    text = default_config_path().read_text()
    bad = tmp_path / "torque.yaml"
    for old, new, key in [("omega_delta: 15.0", "omega_delta: 1.0", "omega_delta"),
                          (None, "eta_g: 1.5", "eta_g"),  # turbine facts: a file may set its own
                          ("tau_max: 36000.0", "tau_max: -1.0", "tau_max"),
                          (None, "k_opt: fast", "k_opt"),
                          ("speed_filter_freq: 5.0", "speed_filter_freq: 400.0", "speed_filter_freq")]:
        bad.write_text(text.replace(old, new, 1) if old else text + new + "\n")
        with pytest.raises(ConfigError) as ei:
            load_torque_params(bad)
        assert ei.value.file == str(bad) and ei.value.key == key


# ------------------------------------------------- speed filter / drivetrain damper

W_MODE = 28.6  # rad/s, shaft torsional mode seen in closed loop (docs/seed-notes.md)
DT = 0.01


def _fit(x, w, k0=1000, dt=DT):
    """Least-squares ``x[k0:] ~ c0 + a*sin(w t) + b*cos(w t)``, t = k*dt; returns (a, b)."""
    x = np.asarray(x)[k0:]
    t = (np.arange(len(x)) + k0) * dt
    m = np.column_stack([np.ones_like(t), np.sin(w * t), np.cos(w * t)])
    return np.linalg.lstsq(m, np.asarray(x), rcond=None)[0][1:]


@pytest.mark.parametrize("zeta", [0.7, 1.0, 2.0])
def test_speed_filter_is_step_invariant_with_dc_gain_one(zeta):
    """Exact (ZOH) discretisation: the sampled step response equals the continuous one
    y_c((k+1) dt) (the output is read after the update), for all three eigenvalue cases."""
    wn = 5.0
    f = speed_low_pass(wn, zeta, DT)
    assert f.seed(162.0) == 162.0
    assert all(f.step(162.0) == pytest.approx(162.0, rel=1e-14) for _ in range(500))  # DC gain 1
    f.seed(0.0)
    y = np.array([f.step(1.0) for _ in range(400)])
    t = (np.arange(400) + 1) * DT
    if zeta < 1:
        wd = wn * math.sqrt(1 - zeta * zeta)
        yc = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta * zeta) * np.sin(wd * t))
    elif zeta == 1:
        yc = 1 - np.exp(-wn * t) * (1 + wn * t)
    else:
        l1, l2 = wn * (-zeta + math.sqrt(zeta**2 - 1)), wn * (-zeta - math.sqrt(zeta**2 - 1))
        yc = 1 + (l2 * np.exp(l1 * t) - l1 * np.exp(l2 * t)) / (l1 - l2)
    assert np.max(np.abs(y - yc)) < 1e-12


def test_speed_filter_attenuates_the_torsional_mode_as_designed():
    c = TorqueController.from_config()
    f = c.speed_filter
    design = abs(f.response(W_MODE))  # wn^2/|wn^2 - w^2 + 2j zeta wn w| = 0.0306 (-30 dB) at 5 rad/s
    assert design == pytest.approx(25.0 / abs(25.0 - W_MODE**2 + 2j * 0.7 * 5.0 * W_MODE), rel=1e-12)
    assert design < 0.035
    n = 3000
    u = 162.0 + np.sin(W_MODE * np.arange(n) * DT)
    f.seed(162.0)
    y = np.array([f.step(x) for x in u])
    a, b = _fit(y, W_MODE)
    assert math.hypot(a, b) == pytest.approx(design, rel=0.03)  # discrete vs continuous design
    # damper band-pass: unit gain at its centre, nothing at DC
    bp = band_pass(c.damper.w0, c.damper.zeta, DT)
    assert bp.seed(162.0) == 0.0 and abs(bp.step(162.0)) < 1e-12
    y = np.array([bp.step(x) for x in 162.0 + np.sin(bp.w0 * np.arange(n) * DT)])
    a, b = _fit(y, bp.w0)
    assert math.hypot(a, b) == pytest.approx(1.0, rel=0.02) and abs(math.atan2(b, a)) < 0.2


def _ripple_damping(c, amp=0.5, w=W_MODE, n=3000):
    """In-phase torque per speed [N*m*s/rad] for omega_g = 162 + amp*sin(w t) in region III."""
    beta = 5 * DEG
    taus = [c.step(est(162.0 + amp * math.sin(w * k * DT), beta))[0] for k in range(n)]
    a, b = _fit(taus, w)
    return a / amp


def test_torsional_speed_oscillation_is_damped_by_the_torque():
    """Open loop (no plant): a 28.6 rad/s speed swing in region III.  On the raw speed the
    P/omega law answers with -T/omega = -187 N*m*s/rad (the closed-loop bug: a negative
    damper, larger than B_g = 45.6); with the filter and the damper the answer is positive."""
    t_rated = PR / (ETA * 162.0)
    raw = TorqueController(speed_filter_freq=0.0, dtd_gain=0.0)
    assert _ripple_damping(raw) == pytest.approx(-t_rated / 162.0, rel=0.01)  # -186.6
    lp_only = TorqueController.from_params({**load_torque_params(), "dtd_gain": 0.0})
    d_lp = _ripple_damping(lp_only)
    assert 0.0 < d_lp < 0.05 * t_rated / 162.0  # 2nd-order low-pass: past -90 deg, |H| ~ 0.03
    c = TorqueController.from_config()
    design = (c.dtd_gain * c.damper.response(W_MODE).real
              - t_rated / 162.0 * c.speed_filter.response(W_MODE).real)
    d = _ripple_damping(c)
    assert design > 250.0 and d == pytest.approx(design, rel=0.1)
    assert d > 45.6  # the damper alone outweighs the generator friction


def test_filters_seed_on_reset_no_start_transient():
    c = TorqueController.from_config()
    for kw in ({}, {"omega0": 165.0}):  # first sample, or explicit seed
        c.reset(**kw)
        taus = [c.step(est(165.0, 5 * DEG))[0] for _ in range(50)]
        assert np.allclose(taus, PR / (ETA * 165.0), rtol=1e-12)
