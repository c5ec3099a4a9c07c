"""Effective wind speed EKF on a seeded turbulent wind, in the loop and under F2."""
import numpy as np
import pytest

from ch5_loop import OMEGA_R0, efficiencies, run, scenario, seeded_wind_file
from windftc_control.wind_estimator import SCHEMA, WindSpeedEstimator, wse_output
from windftc_plant.cart import CartTurbine


@pytest.fixture(scope="module")
def est_run(tmp_path_factory):
    """thesis_ch5 on another seed of its wind model (11), FNTSMC on the EKF's estimate, F2."""
    wind = seeded_wind_file(tmp_path_factory.mktemp("wind"), seed=11)
    return run(scenario("fntsmc", wind=wind, fault=True, estimator=True, omega_r0=OMEGA_R0))


def test_estimate_error_bound(est_run):
    r = est_run
    t = r.t
    err = r["wind_estimate.v_w_hat"] - r["cart_truth.v_w"]
    # the law ran on the estimate, not on the measured wind
    assert np.array_equal(r["torque_law.v_w_used"], r["wind_estimate.v_w_hat"])
    assert abs(err[0]) > 0.1                            # starts from v0 = 5 m/s
    m = t >= 20.0
    assert np.sqrt(np.mean(err[m] ** 2)) <= 0.1         # m/s RMS
    assert np.abs(err[m]).max() <= 0.4                  # m/s peak
    assert abs(err[m].mean()) <= 0.02                   # no bias
    f = t >= 600.0                                      # unaffected by the torque loss
    assert np.sqrt(np.mean(err[f] ** 2)) <= 0.1


def test_loop_on_estimate_keeps_efficiency(est_run):
    r = est_run
    ea, ee = efficiencies(r)
    assert ea >= 99.0 and ee >= 90.0
    assert np.sqrt(np.mean(r["torque_law.e"][r.t >= 100.0] ** 2)) <= 5e-3


def test_component():
    e = WindSpeedEstimator(CartTurbine())
    st, par = e.arrays()
    assert len(par) == len(SCHEMA.numeric)
    (o,) = e.step(0.0, np.array([1.9, 700.0, 0.0]))
    assert o[0] == pytest.approx(par[SCHEMA.index("v0")], abs=0.5)
    e.reset()
    assert e.arrays()[0] is st and not st.any()
    assert not wse_output.targetoptions.get("fastmath", False)
