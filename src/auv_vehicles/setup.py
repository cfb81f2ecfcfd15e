"""ament_python package auv_vehicles: installs under lib/auv_vehicles for ros2 run, and on PATH for the venv."""

from glob import glob
from pathlib import Path

from setuptools import find_packages, setup

package_name = "auv_vehicles"

# One share folder per vehicle (its parameters and its designs), as in the source tree.
VEHICLE_FILES = [("share/" + package_name + "/" + str(Path(p).parent.relative_to(package_name)), [p])
                 for pattern in ("/vehicles/*/*.yaml", "/vehicles/*/designs/*.yaml", "/vehicles/*/designs/*.npz")
                 for p in sorted(glob(package_name + pattern))]

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        *VEHICLE_FILES,
    ],
    package_data={package_name: ['vehicles/*/*.yaml', 'vehicles/*/designs/*.yaml', 'vehicles/*/designs/*.npz']},
    include_package_data=True,
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="AUV RNF maintainers",
    maintainer_email="maintainers@auv-rnf.org",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [],
    },
)
