"""Recorded inputs and outputs of the scalar laws in real closed-loop runs, and the checks
that compare the batched laws with them (helpers of the test_laws_* modules).

``fly`` runs the lockstep cores of ``quad_common.graph`` in ``graph.STEP_ORDER`` (what the
no-ROS loop ``quad_bringup.loop.run`` does, without importing that higher layer) and records
every call of the position and attitude laws: the ``Measurement``, the reference or
set-point, the disturbance estimate the observers handed the law and what the law returned.
A batched law is then fed the same inputs, case b taking run b's, and its outputs are
compared with the scalar ones at every step.
"""
from __future__ import annotations

from functools import lru_cache
from typing import Any, Callable, NamedTuple, Sequence

import numpy as np

from quad_common import graph
from quad_common.measurement import Measurement, input_view
from quad_common.samples import AttitudeSetpoint, ReferenceSample

#: the paper scenario (quad_bringup/config/paper.yaml), wind from 0.5 s and 3 s long so that
#: a run takes about 40 ms
PAPER = {
    'time_step': 0.01, 'duration': 3.0, 'initial_position': [0.5, 0.0, 0.5],
    'initial_euler': [0.0, 0.0, 0.0], 'trajectory': 'helix', 'wind_model': 'dryden_paper',
    'w20': 10.0, 'mean_wind': [0.0, 0.0, 0.0], 'wind_start': 0.5, 'wind_end': 25.0,
    'min_airspeed': 2.0, 'seed': 1, 'eso_enabled': True, 'mpc_solver': 'closed_form',
}
#: the tuned baselines (quad_bringup/config/presets/controller_*.yaml, values only)
PID = {'position_controller': 'pid', 'attitude_controller': 'pid', 'eso_enabled': False,
       'pid_gains_attitude': [861.959, 58.732, 0.0], 'pid_gains_xy': [0.974559, 1.70992, 0.18514],
       'pid_gains_z': [7.54958, 15.2757, 0.947908]}
SE3 = {'position_controller': 'se3', 'attitude_controller': 'se3', 'eso_enabled': False,
       'se3_ki': [0.567851, 0.567851, 0.727132], 'se3_kr': [1.68613, 1.68613, 3.54086],
       'se3_kv': [2.0325, 2.0325, 15.3855], 'se3_kw': [0.16425, 0.16425, 0.344925],
       'se3_kx': [1.86079, 1.86079, 6.65413]}
INDI = {'position_controller': 'indi', 'attitude_controller': 'indi', 'eso_enabled': False,
        'indi_k_att': [684.508, 684.508, 105.461], 'indi_k_rate': [52.5311, 52.5311, 20.6504],
        'indi_kd_pos': [3.12706, 3.12706, 6.02082], 'indi_kp_pos': [2.34216, 2.34216, 4.9234]}
#: sensor_vio.yaml and drag.yaml (values only)
VIO = {'sensor_model': 'noisy', 'sensor_position_noise': 0.05, 'sensor_velocity_noise': 0.05,
       'sensor_attitude_noise': 8.2e-3, 'sensor_rate_noise': 8.7e-4,
       'sensor_latency_steps': 5, 'sensor_latency_scope': 'translation'}
DRAG = {'rotor_drag_coefficient': 3.47e-4,
        'parasitic_drag_coefficients': [7.63e-3, 7.63e-3, 1.53e-2]}


class Call(NamedTuple):
    """One recorded law call."""
    meas: Measurement
    command: Any            # ReferenceSample (position) or AttitudeSetpoint (attitude)
    disturbance: tuple[float, float, float]
    out: Any


class Run(NamedTuple):
    """A closed-loop run's law parameters and calls."""
    position_params: dict[str, Any]
    attitude_params: dict[str, Any]
    position: list[Call]
    attitude: list[Call]


def _record(core: Any, log: list[Call]) -> None:
    inner = core.law.step

    def step(meas: Measurement, command: Any, disturbance: Any) -> Any:
        out = inner(meas, command, disturbance)
        log.append(Call(meas, command, tuple(disturbance), out))
        return out
    core.law.step = step


def fly(overrides: dict[str, Any]) -> Run:
    """One closed-loop run of the paper scenario with ``overrides``; every law call logged."""
    values = {**PAPER, **overrides}
    params = {s.name: graph.node_parameters(s.name, values) for s in graph.LOCKSTEP_NODES}
    cores = {s.name: graph.build_core(s, params[s.name]) for s in graph.LOCKSTEP_NODES}
    source = next(s for s in graph.LOCKSTEP_NODES if s.lead_outputs)
    plant = cores[source.name]
    views = {t.key: v for s in graph.STEP_ORDER for t in s.inputs
             if (v := input_view(t.type)) is not None}
    position: list[Call] = []
    attitude: list[Call] = []
    _record(cores['position_controller'], position)
    _record(cores['attitude_controller'], attitude)
    for k in range(plant.last_step + 1):
        values = dict(plant.lead(k))
        viewed = {key: views[key](values[key]) for key in values if key in views}
        for spec in graph.STEP_ORDER:
            out = cores[spec.name].step(k, {t.key: viewed.get(t.key, values.get(t.key))
                                            for t in spec.inputs})
            values.update(out)
            viewed.update({key: views[key](out[key]) for key in out if key in views})
        assert plant.failure is None, plant.failure
    return Run(params['position_controller'], params['attitude_controller'], position,
               attitude)


@lru_cache(maxsize=None)
def _fly_cached(key: str) -> Run:
    import json
    return fly(json.loads(key))


def fly_all(cases: Sequence[dict[str, Any]]) -> list[Run]:
    """``fly`` of each case (cached per process: several test modules share runs)."""
    import json
    return [_fly_cached(json.dumps(c, sort_keys=True)) for c in cases]


# --- flattening to (steps, fields, B) arrays ------------------------------------------------
def _flat_meas(m: Measurement) -> tuple[float, ...]:
    return (*m.position, *m.velocity, *m.euler, *m.euler_rates, *m.body_rates,
            *m.thrust_axis, *m.rotation)


def _batch_meas(a: np.ndarray) -> Measurement:
    rows = tuple(a)
    return Measurement(rows[0:3], rows[3:6], rows[6:9], rows[9:12], rows[12:15], rows[15:18],
                       rows[18:27])


def _flat_out(out: Any) -> tuple[float, ...]:
    if isinstance(out, AttitudeSetpoint):
        return tuple(out)
    return (*out.control, *out.virtual)      # AttitudeCommand


def _batch_flat(inputs: tuple) -> np.ndarray:
    meas, command, dist = inputs
    return np.stack([*_flat_meas(meas), *command, *dist])


def batched_out(out: Any) -> np.ndarray:
    """A batched law's output as an (n, B) array, the fields in the scalar's order."""
    return np.stack([np.asarray(v, dtype=float) for v in _flat_out(out)])


class Replay(NamedTuple):
    """Inputs and scalar outputs of B runs, step-major: (steps, fields, B)."""
    params: list[dict[str, Any]]
    meas: np.ndarray
    command: np.ndarray
    disturbance: np.ndarray
    out: np.ndarray
    command_type: type

    @property
    def steps(self) -> int:
        return self.meas.shape[0]

    def inputs(self, k: int) -> tuple[Measurement, Any, tuple[np.ndarray, ...]]:
        """The batched inputs of step k (fresh arrays: a law may not keep them safely)."""
        return (_batch_meas(self.meas[k].copy()),
                self.command_type(*self.command[k].copy()),
                tuple(self.disturbance[k].copy()))


def replay(runs: Sequence[Run], loop: str) -> Replay:
    """The calls of ``loop`` ('position' or 'attitude') of ``runs`` as a batch."""
    calls = [getattr(r, loop) for r in runs]
    steps = min(len(c) for c in calls)

    def arr(f: Callable[[Call], Sequence[float]]) -> np.ndarray:
        return np.array([[f(c) for c in cs[:steps]] for cs in calls], dtype=float
                        ).transpose(1, 2, 0).copy()
    params = [getattr(r, f'{loop}_params') for r in runs]
    kind = ReferenceSample if loop == 'position' else AttitudeSetpoint
    return Replay(params, arr(lambda c: _flat_meas(c.meas)), arr(lambda c: tuple(c.command)),
                  arr(lambda c: c.disturbance), arr(lambda c: _flat_out(c.out)), kind)


# --- comparison ----------------------------------------------------------------------------
def bits(a: np.ndarray) -> np.ndarray:
    """The float64 bit patterns (NaN payloads and the sign of zero count)."""
    return np.ascontiguousarray(a, dtype=float).view(np.int64)


def compare(law: Any, rep: Replay,
            before_step: Callable[[int, Any], None] | None = None) -> float:
    """Step ``law`` through ``rep``; assert every output equals the scalar's bit for bit
    (NaN payloads and the sign of zero included; the batched laws take sin, cos, arcsin and
    arctan2 from ``quad_batch.laws.transcendental``, the math module's floats on every CPU).
    Returns the largest |difference| (0.0)."""
    worst = 0.0
    last: tuple[Any, np.ndarray] | None = None
    for k in range(rep.steps):
        if before_step is not None:
            before_step(k, law)
        inputs = rep.inputs(k)
        out = law.step(*inputs)
        assert (bits(_batch_flat(inputs)) == bits(_batch_flat(rep.inputs(k)))).all(), \
            f'step {k}: the law modified its inputs'
        got = batched_out(out)
        out_copy = got.copy()
        want = rep.out[k]
        assert got.shape == want.shape
        diff = np.abs(got - want)
        finite = np.isfinite(diff)
        if finite.any():
            worst = max(worst, float(diff[finite].max()))
        assert_bits(got, want, f'step {k}, (output field, case)')
        if last is not None:
            # what the law returned a step earlier is the caller's: not reused as a buffer
            assert (bits(batched_out(last[0])) == bits(last[1])).all(), \
                f'step {k}: the law overwrote its output of step {k - 1}'
        last = (out, out_copy)
    return worst


# --- random inputs, scalar laws stepped one case at a time ---------------------------------
def case_of(value: Any, b: int) -> Any:
    """Case b of a batched named tuple (or tuple of arrays) as plain floats."""
    if isinstance(value, np.ndarray):
        return float(value[b])
    items = [case_of(v, b) for v in value]
    return type(value)(*items) if hasattr(value, '_fields') else tuple(items)


def random_inputs(rng: np.random.Generator, n: int, nan_every: int = 7
                  ) -> tuple[Measurement, ReferenceSample, AttitudeSetpoint, tuple]:
    """Inputs of every size, some that the laws meet only in a broken run: thrust that the
    clamps cut to zero, tilts past the limits, NaN disturbance estimates (every
    ``nan_every``-th case), a rotation that is orthonormal."""
    def vec(scale: float) -> tuple[np.ndarray, ...]:
        return tuple(rng.normal(0.0, scale, n) for _ in range(3))
    angles = rng.uniform(-0.6, 0.6, (3, n))
    angles[2] *= 8.0
    cr, sr = np.cos(angles[0]), np.sin(angles[0])
    cp, sp = np.cos(angles[1]), np.sin(angles[1])
    cy, sy = np.cos(angles[2]), np.sin(angles[2])
    rot = (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
           sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr, -sp, cp * sr, cp * cr)
    meas = Measurement(vec(2.0), vec(3.0), tuple(angles), vec(4.0), vec(4.0),
                       (rot[2], rot[5], rot[8]), rot)
    ref = ReferenceSample(*vec(2.0), *vec(3.0), *vec(20.0), rng.uniform(-4, 4, n),
                          rng.normal(0, 1, n))
    dist = vec(10.0)
    if nan_every:
        dist[0][::nan_every] = np.nan
    setpoint = AttitudeSetpoint(*tuple(rng.uniform(-4.0, 4.0, (3, n))), rng.uniform(0, 20, n))
    return meas, ref, setpoint, dist


def step_scalars(scalars: Sequence[Any], meas: Measurement, command: Any,
                 dist: Sequence[np.ndarray]) -> np.ndarray:
    """Each scalar law stepped on its case; outputs as (fields, B)."""
    cols = []
    for b, law in enumerate(scalars):
        out = law.step(case_of(meas, b), case_of(command, b), tuple(float(d[b]) for d in dist))
        cols.append(_flat_out(out))
    return np.array(cols, dtype=float).T


def assert_bits(got: np.ndarray, want: np.ndarray, what: str = '') -> None:
    """Bit-for-bit equality (NaN payloads, the sign of zero)."""
    bad = bits(got) != bits(want)
    if bad.any():
        idx = tuple(np.argwhere(bad)[0])
        raise AssertionError(f'{what} {idx}: batched {got[idx]!r}, scalar {want[idx]!r} '
                             f'({int(bad.sum())} values differ)')
