"""The ``ch4`` graph with the plant and its sensor-fault injector in one container.

Usage (after ``colcon build`` and ``source install/setup.bash``)::

    ros2 launch windftc_control ch4_plant_injector.launch.py duration:=60

See :mod:`windftc_interfaces.launching` for the arguments.
"""
from windftc_interfaces.launching import diagram_launch

generate_launch_description = diagram_launch("ch4", "plant_injector")
