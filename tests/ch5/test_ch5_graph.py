"""Chapter 5 through the graph: ``windftc run thesis_ch5 --torque <law>`` == ``windftc sim`` bit for bit.

Event-driven and bounded: a 20 s run with the F2 onset moved to 5 s (so the
torque-loss staircase is inside the run), each node one process, lockstep.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from windftc.bag import read_run
from windftc.sim import simulate
from windftc_interfaces.scenario import load_scenario
from windftc_interfaces.diagram import CH5

pytestmark = pytest.mark.ros
WINDFTC = [sys.executable, "-m", "windftc.cli"]


def _run(tmp: Path, law: str, *extra: str) -> Path:
    proc = subprocess.run([*WINDFTC, "run", "thesis_ch5", "--torque", law, "--set", "F2.start=5",
                           "--set", "duration=20", *extra, "--bags", str(tmp), "--run-id", law],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return tmp / law


@pytest.mark.parametrize("law", ["fntsmc", "smc"])
def test_ch5_graph_equals_in_process(tmp_path, law):
    bag = _run(tmp_path, law)
    run = read_run(bag)
    sc = load_scenario(bag / "scenario.yaml")
    assert sc.diagram == "ch5" and sc.controllers["torque"]["algorithm"] == law
    assert run.meta["controllers"]["torque"]["algorithm"] == law
    sim = simulate(sc, keep=CH5.vector_topics)
    for key in CH5.vector_topics:
        g, s = run.signals[key], sim.signals[key]
        assert len(g) == 2001, key
        assert np.array_equal(g.t, s.t), key
        assert np.array_equal(g.values, s.values), key
    # the fault is live in the run: zeta_f = 0.995 at 5 s, 0.995^2 at 6 s
    f2 = run.signals["fault_state"]["F2"]
    assert f2[499] == 0.0 and abs(f2[500] - 0.005) < 1e-12 and abs(f2[600] - (1 - 0.995 ** 2)) < 1e-12
    u, ua = run.signals["cmd_torque"]["tau_g_ref"], run.signals["cmd_torque_applied"]["tau_g_ref"]
    assert np.array_equal(ua[:500], u[:500]) and np.all(ua[500:] <= u[500:])
    # the effective parameters were recorded per block
    assert run.params["effective"]["torque_controller"]
    assert run.params["turbine"]["cp_max"] > 0.47
