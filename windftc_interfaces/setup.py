"""ament_python setup for windftc_interfaces (also pip-installable)."""
from glob import glob

from setuptools import find_packages, setup

package_name = "windftc_interfaces"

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
    description="windftc topic contract: topic names, message layouts, SI units, QoS and message adapters.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "container = windftc_interfaces.container:main",
        ],
    },
)
