"""The package graph (docs/architecture.md): every import of another auv_* package is
declared in package.xml, points down the layer list, and the controller never imports
the simulator. Read from the source, so a new import is checked the day it is written."""

from __future__ import annotations

import ast
from pathlib import Path
from xml.etree import ElementTree

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
LAYERS = ("auv_vehicles", "auv_graph", ("auv_plant_sim", "auv_reference", "auv_rnf_controller"), "auv_bag",
          "auv_experiments", "auv_bringup")
"""Bottom to top; the three node packages share a layer and import none of each other."""
LEVEL = {pkg: i for i, layer in enumerate(LAYERS) for pkg in ((layer,) if isinstance(layer, str) else layer)}
PURE = ("auv_vehicles",)
"""Packages with no ROS import at all."""
PURE_MODULES = {
    "auv_vehicles": ("params", "models", "capacity", "folder"),
    "auv_graph": ("contract", "scenario", "schema", "metrics", "run_record", "reference_buffer"),
    "auv_plant_sim": ("vehicle", "servo", "disturbance", "plant_loop", "sections"),
    "auv_reference": ("signals", "spec", "schedule"),
    "auv_rnf_controller": ("base", "pid", "cascade", "lqi", "oracle", "rprop", "narma_l2", "rnf", "rnf_factory",
                           "factory", "designs", "settings", "control_loop", "governor", "fin_model"),
    "auv_experiments": ("closed_loop", "suite", "study", "tuning", "training", "factor_study", "scenario",
                        "vehicle_study", "loop_shaping", "vehicle_check"),
}
"""The functional cores: modules that must not import rclpy or any ROS message package."""
ROS_MODULES = ("rclpy", "builtin_interfaces", "rcl_interfaces", "std_msgs", "geometry_msgs", "sensor_msgs",
               "diagnostic_msgs", "rosgraph_msgs", "launch", "launch_ros")


def imports(path: Path) -> set[str]:
    """Top-level names of every absolute import in a file (function-level ones included)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split(".")[0])
    return out


def package_imports(pkg: str, src: Path = SRC) -> dict[Path, set[str]]:
    return {p: imports(p) for p in sorted((src / pkg).rglob("*.py")) if "build" not in p.parts}


def declared(pkg: str, tags: tuple[str, ...] = ("depend", "exec_depend", "build_depend"), src: Path = SRC) -> set[str]:
    """The keys of ``pkg``'s package.xml under the given dependency tags."""
    xml = ElementTree.parse(src / pkg / "package.xml").getroot()
    return {e.text.strip() for tag in tags for e in xml.iter(tag)}


def test_every_package_of_src_is_on_the_layer_list():
    assert sorted(p.name for p in SRC.iterdir() if (p / "package.xml").is_file()) == sorted(LEVEL)


@pytest.mark.parametrize("pkg", sorted(LEVEL))
def test_imports_of_auv_packages_are_declared_and_point_down(pkg):
    problems = []
    for path, names in package_imports(pkg).items():
        for other in sorted(n for n in names if n.startswith("auv_") and n != pkg):
            where = f"{path.relative_to(SRC)} imports {other}"
            if other not in LEVEL:
                problems.append(f"{where}: not a package of src/")
            elif LEVEL[other] >= LEVEL[pkg]:
                problems.append(f"{where}: not below {pkg} (docs/architecture.md)")
            elif other not in declared(pkg):
                problems.append(f"{where}: not declared in {pkg}/package.xml")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("pkg", sorted(LEVEL))
def test_declared_auv_dependencies_point_down(pkg):
    up = sorted(d for d in declared(pkg) if d in LEVEL and LEVEL[d] >= LEVEL[pkg])
    assert not up, f"{pkg}/package.xml depends on {up}, which are not below it"


def test_the_controller_never_imports_the_simulator():
    bad = [str(p.relative_to(SRC)) for p, names in package_imports("auv_rnf_controller").items()
           if "auv_plant_sim" in names]
    assert not bad


@pytest.mark.parametrize("pkg", sorted(PURE_MODULES) + list(PURE))
def test_functional_cores_import_no_ros(pkg):
    modules = PURE_MODULES.get(pkg)
    files = [p for p in package_imports(pkg) if modules is None or p.stem in modules]
    assert modules is None or {p.stem for p in files} == set(modules), "a listed core module is missing"
    bad = {str(p.relative_to(SRC)): sorted(imports(p) & set(ROS_MODULES)) for p in files}
    assert not {k: v for k, v in bad.items() if v}


def test_nothing_imports_bringup():
    bad = [str(p.relative_to(SRC)) for pkg in LEVEL if pkg != "auv_bringup"
           for p, names in package_imports(pkg).items() if "auv_bringup" in names]
    assert not bad


def test_the_checker_sees_a_violation(tmp_path):
    """The test above is not vacuous: an upward import in a file is found."""
    f = tmp_path / "x.py"
    f.write_text("def g():\n    from auv_experiments.suite import run_many\nimport auv_plant_sim.vehicle as v\n")
    assert imports(f) == {"auv_experiments", "auv_plant_sim"}
