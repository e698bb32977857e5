"""The contracts between a node and its core, and between ``run_node`` and its node, hold for
the stack's own classes: every core of the node table keeps ``LockstepCore`` (the plant's with
its own ``lead`` and the sensor model's covariances), the controllers take run-time changes,
and an object that does not keep ``RunnableNode`` is refused by ``run_node`` in one line."""
from __future__ import annotations

import pytest

from quad_bringup import scenario
from quad_common import graph
from quad_common.interfaces import CoreBase, CoreError, LockstepCore
from quad_ros.lockstep import LockstepNode
from quad_ros.node_main import RunnableNode, RunState, checked_node
from quad_viz.visualizer_node import VisualizerNode


@pytest.fixture(scope='module')
def paper() -> dict:
    return scenario.load([scenario.scenario_path('paper')])


@pytest.mark.parametrize('spec', graph.LOCKSTEP_NODES, ids=lambda s: s.name)
def test_every_core_of_the_node_table_keeps_the_contract(spec, paper):
    core = graph.build_core(spec, paper[spec.name])
    assert isinstance(core, LockstepCore)
    assert core.failure is None
    assert core.takes_updates == (spec in (graph.POSITION_CONTROLLER,
                                           graph.ATTITUDE_CONTROLLER))
    if spec.lead_outputs:
        assert type(core).lead is not CoreBase.lead
        assert set(core.lead(0)) == {t.key for t in spec.lead_outputs}


def test_the_plants_odometry_carries_the_sensor_models_covariances(paper):
    noisy = {**paper['plant'], 'sensor_model': 'noisy', 'sensor_position_noise': 0.5}
    core = graph.build_core(graph.PLANT, noisy)
    pose, twist = core.covariances('odometry')
    assert len(pose) == len(twist) == 36 and pose[0] == 0.25 and twist[0] == 0.0
    assert core.covariances('ground_truth') is None


def test_the_nodes_run_node_runs_keep_its_contract():
    assert issubclass(LockstepNode, RunState) and issubclass(VisualizerNode, RunState)


class NotANode:
    finished = False
    failure = None


def test_run_node_refuses_an_object_that_does_not_keep_its_contract_in_one_line():
    with pytest.raises(CoreError) as err:
        checked_node(NotANode(), 'toy')
    assert str(err.value) == ('NotANode lacks failure_code, params, output_publishers, close '
                              'of quad_ros.node_main.RunnableNode (derive from RunState)')
    state = RunState()
    assert isinstance(state, RunnableNode) and checked_node(state, 'toy') is state
