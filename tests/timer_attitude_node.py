"""A timer-driven attitude controller as plain rclpy code often is: it publishes the newest
control from a 100 Hz ``create_timer`` on the node's clock (simulated time), not in answer
to each step.  The lockstep cannot run it (its clock stands until the control of step 0
comes); the graph says so.  Started by tests/test_own_node.py."""
import rclpy
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Float64MultiArray


class TimerAttitude(Node):
    def __init__(self):
        super().__init__('timer_attitude',
                         parameter_overrides=[Parameter('use_sim_time', value=True)])
        self.odometry = None
        self.create_subscription(Odometry, 'odometry', self.on_odometry, 10)
        self.create_subscription(Float64MultiArray, 'attitude_setpoint', lambda msg: None, 10)
        self.pub = self.create_publisher(WrenchStamped, 'control', 10)
        self.create_timer(0.01, self.tick)

    def on_odometry(self, msg):
        self.odometry = msg

    def tick(self):
        if self.odometry is None:
            return
        out = WrenchStamped()
        out.header.stamp = self.get_clock().now().to_msg()
        out.wrench.force.z = 0.74 * 9.81
        self.pub.publish(out)


def main():
    rclpy.init()
    node = TimerAttitude()
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
