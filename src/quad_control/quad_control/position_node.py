"""The position controller node: the lockstep node of ``graph.POSITION_CONTROLLER`` (inputs,
outputs and core from the node table)."""
from __future__ import annotations

import sys
from typing import Any

from quad_common import graph
from quad_common.samples import AttitudeSetpoint
from quad_ros.lockstep import LockstepNode
from quad_ros.node_main import run_node


class PositionNode(LockstepNode):
    """See ``graph.POSITION_CONTROLLER``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(graph.POSITION_CONTROLLER, **kwargs)

    def safe_outputs(self, k: int) -> dict[str, Any]:
        """Free running on stale odometry: level attitude, hover thrust, yaw 0."""
        hover = self.params['mass'] * self.params['gravity']
        return {'attitude_setpoint': AttitudeSetpoint(0.0, 0.0, 0.0, hover)}


def main(args: list[str] | None = None) -> int:
    """Run the node alone (``ros2 run quad_control position_controller``)."""
    return run_node(PositionNode, 'position_controller', args)


if __name__ == '__main__':
    sys.exit(main())
