"""ament_python setup for windftc_control (also pip-installable)."""
from glob import glob

from setuptools import find_packages, setup

package_name = "windftc_control"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "tests"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
    ],
    package_data={package_name: ["py.typed"]},
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="windftc maintainers",
    maintainer_email="maintainers@windftc.invalid",
    description="Fractional calculus, controllers, observers, tuning and their nodes.",
    license="Apache-2.0",
    entry_points={
        "windftc.diagrams": [
            "ch4 = windftc_control.diagrams:CH4",
            "ch4_ftc = windftc_control.ftc:CH4_FTC",
            "ch5 = windftc_control.diagrams:CH5",
            "ch6 = windftc_control.diagrams:CH6",
        ],
        "console_scripts": [
            "dfig_aero = windftc_control.dfig_aero_node:main",
            "pitch_controller = windftc_control.pitch_node:main",
            "torque_controller = windftc_control.torque_node:main",
            "sensor_observer = windftc_control.observer_node:main",
            "fault_diagnoser = windftc_control.diagnoser_node:main",
            "dfig_current_observer = windftc_control.current_observer_node:main",
            "dfig_current_controller = windftc_control.current_controller_node:main",
            "dfig_speed_controller = windftc_control.speed_controller_node:main",
            "wind_estimator = windftc_control.wind_estimator_node:main",
            "region2_torque_controller = windftc_control.region2_node:main",
        ],
    },
)
