"""Issue 11 items 7 and 8 on single nodes in their own processes: every wait is an event.

Future stamps, rejected commands in lockstep, best-effort publishers on remapped inputs,
start-up values out of range, clean shutdown under a group-wide SIGINT, live parameters
through a real parameter client, and a burst of messages that must not integrate faster.
"""
from __future__ import annotations

import math
import os
import signal
import time

import numpy as np
import pytest

from rosprobe import GRAPH_60S, Diags, good, joint_state, spin_until, stamp, start, stop

pytestmark = pytest.mark.ros
import rclpy  # noqa: E402,F401  (required: an import error fails, it does not skip)
from rclpy.qos import ReliabilityPolicy, qos_profile_sensor_data  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from windftc_interfaces.contract import TOPICS, layout  # noqa: E402
from windftc_interfaces.rosio import qos_profile  # noqa: E402

SC = f"scenario:={GRAPH_60S}"


def _io(node, in_topic, in_key, out_key, qos=None):
    pub = node.create_publisher(JointState, in_topic, qos or qos_profile(TOPICS[in_key].qos))
    got = []
    sub = node.create_subscription(JointState, TOPICS[out_key].name, got.append,
                                   qos_profile(TOPICS[out_key].qos))
    return pub, sub, got


# ------------------------------------------------------------------ item 8: stamps
@pytest.mark.parametrize("module,node_name,in_key,out_key,bad_values", [
    ("windftc_control.observer_node", "sensor_observer", "sensors", "estimates", False),
    ("windftc_control.pitch_node", "pitch_controller", "estimates", "cmd_pitch", True),
])
def test_future_stamp_does_not_freeze_the_node(ros, module, node_name, in_key, out_key, bad_values):
    """One stamp far in the future (a bit flip; a NaN sample stamped 1e5 s) is rejected and
    counted, and changes nothing: every later valid sample is still processed."""
    node, ex = ros
    proc = start(module, SC, "diagnostics_period:=0.2")
    try:
        diags = Diags(node)
        pub, sub, got = _io(node, TOPICS[in_key].name, in_key, out_key)
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0 and sub.get_publisher_count() > 0,
                          60), "node did not start"
        names, vals = layout(in_key), good(in_key)

        def prime():  # the same first sample until it is answered (repeats come from the cache)
            pub.publish(joint_state(0.01, vals, names))
            return len(got) >= 1
        assert spin_until(ex, prime, 60)
        bad = list(vals)
        if bad_values:
            bad[0] = math.nan
        pub.publish(joint_state(1e5, bad, names))
        for k in range(2, 202):
            pub.publish(joint_state(0.01 * k, vals, names))
        assert spin_until(ex, lambda: got and stamp(got[-1]) == pytest.approx(2.01)), \
            f"{len(got)} outputs, last {stamp(got[-1]) if got else None}"
        stamps = sorted({round(stamp(m), 6) for m in got})
        assert stamps == [round(0.01 * k, 6) for k in range(1, 202)]  # nothing from the bad one
        assert spin_until(ex, lambda: diags.get(node_name, f"rejected {TOPICS[in_key].name}") == "1")
        assert proc.poll() is None
    finally:
        print(stop(proc))


def test_rejected_command_does_not_fill_the_lockstep_slot(ros):
    """In lockstep a rejected pitch command fills no slot: the plant waits (re-sending its
    sample within a few periods) and steps on the valid command that comes later."""
    node, ex = ros
    proc = start("windftc_plant.plant_node", SC, "expect_subscribers:=1", "diagnostics_period:=0.2")
    try:
        pubs = {k: node.create_publisher(JointState, TOPICS[k].name, qos_profile(TOPICS[k].qos))
                for k in ("cmd_pitch", "cmd_torque", "plant_params")}
        raw = []
        node.create_subscription(JointState, TOPICS["sensors_raw"].name, raw.append,
                                 qos_profile(TOPICS["sensors_raw"].qos))
        assert spin_until(ex, lambda: len(raw) >= 1 and all(
            p.get_subscription_count() > 0 for p in pubs.values()), 60), "plant did not start"
        t0 = stamp(raw[0])
        beta = [5 * math.pi / 180] * 3
        bad = [math.nan, *beta[1:]]
        pubs["cmd_pitch"].publish(joint_state(t0, bad, layout("cmd_pitch")))
        pubs["cmd_torque"].publish(joint_state(t0, [30000.0], layout("cmd_torque")))
        nominal = {"omega_n": 11.11, "zeta": 0.6, "friction_factor": 1.0, "eta_dt_factor": 1.0}
        params = [next((v for k, v in nominal.items() if n.startswith(k)), 0.0)
                  for n in layout("plant_params")]
        pubs["plant_params"].publish(joint_state(t0, params, layout("plant_params")))
        # Event: the plant re-sends sample t0 (it is still waiting for a valid pitch command).
        assert spin_until(ex, lambda: sum(1 for m in raw if stamp(m) == t0) >= 2, 10)
        assert all(stamp(m) == t0 for m in raw)
        pubs["cmd_pitch"].publish(joint_state(t0, beta, layout("cmd_pitch")))
        assert spin_until(ex, lambda: any(stamp(m) > t0 for m in raw), 10), "valid command not used"
        assert stamp(raw[-1]) == pytest.approx(t0 + 0.01)
    finally:
        print(stop(proc))


# ------------------------------------------------------------ item 8: best effort
@pytest.mark.parametrize("module,node_name,in_key,out_key", [
    ("windftc_control.observer_node", "sensor_observer", "sensors", "estimates"),
    ("windftc_control.pitch_node", "pitch_controller", "estimates", "cmd_pitch"),
    ("windftc_control.torque_node", "torque_controller", "estimates", "cmd_torque"),
    ("windftc_faults.injector_node", "fault_injector", "sensors_raw", "sensors"),
])
def test_best_effort_publisher_remapped_onto_each_input(ros, module, node_name, in_key, out_key):
    """A driver with the sensor-data QoS (best effort) on a foreign topic, remapped onto the
    node's documented input, is heard; diagnostics name the topic actually read."""
    node, ex = ros
    foreign = f"/turbine/{node_name}/{in_key}"
    proc = start(module, SC, "diagnostics_period:=0.2",
                 ros_args=["-r", f"{TOPICS[in_key].name}:={foreign}"])
    try:
        diags = Diags(node)
        pub, sub, got = _io(node, foreign, in_key, out_key, qos=qos_profile_sensor_data)
        assert qos_profile_sensor_data.reliability == ReliabilityPolicy.BEST_EFFORT
        names, vals = layout(in_key), good(in_key)
        k = [0]

        def feed():  # best effort: keep publishing until an output comes back
            k[0] += 1
            pub.publish(joint_state(0.01 * k[0], vals, names))
            return len(got) >= 3

        assert spin_until(ex, feed, 60), f"no output from a best-effort publisher on {foreign}"
        assert spin_until(ex, lambda: diags.get(node_name, "input topic") == foreign
                          and diags.get(node_name, f"accepted {foreign}") is not None)
    finally:
        print(stop(proc))


# -------------------------------------------------------- item 7: start-up values
@pytest.mark.parametrize("module,param,range_text", [
    ("windftc_control.pitch_node", "kp:=1000.0", "[-500, 500]"),
    ("windftc_control.torque_node", "k_opt:=-1.0", "k_opt"),
    ("windftc_faults.injector_node", "omega_n0:=5000.0", "omega_n0"),
    ("windftc_plant.plant_node", "timeout_periods:=0", "[1, 1000]"),
])
def test_bad_startup_value_one_line_exit_2(module, param, range_text):
    import subprocess
    import sys

    extra = ["-p", "lockstep:=false"] if "plant" in module else []
    proc = subprocess.run([sys.executable, "-m", module, "--ros-args", "-p", SC, "-p", param, *extra],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1, proc.stderr
    assert param.split(":=")[0] in lines[0] and range_text in lines[0], lines[0]


# ------------------------------------------------------------ item 7: shutdown
@pytest.mark.parametrize("module,node_name", [
    ("windftc_control.pitch_node", "pitch_controller"),
    ("windftc_plant.plant_node", "plant"),
])
def test_clean_shutdown_under_group_sigint(ros, module, node_name):
    """Ctrl-C under ros2 launch: SIGINT to the group, then again. No traceback, exit 0."""
    node, ex = ros
    diags = Diags(node)
    params = [SC, "diagnostics_period:=0.1"] + (["lockstep:=false"] if node_name == "plant" else [])
    proc = start(module, *params, new_session=True)
    try:
        assert spin_until(ex, lambda: node_name in diags.last, 60), "node did not come up"
        os.killpg(proc.pid, signal.SIGINT)
        os.killpg(proc.pid, signal.SIGINT)  # launch forwards a second one
        time.sleep(0)  # no wait: the second signal must land during clean-up
        try:
            os.killpg(proc.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
        out, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out
    assert "Traceback" not in out and "KeyboardInterrupt" not in out, out


# ---------------------------------------------------------- item 4: live parameters
def test_live_parameters_through_a_parameter_client(ros):
    """``ros2 param set`` path: accepted gains apply on the next sample and are reported on
    /diagnostics (hence in the bag); an out-of-range value is refused naming the range."""
    from rcl_interfaces.msg import Parameter as ParameterMsg, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    node, ex = ros
    proc = start("windftc_control.pitch_node", SC, "diagnostics_period:=0.2")
    try:
        diags = Diags(node)
        pub, sub, got = _io(node, TOPICS["estimates"].name, "estimates", "cmd_pitch")
        cli = node.create_client(SetParameters, "/pitch_controller/set_parameters")
        assert spin_until(ex, lambda: cli.service_is_ready() and pub.get_subscription_count() > 0
                          and sub.get_publisher_count() > 0, 60)

        def set_ki(value):
            req = SetParameters.Request()
            req.parameters = [ParameterMsg(name="ki", value=ParameterValue(
                type=ParameterType.PARAMETER_DOUBLE, double_value=value))]
            fut = cli.call_async(req)
            assert spin_until(ex, fut.done, 20)
            return fut.result().results[0]

        vals = good("estimates")
        # 0.01 rad/s over nominal: small enough that the 8 deg/s rate limit never acts
        vals[layout("estimates").index("omega_g")] = 162.01
        names = layout("estimates")
        k = [0]

        def feed():  # until the first outputs come back (samples sent before matching are lost)
            k[0] += 1
            pub.publish(joint_state(0.01 * k[0], vals, names))
            return len(got) >= 3
        assert spin_until(ex, feed, 60)
        last = round(0.01 * k[0], 6)
        assert spin_until(ex, lambda: round(stamp(got[-1]), 6) == last)  # nothing in flight
        assert round(stamp(got[-1]) - stamp(got[-2]), 6) == 0.01
        step_before = got[-1].position[0] - got[-2].position[0]
        res = set_ki(1000.0)
        assert not res.successful and "500" in res.reason, res.reason
        res = set_ki(10.0)  # was 1.0
        assert res.successful, res.reason
        n = len(got)
        pub.publish(joint_state(last + 0.01, vals, names))
        assert spin_until(ex, lambda: len(got) > n)
        jump = got[-1].position[0] - got[-2].position[0]
        # constant error: the step is ki*e*dt, so 10x ki gives a 10x step on the very next sample
        assert jump == pytest.approx(10 * step_before, rel=1e-6)
        assert spin_until(ex, lambda: diags.get("pitch_controller", "parameter changes") == "1"), \
            diags.last.get("pitch_controller")
        assert "ki=10.0" in diags.get("pitch_controller", "last parameter change")
    finally:
        print(stop(proc))


# --------------------------------------------------- item 1: bursts do not integrate
def test_burst_of_estimates_integrates_by_stamp_time(ros):
    """A publisher sending as fast as it can (wall-clock stamps) must not integrate more error
    per second: the controller steps once per dt of stamp time (it drove the pitch to 90 deg
    within 8 s before).

    The reference is the same law stepped by the documented rule over the stamps this test
    sent (once per period of stamp time; a gap of n periods n times, up to max_catch_up = 50;
    a longer gap, a publisher starved by a loaded machine, re-anchors), so the assertion is on
    stamp time only, however the machine schedules the burst."""
    from windftc_control.factory import pitch_component
    from windftc_interfaces.scenario import load_scenario

    node, ex = ros
    proc = start("windftc_control.pitch_node", SC)
    try:
        pub, sub, got = _io(node, TOPICS["estimates"].name, "estimates", "cmd_pitch")
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0 and sub.get_publisher_count() > 0,
                          60)
        vals = good("estimates")
        vals[layout("estimates").index("omega_g")] = 163.0
        names = layout("estimates")
        sent_ns = []  # every stamp published, in order

        def send():
            m = joint_state(time.time(), vals, names)
            sent_ns.append(m.header.stamp.sec * 10 ** 9 + m.header.stamp.nanosec)
            pub.publish(m)
        # the event: the node answers (discovery both ways complete) before the burst starts
        assert spin_until(ex, lambda: (send(), bool(got))[1], 60)
        first_ns = got[0].header.stamp.sec * 10 ** 9 + got[0].header.stamp.nanosec
        got.clear()
        t0 = time.time()
        while time.time() - t0 < 2.0:
            send()
            ex.spin_once(timeout_sec=0)
        sent = len([n for n in sent_ns if n > first_ns])
        last_ns, per, cap = sent_ns[-1], 10 ** 7, 50

        def out_ns(m):
            return m.header.stamp.sec * 10 ** 9 + m.header.stamp.nanosec
        # the node drains its queue: wait for its step on one of the last samples (the last due
        # one is within a period of the last sent); a hang guard only
        assert spin_until(ex, lambda: got and out_ns(got[-1]) >= last_ns - 2 * per, 600), \
            (sent, len(got), got and stamp(got[-1]) - t0)
        beta, upto = got[-1].position[0], out_ns(got[-1]) + 1000
        assert stamp(got[-1]) - stamp(got[0]) > 1.5, len(got)  # outputs over the whole burst
        assert sent > 2 * len(got)  # it was a burst: more samples than periods of stamp time
        # the reference: the documented stepping rule over the stamps sent from the first step
        anchor, times = first_ns, [first_ns]
        for ns in (n for n in sent_ns if first_ns < n <= upto):
            steps = (2 * (ns - anchor) + per) // (2 * per)
            if steps < 1:
                continue
            if steps > cap:
                anchor = ns
                times.append(ns)
            else:
                times.extend(anchor + j * per for j in range(1, steps + 1))
                anchor += steps * per
        gaps = sum(1 for a_, b_ in zip(sent_ns, sent_ns[1:]) if b_ - a_ > cap * per)
        comp = pitch_component(load_scenario(GRAPH_60S))
        est = np.asarray(vals)
        ref = [comp.step(t * 1e-9, est)[0][0] for t in times]
        print(f"burst: {sent} samples in 2 s of wall time, {len(got)} outputs, {len(times)} steps "
              f"of stamp time ({gaps} publisher stalls > {cap} periods); pitch "
              f"{(beta - ref[-1]) / (ref[-1] - ref[-2]):+.3f} steps from the reference")
        # within one step: got[0] may be a later step than the node's first (an output sent
        # before this reader matched), so the node's period grid may sit half a period off
        assert abs(beta - ref[-1]) <= 1.01 * abs(ref[-1] - ref[-2]) + 1e-12, (beta, ref[-3:])
        assert beta < 60 * math.pi / 180
    finally:
        print(stop(proc))
