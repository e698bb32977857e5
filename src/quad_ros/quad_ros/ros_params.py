"""Declare a node's parameters from the node table (``graph.parameter_specs``), validate them.

Every node calls :func:`declare_and_validate` once in its constructor::

    values = declare_and_validate(self, 'plant')

Each spec is declared with a ``ParameterDescriptor`` (description with unit and allowed range,
``FloatingPointRange`` / ``IntegerRange`` where the spec has bounds, ``additional_constraints``,
read-only unless listed in ``mutable``) and a static type: ``float`` -> DOUBLE,
``int`` -> INTEGER, ``bool`` -> BOOL, ``str`` -> STRING, ``float_list`` -> DOUBLE_ARRAY.

An override of a convertible type is accepted and converted (``mass:=1`` or ``mass: 1`` in a
YAML file gives the DOUBLE 1.0; ``[0, 0, 0]`` gives a DOUBLE_ARRAY; ``horizon_z: 10.0`` gives
the INTEGER 10): the parameter is first declared dynamically typed to read whatever the user
gave, the value goes through ``ParamSpec.validate``, and the parameter is re-declared with its
static type and the converted value (public rclpy API only).  Values are then cross-checked with
``graph.node_parameters``.  Any ``ParameterError`` is logged as one line and raised as
:class:`InvalidParametersExit` (a ``SystemExit`` with code 2 whose ``str`` is the message, which
names the parameter, the value and the allowed range).

Parameters named in ``mutable`` may be set at run time; an on-set callback validates each new
value against its spec and the node's cross checks and rejects invalid ones with the same
message.  Read them back with ``node.get_parameter(name).value``.
"""
from __future__ import annotations

import array
import sys
from typing import Any, Collection

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.node import Node

from quad_common import graph
from quad_common.exit_codes import BAD_INPUT
from quad_common.parameters import VEHICLE, ParameterError, ParamSpec

_INT64_MIN = -2 ** 63
_INT64_MAX = 2 ** 63 - 1

_ROS_TYPES = {
    'float': ParameterType.PARAMETER_DOUBLE,
    'int': ParameterType.PARAMETER_INTEGER,
    'bool': ParameterType.PARAMETER_BOOL,
    'str': ParameterType.PARAMETER_STRING,
    'float_list': ParameterType.PARAMETER_DOUBLE_ARRAY,
}

_VEHICLE = {p.name for p in VEHICLE}

#: Parameters that rclpy itself declares (or that ROS tooling passes) and that are not ours.
_ROS_OWN = ('use_sim_time', 'start_type_description_service')


class InvalidParametersExit(SystemExit):
    """Exit code 2 with a one-line message (``str(exc)``); ``error`` is the ParameterError."""

    def __init__(self, message: str, error: ParameterError | None = None) -> None:
        super().__init__(BAD_INPUT)
        self.message = message
        self.error = error

    def __str__(self) -> str:
        return self.message


def descriptor_for(spec: ParamSpec, read_only: bool = True) -> ParameterDescriptor:
    """The static ``ParameterDescriptor`` of ``spec``; a read-only one says why."""
    unit = f' [{spec.unit}]' if spec.unit else ''
    why = ''
    if read_only:
        why = (' (read-only: a vehicle constant, fixed for the run)' if spec.name in _VEHICLE
               else ' (read-only: fixed for the run)')
    d = ParameterDescriptor(
        name=spec.name,
        type=_ROS_TYPES[spec.type],
        description=f'{spec.description}{unit}{why}',
        additional_constraints=spec.allowed(),
        read_only=read_only,
    )
    if spec.low is not None or spec.high is not None:
        if spec.type == 'float':
            d.floating_point_range = [FloatingPointRange(
                from_value=-sys.float_info.max if spec.low is None else float(spec.low),
                to_value=sys.float_info.max if spec.high is None else float(spec.high),
                step=0.0)]
        elif spec.type == 'int':
            d.integer_range = [IntegerRange(
                from_value=_INT64_MIN if spec.low is None else int(spec.low),
                to_value=_INT64_MAX if spec.high is None else int(spec.high),
                step=0)]
    return d


def ros_value(spec: ParamSpec, value: Any) -> Any:
    """A validated value in the Python type rclpy maps to the spec's static ROS type."""
    if spec.type == 'float_list':
        return [float(v) for v in value]
    if spec.type == 'float':
        return float(value)
    if spec.type == 'int':
        return int(value)
    return value


def _fail(node: Node, err: ParameterError) -> InvalidParametersExit:
    node.get_logger().fatal(str(err))
    message = f'{node.get_name()}: {err}'
    return InvalidParametersExit(message, err)


def _python_value(value: Any) -> Any:
    """rclpy array values (``array.array``, tuples) as lists; everything else unchanged."""
    if isinstance(value, (list, tuple, array.array)):
        return list(value)
    return value


def _declare_one(node: Node, spec: ParamSpec, read_only: bool) -> Any:
    """Declare ``spec`` (static type, converted override); return the validated value."""
    probe = node.declare_parameter(
        spec.name, ros_value(spec, spec.default), ParameterDescriptor(dynamic_typing=True))
    given = _python_value(probe.value)
    node.undeclare_parameter(spec.name)
    value = spec.validate(given)  # raises ParameterError naming value and allowed range
    node.declare_parameter(spec.name, ros_value(spec, value), descriptor_for(spec, read_only),
                           ignore_override=True)
    return value


def declare_and_validate(node: Node, node_name_key: str,
                         mutable: Collection[str] = ()) -> dict[str, Any]:
    """Declare every parameter of node ``node_name_key`` of the node table on ``node``, return
    the validated, cross-checked values by name; raise :class:`InvalidParametersExit` (code 2)."""
    specs = graph.parameter_specs(node_name_key)
    unknown = set(mutable) - {s.name for s in specs}
    if unknown:
        raise ValueError(f'mutable names not declared by {node_name_key}: {sorted(unknown)}')
    values: dict[str, Any] = {}
    try:
        for spec in specs:
            values[spec.name] = _declare_one(node, spec, read_only=spec.name not in mutable)
        graph.cross_check(node_name_key, values)
    except ParameterError as err:
        raise _fail(node, err) from None

    _warn_unknown_overrides(node)

    if mutable:
        index = {s.name: s for s in specs}

        def on_set(params) -> SetParametersResult:
            proposed = {n: node.get_parameter(n).value for n in index}
            try:
                for p in params:
                    spec = index.get(p.name)
                    if spec is None:
                        continue
                    proposed[p.name] = spec.validate(_python_value(p.value))
                graph.cross_check(node_name_key, proposed)
            except ParameterError as err:
                return SetParametersResult(successful=False, reason=str(err))
            return SetParametersResult(successful=True)

        node.add_on_set_parameters_callback(on_set)
    return values


def _warn_unknown_overrides(node: Node) -> None:
    """Warn about overrides that name no parameter of the whole graph (likely typos).

    Overrides meant for other nodes (a ``/**:`` YAML file sets all of them) are not reported.
    rclpy has no public accessor for the overrides, so this is best effort.
    """
    overrides = getattr(node, '_parameter_overrides', None)
    if not isinstance(overrides, dict):
        return
    known = set(graph.all_parameter_specs())
    for name in sorted(overrides):
        if name in known or name in _ROS_OWN or '.' in name:
            continue
        node.get_logger().warning(f"parameter override '{name}' matches no parameter of the "
                                  'graph (typo?); ignored')
