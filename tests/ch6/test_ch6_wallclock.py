"""Chapter 6 in wall-clock mode: the container paces every 5 kHz sample to the wall clock.

``windftc run ... --clock wall`` with the default placement: the DFIG plant, F3
injector, current observer and current controller step in one process, each
sample on its own wall time (``WallPacer``); the 100 Hz speed controller and
aero block answer across processes and their answers are applied from the
first sample after they arrive.  Checked: the bag holds every 5 kHz sample of
the container's ports once, on the lockstep stamps; the run took at least its
simulated time (paced, never ahead of the wall); the container reports its
lateness and missed frames; and the F3 windows are still detected on the right
axis within 1 ms (the observer is in the 5 kHz loop, so no cross-process delay
reaches it).
"""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from windftc.bag import read_run
from windftc.bench import stepping_time
from windftc_interfaces.contract import TOPICS
from windftc_interfaces.diagram import CH6
from windftc_interfaces.scenario import load_scenario, sample_times

pytestmark = [pytest.mark.ros, pytest.mark.slow]
HERE = Path(__file__).resolve().parent


def test_ch6_wallclock_container_paces_every_sample(tmp_path):
    scen = HERE / "scenarios" / "graph_ch6_ase_1s.yaml"
    proc = subprocess.run([sys.executable, "-m", "windftc.cli", "run", str(scen), "--clock", "wall",
                           "--bags", str(tmp_path), "--run-id", "wall"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    bag = tmp_path / "wall"
    run = read_run(bag)
    assert run.meta["placement"] == "default"
    sc = load_scenario(bag / "scenario.yaml")
    t = sample_times(sc)
    container = next(g for g in run.meta["processes"] if "plant" in g)
    for name in container:
        for key in CH6.block(name).outputs:
            sig = run.signals[key]
            ratio = CH6.schedule(sc.dt, scenario=sc).topic_ratio(key)
            assert np.array_equal(sig.t, t[::ratio]), key
    log = (bag / "logs" / "plant.log").read_text()
    assert stepping_time(log.splitlines()) >= 0.95 * sc.duration  # paced to the wall clock
    m = re.search(r"wall clock: lateness p50 (\d+) / p99 (\d+) / max (\d+) us over (\d+) samples"
                  r".*missed frames: (.*)$", log, re.M)
    assert m, log[-2000:]
    assert int(m.group(4)) == sc.n_steps
    assert int(m.group(1)) <= int(m.group(2)) <= int(m.group(3))
    assert TOPICS["dfig_current_ref"].name in m.group(5), m.group(5)
    est = run.signals["dfig_current_est"]
    for (s0, s1, ch, _k, _v) in sc.current_faults:
        flag = est["fault_dr" if ch == "i_dr" else "fault_qr"]
        on = est.t[(est.t >= s0) & (est.t < s1) & (flag > 0.5)]
        assert len(on) and on[0] - s0 <= 1e-3 + 1e-9, (ch, s0)
