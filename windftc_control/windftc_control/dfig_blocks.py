"""Chapter 6 in the diagram: the observer, current-controller and speed-controller blocks.

Factories ``module:function(scenario, **overrides)`` of the ``ch6`` diagram
(:data:`windftc_interfaces.diagram.CH6`); the compiled cores are
:mod:`.current_observer` and :mod:`.dfig_control`.  The scenario's
``controllers`` mapping selects the laws::

    controllers:
      current: {kind: ftsmc}        # ftsmc | fsmc (Li et al. 2020 baseline), + gains
      observer: {kind: ase}         # ase (O1) | smo (O2), + parameters
      speed: {}                     # FTSMC speed-loop gains (eqs. 6-35..6-37)

Multi-rate: the diagram's base rate is the current loop's (scenario ``dt`` =
2e-4 s, 5 kHz).  The speed controller's block declares its period as its own
``dt`` parameter (the speed-loop sample time of eqs. 6-35..6-37, 0.01 s); the
diagram's schedule (:meth:`windftc_interfaces.diagram.Diagram.schedule`)
steps it on every 50th sample and holds its output in between, in the fused
loop and in the graph alike: its kernel is the plain FTSMC law
(:func:`~.dfig_control.speed_output`) and knows nothing of the base rate.

The observer reads the rotor voltage applied over the last interval from the
``v_dr_m, v_qr_m`` channels of ``dfig_sensors`` (the plant echoes the voltage
it integrated), which keeps the diagram free of an algebraic loop.
"""
from __future__ import annotations

from typing import Any, Dict, Mapping

import numpy as np
from numba import njit

from windftc_interfaces.component import Component
from windftc_plant.dfig import O_VDR_M, O_VQR_M

from .current_observer import (ASE_SCHEMA, SMO_SCHEMA, AlgebraicEstimator, SlidingModeObserver,
                               ase_output, smo_output)
from .dfig_control import CurrentController, SpeedController, speed_output

_OBSERVERS = {"ase": AlgebraicEstimator, "smo": SlidingModeObserver}


def _section(scenario, name: str) -> Dict[str, Any]:
    sec = (getattr(scenario, "controllers", None) or {}).get(name) or {}
    if not isinstance(sec, Mapping):
        raise ValueError(f"scenario {scenario.name}: controllers.{name} must be a mapping")
    return dict(sec)


def _gains(scenario, value, key: str) -> Dict[str, Any]:
    """A gain mapping given inline or as the name of a tuning result file.

    A string names a ``windftc.studies.ch6.tune`` result (``tuned_ch6_*.yaml``): next
    to the scenario file, else in ``windftc_control``'s config folder; its
    ``gains`` are used, so the recorded file is the one home of the tuned values.
    """
    if value is None or isinstance(value, Mapping):
        return dict(value or {})
    if not isinstance(value, str):
        raise ValueError(f"scenario {scenario.name}: {key} must be a mapping or a tuning file name")
    from pathlib import Path

    from windftc_interfaces.config import ConfigError, load_yaml
    from windftc_interfaces.paths import config_path

    base = Path(scenario.source).parent if getattr(scenario, "source", None) else None
    path = base / value if base is not None and (base / value).is_file() else config_path("windftc_control", value)
    if not path.is_file():
        raise ConfigError(getattr(scenario, "source", None) or scenario.name, key,
                          f"tuning file {value!r} not found (next to the scenario or in {path.parent})")
    gains = (load_yaml(path) or {}).get("gains")
    if not isinstance(gains, Mapping):
        raise ConfigError(path, "gains", "expected a mapping of gain names to values")
    return dict(gains)


def _nominal(scenario) -> np.ndarray:
    from windftc_plant.dfig_plant import nominal_params

    return nominal_params(scenario)


# ------------------------------------------------------------------ observer
@njit(cache=True)
def ase_block_output(t, state, params, mach, sensors, est):
    """O1 with the last interval's rotor voltage from ``sensors[v_dr_m, v_qr_m]``."""
    ase_output(t, state, params, mach, sensors, sensors[O_VDR_M:O_VQR_M + 1], est)


@njit(cache=True)
def smo_block_output(t, state, params, mach, sensors, est):
    """O2 with the last interval's rotor voltage from ``sensors[v_dr_m, v_qr_m]``."""
    smo_output(t, state, params, mach, sensors, sensors[O_VDR_M:O_VQR_M + 1], est)


class _ObserverBlock:
    NAME = "dfig_current_observer"
    INPUTS = ("dfig_sensors",)
    OUTPUTS = ("dfig_current_est",)


class AseBlock(_ObserverBlock, AlgebraicEstimator):
    """O1 as the ``dfig_current_observer`` block."""

    def selections(self):
        return {"kind": "ase"}

    NAME = "dfig_current_observer"
    output_kernel = staticmethod(ase_block_output)


class SmoBlock(_ObserverBlock, SlidingModeObserver):
    """O2 as the ``dfig_current_observer`` block."""

    def selections(self):
        return {"kind": "smo"}

    NAME = "dfig_current_observer"
    output_kernel = staticmethod(smo_block_output)


def observer_component(scenario, kind: str = None, **overrides) -> Component:
    """The current observer of a scenario: ``controllers.observer.kind`` (``ase`` | ``smo``).

    ``overrides``: observer parameters (:data:`ASE_SCHEMA` / :data:`SMO_SCHEMA`)
    over the scenario's.  ``rs_scale`` defaults to 1 for the full-order plant
    model and 0 for the reduced one (which neglects R_s itself).
    """
    sec = _section(scenario, "observer")
    kind = (kind or sec.pop("kind", "ase")).lower()
    sec.pop("kind", None)
    if kind not in _OBSERVERS:
        raise ValueError(f"controllers.observer.kind must be 'ase' or 'smo', got {kind!r}")
    pp = _nominal(scenario)
    from windftc_plant.dfig import P_MODEL

    kw = {"rs_scale": 1.0 if pp[P_MODEL] > 0.5 else 0.0, "dt": float(scenario.dt), **sec, **overrides}
    return (AseBlock if kind == "ase" else SmoBlock)(pp, **kw)


# ------------------------------------------------------------------ current controller
class CurrentBlock(CurrentController):
    NAME = "dfig_current_controller"

    def selections(self):
        return {"kind": self.kind}


def current_component(scenario, kind: str = None, **overrides) -> CurrentController:
    """FTSMC or FSMC rotor-current controller: ``controllers.current.kind`` (``ftsmc`` | ``fsmc``).

    ``controllers.current.gains: {ftsmc: {...}, fsmc: {...}}`` holds per-law gains
    (the DWPFA-tuned sets, docs/ch6.md): only the selected law's are applied,
    so ``--set controllers.current.kind=fsmc`` gets the FSMC's own gains.  Flat
    keys of ``controllers.current`` apply to whichever law is selected.
    """
    sec = _section(scenario, "current")
    kind = (kind or sec.pop("kind", "ftsmc")).lower()
    sec.pop("kind", None)
    per_law = sec.pop("gains", None) or {}
    if not isinstance(per_law, Mapping) or set(per_law) - {"ftsmc", "fsmc"}:
        raise ValueError("controllers.current.gains must map 'ftsmc'/'fsmc' to gain mappings "
                         "or tuning file names")
    gains = _gains(scenario, per_law.get(kind), f"controllers.current.gains.{kind}")
    return CurrentBlock(_nominal(scenario), kind=kind,
                        **{"dt": float(scenario.dt), **gains, **sec, **overrides})


# ------------------------------------------------------------------ speed controller
class SpeedBlock(SpeedController):
    """The 100 Hz FTSMC speed loop as the ``dfig_speed_controller`` block (period: its ``dt``)."""

    NAME = "dfig_speed_controller"


def speed_component(scenario, **overrides) -> SpeedBlock:
    """The FTSMC speed controller (``controllers.speed``: gains of :data:`SPEED_SCHEMA`; ``gains``:
    a tuning file whose gains come first, flat keys override them)."""
    sec = _section(scenario, "speed")
    gains = _gains(scenario, sec.pop("gains", None), "controllers.speed.gains")
    return SpeedBlock(_nominal(scenario), **{**gains, **sec, **overrides})


__all__ = ["observer_component", "current_component", "speed_component", "AseBlock", "SmoBlock",
           "CurrentBlock", "SpeedBlock", "ase_block_output", "smo_block_output"]
