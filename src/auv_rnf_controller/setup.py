"""ament_python package auv_rnf_controller: installs under lib/auv_rnf_controller for ros2 run, and on PATH for the venv."""

from setuptools import find_packages, setup

package_name = "auv_rnf_controller"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    include_package_data=True,
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="AUV RNF maintainers",
    maintainer_email="maintainers@auv-rnf.org",
    license="Apache-2.0",
    entry_points={
        "auv_graph.scenario_sections": [
            'controller = auv_rnf_controller.settings:check_controller',
        ],
        "console_scripts": [
            'controller=auv_rnf_controller.controller_node:main',
        ],
    },
)
