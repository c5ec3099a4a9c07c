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
from dataclasses import dataclass, field, replace
from typing import Optional, Tuple

from windftc_interfaces.contract import FAULT_IDS, SENSOR_CHANNELS

#: Nominal pitch actuator (Odgaard et al. 2013; Table ``tab:4-FF2``, row "Fault free").
OMEGA_N0 = 11.11  # rad/s
ZETA0 = 0.6
#: Low-pressure (50 % pressure drop, f = 1) pitch actuator, eq. ``GrindEQ__4-FF1_``.
OMEGA_N_HPD = 3.42  # rad/s
ZETA_HPD = 0.9
#: High air content in the oil (15 %), Table ``tab:4-FF2`` row HAC.
OMEGA_N_HAC = 5.73  # rad/s
ZETA_HAC = 0.45

SENSOR_KINDS = ("sensor_fixed", "sensor_gain")
PITCH_KINDS = ("pitch_hydraulic", "pitch_air")
SYSTEM_KINDS = ("drivetrain_friction", "converter_offset", "drivetrain_efficiency")
#: Chapter 5 (issue 8): partial generator-torque loss, applied by the ch5 torque_loss block.
ACTUATOR_KINDS = ("torque_loss",)
KINDS = SENSOR_KINDS + PITCH_KINDS + SYSTEM_KINDS + ACTUATOR_KINDS

#: Faulty end point (omega_n,f, zeta_f) of each pitch fault kind.
PITCH_FAULTY_VALUES = {
    "pitch_hydraulic": (OMEGA_N_HPD, ZETA_HPD),
    "pitch_air": (OMEGA_N_HAC, ZETA_HAC),
}

SENSOR_NAMES: Tuple[str, ...] = tuple(c.name for c in SENSOR_CHANNELS)
#: Channels whose contract unit is rad: their fixed values are stated in degrees
#: in scenario files and live commands (the thesis' unit), converted once.
ANGLE_CHANNELS = frozenset(c.name for c in SENSOR_CHANNELS if c.unit == "rad")

#: Timing tolerance: far below any sample time, far above round-off of k*dt.
TIME_EPS = 1e-7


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


@dataclass(frozen=True)
class FaultSpec:
    """One fault window, all values in SI.

    Attributes
    ----------
    id : str
        Ground-truth class ``F1`` .. ``F7`` (several windows may share an id).
    kind : str
        One of :data:`KINDS`.
    start, end : float
        Window ``[start, end)`` in s; ``end`` may be ``inf`` (live faults).
    targets : tuple of str
        Sensor channel names (sensor kinds only).
    blade : int or None
        Pitch actuator 1..3 (pitch kinds only).
    value : float or None
        Stuck value in the channel's SI unit (``sensor_fixed``), or the torque
        offset in N*m (``converter_offset``).
    gain : float or None
        Gain factor (``sensor_gain``).
    severity : float or None
        Fault indicator ``f`` at full activation (pitch kinds, in [0, 1]) or
        relative friction increase (``drivetrain_friction``, 0.5 = +50 %).
    ramp, ramp_out : float
        Linear onset after ``start`` / linear fade ending at ``end`` [s]; 0 = abrupt.
    omega_nf, zeta_f : float or None
        Override the faulty end point of a pitch kind (default per kind).
    """

    id: str
    kind: str
    start: float
    end: float
    targets: Tuple[str, ...] = ()
    blade: Optional[int] = None
    value: Optional[float] = None
    gain: Optional[float] = None
    severity: Optional[float] = None
    ramp: float = 0.0
    ramp_out: float = 0.0
    omega_nf: Optional[float] = None
    zeta_f: Optional[float] = None
    label: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        problem = self.problem()
        if problem:
            raise ValueError(f"fault {self.id} ({self.kind}): {problem}")

    def problem(self) -> Optional[str]:
        """Return why this spec is inconsistent, or ``None``."""
        if self.id not in FAULT_IDS:
            return f"id must be one of {list(FAULT_IDS)}"
        if self.kind not in KINDS:
            return f"kind must be one of {list(KINDS)}"
        if not (self.end > self.start):
            return f"end {self.end:g} must be > start {self.start:g}"
        if self.ramp < 0 or self.ramp_out < 0:
            return "ramp and ramp_out must be >= 0"
        if self.ramp + self.ramp_out > self.end - self.start + TIME_EPS:
            return "ramp + ramp_out longer than the window"
        if self.kind in SENSOR_KINDS:
            if not self.targets:
                return "a sensor fault needs at least one target channel"
            bad = [n for n in self.targets if n not in SENSOR_NAMES]
            if bad:
                return f"unknown sensor channel(s) {bad} (known: {', '.join(SENSOR_NAMES)})"
            if self.kind == "sensor_fixed" and self.value is None:
                return "sensor_fixed needs a value"
            if self.kind == "sensor_gain" and self.gain is None:
                return "sensor_gain needs a gain"
        elif self.kind in PITCH_KINDS:
            if self.blade not in (1, 2, 3):
                return "a pitch fault needs blade 1, 2 or 3"
            if self.severity is None or not (0.0 <= self.severity <= 1.0):
                return "pitch fault severity (fault indicator f) must be in [0, 1]"
        elif self.kind in ACTUATOR_KINDS:
            if self.severity is None or not (0.0 <= self.severity <= 1.0):
                return "torque_loss severity must be in [0, 1]"
        elif self.kind == "converter_offset":
            if self.value is None or not math.isfinite(self.value) or abs(self.value) > 1e4:
                return "converter_offset needs a finite value (N*m), |value| <= 1e4"
        elif self.kind == "drivetrain_efficiency":
            if self.value is None or not (0.1 <= self.value <= 1.0):
                return "drivetrain_efficiency needs the faulty eta_dt as value, in [0.1, 1]"
        else:
            if self.severity is None or self.severity < -0.9:
                return "friction severity must be >= -0.9 (friction_factor = 1 + severity)"
        return None

    @property
    def faulty_point(self) -> Tuple[float, float]:
        """(omega_n,f, zeta_f) of a pitch fault."""
        wf, zf = PITCH_FAULTY_VALUES[self.kind]
        return (self.omega_nf if self.omega_nf is not None else wf,
                self.zeta_f if self.zeta_f is not None else zf)

    def activation(self, t: float) -> float:
        """Activation in [0, 1] at time ``t`` (see module docstring)."""
        if t < self.start - TIME_EPS or t >= self.end - TIME_EPS:
            return 0.0
        a = 1.0
        if self.ramp > 0.0:
            a = min(a, max(0.0, (t - self.start) / self.ramp))
        if self.ramp_out > 0.0:
            a = min(a, max(0.0, (self.end - t) / self.ramp_out))
        return a

    def with_(self, **changes) -> "FaultSpec":
        """Copy with some fields changed (validated again)."""
        return replace(self, **changes)

    @property
    def affected(self) -> Tuple[str, ...]:
        """Channels this fault acts on: sensor names, or plant parameter names."""
        if self.kind in SENSOR_KINDS:
            return self.targets
        if self.kind in PITCH_KINDS:
            return (f"omega_n{self.blade}", f"zeta{self.blade}")
        if self.kind in ACTUATOR_KINDS:
            return ("tau_g_ref",)
        if self.kind == "converter_offset":
            return ("tau_g_offset",)
        if self.kind == "drivetrain_efficiency":
            return ("eta_dt_factor",)
        return ("friction_factor",)

    def describe(self) -> str:
        """One-line human description."""
        if self.kind == "sensor_fixed":
            v = (f"{math.degrees(self.value):g} deg" if all(n in ANGLE_CHANNELS for n in self.targets)
                 else f"{self.value:g} SI")
            what = ", ".join(self.targets) + f" fixed at {v}"
        elif self.kind == "sensor_gain":
            what = ", ".join(self.targets) + f" gain {self.gain:g}"
        elif self.kind in PITCH_KINDS:
            what = f"pitch actuator {self.blade} {self.kind[6:]} f={self.severity:g}"
        elif self.kind == "converter_offset":
            what = f"converter torque offset {self.value:g} N*m"
        elif self.kind == "drivetrain_efficiency":
            what = f"drivetrain efficiency eta_dt -> {self.value:g}"
        elif self.kind in ACTUATOR_KINDS:
            what = f"generator torque loss zeta_f (eq. ENERGIES__9_) x{self.severity:g}"
        else:
            what = f"drivetrain friction x{1.0 + self.severity:g}"
        end = "open" if math.isinf(self.end) else f"{self.end:g}"
        return f"{self.id} {what}, [{self.start:g}, {end}) s, ramp {self.ramp:g}/{self.ramp_out:g} s"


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
