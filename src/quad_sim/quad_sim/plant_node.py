"""Plant simulator node: owns /clock and advances the vehicle in lockstep.

Publishes step ``k`` (``/clock`` and odometry), waits until it holds the control and the wind
stamped with step ``k``, then publishes what it applied over the step (wind wrench, rotor
speeds, stamped ``k``), integrates to ``k + 1`` and publishes that.  After the last step it
reports completion; a crash or divergence is logged with its step and cause and ends the node
with exit code 3.

Opt-in benchmark instrumentation: with ``QUAD_STEP_TIMES=<path>`` in the environment the node
notes ``time.perf_counter()`` each time it publishes a step's state and saves them with numpy
to ``<path>`` (``.npy``) on close; the differences are the wall time of each lockstep round.
Unset (the default), nothing is recorded.
"""
from __future__ import annotations

import os
import sys
import time
from typing import Any

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Empty, Float64MultiArray

from quad_common import layouts, topics
from quad_common.lockstep import LockstepNode, lockstep_qos, ready_qos
from quad_common.messages import (array_bytes, clock_bytes, odometry_bytes, parse_array_raw,
                                  parse_wrench_raw, wrench_bytes)
from quad_common.node_main import run_node
from quad_common.records import control_inputs
from quad_common.ros_params import declare_and_validate

from .plant import Plant, PlantConfig, step_count


class PlantNode(LockstepNode):
    """Lockstep wrapper around ``quad_sim.plant.Plant``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('plant', (topics.CONTROL.name, topics.WIND_VELOCITY.name), **kwargs)
        p = declare_and_validate(self, 'plant')
        self.dt = p['time_step']
        self.last_step = step_count(p['duration'], self.dt)
        self.real_time_factor = p['real_time_factor']
        self.plant = Plant(PlantConfig.from_params(p))
        qos = lockstep_qos()
        self.failure: str | None = None
        self._clock_pub = self.create_publisher(Clock, topics.CLOCK.name, qos)
        self._odom_pub = self.create_publisher(Odometry, topics.ODOMETRY.name, qos)
        self._wrench_pub = self.create_publisher(WrenchStamped, topics.WIND_WRENCH.name, qos)
        self._rotor_pub = self.create_publisher(Float64MultiArray, topics.ROTOR_SPEEDS.name, qos)
        dt = self.dt
        self.subscribe(topics.CONTROL, WrenchStamped, lambda m: parse_wrench_raw(m, dt))
        self.subscribe(topics.WIND_VELOCITY, Float64MultiArray,
                       lambda m: parse_array_raw(layouts.WIND_VELOCITY, m, dt))
        self.start_watchdog(p['input_timeout'])
        self._wall_start = time.monotonic()
        self._step_times_path = os.environ.get('QUAD_STEP_TIMES') or None
        self._step_times: list[float] | None = [] if self._step_times_path else None
        if p['wait_for_recorder']:
            # step 0 waits until the recorder sees every publisher, so no step is missed
            self._ready_sub = self.create_subscription(Empty, topics.RECORDER_READY.name,
                                                       self._on_recorder_ready, ready_qos())
            self.waiting_for = topics.RECORDER_READY.name
        else:
            self._publish_state(0)

    def _on_recorder_ready(self, _msg: Empty) -> None:
        if self.waiting_for is None:
            return
        self.waiting_for = None
        self.get_logger().info('recorder ready: starting')
        self._wall_start = time.monotonic()
        self._last_progress = time.monotonic()
        self._publish_state(0)

    def _publish_state(self, k: int) -> None:
        if self._step_times is not None:
            self._step_times.append(time.perf_counter())
        self._clock_pub.publish(clock_bytes(k, self.dt))
        self._odom_pub.publish(odometry_bytes(self.plant.odometry_row(), k, self.dt))

    def on_step(self, k: int, inputs: dict[str, Any]) -> None:
        control = control_inputs(inputs[topics.CONTROL.name])
        wind = inputs[topics.WIND_VELOCITY.name][:3]
        final = k >= self.last_step
        report = self.plant.apply(control, wind) if final else self.plant.step(control, wind)
        t = k * self.dt
        self._wrench_pub.publish(wrench_bytes(report.wrench_row(), k, self.dt))
        self._rotor_pub.publish(array_bytes(layouts.ROTOR_SPEEDS, t, report.rotor_row()))
        if self.plant.failure is not None:
            self.failure = (f'vehicle diverged at step {k + 1} (t = {(k + 1) * self.dt:.2f} s): '
                            f'{self.plant.failure}')
            self.get_logger().error(self.failure)
            self.finished = True
            return
        if final:
            self.finished = True
            self.get_logger().info(f'simulation complete: {k} steps, t = {t:.2f} s')
            return
        if self.real_time_factor > 0.0:
            due = self._wall_start + (k + 1) * self.dt / self.real_time_factor
            delay = due - time.monotonic()
            if delay > 0.0:
                time.sleep(delay)
        self._publish_state(k + 1)

    def close(self) -> None:
        """Save the step times (``QUAD_STEP_TIMES`` only); safe to call more than once."""
        if self._step_times_path and self._step_times is not None:
            import numpy as np
            np.save(self._step_times_path, np.asarray(self._step_times, dtype=float))
            self._step_times = None

    def destroy_node(self) -> None:
        self.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Run the plant alone (``ros2 run quad_sim plant``); exit 3 when the vehicle diverges."""
    return run_node(PlantNode, 'plant', args)


if __name__ == '__main__':
    sys.exit(main())
