"""The simulated turbine alone (plant_node).

Usage::

    ros2 launch windftc_plant plant.launch.py scenario:=thesis_ch4 lockstep:=false

Useful when the controllers run elsewhere (another machine, a real-time
target) or are started by hand with ``ros2 run``.  In lockstep mode the plant
waits for ``expect_subscribers`` subscribers of its sensor topic before step 0.
With ``lockstep:=false`` it runs alone on its own timer: its supervisor holds
the safe state (feather, torque ramped down) and logs what it waits for until
commands arrive; after a command timeout it re-arms by itself once commands flow
again (``rearm_periods``), after an overspeed or a ``trip`` on ``reset`` on
``/windftc/supervisor/command``.
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument("scenario", default_value="thesis_ch4",
                              description="shipped scenario name or scenario YAML path"),
        DeclareLaunchArgument("lockstep", default_value="true",
                              description="true: sim-time lockstep; false: wall-clock"),
        DeclareLaunchArgument("wait_for_recorder", default_value="false",
                              description="hold step 0 until the recorder is ready"),
        DeclareLaunchArgument("expect_subscribers", default_value="-1",
                              description="subscribers to wait for before step 0 "
                                          "(-1: 1 in lockstep, 0 in wall-clock mode: run alone)"),
        DeclareLaunchArgument("duration", default_value="-1.0",
                              description="simulated seconds (<= 0: the scenario's length)"),
        Node(package="windftc_plant", executable="plant_node", name="plant",
             output="screen",
             parameters=[{
                 "scenario": ParameterValue(LaunchConfiguration("scenario"), value_type=str),
                 "lockstep": ParameterValue(LaunchConfiguration("lockstep"), value_type=bool),
                 "wait_for_recorder": ParameterValue(LaunchConfiguration("wait_for_recorder"),
                                                     value_type=bool),
                 "expect_subscribers": ParameterValue(LaunchConfiguration("expect_subscribers"),
                                                      value_type=int),
                 "duration": ParameterValue(LaunchConfiguration("duration"), value_type=float),
             }]),
    ])
