"""``bag info``: what ``ros2 bag info`` prints, for a bag directory or a single .mcap file."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from . import losses, reader, reindex
from . import metadata as meta_mod


@dataclass
class BagInfo:
    """A bag's summary: its files and sizes plus its metadata."""

    path: Path
    files: list[tuple[str, int]]
    metadata: meta_mod.BagMetadata

    @property
    def size(self) -> int:
        return sum(size for _name, size in self.files)


def bag_info(path: str | os.PathLike) -> BagInfo:
    """Files, sizes and metadata of a bag (metadata.yaml if present, else the files)."""
    path = Path(path)
    meta = reader.bag_metadata(path)
    files = [(f.name, f.stat().st_size if f.exists() else 0) for f in reader.bag_files(path)]
    return BagInfo(path, files, meta)


def human_size(size: int) -> str:
    """Bytes as ros2 bag info shows them (B, KiB, MiB, GiB)."""
    if size < 1024:
        return f"{size} B"
    value, unit = float(size) / 1024, "KiB"
    for bigger in ("MiB", "GiB"):
        if value < 1024:
            break
        value, unit = value / 1024, bigger
    return f"{value:.1f} {unit}"


def format_time(ns: int) -> str:
    """``May 21 2024 16:59:13.606318898 (1716303553.606318898)``, local time like ros2 bag."""
    sec, nsec = divmod(ns, 1_000_000_000)
    stamp = datetime.fromtimestamp(sec).strftime("%b %d %Y %H:%M:%S")
    return f"{stamp}.{nsec:09d} ({sec}.{nsec:09d})"


def format_info(info: BagInfo) -> str:
    """The text of ``bag info``."""
    meta = info.metadata
    pad = " " * 19
    files = [name for name, _size in info.files] or ["(none)"]
    sec, nsec = divmod(meta.duration, 1_000_000_000)
    lines = [f"Files:             {files[0]}"] + [pad + name for name in files[1:]]
    lines += [
        f"Bag size:          {human_size(info.size)}",
        f"Storage id:        {meta.storage_identifier}",
        f"ROS Distro:        {meta.ros_distro}",
        f"Duration:          {sec}.{nsec:09d}s",
        f"Start:             {format_time(meta.starting_time)}",
        f"End:               {format_time(meta.end_time)}",
        f"Messages:          {meta.message_count}",
    ]
    topics = [
        f"Topic: {t.name} | Type: {t.type} | Count: {t.message_count} | "
        f"Serialization Format: {t.serialization_format}"
        for t in meta.topics
    ] or [""]
    lines.append(f"Topic information: {topics[0]}")
    lines += [pad + text for text in topics[1:]]
    return "\n".join(lines + lost_lines(meta))


def lost_lines(meta: meta_mod.BagMetadata) -> list[str]:
    """What the bag lacks, by its metadata: messages the recorder did not get, and messages
    reindex found in corrupt chunks (nothing when neither lost any)."""
    counted = {t: n for t, n in (losses.recorded_losses(meta) or {}).items() if n}
    try:
        corrupt = json.loads(meta.custom_data.get(reindex.LOST_KEY, "{}"))
    except ValueError:
        corrupt = {}
    lines = []
    if counted:
        lines.append("Lost (recorder):   " + ", ".join(f"{t} {n}" for t, n in sorted(counted.items())))
    if corrupt:
        lines.append("Lost (corrupt):    " + ", ".join(
            f"{t} {entry.get('count') if entry.get('count') is not None else '?'}" for t, entry in sorted(corrupt.items())))
    return lines
