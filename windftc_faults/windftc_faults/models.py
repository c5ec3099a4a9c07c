"""Fault models of the 4.8 MW benchmark turbine (pure Python, no ROS).

The thesis' fault classes (Table ``tab:4-1``, Section ``sec:4.2.4``):

* F1-F4 sensor faults: a *fixed value* (the sensor is stuck) or a changed
  *gain factor* (the encoder counts too many / too few marks) on one or more
  channels of :data:`windftc_interfaces.contract.SENSOR_CHANNELS`;
* F5 hydraulic pressure drop and F6 high air content in the oil of one pitch
  actuator: changed natural frequency and damping of the second-order pitch
  model ``GrindEQ__4-6_`` through the fault indicator ``f`` of eq.
  ``GrindEQ__4-FF1_`` (Table ``tab:4-FF2``);
* F7 increased viscous friction in the drivetrain (``B_r``, ``B_g`` of eq.
  ``GrindEQ__4-7_``), +5/10/50/100 %;
* F8 converter torque offset (fault 8 of Odgaard et al. 2013, not in the
  thesis): an additive offset on the generator torque, applied by the plant
  on the converter's torque reference (``tau_g_offset`` plant parameter);
* benchmark fault 9 (Odgaard et al. 2013), a drivetrain efficiency change
  (``drivetrain_efficiency``, class F7 with the friction fault): eta_dt of eq.
  ``GrindEQ__4-7_`` becomes ``value`` (0.97 -> 0.92 in the benchmark).

A :class:`FaultSpec` is the immutable description of one fault *window*; its
activation ``a(t)`` in ``[0, 1]`` is 0 outside ``[start, end)``, rises
linearly over ``ramp`` seconds after ``start`` and, if ``ramp_out > 0``, falls
linearly to reach 0 exactly at ``end`` (abrupt end otherwise).  Every kind
blends linearly with ``a``, so a ramp is a slowly developing fault:

* ``sensor_fixed``: ``y = (1 - a) * y_true + a * value``
* ``sensor_gain``:  ``y = (1 + a * (gain - 1)) * y_true``
* ``pitch_hydraulic`` / ``pitch_air``: indicator ``f = a * severity`` in
  eq. ``GrindEQ__4-FF1_``
* ``drivetrain_friction``: ``friction_factor = 1 + a * severity``
* ``converter_offset``: ``tau_g_offset = a * value`` [N*m]
* ``drivetrain_efficiency``: ``eta_dt_factor = 1 + a * (value / eta_dt0 - 1)``, so
  eta_dt = value at a = 1 (eta_dt0 the turbine file's)
"""
from __future__ import annotations

import math
from typing import Tuple

from windftc_interfaces.contract import FAULT_IDS
# The window vocabulary is the scenario format's (windftc_interfaces.faultspec); re-exported
# here so fault code reads one namespace.
from windftc_interfaces.faultspec import (ACTUATOR_KINDS, ANGLE_CHANNELS, KINDS,  # noqa: F401
                                          OMEGA_N0, OMEGA_N_HAC, OMEGA_N_HPD, PITCH_FAULTY_VALUES,
                                          PITCH_KINDS, SENSOR_KINDS, SENSOR_NAMES, SYSTEM_KINDS,
                                          TIME_EPS, ZETA0, ZETA_HAC, ZETA_HPD, FaultSpec)


def pitch_dynamics(f: float, omega_n0: float = OMEGA_N0, zeta0: float = ZETA0,
                   omega_nf: float = OMEGA_N_HPD, zeta_f: float = ZETA_HPD) -> Tuple[float, float]:
    """Pitch actuator (omega_n, zeta) at fault indicator ``f``, eq. ``GrindEQ__4-FF1_``.

    ``omega_n^2 = omega_n0^2 + f (omega_nf^2 - omega_n0^2)`` and
    ``zeta omega_n = zeta0 omega_n0 + f (zeta_f omega_nf - zeta0 omega_n0)``.

    Parameters
    ----------
    f : float
        Fault indicator, 0 = nominal, 1 = fully faulty (50 % pressure drop for
        the hydraulic fault).  Values outside [0, 1] are extrapolated.
    omega_n0, zeta0 : float
        Nominal natural frequency [rad/s] and damping ratio.
    omega_nf, zeta_f : float
        Faulty end point (low pressure: 3.42, 0.9; high air content: 5.73, 0.45).

    Returns
    -------
    (omega_n, zeta) : tuple of float
    """
    w2 = omega_n0 * omega_n0 + f * (omega_nf * omega_nf - omega_n0 * omega_n0)
    zw = zeta0 * omega_n0 + f * (zeta_f * omega_nf - zeta0 * omega_n0)
    if w2 <= 0.0:
        raise ValueError(f"fault indicator f={f:g} gives omega_n^2={w2:g} <= 0")
    wn = math.sqrt(w2)
    return wn, zw / wn


_OPEN = math.inf


def default_templates(fault_id: str) -> Tuple[FaultSpec, ...]:
    """Thesis Table ``tab:4-1`` faults of class ``fault_id`` as open-ended templates.

    Used for live injection (``start F5``) when the running scenario has no
    fault of that class.  Values in SI; F7 severity 0.5 (+50 %, see notes).
    """
    d = math.pi / 180.0
    table = {
        "F1": (FaultSpec("F1", "sensor_fixed", 0.0, _OPEN, ("beta1_m1",), value=5.0 * d),),
        "F2": (FaultSpec("F2", "sensor_fixed", 0.0, _OPEN, ("beta2_m2",), value=1.2 * d),),
        "F3": (FaultSpec("F3", "sensor_fixed", 0.0, _OPEN, ("beta3_m2",), value=5.0 * d),),
        "F4": (FaultSpec("F4", "sensor_gain", 0.0, _OPEN, ("omega_r_m2",), gain=1.1),
               FaultSpec("F4", "sensor_gain", 0.0, _OPEN, ("omega_g_m1",), gain=0.9)),
        "F5": (FaultSpec("F5", "pitch_hydraulic", 0.0, _OPEN, blade=2, severity=1.0),),
        "F6": (FaultSpec("F6", "pitch_air", 0.0, _OPEN, blade=3, severity=1.0),),
        "F7": (FaultSpec("F7", "drivetrain_friction", 0.0, _OPEN, severity=0.5),),
        "F8": (FaultSpec("F8", "converter_offset", 0.0, _OPEN, value=100.0),),
    }
    if fault_id not in table:
        raise ValueError(f"unknown fault id {fault_id!r} (known: {', '.join(FAULT_IDS)})")
    return table[fault_id]
