"""ament_python package auv_bag: installs under lib/auv_bag for ros2 run, and on PATH for the venv."""

from setuptools import find_packages, setup

package_name = "auv_bag"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", ["config/auv.foxglove-layout.json"]),
    ],
    package_data={package_name: []},
    include_package_data=True,
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="AUV RNF maintainers",
    maintainer_email="maintainers@auv-rnf.org",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            'recorder=auv_bag.recorder_node:main',
            'player=auv_bag.player_node:main',
            'viewer=auv_bag.viewer_node:main',
        ],
    },
)
