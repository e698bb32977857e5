"""Missions: piecewise quintic reference plans from waypoints, trajectory points or a goal.

Pure Python, no ROS import.  A ``Plan`` is a sequence of quintic segments in x, y, z and yaw
(yaw unwrapped, so it is continuous), then a hold of its final state.  Every segment is a
quintic Hermite polynomial: it matches position, velocity and acceleration at both ends, so
joined segments are continuous in all three (C2).  Three kinds of mission build one:

* **waypoints with times** (``WaypointMission(times=...)``): pass through each waypoint at its
  time; the velocity at an interior waypoint is the Catmull-Rom estimate
  (p[i+1] - p[i-1]) / (t[i+1] - t[i-1]), its acceleration zero; the last waypoint is reached
  at rest.  The times are the user's: the speed limits are not enforced on them.
* **waypoints under a speed limit** (``WaypointMission(times=None)``, and a **goal**, which is
  one such waypoint): rest-to-rest minimum-jerk legs (Flash and Hogan, J. Neurosci. 5(7),
  1985): x(s) = x0 + d (10 s^3 - 15 s^4 + 6 s^5), s = t / T.  Its peak speed is 15 d / (8 T)
  (at s = 1/2) and its peak acceleration 10 d / (sqrt(3) T^2) (at s = (3 - sqrt(3)) / 6), so
  ``rest_to_rest_duration`` takes T = max(15 d / (8 v_max), sqrt(10 d / (sqrt(3) a_max)),
  15 |dyaw| / (8 yaw_rate_max)) and the limits hold exactly.  The vehicle stops at each
  waypoint: slower than passing through, but the limits are guaranteed, not hoped for.  The
  first leg starts from the reference's current state, which may be moving: its duration is
  grown from the rest-to-rest value until sampled peaks are within the limits.
* **trajectory points** (``TrajectoryMission``): each point's position, velocity,
  acceleration, yaw and yaw rate are matched exactly at its time.  A last point that is not at
  rest is followed by a stop segment to rest.

Any mission starts at the time it is applied, ``t_now``, from the current state of the plan
it replaces (``plan_mission``): there is no jump in position, velocity or acceleration at the
join.  A timed mission (waypoint times, trajectory points) whose first time is not after
``t_now`` (a stamp in the past) is started from now: shifted later as a whole, so that its
first point comes as long after ``t_now`` as a rest-to-rest minimum-jerk segment within the
limits takes to reach it.  Times in the future are kept as given.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Sequence

from quad_common.finite import clamp
from quad_common.samples import ReferenceSample

#: Axes of a plan: x, y, z (m) and yaw (rad, unwrapped).
AXES = 4
Vec4 = tuple[float, float, float, float]
ZERO4: Vec4 = (0.0, 0.0, 0.0, 0.0)
#: Peak speed and acceleration of a rest-to-rest minimum-jerk segment over distance d in T:
#: 15 d / (8 T) and 10 d / (sqrt(3) T^2) (Flash and Hogan 1985).
PEAK_SPEED_FACTOR = 15.0 / 8.0
PEAK_ACCELERATION_FACTOR = 10.0 / math.sqrt(3.0)
#: Samples per segment when checking a segment's peaks against the limits.
FIT_SAMPLES = 128
#: The fit aims below the limits by this factor, so that peaks between samples stay within.
FIT_MARGIN = 0.98
#: Growth factor per fit iteration, and the most iterations.
FIT_GROWTH = 1.1
FIT_ITERATIONS = 80
#: Shortest segment (s): a shorter one would need unbounded derivatives.
MIN_DURATION = 0.05
#: What a mission may hold (more is refused as not sane).
MAX_POINTS = 10000
MAX_COORDINATE = 1e4
MAX_TIME = 1e6


class MissionError(ValueError):
    """A mission that cannot be flown (malformed or not sane); the message says why."""


@dataclass(frozen=True)
class Limits:
    """Speed, acceleration and yaw-rate limits of the speed-limited missions."""

    max_speed: float
    max_acceleration: float
    max_yaw_rate: float


@dataclass(frozen=True)
class State:
    """Position, velocity, acceleration of x, y, z, yaw at one time."""

    p: Vec4
    v: Vec4 = ZERO4
    a: Vec4 = ZERO4

    def sample(self) -> ReferenceSample:
        """As a reference of one step (yaw and yaw rate from the fourth axis)."""
        p, v, a = self.p, self.v, self.a
        return ReferenceSample(p[0], p[1], p[2], v[0], v[1], v[2], a[0], a[1], a[2], p[3], v[3])


@dataclass(frozen=True)
class WaypointMission:
    """Waypoints (x, y, z, yaw) with absolute times, or ``times=None`` for the speed limit."""

    points: tuple[Vec4, ...]
    times: tuple[float, ...] | None = None


@dataclass(frozen=True)
class TrajectoryPoint:
    """A trajectory point: time from the mission's base, position and yaw, their rates and
    accelerations (each (x, y, z, yaw))."""

    time: float
    p: Vec4
    v: Vec4 = ZERO4
    a: Vec4 = ZERO4


@dataclass(frozen=True)
class TrajectoryMission:
    """Points at ``base + point.time``; ``base=None`` means the time the mission is applied."""

    points: tuple[TrajectoryPoint, ...]
    base: float | None = None


@dataclass(frozen=True)
class GoalMission:
    """Go to (x, y, z, yaw) along one minimum-jerk segment within the limits."""

    point: Vec4


Mission = WaypointMission | TrajectoryMission | GoalMission


class Quintic:
    """x(t) = sum c_j (t - t0)^j, j = 0..5, per axis, on [t0, t0 + T]: the quintic Hermite
    segment matching position, velocity and acceleration at both ends."""

    __slots__ = ('t0', 'duration', 'coefficients', 'end')

    def __init__(self, t0: float, duration: float, start: State, end: State) -> None:
        if not duration > 0.0:
            raise MissionError(f'segment duration {duration!r} s: must be > 0')
        self.t0, self.duration = t0, duration
        #: the end state as given (what a plan holds after its last segment, exactly)
        self.end = end
        T = duration
        T2 = T * T
        T3 = T2 * T
        coefficients = []
        for i in range(AXES):
            p0, v0, a0 = start.p[i], start.v[i], start.a[i]
            p1, v1, a1 = end.p[i], end.v[i], end.a[i]
            h = p1 - p0
            c3 = (20.0 * h - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T2) / (2.0 * T3)
            c4 = (-30.0 * h + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T2) / (
                2.0 * T3 * T)
            c5 = (12.0 * h - 6.0 * (v1 + v0) * T + (a1 - a0) * T2) / (2.0 * T3 * T2)
            coefficients.append((p0, v0, 0.5 * a0, c3, c4, c5))
        self.coefficients = tuple(coefficients)

    @property
    def t1(self) -> float:
        return self.t0 + self.duration

    def state(self, t: float) -> State:
        """Position, velocity, acceleration at ``t`` (clamped to the segment)."""
        s = clamp(t - self.t0, 0.0, self.duration)
        p, v, a = [], [], []
        for c0, c1, c2, c3, c4, c5 in self.coefficients:
            p.append(c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5)))))
            v.append(c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5))))
            a.append(2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5)))
        return State(tuple(p), tuple(v), tuple(a))  # type: ignore[arg-type]

    def peaks(self, samples: int = FIT_SAMPLES) -> tuple[float, float, float]:
        """Sampled peak speed (3-D), acceleration (3-D) and |yaw rate| over the segment."""
        vmax = amax = wmax = 0.0
        for j in range(samples + 1):
            st = self.state(self.t0 + self.duration * j / samples)
            vmax = max(vmax, math.hypot(st.v[0], st.v[1], st.v[2]))
            amax = max(amax, math.hypot(st.a[0], st.a[1], st.a[2]))
            wmax = max(wmax, abs(st.v[3]))
        return vmax, amax, wmax


def _norm3(v: Sequence[float]) -> float:
    return math.hypot(v[0], v[1], v[2])


def rest_to_rest_duration(start: Vec4, end: Vec4, limits: Limits) -> float:
    """Shortest T of a rest-to-rest minimum-jerk segment within the limits (0 if no motion)."""
    d = math.hypot(end[0] - start[0], end[1] - start[1], end[2] - start[2])
    dyaw = abs(end[3] - start[3])
    return max(PEAK_SPEED_FACTOR * d / limits.max_speed,
               math.sqrt(PEAK_ACCELERATION_FACTOR * d / limits.max_acceleration),
               PEAK_SPEED_FACTOR * dyaw / limits.max_yaw_rate)


def fitted_segment(t0: float, start: State, end: State, limits: Limits,
                   duration: float | None = None) -> Quintic:
    """The quintic from ``start`` to ``end`` starting at ``t0``, at least ``duration`` long
    (default: the rest-to-rest value), grown until its sampled peak speed, acceleration and
    yaw rate are within the limits (or within the end states' own, if those exceed them)."""
    T = max(duration if duration is not None else rest_to_rest_duration(start.p, end.p, limits),
            MIN_DURATION)
    vlim = max(limits.max_speed * FIT_MARGIN, _norm3(start.v), _norm3(end.v))
    alim = max(limits.max_acceleration * FIT_MARGIN, _norm3(start.a), _norm3(end.a))
    wlim = max(limits.max_yaw_rate * FIT_MARGIN, abs(start.v[3]), abs(end.v[3]))
    seg = Quintic(t0, T, start, end)
    for _ in range(FIT_ITERATIONS):
        v, a, w = seg.peaks()
        if v <= vlim and a <= alim and w <= wlim:
            break
        T *= FIT_GROWTH
        seg = Quintic(t0, T, start, end)
    return seg


class Plan:
    """Segments back to back from ``start_time``; before it the first state, after the last
    segment its final state held (at rest unless a segment ended moving)."""

    def __init__(self, start_time: float, start: State, segments: Sequence[Quintic] = ()) -> None:
        self.start_time = start_time
        self.first = start
        self.segments = tuple(segments)
        self._starts = [s.t0 for s in self.segments]
        last = self.segments[-1].end if self.segments else start
        self.final = State(last.p)           # held at rest

    @property
    def end_time(self) -> float:
        return self.segments[-1].t1 if self.segments else self.start_time

    def state(self, t: float) -> State:
        if not self.segments or t < self.segments[0].t0:
            return self.first
        if t >= self.end_time:
            return self.final
        i = bisect.bisect_right(self._starts, t) - 1
        return self.segments[i].state(t)

    def at(self, t: float) -> ReferenceSample:
        """The reference at ``t`` (``quad_common.interfaces.Reference``)."""
        return self.state(t).sample()


def _unwrap(yaw: float, near: float) -> float:
    """``yaw`` plus a multiple of 2 pi, within pi of ``near`` (the short way round)."""
    return yaw + 2.0 * math.pi * round((near - yaw) / (2.0 * math.pi))


def _unwrapped(points: Sequence[Vec4], yaw0: float) -> list[Vec4]:
    out, near = [], yaw0
    for x, y, z, yaw in points:
        near = _unwrap(yaw, near)
        out.append((x, y, z, near))
    return out


def _stop_after(plan_end: float, last: State, limits: Limits) -> list[Quintic]:
    """A segment from a moving ``last`` state to rest, or nothing if it is at rest."""
    if all(x == 0.0 for x in last.v) and all(x == 0.0 for x in last.a):
        return []
    speed = max(_norm3(last.v), abs(last.v[3]) * limits.max_speed / limits.max_yaw_rate)
    # peak deceleration about 0.4 a_max (1.5 v / T), and a gentle jerk
    T = max(4.0 * speed / limits.max_acceleration, MIN_DURATION)
    # stop where a constant deceleration over T would: half of v T ahead
    end = State(tuple(p + 0.5 * v * T for p, v in zip(last.p, last.v)))  # type: ignore[arg-type]
    return [fitted_segment(plan_end, last, end, limits, T)]


def _speed_limited(t_now: float, current: State, points: Sequence[Vec4],
                   limits: Limits) -> list[Quintic]:
    """Rest-to-rest minimum-jerk legs through ``points`` (the first from ``current``, fitted
    to the limits by sampling if ``current`` is moving)."""
    segments: list[Quintic] = []
    t, state = t_now, current
    for p in points:
        target = State(p)
        if state.v == ZERO4 and state.a == ZERO4:
            T = rest_to_rest_duration(state.p, p, limits)
            if T == 0.0:
                continue
            seg = Quintic(t, max(T, MIN_DURATION), state, target)
        else:
            seg = fitted_segment(t, state, target, limits)
        segments.append(seg)
        t, state = seg.t1, target
    return segments


def lead_time(current: State, first: Vec4, limits: Limits) -> float:
    """The time a rest-to-rest minimum-jerk segment within the limits takes from ``current``
    to a timed mission's first point (at least ``MIN_DURATION``)."""
    return max(rest_to_rest_duration(current.p, first, limits), MIN_DURATION)


def past_shift(t_now: float, first: float, lead: float) -> float:
    """How much later a timed mission runs: 0 if its first time is after ``t_now`` (the
    user's times are kept), else so that its first point comes ``lead`` after ``t_now``."""
    return 0.0 if first > t_now else t_now + lead - first


def _timed(t_now: float, current: State, points: Sequence[Vec4], times: Sequence[float],
           limits: Limits) -> list[Quintic]:
    shift = past_shift(t_now, times[0], lead_time(current, points[0], limits))
    ts = [t_now] + [t + shift for t in times]
    ps = [current.p] + list(points)
    n = len(ps)
    states = [current]
    for i in range(1, n):
        if i == n - 1:
            states.append(State(ps[i]))
            continue
        dt = ts[i + 1] - ts[i - 1]
        v = tuple((ps[i + 1][j] - ps[i - 1][j]) / dt for j in range(AXES))
        states.append(State(ps[i], v))  # type: ignore[arg-type]
    return [Quintic(ts[i], ts[i + 1] - ts[i], states[i], states[i + 1]) for i in range(n - 1)]


def _trajectory(t_now: float, current: State, mission: TrajectoryMission,
                limits: Limits) -> list[Quintic]:
    base = t_now if mission.base is None else mission.base
    pts = mission.points
    yaws = _unwrapped([p.p for p in pts], current.p[3])
    states = [State(y, p.v, p.a) for y, p in zip(yaws, pts)]
    times = [base + p.time for p in pts]
    shift = past_shift(t_now, times[0], lead_time(current, states[0].p, limits))
    times = [t + shift for t in times]
    segments = [Quintic(t_now, times[0] - t_now, current, states[0])]
    for i in range(len(states) - 1):
        segments.append(Quintic(times[i], times[i + 1] - times[i], states[i], states[i + 1]))
    return segments + _stop_after(times[-1], states[-1], limits)


def plan_mission(mission: Mission, t_now: float, current: State, limits: Limits) -> Plan:
    """The plan that flies ``mission`` from ``current`` (the state at ``t_now`` of the plan it
    replaces), so that position, velocity and acceleration are continuous at ``t_now``."""
    validate(mission)
    if isinstance(mission, GoalMission):
        mission = WaypointMission((mission.point,))
    if isinstance(mission, WaypointMission):
        points = _unwrapped(mission.points, current.p[3])
        if mission.times is None:
            segments = _speed_limited(t_now, current, points, limits)
        else:
            segments = _timed(t_now, current, points, mission.times, limits)
    else:
        segments = _trajectory(t_now, current, mission, limits)
    return Plan(t_now, current, segments)


def start_plan(mission: WaypointMission, limits: Limits) -> Plan:
    """The plan of a mission given at start-up: at rest at its first waypoint (from t = 0, or
    held until the first waypoint's time), then the rest of the mission."""
    validate(mission)
    first = mission.points[0]
    t0 = mission.times[0] if mission.times is not None else 0.0
    rest = WaypointMission(mission.points[1:],
                           mission.times[1:] if mission.times is not None else None)
    if not rest.points:
        return Plan(0.0, State(first))
    # the plan holds its first state before its first segment, i.e. from 0 to t0
    return plan_mission(rest, t0, State(first), limits)


def validate(mission: Mission) -> None:
    """Raise MissionError unless every number is finite and sane and the times increase."""
    if isinstance(mission, GoalMission):
        _check_point(mission.point, 'goal')
        return
    if not 1 <= len(mission.points) <= MAX_POINTS:
        raise MissionError(f'{len(mission.points)} points: 1 to {MAX_POINTS} allowed')
    if isinstance(mission, WaypointMission):
        for i, p in enumerate(mission.points):
            _check_point(p, f'waypoint {i}')
        if mission.times is not None:
            if len(mission.times) != len(mission.points):
                raise MissionError(f'{len(mission.times)} times for {len(mission.points)} '
                                   'waypoints: one time per waypoint')
            _check_times(mission.times, 'waypoint')
        return
    if mission.base is not None and not (math.isfinite(mission.base) and
                                         0.0 <= mission.base <= MAX_TIME):
        raise MissionError(f'trajectory base time {mission.base!r}: finite, in [0, {MAX_TIME:g}]')
    for i, pt in enumerate(mission.points):
        _check_point(pt.p, f'point {i}')
        for name, vec in (('velocity', pt.v), ('acceleration', pt.a)):
            if len(vec) != AXES or not all(math.isfinite(x) and abs(x) <= MAX_COORDINATE
                                           for x in vec):
                raise MissionError(f'point {i} {name} {vec!r}: finite, |each| <= '
                                   f'{MAX_COORDINATE:g}')
    _check_times([pt.time for pt in mission.points], 'point')


def _check_point(p: Sequence[float], what: str) -> None:
    if len(p) != AXES or not all(math.isfinite(x) and abs(x) <= MAX_COORDINATE for x in p):
        raise MissionError(f'{what} {tuple(p)!r}: 4 finite numbers x, y, z, yaw, |each| <= '
                           f'{MAX_COORDINATE:g}')


def _check_times(times: Sequence[float], what: str) -> None:
    for i, t in enumerate(times):
        if not (math.isfinite(t) and 0.0 <= t <= MAX_TIME):
            raise MissionError(f'{what} {i} time {t!r} s: finite, in [0, {MAX_TIME:g}]')
        if i and t <= times[i - 1]:
            raise MissionError(f'{what} {i} time {t!r} s is not after {what} {i - 1} '
                               f'({times[i - 1]!r} s): times must increase')
