"""Region-II rotor-speed tracking of thesis chapter 5: SMC, SOFTSMC, FNTSMC (compiled core).

Objective (seed l.2412-2616): ``e = w_r,opt - w_r -> 0`` with
``w_r,opt = lambda_opt v / R`` (eq. ``ENERGIES__8_``) at ``beta = 0``, on the
one-mass model of eq. ``ENERGIES__6_``::

    J_t dw_r/dt = T_a - D_t w_r - N_GB T_G      (T_G on the high-speed shaft)

Shared prelude (every law, :func:`_prelude`)
    * the reference is built from a 2nd-order critically damped prefilter of
      the wind speed fed to the controller (``w_v`` rad/s): ``v_f``, its
      derivatives are the filter states, so ``w_ref``, ``dw_ref``, ``ddw_ref``
      are exact and smooth.  A 1000 s turbulent profile cannot be followed
      faster than the rotor can accelerate with T_G = 0 (~0.09 rad/s^2 here);
      the prefilter keeps the demanded reference physically reachable;
    * ``T_a`` is computed from the Cp model with the controller's wind speed
      (true wind, or :mod:`windftc_control.wind_estimator`), ``dT_a/dt`` by a
      backward difference;
    * ``dw_r/dt`` from the one-mass model with the *measured* generator torque,
      so ``de/dt = dw_ref - dw_r`` is noise-free and sees the actuator fault.

Laws (``u`` = generator torque reference ``T_G,ref``, clipped to the limits)

SMC (after Merida et al. 2014, first-order SMC on ``s = e``)::

    T_G,ref = (T_a - D_t w_r - J_t (dw_ref + k sat(s / Phi))) / N_GB
    => ds/dt = -k sat(s / Phi)

SOFTSMC (after Abolvafaei & Ganjefar 2019: fast terminal surface, the
switching acting on dT_G/dt, i.e. second order in the torque)::

    sigma = de + c1 e + c2 sig(e)^r,                0 < r < 1
    dsigma/dt := -k1 sigma - k2 sig(sigma)^rho,     0 < rho < 1
    dT_G,ref/dt = J_t/N (dsigma/dt - c1 de - c2 r (|e| + eps)^(r-1) de
                         - ddw_ref + (dT_a - D_t dw_r)/J_t)

FNTSMC (eqs. ``ENERGIES__C1_``, ``ENERGIES__C4_``..``ENERGIES__C6_``)::

    S = phi e + D^(gamma-1) e + sig(e)^(l/h)/alpha1 + sig(de)^(p/q)/alpha2
    K = G sat(S/Phi) + psi S,   G = D^(gamma-1) F_s,  dG/dt = kappa |S|
    dT_G,ref/dt = J_t/N ( -(alpha2 q/p) (|de| + eps)^(1-p/q)
                          (D^gamma e + (phi + l/(alpha1 h) |e|^(l/h-1)) de + K)
                          - ddw_ref + (dT_a - D_t dw_r)/J_t )

  ``D^(gamma-1) e`` and ``D^gamma e`` are Riemann-Liouville derivatives
  (lower terminal at the controller's first sample) computed as the
  short-memory Grunwald-Letnikov convolution with the weights of
  :func:`windftc_control.fractional.gl_weights` (G-L with zero pre-history is
  the R-L derivative); the window is ``memory`` seconds.  Because ``D^gamma F_s
  = kappa |S|`` (Remark 5-3), ``D^(gamma-1) F_s`` is the integral of
  ``kappa |S|``: an adaptive switching gain ``G`` (frozen inside the boundary
  layer ``|S| < Phi`` and capped at ``G_max``).

  Seed errata fixed here (docs/ch5.md): eq. ``ENERGIES__C5_`` multiplies the
  switching term by ``de^(2-p/q)``; cancelling the ``(p/(alpha2 q))
  de^(p/q-1)`` factor of ``dS/dt`` (so that ``dS/dt = -K``, which the proof
  eq. ``ENERGIES__C10_`` uses) requires ``de^(1-p/q)``, as the equivalent part
  ``ENERGIES__C4_`` has.  C5 (minus) and C6 (plus) disagree on the sign: the
  minus sign is the one for which ``dV/dt <= -psi S^2``.  The negative
  power ``|de|^(1-p/q)`` is singular at ``de = 0``; it is regularised with
  ``eps``.  With odd l, h, p, q, ``e^(l/h-1)`` and ``de^(1-p/q)`` have even
  numerators (absolute values) and ``e^(l/h)``, ``de^(p/q)`` odd ones
  (sign-preserving powers ``sig``).

Arrays (component protocol)
    ``state``: ``[init, v_f, dv_f, T_ref, T_a_prev, G, n, pos, <ring of e (L+1)>]``
    ``params``: ``MODEL_SCHEMA`` then the law's gain schema (packed, SI)
    tables (FNTSMC only): ``w1`` (G-L weights of order gamma-1), ``w2`` (gamma)
    ``meas = [w, T_G,meas, v, beta]`` -> ``out`` (:data:`OUTPUT_CHANNELS`); ``w`` is the
    speed the law tracks with: on the two-mass CART feed the low-speed-equivalent
    generator speed ``w_g / N_GB`` (collocated with the torque; rotor-speed
    feedback destabilises the lightly damped shaft mode, docs/ch5.md)
    ``[T_G,ref, e, s, w_ref, dw_ref, T_a_hat]`` (``s`` = e, sigma or S).
"""
from __future__ import annotations

import math
from typing import Any, Mapping, Optional, Tuple

import numpy as np
from numba import njit

from windftc_interfaces.component import Component
from windftc_interfaces.schema import Param, ParamSchema
from windftc_plant.aero import rotor_torque, torque_constant

from .fractional import gl_weights

DT = 0.01

MODEL_SCHEMA = ParamSchema([
    Param("J_t", 389094.67, "kg*m^2", "J_t = J_R + N^2 J_G, eq. ENERGIES__6_", low=1.0, live=False),
    Param("D_t", 399.99, "N*m*s/rad", "D_t = D_R + N^2 D_G, eq. ENERGIES__6_", low=0.0, live=False),
    Param("N_gb", 43.165, "1", "gearbox ratio N_GB", low=1.0, live=False),
    Param("radius", 21.65, "m", "rotor radius R", low=0.1, live=False),
    Param("air_density", 1.308, "kg/m^3", "air density rho", low=0.1, live=False),
    Param("lambda_opt", 8.1001, "1", "optimal tip-speed ratio of the Cp fit at beta = 0 (eq. ENERGIES__8_)",
          low=1.0, high=20.0),
    Param("T_g_min", 0.0, "N*m", "lowest torque reference", low=-1e5, high=1e5),
    Param("T_g_max", 3500.0, "N*m", "highest torque reference", low=0.0, high=1e5),
    *[Param(f"C{i + 1}", v, "1", f"Cp fit C{i + 1}, eq. Equation_4_", live=False)
      for i, v in enumerate((0.5176, 116.0, 0.4, 5.0, 21.0, 0.0068, 0.08, 0.035))],
    Param("w_v", 0.5, "rad/s", "natural frequency of the wind prefilter of the reference", low=0.01,
          high=50.0),
    Param("dt", DT, "s", "controller sample time", low=1e-4, high=1.0, live=False),
], name="region2_model")
(M_JT, M_DTOT, M_N, M_R, M_RHO, M_LAM, M_TMIN, M_TMAX, M_C1) = (0, 1, 2, 3, 4, 5, 6, 7, 8)
M_WV, M_TS = 16, 17
NM = len(MODEL_SCHEMA)
assert MODEL_SCHEMA.index("w_v") == M_WV and MODEL_SCHEMA.index("dt") == M_TS

#: Why the DWPFA search ranges (``tune=``) are narrower than the accepted ranges (docs/ch5.md).
_W_GAIN = ("about 0.1x-10x the default: wider gains give no better J on thesis_ch5 and go unstable "
           "on the EKF wind estimate (docs/ch5.md, DWPFA tuning)")
_W_PHI = ("boundary layer of a few mrad/s up to 0.1 rad/s: thinner, sat() is a sgn that chatters at "
          "100 Hz; wider, the law's error exceeds the 0.015 rad/s bound the objective caps")

SMC_SCHEMA = MODEL_SCHEMA + ParamSchema([
    Param("k", 0.3, "rad/s^2", "switching gain k of ds/dt = -k sat(s/Phi)", low=0.0, high=100.0,
          tune=(0.01, 5.0), tune_why=_W_GAIN),
    Param("Phi", 0.02, "rad/s", "boundary layer of sat(s/Phi)", low=1e-6, high=10.0,
          tune=(0.002, 0.1), tune_why=_W_PHI),
], name="smc")

SOFTSMC_SCHEMA = MODEL_SCHEMA + ParamSchema([
    Param("c1", 1.0, "1/s", "linear surface gain c1", low=0.0, high=100.0, tune=(0.05, 5.0),
          tune_why=_W_GAIN),
    Param("c2", 0.5, "rad^(1-r)/s^(1-r)", "terminal surface gain c2", low=0.0, high=100.0,
          tune=(0.0, 2.0), tune_why=_W_GAIN),
    Param("r", 0.6, "1", "terminal exponent r of sig(e)^r", low=0.01, high=0.99),
    Param("k1", 3.0, "1/s", "linear reaching gain k1", low=0.0, high=1000.0, tune=(0.2, 10.0),
          tune_why=_W_GAIN),
    Param("k2", 0.5, "1", "terminal reaching gain k2", low=0.0, high=1000.0, tune=(0.0, 2.0),
          tune_why=_W_GAIN),
    Param("rho", 0.5, "1", "reaching exponent rho", low=0.01, high=0.99),
    Param("eps", 1e-3, "rad/s", "regularisation of abs(e)^(r-1)", low=1e-9, high=1.0),
], name="softsmc")

FNTSMC_SCHEMA = MODEL_SCHEMA + ParamSchema([
    Param("phi", 1.0, "1", "surface gain phi of eq. ENERGIES__C1_", low=1e-6, high=100.0,
          tune=(0.1, 5.0), tune_why=_W_GAIN),
    Param("gamma", 1.2, "1", "R-L order gamma in (1, 2)", low=1.01, high=1.99, live=False,
          read_only_reason="sets the G-L weight tables"),
    Param("alpha1", 1.0, "1", "alpha1 of e^(l/h)/alpha1", low=1e-6, high=1e6),
    Param("alpha2", 2.0, "1", "alpha2 of de^(p/q)/alpha2", low=1e-6, high=1e6, tune=(0.2, 10.0),
          tune_why=_W_GAIN),
    Param("l", 7.0, "1", "odd integer l", low=1.0, high=99.0, live=False,
          read_only_reason="validated at construction (odd integers)"),
    Param("h", 5.0, "1", "odd integer h (1 < l/h < 2)", low=1.0, high=99.0, live=False,
          read_only_reason="validated at construction (odd integers)"),
    Param("p", 9.0, "1", "odd integer p", low=1.0, high=99.0, live=False,
          read_only_reason="validated at construction (odd integers)"),
    Param("q", 7.0, "1", "odd integer q (1 < p/q < l/h)", low=1.0, high=99.0, live=False,
          read_only_reason="validated at construction (odd integers)"),
    Param("psi", 1.0, "1/s", "proportional reaching gain psi, eq. ENERGIES__C5_", low=0.0, high=1000.0,
          tune=(0.05, 5.0), tune_why=_W_GAIN),
    Param("kappa", 1.0, "1/s", "adaptation rate kappa of D^gamma F_s = kappa abs(S)", low=0.0, high=1000.0,
          tune=(0.0, 5.0), tune_why=_W_GAIN),
    Param("G0", 0.01, "1/s", "initial D^(gamma-1) F_s", low=0.0, high=1000.0),
    Param("G_max", 1.0, "1/s", "cap of D^(gamma-1) F_s", low=0.0, high=1e4, tune=(0.01, 3.0),
          tune_why=_W_GAIN),
    Param("Phi", 0.02, "rad/s", "boundary layer of sat(S/Phi) replacing sgn(S)", low=1e-9, high=10.0,
          tune=(0.005, 0.1), tune_why=_W_PHI),
    Param("eps", 0.05, "rad/s^2", "regularisation of abs(de)^(1-p/q)", low=1e-9, high=1.0),
    Param("memory", 2.0, "s", "short-memory window of the G-L/R-L convolution", low=0.01, high=100.0,
          live=False, read_only_reason="sets the G-L weight tables"),
    Param("prehistory", 0.0, "1", "0: zero pre-history (R-L, lower terminal at the first sample); "
          "1: the first error held over the whole memory (bumpless start)", low=0.0, high=1.0),
], name="fntsmc")

#: State layout (all laws share the head; the ring is FNTSMC's).
H_INIT, H_VF, H_VFD, H_TREF, H_TAP, H_G, H_N, H_POS = range(8)
H_LEN = 8
OUTPUT_CHANNELS = ("T_g_ref", "e", "s", "omega_ref", "omega_ref_dot", "T_a_hat")
MEAS_CHANNELS = ("omega_r", "T_g", "v_w", "beta")
O_T, O_E, O_S, O_WREF, O_WREFD, O_TA = range(6)


@njit(cache=True)
def sig(x, a):
    """Sign-preserving power ``|x|^a sgn(x)``."""
    if x > 0.0:
        return x ** a
    if x < 0.0:
        return -((-x) ** a)
    return 0.0


@njit(cache=True)
def sat(x):
    return -1.0 if x < -1.0 else (1.0 if x > 1.0 else x)


@njit(cache=True)
def _clip(u, params):
    lo, hi = params[M_TMIN], params[M_TMAX]
    return lo if u < lo else (hi if u > hi else u)


@njit(cache=True)
def model_torque(omega_r, v, beta, params):
    """``T_a`` of the controller's Cp model (reuses :func:`aero.rotor_torque`)."""
    c = params[M_C1:M_C1 + 8]
    k = torque_constant(params[M_RHO], params[M_R])
    return rotor_torque(omega_r, v, beta, beta, beta, params[M_R], k, c)[0]


@njit(cache=True)
def _prelude(state, params, meas, out):
    """Reference, T_a, derivatives; returns ``(e, de, ddw_ref, ta, dta, dwr)``."""
    wr, tgm, v, beta = meas[0], meas[1], meas[2], meas[3]
    dt = params[M_TS]
    ta = model_torque(wr, v, beta, params)
    if state[H_INIT] == 0.0:
        state[H_INIT] = 1.0
        state[H_VF] = v
        state[H_VFD] = 0.0
        state[H_TAP] = ta
        state[H_TREF] = _clip(tgm, params)  # bumpless start from the measured torque
    lam_r = params[M_LAM] / params[M_R]
    w = params[M_WV]
    vf, vfd = state[H_VF], state[H_VFD]
    acc = w * w * (v - vf) - 2.0 * w * vfd
    wref = lam_r * vf
    dwref = lam_r * vfd
    ddwref = lam_r * acc
    state[H_VFD] = vfd + dt * acc
    state[H_VF] = vf + dt * state[H_VFD]
    dta = (ta - state[H_TAP]) / dt
    state[H_TAP] = ta
    dwr = (ta - params[M_DTOT] * wr - params[M_N] * tgm) / params[M_JT]
    e = wref - wr
    de = dwref - dwr
    out[O_E] = e
    out[O_WREF] = wref
    out[O_WREFD] = dwref
    out[O_TA] = ta
    return e, de, ddwref, ta, dta, dwr


@njit(cache=True)
def _integrate(state, params, tdot, out):
    """``T_ref += dt dT/dt`` clipped to the limits (clamping = anti-windup)."""
    u = _clip(state[H_TREF] + params[M_TS] * tdot, params)
    state[H_TREF] = u
    out[O_T] = u


@njit(cache=True)
def smc_output(t, state, params, meas, out):
    """Conventional SMC (module docstring); gains at ``params[NM:]``: k, Phi."""
    e, de, ddw, ta, dta, dwr = _prelude(state, params, meas, out)
    k, phi = params[NM], params[NM + 1]
    wr = meas[0]
    dwref = out[O_WREFD]
    u = (ta - params[M_DTOT] * wr - params[M_JT] * (dwref + k * sat(e / phi))) / params[M_N]
    u = _clip(u, params)
    state[H_TREF] = u
    out[O_T] = u
    out[O_S] = e


@njit(cache=True)
def softsmc_output(t, state, params, meas, out):
    """Second-order fast terminal SMC (module docstring); gains c1, c2, r, k1, k2, rho, eps."""
    e, de, ddw, ta, dta, dwr = _prelude(state, params, meas, out)
    c1, c2, r, k1, k2, rho, eps = (params[NM], params[NM + 1], params[NM + 2], params[NM + 3],
                                   params[NM + 4], params[NM + 5], params[NM + 6])
    sigma = de + c1 * e + c2 * sig(e, r)
    sdot = -k1 * sigma - k2 * sig(sigma, rho)
    edd = sdot - c1 * de - c2 * r * (abs(e) + eps) ** (r - 1.0) * de
    jt = params[M_JT]
    tdot = jt / params[M_N] * (edd - ddw + (dta - params[M_DTOT] * dwr) / jt)
    _integrate(state, params, tdot, out)
    out[O_S] = sigma


# FNTSMC gain offsets
F_PHI, F_GAMMA, F_A1, F_A2, F_L, F_H, F_P, F_Q, F_PSI, F_KAPPA, F_G0, F_GMAX, F_BL, F_EPS, F_MEM, F_PRE = \
    [NM + i for i in range(16)]


@njit(cache=True)
def _gl_push_eval(state, w1, w2, x):
    """Push ``x`` into the ring (L+1 newest samples) and return both convolutions."""
    m = w1.shape[0]
    pos = int(state[H_POS]) - 1
    if pos < 0:
        pos += m
    state[H_H0 + pos] = x
    state[H_POS] = pos
    state[H_N] += 1.0
    n = int(state[H_N])
    kmax = m if n > m else n  # zero pre-history: R-L with lower terminal at the first sample
    a1 = 0.0
    a2 = 0.0
    j = pos
    for k in range(kmax):
        xv = state[H_H0 + j]
        a1 += w1[k] * xv
        a2 += w2[k] * xv
        j += 1
        if j == m:
            j = 0
    return a1, a2


H_H0 = H_LEN


@njit(cache=True)
def fntsmc_output(t, state, params, w1, w2, meas, out):
    """Proposed FNTSMC, eqs. ``ENERGIES__C1_``, ``C4_``-``C6_`` (module docstring)."""
    e, de, ddw, ta, dta, dwr = _prelude(state, params, meas, out)
    dt = params[M_TS]
    gam = params[F_GAMMA]
    if state[H_N] == 0.0 and params[F_PRE] != 0.0:  # constant pre-history: no start kick
        m = w1.shape[0]
        for k in range(m):
            state[H_H0 + k] = e
        state[H_N] = m - 1.0
    c1, c2 = _gl_push_eval(state, w1, w2, e)
    d1 = dt ** (1.0 - gam) * c1  # D^(gamma-1) e
    d2 = dt ** (-gam) * c2       # D^gamma e
    phi, a1, a2 = params[F_PHI], params[F_A1], params[F_A2]
    lh = params[F_L] / params[F_H]
    pq = params[F_P] / params[F_Q]
    s = phi * e + d1 + sig(e, lh) / a1 + sig(de, pq) / a2
    if state[H_INIT] == 1.0:  # first sample: the adaptive gain starts at G0
        state[H_G] = params[F_G0]
        state[H_INIT] = 2.0
    g = state[H_G]
    bl = params[F_BL]
    kk = g * sat(s / bl) + params[F_PSI] * s
    fac = (a2 / pq) * (abs(de) + params[F_EPS]) ** (1.0 - pq)
    edd = -fac * (d2 + (phi + lh / a1 * abs(e) ** (lh - 1.0)) * de + kk)
    jt = params[M_JT]
    tdot = jt / params[M_N] * (edd - ddw + (dta - params[M_DTOT] * dwr) / jt)
    _integrate(state, params, tdot, out)
    out[O_S] = s
    if abs(s) > bl:  # D^gamma F_s = kappa |S|  =>  d/dt D^(gamma-1) F_s = kappa |S|
        g += dt * params[F_KAPPA] * abs(s)
        gmax = params[F_GMAX]
        state[H_G] = g if g < gmax else gmax


# ---------------------------------------------------------------- components
def model_values(turbine=None, **kw: Any) -> dict:
    """MODEL_SCHEMA values (SI) from a :class:`windftc_plant.cart.CartTurbine` (or defaults)."""
    vals = {k: p.default for k, p in MODEL_SCHEMA.items()}
    if turbine is not None:
        tv = turbine.values
        vals.update(J_t=turbine.J_t, D_t=turbine.D_t, N_gb=tv["N_gb"], radius=tv["radius"],
                    air_density=tv["air_density"], lambda_opt=turbine.lambda_opt,
                    T_g_min=tv["T_g_min"], T_g_max=tv["T_g_max"],
                    **{f"C{i + 1}": tv[f"C{i + 1}"] for i in range(8)})
    vals.update(kw)
    return vals


class _Region2Law(Component):
    """Common wrapper: ``step(t, meas)`` -> ``(out,)``; ``reset()``."""

    OUTPUT_SIZES = (len(OUTPUT_CHANNELS),)

    NAME = "torque_controller"
    SCHEMA: ParamSchema = SMC_SCHEMA

    def __init__(self, turbine=None, **overrides: Any):
        model = {k: v for k, v in overrides.items() if k in MODEL_SCHEMA}
        gains = {k: v for k, v in overrides.items() if k not in MODEL_SCHEMA}
        base = model_values(turbine, **model)
        values = self.SCHEMA.to_si(self.SCHEMA.resolve(base, gains, prefix=self.NAME))
        self.values = values
        self._params = self.SCHEMA.pack(values)
        self._state = np.zeros(self._state_len())
        self.reset()

    def _state_len(self) -> int:
        return H_LEN

    def arrays(self) -> Tuple[np.ndarray, ...]:
        return self._state, self._params

    def reset(self) -> None:
        self._state[:] = 0.0



class SMC(_Region2Law):
    """Conventional sliding mode control (Merida et al. 2014 form, module docstring)."""

    NAME = "smc"
    SCHEMA = SMC_SCHEMA
    output_kernel = staticmethod(smc_output)


class SOFTSMC(_Region2Law):
    """Second-order fast terminal SMC (Abolvafaei & Ganjefar 2019 form, module docstring)."""

    NAME = "softsmc"
    SCHEMA = SOFTSMC_SCHEMA
    output_kernel = staticmethod(softsmc_output)


class FNTSMC(_Region2Law):
    """Proposed fractional-order nonsingular terminal SMC (eqs. ENERGIES__C1_..C6_)."""

    NAME = "fntsmc"
    SCHEMA = FNTSMC_SCHEMA
    output_kernel = staticmethod(fntsmc_output)

    def __init__(self, turbine=None, **overrides: Any):
        super().__init__(turbine, **overrides)
        v = self.values
        for a, b in (("l", "h"), ("p", "q")):
            if int(v[a]) % 2 == 0 or int(v[b]) % 2 == 0 or v[a] != int(v[a]) or v[b] != int(v[b]):
                raise ValueError(f"fntsmc: {a}, {b} must be odd integers")
        lh, pq = v["l"] / v["h"], v["p"] / v["q"]
        if not (1.0 < pq < lh < 2.0):
            raise ValueError(f"fntsmc: need 1 < p/q < l/h < 2, got p/q={pq:g}, l/h={lh:g}")
        m = max(1, int(round(v["memory"] / v["dt"]))) + 1
        self.w1 = gl_weights(v["gamma"] - 1.0, m)
        self.w2 = gl_weights(v["gamma"], m)

    def _state_len(self) -> int:
        m = max(1, int(round(self.values["memory"] / self.values["dt"]))) + 1
        return H_LEN + m

    def arrays(self) -> Tuple[np.ndarray, ...]:
        return self._state, self._params, self.w1, self.w2


LAWS = {"smc": SMC, "softsmc": SOFTSMC, "fntsmc": FNTSMC}

__all__ = ["SMC", "SOFTSMC", "FNTSMC", "LAWS", "smc_output", "softsmc_output", "fntsmc_output",
           "MODEL_SCHEMA", "SMC_SCHEMA", "SOFTSMC_SCHEMA", "FNTSMC_SCHEMA", "OUTPUT_CHANNELS",
           "MEAS_CHANNELS", "model_values", "sig", "sat"]
