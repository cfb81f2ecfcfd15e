"""Packaging: every executable named by docker/compose.yaml and the launch files is an entry point."""

import ast
import re
from importlib.metadata import distribution
from pathlib import Path
from xml.etree import ElementTree

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("auv_vehicles", "auv_graph", "auv_plant_sim", "auv_reference", "auv_rnf_controller", "auv_bag",
            "auv_experiments", "auv_bringup")


def entry_points(pkg: str) -> set[str]:
    return {ep.name for ep in distribution(pkg).entry_points.select(group="console_scripts")}


def compose_executables() -> list[tuple[str, str]]:
    doc = yaml.safe_load((ROOT / "docker" / "compose.yaml").read_text())
    found = []
    for svc in doc["services"].values():
        cmd = " ".join(svc["command"])
        found += re.findall(r"ros2 run (\w+) (\w+)", cmd)
    return found


def launch_executables() -> list[tuple[str, str]]:
    found = []
    for path in (ROOT / "src" / "auv_bringup" / "launch").glob("*.launch.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "Node":
                kw = {k.arg: k.value.value for k in node.keywords if isinstance(k.value, ast.Constant)}
                found.append((kw["package"], kw["executable"]))
    return found


def documented_executables() -> list[tuple[str, str]]:
    """Every `ros2 run PKG EXE` and `ros2 launch PKG FILE` in the README and docs/."""
    found = []
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = path.read_text()
        found += [(pkg, exe) for pkg, exe in re.findall(r"ros2 run (\w+) (\w+)", text)]
        found += [(pkg, f"launch/{name}") for pkg, name in re.findall(r"ros2 launch (\w+) ([\w.]+)", text)]
    return found


@pytest.mark.parametrize("pkg, exe", documented_executables())
def test_documented_commands_name_real_executables(pkg, exe):
    assert pkg in PACKAGES
    if exe.startswith("launch/"):
        assert (ROOT / "src" / pkg / exe).is_file()
    else:
        assert exe in entry_points(pkg)


def test_docs_name_every_node_package():
    assert {pkg for pkg, _ in documented_executables()} >= {"auv_plant_sim", "auv_reference", "auv_rnf_controller",
                                                             "auv_bag", "auv_bringup"}


def test_compose_has_one_service_per_node():
    names = {exe for _, exe in compose_executables()}
    assert {"plant_sim", "reference", "controller", "recorder"} <= names


@pytest.mark.parametrize("pkg, exe", compose_executables() + launch_executables())
def test_named_executables_exist(pkg, exe):
    assert pkg in PACKAGES
    assert exe in entry_points(pkg)


@pytest.mark.parametrize("pkg", PACKAGES)
def test_ament_python_layout(pkg):
    d = ROOT / "src" / pkg
    assert (d / "resource" / pkg).is_file()
    xml = ElementTree.parse(d / "package.xml").getroot()
    assert xml.get("format") == "3"
    assert xml.find("export/build_type").text == "ament_python"
    assert "@" in xml.find("maintainer").get("email")
    assert f"$base/lib/{pkg}" in (d / "setup.cfg").read_text()
    assert (d / pkg / "__init__.py").is_file()
