"""The Foxglove layout of the graph's topics: what an engineer watches live, and on a bag.

Plots of reference against response per channel (the measured and, from the simulator,
the true response), the fins (commanded and measured) with their limits, the RNF's
prediction error, and the controller's status. Every panel reads the topics of the contract
(:func:`auv_bag.view.graph_topics`) with their receive time, which is a bag's log time,
so the same layout works on the viewer's live connection and on a recorded MCAP bag.

The file is in the format Foxglove exports and imports ("Import from file…": ``configById``
of the panels, their mosaic ``layout``); ``auv view --write-layout`` writes one for another
namespace or vehicle. Angles are plotted in degrees (FoxQL ``@degrees``). A limit line is
the command's unused ``z`` (0 by the contract) times 0 plus the limit, so it spans the
command's time.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from auv_graph import contract

from .view import DEFAULT_NAMESPACE, topic_in

_TRUE_INDEX = {name: i for i, name in enumerate(contract.TRUE_STATE_NAMES)}
_RESPONSE = {  # channel: (response topic, field, true-state entry, in degrees)
    "yaw": (contract.ATTITUDE, "vector.z", "psi", True),
    "pitch": (contract.ATTITUDE, "vector.y", "theta", True),
    "depth": (contract.DEPTH, "point.z", "z", False),
    "rudder": (contract.FINS, "vector.x", "rudder", True),
}


def series(path: str, label: str, **style: Any) -> dict[str, Any]:
    """One Plot series on the receive time (a bag's log time)."""
    return {"value": path, "enabled": True, "timestampMethod": "receiveTime", "label": label, **style}


def plot(title: str, paths: Sequence[dict[str, Any]], y_label: str) -> dict[str, Any]:
    return {"paths": list(paths), "minYValue": "", "maxYValue": "", "showXAxisLabels": True,
            "showYAxisLabels": True, "showLegend": True, "legendDisplay": "floating",
            "showPlotValuesInLegend": True, "isSynced": True, "xAxisVal": "timestamp",
            "yAxisLabel": y_label, "sidebarDimension": 240, "foxglovePanelTitle": title}


def channel_plot(namespace: str, channel: str) -> dict[str, Any]:
    """Reference, measured and true response of one channel."""
    topic, field, true_name, degrees = _RESPONSE[channel]
    unit = ".@degrees" if degrees else ""
    true = f"{topic_in(namespace, contract.TRUE_STATE)}.position[{_TRUE_INDEX[true_name]}]{unit}"
    return plot(f"{channel}: reference vs response", [
        series(f"{topic_in(namespace, contract.reference_topic(channel))}.point.x{unit}", "reference"),
        series(f"{topic_in(namespace, topic)}.{field}{unit}", "measured"),
        series(true, "true (simulator)", lineStyle="dashed"),
    ], "deg" if degrees else "m (down +)")


def fins_plot(namespace: str, limit_deg: float) -> dict[str, Any]:
    """Commanded and measured rudder and stern planes, and the ±limit lines."""
    cmd, fins = topic_in(namespace, contract.COMMAND), topic_in(namespace, contract.FINS)
    limit = [series(f"{cmd}.vector.z.@mul(0).@add({sign * limit_deg:g})", f"{sign * limit_deg:+g}° limit",
                    color="#ff0000", lineStyle="dashed") for sign in (1, -1)]
    return plot("fins [deg]: command, measured, limits", [
        series(f"{cmd}.vector.x.@degrees", "rudder command"),
        series(f"{fins}.vector.x.@degrees", "rudder measured"),
        series(f"{cmd}.vector.y.@degrees", "stern command"),
        series(f"{fins}.vector.y.@degrees", "stern measured"),
        *limit,
    ], "deg")


def status_value(namespace: str, key: str) -> str:
    """A controller/status value by key (numbers are text there; Plot reads them as numbers)."""
    return f'{topic_in(namespace, contract.STATUS)}.status[0].values[:]{{key=="{key}"}}.value'


def prediction_plot(namespace: str) -> dict[str, Any]:
    """The RNF's d-step prediction error: ``nn_pred_err``, or ``<channel>.nn_pred_err`` in vehicle mode."""
    keys = ("nn_pred_err", *(f"{c}.nn_pred_err" for c in contract.CHANNELS))
    return plot("RNF network prediction error", [series(status_value(namespace, k), k) for k in keys],
                "channel units (rad or m)")


def panels(namespace: str, limit_deg: float) -> dict[str, dict[str, Any]]:
    """``configById``: every panel by its id."""
    status = topic_in(namespace, contract.STATUS)
    out = {f"Plot!{c}": channel_plot(namespace, c) for c in ("yaw", "pitch", "depth", "rudder")}
    out["Plot!fins"] = fins_plot(namespace, limit_deg)
    out["Plot!prediction"] = prediction_plot(namespace)
    out["DiagnosticSummary!status"] = {"minLevel": 0, "pinnedIds": [], "hardwareIdFilter": "",
                                       "topicToRender": status, "sortByLevel": False,
                                       "foxglovePanelTitle": "controller status"}
    out["StateTransitions!mode"] = {
        "paths": [{"value": f"{status}.status[0].message", "timestampMethod": "receiveTime", "label": "mode"},
                  {"value": status_value(namespace, "state"), "timestampMethod": "receiveTime", "label": "state"}],
        "isSynced": True, "foxglovePanelTitle": "controller mode and state"}
    out["RawMessages!status"] = {"topicPath": f"{status}.status[0]", "diffTopicPath": "", "diffMethod": "custom",
                                 "diffEnabled": False, "showFullMessageForDiff": False, "expansion": "all",
                                 "foxglovePanelTitle": "controller status values"}
    return out


def split(direction: str, items: Sequence[Any]) -> Any:
    """A mosaic node giving each item an equal share, in ``direction`` (row or column)."""
    if len(items) == 1:
        return items[0]
    return {"first": items[0], "second": split(direction, items[1:]), "direction": direction,
            "splitPercentage": 100.0 / len(items)}


def build_layout(fin_limit_deg: float, namespace: str = DEFAULT_NAMESPACE) -> dict[str, Any]:
    """The layout for a graph in ``namespace`` whose fins are limited to ±``fin_limit_deg``."""
    if not (math.isfinite(fin_limit_deg) and fin_limit_deg > 0):
        raise ValueError(f"fin limit must be a positive number of degrees, got {fin_limit_deg}")
    rows = [["Plot!yaw", "Plot!pitch", "Plot!depth", "Plot!rudder"], ["Plot!fins", "Plot!prediction"],
            ["DiagnosticSummary!status", "StateTransitions!mode", "RawMessages!status"]]
    return {"configById": panels(namespace, fin_limit_deg), "globalVariables": {}, "userNodes": {},
            "playbackConfig": {"speed": 1.0},
            "layout": split("column", [split("row", row) for row in rows])}


def layout_text(layout: dict[str, Any]) -> str:
    return json.dumps(layout, indent=2, ensure_ascii=False) + "\n"


def write_layout(path: Path, fin_limit_deg: float, namespace: str = DEFAULT_NAMESPACE) -> Path:
    path.write_text(layout_text(build_layout(fin_limit_deg, namespace)))
    return path
