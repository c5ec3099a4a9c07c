"""SensorObserver: isolation of the thesis' sensor faults F1-F4 (Table 4-1), no
false alarms on a long healthy record, accommodation and recovery."""
from __future__ import annotations


import numpy as np
import pytest
from sensor_synth import DEG, IDX, make_record, run_observer

from windftc_control.observer import PAIRS, SensorObserver, load_observer_params
from windftc_interfaces.config import ConfigError
from windftc_interfaces.contract import ESTIMATE_CHANNELS, FDI_CHANNELS

T0, T1 = 20.0, 40.0  # fault window in the 60 s records
#: Stated isolation delays [s] (measured 0.02-0.06 s fixed, 0.10-0.13 s gain faults).
DELAY_FIXED, DELAY_GAIN = 0.15, 0.25
#: Stated recovery: flag cleared this long after the fault ends (measured <= 1.53 s).
RECOVERY = 2.0

CASES = {
    # thesis Table 4-1 values; F2 both as printed (fixed 1.2 deg) and as in Odgaard (gain 1.2)
    "F1": ([("beta1_m1", "fixed", 5 * DEG)], DELAY_FIXED),
    "F2_fixed": ([("beta2_m2", "fixed", 1.2 * DEG)], DELAY_FIXED),
    "F2_gain": ([("beta2_m2", "gain", 1.2)], DELAY_GAIN),
    "F3": ([("beta3_m2", "fixed", 5 * DEG)], DELAY_FIXED),
    "F4": ([("omega_r_m2", "gain", 1.1), ("omega_g_m1", "gain", 0.9)], DELAY_GAIN),
}


def _first(mask, t, t0):
    m = (t >= t0) & mask
    return t[m][0] - t0 if m.any() else np.inf


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("case", list(CASES))
def test_isolates_thesis_sensor_faults(case, seed):
    faults, delay = CASES[case]
    rec = make_record(60.0, seed, region="III")
    for name, kind, value in faults:
        rec.inject(name, kind, value, T0, T1)
    est, flg = run_observer(SensorObserver(), rec)
    faulty = {IDX[name] for name, _, _ in faults}
    t = rec.t
    for j in faulty:
        assert _first(flg[:, j] > 0, t, T0) <= delay, f"{FDI_CHANNELS[j].name} not isolated in time"
        inside = (t >= T0 + delay) & (t < T1)
        assert flg[inside, j].all(), "flag dropped during the fault"
        assert not flg[t < T0, j].any()
        assert not flg[t >= T1 + RECOVERY, j].any(), "no recovery after the fault ended"
    for j in set(range(len(FDI_CHANNELS))) - faulty:
        assert not flg[:, j].any(), f"wrong isolation: {FDI_CHANNELS[j].name}"
    # accommodation: after isolation the estimate is the healthy sensor(s) only
    ok = (t >= T0 + delay) & (t < T1)
    for i in range(3):
        err = (est[ok, i] - rec.beta[ok]) / DEG
        assert np.sqrt(np.mean(err**2)) < 0.25 and np.max(np.abs(err)) < 1.0
    assert np.max(np.abs(est[ok, 3] - rec.omega_r[ok])) < 5 * 0.025
    assert np.max(np.abs(est[ok, 4] - rec.omega_g[ok])) < 5 * 0.05


def test_no_false_alarm_600s_healthy_record():
    """600 s at 100 Hz of region II / III motion with benchmark noise: no flag ever."""
    rec = make_record(600.0, seed=42, region="mixed")
    assert rec.beta.max() > 15 * DEG and (rec.beta == 0).mean() > 0.2  # both regions visited
    est, flg = run_observer(SensorObserver(), rec)
    assert flg.sum() == 0
    # healthy estimate = mean of the pair: std sigma/sqrt(2)
    err = (est[:, 0] - rec.beta) / DEG
    assert abs(np.std(err) - 0.2 / np.sqrt(2)) < 0.01
    assert abs(np.std(est[:, 4] - rec.omega_g) - 0.05 / np.sqrt(2)) < 0.003


def test_f4_isolated_although_both_speed_pairs_disagree():
    """Opposite-sign gains on one rotor and one generator encoder: the 4-sensor
    median still identifies both culprits; the speed estimates stay unbiased."""
    rec = make_record(30.0, 3, region="II")  # region II: lower speeds, still isolable
    rec.inject("omega_r_m2", "gain", 1.1, 5.0, 30.0).inject("omega_g_m1", "gain", 0.9, 5.0, 30.0)
    obs = SensorObserver()
    est, flg = run_observer(obs, rec)
    assert obs.pair_faults["omega_r"] and obs.pair_faults["omega_g"]
    assert flg[-1].tolist() == [0.0] * 7 + [1.0, 1.0, 0.0]
    late = rec.t > 6.0
    assert abs(np.mean(est[late, 4] - rec.omega_g[late])) < 0.01
    assert abs(np.mean(est[late, 3] - rec.omega_r[late])) < 0.002


def test_stuck_at_true_value_needs_the_stuck_test():
    """beta1_m1 stuck at 5 deg while the blades sit at ~5 deg: the residual test
    cannot see it (|c - beta| below threshold); the stuck test isolates it in
    frozen_samples; once the blades move away the residual test alone finds it."""
    rec = make_record(40.0, 7, region="III", beta_level_deg=5.0, beta_wiggle_deg=0.0)
    # pitch exactly at 5 deg until 20 s, then ramps to 10 deg (1 deg/s)
    t = rec.t
    rec.beta[:] = np.where(t < 20, 5.0, np.minimum(5.0 + (t - 20), 10.0)) * DEG
    rng = np.random.default_rng(11)
    for j in range(6):
        rec.sensors[:, j] = rec.beta + rng.standard_normal(t.size) * 0.2 * DEG
    rec.inject("beta1_m1", "fixed", 5 * DEG, 5.0, 40.0)
    j = IDX["beta1_m1"]
    _, flg = run_observer(SensorObserver(frozen_samples=25), rec)
    assert _first(flg[:, j] > 0, t, 5.0) <= 0.26
    assert flg[t > 5.3, j].all() and flg[:, :10].sum(axis=0)[np.arange(10) != j].sum() == 0
    _, flg0 = run_observer(SensorObserver(frozen_samples=0), rec)
    assert not flg0[t < 20, j].any()
    thr_deg = SensorObserver().thresholds[0] / DEG
    # detectable once |5 deg - beta| exceeds the threshold: beta > 5 + thr at t = 20 + thr s
    assert 0 < _first(flg0[:, j] > 0, t, 20.0) <= thr_deg + 0.5
    assert thr_deg == pytest.approx(6 * 0.2 * np.sqrt(2) * np.sqrt(0.1 / 1.9), rel=1e-12)


def test_gain_fault_at_fine_pitch_is_silent_and_harmless():
    """Pitch gain x1.2 while the blades sit at fine pitch (region II): |0.2*beta|
    is below the threshold, so no flag, and the estimate error stays noise-level."""
    rec = make_record(30.0, 5, region="II").inject("beta2_m2", "gain", 1.2, 0.0, 30.0)
    est, flg = run_observer(SensorObserver(), rec)
    assert flg.sum() == 0
    assert np.max(np.abs(est[:, 1] - rec.beta)) < 4 * 0.2 * DEG


def test_noise_free_parked_sensors_are_not_called_stuck():
    """Two noise-free (e.g. quantised) sensors of a parked blade both repeat: no flag."""
    obs = SensorObserver()
    row = [0.0] * 6 + [1.5, 1.5, 142.5, 142.5, 2e4, 2.8e6, 8.0]
    for _ in range(500):
        est, flg = obs.step(row)
    assert sum(flg) == 0 and est[:5] == (0.0, 0.0, 0.0, 1.5, 142.5)


def test_both_sensors_of_a_blade_flagged_falls_back_to_other_blades():
    obs = SensorObserver(frozen_samples=0)
    rng = np.random.default_rng(0)
    est = None
    for k in range(300):
        b = 10 * DEG + rng.normal(0, 0.2 * DEG, 6)
        row = list(b) + [1.7, 1.7, 161.5, 161.5, 3e4, 4.8e6, 15.0]
        if k >= 100:  # blade 1, sensor 1 stuck at 20 deg: isolated by the residual test
            row[IDX["beta1_m1"]] = 20 * DEG
        est, flg = obs.step(row)
    assert flg[IDX["beta1_m1"]] == 1.0
    obs.flags[IDX["beta1_m2"]] = True  # force the double fault (not isolable from redundancy)
    row[IDX["beta1_m1"]] = 20 * DEG
    est, _ = obs.step(row)
    others = [row[j] for j in range(6) if j not in PAIRS[0]]
    assert est[0] == pytest.approx(sum(others) / 4)


def test_step_io_layout():
    obs = SensorObserver()
    rows = make_record(20.0, 9, region="III").rows()
    est, flg = obs.step(rows[0])
    assert len(est) == len(ESTIMATE_CHANNELS) and len(flg) == len(FDI_CHANNELS)
    assert all(type(v) is float for v in est + flg)


def test_config_loads_and_bad_file_names_file_and_key(tmp_path):
    params = load_observer_params()
    assert params["sigma_beta"] == pytest.approx(0.2 * DEG)
    obs = SensorObserver.from_config()
    assert obs.thresholds[4] == pytest.approx(6 * 0.05 * np.sqrt(2) * np.sqrt(0.1 / 1.9))
    bad = tmp_path / "obs.yaml"
    text = (load_observer_params.__globals__["default_config_path"]()).read_text()
    bad.write_text(text.replace("n_detect: 10", "n_detect: 2.5"))
    with pytest.raises(ConfigError) as ei:
        load_observer_params(bad)
    assert ei.value.file == str(bad) and ei.value.key == "n_detect"
    bad.write_text(text.replace("k_release: 3.0", "k_release: 7.0"))
    with pytest.raises(ConfigError) as ei:
        load_observer_params(bad)
    assert ei.value.key == "k_release"
    bad.write_text(text + "sigma_tau: 90\n")
    with pytest.raises(ConfigError) as ei:
        load_observer_params(bad)
    assert ei.value.key == "sigma_tau"



def test_end_of_a_long_stuck_fault_does_not_flag_the_partner():
    """Regression (closed loop, thesis_ch4 with wind seed 2): the CUSUM onset test idles while
    a pair is in fault; before, the 200 s stuck beta1_m1 (2700-2900 s) charged it so far that
    the partner beta1_m2 was flagged at 2900.3 s, when the fault ended."""
    from windftc.studies.ch4.fdi_report import _scenario, run_mode
    from windftc_interfaces.contract import layout

    sc = _scenario("thesis_ch4", "none", seed=2, duration=2920.0)
    rec = run_mode(sc, "none", record=("fdi_flags",))
    t, fl = rec["t"], rec["fdi_flags"] >= 0.5
    names = layout("fdi_flags")
    assert fl[(t > 2700.1) & (t < 2900.0), names.index("beta1_m1")].all()
    assert not fl[t > 2690.0, names.index("beta1_m2")].any()
