"""Attitude FL + ESO-MPC node: odometry + set-point of step k -> control of step k.

Publishes ``control`` (WrenchStamped in ``base_link``: force.z = U1, torque = [U2, U3, U4])
and ``attitude_observer`` (the LESO states per angle).
"""
from __future__ import annotations

import sys
from typing import Any

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64MultiArray

from quad_common import layouts, topics
from quad_common.lockstep import LockstepNode, lockstep_qos
from quad_common.messages import array_bytes, parse_array_raw, wrench_bytes
from quad_common.node_main import run_node
from quad_common.records import control_row
from quad_common.ros_params import declare_and_validate

from .attitude import AttitudeConfig, AttitudeController
from .position_node import parse_measurement


class AttitudeNode(LockstepNode):
    """Lockstep wrapper around ``quad_control.attitude.AttitudeController``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('attitude_controller',
                         (topics.ODOMETRY.name, topics.ATTITUDE_SETPOINT.name), **kwargs)
        p = declare_and_validate(self, 'attitude_controller')
        self.dt = dt = p['time_step']
        self.controller = AttitudeController(AttitudeConfig.from_params(p))
        qos = lockstep_qos()
        self._control_pub = self.create_publisher(WrenchStamped, topics.CONTROL.name, qos)
        self._observer_pub = self.create_publisher(Float64MultiArray,
                                                   topics.ATTITUDE_OBSERVER.name, qos)
        self.subscribe(topics.ODOMETRY, Odometry, lambda m: parse_measurement(m, dt))
        self.subscribe(topics.ATTITUDE_SETPOINT, Float64MultiArray,
                       lambda m: parse_array_raw(layouts.ATTITUDE_SETPOINT, m, dt))
        self.start_watchdog(p['input_timeout'])

    def on_step(self, k: int, inputs: dict[str, Any]) -> None:
        t = k * self.dt
        control, observer = self.controller.step(inputs[topics.ODOMETRY.name],
                                                 inputs[topics.ATTITUDE_SETPOINT.name])
        self._control_pub.publish(wrench_bytes(control_row(control), k, self.dt))
        self._observer_pub.publish(array_bytes(layouts.ATTITUDE_OBSERVER, t, observer))


def main(args: list[str] | None = None) -> int:
    """Run the attitude controller alone (``ros2 run quad_control attitude_controller``)."""
    return run_node(AttitudeNode, 'attitude_controller', args)


if __name__ == '__main__':
    sys.exit(main())
