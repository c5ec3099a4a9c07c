"""Chapter-5 blocks of the ``ch5`` diagram: the region-II torque controller and the wind estimator.

``torque_controller`` (:class:`Region2Controller`) runs one of the laws of
:mod:`windftc_control.smc`, selected by ``algorithm`` (``smc | softsmc |
fntsmc``, as the pitch controller selects pi / fopid / em_fopid), on

* the law's speed: the collocated generator speed ``omega_g_m / N_GB``
  (default, ``speed: generator``; docs/ch5.md) or the rotor speed
  ``omega_r_m`` (``speed: rotor``),
* the measured generator torque ``tau_g_m``,
* the wind speed: the measured effective wind ``v_w_m`` (``wind: measured``,
  the seed's assumption) or the estimate ``v_w_hat`` (``wind: estimated``).

It writes ``cmd_torque`` (T_G,ref) and ``torque_law`` (e, s, omega_ref,
T_a used, v used).

``wind_estimator`` (:class:`WindEstimatorBlock`) is the EKF of
:mod:`windftc_control.wind_estimator` on ``[omega_r_m, tau_g_m, beta_m]``.

Scenario keys (``controllers`` mapping of the scenario)::

    controllers:
      torque: {algorithm: fntsmc, wind: measured, speed: generator,
               gains: {fntsmc: {psi: 1.0}, smc: {k: 0.3}}}   # per law (or flat: the algorithm's)
      wind_estimator: {gains: {q_v: 0.2}}

Factories: :func:`region2_component`, :func:`wind_estimator_component`
(``module:function(scenario, **overrides)``).
"""
from __future__ import annotations

from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np
from numba import njit

from windftc_interfaces.component import Component

from .smc import LAWS, M_N, fntsmc_output, smc_output, softsmc_output
from .wind_estimator import WindSpeedEstimator, wse_output

ALGORITHMS = ("smc", "softsmc", "fntsmc")
LAW_CODE = {a: i for i, a in enumerate(ALGORITHMS)}
WIND_SOURCES = ("measured", "estimated")
SPEEDS = ("generator", "rotor")
#: mode array: [law code, collocated speed (1) / rotor speed (0), estimated wind (1)]
MODE_LAW, MODE_COLLOC, MODE_EST = 0, 1, 2


@njit(cache=True)
def _law_step(law, t, state, params, w1, w2, meas, out):
    """One step of the selected region-II law (0 SMC, 1 SOFTSMC, 2 FNTSMC) into ``out``."""
    if law == 0:
        smc_output(t, state, params, meas, out)
    elif law == 1:
        softsmc_output(t, state, params, meas, out)
    else:
        fntsmc_output(t, state, params, w1, w2, meas, out)


@njit(cache=True)
def region2_output(t, state, params, w1, w2, mode, work, cart_sensors, wind_estimate,
                   cmd_torque, torque_law):
    """One step of the selected law (the output kernel of the ch5 torque controller)."""
    meas = work[0:4]
    out = work[4:10]
    if mode[MODE_COLLOC] != 0.0:
        meas[0] = cart_sensors[1] / params[M_N]
    else:
        meas[0] = cart_sensors[0]
    meas[1] = cart_sensors[2]
    if mode[MODE_EST] != 0.0:
        meas[2] = wind_estimate[0]
    else:
        meas[2] = cart_sensors[4]
    meas[3] = cart_sensors[3]
    _law_step(int(mode[MODE_LAW]), t, state, params, w1, w2, meas, out)
    cmd_torque[0] = out[0]
    torque_law[0] = out[1]
    torque_law[1] = out[2]
    torque_law[2] = out[3]
    torque_law[3] = out[5]
    torque_law[4] = meas[2]


@njit(cache=True)
def wse_block_output(t, state, params, work, cart_sensors, wind_estimate):
    """EKF step on ``[omega_r_m, tau_g_m, beta_m]`` (the output kernel of the ch5 estimator)."""
    work[0] = cart_sensors[0]
    work[1] = cart_sensors[2]
    work[2] = cart_sensors[3]
    wse_output(t, state, params, work, wind_estimate)


def _cfg(scenario, key: str) -> Dict[str, Any]:
    return dict((getattr(scenario, "controllers", None) or {}).get(key) or {})


def _turbine(scenario):
    from windftc_plant.cart import CartTurbine

    plant = {k: v for k, v in _cfg(scenario, "plant").items() if k != "omega_r0"}
    return CartTurbine(scenario.turbine, **plant)


class Region2Controller(Component):
    """The ch5 torque controller block (see the module docstring)."""

    NAME = "torque_controller"
    INPUTS = ("cart_sensors", "wind_estimate")
    OUTPUTS = ("cmd_torque", "torque_law")
    output_kernel = staticmethod(region2_output)

    def __init__(self, turbine=None, algorithm: str = "fntsmc", wind: str = "measured",
                 speed: str = "generator", gains: Optional[Mapping[str, Any]] = None):
        if algorithm not in LAWS:
            raise ValueError(f"torque algorithm must be one of {ALGORITHMS}, got {algorithm!r}")
        if wind not in WIND_SOURCES:
            raise ValueError(f"torque wind must be one of {WIND_SOURCES}, got {wind!r}")
        if speed not in SPEEDS:
            raise ValueError(f"torque speed must be one of {SPEEDS}, got {speed!r}")
        self.algorithm, self.wind, self.speed = algorithm, wind, speed
        self.law = LAWS[algorithm](turbine, **dict(gains or {}))
        self.SCHEMA = self.law.SCHEMA
        arrs = self.law.arrays()
        self._w1 = arrs[2] if len(arrs) > 2 else np.zeros(1)
        self._w2 = arrs[3] if len(arrs) > 3 else np.zeros(1)
        self._mode = np.array([LAW_CODE[algorithm], 1.0 if speed == "generator" else 0.0,
                               1.0 if wind == "estimated" else 0.0])
        self._work = np.zeros(10)

    def selections(self) -> Dict[str, str]:
        return {"algorithm": self.algorithm, "wind": self.wind, "speed": self.speed}

    def arrays(self) -> Tuple[np.ndarray, ...]:
        s, p = self.law.arrays()[:2]
        return s, p, self._w1, self._w2, self._mode, self._work

    def reset(self) -> None:
        self.law.reset()
        self._work[:] = 0.0

    @property
    def values(self) -> dict:
        return self.law.values


class WindEstimatorBlock(Component):
    """The ch5 effective-wind-speed estimator block."""

    NAME = "wind_estimator"
    INPUTS = ("cart_sensors",)
    OUTPUTS = ("wind_estimate",)
    output_kernel = staticmethod(wse_block_output)

    def __init__(self, turbine=None, **gains: Any):
        self.ekf = WindSpeedEstimator(turbine, **gains)
        self.SCHEMA = self.ekf.SCHEMA
        self._work = np.zeros(3)

    def arrays(self) -> Tuple[np.ndarray, ...]:
        s, p = self.ekf.arrays()
        return s, p, self._work

    def reset(self) -> None:
        self.ekf.reset()


def region2_component(scenario, algorithm: Optional[str] = None, wind: Optional[str] = None,
                      speed: Optional[str] = None, gains: Optional[Mapping[str, Any]] = None,
                      **params: Any) -> Region2Controller:
    """Factory of the ch5 ``torque_controller`` block (scenario ``controllers.torque``).

    ``params``: gains of the law's schema by name (file units), over the scenario's.
    """
    cfg = _cfg(scenario, "torque")
    unknown = set(cfg) - {"algorithm", "wind", "speed", "gains"}
    if unknown:
        raise ValueError(f"controllers.torque: unknown keys {sorted(unknown)} "
                         "(known: algorithm, wind, speed, gains)")
    algo = algorithm or cfg.get("algorithm", "fntsmc")
    g = dict(cfg.get("gains") or {})
    if set(g) & set(LAWS):  # per-law gains: {smc: {...}, softsmc: {...}, fntsmc: {...}}
        bad = set(g) - set(LAWS)
        if bad:
            raise ValueError(f"controllers.torque.gains: mix of per-law and flat keys {sorted(bad)}")
        g = dict(g.get(algo) or {})
    elif algo != cfg.get("algorithm", "fntsmc"):
        g = {}  # flat gains belong to the scenario's own algorithm
    g.update(gains or {})
    g.update(params)
    return Region2Controller(_turbine(scenario), algo, wind or cfg.get("wind", "measured"),
                             speed or cfg.get("speed", "generator"), g)


def wind_estimator_component(scenario, gains: Optional[Mapping[str, Any]] = None,
                             **params: Any) -> WindEstimatorBlock:
    """Factory of the ch5 ``wind_estimator`` block (scenario ``controllers.wind_estimator``).

    ``params``: estimator parameters by schema name (file units), over the scenario's.
    """
    cfg = _cfg(scenario, "wind_estimator")
    g = dict(cfg.get("gains") or {})
    g.update(gains or {})
    g.update(params)
    return WindEstimatorBlock(_turbine(scenario), **g)


__all__ = ["Region2Controller", "WindEstimatorBlock", "region2_component",
           "wind_estimator_component", "region2_output", "wse_block_output", "ALGORITHMS"]


# ---------------------------------------------------------------- beyond the seed (issue 8, item 7)
@njit(cache=True)
def region2_bench_output(t, state, params, w1, w2, mode, work, estimates, cmd_torque):
    """The region-II laws as the ch4 ``torque_controller`` block of the 4.8 MW benchmark.

    ``estimates`` = [beta1..3, omega_r, omega_g, tau_g, p_g, v_w]; the law's speed
    is ``omega_g / mode[3]`` (the true gearbox ratio), its model's ``N_gb`` is
    ``N / eta_dt`` (the benchmark's one-mass reduction).
    """
    meas = work[0:4]
    out = work[4:10]
    meas[0] = estimates[4] / mode[3] if mode[MODE_COLLOC] != 0.0 else estimates[3]
    meas[1] = estimates[5]
    meas[2] = estimates[7]
    meas[3] = (estimates[0] + estimates[1] + estimates[2]) / 3.0
    _law_step(int(mode[MODE_LAW]), t, state, params, w1, w2, meas, out)
    cmd_torque[0] = out[0]


class BenchmarkRegion2Controller(Region2Controller):
    """A region-II law in place of the K_opt torque law of the ch4 diagram (region II only).

    Model: ``J_t = J_r + N^2 J_g / eta_dt``, ``D_t = B_r + N^2 B_g / eta_dt``,
    torque gain ``N / eta_dt``, Cp fit and lambda_opt of the benchmark file,
    limits [0, tau_max] of the chapter-4 torque controller.
    """

    INPUTS = ("estimates",)
    OUTPUTS = ("cmd_torque",)
    output_kernel = staticmethod(region2_bench_output)

    def __init__(self, turbine_params, algorithm: str = "fntsmc", speed: str = "generator",
                 gains: Optional[Mapping[str, Any]] = None, tau_max: float = 36000.0):
        p = turbine_params
        n_eff = p.N_gb / p.eta_dt
        model = dict(J_t=p.J_r + p.N_gb ** 2 * p.J_g / p.eta_dt,
                     D_t=p.B_r + p.N_gb ** 2 * p.B_g / p.eta_dt, N_gb=n_eff, radius=p.radius,
                     air_density=p.air_density, lambda_opt=p.lambda_opt, T_g_min=0.0,
                     T_g_max=float(tau_max),
                     **{f"C{i + 1}": float(c) for i, c in enumerate(p.cp_coefficients)})
        if algorithm not in LAWS:
            raise ValueError(f"torque algorithm must be one of {ALGORITHMS}, got {algorithm!r}")
        self.algorithm, self.wind, self.speed = algorithm, "measured", speed
        self.law = LAWS[algorithm](None, **model, **dict(gains or {}))
        self.SCHEMA = self.law.SCHEMA
        arrs = self.law.arrays()
        self._w1 = arrs[2] if len(arrs) > 2 else np.zeros(1)
        self._w2 = arrs[3] if len(arrs) > 3 else np.zeros(1)
        self._mode = np.array([LAW_CODE[algorithm], 1.0 if speed == "generator" else 0.0, 0.0,
                               float(p.N_gb)])
        self._work = np.zeros(10)


def benchmark_region2_component(scenario, algorithm: str = "fntsmc", speed: str = "generator",
                                gains: Optional[Mapping[str, Any]] = None) -> BenchmarkRegion2Controller:
    """Factory: the region-II law for the ch4 ``torque_controller`` block (``components=`` of simulate)."""
    from pathlib import Path

    from windftc_plant.factory import resolve_turbine_file
    from windftc_plant.params import TurbineParams

    base = Path(scenario.source).parent if scenario.source else None
    tp = TurbineParams.load(resolve_turbine_file(scenario.turbine, base))
    return BenchmarkRegion2Controller(tp, algorithm, speed, gains)
