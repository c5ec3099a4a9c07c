"""The parameters of windftc_control, each declared once (:class:`~windftc_interfaces.schema.Param`).

One :class:`~windftc_interfaces.schema.ParamSchema` per pitch law, one for the
pitch envelope, one for the torque controller and one for the sensor
observer.  These declarations feed, and are the only source of:

* the validation of ``config/pitch_controller.yaml`` (presets),
  ``torque_controller.yaml`` and ``sensor_observer.yaml``;
* the validation of a scenario's ``controllers.pitch.gains``;
* the ROS ``ParameterDescriptor`` of every node parameter
  (:func:`windftc_interfaces.rosio.declare_schema`);
* the search bounds of ``windftc tune`` (:meth:`ParamSchema.bounds`);
* the packed parameter vectors the compiled steps read (:meth:`ParamSchema.pack`).

Values in files, scenarios and ROS are in *file units* (the thesis' degrees);
:meth:`ParamSchema.to_si` converts them to SI exactly once, at load.
"""
from __future__ import annotations

from typing import Any, Dict, Mapping, Optional, Tuple

from windftc_interfaces.config import Field
from windftc_interfaces.contract import DEG
from windftc_interfaces.schema import Param, ParamSchema
from windftc_plant.params import TURBINE_SCHEMA

#: Turbine facts the controllers use, controller parameter -> turbine file key: their one
#: home is the scenario's turbine file; a controller file may still set its own value
#: (a deliberately different set-point), otherwise the factories take the turbine's.
PITCH_TURBINE_FACTS: Mapping[str, str] = {"omega_nom": "omega_nom", "beta_min_deg": "beta_min_deg",
                                          "beta_max_deg": "beta_max_deg",
                                          "rate_max_deg_s": "rate_max_deg_s"}
TORQUE_TURBINE_FACTS: Mapping[str, str] = {"k_opt": "k_opt_table", "p_rated": "P_r", "eta_g": "eta_g",
                                           "omega_nom": "omega_nom"}


def _fact(key: str) -> float:
    """Default of a controller parameter that restates a turbine fact: the turbine schema's."""
    return TURBINE_SCHEMA[key].default

#: Fractional operator methods (same tuple as :data:`windftc_control.fractional.METHODS`).
METHODS = ("gl", "caputo", "rl", "oustaloup")

# ------------------------------------------------------------------- pitch laws
_GAIN = dict(unit="rad/(rad/s)", file_unit="deg/(rad/s)", scale=DEG, low=-500.0, high=500.0,
             tune=(0.0, 500.0))  # Sec. 4.5.2: -500 < K < 500; the search keeps K >= 0
_STRUCT = "sets the fractional memory weights; restart the node to change it"
KP = Param("kp", 4.0, doc="proportional gain on e = omega_g - omega_nom (Table 4-5)", **_GAIN)
KI = Param("ki", 1.0, doc="integral gain (PI: per rad of integrated error; FOPID: x s^-delta)", **_GAIN)
KD = Param("kd", 2.0, doc="fractional-derivative gain (x s^mu), eq. GrindEQ__4-21_", **_GAIN)
DELTA = Param("delta", 0.7, doc="fractional integral order, 0 < delta <= 2 (eq. GrindEQ__4-21_)",
              low=1e-9, high=2.0, tune=(1e-3, 2.0), live=False, read_only_reason=_STRUCT)
MU = Param("mu", 0.5, doc="fractional derivative order, 0 < mu <= 2 (eq. GrindEQ__4-21_)",
           low=1e-9, high=2.0, tune=(1e-3, 2.0), live=False, read_only_reason=_STRUCT)
GAMMA = Param("gamma", 0.7, doc="EM-FOPID memory order (eq. GrindEQ__4-25_, Remark 4-3)",
              low=0.0, high=1.0, tune=(0.05, 0.99), live=False, read_only_reason=_STRUCT)
UPSILON = Param("upsilon", 4, kind="int", low=1, high=1000, unit="samples",
                doc="EM-FOPID memory length Upsilon (eq. GrindEQ__4-25_)", live=False,
                read_only_reason=_STRUCT)
T_TRACK = Param("t_track", 0.0, unit="s", low=0.0, high=1e4,
                doc="PI back-calculation tracking time, 0 = dt (exact clamping)")
_FO_OPTIONS = (
    Param("method", "", kind="str", choices=("",) + METHODS,
          doc="operator of both fractional terms ('' = integral_method / derivative_method)",
          live=False, read_only_reason=_STRUCT),
    Param("integral_method", "oustaloup", kind="str", choices=METHODS,
          doc="operator of the fractional integral", live=False, read_only_reason=_STRUCT),
    Param("derivative_method", "gl", kind="str", choices=METHODS,
          doc="operator of the fractional derivative", live=False, read_only_reason=_STRUCT),
    Param("memory", 30.0, unit="s", low=1e-3, high=1e4,
          doc="short-memory window of the gl/caputo/rl convolutions", live=False, read_only_reason=_STRUCT),
    Param("time_unit", 1.0, unit="s", low=1e-6, high=1e3,
          doc="time unit of the gains (Remark 4-11: T = dt/time_unit)", live=False, read_only_reason=_STRUCT),
    Param("wb", 1e-3, unit="rad/s", low=1e-9, high=1e4, doc="Oustaloup band low edge",
          live=False, read_only_reason=_STRUCT),
    Param("wh", 0.0, unit="rad/s", low=0.0, high=1e6,
          doc="Oustaloup band high edge, 0 = a fifth of the Nyquist frequency", live=False,
          read_only_reason=_STRUCT),
    Param("N", 5, kind="int", low=1, high=50, doc="Oustaloup order (2N+1 zero/pole pairs)",
          live=False, read_only_reason=_STRUCT),
)

#: One schema per pitch law (defaults: Table 4-5).
PI_PARAMS = ParamSchema([KP, KI, T_TRACK], "pi")
FOPID_PARAMS = ParamSchema([KP.with_(default=8.2), KI.with_(default=3.0), DELTA.with_(default=0.7),
                            KD.with_(default=2.0), MU.with_(default=0.5), *_FO_OPTIONS], "fopid")
EM_FOPID_PARAMS = ParamSchema([KP.with_(default=5.5), KI.with_(default=2.1), DELTA.with_(default=0.8),
                               KD.with_(default=1.8), MU.with_(default=0.45), GAMMA, UPSILON,
                               *_FO_OPTIONS], "em_fopid")
LAW_PARAMS: Mapping[str, ParamSchema] = {"pi": PI_PARAMS, "fopid": FOPID_PARAMS, "em_fopid": EM_FOPID_PARAMS}
#: The tuned / node-declared gains of each law (what ``windftc tune`` searches).
LAW_GAINS: Mapping[str, Tuple[str, ...]] = {
    "pi": ("kp", "ki"), "fopid": ("kp", "ki", "delta", "kd", "mu"),
    "em_fopid": ("kp", "ki", "delta", "kd", "mu", "gamma", "upsilon")}
#: Keys a preset in pitch_controller.yaml must give (a preset gives all of a law's gains).
_REQUIRED = LAW_GAINS

#: Envelope of the collective pitch controller (Remark 4-2, Table 4-4).
PITCH_ENVELOPE = ParamSchema([
    Param("dt", 0.01, unit="s", low=1e-5, high=1.0, doc="sample time at which the gains hold",
          live=False, read_only_reason="the gains hold at this sample time"),
    Param("omega_nom", _fact("omega_nom"), unit="rad/s", low=1.0, high=1000.0,
          doc="nominal generator speed (Table 4-4; default: the turbine file's)"),
    Param("beta_min_deg", _fact("beta_min_deg"), unit="rad", file_unit="deg", scale=DEG, low=-10.0, high=10.0,
          doc="pitch angle lower limit (Remark 4-2)"),
    Param("beta_max_deg", _fact("beta_max_deg"), unit="rad", file_unit="deg", scale=DEG, low=10.0, high=95.0,
          doc="pitch angle upper limit (Remark 4-2)"),
    Param("beta_fine_deg", 0.0, unit="rad", file_unit="deg", scale=DEG, low=-10.0, high=10.0,
          doc="fine pitch: the law's lower output limit (region II parking pitch)"),
    Param("rate_max_deg_s", _fact("rate_max_deg_s"), unit="rad/s", file_unit="deg/s", scale=DEG, low=0.1, high=50.0,
          doc="pitch rate limit (Remark 4-2)"),
], "pitch_controller")


def law_fields(law: str, required: bool = False, si: bool = False) -> Dict[str, Field]:
    """Validation fields of one law's parameters (missing keys stay ``None``).

    ``required``: the preset keys of pitch_controller.yaml are required.
    ``si``: for programmatic SI mappings (:func:`~windftc_control.fopid.make_fopid`):
    the gains' file-unit range does not apply to SI values, so it is dropped.
    """
    from dataclasses import replace

    import math

    out = {}
    for name, p in LAW_PARAMS[law].items():
        f = replace(p.field(), required=required and name in _REQUIRED[law], default=None)
        if si and p.scale != 1.0:
            f = replace(f, low=-math.inf, high=math.inf)
        out[name] = f
    return out


def all_gain_fields() -> Dict[str, Field]:
    """Union of every law's fields (for the scenario's ``controllers.pitch.gains``)."""
    out: Dict[str, Field] = {}
    for law in LAW_PARAMS:
        out.update(law_fields(law))
    return out


def resolve_law(law: str, *layers: Optional[Mapping[str, Any]], file=None,
                prefix: str = "") -> Dict[str, Any]:
    """A law's full parameter set in file units: schema defaults, then each layer."""
    return LAW_PARAMS[law].resolve(*layers, file=file, prefix=prefix)


# ------------------------------------------------------------------- torque
TORQUE_PARAMS = ParamSchema([
    Param("k_opt", _fact("k_opt_table"), unit="N*m/(rad/s)^2", low=1e-6, high=1e3,
          doc="region II MPPT gain on generator speed (Table 4-4)"),
    Param("p_rated", _fact("P_r"), unit="W", low=1.0, high=2e7, doc="rated electrical power P_r"),
    Param("eta_g", _fact("eta_g"), unit="1", low=0.5, high=1.0, doc="generator efficiency, P_g = eta_g*T_g*omega_g"),
    Param("omega_nom", _fact("omega_nom"), unit="rad/s", low=1.0, high=1000.0,
          doc="nominal generator speed (default: the turbine file's)"),
    Param("omega_delta", 15.0, unit="rad/s", low=0.0, high=500.0,
          doc="leave region III below omega_nom - omega_delta (and fine pitch)"),
    Param("beta_fine_deg", 0.0, unit="rad", file_unit="deg", scale=DEG, low=-10.0, high=10.0,
          doc="fine pitch"),
    Param("beta_active_deg", 0.5, unit="rad", file_unit="deg", scale=DEG, low=0.0, high=10.0,
          doc="mean pitch above fine pitch + this = pitch active (region III)"),
    Param("t_blend", 1.0, unit="s", low=0.0, high=60.0, doc="region weight ramps 0 <-> 1 in this time"),
    Param("tau_min", 0.0, unit="N*m", low=-1e5, high=1e5, doc="torque reference lower limit"),
    Param("tau_max", 36000.0, unit="N*m", low=0.0, high=1e5, doc="torque reference upper limit"),
    Param("tau_rate_max", 20000.0, unit="N*m/s", low=1.0, high=1e8, doc="torque reference rate limit"),
    Param("omega_min", 10.0, unit="rad/s", low=1e-3, high=1000.0, doc="floor of omega in P/omega"),
    Param("dt", 0.01, unit="s", low=1e-5, high=1.0, doc="sample time (the scenario's dt is used)",
          live=False, read_only_reason="filters are discretised at dt"),
    Param("speed_filter_freq", 5.0, unit="rad/s", low=0.0, high=100.0,
          doc="2nd-order low-pass corner of omega_g for both laws and the region logic, 0 = off",
          live=False, read_only_reason="filter coefficients are set at start"),
    Param("speed_filter_zeta", 0.7, low=0.05, high=5.0, doc="damping ratio of the speed low-pass",
          live=False, read_only_reason="filter coefficients are set at start"),
    Param("dtd_gain", 300.0, unit="N*m*s/rad", low=0.0, high=1e5,
          doc="drivetrain damper gain dtd_gain*BP(s)*omega_g, 0 = off"),
    Param("dtd_freq", 28.2, unit="rad/s", low=0.1, high=300.0,
          doc="drivetrain damper band-pass centre (shaft torsional mode)",
          live=False, read_only_reason="filter coefficients are set at start"),
    Param("dtd_zeta", 0.2, low=0.01, high=5.0, doc="damping ratio of the damper band-pass",
          live=False, read_only_reason="filter coefficients are set at start"),
], "torque_controller")
#: Keys torque_controller.yaml must give (the filter keys are optional).
TORQUE_REQUIRED = tuple(n for n in tuple(TORQUE_PARAMS)[:13] if n not in TORQUE_TURBINE_FACTS and n != "dt")

# ------------------------------------------------------------------- observer
OBSERVER_PARAMS = ParamSchema([
    Param("sigma_beta_deg", 0.2, unit="rad", file_unit="deg", scale=DEG, low=1e-6, high=10.0,
          doc="pitch sensor noise std (Odgaard 2013)"),
    Param("sigma_omega_r", 0.025, unit="rad/s", low=1e-9, high=10.0, doc="rotor speed encoder noise std"),
    Param("sigma_omega_g", 0.05, unit="rad/s", low=1e-9, high=100.0, doc="generator speed encoder noise std"),
    Param("n_gb", 95.0, low=1.0, high=1000.0, doc="gearbox ratio, omega_g = n_gb*omega_r (Table 4-4)"),
    Param("alpha", 0.1, low=1e-4, high=1.0, doc="EWMA weight of the residual filters"),
    Param("k_detect", 6.0, low=1.0, high=100.0, doc="detection threshold [sigmas of the smoothed residual]"),
    Param("k_release", 3.0, low=0.1, high=100.0, doc="fault ends below this many sigmas"),
    Param("k_fast", 5.0, low=1.0, high=1000.0, doc="above k_fast x threshold confirm after n_fast samples"),
    Param("n_detect", 10, kind="int", unit="samples", low=1, high=100000, doc="persistence above the threshold"),
    Param("n_fast", 2, kind="int", unit="samples", low=1, high=100000, doc="persistence above k_fast x threshold"),
    Param("n_release", 100, kind="int", unit="samples", low=1, high=1000000,
          doc="flag hold after the last fault evidence"),
    Param("frozen_samples", 25, kind="int", unit="samples", low=0, high=1000000,
          doc="unchanged value this long while the partner moves = stuck (0 = off)"),
    Param("cusum_drift", 2.0, low=0.1, high=100.0,
          doc="CUSUM reference drift nu [sigmas of the raw pair residual]: tuned to jumps >= 2 nu"),
    Param("cusum_h", 6.0, low=0.0, high=1000.0,
          doc="CUSUM decision level h [sigmas] (0 = off); mean time between false alarms "
              "~ exp(2 nu (h + 1.166)) / (2 nu^2) samples per pair (Siegmund)"),
], "sensor_observer")


def required_fields(schema: ParamSchema, required=None) -> Dict[str, Field]:
    """File validation fields of ``schema``: keys in ``required`` (default all) must be given."""
    req = tuple(schema) if required is None else tuple(required)
    return {n: (p.field(required=True) if n in req else p.field()) for n, p in schema.items()}


__all__ = ["PITCH_TURBINE_FACTS", "TORQUE_TURBINE_FACTS", "PI_PARAMS", "FOPID_PARAMS", "EM_FOPID_PARAMS", "LAW_PARAMS", "LAW_GAINS", "PITCH_ENVELOPE",
           "TORQUE_PARAMS", "TORQUE_REQUIRED", "OBSERVER_PARAMS", "law_fields", "all_gain_fields",
           "resolve_law", "required_fields", "METHODS"]
