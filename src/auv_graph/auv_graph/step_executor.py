"""A single-threaded rclpy executor that runs every ready callback straight from one wait.

Why not rclpy's SingleThreadedExecutor: per callback it builds a new wait set through a
generator, wraps the callback in a Task coroutine and triggers its own guard condition
twice, so each callback costs a second, empty wait. On this 2-core machine that is
~0.3 ms of CPU per callback and most of a lockstep step (docs/interfaces.md, "Executor").

This executor keeps rclpy's semantics where the graph relies on them: the same take
functions (``Executor._take_*``, so message-info callbacks, services, QoS-event waitables
and timers behave as in rclpy), callbacks run in the spinning thread in rclpy's order
(timers, subscriptions, guard conditions, clients, services per node), a callback that
raises ends the spin with that exception, coroutine callbacks and ``create_task`` tasks
continue as rclpy Tasks, and ``wake()`` / shutdown / Ctrl-C end a wait. What it drops:
callback groups (one thread runs everything, so every group is trivially exclusive) and
the guard against entities destroyed from another thread during a wait (the graph's
nodes destroy nothing while spinning).

Per wait it takes every queued message of a ready subscription (up to ``TAKE_BURST``), so
a burst of samples costs one wake-up, not one each; a subscription whose callback takes the
message alone and is no coroutine gets it straight from the take, without the coroutine
rclpy wraps around each callback. QoS-event handlers (an incompatible QoS or
type: warnings, which rclpy gives every publisher and subscription two of by default) join a
wait only every ``EVENT_POLL_S``: each is a waitable the wait set would hold and check on every
wake-up, a dozen per node, and an event stays pending in the middleware until it is taken, so
none is lost, only reported up to ``EVENT_POLL_S`` later. A subscription with a ``gid_take``
(:mod:`auv_graph.publisher_gid`) is taken through it, and its callback gets the publisher's
GID with each message.

:func:`freeze_heap` sits here too: it is the other half of what a node's loop needs to
keep its wake-ups short (the recorder uses both without the graph nodes' ros_io).
"""

from __future__ import annotations

import gc
import inspect
import time
from collections.abc import Callable, Coroutine
from typing import Any

from rclpy.context import Context
from rclpy.event_handler import EventHandler
from rclpy.exceptions import InvalidHandle
from rclpy.executors import Executor, ExternalShutdownException, TimeoutObject
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription
from rclpy.task import Future, Task
from rclpy.utilities import timeout_sec_to_nsec
from rclpy.waitable import NumberOfEntities

TAKE_BURST = 32
"""Most messages taken from one subscription per wait (others wait for the next one)."""
EVENT_POLL_S = 0.05
"""Wall seconds between the waits that hold the QoS-event handlers too (a wait without them
that lasts longer is followed by one with them)."""


class StepExecutor(Executor):
    """Single-threaded: one wait, then every ready callback, in the spinning thread."""

    def __init__(self, *, context: Context | None = None) -> None:
        super().__init__(context=context)
        self._wait_set: Any = None
        self._capacity: tuple[int, ...] = ()
        self._entities: tuple[list, ...] | None = None
        self._events_due = 0.0
        self._adds: list[tuple[Callable[[Any], None], Any]] = []
        self._plain: dict[Any, tuple[Callable, bool]] = {}

    def spin_once(self, timeout_sec: float | None = None) -> None:
        self._spin_once(timeout_sec, lambda: False)

    def spin_once_until_future_complete(self, future: Future,
                                        timeout_sec: float | TimeoutObject | None = None) -> None:
        self._spin_once(timeout_sec, future.done)

    def _spin_once(self, timeout_sec: float | TimeoutObject | None, done: Callable[[], bool]) -> None:
        if isinstance(timeout_sec, TimeoutObject):
            timeout_sec = timeout_sec.timeout
        ran = self._run_tasks()
        if done() or self._is_shutdown:
            return
        self._wait_and_run(0 if ran else timeout_sec_to_nsec(timeout_sec))

    def _run_tasks(self) -> bool:
        """Step the pending tasks (create_task, unfinished coroutine callbacks); True if any ran."""
        with self._tasks_lock:
            tasks = [t for t, _, _ in self._tasks if not t.done() and not t.executing()]
        for task in tasks:
            task()
            if task.exception() is not None:
                raise task.exception()
        if tasks:
            with self._tasks_lock:
                self._tasks = [entry for entry in self._tasks if not entry[0].done()]
        return bool(tasks)

    def _wait_and_run(self, timeout_ns: int) -> None:
        if self._entities is None:
            self._entities = self._gather()
        subs, guards, timers, clients, services, waitables, events = self._entities
        now = time.monotonic()
        if now >= self._events_due:
            self._events_due = now + EVENT_POLL_S
            waitables = waitables + events
        ws = self._fill(self._entities, waitables)
        ws.wait(timeout_ns)
        if self._is_shutdown:
            return
        if not self._context.ok():
            raise ExternalShutdownException()
        ready = {kind: set(ws.get_ready_entities(kind)) if present else set()
                 for kind, present in (("subscription", subs), ("guard_condition", guards), ("timer", timers),
                                       ("client", clients), ("service", services))}
        if self._guard.handle.pointer in ready["guard_condition"]:
            self._entities = None
        ready_waitables = [w for w in waitables if w.is_ready(ws)]
        for w in ready_waitables:
            self._execute(self._take_waitable(w))
        for t in timers:
            if t.handle.pointer in ready["timer"] and t.handle.is_timer_ready():
                self._execute(self._take_timer(t))
        for s in subs:
            if s.handle.pointer in ready["subscription"]:
                self._take_all(s)
        for g in guards[:-2]:
            if g.handle.pointer in ready["guard_condition"]:
                self._execute(self._take_guard_condition(g))
        for c in clients:
            if c.handle.pointer in ready["client"]:
                self._execute(self._take_client(c))
        for s in services:
            if s.handle.pointer in ready["service"]:
                self._execute(self._take_service(s))

    def _gather(self) -> tuple[list, ...]:
        """The nodes' entities, and a wait set sized for them.

        Kept until the executor's guard condition fires: rclpy triggers it whenever a
        node is added or removed or an entity is created or destroyed (``wake()``).
        """
        nodes = self.get_nodes()
        subs = [s for n in nodes for s in n.subscriptions]
        timers = [t for n in nodes for t in n.timers]
        clients = [c for n in nodes for c in n.clients]
        services = [s for n in nodes for s in n.services]
        guards = [g for n in nodes for g in n.guards] + [self._guard, self._sigint_gc]
        every = [w for n in nodes for w in n.waitables]
        waitables = [w for w in every if not isinstance(w, EventHandler)]
        events = [w for w in every if isinstance(w, EventHandler)]
        count = NumberOfEntities(len(subs), len(guards), len(timers), len(clients), len(services))
        for w in every:
            count += w.get_num_entities()
        capacity = tuple(getattr(count, a) for a in NumberOfEntities.__slots__)
        if capacity != self._capacity:
            self._wait_set = _rclpy.WaitSet(*capacity, self._context.handle)
            self._capacity = capacity
        ws = self._wait_set
        self._adds = ([(ws.add_subscription, s.handle) for s in subs] + [(ws.add_client, c.handle) for c in clients]
                      + [(ws.add_service, s.handle) for s in services] + [(ws.add_timer, t.handle) for t in timers]
                      + [(ws.add_guard_condition, g.handle) for g in guards])
        return subs, guards, timers, clients, services, waitables, events

    def _fill(self, entities: tuple[list, ...], waitables: list) -> Any:
        """The wait set with every entity (in rclpy's order: subscriptions, clients, services,
        timers, guard conditions) and ``waitables``."""
        ws = self._wait_set
        ws.clear_entities()
        for add, handle in self._adds:
            add(handle)
        for w in waitables:
            w.add_to_wait_set(ws)
        return ws

    def _take_all(self, sub: Any) -> None:
        gid_take = getattr(sub, "gid_take", None)
        if gid_take is not None:
            self._take_with_gid(sub, gid_take)
            return
        if self._message_only(sub):
            self._take_plain(sub)
            return
        for _ in range(TAKE_BURST):
            execute = self._take_subscription(sub)
            if execute is None:
                return
            self._execute(execute)

    def _message_only(self, sub: Any) -> bool:
        """Whether ``sub``'s callback takes the message alone and is a plain function (no coroutine)."""
        callback = sub.callback
        known = self._plain.get(sub)
        if known is None or known[0] is not callback:
            known = (callback, sub._callback_type is Subscription.CallbackType.MessageOnly
                     and not inspect.iscoroutinefunction(callback))
            self._plain[sub] = known
        return known[1]

    @staticmethod
    def _take_plain(sub: Any) -> None:
        """rclpy's take of :meth:`Executor._take_subscription` (a destroyed subscription takes
        nothing), and the callback called with the message."""
        for _ in range(TAKE_BURST):
            try:
                with sub.handle:
                    got = sub.handle.take_message(sub.msg_type, sub.raw)
            except InvalidHandle:
                return
            if got is None:
                return
            sub.callback(got[0])

    @staticmethod
    def _take_with_gid(sub: Any, gid_take: Any) -> None:
        """A subscription that needs each sample's publisher (:mod:`auv_graph.publisher_gid`):
        its callback gets ``(msg, gid)``."""
        for _ in range(TAKE_BURST):
            got = gid_take.take()
            if got is None:
                return
            sub.callback(*got)

    def _execute(self, execute: Callable[[], Coroutine] | None) -> None:
        """Run a take function's coroutine; one that awaits continues as a Task."""
        if execute is None:
            return
        coro = execute()
        try:
            coro.send(None)
        except StopIteration:
            return
        task = Task(coro, executor=self)
        with self._tasks_lock:
            self._tasks.append((task, None, None))


def freeze_heap() -> None:
    """Move everything alive after start-up out of the garbage collector's sight.

    Modules, the scenario and the models make ~80k objects that a full collection walks
    each time (13–19 ms here, every few seconds of a 100 Hz loop): a latency spike far
    above the 3 ms budget. Frozen objects are never collected; what the loop allocates
    later is collected as before.
    """
    gc.collect()
    gc.freeze()
