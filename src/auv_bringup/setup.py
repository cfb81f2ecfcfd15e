"""ament_python package auv_bringup: installs under lib/auv_bringup for ros2 run, and on PATH for the venv."""

from glob import glob

from setuptools import find_packages, setup

package_name = "auv_bringup"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/launch", glob("launch/*.py")),
        ("share/" + package_name + "/config", glob(package_name + "/config/*.yaml")),
        ("share/" + package_name + "/scenarios", glob(package_name + "/scenarios/*.yaml")),
    ],
    package_data={package_name: ['scenarios/*.yaml', 'config/*.yaml']},
    include_package_data=True,
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="AUV RNF maintainers",
    maintainer_email="maintainers@auv-rnf.org",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            'auv=auv_bringup.cli:main',
        ],
    },
)
