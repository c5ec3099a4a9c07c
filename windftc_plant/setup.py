"""ament_python setup for windftc_plant (also pip-installable)."""
from glob import glob

from setuptools import find_packages, setup

package_name = "windftc_plant"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "tests"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ("share/" + package_name + "/config/wind", glob("config/wind/*")),
    ],
    package_data={package_name: ["py.typed"]},
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="windftc maintainers",
    maintainer_email="maintainers@windftc.invalid",
    description="Wind turbine plant models (4.8 MW benchmark) and the plant node.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "plant_node = windftc_plant.plant_node:main",
        ],
    },
)
