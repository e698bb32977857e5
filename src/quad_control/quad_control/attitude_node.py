"""The attitude controller node: the lockstep node of ``graph.ATTITUDE_CONTROLLER`` (inputs,
outputs and core from the node table)."""
from __future__ import annotations

import sys
from typing import Any

from quad_common import graph
from quad_common.samples import WrenchRow
from quad_ros.lockstep import LockstepNode
from quad_ros.node_main import run_node


class AttitudeNode(LockstepNode):
    """See ``graph.ATTITUDE_CONTROLLER``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(graph.ATTITUDE_CONTROLLER, **kwargs)

    def safe_outputs(self, k: int) -> dict[str, Any]:
        """Free running on stale odometry: hover thrust, no torque."""
        hover = self.params['mass'] * self.params['gravity']
        return {'control': WrenchRow(0.0, 0.0, hover, 0.0, 0.0, 0.0)}


def main(args: list[str] | None = None) -> int:
    """Run the node alone (``ros2 run quad_control attitude_controller``)."""
    return run_node(AttitudeNode, 'attitude_controller', args)


if __name__ == '__main__':
    sys.exit(main())
