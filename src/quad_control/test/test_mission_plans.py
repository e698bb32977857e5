"""Missions (quad_control.missions): quintic segments, minimum-jerk limits, continuity at every
join (a mission replaced mid-segment included), and the ``waypoints`` parameters.

Tolerances: boundary conditions and continuity are compared at 1e-9 (the segment polynomials
are evaluated in float64 over a few seconds with coefficients of order 1-100; observed errors
are about 1e-14).  Peaks are sampled at 2001 points a segment: the analytic peaks of a
rest-to-rest minimum-jerk segment fall on s = 1/2 and s = (3 - sqrt(3))/6, so a dense grid
reaches them to 1e-6 relative.
"""
from __future__ import annotations

import math

import pytest

from quad_common.parameters import ParameterError, defaults
from quad_control import missions as M
from quad_control.reference_core import ReferenceCore
from quad_control.references import REFERENCES, WAYPOINT_PARAMETERS, waypoint_mission

LIMITS = M.Limits(max_speed=1.0, max_acceleration=2.0, max_yaw_rate=1.0)
TOL = 1e-9


def close(a, b, tol=TOL):
    return all(abs(x - y) <= tol for x, y in zip(a, b, strict=True))


def sampled_peaks(plan, n=2001):
    return [seg.peaks(n) for seg in plan.segments]


def join_jumps(plan):
    """Largest |difference| in p, v, a at each join between consecutive segments."""
    out = []
    for s0, s1 in zip(plan.segments, plan.segments[1:]):
        assert abs(s0.t1 - s1.t0) < 1e-12
        e, b = s0.state(s0.t1), s1.state(s1.t0)
        out.append(max(abs(x - y) for u, w in ((e.p, b.p), (e.v, b.v), (e.a, b.a))
                       for x, y in zip(u, w)))
    return out


def test_quintic_matches_both_end_states_exactly():
    start = M.State((0.1, -2.0, 3.0, 0.5), (1.0, 0.5, -0.2, 0.1), (0.3, -1.0, 0.0, 0.2))
    end = M.State((1.0, 2.0, 1.0, -1.0), (0.0, 1.0, 0.4, 0.0), (1.0, 0.0, -0.5, 0.3))
    seg = M.Quintic(2.0, 1.7, start, end)
    s0, s1 = seg.state(2.0), seg.state(3.7)
    for got, want in ((s0, start), (s1, end)):
        assert close(got.p, want.p) and close(got.v, want.v) and close(got.a, want.a)


def test_quintic_derivatives_are_those_of_its_position():
    seg = M.Quintic(0.0, 2.0, M.State((0, 0, 0, 0), (1, 0, 0, 0), (0, 1, 0, 0)),
                    M.State((1, 2, 3, 1), (0, 1, 0, 0), (1, 0, 0, 0)))
    h = 1e-6
    for t in (0.3, 1.0, 1.6):
        p0, p1 = seg.state(t - h), seg.state(t + h)
        st = seg.state(t)
        for i in range(4):
            assert abs((p1.p[i] - p0.p[i]) / (2 * h) - st.v[i]) < 1e-6
            assert abs((p1.v[i] - p0.v[i]) / (2 * h) - st.a[i]) < 1e-6


@pytest.mark.parametrize('d, vmax, amax', [(3.0, 1.0, 2.0), (0.2, 1.0, 2.0), (5.0, 3.0, 0.5)])
def test_rest_to_rest_minimum_jerk_peaks_are_the_analytic_ones(d, vmax, amax):
    """Flash and Hogan (1985): peak speed 15 d / (8 T), peak acceleration 10 d / (sqrt 3 T^2);
    T = max of the two limits' durations, so one limit is met with equality."""
    limits = M.Limits(vmax, amax, 1.0)
    plan = M.plan_mission(M.GoalMission((d, 0.0, 1.0, 0.0)), 0.0, M.State((0.0, 0.0, 1.0, 0.0)),
                          limits)
    (seg,) = plan.segments
    T = seg.duration
    assert T == pytest.approx(max(15 * d / (8 * vmax), math.sqrt(10 * d / (math.sqrt(3) * amax))))
    v, a, _ = seg.peaks(20000)
    assert v == pytest.approx(15 * d / (8 * T), rel=1e-6)
    assert a == pytest.approx(10 * d / (math.sqrt(3) * T * T), rel=1e-6)
    assert v <= vmax * (1 + 1e-12) and a <= amax * (1 + 1e-12)
    assert max(v / vmax, a / amax) == pytest.approx(1.0, rel=1e-6)
    end = plan.state(T + 1.0)
    assert close(end.p, (d, 0.0, 1.0, 0.0)) and end.v == M.ZERO4 and end.a == M.ZERO4
    mid = seg.state(T / 2)        # the minimum-jerk profile: half way at half time
    assert mid.p[0] == pytest.approx(d / 2, abs=1e-12)


def test_a_goal_from_a_moving_state_stays_within_the_limits_and_starts_continuous():
    start = M.State((0.0, 0.0, 1.0, 0.0), (-0.8, 0.5, 0.1, 0.2), (0.5, -0.3, 0.0, 0.0))
    plan = M.plan_mission(M.GoalMission((2.0, 1.0, 2.0, 1.0)), 3.0, start, LIMITS)
    s = plan.state(3.0)
    assert close(s.p, start.p) and close(s.v, start.v) and close(s.a, start.a)
    for v, a, w in sampled_peaks(plan):
        assert v <= LIMITS.max_speed and a <= LIMITS.max_acceleration
        assert w <= LIMITS.max_yaw_rate
    assert close(plan.state(plan.end_time).p, (2.0, 1.0, 2.0, 1.0))


def test_speed_limited_waypoints_stop_at_each_and_keep_every_limit():
    pts = ((0.5, 0.0, 0.5, 0.0), (0.5, 0.0, 1.5, 0.0), (1.5, 1.0, 1.5, 1.5),
           (0.0, 0.0, 1.0, -2.5))
    plan = M.start_plan(M.WaypointMission(pts), LIMITS)
    assert len(plan.segments) == 3
    assert max(join_jumps(plan)) < TOL
    for seg, (v, a, w) in zip(plan.segments, sampled_peaks(plan)):
        assert v <= LIMITS.max_speed * (1 + 1e-12) and a <= LIMITS.max_acceleration * (1 + 1e-12)
        assert w <= LIMITS.max_yaw_rate * (1 + 1e-12)
    for seg, p in zip(plan.segments, pts[1:]):
        assert close(seg.state(seg.t1).p[:3], p[:3])
    # yaw goes the short way: -2.5 rad after 1.5 rad is reached as 2pi - 2.5
    assert plan.final.p[3] == pytest.approx(2 * math.pi - 2.5)


def test_timed_waypoints_pass_at_their_times_and_are_c2():
    pts = ((0.0, 0.0, 1.0, 0.0), (1.0, 0.0, 1.0, 0.0), (1.0, 1.0, 1.5, 0.5),
           (0.0, 1.0, 1.0, 0.0))
    times = (1.0, 3.0, 5.0, 8.0)
    plan = M.start_plan(M.WaypointMission(pts, times), LIMITS)
    assert plan.state(0.0).p == pts[0] and plan.state(0.99).p == pts[0]
    for t, p in zip(times, pts):
        assert close(plan.state(t).p, p)
    assert max(join_jumps(plan)) < TOL
    mid = plan.state(3.0)      # interior velocity: the Catmull-Rom estimate
    assert close(mid.v, (0.25, 0.25, 0.125, 0.125)) and close(mid.a, M.ZERO4)
    assert close(plan.state(8.0).v, M.ZERO4) and plan.state(9.0).p == pts[-1]


def test_trajectory_points_are_matched_exactly_and_a_moving_end_is_brought_to_rest():
    pts = (M.TrajectoryPoint(1.0, (1.0, 0.0, 1.0, 0.0), (0.5, 0.0, 0.0, 0.1), (0.0, 0.2, 0, 0)),
           M.TrajectoryPoint(2.0, (1.5, 0.3, 1.1, 0.1), (0.4, 0.4, 0.0, 0.0), (0.1, 0.0, 0, 0)),
           M.TrajectoryPoint(3.5, (1.8, 1.0, 1.0, 0.2), (0.2, 0.3, 0.0, 0.0), (0.0, 0.0, 0, 0)))
    start = M.State((1.0, 0.0, 1.0, 0.0))
    plan = M.plan_mission(M.TrajectoryMission(pts, base=10.0), 10.2, start, LIMITS)
    # the first point (11.0 s) is reachable from 10.2 s: no shift
    for pt in pts:
        s = plan.state(10.0 + pt.time)
        assert close(s.p, pt.p) and close(s.v, pt.v) and close(s.a, pt.a)
    assert max(join_jumps(plan)) < TOL
    end = plan.state(plan.end_time + 1.0)
    assert end.v == M.ZERO4 and end.a == M.ZERO4
    assert close(plan.segments[-1].state(plan.end_time).v, M.ZERO4)


def test_a_mission_with_times_in_the_past_starts_from_now_within_the_limits():
    pts = (M.TrajectoryPoint(0.0, (3.0, 0.0, 1.0, 0.0)), M.TrajectoryPoint(1.0, (3.5, 0, 1, 0)))
    plan = M.plan_mission(M.TrajectoryMission(pts, base=1.0), 5.0, M.State((0, 0, 1, 0)),
                          LIMITS)
    first = plan.segments[0]
    assert first.t0 == 5.0 and first.duration > 1.0
    v, a, _ = first.peaks(2001)
    assert v <= LIMITS.max_speed and a <= LIMITS.max_acceleration
    assert close(plan.state(first.t1).p, (3.0, 0.0, 1.0, 0.0))
    timed = M.plan_mission(M.WaypointMission(((2.0, 0.0, 1.0, 0.0),), (0.5,)), 5.0,
                           M.State((0, 0, 1, 0)), LIMITS)
    assert timed.segments[0].t0 == 5.0 and timed.end_time > 5.0


def test_a_mission_replaced_mid_segment_is_continuous_at_the_join():
    """The core applies a new mission at step k from the old plan's state at k dt: position,
    velocity and acceleration equal there (the new segment starts with that state), and the
    step-to-step change stays within what the limits allow over dt."""
    p = dict(defaults(WAYPOINT_PARAMETERS), time_step=0.01, trajectory='waypoints',
             waypoints=(0.0, 0.0, 1.0, 0.0, 3.0, 0.0, 1.0, 0.0))
    core = ReferenceCore(p)
    refs = [core.step(k, {})['reference'] for k in range(120)]
    old = core.current_state(1.2)
    assert 0.3 < math.hypot(old.v[0], old.v[1]) and abs(old.a[0]) > 0.1   # mid-segment
    core.submit(M.GoalMission((0.0, 2.0, 2.0, 1.0)))
    refs += [core.step(k, {})['reference'] for k in range(120, 1200)]
    assert core.applied and core.applied[0][0] == 120
    new = core.plan.state(1.2)
    assert close(new.p, old.p) and close(new.v, old.v) and close(new.a, old.a)
    dt, v, a = 0.01, LIMITS.max_speed, LIMITS.max_acceleration
    jump_p = max(math.dist(r0[0:3], r1[0:3]) for r0, r1 in zip(refs, refs[1:]))
    jump_v = max(math.dist(r0[3:6], r1[3:6]) for r0, r1 in zip(refs, refs[1:]))
    assert jump_p <= v * dt * (1 + 1e-6), jump_p
    assert jump_v <= a * dt * (1 + 1e-6), jump_v
    assert close(refs[-1][0:3], (0.0, 2.0, 2.0)) and refs[-1][9] == pytest.approx(1.0)


def test_missions_applied_at_one_step_in_order_of_arrival():
    p = dict(defaults(WAYPOINT_PARAMETERS), time_step=0.01, trajectory='waypoints')
    core = ReferenceCore(p)
    core.step(0, {})
    core.submit(M.GoalMission((5.0, 0.0, 1.0, 0.0)))
    core.submit(M.GoalMission((0.5, 0.0, 2.0, 0.0)))
    core.step(1, {})
    assert [k for k, _ in core.applied] == [1, 1]
    assert close(core.plan.final.p, (0.5, 0.0, 2.0, 0.0))


def test_malformed_missions_are_refused_with_a_reason():
    for bad, why in ((M.GoalMission((0.0, math.nan, 1.0, 0.0)), 'finite'),
                     (M.WaypointMission(()), 'points'),
                     (M.WaypointMission(((0, 0, 1, 0), (1, 0, 1, 0)), (2.0, 1.0)), 'increase'),
                     (M.WaypointMission(((0, 0, 1, 0),), (1.0, 2.0)), 'one time per'),
                     (M.TrajectoryMission((M.TrajectoryPoint(0.0, (0, 0, 1e9, 0)),)), '<=')):
        with pytest.raises(M.MissionError, match=why):
            M.validate(bad)


def _params(**kw):
    return dict(defaults(WAYPOINT_PARAMETERS), trajectory='waypoints', **kw)


@pytest.mark.parametrize('kw, match', [
    (dict(waypoints=(0.0, 0.0, 1.0)), r"'waypoints'.*groups of 4 numbers x, y, z, yaw "
     r'\(got 3 numbers\)'),
    (dict(waypoint_timing='times', waypoints=(0, 0, 1, 0, 1, 0, 1, 0), waypoint_times=(0.0,)),
     r"'waypoint_times'.*one time per waypoint: 2 numbers \(got 1\)"),
    (dict(waypoint_timing='times', waypoints=(0, 0, 1, 0, 1, 0, 1, 0),
          waypoint_times=(2.0, 2.0)), r"'waypoint_times'.*increasing times \(entry 1"),
])
def test_waypoint_parameters_give_one_clear_line(kw, match):
    with pytest.raises(ParameterError, match=match) as err:
        waypoint_mission(_params(**kw))
    assert '\n' not in str(err.value)
    with pytest.raises(ParameterError):            # the registry's cross-check says the same
        for check in REFERENCES.checks():
            check(_params(**kw))


def test_waypoint_parameters_pass_their_spec_checks():
    spec = {s.name: s for s in WAYPOINT_PARAMETERS}
    with pytest.raises(ParameterError, match="'waypoint_timing'"):
        spec['waypoint_timing'].validate('fast')
    with pytest.raises(ParameterError, match="'waypoints'"):
        spec['waypoints'].validate([0.0, float('inf'), 1.0, 0.0])
    ref = REFERENCES.create('waypoints', _params(waypoints=(0.5, 0.0, 0.5, 0.0,
                                                            0.5, 0.0, 1.5, 0.0)))
    assert ref.at(0.0)[0:3] == (0.5, 0.0, 0.5)
    assert ref.at(100.0)[0:3] == (0.5, 0.0, 1.5)


def test_timed_missions_keep_future_times_even_when_tight():
    """Only a first time in the past is moved; future times are the user's."""
    plan = M.plan_mission(M.WaypointMission(((2.0, 0.0, 1.0, 0.0),), (5.5,)), 5.0,
                          M.State((0, 0, 1, 0)), LIMITS)
    assert plan.end_time == 5.5 and close(plan.state(5.5).p, (2.0, 0.0, 1.0, 0.0))
