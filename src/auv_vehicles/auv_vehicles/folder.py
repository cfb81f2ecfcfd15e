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
(or by the path of its ``params.yaml``, or by its bare name from the folder it is in), made
with ``auv vehicle new`` (:func:`copy_vehicle`). Designs are read from the vehicle's own
folder only: nothing falls back to another vehicle's.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import yaml

VEHICLES_DIR = Path(__file__).parent / "vehicles"
"""One folder per shipped vehicle."""
PARAMS_FILE = "params.yaml"
DESIGNS_DIR = "designs"


def available_sets() -> list[str]:
    """Names of the shipped vehicles."""
    return sorted(p.parent.name for p in VEHICLES_DIR.glob(f"*/{PARAMS_FILE}"))


def is_path(name_or_path: str | Path) -> bool:
    """True when a vehicle is named by a path (a folder or a .yaml file) rather than a shipped name.

    A bare name that is no shipped vehicle's but a folder here with a ``params.yaml`` (``mysub``,
    as ``auv vehicle new mysub`` makes it) is a path too; a shipped name always means the shipped one.
    """
    text = str(name_or_path)
    if "/" in text or text.endswith((".yaml", ".yml")) or text.startswith("."):
        return True
    return not (VEHICLES_DIR / text / PARAMS_FILE).is_file() and (Path(text) / PARAMS_FILE).is_file()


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


_NAME_LINE = re.compile(r"""^name:[ \t]*(?:"[^"\n]*"|'[^'\n]*'|[^\n#]*?)(?P<comment>[ \t]+#[^\n]*)?[ \t]*$""",
                        re.MULTILINE)


def renamed(text: str, name: str) -> str:
    """A ``params.yaml``'s text with its top-level ``name:`` line set to ``name``.

    Edited as text, not parsed and dumped, so the file's comments, layout and sources stay.
    """
    value = name if yaml.safe_load(f"name: {name}") == {"name": name} else json.dumps(name)
    match = _NAME_LINE.search(text)
    if match is None:
        return f"name: {value}\n{text}"
    return f"{text[:match.start()]}name: {value}{match.group('comment') or ''}{text[match.end():]}"


def copy_vehicle(source: str | Path, dest: str | Path, name: str | None = None, designs: bool = True) -> list[Path]:
    """Copy a vehicle's ``params.yaml`` (and, with ``designs``, its ``designs/``) into the new folder
    ``dest``, named ``name`` or ``dest``'s basename; returns the files written.

    Raises FileExistsError if ``dest`` exists and ValueError if ``source`` is no vehicle.
    """
    src, dest = params_file(source), Path(dest)
    if dest.exists():
        raise FileExistsError(f"{dest} exists; give the path of a new folder")
    text = renamed(src.read_text(), name or dest.resolve().name)
    dest.mkdir(parents=True)
    (dest / PARAMS_FILE).write_text(text)
    written = [dest / PARAMS_FILE]
    if designs and src.name == PARAMS_FILE and designs_dir(src.parent).is_dir():  # a folder's, not a lone YAML's
        shutil.copytree(designs_dir(src.parent), designs_dir(dest))
        written += sorted(p for p in designs_dir(dest).rglob("*") if p.is_file())
    return written
