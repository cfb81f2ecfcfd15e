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
        # The controller kinds (auv_rnf_controller.kinds.GROUP); a plugin registers its own the same way.
        "auv_rnf_controller.kinds": [
            "none = auv_rnf_controller.neutral:KIND",
            "pid-table3 = auv_rnf_controller.pid_kinds:TABLE3_KIND",
            "pid-tuned = auv_rnf_controller.pid_kinds:TUNED_KIND",
            "pid-tuned-ff = auv_rnf_controller.pid_kinds:TUNED_FF_KIND",
            "lqi = auv_rnf_controller.lqi_kind:KIND",
            "oracle = auv_rnf_controller.oracle_kind:KIND",
            "mpc = auv_rnf_controller.mpc_kind:KIND",
            "rnf = auv_rnf_controller.rnf_factory:KIND",
            "manoeuvre = auv_rnf_controller.manoeuvre:KIND",
        ],
        "console_scripts": [
            'controller=auv_rnf_controller.controller_node:main',
        ],
    },
)
