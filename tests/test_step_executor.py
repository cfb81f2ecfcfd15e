"""StepExecutor keeps the rclpy semantics the graph's nodes rely on (real rclpy, real DDS).

One process, its own context on ROS_DOMAIN_ID 37, discovery on localhost: timers,
subscriptions (in order, bursts, message info), parameter services answered to a client,
coroutine callbacks and tasks, futures, and a raising callback ending the spin.
"""

from __future__ import annotations

import time

import pytest
import rclpy
from rclpy.context import Context
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import QoSPolicyKind, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from std_msgs.msg import Float64

from auv_graph.step_executor import TAKE_BURST, StepExecutor

pytestmark = [pytest.mark.ros, pytest.mark.timeout(60)]
QOS = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture
def ctx(monkeypatch):
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    context = Context()
    rclpy.init(context=context, domain_id=37)
    yield context
    rclpy.try_shutdown(context=context)


def spin_until(executor: StepExecutor, done, timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while not done():
        assert time.monotonic() < deadline, "condition not reached"
        executor.spin_once(timeout_sec=0.05)


def matched(executor: StepExecutor, pub, sub) -> None:
    spin_until(executor, lambda: pub.get_subscription_count() and sub.get_publisher_count())


def test_subscription_gets_every_message_in_order_also_in_bursts(ctx):
    node = Node("lean_sub", context=ctx)
    got = []
    sub = node.create_subscription(Float64, "x", lambda m: got.append(m.data), QOS)
    pub = node.create_publisher(Float64, "x", QOS)
    ex = StepExecutor(context=ctx)
    ex.add_node(node)
    matched(ex, pub, sub)
    n = 3 * TAKE_BURST + 5
    for i in range(n):
        pub.publish(Float64(data=float(i)))
    spin_until(ex, lambda: len(got) == n)
    assert got == [float(i) for i in range(n)]
    ex.shutdown()
    node.destroy_node()


def test_a_qos_event_is_reported_though_events_join_only_some_waits(ctx):
    node = Node("lean_events", context=ctx)
    seen = []
    events = SubscriptionEventCallbacks(incompatible_qos=seen.append, use_default_callbacks=False)
    node.create_subscription(Float64, "z", lambda m: None, QOS, event_callbacks=events)
    ex = StepExecutor(context=ctx)
    ex.add_node(node)
    ex.spin_once(timeout_sec=0.01)  # a wait with the events, then none for EVENT_POLL_S
    node.create_publisher(Float64, "z", QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
    spin_until(ex, lambda: seen)
    assert seen[0].last_policy_kind == QoSPolicyKind.RELIABILITY
    ex.shutdown()
    node.destroy_node()


def test_timer_and_future(ctx):
    node = Node("lean_timer", context=ctx)
    ticks, fut = [], Future()

    def tick() -> None:
        ticks.append(time.monotonic())
        if len(ticks) == 5:
            fut.set_result(len(ticks))

    node.create_timer(0.02, tick)
    ex = StepExecutor(context=ctx)
    ex.add_node(node)
    t0 = time.monotonic()
    ex.spin_until_future_complete(fut, timeout_sec=5.0)
    assert fut.done() and fut.result() == 5
    assert time.monotonic() - t0 >= 0.08, "5 ticks of a 20 ms timer took less than 80 ms"
    ex.shutdown()
    node.destroy_node()


def test_message_info_callback(ctx):
    node = Node("lean_info", context=ctx)
    infos = []
    sub = node.create_subscription(Float64, "y", lambda m, info: infos.append((m.data, info)), QOS)
    pub = node.create_publisher(Float64, "y", QOS)
    ex = StepExecutor(context=ctx)
    ex.add_node(node)
    matched(ex, pub, sub)
    pub.publish(Float64(data=2.5))
    spin_until(ex, lambda: infos)
    assert infos[0][0] == 2.5 and infos[0][1]["source_timestamp"] > 0
    ex.shutdown()
    node.destroy_node()


def test_parameter_services_answer_a_client(ctx):
    server = Node("lean_server", context=ctx)
    server.declare_parameter("gain", 3.5)
    client_node = Node("lean_client", context=ctx)
    from rcl_interfaces.srv import GetParameters

    cli = client_node.create_client(GetParameters, "/lean_server/get_parameters")
    ex = StepExecutor(context=ctx)
    ex.add_node(server)
    ex.add_node(client_node)
    spin_until(ex, cli.service_is_ready)
    fut = cli.call_async(GetParameters.Request(names=["gain"]))
    ex.spin_until_future_complete(fut, timeout_sec=5.0)
    assert fut.done() and fut.result().values[0].double_value == 3.5
    ex.shutdown()
    server.destroy_node()
    client_node.destroy_node()


def test_coroutine_callbacks_and_tasks_complete(ctx):
    node = Node("lean_coro", context=ctx)
    gate, seen = Future(), []

    async def waits_for_gate(msg: Float64) -> None:
        value = await gate
        seen.append((msg.data, value))

    sub = node.create_subscription(Float64, "z", waits_for_gate, QOS)
    pub = node.create_publisher(Float64, "z", QOS)
    ex = StepExecutor(context=ctx)
    ex.add_node(node)
    matched(ex, pub, sub)
    pub.publish(Float64(data=1.0))
    spin_until(ex, lambda: len(ex._tasks) == 1)
    assert seen == [], "the callback ran past an unfinished await"

    async def opens() -> str:
        gate.set_result("open")
        return "done"

    task = ex.create_task(opens)
    spin_until(ex, lambda: seen)
    assert task.result() == "done" and seen == [(1.0, "open")]
    ex.shutdown()
    node.destroy_node()


def test_a_raising_callback_ends_the_spin(ctx):
    node = Node("lean_raise", context=ctx)

    def boom() -> None:
        raise RuntimeError("callback failed")

    node.create_timer(0.01, boom)
    ex = StepExecutor(context=ctx)
    ex.add_node(node)
    with pytest.raises(RuntimeError, match="callback failed"):
        for _ in range(100):
            ex.spin_once(timeout_sec=0.1)
    ex.shutdown()
    node.destroy_node()
