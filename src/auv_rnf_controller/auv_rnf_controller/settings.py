"""The scenario section the controller owns, ``controller``: one schema per kind.

* ``none``: nothing but the kind.
* ``pid-table3``: ``gains``, a full set (with ``kp``) replacing the paper's Table 3 gains.
* ``pid-tuned``, ``pid-tuned-ff``: ``gains.<loop>`` (loop: rudder, yaw, pitch, depth,
  depth_outer), each merged over the tuned gains, or replacing them when it has ``kp``.
* ``lqi``: ``weights`` of the cost.
* ``oracle``: ``horizon``, ``moves``, ``disturbance_tau``, ``weights`` of the cost and the
  QP ``solver``'s limits (docs/oracle.md); a key left out takes the channel's default.
* ``rnf``: every RnfConfig setting (docs/rnf.md), ``weights`` (a .npz network) and
  ``outer`` (the depth cascade's outer PID gains).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from auv_graph.schema import ConfigError, Field, Section, choice, integer, nested, number, table
from auv_rnf_controller.lqi import LqiWeights
from auv_rnf_controller.oracle import MAX_HORIZON, OracleSettings
from auv_rnf_controller.pid import PID_GAINS
from auv_rnf_controller.rnf import RNF_SETTINGS

KINDS = ("none", "pid-table3", "pid-tuned", "pid-tuned-ff", "lqi", "oracle", "rnf")
GAIN_LOOPS = ("rudder", "yaw", "pitch", "depth", "depth_outer")
"""The loops a pid-tuned controller's ``gains`` may name (depth_outer: the cascade's outer PID)."""

_KIND = choice(None, KINDS, "controller kind")
LQI_WEIGHTS = Section({f.name: number(f.default, "cost weight", lo=0.0) for f in fields(LqiWeights)},
                      "LQI cost weights")
_ORACLE_DEFAULT = OracleSettings()
ORACLE_WEIGHTS = Section({
    "q_output": number(_ORACLE_DEFAULT.q_output, "output error weight", "1/unit²", lo=0.0, lo_open=True),
    "r_input": number(_ORACLE_DEFAULT.r_input, "fin command weight (default per channel)", "1/rad²", lo=0.0),
    "r_move": number(_ORACLE_DEFAULT.r_move, "fin command change weight (default per channel)", "1/rad²",
                     lo=0.0),
    "q_terminal": number(_ORACLE_DEFAULT.q_terminal, "factor on the DARE cost beyond the horizon (0: none)",
                         lo=0.0),
}, "MPC oracle cost weights")
ORACLE_SOLVER = Section({
    "max_iter": integer(_ORACLE_DEFAULT.max_iter, "OSQP iterations per step at most", lo=1, hi=100_000),
    "eps": number(_ORACLE_DEFAULT.eps, "OSQP absolute and relative tolerance", lo=0.0, hi=1.0, lo_open=True),
}, "the QP solver's limits")
ORACLE = Section({
    "kind": _KIND,
    "horizon": integer(_ORACLE_DEFAULT.horizon, "prediction horizon (the preview it needs)", "control steps",
                       lo=1, hi=MAX_HORIZON),
    "moves": integer(_ORACLE_DEFAULT.moves, "free fin moves over the horizon (move blocking)", lo=1,
                     hi=MAX_HORIZON),
    "disturbance_tau": number(_ORACLE_DEFAULT.disturbance_tau, "low-pass time constant of the disturbance "
                              "estimate", "s", lo=0.0, lo_open=True, hi=1e4),
    "weights": nested(ORACLE_WEIGHTS),
    "solver": nested(ORACLE_SOLVER),
}, "the MPC oracle")
_TUNED = {"kind": _KIND, "gains": table(nested(PID_GAINS), GAIN_LOOPS, "gains per loop over the tuned ones")}
CONTROLLER = {
    "none": Section({"kind": _KIND}),
    "pid-table3": Section({"kind": _KIND, "gains": nested(PID_GAINS, "a full set replacing Table 3's")}),
    "pid-tuned": Section(_TUNED),
    "pid-tuned-ff": Section(_TUNED),
    "lqi": Section({"kind": _KIND, "weights": nested(LQI_WEIGHTS)}),
    "oracle": ORACLE,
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
