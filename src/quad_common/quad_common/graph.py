"""The node table: every node of the graph, its executable, parameters, inputs and outputs.

This one table is what the launcher starts, what the in-process graph builds, what the no-ROS
loop steps (in ``STEP_ORDER``, derived here from the inputs and outputs), what each node
subscribes and publishes, which parameters each node declares, what setup.py's entry points
are checked against and what docs/topics.md's tables say.  No ROS import.

One lockstep round ``k``: the plant publishes its *lead* outputs of step ``k`` (/clock and the
odometry), every other node answers once it holds all its inputs of step ``k``, and the plant,
once it holds the control and the wind of step ``k``, publishes what it applied over the step
and integrates to ``k + 1``.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from . import topics
from .interfaces import LockstepCore, check_core
from .parameters import ParameterError, ParamSpec, group, resolve
from .topics import Topic


@dataclass(frozen=True)
class NodeSpec:
    """One node of the graph."""

    name: str
    package: str
    executable: str
    #: ``python -m`` module of the executable (its ``main``)
    module: str
    #: ``module:Class`` of the rclpy node (constructed with Node keyword arguments)
    node_class: str
    #: names of the parameter groups the node declares (``parameters.group``)
    parameter_groups: tuple[str, ...]
    #: modules whose import registers those groups and the implementations behind them
    registries: tuple[str, ...]
    inputs: tuple[Topic, ...] = ()
    #: outputs of step k published before the inputs of step k arrive (the plant's state)
    lead_outputs: tuple[Topic, ...] = ()
    outputs: tuple[Topic, ...] = ()
    #: ``module:Class`` of the pure lockstep core (no ROS); None for nodes outside the round
    core: str | None = None
    description: str = ''
    #: bookkeeping topics the node reads besides its step inputs (start-up, progress)
    side_inputs: tuple[Topic, ...] = ()

    @property
    def lockstep(self) -> bool:
        return self.core is not None

    @property
    def all_outputs(self) -> tuple[Topic, ...]:
        return self.lead_outputs + self.outputs


T = topics

PLANT = NodeSpec(
    'plant', 'quad_sim', 'plant', 'quad_sim.plant_node', 'quad_sim.plant_node:PlantNode',
    ('vehicle', 'plant', 'lockstep'), ('quad_sim.params',),
    inputs=(T.CONTROL, T.WIND_VELOCITY), lead_outputs=(T.CLOCK, T.GROUND_TRUTH, T.ODOMETRY),
    outputs=(T.WIND_WRENCH, T.ROTOR_SPEEDS), core='quad_sim.plant_core:PlantCore',
    description='rigid body, rotors (wind inflow, drag, motor lag), mixer, sensor model; owns '
                '/clock',
    side_inputs=(T.GRAPH_READY, T.RECORD_PROGRESS))
WIND = NodeSpec(
    'wind', 'quad_wind', 'wind', 'quad_wind.wind_node', 'quad_wind.wind_node:WindNode',
    ('wind', 'lockstep'), ('quad_wind.models',),
    inputs=(T.GROUND_TRUTH,), outputs=(T.WIND_VELOCITY,), core='quad_wind.wind_core:WindCore',
    description='wind model (Dryden turbulence by default) at the true position and velocity')
REFERENCE = NodeSpec(
    'reference', 'quad_control', 'reference', 'quad_control.reference_node',
    'quad_control.reference_node:ReferenceNode', ('reference', 'lockstep'),
    ('quad_control.references',), inputs=(T.CLOCK,), outputs=(T.REFERENCE,),
    core='quad_control.reference_core:ReferenceCore',
    description='reference trajectory (helix, waypoints, missions)',
    side_inputs=T.MISSIONS)
POSITION_CONTROLLER = NodeSpec(
    'position_controller', 'quad_control', 'position_controller', 'quad_control.position_node',
    'quad_control.position_node:PositionNode', ('vehicle', 'position_controller', 'lockstep'),
    ('quad_control.laws',), inputs=(T.ODOMETRY, T.REFERENCE),
    outputs=(T.ATTITUDE_SETPOINT, T.POSITION_OBSERVER),
    core='quad_control.position:PositionCore',
    description='position observers and law (the paper\'s ESO-MPC by default)')
ATTITUDE_CONTROLLER = NodeSpec(
    'attitude_controller', 'quad_control', 'attitude_controller', 'quad_control.attitude_node',
    'quad_control.attitude_node:AttitudeNode', ('vehicle', 'attitude_controller', 'lockstep'),
    ('quad_control.laws',), inputs=(T.ODOMETRY, T.ATTITUDE_SETPOINT),
    outputs=(T.CONTROL, T.ATTITUDE_OBSERVER), core='quad_control.attitude:AttitudeCore',
    description='attitude observers and law (the paper\'s FL + ESO-MPC by default)')
RECORDER = NodeSpec(
    'recorder', 'quad_recording', 'recorder', 'quad_recording.recorder_node',
    'quad_recording.recorder_node:RecorderNode', ('recorder',), ('quad_recording.params',),
    inputs=topics.ALL, outputs=(T.GRAPH_READY, T.RECORD_PROGRESS),
    description='writes every topic of the graph to a rosbag2 bag')
VISUALIZER = NodeSpec(
    'visualizer', 'quad_viz', 'visualizer', 'quad_viz.visualizer_node',
    'quad_viz.visualizer_node:VisualizerNode', ('vehicle', 'lockstep', 'visualizer'),
    ('quad_viz.params',),
    inputs=(T.GROUND_TRUTH, T.REFERENCE, T.ROTOR_SPEEDS, T.WIND_VELOCITY),
    outputs=(T.VIZ_PATH, T.VIZ_REFERENCE_PATH, T.VIZ_MARKERS, T.TF),
    description='paths, vehicle and wind markers (and /tf where tf2_msgs is importable) in '
                'world for RViz and Foxglove, every publish_every_steps steps')

#: Every node: the lockstep round, then the sinks.
NODES: tuple[NodeSpec, ...] = (PLANT, WIND, REFERENCE, POSITION_CONTROLLER, ATTITUDE_CONTROLLER,
                               RECORDER, VISUALIZER)
BY_NAME = {n.name: n for n in NODES}
#: The nodes of one lockstep round.
LOCKSTEP_NODES = tuple(n for n in NODES if n.lockstep)
#: The node names whose parameters make up a scenario.
GRAPH_NODES = tuple(n.name for n in LOCKSTEP_NODES)


def _step_order(nodes: Sequence[NodeSpec]) -> tuple[NodeSpec, ...]:
    """Nodes ordered so that each comes after the producers of its inputs (lead outputs are
    available from the start of the round); ties keep table order."""
    available = {t for n in nodes for t in n.lead_outputs}
    left, order = list(nodes), []
    while left:
        ready = [n for n in left if all(t in available for t in n.inputs)]
        if not ready:
            raise ValueError('the node table has a cycle within one step: '
                             + ', '.join(n.name for n in left))
        node = ready[0]
        order.append(node)
        available.update(node.outputs)
        left.remove(node)
    return tuple(order)


#: The launcher's own listeners (``quad_bringup.inprocess``: Collector, ClockMonitor).
COLLECTOR_NAME, CLOCK_MONITOR_NAME = 'collector', 'clock_monitor'
#: Nodes that only listen to the step topics: a lockstep node's start-up gate never counts
#: them as the consumers of an output (``quad_ros.lockstep``).
SINK_NAMES = frozenset([*(n.name for n in NODES if not n.lockstep), COLLECTOR_NAME,
                        CLOCK_MONITOR_NAME])

#: The order in which the no-ROS loop runs the cores of one step (the graph's data order).
STEP_ORDER = _step_order(LOCKSTEP_NODES)


def node(name: str) -> NodeSpec:
    try:
        return BY_NAME[name]
    except KeyError:
        raise KeyError(f'no node {name!r} in the graph (nodes: {", ".join(BY_NAME)})') from None


def publisher_of(topic: Topic) -> NodeSpec | None:
    """The node that publishes ``topic`` (each topic has one)."""
    for n in NODES:
        if topic in n.all_outputs:
            return n
    return None


def subscribers_of(topic: Topic, include_sinks: bool = False) -> tuple[NodeSpec, ...]:
    """Lockstep nodes that subscribe ``topic`` (and the recorder with ``include_sinks``)."""
    return tuple(n for n in NODES if (topic in n.inputs or topic in n.side_inputs)
                 and (n.lockstep or include_sinks))


def import_object(path: str) -> Any:
    """``'package.module:Name'`` -> the object (the node table names classes this way)."""
    module, _, name = path.partition(':')
    return getattr(importlib.import_module(module), name)


def core_class(spec: NodeSpec) -> type[LockstepCore]:
    """The class of a lockstep node's core (``spec.core``), checked: ``interfaces.CoreError``
    (one line) when it does not keep ``LockstepCore``."""
    if spec.core is None:
        raise ValueError(f'node {spec.name} has no lockstep core')
    cls = import_object(spec.core)
    check_core(cls, f'node {spec.name}', lead=bool(spec.lead_outputs))
    return cls


def build_core(spec: NodeSpec, params: Mapping[str, Any]) -> LockstepCore:
    """The pure core of a lockstep node from its validated parameters (``core_class``)."""
    return core_class(spec)(params)


def required_topics() -> set[Topic]:
    """Topics the lockstep itself carries: consumed by a lockstep node or published by the
    plant.  A sink waits until it has matched their publishers before the run starts; the
    observers' topics are recorded when they exist but not waited for (a user's replacement
    node may publish none)."""
    return {t for t in topics.ALL if subscribers_of(t) or publisher_of(t) is PLANT}


def optional_topics() -> tuple[Topic, ...]:
    """Step topics that only sinks read (the observers' estimates): a user's replacement node
    may publish none, so a run with no message at all on one holds it as *absent*, not as a
    gap; one that was published and has a gap is still incomplete."""
    required = required_topics()
    return tuple(t for t in topics.STEP_TOPICS if t not in required)


def load_registries(spec: NodeSpec) -> None:
    """Import the modules that register ``spec``'s parameter groups."""
    for module in spec.registries:
        importlib.import_module(module)


def parameter_specs(name: str) -> tuple[ParamSpec, ...]:
    """Every parameter node ``name`` declares, each once, in group order."""
    spec = node(name)
    load_registries(spec)
    out: dict[str, ParamSpec] = {}
    for g in spec.parameter_groups:
        for p in group(g).specs():
            out.setdefault(p.name, p)
    return tuple(out.values())


def all_parameter_specs(names: Sequence[str] | None = None) -> dict[str, ParamSpec]:
    """Every parameter of the given nodes (default all), by name."""
    out: dict[str, ParamSpec] = {}
    for n in names or BY_NAME:
        for p in parameter_specs(n):
            out.setdefault(p.name, p)
    return out


def nodes_declaring(parameter: str) -> tuple[str, ...]:
    """Names of the nodes that declare ``parameter``."""
    return tuple(n for n in BY_NAME if any(p.name == parameter for p in parameter_specs(n)))


def cross_check(name: str, values: Mapping[str, Any]) -> None:
    """Run the cross-checks of every group of node ``name``; raise ParameterError."""
    for g in node(name).parameter_groups:
        for check in group(g).checks():
            check(values)


def node_parameters(name: str, values: Mapping[str, Any], strict: bool = False
                    ) -> dict[str, Any]:
    """Validated parameter values of node ``name`` (defaults where not given), cross-checked."""
    out = resolve(parameter_specs(name), values, strict=strict)
    cross_check(name, out)
    return out


__all__ = ['GRAPH_NODES', 'LOCKSTEP_NODES', 'NODES', 'NodeSpec', 'ParameterError', 'STEP_ORDER',
           'all_parameter_specs', 'build_core', 'core_class', 'cross_check', 'import_object',
           'load_registries', 'node', 'node_parameters', 'nodes_declaring', 'optional_topics',
           'parameter_specs', 'publisher_of', 'required_topics', 'subscribers_of']
