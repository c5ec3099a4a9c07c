"""The composed container as ROS 2 sees it: separate nodes, live parameters, frames.

The test is the outside world of the chapter-6 default container (DFIG + F3
injector + current observer + current controller in one process): it answers
the container's 100 Hz samples with the speed loop's current reference and the
aero load (the values of the in-process run at t = 0, held), so the run moves
one sync interval (50 samples) per answer, driven by events only.  A live
``set_parameters`` on the hosted ``dfig_current_controller`` node then limits
the rotor voltage: every sample of the next interval, read from the frames,
stays within the new limit (the saturation of eq. 6-25's law, ``u_max``).
Frames are gathered per 50 rows here (``frame_rows``), one per interval.
"""
from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.ros
import rclpy  # noqa: E402,F401  (required: an import error fails, it does not skip)
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Float64MultiArray  # noqa: E402

from windftc.sim import simulate  # noqa: E402
from windftc_interfaces import cdr  # noqa: E402
from windftc_interfaces.contract import TOPICS, frame_topic  # noqa: E402
from windftc_interfaces.rosio import qos_profile  # noqa: E402
from windftc_interfaces.scenario import load_scenario  # noqa: E402

HERE = Path(__file__).resolve().parent
SCEN = HERE / "scenarios" / "graph_ch6_ase_1s.yaml"
GROUP = ("plant", "dfig_fault_injector", "dfig_current_observer", "dfig_current_controller")


def _spin_until(ex, cond, timeout=120.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.05)
        if cond():
            return True
    return False


def _msg(ns, names, values):
    m = JointState()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(int(ns), 10 ** 9)
    m.name = list(names)
    m.position = [float(v) for v in values]
    return m


def test_container_nodes_take_live_parameters_and_publish_frames():
    sc = load_scenario(SCEN)
    ref = simulate(sc.with_overrides(duration=0.002), keep=("dfig_current_ref", "dfig_load"))
    cref, load = ref.signals["dfig_current_ref"].values[0], ref.signals["dfig_load"].values[0]
    proc = subprocess.Popen([sys.executable, "-m", "windftc_interfaces.container", "--blocks", *GROUP,
                             "--ros-args", "-p", f"scenario:={SCEN}", "-p", "frame_rows:=50"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rclpy.init()
    node = rclpy.create_node("container_probe")
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    try:
        pubs = {k: node.create_publisher(JointState, TOPICS[k].name, qos_profile(TOPICS[k].qos))
                for k in ("dfig_current_ref", "dfig_load")}
        raw, volts = [], []
        # the outside readers of the container (aero, speed loop) and the recorder's frames
        node.create_subscription(JointState, TOPICS["dfig_raw"].name, raw.append,
                                 qos_profile(TOPICS["dfig_raw"].qos))
        node.create_subscription(JointState, TOPICS["dfig_sensors"].name, lambda m: None,
                                 qos_profile(TOPICS["dfig_sensors"].qos))
        node.create_subscription(Float64MultiArray, frame_topic("dfig_rotor_voltage"),
                                 lambda m: volts.append(np.array(m.data).reshape(
                                     m.layout.dim[0].size, m.layout.dim[1].size)),
                                 qos_profile(TOPICS["dfig_rotor_voltage"].qos))
        # every hosted block is its own node, with its own parameter services
        assert _spin_until(ex, lambda: all(n in node.get_node_names() for n in GROUP)
                           and all(p.get_subscription_count() > 0 for p in pubs.values())), \
            proc.stdout.read() if proc.poll() is not None else "container not up"
        base = int(round(sc.dt * 1e9))

        def answer(k):  # the speed loop's and the aero's messages of sample k
            assert _spin_until(ex, lambda: any(m.header.stamp.sec * 10 ** 9 + m.header.stamp.nanosec
                                               == k * base for m in raw)), f"no dfig_raw at sample {k}"
            pubs["dfig_current_ref"].publish(_msg(k * base, TOPICS["dfig_current_ref"].channel_names, cref))
            pubs["dfig_load"].publish(_msg(k * base, TOPICS["dfig_load"].channel_names, load))

        answer(0)
        answer(50)  # the container now waits at sample 100 (phase A done)
        assert _spin_until(ex, lambda: sum(len(f) for f in volts) >= 100)
        first = np.vstack(volts)
        assert np.allclose(np.diff(first[:, 0]), sc.dt, rtol=0, atol=1e-12)  # one row per sample
        assert np.max(np.abs(first[:, 1:3])) > 1.0
        from rcl_interfaces.srv import SetParameters

        cli = node.create_client(SetParameters, "/dfig_current_controller/set_parameters")
        assert cli.wait_for_service(timeout_sec=30)
        for name, value, ok in (("u_max", 1.0, True), ("gamma", 0.5, False)):
            req = SetParameters.Request()
            req.parameters = [Parameter(name, value=value).to_parameter_msg()]
            fut = cli.call_async(req)
            assert _spin_until(ex, fut.done)
            res = fut.result().results[0]
            assert res.successful is ok, res.reason
        n0 = sum(len(f) for f in volts)
        answer(100)
        assert _spin_until(ex, lambda: sum(len(f) for f in volts) >= n0 + 50)
        rows = np.vstack(volts)
        after = rows[rows[:, 0] >= 100 * sc.dt - 1e-12]
        assert len(after) >= 50
        assert np.max(np.abs(after[:, 1:3])) <= 1.0  # the new limit, on every sample after it
        # the frames decode the same with the windftc codec (layout of docs/interfaces.md)
        m = Float64MultiArray()
        m.data = list(rows[:3].ravel())
        from std_msgs.msg import MultiArrayDimension

        m.layout.dim = [MultiArrayDimension(label="sample", size=3, stride=3 * rows.shape[1]),
                        MultiArrayDimension(label="t+channels", size=rows.shape[1], stride=rows.shape[1])]
        from rclpy.serialization import deserialize_message, serialize_message

        assert np.array_equal(cdr.decode_frame(serialize_message(m)), rows[:3])
        back = deserialize_message(cdr.encode_frame(rows[:3]), Float64MultiArray)
        assert [(d.label, d.size, d.stride) for d in back.layout.dim] == \
            [(d.label, d.size, d.stride) for d in m.layout.dim]
        assert np.array_equal(np.array(back.data), rows[:3].ravel())
    finally:
        proc.terminate()
        try:
            proc.wait(20)
        except subprocess.TimeoutExpired:
            proc.kill()
        node.destroy_node()
        rclpy.try_shutdown()
