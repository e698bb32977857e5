"""Dryden wind node: for each odometry step, the wind velocity of that step.

Subscribes to the odometry (altitude and airspeed set the Dryden filters) and publishes a
``wind_velocity`` Float64MultiArray ``[t, vx, vy, vz, u, v, w]``: the wind in ``world`` and
the raw turbulence components in the mean-wind axes (the paper's figure 5).
"""
from __future__ import annotations

import sys
from typing import Any

from nav_msgs.msg import Odometry
from std_msgs.msg import Float64MultiArray

from quad_common import layouts, topics
from quad_common.lockstep import LockstepNode, lockstep_qos
from quad_common.messages import array_bytes, parse_odometry_raw
from quad_common.node_main import run_node
from quad_common.ros_params import declare_and_validate

from .dryden import DrydenConfig, DrydenWind


class WindNode(LockstepNode):
    """Lockstep wrapper around ``quad_wind.dryden.DrydenWind``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('wind', (topics.ODOMETRY.name,), **kwargs)
        p = declare_and_validate(self, 'wind')
        self.dt = dt = p['time_step']
        self.wind = DrydenWind(DrydenConfig.from_params(p))
        self._pub = self.create_publisher(Float64MultiArray, topics.WIND_VELOCITY.name,
                                          lockstep_qos())
        self.subscribe(topics.ODOMETRY, Odometry, lambda m: self._parse(m, dt))
        self.start_watchdog(p['input_timeout'])

    @staticmethod
    def _parse(msg: bytes, dt: float) -> tuple[int, Any]:
        k, _, meas = parse_odometry_raw(msg, dt)
        return k, meas

    def on_step(self, k: int, inputs: dict[str, Any]) -> None:
        meas = inputs[topics.ODOMETRY.name]
        t = k * self.dt
        wind_world, uvw = self.wind.step(t, meas.position, meas.velocity)
        self._pub.publish(array_bytes(layouts.WIND_VELOCITY, t, (*wind_world, *uvw)))


def main(args: list[str] | None = None) -> int:
    """Run the wind node alone (``ros2 run quad_wind wind``)."""
    return run_node(WindNode, 'wind', args)


if __name__ == '__main__':
    sys.exit(main())
