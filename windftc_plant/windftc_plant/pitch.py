"""Hydraulic pitch actuator of one blade: eq. ``GrindEQ__4-6_`` with limits.

    beta(s)/beta_r(s) = omega_n^2 / (s^2 + 2 zeta omega_n s + omega_n^2)

realised as ``beta' = sat_r(beta_dot)``, ``beta_dot' = omega_n^2 (beta_r -
beta) - 2 zeta omega_n beta_dot`` with the rate limit +-8 deg/s and the angle
range -3..90 deg of Remark 4-2.

Integration (compiled: :func:`pitch_step`, shared with the turbine kernel and
the diagnoser's model bank), the reference held over each step (ZOH, as the
controller issues it every 0.01 s):

* **exact step** where the linear model holds.  In error coordinates ``e =
  beta - beta_r`` the held-input system is ``x' = A x``, ``A = [[0, 1],
  [-omega_n^2, -2 zeta omega_n]]``, so the zero-order-hold discretisation is
  exact: ``x(t + h) = Phi(h) x(t)``, ``Phi(t) = e^{-sigma t} [[C + sigma S, S],
  [-omega_n^2 S, C - sigma S]]`` with ``sigma = zeta omega_n``, ``C =
  cos(omega_d t)``, ``S = sin(omega_d t)/omega_d``, ``omega_d^2 = omega_n^2 (1 -
  zeta^2)`` (cosh/sinh when overdamped, a Taylor series when ``|omega_d t|`` is
  small: :func:`zoh_transition`).  ``Phi(h)`` and ``Phi(h/2)`` are computed
  once per (omega_n, zeta, h) and kept in a cache of :data:`N_ZOH` floats
  (:func:`zoh_load`; recomputed when a fault changes omega_n or zeta).  The step is taken when no
  limit is active at the start, the middle and the end of the step (|rate| <= r,
  angle in range: the points where RK4 evaluates the saturations too);
* **saturated RK4** (:func:`pitch_rk4`, the earlier method) otherwise, a step
  with a limit active.  The saturations are enforced so that the limits can
  never be exceeded, whatever the command:

  - the angle derivative is the *rate-limited* velocity, so the RK4 angle
    increment is a convex combination of limited rates, |d beta| <= r h;
  - after the step the velocity state is clipped to +-r (no wind-up) and the
    angle to [beta_min, beta_max], with the outward velocity zeroed at a stop.

Below the limits RK4's local error at omega_n h = 0.11 (nominal 11.11 rad/s, h =
0.01 s) is ~(omega_n h)^5/120 ~ 1e-7 of the error state; the exact step
removes it (tests/plant/test_pitch_actuator.py measures both against the
closed-form step response) and costs 4 multiply-adds per state instead of 4
stage evaluations.

Two realisations of a change of (omega_n, zeta) (faults F5/F6, turbine key
``pitch.realisation``), one compiled function :func:`pitch_switch`:

* ``physical`` (default): the state (angle, rate) is continuous across the
  change, as in a real hydraulic actuator;
* ``benchmark``: the Odgaard et al. (2013) Simulink model realises the transfer
  function with MATLAB ``tf2ss`` in controller-canonical form, ``x1' = -2 zeta
  omega_n x1 - omega_n^2 x2 + beta_r``, ``x2' = x1``, ``beta = omega_n^2 x2``
  (C = [0, omega_n^2]), and switches A, B, C together at the onset with the
  integrator state x shared.  In (angle, rate) coordinates, ``beta = w2 x2``
  and ``beta_dot = w2 x1``, so the switch multiplies both by
  ``w2_new / w2_old``: the angle jumps by omega_f^2/omega_0^2 (0.266 for
  5.73 vs 11.11 rad/s) at the onset and back at the end.  Between changes
  the two realisations are the same ODE and step by the same exact/RK4 rule
  above.  The switch acts where the new parameters are applied (the plant
  update from t_k), one sample after the Simulink model's output would show it.

The stage angles of each step (at t, t + h/2, t + h/2, t + h: exact on an exact
step, the RK4 stage angles on a saturated one) are kept in :attr:`stage_beta`
so that the drivetrain RK4 of the turbine sees the pitch trajectory at its own
stage times (the pitch does not depend on the rest).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


#: Magnitudes below this are flushed to zero (2.2e-308 is the smallest normal double).
TINY = 1e-300


@njit(cache=True)
def pitch_rk4(b0: float, v0: float, beta_ref: float, h: float, w2: float, c: float,
              r: float, lo: float, hi: float):
    """One RK4 step of eq. ``GrindEQ__4-6_`` with rate/angle saturation (steps with a limit active).

    ``w2 = omega_n^2``, ``c = 2 zeta omega_n``, ``r`` the rate limit, ``lo``/``hi``
    the angle limits.  Returns ``(beta, beta_dot, s1, s2, s3, s4)``: the new
    state and the four stage angles (clipped to the range) that the drivetrain
    RK4 of the turbine uses.
    """
    # At rest on the reference (or pressed against a stop): the RK4 step
    # below would return the same state bit for bit; skip the arithmetic.
    if v0 == 0.0 and (b0 == beta_ref or (b0 == lo and beta_ref <= lo)
                      or (b0 == hi and beta_ref >= hi)):
        return b0, v0, b0, b0, b0, b0
    hh = 0.5 * h
    # stage 1
    d1 = v0 if -r <= v0 <= r else (r if v0 > 0.0 else -r)
    if (b0 >= hi and d1 > 0.0) or (b0 <= lo and d1 < 0.0):
        d1 = 0.0
    a1 = w2 * (beta_ref - b0) - c * v0
    # stage 2
    b2 = b0 + hh * d1
    v2 = v0 + hh * a1
    d2 = v2 if -r <= v2 <= r else (r if v2 > 0.0 else -r)
    if (b2 >= hi and d2 > 0.0) or (b2 <= lo and d2 < 0.0):
        d2 = 0.0
    a2 = w2 * (beta_ref - b2) - c * v2
    # stage 3
    b3 = b0 + hh * d2
    v3 = v0 + hh * a2
    d3 = v3 if -r <= v3 <= r else (r if v3 > 0.0 else -r)
    if (b3 >= hi and d3 > 0.0) or (b3 <= lo and d3 < 0.0):
        d3 = 0.0
    a3 = w2 * (beta_ref - b3) - c * v3
    # stage 4
    b4 = b0 + h * d3
    v4 = v0 + h * a3
    d4 = v4 if -r <= v4 <= r else (r if v4 > 0.0 else -r)
    if (b4 >= hi and d4 > 0.0) or (b4 <= lo and d4 < 0.0):
        d4 = 0.0
    a4 = w2 * (beta_ref - b4) - c * v4

    h6 = h / 6.0
    b = b0 + h6 * (d1 + 2.0 * d2 + 2.0 * d3 + d4)
    v = v0 + h6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    if v > r:
        v = r
    elif v < -r:
        v = -r
    if b >= hi:
        b = hi
        if v > 0.0:
            v = 0.0
    elif b <= lo:
        b = lo
        if v < 0.0:
            v = 0.0
    # A blade settling on a 0 reference decays into subnormal floats (~1e-320 rad),
    # where every operation costs ~100x (measured: 20 us/step instead of 2 for the
    # loop holding 30 of these models): flush them to zero, far below any physics.
    if -TINY < b < TINY:
        b = 0.0
    if -TINY < v < TINY:
        v = 0.0
    # Stage angles for the aerodynamics, kept inside the physical range.
    return (b, v, b0, min(max(b2, lo), hi), min(max(b3, lo), hi), min(max(b4, lo), hi))


#: Floats of one model's exact-step cache: the key (omega_n, zeta, h), then the
#: :func:`zoh_load` tuple: Phi(h) and Phi(h/2) row-major (:func:`zoh_transition`),
#: omega_n^2 and 2 zeta omega_n (the RK4 coefficients).
N_ZOH = 13


@njit(cache=True)
def zoh_transition(omega_n: float, zeta: float, t: float):
    """``Phi(t) = e^{A t}`` of eq. ``GrindEQ__4-6_`` in error coordinates, row-major.

    ``A = [[0, 1], [-omega_n^2, -2 zeta omega_n]]`` (state ``(beta - beta_r,
    beta_dot)``, reference held).  With ``sigma = zeta omega_n`` and ``q =
    omega_d^2 = omega_n^2 (1 - zeta^2)``: ``Phi = e^{-sigma t} (C I + S (A +
    sigma I))``, ``C = cos(sqrt(q) t)``, ``S = sin(sqrt(q) t)/sqrt(q)`` (cosh and
    sinh for q < 0, overdamped); both as their Taylor series in ``x = q t^2``
    when ``|x| < 1e-3`` (near zeta = 1; truncation ~x^5/3.6e6 < 1e-21).
    Returns ``(Phi11, Phi12, Phi21, Phi22)``.
    """
    s = zeta * omega_n
    w2 = omega_n * omega_n
    q = w2 * (1.0 - zeta) * (1.0 + zeta)
    x = q * t * t
    if abs(x) < 1e-3:
        cc = 1.0 - x / 2.0 * (1.0 - x / 12.0 * (1.0 - x / 30.0 * (1.0 - x / 56.0)))
        ss = t * (1.0 - x / 6.0 * (1.0 - x / 20.0 * (1.0 - x / 42.0 * (1.0 - x / 72.0))))
    elif q > 0.0:
        wd = math.sqrt(q)
        cc = math.cos(wd * t)
        ss = math.sin(wd * t) / wd
    else:
        wd = math.sqrt(-q)
        cc = math.cosh(wd * t)
        ss = math.sinh(wd * t) / wd
    e = math.exp(-s * t)
    return e * (cc + s * ss), e * ss, -e * w2 * ss, e * (cc - s * ss)


@njit(cache=True, inline="always")
def zoh_load(omega_n: float, zeta: float, h: float, cache, o: int):
    """The step coefficients of (omega_n, zeta, h) from ``cache[o:o + N_ZOH]``.

    Recomputed (and stored) when the cache's key differs: a zeroed cache, or a
    fault that changed omega_n or zeta.  Returns the 10-tuple ``(Phi(h),
    Phi(h/2), omega_n^2, 2 zeta omega_n)`` that :func:`pitch_step` takes.
    """
    if cache[o] != omega_n or cache[o + 1] != zeta or cache[o + 2] != h:
        cache[o] = omega_n
        cache[o + 1] = zeta
        cache[o + 2] = h
        cache[o + 3], cache[o + 4], cache[o + 5], cache[o + 6] = zoh_transition(omega_n, zeta, h)
        cache[o + 7], cache[o + 8], cache[o + 9], cache[o + 10] = zoh_transition(omega_n, zeta, 0.5 * h)
        cache[o + 11], cache[o + 12] = pitch_coefficients(omega_n, zeta)
    return (cache[o + 3], cache[o + 4], cache[o + 5], cache[o + 6], cache[o + 7], cache[o + 8],
            cache[o + 9], cache[o + 10], cache[o + 11], cache[o + 12])


@njit(cache=True)
def pitch_step(b0: float, v0: float, beta_ref: float, h: float, z, r: float, lo: float, hi: float):
    """One step of eq. ``GrindEQ__4-6_`` with the reference held: exact where linear, else RK4.

    The compiled home of the pitch integration (module docstring): the exact
    ZOH step ``x <- Phi(h) x`` (error coordinates) when the rate stays within
    ``+-r`` and the angle within ``[lo, hi]`` at the start, middle and end of
    the step; else :func:`pitch_rk4`.  ``z`` is the :func:`zoh_load` tuple of
    the model's (omega_n, zeta, h) (scalars: no array crosses this call, which
    the plant makes 3 and the diagnoser 30 times per sample).  Returns
    ``(beta, beta_dot, s1, s2, s3, s4)`` like :func:`pitch_rk4`: the new state
    and the angles at the drivetrain RK4's stage times.
    """
    # At rest on the reference (or pressed against a stop): the state is a fixed
    # point of the model; return it bit for bit.
    if v0 == 0.0 and (b0 == beta_ref or (b0 == lo and beta_ref <= lo)
                      or (b0 == hi and beta_ref >= hi)):
        return b0, v0, b0, b0, b0, b0
    # not at the rate limit nor moving into a stop (where RK4's first stage saturates)
    if -r <= v0 <= r and not ((b0 >= hi and v0 > 0.0) or (b0 <= lo and v0 < 0.0)):
        e0 = b0 - beta_ref
        v = z[2] * e0 + z[3] * v0
        vm = z[6] * e0 + z[7] * v0
        if -r <= v <= r and -r <= vm <= r:
            b = beta_ref + (z[0] * e0 + z[1] * v0)
            bm = beta_ref + (z[4] * e0 + z[5] * v0)
            if lo <= b <= hi and lo <= bm <= hi:
                # subnormal flush as in pitch_rk4 (a blade settling on a 0 reference)
                if -TINY < b < TINY:
                    b = 0.0
                if -TINY < v < TINY:
                    v = 0.0
                return b, v, b0, bm, bm, b
    return pitch_rk4(b0, v0, beta_ref, h, z[8], z[9], r, lo, hi)


@njit(cache=True)
def pitch_switch(b: float, v: float, w2_old: float, w2_new: float, benchmark: float, r: float,
                 lo: float, hi: float):
    """State ``(beta, beta_dot)`` after omega_n^2 changes from ``w2_old`` to ``w2_new``.

    ``benchmark`` = 0: physical realisation, state unchanged.  Otherwise the
    tf2ss state is shared: both scale by ``w2_new / w2_old`` (module
    docstring), then the angle is clipped to ``[lo, hi]`` and the rate to
    ``+-r`` as after every step (outward rate zeroed at a stop).
    """
    if benchmark == 0.0 or w2_new == w2_old:
        return b, v
    g = w2_new / w2_old
    b *= g
    v = min(max(v * g, -r), r)
    if b >= hi:
        b = hi
        if v > 0.0:
            v = 0.0
    elif b <= lo:
        b = lo
        if v < 0.0:
            v = 0.0
    return b, v


@njit(cache=True)
def pitch_coefficients(omega_n: float, zeta: float):
    """``(omega_n^2, 2 zeta omega_n)`` of eq. ``GrindEQ__4-6_``."""
    return omega_n * omega_n, 2.0 * zeta * omega_n


class PitchActuator:
    """One blade's pitch actuator (eq. ``GrindEQ__4-6_``, Remark 4-2).

    Parameters
    ----------
    omega_n, zeta : float
        Nominal natural frequency (rad/s) and damping ratio.
    beta_min, beta_max : float
        Angle limits (rad).
    rate_max : float
        Rate limit (rad/s), symmetric.
    realisation : {'physical', 'benchmark'}
        What :meth:`set_dynamics` does to the state (module docstring).
    """

    def __init__(self, omega_n: float, zeta: float, beta_min: float, beta_max: float,
                 rate_max: float, realisation: str = "physical"):
        if not beta_min < beta_max or rate_max <= 0.0:
            raise ValueError("need beta_min < beta_max and rate_max > 0")
        if realisation not in ("physical", "benchmark"):
            raise ValueError(f"realisation must be 'physical' or 'benchmark', got {realisation!r}")
        self.benchmark = realisation == "benchmark"
        self.omega_n0 = float(omega_n)
        self.zeta0 = float(zeta)
        self.beta_min = float(beta_min)
        self.beta_max = float(beta_max)
        self.rate_max = float(rate_max)
        self._zoh = np.zeros(N_ZOH)
        self.set_dynamics(omega_n, zeta)
        self.reset()

    # ---------------------------------------------------------------- state
    def reset(self, beta: float = 0.0, beta_dot: float = 0.0) -> None:
        """Restore nominal dynamics and set the state (clipped to the limits)."""
        self.beta = self.beta_dot = 0.0
        self.set_dynamics(self.omega_n0, self.zeta0)
        b = min(max(float(beta), self.beta_min), self.beta_max)
        r = self.rate_max
        self.beta = b
        self.beta_dot = min(max(float(beta_dot), -r), r)
        self.stage_beta = (b, b, b, b)

    def set_dynamics(self, omega_n: float, zeta: float) -> None:
        """Change omega_n and zeta (actuator faults F5/F6 act through this).

        In the benchmark realisation the state scales by the ratio of the
        omega_n^2 (:func:`pitch_switch`)."""
        if not (omega_n > 0.0 and zeta > 0.0):
            raise ValueError(f"omega_n and zeta must be > 0, got {omega_n}, {zeta}")
        if hasattr(self, "_w2"):
            self.beta, self.beta_dot = pitch_switch(
                self.beta, self.beta_dot, self._w2, float(omega_n) * float(omega_n), float(self.benchmark),
                self.rate_max, self.beta_min, self.beta_max)
        self.omega_n = float(omega_n)
        self.zeta = float(zeta)
        self._w2, self._2zw = pitch_coefficients(self.omega_n, self.zeta)

    # ---------------------------------------------------------------- dynamics
    def step(self, beta_ref: float, h: float) -> float:
        """Advance by ``h`` seconds with the reference held; return the angle."""
        z = zoh_load(self.omega_n, self.zeta, float(h), self._zoh, 0)
        b, v, s0, s1, s2, s3 = pitch_step(self.beta, self.beta_dot, float(beta_ref), float(h), z,
                                          self.rate_max, self.beta_min, self.beta_max)
        self.beta, self.beta_dot = b, v
        self.stage_beta = (s0, s1, s2, s3)
        return b

    # ---------------------------------------------------------------- analytics
    @staticmethod
    def step_response_peak(omega_n: float, zeta: float):
        """Analytic overshoot Mp and peak time tp of eq. ``GrindEQ__4-6_``.

        ``Mp = exp(-zeta pi / sqrt(1 - zeta^2))``, ``tp = pi / (omega_n sqrt(1 -
        zeta^2))``; ``(0.0, inf)`` for zeta >= 1 (no overshoot).
        """
        if zeta >= 1.0:
            return 0.0, math.inf
        s = math.sqrt(1.0 - zeta * zeta)
        return math.exp(-zeta * math.pi / s), math.pi / (omega_n * s)
