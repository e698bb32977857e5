"""The controllers' numba kernels (``quad_kernels.control``) against their numpy paths,
bit for bit: the ESO banks of ``BatchPositionCore`` / ``BatchAttitudeCore`` and the batched
eso_mpc and pid position and attitude laws.

Each part is made twice from the same parameters, once with ``QUAD_BATCH_KERNELS=0`` (the
numpy path) and once with the kernels on, and both are fed the same inputs for many steps;
after every step the outputs (the set-point or command, the observer rows) and the state
(the observers' ``E``, the position law's integral) are compared as int64 views.  The
parameters vary per case (masses, limits, bandwidths, both discretisations, weights and
mixed MPC horizons, so padded terms occur); the inputs include thrust that the clamps cut
(to zero as well), tilts past the limits, angles far outside [-pi, pi) (the remainder path
of the wrap), -0.0, NaN and inf; the inputs are also passed as offset and strided views
(what ``MixedLaw`` and other callers may hand a law).

**Tolerance: exactly 0** on every value that is not a NaN: the same 64 bits, so -0.0
against 0.0 and +-inf count.  The kernels do each case's arithmetic in the numpy path's
order on the numpy path's constants, without fastmath (no FMA, no re-association), and with
the C library's sin, cos and asin (the floats ``laws.transcendental`` gives the numpy
path), so any other difference is a bug.  NaNs must sit at the same elements; their sign
and payload are not compared (IEEE 754 does not specify them, and LLVM may swap the
operands of a commutative operation; nothing reads a NaN's bits).  Each of these
deliberate changes made these tests fail when tried: a re-association (``a0 e1 + (a1 e2 +
a2 e3)`` in the LESO update, ``(c1 x1 + c2 x2)`` first in the MPC numerator, ``(r1 r2)``
first in the torque coupling, ``kd rate + ki int`` first in the pid attitude law,
``m (acc / thrust)`` in the pid position law), a reciprocal in place of a division in the
attitude MPC, and flipped comparisons (``not thrust >= lo`` in a thrust clamp, ``x > 0``
for ``x >= 0`` in the angle wrap).
"""
from __future__ import annotations

import math
from typing import Any

# numba is a requirement (requirements.txt): without it these tests fail, they do not skip
import numba  # noqa: F401
import numpy as np
import pytest

from quad_batch import kernels
from quad_batch.laws.common import wrap_angle
from quad_batch.laws.eso_mpc import BatchedEsoMpcAttitudeLaw, BatchedEsoMpcPositionLaw
from quad_batch.laws.pid import BatchedPidAttitudeLaw, BatchedPidPositionLaw
from quad_batch.observers import BatchAttitudeCore, BatchPositionCore, wrap
from quad_common.graph import node_parameters
from quad_common.measurement import Measurement
from quad_common.samples import (
    AttitudeCommand,
    AttitudeSetpoint,
    ControlInput,
    ReferenceSample,
)
from quad_kernels import control as control_kernel

B = 48
STEPS = 150


def _unequal(x: Any, y: Any) -> int:
    """Elements whose 64 bits differ (-0.0 against 0.0 counts), except two NaNs (a NaN
    against a number counts)."""
    x = np.ascontiguousarray(x, dtype=float)
    y = np.ascontiguousarray(y, dtype=float)
    assert x.shape == y.shape
    differ = x.view(np.int64) != y.view(np.int64)
    return int(np.count_nonzero(differ & ~(np.isnan(x) & np.isnan(y))))


def _pair(make: Any, monkeypatch: pytest.MonkeyPatch) -> tuple[Any, Any]:
    """``make()`` with the kernels off, then on."""
    monkeypatch.setenv(kernels.ENV, '0')
    numpy_part = make()
    monkeypatch.delenv(kernels.ENV)
    return numpy_part, make()


# --- the float remainder and the angle wrap ---------------------------------------------------
def _awkward(rng: np.random.Generator) -> np.ndarray:
    tau = 2.0 * math.pi
    special = [0.0, -0.0, math.pi, -math.pi, tau, -tau, 2 * tau, -3 * tau, 1e-300, -1e-300,
               5e-324, -5e-324, np.nextafter(tau, 0), -np.nextafter(tau, 0),
               np.nextafter(-math.pi, 0), np.nextafter(-math.pi, -4), 1e17, -1e17, 1e300,
               -1e300, np.inf, -np.inf, np.nan]
    return np.concatenate([special, rng.uniform(-20, 20, 2000), rng.normal(0, 1e-15, 200),
                           -math.pi + rng.normal(0, 1e-15, 200),
                           rng.uniform(-1e6, 1e6, 200)])


def test_float_remainder_is_numpys():
    """numba's float ``%`` is ``np.remainder`` (Python's ``%``) bit for bit, negative
    operands, zeros of either sign and ``|x| >= tau`` included."""
    x = _awkward(np.random.default_rng(1))
    tau = 2.0 * math.pi
    with np.errstate(invalid='ignore'):
        for d in (tau, 1.0, 0.3, 7.5):
            want = np.remainder(x, d)
            got = np.array([control_kernel._remainder(float(v), d) for v in x])
            assert _unequal(got, want) == 0, d
            assert np.array_equal(np.isnan(got), np.isnan(want))
        py = np.array([math.nan if not math.isfinite(v) else float(v) % tau for v in x])
        assert _unequal(np.remainder(x, tau), py) == 0


def test_wrap_angle_is_the_numpy_wraps():
    x = _awkward(np.random.default_rng(2))
    with np.errstate(invalid='ignore'):
        want = wrap_angle(x)
        assert _unequal(want, wrap(x)) == 0
    got = np.array([control_kernel._wrap_angle(float(v)) for v in x])
    assert _unequal(got, want) == 0
    assert np.array_equal(np.isnan(got), np.isnan(want))


# --- inputs ------------------------------------------------------------------------------------
class _Inputs:
    """Random measurements, references, set-points and disturbances over B cases, with
    poisoned columns: NaN (col 1), inf (col 2), -0.0 (col 3), angles past +-tau (col 4)."""

    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def __call__(self, k: int) -> tuple[Measurement, ReferenceSample, AttitudeSetpoint,
                                        tuple[np.ndarray, ...], np.ndarray]:
        rng = self.rng

        def vec(scale: float) -> list[np.ndarray]:
            return [rng.normal(0.0, scale, B) for _ in range(3)]
        angles = rng.uniform(-0.8, 0.8, (3, B))
        angles[2] *= 4.5                          # past +-pi: the yaw unwrapping
        angles[:, 4] *= 40.0                      # past +-tau: the remainder path
        cr, sr = np.cos(angles[0]), np.sin(angles[0])
        cp, sp = np.cos(angles[1]), np.sin(angles[1])
        cy, sy = np.cos(angles[2]), np.sin(angles[2])
        rot = [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
               sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr, -sp, cp * sr, cp * cr]
        axis = [rot[2], rot[5], rot[8]]
        axis[2] = np.where(rng.random(B) < 0.05, -axis[2], axis[2])     # upside down
        pos, vel, rates = vec(2.0), vec(3.0), vec(4.0)
        ref = [*vec(2.0), *vec(3.0), *vec(15.0), rng.uniform(-4, 4, B), rng.normal(0, 1, B)]
        ref[8] = np.where(rng.random(B) < 0.1, -40.0, ref[8])    # thrust clamped to min
        dist = vec(8.0)
        setpoint = [*rng.uniform(-4.0, 4.0, (3, B)), rng.uniform(0, 20, B)]
        setpoint[2] = np.where(rng.random(B) < 0.1, setpoint[2] + 30.0, setpoint[2])
        thrust = rng.uniform(-2.0, 25.0, B)
        if k >= 20:
            for v in (pos, vel, rates, dist, axis):
                v[0][1] = np.nan
            ref[8][1] = np.nan
            thrust[1] = np.nan
            angles[1, 1] = np.nan
            pos[2][2], vel[0][2], dist[1][2], ref[1][2] = np.inf, -np.inf, np.inf, -np.inf
            angles[2, 2] = np.inf
            thrust[2] = np.inf
            for v in (pos, vel, rates, dist):
                v[0][3] = v[1][3] = -0.0
            ref[0][3] = ref[3][3] = ref[6][3] = ref[7][3] = 0.0
            angles[0, 3], setpoint[0][3], dist[0][3] = -0.0, 0.0, -0.0
            thrust[3] = -0.0
        meas = Measurement(tuple(pos), tuple(vel), tuple(angles), tuple(rates),
                           tuple(vec(4.0)), tuple(axis), tuple(rot))
        return (meas, ReferenceSample(*ref), AttitudeSetpoint(*setpoint), tuple(dist),
                thrust)


def _params(seed: int) -> tuple[list[dict], list[dict]]:
    """Position and attitude host parameters per case: masses, limits, weights, horizons
    (mixed: padded MPC terms), observer bandwidths and discretisations vary."""
    rng = np.random.default_rng(seed)
    pos, att = [], []
    for i in range(B):
        form = 'zoh' if i % 3 == 0 else 'euler'
        pos.append(node_parameters('position_controller', {
            'mass': float(rng.uniform(0.5, 1.5)), 'max_tilt': float(rng.uniform(0.05, 1.2)),
            'min_thrust': float(rng.choice([0.0, 2.0])),
            'max_thrust': float(rng.uniform(5, 25)),
            'horizon_z': int(rng.integers(5, 14)), 'control_horizon_z': int(rng.integers(1, 5)),
            'horizon_xy': 12, 'control_horizon_xy': int(rng.integers(2, 12)),
            'q_z': [float(v) for v in rng.uniform(0.5, 40, 3)],
            'r_xy': [float(v) for v in rng.uniform(1, 40, 2)],
            'position_eso_bandwidth': float(rng.uniform(2, 12)), 'eso_discretisation': form,
            'eso_enabled': bool(i % 5 != 2),
            'pid_gains_xy': [float(v) for v in rng.uniform(0.1, 3, 3)],
            'pid_gains_z': [float(v) for v in rng.uniform(0.5, 16, 3)]}))
        att.append(node_parameters('attitude_controller', {
            'inertia_xx': float(rng.uniform(3e-3, 1e-2)),
            'inertia_zz': float(rng.uniform(1e-2, 3e-2)),
            'horizon_attitude': int(rng.integers(4, 12)),
            'control_horizon_attitude': int(rng.integers(1, 4)),
            'q_attitude': [float(v) for v in rng.uniform(0.2, 50, 6)],
            'attitude_eso_bandwidth': float(rng.uniform(10, 40)), 'eso_discretisation': form,
            'eso_enabled': bool(i % 7 != 3),
            'pid_gains_attitude': [float(v) for v in rng.uniform([100, 5, 0], [900, 60, 5])]}))
        if i % 4 == 0:   # the control horizon of the whole horizon: the longest terms
            pos[-1]['control_horizon_xy'] = 12
            att[-1]['control_horizon_attitude'] = att[-1]['horizon_attitude']
    return pos, att


def _views(value: Any, how: str) -> Any:
    """``value``'s (B,) arrays as offset (``'offset'``) or strided (``'strided'``) views of
    larger arrays (the same floats), or as they are."""
    if isinstance(value, np.ndarray):
        if how == 'offset':
            big = np.full(B + 5, 7.0)
            big[3:3 + B] = value
            return big[3:3 + B]
        if how == 'strided':
            big = np.full(2 * B, 7.0)
            big[::2] = value
            return big[::2]
        return value
    items = [_views(v, how) for v in value]
    return type(value)(*items) if hasattr(value, '_fields') else tuple(items)


def _flat(out: Any) -> np.ndarray:
    if isinstance(out, AttitudeSetpoint):
        return np.stack([np.asarray(v, dtype=float) for v in out])
    return np.stack([*out.control, *out.virtual])


# --- the laws ----------------------------------------------------------------------------------
POSITION_LAWS = {'eso_mpc': BatchedEsoMpcPositionLaw, 'pid': BatchedPidPositionLaw}
ATTITUDE_LAWS = {'eso_mpc': BatchedEsoMpcAttitudeLaw, 'pid': BatchedPidAttitudeLaw}
#: run-time parameter changes (``update``) of each law
POSITION_CHANGE = {'eso_mpc': {'q_z': [10.0, 3.0, 1.0], 'r_xy': [5.0, 40.0]},
                   'pid': {'pid_gains_xy': [2.0, 1.0, 0.5], 'pid_gains_z': [9.0, 12.0, 1.5]}}
ATTITUDE_CHANGE = {'eso_mpc': {'r_attitude': [2e-3, 1e-3, 5e-4]},
                   'pid': {'pid_gains_attitude': [500.0, 40.0, 2.0]}}


@pytest.mark.parametrize('how', ['plain', 'offset', 'strided'])
@pytest.mark.parametrize('name', list(POSITION_LAWS))
def test_position_law(name, how, monkeypatch):
    pos_p, _ = _params(3)
    a, b = _pair(lambda: POSITION_LAWS[name](pos_p), monkeypatch)
    assert a._kernel is None and b._kernel is not None
    if name == 'eso_mpc':
        assert a.mpc_z.terms > 1 and (a.mpc_z.lam == 0.0).any()      # padded terms
    inputs = _Inputs(5)
    bad: dict[str, int] = {}
    level = clamped = 0
    prev = None
    with np.errstate(all='ignore'):
        for k in range(STEPS):
            if k == STEPS // 2:       # new weights at run time, the integral kept
                changed = [{**p, **POSITION_CHANGE[name]} for p in pos_p]
                a.update(changed)
                b.update(changed)
            meas, ref, _, dist, _ = inputs(k)
            args = _views((meas, ref, dist), how)
            want = _flat(a.step(*args))
            out_b = b.step(*args)
            got = _flat(out_b)
            for key, x, y in (('setpoint', got, want), ('integral', b._integral, a._integral)):
                d = _unequal(x, y)
                if d:
                    bad[key] = bad.get(key, 0) + d
            assert out_b.yaw is args[1].yaw
            if prev is not None:       # the last step's output is not reused
                assert _unequal(_flat(prev[0]), prev[1]) == 0
            prev = (out_b, got.copy())
            level += int((want[3] == 0.0).sum())
            clamped += int((np.abs(want[0]) == a.max_tilt).sum())
    assert not bad, f'unequal 64-bit elements {bad}'
    assert level > 50 and clamped > 50, (level, clamped)


@pytest.mark.parametrize('how', ['plain', 'offset', 'strided'])
@pytest.mark.parametrize('name', list(ATTITUDE_LAWS))
def test_attitude_law(name, how, monkeypatch):
    _, att_p = _params(4)
    a, b = _pair(lambda: ATTITUDE_LAWS[name](att_p), monkeypatch)
    assert a._kernel is None and b._kernel is not None
    if name == 'eso_mpc':
        assert (a.mpc.lam == 0.0).any()
    inputs = _Inputs(6)
    bad = 0
    prev = None
    with np.errstate(all='ignore'):
        for k in range(STEPS):
            if k == STEPS // 2:
                changed = [{**p, **ATTITUDE_CHANGE[name]} for p in att_p]
                a.update(changed)
                b.update(changed)
            meas, _, setpoint, dist, _ = inputs(k)
            args = _views((meas, setpoint, dist), how)
            want = _flat(a.step(*args))
            out_b = b.step(*args)
            assert out_b.control.thrust is args[1].thrust
            got = _flat(out_b)
            bad += _unequal(got, want)
            if name == 'pid':
                bad += _unequal(b._integral, a._integral)
            if prev is not None:
                assert _unequal(_flat(prev[0]), prev[1]) == 0
            prev = (out_b, got.copy())
    assert not bad, f'{bad} unequal 64-bit elements'


# --- the cores' observer banks -----------------------------------------------------------------
class _Given:
    """A stand-in law returning the given output (the banks' inputs, whatever the law)."""

    def __init__(self) -> None:
        self.out: Any = None
        self.seen: list[tuple] = []

    def step(self, meas: Any, command: Any, disturbance: Any) -> Any:
        self.seen.append(tuple(np.array(d, dtype=float) for d in disturbance))
        return self.out


@pytest.mark.parametrize('how', ['plain', 'offset'])
def test_position_bank(how, monkeypatch):
    pos_p, _ = _params(7)
    a, b = _pair(lambda: BatchPositionCore(pos_p, _Given()), monkeypatch)
    assert a.observer.kernel is None and b.observer.kernel is not None
    assert not a.all_enabled
    inputs = _Inputs(8)
    bad: dict[str, int] = {}
    with np.errstate(all='ignore'):
        for k in range(STEPS):
            meas, ref, setpoint, _, thrust = inputs(k)
            meas = _views(meas, how)
            out = AttitudeSetpoint(setpoint[0], setpoint[1], setpoint[2], _views(thrust, how))
            a.law.out = b.law.out = out
            sa, row_a = a.step(meas, ref)
            sb, row_b = b.step(meas, ref)
            assert sa is out and sb is out
            for key, x, y in (('row', row_b, row_a), ('E', b.observer.E, a.observer.E),
                              ('disturbance', b.law.seen[-1], a.law.seen[-1])):
                d = _unequal(x, y)
                if d:
                    bad[key] = bad.get(key, 0) + d
            assert row_b.shape == (9, B) and row_b is not b.observer.E
    assert not bad, f'unequal 64-bit elements {bad}'


@pytest.mark.parametrize('how', ['plain', 'offset'])
def test_attitude_bank(how, monkeypatch):
    _, att_p = _params(9)
    a, b = _pair(lambda: BatchAttitudeCore(att_p, _Given()), monkeypatch)
    assert a.observer.kernel is None and b.observer.kernel is not None
    inputs = _Inputs(10)
    rng = np.random.default_rng(11)
    bad: dict[str, int] = {}
    with np.errstate(all='ignore'):
        for k in range(STEPS):
            meas, _, setpoint, _, _ = inputs(k)
            meas = _views(meas, how)
            virtual = rng.normal(0.0, 50.0, (3, B))
            if k >= 20:
                virtual[:, 1] = np.nan
                virtual[2, 2] = -np.inf
                virtual[:, 3] = -0.0
            v = _views(tuple(virtual), how)
            out = AttitudeCommand(ControlInput(setpoint[3], v[0], v[1], v[2]), v)
            a.law.out = b.law.out = out
            ca, row_a = a.step(meas, setpoint)
            cb, row_b = b.step(meas, setpoint)
            assert ca is out and cb is out
            for key, x, y in (('row', row_b, row_a), ('E', b.observer.E, a.observer.E),
                              ('disturbance', b.law.seen[-1], a.law.seen[-1])):
                d = _unequal(x, y)
                if d:
                    bad[key] = bad.get(key, 0) + d
    assert not bad, f'unequal 64-bit elements {bad}'
    # the yaw estimate went past +-pi (the unwrapping) and stayed finite in clean columns
    assert np.abs(a.observer.E[0, 2, 5:]).max() > math.pi
    assert np.isfinite(a.observer.E[:, :, 5:]).all()


@pytest.mark.parametrize('name', list(POSITION_LAWS))
def test_cores_with_the_laws(name, monkeypatch):
    """The position and attitude cores with the real laws in a loop (each side's set-point
    feeds its attitude core), kernels against numpy."""
    pos_p, att_p = _params(12)

    def make() -> tuple[BatchPositionCore, BatchAttitudeCore]:
        return (BatchPositionCore(pos_p, POSITION_LAWS[name](pos_p)),
                BatchAttitudeCore(att_p, ATTITUDE_LAWS[name](att_p)))
    (pa, aa), (pb, ab) = _pair(make, monkeypatch)
    assert pb.law._kernel is not None and pa.law._kernel is None
    inputs = _Inputs(13)
    bad = 0
    with np.errstate(all='ignore'):
        for k in range(STEPS):
            meas, ref, _, _, _ = inputs(k)
            outs = []
            for pos, att in ((pa, aa), (pb, ab)):
                setpoint, prow = pos.step(meas, ref)
                command, arow = att.step(meas, AttitudeSetpoint(*setpoint))
                outs.append((_flat(setpoint), prow, _flat(command), arow))
            bad += sum(_unequal(x, y) for x, y in zip(*outs))
    assert not bad, f'{bad} unequal 64-bit elements'


def test_the_control_kernel_module_has_its_kernels():
    assert 'control' in kernels.KERNEL_MODULES
    jitted = [v for v in vars(control_kernel).values()
              if isinstance(v, numba.core.registry.CPUDispatcher)]
    assert len(jitted) >= 10
