"""The kind ``oracle``: constrained MPC on the true plant, the best-achievable reference
(:mod:`auv_rnf_controller.oracle`, docs/oracle.md).

Its ``controller`` section: ``horizon``, ``moves``, ``disturbance_tau``, ``weights`` of the cost
and the QP ``solver``'s limits; a key left out takes the channel's default.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

from auv_graph.schema import Section, integer, nested, number
from auv_rnf_controller.kinds import Kind
from auv_rnf_controller.oracle import DEFAULT_HORIZON, DEFAULT_SETTINGS, MAX_HORIZON, Oracle, OracleSettings
from auv_vehicles.params import VehicleParams

_DEFAULT = OracleSettings()
ORACLE_WEIGHTS = Section({
    "q_output": number(_DEFAULT.q_output, "output error weight", "1/unit²", lo=0.0, lo_open=True),
    "r_input": number(_DEFAULT.r_input, "fin command weight (default per channel)", "1/rad²", lo=0.0),
    "r_move": number(_DEFAULT.r_move, "fin command change weight (default per channel)", "1/rad²", lo=0.0),
    "q_terminal": number(_DEFAULT.q_terminal, "factor on the DARE cost beyond the horizon (0: none)", lo=0.0),
}, "MPC oracle cost weights")
ORACLE_SOLVER = Section({
    "max_iter": integer(_DEFAULT.max_iter, "OSQP iterations per step at most", lo=1, hi=100_000),
    "eps": number(_DEFAULT.eps, "OSQP absolute and relative tolerance", lo=0.0, hi=1.0, lo_open=True),
}, "the QP solver's limits")
ORACLE = Section({
    "horizon": integer(_DEFAULT.horizon, "prediction horizon (the preview it needs)", "control steps",
                       lo=1, hi=MAX_HORIZON),
    "moves": integer(_DEFAULT.moves, "free fin moves over the horizon (move blocking)", lo=1, hi=MAX_HORIZON),
    "disturbance_tau": number(_DEFAULT.disturbance_tau, "low-pass time constant of the disturbance estimate", "s",
                              lo=0.0, lo_open=True, hi=1e4),
    "weights": nested(ORACLE_WEIGHTS),
    "solver": nested(ORACLE_SOLVER),
}, "the MPC oracle")


def oracle_settings(spec: dict, channel: str, schema: Section = ORACLE) -> OracleSettings:
    """The channel's defaults with the section's keys (of ``schema``: the oracle's, or a section that
    holds its keys among others) over them."""
    given = schema.check({k: v for k, v in spec.items() if k != "kind"}, "controller")
    flat = {k: v for k, v in given.items() if k in ORACLE.fields and k not in ("weights", "solver")}
    flat |= given.get("weights", {}) | given.get("solver", {})
    return replace(DEFAULT_SETTINGS[channel], **flat)


def _build(spec: dict, channel: str, params: VehicleParams, design: VehicleParams, dt: float,
           plant_dt: float) -> Oracle:
    """The channel's defaults with the section's keys over them, on the true plant ``params``."""
    return Oracle(channel, params, dt, oracle_settings(spec, channel), plant_dt=plant_dt or 0.01)


def preview(spec: Mapping) -> int:
    """The section's horizon (the oracle plans over it), else the default; a horizon that is not a
    whole number is left to the section's check to reject."""
    horizon = spec.get("horizon", DEFAULT_HORIZON)
    return horizon if isinstance(horizon, int) and not isinstance(horizon, bool) and horizon > 0 else DEFAULT_HORIZON


KIND = Kind("oracle", "MPC oracle (best achievable)", _build, ORACLE, parts=("true_state",), preview=preview,
            order=5, role="bound", suite=True, per_vehicle=True, cost=1.7,
            live_note="the MPC is solved at start from the scenario's weights")
