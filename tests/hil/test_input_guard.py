"""Issue 20 items 1-3 and 5 on single nodes in their own processes (every wait is an event).

The stamp guard contract of ``docs/ros2.md`` through real nodes: a nanosecond bit flip
never becomes a node's timeline, a node that followed a re-based stream comes back to the
real one, a wall-clock plant never applies a command stamped ahead of its own clock, and a
zero-length message does not silence the stream that carried it.
"""
from __future__ import annotations

import pytest

from rosprobe import GRAPH_60S, Diags, good, joint_state, spin_until, stamp, start, stop

pytestmark = pytest.mark.ros
import rclpy  # noqa: E402,F401  (required: an import error fails, it does not skip)
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from windftc_interfaces.contract import TOPICS, layout  # noqa: E402
from windftc_interfaces.rosio import qos_profile  # noqa: E402

SC = f"scenario:={GRAPH_60S}"
FLIP29 = 536_870_912e-9  # s: nanosecond bit 29


def _io(node, in_key, out_key, qos=None):
    pub = node.create_publisher(JointState, TOPICS[in_key].name, qos or qos_profile(TOPICS[in_key].qos))
    got = []
    sub = node.create_subscription(JointState, TOPICS[out_key].name, got.append,
                                   qos_profile(TOPICS[out_key].qos))
    return pub, sub, got


def _answered(got, t):
    return any(stamp(m) == pytest.approx(t, abs=1e-9) for m in got)


def _step(ex, pub, got, key, t, timeout=20.0):
    """Publish sample ``t`` (again, as a lockstep plant re-sends) until it is answered."""
    names, vals = layout(key), good(key)

    def send():
        pub.publish(joint_state(t, vals, names))
        return spin_until(ex, lambda: _answered(got, t), 0.1)
    return spin_until(ex, send, timeout)


def test_bit_flip_copy_in_lockstep_is_rejected_and_the_next_step_answered(ros):
    """Item 1: after sample 30.00 s, a copy stamped 30.00 + 0.537 s (bit 29 of nanosec) is
    rejected and counted; sample 30.01 s is still answered (on main it was rejected as
    'before the last accepted 30.536871 s' for good, freezing the lockstep run)."""
    node, ex = ros
    proc = start("windftc_control.observer_node", SC, "diagnostics_period:=0.2")
    try:
        diags = Diags(node)
        pub, sub, got = _io(node, "sensors", "estimates")
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0 and sub.get_publisher_count() > 0,
                          60), "node did not start"
        for k in range(2998, 3001):
            assert _step(ex, pub, got, "sensors", k * 0.01)
        pub.publish(joint_state(30.0 + FLIP29, good("sensors"), layout("sensors")))
        for k in range(3001, 3004):
            assert _step(ex, pub, got, "sensors", k * 0.01), f"step {k} not answered"
        assert not _answered(got, 30.0 + FLIP29)
        assert spin_until(ex, lambda: diags.get("sensor_observer", "rejected /windftc/sensors") == "1")
        assert "after the last accepted 30.000000" in diags.get("sensor_observer",
                                                                 "last reason /windftc/sensors")
    finally:
        out = stop(proc)
    assert "Traceback" not in out


def test_node_comes_back_from_a_future_timeline(ros):
    """Item 3: three consistent samples stamped +1e5 s are adopted (a re-based driver), and
    when the real stream resumes the pitch controller follows it again after 3 samples (on
    main it answered nothing more: every real sample was 'stale')."""
    node, ex = ros
    proc = start("windftc_control.pitch_node", SC, "diagnostics_period:=0.2")
    try:
        diags = Diags(node)
        pub, sub, got = _io(node, "estimates", "cmd_pitch")
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0 and sub.get_publisher_count() > 0,
                          60), "node did not start"
        for k in range(1, 4):
            assert _step(ex, pub, got, "estimates", k * 0.01)
        for j in range(3):
            pub.publish(joint_state(1e5 + 0.01 * j, good("estimates"), layout("estimates")))
        assert spin_until(ex, lambda: _answered(got, 1e5 + 0.02), 20)
        names, vals = layout("estimates"), good("estimates")
        for k in range(4, 7):  # the real stream resumes: rejected until 3 agree
            pub.publish(joint_state(k * 0.01, vals, names))
        for k in range(6, 10):
            assert _step(ex, pub, got, "estimates", k * 0.01), f"real sample {k} not answered"
        assert spin_until(ex, lambda: diags.get("pitch_controller",
                                                "stamp re-syncs /windftc/observer/estimates") == "2")
    finally:
        out = stop(proc)
    assert "Traceback" not in out


def test_wall_clock_plant_never_applies_a_future_command_as_fresh(ros):
    """Item 2: commands stamped 0.537 s ahead of the plant's sample are rejected ('ahead of
    the local clock'); the wall-clock plant stays in its safe state with 'no commands yet'
    instead of applying them with age 0."""
    node, ex = ros
    proc = start("windftc_plant.plant_node", SC, "lockstep:=false", "duration:=30.0",
                 "diagnostics_period:=0.2")
    try:
        applied = []
        node.create_subscription(JointState, TOPICS["applied"].name, applied.append,
                                 qos_profile(TOPICS["applied"].qos))
        diags = Diags(node)
        pubs = {k: node.create_publisher(JointState, TOPICS[k].name, qos_profile(TOPICS[k].qos))
                for k in ("cmd_pitch", "cmd_torque")}

        def cb(m):  # a controller whose stamps have bit 29 of nanosec set
            t = stamp(m) + FLIP29
            pubs["cmd_pitch"].publish(joint_state(t, [0.1] * 3, layout("cmd_pitch")))
            pubs["cmd_torque"].publish(joint_state(t, [30000.0], layout("cmd_torque")))
        sub = node.create_subscription(JointState, TOPICS["sensors_raw"].name, cb,
                                       qos_profile(TOPICS["sensors_raw"].qos))
        assert spin_until(ex, lambda: int(diags.get("plant", "rejected /windftc/cmd/pitch") or 0) >= 50,
                          60)
        assert "ahead of the local clock" in diags.get("plant", "last reason /windftc/cmd/pitch")
        idx = {n: i for i, n in enumerate(layout("applied"))}
        tail = applied[-20:]
        assert tail and all(m.position[idx["safe"]] == 1.0 and m.position[idx["cmd_age"]] > 0
                            for m in tail)
        node.destroy_subscription(sub)
        for p in pubs.values():
            node.destroy_publisher(p)
    finally:
        out = stop(proc)
    assert "Traceback" not in out


def test_zero_length_message_does_not_silence_the_stream(ros):
    """Item 5: after one zero-length serialized message, a reliable keep_last(1000) publisher
    is heard again (the node re-subscribes its stalled input) and the stall is counted on
    /diagnostics (on main the node answered nothing more, and /diagnostics said 'ok')."""
    node, ex = ros
    proc = start("windftc_control.observer_node", SC, "diagnostics_period:=0.2")
    try:
        diags = Diags(node)
        q = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                       depth=1000)
        pub, sub, got = _io(node, "sensors", "estimates", q)
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0 and sub.get_publisher_count() > 0,
                          60), "node did not start"
        assert _step(ex, pub, got, "sensors", 1.0)
        pub.publish(b"")
        assert _step(ex, pub, got, "sensors", 1.01, timeout=30), "stream silenced"
        assert spin_until(ex, lambda: diags.get("sensor_observer", "input stalls /windftc/sensors") == "1")
        assert "stalled input streams restored" in diags.messages["sensor_observer"]
    finally:
        out = stop(proc)
    assert "Traceback" not in out
