"""PI pitch law and collective PitchController (SPEC C1, Table 4-5, Remark 4-2)."""
from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest

from windftc_control.pitch import (PITCH_LAWS, PILaw, PitchController, PitchLawUnavailable,
                                   default_config_path, load_pitch_params)
from windftc_interfaces.config import ConfigError
from windftc_interfaces.contract import DEG, PITCH_CMD_CHANNELS

DT = 0.01


def est(omega_g, beta=0.0):
    return (beta, beta, beta, omega_g / 95.0, omega_g, 3e4, 4.8e6, 15.0)


def test_pi_step_response_is_offset_plus_ramp():
    """Constant error E from rest: u_k = Kp*E + Ki*E*dt*(k+1) (backward Euler)."""
    kp, ki, e = 4 * DEG, 1 * DEG, 0.5
    law = PILaw(kp, ki, DT, -1.0, 1.0)
    law.integral = 0.0  # from rest, away from the limits
    u = np.array([law.step(e) for _ in range(1000)])
    k = np.arange(1000)
    np.testing.assert_allclose(u, kp * e + ki * e * DT * (k + 1), rtol=0, atol=1e-14)
    slope = (u[-1] - u[0]) / (999 * DT)
    assert slope == pytest.approx(ki * e, rel=1e-12)  # ramp slope Ki*E per second
    assert u[0] - slope * DT == pytest.approx(kp * e, rel=1e-12)  # offset Kp*E


def test_pi_equals_odgaard_incremental_form_with_saturation():
    """Clamping anti-windup == u_k = sat(u_{k-1} + Kp*(e_k - e_{k-1}) + Ki*dt*e_k)."""
    rng = np.random.default_rng(1)
    kp, ki, lo, hi = 4 * DEG, 1 * DEG, 0.0, 0.3
    law = PILaw(kp, ki, DT, lo, hi)
    errs = np.cumsum(rng.normal(0, 0.3, 5000))
    u_prev, e_prev = lo, 0.0
    for e in errs:
        ref = min(max(u_prev + kp * (e - e_prev) + ki * DT * e, lo), hi)
        assert law.step(e) == pytest.approx(ref, abs=1e-12)
        u_prev, e_prev = ref, e


@pytest.mark.parametrize("t_track", [None, 0.5])
def test_anti_windup_bounds_integrator_and_recovers_fast(t_track):
    kp, ki = 4 * DEG, 1 * DEG
    law = PILaw(kp, ki, DT, 0.0, 90 * DEG, t_track)
    for _ in range(100_000):  # 1000 s of under-speed by 20 rad/s
        assert law.step(-20.0) == 0.0
    # integrator bounded: the back-calculation equilibrium u_min - Ki*Tt*e ...
    tt = DT if t_track is None else t_track
    assert law.integral >= -ki * 20.0 * tt - kp * 20.0 - 1e-12
    # ... instead of the unbounded -Ki*20*1000 s = -349 rad
    steps = 0
    while law.step(+1.0) <= 0.0:
        steps += 1
    # leaves the lower limit after at most ~ (Kp*20 + Ki*20*Tt)/(Ki*1) s
    assert steps * DT <= (kp * 21 + ki * 20 * tt) / ki + DT


def test_outputs_never_leave_limits():
    rng = np.random.default_rng(2)
    law = PILaw(8 * DEG, 3 * DEG, DT, -3 * DEG, 90 * DEG)
    u = [law.step(e) for e in rng.normal(0, 50, 20000)]
    assert min(u) >= -3 * DEG and max(u) <= 90 * DEG


def test_controller_rate_and_angle_limits():
    rng = np.random.default_rng(3)
    c = PitchController("pi", {"kp": 400 * DEG, "ki": 100 * DEG})  # aggressive: limits bind
    w = 162 + np.cumsum(rng.normal(0, 2, 20000))
    beta = np.array([c.step(est(x)) for x in w])
    assert np.all(beta[:, 0] == beta[:, 1]) and np.all(beta[:, 0] == beta[:, 2])  # collective
    b = beta[:, 0]
    assert b.min() >= -3 * DEG - 1e-15 and b.max() <= 90 * DEG + 1e-15
    assert np.max(np.abs(np.diff(b))) <= 8 * DEG * DT * (1 + 1e-12)
    assert np.isclose(np.max(np.abs(np.diff(b))), 8 * DEG * DT)  # the rate limit did bind
    assert b.max() == pytest.approx(90 * DEG) or b.min() == pytest.approx(0.0)
    ch = PITCH_CMD_CHANNELS[0]
    assert ch.low <= b.min() and b.max() <= ch.high


def test_region2_parks_at_fine_pitch_and_overspeed_pitches_up():
    """e = omega_g - omega_nom: under-speed keeps fine pitch (no wind-down to -3 deg),
    over-speed increases pitch on the very next sample (stable sign)."""
    c = PitchController()  # preset pi from the config file
    for _ in range(60_000):  # 600 s well below nominal speed
        assert c.step(est(140.0)) == (0.0, 0.0, 0.0)
    b1 = c.step(est(163.0))[0]
    assert b1 == pytest.approx(8 * DEG * DT)  # Kp*1 rad/s = 4 deg, rate-limited to 0.08 deg
    for _ in range(2000):
        b = c.step(est(163.0))[0]
    assert b > 20 * DEG  # integrator keeps pitching while over-speeding
    assert c.error(est(163.0)) == 1.0


def test_steady_state_closed_loop_on_static_plant():
    """Integral action removes the speed error on a simple rigid-rotor model with
    the aerodynamic sensitivity of the benchmark near 16 m/s (-1.86e5 N*m/deg)."""
    c = PitchController()
    c.reset(beta0=14.68 * DEG)
    j_tot = 55e6 + 95**2 * 390
    dT_dbeta = -1.856e5 / DEG  # N*m/rad, seed Cp (Equation_4_) at v = 16 m/s, rated speed
    w = 165.0
    beta = 14.68 * DEG
    for _ in range(60_000):
        beta = c.step(est(w))[0]
        t_aero_excess = dT_dbeta * (beta - 14.68 * DEG) + 2.0e5  # +200 kN*m gust offset
        w += DT * 95.0 * t_aero_excess / j_tot
    assert abs(w - 162.0) < 1e-3
    assert beta > 14.68 * DEG  # more pitch absorbs the extra torque


def test_presets_load_in_si():
    p = load_pitch_params()
    assert p["gains"] == pytest.approx({"kp": 4 * DEG, "ki": 1 * DEG})
    assert p["beta_min"] == pytest.approx(-3 * DEG) and p["rate_max"] == pytest.approx(8 * DEG)
    assert p["dt"] == 0.01 and p["omega_nom"] == 162.0
    f = load_pitch_params(preset="fopid")["gains"]
    assert f == pytest.approx({"kp": 8.2 * DEG, "ki": 3 * DEG, "kd": 2 * DEG, "delta": 0.7, "mu": 0.5})
    e = load_pitch_params(preset="em_fopid")["gains"]
    assert e["gamma"] == 0.7 and e["upsilon"] == 4 and e["kp"] == pytest.approx(5.5 * DEG)


def test_fractional_laws_are_registered_lazily():
    assert set(PITCH_LAWS) == {"pi", "fopid", "em_fopid"}
    have = importlib.util.find_spec("windftc_control.fopid") is not None
    for name in ("fopid", "em_fopid"):
        if have:
            c = PitchController(name)
            b = [c.step(est(162.0 + 5 * math.sin(0.1 * k)))[0] for k in range(500)]
            assert min(b) >= -3 * DEG and max(b) <= 90 * DEG
        else:
            with pytest.raises(PitchLawUnavailable, match="windftc_control.fopid"):
                PitchController(name)
    with pytest.raises(ValueError, match="unknown pitch algorithm"):
        PitchController("pid")


#: A file that gives every preset (as `windftc tune` writes them), Table 4-5's values.
PRESETS = ("presets:\n  pi: {kp: 4.0, ki: 1.0}\n  fopid: {kp: 8.2, ki: 3.0, delta: 0.7, kd: 2.0, mu: 0.5}\n"
           "  em_fopid: {kp: 5.5, ki: 2.1, delta: 0.8, kd: 1.8, mu: 0.45, gamma: 0.7, upsilon: 4}\n")


@pytest.mark.parametrize("old,new,key", [
    ("kp: 4.0", "kp: 600.0", "presets.pi.kp"),
    ("delta: 0.7", "delta: 2.5", "presets.fopid.delta"),
    ("upsilon: 4", "upsilon: 4.5", "presets.em_fopid.upsilon"),
    ("gain_unit: deg", "gain_unit: grad", "gain_unit"),
    ("ki: 1.0", "kii: 1.0", "presets.pi.kii"),
])
def test_bad_config_names_file_and_key(tmp_path, old, new, key):
    text = default_config_path().read_text().replace("presets: {}\n", PRESETS)
    good = tmp_path / "good.yaml"
    good.write_text(text)
    for preset in ("pi", "fopid", "em_fopid"):  # the presets restate the schema defaults
        assert load_pitch_params(good, preset) == load_pitch_params(None, preset)
    assert old in text
    bad = tmp_path / "pitch.yaml"
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(ConfigError) as ei:
        for preset in ("pi", "fopid", "em_fopid"):
            load_pitch_params(bad, preset)
    assert ei.value.file == str(bad) and ei.value.key == key


def test_missing_file_and_unknown_preset(tmp_path):
    with pytest.raises(ConfigError) as ei:
        load_pitch_params(tmp_path / "nope.yaml")
    assert ei.value.key == "<file>"
    with pytest.raises(ConfigError) as ei:
        load_pitch_params(preset="lqr")
    assert ei.value.key == "presets.lqr"
