"""The ``reference`` node: publishes the scenario's reference ahead of time.

A thin shell over :func:`auv_reference.signals.make_signal` (through
:mod:`auv_bringup.closed_loop`, so the samples are the offline loop's floats). Each sample
r(t_j) goes out on ``reference/<channel>`` (geometry_msgs/PointStamped, point.x = value,
header.stamp = t_j) ``preview_steps + lead_steps`` control steps before t_j, so the
controller holds r(t_k) … r(t_k+P) when measurement k arrives. The topic is
transient-local: a late subscriber gets the samples ahead of now.
"""

from __future__ import annotations

import sys

from auv_bringup.closed_loop import make_reference, reference_window
from auv_bringup.graph import (
    FRAME_NED,
    MAX_LEAD,
    ReferenceSchedule,
    grid_index,
    reference_depth,
    reference_topic,
    step_ns,
)
from auv_bringup.ros_io import GraphNode, Param, point, reference_qos, run_node, use_sim_time
from geometry_msgs.msg import PointStamped

PARAMS = (
    Param("lead_steps", 5, "samples published beyond the preview horizon, so the controller never waits "
          "for its window", lo=0, hi=MAX_LEAD),
)


class ReferenceNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("reference", PARAMS)
        if self.lockstep:
            use_sim_time(self)
        scn = self.scenario()
        self.dt_ns = step_ns(scn.control_dt)
        values = reference_window(make_reference(scn), 0, scn.steps + scn.preview_steps, scn.control_dt)
        # Lockstep time starts at 0; realtime's t = 0 is now, on the control grid.
        epoch = 0 if self.lockstep else grid_index(self.get_clock().now().nanoseconds, self.dt_ns)
        self.schedule = ReferenceSchedule(values, scn.preview_steps + self.p["lead_steps"], epoch)
        self.pub = self.create_publisher(PointStamped, reference_topic(scn.channel),
                                         reference_qos(reference_depth(scn.preview_steps)))
        self.get_logger().info(f"{scn.reference['kind']} reference for {scn.channel}: {values.size} samples, "
                               f"{self.schedule.ahead} steps ahead on {self.pub.topic_name}")
        self.timer = self.create_timer(scn.control_dt, self.publish_due)
        self.publish_due()

    def publish_due(self) -> None:
        now_index = grid_index(self.get_clock().now().nanoseconds, self.dt_ns)
        for j, value in self.schedule.due(now_index):
            self.pub.publish(point(j * self.dt_ns, FRAME_NED, value))
        if self.schedule.finished and not self.timer.is_canceled():
            self.timer.cancel()
            self.get_logger().info(f"all {self.schedule.values.size} samples published")


def main(args: list[str] | None = None) -> int:
    return run_node(ReferenceNode, "reference", args)


if __name__ == "__main__":
    sys.exit(main())
