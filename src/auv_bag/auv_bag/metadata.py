"""``metadata.yaml`` of a rosbag2 bag directory, version 9 (Jazzy).

Written with the same layout yaml-cpp gives rosbag2 (``rosbag2_bagfile_information``,
structured ``offered_qos_profiles``); read back from versions 4 to 9.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from . import qos as qos_mod
from . import yamltext

VERSION = 9
FILENAME = "metadata.yaml"


@dataclass
class TopicInfo:
    """One topic of a bag: what rosbag2 calls ``topic_metadata`` plus its message count."""

    name: str
    type: str
    serialization_format: str = "cdr"
    offered_qos_profiles: list[dict] = field(default_factory=list)
    type_description_hash: str = ""
    message_count: int = 0


@dataclass
class FileInfo:
    """One storage file of a bag."""

    path: str
    starting_time: int = 0
    duration: int = 0
    message_count: int = 0


@dataclass
class BagMetadata:
    """The ``rosbag2_bagfile_information`` mapping; times in nanoseconds."""

    topics: list[TopicInfo] = field(default_factory=list)
    files: list[FileInfo] = field(default_factory=list)
    starting_time: int = 0
    duration: int = 0
    message_count: int = 0
    version: int = VERSION
    storage_identifier: str = "mcap"
    compression_format: str = ""
    compression_mode: str = ""
    custom_data: dict[str, str] = field(default_factory=dict)
    ros_distro: str = "jazzy"

    @property
    def relative_file_paths(self) -> list[str]:
        return [f.path for f in self.files]

    @property
    def end_time(self) -> int:
        return self.starting_time + self.duration


def summarize_files(files: list[FileInfo]) -> tuple[int, int, int]:
    """``(starting_time, duration, message_count)`` over files that hold messages."""
    used = [f for f in files if f.message_count]
    if not used:
        return 0, 0, 0
    start = min(f.starting_time for f in used)
    end = max(f.starting_time + f.duration for f in used)
    return start, end - start, sum(f.message_count for f in used)


def to_dict(meta: BagMetadata) -> dict[str, Any]:
    """The document as rosbag2 writes it, keys in rosbag2's order."""
    info = {
        "version": meta.version,
        "storage_identifier": meta.storage_identifier,
        "duration": {"nanoseconds": meta.duration},
        "starting_time": {"nanoseconds_since_epoch": meta.starting_time},
        "message_count": meta.message_count,
        "topics_with_message_count": [_topic_dict(t) for t in meta.topics],
        "compression_format": meta.compression_format,
        "compression_mode": meta.compression_mode,
        "relative_file_paths": meta.relative_file_paths,
        "files": [_file_dict(f) for f in meta.files],
        "custom_data": dict(meta.custom_data) or None,
        "ros_distro": meta.ros_distro,
    }
    return {"rosbag2_bagfile_information": info}


def _topic_dict(topic: TopicInfo) -> dict[str, Any]:
    return {
        "topic_metadata": {
            "name": topic.name,
            "type": topic.type,
            "serialization_format": topic.serialization_format,
            "offered_qos_profiles": [qos_mod.normalize(p) for p in topic.offered_qos_profiles],
            "type_description_hash": topic.type_description_hash,
        },
        "message_count": topic.message_count,
    }


def _file_dict(info: FileInfo) -> dict[str, Any]:
    return {
        "path": info.path,
        "starting_time": {"nanoseconds_since_epoch": info.starting_time},
        "duration": {"nanoseconds": info.duration},
        "message_count": info.message_count,
    }


def dumps(meta: BagMetadata) -> str:
    """metadata.yaml text."""
    return yamltext.dump(to_dict(meta)) + "\n"


def loads(text: str) -> BagMetadata:
    """Parse metadata.yaml text of version 4 to 9; ValueError if it is not one."""
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ValueError(f"metadata.yaml is not valid YAML: {err}") from err
    if not isinstance(doc, dict) or "rosbag2_bagfile_information" not in doc:
        raise ValueError("not a rosbag2 metadata.yaml: no rosbag2_bagfile_information")
    try:
        return _load_info(doc["rosbag2_bagfile_information"])
    except (KeyError, TypeError) as err:
        raise ValueError(f"metadata.yaml lacks or mistypes {err}") from err


def _load_info(info: dict) -> BagMetadata:
    version = int(info.get("version", 0))
    if version < 4:
        raise ValueError(f"metadata version {version} is too old (need 4 or newer)")
    files = [_load_file(f) for f in info.get("files") or []]
    if not files:
        files = [FileInfo(path=p) for p in info.get("relative_file_paths") or []]
    return BagMetadata(
        topics=[_load_topic(t) for t in info.get("topics_with_message_count") or []],
        files=files,
        starting_time=int(info["starting_time"]["nanoseconds_since_epoch"]),
        duration=int(info["duration"]["nanoseconds"]),
        message_count=int(info["message_count"]),
        version=version,
        storage_identifier=str(info.get("storage_identifier", "")),
        compression_format=str(info.get("compression_format") or ""),
        compression_mode=str(info.get("compression_mode") or ""),
        custom_data={str(k): str(v) for k, v in (info.get("custom_data") or {}).items()},
        ros_distro=str(info.get("ros_distro") or ""),
    )


def _load_topic(entry: dict) -> TopicInfo:
    meta = entry["topic_metadata"]
    return TopicInfo(
        name=str(meta["name"]),
        type=str(meta["type"]),
        serialization_format=str(meta.get("serialization_format", "cdr")),
        offered_qos_profiles=qos_mod.parse_profiles(meta.get("offered_qos_profiles")),
        type_description_hash=str(meta.get("type_description_hash") or ""),
        message_count=int(entry.get("message_count", 0)),
    )


def _load_file(entry: dict) -> FileInfo:
    return FileInfo(
        path=str(entry["path"]),
        starting_time=int(entry["starting_time"]["nanoseconds_since_epoch"]),
        duration=int(entry["duration"]["nanoseconds"]),
        message_count=int(entry["message_count"]),
    )


def write(bag_dir: str | os.PathLike, meta: BagMetadata) -> Path:
    """Write ``bag_dir/metadata.yaml`` atomically (a torn file would hide a good bag)."""
    path = Path(bag_dir) / FILENAME
    tmp = path.with_name(FILENAME + ".tmp")
    try:
        tmp.write_text(dumps(meta))
        os.replace(tmp, path)
    except OSError:
        tmp.unlink(missing_ok=True)
        raise
    return path


def read(bag_dir: str | os.PathLike) -> BagMetadata:
    """Read ``bag_dir/metadata.yaml``."""
    return loads((Path(bag_dir) / FILENAME).read_text())
