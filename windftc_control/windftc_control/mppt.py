"""The chapter-6 MPPT speed reference and aerodynamic load (block ``dfig_aero``).

The MPPT speed reference ``lambda_opt v N_GB / R`` of the scenario's wind
file, low-passed (``tau_ref`` = 1 s, one step per wind sample), and the load torque
of an ideal rotor operating at ``Cp_max`` at that reference,
``T_r = -k_opt Omega_ref^2`` (Table 6-1 gives no Cp(lambda, beta) fit;
recorded in docs/ch6.md).  It reads ``dfig_raw`` only for its sample clock.
Controller logic, so it lives with the controllers; the turbine facts
(``mppt_constants``, ``CP_MAX``) come from :mod:`windftc_plant.dfig_plant`.

The block steps once per wind sample: its period is the wind file's step
(:attr:`MpptAero.wind_dt`, 0.01 s for the shipped files), a whole multiple
of the scenario's ``dt`` (checked by the diagram's schedule), and its
outputs are held between its steps by the schedule, not by the kernel.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from windftc_interfaces.component import Component
from windftc_interfaces.schema import Param, ParamSchema
from windftc_plant.dfig_plant import CP_MAX, mppt_constants, nominal_params, scenario_wind

AERO_SCHEMA = ParamSchema([
    Param("cp_max", CP_MAX, "1", "Cp of the ideal rotor at lambda_opt (not in Table 6-1; assumed)",
          low=0.01, high=0.593, live=False, read_only_reason="sets the initial operating point"),
    Param("tau_ref", 1.0, "s", "low-pass time constant of the MPPT speed reference", low=1e-3),
], name="dfig_aero")
(A_CP, A_TAU) = range(2)
# consts: lam_k, k_opt, dt (base sample time), n_wind (base samples per wind step)
C_LAM, C_KOPT, C_DT, C_NS = range(4)


@njit(cache=True)
def aero_output(t, state, params, consts, wind, raw, load, sref):
    """One step per wind sample: the MPPT reference low-passed over the wind step
    (``dt n_wind / tau_ref``) and the optimum load torque ``-k_opt Omega_ref^2``.

    ``state = [i, Omega_ref]``: ``i`` counts the block's own steps (the wind
    sample it reads, the last one held past the file's end).
    """
    k = int(state[0])
    i = k
    if i > wind.shape[0] - 1:
        i = wind.shape[0] - 1
    a_f = consts[C_DT] * consts[C_NS] / params[A_TAU]
    state[1] += a_f * (consts[C_LAM] * wind[i] - state[1])
    load[0] = -consts[C_KOPT] * state[1] * state[1]
    sref[0] = state[1]
    sref[1] = load[0]
    state[0] = k + 1.0


class MpptAero(Component):
    """Block ``dfig_aero``: ``arrays() = (state=[k, Omega_ref], params, consts, wind)``."""

    NAME = "dfig_aero"
    INPUTS = ("dfig_raw",)
    OUTPUTS = ("dfig_load", "dfig_speed_ref")
    SCHEMA = AERO_SCHEMA
    output_kernel = staticmethod(aero_output)

    def __init__(self, nominal: np.ndarray, wind: np.ndarray, wind_dt: float, dt: float, **overrides):
        vals = AERO_SCHEMA.resolve(overrides, prefix=self.NAME)
        self._params = AERO_SCHEMA.pack(AERO_SCHEMA.to_si(vals))
        lam_k, kopt = mppt_constants(nominal, float(vals["cp_max"]))
        ns = int(round(wind_dt / dt))
        if ns < 1 or abs(ns * dt - wind_dt) > 1e-9:
            raise ValueError(f"wind step {wind_dt:g} s is not a multiple of dt = {dt:g} s")
        self._consts = np.array([lam_k, kopt, dt, float(ns)])
        #: The block's period (s): one step per wind sample (the diagram's ``period``).
        self.wind_dt = float(wind_dt)
        self._wind = np.ascontiguousarray(wind, dtype=np.float64)
        self._state = np.zeros(2)
        self.reset()

    def arrays(self):
        return (self._state, self._params, self._consts, self._wind)

    def reset(self) -> None:
        self._state[0] = 0.0
        self._state[1] = self._consts[C_LAM] * self._wind[0]


def aero_component(scenario, **overrides) -> MpptAero:
    """The :class:`MpptAero` of a chapter-6 scenario (``overrides``: ``cp_max``, ``tau_ref``)."""
    wind, wdt = scenario_wind(scenario)
    return MpptAero(nominal_params(scenario), wind, wdt, float(scenario.dt), **overrides)


__all__ = ["MpptAero", "AERO_SCHEMA", "aero_component", "aero_output"]
