"""The benchmark pitch realisation through the node graph equals the in-process run (issue 18)."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from windftc.bag import read_run
from windftc.sim import simulate
from windftc_faults.scenario import load_scenario

pytestmark = pytest.mark.ros

SCENARIO = """\
name: graph_benchmark_realisation
description: 5 s above rated, benchmark fault 6 on actuator 2 in the tf2ss realisation.
duration: 5
dt: 0.01
seed: 7
wind:
  model: {mean: 15.0, turbulence_intensity: 0.1, seed: 11}
  shear_tower_shadow: true
turbine: odgaard2013_4p8mw.yaml
controllers: {pitch: {algorithm: pi}}
faults:
  - {id: F5, kind: pitch_hydraulic, target: 2, severity: 1.0, omega_nf: 5.73, zeta_f: 0.45,
     start: 2, end: 4}
"""


def test_benchmark_realisation_graph_equals_in_process(tmp_path):
    sc_file = tmp_path / "bench.yaml"
    sc_file.write_text(SCENARIO)
    r = subprocess.run([sys.executable, "-m", "windftc.cli", "run", str(sc_file),
                        "--bags", str(tmp_path / "bags"), "--run-id", "b"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    bag = tmp_path / "bags" / "b"
    run = read_run(bag)
    sim = simulate(load_scenario(bag / "scenario.yaml"))
    for key, s in sim.signals.items():
        assert np.array_equal(run.signals[key].values, s.values), key
    # the run did see the onset jump of blade 2 (x 5.73^2/11.11^2 at 2 s) and the jump back at 4 s
    tr = run.signals["truth"]
    b2 = tr["beta2"]
    k = int(np.flatnonzero(tr.t >= 2.0 - 1e-9)[0])
    assert b2[k + 1] < 0.5 * b2[k]
    k = int(np.flatnonzero(tr.t >= 4.0 - 1e-9)[0])
    assert b2[k + 1] > 2.0 * b2[k]
