"""The scenario section the controller owns, ``controller``: one schema per kind.

* ``none``: nothing but the kind.
* ``pid-table3``: ``gains``, a full set (with ``kp``) replacing the paper's Table 3 gains.
* ``pid-tuned``, ``pid-tuned-ff``: ``gains.<loop>`` (loop: rudder, yaw, pitch, depth,
  depth_outer), each merged over the tuned gains, or replacing them when it has ``kp``.
* ``lqi``: ``weights`` of the cost.
* ``rnf``: every RnfConfig setting (docs/rnf.md), ``weights`` (a .npz network) and
  ``outer`` (the depth cascade's outer PID gains).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from auv_graph.schema import ConfigError, Field, Section, choice, nested, number, table
from auv_rnf_controller.lqi import LqiWeights
from auv_rnf_controller.pid import PID_GAINS
from auv_rnf_controller.rnf import RNF_SETTINGS

KINDS = ("none", "pid-table3", "pid-tuned", "pid-tuned-ff", "lqi", "rnf")
GAIN_LOOPS = ("rudder", "yaw", "pitch", "depth", "depth_outer")
"""The loops a pid-tuned controller's ``gains`` may name (depth_outer: the cascade's outer PID)."""

_KIND = choice(None, KINDS, "controller kind")
LQI_WEIGHTS = Section({f.name: number(f.default, "cost weight", lo=0.0) for f in fields(LqiWeights)},
                      "LQI cost weights")
_TUNED = {"kind": _KIND, "gains": table(nested(PID_GAINS), GAIN_LOOPS, "gains per loop over the tuned ones")}
CONTROLLER = {
    "none": Section({"kind": _KIND}),
    "pid-table3": Section({"kind": _KIND, "gains": nested(PID_GAINS, "a full set replacing Table 3's")}),
    "pid-tuned": Section(_TUNED),
    "pid-tuned-ff": Section(_TUNED),
    "lqi": Section({"kind": _KIND, "weights": nested(LQI_WEIGHTS)}),
    "rnf": Section({"kind": _KIND, "weights": Field("path", None, "pre-trained network (.npz)"),
                    "outer": nested(PID_GAINS, "the depth cascade's outer PID"), **RNF_SETTINGS.fields}),
}
"""The ``controller`` section's schema per kind."""


def check_controller(value: Any, path: str = "controller", header: Mapping[str, Any] | None = None) -> dict:
    """The section checked against its kind's schema (ConfigError names the bad key's path)."""
    if not isinstance(value, Mapping):
        raise ConfigError(f"{path}: must be a mapping with a 'kind', got {value!r}")
    kind = _KIND.check(value.get("kind"), f"{path}.kind")
    return CONTROLLER[kind].check(value, path)


SECTIONS = {"controller": check_controller}
"""What the controller node checks of a scenario besides the header."""
