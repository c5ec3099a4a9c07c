"""Issue 20 item 12: an interrupted run (``--timeout``, Ctrl-C, SIGTERM) stops the plant
first and lets every node's queued samples reach the bag (bounded) before stopping the
others, so the fault diagnoser's outputs end at the same sample as the loop's.
(On main every node got SIGINT at once; a diagnoser lagging by ~11 s lost its backlog.)"""
from __future__ import annotations

import pytest

from rosprobe import GRAPH_60S

pytestmark = pytest.mark.ros


def test_interrupted_run_keeps_every_nodes_last_sample(tmp_path):
    from windftc.bag import read_run
    from windftc.study import params_snapshot as _params
    from windftc.graph import run_graph
    from windftc_faults.scenario import load_scenario

    sc = load_scenario(GRAPH_60S)

    def ctrl_c_at_20_s(k, n):  # the event: the plant reports step 2000 (as Ctrl-C would)
        if k >= 2000:
            raise KeyboardInterrupt
    run = run_graph(sc, tmp_path / "cut", _params(sc), progress=ctrl_c_at_20_s)
    assert run.interrupted
    r = read_run(run.bag)
    assert 0 < len(r.signals["cmd_pitch"]) < sc.n_steps
    loop_end = r.signals["cmd_pitch"].t[-1]
    assert r.signals["sensors"].t[-1] == loop_end
    for key in ("fdi_actuator", "fdi_ident", "cmd_pitch_ftc", "cmd_torque_ftc"):
        s = r.signals[key]
        assert s.t[-1] == loop_end, (key, s.t[-1], loop_end)
        assert len(s) == len(r.signals["cmd_pitch"]), key
