"""QoS profiles as rosbag2 Jazzy stores them (``offered_qos_profiles``).

A profile here is a plain dict with rosbag2's keys and metadata-version-9 policy names
(``keep_last``, ``reliable``, ...), so the core stays free of rclpy; the node modules
convert to and from ``rclpy.qos.QoSProfile``. ``profiles_yaml`` gives the exact text
rosbag2 writes into the MCAP channel metadata (yaml-cpp ``YAML::Dump`` of the list);
metadata.yaml carries the same list as structured YAML.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import yaml

from . import yamltext

QosProfile = dict[str, Any]

INFINITE = {"sec": 9223372036, "nsec": 854775807}
"""RMW_DURATION_INFINITE, as rmw reports and rosbag2 writes it."""

ZERO = {"sec": 0, "nsec": 0}

HISTORY = ("system_default", "keep_last", "keep_all", "unknown")
RELIABILITY = ("system_default", "reliable", "best_effort", "unknown", "best_available")
DURABILITY = ("system_default", "transient_local", "volatile", "unknown", "best_available")
LIVELINESS = ("system_default", "automatic", "manual_by_node", "manual_by_topic", "unknown",
              "best_available")

_POLICIES = {
    "history": HISTORY,
    "reliability": RELIABILITY,
    "durability": DURABILITY,
    "liveliness": LIVELINESS,
}
DURATIONS = ("deadline", "lifespan", "liveliness_lease_duration")
# Durations Foxy-era RMWs reported for "infinite"; rosbag2 maps them to RMW_DURATION_INFINITE.
_FOXY_INFINITE = ({"sec": 2147483647, "nsec": 4294967295}, {"sec": 2147483647, "nsec": 2147483647})
_NS_INFINITE = 2**63 - 1


def make_profile(
    *,
    history: str = "unknown",
    depth: int = 0,
    reliability: str = "reliable",
    durability: str = "volatile",
    deadline: dict | None = None,
    lifespan: dict | None = None,
    liveliness: str = "automatic",
    liveliness_lease_duration: dict | None = None,
    avoid_ros_namespace_conventions: bool = False,
) -> QosProfile:
    """Build a profile with rosbag2's key order; durations default to infinite."""
    return {
        "history": history,
        "depth": int(depth),
        "reliability": reliability,
        "durability": durability,
        "deadline": dict(deadline or INFINITE),
        "lifespan": dict(lifespan or INFINITE),
        "liveliness": liveliness,
        "liveliness_lease_duration": dict(liveliness_lease_duration or INFINITE),
        "avoid_ros_namespace_conventions": bool(avoid_ros_namespace_conventions),
    }


def duration_from_ns(ns: int) -> dict:
    """``{"sec", "nsec"}`` from nanoseconds; ``2**63 - 1`` is infinite."""
    if ns >= _NS_INFINITE:
        return dict(INFINITE)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def duration_to_ns(duration: dict) -> int:
    """Nanoseconds from ``{"sec", "nsec"}``, saturating at ``2**63 - 1`` (infinite)."""
    return min(int(duration["sec"]) * 1_000_000_000 + int(duration["nsec"]), _NS_INFINITE)


def profiles_yaml(profiles: Sequence[QosProfile]) -> str:
    """The ``offered_qos_profiles`` text rosbag2 Jazzy writes in MCAP channel metadata."""
    return yamltext.dump([normalize(p) for p in profiles])


def parse_profiles(value: str | Sequence[Any] | None) -> list[QosProfile]:
    """Profiles from metadata.yaml (a list, v9) or channel metadata / v4-v8 metadata (text).

    Integer policy values (metadata version 8 and older) become version-9 names.
    """
    if not value:
        return []
    if isinstance(value, str):
        value = yaml.safe_load(value) or []
    return [normalize(p) for p in value]


def normalize(profile: dict) -> QosProfile:
    """A complete profile with names for policies and Foxy infinities mapped to infinite."""
    out = make_profile()
    for key in out:
        if key in profile:
            out[key] = profile[key]
    for key, names in _POLICIES.items():
        out[key] = _policy_name(out[key], names)
    for key in DURATIONS:
        out[key] = _duration(out[key])
    out["depth"] = int(out["depth"])
    out["avoid_ros_namespace_conventions"] = bool(out["avoid_ros_namespace_conventions"])
    return out


def _policy_name(value: Any, names: tuple[str, ...]) -> str:
    if isinstance(value, int) and not isinstance(value, bool):
        return names[value] if 0 <= value < len(names) else "unknown"
    text = str(value).lower()
    return text if text in names else "unknown"


def _duration(value: dict) -> dict:
    duration = {"sec": int(value["sec"]), "nsec": int(value["nsec"])}
    if duration in _FOXY_INFINITE or duration_to_ns(duration) >= _NS_INFINITE:
        return dict(INFINITE)
    return duration


def adapt_request_to_offers(offers: Sequence[QosProfile], depth: int = 10000) -> QosProfile:
    """The subscription profile that connects to every offer (rosbag2's rule).

    Reliable only if every publisher is reliable, transient-local only if every publisher
    is; history keep-last ``depth`` (history does not affect compatibility, and a deep
    queue is what lets a Python recorder absorb bursts without loss).
    """
    reliable = bool(offers) and all(p["reliability"] == "reliable" for p in offers)
    latched = bool(offers) and all(p["durability"] == "transient_local" for p in offers)
    return make_profile(
        history="keep_last",
        depth=depth,
        reliability="reliable" if reliable or not offers else "best_effort",
        durability="transient_local" if latched else "volatile",
        deadline=ZERO,
        lifespan=ZERO,
        liveliness="system_default",
        liveliness_lease_duration=ZERO,
    )


def adapt_offer_to_recorded(recorded: Sequence[QosProfile], depth: int = 1000) -> QosProfile:
    """The publisher profile for playback (rosbag2's rule).

    The recorded offer when all recorded publishers agree on the policies that affect
    compatibility, with keep-last history; the default reliable volatile profile otherwise.
    """
    if not recorded or not _all_compatible_same(recorded):
        return make_profile(history="keep_last", depth=depth, deadline=ZERO, lifespan=ZERO,
                            liveliness="system_default", liveliness_lease_duration=ZERO)
    offer = dict(recorded[0])
    offer["history"] = "keep_last"
    offer["depth"] = max(int(offer["depth"]), depth)
    return offer


def _all_compatible_same(profiles: Sequence[QosProfile]) -> bool:
    keys = ("reliability", "durability", "deadline", "liveliness", "liveliness_lease_duration")
    first = {k: profiles[0][k] for k in keys}
    return all({k: p[k] for k in keys} == first for p in profiles[1:])
