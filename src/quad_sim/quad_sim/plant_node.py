"""Plant simulator node: owns /clock and opens every step of the lockstep round.

Publishes step ``k`` (``/clock``, the ground truth and the measured odometry), waits until it
holds the control and the wind stamped with step ``k``, then publishes what it applied over
the step (wind wrench, rotor speeds, stamped ``k``), integrates to ``k + 1`` and publishes
that.  A crash or divergence is logged with its step and cause and ends the node with exit
code 3.

When each step opens (``_open``), all of these must hold:

* step 0: this node is ready (``LockstepNode``) and every node of ``start_after`` (default:
  every other lockstep node of the node table) and, with ``wait_for_recorder``, the recorder
  have announced on ``graph_ready`` that they are matched;
* with ``wait_for_recorder``: the recorder has acknowledged step ``k - MAX_LEAD`` on
  ``record_progress`` (so a slow recorder slows the run instead of losing messages);
* with ``real_time_factor`` > 0: step ``k`` is due in wall time.  A steady timer re-checks;
  nothing sleeps inside a callback.

With ``sync: free`` the plant does not wait for the control and the wind of each step: every
``dt / real_time_factor`` of wall time it integrates one step with the latest control and
wind it has received (zero-order hold; it starts once it has one of each), so a controller
driven by its own timer can fly it.  Inputs are then taken by arrival, not by stamp (the
malformed are still rejected).
"""
from __future__ import annotations

import sys
import time
from typing import Any

from rclpy.clock import Clock, ClockType
from std_msgs.msg import Int64, String

from quad_common import graph, topics
from quad_common.topics import Topic
from quad_ros.lockstep import LockstepNode
from quad_ros.node_main import run_node
from quad_ros.qos import MAX_LEAD, announcement_qos, announcement_subscription_qos


def awaited_nodes(start_after: str, wait_for_recorder: bool) -> set[str]:
    """The nodes whose announcements step 0 waits for ('' = the others of the node table,
    'none' = no one)."""
    names = {n.strip() for n in start_after.split(',') if n.strip()}
    if not start_after.strip():
        names = {n for n in graph.GRAPH_NODES if n != graph.PLANT.name}
    elif names == {'none'}:
        names = set()
    if wait_for_recorder:
        names.add(graph.RECORDER.name)
    return names


class PlantNode(LockstepNode):
    """The lockstep node of ``graph.PLANT`` (core: ``quad_sim.plant_core.PlantCore``)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(graph.PLANT, **kwargs)
        p = self.params
        self.real_time_factor = p['real_time_factor']
        self.wait_for_recorder = p['wait_for_recorder']
        self.awaited = awaited_nodes(p['start_after'], self.wait_for_recorder)
        self.announced: set[str] = set()
        self.recorded = -1            # the recorder's last acknowledged step
        self._to_open: int | None = None
        self._wall_start = 0.0
        self.create_subscription(String, topics.GRAPH_READY.name, self._on_announcement,
                                 announcement_subscription_qos())
        if self.wait_for_recorder:
            self.create_subscription(Int64, topics.RECORD_PROGRESS.name, self._on_progress,
                                     announcement_qos())
        self.free = p['sync'] == 'free'
        self._latest: dict[str, Any] = {}
        self._pacer = None
        if self.real_time_factor > 0.0:
            period = max(self.dt / self.real_time_factor / 4.0, 1e-4)
            self._pacer = self.create_timer(period, self._try_open,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))

    # --- what step k waits for ------------------------------------------------------------
    def _on_announcement(self, msg: String) -> None:
        self.announced.add(msg.data)
        self._try_open()

    def _on_progress(self, msg: Int64) -> None:
        if msg.data > self.recorded:
            self.recorded = msg.data
            self._try_open()

    def on_ready(self) -> None:
        self._to_open = 0
        self._try_open()

    # --- free running ---------------------------------------------------------------------
    def offer(self, topic: Topic, key: str, k: int, value: Any, raw: bytes = b'') -> None:
        if not self.free:
            super().offer(topic, key, k, value, raw)
            return
        self._latest[key] = value       # zero-order hold: the newest message wins

    def _free_step(self) -> None:
        """One step with the held inputs, once the step before is open and they are in."""
        k = self.expected_step
        if (self._to_open is not None or self.finished or self.failure is not None
                or len(self._latest) < len(self.spec.inputs)):
            return
        if time.monotonic() < self._wall_start + (k + 1) * self.dt / self.real_time_factor:
            return
        self._run_step(k, dict(self._latest))

    def after_step(self, k: int) -> None:
        self._to_open = k + 1
        self._try_open()

    def _blocked_by(self, k: int) -> str | None:
        if k == 0:
            missing = sorted(self.awaited - self.announced)
            if missing:
                return 'graph_ready from ' + ', '.join(missing)
        if self.wait_for_recorder and k - self.recorded > MAX_LEAD:
            return f'{self.resolve_topic_name(topics.RECORD_PROGRESS.name)} >= {k - MAX_LEAD}'
        if self.real_time_factor > 0.0 and k > 0:
            if time.monotonic() < self._wall_start + k * self.dt / self.real_time_factor:
                return 'the real-time pace'
        return None

    def _try_open(self) -> None:
        if self.free and self._to_open is None:
            self._free_step()
            return
        k = self._to_open
        if k is None or self.failure is not None:
            return
        blocked = self._blocked_by(k)
        if blocked is not None:
            self.waiting_for = None if blocked == 'the real-time pace' else blocked
            return
        if k == 0:
            self._wall_start = time.monotonic()
            self.get_logger().info('every node is matched: step 0')
        self.waiting_for = None
        self._to_open = None
        self._last_progress = time.monotonic()
        self.publish_lead(k)


def main(args: list[str] | None = None) -> int:
    """Run the plant alone (``ros2 run quad_sim plant``); exit 3 when the vehicle diverges."""
    return run_node(PlantNode, 'plant', args)


if __name__ == '__main__':
    sys.exit(main())
