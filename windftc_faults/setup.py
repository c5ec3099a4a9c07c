"""ament_python setup for windftc_faults (also pip-installable)."""
from glob import glob

from setuptools import find_packages, setup

package_name = "windftc_faults"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "tests"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ("share/" + package_name + "/config/scenarios", glob("config/scenarios/*.yaml")),
    ],
    package_data={package_name: ["py.typed"]},
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="windftc maintainers",
    maintainer_email="maintainers@windftc.invalid",
    description="Fault models, scenario timelines and the fault injector node.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "dfig_fault_injector = windftc_faults.current_fault_node:main",
            "fault_injector = windftc_faults.injector_node:main",
            "torque_loss = windftc_faults.torque_loss_node:main",
        ],
    },
)
