"""The tuned gains file (``config/tuned_gains.yaml``, made by ``auv tune`` on seeds disjoint
from the evaluation seeds) and the gains it holds per variant and loop."""

from __future__ import annotations

from pathlib import Path

from auv_rnf_controller.pid import PidGains
from auv_vehicles.yaml_files import read_yaml

TUNED_GAINS_FILE = Path(__file__).parent / "config" / "tuned_gains.yaml"


def load_tuned_gains(path: Path = TUNED_GAINS_FILE) -> dict:
    """The tuned gains document: ``{variant: {channel or 'depth_outer': gains}}`` plus provenance."""
    if not path.is_file():
        raise ValueError(f"tuned gains not found at {path}; run `auv tune` to make them")
    return read_yaml(path)


def tuned(variant: str, key: str, overrides: dict) -> PidGains:
    """Tuned gains for ``key``; a full set (with kp) in ``controller.gains.<key>`` replaces them."""
    over = overrides.get(key) if isinstance(overrides.get(key), dict) else {}
    if "kp" in over:
        return PidGains.from_dict(dict(over), where=f"controller.gains.{key}")
    try:
        gains = dict(load_tuned_gains()["gains"][variant][key]) | over
    except KeyError:
        raise ValueError(f"tuned gains have no '{variant}.{key}'; run `auv tune`") from None
    return PidGains.from_dict(gains, where=f"tuned_gains.{variant}.{key}")
