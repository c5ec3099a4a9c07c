"""What a fault window is: the vocabulary of scenario files (part of the contract).

A :class:`FaultSpec` is the immutable description of one fault *window* of a
scenario (Table ``tab:4-1``): its class ``F1..F8``, kind, targets, window,
ramps and size, with the faulty end points of the pitch kinds (Table
``tab:4-FF2``) as defaults.  The fault *models* that act on a signal or a
plant parameter live in :mod:`windftc_faults.models`; the scenario loader
(:mod:`.scenario`) and every package above read windows through this module.
Activation ``a(t)`` in ``[0, 1]``: 0 outside ``[start, end)``, rising
linearly over ``ramp`` s after ``start`` and, if ``ramp_out > 0``, falling
linearly to 0 exactly at ``end``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Optional, Tuple

from .contract import FAULT_IDS, SENSOR_CHANNELS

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


__all__ = ["FaultSpec", "KINDS", "SENSOR_KINDS", "PITCH_KINDS", "SYSTEM_KINDS", "ACTUATOR_KINDS",
           "PITCH_FAULTY_VALUES", "SENSOR_NAMES", "ANGLE_CHANNELS", "TIME_EPS", "OMEGA_N0", "ZETA0",
           "OMEGA_N_HPD", "ZETA_HPD", "OMEGA_N_HAC", "ZETA_HAC"]
