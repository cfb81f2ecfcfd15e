"""Which topics a recorder records: a list, a regular expression, or all of them."""

from __future__ import annotations

import re
from dataclasses import dataclass, field


def absolute(name: str) -> str:
    """Topic names on the command line are taken relative to the root namespace."""
    return name if name.startswith("/") else "/" + name


def is_hidden(name: str) -> bool:
    """ROS hides topics that have a name component starting with ``_``."""
    return any(part.startswith("_") for part in name.split("/"))


def _compile(option: str, pattern: str | None) -> re.Pattern | None:
    """A command-line regular expression; ValueError naming the option if it does not compile."""
    if not pattern:
        return None
    try:
        return re.compile(pattern)
    except re.error as err:
        raise ValueError(f"{option} {pattern!r} is not a regular expression: {err}") from None


@dataclass
class TopicSelection:
    """Listed topics are always recorded; ``regex`` and ``all`` add discovered ones."""

    topics: list[str] = field(default_factory=list)
    regex: str | None = None
    all: bool = False
    exclude: str | None = None
    include_hidden: bool = False

    def __post_init__(self) -> None:
        self.topics = [absolute(t) for t in self.topics]
        self._regex = _compile("--regex", self.regex)
        self._exclude = _compile("--exclude", self.exclude)
        if not (self.topics or self._regex or self.all):
            raise ValueError("nothing to record: give --topics, --regex or --all")

    def wants(self, name: str) -> bool:
        """Whether a discovered topic is to be recorded."""
        if name in self.topics:
            return True
        if self._exclude and self._exclude.search(name):
            return False
        if is_hidden(name) and not self.include_hidden:
            return False
        return self.all or bool(self._regex and self._regex.search(name))
