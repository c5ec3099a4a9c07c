"""Model-based FDI of the actuator and system faults (F5-F8) and their active accommodation.

The ``fault_diagnoser`` block sits beside the sensor observer (issue 12).
Where the observer uses hardware redundancy (F1-F4), the diagnoser uses the
models of the benchmark turbine:

Pitch actuators (F5, F6), eq. ``GrindEQ__4-6_``
    For every blade a *bank* of second-order pitch models (the same step the
    plant integrates, :func:`windftc_plant.pitch.pitch_step`: exact ZOH where no
    limit is active, saturated RK4 otherwise; the transition matrices are cached
    per member in the state, ``D_ZOH``, shared by the three blades) is driven
    by the pitch reference that was applied: the nominal model
    (omega_n0, zeta0) and ``n_grid`` points along each faulty segment of eq.
    ``GrindEQ__4-FF1_`` towards the Table ``tab:4-FF2`` end points (low
    pressure 3.42 / 0.9 -> F5, high air content 5.73 / 0.45 -> F6).  The
    residual of model ``m`` on sensor ``j`` is ``r = beta_j,m - beta_model``; its
    statistic is the EWMA of ``r^2 / sigma^2`` (mean 1 for white sensor noise,
    std ``sqrt(2 alpha / (2 - alpha))``).  Per blade the statistic is the
    *smaller* of the two sensors' (a single faulty pitch sensor, F1-F3, moves
    only one of them: structured residuals, no false actuator alarm).
    Detection (fast path, ``h_llr`` > 0): a CUSUM of the log-likelihood ratio
    of every bank member against the nominal model, on the observer's
    accommodated pitch ``est_i`` (the mean of the healthy sensors, noise
    variance s2 = sigma^2/2, or one sensor, sigma^2):
    ``g_m = max(0, g_m + (r_0^2 - r_m^2) / (2 s2))``, alarm when
    ``max_m g_m > h_llr`` for ``n_pitch`` samples (Page/Lorden: the mean time between false alarms is
    at least exp(h_llr) samples per member); ``g_m`` is capped at ``2 h_llr``
    so that it falls below the hold level within seconds of a fault's end.  It pauses while the observer
    uses no sensor of the blade or the two sensors disagree by more than
    ``k_consistent`` sigmas, and is cleared when the observer starts excluding
    one of the blade's sensors (a sensor fault is no actuator evidence; the
    persistence gives the observer the time to isolate it).
    Isolation: the LLRs accumulated since the flag rose; the class (F5 or F6)
    whose best member leads the other class' best by ``h_iso`` is latched, and
    that member's (omega_n, zeta) are the identified parameters.
    End points: those of the scenario's pitch faults (``omega_nf``/``zeta_f``), else
    the defaults.  Benchmark pitch realisation (``pitch_benchmark``, the turbine's
    ``pitch.realisation``; :mod:`windftc_plant.pitch`): the fault switches C with the
    tf2ss state shared, so until the blade is flagged a member whose CUSUM is 0
    restarts every sample from the nominal state seen through its own C (angle and
    rate times omega_m^2/omega_0^2: the hypothesis "the fault starts now"); when the
    flag rises every member starts from the member nearest the measured angle and
    runs on, and the class is latched only while an end point (f = 1) leads.
    Slow path kept beside it: the EWMA of the nominal statistic above
    ``k_pitch`` for ``n_pitch`` samples.  With ``h_llr`` = 0 (the LLR test off)
    the earlier tests run instead: also the best EWMA likelihood ratio above
    ``k_glr``, and the class latched after ``n_iso`` samples of agreement.
Drivetrain (F7), eq. ``GrindEQ__4-7_``
    Adding the rotor equation and ``N/eta_dt`` times the generator equation
    cancels the shaft torque exactly:
    ``J_r w_r' + (N J_g/eta_dt) w_g' = T_a - B_r w_r - (N/eta_dt)(B_g w_g + T_g)``.
    With the aerodynamic torque estimated from the Cp fit (measured wind x the
    azimuth-mean shear factor, estimated pitches and rotor speed), the
    discrete residual ``e_k = J Delta w / dt - trapezoid(rhs)`` filtered twice
    by an EWMA of time constant ``tau_dt`` equals ``-(f - 1) F`` with the
    friction torque ``F = B_r w_r + (N/eta_dt) B_g w_g`` filtered alike:
    ``f_hat = 1 - r / F_f`` is the friction factor.  F7 when ``f_hat - 1 >
    thr_friction`` for ``n_dt`` samples.
Converter (F8)
    The converter model (first-order lag ``alpha_gc``, exact ZOH, the plant's
    :func:`windftc_plant.converter.converter_step`) driven by the applied
    torque reference gives ``tau_model``.  Two torque measurements: ``tau_g_m``
    and, from eq. 4-10 P_g = eta_g tau_g omega_g, ``P_g,m / (eta_g omega_g,mj)``
    for each generator encoder j (about 10x less noisy with the benchmark's
    noise).  Fast path: a two-sided CUSUM (``cusum_drift_conv``,
    ``cusum_h_conv``) of the *structured* power residual, the smaller of the
    two encoders' normalised residuals when they agree in sign (an offset moves
    both, a faulty encoder, F4, one), or of ``tau_g_m``'s residual when that
    sensor is the quieter (the benchmark model's own noise, issue 18).  Slow path and offset estimate: the
    EWMA (``alpha_conv``) of the inverse-variance mean residual; F8 when it
    exceeds ``k_conv`` of its std for ``n_conv`` samples.

Flags are held ``n_release`` samples after the evidence ends.

Active accommodation (enabled per fault by parameters)
    * ``accommodate_pitch``: a blade isolated as F5/F6 gets the command that
      makes an actuator with the identified (omega_f, zeta_f) follow the nominal
      response to the controller's reference (model-matching feedforward):
      ``u_c = b_d + (2 zeta_f w_f b_d' + w_0^2 (u - b_d) - 2 zeta_0 w_0 b_d') / w_f^2``,
      ``(b_d, b_d')`` the nominal reference model driven by ``u``.
    * ``accommodate_converter``: the estimated offset is subtracted from the
      torque reference.
    The accommodated commands are published on ``cmd_pitch_ftc`` /
    ``cmd_torque_ftc``.  In the ``ch4`` diagram the plant reads the
    controllers' commands (the ftc outputs are advisory, ``ftc_applied`` is
    false, and the models are driven by ``cmd_pitch`` / ``cmd_torque``); the
    ``ch4_ftc`` diagram (:mod:`windftc_control.ftc`) feeds the plant the
    accommodated commands and the models the same.

Parameters: :data:`DIAGNOSER_PARAMS` (``config/fault_diagnoser.yaml``).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np
from numba import njit

from windftc_interfaces.component import Component
from windftc_interfaces.config import ConfigError, load_yaml
from windftc_interfaces.contract import DEG, SENSOR_CHANNELS, TOPICS
from windftc_interfaces.schema import Param, ParamSchema
from windftc_plant.aero import rotor_torque, torque_constant
from windftc_plant.converter import converter_decay, converter_step
from windftc_plant.pitch import N_ZOH, pitch_step, pitch_switch, zoh_load

from .schemas import required_fields

_NOLIVE = "sets the model bank at start"
DIAGNOSER_PARAMS = ParamSchema([
    # --- models (benchmark values; the factory takes them from the turbine file)
    Param("dt", 0.01, unit="s", low=1e-5, high=1.0, doc="sample time (the scenario's dt is used)",
          live=False, read_only_reason="discretisation"),
    Param("omega_n0", 11.11, unit="rad/s", low=0.1, high=100.0, doc="nominal pitch natural frequency (Table 4-FF2)"),
    Param("zeta0", 0.6, low=0.01, high=5.0, doc="nominal pitch damping ratio"),
    Param("omega_n_hpd", 3.42, unit="rad/s", low=0.1, high=100.0, doc="F5 end point, 50 % pressure drop"),
    Param("zeta_hpd", 0.9, low=0.01, high=5.0, doc="F5 end point damping"),
    Param("omega_n_hac", 5.73, unit="rad/s", low=0.1, high=100.0, doc="F6 end point, 15 % air content"),
    Param("zeta_hac", 0.45, low=0.01, high=5.0, doc="F6 end point damping"),
    Param("n_grid", 4, kind="int", low=1, high=8, doc="bank models per faulty segment (f = 1/n .. 1)",
          live=False, read_only_reason=_NOLIVE),
    Param("beta_min_deg", -3.0, unit="rad", file_unit="deg", scale=DEG, low=-10.0, high=10.0,
          doc="pitch angle lower limit of the models"),
    Param("beta_max_deg", 90.0, unit="rad", file_unit="deg", scale=DEG, low=10.0, high=95.0,
          doc="pitch angle upper limit of the models"),
    Param("rate_max_deg_s", 8.0, unit="rad/s", file_unit="deg/s", scale=DEG, low=0.1, high=50.0,
          doc="pitch rate limit of the models"),
    Param("alpha_gc", 50.0, unit="rad/s", low=1.0, high=1e4, doc="converter bandwidth (eq. 4-9)"),
    Param("J_r", 55e6, unit="kg*m^2", low=1.0, high=1e10, doc="rotor inertia"),
    Param("J_g", 390.0, unit="kg*m^2", low=1e-3, high=1e6, doc="generator inertia"),
    Param("N_gb", 95.0, low=1.0, high=1000.0, doc="gearbox ratio"),
    Param("eta_dt", 0.97, low=0.1, high=1.0, doc="drivetrain efficiency"),
    Param("B_r", 7.11, unit="N*m*s/rad", low=0.0, high=1e6, doc="rotor viscous friction (nominal)"),
    Param("B_g", 45.6, unit="N*m*s/rad", low=0.0, high=1e6, doc="generator viscous friction (nominal)"),
    Param("radius", 57.5, unit="m", low=1.0, high=200.0, doc="rotor radius"),
    Param("air_density", 1.225, unit="kg/m^3", low=0.5, high=2.0, doc="air density"),
    Param("wind_factor", 0.9908, low=0.5, high=1.5,
          doc="rotor-effective / hub wind (azimuth mean of the shear + tower-shadow factor)"),
    # --- noise statistics
    Param("sigma_beta_deg", 0.2, unit="rad", file_unit="deg", scale=DEG, low=1e-6, high=10.0,
          doc="pitch sensor noise std (Odgaard 2013)"),
    Param("sigma_tau_g", 90.0, unit="N*m", low=1e-6, high=1e5, doc="torque sensor noise std (Odgaard 2013)"),
    # --- pitch test
    Param("alpha_pitch", 0.01, low=1e-5, high=1.0, doc="EWMA weight of the r^2/sigma^2 statistics"),
    Param("k_pitch", 2.5, low=1.0, high=1e6, doc="detection level of the nominal statistic (1 = noise only)"),
    Param("r2_cap", 400.0, low=1.0, high=1e9, doc="cap of one sample's r^2/sigma^2 (robustness to spikes)"),
    Param("n_pitch", 20, kind="int", unit="samples", low=1, high=100000, doc="persistence above k_pitch"),
    Param("n_iso", 50, kind="int", unit="samples", low=1, high=100000,
          doc="samples the bank's best class must persist before F5/F6 is latched"),
    Param("alpha_glr", 0.002, low=1e-6, high=1.0,
          doc="EWMA weight of the likelihood-ratio statistics (r_nom^2 - r_m^2)/sigma^2"),
    Param("k_glr", 0.3, low=1e-3, high=1e6,
          doc="detection level of the best likelihood-ratio statistic (small faults, e.g. F6)"),
    # --- drivetrain test
    Param("tau_dt", 5.0, unit="s", low=0.05, high=1000.0, doc="time constant of the two EWMA stages",
          live=False, read_only_reason="filter weight set at start"),
    Param("thr_friction", 0.2, low=1e-3, high=100.0, doc="F7 when the estimated friction factor exceeds 1 + this"),
    Param("n_dt", 100, kind="int", unit="samples", low=1, high=10000000, doc="persistence of the F7 test"),
    Param("min_friction_torque", 1e5, unit="N*m", low=0.0, high=1e9,
          doc="F7 test inactive while the filtered friction torque F_f is below this"),
    # --- converter test
    Param("alpha_conv", 0.02, low=1e-5, high=1.0, doc="EWMA weight of the converter residual"),
    Param("k_conv", 6.0, low=1.0, high=100.0, doc="F8 threshold in sigmas of the smoothed residual"),
    Param("n_conv", 5, kind="int", unit="samples", low=1, high=100000, doc="persistence of the F8 test"),
    # --- flags
    Param("n_release", 300, kind="int", unit="samples", low=1, high=10000000,
          doc="flag hold after the last fault evidence"),
    Param("n_warmup", 500, kind="int", unit="samples", low=0, high=10000000,
          doc="no decision during the first samples (filters settle)"),
    # --- accommodation
    Param("accommodate_pitch", False, kind="bool", doc="active accommodation of F5/F6 (model matching)"),
    Param("accommodate_converter", False, kind="bool", doc="subtract the estimated offset (F8) from the torque reference"),
    Param("ftc_applied", False, kind="bool",
          doc="the plant receives cmd_pitch_ftc/cmd_torque_ftc (ch4_ftc); false: cmd_pitch/cmd_torque (ch4)",
          live=False, read_only_reason="fixed by the diagram"),
    # --- converter power test (F8): the power sensor is a second, 10x less noisy torque sensor
    Param("eta_g", 0.98, low=0.1, high=1.0, doc="generator efficiency in P_g = eta_g tau_g omega_g (eq. 4-10)"),
    Param("sigma_omega_g", 0.05, unit="rad/s", low=1e-9, high=100.0,
          doc="generator speed encoder noise std (Odgaard 2013)"),
    Param("sigma_p_g", 1000.0, unit="W", low=1e-6, high=1e7, doc="power sensor noise std (Odgaard 2013)"),
    Param("cusum_drift_conv", 1.5, low=0.1, high=100.0,
          doc="CUSUM drift nu of the structured power residual [sigmas]"),
    Param("cusum_h_conv", 5.0, low=0.0, high=1000.0,
          doc="CUSUM decision level of the power residual [sigmas] (0 = off)"),
    Param("omega_g_min", 10.0, unit="rad/s", low=0.0, high=1000.0,
          doc="power test inactive below this generator speed (tau = P / (eta omega) ill-conditioned)"),
    # --- pitch bank CUSUM (F5/F6): the sequential likelihood-ratio test of every bank member
    Param("h_llr", 25.0, low=0.0, high=1e6,
          doc="decision level of the bank's log-likelihood-ratio CUSUMs (0 = off); mean time between "
              "false alarms >= exp(h) samples per member (Lorden)"),
    Param("h_iso", 10.0, low=0.0, high=1e6,
          doc="F5/F6 latched when the best member of one class leads the other class' by this "
              "log-likelihood (replaces n_iso while h_llr > 0)"),
    Param("h_back", 10.0, low=0.1, high=1e6,
          doc="the fault has ended when the nominal model leads the leading member by this "
              "log-likelihood (reverse CUSUM); the blade's LLR statistics are then cleared"),
    Param("alpha_pair", 0.05, low=1e-4, high=1.0,
          doc="EWMA weight of each blade's sensor difference for the agreement test"),
    Param("k_consistent", 4.0, low=1.0, high=100.0,
          doc="a blade's two sensors agree when |beta_m1 - beta_m2| < k sqrt(2) sigma and its EWMA "
              "is within k of its std; the CUSUMs pause otherwise (a sensor fault is no actuator "
              "evidence)"),
    Param("pitch_benchmark", False, kind="bool",
          doc="bank models in the benchmark realisation (turbine pitch.realisation): until the blade "
              "is flagged a member whose CUSUM is 0 restarts from the nominal tf2ss state (its angle "
              "w2_m/w2_0 times the nominal's)", live=False, read_only_reason="from the turbine file"),
], "fault_diagnoser")

_I = DIAGNOSER_PARAMS.index
(P_DT, P_W0, P_Z0, P_WH, P_ZH, P_WA, P_ZA, P_NGRID, P_BLO, P_BHI, P_RATE, P_ALPHA_GC, P_JR, P_JG,
 P_N, P_ETA, P_BR, P_BG, P_R, P_RHO, P_WF, P_SIGB, P_SIGT, P_AP, P_KP, P_CAP, P_NP, P_NISO,
 P_AGLR, P_KGLR, P_TAUDT, P_THRF, P_NDT, P_FMIN, P_AC, P_KC, P_NC, P_NREL, P_NWARM, P_ACC_P, P_ACC_C,
 P_APPLIED, P_ETAG, P_SIGWG, P_SIGP, P_CNU, P_CH, P_WGMIN, P_HLLR, P_HISO, P_HBACK, P_APAIR,
 P_KCONS, P_PBENCH) = range(54)
assert DIAGNOSER_PARAMS.numeric[P_PBENCH] == "pitch_benchmark" and len(DIAGNOSER_PARAMS.numeric) == 54

_S = [c.name for c in SENSOR_CHANNELS]
assert _S[:6] == ["beta1_m1", "beta2_m1", "beta3_m1", "beta1_m2", "beta2_m2", "beta3_m2"]
assert _S[10] == "tau_g_m"
_EST = TOPICS["estimates"].channel_names
assert _EST == ("beta1", "beta2", "beta3", "omega_r", "omega_g", "tau_g", "p_g", "v_w")
_FLAGS = TOPICS["fdi_actuator"].channel_names
_IDENT = TOPICS["fdi_ident"].channel_names
assert _FLAGS[9:] == ("F7", "F8") and _IDENT[6:8] == ("friction_factor", "tau_g_offset")

MAX_MODELS = 17  # nominal + 2 x 8
# ------------------------------------------------------------------ state layout
D_INIT, D_K = 0, 1
D_UAPP = 2            # applied pitch refs of the previous sample (3)
D_UCTL = 5            # controller pitch refs of the previous sample (3)
D_TQAPP = 8           # applied torque ref of the previous sample
D_TMOD = 9            # converter model torque
D_RC = 10             # smoothed converter residual
D_WR, D_WG, D_RHS = 11, 12, 13   # previous speeds and rhs
D_E1, D_E2, D_F1, D_F2 = 14, 15, 16, 17
D_REF = 18            # reference model (b, v) per blade (6)
D_ON = 24             # persistence counters: pitch (3), F7, F8 (5)
D_CLEAN = 29          # release counters: pitch (3), F7, F8 (5)
D_FLAG = 34           # detected: pitch (3), F7, F8 (5)
D_CLS = 39            # latched class per blade (0 none, 1 F5, 2 F6) (3)
D_CAND = 42           # candidate class per blade (3)
D_CCNT = 45           # candidate persistence (3)
D_BEST = 48           # best model index per blade (3)
D_MOD = 51            # model states: blade i, model m -> (b, v) at D_MOD + 2*(i*MAX_MODELS + m)
D_J = D_MOD + 2 * 3 * MAX_MODELS   # statistics: blade i, model m, sensor j
D_L = D_J + 2 * 3 * MAX_MODELS     # likelihood ratios: blade i, model m, sensor j
D_GC = D_L + 2 * 3 * MAX_MODELS  # CUSUM (g+, g-) of the structured power residual
D_LC = D_GC + 2                   # LLR CUSUM per blade i, model m at D_LC + i*MAX_MODELS + m
D_LA = D_LC + 3 * MAX_MODELS      # LLR accumulated since the blade's flag rose (isolation, identification)
D_GB = D_LA + 3 * MAX_MODELS      # reverse CUSUM per blade (end of the fault)
D_DF = D_GB + 3                   # EWMA of the pair difference beta_i,m1 - beta_i,m2 per blade
D_MODE = D_DF + 3                 # measurement used last sample per blade: 0 none, 1 mean, 2 one sensor
D_ZOH = D_MODE + 3                # exact-step cache of member m (N_ZOH slots), all blades; m = 0 also the reference model
N_DSTATE = D_ZOH + MAX_MODELS * N_ZOH


@njit(cache=True)
def _model_point(params, m):
    """(omega_n, zeta) of bank member ``m`` (0 nominal, 1..n F5 grid, n+1..2n F6 grid)."""
    w0, z0 = params[P_W0], params[P_Z0]
    if m == 0:
        return w0, z0
    n = int(params[P_NGRID])
    if m <= n:
        f = m / n
        wf, zf = params[P_WH], params[P_ZH]
    else:
        f = (m - n) / n
        wf, zf = params[P_WA], params[P_ZA]
    w2 = w0 * w0 + f * (wf * wf - w0 * w0)
    zw = z0 * w0 + f * (zf * wf - z0 * w0)
    wn = math.sqrt(w2)
    return wn, zw / wn


@njit(cache=True)
def _hold(state, j, evidence, n_release):
    """Flag ``j`` (D_FLAG + j) raised by the persistence logic, held n_release samples."""
    if evidence:
        state[D_CLEAN + j] = 0.0
    elif state[D_FLAG + j] != 0.0:
        state[D_CLEAN + j] += 1.0
        if state[D_CLEAN + j] >= n_release:
            state[D_FLAG + j] = 0.0


@njit(cache=True)
def diagnoser_output(t, state, params, cp, x, est, u, tq, flags, ident, u_ftc, tq_ftc):
    """``fault_diagnoser``: sensors, estimates, commands -> flags, identification, ftc commands."""
    dt = params[P_DT]
    lo, hi, rate = params[P_BLO], params[P_BHI], params[P_RATE]
    n_models = 1 + 2 * int(params[P_NGRID])
    sig2 = params[P_SIGB] * params[P_SIGB]
    e_half, e_full = converter_decay(params[P_ALPHA_GC], dt)
    inv_eta = 1.0 / params[P_ETA]
    n = params[P_N]
    jg = n * params[P_JG] * inv_eta
    kt = torque_constant(params[P_RHO], params[P_R])
    wr, wg, tg = est[3], est[4], x[10]
    ta = rotor_torque(wr, est[7] * params[P_WF], est[0], est[1], est[2], params[P_R], kt, cp)[0]
    fric = params[P_BR] * wr + n * inv_eta * params[P_BG] * wg
    rhs = ta - params[P_BR] * wr - n * inv_eta * (params[P_BG] * wg + tg)
    a_dt = dt / params[P_TAUDT]
    if state[D_INIT] == 0.0:
        for i in range(3):
            b0 = 0.5 * (x[i] + x[i + 3])
            state[D_UAPP + i] = b0
            state[D_UCTL + i] = b0
            state[D_REF + 2 * i] = b0
            state[D_REF + 2 * i + 1] = 0.0
            for m in range(n_models):
                o = D_MOD + 2 * (i * MAX_MODELS + m)
                state[o] = b0
                state[o + 1] = 0.0
                for j in range(2):
                    state[D_J + 2 * (i * MAX_MODELS + m) + j] = 1.0
                    state[D_L + 2 * (i * MAX_MODELS + m) + j] = 0.0
        state[D_TQAPP] = tg
        state[D_TMOD] = tg
        state[D_RC] = 0.0
        state[D_WR], state[D_WG], state[D_RHS] = wr, wg, rhs
        state[D_E1] = state[D_E2] = 0.0
        state[D_F1] = state[D_F2] = fric
        state[D_INIT] = 1.0
    else:
        # ---- models from t_{k-1} to t_k with the references applied over that step
        for m in range(n_models):
            wn, ze = _model_point(params, m)
            z = zoh_load(wn, ze, dt, state, D_ZOH + m * N_ZOH)
            for i in range(3):
                o = D_MOD + 2 * (i * MAX_MODELS + m)
                r = pitch_step(state[o], state[o + 1], state[D_UAPP + i], dt, z, rate, lo, hi)
                state[o] = r[0]
                state[o + 1] = r[1]
        z = zoh_load(params[P_W0], params[P_Z0], dt, state, D_ZOH)
        for i in range(3):
            o = D_REF + 2 * i
            r = pitch_step(state[o], state[o + 1], state[D_UCTL + i], dt, z, rate, lo, hi)
            state[o] = r[0]
            state[o + 1] = r[1]
        state[D_TMOD] = converter_step(state[D_TMOD], state[D_TQAPP], e_half, e_full)[1]
        # ---- drivetrain residual (two EWMA stages of the discrete torque balance)
        e = (params[P_JR] * (wr - state[D_WR]) + jg * (wg - state[D_WG])) / dt \
            - 0.5 * (rhs + state[D_RHS])
        state[D_E1] += a_dt * (e - state[D_E1])
        state[D_E2] += a_dt * (state[D_E1] - state[D_E2])
        state[D_F1] += a_dt * (fric - state[D_F1])
        state[D_F2] += a_dt * (state[D_F1] - state[D_F2])
        state[D_WR], state[D_WG], state[D_RHS] = wr, wg, rhs
    state[D_K] += 1.0
    decide = state[D_K] > params[P_NWARM]
    # ---- pitch statistics
    ap = params[P_AP]
    cap = params[P_CAP]
    n_rel = params[P_NREL]
    ag = params[P_AGLR]
    for i in range(3):
        o0 = D_MOD + 2 * (i * MAX_MODELS)
        was_flagged = state[D_FLAG + i] != 0.0
        r0 = x[i] - state[o0]
        r1 = x[i + 3] - state[o0]
        q00 = min(r0 * r0 / sig2, cap)  # nominal model, sensor 1 and 2 (no heap array per step)
        q01 = min(r1 * r1 / sig2, cap)
        # the EWMA statistics of the bank members are the slow path of the LLR test: with
        # the LLR CUSUMs on (h_llr > 0) only the nominal member's is kept (r_pitch, k_pitch)
        n_ewma = 1 if params[P_HLLR] > 0.0 else n_models
        for m in range(n_ewma):
            o = D_MOD + 2 * (i * MAX_MODELS + m)
            for j in range(2):
                r = x[i + 3 * j] - state[o]
                q = min(r * r / sig2, cap)
                oj = D_J + 2 * (i * MAX_MODELS + m) + j
                state[oj] += ap * (q - state[oj])
                ol = D_L + 2 * (i * MAX_MODELS + m) + j
                state[ol] += ag * ((q00 if j == 0 else q01) - q - state[ol])
        jn = min(state[D_J + 2 * (i * MAX_MODELS)], state[D_J + 2 * (i * MAX_MODELS) + 1])
        best, lb = 0, 0.0
        for m in range(1, n_ewma):
            o = D_L + 2 * (i * MAX_MODELS + m)
            lm = min(state[o], state[o + 1])
            if lm > lb:
                best, lb = m, lm
        # sequential LLR test of each bank member against the nominal model on the observer's
        # accommodated pitch (the mean of the healthy sensors, noise variance s2):
        # g_m = max(0, g_m + (r_0^2 - r_m^2) / (2 s2)).  Paused while the observer uses no
        # sensor of this blade or the two disagree (a sensor fault is no actuator evidence).
        hl = params[P_HLLR]
        gbest, mg = 0.0, 0
        xm, s2 = est[i], 0.0
        d = x[i] - x[i + 3]
        ad = params[P_APAIR]
        state[D_DF + i] += ad * (d - state[D_DF + i])
        kc2 = 2.0 * params[P_KCONS] * params[P_KCONS] * sig2
        # agreement now and on average (a small gain fault on one sensor shows in the mean)
        if (xm == 0.5 * (x[i] + x[i + 3]) and d * d < kc2
                and state[D_DF + i] * state[D_DF + i] < kc2 * ad / (2.0 - ad)):
            s2 = 0.5 * sig2
        elif xm == x[i] or xm == x[i + 3]:
            s2 = sig2
        mode = 1.0 if s2 == 0.5 * sig2 else (2.0 if s2 > 0.0 else 0.0)
        if mode == 2.0 and state[D_MODE + i] == 1.0:
            # the observer has just excluded one of this blade's sensors: the evidence drawn
            # from the mean of both (a stuck or offset sensor within the agreement band) is void
            for m in range(n_models):
                state[D_LC + i * MAX_MODELS + m] = 0.0
                state[D_LA + i * MAX_MODELS + m] = 0.0
        state[D_MODE + i] = mode
        if s2 > 0.0:
            e0 = xm - state[o0]
            isolating = state[D_FLAG + i] != 0.0
            for m in range(1, n_models):
                e = xm - state[D_MOD + 2 * (i * MAX_MODELS + m)]
                og = D_LC + i * MAX_MODELS + m
                ll = min((e0 * e0 - e * e) / (2.0 * s2), cap)
                # capped at 2 h: evidence beyond the alarm level only delays the release
                state[og] = min(max(0.0, state[og] + ll), 2.0 * hl)
                if isolating:
                    state[D_LA + i * MAX_MODELS + m] += ll
        for m in range(1, n_models):
            g = state[D_LC + i * MAX_MODELS + m]
            if g > gbest:
                gbest, mg = g, m
        if params[P_PBENCH] != 0.0:
            # benchmark realisation: the fault switches C with the tf2ss state shared, so the
            # hypothesis "member m starts now" is the nominal state seen through C_m.  Until
            # the blade is flagged, a member with no evidence (CUSUM at 0, the CUSUM's
            # change-time estimate is now) restarts from there; with evidence, or once the
            # blade is flagged, it runs on (a ramped fault is then followed to its end point).
            w20 = params[P_W0] * params[P_W0]
            for m in range(1, n_models):
                if state[D_LC + i * MAX_MODELS + m] == 0.0 and state[D_FLAG + i] == 0.0:
                    wn, ze = _model_point(params, m)
                    o = D_MOD + 2 * (i * MAX_MODELS + m)
                    state[o], state[o + 1] = pitch_switch(state[o0], state[o0 + 1], w20, wn * wn,
                                                          1.0, rate, lo, hi)
        if s2 > 0.0 and mg > 0 and state[D_FLAG + i] != 0.0:
            # end of the fault: the reverse CUSUM (nominal better than the leading member)
            # above h_back clears the blade's LLR statistics
            eb = xm - state[D_MOD + 2 * (i * MAX_MODELS + mg)]
            state[D_GB + i] = max(0.0, state[D_GB + i] - (e0 * e0 - eb * eb) / (2.0 * s2))
            if state[D_GB + i] > params[P_HBACK]:
                for m in range(n_models):
                    state[D_LC + i * MAX_MODELS + m] = 0.0
                    state[D_LA + i * MAX_MODELS + m] = 0.0
                state[D_GB + i] = 0.0
                gbest, mg = 0.0, 0
        elif state[D_FLAG + i] == 0.0:
            state[D_GB + i] = 0.0
        llr_alarm = hl > 0.0 and gbest > hl
        if llr_alarm:
            best = mg
        state[D_BEST + i] = best
        ident[8 + i] = jn
        evid = decide and (jn > params[P_KP] or lb > params[P_KGLR] or llr_alarm)
        if evid:
            state[D_ON + i] += 1.0
            if state[D_ON + i] >= params[P_NP]:
                state[D_FLAG + i] = 1.0
        else:
            state[D_ON + i] = 0.0
        if params[P_PBENCH] != 0.0 and not was_flagged and state[D_FLAG + i] != 0.0:
            # benchmark realisation, flag just raised: the members stop restarting and start
            # from the state of the member nearest the measured angle, so the isolation
            # evidence compares their dynamics, not the restart transients of the members
            # that did not fit (the CUSUMs, capped, do not rank the leaders)
            ob, e_min = o0, 1e300
            for m in range(1, n_models):
                o = D_MOD + 2 * (i * MAX_MODELS + m)
                if (xm - state[o]) ** 2 < e_min:
                    ob, e_min = o, (xm - state[o]) ** 2
            for m in range(1, n_models):
                o = D_MOD + 2 * (i * MAX_MODELS + m)
                state[o] = state[ob]
                state[o + 1] = state[ob + 1]
        _hold(state, i, evid or (state[D_FLAG + i] != 0.0 and (jn > 0.5 * (1.0 + params[P_KP])
                                                                 or lb > 0.5 * params[P_KGLR]
                                                                 or (hl > 0.0 and gbest > 0.5 * hl))), n_rel)
        ng = int(params[P_NGRID])
        cls = 0.0 if best == 0 else (1.0 if best <= ng else 2.0)
        if state[D_FLAG + i] == 0.0:
            state[D_CLS + i] = 0.0
            state[D_CAND + i] = 0.0
            state[D_CCNT + i] = 0.0
            for m in range(n_models):
                state[D_LA + i * MAX_MODELS + m] = 0.0
        elif hl > 0.0 and state[D_CLS + i] == 0.0:
            # sequential isolation: latch the class whose best member leads the other class'
            # best by h_iso in log-likelihood accumulated since the flag rose (the CUSUMs'
            # pre-fault excursions would bias the comparison)
            g5, g6 = -1e300, -1e300
            m_top, g_top = 0, -1e300
            for m in range(1, n_models):
                g = state[D_LA + i * MAX_MODELS + m]
                if g > g_top:
                    m_top, g_top = m, g
                if m <= ng:
                    g5 = max(g5, g)
                else:
                    g6 = max(g6, g)
            # benchmark realisation: the angle scales with omega_n^2 alone, so while a ramped
            # fault passes the grid the member of either class nearest in omega_n^2 leads; the
            # class is latched once an end point (f = 1, the faults the data file defines) leads
            at_end = params[P_PBENCH] == 0.0 or m_top == ng or m_top == 2 * ng
            if at_end and abs(g5 - g6) > params[P_HISO]:
                state[D_CLS + i] = 1.0 if g5 > g6 else 2.0
        elif hl <= 0.0 and cls != 0.0 and state[D_CLS + i] == 0.0:  # latched until the flag clears
            if cls == state[D_CAND + i]:
                state[D_CCNT + i] += 1.0
            else:
                state[D_CAND + i] = cls
                state[D_CCNT + i] = 1.0
            if state[D_CCNT + i] >= params[P_NISO]:
                state[D_CLS + i] = cls
    # ---- drivetrain test
    if state[D_F2] > params[P_FMIN]:
        fhat = 1.0 - state[D_E2] / state[D_F2]
    else:
        fhat = 1.0
    evid = decide and fhat - 1.0 > params[P_THRF]
    if evid:
        state[D_ON + 3] += 1.0
        if state[D_ON + 3] >= params[P_NDT]:
            state[D_FLAG + 3] = 1.0
    else:
        state[D_ON + 3] = 0.0
    _hold(state, 3, evid or (state[D_FLAG + 3] != 0.0 and fhat - 1.0 > 0.5 * params[P_THRF]), n_rel)
    # ---- converter test
    tm = state[D_TMOD]
    rc, w_rc = x[10] - tm, 1.0 / (params[P_SIGT] * params[P_SIGT])
    # tau_g from P_g,m and each generator encoder: r_j = P/(eta w_j) - tau_model, sigma_j from
    # the power and speed noise.  Structured: an offset moves both r_j alike, a faulty
    # encoder (F4) only one, so the statistic is the smaller |r_j/sigma_j| when both agree.
    z_s = 0.0
    if min(x[8], x[9]) > params[P_WGMIN]:
        # scalars, no heap array per step; sp (power noise in N m) at encoder 2's speed
        # serves both (the encoders agree to 1e-3)
        tp0 = x[11] / (params[P_ETAG] * x[8])
        tp1 = x[11] / (params[P_ETAG] * x[9])
        sp = params[P_SIGP] / (params[P_ETAG] * x[9])
        sw0 = tp0 * params[P_SIGWG] / x[8]
        sw1 = tp1 * params[P_SIGWG] / x[9]
        r0, r1 = tp0 - tm, tp1 - tm
        s20, s21 = sw0 * sw0, sw1 * sw1
        z0 = r0 / math.sqrt(sp * sp + s20)
        z1 = r1 / math.sqrt(sp * sp + s21)
        if z0 * z1 > 0.0:
            z_s = z0 if abs(z0) < abs(z1) else z1
        # the fast path runs on the quieter torque measurement: with the benchmark model's own
        # noise (sigma_tau_g 9.5 N m, omega_g 0.22 rad/s) that is tau_g,m, which no encoder
        # fault touches; with the thesis' (90 N m, 0.05 rad/s) the power
        if params[P_SIGT] * params[P_SIGT] < sp * sp + min(s20, s21):
            z_s = (x[10] - tm) / params[P_SIGT]
        # offset estimate: inverse-variance mean of tau_g,m's residual and the encoders' mean
        # when they agree (the power noise is common, only the speed noise differs), else
        # the encoder closer to tau_g,m (a faulty encoder is thousands of N m off)
        if abs(r0 - r1) < 4.0 * math.sqrt(s20 + s21):
            w_p = 1.0 / (sp * sp + 0.25 * (s20 + s21))
            r_p = 0.5 * (r0 + r1)
        elif abs(r0 - rc) <= abs(r1 - rc):
            w_p, r_p = 1.0 / (sp * sp + s20), r0
        else:
            w_p, r_p = 1.0 / (sp * sp + s21), r1
        rc = (w_rc * rc + w_p * r_p) / (w_rc + w_p)
        w_rc += w_p
    state[D_RC] += params[P_AC] * (rc - state[D_RC])
    nu, hc = params[P_CNU], params[P_CH]
    state[D_GC] = max(0.0, state[D_GC] + z_s - nu)
    state[D_GC + 1] = max(0.0, state[D_GC + 1] - z_s - nu)
    jump = hc > 0.0 and max(state[D_GC], state[D_GC + 1]) > hc
    thr_c = params[P_KC] * math.sqrt(params[P_AC] / (2.0 - params[P_AC]) / w_rc)
    mag = abs(state[D_RC])
    if jump and decide:
        state[D_ON + 4] = max(state[D_ON + 4], params[P_NC] - 1.0)
    evid = decide and (mag > thr_c or jump)
    if evid:
        state[D_ON + 4] += 1.0
        if state[D_ON + 4] >= params[P_NC]:
            state[D_FLAG + 4] = 1.0
    else:
        state[D_ON + 4] = 0.0
    _hold(state, 4, evid or (state[D_FLAG + 4] != 0.0 and mag > 0.5 * thr_c), n_rel)
    # ---- outputs
    for i in range(3):
        fl = state[D_FLAG + i]
        c = state[D_CLS + i]
        flags[i] = fl
        flags[3 + i] = 1.0 if (fl != 0.0 and c == 1.0) else 0.0
        flags[6 + i] = 1.0 if (fl != 0.0 and c == 2.0) else 0.0
        if fl != 0.0 and c != 0.0:  # best bank member inside the latched class
            ng = int(params[P_NGRID])
            m0 = 1 if c == 1.0 else ng + 1
            mb, lb = m0, -1e300
            for m in range(m0, m0 + ng):
                o = D_L + 2 * (i * MAX_MODELS + m)
                lm = state[D_LA + i * MAX_MODELS + m] if params[P_HLLR] > 0.0 else min(state[o], state[o + 1])
                if lm > lb:
                    mb, lb = m, lm
            wn, ze = _model_point(params, mb)
        elif fl != 0.0:
            wn, ze = _model_point(params, int(state[D_BEST + i]))
        else:
            wn, ze = params[P_W0], params[P_Z0]
        ident[i] = wn
        ident[3 + i] = ze
        # accommodation: model matching of the identified actuator to the nominal one
        uc = u[i]
        if params[P_ACC_P] != 0.0 and fl != 0.0 and c != 0.0 and wn > 0.0:
            bd, vd = state[D_REF + 2 * i], state[D_REF + 2 * i + 1]
            w0, z0 = params[P_W0], params[P_Z0]
            acc = w0 * w0 * (u[i] - bd) - 2.0 * z0 * w0 * vd
            uc = bd + (2.0 * ze * wn * vd + acc) / (wn * wn)
            uc = min(max(uc, lo), hi)
        u_ftc[i] = uc
    flags[9] = state[D_FLAG + 3]
    flags[10] = state[D_FLAG + 4]
    ident[6] = fhat
    ident[7] = state[D_RC]
    ident[11] = state[D_E2]
    ident[12] = state[D_RC]
    tq_ftc[0] = tq[0]
    if params[P_ACC_C] != 0.0 and state[D_FLAG + 4] != 0.0:
        tq_ftc[0] = tq[0] - state[D_RC]
    # ---- remember what is applied over [t_k, t_k+1)
    applied = params[P_APPLIED] != 0.0
    for i in range(3):
        state[D_UAPP + i] = u_ftc[i] if applied else u[i]
        state[D_UCTL + i] = u[i]
    state[D_TQAPP] = tq_ftc[0] if applied else tq[0]


def _check(v: Mapping[str, Any]) -> None:
    if not 0.0 < v["alpha_pitch"] <= 1.0 or not 0.0 < v["alpha_conv"] <= 1.0:
        raise ValueError("alpha_pitch and alpha_conv must be in (0, 1]")
    if v["tau_dt"] < v["dt"]:
        raise ValueError("tau_dt must be >= dt")


class FaultDiagnoserComponent(Component):
    """The ``fault_diagnoser`` block (see the module docstring).

    ``arrays() = (state, params, cp)``: ``state`` at the ``D_*`` offsets,
    ``params`` = :data:`DIAGNOSER_PARAMS` packed (SI), ``cp`` the eight Cp-fit
    coefficients of the turbine file.
    """

    NAME = "fault_diagnoser"
    INPUTS = ("sensors", "estimates", "cmd_pitch", "cmd_torque")
    OUTPUTS = ("fdi_actuator", "fdi_ident", "cmd_pitch_ftc", "cmd_torque_ftc")
    SCHEMA = DIAGNOSER_PARAMS
    output_kernel = staticmethod(diagnoser_output)

    def __init__(self, values: Optional[Mapping[str, Any]] = None,
                 cp_coefficients=(0.5176, 116.0, 0.4, 5.0, 21.0, 0.0068, 0.08, 0.035)):
        v = {**DIAGNOSER_PARAMS.to_si(DIAGNOSER_PARAMS.defaults()),
             **{k: x for k, x in (values or {}).items() if x is not None}}
        unknown = set(v) - set(DIAGNOSER_PARAMS)
        if unknown:
            raise ValueError(f"unknown diagnoser parameters {sorted(unknown)}")
        _check(v)
        self._state = np.zeros(N_DSTATE)
        self._params = DIAGNOSER_PARAMS.pack(v)
        self._cp = np.asarray(cp_coefficients, dtype=np.float64)
        if self._cp.shape != (8,):
            raise ValueError("need 8 Cp coefficients")
        self._arrays = (self._state, self._params, self._cp)
        self.reset()

    def arrays(self) -> Tuple[np.ndarray, ...]:
        return self._arrays

    def reset(self) -> None:
        self._state[:] = 0.0

    def thresholds(self) -> Dict[str, float]:
        """The detection levels in force (SI), from the noise statistics."""
        p = self._params
        ap, ac = p[P_AP], p[P_AC]
        return {"pitch_statistic": float(p[P_KP]),
                "pitch_statistic_noise_std": math.sqrt(2 * ap / (2 - ap)),
                "converter_N_m": float(p[P_KC] * p[P_SIGT] * math.sqrt(ac / (2 - ac))),
                "friction_factor_excess": float(p[P_THRF])}


# ---------------------------------------------------------------------- config
DIAGNOSER_SCHEMA = required_fields(DIAGNOSER_PARAMS, required=())


def default_config_path() -> Path:
    from windftc_interfaces.paths import config_path

    return config_path("windftc_control", "fault_diagnoser.yaml")


def load_diagnoser_file(path: str | Path | None = None) -> Dict[str, Any]:
    """Validate ``fault_diagnoser.yaml``; return the keys it gives (file units).

    Unknown keys and bad values raise :class:`ConfigError` naming the file and key.
    Keys it leaves out come from the turbine file (models) or the schema defaults.
    """
    path = default_config_path() if path is None else Path(path)
    raw = load_yaml(path)
    if not isinstance(raw, Mapping):
        raise ConfigError(path, "<root>", f"expected a mapping, got {type(raw).__name__}")
    DIAGNOSER_PARAMS.resolve(raw, file=path)
    return dict(raw)


def _turbine_values(scenario) -> Tuple[Dict[str, Any], Tuple[float, ...]]:
    """Model parameters (file units) and Cp coefficients from the scenario's turbine file."""
    from windftc_plant.factory import resolve_turbine_file
    from windftc_plant.params import TurbineParams

    base = Path(scenario.source).parent if getattr(scenario, "source", None) else None
    tp = TurbineParams.load(resolve_turbine_file(scenario.turbine, base))
    vals = {"omega_n0": tp.omega_n, "zeta0": tp.zeta, "alpha_gc": tp.alpha_gc, "J_r": tp.J_r,
            "J_g": tp.J_g, "N_gb": tp.N_gb, "eta_dt": tp.eta_dt, "B_r": tp.B_r, "B_g": tp.B_g,
            "radius": tp.radius, "air_density": tp.air_density, "eta_g": tp.eta_g,
            # noise statistics the thresholds are built from: the plant's own (Odgaard 2013)
            "sigma_beta_deg": math.degrees(tp.sigma_beta), "sigma_tau_g": tp.sigma_tau_g,
            "sigma_omega_g": tp.sigma_omega_g, "sigma_p_g": tp.sigma_p_g,
            "pitch_benchmark": tp.pitch_realisation == "benchmark"}
    return vals, tuple(float(c) for c in tp.cp_coefficients)


def _fault_model_values(scenario) -> Dict[str, float]:
    """The F5/F6 end points of the scenario's pitch faults (the fault models a designer knows).

    ``odgaard2013`` gives the pressure drop 5.73 / 0.45 and the air content 3.42 / 0.9
    (the benchmark's data file), the thesis the reverse; without such a fault the
    defaults hold.
    """
    out: Dict[str, float] = {}
    keys = {"pitch_hydraulic": ("omega_n_hpd", "zeta_hpd"), "pitch_air": ("omega_n_hac", "zeta_hac")}
    for f in getattr(scenario, "faults", ()):
        if f.kind in keys:
            kw, kz = keys[f.kind]
            out[kw], out[kz] = f.faulty_point
    return out


def diagnoser_component(scenario, values: Optional[Mapping[str, Any]] = None,
                        ftc_applied: bool = False, **overrides) -> FaultDiagnoserComponent:
    """The diagram's ``fault_diagnoser`` block: turbine file + fault_diagnoser.yaml + overrides.

    ``values``/``overrides`` are file units (node parameters).  In ``ch4``
    the plant does not read the ftc outputs (``ftc_applied`` false).
    """
    try:
        tv, cp = _turbine_values(scenario)
    except Exception:  # pragma: no cover - a turbine file without these keys
        tv, cp = {}, (0.5176, 116.0, 0.4, 5.0, 21.0, 0.0068, 0.08, 0.035)
    cfg = DIAGNOSER_PARAMS.resolve(tv, _fault_model_values(scenario), load_diagnoser_file(), values,
                                   overrides,
                                   file=getattr(scenario, "source", None), prefix="fault_diagnoser")
    cfg["dt"] = scenario.dt
    cfg["ftc_applied"] = bool(ftc_applied)
    comp = FaultDiagnoserComponent(DIAGNOSER_PARAMS.to_si(cfg), cp)
    comp.reset()
    return comp


__all__ = ["DIAGNOSER_PARAMS", "FaultDiagnoserComponent", "diagnoser_component", "diagnoser_output",
           "load_diagnoser_file"]
