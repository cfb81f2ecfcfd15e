"""`ros2 launch auv_bringup sim.launch.py` on a ROS 2 install: exit 0 when the plant has run the
scenario, 1 when a node dies. Needs the `launch` and `launch_ros` packages (a Jazzy install or
the Docker image; PyPI has neither), so it is skipped in the venv. It runs the launch file as
`ros2 launch` does (ros2launch.api.launch_a_launch_file: LaunchService.run()'s return code is
the exit code), in a process of its own, on ROS_DOMAIN_ID 74 and 75."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from graph_util import ros_env, scenario

pytest.importorskip("launch_ros")
pytestmark = [pytest.mark.ros]
LAUNCH_FILE = Path(__file__).resolve().parents[1] / "src" / "auv_bringup" / "launch" / "sim.launch.py"
RUN = """
import sys
import launch
from launch.launch_description_sources import AnyLaunchDescriptionSource
args = [tuple(a.split(':=', 1)) for a in sys.argv[2:]]
service = launch.LaunchService(argv=sys.argv[2:], noninteractive=True)
service.include_launch_description(launch.LaunchDescription([launch.actions.IncludeLaunchDescription(
    AnyLaunchDescriptionSource(sys.argv[1]), launch_arguments=args)]))
sys.exit(service.run())
"""


def ros2_launch(domain: int, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", RUN, str(LAUNCH_FILE), f"domain_id:={domain}", *args],
                          env=ros_env(domain), capture_output=True, text=True, timeout=100)


@pytest.mark.timeout(120)
def test_the_launch_ends_with_exit_0_when_the_plant_has_run_the_scenario(tmp_path):
    run = ros2_launch(74, f"scenario:={scenario(tmp_path, 'ok', duration=10.0)}", "mode:=lockstep",
                      f"output_dir:={tmp_path / 'out'}")
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert (tmp_path / "out" / "metrics.json").is_file()
    assert "ROS_DOMAIN_ID=74 (domain_id:=)" in run.stdout + run.stderr


@pytest.mark.timeout(120)
def test_a_node_that_dies_makes_the_launch_exit_1(tmp_path):
    """The controller refuses the scenario at start (exit 2); the launch tears the graph down."""
    bad = scenario(tmp_path, "bad", controller={"kind": "pid-tuned", "gains": {"yaww": {"kp": 1.0}}})
    run = ros2_launch(75, f"scenario:={bad}", "mode:=lockstep")
    out = run.stdout + run.stderr
    assert run.returncode == 1, out[-3000:]
    assert "node 'controller' died (exit code 2): tearing the graph down" in out
    assert "Traceback" not in out, out[-3000:]
