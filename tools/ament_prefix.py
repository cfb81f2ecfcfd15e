"""Make a pip venv an ament prefix for this project's packages, as colcon would.

pip's editable installs put console scripts in ``bin/`` but skip setup.py's data_files,
so ``ros2 run`` (which looks for ``<prefix>/lib/<pkg>/<exe>`` under a prefix that has
``share/ament_index/resource_index/packages/<pkg>``) would not find them. This writes
the resource marker, ``share/<pkg>/`` (package.xml, launch, config) and one executable
per console script under ``lib/<pkg>/``. The data is linked into the source tree (an edit
there is what the prefix holds): ``launch/`` is a real folder of file symlinks, as ``colcon build
--symlink-install`` makes it: ``ros2 launch PKG FILE`` finds its file with ``os.walk``, which
does not enter a symlinked folder (a new launch file needs this tool run again). The other data
folders (config, scenarios, vehicles: read by path, never walked for) are folder symlinks, so
a scenario added to the source tree is shipped at once.
"""

from __future__ import annotations

import argparse
import shutil
import stat
import sys
from importlib.metadata import distribution
from pathlib import Path

WALKED = ("launch",)
"""Data folders that ros2cli walks (``os.walk``): their files are linked one by one."""


def _clear(dst: Path) -> None:
    if dst.is_symlink() or dst.is_file():
        dst.unlink()
    elif dst.is_dir():
        shutil.rmtree(dst)


def link_folder(src: Path, dst: Path) -> None:
    """``dst`` -> ``src``, a folder symlink (an old ``dst`` is replaced)."""
    _clear(dst)
    dst.symlink_to(src.resolve(), target_is_directory=True)


def link_tree(src: Path, dst: Path) -> list[Path]:
    """``dst`` a folder like ``src`` whose files are symlinks to ``src``'s (an old ``dst``,
    folder or folder link, is replaced); the links made."""
    _clear(dst)
    links = []
    for path in sorted(src.rglob("*")):
        if path.is_dir() or "__pycache__" in path.parts:
            continue
        link = dst / path.relative_to(src)
        link.parent.mkdir(parents=True, exist_ok=True)
        link.symlink_to(path.resolve())
        links.append(link)
    return links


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
            (link_tree if src.name in WALKED else link_folder)(src, share / src.name)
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
