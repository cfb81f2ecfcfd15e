"""Third-party dependencies: every module a package of src/ imports from outside the standard
library and this project is declared in its package.xml under its rosdep key, so
``rosdep install --from-paths src`` installs it; a module with no apt rosdep key is named in a
package.xml comment with the README's one pip command; a declared key that no import needs is
stale. The imports are read by the walker of tests/test_architecture.py (function-level ones
included), so a new import is checked the day it is written."""

from __future__ import annotations

import re
import sys
from pathlib import Path
from xml.etree import ElementTree

import pytest
from test_architecture import LEVEL, SRC, declared, package_imports

README = SRC.parent / "README.md"
ROS_PACKAGES = ("rclpy", "launch", "launch_ros", "ament_index_python", "builtin_interfaces", "rcl_interfaces",
                "std_msgs", "geometry_msgs", "sensor_msgs", "diagnostic_msgs", "rosgraph_msgs")
ROSDEP = {
    "numpy": "python3-numpy", "scipy": "python3-scipy", "yaml": "python3-yaml", "matplotlib": "python3-matplotlib",
    "tqdm": "python3-tqdm", "setuptools": "python3-setuptools", "pytest": "python3-pytest",
    "websockets": "python3-websockets", "pandas": "python3-pandas",
    **{name: name for name in ROS_PACKAGES},
}
"""Module -> rosdep key: rosdistro's rosdep/python.yaml (apt packages on Ubuntu 24.04), and ROS 2
Jazzy packages (jazzy/distribution.yaml), whose key is the package's name."""
PIP_ONLY = {"mcap": "mcap", "mcap_ros2": "mcap-ros2-support", "zstandard": "zstandard", "lz4": "lz4",
            "osqp": "osqp", "foxglove": "foxglove-sdk", "distributed": "distributed", "nfoursid": "nfoursid"}
"""Module -> PyPI distribution, for the modules with no apt rosdep key (none in rosdistro for mcap,
zstandard, lz4, osqp, distributed, nfoursid). rosdistro's ``mcap-ros2-support`` key is a pip one: rosdep runs it as
``sudo pip3 install``, which Ubuntu 24.04's externally managed Python refuses unless pip is
configured to break system packages, and ``rosdep install`` fails; so it is not declared and the
README's pip line installs it with the rest."""
NOTE = "no apt rosdep key for"
"""How a package.xml comment naming pip-only modules begins; the README's pip command follows."""
SECTION = 'README, "On a ROS 2 Jazzy install (colcon)"'
"""Where the pip command is given."""
JUSTIFIED = "runtime need:"
"""How a package.xml comment justifying a key no import needs begins (the key follows)."""
RUN = ("depend", "exec_depend")
SATISFIED_BY = {"exec": RUN, "test": RUN + ("test_depend",), "build": ("depend", "build_depend", "buildtool_depend")}
"""The package.xml tags that declare a module for each use."""
TAG = {"exec": "exec_depend", "test": "test_depend", "build": "buildtool_depend"}
"""The tag a missing declaration asks for."""


def use(path: Path, pkg_dir: Path) -> str:
    """``build`` for setup.py, ``test`` for a test file of the package, else ``exec``."""
    rel = path.relative_to(pkg_dir)
    if rel == Path("setup.py"):
        return "build"
    if {"test", "tests"} & set(rel.parts[:-1]) or path.name.startswith("test_") or path.name == "conftest.py":
        return "test"
    return "exec"


def third_party_uses(pkg: str, src: Path = SRC) -> dict[str, dict[str, list[str]]]:
    """Module -> use -> the files importing it: every top-level import neither of the standard
    library nor of this project (relative imports are left out by the walker)."""
    out: dict[str, dict[str, list[str]]] = {}
    for path, names in package_imports(pkg, src).items():
        for name in sorted(names):
            if name not in sys.stdlib_module_names and not name.startswith("auv_"):
                out.setdefault(name, {}).setdefault(use(path, src / pkg), []).append(str(path.relative_to(src)))
    return out


def comments(pkg: str, src: Path = SRC) -> list[str]:
    parser = ElementTree.XMLParser(target=ElementTree.TreeBuilder(insert_comments=True))
    root = ElementTree.parse(src / pkg / "package.xml", parser=parser).getroot()
    return [" ".join(c.text.split()) for c in root.iter(ElementTree.Comment)]


def pip_command(readme: Path = README) -> str:
    """The one ``pip install`` line of the README's colcon section (its trailing comment cut)."""
    text = readme.read_text()
    block = text[text.index("(colcon):"):].split("```")[1]
    lines = [line.split("  #")[0].strip() for line in block.splitlines() if line.startswith("pip install")]
    assert len(lines) == 1, f"the README's colcon section has {len(lines)} pip install lines, not one"
    return lines[0]


def distributions(command: str) -> set[str]:
    """The distributions a ``pip install`` command names (options and version specifiers cut)."""
    words = [w.strip("'\"") for w in command.split()[2:] if not w.startswith("-")]
    return {re.split(r"[<>=!~\[;]", w)[0].lower().replace("_", "-") for w in words}


def named(word: str, text: str) -> bool:
    return re.search(rf"(?<![\w-]){re.escape(word)}(?![\w-])", text) is not None


def problems(pkg: str, src: Path = SRC, command: str | None = None) -> list[str]:
    command = command or pip_command()
    found = third_party_uses(pkg, src)
    notes = [c.split(command)[0] for c in comments(pkg, src) if c.startswith(NOTE) and command in c]
    justified = [c for c in comments(pkg, src) if c.startswith(JUSTIFIED)]
    out = []
    for module, uses in sorted(found.items()):
        where = next(iter(uses.values()))[0]
        if module in PIP_ONLY:
            if not any(named(module, n) for n in notes):
                out.append(f"{pkg}: {module} ({where}) has no apt rosdep key: package.xml needs "
                           f"<!-- {NOTE} {module}: {command} ({SECTION}) -->")
        elif module not in ROSDEP:
            out.append(f"{pkg}: {module} ({where}) is in neither ROSDEP nor PIP_ONLY of tests/test_dependencies.py: "
                       f"look up its rosdep key")
        else:
            key = ROSDEP[module]
            for kind, files in sorted(uses.items()):
                if key not in declared(pkg, SATISFIED_BY[kind], src):
                    out.append(f"{pkg}: {module} is imported ({files[0]}) but package.xml has no "
                               f"<{TAG[kind]}>{key}</{TAG[kind]}>")
    needed = {ROSDEP[m] for m in found if m in ROSDEP}
    for key in sorted(declared(pkg, RUN, src) - needed):
        if not key.startswith("auv_") and not any(named(key, c) for c in justified):
            out.append(f"{pkg}: package.xml declares <exec_depend>{key}</exec_depend>, which no module of {pkg} "
                       f"imports: drop it, or say why in <!-- {JUSTIFIED} {key} ... -->")
    for module in sorted(m for m in PIP_ONLY if m not in found and any(named(m, n) for n in notes)):
        out.append(f"{pkg}: package.xml's pip comment names {module}, which no module of {pkg} imports")
    return out


@pytest.mark.parametrize("pkg", sorted(LEVEL))
def test_third_party_imports_are_declared(pkg):
    found = problems(pkg)
    assert not found, "\n".join(found)


def test_the_readme_pip_command_installs_every_pip_only_module():
    command = pip_command()
    assert "--" not in command, "an XML comment cannot hold '--': the package.xml files could not quote the command"
    assert distributions(command) == set(PIP_ONLY.values())


def test_the_tables_do_not_overlap_the_standard_library():
    assert not (set(ROSDEP) | set(PIP_ONLY)) & set(sys.stdlib_module_names)
    assert not set(ROSDEP) & set(PIP_ONLY)


XML = """<?xml version="1.0"?>
<package format="3">
  <name>auv_fake</name>
{}
  <export><build_type>ament_python</build_type></export>
</package>
"""
COMMAND = "pip install mcap 'osqp>=1.0'"


def fake_package(tmp_path: Path, deps: str) -> Path:
    pkg = tmp_path / "auv_fake"
    (pkg / "auv_fake").mkdir(parents=True, exist_ok=True)
    (pkg / "test").mkdir(exist_ok=True)
    (pkg / "package.xml").write_text(XML.format(deps))
    (pkg / "setup.py").write_text("from setuptools import setup\nsetup()\n")
    (pkg / "auv_fake" / "core.py").write_text("import json\nimport mcap.writer\nfrom . import x\nfrom auv_graph import c\n"
                                              "def f():\n    import numpy as np\n    return np\n")
    (pkg / "test" / "test_core.py").write_text("import pytest\n")
    return tmp_path


def test_the_checker_sees_what_is_missing_and_what_is_stale(tmp_path):
    """The test above is not vacuous: a function-level import, a pip-only module, a test-only and a
    build-only import are each asked for by the right tag, and an unused key is stale."""
    src = fake_package(tmp_path, "  <exec_depend>python3-yaml</exec_depend>")
    assert distributions("pip install -U mcap 'osqp>=1.0' Mcap_ROS2-support[x]") == {"mcap", "osqp", "mcap-ros2-support"}
    found = "\n".join(problems("auv_fake", src, COMMAND))
    for expected in ("numpy is imported (auv_fake/auv_fake/core.py) but package.xml has no "
                     "<exec_depend>python3-numpy</exec_depend>",
                     "<test_depend>python3-pytest</test_depend>",
                     "<buildtool_depend>python3-setuptools</buildtool_depend>",
                     "mcap (auv_fake/auv_fake/core.py) has no apt rosdep key: package.xml needs "
                     f"<!-- {NOTE} mcap: {COMMAND} ({SECTION}) -->",
                     "declares <exec_depend>python3-yaml</exec_depend>, which no module of auv_fake imports"):
        assert expected in found
    assert "json" not in found and "auv_graph" not in found
    src = fake_package(tmp_path, f"""  <buildtool_depend>python3-setuptools</buildtool_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- {JUSTIFIED} python3-yaml, read by a plugin at run time -->
  <!-- {NOTE} mcap (the bag library): {COMMAND} (README) -->
  <test_depend>python3-pytest</test_depend>""")
    assert problems("auv_fake", src, COMMAND) == []
