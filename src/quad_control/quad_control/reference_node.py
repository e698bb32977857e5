"""Reference generator node: on each ``/clock`` step, the reference of that step.

Publishes ``reference`` ``[t, x, y, z, vx, vy, vz, ax, ay, az, yaw, yaw_rate]`` (world, SI).
"""
from __future__ import annotations

import sys
from typing import Any

from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

from quad_common import layouts, topics
from quad_common.lockstep import LockstepNode, lockstep_qos
from quad_common.messages import array_bytes, parse_clock_raw
from quad_common.node_main import run_node
from quad_common.ros_params import declare_and_validate

from .reference import Reference, ReferenceConfig



class ReferenceNode(LockstepNode):
    """Lockstep wrapper around ``quad_control.reference.Reference``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('reference', (topics.CLOCK.name,), **kwargs)
        p = declare_and_validate(self, 'reference')
        self.dt = dt = p['time_step']
        self.reference = Reference(ReferenceConfig.from_params(p))
        self._pub = self.create_publisher(Float64MultiArray, topics.REFERENCE.name,
                                          lockstep_qos())
        self.subscribe(topics.CLOCK, Clock, lambda m: (parse_clock_raw(m, dt), None))
        self.start_watchdog(p['input_timeout'])

    def on_step(self, k: int, inputs: dict[str, Any]) -> None:
        t = k * self.dt
        self._pub.publish(array_bytes(layouts.REFERENCE, t, self.reference.at(t)))


def main(args: list[str] | None = None) -> int:
    """Run the reference generator alone (``ros2 run quad_control reference``)."""
    return run_node(ReferenceNode, 'reference', args)


if __name__ == '__main__':
    sys.exit(main())
