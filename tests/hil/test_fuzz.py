"""Drill: fuzz every subscribed vector topic of every node; 0 crashes, every rejection counted.

Each input gets NaN, Inf, a wrong length, wrong channel names, an out-of-range value,
random bytes as CDR (3 messages) and a stamp going backwards, between two valid samples;
the node must stay up, count exactly these 9 rejections on ``/diagnostics``, and still
answer the valid sample that follows (the loop is still controlled).
"""
from __future__ import annotations

import math
import random

import pytest

from rosprobe import GRAPH_60S, Diags, good, joint_state, spin_until, stamp, start, stop

pytestmark = pytest.mark.ros
import rclpy  # noqa: E402,F401  (required: an import error fails, it does not skip)
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import String  # noqa: E402

from windftc_interfaces.contract import TOPICS, layout  # noqa: E402
from windftc_interfaces.rosio import qos_profile  # noqa: E402

N_BAD = 9


def bad_messages(key: str, t: float, rng: random.Random):
    names, vals = layout(key), good_values(key)
    nan, inf, far = list(vals), list(vals), list(vals)
    nan[0], inf[-1] = math.nan, math.inf
    far[0] = TOPICS[key].channels[0].high * 10 + 1e6 if math.isfinite(TOPICS[key].channels[0].high) \
        else math.nan
    yield joint_state(t + 0.001, nan, names)
    yield joint_state(t + 0.002, inf, names)
    yield joint_state(t + 0.003, vals[:-1], names[:-1])                    # wrong length
    yield joint_state(t + 0.004, vals, [n + "_x" for n in names])          # wrong names
    yield joint_state(t + 0.005, far, names)                               # out of range / NaN
    for _ in range(3):                                                     # random bytes as CDR
        yield bytes(rng.getrandbits(8) for _ in range(rng.randrange(4, 300)))
    yield joint_state(t - 0.5, vals, names)                                # stamp backwards


def good_values(key: str):
    if key in ("sensors", "sensors_raw", "estimates"):
        return good(key)
    return {"cmd_pitch": [0.1, 0.1, 0.1], "cmd_torque": [30000.0],
            "plant_params": [11.11 if n.startswith("omega_n") else 0.6 if n.startswith("zeta")
                             else 1.0 if n in ("friction_factor", "eta_dt_factor") else 0.0
                             for n in layout("plant_params")]}[key]


@pytest.mark.parametrize("module,node_name,inputs,out_key,params", [
    ("windftc_control.observer_node", "sensor_observer", ("sensors",), "estimates", ()),
    ("windftc_control.pitch_node", "pitch_controller", ("estimates",), "cmd_pitch", ()),
    ("windftc_control.torque_node", "torque_controller", ("estimates",), "cmd_torque", ()),
    ("windftc_faults.injector_node", "fault_injector", ("sensors_raw",), "sensors", ()),
    ("windftc_plant.plant_node", "plant", ("cmd_pitch", "cmd_torque", "plant_params"), None,
     ("lockstep:=false",)),
])
def test_fuzz_every_input(ros, module, node_name, inputs, out_key, params):
    node, ex = ros
    rng = random.Random(7)
    proc = start(module, f"scenario:={GRAPH_60S}", "diagnostics_period:=0.2", *params)
    try:
        diags = Diags(node)
        pubs = {k: node.create_publisher(JointState, TOPICS[k].name, qos_profile(TOPICS[k].qos))
                for k in inputs}
        got = []
        if out_key:
            node.create_subscription(JointState, TOPICS[out_key].name, got.append,
                                     qos_profile(TOPICS[out_key].qos))
        assert spin_until(ex, lambda: all(p.get_subscription_count() > 0 for p in pubs.values())
                          and node_name in diags.last, 60), "node did not start"
        t0 = 1.0
        if node_name == "plant":  # commands must not be stamped ahead of the plant's own clock
            from rosgraph_msgs.msg import Clock

            clock = []
            node.create_subscription(Clock, TOPICS["clock"].name, clock.append,
                                     qos_profile(TOPICS["clock"].qos))
            assert spin_until(ex, lambda: clock and clock[-1].clock.sec >= 1, 30)
            t0 = clock[-1].clock.sec - 0.5
        for key, pub in pubs.items():
            pub.publish(joint_state(t0, good_values(key), layout(key)))
            for m in bad_messages(key, t0, rng):
                pub.publish(m)
            # in sequence (one period on): a valid sample far ahead would be a stamp jump
            pub.publish(joint_state(t0 + 0.01, good_values(key), layout(key)))
        if node_name == "fault_injector":  # its string input too
            cmd = node.create_publisher(String, TOPICS["fault_command"].name,
                                        qos_profile(TOPICS["fault_command"].qos))
            assert spin_until(ex, lambda: cmd.get_subscription_count() > 0)
            for text in ("", "start", "start F99", "\x00\xff garbage", "stop F1 blade=nan"):
                cmd.publish(String(data=text))
        if node_name == "plant":
            sup = node.create_publisher(String, TOPICS["supervisor_command"].name,
                                        qos_profile(TOPICS["supervisor_command"].qos))
            assert spin_until(ex, lambda: sup.get_subscription_count() > 0)
            sup.publish(String(data="\x00 not a command"))

        def counted():
            return all(diags.get(node_name, f"rejected {TOPICS[k].name}") == str(N_BAD) for k in inputs)

        assert spin_until(ex, counted, 30), {k: diags.get(node_name, f"rejected {TOPICS[k].name}")
                                             for k in inputs}
        if out_key:  # still controlled: the valid sample after the fuzz is answered
            assert spin_until(ex, lambda: any(stamp(m) == pytest.approx(t0 + 0.01) for m in got), 20)
        if node_name == "fault_injector":
            assert spin_until(ex, lambda: int(diags.get(
                node_name, f"rejected {TOPICS['fault_command'].name}") or 0) >= 4, 20)
        if node_name == "plant":
            assert spin_until(ex, lambda: diags.get(
                node_name, f"rejected {TOPICS['supervisor_command'].name}") == "1", 20)
        assert proc.poll() is None, "the node crashed"
    finally:
        out = stop(proc)
    assert proc.returncode == 0 and "Traceback" not in out, out[-3000:]
