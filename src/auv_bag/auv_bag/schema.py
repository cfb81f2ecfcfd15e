"""Message definitions for MCAP schemas, built from the installed interface files.

The text is what rosbag2's ``LocalMessageDefinitionSource`` produces: the root ``.msg``
file as installed, then every dependency (depth first, each once, dependencies of a
message in sorted order) after a line of 80 ``=`` and ``MSG: pkg/Type``. Dependencies
are found with rosbag2's own regular expression, so the output matches byte for byte.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path

from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

SEPARATOR = "=" * 80 + "\n"
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_IDL_INCLUDE = re.compile(r"(?:^|\n)#include\s+(?:\"|<)([a-zA-Z0-9_/]+)\.idl(?:\"|>)")
_PRIMITIVES = frozenset({
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string",
})
_NAME = r"[a-zA-Z][a-zA-Z0-9_]*"
_TYPE_2 = re.compile(rf"^({_NAME})/({_NAME})$")
_TYPE_3 = re.compile(rf"^({_NAME})/({_NAME})/({_NAME})$")
_MAX_DEPTH = 50


class DefinitionNotFoundError(LookupError):
    """No installed .msg or .idl file for a type."""


def split_type(type_name: str) -> tuple[str, str, str]:
    """``pkg/Type`` or ``pkg/msg/Type`` as ``(pkg, "msg", Type)``."""
    if match := _TYPE_2.match(type_name):
        return match[1], "msg", match[2]
    if match := _TYPE_3.match(type_name):
        return match[1], match[2], match[3]
    raise ValueError(f"not a ROS interface type name: {type_name!r}")


def full_type_name(type_name: str) -> str:
    """``pkg/msg/Type`` for either spelling."""
    return "/".join(split_type(type_name))


def msg_dependencies(text: str, package: str) -> list[str]:
    """Non-primitive field types of a .msg text, package-qualified, sorted."""
    found = set()
    for match in _FIELD_TYPE.finditer(text):
        name = match[1]
        if name in _PRIMITIVES:
            continue
        found.add(name if "/" in name else f"{package}/{name}")
    return sorted(found)


def idl_dependencies(text: str) -> list[str]:
    """Included .idl files of an .idl text, sorted."""
    return sorted({match[1] for match in _IDL_INCLUDE.finditer(text)})


def interface_file(type_name: str, extension: str) -> Path:
    """The installed ``share/<pkg>/<ns>/<Type><extension>`` file of a type."""
    package, namespace, name = split_type(type_name)
    try:
        share = Path(get_package_share_directory(package))
    except (PackageNotFoundError, ValueError) as err:
        raise DefinitionNotFoundError(type_name) from err
    path = share / namespace / f"{name}{extension}"
    if not path.is_file():
        raise DefinitionNotFoundError(type_name)
    return path


@lru_cache(maxsize=256)
def message_definition(type_name: str) -> tuple[str, str]:
    """``(encoding, text)`` of a type's full definition: ``ros2msg`` or, without .msg, ``ros2idl``."""
    try:
        return "ros2msg", _full_text(type_name, "MSG", ".msg", msg_dependencies)
    except DefinitionNotFoundError:
        text = _full_text(type_name, "IDL", ".idl", lambda text, _pkg: idl_dependencies(text))
        return "ros2idl", f"{SEPARATOR}IDL: {type_name}\n{text}"


def _full_text(
    root: str, tag: str, extension: str, dependencies: Callable[[str, str], list[str]]
) -> str:
    seen: set[str] = set()

    def append(type_name: str, depth: int) -> str:
        if depth <= 0:
            raise RecursionError(f"definition of {root} nests too deeply")
        text = interface_file(type_name, extension).read_text()
        result = text
        for dep in dependencies(text, split_type(type_name)[0]):
            if dep not in seen:
                seen.add(dep)
                result += f"\n{SEPARATOR}{tag}: {dep}\n" + append(dep, depth - 1)
        return result

    return append(root, _MAX_DEPTH)


@lru_cache(maxsize=256)
def type_hash(type_name: str) -> str:
    """The RIHS01 type hash from the installed ``.json`` type description, or ``""``."""
    full = full_type_name(type_name)
    try:
        path = interface_file(full, ".json")
    except DefinitionNotFoundError:
        return ""
    for entry in json.loads(path.read_text()).get("type_hashes", []):
        if entry.get("type_name") == full:
            return str(entry.get("hash_string", ""))
    return ""
