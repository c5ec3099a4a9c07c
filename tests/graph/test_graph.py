"""The node graph end to end: separate processes, lockstep, recorded, read back.

One 60 s run of ``tests/scenarios/graph_60s.yaml`` (above-rated turbulent
wind, a stuck pitch sensor, a speed-sensor gain fault and a hydraulic pitch
fault) is made once per session with ``windftc run``; the tests read only
the bag it leaves.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from windftc.bag import read_run, topics_of
from windftc.sim import simulate
from windftc_interfaces.scenario import load_scenario
from windftc_interfaces.contract import TOPICS, TYPE_HASHES
from windftc_interfaces.diagram import CH4

pytestmark = pytest.mark.ros
HERE = Path(__file__).resolve().parent
SCENARIO = HERE.parent / "scenarios" / "graph_60s.yaml"
WINDFTC = [sys.executable, "-m", "windftc.cli"]
VECTOR = CH4.vector_topics  # every block output of the declared diagram

sys.path.insert(0, str(HERE.parent / "hil"))
from rosprobe import wait_run_started  # noqa: E402


@pytest.fixture(scope="session")
def graph_bag(tmp_path_factory) -> Path:
    bags = tmp_path_factory.mktemp("bags")
    proc = subprocess.run([*WINDFTC, "run", str(SCENARIO), "--bags", str(bags), "--run-id", "g60"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return bags / "g60"


def test_bag_layout_and_counts(graph_bag):
    meta = yaml.safe_load((graph_bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    assert meta["relative_file_paths"] == ["g60.mcap"]
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]}
    n = 6001  # t = 0 .. 60 s inclusive
    for key in ("clock", *VECTOR):
        assert counts[TOPICS[key].name] == n, key
    for t in meta["topics_with_message_count"]:
        md = t["topic_metadata"]
        assert md["serialization_format"] == "cdr"
        assert md["type_description_hash"] == TYPE_HASHES[md["type"]]
    for snap in ("scenario.yaml", "params.yaml", "run.yaml"):
        assert (graph_bag / snap).is_file()
    assert yaml.safe_load((graph_bag / "run.yaml").read_text())["windftc_version"]


def test_readable_by_rosbags(graph_bag):
    """An independent reader/deserializer sees the same values as ours."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    ours = read_run(graph_bag)
    with AnyReader([graph_bag], default_typestore=get_typestore(Stores.ROS2_KILTED)) as reader:
        conns = [c for c in reader.connections if c.topic == TOPICS["truth"].name]
        assert conns and conns[0].msgtype == "sensor_msgs/msg/JointState"
        vals, stamps = [], []
        for conn, _ts, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            vals.append(np.asarray(msg.position))
            stamps.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
            assert tuple(msg.name) == TOPICS["truth"].channel_names
    assert np.array_equal(np.asarray(vals), ours.signals["truth"].values)
    assert np.allclose(stamps, ours.signals["truth"].t, atol=1e-9)


def test_readable_by_mcap(graph_bag):
    from mcap.reader import make_reader

    with open(graph_bag / "g60.mcap", "rb") as fh:
        reader = make_reader(fh)
        header = reader.get_header()
        summary = reader.get_summary()
        assert header.profile == "ros2"
        assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
        assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
        schema = next(s for s in summary.schemas.values() if s.name == "sensor_msgs/msg/JointState")
        assert b"MSG: std_msgs/Header" in schema.data
        assert summary.statistics.message_count >= 10 * 6001
    assert topics_of(graph_bag)[TOPICS["cmd_pitch"].name] == "sensor_msgs/msg/JointState"


def test_graph_equals_in_process(graph_bag):
    """Lockstep graph (one compiled step per message) and the fused in-process loop agree bit for bit."""
    run = read_run(graph_bag)
    sim = simulate(load_scenario(graph_bag / "scenario.yaml"))
    for key in VECTOR:
        g, s = run.signals[key], sim.signals[key]
        assert g.values.shape == s.values.shape, key
        assert np.array_equal(g.t, s.t), key
        assert np.array_equal(g.values, s.values), key


def test_graph_run_behaves(graph_bag):
    """Physics and FDI through the graph: limits, rated operation, faults isolated."""
    run = read_run(graph_bag)
    tr, flags = run.signals["truth"], run.signals["fdi_flags"]
    deg = np.pi / 180
    for i in (1, 2, 3):
        beta = tr[f"beta{i}"]
        assert beta.min() >= -3 * deg - 1e-12 and beta.max() <= 90 * deg + 1e-12
        assert np.abs(tr[f"beta_dot{i}"]).max() <= 8 * deg + 1e-9
    settled = tr.t > 5
    assert abs(np.mean(tr["omega_g"][settled]) - 162.0) < 3.0
    assert abs(np.mean(tr["p_g"][settled]) - 4.8e6) / 4.8e6 < 0.05
    t = flags.t
    # F1: beta1_m1 stuck at 20 deg during 15..25 s is isolated and only it.
    f1 = flags["beta1_m1"]
    assert f1[(t > 15.5) & (t < 25)].min() == 1.0
    assert f1[t < 15].max() == 0.0
    assert flags["beta1_m2"].max() == 0.0
    # F4: omega_r_m2 gain 1.1 during 30..40 s.
    f4 = flags["omega_r_m2"]
    assert f4[(t > 30.5) & (t < 40)].min() == 1.0
    assert flags["omega_r_m1"].max() == 0.0
    # Fault ground truth recorded with the exact windows.
    fs = run.signals["fault_state"]
    assert np.array_equal(fs["F1"] > 0, (fs.t >= 15) & (fs.t < 25))
    # F5 reaches the plant: blade-2 actuator parameters change in its window.
    pp = run.signals["plant_params"]
    assert np.all(pp["omega_n2"][(pp.t >= 42) & (pp.t < 55)] < 4.0)
    assert np.all(pp["omega_n1"] == pp["omega_n1"][0])


def test_report_from_graph_bag(graph_bag, tmp_path):
    proc = subprocess.run([*WINDFTC, "report", str(graph_bag), "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    md = (tmp_path / "summary.md").read_text()
    assert "F1" in md and "beta1_m1" in md
    assert (tmp_path / "power.png").stat().st_size > 1000


def wait_for_progress(proc, decile: int = 1, timeout: float = 180.0) -> list:
    """Event, not a sleep: the launcher's progress line (every 10 %) for ``decile`` appeared."""
    import queue
    import re
    import threading

    lines: "queue.Queue[str]" = queue.Queue()
    seen: list = []  # every stderr line (the pump keeps reading: use it instead of communicate)

    def pump():
        for ln in proc.stderr:
            seen.append(ln)
            lines.put(ln)
    threading.Thread(target=pump, daemon=True).start()
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            ln = lines.get(timeout=0.5)
        except queue.Empty:
            continue
        m = re.search(r"(\d+\.\d)%", ln)
        if m and float(m.group(1)) >= 10 * decile:
            return seen
    pytest.fail("the graph never made progress")


def test_interrupted_run_leaves_readable_bag(tmp_path):
    """SIGINT to `windftc run` mid-way: exit 130 and a bag that both readers open."""
    proc = subprocess.Popen([*WINDFTC, "run", str(SCENARIO), "--bags", str(tmp_path),
                             "--run-id", "cut"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    bag = tmp_path / "cut"
    seen = wait_for_progress(proc)  # 10 % of the run recorded
    os.killpg(proc.pid, signal.SIGINT)  # as Ctrl-C in a terminal: the whole group
    proc.wait(timeout=120)
    out, err = proc.stdout.read(), "".join(seen)
    assert proc.returncode == 130, out + err
    run = read_run(bag)
    n = len(run.signals["truth"])
    assert 10 < n < 6001
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:
        assert sum(1 for _ in reader.messages()) == sum(run.counts.values())


def test_interrupted_by_sigterm(tmp_path):
    proc = subprocess.Popen([*WINDFTC, "run", str(SCENARIO), "--bags", str(tmp_path),
                             "--run-id", "term"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    bag = tmp_path / "term"
    seen = wait_for_progress(proc)
    proc.send_signal(signal.SIGTERM)  # only the orchestrator: it must stop the rest
    proc.wait(timeout=120)
    out, err = proc.stdout.read(), "".join(seen)
    assert proc.returncode == 130, out + err
    assert (bag / "metadata.yaml").is_file()
    assert len(read_run(bag).signals["truth"]) > 10


@pytest.mark.parametrize("algorithm,executor", [("fopid", "fast"), ("em_fopid", "fast"),
                                                ("pi", "single")])
def test_pitch_laws_through_graph(tmp_path, algorithm, executor):
    """FOPID / EM-FOPID nodes (long fractional memory state) match the fused in-process run
    bit for bit; ``single`` runs every node on rclpy's stock executor (the fallback of the
    lean spin loop on an untested rclpy)."""
    env = dict(os.environ, WINDFTC_EXECUTOR=executor)
    proc = subprocess.run([*WINDFTC, "run", str(SCENARIO), "--duration", "10", "--pitch", algorithm,
                           "--bags", str(tmp_path), "--run-id", algorithm],
                          capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    bag = tmp_path / algorithm
    run = read_run(bag)
    assert run.meta["controllers"]["pitch"]["algorithm"] == algorithm
    sim = simulate(load_scenario(bag / "scenario.yaml"))
    for key in VECTOR:
        assert np.array_equal(run.signals[key].values, sim.signals[key].values), key


def test_dead_node_stops_the_run_with_one_line(tmp_path):
    """A node SIGKILLed mid-run is noticed within a second; the run stops and the bag is finished."""
    proc = subprocess.Popen([*WINDFTC, "run", str(SCENARIO), "--bags", str(tmp_path), "--run-id", "dead",
                             "--node-param", "pitch_controller:kp:=5.0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    bag = tmp_path / "dead"
    if not wait_run_started(proc, 120):  # the event: the plant says 'running' on /windftc/run/status
        proc.kill()
        pytest.fail("graph never started")
    # the launcher's own child (other graphs may run on this machine)
    pid = int(subprocess.check_output(["pgrep", "-P", str(proc.pid), "-f",
                                       "windftc_control.torque_node"]).split()[0])
    os.kill(pid, signal.SIGKILL)
    killed = time.monotonic()
    out, err = proc.communicate(timeout=90)
    assert proc.returncode == 1, out + err
    lines = [ln for ln in err.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1 and "torque_controller" in lines[0] and "SIGKILL" in lines[0], err
    assert "Traceback" not in err
    assert time.monotonic() - killed < 60  # noticed and the bag closed (recorder drains first)
    assert (bag / "metadata.yaml").is_file()
    assert len(read_run(bag).signals["truth"]) >= 1  # readable, with what was recorded
    # params.yaml records what the nodes ran with, --node-param included
    params = yaml.safe_load((bag / "params.yaml").read_text())
    assert params["effective"]["pitch_controller"]["gains"]["kp"] == 5.0


def test_recorder_back_pressure_keeps_every_sample(tmp_path):
    """With the plant allowed only 5 steps ahead of the recorder, the run throttles and loses nothing."""
    proc = subprocess.run([*WINDFTC, "run", str(SCENARIO), "--duration", "5", "--bags", str(tmp_path),
                           "--run-id", "bp", "--node-param", "plant:max_lead_steps:=5"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr  # exit 1 if any topic is short
    from windftc.timeline import last_diagnostics

    plant = next(v for k, v in last_diagnostics(tmp_path / "bp").items() if k.endswith("plant"))
    assert int(plant["step"]) == 500 and int(plant["throttled by recorder"]) > 0, plant
    assert len(read_run(tmp_path / "bp").signals["cmd_torque"]) == 501
