"""The designs a vehicle's folder holds for its controllers (``<vehicle>/designs/``).

* ``tuned_gains.yaml`` (``auv tune --vehicle V``, on seeds disjoint from the evaluation
  seeds): ``gains.<variant>.<loop>`` for the PIDs (variants ``plain``, ``ff``), the LQI's
  cost weights (``lqi.<channel>``), the RNF's PD and network settings per channel
  (``rnf.<rudder|yaw|pitch>``) and its depth cascade's outer PID (``rnf.depth_outer``),
  with their provenance; ``<variant>.cascade.ff_rate_max`` (variants ``ff``, ``rnf``) the depth
  cascade's feedforward rate limit (:mod:`auv_rnf_controller.cascade`).
* ``rnf_<channel>.npz`` (``auv train --vehicle V``): the RNF's pre-trained network, with its
  provenance in ``rnf_<channel>.yaml``.
* ``rnf_<channel>_rates.npz`` (``auv train --vehicle V --rates``): the network of an RNF that also
  reads the gyro (``rates: true``), kept apart from the shipped one, provenance beside it.

A design the vehicle lacks is an error that names the command that makes it: a scenario
never flies one vehicle with another's gains.
"""

from __future__ import annotations

import math
from pathlib import Path

from auv_graph.schema import Section, number
from auv_rnf_controller import kinds
from auv_rnf_controller.pid import PidGains
from auv_vehicles.folder import VEHICLES_DIR, designs_dir, is_path
from auv_vehicles.params import VehicleParams
from auv_vehicles.yaml_files import read_yaml

GAINS_FILE = "tuned_gains.yaml"


def vehicle_arg(p: VehicleParams) -> str:
    """How the design commands name this vehicle: its shipped name, else its folder."""
    if p.folder is None:
        return p.name
    if p.folder.parent == VEHICLES_DIR:
        return p.folder.name
    text = str(p.folder)
    return text if is_path(text) else f"./{text}"  # a folder here named like a shipped vehicle


def gains_file(p: VehicleParams) -> Path:
    """The tuned gains file of ``p``'s vehicle."""
    if p.folder is None:
        raise ValueError(f"vehicle '{p.name}' was made in code and has no folder, so no designs; "
                         "load it from a vehicle folder")
    return designs_dir(p.folder) / GAINS_FILE


def load_tuned_gains(p: VehicleParams) -> dict:
    """The vehicle's tuned gains document: ``{"gains": {variant: {loop: settings}}, "provenance": ...}``."""
    path = gains_file(p)
    if not path.is_file():
        return {"gains": {}}
    return read_yaml(path)


def _missing(p: VehicleParams, what: str, variant: str, key: str) -> ValueError:
    """The error of a missing ``gains.<variant>.<key>``, with the command of the design that makes it
    (the kinds table's: the RNF's PD per channel comes from ``auv tune`` by loop shaping, only its
    outer depth loop from the search)."""
    found = kinds.maker(variant, key)
    make = "" if found is None else "; make it with `" + found[0].command.format(
        vehicle=vehicle_arg(p), variants=found[0].name, channels=found[1]) + "`"
    return ValueError(f"vehicle '{vehicle_arg(p)}' has no {what} (designs/{GAINS_FILE}: {variant}.{key}){make}")


def design(p: VehicleParams, variant: str, key: str, what: str) -> dict:
    """One design entry of the vehicle (``gains.<variant>.<key>``); an error naming the command if absent."""
    doc = load_tuned_gains(p).get("gains", {}).get(variant, {}).get(key)
    if not isinstance(doc, dict):
        raise _missing(p, what, variant, key)
    return dict(doc)


def has_design(p: VehicleParams, variant: str, key: str) -> bool:
    return isinstance(load_tuned_gains(p).get("gains", {}).get(variant, {}).get(key), dict)


CASCADE = Section({"ff_rate_max": number(math.inf, "the depth cascade's feedforward rate limit", "rad/s", lo=0.0,
                                          lo_open=True)}, "the depth cascade's settings")


def cascade_ff_rate(p: VehicleParams, variant: str) -> float:
    """The depth cascade's feedforward rate limit of a variant (``gains.<variant>.cascade``, made by
    ``auv tune --variants cascade-ff``); none in the designs: no limit (the paper set's designs)."""
    doc = load_tuned_gains(p).get("gains", {}).get(variant, {}).get("cascade")
    if doc is None:
        return math.inf
    return float(CASCADE.check(doc, f"{gains_file(p)}: {variant}.cascade").get("ff_rate_max", math.inf))


def tuned(variant: str, key: str, overrides: dict, p: VehicleParams) -> PidGains:
    """Tuned gains for ``key``; a full set (with kp) in ``controller.gains.<key>`` replaces them."""
    over = overrides.get(key) if isinstance(overrides.get(key), dict) else {}
    if "kp" in over:
        return PidGains.from_dict(dict(over), where=f"controller.gains.{key}")
    gains = design(p, variant, key, f"tuned {variant} PID gains for {key}") | over
    return PidGains.from_dict(gains, where=f"{gains_file(p)}: {variant}.{key}")


def network_file(p: VehicleParams, channel: str, rates: bool = False) -> Path:
    """The RNF network of ``channel`` (rudder, yaw or pitch) in the vehicle's folder (``rates``: the
    one that reads the gyro, ``rnf_<channel>_rates.npz``)."""
    return gains_file(p).parent / f"rnf_{channel}{'_rates' if rates else ''}.npz"


def missing_network(p: VehicleParams, channel: str, rates: bool = False) -> ValueError:
    what = "pre-trained RNF network that reads the gyro (rates: true)" if rates else "pre-trained RNF network"
    return ValueError(f"vehicle '{vehicle_arg(p)}' has no {what} for {channel} "
                      f"({network_file(p, channel, rates)}); make it with `auv train --vehicle {vehicle_arg(p)} "
                      f"--channels {channel}{' --rates' if rates else ''}`")
