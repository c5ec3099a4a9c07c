"""Issue 20 items 10 and 12: a second graph in the same ROS domain is named and stops the
plant early; a graph that cannot start says what it waits for, within a default limit.

(On main two graphs mixed their samples and failed after 173 s with 'incomplete
recording: /clock: 6005 of 3001'; a start-up wait for the recorder's 'ready' had no limit.)
"""
from __future__ import annotations

import pytest

from rosprobe import GRAPH_60S, spin_until, start, stop

pytestmark = pytest.mark.ros
import rclpy  # noqa: E402,F401  (required: an import error fails, it does not skip)
from rosgraph_msgs.msg import Clock  # noqa: E402

from windftc_interfaces.contract import TOPICS  # noqa: E402
from windftc_interfaces.rosio import qos_profile  # noqa: E402


def test_plant_stops_on_a_second_clock_publisher(ros):
    """Another graph's plant (here: a stand-in /clock publisher) is named on one error line
    and the plant exits with status 3 (EXIT_SECOND_GRAPH) instead of mixing samples."""
    from windftc_plant.plant_node import EXIT_SECOND_GRAPH

    node, ex = ros
    other = node.create_publisher(Clock, TOPICS["clock"].name, qos_profile(TOPICS["clock"].qos))
    proc = start("windftc_plant.plant_node", f"scenario:={GRAPH_60S}")
    try:
        assert spin_until(ex, lambda: proc.poll() is not None, 120), "the plant did not stop"
    finally:
        out = stop(proc)
        node.destroy_publisher(other)
    assert proc.returncode == EXIT_SECOND_GRAPH, out[-2000:]
    errors = [ln for ln in out.splitlines() if "[ERROR]" in ln]
    assert len(errors) == 1 and "a second graph in ROS domain" in errors[0]
    assert "2 publishers on /clock" in errors[0] and "windftc_hil_probe" in errors[0]
    assert "Traceback" not in out


def test_launcher_names_the_second_graph(ros, tmp_path):
    """Through ``run_graph``: the failure line says why the plant stopped."""
    from windftc.study import params_snapshot as _params
    from windftc.graph import GraphFailure, run_graph
    from windftc_faults.scenario import load_scenario

    node, ex = ros
    other = node.create_publisher(Clock, TOPICS["clock"].name, qos_profile(TOPICS["clock"].qos))
    sc = load_scenario(GRAPH_60S).with_overrides(duration=1.0)
    try:
        with pytest.raises(GraphFailure, match="a second graph in ROS domain .* publishers on /clock"):
            run_graph(sc, tmp_path / "two", _params(sc), timeout=300)
    finally:
        node.destroy_publisher(other)


def test_startup_wait_has_a_limit_and_says_what_for(tmp_path):
    """The recorder can never be ready (the pitch command is remapped away from the topic it
    waits for): the run fails at the start-up limit naming the recorder's 'ready'."""
    from windftc.study import params_snapshot as _params
    from windftc.graph import GraphFailure, run_graph
    from windftc_faults.scenario import load_scenario

    sc = load_scenario(GRAPH_60S).with_overrides(duration=1.0)
    with pytest.raises(GraphFailure, match=r"did not start within 60 s; the plant is waiting for "
                                           r"the recorder's 'ready'"):
        run_graph(sc, tmp_path / "stuck", _params(sc), startup_timeout=60.0, node_args={
            "pitch_controller": ["-r", f"{TOPICS['cmd_pitch'].name}:=/nowhere/pitch"]})
