"""Reference trajectories with analytic derivatives (registry ``REFERENCES``; the paper's
helix of section 5 by default) and the reference node's parameters.

A trajectory implements ``quad_common.interfaces.Reference``: ``at(t)`` gives position,
velocity, acceleration (world, m, m/s, m/s^2), yaw and yaw rate.  To add one, write its class
(built from the reference node's parameters) with its parameter specs and register it below
with one line; ``trajectory`` selects it.
"""
from __future__ import annotations

import math
from typing import Any, Mapping

from quad_common.interfaces import Reference
from quad_common.parameters import ParameterError, float_spec, list_spec, register_group, str_spec
from quad_common.registry import Registry
from quad_common.samples import ReferenceSample

from . import missions

REFERENCES: Registry[Reference] = Registry('reference trajectory', Reference)

HELIX_PARAMETERS = (
    float_spec('helix_radius', 0.5, 'helix radius (paper: 0.5)', 'm', 0.0, 1e3),
    float_spec('helix_z_mean', 3.0, 'helix mean altitude (paper: 3)', 'm', 0.0, 1e4),
    float_spec('helix_z_amplitude', 2.0, 'helix altitude amplitude (paper: 2)', 'm', 0.0, 1e4),
    float_spec('helix_rate', math.pi / 20.0, 'helix angular rate (paper: pi/20)', 'rad/s', 0.0,
               100.0),
)
HOVER_POSITION = list_spec('hover_position', (0.5, 0.0, 3.0), "set-point of 'hover', target of "
                           "'step', centre of 'figure8'", 'm', -1e4, 1e4, 3)
STEP_TIME = float_spec('step_time', 5.0, "time of the 'step' reference", 's', 0.0, 1e6)
FIGURE8_PARAMETERS = (
    HOVER_POSITION,
    float_spec('figure8_size', 1.0, "half-width of the 'figure8' reference", 'm', 0.0, 1e3),
    float_spec('figure8_rate', math.pi / 10.0, "angular rate of the 'figure8' reference",
               'rad/s', 0.0, 100.0),
)


class Helix:
    """x = r cos(w t), y = r sin(w t), z = z0 - a cos(w t) (paper: r 0.5, z0 3, a 2, w pi/20)."""

    def __init__(self, p: Mapping[str, Any]) -> None:
        self.radius, self.z_mean = p['helix_radius'], p['helix_z_mean']
        self.amplitude, self.rate = p['helix_z_amplitude'], p['helix_rate']

    def at(self, t: float) -> ReferenceSample:
        w, r, a = self.rate, self.radius, self.amplitude
        cw, sw = math.cos(w * t), math.sin(w * t)
        w2 = w * w
        return ReferenceSample(r * cw, r * sw, self.z_mean - a * cw,
                               -r * w * sw, r * w * cw, a * w * sw,
                               -r * w2 * cw, -r * w2 * sw, a * w2 * cw,
                               0.0, 0.0)


class Hover:
    """Hold ``hover_position``."""

    def __init__(self, p: Mapping[str, Any]) -> None:
        x, y, z = p['hover_position']
        self.sample = ReferenceSample(x, y, z, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def at(self, t: float) -> ReferenceSample:
        return self.sample


class Step:
    """Hold the helix start (r, 0, z0 - a) until ``step_time``, then ``hover_position``."""

    def __init__(self, p: Mapping[str, Any]) -> None:
        self.time = p['step_time']
        self.hover = Hover(p)
        self.before = ReferenceSample(p['helix_radius'], 0.0,
                                      p['helix_z_mean'] - p['helix_z_amplitude'],
                                      0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def at(self, t: float) -> ReferenceSample:
        return self.hover.sample if t >= self.time else self.before


class Figure8:
    """Lemniscate of Gerono around ``hover_position``: x = s sin(w t), y = s sin(2 w t)/2."""

    def __init__(self, p: Mapping[str, Any]) -> None:
        self.centre = p['hover_position']
        self.size, self.rate = p['figure8_size'], p['figure8_rate']

    def at(self, t: float) -> ReferenceSample:
        x0, y0, z0 = self.centre
        s, w = self.size, self.rate
        sw, cw = math.sin(w * t), math.cos(w * t)
        s2, c2 = math.sin(2 * w * t), math.cos(2 * w * t)
        return ReferenceSample(x0 + s * sw, y0 + 0.5 * s * s2, z0,
                               s * w * cw, s * w * c2, 0.0,
                               -s * w * w * sw, -2.0 * s * w * w * s2, 0.0,
                               0.0, 0.0)


#: Limits of the speed-timed waypoints and of every mission received over ROS.
MISSION_LIMITS = (
    float_spec('max_speed', 1.0, "speed limit of 'waypoints' timed by 'speed' and of the "
               'goals and paths received over ROS', 'm/s', 0.01, 100.0),
    float_spec('max_acceleration', 2.0, "acceleration limit of 'waypoints' timed by 'speed' "
               'and of the goals and paths received over ROS', 'm/s^2', 0.01, 100.0),
    float_spec('max_yaw_rate', 1.0, "yaw-rate limit of 'waypoints' timed by 'speed' and of the "
               'goals and paths received over ROS', 'rad/s', 0.01, 100.0),
)
WAYPOINT_PARAMETERS = (
    list_spec('waypoints', (0.5, 0.0, 1.0, 0.0), "'waypoints': x, y, z, yaw of each waypoint, "
              'one after the other (4 numbers a waypoint, world frame; the reference starts at '
              'rest at the first)', 'm, rad', -1e4, 1e4),
    str_spec('waypoint_timing', 'speed', "'waypoints': 'speed' (rest-to-rest minimum-jerk legs "
             "within max_speed, max_acceleration, max_yaw_rate) or 'times' (through each "
             'waypoint at its waypoint_times entry)', ('speed', 'times')),
    list_spec('waypoint_times', (0.0,), "'waypoints' with waypoint_timing 'times': the time of "
              'each waypoint, one per waypoint, increasing (the first is held until its time)',
              's', 0.0, 1e6),
    *MISSION_LIMITS,
)


def mission_limits(p: Mapping[str, Any]) -> missions.Limits:
    """The mission limits of the reference node's parameters."""
    return missions.Limits(p['max_speed'], p['max_acceleration'], p['max_yaw_rate'])


def waypoint_mission(p: Mapping[str, Any]) -> missions.WaypointMission:
    """The mission of the ``waypoints`` parameters; ParameterError names what is wrong."""
    flat = p['waypoints']
    if len(flat) % 4:
        raise ParameterError('waypoints', list(flat), f'groups of 4 numbers x, y, z, yaw '
                             f'(got {len(flat)} numbers)')
    points = tuple(tuple(flat[i:i + 4]) for i in range(0, len(flat), 4))
    times = None
    if p['waypoint_timing'] == 'times':
        times = tuple(p['waypoint_times'])
        if len(times) != len(points):
            raise ParameterError('waypoint_times', list(times), f'one time per waypoint: '
                                 f'{len(points)} numbers (got {len(times)})')
        for i in range(1, len(times)):
            if times[i] <= times[i - 1]:
                raise ParameterError('waypoint_times', list(times),
                                     f'increasing times (entry {i}, {times[i]:g} s, is not '
                                     f'after {times[i - 1]:g} s)')
    return missions.WaypointMission(points, times)


def check_waypoints(p: Mapping[str, Any]) -> None:
    """With ``trajectory: waypoints``, the waypoint parameters make a mission."""
    if p.get('trajectory') == 'waypoints':
        waypoint_mission(p)


class Waypoints:
    """The mission of the ``waypoints`` parameters (``quad_control.missions``)."""

    def __init__(self, p: Mapping[str, Any]) -> None:
        self.plan = missions.start_plan(waypoint_mission(p), mission_limits(p))

    def at(self, t: float) -> ReferenceSample:
        return self.plan.at(t)


REFERENCES.register('helix', Helix, HELIX_PARAMETERS, "the paper's helix (section 5)")
REFERENCES.register('hover', Hover, (HOVER_POSITION,), 'hold hover_position')
REFERENCES.register('step', Step, (*HELIX_PARAMETERS, HOVER_POSITION, STEP_TIME),
                    'helix start, then hover_position from step_time')
REFERENCES.register('figure8', Figure8, FIGURE8_PARAMETERS, 'figure-eight around hover_position')
REFERENCES.register('waypoints', Waypoints, WAYPOINT_PARAMETERS,
                    'minimum-jerk plan through waypoints (timed, or within speed limits)',
                    (check_waypoints,))

TRAJECTORY = REFERENCES.selector('trajectory', 'helix', "reference ('helix': the paper's)")

# MISSION_LIMITS come with 'waypoints', which is always registered: every trajectory takes
# missions over ROS (reference_core), and they read the limits
register_group('reference', lambda: (TRAJECTORY, *REFERENCES.parameter_specs()),
               lambda: REFERENCES.checks())
