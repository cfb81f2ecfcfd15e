"""Make a pip venv an ament prefix for this project's packages, as colcon would.

pip's editable installs put console scripts in ``bin/`` but skip setup.py's data_files,
so ``ros2 run`` (which looks for ``<prefix>/lib/<pkg>/<exe>`` under a prefix that has
``share/ament_index/resource_index/packages/<pkg>``) would not find them. This writes
the resource marker, ``share/<pkg>/`` (package.xml, launch, config) and one executable
per console script under ``lib/<pkg>/``. Data folders are symlinks into the source tree.
"""

from __future__ import annotations

import argparse
import shutil
import stat
import sys
from importlib.metadata import distribution
from pathlib import Path


def _link(src: Path, dst: Path) -> None:
    """``dst`` -> ``src``, as ``colcon build --symlink-install`` does: an edit in the
    source tree is what the installed share folder holds, with no re-install."""
    if dst.is_symlink() or dst.is_file():
        dst.unlink()
    elif dst.is_dir():
        shutil.rmtree(dst)
    dst.symlink_to(src.resolve(), target_is_directory=True)


def install_package(prefix: Path, pkg_dir: Path) -> list[Path]:
    """Write the ament layout for one package and return the executables written."""
    name = pkg_dir.name
    index = prefix / "share" / "ament_index" / "resource_index" / "packages"
    index.mkdir(parents=True, exist_ok=True)
    (index / name).write_text("")
    share = prefix / "share" / name
    share.mkdir(parents=True, exist_ok=True)
    shutil.copy2(pkg_dir / "package.xml", share / "package.xml")
    for src in (pkg_dir / "launch", pkg_dir / name / "config", pkg_dir / name / "scenarios",
                pkg_dir / name / "vehicles"):
        if src.is_dir():
            _link(src, share / src.name)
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
