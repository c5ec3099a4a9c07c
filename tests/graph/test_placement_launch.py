"""Each placement's launch file, run the way ``ros2 launch`` runs it.

``launch`` is not on PyPI, so its description is generated with the recording
fakes of ``tests/test_launch_files.py`` and turned into the processes
``launch_ros`` would start: each ``Node``'s console script, its ``arguments``,
``-r __node:=<name>`` when it has a name, and its parameter dicts written to a
``/**`` parameter file with the launch arguments substituted.  The run ends by
itself (``duration:=``) with every process at status 0; a second run is
stopped with SIGINT once ``/clock`` has moved, as Ctrl-C does, and every
process still exits 0 with no traceback.
"""
from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytestmark = [pytest.mark.ros, pytest.mark.slow]
import rclpy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

from windftc_interfaces.contract import TOPICS  # noqa: E402
from windftc_interfaces.launching import launch_file  # noqa: E402
from windftc_interfaces.rosio import qos_profile  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests"))
from test_colcon_layout import console_scripts  # noqa: E402
from test_launch_files import PLACED, _load, fake_launch  # noqa: E402,F401  (the fixture)

SCENARIOS = {"ch6": REPO / "tests/ch6/scenarios/graph_ch6_ase_1s.yaml",
             "ch4": REPO / "tests/scenarios/graph_60s.yaml"}
DURATION = {"ch6": 0.1, "ch4": 2.0}


def _processes(desc, tmp: Path, overrides):
    """argv of every Node of a (fake) launch description, as launch_ros would build it."""
    (items,) = desc.args
    args = {i.args[0]: i.kw["default_value"] for i in items
            if type(i).__name__ == "DeclareLaunchArgument"}
    args.update(overrides)
    cmds = []
    for i, node in enumerate(n for n in items if type(n).__name__ == "Node"):
        params = {}
        for k, v in node.kw["parameters"][0].items():  # ParameterValue(LaunchConfiguration(k))
            raw = args[v.args[0].args[0]]
            typ = v.kw["value_type"]
            params[k] = (raw == "true") if typ is bool else typ(raw)
        pfile = tmp / f"params_{i}.yaml"
        pfile.write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}))
        module = console_scripts(node.kw["package"])[node.kw["executable"]].split(":")[0]
        ros = ["--ros-args", *(["-r", f"__node:={node.kw['name']}"] if "name" in node.kw else []),
               "--params-file", str(pfile)]
        cmds.append([sys.executable, "-m", module, *node.kw.get("arguments", []), *ros])
    return cmds


def _start(cmds, tmp: Path):
    return [subprocess.Popen(c, stdout=(tmp / f"out_{i}.log").open("w"), stderr=subprocess.STDOUT)
            for i, c in enumerate(cmds)]


def _outputs(tmp: Path, n: int):
    return [(tmp / f"out_{i}.log").read_text(errors="replace") for i in range(n)]


@pytest.mark.parametrize("name,placement", PLACED, ids=[f"{d}-{p}" for d, p in PLACED])
def test_placement_launch_runs_to_its_duration(fake_launch, tmp_path, name, placement):
    desc = _load(REPO / "windftc_control" / "launch" / launch_file(name, placement))
    cmds = _processes(desc, tmp_path, {"scenario": str(SCENARIOS[name]),
                                       "duration": str(DURATION[name])})
    procs = _start(cmds, tmp_path)
    try:
        codes = [p.wait(timeout=300) for p in procs]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
    outs = _outputs(tmp_path, len(procs))
    for cmd, code, out in zip(cmds, codes, outs):
        assert code == 0, f"{cmd}: status {code}\n{out[-3000:]}"
        assert "Traceback" not in out, out[-3000:]
    assert any("done:" in o for o in outs), "the plant never said done"


def test_container_launch_stops_cleanly_on_sigint(fake_launch, tmp_path):
    desc = _load(REPO / "windftc_control" / "launch" / launch_file("ch6", "default"))
    cmds = _processes(desc, tmp_path, {})  # the diagram's own 50 s scenario: stopped mid-run
    rclpy.init()
    node = rclpy.create_node("launch_probe")
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    ticks = []
    node.create_subscription(Clock, TOPICS["clock"].name, ticks.append,
                             qos_profile(TOPICS["clock"].qos))
    procs = _start(cmds, tmp_path)
    try:
        while not ticks and all(p.poll() is None for p in procs):
            ex.spin_once(timeout_sec=0.1)
        assert ticks, "no /clock before a process exited:\n" + "\n".join(
            o[-1500:] for o in _outputs(tmp_path, len(procs)))
        for p in procs:
            p.send_signal(signal.SIGINT)
        codes = [p.wait(timeout=60) for p in procs]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
        node.destroy_node()
        rclpy.shutdown()
    outs = _outputs(tmp_path, len(procs))
    for cmd, code, out in zip(cmds, codes, outs):
        assert code == 0, f"{cmd}: status {code}\n{out[-3000:]}"
        assert "Traceback" not in out, out[-3000:]
    assert not any("done:" in o for o in outs), "the run ended before Ctrl-C"
