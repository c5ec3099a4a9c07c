"""Chapter 6 through the graph: ``windftc run`` == in-process bit for bit (ASE and SMO).

Event-driven and bounded: 1 s of simulated time (5001 samples at the 5 kHz
current-loop rate) of each chapter-6 configuration with F3 windows of all four
kinds moved inside the run; every block is its own node process, lockstep.
The speed controller and the aero block step at 100 Hz (the diagram's
schedule): their topics carry 101 messages, at the samples ``k % 50 == 0``, and
held onto the 5 kHz stamps they are the in-process ports at every sample.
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
from windftc_interfaces.diagram import CH6

pytestmark = pytest.mark.ros
HERE = Path(__file__).resolve().parent
WINDFTC = [sys.executable, "-m", "windftc.cli"]


@pytest.mark.parametrize("kind", ["ase", "smo"])
def test_ch6_graph_equals_in_process(tmp_path, kind):
    proc = subprocess.run([*WINDFTC, "run", str(HERE / "scenarios" / f"graph_ch6_{kind}_1s.yaml"),
                           "--bags", str(tmp_path), "--run-id", kind],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    bag = tmp_path / kind
    run = read_run(bag)
    sc = load_scenario(bag / "scenario.yaml")
    assert sc.diagram == "ch6" and len(sc.current_faults) == 4
    sim = simulate(sc, keep=CH6.vector_topics)
    sched = CH6.schedule(sc.dt, scenario=sc)
    assert set(sched.held_topics()) == {"dfig_load", "dfig_speed_ref", "dfig_current_ref"}
    for key in CH6.vector_topics:
        g, s = run.signals[key], sim.signals[key]
        n = sched.topic_ratio(key)
        assert len(g) == 5000 // n + 1, key
        assert np.array_equal(g.t, s.t[::n]), key
        assert np.array_equal(g.values, s.values[::n]), key
        assert np.array_equal(g.held(s.t).values, s.values), key  # ZOH == the fused loop's ports
    # the faults are live and isolated on the right axis
    fs, est = run.signals["dfig_fault_state"], run.signals["dfig_current_est"]
    assert fs["f_i_qr"].max() == 1.0 and fs["f_i_dr"].max() == 1.0
    t = est.t
    for (s0, s1, ch, _k, _v) in sc.current_faults:
        flag = est["fault_dr" if ch == "i_dr" else "fault_qr"]
        on = t[(t >= s0) & (t < s1) & (flag > 0.5)]
        assert len(on) and on[0] - s0 <= 1e-3 + 1e-9, (ch, s0)
    assert run.params["effective"]["dfig_current_observer"]
    assert run.params["turbine"]["d_f"] == 0.5
