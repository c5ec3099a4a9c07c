"""Every console script started bare (``ros2 run <pkg> <exe>``) runs its own diagram's default
scenario and shuts down cleanly on Ctrl-C.

Waits on events only: the node's parameter service answering (its ``scenario``
parameter is read back), then SIGINT and the exit status.
"""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.slow]
import rclpy  # noqa: E402
from rcl_interfaces.srv import GetParameters  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

from windftc_interfaces.container import DEFAULT_SCENARIO  # noqa: E402
from windftc_interfaces.diagram import DIAGRAMS  # noqa: E402
from windftc_interfaces.launching import CONTAINER  # noqa: E402

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1]))
from test_colcon_layout import PACKAGES, console_scripts  # noqa: E402


def _home(pkg, exe):
    """(node name, default scenario) of an executable: the first diagram declaring it; for the
    container, its plant node in the default placement of its default scenario."""
    if (pkg, exe) == CONTAINER:
        from windftc_interfaces.scenario import load_scenario

        d = DIAGRAMS[load_scenario(DEFAULT_SCENARIO).diagram]
        return next(b.name for b in d.blocks if b.update_inputs), DEFAULT_SCENARIO
    for d in DIAGRAMS.values():
        for b in d.blocks:
            if (b.package, b.executable) == (pkg, exe):
                return b.name, d.default_scenario
    raise AssertionError(f"{pkg} {exe} is in no diagram")


CASES = [(p, e, t) for p in PACKAGES for e, t in console_scripts(p).items()]


@pytest.fixture(scope="module")
def probe():
    rclpy.init()
    node = rclpy.create_node("bare_probe")
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    yield node, ex
    node.destroy_node()
    rclpy.shutdown()


@pytest.mark.parametrize("pkg,exe,target", CASES, ids=[f"{p}/{e}" for p, e, _ in CASES])
def test_bare_start_runs_its_diagram_and_stops_on_sigint(probe, pkg, exe, target):
    node, ex = probe
    name, scenario = _home(pkg, exe)
    module = target.split(":")[0]
    proc = subprocess.Popen([sys.executable, "-m", module], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        cli = node.create_client(GetParameters, f"/{name}/get_parameters")
        deadline = time.monotonic() + 120
        while not cli.service_is_ready() and time.monotonic() < deadline and proc.poll() is None:
            ex.spin_once(timeout_sec=0.05)
        assert proc.poll() is None, f"{exe} exited bare: {proc.communicate()[0][-2000:]}"
        req = GetParameters.Request()
        req.names = ["scenario"]
        fut = cli.call_async(req)
        ex.spin_until_future_complete(fut, timeout_sec=30)
        assert fut.result() is not None
        assert fut.result().values[0].string_value == scenario
        node.destroy_client(cli)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        try:
            out, _ = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
    assert proc.returncode == 0, out[-2000:]
    assert "Traceback" not in out, out[-2000:]
