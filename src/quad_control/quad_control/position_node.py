"""Position ESO-MPC node: odometry + reference of step k -> attitude set-point of step k.

Publishes ``attitude_setpoint`` ``[t, roll, pitch, yaw, thrust]`` and ``position_observer``
(the LESO states per axis).
"""
from __future__ import annotations

import sys
from typing import Any

from nav_msgs.msg import Odometry
from std_msgs.msg import Float64MultiArray

from quad_common import layouts, topics
from quad_common.lockstep import LockstepNode, lockstep_qos
from quad_common.messages import array_bytes, parse_array_raw, parse_odometry_raw
from quad_common.node_main import run_node
from quad_common.ros_params import declare_and_validate

from .position import PositionConfig, PositionController


def parse_measurement(msg: bytes, dt: float) -> tuple[int, Any]:
    """(step, Measurement) of a serialized odometry message, for the controllers."""
    k, _, meas = parse_odometry_raw(msg, dt)
    return k, meas


class PositionNode(LockstepNode):
    """Lockstep wrapper around ``quad_control.position.PositionController``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('position_controller', (topics.ODOMETRY.name, topics.REFERENCE.name),
                         **kwargs)
        p = declare_and_validate(self, 'position_controller')
        self.dt = dt = p['time_step']
        self.controller = PositionController(PositionConfig.from_params(p))
        qos = lockstep_qos()
        self._setpoint_pub = self.create_publisher(Float64MultiArray,
                                                   topics.ATTITUDE_SETPOINT.name, qos)
        self._observer_pub = self.create_publisher(Float64MultiArray,
                                                   topics.POSITION_OBSERVER.name, qos)
        self.subscribe(topics.ODOMETRY, Odometry, lambda m: parse_measurement(m, dt))
        self.subscribe(topics.REFERENCE, Float64MultiArray,
                       lambda m: parse_array_raw(layouts.REFERENCE, m, dt))
        self.start_watchdog(p['input_timeout'])

    def on_step(self, k: int, inputs: dict[str, Any]) -> None:
        t = k * self.dt
        setpoint, observer = self.controller.step(inputs[topics.ODOMETRY.name],
                                                  inputs[topics.REFERENCE.name])
        self._setpoint_pub.publish(array_bytes(layouts.ATTITUDE_SETPOINT, t, setpoint))
        self._observer_pub.publish(array_bytes(layouts.POSITION_OBSERVER, t, observer))


def main(args: list[str] | None = None) -> int:
    """Run the position controller alone (``ros2 run quad_control position_controller``)."""
    return run_node(PositionNode, 'position_controller', args)


if __name__ == '__main__':
    sys.exit(main())
