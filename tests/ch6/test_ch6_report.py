"""Chapter-6 report: metrics, plots and --compare from recorded bags (in-process runs, 1 s)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from windftc.bag import read_run
from windftc.summary import compare_runs, report_bag

HERE = Path(__file__).resolve().parent
WINDFTC = [sys.executable, "-m", "windftc.cli"]


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ch6bags")
    out = {}
    for rid, sc, extra in (("ase", "ase", []), ("smo", "smo", []),
                           ("fsmc", "ase", ["--set", "controllers.current.kind=fsmc"])):
        proc = subprocess.run([*WINDFTC, "sim", str(HERE / "scenarios" / f"graph_ch6_{sc}_1s.yaml"), *extra,
                               "--bags", str(tmp), "--run-id", rid], capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        out[rid] = tmp / rid
    return out


def test_report_metrics_and_plots(bags, tmp_path):
    res = report_bag(bags["ase"], tmp_path / "rep")
    m = res["metrics"]
    assert m["samples"] == 5001 and m["label"] == "FTSMC+ASE"
    assert m["missed_windows"] == 0 and len(m["windows"]) == 4
    assert all(w["delay_ms"] <= 1.0 and w["coverage"] > 0.99 for w in m["windows"])
    assert m["false_alarm_episodes"] == 0
    assert m["qs_rms"] is not None and m["speed_err_rms"] < 0.1
    assert {p.name for p in res["plots"]} == {"ch6_speed.png", "ch6_powers.png", "ch6_currents.png",
                                              "ch6_surfaces.png"}
    assert "F3 windows and detection" in Path(res["md"]).read_text()
    from windftc import open_run

    om = open_run(bags["ase"]).metrics  # the analysis API uses the run's study too
    assert om["qs_rms"] == pytest.approx(m["qs_rms"], rel=1e-12) and om["label"] == m["label"]


def test_compare(bags, tmp_path):
    runs = [read_run(bags[k]) for k in ("fsmc", "ase", "smo")]
    res = compare_runs(runs, [r.run_id for r in runs], tmp_path / "cmp")
    labels = [r["label"] for r in res["rows"]]
    assert labels == ["FSMC+ASE", "FTSMC+ASE", "FTSMC+SMO"]
    q = {r["label"]: r["qs_rms"] for r in res["rows"]}
    assert q["FTSMC+ASE"] < q["FSMC+ASE"]  # the seed's claim: FTSMC tracks Q_s better than FSMC
