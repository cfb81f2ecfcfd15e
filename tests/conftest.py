"""Every DDS test leaves no process behind (issue 15): after a ``ros`` test, no process whose
command line names the test's tmp_path may still run (each node gets its scenario from there).
And the 6-DOF vehicle folder the identification tests fly."""

from __future__ import annotations

import os
import shutil
import signal
import time
from pathlib import Path

import pytest

from auv_vehicles.folder import VEHICLES_DIR

LINGER_S = 5.0
"""How long a node may take to exit after its test ended (a teardown's SIGINT, then SIGKILL)."""


def _left_over(marker: str) -> dict[int, str]:
    out = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if marker in cmd:
            out[int(entry.name)] = cmd
    return out


@pytest.fixture(autouse=True)
def no_process_left(request):
    if request.node.get_closest_marker("ros") is None:
        yield
        return
    tmp = request.getfixturevalue("tmp_path")
    yield
    deadline = time.monotonic() + LINGER_S
    while (left := _left_over(str(tmp))) and time.monotonic() < deadline:
        time.sleep(0.1)
    for pid in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    assert not left, f"processes left after the test: {left}"


@pytest.fixture(scope="module")
def sixdof_vehicle(tmp_path_factory):
    """remus100-6dof with remus100's tuned PIDs: they fly the heading and pitch excitations and
    hold the plane that is not excited (the 6-DOF identification tests)."""
    folder = tmp_path_factory.mktemp("sixdof") / "remus100-6dof"
    folder.mkdir()
    shutil.copy(VEHICLES_DIR / "remus100-6dof" / "params.yaml", folder / "params.yaml")
    shutil.copytree(VEHICLES_DIR / "remus100" / "designs", folder / "designs")
    return folder
