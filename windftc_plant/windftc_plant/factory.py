"""Build the plant of a scenario (shared by the plant node and the in-process runner)."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, Mapping, Optional

from windftc_interfaces.paths import config_path

from .params import TurbineParams
from .turbine import BenchmarkTurbine, TurbineComponent
from .wind import WindField


def resolve_turbine_file(name: str, base_dir: Optional[Path] = None) -> Path:
    """A turbine parameter file by path, relative to ``base_dir``, or shipped name."""
    p = Path(name)
    for cand in ([p] if p.is_absolute() else
                 ([Path(base_dir) / p] if base_dir else []) + [config_path("windftc_plant", name), p]):
        if cand.is_file():
            return cand
    return p  # TurbineParams.load names the missing file


def _load(turbine: str, wind: Mapping[str, Any], scenario_file: Optional[str]):
    base = Path(scenario_file).parent if scenario_file else None
    params = TurbineParams.load(resolve_turbine_file(turbine, base))
    wind_field = WindField.from_spec(wind, params, file=scenario_file, base_dir=base)
    return params, wind_field


def build_plant(turbine: str, wind: Mapping[str, Any], seed: int, dt: float,
                scenario_file: Optional[str] = None, n_samples: Optional[int] = None,
                substeps: int = 1) -> BenchmarkTurbine:
    """The :class:`BenchmarkTurbine` of a scenario, reset to its initial operating point.

    ``n_samples`` sizes the tables up front (they also grow on demand).
    """
    params, wind_field = _load(turbine, wind, scenario_file)
    kw = {} if n_samples is None else {"n_samples": n_samples}
    comp = TurbineComponent(params, wind_field, seed=seed, dt=dt, substeps=substeps, **kw)
    return BenchmarkTurbine(params, wind_field, component=comp)


#: Turbine-file keys the plant does not compute with (a start-up value would be ignored).
NOT_PLANT_INPUTS = {
    "omega_n": "the pitch dynamics come from the fault injector's plant_params (its omega_n0)",
    "zeta": "the pitch dynamics come from the fault injector's plant_params (its zeta0)",
    "P_r": "a controller fact (rated power), not used by the plant",
    "omega_nom": "a controller fact (nominal speed), not used by the plant",
    "k_opt_table": "reference only (Table 4-4), not used by the plant",
}


def _with_turbine_values(params: TurbineParams, values: Mapping[str, Any]) -> TurbineParams:
    """``params`` with turbine-file keys (file units, :data:`~.params.TURBINE_SCHEMA`) replaced."""
    from .params import FIELD_OF, SECTIONS, TURBINE_SCHEMA

    changes: Dict[str, Any] = {}
    cp = list(params.cp_coefficients)
    for key, value in values.items():
        if key in NOT_PLANT_INPUTS:
            raise ValueError(f"plant: {key} is not a plant input: {NOT_PLANT_INPUTS[key]}")
        par = TURBINE_SCHEMA[key]
        problem = par.check(value)
        if problem:
            raise ValueError(f"plant: {problem}")
        if key in SECTIONS["cp_coefficients"]:
            cp[int(key[1:]) - 1] = float(value)
        elif key == "realisation":
            changes["pitch_realisation"] = str(value)
        else:
            changes[FIELD_OF.get(key, key)] = par.si(value)
    if tuple(cp) != params.cp_coefficients:
        changes["cp_coefficients"] = tuple(cp)
    return params.replace(**changes) if changes else params


def plant_component(scenario, **overrides) -> TurbineComponent:
    """The reset :class:`TurbineComponent` of a :class:`~windftc_interfaces.scenario.Scenario`.

    Its tables cover the scenario's samples ``t_0 .. t_{n_steps}``.  ``overrides``:
    ``seed``, ``dt``, ``substeps``, ``n_samples``, ``t0``, ``turbine``, ``wind``
    (same meaning as the scenario fields / :class:`TurbineComponent` arguments), and
    any turbine-file key by its schema name in file units (``J_g=400``, the path of a
    scenario's ``blocks: {plant: ...}``, ``--set plant.J_g=400`` and the plant node's
    ``-p J_g:=400``) except :data:`NOT_PLANT_INPUTS`.
    """
    from .params import TURBINE_SCHEMA

    known = {"seed", "dt", "substeps", "n_samples", "t0", "turbine", "wind"}
    values = {k: v for k, v in overrides.items() if k in TURBINE_SCHEMA}
    bad = set(overrides) - known - set(values)
    if bad:
        raise TypeError(f"plant_component: unknown overrides {sorted(bad)} (known: {sorted(known)} "
                        "and the turbine file's keys)")
    o = {k: v for k, v in overrides.items() if k in known}
    params, wind_field = _load(o.pop("turbine", scenario.turbine), o.pop("wind", scenario.wind),
                               scenario.source)
    params = _with_turbine_values(params, values)
    dt = float(o.pop("dt", scenario.dt))
    n_steps = int(round(scenario.duration / dt)) if "dt" in overrides else scenario.n_steps
    return TurbineComponent(params, wind_field, seed=o.pop("seed", scenario.seed), dt=dt,
                            substeps=o.pop("substeps", 1),
                            n_samples=o.pop("n_samples", n_steps + 1), t0=o.pop("t0", 0.0))
