"""Who steers: the one publisher of ``cmd/fins`` whose commands a plant or driver applies.

On a network where anyone can publish, a second publisher on the command topic would
otherwise share the fins with the controller. The owner is the publisher of the expected
controller node (its fully qualified name, e.g. ``/auv/controller``), locked by its DDS
endpoint GID when the graph first lists exactly one such publisher; every sample from any
other GID is rejected and counted. The lock is released only when that publisher leaves
the graph (a restarted controller is locked again). Two publishers under the expected
name lock neither: a name is no proof of identity, so both are refused until one goes. A
sample from a GID the graph does not list (by node name) yet is refused too, but counted as
``unverified_commands``, not foreign: discovery names an endpoint a moment after its first
samples can arrive, and the controller's own first commands must never count as another's.

A node name can be taken by anyone on the network; SROS2 (docs/interfaces.md, "Who may
steer") is what makes it a proof. This class keeps the rule as plain code over the graph's
(node name, GID) pairs, so it is tested without ROS.
"""

from __future__ import annotations

from collections.abc import Iterable


class CommandOwner:
    """The expected controller's publisher, by GID; everyone else's commands are refused."""

    def __init__(self, expected_node: str) -> None:
        self.expected = expected_node
        self.gid: bytes | None = None
        self.others: set[bytes] = set()
        self.foreign_commands = 0
        self.unverified_commands = 0
        self.events: list[str] = []

    def knows(self, gid: bytes) -> bool:
        return gid == self.gid or gid in self.others

    def update(self, publishers: Iterable[tuple[str, bytes]]) -> None:
        """The graph's publishers of the command topic now: (fully qualified node name, GID)."""
        pubs = list(publishers)
        gids = {g for _, g in pubs}
        if self.gid is not None and self.gid not in gids:
            self.events.append(f"the controller's publisher ({self.expected}) left the graph")
            self.gid = None
        if self.gid is None:
            mine = [g for node, g in pubs if node == self.expected]
            if len(mine) == 1:
                self.gid = mine[0]
                self.events.append(f"commands from {self.expected} (GID {mine[0].hex()}) steer the fins")
            elif mine:
                self.events.append(f"{len(mine)} publishers on the command topic call themselves "
                                   f"{self.expected}: none steers until only one is left")
        for node, g in pubs:
            if g != self.gid and g not in self.others:
                self.others.add(g)
                self.events.append(f"another publisher on the command topic: {node} (GID {g.hex()}); "
                                   "its commands are rejected")

    def accepts(self, gid: bytes) -> bool:
        """True for the owner's sample; another known publisher's is counted as a foreign command, one
        from a GID the graph has not named yet as unverified (refused either way)."""
        if self.gid is not None and gid == self.gid:
            return True
        if gid in self.others:
            self.foreign_commands += 1
        else:
            self.unverified_commands += 1
        return False

    @property
    def present(self) -> bool:
        """The expected controller publishes (a lockstep plant waits for it before it starts)."""
        return self.gid is not None

    def take_events(self) -> list[str]:
        events, self.events = self.events, []
        return events
