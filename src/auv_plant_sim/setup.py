"""ament_python package auv_plant_sim: installs under lib/auv_plant_sim for ros2 run, and on PATH for the venv."""

from setuptools import find_packages, setup

package_name = "auv_plant_sim"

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
        "auv_graph.scenario_sections": [
            'disturbance = auv_plant_sim.sections:check_disturbance',
            'initial = auv_plant_sim.sections:check_initial',
            'vehicle = auv_plant_sim.sections:check_vehicle',
        ],
        # The plant models (auv_plant_sim.models.GROUP); a plugin registers its own the same way.
        "auv_plant_sim.models": [
            "linear = auv_plant_sim.vehicle:LINEAR",
            "fossen-6dof = auv_plant_sim.sixdof:SIXDOF",
        ],
        "console_scripts": [
            'plant_sim=auv_plant_sim.plant_node:main',
        ],
    },
)
