"""C5: rotor-side converter control of the chapter-6 DFIG (FTSMC, FSMC, speed loop).

Compiled core (``@njit(cache=True)``, no fastmath) following
:mod:`windftc_interfaces.component`.

Current controller (eqs. 6-19..6-25, consistent form, see docs/ch6.md)
    ``e = x - x_ref`` (rotor currents ``x = [i_dr, i_qr]``),
    ``S_i = kappa_a e_i + kappa_b D^(gamma-1) e_i + (1/beta_i) D^gamma |e_i|^(p/q)``,
    ``u = h^-1 [ -f(x) + dx_ref/dt - kappa_a^-1 ( kappa_b D^gamma e
    + (p/(beta q)) D^gamma sig(e)^(p/q-1) + eta_a sat(S/phi) + eta_b S ) ]``
    with ``h = 1/(sigma L_r)`` and ``f`` the corrected eq. 6-16 (the lumped
    uncertainty ``d`` is unknown to the controller: ``d_hat = 0``).
    ``sig(e)^r = |e|^r sgn(e)``; ``phi = 0`` gives the pure ``sgn`` of eq. 6-25.

FSMC baseline (Li et al. 2020, fractional-order SMC)
    the same kernel with the terminal term off (``1/beta = 0``) and the pure
    sign reaching law (``phi = 0``): ``S = e + lambda D^(alpha-1) e``,
    ``u = h^-1[-f + dx_ref/dt - lambda D^alpha e - k_1 sgn S - k_2 S]``.

Speed controller (eqs. 6-35..6-37)
    ``e_3 = Omega - Omega_ref``; ``T_em = J [ -d3_hat + dOmega_ref/dt - kappa_5^-1 (
    kappa_6 D^gamma e_3 + (p_3/(beta_3 q_3)) D^gamma sig(e_3)^(p_3/q_3-1)
    + eta_5 sat(S_3/phi_3) + eta_6 S_3) ]`` with ``d3_hat = -(T_r_hat + f_r Omega)/J``
    from a load-torque estimate input; then ``i_qr,ref`` from eq. 6-17 (sign
    corrected: ``i_qr,ref = -omega_s L_s T_em,ref / (N_P L_m V_s)``) and
    ``i_dr,ref = V_s/(omega_s L_m)`` (Q_s = 0, eq. 6-18).

Fractional operators: Grünwald-Letnikov with a short memory of ``memory``
samples (ring buffer), ``D^a x(t_k) = dt^-a sum_j w_j x_{k-j}``,
``w_0 = 1, w_j = w_{j-1} (1 - (a+1)/j)``.
"""
from __future__ import annotations

import math
from typing import Any, Dict, Mapping, Optional

import numpy as np
from numba import njit

from windftc_interfaces.component import Component
from windftc_interfaces.contract import layout
from windftc_interfaces.schema import Param, ParamSchema
from windftc_plant.dfig import (CHANNELS as PLANT_CHANNELS, K_LM, K_LR, K_LS, K_NP, K_RR,
                                K_SIG, K_VS, K_WS, K_J, K_FR, N_CONST, O_OMEGA, derive)
from windftc_plant.dfig import SCHEMA as DFIG_SCHEMA

CHANNELS = {
    **PLANT_CHANNELS,
    **{k: layout(k) for k in ("dfig_sensors", "dfig_current_ref", "dfig_speed_ref", "dfig_current_est")},
}


def gl_weights(alpha: float, n: int) -> np.ndarray:
    """G-L weights ``w_0..w_{n-1}`` of order ``alpha``."""
    w = np.empty(n)
    w[0] = 1.0
    for j in range(1, n):
        w[j] = w[j - 1] * (1.0 - (alpha + 1.0) / j)
    return w


@njit(cache=True)
def gl_eval(hist, row, w, pos, count):
    """``sum_j w_j x_{k-j}`` over the ring buffer row (``pos``: newest, ``count`` filled)."""
    n = hist.shape[1]
    acc = 0.0
    m = count if count < n else n
    for j in range(m):
        i = pos - j
        if i < 0:
            i += n
        acc += w[j] * hist[row, i]
    return acc


@njit(cache=True)
def sig(x, r):
    """``|x|^r sgn(x)``."""
    if x > 0.0:
        return x ** r
    if x < 0.0:
        return -((-x) ** r)
    return 0.0


@njit(cache=True)
def sat(s, phi):
    """``sgn(s)`` for ``phi = 0``, else ``clip(s/phi, -1, 1)``."""
    if phi <= 0.0:
        if s > 0.0:
            return 1.0
        if s < 0.0:
            return -1.0
        return 0.0
    x = s / phi
    return 1.0 if x > 1.0 else (-1.0 if x < -1.0 else x)


def _g(name, default, unit, doc, low=0.0, high=math.inf, **kw):
    return Param(name, default, unit, doc, low=low, high=high, **kw)


# ================================================================ current loop
CURRENT_SCHEMA = ParamSchema([
    _g("kappa_a", 1.0, "1", "kappa_1 = kappa_3, surface weight of e (eq. 6-19)", low=1e-6),
    _g("kappa_b", 0.3, "1/s^(1-gamma)", "kappa_2 = kappa_4, weight of D^(gamma-1) e (eq. 6-19)",
       tune=(0.0, 1.5), tune_why="D^gamma e acts as a gain kappa_b dt^-gamma per sample: kappa_b = 5 "
                                 "destabilises at 5 kHz, ~1.5 is the edge (docs/ch6.md)"),
    _g("gamma", 0.9, "1", "R-L/G-L order gamma (eq. 6-19)", low=0.01, high=0.99, live=False,
       read_only_reason="G-L weights are computed at construction"),
    _g("p", 5.0, "1", "terminal exponent numerator p (odd), 1 < p/q < 2", low=1.0),
    _g("q", 3.0, "1", "terminal exponent denominator q (odd)", low=1.0),
    _g("inv_beta", 1e-5, "A^(1-p/q) s^gamma", "1/beta_1 = 1/beta_2 (0: no terminal term)",
       tune=(0.0, 1.0e-4), tune_why="terminal term; 10x the hand value already saturates u_max at "
                                    "the 650 A steps"),
    _g("eta_a", 2.0e4, "A/s", "eta_1 = eta_3, switching gain (eq. 6-25)",
       tune=(0.0, 1.0e5), tune_why="switching gain; 1e5 A/s = 20 A of current per sample of switching"),
    _g("eta_b", 1000.0, "1/s", "eta_2 = eta_4, proportional reaching gain (eq. 6-25)",
       tune=(100.0, 3000.0), tune_why="reaching pole; 3000 1/s x 1.5 (d) x dt = 0.9 stays inside the "
                                      "discrete stability limit, 100 1/s = 10 ms pole"),
    _g("phi", 20.0, "A", "boundary layer of sat(S/phi) (0: pure sgn)",
       tune=(0.5, 100.0), tune_why="boundary layer 0.5-100 A (below 0.5 A it is the pure sgn of the FSMC)"),
    _g("dt", 2e-4, "s", "current-loop sample time (5 kHz)", low=1e-6, high=1e-2, live=False,
       read_only_reason="sets the G-L scaling"),
    _g("u_max", 1000.0, "V", "rotor voltage limit per axis", low=1.0),
    Param("memory", 500, "1", "G-L short memory [samples]", kind="int", low=2, high=100000,
          live=False, read_only_reason="buffer size"),
    _g("ff_ref", 0.0, "1", "1: feed forward dx_ref/dt (backward difference), 0: off",
       low=0.0, high=1.0),
], name="dfig_current_controller")
CP = {n: i for i, n in enumerate(CURRENT_SCHEMA.numeric)}
(Q_KA, Q_KB, Q_GAM, Q_P, Q_Q, Q_IB, Q_EA, Q_EB, Q_PHI, Q_DT, Q_UMAX, Q_MEM, Q_FF) = range(13)

#: FSMC baseline preset (Li et al. 2020 form: no terminal term, pure sign).
FSMC_PRESET = {"kappa_a": 1.0, "kappa_b": 0.3, "gamma": 0.9, "inv_beta": 0.0,
               "eta_a": 5.0e3, "eta_b": 1000.0, "phi": 0.0}

# state: [count, pos, iref_prev_d, iref_prev_q, S1, S2]
CS_COUNT, CS_POS, CS_RD, CS_RQ, CS_S1, CS_S2 = range(6)


@njit(cache=True)
def current_output(t, state, params, mach, wtab, hist, ref, cur, sensors, vout):
    """One current-loop step: ``ref=[i_dr_ref, i_qr_ref,..]``, ``cur=[i_dr, i_qr,..]`` (validated).

    Writes ``vout = [v_dr, v_qr, S_1, S_2]``.  ``mach``: DFIG constants
    (:func:`windftc_plant.dfig.derive` of the nominal machine), ``wtab``:
    G-L weights of orders ``gamma-1`` (row 0) and ``gamma`` (row 1),
    ``hist``: ring buffers of ``e, |e|^(p/q), sig(e)^(p/q-1)`` per axis.
    """
    dt = params[Q_DT]
    gam = params[Q_GAM]
    r = params[Q_P] / params[Q_Q]
    ka = params[Q_KA]
    kb = params[Q_KB]
    ib = params[Q_IB]
    slr = mach[K_SIG] * mach[K_LR]
    ws = mach[K_WS]
    s = (ws - mach[K_NP] * sensors[O_OMEGA]) / ws
    x1 = cur[0]
    x2 = cur[1]
    f1 = -mach[K_RR] / slr * x1 + s * ws * x2
    f2 = -mach[K_RR] / slr * x2 - s * ws * x1 - s * mach[K_LM] * mach[K_VS] / (slr * mach[K_LS])
    count = int(state[CS_COUNT])
    n = hist.shape[1]
    pos = (int(state[CS_POS]) + 1) % n
    count += 1
    state[CS_POS] = pos
    state[CS_COUNT] = count
    sc0 = dt ** (1.0 - gam)       # dt^-(gamma-1)
    sc1 = dt ** (-gam)
    ff = params[Q_FF]
    for ax in range(2):
        e = (x1 - ref[0]) if ax == 0 else (x2 - ref[1])
        hist[3 * ax, pos] = e
        hist[3 * ax + 1, pos] = abs(e) ** r
        hist[3 * ax + 2, pos] = sig(e, r - 1.0)
        i_e = sc0 * gl_eval(hist, 3 * ax, wtab[0], pos, count)
        d_e = sc1 * gl_eval(hist, 3 * ax, wtab[1], pos, count)
        d_a = sc1 * gl_eval(hist, 3 * ax + 1, wtab[1], pos, count)
        d_b = sc1 * gl_eval(hist, 3 * ax + 2, wtab[1], pos, count)
        S = ka * e + kb * i_e + ib * d_a
        rprev = state[CS_RD + ax]
        dref = 0.0
        if count > 1 and ff > 0.0:
            dref = ff * (ref[ax] - rprev) / dt
        state[CS_RD + ax] = ref[ax]
        f = f1 if ax == 0 else f2
        v = slr * (-f + dref - (kb * d_e + r * ib * d_b + params[Q_EA] * sat(S, params[Q_PHI])
                                + params[Q_EB] * S) / ka)
        um = params[Q_UMAX]
        if v > um:
            v = um
        elif v < -um:
            v = -um
        vout[ax] = v
        state[CS_S1 + ax] = S
        vout[2 + ax] = S


def _machine(dfig_params: Optional[np.ndarray]) -> np.ndarray:
    if dfig_params is None:
        dfig_params = DFIG_SCHEMA.pack(DFIG_SCHEMA.to_si(DFIG_SCHEMA.defaults()))
    k = np.zeros(N_CONST)
    derive(np.asarray(dfig_params, dtype=np.float64), k)
    return k


class CurrentController(Component):
    """FTSMC (default) or FSMC (``kind='fsmc'``) rotor-current controller.

    ``arrays() = (state, params, mach, wtab, hist)``; ``dfig_params``: the
    packed :data:`windftc_plant.dfig.SCHEMA` vector of the *nominal* machine
    the controller believes in (``d_f, d_h`` are ignored).
    """

    NAME = "dfig_current_controller"
    INPUTS = ("dfig_current_ref", "dfig_current_est", "dfig_sensors")
    OUTPUTS = ("dfig_rotor_voltage",)
    SCHEMA = CURRENT_SCHEMA
    output_kernel = staticmethod(current_output)

    def __init__(self, dfig_params: Optional[np.ndarray] = None, kind: str = "ftsmc",
                 **overrides: Any):
        if kind not in ("ftsmc", "fsmc"):
            raise ValueError(f"kind must be 'ftsmc' or 'fsmc', got {kind!r}")
        self.kind = kind
        layer = dict(FSMC_PRESET) if kind == "fsmc" else {}
        vals = CURRENT_SCHEMA.resolve(layer, overrides, prefix=self.NAME)
        self._params = CURRENT_SCHEMA.pack(CURRENT_SCHEMA.to_si(vals))
        self._mach = _machine(dfig_params)
        L = int(vals["memory"])
        g = float(vals["gamma"])
        self._wtab = np.vstack([gl_weights(g - 1.0, L), gl_weights(g, L)])
        self._hist = np.zeros((6, L))
        self._state = np.zeros(6)
        self.reset()

    def arrays(self):
        return (self._state, self._params, self._mach, self._wtab, self._hist)

    def reset(self) -> None:
        self._state[:] = 0.0
        self._state[CS_POS] = -1.0
        self._hist[:] = 0.0


# ================================================================ speed loop
SPEED_SCHEMA = ParamSchema([
    _g("kappa_5", 1.0, "1", "surface weight of e_3 (eq. 6-35)", low=1e-6),
    _g("kappa_6", 0.2, "1/s^(1-gamma)", "weight of D^(gamma-1) e_3 (eq. 6-35)",
       tune=(0.0, 1.0), tune_why="same dt^-gamma argument at 100 Hz (kappa_6 dt^-gamma = 63 kappa_6 1/s)"),
    _g("gamma", 0.9, "1", "fractional order (eq. 6-35)", low=0.01, high=0.99, live=False,
       read_only_reason="G-L weights are computed at construction"),
    _g("p", 5.0, "1", "p_3 (odd)", low=1.0),
    _g("q", 3.0, "1", "q_3 (odd)", low=1.0),
    _g("inv_beta", 0.01, "(rad/s)^(1-p/q) s^gamma", "1/beta_3 (0: no terminal term)",
       tune=(0.0, 0.1), tune_why="terminal term, 10x the hand value"),
    _g("eta_5", 0.5, "rad/s^2", "switching gain of T_em,sw",
       tune=(0.0, 5.0), tune_why="switching gain, 10x the hand value (0.05 rad/s per speed sample)"),
    _g("eta_6", 10.0, "1/s", "proportional reaching gain of T_em,sw",
       tune=(1.0, 40.0), tune_why="speed pole 1-40 1/s (x dt = 0.4 at 100 Hz; the mechanics are seconds)"),
    _g("phi", 0.05, "rad/s", "boundary layer of sat(S_3/phi) (0: pure sgn)",
       tune=(0.005, 0.5), tune_why="boundary layer 0.005-0.5 rad/s (hand 0.05)"),
    _g("dt", 0.01, "s", "speed-loop sample time (100 Hz)", low=1e-5, high=0.1, live=False,
       read_only_reason="sets the G-L scaling"),
    _g("t_max", 12000.0, "N*m", "|T_em,ref| limit", low=1.0),
    Param("memory", 200, "1", "G-L short memory [samples]", kind="int", low=2, high=100000,
          live=False, read_only_reason="buffer size"),
], name="dfig_speed_controller")
(W_K5, W_K6, W_GAM, W_P, W_Q, W_IB, W_E5, W_E6, W_PHI, W_DT, W_TMAX, W_MEM) = range(12)
SS_COUNT, SS_POS, SS_RPREV, SS_S3 = range(4)


@njit(cache=True)
def speed_output(t, state, params, mach, wtab, hist, sref, sensors, out):
    """``sref = [Omega_ref, T_r_hat]`` -> ``out = [i_dr_ref, i_qr_ref, T_em_ref, S_3]``."""
    dt = params[W_DT]
    gam = params[W_GAM]
    r = params[W_P] / params[W_Q]
    om = sensors[O_OMEGA]
    e = om - sref[0]
    n = hist.shape[1]
    pos = (int(state[SS_POS]) + 1) % n
    count = int(state[SS_COUNT]) + 1
    state[SS_POS] = pos
    state[SS_COUNT] = count
    hist[0, pos] = e
    hist[1, pos] = abs(e) ** r
    hist[2, pos] = sig(e, r - 1.0)
    i_e = dt ** (1.0 - gam) * gl_eval(hist, 0, wtab[0], pos, count)
    d_e = dt ** (-gam) * gl_eval(hist, 0, wtab[1], pos, count)
    d_a = dt ** (-gam) * gl_eval(hist, 1, wtab[1], pos, count)
    d_b = dt ** (-gam) * gl_eval(hist, 2, wtab[1], pos, count)
    k5 = params[W_K5]
    k6 = params[W_K6]
    ib = params[W_IB]
    S = k5 * e + k6 * i_e + ib * d_a
    dref = (sref[0] - state[SS_RPREV]) / dt if count > 1 else 0.0
    state[SS_RPREV] = sref[0]
    J = mach[K_J]
    d3 = -(sref[1] + mach[K_FR] * om) / J
    tem = J * (-d3 + dref - (k6 * d_e + r * ib * d_b + params[W_E5] * sat(S, params[W_PHI])
                             + params[W_E6] * S) / k5)
    tm = params[W_TMAX]
    tem = tm if tem > tm else (-tm if tem < -tm else tem)
    ws = mach[K_WS]
    out[0] = mach[K_VS] / (ws * mach[K_LM])
    out[1] = -ws * mach[K_LS] * tem / (mach[K_NP] * mach[K_LM] * mach[K_VS])
    out[2] = tem
    out[3] = S
    state[SS_S3] = S


class SpeedController(Component):
    """FTSMC speed controller (eqs. 6-35..6-37): ``arrays() = (state, params, mach, wtab, hist)``."""

    NAME = "dfig_speed_controller"
    INPUTS = ("dfig_speed_ref", "dfig_sensors")
    OUTPUTS = ("dfig_current_ref",)
    SCHEMA = SPEED_SCHEMA
    output_kernel = staticmethod(speed_output)

    def __init__(self, dfig_params: Optional[np.ndarray] = None, **overrides: Any):
        vals = SPEED_SCHEMA.resolve(overrides, prefix=self.NAME)
        self._params = SPEED_SCHEMA.pack(SPEED_SCHEMA.to_si(vals))
        self._mach = _machine(dfig_params)
        L = int(vals["memory"])
        g = float(vals["gamma"])
        self._wtab = np.vstack([gl_weights(g - 1.0, L), gl_weights(g, L)])
        self._hist = np.zeros((3, L))
        self._state = np.zeros(4)
        self.reset()

    def arrays(self):
        return (self._state, self._params, self._mach, self._wtab, self._hist)

    def reset(self) -> None:
        self._state[:] = 0.0
        self._state[SS_POS] = -1.0
        self._hist[:] = 0.0


__all__ = ["CurrentController", "SpeedController", "CURRENT_SCHEMA", "SPEED_SCHEMA",
           "FSMC_PRESET", "current_output", "speed_output", "gl_weights", "gl_eval", "CHANNELS"]
