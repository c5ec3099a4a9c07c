"""The ``ch6`` graph: one node per block of the declared diagram.

Usage (after ``colcon build`` and ``source install/setup.bash``)::

    ros2 launch windftc_control ch6.launch.py
    ros2 launch windftc_control ch6.launch.py duration:=20 lockstep:=true

See :mod:`windftc_interfaces.launching` for the arguments.
"""
from windftc_interfaces.launching import diagram_launch

generate_launch_description = diagram_launch("ch6")
