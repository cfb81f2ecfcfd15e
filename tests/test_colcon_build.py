"""`colcon build` of the workspace succeeds and installs every package's executables and data
(colcon from the registry, in its own venv: `make test` installs it)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
COLCON = Path(sys.executable).parent.parent / "colcon" / "bin" / "colcon"
EXPECTED = ["auv_graph/lib/auv_graph/imu_adapter", "auv_plant_sim/lib/auv_plant_sim/plant_sim",
            "auv_reference/lib/auv_reference/reference",
            "auv_rnf_controller/lib/auv_rnf_controller/controller", "auv_bag/lib/auv_bag/recorder",
            "auv_bag/lib/auv_bag/player", "auv_bag/lib/auv_bag/viewer",
            "auv_bag/share/auv_bag/config/auv.foxglove-layout.json", "auv_bringup/lib/auv_bringup/auv",
            "auv_bringup/share/auv_bringup/launch/sim.launch.py",
            "auv_bringup/share/auv_bringup/scenarios/yaw-random-rnf.yaml",
            "auv_vehicles/share/auv_vehicles/vehicles/remus100/params.yaml",
            "auv_vehicles/share/auv_vehicles/vehicles/paper/designs/rnf_yaw.npz",
            "auv_vehicles/share/auv_vehicles/vehicles/paper/designs/tuned_gains.yaml"]


@pytest.mark.timeout(300)
@pytest.mark.skipif(not COLCON.is_file(), reason="colcon not installed (make test installs it)")
def test_colcon_build_of_the_workspace(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("AMENT_PREFIX_PATH", "PYTHONPATH")}
    proc = subprocess.run([str(COLCON), "build", "--base-paths", str(ROOT / "ros2_ws" / "src"),
                           "--build-base", str(tmp_path / "build"), "--install-base", str(tmp_path / "install")],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=280)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "8 packages finished" in proc.stdout, proc.stdout[-2000:]
    missing = [p for p in EXPECTED if not (tmp_path / "install" / p).exists()]
    assert not missing, missing
    site = sorted((tmp_path / "install" / "auv_vehicles" / "lib").glob("python3*/site-packages"))
    assert site and (site[0] / "auv_vehicles" / "vehicles" / "paper" / "params.yaml").is_file()
