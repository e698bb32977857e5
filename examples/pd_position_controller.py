#!/usr/bin/env python3
"""A user's own position controller for the graph: PD on position with gravity and
feed-forward acceleration, plain rclpy.

Replaces the position_controller node (docs/protocol.md): for every step it holds both the
measured odometry and the reference of, it publishes one attitude set-point
[t, roll, pitch, yaw, thrust] stamped with that step (no layout: read by position).  It does
not publish the observer states the project's node adds (/quad/position_observer): only sinks
read those, so the run is complete without them.  Default QoS, no project imports.  Run it next to

    python ros2_ws/launch.py --without position_controller

    python examples/pd_position_controller.py --ros-args -r __ns:=/quad
"""
import math

import rclpy
from nav_msgs.msg import Odometry
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

MASS, GRAVITY = 0.74, 9.81            # kg, m/s^2: Table 1 of Lv, Yang, Chai (2019)
KP, KD = 3.0, 3.0                     # 1/s^2, 1/s: 1.7 rad/s, damping 0.87, below the
#                                       bandwidth of the attitude loop it drives
MAX_TILT = 0.5                        # rad


def rotate(q, v):
    """v (body frame) rotated into the world by the geometry_msgs/Quaternion q."""
    x, y, z, w = q.x, q.y, q.z, q.w
    vx, vy, vz = v
    tx, ty, tz = 2 * (y * vz - z * vy), 2 * (z * vx - x * vz), 2 * (x * vy - y * vx)
    return (vx + w * tx + y * tz - z * ty, vy + w * ty + z * tx - x * tz,
            vz + w * tz + x * ty - y * tx)


class PdPositionController(Node):
    def __init__(self):
        super().__init__('pd_position_controller')
        self.odometry, self.references = {}, {}
        self.create_subscription(Odometry, 'odometry', self.on_odometry, 10)
        self.create_subscription(Float64MultiArray, 'reference', self.on_reference, 10)
        self.pub = self.create_publisher(Float64MultiArray, 'attitude_setpoint', 10)

    def on_odometry(self, msg):
        self.odometry[msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec] = msg
        self.answer()

    def on_reference(self, msg):
        self.references[round(msg.data[0] * 1e9)] = list(msg.data)   # element 0: step time
        self.answer()

    def answer(self):
        for ns in sorted(set(self.odometry) & set(self.references)):
            odom, ref = self.odometry.pop(ns), self.references.pop(ns)
            t, px, py, pz, vx, vy, vz, ax, ay, az, yaw = ref[:11]
            p = odom.pose.pose.position
            v = rotate(odom.pose.pose.orientation, (odom.twist.twist.linear.x,
                                                    odom.twist.twist.linear.y,
                                                    odom.twist.twist.linear.z))
            acc = [a + KP * (r - x) + KD * (rv - xv) for a, r, x, rv, xv in
                   zip((ax, ay, az), (px, py, pz), (p.x, p.y, p.z), (vx, vy, vz), v)]
            acc[2] += GRAVITY
            thrust = MASS * math.sqrt(sum(a * a for a in acc))
            # tilt the thrust along acc: the ZYX angles for yaw psi
            c, s = math.cos(yaw), math.sin(yaw)
            pitch = math.atan2(acc[0] * c + acc[1] * s, acc[2])
            roll = math.atan2(acc[0] * s - acc[1] * c,
                              math.hypot(acc[2], acc[0] * c + acc[1] * s))
            roll, pitch = (max(-MAX_TILT, min(MAX_TILT, a)) for a in (roll, pitch))
            self.pub.publish(Float64MultiArray(data=[t, roll, pitch, yaw, thrust]))


def main():
    rclpy.init()
    node = PdPositionController()
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
