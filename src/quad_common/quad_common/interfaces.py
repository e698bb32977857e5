"""The roles of the stack, each one declared interface (``typing.Protocol``).

Every implementation of a role is a class built from the validated parameters of the node
that hosts it (``cls(params)``, a mapping from parameter name to value) and registered, with
its parameter specs, in the role's registry (see ``registry`` and docs/architecture.md):

=================  ====================================  ===================================
role               registry                              host (node / no-ROS loop)
=================  ====================================  ===================================
wind model         ``quad_wind.models.WIND_MODELS``      wind (``wind_model``)
reference          ``quad_control.references.REFERENCES``  reference (``trajectory``)
position law       ``quad_control.laws.POSITION_LAWS``   position_controller
                                                         (``position_controller``)
attitude law       ``quad_control.laws.ATTITUDE_LAWS``   attitude_controller
                                                         (``attitude_controller``)
sensor model       ``quad_sim.sensors.SENSORS``          plant (``sensor_model``)
metric             ``quad_analysis.metrics.METRICS``     launcher, quad-analyze, sweep
lockstep core      node table (``NodeSpec.core``)        its node, the no-ROS loop
=================  ====================================  ===================================

Each ``step`` is called once per simulation step, in step order, with plain floats (the named
tuples of ``samples``); implementations keep whatever state they need.  No ROS import.
"""
from __future__ import annotations

from typing import Any, ClassVar, Mapping, Protocol, runtime_checkable

from .measurement import Measurement
from .samples import (
    AttitudeCommand,
    AttitudeSetpoint,
    OdometryRow,
    ReferenceSample,
    Vec3,
    WindSample,
)

Params = Mapping[str, Any]
#: The 6x6 pose and twist covariances of an odometry (row-major, 36 numbers each).
Covariances = tuple[tuple[float, ...], tuple[float, ...]]


@runtime_checkable
class WindModel(Protocol):
    """Wind at the vehicle for step time ``t`` from its (true) position and velocity (world)."""

    def step(self, t: float, position: Vec3, velocity: Vec3) -> WindSample:
        ...


@runtime_checkable
class Reference(Protocol):
    """A reference trajectory with analytic derivatives."""

    def at(self, t: float) -> ReferenceSample:
        ...


@runtime_checkable
class PositionLaw(Protocol):
    """Measured state + reference -> attitude set-point and thrust.

    ``disturbance`` is the position observers' estimate of the total disturbance per axis
    (x, y, z in m/s^2, world), or zeros when ``eso_enabled`` is false; a law may ignore it.
    The observers are fed the returned thrust along the measured thrust axis.
    """

    def step(self, meas: Measurement, ref: ReferenceSample, disturbance: Vec3
             ) -> AttitudeSetpoint:
        ...

    def update(self, params: Params) -> None:
        """Run-time changes of the host's mutable parameters, applied from the next step."""
        ...


@runtime_checkable
class AttitudeLaw(Protocol):
    """Measured state + attitude set-point -> control (thrust passed through, moments).

    ``disturbance`` is the attitude observers' estimate per angle (rad/s^2), or zeros when
    ``eso_enabled`` is false.  The returned ``virtual`` input (eq 27 coordinates) feeds them.
    """

    def step(self, meas: Measurement, setpoint: AttitudeSetpoint, disturbance: Vec3
             ) -> AttitudeCommand:
        ...

    def update(self, params: Params) -> None:
        """Run-time changes of the host's mutable parameters, applied from the next step."""
        ...


@runtime_checkable
class SensorModel(Protocol):
    """Ground truth -> what the sensors report for step ``k`` (same 13 odometry numbers).

    ``covariance`` gives the 6x6 pose and twist covariances (row-major, 36 numbers each) that
    the published ``nav_msgs/Odometry`` carries.
    """

    covariance: tuple[tuple[float, ...], tuple[float, ...]]

    def measure(self, k: int, truth: OdometryRow) -> OdometryRow:
        ...


@runtime_checkable
class LockstepCore(Protocol):
    """The pure part of a lockstep node (``graph.NodeSpec.core``), built as ``cls(params)``
    from the node's validated parameters; the node, the no-ROS loop and any other engine use
    only these members.

    ``step`` is the one every core writes.  The others are hooks whose defaults ``CoreBase``
    holds (derive from it and override what the core has); ``lead`` is required of the core
    of a node with lead outputs (the plant), which ``check_core`` enforces when it is built.
    """

    #: True when ``update`` takes run-time changes of the node's mutable parameters (the node
    #: then declares them mutable); default False
    takes_updates: ClassVar[bool]
    #: why the run cannot go on, set by a step (the node ends with exit code 3); default None
    failure: str | None

    def __init__(self, params: Params) -> None:
        """Built from the node's validated parameters."""
        ...

    def step(self, k: int, inputs: Mapping[str, Any]) -> Mapping[str, Any]:
        """The outputs of step ``k`` (by topic key) from its inputs (by topic key)."""
        ...

    def lead(self, k: int) -> Mapping[str, Any]:
        """The lead outputs of step ``k``, before any input of it (the plant's state)."""
        ...

    def update(self, params: Params) -> None:
        """Run-time changes of the mutable parameters, applied from the next step."""
        ...

    def covariances(self, key: str) -> Covariances | None:
        """The covariances an odometry output ``key`` carries (None: zeros)."""
        ...


class CoreBase:
    """The defaults of ``LockstepCore``'s optional hooks: no lead outputs, no run-time
    changes, never a failure, zero covariances."""

    takes_updates: ClassVar[bool] = False
    failure: str | None = None

    def lead(self, k: int) -> Mapping[str, Any]:
        """No lead outputs (only the core of a node with lead outputs overrides this)."""
        return {}

    def update(self, params: Params) -> None:
        """No mutable parameters: nothing changes at run time."""

    def covariances(self, key: str) -> Covariances | None:
        """Zero covariances."""
        return None


class CoreError(TypeError):
    """A lockstep core class that does not keep ``LockstepCore``; the message is one line."""


#: The members of ``LockstepCore``, each declared on the core's class.
CORE_MEMBERS = ('step', 'lead', 'update', 'covariances', 'takes_updates', 'failure')


def check_core(cls: type, where: str, lead: bool = False) -> None:
    """Refuse (``CoreError``, one line) a core class that lacks a member of ``LockstepCore``,
    or, with ``lead`` (its node has lead outputs), whose ``lead`` is ``CoreBase``'s."""
    missing = [m for m in CORE_MEMBERS if not hasattr(cls, m)]
    if lead and not missing and getattr(cls, 'lead') is CoreBase.lead:
        missing.append('lead (its node has lead outputs)')
    if missing:
        raise CoreError(f'{where}: core {cls.__module__}.{cls.__qualname__} lacks '
                        f'{", ".join(missing)} of quad_common.interfaces.LockstepCore '
                        '(derive from CoreBase for the optional hooks)')


class Factory(Protocol):
    """How a registry builds an implementation: from the host node's parameters."""

    def __call__(self, params: Params) -> Any:
        ...
