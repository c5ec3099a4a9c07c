"""Closed-loop behaviour of the whole chapter-4 system (SPEC P1, F1, C1, O1-style FDI).

Plant + fault injector + sensor observer + PI pitch + torque controller run
in-process (:func:`windftc.sim.simulate`).  Every assertion is a physical
invariant, an analytic equilibrium or a behaviour the thesis states; numbers
measured on these runs are in docs/seed-notes.md.  All random streams
are seeded (scenario seed + wind-model seed).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import trapezoid
from scipy.optimize import brentq

from windftc.sim import simulate
from windftc_control.torque import load_torque_params
from windftc_interfaces.scenario import load_scenario, parse_scenario
from windftc_interfaces.contract import DEG
from windftc_plant.aero import Aerodynamics
from windftc_plant.params import TurbineParams

P = TurbineParams.load()
AERO = Aerodynamics(P.radius, P.air_density, P.cp_coefficients)
K_OPT = load_torque_params()["k_opt"]
OMEGA_NOM, P_RATED = P.omega_nom, P.P_r
KEEP = ("sensors", "truth", "estimates", "fdi_flags", "cmd_pitch", "cmd_torque", "fault_state")

#: Above-rated turbulent wind used by the fault tests (hub mean 18 m/s, TI 10 %).
WIND_ABOVE = {"model": {"mean": 18.0, "turbulence_intensity": 0.1, "seed": 11},
              "shear_tower_shadow": True}
#: Turbulent wind crossing regions II/III (rated effective wind is 12.75 m/s).
WIND_CROSS = {"model": {"mean": 12.5, "turbulence_intensity": 0.15, "seed": 3},
              "shear_tower_shadow": True}

_cache: dict = {}


def run(key, sc):
    """Simulate once per session (several tests read the same run)."""
    if key not in _cache:
        _cache[key] = simulate(sc, keep=KEEP)
    return _cache[key]


def constant(v, duration, shear=False, faults=None):
    base = load_scenario("fault_free")
    return base.with_overrides(name=f"cl_const_{v:g}", duration=duration,
                               wind={"constant": v, "shear_tower_shadow": shear},
                               faults=faults)


def window(sig, t0, t1=float("inf")):
    return (sig.t >= t0) & (sig.t < t1)


# ------------------------------------------------------------------ fault scenario
#: Thesis Table 4-1 sensor faults F1..F4 (values as in thesis_ch4.yaml) moved early, into
#: windows where this wind keeps the true pitch >= 2.8 deg away from the stuck values
#: (checked in the test), so the residual test (not only the stuck test) can see them.
SENSOR_FAULTS = [
    {"id": "F1", "kind": "sensor_fixed", "target": "beta1_m1", "value": 5.0, "start": 20, "end": 50},
    {"id": "F2", "kind": "sensor_fixed", "target": "beta2_m2", "value": 1.2, "start": 60, "end": 100},
    {"id": "F3", "kind": "sensor_fixed", "target": "beta3_m2", "value": 5.0, "start": 160, "end": 190},
    {"id": "F4", "kind": "sensor_gain", "target": "omega_r_m2", "gain": 1.1, "start": 200, "end": 260},
    {"id": "F4", "kind": "sensor_gain", "target": "omega_g_m1", "gain": 0.9, "start": 200, "end": 260},
]
#: Measured worst detection delay 0.12 s (omega_r_m2 under F4), release 0.99-1.55 s.
DETECT_BOUND_S = 0.5
RELEASE_BOUND_S = 3.0


def fdi_scenario(observer=True):
    ctrl = {"pitch": {"algorithm": "pi"}}
    if not observer:
        ctrl["observer"] = {"enabled": False}
    return parse_scenario(dict(name="cl_fdi", duration=300, dt=0.01, seed=7, wind=WIND_ABOVE,
                               controllers=ctrl, faults=SENSOR_FAULTS), "<test_closed_loop>")


# ===================================================================== 1. steady state


def test_rated_steady_state_no_shear():
    r = run("c14", constant(14.0, 120))
    tr = r.signals["truth"]
    m = window(tr, 60)
    assert abs(tr["omega_g"][m].mean() / OMEGA_NOM - 1) < 0.01
    assert abs(tr["p_g"][m].mean() / P_RATED - 1) < 0.02
    beta = tr["beta1"][m]
    assert beta.mean() > 0.5 * DEG  # above rated: the pitch loop is active
    assert beta.std() < 0.2 * DEG   # and steady (only sensor noise through Kp)
    for i in (2, 3):  # collective pitch
        assert np.allclose(tr[f"beta{i}"][m], beta, atol=1e-12)


def test_rated_steady_state_with_shear_shows_3p():
    r = run("c14s", constant(14.0, 120, shear=True))
    tr = r.signals["truth"]
    m = window(tr, 40)
    assert abs(tr["omega_g"][m].mean() / OMEGA_NOM - 1) < 0.015
    assert abs(tr["p_g"][m].mean() / P_RATED - 1) < 0.03
    assert tr["beta1"][m].mean() > 0.5 * DEG
    f, spec = _spectrum(tr["tau_aero"][m])
    band = f > 0.2  # above the slow pitch/speed loop
    f_peak = f[band][np.argmax(spec[band])]
    f_3p = 3 * tr["omega_r"][m].mean() / (2 * math.pi)
    assert abs(f_peak / f_3p - 1) < 0.02, (f_peak, f_3p)
    # the 3P line is the shear/tower shadow's: >10x the no-shear run at the same frequency
    ref = run("c14", constant(14.0, 120)).signals["truth"]
    f0, spec0 = _spectrum(ref["tau_aero"][window(ref, 40)])
    assert spec[band].max() > 10 * spec0[np.argmin(np.abs(f0 - f_3p))]


def _spectrum(x, dt=0.01, pad=8):
    x = x - x.mean()
    n = len(x)
    return np.fft.rfftfreq(pad * n, dt), np.abs(np.fft.rfft(x * np.hanning(n), pad * n))


def test_drivetrain_mode_stable_at_16_ms():
    tr = run("c16", constant(16.0, 100)).signals["truth"]
    slip = P.N_gb * tr["omega_r"] - tr["omega_g"]  # generator-side torsional velocity
    early, late = slip[window(tr, 10, 30)].std(), slip[window(tr, 80, 100)].std()
    assert late < 2 * early + 0.01, (early, late)


# ===================================================================== 2. region II


def _region2_equilibrium(v, friction=1.0):
    """omega_r where the plant's torques balance under T_g = K_opt*omega_g^2 at beta = 0."""
    def bal(w):
        ta = AERO.torque(w, v, 0.0, 0.0, 0.0)[0]
        return (P.eta_dt / P.N_gb * (ta - friction * P.B_r * w) - friction * P.B_g * P.N_gb * w
                - K_OPT * (P.N_gb * w) ** 2)
    w_opt = P.lambda_opt * v / P.radius
    return brentq(bal, 0.55 * w_opt, 1.1 * w_opt)


def test_region2_fine_pitch_and_mppt_equilibrium():
    v = 7.0
    tr = run("c7", constant(v, 150)).signals["truth"]
    m = window(tr, 100)
    assert np.all(np.abs(tr["beta1"]) < 1e-9)  # parked at fine pitch (0) all the time
    w_eq = _region2_equilibrium(v)
    assert abs(tr["omega_r"][m].mean() / w_eq - 1) < 0.003
    lam = tr["lambda"][m].mean()
    assert abs(lam / (w_eq * P.radius / v) - 1) < 0.003
    # power is eta_g * K_opt * omega_g^3 (steady, converter settled)
    wg = tr["omega_g"][m]
    assert abs(tr["p_g"][m].mean() / (P.eta_g * K_OPT * np.mean(wg ** 3)) - 1) < 0.003


def test_region2_run_starts_at_the_closed_loop_equilibrium():
    """The plant starts where the K_opt law holds it: no ~60 s opening transient (issue 8)."""
    v = 7.0
    tr = run("c7", constant(v, 150)).signals["truth"]
    w_eq = _region2_equilibrium(v)
    first = tr["omega_r"][window(tr, 0, 20)]
    assert np.max(np.abs(first / w_eq - 1)) < 0.003, (first.min(), first.max(), w_eq)
    assert abs(tr["omega_r"][0] / w_eq - 1) < 1e-6


@pytest.mark.xfail(strict=True, reason="K_opt*omega_g^2 ignores the benchmark's viscous friction "
                   "(B_g*omega_g is ~40 % of the MPPT torque at 7 m/s): lambda settles at 7.06, "
                   "13 % below lambda_opt = 8.10, P_g = 0.65 MW vs 1.03 MW (docs/seed-notes.md)")
def test_region2_tracks_lambda_opt_and_cp_max_power():
    v = 7.0
    tr = run("c7", constant(v, 150)).signals["truth"]
    m = window(tr, 100)
    assert abs(tr["lambda"][m].mean() / P.lambda_opt - 1) < 0.03
    p_ideal = P.eta_g * 0.5 * P.air_density * math.pi * P.radius ** 2 * v ** 3 * P.cp_max
    assert abs(tr["p_g"][m].mean() / p_ideal - 1) < 0.05


# ===================================================================== 3. limits


def test_limits_hold_over_turbulent_run_crossing_regions():
    r = run("cross", load_scenario("fault_free").with_overrides(name="cl_cross", duration=300,
                                                                  wind=WIND_CROSS))
    tr, cp, ct = r.signals["truth"], r.signals["cmd_pitch"], r.signals["cmd_torque"]
    # the run really crosses regions: fine pitch and active pitch both occur
    assert (tr["beta1"] < 0.1 * DEG).mean() > 0.1 and (tr["beta1"] > 1.0 * DEG).mean() > 0.1
    tol = 1e-9
    for i in (1, 2, 3):
        b, bd = tr[f"beta{i}"], tr[f"beta_dot{i}"]
        assert b.min() >= P.beta_min - tol and b.max() <= P.beta_max + tol
        assert np.abs(bd).max() <= P.beta_rate_max + tol
        ref = cp[f"beta_ref{i}"]
        assert ref.min() >= P.beta_min - tol and ref.max() <= P.beta_max + tol
        assert np.abs(np.diff(ref)).max() <= P.beta_rate_max * 0.01 + tol
    tq = load_torque_params()
    assert ct["tau_g_ref"].min() >= tq["tau_min"] - tol and ct["tau_g_ref"].max() <= tq["tau_max"] + tol
    assert np.abs(np.diff(ct["tau_g_ref"])).max() <= tq["tau_rate_max"] * 0.01 + 1e-6
    assert tr["omega_g"].max() < 1.2 * OMEGA_NOM
    assert not r.signals["fdi_flags"].values.any()  # fault-free turbulent run: no false alarm


def test_no_false_alarm_above_rated_fault_free():
    sc = load_scenario("fault_free").with_overrides(name="cl_ff_above", duration=300, wind=WIND_ABOVE)
    r = run("ff_above", sc)
    assert not r.signals["fdi_flags"].values.any()


# ===================================================================== 4. energy


def test_drivetrain_energy_balance():
    """Two-mass model of drivetrain.py with E = J_R w_r^2/2 + (J_G/eta_dt) w_g^2/2 + K theta^2/2:

    int T_a w_r dt = dE + int (D theta'^2 + B_r w_r^2 + (B_G/eta_dt) w_g^2) dt + int T_G w_g/eta_dt dt,

    i.e. eta_dt enters as a loss on everything the generator side receives.
    """
    tr = run("cross", load_scenario("fault_free").with_overrides(name="cl_cross", duration=300,
                                                                   wind=WIND_CROSS)).signals["truth"]
    t, wr, wg, th = tr.t, tr["omega_r"], tr["omega_g"], tr["theta_delta"]
    eta = P.eta_dt
    e = 0.5 * (P.J_r * wr ** 2 + P.J_g / eta * wg ** 2 + P.K_ls * th ** 2)
    slip = wr - wg / P.N_gb
    e_in = trapezoid(tr["tau_aero"] * wr, t)
    e_gen = trapezoid(tr["tau_g"] * wg / eta, t)
    e_loss = trapezoid(P.D_ls * slip ** 2 + P.B_r * wr ** 2 + P.B_g / eta * wg ** 2, t)
    d_e = e[-1] - e[0]
    resid = e_in - (d_e + e_loss + e_gen)
    assert abs(resid) < 1e-5 * e_in, resid / e_in   # measured 1.4e-6
    assert abs(resid) < 1e-3 * abs(d_e)              # measured 5e-5 of the kinetic-energy change
    # the naive balance without eta_dt misses the drivetrain loss by ~3 % of e_gen
    naive = e_in - (d_e + trapezoid(P.D_ls * slip ** 2 + P.B_r * wr ** 2 + P.B_g * wg ** 2, t)
                    + trapezoid(tr["tau_g"] * wg, t))
    assert naive > 0.02 * e_gen


# ===================================================================== 5. FDI in closed loop


@pytest.mark.slow
def test_sensor_faults_detected_isolated_accommodated():
    r = run("fdi", fdi_scenario())
    tr, fl, est = r.signals["truth"], r.signals["fdi_flags"], r.signals["estimates"]
    t = fl.t
    targets = {f["target"] for f in SENSOR_FAULTS}
    for f in SENSOR_FAULTS:
        s, e = f["start"], f["end"]
        m = window(fl, s, e)
        if f["kind"] == "sensor_fixed":  # detectable: the stuck value is away from the true pitch
            blade = int(f["target"][4])
            gap = np.abs(tr[f"beta{blade}"][m] - f["value"] * DEG)
            assert np.percentile(gap, 5) > 1.0 * DEG, f
        col = fl[f["target"]]
        first = t[np.argmax((col > 0.5) & (t >= s))]
        assert 0.0 <= first - s <= DETECT_BOUND_S, (f, first - s)
        assert col[window(fl, s + DETECT_BOUND_S, e)].min() == 1.0, f  # held while active
        cleared = t[np.argmax((col < 0.5) & (t >= e))]
        assert cleared - e <= RELEASE_BOUND_S, (f, cleared - e)
    for name in fl.names:  # no other channel ever flagged
        if name not in targets:
            assert not fl[name].any(), name
    faulty = np.zeros(len(t), bool)
    for f in SENSOR_FAULTS:
        faulty |= window(fl, f["start"], f["end"] + RELEASE_BOUND_S)
    assert not fl.values[~faulty].any()  # flags clear after every fault
    # accommodation: outside a 0.2 s onset transient the estimates stay at sensor-noise level
    calm = np.ones(len(t), bool)
    for f in SENSOR_FAULTS:
        calm &= ~window(fl, f["start"], f["start"] + 0.2)
    sg, sb = P.sigma_omega_g, P.sigma_beta
    err_g = (est["omega_g"] - tr["omega_g"])[calm]
    assert np.sqrt(np.mean(err_g ** 2)) < 1.5 * sg and np.abs(err_g).max() < 6 * sg
    err_r = (est["omega_r"] - tr["omega_r"])[calm]
    assert np.sqrt(np.mean(err_r ** 2)) < 1.5 * P.sigma_omega_r
    for i in (1, 2, 3):
        err_b = (est[f"beta{i}"] - tr[f"beta{i}"])[calm]
        assert np.sqrt(np.mean(err_b ** 2)) < 1.5 * sb and np.abs(err_b).max() < 6 * sb, i


# ===================================================================== 6. observer helps


@pytest.mark.slow
def test_without_observer_f4_moves_the_true_speed():
    on = run("fdi", fdi_scenario()).signals["truth"]
    off_r = run("fdi_off", fdi_scenario(observer=False))
    off = off_r.signals["truth"]
    assert not off_r.signals["fdi_flags"].values.any()
    m = window(on, 205, 260)
    pre = window(on, 2, 20)
    # same wind, before any fault the two runs agree
    assert abs(on["omega_g"][pre].mean() - off["omega_g"][pre].mean()) < 0.5
    # the controllers see 0.9*omega_g without the observer: speed and power leave nominal
    assert abs(on["omega_g"][m].mean() - OMEGA_NOM) < 1.5
    # ... and regulate the reading to nominal: the true speed settles at omega_nom/0.9
    assert abs(off["omega_g"][m].mean() - OMEGA_NOM / 0.9) < 2.0
    assert abs(on["p_g"][m].mean() / P_RATED - 1) < 0.03
    assert off["p_g"][m].mean() / P_RATED - 1 > 0.05


# ===================================================================== 7. actuator / system faults


def actuator_scenario():
    faults = [
        {"id": "F5", "kind": "pitch_hydraulic", "target": 2, "severity": 1.0, "start": 30, "end": 100},
        {"id": "F6", "kind": "pitch_air", "target": 3, "severity": 1.0, "start": 130, "end": 200},
    ]
    return parse_scenario(dict(name="cl_act", duration=220, dt=0.01, seed=7, wind=WIND_ABOVE,
                               faults=faults), "<test_closed_loop>")


def _lag(r, blade, t0, t1, max_shift=100):
    """Delay [s] that best aligns the blade's true pitch with its reference (least squares)."""
    tr, cp = r.signals["truth"], r.signals["cmd_pitch"]
    idx = np.nonzero(window(tr, t0, t1))[0]
    b, ref = tr[f"beta{blade}"][idx], cp[f"beta_ref{blade}"]
    cost = [np.mean((b - ref[idx - s]) ** 2) for s in range(max_shift)]
    return 0.01 * int(np.argmin(cost))


def _lag_2nd_order(omega_n, zeta):
    """Low-frequency group delay 2 zeta/omega_n of omega_n^2/(s^2 + 2 zeta omega_n s + omega_n^2)."""
    return 2 * zeta / omega_n


def _lag_linear_model(r, blade, t0, t1, omega_n, zeta, max_shift=100):
    """The same best-shift delay, measured on the linear actuator (eq. GrindEQ__4-6_)
    driven by the recorded reference: the delay the actuator dynamics alone explain
    for the frequency content the pitch loop actually produced."""
    from scipy import signal

    tr, cp = r.signals["truth"], r.signals["cmd_pitch"]
    ref = cp[f"beta_ref{blade}"]
    sys_ = signal.lti([omega_n ** 2], [1.0, 2 * zeta * omega_n, omega_n ** 2])
    _, y, _ = signal.lsim(sys_, ref - ref[0], cp.t - cp.t[0])
    y = y + ref[0]
    idx = np.nonzero(window(tr, t0, t1))[0]
    cost = [np.mean((y[idx] - ref[idx - s]) ** 2) for s in range(max_shift)]
    return 0.01 * int(np.argmin(cost))


#: Table 4-FF2 faulty end points (f = 1): F5 hydraulic 3.42 rad/s, 0.9; F6 air 5.73 rad/s, 0.45.
F_PITCH = {"F5": (3.42, 0.9), "F6": (5.73, 0.45)}


@pytest.mark.slow
def test_pitch_actuator_faults_slow_the_faulted_blade():
    r = run("act", actuator_scenario())
    tr = r.signals["truth"]
    lag0 = _lag_2nd_order(P.omega_n, P.zeta)  # 0.108 s
    for fid, blade, (t0, t1) in (("F5", 2, (40, 100)), ("F6", 3, (140, 200))):
        lags = {b: _lag(r, b, t0, t1) for b in (1, 2, 3)}
        expect = _lag_linear_model(r, blade, t0, t1, *F_PITCH[fid])
        assert abs(lags[blade] - expect) <= max(0.03, 0.1 * expect), (fid, lags, expect)
        for b in (1, 2, 3):
            if b != blade:
                assert abs(lags[b] - lag0) <= 0.03, (fid, lags)
        assert lags[blade] > max(lags[b] for b in (1, 2, 3) if b != blade) + 0.04
    # healthy again after both windows: the three blades lag alike
    assert all(abs(_lag(r, b, 205, 220) - lag0) <= 0.03 for b in (1, 2, 3))
    for i in (1, 2, 3):
        assert tr[f"beta{i}"].min() >= P.beta_min - 1e-9 and tr[f"beta{i}"].max() <= P.beta_max + 1e-9
        assert np.abs(tr[f"beta_dot{i}"]).max() <= P.beta_rate_max + 1e-9
    assert tr["omega_g"].max() < 1.2 * OMEGA_NOM


def test_f7_friction_lowers_region2_power():
    f7 = [{"id": "F7", "kind": "drivetrain_friction", "severity": 0.1, "start": 0, "end": 150}]
    sc = parse_scenario(dict(name="cl_f7", duration=150, dt=0.01, seed=1,
                             wind={"constant": 7.0, "shear_tower_shadow": False}, faults=f7), "<t>")
    faulty = run("f7", sc).signals["truth"]
    nominal = run("c7", constant(7.0, 150)).signals["truth"]
    m = window(faulty, 100)
    p_f, p_n = faulty["p_g"][m].mean(), nominal["p_g"][m].mean()
    assert p_f < p_n
    # the drop is what +10 % B_r, B_g (thesis level) does to the MPPT equilibrium
    w_f, w_n = _region2_equilibrium(7.0, 1.1), _region2_equilibrium(7.0, 1.0)
    predicted = (w_f / w_n) ** 3
    assert abs(p_f / p_n / predicted - 1) < 0.005, (p_f / p_n, predicted)
