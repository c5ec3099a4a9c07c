"""Active accommodation (diagram ch4_ftc) through the node graph equals the in-process run."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from windftc.bag import read_run
from windftc.sim import simulate
from windftc_interfaces.scenario import load_scenario

pytestmark = pytest.mark.ros
SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "graph_60s.yaml"


def test_ch4_ftc_graph_equals_in_process(tmp_path):
    text = SCENARIO.read_text().replace("name: graph_60s", "name: ftc_graph\ndiagram: ch4_ftc")
    sc_file = tmp_path / "ftc.yaml"
    sc_file.write_text(text)
    r = subprocess.run([sys.executable, "-m", "windftc.cli", "run", str(sc_file), "--duration", "5",
                        "--bags", str(tmp_path / "bags"), "--run-id", "f"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    bag = tmp_path / "bags" / "f"
    run = read_run(bag)
    sim = simulate(load_scenario(bag / "scenario.yaml"))
    assert "cmd_pitch_ftc" in run.signals and "fdi_actuator" in run.signals
    for key, s in sim.signals.items():
        assert np.array_equal(run.signals[key].values, s.values), key
