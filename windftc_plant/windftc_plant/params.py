"""Parameters of the 4.8 MW benchmark turbine, loaded from a validated YAML file.

The file (``config/benchmark_4p8mw.yaml``) holds thesis Table 4-4 (l.2236),
the benchmark constants of Odgaard et al. (2013) the thesis omits (B_r,
eta_g, P_r, sensor noise), the pitch limits of Remark 4-2 and the Cp
coefficients of eq. ``Equation_4_``.  Degrees appear only in keys ending in
``_deg``/``_deg_s`` and are converted to radians here, once.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Optional, Tuple

import numpy as np

from windftc_interfaces.config import ConfigError, Field, load_yaml, validate
from windftc_interfaces.paths import config_path
from windftc_interfaces.schema import Param, ParamSchema

from .aero import cp_max_search

DEG = math.pi / 180.0
DEFAULT_FILE = "benchmark_4p8mw.yaml"
#: Values of ``pitch.realisation`` (index = the kernel's flag ``pitch_benchmark``).
REALISATIONS = ("physical", "benchmark")

_POS = 1e-12  # lower bound of the strictly positive constants


def _p(name: str, default: float, unit: str, doc: str, low: float = _POS, high: float = math.inf,
       **kw) -> Param:
    return Param(name, default, unit, doc, low=low, high=high, live=False,
                 read_only_reason="turbine constant (edit the turbine file)", **kw)


#: The turbine file, one :class:`~windftc_interfaces.schema.ParamSchema` per section
#: (file key -> schema).  Defaults are the shipped benchmark values.
SECTIONS: Dict[str, ParamSchema] = {
    "rotor": ParamSchema([
        _p("radius", 57.5, "m", "rotor radius R, Table 4-4"),
        _p("air_density", 1.225, "kg/m^3", "air density rho, Table 4-4"),
        _p("hub_height", 90.0, "m", "hub height H (shear, eq. GrindEQ__4-27_)"),
        _p("tower_radius", 2.0, "m", "tower radius a at blade-tip height (tower shadow)"),
        _p("tower_distance", 6.0, "m", "rotor plane to tower axis x (tower shadow)"),
    ], "rotor"),
    "cp_coefficients": ParamSchema([
        _p(f"C{i + 1}", v, "1", f"Cp fit coefficient C{i + 1}, eq. Equation_4_/Equation_6_",
           low=-math.inf)
        for i, v in enumerate((0.5176, 116.0, 0.4, 5.0, 21.0, 0.0068, 0.08, 0.035))
    ], "cp_coefficients"),
    "drivetrain": ParamSchema([
        _p("J_r", 55.0e6, "kg*m^2", "rotor inertia J_R, eq. GrindEQ__4-7_"),
        _p("J_g", 390.0, "kg*m^2", "generator inertia J_G, eq. GrindEQ__4-7_"),
        _p("K_ls", 2.7e9, "N*m/rad", "low-speed shaft stiffness K, eq. GrindEQ__4-7_"),
        _p("D_ls", 775.49, "N*m*s/rad", "low-speed shaft damping D, eq. GrindEQ__4-7_", low=0.0),
        _p("B_r", 7.11, "N*m*s/rad", "rotor viscous friction B_R (benchmark)", low=0.0),
        _p("B_g", 45.6, "N*m*s/rad", "generator viscous friction B_G (benchmark)", low=0.0),
        _p("N_gb", 95.0, "1", "gearbox ratio N", low=1.0),
        _p("eta_dt", 0.97, "1", "drivetrain efficiency", high=1.0),
    ], "drivetrain"),
    "generator": ParamSchema([
        _p("alpha_gc", 50.0, "rad/s", "converter bandwidth alpha_gc, eq. GrindEQ__4-9_"),
        _p("eta_g", 0.98, "1", "generator efficiency in P_g = eta_g T_g omega_g", high=1.0),
        _p("P_r", 4.8e6, "W", "rated power"),
        _p("omega_nom", 162.0, "rad/s", "nominal generator speed"),
        _p("k_opt_table", 1.2171, "N*m*s^2", "K_opt as printed in Table 4-4 (reference only)"),
    ], "generator"),
    "pitch": ParamSchema([
        _p("omega_n", 11.11, "rad/s", "fault-free pitch natural frequency, eq. GrindEQ__4-6_"),
        _p("zeta", 0.6, "1", "fault-free pitch damping ratio, eq. GrindEQ__4-6_"),
        _p("beta_min_deg", -3.0, "rad", "lower pitch angle limit (Remark 4-2)", low=-90.0,
           high=90.0, file_unit="deg", scale=DEG),
        _p("beta_max_deg", 90.0, "rad", "upper pitch angle limit (Remark 4-2)", low=-90.0,
           high=180.0, file_unit="deg", scale=DEG),
        _p("rate_max_deg_s", 8.0, "rad/s", "pitch rate limit (Remark 4-2)",
           file_unit="deg/s", scale=DEG),
        Param("realisation", "physical", "1",
              "state of the pitch model across a change of (omega_n, zeta): physical = angle and "
              "rate continuous; benchmark = the Odgaard et al. model's tf2ss state shared, angle "
              "jumps by omega_new^2/omega_old^2 (windftc_plant.pitch)",
              kind="str", choices=REALISATIONS, live=False,
              read_only_reason="turbine constant (edit the turbine file)"),
    ], "pitch"),
    "sensors": ParamSchema([
        _p("sigma_beta_deg", 0.2, "rad", "pitch sensor noise std. dev.", low=0.0,
           file_unit="deg", scale=DEG),
        _p("sigma_omega_r", 0.025, "rad/s", "rotor speed sensor noise std. dev.", low=0.0),
        _p("sigma_omega_g", 0.05, "rad/s", "generator speed sensor noise std. dev.", low=0.0),
        _p("sigma_tau_g", 90.0, "N*m", "generator torque sensor noise std. dev.", low=0.0),
        _p("sigma_p_g", 1000.0, "W", "power sensor noise std. dev.", low=0.0),
        _p("sigma_v_w", 0.5, "m/s", "anemometer noise std. dev. (chosen)", low=0.0),
    ], "sensors"),
}

#: All turbine constants as one flat schema (file order): what the plant
#: kernel's parameter vector packs (:meth:`TurbineParams.packed`).
TURBINE_SCHEMA = ParamSchema([p for sec in SECTIONS.values() for p in sec.values()], "turbine")

#: File key -> :class:`TurbineParams` field where they differ (the SI value).
FIELD_OF: Dict[str, str] = {
    "beta_min_deg": "beta_min", "beta_max_deg": "beta_max", "rate_max_deg_s": "beta_rate_max",
    "sigma_beta_deg": "sigma_beta", "realisation": "pitch_realisation",
}


def _check_cp(values) -> Optional[str]:
    for p, v in zip(SECTIONS["cp_coefficients"].values(), values):
        problem = p.check(v)
        if problem:
            return problem
    return None


def _file_schema() -> Dict[str, Field]:
    out: Dict[str, Field] = {}
    for name, sec in SECTIONS.items():
        if name == "cp_coefficients":
            out[name] = Field("list", length=len(sec), check=_check_cp,
                              doc="C1..C8 of eq. Equation_4_/Equation_6_")
        else:
            fields = sec.fields(required=True)
            if name == "pitch":  # optional: turbine files older than issue 18 are physical
                fields["realisation"] = sec["realisation"].field(required=False)
            out[name] = Field("dict", schema=fields)
    return out


#: Validation schema of the turbine file (derived from :data:`SECTIONS`).
SCHEMA: Dict[str, Field] = _file_schema()


@dataclass(frozen=True)
class TurbineParams:
    """All constants of the benchmark turbine in SI units (angles in rad).

    Derived quantities (``cp_max``, ``lambda_opt``, ``k_opt_rotor``,
    ``k_opt_gen``, ``tau_g_rated``, ``omega_r_nom``) are computed on load.
    """

    radius: float
    air_density: float
    hub_height: float
    tower_radius: float
    tower_distance: float
    cp_coefficients: Tuple[float, ...]
    J_r: float
    J_g: float
    K_ls: float
    D_ls: float
    B_r: float
    B_g: float
    N_gb: float
    eta_dt: float
    alpha_gc: float
    eta_g: float
    P_r: float
    omega_nom: float
    k_opt_table: float
    omega_n: float
    zeta: float
    beta_min: float
    beta_max: float
    beta_rate_max: float
    pitch_realisation: str
    sigma_beta: float
    sigma_omega_r: float
    sigma_omega_g: float
    sigma_tau_g: float
    sigma_p_g: float
    sigma_v_w: float
    # derived
    cp_max: float = 0.0
    lambda_opt: float = 0.0
    k_opt_rotor: float = 0.0
    k_opt_gen: float = 0.0
    tau_g_rated: float = 0.0
    omega_r_nom: float = 0.0
    source: str = "<memory>"

    def __post_init__(self):
        cp_max, lam = cp_max_search(self.cp_coefficients)
        # K_opt of l.1795: T = K_opt omega_r^2 is the optimal *aerodynamic* torque
        # at rotor speed; seen from the generator (T_g vs omega_g) divide by N^3.
        k_rot = 0.5 * self.air_density * math.pi * self.radius ** 5 * cp_max / lam ** 3
        derived = dict(
            cp_max=cp_max, lambda_opt=lam, k_opt_rotor=k_rot,
            k_opt_gen=k_rot / self.N_gb ** 3,
            tau_g_rated=self.P_r / (self.eta_g * self.omega_nom),
            omega_r_nom=self.omega_nom / self.N_gb,
        )
        for k, v in derived.items():
            object.__setattr__(self, k, v)

    # ------------------------------------------------------------------ loading
    @classmethod
    def from_dict(cls, data: Any, file: Optional[str | Path] = None) -> "TurbineParams":
        """Validate ``data`` (the YAML mapping) and build the parameters."""
        d = validate(data, SCHEMA, file)
        p = d["pitch"]
        if p["beta_min_deg"] >= p["beta_max_deg"]:
            raise ConfigError(file, "pitch.beta_max_deg", "must be larger than beta_min_deg")
        kw: Dict[str, Any] = {}
        for name, sec in SECTIONS.items():
            if name == "cp_coefficients":
                kw[name] = tuple(float(x) for x in d[name])
                continue
            for key, value in sec.to_si(d[name]).items():
                kw[FIELD_OF.get(key, key)] = value
        kw.setdefault("pitch_realisation", SECTIONS["pitch"]["realisation"].default)
        return cls(**kw, source=str(file) if file is not None else "<memory>")

    def si_values(self) -> Dict[str, float]:
        """``{file key: SI value}`` over :data:`TURBINE_SCHEMA`."""
        out: Dict[str, float] = {}
        for i, c in enumerate(self.cp_coefficients):
            out[f"C{i + 1}"] = c
        for name, sec in SECTIONS.items():
            if name != "cp_coefficients":
                for key in sec:
                    out[key] = getattr(self, FIELD_OF.get(key, key))
        return out

    def packed(self) -> np.ndarray:
        """The turbine constants as the float64 vector of :data:`TURBINE_SCHEMA` (SI)."""
        return TURBINE_SCHEMA.pack(self.si_values())

    @classmethod
    def load(cls, path: Optional[str | Path] = None) -> "TurbineParams":
        """Load a parameter file (default: the shipped benchmark file).

        Raises
        ------
        ConfigError
            naming the file and the offending dotted key.
        """
        path = Path(path) if path is not None else default_params_path()
        return cls.from_dict(load_turbine_file(path), path)

    def replace(self, **changes) -> "TurbineParams":
        """Copy with some base fields changed (derived values recomputed)."""
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> Dict[str, Any]:
        """All fields (SI) as a plain dict, e.g. for recording with a run."""
        return dataclasses.asdict(self)


def load_turbine_file(path: str | Path, _seen: Tuple[Path, ...] = ()) -> Any:
    """A turbine file's mapping with its ``base:`` file merged underneath (not validated).

    ``base: <file>`` (resolved next to the file, then among the shipped files)
    names a turbine file whose sections this one overrides key by key, so a
    variant (``odgaard2013_4p8mw.yaml``) states only what differs.
    """
    path = Path(path)
    raw = load_yaml(path)
    if not isinstance(raw, dict) or "base" not in raw:
        return raw
    raw = dict(raw)
    name = raw.pop("base")
    if not isinstance(name, str):
        raise ConfigError(path, "base", f"expected a turbine file name, got {name!r}")
    cand = path.parent / name
    base_path = cand if cand.is_file() else config_path("windftc_plant", name)
    if not base_path.is_file():
        raise ConfigError(path, "base", f"no turbine file {name!r} next to it or shipped")
    if base_path.resolve() in _seen + (path.resolve(),):
        raise ConfigError(path, "base", f"{name!r} includes itself")
    base = load_turbine_file(base_path, _seen + (path.resolve(),))
    if not isinstance(base, dict):
        raise ConfigError(base_path, "<root>", "expected a mapping")
    out = dict(base)
    for key, value in raw.items():
        out[key] = ({**base[key], **value} if isinstance(value, dict) and isinstance(base.get(key), dict)
                    else value)
    return out


def default_params_path() -> Path:
    """Path of the shipped ``benchmark_4p8mw.yaml``."""
    return config_path("windftc_plant", DEFAULT_FILE)
