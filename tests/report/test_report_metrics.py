"""Metrics against analytic answers on synthetic runs."""
import json
import math

import numpy as np
import pytest

from windftc.metrics import fault_windows
from windftc.studies.ch4.metrics import (compute_metrics, detection_metrics, optimal_power,
                                         pitch_metrics, power_metrics, seed_reference, speed_metrics,
                                         violation_metrics)
from windftc_interfaces.contract import DEG


def test_constant_power_error_gives_known_norms(run_factory):
    # region III (v_w = 15 m/s), P_g 1e5 W below rated for 1000 samples at 0.01 s
    run = run_factory(n=1000, truth={"p_g": 4.8e6 - 1e5})
    m = power_metrics(run)
    assert m["pg_err_l2"] == pytest.approx(1e5 * math.sqrt(1000), rel=1e-12)
    assert m["pg_err_l2_time"] == pytest.approx(1e5 * math.sqrt(10.0), rel=1e-12)
    assert m["pg_err_rms"] == pytest.approx(1e5, rel=1e-12)
    assert m["pg_err_l2_rated"] == pytest.approx(1e5 * math.sqrt(1000), rel=1e-12)
    assert m["duration_s"] == pytest.approx(10.0)
    assert m["region3_fraction"] == 1.0


def test_region_logic_of_optimal_power(run_factory, available):
    n = 400
    v = np.where(np.arange(n) < n // 2, 8.0, 15.0)
    run = run_factory(n=n, truth={"v_w": v})
    _, p_opt, region3 = optimal_power(run)
    assert available(8.0) < 4.8e6 < available(15.0)
    np.testing.assert_allclose(p_opt[: n // 2], available(8.0), rtol=1e-12)
    np.testing.assert_allclose(p_opt[n // 2:], 4.8e6, rtol=0)
    assert not region3[: n // 2].any() and region3[n // 2:].all()
    # P_g at the region II optimum is no error there; rated in region III neither
    p_g = np.where(region3, 4.8e6, available(8.0))
    run = run_factory(n=n, truth={"v_w": v, "p_g": p_g})
    m = power_metrics(run)
    assert m["pg_err_l2"] == pytest.approx(0.0, abs=1e-6)
    assert m["region3_fraction"] == pytest.approx(0.5)
    # ... but against the constant target P_r the region II half counts
    assert m["pg_err_l2_rated"] == pytest.approx((4.8e6 - available(8.0)) * math.sqrt(n / 2))


def test_speed_rms_region3_and_all(run_factory):
    n = 400
    v = np.where(np.arange(n) < n // 2, 8.0, 15.0)
    w = np.where(np.arange(n) < n // 2, 162.0 - 10.0, 162.0 + 2.0)
    m = speed_metrics(run_factory(n=n, truth={"v_w": v, "omega_g": w}))
    assert m["omega_g_rms_err"] == pytest.approx(2.0)
    assert m["omega_g_rms_err_all"] == pytest.approx(math.sqrt((100.0 + 4.0) / 2))
    assert m["omega_g_max"] == pytest.approx(164.0)


def test_speed_rms_undefined_without_region3(run_factory):
    m = speed_metrics(run_factory(n=100, truth={"v_w": 6.0, "omega_g": 150.0}))
    assert m["omega_g_rms_err"] is None
    assert m["omega_g_rms_err_all"] == pytest.approx(12.0)


def test_energy_and_mean_power(run_factory):
    # 3.6 MW for 1000 s (10,000 samples at 0.1 s) = 1 MWh
    run = run_factory(n=10_000, dt=0.1, truth={"p_g": 3.6e6})
    m = power_metrics(run)
    assert m["energy_MWh"] == pytest.approx(1.0, rel=1e-12)
    assert m["mean_power_W"] == pytest.approx(3.6e6, rel=1e-12)


def _ramp(t, rate, t0, t1, beta0=0.0):
    beta = beta0 + rate * np.clip(t - t0, 0.0, t1 - t0)
    bdot = np.where((t >= t0) & (t < t1), rate, 0.0)
    return beta, bdot


def test_pitch_ramp_travel_rate_and_rate_limit_usage(run_factory):
    n, dt = 1000, 0.01
    t = np.arange(n) * dt
    b1, d1 = _ramp(t, 2.0 * DEG, 1.0, 6.0)   # 10 deg over 5 s, well below the limit
    b2, d2 = _ramp(t, 8.0 * DEG, 2.0, 3.0)   # exactly at the 8 deg/s limit for 1 s
    b3, d3 = _ramp(t, -1.0 * DEG, 0.0, 4.0, beta0=5.0 * DEG)  # down 4 deg
    run = run_factory(n=n, truth={"beta1": b1, "beta_dot1": d1, "beta2": b2, "beta_dot2": d2,
                                  "beta3": b3, "beta_dot3": d3})
    p = pitch_metrics(run)["blades"]
    assert p["beta1"]["travel_deg"] == pytest.approx(10.0, rel=1e-9)
    assert p["beta1"]["max_rate_deg_s"] == pytest.approx(2.0)
    assert p["beta1"]["rate_limit_fraction"] == 0.0
    assert p["beta2"]["travel_deg"] == pytest.approx(8.0, rel=1e-9)
    assert p["beta2"]["rate_limit_fraction"] == pytest.approx(100 / n)
    assert p["beta3"]["travel_rad"] == pytest.approx(4.0 * DEG, rel=1e-9)
    assert p["beta3"]["max_rate_deg_s"] == pytest.approx(1.0)
    # at the limit exactly is no violation
    assert violation_metrics(run)["beta_rate"]["samples"] == 0


def test_pitch_rate_from_finite_differences_when_no_rate_channel(run_factory, signal_factory):
    n, dt = 500, 0.01
    t = np.arange(n) * dt
    b1, _ = _ramp(t, 3.0 * DEG, 1.0, 3.0)
    run = run_factory(n=n, truth={"beta1": b1})
    tr = run.signals["truth"]
    keep = [i for i, nm in enumerate(tr.names) if not nm.startswith("beta_dot")]
    run.signals["truth"] = type(tr)(t=tr.t, values=tr.values[:, keep],
                                    names=tuple(tr.names[i] for i in keep))
    p = pitch_metrics(run)["blades"]["beta1"]
    assert p["travel_deg"] == pytest.approx(6.0, rel=1e-9)
    assert p["max_rate_deg_s"] == pytest.approx(3.0, rel=1e-9)


def test_constraint_violations_counted(run_factory):
    n, dt = 1000, 0.01
    t = np.arange(n) * dt
    beta1 = np.where((t >= 2.0) & (t < 2.2 - 1e-9), -3.5 * DEG, 0.0)   # 20 samples below -3 deg
    beta2 = np.full(n, 90.0 * DEG)                                       # exactly at max: ok
    bdot3 = np.where((t >= 5.0) & (t < 5.5 - 1e-9), 9.0 * DEG, 0.0)     # 50 samples too fast
    w = np.full(n, 162.0)
    w[(t >= 1.0) & (t < 1.1 - 1e-9)] = 1.2 * 162.0                      # two overspeed episodes
    w[(t >= 7.0) & (t < 7.3 - 1e-9)] = 1.15 * 162.0
    w[(t >= 8.0) & (t < 8.3 - 1e-9)] = 1.09 * 162.0                     # below 1.1: not overspeed
    v = violation_metrics(run_factory(n=n, truth={"beta1": beta1, "beta2": beta2,
                                                   "beta_dot3": bdot3, "omega_g": w}))
    assert v["beta_below_min"]["samples"] == 20
    assert v["beta_below_min"]["episodes"] == 1
    assert v["beta_below_min"]["duration_s"] == pytest.approx(0.2)
    assert v["beta_below_min"]["worst"] == pytest.approx(-3.5 * DEG)
    assert v["beta_above_max"]["samples"] == 0 and v["beta_above_max"]["worst"] is None
    assert v["beta_rate"]["episodes"] == 1
    assert v["beta_rate"]["duration_s"] == pytest.approx(0.5)
    assert v["overspeed"]["episodes"] == 2
    assert v["overspeed"]["samples"] == 40
    assert v["overspeed"]["worst"] == pytest.approx(1.2 * 162.0)


FAULTS = [
    {"id": "F1", "kind": "sensor_fixed", "target": "beta1_m1", "start": 10.0, "end": 20.0,
     "value": 5.0},
    {"id": "F3", "kind": "sensor_fixed", "target": "beta3_m2", "start": 70.0, "end": 80.0},
    {"id": "F4", "kind": "sensor_gain", "target": ["omega_r_m2", "omega_g_m1"], "start": 85.0,
     "end": 95.0},
    {"id": "F5", "kind": "pitch_hydraulic", "target": "beta2", "start": 50.0, "end": 60.0},
    {"id": "FX", "kind": "sensor_offset", "target": "tau_g_m", "start": 30.0, "end": 35.0},
]


def _flags(t):
    on = lambda a, b: ((t >= a - 1e-9) & (t < b - 1e-9)).astype(float)  # noqa: E731
    return {
        "beta1_m1": on(10.37, 20.5) + on(21.0, 21.5) + on(40.0, 41.0),  # 21 s is within grace
        "omega_g_m2": on(30.0, 31.0),                                    # spurious
        "beta2_m1": on(55.0, 55.2),                                      # during actuator fault
        "omega_r_m2": on(85.5, 95.0),
        "omega_g_m1": on(99.0, 99.5),                                    # late: after grace
    }


def test_detection_delay_false_alarms_and_honest_statuses(run_factory):
    n, dt = 10_000, 0.01
    t = np.arange(n) * dt
    run = run_factory(n=n, flags=_flags(t), faults=FAULTS)
    d = detection_metrics(run, grace=2.0)
    rows = {(f["id"], f["target"]): f for f in d["faults"]}
    f1 = rows[("F1", "beta1_m1")]
    assert f1["detected"] and f1["delay_s"] == pytest.approx(0.37, abs=1e-9)
    assert f1["coverage"] == pytest.approx((20.0 - 10.37) / 10.0, abs=1e-9)
    assert rows[("F3", "beta3_m2")]["status"] == "missed"
    assert rows[("F3", "beta3_m2")]["delay_s"] is None
    assert rows[("F4", "omega_r_m2")]["delay_s"] == pytest.approx(0.5, abs=1e-9)
    assert rows[("F4", "omega_g_m1")]["status"] == "missed"   # flag 4 s after end + grace
    assert rows[("F5", "beta2")]["status"] == "not observed by the sensor observer"
    assert rows[("F5", "beta2")]["delay_s"] is None
    assert rows[("FX", "tau_g_m")]["status"] == "no flag channel"
    # each row is stated against the benchmark's requirement (10 Ts for sensor faults)
    assert f1["requirement_s"] == pytest.approx(0.10) and f1["meets_requirement"] is False
    assert rows[("F4", "omega_r_m2")]["meets_requirement"] is False
    assert rows[("F3", "beta3_m2")]["meets_requirement"] is None  # missed: nothing to compare
    fa = d["false_alarms"]
    assert fa["beta1_m1"]["count"] == 1                       # 40 s; 21 s is inside the grace
    assert fa["beta1_m1"]["false_alarm_time_s"] == pytest.approx(1.0, abs=1e-9)
    assert fa["omega_g_m2"]["count"] == 1
    assert fa["omega_g_m2"]["first_times_s"] == [pytest.approx(30.0)]
    assert fa["beta2_m1"]["count"] == 1 and fa["beta2_m1"]["during_other_fault"] == 1
    assert fa["omega_g_m1"]["count"] == 1
    assert fa["omega_r_m2"]["count"] == 0
    assert fa["beta3_m2"]["count"] == 0
    assert d["false_alarms_total"] == 4


def test_detection_without_flags_is_reported_not_invented(run_factory):
    d = detection_metrics(run_factory(n=100, faults=FAULTS[:1]))
    assert d["flags_recorded"] is False
    assert d["faults"][0]["status"] == "no fdi_flags recorded"
    assert d["false_alarms_total"] == 0


def test_windows_fall_back_to_fault_state(run_factory, signal_factory):
    n, dt = 1000, 0.01
    t = np.arange(n) * dt
    fs = signal_factory("fault_state", t, {"F5": ((t >= 2.0) & (t < 4.0 - 1e-9)).astype(float)})
    run = run_factory(n=n, extra={"fault_state": fs})
    w = fault_windows(run)
    assert [(x["id"], x["start"], x["end"]) for x in w] == [("F5", pytest.approx(2.0),
                                                              pytest.approx(4.0))]


def test_open_ended_fault_runs_to_end(run_factory):
    run = run_factory(n=1000, faults=[{"id": "F7", "kind": "drivetrain_friction",
                                       "target": None, "start": 5.0}])
    (w,) = fault_windows(run)
    assert w["end"] == pytest.approx(9.99) and w["category"] == "system"


def test_compute_metrics_is_strict_json(run_factory):
    n = 2000
    t = np.arange(n) * 0.01
    run = run_factory(n=n, flags=_flags(t * 5.0), faults=FAULTS,
                      truth={"v_w": 6.0})  # region II only: region III RMS is undefined
    m = compute_metrics(run)
    text = json.dumps(m, allow_nan=False)
    assert json.loads(text)["omega_g_rms_err"] is None
    assert m["run_id"] == "synthetic"


def test_seed_reference_labels():
    assert seed_reference("PI") == 1.6814e8
    assert seed_reference("ofopid") == 1.4923e8
    assert seed_reference("EM-OFOPID") == 1.4591e8
    assert seed_reference("EM_FOPID") == 1.4591e8
    assert seed_reference("SMC") is None


def test_params_found_nested_and_by_turbine_params_names(run_factory, params):
    # TurbineParams.as_dict() spells R and rho as radius and air_density
    flat = run_factory(n=100, truth={"v_w": 8.0, "p_g": 1e6})
    nested = run_factory(n=100, truth={"v_w": 8.0, "p_g": 1e6})
    p = dict(params)
    p["radius"], p["air_density"] = p.pop("R"), p.pop("rho")
    nested.params = {"turbine": p}
    assert power_metrics(nested)["pg_err_l2"] == pytest.approx(power_metrics(flat)["pg_err_l2"])
    nested.params = {"turbine": {k: v for k, v in p.items() if k != "cp_max"}}
    with pytest.raises(KeyError, match="cp_max"):
        power_metrics(nested)
