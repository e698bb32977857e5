"""The visualizer's pure helpers: vehicle geometry (hand-computed poses), colours, paths,
frames, and taking up a topic's sequence after a gap.

Tolerances: the geometry is a handful of float64 operations on numbers of order 1, so results
agree with the hand-computed values to within a few 1e-16; 1e-12 leaves room for any
reordering of those operations while still catching a wrong sign, axis or rotor order (errors
of order 0.1 m).
"""
from __future__ import annotations

import math
import random

import numpy as np
import pytest

from quad_common.rotations import quaternion_product_xyzw, rotation_matrix_from_quaternion_xyzw
from quad_common.rotors import hover_speed
from quad_common.steps import StepSequence
from quad_viz import geometry as geo

TOL = 1e-12
L = 0.21                      # Table 1's arm length
S = math.sqrt(0.5)            # sin 45 deg = cos 45 deg
P = (1.0, 2.0, 3.0)


def close(a, b) -> None:
    np.testing.assert_allclose(np.asarray(a, float), np.asarray(b, float), rtol=0, atol=TOL)


def test_rotors_at_level_attitude_are_on_the_plus_frame_of_spec_section_2():
    close(geo.rotor_positions(P, (0.0, 0.0, 0.0, 1.0), L),
          [(1.21, 2.0, 3.0), (1.0, 1.79, 3.0), (0.79, 2.0, 3.0), (1.0, 2.21, 3.0)])


def test_rotors_after_a_yaw_of_90_degrees():
    # R_z(90 deg) maps (x, y) to (-y, x): rotor 1 (+x) goes to +y, rotor 2 (-y) to +x,
    # rotor 3 (-x) to -y, rotor 4 (+y) to -x.
    q = (0.0, 0.0, S, S)
    close(geo.rotor_positions(P, q, L),
          [(1.0, 2.21, 3.0), (1.21, 2.0, 3.0), (1.0, 1.79, 3.0), (0.79, 2.0, 3.0)])


def test_rotors_after_a_roll_of_90_degrees_and_their_lift():
    # R_x(90 deg) maps (x, y, z) to (x, -z, y): a positive roll (FLU) lifts rotor 4 (+y)
    # straight up and sinks rotor 2; the lift h along body z points to world -y.
    q = (S, 0.0, 0.0, S)
    close(geo.rotor_positions(P, q, L),
          [(1.21, 2.0, 3.0), (1.0, 2.0, 2.79), (0.79, 2.0, 3.0), (1.0, 2.0, 3.21)])
    h = 0.05
    close(geo.rotor_positions(P, q, L, lift=h),
          [(1.21, 2.0 - h, 3.0), (1.0, 2.0 - h, 2.79), (0.79, 2.0 - h, 3.0),
           (1.0, 2.0 - h, 3.21)])


def test_rotation_agrees_with_the_rotation_matrix_for_a_general_attitude():
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        v = rng.normal(size=3)
        expected = rotation_matrix_from_quaternion_xyzw(*q) @ v
        close(geo.rotate_xyzw(tuple(q), tuple(v)), expected)


def test_each_arm_cylinder_runs_from_the_centre_to_its_rotor():
    for q in ((0.0, 0.0, 0.0, 1.0), (0.0, 0.0, S, S), (0.1, -0.2, 0.3, math.sqrt(0.86))):
        rotors = geo.rotor_positions(P, q, L)
        for (centre, orientation), rotor in zip(geo.arm_poses(P, q, L), rotors):
            close(centre, [(a + b) / 2 for a, b in zip(P, rotor)])
            # the cylinder's axis (its z) points from the centre to the rotor
            axis = geo.rotate_xyzw(orientation, (0.0, 0.0, 1.0))
            close(axis, [(r - p) / L for r, p in zip(rotor, P)])
            assert abs(math.sqrt(sum(c * c for c in orientation)) - 1.0) < TOL


def test_quaternion_product_composes_rotations():
    a = geo.axis_angle_quaternion_xyzw((0.0, 0.0, 1.0), 0.5 * math.pi)
    b = geo.axis_angle_quaternion_xyzw((1.0, 0.0, 0.0), 0.5 * math.pi)
    v = (0.0, 1.0, 0.0)
    # b first: y -> z, then a (yaw 90 deg) leaves z: the product maps y to z
    close(geo.rotate_xyzw(quaternion_product_xyzw(a, b), v), (0.0, 0.0, 1.0))
    close(geo.rotate_xyzw(a, geo.rotate_xyzw(b, v)), (0.0, 0.0, 1.0))
    close(geo.yaw_quaternion_xyzw(math.pi), (0.0, 0.0, 1.0, 0.0))


def test_hover_speed_and_rotor_radius_from_table_1():
    # sqrt(0.74 * 9.81 / (4 * 3.2e-5)) = sqrt(56714.0625) = 238.147... (SPEC: about 238)
    assert hover_speed(0.74, 9.81, 3.2e-5) == pytest.approx(math.sqrt(56714.0625), rel=1e-15)
    assert 238.1 < hover_speed(0.74, 9.81, 3.2e-5) < 238.2
    assert geo.rotor_radius(0.01) == pytest.approx(0.0564189583547756, rel=1e-12)


def test_rotor_colour_is_white_at_hover_blue_below_red_above_magenta_saturated():
    hover, span = 238.0, 60.0
    close(geo.rotor_colour(hover, hover, span), (1.0, 1.0, 1.0, 1.0))
    close(geo.rotor_colour(hover + 30.0, hover, span), (1.0, 0.5, 0.5, 1.0))
    close(geo.rotor_colour(hover + 60.0, hover, span), (1.0, 0.0, 0.0, 1.0))
    close(geo.rotor_colour(hover + 600.0, hover, span), (1.0, 0.0, 0.0, 1.0))   # clamped
    close(geo.rotor_colour(hover - 15.0, hover, span), (0.75, 0.75, 1.0, 1.0))
    close(geo.rotor_colour(0.0, hover, span), (0.0, 0.0, 1.0, 1.0))
    assert geo.rotor_colour(hover, hover, span, saturated=True) == geo.SATURATED


def test_wind_arrow_starts_at_the_vehicle_along_the_wind():
    tail, head = geo.wind_arrow(P, (2.0, -1.0, 0.5), 0.1)
    close(tail, P)
    close(head, (1.2, 1.9, 3.05))


def test_decimated_path_by_hand():
    path = geo.DecimatedPath(4)
    seen = []
    for i in range(9):
        path.add(i)
        seen.append(path.items())
    assert seen == [[0], [0, 1], [0, 1, 2], [0, 2, 3], [0, 2, 4], [0, 2, 4, 5], [0, 4, 6],
                    [0, 4, 7], [0, 4, 8]]
    with pytest.raises(ValueError):
        geo.DecimatedPath(1)


@pytest.mark.parametrize('max_items', [2, 3, 10, 1000])
def test_decimated_path_stays_bounded_even_and_ends_at_the_newest(max_items):
    path = geo.DecimatedPath(max_items)
    for i in range(5000):
        path.add(i)
        items = path.items()
        assert len(items) <= max_items and len(items) == len(path)
        assert items[0] == 0 and items[-1] == i
        kept = items if items[-1] % path.stride == 0 else items[:-1]
        assert all(b - a == path.stride for a, b in zip(kept, kept[1:])), (i, items)
    assert path.stride > 1 or max_items >= 5000


def test_frame_assembler_completes_drops_and_names_what_is_missing():
    f = geo.FrameAssembler(('a', 'b'), every=10)
    assert f.add('a', 0, 'a0') is None
    assert f.add('b', 5, 'b5') is None          # not a frame step
    assert f.add('b', 0, 'b0') == {'a': 'a0', 'b': 'b0'}
    assert f.add('a', 10, 'a10') is None
    assert f.add('a', 20, 'a20') is None
    assert f.missing() == ('b',)
    assert f.add('b', 20, 'b20') == {'a': 'a20', 'b': 'b20'}
    assert f.dropped == 1 and not f.pending     # frame 10 can never complete
    g = geo.FrameAssembler(('a', 'b'), every=1, max_pending=3)
    for k in range(10):
        g.add('a', k, k)                        # b never comes
    assert len(g.pending) == 3 and g.dropped == 7 and min(g.pending) == 7


def test_resync_takes_up_a_run_after_a_gap_but_not_a_lone_rogue_message():
    seq = StepSequence(last_step=10_000)
    assert seq.offer(0, b'0')
    assert not seq.offer(5000, b'rogue')        # a rogue message far ahead: held
    assert geo.resync(seq, 3) == []             # one held message is no run
    for k in range(40, 43):                     # steps 1-39 were lost
        assert not seq.offer(k, bytes([k]), f'v{k}')
    assert geo.resync(seq, 3) == [(40, 'v40'), (41, 'v41'), (42, 'v42')]
    assert seq.next == 43 and seq.gaps == [(1, 39)] and seq.accepted == 4
    assert 5000 in seq.ahead                    # the rogue one is still held, not taken
    assert not seq.offer(30, b'late')           # before the taken-up run: stale
    assert seq.skipped['stale'] == 1
    assert seq.offer(43, b'43')


def test_resync_on_random_arrivals_never_accepts_a_step_twice():
    rnd = random.Random(5)
    seq = StepSequence(last_step=100_000)
    accepted = []
    k = 0
    for _ in range(3000):
        k += rnd.choice([1, 1, 1, 1, 2, 30])     # in order, with gaps
        if seq.offer(k, str(k).encode(), k):
            accepted.append(k)
        accepted.extend(s for s, _ in geo.resync(seq, 5))
    assert accepted == sorted(set(accepted))
    assert len(accepted) > 2000
