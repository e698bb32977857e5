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
=================  ====================================  ===================================

Each ``step`` is called once per simulation step, in step order, with plain floats (the named
tuples of ``samples``); implementations keep whatever state they need.  No ROS import.
"""
from __future__ import annotations

from typing import Any, Mapping, Protocol, runtime_checkable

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


class Factory(Protocol):
    """How a registry builds an implementation: from the host node's parameters."""

    def __call__(self, params: Params) -> Any:
        ...
