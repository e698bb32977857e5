#!/usr/bin/env python3
"""A user's own reference generator for the graph: the paper's helix, plain rclpy.

Replaces the reference node (docs/protocol.md): for every /clock tick of the run it publishes
one reference [t, x, y, z, vx, vy, vz, ax, ay, az, yaw, yaw_rate] stamped with that tick.
The Float64MultiArray is sent without a layout, as plain rclpy code sends it: the graph reads
it by position in the documented field order.  Default QoS, no project imports.  Run it next to

    python ros2_ws/launch.py --without reference

    python examples/helix_reference.py --ros-args -r __ns:=/quad
"""
import math

import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

RADIUS, Z_MEAN, AMPLITUDE, RATE = 0.5, 3.0, 2.0, math.pi / 20   # section 5 of the paper


def helix(t):
    """Position, velocity, acceleration, yaw and yaw rate of the helix at time t."""
    c, s, w2 = math.cos(RATE * t), math.sin(RATE * t), RATE * RATE
    return [RADIUS * c, RADIUS * s, Z_MEAN - AMPLITUDE * c,
            -RADIUS * RATE * s, RADIUS * RATE * c, AMPLITUDE * RATE * s,
            -RADIUS * w2 * c, -RADIUS * w2 * s, AMPLITUDE * w2 * c, 0.0, 0.0]


class HelixReference(Node):
    def __init__(self):
        super().__init__('helix_reference')
        self.pub = self.create_publisher(Float64MultiArray, 'reference', 10)
        self.create_subscription(Clock, '/clock', self.on_clock, 10)

    def on_clock(self, msg):
        t = msg.clock.sec + msg.clock.nanosec * 1e-9   # the step time k dt
        self.pub.publish(Float64MultiArray(data=[t, *helix(t)]))


def main():
    rclpy.init()
    node = HelixReference()
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
