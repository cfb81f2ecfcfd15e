"""The scenario section the controller owns, ``controller``: ``kind`` and that kind's own keys.

Each kind declares its keys as a :class:`~auv_graph.schema.Section` in its :class:`~auv_rnf_controller.kinds.Kind`
(docs/controllers.md); this checks a section against the installed kinds.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from auv_graph.schema import ConfigError, Section, choice
from auv_rnf_controller import kinds


def section(name: str) -> Section:
    """The whole ``controller`` section's schema of kind ``name``: its ``kind`` and its own keys."""
    k = kinds.kind(name)
    return Section({"kind": choice(None, kinds.names(), "controller kind")} | k.schema.fields, k.schema.doc)


def check_controller(value: Any, path: str = "controller", header: Mapping[str, Any] | None = None) -> dict:
    """The section checked against its kind's schema (ConfigError names the bad key's path)."""
    if not isinstance(value, Mapping):
        raise ConfigError(f"{path}: must be a mapping with a 'kind', got {value!r}")
    name = choice(None, kinds.names(), "controller kind").check(value.get("kind"), f"{path}.kind")
    return section(name).check(value, path)


SECTIONS = {"controller": check_controller}
"""What the controller node checks of a scenario besides the header."""
