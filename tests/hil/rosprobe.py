"""Helpers of the HIL tests: one probe node, event waits (never fixed sleeps), node processes."""
from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable, List, Optional

from windftc_interfaces.contract import DEG, layout

HERE = Path(__file__).resolve().parent
SCENARIOS = HERE.parent / "scenarios"
GRAPH_60S = SCENARIOS / "graph_60s.yaml"


def spin_until(ex, cond: Callable[[], bool], timeout: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.02)
        if cond():
            return True
    return False


def start(module: str, *params: str, ros_args=(), new_session: bool = False) -> subprocess.Popen:
    argv = [sys.executable, "-m", module, "--ros-args"]
    for p in params:
        argv += ["-p", p]
    argv += list(ros_args)
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=new_session)


def stop(proc: subprocess.Popen, timeout: float = 20.0) -> str:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    return out or ""


def stamp(m) -> float:
    return m.header.stamp.sec + m.header.stamp.nanosec * 1e-9


def joint_state(t: float, values, names):
    from sensor_msgs.msg import JointState

    m = JointState()
    m.header.stamp.sec = int(t)
    m.header.stamp.nanosec = int(round((t - int(t)) * 1e9))
    m.name = list(names)
    m.position = [float(v) for v in values]
    return m


def good(key: str) -> List[float]:
    v = dict(beta1_m1=5 * DEG, beta2_m1=5 * DEG, beta3_m1=5 * DEG, beta1_m2=5 * DEG,
             beta2_m2=5 * DEG, beta3_m2=5 * DEG, omega_r_m1=1.705, omega_r_m2=1.705,
             omega_g_m1=162.0, omega_g_m2=162.0, tau_g_m=30000.0, p_g_m=4.8e6, v_w_m=15.0,
             beta1=5 * DEG, beta2=5 * DEG, beta3=5 * DEG, omega_r=1.705, omega_g=162.0,
             tau_g=30000.0, p_g=4.8e6, v_w=15.0)
    return [v[n] for n in layout(key)]


class Diags:
    """Latest ``/diagnostics`` key/values per node."""

    def __init__(self, node):
        from diagnostic_msgs.msg import DiagnosticArray

        self.last = {}
        self.messages = {}
        node.create_subscription(DiagnosticArray, "/diagnostics", self._cb, 100)

    def _cb(self, msg) -> None:
        for st in msg.status:
            self.last[st.name.lstrip("/")] = {v.key: v.value for v in st.values}
            self.messages[st.name.lstrip("/")] = st.message

    def get(self, node: str, key: str) -> Optional[str]:
        return self.last.get(node, {}).get(key)


def wait_run_started(proc: subprocess.Popen, timeout: float = 180.0) -> bool:
    """Event: the graph of a running ``windftc run`` (``proc``) started stepping.

    A probe on its own rclpy context reads the plant's latched
    ``/windftc/run/status``: ``running`` once every input is connected (or
    already ``done N`` for a probe matched late).  False if ``proc`` exited
    first or nothing came within ``timeout``.
    """
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import String

    from windftc_interfaces.contract import TOPICS
    from windftc_interfaces.rosio import qos_profile

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        node = rclpy.create_node("windftc_run_status_probe", context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        seen: List[str] = []
        node.create_subscription(String, TOPICS["run_status"].name, lambda m: seen.append(m.data),
                                 qos_profile(TOPICS["run_status"].qos))
        return spin_until(ex, lambda: proc.poll() is not None
                          or any(s == "running" or s.startswith("done") for s in seen),
                          timeout) and proc.poll() is None
    finally:
        rclpy.try_shutdown(context=ctx)
