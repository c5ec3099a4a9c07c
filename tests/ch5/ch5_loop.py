"""Chapter-5 runs for the tests: the declared ``ch5`` diagram, in-process.

Every run is the shipped scenario ``thesis_ch5`` with overrides (the law,
the wind, the F2 window, the plant's start, gains), run by
:func:`windftc.sim.simulate` (the fused loop of :data:`windftc_interfaces.diagram.CH5`:
plant -> wind estimator -> region-II torque law -> F2 torque loss -> plant).
Outputs are read by contract channel name: ``run["torque_law.e"]``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping, Optional

import numpy as np

from windftc.sim import simulate
from windftc_interfaces.scenario import Scenario, apply_text_overrides, load_scenario
from windftc_interfaces.diagram import CH5
from windftc_plant.wind_ch5 import ch5_profile_text

#: every port of the diagram (a 1000 s run at 100 Hz is small)
TOPICS = CH5.vector_topics

#: Rotor start of the turbulent runs: CartTurbine's omega_r0 (1.9 rad/s), 0.045 rad/s below
#: the tracking equilibrium lambda_opt v(0)/R the diagram starts at by default.  The start
#: transient raises FNTSMC's adaptive gain G (|S| > Phi), which then tracks tighter for the
#: whole run (after 100 s: RMS e 0.73e-3 rad/s from 1.9 rad/s, 2.2e-3 from the equilibrium;
#: both inside the tests' bounds, and tests/ch5/test_ch5_scenario.py covers the default start).
OMEGA_R0 = 1.9


def scenario(law: str = "fntsmc", *, duration: Optional[float] = None, wind: Optional[Mapping] = None,
             fault: bool = True, estimator: bool = False, omega_r0: Optional[float] = None,
             gains: Optional[Mapping[str, float]] = None) -> Scenario:
    """``thesis_ch5`` with the given law and overrides (the file's own values otherwise).

    ``wind``: a wind mapping of the scenario schema (e.g. ``{"constant": 5.2}``);
    ``fault=False`` drops F2; ``estimator`` runs the law on the EKF's wind
    (``controllers.torque.wind=estimated``); ``omega_r0`` the plant's start
    (``controllers.plant.omega_r0``; default lambda_opt v(0)/R); ``gains`` of the law.
    """
    items = [f"controllers.torque.algorithm={law}",
             f"controllers.torque.wind={'estimated' if estimator else 'measured'}"]
    if duration is not None:
        items.append(f"duration={duration}")
    if not fault:
        items.append("drop=F2")
    if omega_r0 is not None:
        items.append(f"controllers.plant.omega_r0={omega_r0}")
    items += [f"controllers.torque.gains.{k}={v}" for k, v in (gains or {}).items()]
    sc = apply_text_overrides(load_scenario("thesis_ch5"), items)
    return sc.with_overrides(wind=wind) if wind is not None else sc


def seeded_wind_file(directory: Path, seed: int) -> dict:
    """The chapter-5 wind model with another seed, written as a profile (same generator as
    the shipped ``thesis_ch5_1000s.csv``, :mod:`windftc_plant.wind_ch5`); returns the wind mapping."""
    path = Path(directory) / f"ch5_wind_seed{seed}.csv"
    path.write_text(ch5_profile_text(seed))
    return {"profile": str(path), "shear_tower_shadow": False}


class Ch5Run:
    """A finished run: ``run["topic.channel"]`` (contract names), ``run.t``, ``run.plant``."""

    def __init__(self, res):
        self.result = res
        self.signals = res.signals
        self.plant = res.components["plant"]
        self.t = res.signals[TOPICS[0]].t

    def __getitem__(self, key: str) -> np.ndarray:
        topic, _, channel = key.partition(".")
        return self.signals[topic][channel]

    @property
    def zeta(self) -> np.ndarray:
        """zeta_f applied to the torque: 1 - the F2 loss fraction of ``fault_state``."""
        return 1.0 - self["fault_state.F2"]


def run(sc: Scenario) -> Ch5Run:
    """Simulate ``sc`` in-process, keeping every port."""
    return Ch5Run(simulate(sc, keep=TOPICS))


def efficiencies(r: Ch5Run, t0: float = 0.0):
    """eta_aero, eta_elec (%) of eq. ENERGIES__S1_ over t >= t0."""
    m = r.t >= t0
    v = r.plant.values
    pstar = 0.5 * v["air_density"] * np.pi * v["radius"] ** 2 * r["cart_truth.v_w"][m] ** 3 * r.plant.cp_max
    den = pstar.sum()
    return 100.0 * r["cart_truth.p_a"][m].sum() / den, 100.0 * r["cart_truth.p_e"][m].sum() / den
