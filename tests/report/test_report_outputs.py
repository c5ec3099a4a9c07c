"""Plots, summary and comparison files of synthetic runs."""
import json
import math

import numpy as np
import pytest

from windftc.plots import envelope
from windftc.studies.ch4.metrics import compute_metrics
from windftc.studies.ch4 import write_summary
from windftc.summary import compare_runs, report

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
FAULTS = [
    {"id": "F1", "kind": "sensor_fixed", "target": "beta1_m1", "value": 5.0, "start": 2.0, "end": 4.0},
    {"id": "F5", "kind": "pitch_hydraulic", "target": 2, "severity": 1.0, "start": 6.0, "end": 8.0},
]


def _run(run_factory, p_drop=1e5, run_id="synthetic"):
    n = 1000
    t = np.arange(n) * 0.01
    flags = {"beta1_m1": ((t >= 2.25) & (t < 4.0)).astype(float)}
    return run_factory(n=n, truth={"p_g": 4.8e6 - p_drop, "v_w": 15.0 + np.sin(t)},
                       flags=flags, faults=FAULTS, run_id=run_id)


def test_envelope_keeps_extremes_and_bounds_points():
    n = 440_000
    t = np.arange(n) * 0.01
    y = np.zeros(n)
    y[123_457] = 7.0     # a one-sample spike must survive decimation
    y[300_001] = -2.0
    tm, ym, lo, hi = envelope(t, y, 2000)
    assert tm.size <= 2000
    assert hi.max() == 7.0 and lo.min() == -2.0
    assert ym.max() < 7.0                       # the mean alone would hide it
    assert tm[0] >= t[0] and tm[-1] <= t[-1] and np.all(np.diff(tm) > 0)
    # short signals pass through untouched
    t2, y2, lo2, hi2 = envelope(t[:100], y[:100], 2000)
    assert np.array_equal(y2, y[:100]) and np.array_equal(lo2, hi2)


@pytest.fixture(scope="module")
def reported(run_factory, tmp_path_factory):
    """One full report (plotting costs ~0.5 s a figure, so it is shared)."""
    out = tmp_path_factory.mktemp("report")
    return out, report(_run(run_factory), out)


def test_make_plots_writes_nonempty_pngs(reported):
    _, res = reported
    paths = res["plots"]
    full = ["power.png", "speeds.png", "pitch.png", "wind.png", "fdi.png"]
    assert [p.name for p in paths][:5] == full
    assert all(p.name.startswith("zoom_") for p in paths[5:])  # one per fault window
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 5000


def test_no_fdi_plot_without_flags(run_factory, tmp_path):
    from windftc.studies.ch4.plots import plot_fdi
    assert plot_fdi(run_factory(n=200), tmp_path / "fdi.png") is None
    assert not (tmp_path / "fdi.png").exists()


def test_summary_contains_metrics_faults_and_plots(reported):
    tmp_path, res = reported
    md = res["md"].read_text()
    page = res["html"].read_text()
    m = res["metrics"]
    assert m["pg_err_l2"] == pytest.approx(1e5 * math.sqrt(1000))
    assert "3.1623e+06" in md and "3.1623e+06" in page          # 1e5 * sqrt(1000)
    assert "synthetic" in md and "pitch.algorithm" not in md      # meta controllers win
    assert "pitch=PI" in md
    row = next(line for line in md.splitlines() if line.startswith("| F1 | sensor_fixed | beta1_m1 | 2 | 4 | detected"))
    assert "| 0.25 |" in row                                      # detection delay
    assert "not observed by the sensor observer" in md
    for name in ("power.png", "speeds.png", "pitch.png", "wind.png", "fdi.png"):
        assert f"({name})" in md and f'src="{name}"' in page
    assert page.startswith("<!DOCTYPE html>") and "http" not in page
    assert json.loads((tmp_path / "metrics.json").read_text())["pg_err_l2"] == pytest.approx(m["pg_err_l2"])
    # Markdown table cells must not be split by the '|' of the norm symbol
    perf = next(line for line in md.splitlines() if "sample vector" in line and "P_g,opt" in line)
    assert perf.replace("\\|", "").count("|") == 3


def test_write_summary_uses_relative_image_paths(run_factory, reported, tmp_path):
    run = _run(run_factory)
    plots = [tmp_path / "img" / p.name for p in reported[1]["plots"]]  # paths only
    md_path, html_path = write_summary(run, compute_metrics(run), plots, tmp_path)
    assert "(img/power.png)" in md_path.read_text()
    assert 'src="img/power.png"' in html_path.read_text()
    assert str(tmp_path) not in html_path.read_text()


def test_compare_runs_against_thesis_values(run_factory, tmp_path):
    runs = [_run(run_factory, d, rid) for d, rid in ((3e5, "r-pi"), (2e5, "r-fopid"), (1e5, "r-em"))]
    res = compare_runs(runs, ["PI", "FOPID", "EM-FOPID"], tmp_path)
    rows = {r["label"]: r for r in res["rows"]}
    assert rows["PI"]["seed_pg_err_l2"] == 1.6814e8
    assert rows["EM-FOPID"]["seed_pg_err_l2"] == 1.4591e8
    assert rows["FOPID"]["ratio_to_seed"] == pytest.approx(2e5 * math.sqrt(1000) / 1.4923e8)
    assert [rows[k]["rank"] for k in ("PI", "FOPID", "EM-FOPID")] == [3, 2, 1]
    md = res["md"].read_text()
    assert "1.6814e+08" in md and "r-em" in md and "(compare_power.png)" in md
    png = res["plots"][0].read_bytes()
    assert png[:8] == PNG_MAGIC and len(png) > 5000
    assert json.loads((tmp_path / "compare.json").read_text())[0]["label"] == "PI"


def test_compare_runs_rejects_mismatched_labels(run_factory, tmp_path):
    with pytest.raises(ValueError):
        compare_runs([_run(run_factory)], ["PI", "FOPID"], tmp_path)
