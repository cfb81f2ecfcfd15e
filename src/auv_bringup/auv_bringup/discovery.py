"""Where a graph's nodes can be seen: its DDS domain and discovery range, private by default.

ROS 2 Jazzy's defaults are domain 0 and discovery range SUBNET: multicast, every host on
the LAN sees the nodes and can publish to them. A graph started by ``auv launch`` or
``sim.launch.py`` gets instead

- discovery range LOCALHOST (``ROS_AUTOMATIC_DISCOVERY_RANGE``), unless the environment
  sets one or ``--network`` (launch argument ``network:=true``) asks for SUBNET;
- the domain ``--domain-id`` or ``ROS_DOMAIN_ID`` gives, or else one free on this host,
  picked and printed.

A domain is free when no process binds its first participants' unicast discovery ports
(Fast DDS and the RTPS spec: 7400 + 250·domain + 10 + 2·participant). The launcher keeps
participant 0's port bound while the graph runs (its nodes take participant ids 1, 2, …),
so a second launcher started at the same time picks another domain.
"""

from __future__ import annotations

import os
import socket
from collections.abc import Mapping
from dataclasses import dataclass

RANGE_VAR, DOMAIN_VAR = "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID"
RANGES = ("LOCALHOST", "SUBNET", "OFF", "SYSTEM_DEFAULT")
PICK_DOMAINS = range(101, 0, -1)
"""Picked domains, highest first: 1–101 are valid with Linux's default ephemeral port range;
0 is every ROS installation's default."""
MAX_DOMAIN = 232
PROBED_PARTICIPANTS = 8
"""A domain counts as used when any of its first 8 participants' ports is bound."""


LAUNCHER_FLAGS = ("--domain-id", "--network")
LAUNCH_FILE_FLAGS = ("domain_id:=", "network:=true")
"""How the user sets the domain and goes on the network, for the messages."""


class DiscoveryError(ValueError):
    """A domain id or discovery range that cannot be used; the message says which and why."""


def discovery_port(domain: int, participant: int = 0) -> int:
    """The metatraffic unicast port of a participant (RTPS 9.6.1.1, Fast DDS's defaults)."""
    return 7400 + 250 * domain + 10 + 2 * participant


def _bind(port: int) -> socket.socket | None:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.bind(("0.0.0.0", port))
    except OSError:
        sock.close()
        return None
    return sock


def reserve_domain(domain: int) -> socket.socket | None:
    """Participant 0's port of ``domain``, bound, if none of its first participants' ports is taken."""
    lease = _bind(discovery_port(domain))
    if lease is None:
        return None
    for participant in range(1, PROBED_PARTICIPANTS):
        probe = _bind(discovery_port(domain, participant))
        if probe is None:
            lease.close()
            return None
        probe.close()
    return lease


@dataclass
class Discovery:
    """The domain and discovery range of one graph; ``lease`` holds a picked domain."""

    domain_id: int
    discovery_range: str
    domain_from: str
    range_from: str
    lease: socket.socket | None = None

    def env(self) -> dict[str, str]:
        return {DOMAIN_VAR: str(self.domain_id), RANGE_VAR: self.discovery_range}

    def describe(self) -> str:
        return (f"ROS_DOMAIN_ID={self.domain_id} ({self.domain_from}), "
                f"{RANGE_VAR}={self.discovery_range} ({self.range_from})")

    def release(self) -> None:
        if self.lease is not None:
            self.lease.close()
            self.lease = None


def parse_domain(text: str, source: str) -> int:
    try:
        domain = int(text)
    except ValueError:
        raise DiscoveryError(f"{source} must be a whole number in 0..{MAX_DOMAIN}, not {text!r}") from None
    if not 0 <= domain <= MAX_DOMAIN:
        raise DiscoveryError(f"{source} must be in 0..{MAX_DOMAIN}, not {domain}")
    return domain


def pick_domain() -> tuple[int, socket.socket]:
    """The first free domain of PICK_DOMAINS and the socket that holds it."""
    for domain in PICK_DOMAINS:
        lease = reserve_domain(domain)
        if lease is not None:
            return domain, lease
    raise DiscoveryError(f"no free ROS domain in {PICK_DOMAINS.stop + 1}..{PICK_DOMAINS.start} on this host; "
                         "give --domain-id")


def _range(network: bool, environ: Mapping[str, str], flag: str) -> tuple[str, str]:
    if network:
        return "SUBNET", flag
    given = environ.get(RANGE_VAR, "")
    if not given:
        return "LOCALHOST", f"private: {flag} to go on the network"
    if given.upper() not in RANGES:
        raise DiscoveryError(f"{RANGE_VAR}={given!r} is not one of {', '.join(RANGES)}")
    return given.upper(), f"from {RANGE_VAR}"


def resolve(domain_id: int | None = None, network: bool = False, environ: Mapping[str, str] | None = None,
            flags: tuple[str, str] = LAUNCHER_FLAGS) -> Discovery:
    """The graph's domain (argument, else ROS_DOMAIN_ID, else picked) and range (above);
    ``flags`` name the domain and network options in the messages."""
    environ = os.environ if environ is None else environ
    discovery_range, range_from = _range(network, environ, flags[1])
    if domain_id is not None:
        return Discovery(parse_domain(str(domain_id), flags[0]), discovery_range, flags[0], range_from)
    if environ.get(DOMAIN_VAR, ""):
        domain = parse_domain(environ[DOMAIN_VAR], DOMAIN_VAR)
        return Discovery(domain, discovery_range, f"from {DOMAIN_VAR}", range_from)
    domain, lease = pick_domain()
    return Discovery(domain, discovery_range, f"picked: free on this host; {flags[0]} to choose", range_from,
                     lease)
