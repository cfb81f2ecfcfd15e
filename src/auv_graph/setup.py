"""ament_python package auv_graph: installs under lib/auv_graph for ros2 run, and on PATH for the venv."""

from setuptools import find_packages, setup

package_name = "auv_graph"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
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
            'imu_adapter=auv_graph.imu_adapter:main',
        ],
    },
)
