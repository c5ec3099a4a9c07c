"""Chapter 6 through the graph: ``windftc run`` == in-process bit for bit (ASE and SMO).

Event-driven and bounded: 1 s of simulated time (5001 samples at the 5 kHz
current-loop rate) of each chapter-6 configuration with F3 windows of all four
kinds moved inside the run; every block is its own node process, lockstep.
The speed controller and the aero block step at 100 Hz (the diagram's
schedule): their topics carry 101 messages, at the samples ``k % 50 == 0``, and
held onto the 5 kHz stamps they are the in-process ports at every sample.
Both placements: ``default`` (DFIG + F3 injector + observer + current controller
in one container process, :mod:`windftc_interfaces.container`, the 5 kHz ports as frames
expanded by the recorder) and ``separate`` (one process per block); their bags,
decoded by an independent reader (rosbags), hold the same samples.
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
from windftc_interfaces.contract import TOPICS
from windftc_interfaces.diagram import CH6

pytestmark = pytest.mark.ros
HERE = Path(__file__).resolve().parent
WINDFTC = [sys.executable, "-m", "windftc.cli"]


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    """Run directories by (observer kind, placement), each run once per module."""
    root = tmp_path_factory.mktemp("ch6_graph")
    done = {}

    def get(kind: str, placement: str) -> Path:
        if (kind, placement) not in done:
            rid = f"{kind}-{placement}"
            proc = subprocess.run([*WINDFTC, "run", str(HERE / "scenarios" / f"graph_ch6_{kind}_1s.yaml"),
                                   "--bags", str(root), "--run-id", rid, "--placement", placement],
                                  capture_output=True, text=True, timeout=600)
            assert proc.returncode == 0, proc.stdout + proc.stderr
            done[kind, placement] = root / rid
        return done[kind, placement]
    return get


@pytest.mark.parametrize("kind,placement", [("ase", "default"), ("ase", "separate"), ("smo", "default")])
def test_ch6_graph_equals_in_process(bags, kind, placement):
    bag = bags(kind, placement)
    run = read_run(bag)
    assert run.meta["placement"] == placement
    if placement == "default":
        assert ["plant", "dfig_fault_injector", "dfig_current_observer",
                "dfig_current_controller"] in run.meta["processes"]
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


def _rosbags_samples(bag: Path):
    """Every message of the bag decoded by rosbags: {topic: [(stamp ns, values)]}."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.LATEST)
    out = {}
    with Reader(bag) as r:
        for conn, _t, raw in r.messages():
            if conn.msgtype not in ("sensor_msgs/msg/JointState", "rosgraph_msgs/msg/Clock"):
                continue
            m = ts.deserialize_cdr(raw, conn.msgtype)
            st = m.header.stamp if conn.msgtype.startswith("sensor") else m.clock
            vals = tuple(m.position) if conn.msgtype.startswith("sensor") else ()
            out.setdefault(conn.topic, []).append((st.sec * 10 ** 9 + st.nanosec, vals))
    return out


def test_container_bag_equals_separate_bag(bags):
    """A composed container and one process per block record the same samples (frames included)."""
    a, b = _rosbags_samples(bags("ase", "default")), _rosbags_samples(bags("ase", "separate"))
    topics = {TOPICS[k].name for k in ("clock", *CH6.vector_topics)}
    assert topics <= set(a) and set(a) == set(b)
    for name in topics:
        assert sorted(a[name]) == sorted(b[name]), name
    assert len(a[TOPICS["dfig_raw"].name]) == 5001 and len(a[TOPICS["dfig_load"].name]) == 101
