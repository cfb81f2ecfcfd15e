"""A WebSocket front for the Foxglove SDK's server that accepts both names of its protocol.

The Foxglove SDK's server (``foxglove-sdk`` 0.30, the newest on PyPI) accepts only the
subprotocols ``foxglove.sdk.v1.1`` and ``foxglove.sdk.v1``; a client that offers only
``foxglove.websocket.v1``, the name the official npm client ``@foxglove/ws-protocol`` 0.8.0
offers (``FoxgloveClient.SUPPORTED_SUBPROTOCOL``), gets HTTP 400. The two names are one
protocol (``foxglove.sdk.v1`` is the protocol of the ws-protocol spec renamed; ``v1.1`` sends
schemas once per connection, by id). So this front listens where the viewer was asked to
serve, accepts any of the three, opens a connection of its own to the SDK's server (on
127.0.0.1, any free port) with the SDK's name for the one the client chose, and passes every
frame on unchanged, both ways, until either side closes. The SDK does all of the protocol.

No rclpy and no ``foxglove`` here: only ``websockets``, in an asyncio loop on a thread of
its own, so the node's executor never waits on a client.
"""

from __future__ import annotations

import asyncio
import logging
import os
import threading
from collections.abc import Sequence

from websockets.asyncio.client import ClientConnection, connect
from websockets.asyncio.server import Server, ServerConnection, serve
from websockets.exceptions import ConnectionClosed, InvalidHandshake, NegotiationError
from websockets.typing import Subprotocol

SDK_V1_1 = "foxglove.sdk.v1.1"
"""The SDK's newer subprotocol: channels refer to a per-connection schema table."""
SDK_V1 = "foxglove.sdk.v1"
"""The SDK's name for the Foxglove WebSocket protocol of the ws-protocol spec."""
LEGACY = "foxglove.websocket.v1"
"""The spec's own name, which ``@foxglove/ws-protocol`` and foxglove_bridge 0.8 speak."""
SUBPROTOCOLS = (SDK_V1_1, SDK_V1, LEGACY)
"""What the front accepts, in its order of preference (the SDK's own, then the spec's name)."""
UPSTREAM = {SDK_V1_1: SDK_V1_1, SDK_V1: SDK_V1, LEGACY: SDK_V1}
"""The subprotocol the front offers the SDK for each one a client may choose."""
OPEN_TIMEOUT = 10.0
"""Seconds for a handshake, the client's or the SDK's."""

log = logging.getLogger(__name__)


def upstream_subprotocol(chosen: str | None) -> str:
    """The SDK's name for the subprotocol ``chosen`` with a client; a ValueError for any other."""
    if chosen not in UPSTREAM:
        raise ValueError(f"not a Foxglove WebSocket subprotocol: {chosen!r} (one of {', '.join(SUBPROTOCOLS)})")
    return UPSTREAM[chosen]


def accepted(offered: Sequence[str]) -> str | None:
    """The subprotocol the front chooses among those a client offers (None: none it speaks)."""
    return next((s for s in SUBPROTOCOLS if s in offered), None)


def select_subprotocol(connection: ServerConnection, offered: Sequence[Subprotocol]) -> Subprotocol:
    """The front's choice for a client's handshake; offering none it speaks is HTTP 400, as at the SDK."""
    chosen = accepted(offered)
    if chosen is None:
        raise NegotiationError(f"offer one of the subprotocols {', '.join(SUBPROTOCOLS)}")
    return Subprotocol(chosen)


def bind_reason(err: OSError) -> str:
    """Why a listening socket could not be opened, in a few words (``Address already in use``)."""
    if isinstance(err.errno, int) and err.errno > 0:
        return os.strerror(err.errno)
    return err.strerror or str(err)


class BindError(ValueError):
    """The front's address cannot be bound: one line naming it and why; ``errno`` as the OS gave it."""

    def __init__(self, message: str, errno: int | None) -> None:
        super().__init__(message)
        self.errno = errno


class Front:
    """Listens on ``host:port`` and relays each client to ``upstream`` (the SDK's ``ws://`` URL)."""

    def __init__(self, host: str, port: int, upstream: str) -> None:
        self.host, self.requested_port, self.upstream = host, port, upstream
        self.loop: asyncio.AbstractEventLoop | None = None
        self.thread: threading.Thread | None = None
        self.server: Server | None = None

    @property
    def port(self) -> int:
        """The port it listens on (the one chosen when it was asked for port 0)."""
        if self.server is None:
            raise RuntimeError("the front is not listening")
        return self.server.sockets[0].getsockname()[1]

    def start(self) -> None:
        """Listen; an address that cannot be bound is a :class:`BindError` naming it and why, in one line."""
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, name="foxglove-front", daemon=True)
        self.thread.start()
        try:
            self.server = asyncio.run_coroutine_threadsafe(self._listen(), self.loop).result(OPEN_TIMEOUT)
        except OSError as err:
            self._end_loop()
            raise BindError(f"cannot serve on {self.host}:{self.requested_port}: {bind_reason(err)}", err.errno) from None

    def stop(self) -> None:
        """Close every connection (code 1001, going away) and stop listening."""
        if self.loop is None:
            return
        if self.server is not None:
            asyncio.run_coroutine_threadsafe(self._close(), self.loop).result(OPEN_TIMEOUT)
            self.server = None
        self._end_loop()

    async def _listen(self) -> Server:
        return await serve(self._relay, self.host, self.requested_port, select_subprotocol=select_subprotocol,
                           compression=None, open_timeout=OPEN_TIMEOUT, logger=log)

    async def _close(self) -> None:
        assert self.server is not None
        self.server.close()
        await self.server.wait_closed()

    def _end_loop(self) -> None:
        assert self.loop is not None and self.thread is not None
        self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(OPEN_TIMEOUT)
        self.loop.close()
        self.loop = self.thread = None

    async def _relay(self, client: ServerConnection) -> None:
        subprotocol = upstream_subprotocol(client.subprotocol)
        try:
            sdk = await connect(self.upstream, subprotocols=[Subprotocol(subprotocol)], compression=None,
                                max_size=None, open_timeout=OPEN_TIMEOUT, logger=log)
        except (OSError, InvalidHandshake, TimeoutError) as err:
            log.warning("the SDK's server at %s refused a client: %s", self.upstream, err)
            await client.close(1011, "the Foxglove server behind this one is not reachable")
            return
        async with sdk:
            await relay(client, sdk)


async def relay(client: ServerConnection, sdk: ClientConnection) -> None:
    """Pass frames both ways until one side closes; then close the other (the SDK's code, if it closed)."""
    pumps = [asyncio.create_task(pump(client, sdk)), asyncio.create_task(pump(sdk, client))]
    done, pending = await asyncio.wait(pumps, return_when=asyncio.FIRST_COMPLETED)
    for task in pending:
        task.cancel()
    await asyncio.gather(*pending, return_exceptions=True)
    if pumps[1] in done and sdk.close_code not in (None, 1004, 1005, 1006, 1015):
        await client.close(sdk.close_code, sdk.close_reason or "")


async def pump(source: ServerConnection | ClientConnection, sink: ServerConnection | ClientConnection) -> None:
    """Every message of ``source`` to ``sink``, text as text and binary as binary, until either closes."""
    try:
        async for message in source:
            await sink.send(message)
    except ConnectionClosed:
        return

