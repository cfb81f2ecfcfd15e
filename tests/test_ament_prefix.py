"""tools/ament_prefix.py: the venv as an ament prefix, with a launch folder that ``ros2 launch
PKG FILE`` finds (ros2launch walks ``share/<pkg>`` with ``os.walk``, which does not enter a
folder symlink)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import ament_prefix  # noqa: E402


def _walk_finds(share: Path, name: str) -> list[Path]:
    """What ros2launch's get_share_file_path_from_package does: os.walk, default followlinks."""
    return [Path(root) / name for root, _, files in os.walk(share) if name in files]


def test_the_installed_launch_file_is_found_by_walking_share(tmp_path):
    (tmp_path / "bin").mkdir()
    ament_prefix.install_package(tmp_path, ROOT / "src" / "auv_bringup")
    share = tmp_path / "share" / "auv_bringup"
    found = _walk_finds(share, "sim.launch.py")
    assert found == [share / "launch" / "sim.launch.py"]
    assert found[0].is_symlink() and found[0].resolve() == ROOT / "src" / "auv_bringup" / "launch" / "sim.launch.py"
    assert not (share / "launch").is_symlink()
    assert (share / "scenarios" / "yaw-random-rnf.yaml").is_file()
    assert (tmp_path / "share" / "ament_index" / "resource_index" / "packages" / "auv_bringup").is_file()


def test_an_old_folder_link_is_replaced_and_the_source_kept(tmp_path):
    src = tmp_path / "src"
    (src / "sub").mkdir(parents=True)
    (src / "a.py").write_text("a")
    (src / "sub" / "b.py").write_text("b")
    (src / "__pycache__").mkdir()
    (src / "__pycache__" / "a.pyc").write_text("")
    dst = tmp_path / "share" / "launch"
    dst.parent.mkdir()
    dst.symlink_to(src, target_is_directory=True)
    links = ament_prefix.link_tree(src, dst)
    assert sorted(p.relative_to(dst).as_posix() for p in links) == ["a.py", "sub/b.py"]
    assert not dst.is_symlink() and all(p.is_symlink() for p in links)
    assert (src / "a.py").read_text() == "a" and (src / "sub" / "b.py").is_file()
    (src / "a.py").unlink()
    assert ament_prefix.link_tree(src, dst) == [dst / "sub" / "b.py"]
    assert not (dst / "a.py").exists(), "a file gone from the source is gone from the prefix"
