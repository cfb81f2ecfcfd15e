"""A vehicle is a folder: its parameter set and every controller design made for it.

::

    <vehicle>/
      params.yaml              coefficients and fin limits, each with unit and source
      designs/
        tuned_gains.yaml       `auv tune`: PID gains per variant and loop, LQI weights, the RNF's
                               PD per channel and its depth cascade's outer loop, with provenance
        rnf_<channel>.npz      `auv train`: the RNF's pre-trained network per channel
        rnf_<channel>.yaml     its provenance (command, commit, seed, excitation measured)

A shipped vehicle (``paper``, ``paper-literal``, ``remus100``) is named by its folder's name
under ``auv_vehicles/vehicles/``; a user's own is a folder anywhere, named by its path
(or by the path of its ``params.yaml``). Designs are read from the vehicle's own folder
only: nothing falls back to another vehicle's.
"""

from __future__ import annotations

from pathlib import Path

VEHICLES_DIR = Path(__file__).parent / "vehicles"
"""One folder per shipped vehicle."""
PARAMS_FILE = "params.yaml"
DESIGNS_DIR = "designs"


def available_sets() -> list[str]:
    """Names of the shipped vehicles."""
    return sorted(p.parent.name for p in VEHICLES_DIR.glob(f"*/{PARAMS_FILE}"))


def is_path(name_or_path: str | Path) -> bool:
    """True when a vehicle is named by a path (a folder or a .yaml file) rather than a shipped name."""
    text = str(name_or_path)
    return "/" in text or text.endswith((".yaml", ".yml")) or text.startswith(".")


def params_file(name_or_path: str | Path) -> Path:
    """The ``params.yaml`` of a shipped vehicle's name, a vehicle folder or a parameter file's path."""
    if not is_path(name_or_path):
        path = VEHICLES_DIR / str(name_or_path) / PARAMS_FILE
        if not path.is_file():
            raise ValueError(f"unknown vehicle '{name_or_path}'; shipped: {', '.join(available_sets())} "
                             "(or give the path of a vehicle folder)")
        return path
    path = Path(name_or_path)
    if path.is_dir():
        path = path / PARAMS_FILE
        if not path.is_file():
            raise ValueError(f"vehicle folder {path.parent} has no {PARAMS_FILE}")
        return path
    if not path.is_file():
        raise ValueError(f"vehicle not found: {path}")
    return path


def vehicle_folder(name_or_path: str | Path) -> Path:
    """The folder of a vehicle (the one its ``params.yaml`` is in)."""
    return params_file(name_or_path).parent


def designs_dir(folder: Path) -> Path:
    """Where a vehicle's designs live."""
    return Path(folder) / DESIGNS_DIR
