"""Model-based FDI of F5-F8 and active accommodation (issue 12), in process (fused loop)."""
from __future__ import annotations

import numpy as np
import pytest

from windftc_faults.models import FaultSpec
from windftc_interfaces.scenario import load_scenario
from windftc_interfaces.contract import layout

from windftc.studies.ch4.fdi_report import (REALISATIONS, _scenario, detectability_bounds, fdi_table,
                                pitch_detectability, run_mode, window_metrics)

#: Our stated delays (s, from the fault onset; F7 = fault 9, eta_dt 0.97 -> 0.92), benchmark faults on the thesis' turbine
#: (physical pitch realisation, the thesis' noise), PI pitch law.  F6 is introduced with a
#: 30 s ramp (benchmark fault 7): the delay counts from the ramp start.
STATED_DELAY_S = {"F1": 0.1, "F2": 0.1, "F3": 0.1, "F4": 0.1, "F5": 3.0, "F6": 35.0, "F7": 30.0,
                  "F8": 0.03}
#: The same under EM-FOPID (passive): its smoother commands excite the actuators less.
STATED_DELAY_EM_FOPID_S = {**STATED_DELAY_S, "F5": 15.0, "F6": 40.0}
#: Benchmark requirements our diagnoser meets there; F5 and F6 are shown unattainable below.
MET_REQUIREMENT = {"F1", "F2", "F3", "F4", "F8"}
#: odgaard2013 as shipped (benchmark realisation and noise), PI: the delays we state.
STATED_DELAY_BENCHMARK_S = {"F5": 2.0, "F6": 45.0, "F7": 30.0, "F8": 0.03}
THESIS_TURBINE = "benchmark_4p8mw.yaml"


@pytest.fixture(scope="module")
def odgaard():
    """The benchmark's nine faults on the thesis' turbine (physical realisation, thesis noise)."""
    sc = _scenario("odgaard2013", "none", turbine=THESIS_TURBINE)
    rec = run_mode(sc, "none")
    return sc, rec, fdi_table(sc, rec)


@pytest.fixture(scope="module")
def benchmark():
    """odgaard2013 as shipped: the benchmark realisation and the benchmark model's noise."""
    sc = _scenario("odgaard2013", "none")
    rec = run_mode(sc, "none")
    return sc, rec, fdi_table(sc, rec)


@pytest.fixture(scope="module")
def physical():
    """odgaard2013 with the same noise on the physical-state actuators."""
    sc = _scenario("odgaard2013", "none", turbine=REALISATIONS["physical"])
    rec = run_mode(sc, "none", record=("truth", "cmd_pitch"))
    return sc, rec


def test_fault8_offset_reaches_the_measured_torque():
    sc = load_scenario("tune_region3").with_overrides(
        duration=20.0, faults=[FaultSpec("F8", "converter_offset", 10.0, 20.0, value=500.0)])
    rec = run_mode(sc, "none", record=("sensors", "plant_params", "fault_state", "cmd_torque"))
    t = rec["t"]
    i_off = layout("plant_params").index("tau_g_offset")
    assert rec["plant_params"][t < 9.99, i_off].max() == 0.0
    inside = (t >= 10.0) & (t < 19.995)
    assert np.all(rec["plant_params"][inside, i_off] == 500.0)
    assert rec["fault_state"][inside, layout("fault_state").index("F8")].min() == 1.0
    tq = rec["sensors"][:, layout("sensors").index("tau_g_m")] - rec["cmd_torque"][:, 0]
    before = tq[(t > 5) & (t < 10)].mean()
    after = tq[(t > 12) & (t < 20)].mean()
    assert after - before == pytest.approx(500.0, abs=60.0)


def test_every_fault_class_detected_and_isolated_within_stated_delay(odgaard):
    sc, rec, tab = odgaard
    seen = set()
    for r in tab["faults"]:
        seen.add(r["id"])
        assert r["detected"] and r["isolated"], r
        assert r["isolation_delay_s"] <= STATED_DELAY_S[r["id"]], r
        if r["id"] in MET_REQUIREMENT:
            assert r["meets_requirement"], r
    assert seen == {"F1", "F2", "F3", "F4", "F5", "F6", "F7", "F8"}
    assert tab["false_alarms_total"] == 0 and tab["missed"] == 0


def test_every_fault_detected_and_isolated_under_em_fopid():
    sc = _scenario("odgaard2013", "passive", turbine=THESIS_TURBINE)
    tab = fdi_table(sc, run_mode(sc, "passive"))
    for r in tab["faults"]:
        assert r["detected"] and r["isolated"], r
        assert r["isolation_delay_s"] <= STATED_DELAY_EM_FOPID_S[r["id"]], r
    assert tab["false_alarms_total"] == 0 and tab["missed"] == 0


def test_f5_f6_requirements_unattainable_by_any_detector(odgaard, physical):
    """The known-signal bound: even a detector told the fault's onset and parameters could not
    meet 8 Ts (F5) or 600 Ts (F6) on the physical-state plant, with the thesis' pitch-sensor
    noise or the benchmark model's (docs/fdi.md)."""
    for sc, rec in (odgaard[:2], physical):
        bounds = {b["id"]: b for b in detectability_bounds(sc, rec)}
        assert set(bounds) == {"F5", "F6"}
        for b in bounds.values():
            assert b["best_case_pd"] < 1e-3, (sc.turbine, b)
        # the bound's nominal model is the plant's own: no fault, no residual
        quiet = pitch_detectability(sc, rec, blade=2, start=2800.0, n_samples=600)
        assert quiet["residual_rms_deg"] < 1e-9


def test_f5_requirement_attainable_in_the_benchmark_realisation(benchmark, physical):
    """The tf2ss state switch makes blade 2's angle jump to (5.73/11.11)^2 of itself at the onset
    of fault 6: within 8 samples the known-signal deflection is large enough for P_D ~ 1."""
    sc, rec, _ = benchmark
    b = {x["id"]: x for x in detectability_bounds(sc, rec)}["F5"]
    assert b["samples"] == 8 and b["best_case_pd"] > 0.99, b
    p = {x["id"]: x for x in detectability_bounds(*physical)}["F5"]
    assert b["deflection"] > 10.0 * p["deflection"], (b, p)
    # the jump itself, on the true angle, and back at the end
    names = layout("truth")
    t, beta2 = rec["t"], rec["truth"][:, names.index("beta2")]
    k = int(np.flatnonzero(t >= 2900.0 - 1e-9)[0])
    assert beta2[k + 1] == pytest.approx(beta2[k] * (5.73 / 11.11) ** 2, abs=np.radians(0.2))


def test_benchmark_realisation_actuator_and_system_faults_isolated(benchmark):
    """odgaard2013 as shipped: F5 = fault 6 (5.73, 0.45) and F6 = fault 7 (3.42, 0.9) are
    isolated as their class (the diagnoser takes the end points from the scenario), F7, F8 too."""
    sc, rec, tab = benchmark
    rows = {r["id"]: r for r in tab["faults"] if r["id"] in STATED_DELAY_BENCHMARK_S}
    assert set(rows) == set(STATED_DELAY_BENCHMARK_S)
    for fid, r in rows.items():
        assert r["detected"] and r["isolated"], r
        assert r["isolation_delay_s"] <= STATED_DELAY_BENCHMARK_S[fid], r
    assert rows["F8"]["meets_requirement"], rows["F8"]  # on tau_g,m, 9.5 N m noise
    ident = rec["fdi_ident"]
    k = int(np.flatnonzero(rec["t"] >= 2990.0)[0])
    wn, ze = ident[k, layout("fdi_ident").index("omega_n2")], ident[k, layout("fdi_ident").index("zeta2")]
    assert (wn, ze) == pytest.approx((5.73, 0.45), rel=1e-9)


def test_fault8_acts_on_the_converter_output_at_once():
    """Benchmark model: the offset is added after the converter lag, so the true torque and
    P_g jump by the offset within one sample."""
    sc = load_scenario("tune_region3").with_overrides(
        duration=12.0, faults=[FaultSpec("F8", "converter_offset", 10.0, 12.0, value=100.0)])
    rec = run_mode(sc, "none", record=("truth", "cmd_torque"))
    t, names = rec["t"], layout("truth")
    tg = rec["truth"][:, names.index("tau_g")]
    k = int(np.flatnonzero(t >= 10.0 - 1e-9)[0])
    jump = (tg[k + 1] - tg[k]) - (tg[k] - tg[k - 1])  # minus the converter's own motion
    assert jump == pytest.approx(100.0, abs=2.0)


def test_no_false_alarm_fault_free_five_wind_seeds():
    for seed in range(1, 6):
        sc = _scenario("fault_free", "none", seed=seed)
        tab = fdi_table(sc, run_mode(sc, "none"))
        assert tab["false_alarms_total"] == 0, (seed, tab["false_alarms"])


@pytest.mark.parametrize("turbine", [None, REALISATIONS["benchmark"]])
@pytest.mark.parametrize("kind,cls,other", [("pitch_hydraulic", "F5", "F6"), ("pitch_air", "F6", "F5")])
def test_f5_and_f6_told_apart_on_the_same_blade(kind, cls, other, turbine):
    base = load_scenario("tune_region3")
    if turbine:  # the benchmark realisation and noise: the bank restarts members at CUSUM 0
        base = base.with_overrides(turbine=turbine)
    sc = base.with_overrides(faults=[FaultSpec(cls, kind, 150.0, 250.0, blade=2, severity=1.0)])
    rec = run_mode(sc, "none", record=("truth", "fdi_flags", "fdi_actuator", "fdi_ident"))
    fa, t = rec["fdi_actuator"], rec["t"]
    names = layout("fdi_actuator")
    on = fa[:, names.index(f"{cls}_2")] >= 0.5
    assert on[(t >= 150) & (t < 260)].any()
    assert not (fa[:, names.index(f"{other}_2")] >= 0.5).any()
    for b in (1, 3):
        assert not (fa[:, names.index(f"pitch{b}")] >= 0.5).any()
    k = np.flatnonzero(t >= 245.0)[0]  # identified, late in the fault window
    assert on[k]
    ident = rec["fdi_ident"][k]
    wn, ze = ident[layout("fdi_ident").index("omega_n2")], ident[layout("fdi_ident").index("zeta2")]
    assert (wn, ze) == pytest.approx((3.42, 0.9) if cls == "F5" else (5.73, 0.45), rel=1e-9)


@pytest.mark.parametrize("name, turbine", [("odgaard2013", THESIS_TURBINE), ("thesis_ch4", None)])
def test_accommodation_never_worse_than_passive_in_fault_windows(name, turbine):
    got = {}
    for mode in ("passive", "active"):
        sc = _scenario(name, mode, turbine=turbine)
        got[mode] = window_metrics(sc, run_mode(sc, mode))
    for p, a in zip(got["passive"], got["active"]):
        assert (p["id"], p["start"]) == (a["id"], a["start"])
        assert a["pg_err_l2"] <= p["pg_err_l2"] * (1 + 1e-3), (a, p)
        assert a["speed_rms"] <= p["speed_rms"] * (1 + 1e-3), (a, p)
