"""Installing a plugin package from tests/plugins and running the stack with it, in subprocesses.

A plugin is pip-installed into a folder of its own and put on PYTHONPATH of each subprocess
that should see it, so no other test's tables (controller kinds, plant models) have it.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

PLUGINS = Path(__file__).resolve().parent / "plugins"


def install_plugin(name: str, tmp: Path) -> Path:
    """The plugin ``tests/plugins/<name>`` installed with pip into ``tmp/site`` (a copy is built:
    the source stays clean); its one module is ``<name>.py``."""
    src, target = tmp / "src", tmp / "site"
    shutil.copytree(PLUGINS / name, src)
    proc = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--disable-pip-version-check",
                           "--target", str(target), str(src)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (target / f"{name}.py").is_file()
    return target


def with_plugin(env: dict[str, str], plugin: Path) -> dict[str, str]:
    return env | {"PYTHONPATH": os.pathsep.join(p for p in (str(plugin), env.get("PYTHONPATH", "")) if p)}


def run(args: list[str], plugin: Path, env: dict[str, str] | None = None, timeout: float = 300) -> str:
    """A command's stdout, run with the plugin on its path; it must exit 0."""
    proc = subprocess.run(args, env=with_plugin(env or dict(os.environ), plugin), capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def python(code: str, plugin: Path) -> str:
    """The stdout of a Python snippet run with the plugin on its path."""
    return run([sys.executable, "-c", textwrap.dedent(code)], plugin)
