"""Build a scenario's controllers and observer (shared by the nodes and the in-process runner).

The scenario's ``controllers`` mapping selects them::

    controllers:
      pitch:    {algorithm: pi | fopid | em_fopid, params_file: <yaml>, gains: {kp: ..}}
      torque:   {params_file: <yaml>}
      observer: {params_file: <yaml>, enabled: true}

``gains`` are in file units (kp/ki/kd in deg of pitch per rad/s, as in
``pitch_controller.yaml``) and are checked against the chosen law's schema
(:mod:`windftc_control.schemas`); they are converted to SI once, here.

The diagram's blocks name the component factories :func:`pitch_component`,
:func:`torque_component` and :func:`observer_component`.  Components start
bumplessly from their first input sample (the pitch law's integrator at the
measured pitch, the torque rate limiter at the measured torque); graph nodes
and the in-process runner share this rule, which keeps the two runs identical.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Tuple, Union

import numpy as np

from windftc_interfaces.config import ConfigError, Field, validate

from windftc_faults.injector import SCHEMA as INJECTOR_SCHEMA

from .observer import PassThroughObserverComponent, SensorObserverComponent, load_observer_file
from .pitch import PitchComponent, envelope_file_values, file_preset, load_pitch_file
from .schemas import (LAW_PARAMS, OBSERVER_PARAMS, PITCH_ENVELOPE, PITCH_TURBINE_FACTS, TORQUE_PARAMS,
                      TORQUE_TURBINE_FACTS, all_gain_fields)
from .torque import TorqueComponent, load_torque_file

SCHEMA = {
    "pitch": Field("dict", required=False, default={}, schema={
        "algorithm": Field("str", required=False, default="pi", choices=tuple(LAW_PARAMS)),
        "params_file": Field("str", required=False),
        "gains": Field("dict", required=False, schema=all_gain_fields()),
    }),
    "torque": Field("dict", required=False, default={}, schema={
        "params_file": Field("str", required=False)}),
    "observer": Field("dict", required=False, default={}, schema={
        "params_file": Field("str", required=False),
        "enabled": Field("bool", required=False, default=True)}),
}


def controllers_config(spec: Optional[Mapping[str, Any]], file=None) -> dict:
    """Validate a scenario's ``controllers`` mapping (ConfigError names file and key).

    ``pitch.gains`` must be parameters of ``pitch.algorithm``'s schema.
    """
    out = validate(spec or {}, SCHEMA, file, "controllers")
    p = out["pitch"]
    if p.get("gains"):
        p["gains"] = {k: v for k, v in p["gains"].items() if v is not None}
        _check_gains(p["algorithm"], p["gains"], file)
    return out


def _check_gains(algorithm: str, gains: Mapping[str, Any], file, prefix="controllers.pitch.gains"):
    LAW_PARAMS[algorithm].resolve(gains, file=file, prefix=prefix)


def _path(p: Optional[str], base: Optional[Path]) -> Optional[Path]:
    if p is None:
        return None
    q = Path(p)
    return q if q.is_absolute() or base is None or not (base / q).is_file() else base / q


def _base(scenario) -> Optional[Path]:
    return Path(scenario.source).parent if getattr(scenario, "source", None) else None


# ------------------------------------------------------------------ turbine facts
def turbine_facts(scenario, facts: Mapping[str, str]) -> Dict[str, Any]:
    """Controller parameters that are turbine facts, from the scenario's turbine file (file units).

    ``facts`` maps controller parameter -> turbine file key
    (:data:`~windftc_control.schemas.PITCH_TURBINE_FACTS`, ``TORQUE_TURBINE_FACTS``).
    """
    from windftc_plant.factory import resolve_turbine_file
    from windftc_plant.params import TURBINE_SCHEMA, TurbineParams

    si = TurbineParams.load(resolve_turbine_file(scenario.turbine, _base(scenario))).si_values()
    return {name: TURBINE_SCHEMA[key].from_si(si[key]) for name, key in facts.items()}


def _given(path: Optional[Path]) -> frozenset:
    """Keys a controller file sets itself (a turbine fact it gives overrides the turbine's)."""
    from windftc_interfaces.config import load_yaml

    raw = load_yaml(path) if path is not None else None
    return frozenset(raw) if isinstance(raw, Mapping) else frozenset()


def _unless_given(facts: Optional[Mapping[str, Any]], path: Optional[Path]) -> Dict[str, Any]:
    given = _given(path)
    return {k: v for k, v in (facts or {}).items() if k not in given}


# ------------------------------------------------------------------ components
def _pitch(controllers: Mapping[str, Any], dt: float, base: Optional[Path], file,
           algorithm: Optional[str] = None, gains: Optional[Mapping[str, Any]] = None,
           envelope: Optional[Mapping[str, Any]] = None,
           facts: Optional[Mapping[str, Any]] = None) -> PitchComponent:
    c = controllers_config(controllers, file)["pitch"]
    algo = algorithm or c["algorithm"]
    if algo not in LAW_PARAMS:
        raise ConfigError(file, "controllers.pitch.algorithm",
                          f"unknown pitch algorithm {algo!r} (known: {', '.join(LAW_PARAMS)})")
    from .pitch import default_config_path as pitch_default

    ppath = _path(c["params_file"], base) or pitch_default()
    pfile = load_pitch_file(ppath)
    scenario_gains = c.get("gains") if algo == c["algorithm"] else None
    values = LAW_PARAMS[algo].resolve(file_preset(pfile, algo), scenario_gains, gains,
                                      file=file, prefix="controllers.pitch.gains")
    env = {**envelope_file_values(pfile), **_unless_given(facts, ppath), **dict(envelope or {})}
    if "dt" not in _given(ppath):
        env["dt"] = dt  # the gains hold at the scenario's sample time
    if abs(env["dt"] - dt) > 1e-12:
        raise ConfigError(file, "dt", f"pitch gains hold at dt={env['dt']:g} s, scenario has {dt:g} s")
    comp = PitchComponent(algo, LAW_PARAMS[algo].to_si(values), PITCH_ENVELOPE.to_si(env))
    comp.reset()
    return comp


def _torque(controllers: Mapping[str, Any], dt: float, base: Optional[Path], file,
            values: Optional[Mapping[str, Any]] = None,
            facts: Optional[Mapping[str, Any]] = None) -> TorqueComponent:
    c = controllers_config(controllers, file)["torque"]
    from .torque import default_config_path as torque_default

    tpath = _path(c["params_file"], base) or torque_default()
    cfg = {**load_torque_file(tpath), **_unless_given(facts, tpath), **(values or {})}
    cfg["dt"] = dt
    comp = TorqueComponent(TORQUE_PARAMS.to_si(cfg))
    comp.reset()
    return comp


def turbine_noise(scenario) -> dict:
    """The observer's noise sigmas (file units) from the scenario's turbine file, their home.

    The plant draws its sensor noise from the same numbers, so a turbine file
    with other noise (``odgaard2013_4p8mw.yaml``) moves the observer's
    thresholds with it.
    """
    import math

    from windftc_plant.factory import resolve_turbine_file
    from windftc_plant.params import TurbineParams

    tp = TurbineParams.load(resolve_turbine_file(scenario.turbine, _base(scenario)))
    return {"sigma_beta_deg": math.degrees(tp.sigma_beta), "sigma_omega_r": tp.sigma_omega_r,
            "sigma_omega_g": tp.sigma_omega_g}


def observer_file_values(scenario) -> dict:
    """``sensor_observer.yaml`` (or the scenario's observer file) with the turbine's noise sigmas."""
    c = controllers_config(scenario.controllers, scenario.source)["observer"]
    return {**load_observer_file(_path(c["params_file"], _base(scenario))), **turbine_noise(scenario)}


def _observer(controllers: Mapping[str, Any], base: Optional[Path], file,
              values: Optional[Mapping[str, Any]] = None, noise: Optional[Mapping[str, Any]] = None):
    c = controllers_config(controllers, file)["observer"]
    if not c["enabled"]:
        return PassThroughObserverComponent()
    cfg = {**load_observer_file(_path(c["params_file"], base)), **(noise or {}), **(values or {})}
    comp = SensorObserverComponent(OBSERVER_PARAMS.to_si(cfg))
    comp.reset()
    return comp


def pitch_component(scenario, algorithm: Optional[str] = None,
                    gains: Optional[Mapping[str, Any]] = None, **params: Any) -> PitchComponent:
    """The scenario's pitch controller, reset.

    ``algorithm`` overrides ``controllers.pitch.algorithm``; ``gains`` and
    ``params`` (file units, e.g. the pitch node's ROS parameters: law gains
    or envelope entries by their schema names) override the preset and the
    scenario's values.  Read back with ``component.effective_params()``.
    """
    g = {**dict(gains or {}), **{k: v for k, v in params.items() if k not in PITCH_ENVELOPE}}
    env = {k: v for k, v in params.items() if k in PITCH_ENVELOPE}
    return _pitch(scenario.controllers, scenario.dt, _base(scenario), scenario.source, algorithm,
                  g or None, env, turbine_facts(scenario, PITCH_TURBINE_FACTS))


def torque_component(scenario, values: Optional[Mapping[str, Any]] = None, **params: Any) -> TorqueComponent:
    """The scenario's torque controller (at the scenario's ``dt``), reset.

    ``values`` / ``params`` (file units) override entries of the parameter file.
    """
    if "dt" in params and abs(float(params["dt"]) - scenario.dt) > 1e-15:
        raise ValueError(f"dt is the scenario's ({scenario.dt:g} s)")
    return _torque(scenario.controllers, scenario.dt, _base(scenario), scenario.source,
                   {**dict(values or {}), **params}, turbine_facts(scenario, TORQUE_TURBINE_FACTS))


def observer_component(scenario, values: Optional[Mapping[str, Any]] = None, **params: Any):
    """The scenario's sensor observer (or the pass-through one when disabled), reset."""
    return _observer(scenario.controllers, _base(scenario), scenario.source,
                     {**dict(values or {}), **params}, turbine_noise(scenario))


def injector_component(scenario, base_dir=None, **params: Any):
    """The diagram's ``fault_injector`` block: the scenario's fault windows on the turbine's
    nominal pitch actuator and drivetrain efficiency (:func:`turbine_nominals`); ``params`` override it."""
    from windftc_faults.injector import injector_component as build

    return build(scenario, **{**turbine_nominals(scenario, base_dir), **params})


def turbine_nominals(scenario, base_dir: Optional[Union[str, Path]] = None) -> Dict[str, float]:
    """``{'omega_n0', 'zeta0', 'eta_dt0'}`` of the scenario's turbine file (pitch.omega_n, pitch.zeta,
    drivetrain.eta_dt).

    The file is resolved as the plant resolves it
    (:func:`windftc_plant.factory.resolve_turbine_file`, relative to the
    scenario file's directory first), so plant and injector read the same file.
    """
    from windftc_plant.factory import resolve_turbine_file
    from windftc_plant.params import TurbineParams

    if base_dir is None and getattr(scenario, "source", None):
        base_dir = Path(scenario.source).parent
    path = resolve_turbine_file(scenario.turbine, Path(base_dir) if base_dir else None)
    tp = TurbineParams.load(path)
    out = {}
    for name, key, value in (("omega_n0", "pitch.omega_n", tp.omega_n), ("zeta0", "pitch.zeta", tp.zeta),
                             ("eta_dt0", "drivetrain.eta_dt", tp.eta_dt)):
        problem = INJECTOR_SCHEMA[name].check(value)
        if problem:
            raise ConfigError(path, key, problem)
        out[name] = float(value)
    return out



# ------------------------------------------------------------ tuple adapters
class TupleStep:
    """A component behind the tuple API ``reset()`` / ``step(values) -> tuple``.

    For callers that still pass tuples per sample (one output port: a tuple of
    floats; several: a tuple of tuples).  ``component`` (alias ``controller``)
    is the wrapped component.
    """

    def __init__(self, component):
        self.component = self.controller = component

    def reset(self) -> None:
        self.component.reset()

    def step(self, values) -> Tuple:
        x = np.asarray(values, dtype=np.float64)
        outs = self.component.step(0.0, x)
        if len(outs) == 1:
            return tuple(outs[0].tolist())
        return tuple(tuple(o.tolist()) for o in outs)


def build_pitch(cfg: Mapping[str, Any], dt: float, base: Optional[Path] = None, file=None) -> TupleStep:
    """Tuple-API pitch controller from a ``controllers`` mapping (see :func:`pitch_component`)."""
    return TupleStep(_pitch(cfg, dt, base, file))


def build_torque(cfg: Mapping[str, Any], dt: float, base: Optional[Path] = None, file=None) -> TupleStep:
    """Tuple-API torque controller from a ``controllers`` mapping (see :func:`torque_component`)."""
    return TupleStep(_torque(cfg, dt, base, file))


def build_observer(cfg: Mapping[str, Any], base: Optional[Path] = None, file=None) -> TupleStep:
    """Tuple-API observer from a ``controllers`` mapping (see :func:`observer_component`)."""
    return TupleStep(_observer(cfg, base, file))


__all__ = ["SCHEMA", "controllers_config", "pitch_component", "torque_component", "observer_component",
           "injector_component", "turbine_nominals",
           "observer_file_values", "turbine_noise",
           "TupleStep", "build_pitch", "build_torque", "build_observer"]
