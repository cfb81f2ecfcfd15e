"""A small block-style YAML emitter that writes what yaml-cpp's ``YAML::Dump`` writes.

rosbag2 serialises metadata and QoS profiles with yaml-cpp; readers compare the
``offered_qos_profiles`` text byte for byte, so PyYAML's flow and quoting choices
(which differ) are not good enough. Only the node kinds rosbag2 uses are handled:
mappings, sequences, strings, integers, floats, booleans and ``None``.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from typing import Any

_PLAIN = re.compile(r"^[A-Za-z_/.][A-Za-z0-9_./\-]*$")
_RESERVED = {"true", "false", "yes", "no", "on", "off", "null", "y", "n", "~"}


def dump(node: Any) -> str:
    """Return ``node`` as block YAML without a trailing newline, as yaml-cpp emits it."""
    if _is_scalar(node) or not node:
        return _scalar(node)
    return "\n".join(_lines(node, 0))


def _is_scalar(node: Any) -> bool:
    return not isinstance(node, Mapping | list | tuple)


def _scalar(value: Any) -> str:
    if value is None:
        return "~"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, Mapping):
        return "{}"
    if isinstance(value, Sequence) and not isinstance(value, str):
        return "[]"
    text = str(value)
    if _PLAIN.match(text) and text.lower() not in _RESERVED:
        return text
    return json.dumps(text)


def _lines(node: Any, indent: int) -> list[str]:
    if isinstance(node, Mapping):
        return _map_lines(node, indent)
    return _seq_lines(node, indent)


def _map_lines(node: Mapping, indent: int) -> list[str]:
    pad = " " * indent
    out: list[str] = []
    for key, value in node.items():
        if _is_scalar(value) or not value:
            out.append(f"{pad}{key}: {_scalar(value)}")
        else:
            out.append(f"{pad}{key}:")
            out.extend(_lines(value, indent + 2))
    return out


def _seq_lines(node: Sequence, indent: int) -> list[str]:
    pad = " " * indent
    out: list[str] = []
    for item in node:
        if _is_scalar(item) or not item:
            out.append(f"{pad}- {_scalar(item)}")
            continue
        inner = _lines(item, indent + 2)
        out.append(f"{pad}- {inner[0].lstrip()}")
        out.extend(inner[1:])
    return out
