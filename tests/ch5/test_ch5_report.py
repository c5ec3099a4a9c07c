"""``windftc report`` and ``windftc report --compare`` on chapter-5 bags (50 s, in-process)."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

WINDFTC = [sys.executable, "-m", "windftc.cli"]


def _cli(*args):
    proc = subprocess.run([*WINDFTC, *args], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def test_report_and_compare(tmp_path):
    bags = tmp_path / "bags"
    for law in ("smc", "softsmc", "fntsmc"):
        _cli("sim", "thesis_ch5", "--torque", law, "--set", "F2.start=20", "--set", "duration=50",
             "--bags", str(bags), "--run-id", law)
    out = _cli("report", str(bags / "fntsmc"), "--out", str(tmp_path / "r"))
    assert "eta_aero" in out
    m = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert m["t_fault"] == 20.0 and m["eta_aero"] > 90.0 and m["zeta_min"] < 0.9
    from windftc import open_run

    assert open_run(bags / "fntsmc").metrics["eta_aero"] == pytest.approx(m["eta_aero"], rel=1e-12)
    for png in ("ch5_speed.png", "ch5_torque.png", "ch5_power.png"):
        assert (tmp_path / "r" / png).stat().st_size > 10_000
    _cli("report", "--compare", *(str(bags / x) for x in ("smc", "softsmc", "fntsmc")),
         "--out", str(tmp_path / "c"))
    rows = json.loads((tmp_path / "c" / "compare.json").read_text())
    assert [r["label"] for r in rows] == ["smc", "softsmc", "fntsmc"]
    assert rows[2]["seed_eta_aero"] == 91.34 and rows[0]["seed_eta_elec"] == 69.64
    md = (tmp_path / "c" / "compare.md").read_text()
    assert "thesis eta_aero" in md and "72.72" in md
