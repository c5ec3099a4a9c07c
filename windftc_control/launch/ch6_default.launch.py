"""The ``ch6`` graph in its default placement: the 5 kHz electrical loop in one container.

Usage (after ``colcon build`` and ``source install/setup.bash``)::

    ros2 launch windftc_control ch6_default.launch.py duration:=2

See :mod:`windftc_interfaces.launching` for the arguments.
"""
from windftc_interfaces.launching import diagram_launch

generate_launch_description = diagram_launch("ch6", "default")
