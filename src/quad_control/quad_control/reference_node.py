"""The reference generator node: the lockstep node of ``graph.REFERENCE`` (inputs, outputs and
core from the node table)."""
from __future__ import annotations

import sys
from typing import Any

from quad_common import graph
from quad_ros.lockstep import LockstepNode
from quad_ros.node_main import run_node


class ReferenceNode(LockstepNode):
    """See ``graph.REFERENCE``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(graph.REFERENCE, **kwargs)


def main(args: list[str] | None = None) -> int:
    """Run the node alone (``ros2 run quad_control reference``)."""
    return run_node(ReferenceNode, 'reference', args)


if __name__ == '__main__':
    sys.exit(main())
