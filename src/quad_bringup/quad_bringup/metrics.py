"""Metrics of a run (SPEC.md section 9), from a ``RunRecord``; no ROS import.

Rows of different topics are matched by step time: stamps are rounded to integer microseconds
and intersected (so 10.000000000001 and 9.999999999999 are the same step, and a topic that
misses a step only drops that step from the comparisons that need it).  Every window test uses
the same integer microseconds, so a step on a window edge is classified exactly.

All values are SI (m, rad, N, s).  A metric whose inputs are empty (e.g. the wind window lies
outside the run) is ``None`` (JSON has no NaN).
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from quad_common import parameters as qparams
from quad_common.records import RunRecord
from quad_common.rotations import (euler_from_quaternion, rotation_matrix_from_quaternion,
                                   tilt_from_quaternion, wrap_angle)

from .plain import canonical_hash, plain

#: The keys SPEC section 9 requires, in the order the tables show them.
SPEC_KEYS = ('rmse_3d', 'rmse_3d_after_5s', 'rmse_3d_wind', 'rmse_3d_calm', 'max_error_wind',
             'rmse_axis', 'attitude_rmse', 'max_tilt', 'control_effort', 'saturation_steps',
             'observer_rmse', 'steps', 'sim_time', 'wall_time', 'real_time_factor', 'scenario',
             'seed', 'parameter_hash')

#: Units for the tables.
UNITS = {
    'rmse_3d': 'm', 'rmse_3d_after_5s': 'm', 'rmse_3d_wind': 'm', 'rmse_3d_calm': 'm',
    'max_error_wind': 'm', 'max_error': 'm', 'final_error': 'm', 'rmse_axis': 'm',
    'attitude_rmse': 'rad', 'max_tilt': 'rad', 'control_effort': 'N^2 s (mixed: N^2 s, '
    '(N m)^2 s)', 'saturation_steps': 'steps', 'observer_rmse.z': 'm/s^2',
    'observer_rmse.x': 'm/s^2', 'observer_rmse.y': 'm/s^2', 'observer_rmse.phi': 'rad/s^2',
    'observer_rmse.theta': 'rad/s^2', 'observer_rmse.psi': 'rad/s^2', 'steps': '',
    'sim_time': 's', 'wall_time': 's', 'real_time_factor': '', 'max_rotor_speed': 'rad/s',
    'min_rotor_speed': 'rad/s', 'recorder_wall_time': 's', 'matched_steps': 'steps',
}
for _k in ('z', 'x', 'y', 'phi', 'theta', 'psi'):
    UNITS[f'observer_rmse_wind.{_k}'] = UNITS[f'observer_rmse.{_k}']

#: Parameters the metrics read (defaults from quad_common.parameters when absent).
USED_PARAMETERS = ('mass', 'gravity', 'inertia_xx', 'inertia_yy', 'inertia_zz', 'wind_start',
                   'wind_end', 'time_step')

_US = 1e6  # stamp resolution for matching: 1 microsecond


def parameter_hash(params: Mapping[str, Any]) -> str:
    """Canonical hash of a parameter dict (``plain.canonical_hash``)."""
    return canonical_hash(params)


def _keys(stamps: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(stamps, dtype=float) * _US).astype(np.int64)


def align(record: RunRecord, *topic_names: str) -> tuple[np.ndarray, list[np.ndarray]]:
    """Common step stamps (integer microseconds) of several topics and, per topic, the row
    index of each common step (first row when a stamp repeats)."""
    common: np.ndarray | None = None
    firsts = []
    for name in topic_names:
        keys, first = np.unique(_keys(record.stamps.get(name, np.zeros(0))), return_index=True)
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
    specs = qparams.all_specs()
    merged = dict(params)
    defaulted = [k for k in USED_PARAMETERS if k not in params]
    for k in defaulted:
        merged[k] = specs[k].default
    return merged, defaulted


def position_errors(record: RunRecord) -> tuple[np.ndarray, np.ndarray]:
    """Step keys (us) and odometry position minus reference position, (n, 3)."""
    keys, (io, ir) = align(record, 'odometry', 'reference')
    p = record.columns('odometry', ('x', 'y', 'z'))[io]
    r = record.columns('reference', ('x', 'y', 'z'))[ir]
    return keys, p - r


def true_disturbances(record: RunRecord, params: Mapping[str, Any]):
    """Step keys (us), world-frame wind acceleration (n, 3) [m/s^2] = R(q) f_body / m, and
    angular wind acceleration (n, 3) [rad/s^2] = [tx/Ix, ty/Iy, tz/Iz], at the steps common to
    wind_wrench and odometry."""
    keys, (iw, io) = align(record, 'wind_wrench', 'odometry')
    f = record.columns('wind_wrench', ('fx', 'fy', 'fz'))[iw]
    tq = record.columns('wind_wrench', ('tx', 'ty', 'tz'))[iw]
    q = record.columns('odometry', ('qx', 'qy', 'qz', 'qw'))[io]
    rot = rotation_matrix_from_quaternion(q[:, 0], q[:, 1], q[:, 2], q[:, 3])
    acc = np.einsum('nij,nj->ni', rot, f) / params['mass']
    inertia = np.array([params['inertia_xx'], params['inertia_yy'], params['inertia_zz']])
    return keys, acc, tq / inertia


def compute_metrics(record: RunRecord, params: Mapping[str, Any]) -> dict[str, Any]:
    """The SPEC section 9 metrics of a run (plus a few extra keys).

    * position error ``e = p_odometry - p_reference`` at the common steps; ``rmse_3d`` =
      sqrt(mean |e|^2) over the run, ``rmse_3d_after_5s`` over t >= 5 s, ``rmse_3d_wind`` over
      ``wind_start <= t < wind_end``, ``rmse_3d_calm`` over the other steps, ``max_error_wind``
      = max |e| in the window, ``rmse_axis`` per axis over the run;
    * ``attitude_rmse``: ZYX Euler angles of the odometry quaternion against the attitude
      set-point's roll, pitch, yaw of the same step (differences wrapped to [-pi, pi));
    * ``max_tilt``: max over odometry steps of acos(R[2,2]) (angle of body z from world z);
    * ``control_effort``: integral over time of ||[U1 - m g, U2, U3, U4]||^2 dt from the
      ``control`` topic (fz = U1; tx, ty, tz = U2..U4), each input held until the next one
      (zero-order hold, as the plant applies it) and counted only over the simulated span
      [first, last odometry stamp); units mix N^2 s and (N m)^2 s, as the definition does;
    * ``saturation_steps``: rotor_speeds rows with saturated > 0;
    * ``observer_rmse``: position observer dz, dx, dy against the true wind acceleration
      R(q) f_wind / m (wind_wrench force is in base_link; q from the odometry of the same step)
      and attitude observer d_roll, d_pitch, d_yaw against tx/Ix, ty/Iy, tz/Iz;
    * ``steps`` = odometry rows - 1 (integration steps), ``sim_time`` = last - first odometry
      stamp;
    * ``wall_time``, ``real_time_factor``, ``scenario``, ``seed``, ``parameter_hash`` from
      ``record.meta['run']`` when present; otherwise seed and parameter_hash come from
      ``record.meta['parameters']`` when the record has them, and the rest is None.

    Extra keys: ``max_error``, ``final_error``, ``observer_rmse_wind`` (inside the window),
    ``max_rotor_speed``, ``min_rotor_speed``, ``matched_steps``, ``recorder_wall_time`` (wall
    time between the first and last message the recorder wrote, from the bag's
    ``quad_eso_mpc.recorder`` custom data) and ``recorder_real_time_factor`` (sim_time over it),
    ``defaulted_parameters`` (parameters the metrics needed and ``params`` lacked).
    """
    p, defaulted = _merged_params(params)
    w0, w1 = round(p['wind_start'] * _US), round(p['wind_end'] * _US)
    out: dict[str, Any] = {}

    # ---- position tracking ------------------------------------------------------------------
    keys, e = position_errors(record)
    in_wind = (keys >= w0) & (keys < w1)
    after5 = keys >= round(5.0 * _US)
    out['rmse_3d'] = _rms_norm(e)
    out['rmse_3d_after_5s'] = _rms_norm(e[after5])
    out['rmse_3d_wind'] = _rms_norm(e[in_wind])
    out['rmse_3d_calm'] = _rms_norm(e[~in_wind])
    out['max_error_wind'] = _max_norm(e[in_wind])
    out['rmse_axis'] = {a: _rms(e[:, i]) for i, a in enumerate('xyz')}

    # ---- attitude ---------------------------------------------------------------------------
    _, (io, isp) = align(record, 'odometry', 'attitude_setpoint')
    q = record.columns('odometry', ('qx', 'qy', 'qz', 'qw'))
    eul = np.column_stack(euler_from_quaternion(q[:, 0], q[:, 1], q[:, 2], q[:, 3])) \
        if len(q) else np.zeros((0, 3))
    sp = record.columns('attitude_setpoint', ('roll', 'pitch', 'yaw'))[isp]
    de = wrap_angle(eul[io] - sp) if len(io) else np.zeros((0, 3))
    out['attitude_rmse'] = {a: _rms(de[:, i]) for i, a in enumerate(('phi', 'theta', 'psi'))}
    out['max_tilt'] = (float(np.max(tilt_from_quaternion(q[:, 0], q[:, 1], q[:, 2], q[:, 3])))
                       if len(q) else None)

    # ---- control effort ---------------------------------------------------------------------
    out['control_effort'] = _control_effort(record, p)

    # ---- rotors -----------------------------------------------------------------------------
    if _n(record, 'rotor_speeds'):
        w = record.columns('rotor_speeds', ('w1', 'w2', 'w3', 'w4'))
        out['saturation_steps'] = int(np.count_nonzero(record.column('rotor_speeds',
                                                                     'saturated') > 0))
        out['max_rotor_speed'] = float(np.max(w))
        out['min_rotor_speed'] = float(np.min(w))
    else:
        out['saturation_steps'] = None
        out['max_rotor_speed'] = out['min_rotor_speed'] = None

    # ---- observers --------------------------------------------------------------------------
    out['observer_rmse'], out['observer_rmse_wind'] = _observer_rmse(record, p, w0, w1)

    # ---- run --------------------------------------------------------------------------------
    n_odo = _n(record, 'odometry')
    t_odo = record.stamps.get('odometry', np.zeros(0))
    out['steps'] = max(n_odo - 1, 0)
    out['sim_time'] = float(t_odo[-1] - t_odo[0]) if n_odo else None
    run = record.meta.get('run') or {}
    bag_params = record.meta.get('parameters')
    out['wall_time'] = _num(run.get('wall_time'))
    rtf = _num(run.get('real_time_factor'))
    if rtf is None and out['wall_time'] and out['sim_time'] is not None:
        rtf = out['sim_time'] / out['wall_time']
    out['real_time_factor'] = rtf
    out['scenario'] = run.get('scenario')
    seed = run.get('seed')
    if seed is None and isinstance(bag_params, Mapping):
        seed = bag_params.get('seed')
    out['seed'] = seed
    ph = run.get('parameter_hash')
    if ph is None and isinstance(bag_params, Mapping):
        ph = parameter_hash(bag_params)
    out['parameter_hash'] = ph

    # ---- extras -----------------------------------------------------------------------------
    norms = np.sqrt(np.sum(e * e, axis=1))
    out['max_error'] = float(np.max(norms)) if len(norms) else None
    out['final_error'] = float(norms[-1]) if len(norms) else None
    out['matched_steps'] = int(len(keys))
    rec = record.meta.get('recorder') or {}
    out['recorder_wall_time'] = _num(rec.get('wall_time'))
    out['recorder_real_time_factor'] = (
        out['sim_time'] / out['recorder_wall_time']
        if out['recorder_wall_time'] and out['sim_time'] is not None else None)
    out['defaulted_parameters'] = defaulted
    return out


def _num(v: Any) -> float | None:
    if v is None or isinstance(v, bool):
        return None
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _control_effort(record: RunRecord, p: Mapping[str, Any]) -> float | None:
    if not _n(record, 'control') or not _n(record, 'odometry'):
        return None
    t_odo = record.stamps['odometry']
    k0, k1 = round(t_odo[0] * _US), round(t_odo[-1] * _US)
    keys, first = np.unique(_keys(record.stamps['control']), return_index=True)
    sel = (keys >= k0) & (keys < k1)
    keys, rows = keys[sel], first[sel]
    if not len(keys):
        return 0.0
    u = record.columns('control', ('fz', 'tx', 'ty', 'tz'))[rows]
    u = u - np.array([p['mass'] * p['gravity'], 0.0, 0.0, 0.0])
    edges = np.append(keys, k1).astype(float) / _US
    dt = np.diff(edges)
    return float(np.sum(np.sum(u * u, axis=1) * dt))


def _observer_rmse(record: RunRecord, p: Mapping[str, Any], w0: int, w1: int):
    names_pos = (('z', 'dz', 2), ('x', 'dx', 0), ('y', 'dy', 1))
    names_att = (('phi', 'd_roll', 0), ('theta', 'd_pitch', 1), ('psi', 'd_yaw', 2))
    whole: dict[str, float | None] = {k: None for k in ('z', 'x', 'y', 'phi', 'theta', 'psi')}
    wind = dict(whole)
    if not (_n(record, 'wind_wrench') and _n(record, 'odometry')):
        return whole, wind
    kd, acc, ang = true_disturbances(record, p)
    for topic, names, truth in (('position_observer', names_pos, acc),
                                ('attitude_observer', names_att, ang)):
        if not _n(record, topic):
            continue
        ko, ido = np.unique(_keys(record.stamps[topic]), return_index=True)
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


def _unit(key: str) -> str:
    if key in UNITS:
        return UNITS[key]
    return UNITS.get(key.split('.')[0], '')


def metrics_table(metrics: Mapping[str, Any]) -> str:
    """A Markdown table: quantity | value | unit."""
    lines = ['| quantity | value | unit |', '|---|---|---|']
    for k, v in flatten(metrics).items():
        lines.append(f'| {k} | {format_value(v)} | {_unit(k)} |')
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
        lines.append(f'| {k} | {vals} | {_unit(k)} |')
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
