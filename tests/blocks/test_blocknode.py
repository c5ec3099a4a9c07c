"""The generic BlockNode runs a diagram block as a node and equals the in-process component."""
from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pytest

pytestmark = pytest.mark.ros
import rclpy  # noqa: E402  (a required dependency: an import error must fail, not skip)
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from windftc_interfaces.scenario import load_scenario  # noqa: E402
from windftc_interfaces.contract import TOPICS, layout  # noqa: E402
from windftc_interfaces.diagram import CH4, build_component  # noqa: E402
from windftc_interfaces.rosio import qos_profile  # noqa: E402


def _spin_until(ex, cond, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.05)
        if cond():
            return True
    return False


def _msg(t, names, values):
    m = JointState()
    m.header.stamp.sec = int(t)
    m.header.stamp.nanosec = int(round((t - int(t)) * 1e9))
    m.name = list(names)
    m.position = [float(v) for v in values]
    return m


def test_block_node_equals_component_and_takes_live_params():
    code = ("from windftc_interfaces.blocknode import block_main; "
            "raise SystemExit(block_main('ch4', 'torque_controller')())")
    proc = subprocess.Popen([sys.executable, "-c", code, "--ros-args", "-p", "scenario:=thesis_ch4"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rclpy.init()
    node = rclpy.create_node("blocknode_probe")
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    try:
        pub = node.create_publisher(JointState, TOPICS["estimates"].name,
                                    qos_profile(TOPICS["estimates"].qos))
        got = []
        node.create_subscription(JointState, TOPICS["cmd_torque"].name,
                                 lambda m: got.append(m), qos_profile(TOPICS["cmd_torque"].qos))
        assert _spin_until(ex, lambda: pub.get_subscription_count() > 0
                           and node.count_publishers(TOPICS["cmd_torque"].name) > 0)
        sc = load_scenario("thesis_ch4")
        ref = build_component(CH4.block("torque_controller"), sc)
        ref.reset()
        names = layout("estimates")
        rng = np.random.default_rng(3)
        want = []
        for k in range(20):
            t = k * 0.01
            est = np.array([0.02, 0.02, 0.02, 1.6, 152.0 + rng.normal(), 2.6e4, 4.0e6, 12.0])
            want.append(ref.step(t, est)[0].copy())
            pub.publish(_msg(t, names, est))
            assert _spin_until(ex, lambda: len(got) > k), f"no answer to sample {k}"
        for m, w in zip(got, want):
            assert np.array_equal(np.array(m.position), w)  # bit for bit
        # a live parameter through the node's parameter service
        from rcl_interfaces.srv import SetParameters

        cli = node.create_client(SetParameters, "/torque_controller/set_parameters")
        assert cli.wait_for_service(timeout_sec=20)
        for value, ok in ((50.0, True), (1e9, False)):
            req = SetParameters.Request()
            req.parameters = [Parameter("dtd_gain", value=value).to_parameter_msg()]
            fut = cli.call_async(req)
            assert _spin_until(ex, fut.done)
            res = fut.result().results[0]
            assert res.successful is ok, res.reason
            if not ok:
                assert "100000" in res.reason  # refused, naming the range
        # the accepted change applies on the next step: the node equals a reference with it
        ref.set_param("dtd_gain", 50.0)
        t = 20 * 0.01
        est = np.array([0.02, 0.02, 0.02, 1.6, 154.0, 2.6e4, 4.0e6, 12.0])
        w = ref.step(t, est)[0].copy()
        pub.publish(_msg(t, names, est))
        assert _spin_until(ex, lambda: len(got) > 20)
        assert np.array_equal(np.array(got[20].position), w)
    finally:
        proc.terminate()
        proc.wait(20)
        node.destroy_node()
        rclpy.try_shutdown()
