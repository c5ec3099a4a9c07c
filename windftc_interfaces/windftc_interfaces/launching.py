"""``ros2 launch`` descriptions derived from a declared diagram (one launch file per diagram).

``launch/<diagram>.launch.py`` is one line, ``generate_launch_description =
diagram_launch("<diagram>")``: a ``Node`` per block of the diagram, in the
launcher's start order (readers before writers, the plant last), each with
its package, executable and node name from the diagram, all reading the same
``scenario`` (default: the diagram's :attr:`~.diagram.Diagram.default_scenario`).
The plant takes ``lockstep``, ``duration``, ``wait_for_recorder`` and
``expect_subscribers``; with ``duration:=S`` it announces ``done`` on
``/windftc/run/status`` after S simulated seconds and every block node exits
by itself (``exit_on_done``), so the launch ends.  Ctrl-C stops every node
cleanly (each installs its own SIGINT/SIGTERM handling).

A placement other than ``separate`` (:meth:`.diagram.Diagram.processes`) has its
own file, ``launch/<diagram>_<placement>.launch.py`` = ``diagram_launch("<diagram>",
"<placement>")``: each of its containers is one ``windftc_interfaces container
--blocks ...`` process (:mod:`.container`; no ``name``, which would rename every
hosted node), the other blocks their own nodes as above.

``launch`` and ``launch_ros`` come with a stock ROS 2 install (not from PyPI);
they are imported when a description is generated, never by the nodes.
"""
from __future__ import annotations

from typing import Callable

from .diagram import diagram

#: Launch arguments of every diagram launch file: name -> (default, description).
#: ``scenario`` defaults to the diagram's own scenario.
ARGUMENTS = {
    "lockstep": ("true", "true: deterministic sim-time lockstep; false: wall-clock timers (HIL)"),
    "wait_for_recorder": ("false", "plant holds step 0 until the recorder reports ready"),
    "expect_subscribers": ("-1", "subscribers of the plant's first output to wait for before step 0 "
                                 "(-1: 1 in lockstep, 0 in wall-clock mode; 2 when `ros2 bag record` "
                                 "should see the first sample)"),
    "duration": ("-1.0", "simulated seconds to run (<= 0: the scenario's full length)"),
}
_TYPES = {"lockstep": bool, "wait_for_recorder": bool, "expect_subscribers": int, "duration": float}


#: The package and executable of a composed container (every hosted block stays a node).
CONTAINER = ("windftc_interfaces", "container")


def launch_file(name: str, placement: str = "separate") -> str:
    """The launch file name of diagram ``name`` in ``placement`` (in ``windftc_control/launch``)."""
    return f"{name}.launch.py" if placement == "separate" else f"{name}_{placement}.launch.py"


def diagram_launch(name: str, placement: str = "separate") -> Callable[[], object]:
    """A ``generate_launch_description`` function for diagram ``name`` in ``placement``."""

    def generate_launch_description():
        from launch import LaunchDescription
        from launch.actions import DeclareLaunchArgument
        from launch.substitutions import LaunchConfiguration
        from launch_ros.actions import Node
        from launch_ros.parameter_descriptions import ParameterValue

        dia = diagram(name)
        # typed explicitly so a scenario path or "true"/"false" is never re-parsed as YAML
        scenario = ParameterValue(LaunchConfiguration("scenario"), value_type=str)
        plant = {"scenario": scenario, **{k: ParameterValue(LaunchConfiguration(k), value_type=t)
                                          for k, t in _TYPES.items()}}
        args = [DeclareLaunchArgument("scenario", default_value=dia.default_scenario,
                                      description=f"scenario of diagram {name}: a shipped name or a "
                                                  "scenario YAML path")]
        args += [DeclareLaunchArgument(k, default_value=d, description=doc)
                 for k, (d, doc) in ARGUMENTS.items()]
        nodes = []
        for group in dia.processes(placement):
            blocks = [dia.block(b) for b in group]
            params = [plant if any(b.update_inputs for b in blocks) else {"scenario": scenario}]
            if len(blocks) == 1:
                b = blocks[0]
                nodes.append(Node(package=b.package, executable=b.executable, name=b.name,
                                  output="screen", parameters=params))
            else:
                nodes.append(Node(package=CONTAINER[0], executable=CONTAINER[1], output="screen",
                                  arguments=["--blocks", *group], parameters=params))
        return LaunchDescription([*args, *nodes])

    generate_launch_description.__doc__ = (
        f"The {name} graph: one node per block of the diagram"
        + ("." if placement == "separate" else f", placed as {placement!r} (containers).")
    )
    return generate_launch_description


__all__ = ["diagram_launch", "launch_file", "ARGUMENTS", "CONTAINER"]
