"""The ``ch4_ftc`` graph: one node per block of the declared diagram.

Usage (after ``colcon build`` and ``source install/setup.bash``)::

    ros2 launch windftc_control ch4_ftc.launch.py
    ros2 launch windftc_control ch4_ftc.launch.py duration:=20 lockstep:=true

See :mod:`windftc_interfaces.launching` for the arguments.
"""
from windftc_interfaces.launching import diagram_launch

generate_launch_description = diagram_launch("ch4_ftc")
