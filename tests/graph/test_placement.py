"""Chapter 4 with the plant and its sensor-fault injector composed in one container.

``windftc run --placement plant_injector`` (the simulated turbine and its
injector are one piece of simulated hardware): two nodes in one process, one
compiled loop between them, the controllers, observer and diagnoser in their
own processes.  Bounded and event-driven: 3 s of the 60 s graph scenario
(faults included), compared bit for bit with the fused in-process loop.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from windftc.bag import read_run
from windftc.sim import simulate
from windftc_interfaces.diagram import CH4
from windftc_interfaces.scenario import load_scenario

pytestmark = pytest.mark.ros
HERE = Path(__file__).resolve().parent
SCENARIO = HERE.parent / "scenarios" / "graph_60s.yaml"


def test_ch4_container_placement_equals_in_process(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "windftc.cli", "run", str(SCENARIO), "--duration", "3",
                           "--placement", "plant_injector", "--bags", str(tmp_path), "--run-id", "pi"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    run = read_run(tmp_path / "pi")
    assert ["plant", "fault_injector"] in run.meta["processes"] and len(run.meta["processes"]) == 5
    sim = simulate(load_scenario(tmp_path / "pi" / "scenario.yaml"))
    for key in CH4.vector_topics:
        g, s = run.signals[key], sim.signals[key]
        assert len(g) == 301, key
        assert np.array_equal(g.t, s.t) and np.array_equal(g.values, s.values), key
    assert len(run.signals.get("sensors_raw").t) == 301


def test_unknown_placement_is_one_line_and_status_2(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "windftc.cli", "run", "thesis_ch4", "--duration", "0.1",
                           "--placement", "nowhere", "--bags", str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2
    assert "no placement 'nowhere'" in proc.stderr and "Traceback" not in proc.stderr
