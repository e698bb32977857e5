"""Metrics of a run (SPEC.md section 9), from a ``RunRecord``; no ROS import.

Each metric is one function registered with its unit (``@metric``) in ``METRICS``, a
``quad_common.registry.Registry`` like the other roles' (the entry's factory computes the value
from a ``RunContext``; its unit is in the entry's ``extra``); the keys of metrics.json, the
units of the tables and the report's columns come from that registry, so a new metric is one
decorated function (see docs/architecture.md).

Rows of different topics are matched by step time: stamps are rounded to integer microseconds
and intersected (so 10.000000000001 and 9.999999999999 are the same step, and a topic that
misses a step only drops that step from the comparisons that need it).  Every window test uses
the same integer microseconds, so a step on a window edge is classified exactly.

All values are SI (m, rad, N, s).  A metric whose inputs are empty (e.g. the wind window lies
outside the run) is ``None`` (JSON has no NaN); ``absent_topics`` lists the optional topics the
run has no message of (``record.meta['absent_topics']``), and ``NEEDS`` the metrics that are
``None`` for that reason.
"""
from __future__ import annotations

import json
import math
from functools import cached_property
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from quad_common import graph
from quad_common.hashing import parameter_hash, plain
from quad_common.records import TIME_KEYS_PER_SECOND, RunRecord, time_key, time_keys
from quad_common.registry import Registry
from quad_common.rotations import (
    euler_from_quaternion_xyzw,
    rotation_matrix_from_quaternion_xyzw,
    tilt_from_quaternion_xyzw,
    wrap_angle,
)

#: The keys SPEC section 9 requires (the registry below holds them and more).
SPEC_KEYS = ('rmse_3d', 'rmse_3d_after_5s', 'rmse_3d_wind', 'rmse_3d_calm', 'max_error_wind',
             'rmse_axis', 'attitude_rmse', 'max_tilt', 'control_effort', 'saturation_steps',
             'observer_rmse', 'steps', 'sim_time', 'wall_time', 'real_time_factor', 'scenario',
             'seed', 'parameter_hash')

#: Parameters the metrics read (defaults from quad_common.parameters when absent).
USED_PARAMETERS = ('mass', 'gravity', 'inertia_xx', 'inertia_yy', 'inertia_zz', 'wind_start',
                   'wind_end', 'time_step')

#: Rows per block where a metric builds per-step temporaries (rotation matrices).
BLOCK_ROWS = 4096


def align(record: RunRecord, *topic_names: str) -> tuple[np.ndarray, list[np.ndarray]]:
    """Common step stamps (integer microseconds) of several topics and, per topic, the row
    index of each common step (first row when a stamp repeats)."""
    common: np.ndarray | None = None
    firsts = []
    for name in topic_names:
        keys, first = np.unique(time_keys(record.stamps.get(name, np.zeros(0))), return_index=True)
        firsts.append((keys, first))
        common = keys if common is None else np.intersect1d(common, keys, assume_unique=True)
    assert common is not None
    idx = [first[np.searchsorted(keys, common)] for keys, first in firsts]
    return common, idx


def _rms(x: np.ndarray) -> float | None:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x))) if x.size else None


def _rms_norm(e: np.ndarray) -> float | None:
    return float(np.sqrt(np.mean(np.sum(e * e, axis=1)))) if len(e) else None


def _max_norm(e: np.ndarray) -> float | None:
    return float(np.max(np.sqrt(np.sum(e * e, axis=1)))) if len(e) else None


def _n(record: RunRecord, topic: str) -> int:
    d = record.data.get(topic)
    return 0 if d is None else len(d)


def _merged_params(params: Mapping[str, Any]) -> tuple[dict[str, Any], list[str]]:
    specs = graph.all_parameter_specs(graph.GRAPH_NODES)
    merged = dict(params)
    defaulted = [k for k in USED_PARAMETERS if k not in params]
    for k in defaulted:
        merged[k] = specs[k].default
    return merged, defaulted


def truth_topic(record: RunRecord) -> str:
    """The topic holding the true state: the ground truth, or in records made before it
    existed (and with the identity sensor) the odometry."""
    return 'ground_truth' if _n(record, 'ground_truth') else 'odometry'


def position_errors(record: RunRecord) -> tuple[np.ndarray, np.ndarray]:
    """Step keys (us) and true position minus reference position, (n, 3)."""
    state = truth_topic(record)
    keys, (io, ir) = align(record, state, 'reference')
    p = record.columns(state, ('x', 'y', 'z'))[io]
    r = record.columns('reference', ('x', 'y', 'z'))[ir]
    return keys, p - r


def true_disturbances(record: RunRecord, params: Mapping[str, Any]):
    """Step keys (us), world-frame wind acceleration (n, 3) [m/s^2] = R(q) f_body / m, and
    angular wind acceleration (n, 3) [rad/s^2] = [tx/Ix, ty/Iy, tz/Iz], at the steps common to
    wind_wrench and odometry."""
    keys, acc = true_disturbance(record, params, 'linear')
    _, ang = true_disturbance(record, params, 'angular')
    return keys, acc, ang


def true_disturbance(record: RunRecord, params: Mapping[str, Any], kind: str,
                     axis: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Step keys (us) and one part of ``true_disturbances``: the wind acceleration
    (``kind='linear'``) or the angular one (``'angular'``), all three axes (n, 3) or only
    ``axis`` (n,), the same values bit for bit (a figure plotting one axis at a time need not
    hold the others)."""
    state = truth_topic(record)
    keys, (iw, io) = align(record, 'wind_wrench', state)
    if kind == 'angular':
        inertia = np.array([params['inertia_xx'], params['inertia_yy'], params['inertia_zz']])
        if axis is None:
            return keys, record.columns('wind_wrench', ('tx', 'ty', 'tz'))[iw] / inertia
        return keys, record.column('wind_wrench', ('tx', 'ty', 'tz')[axis])[iw] / inertia[axis]
    if kind != 'linear':
        raise ValueError(f"kind {kind!r}: expected 'linear' or 'angular'")
    forces = record.columns('wind_wrench', ('fx', 'fy', 'fz'))
    quaternions = record.columns(state, ('qx', 'qy', 'qz', 'qw'))
    # in blocks of rows: the rotation matrices and their temporaries of every step at once
    # took 0.2 KB per step; each block is laid out as the whole was (einsum's summation
    # follows the layout), so the values are the same bit for bit
    acc = np.empty((len(keys), 3) if axis is None else len(keys))
    for a in range(0, len(keys), BLOCK_ROWS):
        f = forces[iw[a:a + BLOCK_ROWS]]
        q = quaternions[io[a:a + BLOCK_ROWS]]
        rot = rotation_matrix_from_quaternion_xyzw(q[:, 0], q[:, 1], q[:, 2], q[:, 3])
        block = np.einsum('nij,nj->ni', rot, f) / params['mass']
        acc[a:a + BLOCK_ROWS] = block if axis is None else block[:, axis]
    return keys, acc


#: Every metric, in the order of metrics.json and the tables.  An entry's factory computes
#: the value from a ``RunContext``; ``extra`` holds ``unit`` and ``sub_units`` (the units of
#: the sub-keys of a metric whose value is a mapping; '' = the metric's unit).
METRICS: Registry[Any] = Registry('metric')


def metric(name: str, unit: str, description: str,
           sub_units: Mapping[str, str] | None = None) -> Callable:
    """Register the decorated ``f(ctx) -> value`` as metric ``name``."""
    def register(fn: Callable[['RunContext'], Any]) -> Callable[['RunContext'], Any]:
        METRICS.register(name, fn, (), description,
                         extra={'unit': unit, 'sub_units': dict(sub_units or {})})
        return fn
    return register


class RunContext:
    """What several metrics share, computed once per record: errors, windows, run info."""

    def __init__(self, record: RunRecord, params: Mapping[str, Any]) -> None:
        self.record = record
        self.p, self.defaulted = _merged_params(params)
        self.w0 = time_key(self.p['wind_start'])
        self.w1 = time_key(self.p['wind_end'])
        self.run = record.meta.get('run') or {}
        self.truth = truth_topic(record)
        bag_params = record.meta.get('parameters')
        self.bag_params = bag_params if isinstance(bag_params, Mapping) else None

    @cached_property
    def errors(self) -> tuple[np.ndarray, np.ndarray]:
        return position_errors(self.record)

    @property
    def keys(self) -> np.ndarray:
        return self.errors[0]

    @property
    def e(self) -> np.ndarray:
        return self.errors[1]

    @cached_property
    def in_wind(self) -> np.ndarray:
        return (self.keys >= self.w0) & (self.keys < self.w1)

    @cached_property
    def quaternions(self) -> np.ndarray:
        return self.record.columns(self.truth, ('qx', 'qy', 'qz', 'qw'))

    @cached_property
    def observers(self) -> tuple[dict, dict]:
        return _observer_rmse(self.record, self.p, self.w0, self.w1)

    @cached_property
    def sim_time(self) -> float | None:
        t = self.record.stamps.get(self.truth, np.zeros(0))
        return float(t[-1] - t[0]) if len(t) else None

    @cached_property
    def efforts(self) -> dict[str, float | None]:
        return budget_efforts(self.record, self.p)

    @cached_property
    def norms(self) -> np.ndarray:
        return np.sqrt(np.sum(self.e * self.e, axis=1))


#: Flattened metric keys that need each optional topic (by key): None when it is absent.
NEEDS: dict[str, tuple[str, ...]] = {
    topic: tuple(f'{name}.{axis}' for name in ('observer_rmse', 'observer_rmse_wind')
                 for axis in axes)
    for topic, axes in (('position_observer', ('z', 'x', 'y')),
                        ('attitude_observer', ('phi', 'theta', 'psi')))}

_OBS_UNITS = {'z': 'm/s^2', 'x': 'm/s^2', 'y': 'm/s^2', 'phi': 'rad/s^2', 'theta': 'rad/s^2',
              'psi': 'rad/s^2'}


@metric('rmse_3d', 'm', '3-D position RMSE over the run')
def _rmse_3d(c: RunContext) -> float | None:
    return _rms_norm(c.e)


@metric('rmse_3d_after_5s', 'm', '3-D position RMSE over t >= 5 s')
def _rmse_3d_after_5s(c: RunContext) -> float | None:
    return _rms_norm(c.e[c.keys >= time_key(5.0)])


@metric('rmse_3d_wind', 'm', '3-D position RMSE inside the wind window')
def _rmse_3d_wind(c: RunContext) -> float | None:
    return _rms_norm(c.e[c.in_wind])


@metric('rmse_3d_calm', 'm', '3-D position RMSE outside the wind window')
def _rmse_3d_calm(c: RunContext) -> float | None:
    return _rms_norm(c.e[~c.in_wind])


@metric('max_error_wind', 'm', 'largest 3-D position error inside the wind window')
def _max_error_wind(c: RunContext) -> float | None:
    return _max_norm(c.e[c.in_wind])


@metric('rmse_axis', 'm', 'position RMSE per axis over the run')
def _rmse_axis(c: RunContext) -> dict[str, float | None]:
    return {a: _rms(c.e[:, i]) for i, a in enumerate('xyz')}


@metric('attitude_rmse', 'rad', 'ZYX Euler angles against the attitude set-point')
def _attitude_rmse(c: RunContext) -> dict[str, float | None]:
    _, (io, isp) = align(c.record, c.truth, 'attitude_setpoint')
    q = c.quaternions
    eul = np.column_stack(euler_from_quaternion_xyzw(q[:, 0], q[:, 1], q[:, 2], q[:, 3])) \
        if len(q) else np.zeros((0, 3))
    sp = c.record.columns('attitude_setpoint', ('roll', 'pitch', 'yaw'))[isp]
    de = wrap_angle(eul[io] - sp) if len(io) else np.zeros((0, 3))
    return {a: _rms(de[:, i]) for i, a in enumerate(('phi', 'theta', 'psi'))}


@metric('max_tilt', 'rad', 'largest angle of the body z axis from world z')
def _max_tilt(c: RunContext) -> float | None:
    q = c.quaternions
    return (float(np.max(tilt_from_quaternion_xyzw(q[:, 0], q[:, 1], q[:, 2], q[:, 3])))
            if len(q) else None)


@metric('control_effort', 'N^2 s (mixed: N^2 s, (N m)^2 s)',
        'integral of ||[U1 - m g, U2, U3, U4]||^2 dt, zero-order hold')
def _control_effort_metric(c: RunContext) -> float | None:
    return _control_effort(c.record, c.p)


@metric('saturation_steps', 'steps', 'steps with a saturated rotor')
def _saturation_steps(c: RunContext) -> int | None:
    if not _n(c.record, 'rotor_speeds'):
        return None
    return int(np.count_nonzero(c.record.column('rotor_speeds', 'saturated') > 0))


@metric('observer_rmse', '', 'observer disturbance estimates against the true wind '
        'accelerations, over the run', _OBS_UNITS)
def _observer_rmse_metric(c: RunContext) -> dict:
    return c.observers[0]


@metric('steps', 'steps', 'integration steps (ground-truth messages - 1)')
def _steps(c: RunContext) -> int:
    return max(_n(c.record, c.truth) - 1, 0)


@metric('sim_time', 's', 'simulated time from the first to the last ground truth')
def _sim_time(c: RunContext) -> float | None:
    return c.sim_time


@metric('wall_time', 's', 'wall time of the run')
def _wall_time(c: RunContext) -> float | None:
    return _num(c.run.get('wall_time'))


@metric('real_time_factor', '', 'simulated time over wall time')
def _real_time_factor(c: RunContext) -> float | None:
    rtf = _num(c.run.get('real_time_factor'))
    wall = _num(c.run.get('wall_time'))
    if rtf is None and wall and c.sim_time is not None:
        rtf = c.sim_time / wall
    return rtf


@metric('scenario', '', 'scenario name')
def _scenario(c: RunContext) -> Any:
    return c.run.get('scenario')


@metric('seed', '', 'seed of the run')
def _seed(c: RunContext) -> Any:
    seed = c.run.get('seed')
    if seed is None and c.bag_params is not None:
        seed = c.bag_params.get('seed')
    return seed


@metric('parameter_hash', '', 'canonical hash of the flat resolved parameters')
def _parameter_hash(c: RunContext) -> Any:
    ph = c.run.get('parameter_hash')
    if ph is None and c.bag_params is not None:
        ph = parameter_hash(c.bag_params)
    return ph


@metric('max_error', 'm', 'largest 3-D position error over the run')
def _max_error(c: RunContext) -> float | None:
    return float(np.max(c.norms)) if len(c.norms) else None


@metric('final_error', 'm', '3-D position error at the last step')
def _final_error(c: RunContext) -> float | None:
    return float(c.norms[-1]) if len(c.norms) else None


@metric('observer_rmse_wind', '', 'observer estimates against the truth inside the wind window',
        _OBS_UNITS)
def _observer_rmse_wind(c: RunContext) -> dict:
    return c.observers[1]


@metric('max_rotor_speed', 'rad/s', 'fastest rotor speed applied')
def _max_rotor_speed(c: RunContext) -> float | None:
    if not _n(c.record, 'rotor_speeds'):
        return None
    return float(np.max(c.record.columns('rotor_speeds', ('w1', 'w2', 'w3', 'w4'))))


@metric('min_rotor_speed', 'rad/s', 'slowest rotor speed applied')
def _min_rotor_speed(c: RunContext) -> float | None:
    if not _n(c.record, 'rotor_speeds'):
        return None
    return float(np.min(c.record.columns('rotor_speeds', ('w1', 'w2', 'w3', 'w4'))))


@metric('matched_steps', 'steps', 'steps with both ground truth and reference')
def _matched_steps(c: RunContext) -> int:
    return int(len(c.keys))


@metric('recorder_wall_time', 's', "wall time between the recorder's first and last message")
def _recorder_wall_time(c: RunContext) -> float | None:
    return _num((c.record.meta.get('recorder') or {}).get('wall_time'))


@metric('recorder_real_time_factor', '', 'simulated time over the recorder wall time')
def _recorder_rtf(c: RunContext) -> float | None:
    wall = _recorder_wall_time(c)
    return c.sim_time / wall if wall and c.sim_time is not None else None


@metric('defaulted_parameters', '', 'parameters the metrics needed and the run did not give')
def _defaulted(c: RunContext) -> list[str]:
    return c.defaulted


@metric('absent_topics', '', 'optional topics (the observers\' estimates) of which the run '
        'has no message, e.g. from a replacement node that publishes none: the observer '
        'metrics that need them are null')
def _absent_topics(c: RunContext) -> list[str]:
    return sorted(c.record.meta.get('absent_topics') or [])


#: Seconds at the end of a run over which ``rmse_3d_last_5s`` is taken.
LAST_WINDOW = 5.0


@metric('rmse_3d_last_5s', 'm', f'3-D position RMSE over the last {LAST_WINDOW:g} s of the run '
        '(a sweep calls a finished run unstable when it is 0.5 m or more)')
def _rmse_3d_last_5s(c: RunContext) -> float | None:
    keys, e = c.keys, c.e
    if not len(keys):
        return None
    sel = keys >= keys[-1] - time_key(LAST_WINDOW)
    return float(np.sqrt(np.mean(np.sum(e[sel] ** 2, axis=1))))


@metric('force_effort', 'N^2 s', 'sum over the integrated steps of |U1 R e3 - m g e3|^2 dt: '
        'the net rotor force besides hovering (the budget the baselines are tuned under)')
def _force_effort(c: RunContext) -> float | None:
    return c.efforts['force_effort']


@metric('moment_effort', 'N m s', 'sum over the integrated steps of (|U2| + |U3| + |U4|) dt '
        '(the moment budget the baselines are tuned under)')
def _moment_effort(c: RunContext) -> float | None:
    return c.efforts['moment_effort']


def budget_efforts(record: RunRecord, p: Mapping[str, Any], until: float = math.inf
                   ) -> dict[str, float | None]:
    """The two effort measures the baselines are tuned against, over the integrated steps
    (zero-order hold: the control of step k acts for one time step, k = 0 .. N - 1):

    * ``force_effort`` = sum_k |U1 R e3 - m g e3|^2 dt (N^2 s): the net force the rotors
      produce besides hovering, with the true thrust axis R e3;
    * ``moment_effort`` = sum_k (|U2| + |U3| + |U4|) dt (N m s), tests/flights.py's.

    ``until``: only the steps that start before this time (s).  ``None`` where the record has
    no control or no state.
    """
    state = truth_topic(record)
    if not len(record.stamps.get('control', ())) or not len(record.stamps.get(state, ())):
        return {'force_effort': None, 'moment_effort': None}
    keys, (ic, iq) = align(record, 'control', state)
    ic, iq = ic[:-1], iq[:-1]          # the last published step is not integrated
    if math.isfinite(until):
        keep = keys[:-1] < time_key(until)
        ic, iq = ic[keep], iq[keep]
    u = record.columns('control', ('fz', 'tx', 'ty', 'tz'))[ic]
    q = record.columns(state, ('qx', 'qy', 'qz', 'qw'))[iq]
    axis = rotation_matrix_from_quaternion_xyzw(q[:, 0], q[:, 1], q[:, 2], q[:, 3])[:, :, 2]
    force = u[:, :1] * axis
    force[:, 2] -= float(p['mass']) * float(p['gravity'])
    dt = float(p['time_step'])
    return {'force_effort': float(np.sum(force * force) * dt),
            'moment_effort': float(np.sum(np.abs(u[:, 1:])) * dt)}


def null_for_absent(record: RunRecord) -> list[str]:
    """The flattened metric keys that are None because their topic is absent (``NEEDS``)."""
    keys = {name: key for key, name in (record.meta.get('topics') or {}).items()}
    out: list[str] = []
    for name in sorted(record.meta.get('absent_topics') or []):
        out.extend(NEEDS.get(keys.get(name, name.rsplit('/', 1)[-1]), ()))
    return out


def compute_metrics(record: RunRecord, params: Mapping[str, Any]) -> dict[str, Any]:
    """Every registered metric of a run, in registry order (SPEC section 9 keys first).

    Position error ``e = p_odometry - p_reference`` at the common steps; windows by integer
    microseconds; ``control_effort`` holds each input until the next (as the plant applies it)
    over [first, last odometry stamp); ``observer_rmse`` compares the position observer's
    dz, dx, dy with R(q) f_wind / m and the attitude observer's d_roll, d_pitch, d_yaw with
    tx/Ix, ty/Iy, tz/Iz; run facts (wall time, scenario, seed, hash) from ``record.meta['run']``
    or, for seed and hash, from the bag's stored parameters.
    """
    ctx = RunContext(record, params)
    return {m.name: m.factory(ctx) for m in METRICS}


def _num(v: Any) -> float | None:
    if v is None or isinstance(v, bool):
        return None
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _control_effort(record: RunRecord, p: Mapping[str, Any]) -> float | None:
    state = truth_topic(record)
    if not _n(record, 'control') or not _n(record, state):
        return None
    t_odo = record.stamps[state]
    k0, k1 = time_key(t_odo[0]), time_key(t_odo[-1])
    keys, first = np.unique(time_keys(record.stamps['control']), return_index=True)
    sel = (keys >= k0) & (keys < k1)
    keys, rows = keys[sel], first[sel]
    if not len(keys):
        return 0.0
    u = record.columns('control', ('fz', 'tx', 'ty', 'tz'))[rows]
    u = u - np.array([p['mass'] * p['gravity'], 0.0, 0.0, 0.0])
    edges = np.append(keys, k1).astype(float) / TIME_KEYS_PER_SECOND
    dt = np.diff(edges)
    return float(np.sum(np.sum(u * u, axis=1) * dt))


def _observer_rmse(record: RunRecord, p: Mapping[str, Any], w0: int, w1: int):
    names_pos = (('z', 'dz', 2), ('x', 'dx', 0), ('y', 'dy', 1))
    names_att = (('phi', 'd_roll', 0), ('theta', 'd_pitch', 1), ('psi', 'd_yaw', 2))
    whole: dict[str, float | None] = {k: None for k in ('z', 'x', 'y', 'phi', 'theta', 'psi')}
    wind = dict(whole)
    if not (_n(record, 'wind_wrench') and _n(record, truth_topic(record))):
        return whole, wind
    kd, acc, ang = true_disturbances(record, p)
    for topic, names, truth in (('position_observer', names_pos, acc),
                                ('attitude_observer', names_att, ang)):
        if not _n(record, topic):
            continue
        ko, ido = np.unique(time_keys(record.stamps[topic]), return_index=True)
        common, ia, ib = np.intersect1d(kd, ko, assume_unique=True, return_indices=True)
        mask = (common >= w0) & (common < w1)
        for key, field, col in names:
            err = record.column(topic, field)[ido[ib]] - truth[ia, col]
            whole[key] = _rms(err)
            wind[key] = _rms(err[mask])
    return whole, wind


# --------------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------------

def flatten(metrics: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    """Nested dicts as dotted keys: {'rmse_axis': {'x': 1}} -> {'rmse_axis.x': 1}."""
    out: dict[str, Any] = {}
    for k, v in metrics.items():
        name = f'{prefix}{k}'
        if isinstance(v, Mapping):
            out.update(flatten(v, name + '.'))
        else:
            out[name] = v
    return out


def format_value(v: Any) -> str:
    if v is None:
        return '-'
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return f'{v:.6g}'
    if isinstance(v, (list, tuple)):
        return ', '.join(str(x) for x in v) or '-'
    return str(v)


def unit_of(key: str) -> str:
    """Unit of a (flattened) metric key, from the registry."""
    name, _, sub = key.partition('.')
    if name not in METRICS:
        return ''
    m = METRICS.entry(name)
    return m.get('sub_units').get(sub, m.get('unit')) if sub else m.get('unit')


def metrics_table(metrics: Mapping[str, Any]) -> str:
    """A Markdown table: quantity | value | unit."""
    lines = ['| quantity | value | unit |', '|---|---|---|']
    for k, v in flatten(metrics).items():
        lines.append(f'| {k} | {format_value(v)} | {unit_of(k)} |')
    return '\n'.join(lines) + '\n'


def comparison_table(named: Sequence[tuple[str, Mapping[str, Any]]]) -> str:
    """A Markdown table with one column per run."""
    flat = [(n, flatten(m)) for n, m in named]
    keys: list[str] = []
    for _, f in flat:
        keys.extend(k for k in f if k not in keys)
    head = '| quantity | ' + ' | '.join(n for n, _ in flat) + ' | unit |'
    lines = [head, '|---|' + '---|' * len(flat) + '---|']
    for k in keys:
        vals = ' | '.join(format_value(f.get(k)) for _, f in flat)
        lines.append(f'| {k} | {vals} | {unit_of(k)} |')
    return '\n'.join(lines) + '\n'


def _json_safe(v: Any) -> Any:
    v = plain(v)
    if isinstance(v, dict):
        return {k: _json_safe(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_json_safe(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def write_metrics(metrics: Mapping[str, Any], out_dir: str | Path,
                  title: str | None = None) -> tuple[Path, Path]:
    """Write ``metrics.json`` and ``metrics.md`` (a readable table) into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    jpath, mpath = out / 'metrics.json', out / 'metrics.md'
    jpath.write_text(json.dumps(_json_safe(metrics), indent=2, allow_nan=False) + '\n')
    head = f'# Metrics: {title}\n\n' if title else '# Metrics\n\n'
    mpath.write_text(head + metrics_table(metrics))
    return jpath, mpath


def write_comparison(named: Sequence[tuple[str, Mapping[str, Any]]],
                     out_dir: str | Path) -> tuple[Path, Path]:
    """Write ``comparison.json`` ({run: metrics}) and ``comparison.md`` (side by side)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    jpath, mpath = out / 'comparison.json', out / 'comparison.md'
    jpath.write_text(json.dumps({n: _json_safe(m) for n, m in named}, indent=2,
                                allow_nan=False) + '\n')
    mpath.write_text('# Comparison\n\n' + comparison_table(named))
    return jpath, mpath
