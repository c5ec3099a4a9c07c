"""The compiled core of the benchmark turbine: array state, output and update kernels.

The turbine is four NumPy arrays plus its parameter vector (see
:class:`~windftc_plant.turbine.TurbineComponent`)::

    state   float64[N_STATE]         layout S_* below (k, t0, psi, pitch, drivetrain, ...)
    params  float64[len(PLANT_SCHEMA)]  PLANT_SCHEMA.pack(): turbine file (SI) + dt, substeps
    noise   float64[n_samples, 13]   standard normals of the sensor noise, row k = sample k
    hub     float64[n_samples, 1+2n] hub wind v_m+v_s at t_k and the RK4 stage times of step k
    shear   float64[2 + n_tab]       [1/step, F_0 .. F_n]: shear/tower-shadow factor table

The kernels call the one compiled home of each equation (:func:`.aero.rotor_torque`,
:func:`.pitch.pitch_step`, :func:`.converter.converter_step`,
:func:`.drivetrain.drivetrain_derivatives`, :func:`.wind.factor_lookup`) that the
stand-alone classes call too.  No ``fastmath``: a node and the in-process loop
compute bit-identical numbers.  The step counter ``k`` (``state[S_K]``) indexes
the tables; the time argument ``t`` of the kernels is the sample time for the
caller's bookkeeping (the kernel's clock is ``t0 + k dt``).

Tables: :meth:`TurbineComponent.extend` grows them without changing a value
(noise rows continue the seeded PCG64 stream, hub rows depend on ``k`` only);
past their end the kernels raise ``IndexError`` instead of reading garbage.

numba's on-disk cache (``cache=True``) does not notice a change in a callee
defined in *another* module: after editing an equation in ``aero.py``,
``pitch.py``, ``converter.py``, ``drivetrain.py`` or ``wind.py``, delete the
``*.nbi``/``*.nbc`` files of this package's ``__pycache__`` (or touch this file).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from windftc_interfaces.contract import SENSOR_CHANNELS, TRUTH_CHANNELS
from windftc_interfaces.schema import Param, ParamSchema

from .aero import rotor_torque, torque_constant
from .converter import converter_decay, converter_step
from .drivetrain import drivetrain_derivatives
from .params import TURBINE_SCHEMA
from .pitch import N_ZOH, pitch_step, pitch_switch, zoh_load
from .wind import factor_lookup

_TWO_PI = 2.0 * np.pi

# ------------------------------------------------------------------ state layout
S_K = 0            #: step counter k (sample t_k = t0 + k dt), stored as float
S_T0 = 1           #: start time t0 (s)
S_PSI = 2          #: rotor azimuth psi (rad), in [0, 2 pi)
S_BETA = 3         #: beta_1..3 (rad), 3 slots
S_BETA_DOT = 6     #: pitch rates (rad/s), 3 slots
S_TAU_G = 9        #: converter torque T_G (N m), before the fault-8 output offset S_TAU_OFFSET
S_OMEGA_R = 10     #: rotor speed (rad/s)
S_OMEGA_G = 11     #: generator speed (rad/s)
S_THETA = 12       #: shaft torsion (rad)
S_OMEGA_N = 13     #: pitch natural frequencies (rad/s), 3 slots (plant_params 0..2)
S_ZETA = 16        #: pitch damping ratios, 3 slots (plant_params 3..5)
S_FRICTION = 19    #: drivetrain friction factor (plant_params 6)
S_TAU_OFFSET = 20  #: converter torque offset (N m), fault 8 of Odgaard et al. 2013 (plant_params 7)
S_ETA_FACTOR = 21  #: multiplier on eta_dt, fault 9 of Odgaard et al. 2013 (plant_params 8)
S_TAU_AERO = 22    #: aerodynamic torque at the current state (cached: next RK4 stage 1)
S_CP = 23          #: power coefficient at the current state
S_LAMBDA = 24      #: tip-speed ratio at the current state
S_V_W = 25         #: effective wind v_w at the current state
S_V_HUB = 26       #: hub wind at t_k
S_ZOH = 27         #: exact-step caches of the three pitch actuators, 3 x N_ZOH slots (pitch.zoh_load)
N_STATE = S_ZOH + 3 * N_ZOH
#: plant_params channels: omega_n1..3, zeta1..3, friction_factor, tau_g_offset, eta_dt_factor
N_PLANT_PARAMS = 9

N_SENSORS = len(SENSOR_CHANNELS)
N_TRUTH = len(TRUTH_CHANNELS)

#: Parameters of the plant component: the turbine file (SI) + the run settings.
PLANT_SCHEMA = TURBINE_SCHEMA + ParamSchema([
    Param("dt", 0.01, "s", "plant step (benchmark sample time)", low=1e-6, high=10.0, live=False,
          read_only_reason="sets the tables"),
    Param("substeps", 1, "1", "integration substeps per dt", low=1, high=1000, kind="int",
          live=False, read_only_reason="sets the tables"),
    Param("pitch_benchmark", 0, "1", "1: pitch.realisation = benchmark (tf2ss state shared "
          "across a change of omega_n, windftc_plant.pitch), 0: physical", low=0, high=1, kind="int",
          live=False, read_only_reason="set by the turbine file's pitch.realisation"),
], "plant")

_I = PLANT_SCHEMA.index
P_RADIUS, P_RHO = _I("radius"), _I("air_density")
P_C = _I("C1")
P_J_R, P_J_G, P_K, P_D = _I("J_r"), _I("J_g"), _I("K_ls"), _I("D_ls")
P_B_R, P_B_G, P_N, P_ETA_DT = _I("B_r"), _I("B_g"), _I("N_gb"), _I("eta_dt")
P_ALPHA, P_ETA_G = _I("alpha_gc"), _I("eta_g")
P_BETA_MIN, P_BETA_MAX, P_RATE = _I("beta_min_deg"), _I("beta_max_deg"), _I("rate_max_deg_s")
P_SIG_BETA, P_SIG_WR, P_SIG_WG = _I("sigma_beta_deg"), _I("sigma_omega_r"), _I("sigma_omega_g")
P_SIG_TG, P_SIG_PG, P_SIG_V = _I("sigma_tau_g"), _I("sigma_p_g"), _I("sigma_v_w")
P_DT, P_SUBSTEPS, P_PITCH_BENCH = _I("dt"), _I("substeps"), _I("pitch_benchmark")
assert [_I(f"C{i}") for i in range(1, 9)] == list(range(P_C, P_C + 8))


@njit(cache=True)
def refresh_output(state, params, shear, v_hub):
    """Aerodynamics at the current state with hub wind ``v_hub`` (truth + next RK4 stage 1)."""
    v_w = v_hub * factor_lookup(state[S_PSI], shear)
    r = params[P_RADIUS]
    ta, cp, lam = rotor_torque(state[S_OMEGA_R], v_w, state[S_BETA], state[S_BETA + 1],
                               state[S_BETA + 2], r, torque_constant(params[P_RHO], r),
                               params[P_C:P_C + 8])
    state[S_TAU_AERO] = ta
    state[S_CP] = cp
    state[S_LAMBDA] = lam
    state[S_V_W] = v_w
    state[S_V_HUB] = v_hub


@njit(cache=True)
def refresh(state, params, hub, shear):
    """:func:`refresh_output` at sample ``k`` of the hub table (after a reset or a state load)."""
    k = int(state[S_K])
    if k >= hub.shape[0]:
        raise IndexError("plant hub-wind table exhausted: extend the tables")
    refresh_output(state, params, shear, hub[k, 0])


@njit(cache=True)
def advance(state, params, hub, shear, r1, r2, r3, tau_ref):
    """Integrate t_k -> t_k+1 with the pitch references ``r1..r3`` and ``tau_ref`` held.

    One RK4 of the coupled system per substep: pitch (exact ZOH step where no
    limit is active, else saturated RK4: :func:`.pitch.pitch_step`) and
    converter (exact exponential) give their values at the stage times, the
    drivetrain + azimuth RK4 uses them; the aerodynamics of the state
    reached is evaluated once and cached as the next step's first stage.
    Pitch dynamics, friction, the converter offset and the efficiency factor are
    those in ``state`` (S_OMEGA_N .. S_ETA_FACTOR).
    """
    k = int(state[S_K])
    if k + 1 >= hub.shape[0]:
        raise IndexError("plant hub-wind table exhausted: extend the tables")
    n = int(params[P_SUBSTEPS])
    h = params[P_DT] / n
    hh = 0.5 * h
    h6 = h / 6.0
    lo, hi, rate = params[P_BETA_MIN], params[P_BETA_MAX], params[P_RATE]
    za = zoh_load(state[S_OMEGA_N], state[S_ZETA], h, state, S_ZOH)
    zb = zoh_load(state[S_OMEGA_N + 1], state[S_ZETA + 1], h, state, S_ZOH + N_ZOH)
    zc = zoh_load(state[S_OMEGA_N + 2], state[S_ZETA + 2], h, state, S_ZOH + 2 * N_ZOH)
    e_half, e_full = converter_decay(params[P_ALPHA], h)
    f = state[S_FRICTION]
    off = state[S_TAU_OFFSET]
    K, D = params[P_K], params[P_D]
    B_r, B_g = params[P_B_R] * f, params[P_B_G] * f
    inv_jr, inv_jg = 1.0 / params[P_J_R], 1.0 / params[P_J_G]
    # fault 9 (benchmark): eta_dt of eq. GrindEQ__4-7_ times the factor in the state
    inv_n, eta_n = 1.0 / params[P_N], params[P_ETA_DT] * state[S_ETA_FACTOR] / params[P_N]
    radius = params[P_RADIUS]
    kt = torque_constant(params[P_RHO], radius)
    c = params[P_C:P_C + 8]
    for j in range(n):
        ba, va, a0, a1_, a2_, a3_ = pitch_step(state[S_BETA], state[S_BETA_DOT], r1, h, za,
                                               rate, lo, hi)
        bb, vb, b0, b1_, b2_, b3_ = pitch_step(state[S_BETA + 1], state[S_BETA_DOT + 1], r2, h, zb,
                                               rate, lo, hi)
        bc, vc, c0, c1_, c2_, c3_ = pitch_step(state[S_BETA + 2], state[S_BETA_DOT + 2], r3, h, zc,
                                               rate, lo, hi)
        state[S_BETA], state[S_BETA_DOT] = ba, va
        state[S_BETA + 1], state[S_BETA_DOT + 1] = bb, vb
        state[S_BETA + 2], state[S_BETA_DOT + 2] = bc, vc
        tg0 = state[S_TAU_G]
        tg_half, tg1 = converter_step(tg0, tau_ref, e_half, e_full)
        state[S_TAU_G] = tg1
        # fault 8 acts on the converter output, as in the benchmark model (docs/seed-notes.md)
        tg0 += off
        tg_half += off
        tg1 += off
        w0, g0, th0, ps0 = state[S_OMEGA_R], state[S_OMEGA_G], state[S_THETA], state[S_PSI]
        v_mid = hub[k, 1 + 2 * j]
        v_end = hub[k, 2 + 2 * j]
        # stage 1: aerodynamics at the current state (cached)
        d1 = drivetrain_derivatives(w0, g0, th0, state[S_TAU_AERO], tg0, K, D, B_r, B_g,
                                    inv_jr, inv_jg, inv_n, eta_n)
        # stage 2
        w, ps = w0 + hh * d1[0], ps0 + hh * w0
        ta = rotor_torque(w, v_mid * factor_lookup(ps, shear), a1_, b1_, c1_, radius, kt, c)[0]
        d2 = drivetrain_derivatives(w, g0 + hh * d1[1], th0 + hh * d1[2], ta, tg_half, K, D,
                                    B_r, B_g, inv_jr, inv_jg, inv_n, eta_n)
        w2 = w
        # stage 3
        w, ps = w0 + hh * d2[0], ps0 + hh * w2
        ta = rotor_torque(w, v_mid * factor_lookup(ps, shear), a2_, b2_, c2_, radius, kt, c)[0]
        d3 = drivetrain_derivatives(w, g0 + hh * d2[1], th0 + hh * d2[2], ta, tg_half, K, D,
                                    B_r, B_g, inv_jr, inv_jg, inv_n, eta_n)
        w3 = w
        # stage 4
        w, ps = w0 + h * d3[0], ps0 + h * w3
        ta = rotor_torque(w, v_end * factor_lookup(ps, shear), a3_, b3_, c3_, radius, kt, c)[0]
        d4 = drivetrain_derivatives(w, g0 + h * d3[1], th0 + h * d3[2], ta, tg1, K, D,
                                    B_r, B_g, inv_jr, inv_jg, inv_n, eta_n)
        w4 = w
        state[S_OMEGA_R] = w0 + h6 * (d1[0] + 2.0 * d2[0] + 2.0 * d3[0] + d4[0])
        state[S_OMEGA_G] = g0 + h6 * (d1[1] + 2.0 * d2[1] + 2.0 * d3[1] + d4[1])
        state[S_THETA] = th0 + h6 * (d1[2] + 2.0 * d2[2] + 2.0 * d3[2] + d4[2])
        ps = ps0 + h6 * (w0 + 2.0 * w2 + 2.0 * w3 + w4)
        if ps >= _TWO_PI or ps < 0.0:
            ps = np.fmod(ps, _TWO_PI)
            if ps < 0.0:
                ps += _TWO_PI
        state[S_PSI] = ps
        if j + 1 < n:
            refresh_output(state, params, shear, v_end)
    state[S_K] = k + 1
    refresh_output(state, params, shear, hub[k + 1, 0])


@njit(cache=True)
def set_plant_params(state, params, plant_params):
    """Copy ``plant_params`` (omega_n1..3, zeta1..3, friction_factor, tau_g_offset,
    eta_dt_factor) into the state.

    A changed omega_n_i rescales blade i's (angle, rate) in the benchmark pitch
    realisation (:func:`.pitch.pitch_switch`; ``params[P_PITCH_BENCH]``).
    ``tau_g_offset`` (fault 8) is added to the converter's output (state
    ``S_TAU_G`` stays the converter's own lagged torque): the generator torque
    that drives the drivetrain, its sensor and P_g carry the offset at once, as
    in the benchmark's Simulink model.  Returns whether a pitch angle jumped
    (the cached aerodynamics are then stale: :func:`refresh_output`)."""
    if plant_params.shape[0] != N_PLANT_PARAMS:
        raise ValueError("plant_params: expected 9 channels (PLANT_PARAM_CHANNELS)")
    for i in range(7):
        if not plant_params[i] > 0.0:
            raise ValueError("plant_params: omega_n, zeta and friction_factor must be > 0")
    if not abs(plant_params[7]) < 1e9:
        raise ValueError("plant_params: tau_g_offset must be finite")
    if not 0.0 < plant_params[8] < 10.0:
        raise ValueError("plant_params: eta_dt_factor must be in (0, 10)")
    bench = params[P_PITCH_BENCH]
    lo, hi, rate = params[P_BETA_MIN], params[P_BETA_MAX], params[P_RATE]
    jumped = False
    for i in range(3):
        w_old, w_new = state[S_OMEGA_N + i], plant_params[i]
        b0 = state[S_BETA + i]
        state[S_BETA + i], state[S_BETA_DOT + i] = pitch_switch(
            b0, state[S_BETA_DOT + i], w_old * w_old, w_new * w_new, bench, rate, lo, hi)
        jumped = jumped or state[S_BETA + i] != b0
    for i in range(7):
        state[S_OMEGA_N + i] = plant_params[i]
    state[S_TAU_OFFSET] = plant_params[7]
    state[S_ETA_FACTOR] = plant_params[8]
    return jumped


@njit(cache=True)
def plant_output(t, state, params, noise, hub, shear, out_sensors_raw, out_truth):
    """Output kernel: noisy sensors (row k of ``noise``) and truth of the current state."""
    k = int(state[S_K])
    if k >= noise.shape[0]:
        raise IndexError("plant noise table exhausted: extend the tables")
    z = noise[k]
    b1, b2, b3 = state[S_BETA], state[S_BETA + 1], state[S_BETA + 2]
    wr, wg, tg = state[S_OMEGA_R], state[S_OMEGA_G], state[S_TAU_G] + state[S_TAU_OFFSET]
    pg = params[P_ETA_G] * tg * wg
    vh = state[S_V_HUB]
    sb = params[P_SIG_BETA]
    s = out_sensors_raw
    s[0] = b1 + z[0] * sb
    s[1] = b2 + z[1] * sb
    s[2] = b3 + z[2] * sb
    s[3] = b1 + z[3] * sb
    s[4] = b2 + z[4] * sb
    s[5] = b3 + z[5] * sb
    s[6] = wr + z[6] * params[P_SIG_WR]
    s[7] = wr + z[7] * params[P_SIG_WR]
    s[8] = wg + z[8] * params[P_SIG_WG]
    s[9] = wg + z[9] * params[P_SIG_WG]
    s[10] = tg + z[10] * params[P_SIG_TG]
    s[11] = pg + z[11] * params[P_SIG_PG]
    s[12] = vh + z[12] * params[P_SIG_V]
    o = out_truth
    o[0], o[1], o[2] = b1, b2, b3
    o[3], o[4], o[5] = state[S_BETA_DOT], state[S_BETA_DOT + 1], state[S_BETA_DOT + 2]
    o[6], o[7], o[8] = wr, wg, state[S_THETA]
    o[9], o[10] = tg, pg
    o[11] = state[S_TAU_AERO]
    o[12], o[13] = state[S_V_W], vh
    o[14], o[15] = state[S_CP], state[S_LAMBDA]


@njit(cache=True)
def plant_update(t, state, params, noise, hub, shear, cmd_pitch, cmd_torque, plant_params):
    """Update kernel: apply ``plant_params`` and integrate t_k -> t_k+1 (commands held)."""
    if set_plant_params(state, params, plant_params):
        refresh_output(state, params, shear, state[S_V_HUB])
    advance(state, params, hub, shear, cmd_pitch[0], cmd_pitch[1], cmd_pitch[2], cmd_torque[0])
