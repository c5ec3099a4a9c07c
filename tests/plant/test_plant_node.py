"""The plant node runs the compiled component: its samples equal the in-process kernels."""
from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros

import rclpy  # noqa: E402  (a required dependency: an import error must fail, not skip)
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from windftc_interfaces.scenario import load_scenario  # noqa: E402
from windftc_interfaces.component import as_array  # noqa: E402
from windftc_interfaces.contract import TOPICS, layout  # noqa: E402
from windftc_interfaces.rosio import qos_profile  # noqa: E402
from windftc_plant.factory import plant_component  # noqa: E402

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "graph_60s.yaml"
DURATION = 0.3  # 30 steps


def _msg(stamp, key, values):
    m = JointState()
    m.header.stamp = stamp
    m.name = list(layout(key))
    m.position = [float(v) for v in values]
    return m


def _commands(k, truth):
    """A deterministic answer to sample k (pitch/torque around the truth, a pitch fault)."""
    b = truth[0] + 1e-3 * k
    return (b, b, b), (truth[9] * 0.999,), (11.11, 11.11, 6.0 if k > 10 else 11.11, 0.6, 0.6, 0.6, 1.0, 0.0, 1.0)


def test_plant_node_samples_equal_the_component():
    rclpy.init()
    node = rclpy.create_node("windftc_plant_probe")
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    got = {"sensors_raw": {}, "truth": {}}
    pubs = {k: node.create_publisher(JointState, TOPICS[k].name, qos_profile(TOPICS[k].qos))
            for k in ("cmd_pitch", "cmd_torque", "plant_params")}
    answered = set()

    def on(key):
        def cb(msg):
            t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            got[key][round(t * 100)] = tuple(msg.position)
            if key == "truth":
                k = round(t * 100)
                if k in answered:
                    return
                answered.add(k)
                cp, ct, pp = _commands(k, msg.position)
                for key2, vals in (("cmd_pitch", cp), ("cmd_torque", ct), ("plant_params", pp)):
                    pubs[key2].publish(_msg(msg.header.stamp, key2, vals))
        return cb

    for key in got:
        node.create_subscription(JointState, TOPICS[key].name, on(key), qos_profile(TOPICS[key].qos))
    proc = subprocess.Popen([sys.executable, "-m", "windftc_plant.plant_node", "--ros-args",
                             "-p", f"scenario:={SCENARIO}", "-p", f"duration:={DURATION}"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    n = int(round(DURATION / 0.01))
    try:
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and len(got["truth"]) < n + 1:
            ex.spin_once(timeout_sec=0.05)
            if proc.poll() is not None and len(got["truth"]) < n + 1:
                break
        assert len(got["truth"]) == n + 1, proc.communicate(timeout=5)[0] if proc.poll() is not None else ""
        proc.wait(timeout=20)
    finally:
        if proc.poll() is None:
            proc.terminate()
            proc.wait(timeout=10)
        node.destroy_node()
        rclpy.try_shutdown()
    assert proc.returncode == 0
    comp = plant_component(load_scenario(str(SCENARIO)).with_overrides(duration=DURATION))
    for k in range(n + 1):
        raw, truth = comp.step(comp.t)
        assert got["sensors_raw"][k] == tuple(raw.tolist()), k
        assert got["truth"][k] == tuple(truth.tolist()), k
        if k < n:
            cp, ct, pp = _commands(k, truth.tolist())
            comp.update(comp.t, as_array(cp), as_array(ct), as_array(pp))
