"""Single nodes as separate processes: bad input, live injection, config errors, replay."""
from __future__ import annotations

import math
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros

import rclpy  # noqa: E402  (a required dependency: an import error must fail, not skip)
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import String  # noqa: E402

from windftc_interfaces.contract import DEG, TOPICS, TYPE_HASHES, layout  # noqa: E402
from windftc_interfaces.rosio import qos_profile  # noqa: E402

HERE = Path(__file__).resolve().parent
SCENARIO = HERE.parent / "scenarios" / "graph_60s.yaml"


@pytest.fixture(scope="module")
def ros():
    rclpy.init()
    node = rclpy.create_node("windftc_test_probe")
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    yield node, ex
    node.destroy_node()
    rclpy.try_shutdown()


def spin_until(ex, cond, timeout=20.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.05)
        if cond():
            return True
    return False


def wait_matched(ex, pub, sub, timeout=30.0):
    """Event: our publisher and the node's output both matched (instead of a fixed sleep)."""
    return spin_until(ex, lambda: pub.get_subscription_count() > 0 and sub.get_publisher_count() > 0,
                      timeout)


def diag_value(diags, node_suffix, key):
    for d in reversed(diags):
        for st in d.status:
            if st.name.endswith(node_suffix):
                kv = {v.key: v.value for v in st.values}
                if key in kv:
                    return kv[key]
    return None


def start(module, *params):
    argv = [sys.executable, "-m", module, "--ros-args"]
    for p in params:
        argv += ["-p", p]
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def sensors_msg(t, values, names=None):
    m = JointState()
    m.header.stamp.sec = int(t)
    m.header.stamp.nanosec = int(round((t - int(t)) * 1e9))
    m.name = list(names or layout("sensors"))
    m.position = [float(v) for v in values]
    return m


def good_sensors():
    v = dict(beta1_m1=5 * DEG, beta2_m1=5 * DEG, beta3_m1=5 * DEG, beta1_m2=5 * DEG,
             beta2_m2=5 * DEG, beta3_m2=5 * DEG, omega_r_m1=1.705, omega_r_m2=1.705,
             omega_g_m1=162.0, omega_g_m2=162.0, tau_g_m=30000.0, p_g_m=4.8e6, v_w_m=15.0)
    return [v[n] for n in layout("sensors")]


def test_observer_rejects_bad_messages_and_keeps_running(ros):
    node, ex = ros
    proc = start("windftc_control.observer_node", f"scenario:={SCENARIO}", "diagnostics_period:=0.2")
    try:
        q = qos_profile(TOPICS["sensors"].qos)
        pub = node.create_publisher(JointState, TOPICS["sensors"].name, q)
        est = []
        sub = node.create_subscription(JointState, TOPICS["estimates"].name, lambda m: est.append(m),
                                       qos_profile(TOPICS["estimates"].qos))
        diags = []
        node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: diags.append(m), 100)
        assert wait_matched(ex, pub, sub), "observer did not start"
        good = good_sensors()
        pub.publish(sensors_msg(0.01, good))
        nan = list(good)
        nan[6] = math.nan
        pub.publish(sensors_msg(0.02, nan))                       # NaN
        pub.publish(sensors_msg(0.03, good[:5], layout("sensors")[:5]))  # wrong length / names
        far = list(good)
        far[8] = 1e6
        pub.publish(sensors_msg(0.04, far))                       # out of range
        inf = list(good)
        inf[0] = math.inf
        pub.publish(sensors_msg(0.05, inf))                       # Inf
        shuffled = list(reversed(layout("sensors")))
        # by name: accepted.  Stamped one period after the last accepted sample: a rejected
        # message moves no clock, and 5 periods ahead in no wall time would be a stamp jump
        # (the input guard's contract, docs/ros2.md).
        pub.publish(sensors_msg(0.02, list(reversed(good)), shuffled))
        # a rejected message changes no state and produces no output: 2 outputs, t=0.01 and 0.02
        assert spin_until(ex, lambda: len(est) >= 2), f"got {len(est)} estimate messages"
        stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in est]
        assert stamps == pytest.approx([0.01, 0.02])

        def rejected():
            for d in diags:
                for st in d.status:
                    if st.name.endswith("sensor_observer"):
                        kv = {v.key: v.value for v in st.values}
                        if kv.get(f"rejected {TOPICS['sensors'].name}") == "4":
                            return True
            return False

        assert spin_until(ex, rejected), "diagnostics did not report 4 rejected messages"
        # Every output is finite: the last good sample was used for the bad ones.
        for m in est:
            assert all(math.isfinite(x) for x in m.position)
        assert proc.poll() is None, "the node died on bad input"
    finally:
        proc.terminate()
        proc.wait(20)


def test_injector_live_injection(ros):
    node, ex = ros
    proc = start("windftc_faults.injector_node", "scenario:=fault_free", "diagnostics_period:=0.1")
    try:
        pub = node.create_publisher(JointState, TOPICS["sensors_raw"].name,
                                    qos_profile(TOPICS["sensors_raw"].qos))
        cmd = node.create_publisher(String, TOPICS["fault_command"].name,
                                    qos_profile(TOPICS["fault_command"].qos))
        out = []
        sub = node.create_subscription(JointState, TOPICS["sensors"].name, lambda m: out.append(m),
                                       qos_profile(TOPICS["sensors"].qos))
        diags = []
        node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: diags.append(m), 100)
        assert spin_until(ex, lambda: cmd.get_subscription_count() > 0)
        assert wait_matched(ex, pub, sub)
        good = good_sensors()

        def commands(n):  # event: the injector reports n live commands handled
            return lambda: diag_value(diags, "fault_injector", "live commands") == str(n)
        pub.publish(sensors_msg(1.0, good))
        assert spin_until(ex, lambda: len(out) >= 1)
        assert out[-1].position[0] == pytest.approx(good[0])
        cmd.publish(String(data="start F1"))  # Table 4-1 default: beta1_m1 stuck at 5 deg
        assert spin_until(ex, commands(1))
        good2 = list(good)
        good2[0] = 12 * DEG
        pub.publish(sensors_msg(1.01, good2))
        assert spin_until(ex, lambda: len(out) >= 2)
        assert out[-1].position[0] == pytest.approx(5 * DEG)
        cmd.publish(String(data="stop F1"))
        assert spin_until(ex, commands(2))
        pub.publish(sensors_msg(1.02, good2))
        assert spin_until(ex, lambda: len(out) >= 3)
        assert out[-1].position[0] == pytest.approx(12 * DEG)
        cmd.publish(String(data="start F99"))  # bad command: rejected, node lives
        assert spin_until(ex, lambda: diag_value(diags, "fault_injector",
                                                 f"rejected {TOPICS['fault_command'].name}") == "1")
        assert proc.poll() is None
    finally:
        proc.terminate()
        proc.wait(20)


def test_type_hashes_match_live_graph(ros):
    node, ex = ros
    from rosgraph_msgs.msg import Clock

    for i, cls in enumerate((JointState, Clock, String, DiagnosticArray)):
        name = f"/windftc_test/hash{i}"
        node.create_publisher(cls, name, 10)
        infos = node.get_publishers_info_by_topic(name)
        assert infos, name
        assert str(infos[0].topic_type_hash) == TYPE_HASHES[infos[0].topic_type]


def test_node_with_bad_scenario_exits_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nduration: 10\nseed: 1\nwind: {constant: 12}\nfaults:\n"
                   "  - {id: F1, kind: sensor_fixed, target: no_such_channel, value: 1, start: 1, end: 2}\n")
    proc = subprocess.run([sys.executable, "-m", "windftc_control.observer_node", "--ros-args",
                           "-p", f"scenario:={bad}"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert str(bad) in proc.stderr and "faults[0].target" in proc.stderr


def test_replay_republishes_bag(ros, tmp_path):
    node, ex = ros
    sim = subprocess.run([sys.executable, "-m", "windftc.cli", "sim", str(SCENARIO), "--duration", "2",
                          "--bags", str(tmp_path), "--run-id", "r"], capture_output=True, text=True,
                         timeout=120)
    assert sim.returncode == 0, sim.stderr
    got, clocks = [], []
    from rosgraph_msgs.msg import Clock

    node.create_subscription(JointState, TOPICS["sensors"].name, lambda m: got.append(m),
                             qos_profile(TOPICS["sensors"].qos))
    node.create_subscription(Clock, "/clock", lambda m: clocks.append(m), qos_profile(TOPICS["clock"].qos))
    proc = subprocess.Popen([sys.executable, "-m", "windftc.cli", "replay", str(tmp_path / "r"),
                             "--rate", "4", "--topics", TOPICS["sensors"].name],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        # events, not a time budget: the replay process ends (its start-up alone can take a
        # minute on loaded shared cores), then every sample it sent reaches this reader
        assert spin_until(ex, lambda: proc.poll() is not None, timeout=600), "replay still running"
        assert spin_until(ex, lambda: len(got) >= 201, timeout=60), (len(got), proc.stdout.read())
        assert proc.returncode == 0
        stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in got]
        assert stamps == sorted(stamps) and stamps[-1] == pytest.approx(2.0)
        assert len(clocks) >= 150
    finally:
        if proc.poll() is None:
            proc.kill()
