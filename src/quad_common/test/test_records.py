"""RecordBuilder: the record it builds is the same whichever way the rows were appended.

``step_appender`` (stamps ``k * step``, counted while a topic's steps are 0, 1, 2, ...) must
give exactly the stamps ``appender`` gives for ``t = k * step`` (bit for bit: the same IEEE
products), share one stamps array between the topics it counted, and fall back to stored
stamps at the first step that leaves the grid (a gap, as after a lost message).
"""
from __future__ import annotations

import numpy as np
import pytest

from quad_common.records import RecordBuilder

FIELDS = {'a': ('x',), 'b': ('x', 'y'), 'c': ('x',)}
#: a step whose products k * dt are not exact in binary (0.01 is not a binary fraction)
DT = 0.01


def row(topic: str, k: int) -> tuple[float, ...]:
    return tuple(float(k) * (i + 1) + 0.5 for i in range(len(FIELDS[topic])))


def build(steps: dict[str, list[int]], by_step: bool):
    b = RecordBuilder(FIELDS, step=DT)
    adders = {t: (b.step_appender(t) if by_step else b.appender(t)) for t in FIELDS}
    for t, ks in steps.items():
        for k in ks:
            adders[t](k if by_step else k * DT, row(t, k))
    counts = {t: b.count(t) for t in FIELDS}
    return b.build({'m': 1}), counts


@pytest.mark.parametrize('steps', [
    {'a': list(range(500)), 'b': list(range(500)), 'c': list(range(500))},   # complete run
    {'a': list(range(500)), 'b': [0, 1, 2, 7, 8, 9], 'c': []},                  # a gap, empty
    {'a': [3, 4, 5], 'b': list(range(10)) + [12], 'c': [0]},                    # off at once
])
def test_step_appender_builds_the_same_record_as_appender(steps):
    by_step, n_step = build(steps, by_step=True)
    by_time, n_time = build(steps, by_step=False)
    assert n_step == n_time == {t: len(steps.get(t, [])) for t in FIELDS}
    for t in FIELDS:
        assert by_step.stamps[t].dtype == by_time.stamps[t].dtype == np.float64
        assert np.array_equal(by_step.stamps[t], by_time.stamps[t]), t      # bit for bit
        assert by_step.stamps[t].tobytes() == by_time.stamps[t].tobytes(), t
        assert np.array_equal(by_step.data[t], by_time.data[t]), t
        assert not by_step.stamps[t].flags.writeable
    assert by_step.meta == {'m': 1}


def test_counted_stamps_are_one_array_and_equal_k_dt():
    rec, _ = build({t: list(range(1000)) for t in FIELDS}, by_step=True)
    a, b, c = (rec.stamps[t] for t in FIELDS)
    assert a is b is c                       # 8 bytes per step for all topics together
    assert [float(v) for v in a] == [k * DT for k in range(1000)]


def test_the_builder_starts_empty_again_after_build():
    b = RecordBuilder(FIELDS, step=DT)
    add = b.step_appender('a')
    add(0, row('a', 0))
    b.build()
    assert b.count('a') == 0
    add = b.step_appender('a')
    for k in (0, 1):
        add(k, row('a', k))
    assert list(b.build().stamps['a']) == [0.0, DT]


@pytest.mark.parametrize('steps', [0, 1, 500])
def test_grid_rows_builds_the_same_record_as_appender(steps):
    # grid_rows stores only the rows (the no-ROS loop): build must make the stamps k * DT of
    # the row count, bit for bit those of appender given t = k * DT, and share them
    by_grid = RecordBuilder(FIELDS, step=DT)
    sinks = {t: by_grid.grid_rows(t) for t in FIELDS}
    for k in range(steps):
        for t, (write, pack) in sinks.items():
            write(pack(*row(t, k)))
    assert {t: by_grid.count(t) for t in FIELDS} == dict.fromkeys(FIELDS, steps)
    by_time, _ = build(dict.fromkeys(FIELDS, list(range(steps))), by_step=False)
    rec = by_grid.build()
    for t in FIELDS:
        assert rec.stamps[t].tobytes() == by_time.stamps[t].tobytes(), t
        assert np.array_equal(rec.data[t], by_time.data[t]), t
    assert rec.stamps['a'] is rec.stamps['b'] is rec.stamps['c']


def test_grid_rows_refuses_a_stamped_appender_and_rows_of_the_wrong_width():
    b = RecordBuilder(FIELDS, step=DT)
    write, pack = b.grid_rows('b')
    with pytest.raises(ValueError, match='grid_rows'):
        b.appender('b')
    with pytest.raises(ValueError, match='grid_rows'):
        b.step_appender('b')
    with pytest.raises(Exception, match='2'):      # struct.error: pack expected 2 items
        write(pack(1.0, 2.0, 3.0))
    b.appender('a')(0.0, row('a', 0))
    with pytest.raises(ValueError, match='already has rows'):
        b.grid_rows('a')


def test_step_appender_needs_a_step():
    with pytest.raises(ValueError, match='step'):
        RecordBuilder(FIELDS).step_appender('a')


# --- a topic with the fields of an earlier one (the odometry of the ground truth) ---------
TWIN_FIELDS = {'lead': ('x', 'y'), 'other': ('z',), 'follow': ('x', 'y')}


def _events(n_lead, n_follow, differ_at=None, follow_first_at=None, value=None):
    """Per step the leader's row then the follower's (or the other way round at one step);
    the follower's row equals the leader's except at ``differ_at`` (``value`` there)."""
    out = []
    for k in range(max(n_lead, n_follow)):
        lead = ('lead', k, (k * 0.1, -k * 0.3)) if k < n_lead else None
        row = (value, 0.0) if k == differ_at else (k * 0.1, -k * 0.3)
        follow = ('follow', k, row) if k < n_follow else None
        pair = [follow, lead] if k == follow_first_at else [lead, follow]
        out.extend(e for e in pair if e is not None)
        out.append(('other', k, (float(k),)))
    return out


def _build_twins(events, by_step):
    b = RecordBuilder(TWIN_FIELDS, step=DT)
    adders = {t: (b.step_appender(t) if by_step else b.appender(t)) for t in TWIN_FIELDS}
    for t, k, row in events:
        adders[t](k if by_step else k * DT, row)
    twinned = b.twinned('follow')
    return b.build(), twinned


@pytest.mark.parametrize('case, twinned, shared', [
    (dict(n_lead=300, n_follow=300), True, True),                  # the identity sensor
    (dict(n_lead=300, n_follow=290), True, True),                  # the follower ends early
    (dict(n_lead=300, n_follow=300, differ_at=150, value=7.0), False, False),   # noisy
    (dict(n_lead=300, n_follow=300, differ_at=0, value=7.0), False, False),
    (dict(n_lead=300, n_follow=300, differ_at=40, value=-0.0), False, False),   # not 0.0
    # ahead of its leader once: rows stored from then on, build still finds them equal
    (dict(n_lead=300, n_follow=300, follow_first_at=60), False, True),
    (dict(n_lead=20, n_follow=300), False, False),                 # the leader stops
])
def test_a_twin_stores_no_rows_while_it_repeats_its_leader(case, twinned, shared):
    # Whatever the follower does, the record must equal the one appender builds (bit for
    # bit); while it repeats the leader it stores nothing and its rows are the leader's
    # memory, read-only.
    by_step, was_twinned = _build_twins(_events(**case), by_step=True)
    by_time, _ = _build_twins(_events(**case), by_step=False)
    assert was_twinned is twinned
    for t in TWIN_FIELDS:
        assert by_step.data[t].tobytes() == by_time.data[t].tobytes(), t
        assert by_step.stamps[t].tobytes() == by_time.stamps[t].tobytes(), t
    assert np.shares_memory(by_step.data['follow'], by_step.data['lead']) is shared
    if shared:
        assert not by_step.data['follow'].flags.writeable
        assert not by_step.data['lead'].flags.writeable
