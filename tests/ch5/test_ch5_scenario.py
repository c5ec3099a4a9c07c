"""Scenario ``thesis_ch5`` in the ``ch5`` diagram, in-process (fused loop), no ROS.

Bounds (docs/ch5.md, "Graph integration"): with the shipped seeded wind and
F2 from 600 s, every law, on the measured (true) wind and on the EKF estimate:
max |e| <= 0.015 rad/s and RMS e <= 3e-3 rad/s after the onset, eta_aero >= 99 %,
eta_elec >= 90 %, T_G,ref inside [0, 3500] N m; the EKF's error <= 0.1 m/s RMS,
<= 0.4 m/s peak after 20 s.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from windftc.bag import Run
from windftc_interfaces.fused import FusedLoop, step_by_step
from windftc.studies.ch5.metrics import compute_metrics_ch5, params_snapshot
from windftc.sim import build_components, sample_times, simulate
from windftc_interfaces.scenario import load_scenario, parse_scenario
from windftc_interfaces.diagram import CH5, diagram
from windftc_plant.wind import shipped_wind_dir
from windftc_plant.wind_ch5 import CH5_PROFILE_NAME, ch5_profile_text

LAWS = ("smc", "softsmc", "fntsmc")


def _sc(law="fntsmc", wind="measured", **over):
    sc = load_scenario("thesis_ch5")
    return sc.with_overrides(controllers={"torque": {"algorithm": law, "wind": wind}}, **over)


def test_wind_file_regenerates_byte_for_byte():
    path = shipped_wind_dir() / CH5_PROFILE_NAME
    assert ch5_profile_text() == path.read_text()
    assert ch5_profile_text(seed=6) != path.read_text()
    v = np.loadtxt(path, delimiter=",", comments=("#", "t,"))[:, 1]
    assert v.min() >= 3.4 and v.max() <= 6.7 and 4.8 < v.mean() < 5.6 and len(v) == 10001


def test_scenario_file():
    sc = load_scenario("thesis_ch5")
    assert sc.diagram == "ch5" and sc.turbine == "cart_600kw.yaml" and sc.duration == 1000.0
    (f,) = sc.faults
    assert (f.id, f.kind, f.start, f.end, f.severity) == ("F2", "torque_loss", 600.0, 1000.0, 1.0)
    again = parse_scenario(sc.to_dict())
    assert again.faults == sc.faults and again.diagram == "ch5" and again.controllers == sc.controllers


def test_blocks_declare_their_ports():
    comps = build_components(load_scenario("thesis_ch5"))
    for b in CH5.blocks:
        c = comps[b.name]
        assert (c.INPUTS, c.OUTPUTS, c.UPDATE_INPUTS) == (b.inputs, b.outputs, b.update_inputs)
    assert diagram("ch5") is CH5
    assert [b.name for b in CH5.order()] == ["plant", "wind_estimator", "torque_controller", "torque_loss"]


@pytest.mark.parametrize("law", LAWS)
def test_fused_equals_step_by_step(law):
    sc = _sc(law, "estimated").with_overrides(fault_params={"F2": {"start": 10.0}}, duration=30.0)
    times = sample_times(sc)
    a = build_components(sc)
    b = build_components(sc)
    for c in (*a.values(), *b.values()):
        c.reset()
    ref = step_by_step(CH5, a, times, CH5.vector_topics)
    loop = FusedLoop(CH5, b, times, CH5.vector_topics)
    got = loop.run_chunk(len(times))
    for k in CH5.vector_topics:
        assert np.array_equal(ref[k], got[k]), k


def _run(sc):
    r = simulate(sc, keep=CH5.vector_topics)
    m = compute_metrics_ch5(Run("x", Path("."), r.signals, sc.to_dict(), params_snapshot(sc), {}))
    return r, m


@pytest.mark.parametrize("wind", ["measured", "estimated"])
@pytest.mark.parametrize("law", LAWS)
def test_thesis_ch5_tracks_under_f2(law, wind):
    r, m = _run(_sc(law, wind))
    assert r.steps == 100000
    assert m["e_max_after"] <= 0.015 and m["e_rms_after"] <= 3e-3
    assert m["e_rms_before"] <= 3e-3
    assert m["eta_aero"] >= 99.0 and m["eta_elec"] >= 90.0
    assert m["zeta_min"] == pytest.approx(0.995 ** 70, abs=1e-12)
    u = r.signals["cmd_torque"]["tau_g_ref"]
    tg = r.signals["cart_truth"]["tau_g"]
    assert u.min() >= 0.0 and u.max() <= 3500.0 and tg.min() >= -1e-9 and tg.max() <= 3500.0 + 1e-9
    assert m["torque_limit_violations"] == 0
    ua = r.signals["cmd_torque_applied"]["tau_g_ref"]
    t = r.signals["cmd_torque"].t
    assert np.array_equal(ua[t < 600], u[t < 600])
    if wind == "estimated":
        est = r.signals["wind_estimate"]["v_w_hat"]
        err = (est - r.signals["cart_truth"]["v_w"])[t >= 20.0]
        assert np.sqrt(np.mean(err ** 2)) <= 0.1 and np.abs(err).max() <= 0.4 and abs(err.mean()) <= 0.02


def test_f2_costs_little_efficiency():
    _, with_f2 = _run(_sc("fntsmc"))
    _, healthy = _run(_sc("fntsmc").with_overrides(drop=["F2"]))
    assert abs(with_f2["eta_aero"] - healthy["eta_aero"]) <= 0.2
    assert healthy["zeta_min"] == 1.0


def test_cli_sim_torque_flag(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "windftc.cli", "sim", "thesis_ch5", "--torque", "smc",
                           "--duration", "50", "--bags", str(tmp_path), "--run-id", "s"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    snap = load_scenario(tmp_path / "s" / "scenario.yaml")
    assert snap.controllers["torque"]["algorithm"] == "smc" and snap.duration == 50.0
