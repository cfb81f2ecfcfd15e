"""Make a pip venv an ament prefix for this project's packages, as colcon would.

pip's editable installs put console scripts in ``bin/`` but skip setup.py's data_files,
so ``ros2 run`` (which looks for ``<prefix>/lib/<pkg>/<exe>`` under a prefix that has
``share/ament_index/resource_index/packages/<pkg>``) would not find them. This writes
the resource marker, ``share/<pkg>/`` (package.xml, launch, config) and one executable
per console script under ``lib/<pkg>/``.
"""

from __future__ import annotations

import argparse
import shutil
import stat
import sys
from importlib.metadata import distribution
from pathlib import Path


def install_package(prefix: Path, pkg_dir: Path) -> list[Path]:
    """Write the ament layout for one package and return the executables written."""
    name = pkg_dir.name
    index = prefix / "share" / "ament_index" / "resource_index" / "packages"
    index.mkdir(parents=True, exist_ok=True)
    (index / name).write_text("")
    share = prefix / "share" / name
    share.mkdir(parents=True, exist_ok=True)
    shutil.copy2(pkg_dir / "package.xml", share / "package.xml")
    for src in (pkg_dir / "launch", pkg_dir / name / "config", pkg_dir / name / "scenarios"):
        if src.is_dir():
            shutil.copytree(src, share / src.name, dirs_exist_ok=True)
    lib = prefix / "lib" / name
    lib.mkdir(parents=True, exist_ok=True)
    python = (prefix / "bin" / "python").absolute()
    written = []
    for ep in distribution(name).entry_points.select(group="console_scripts"):
        module, func = ep.value.split(":")
        exe = lib / ep.name
        exe.write_text(
            f"#!{python}\n"
            f"import sys\nfrom {module} import {func}\n"
            f"if __name__ == '__main__':\n    sys.exit({func}())\n"
        )
        exe.chmod(exe.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
        written.append(exe)
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--prefix", type=Path, required=True)
    parser.add_argument("packages", type=Path, nargs="+")
    args = parser.parse_args(argv)
    for pkg in args.packages:
        for exe in install_package(args.prefix, pkg):
            print(f"ament prefix: {exe}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
