"""FOPID and extended-memory EM-FOPID laws (seed section 4.4, eqs. ``GrindEQ__4-20_``..``GrindEQ__4-25_``).

Three step-able laws, all with explicit sample time, output limits and
anti-windup, all ``reset()`` / ``step(error) -> output``:

* :class:`FOPID` -- positional ``u = Kp e + Ki D^-delta e + Kd D^mu e``
  (Podlubny's PI^delta D^mu; the "FOPID" rows of Tables 4-5 and 4-444).
* :class:`IncrementalFOPID` -- eq. ``GrindEQ__4-21_``/``GrindEQ__4-22_``:
  ``u(t) = u(t-1) + T (Kp e + Ki D^-delta e + Kd D^mu e)``.
* :class:`EMFOPID` -- eq. ``GrindEQ__4-23_`` with the G-L operator of
  eq. ``GrindEQ__4-20_`` truncated after ``Upsilon`` terms (eq. ``GrindEQ__4-25_``):
  ``T^-gamma sum_{k=0}^{Upsilon} w_k(gamma) u(t-kT) = Kp e + Ki D^-delta e + Kd D^mu e``.

Sample-time convention (Remark 4-11 sets ``T = 1``)
---------------------------------------------------
Time is measured in units of ``time_unit`` seconds (default 1 s): every G-L
operator uses ``T = dt / time_unit`` in eq. ``GrindEQ__4-20_``.  With the
default the gains are continuous-time SI gains (``Ki`` in s^-delta, ``Kd`` in
s^mu) and the laws are the same for any ``dt`` up to discretization error;
eq. ``GrindEQ__4-25_`` as printed is the special case ``T = 1`` (``dt = 1 s``,
or ``time_unit = dt``: the per-sample reading).  The ``Upsilon``-term
truncation of the ``u`` memory is defined in samples, so an EM-FOPID is
always tied to its sample time; the gains of Table 4-5 are taken to hold at
the benchmark's ``dt = 0.01 s`` with ``time_unit = 1 s`` (see
docs/seed-notes.md for the reasoning and the numbers).

Anti-windup
-----------
Conditional integration: when the unclamped output is beyond a limit and the
error drives it further out, a zero (instead of the error) enters the
fractional integrator's history for that sample.  The incremental laws also
store the *clamped* output in their memory, so they never wind beyond the
limits.  Outputs are always clamped to ``[u_min, u_max]``.

Compiled core
-------------
The arithmetic of every law is one numba function (:func:`fo_step` for the
positional and incremental forms, :func:`em_step` for eq. ``GrindEQ__4-25_``)
over float64 arrays: the law state ``[u, saturated]``, the operator tables /
ring buffers of :mod:`windftc_control.fractional` and, for the EM-FOPID, the
memory weights and the output memory.  The classes here and the pitch
controller component (:class:`windftc_control.pitch.PitchComponent`) call the
same functions.
"""
from __future__ import annotations

import math
from typing import Any, Dict, Mapping, Optional, Protocol

import numpy as np
from numba import njit

from windftc_interfaces.config import Field, validate

from .fractional import METHODS, OP_NONE, T_KIND, gl_weights, make_operator, none_tables, op_commit, \
    op_free, op_gain0
from .pitch_stage import (P_BETA_FINE, P_BETA_MAX, P_DELTA, P_DT, P_GAMMA, P_KD, P_KI, P_KP, P_MU,
                          P_OMEGA_NOM, P_TU_EM, P_TU_FOPID, ST_LAW, pitch_envelope, start_stage)
from .schemas import EM_FOPID_PARAMS, FOPID_PARAMS, law_fields
from .schemas import METHODS as _SCHEMA_METHODS

assert tuple(METHODS) == _SCHEMA_METHODS  # the schema's choices are the operator methods

__all__ = ["PitchLaw", "FOPID", "IncrementalFOPID", "EMFOPID", "make_fopid",
           "make_em_fopid", "make_incremental_fopid", "FOPID_SCHEMA", "EM_FOPID_SCHEMA",
           "DEFAULT_MEMORY", "DEFAULT_INTEGRAL_METHOD", "DEFAULT_DERIVATIVE_METHOD",
           "fo_gains", "fo_step", "em_step", "term_operators", "em_weights"]

#: Default short-memory window of the G-L operators inside the laws [s]
#: (accuracy against cost: docs/fractional.md).
DEFAULT_MEMORY = FOPID_PARAMS["memory"].default
#: Default operator of the fractional integral: Oustaloup keeps integral action
#: down to ``wb`` at O(2N+1) per step (a short-memory G-L integral forgets it).
DEFAULT_INTEGRAL_METHOD = FOPID_PARAMS["integral_method"].default
#: Default operator of the fractional derivative: short-memory G-L.
DEFAULT_DERIVATIVE_METHOD = FOPID_PARAMS["derivative_method"].default

#: Validation of the SI ``gains`` mapping of :func:`make_fopid` (from the one law schema;
#: kp/ki/kd are SI here, so their file-unit range does not apply).
FOPID_SCHEMA: Dict[str, Field] = law_fields("fopid", required=True, si=True)
#: Validation of the SI ``gains`` mapping of :func:`make_em_fopid`.
EM_FOPID_SCHEMA: Dict[str, Field] = law_fields("em_fopid", required=True, si=True)

#: Law modes of :func:`fo_step`.
POSITIONAL, INCREMENTAL = 0, 1


class PitchLaw(Protocol):
    """What the pitch loop needs from a control law."""

    def reset(self) -> None: ...

    def step(self, error: float) -> float: ...


# --------------------------------------------------------------------------- kernels
@njit(cache=True)
def fo_gains(ki, kd, delta, mu, time_unit):
    """Gains per ``time_unit`` -> SI: ``D_tau^a = tau^a D_s^a``."""
    return ki * time_unit ** (-delta), kd * time_unit ** mu


@njit(cache=True)
def fo_terms(e, kp, kd, itab, ist, dtab, dst):
    """``(p_d, i_free, i_gain)``: the law is ``p_d + Ki (i_free + i_gain * x)`` where ``x``
    is what enters the integrator (``e``, or 0 when clamped); advances the derivative."""
    pd = kp * e
    if int(dtab[T_KIND]) != OP_NONE:
        pd += kd * (op_gain0(dtab, dst) * e + op_free(dtab, dst))
        op_commit(dtab, dst, e)
    else:  # mu = 0: plain gain
        pd += kd * e
    if int(itab[T_KIND]) != OP_NONE:
        i_free = op_free(itab, ist)
        return pd, i_free, op_gain0(itab, ist)
    return pd, 0.0, 0.0


@njit(cache=True)
def fo_core(e, mode, base, g, kp, ki, kd, u_min, u_max, itab, ist, dtab, dst):
    """One sample of ``u = base + g (Kp e + Ki D^-delta e + Kd D^mu e)`` (``mode`` 0:
    positional, ``u = Kp e + ...``) with conditional integration; returns ``(u, saturated)``."""
    pd, i_free, i_gain = fo_terms(e, kp, kd, itab, ist, dtab, dst)
    if mode == POSITIONAL:
        u = pd + ki * (i_free + i_gain * e)
    else:
        u = base + g * (pd + ki * (i_free + i_gain * e))
    x = e
    if (u > u_max and ki * e > 0.0) or (u < u_min and ki * e < 0.0):
        x = 0.0  # conditional integration: do not push the integrator further out
        if mode == POSITIONAL:
            u = pd + ki * i_free
        else:
            u = base + g * (pd + ki * i_free)
    if int(itab[T_KIND]) != OP_NONE:
        op_commit(itab, ist, x)
    sat = not (u_min <= u <= u_max)
    return min(max(u, u_min), u_max), sat


@njit(cache=True)
def fo_step(e, mode, law, kp, ki, kd, g, u_min, u_max, itab, ist, dtab, dst):
    """FOPID (``mode`` 0) / incremental FOPID (1, ``g = T``) step; ``law = [u, saturated]``."""
    u, sat = fo_core(e, mode, law[0], g, kp, ki, kd, u_min, u_max, itab, ist, dtab, dst)
    law[0] = u
    law[1] = 1.0 if sat else 0.0
    return u


@njit(cache=True)
def em_step(e, law, kp, ki, kd, g, u_min, u_max, itab, ist, dtab, dst, mw, mh):
    """EM-FOPID step, eq. ``GrindEQ__4-25_``: ``u = sum_k c_k u(n-k) + T^gamma (...)``.

    ``mw``: memory weights ``c_1..c_Upsilon``; ``mh``: clamped past outputs, newest first.
    """
    mem = 0.0
    for k in range(mw.shape[0]):
        mem += mw[k] * mh[k]
    u, sat = fo_core(e, INCREMENTAL, mem, g, kp, ki, kd, u_min, u_max, itab, ist, dtab, dst)
    for k in range(mh.shape[0] - 1, 0, -1):
        mh[k] = mh[k - 1]
    mh[0] = u
    law[0] = u
    law[1] = 1.0 if sat else 0.0
    return u


@njit(cache=True)
def law_time(dt, time_unit, gamma):
    """``T^gamma`` with ``T = dt / time_unit`` (gamma = 1: the incremental law's ``T``)."""
    return (dt / time_unit) ** gamma


@njit(cache=True)
def fopid_output(t, state, params, itab, ist, dtab, dst, est, out):
    """``pitch_controller`` with the positional FOPID law: estimates -> cmd_pitch."""
    start_stage(state, params, est, False)
    ki, kd = fo_gains(params[P_KI], params[P_KD], params[P_DELTA], params[P_MU], params[P_TU_FOPID])
    u = fo_step(est[4] - params[P_OMEGA_NOM], POSITIONAL, state[ST_LAW:ST_LAW + 2], params[P_KP], ki, kd,
                1.0, params[P_BETA_FINE], params[P_BETA_MAX], itab, ist, dtab, dst)
    u = pitch_envelope(u, state, params)
    out[0] = u
    out[1] = u
    out[2] = u


@njit(cache=True)
def em_fopid_output(t, state, params, itab, ist, dtab, dst, mw, mh, est, out):
    """``pitch_controller`` with the EM-FOPID law (eq. ``GrindEQ__4-25_``): estimates -> cmd_pitch."""
    start_stage(state, params, est, False)
    tu = params[P_TU_EM]
    ki, kd = fo_gains(params[P_KI], params[P_KD], params[P_DELTA], params[P_MU], tu)
    g = law_time(params[P_DT], tu, params[P_GAMMA])
    u = em_step(est[4] - params[P_OMEGA_NOM], state[ST_LAW:ST_LAW + 2], params[P_KP], ki, kd, g,
                params[P_BETA_FINE], params[P_BETA_MAX], itab, ist, dtab, dst, mw, mh)
    u = pitch_envelope(u, state, params)
    out[0] = u
    out[1] = u
    out[2] = u


# --------------------------------------------------------------------------- tables
def term_operators(delta, mu, dt, method=(DEFAULT_INTEGRAL_METHOD, DEFAULT_DERIVATIVE_METHOD),
                   memory: Optional[float] = DEFAULT_MEMORY, wb=1e-3, wh=None, N=5):
    """The integral (order ``-delta``) and derivative (order ``mu``) operators of a law.

    Returns two :mod:`~windftc_control.fractional` operator objects, ``None``
    for an order of 0 (integral: no term; derivative: plain gain).
    """
    if not (dt > 0.0 and math.isfinite(dt)):
        raise ValueError(f"dt must be > 0 s, got {dt!r}")
    im, dm = method if isinstance(method, tuple) else (method, method)

    def build(m, order):
        if m == "oustaloup":
            return make_operator(m, order, dt, wb=wb, wh=wh or None, N=N)
        return make_operator(m, order, dt, memory)

    return (build(im, -delta) if delta > 0 else None), (build(dm, mu) if mu > 0 else None)


def em_weights(gamma: float, upsilon: int) -> np.ndarray:
    """Memory weights ``c_k = -w_k(gamma)``, ``k = 1..Upsilon`` of eq. ``GrindEQ__4-25_``."""
    return -np.asarray(gl_weights(gamma, int(upsilon) + 1)[1:], dtype=float)


_NONE_TAB, _NONE_ST = none_tables(0.0)


def _arrays(op):
    if op is None:
        return _NONE_TAB, _NONE_ST
    op._ensure()  # full memory: grow the window before it would forget
    return op.tab, op.st


def _limits(u_min: float, u_max: float):
    u_min, u_max = float(u_min), float(u_max)
    if not u_min < u_max:
        raise ValueError(f"need u_min < u_max, got [{u_min}, {u_max}]")
    return u_min, u_max


class _Law:
    """Shared construction of the wrapper classes (state ``[u, saturated]``)."""

    def __init__(self, kp, ki, delta, kd, mu, dt, u_min, u_max, method, memory, time_unit, wb, wh, N):
        self.dt = float(dt)
        self.u_min, self.u_max = _limits(u_min, u_max)
        self.kp = float(kp)
        self.ki, self.kd = fo_gains(float(ki), float(kd), float(delta), float(mu), float(time_unit))
        self._integ, self._deriv = term_operators(float(delta), float(mu), self.dt, method, memory,
                                                  wb, wh, N)
        self._law = np.zeros(2)

    def _reset_terms(self) -> None:
        for op in (self._integ, self._deriv):
            if op is not None:
                op.reset()

    @property
    def u(self) -> float:
        return float(self._law[0])

    @property
    def saturated(self) -> bool:
        return bool(self._law[1])


class FOPID(_Law):
    """Positional FOPID ``u = Kp e + Ki D^-delta e + Kd D^mu e``, clamped, with anti-windup.

    Parameters
    ----------
    kp, ki, delta, kd, mu : float
        Gains and orders (``delta, mu >= 0``; an order of 0 makes the term a
        plain gain).
    dt : float
        Sample time [s].
    u_min, u_max : float
        Output limits.
    method : str or (str, str)
        Operator method (:data:`windftc_control.fractional.METHODS`) of both
        terms, or ``(integral_method, derivative_method)``; default
        Oustaloup integral and short-memory G-L derivative.
    memory : float or None
        Short-memory window [s] (G-L/Caputo/R-L); ``None`` = full memory.
    time_unit : float
        Time unit of the gains [s]; see the module docstring.
    wb, wh, N :
        Oustaloup band [rad/s] and order (``method="oustaloup"``).
    """

    _mode = POSITIONAL

    def __init__(self, kp, ki, delta, kd, mu, dt, u_min=-math.inf, u_max=math.inf, *,
                 method=(DEFAULT_INTEGRAL_METHOD, DEFAULT_DERIVATIVE_METHOD),
                 memory: Optional[float] = DEFAULT_MEMORY, time_unit=1.0,
                 wb=1e-3, wh=None, N=5):
        super().__init__(kp, ki, delta, kd, mu, dt, u_min, u_max, method, memory, time_unit, wb, wh, N)
        self._g = 1.0
        self.reset()

    def reset(self) -> None:
        self._reset_terms()
        self._law[:] = 0.0

    def step(self, error: float) -> float:
        """One sample: error in, clamped output out."""
        itab, ist = _arrays(self._integ)
        dtab, dst = _arrays(self._deriv)
        return fo_step(float(error), self._mode, self._law, self.kp, self.ki, self.kd, self._g,
                       self.u_min, self.u_max, itab, ist, dtab, dst)


class IncrementalFOPID(FOPID):
    """Incremental FOPID, eq. ``GrindEQ__4-21_``: ``u(n) = u(n-1) + T (Kp e + Ki D^-delta e + Kd D^mu e)``.

    ``T = dt / time_unit`` (Remark 4-11's ``T = 1`` is ``dt = time_unit``).
    The stored ``u(n-1)`` is the clamped output (anti-windup), and the
    fractional integrator is conditionally frozen as in :class:`FOPID`.
    Parameters as :class:`FOPID`.
    """

    _mode = INCREMENTAL

    def __init__(self, kp, ki, delta, kd, mu, dt, u_min=-math.inf, u_max=math.inf, *,
                 time_unit=1.0, **kwargs):
        super().__init__(kp, ki, delta, kd, mu, dt, u_min, u_max, time_unit=time_unit, **kwargs)
        self._g = law_time(float(dt), float(time_unit), 1.0)

    def reset(self, u0: float = 0.0) -> None:
        self._reset_terms()
        self._law[0] = float(u0)
        self._law[1] = 0.0


class EMFOPID(_Law):
    """Extended-memory FOPID, eq. ``GrindEQ__4-25_`` (gamma, Upsilon) on eq. ``GrindEQ__4-23_``.

    ``u(n) = sum_{k=1}^{Upsilon} c_k u(n-k) + (T)^gamma (Kp e + Ki D^-delta e + Kd D^mu e)``
    with ``c_k = -w_k(gamma)`` (``c_1 = gamma``, ``c_2 = gamma(1-gamma)/2``, ...,
    as printed in eq. ``GrindEQ__4-25_``) and ``T = dt / time_unit``.  With
    ``gamma = 1`` all memory terms but ``c_1 = 1`` vanish and the law is the
    incremental FOPID of eq. ``GrindEQ__4-21_``.  The memory holds the clamped
    outputs.  Parameters as :class:`FOPID`, plus ``gamma`` in ``[0, 1]`` and
    ``upsilon`` (number of memory terms, 4 in the seed).
    """

    def __init__(self, kp, ki, delta, kd, mu, gamma, dt, u_min=-math.inf, u_max=math.inf, *,
                 upsilon=4, method=(DEFAULT_INTEGRAL_METHOD, DEFAULT_DERIVATIVE_METHOD),
                 memory: Optional[float] = DEFAULT_MEMORY, time_unit=1.0,
                 wb=1e-3, wh=None, N=5):
        super().__init__(kp, ki, delta, kd, mu, dt, u_min, u_max, method, memory, time_unit, wb, wh, N)
        self.gamma = float(gamma)
        self.upsilon = int(upsilon)
        if self.upsilon < 1:
            raise ValueError("upsilon must be >= 1")
        self._g = law_time(self.dt, float(time_unit), self.gamma)
        self._mw = em_weights(self.gamma, self.upsilon)
        self.memory_coefficients = tuple(float(c) for c in self._mw)
        self._mh = np.zeros(self.upsilon)
        self.reset()

    def reset(self, u0: float = 0.0) -> None:
        """Clear the state; the output memory starts at ``u0`` (bumpless start)."""
        self._reset_terms()
        self._mh[:] = float(u0)  # newest first
        self._law[0] = float(u0)
        self._law[1] = 0.0

    def step(self, error: float) -> float:
        """One sample: error in, clamped output out."""
        itab, ist = _arrays(self._integ)
        dtab, dst = _arrays(self._deriv)
        return em_step(float(error), self._law, self.kp, self.ki, self.kd, self._g, self.u_min,
                       self.u_max, itab, ist, dtab, dst, self._mw, self._mh)


def _options(cfg: Mapping[str, Any]) -> Dict[str, Any]:
    """Operator options of a validated gains mapping (schema defaults for missing keys)."""
    d = {k: (cfg.get(k) if cfg.get(k) is not None else FOPID_PARAMS[k].default)
         for k in ("method", "integral_method", "derivative_method", "memory", "time_unit", "wb",
                   "wh", "N")}
    method = d["method"] or (d["integral_method"], d["derivative_method"])
    return dict(method=method, memory=d["memory"], time_unit=d["time_unit"],
                wb=d["wb"], wh=d["wh"] or None, N=int(d["N"]))


def make_fopid(gains: Mapping[str, Any], dt: float, u_min: float, u_max: float) -> FOPID:
    """Positional FOPID from an SI gains mapping (keys of :data:`~windftc_control.schemas.FOPID_PARAMS`:
    kp, ki, delta, kd, mu; optional method, memory, time_unit, wb, wh, N).  Bad keys raise ``ConfigError``."""
    g = validate(dict(gains), FOPID_SCHEMA, prefix="gains")
    return FOPID(g["kp"], g["ki"], g["delta"], g["kd"], g["mu"], dt, u_min, u_max, **_options(g))


def make_incremental_fopid(gains: Mapping[str, Any], dt: float, u_min: float, u_max: float) -> IncrementalFOPID:
    """Incremental FOPID (eq. ``GrindEQ__4-21_``) from a gains mapping (keys as :func:`make_fopid`)."""
    g = validate(dict(gains), FOPID_SCHEMA, prefix="gains")
    return IncrementalFOPID(g["kp"], g["ki"], g["delta"], g["kd"], g["mu"], dt, u_min, u_max,
                            **_options(g))


def make_em_fopid(gains: Mapping[str, Any], dt: float, u_min: float, u_max: float) -> EMFOPID:
    """EM-FOPID from an SI gains mapping (keys of :data:`~windftc_control.schemas.EM_FOPID_PARAMS`:
    kp, ki, delta, kd, mu, gamma, upsilon; optional method, memory, time_unit, wb, wh, N)."""
    g = dict(gains)
    g.setdefault("upsilon", EM_FOPID_PARAMS["upsilon"].default)
    g = validate(g, EM_FOPID_SCHEMA, prefix="gains")
    return EMFOPID(g["kp"], g["ki"], g["delta"], g["kd"], g["mu"], g["gamma"], dt, u_min, u_max,
                   upsilon=g["upsilon"], **_options(g))
