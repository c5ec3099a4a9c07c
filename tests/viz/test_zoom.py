"""Zoomed fault figures: one per fault window, with the detection instant."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from windftc.bag import Run
from windftc.metrics import fault_windows
from windftc.studies.ch4.metrics import compute_metrics
from windftc.sim import simulate
from windftc.studies.ch4.zoom import PAD, detection_instant, plot_fault_zooms
from windftc_interfaces.scenario import load_scenario

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "graph_60s.yaml"


@pytest.fixture(scope="module")
def run():
    sc = load_scenario(SCENARIO)
    r = simulate(sc)
    from windftc.study import params_snapshot as _params

    return Run("z", Path("."), r.signals, sc.to_dict(), _params(sc), {})


def test_one_zoom_per_fault_window(run, tmp_path):
    paths = plot_fault_zooms(run, tmp_path)
    windows = fault_windows(run)
    assert len(paths) == len(windows) == 3
    assert [p.name for p in paths] == ["zoom_00_F1_beta1_m1.png", "zoom_01_F4_omega_r_m2.png",
                                       "zoom_02_F5_2.png"]
    for p in paths:
        assert p.stat().st_size > 10_000  # a rendered figure, not an empty canvas


def test_detection_instant_matches_the_fdi_metric(run):
    m = compute_metrics(run)
    w = next(w for w in fault_windows(run) if w["id"] == "F1")
    det = detection_instant(run, w)
    assert det is not None and w["start"] <= det <= w["start"] + 1.0
    f1 = next(d for d in m["detection"]["faults"] if d["id"] == "F1")
    assert det - w["start"] == pytest.approx(f1["delay_s"], abs=1e-9)
    # an actuator fault is marked where the fault diagnoser isolates it
    w5 = next(w for w in fault_windows(run) if w["id"] == "F5")
    f5 = next(d for d in m["detection"]["faults"] if d["id"] == "F5")
    det5 = detection_instant(run, w5)
    if f5["detected"]:
        assert det5 - w5["start"] == pytest.approx(f5["delay_s"], abs=1e-9)
    else:
        assert det5 is None
    assert PAD > 0
