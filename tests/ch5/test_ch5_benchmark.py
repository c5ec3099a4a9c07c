"""Beyond the seed (issue 8, item 7): the region-II laws on the 4.8 MW benchmark of chapter 4.

The laws replace the K_opt torque law of the ``ch4`` diagram's torque_controller
block (same ports) over the region-II start of ``thesis_ch4``.  They close the
lambda gap (mean lambda -> lambda_opt = 8.10 instead of ~7), but with the
benchmark's friction the steady electric optimum is itself at lambda ~7.2-7.4,
so tracking lambda_opt produces less energy (docs/ch5.md, "Beyond the seed").
"""
from __future__ import annotations

import numpy as np

from windftc.sim import build_components, simulate
from windftc_control.region2 import benchmark_region2_component
from windftc_interfaces.scenario import load_scenario
from windftc_interfaces.diagram import CH4
from windftc_plant.aero import Aerodynamics
from windftc_plant.factory import resolve_turbine_file
from windftc_plant.params import TurbineParams
from windftc_plant.turbine import _balance_torque


def _params():
    return TurbineParams.load(resolve_turbine_file("benchmark_4p8mw.yaml"))


def test_electric_optimum_is_below_lambda_opt_with_friction():
    p = _params()
    a = Aerodynamics(p.radius, p.air_density, p.cp_coefficients)
    v = 8.0
    lams = np.linspace(5.5, 9.0, 351)
    pg = [p.eta_g * _balance_torque(p, a, lam * v / p.radius, v, 0.0)[0] * p.N_gb * lam * v / p.radius
          for lam in lams]
    best = lams[int(np.argmax(pg))]
    assert 7.0 < best < 7.6 and p.lambda_opt > 8.0


def test_region2_laws_close_the_lambda_gap_on_the_benchmark():
    sc = load_scenario("thesis_ch4").with_overrides(duration=400.0)
    base = simulate(sc, keep=("truth",))
    comps = build_components(sc)
    comps["torque_controller"] = c = benchmark_region2_component(sc, algorithm="fntsmc")
    b = CH4.block("torque_controller")
    assert (c.INPUTS, c.OUTPUTS) == (b.inputs, b.outputs)
    law = simulate(sc, keep=("truth",), components=comps)
    m = base.signals["truth"].t >= 100.0
    lam0 = base.signals["truth"]["lambda"][m].mean()
    lam1 = law.signals["truth"]["lambda"][m].mean()
    assert lam0 < 7.4 and abs(lam1 - 8.1) < 0.2
    e0 = base.signals["truth"]["p_g"][m].sum()
    e1 = law.signals["truth"]["p_g"][m].sum()
    assert e1 < e0  # the friction-aware K_opt point produces more
    tg = law.signals["truth"]["tau_g"]
    assert tg.min() >= -1e-6 and tg.max() <= 36000.0 + 1e-6
