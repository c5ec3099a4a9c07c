"""Build the plant of a scenario (shared by the plant node and the in-process runner)."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Optional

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


def plant_component(scenario, **overrides) -> TurbineComponent:
    """The reset :class:`TurbineComponent` of a :class:`~windftc_interfaces.scenario.Scenario`.

    Its tables cover the scenario's samples ``t_0 .. t_{n_steps}``.  ``overrides``:
    ``seed``, ``dt``, ``substeps``, ``n_samples``, ``t0``, ``turbine``, ``wind``
    (same meaning as the scenario fields / :class:`TurbineComponent` arguments).
    """
    known = {"seed", "dt", "substeps", "n_samples", "t0", "turbine", "wind"}
    bad = set(overrides) - known
    if bad:
        raise TypeError(f"plant_component: unknown overrides {sorted(bad)} (known: {sorted(known)})")
    o = dict(overrides)
    params, wind_field = _load(o.pop("turbine", scenario.turbine), o.pop("wind", scenario.wind),
                               scenario.source)
    dt = float(o.pop("dt", scenario.dt))
    n_steps = int(round(scenario.duration / dt)) if "dt" in overrides else scenario.n_steps
    return TurbineComponent(params, wind_field, seed=o.pop("seed", scenario.seed), dt=dt,
                            substeps=o.pop("substeps", 1),
                            n_samples=o.pop("n_samples", n_steps + 1), t0=o.pop("t0", 0.0))
