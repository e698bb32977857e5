"""The fused numba plant kernel (``quad_kernels.plant``) against ``BatchPlant``'s numpy
path, bit for bit.

The same inputs go to two ``BatchPlant`` s of one batch, one made with the kernels on, one
with ``QUAD_BATCH_KERNELS=0``, over a short run in each plant condition of the probe
(docs/numba_probe.md): the paper plant, drag, motor lag, drag + motor lag, a slew limit, no
rotor aerodynamics, drag terms that differ per case.  Per-case constants vary; the commands
are a closed-loop hover with noise and spikes that saturate the mixer high and low; the wind
varies; a few columns get NaN / inf / -0.0 inputs.  After every step the state, the rotor
speeds, the wind wrench and the rotor row (what the engine reads after a step) are compared
as int64 views of the float64 arrays.

**Tolerance: exactly 0** on every value that is not a NaN: the same 64 bits, so -0.0 against
0.0 and +-inf count.  The kernel does each case's arithmetic in the numpy path's order of
operations, on the same constants, without fastmath (no FMA, no re-association), so any other
difference is a bug.  The probe showed this comparison fails at once on a single
re-association (``fw0 + (fw1 + fw2 + fw3)``: 168,924 unequal state elements in 4 s at
B = 64).  NaNs must sit at the same elements, but their sign and payload are not compared:
IEEE 754 does not specify them for a NaN result, and LLVM does not keep them (it may swap
the operands of a commutative operation, and x86 returns the first NaN operand).  In the
poisoned columns numpy gives ``0xfff8...`` where the kernel gives ``0x7ff8...`` in some
elements.  Nothing reads a NaN's bits: a non-finite state fails its case either way
(``BatchPlant.check``, the same text).
"""
from __future__ import annotations

# numba is a requirement (requirements.txt): without it these tests fail, they do not skip
import numba
import numpy as np
import pytest

from quad_batch import kernels
from quad_batch.plant import BatchPlant, plant_configs
from quad_common.graph import node_parameters

B = 64
DURATION = 3.0
DRAG = {'rotor_drag_coefficient': 3.47e-4,
        'parasitic_drag_coefficients': [7.63e-3, 7.63e-3, 1.53e-2]}
MOTOR = {'motor_time_constant': 0.05}
CONDITIONS = {
    'paper': {},
    'drag': DRAG,
    'motor': MOTOR,
    'drag_motor': {**DRAG, **MOTOR},
    'slew': {'motor_time_constant': 0.02, 'motor_slew_limit': 3000.0},
    'no_rotor_aero': {'gyroscopic_enabled': False, 'rotor_aero_enabled': False,
                      'drag_coefficients': [0.1, 0.1, 0.2]},
    'mixed_drag': DRAG,     # drag on, off, or parasitic only per case (the np.where path)
}


def _params(condition: str, seed: int = 7) -> list[dict]:
    """B plant parameter dicts of ``condition``, per-case constants varied."""
    base = node_parameters('plant', CONDITIONS[condition])
    rng = np.random.default_rng(seed)
    out = []
    for i in range(B):
        p = dict(base)

        def vary(key: str, rel: float) -> None:
            p[key] = float(base[key]) * float(1.0 + rel * rng.uniform(-1.0, 1.0))
        for key, rel in (('mass', 0.1), ('arm_length', 0.05), ('inertia_xx', 0.1),
                         ('inertia_yy', 0.1), ('inertia_zz', 0.1), ('rotor_inertia', 0.2),
                         ('thrust_coefficient', 0.05), ('torque_coefficient', 0.05),
                         ('wind_torque_coefficient', 0.2), ('air_density', 0.05),
                         ('rotor_area', 0.05), ('max_rotor_speed', 0.05)):
            vary(key, rel)
        if base['rotor_drag_coefficient']:
            vary('rotor_drag_coefficient', 0.2)
            p['parasitic_drag_coefficients'] = [
                float(c) * float(1.0 + 0.2 * rng.uniform(-1, 1))
                for c in base['parasitic_drag_coefficients']]
        if any(base['drag_coefficients']):
            p['drag_coefficients'] = [float(c) * float(1.0 + 0.2 * rng.uniform(-1, 1))
                                      for c in base['drag_coefficients']]
        if base['motor_time_constant']:
            vary('motor_time_constant', 0.2)
        if condition == 'mixed_drag' and i % 4 == 1:     # no drag
            p['rotor_drag_coefficient'] = 0.0
            p['parasitic_drag_coefficients'] = [0.0, 0.0, 0.0]
        if condition == 'mixed_drag' and i % 4 == 3:     # parasitic drag only
            p['rotor_drag_coefficient'] = 0.0
        p['initial_position'] = [float(x) for x in rng.uniform([-1, -1, 0.5], [1, 1, 2])]
        p['initial_euler'] = [float(x) for x in rng.uniform(-0.2, 0.2, 3)]
        out.append(p)
    return out


class _Inputs:
    """Closed-loop hover commands (a PD on altitude and on the quaternion's vector part, from
    the numpy plant's state), noise, spikes that saturate the mixer (4 m g, -1 N), a wind;
    NaN / inf / -0.0 in columns 3-6 from step 100."""

    def __init__(self, params: list[dict], seed: int = 11) -> None:
        self.rng = np.random.default_rng(seed)
        col = lambda k: np.array([float(p[k]) for p in params])  # noqa: E731
        self.m, self.g = col('mass'), col('gravity')
        self.ix, self.iy, self.iz = col('inertia_xx'), col('inertia_yy'), col('inertia_zz')
        self.z_ref = self.rng.uniform(0.8, 2.0, B)
        self.mean = self.rng.uniform(-3.0, 3.0, (3, B)) * np.array([[1.0], [1.0], [0.3]])
        self.freq = self.rng.uniform(0.1, 1.5, (3, B))
        self.phase = self.rng.uniform(0, 2 * np.pi, (3, B))

    def __call__(self, k: int, dt: float, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rng = self.rng
        z, vz = s[2], s[5]
        qx, qy, qz, p, q, r = s[7], s[8], s[9], s[10], s[11], s[12]
        noise = rng.standard_normal((4, B))
        u = np.stack([self.m * (self.g + (-4.0 * (z - self.z_ref) - 3.0 * vz))
                      * (1.0 + 0.05 * noise[0]),
                      self.ix * (-60.0 * qx - 12.0 * p) + 0.02 * noise[1],
                      self.iy * (-60.0 * qy - 12.0 * q) + 0.02 * noise[2],
                      self.iz * (-8.0 * qz - 4.0 * r) + 0.005 * noise[3]])
        u[0] = np.where(rng.random(B) < 0.02, 4.0 * self.m * self.g, u[0])
        u[0] = np.where(rng.random(B) < 0.02, -1.0, u[0])
        t = k * dt
        gust = np.sin(self.freq * t + self.phase) * (2.0 if 1.0 <= t < 2.0 else 0.3)
        wind = self.mean + gust + 0.5 * rng.standard_normal((3, B))
        if k >= 100:
            u[:, 3] = np.nan
            u[0, 4] = np.inf
            wind[:, 5] = (np.inf, -np.inf, np.nan)
            u[0, 6] = -0.0
            u[1:, 6] = 0.0
        return u, wind


def _plants(configs, monkeypatch) -> tuple[BatchPlant, BatchPlant]:
    monkeypatch.setenv(kernels.ENV, '0')
    numpy_plant = BatchPlant(configs)
    monkeypatch.delenv(kernels.ENV)
    kernel_plant = BatchPlant(configs)
    assert numpy_plant.kernel_constants is None
    assert kernel_plant.kernel_constants is not None
    return numpy_plant, kernel_plant


def _unequal(x: np.ndarray, y: np.ndarray) -> int:
    """Elements whose 64 bits differ (-0.0 against 0.0 counts), except two NaNs (a NaN
    against a number counts)."""
    differ = x.view(np.int64) != y.view(np.int64)
    return int(np.count_nonzero(differ & ~(np.isnan(x) & np.isnan(y))))


@pytest.mark.parametrize('condition', list(CONDITIONS))
def test_kernel_equals_numpy_bit_for_bit(condition, monkeypatch):
    params = _params(condition)
    configs = plant_configs(params)
    a, b = _plants(configs, monkeypatch)
    assert a.structure == b.structure
    if condition == 'mixed_drag':
        assert not a.horizontal_all and not a.rotor_drag_all
    inputs = _Inputs(params)
    dt = a.h
    n = round(DURATION / dt)
    wr_a, ro_a, wr_b, ro_b = (np.empty((6, B)), np.empty((5, B)), np.empty((6, B)),
                              np.empty((5, B)))
    odo_a, odo_b = np.empty((13, B)), np.empty((13, B))
    bad: dict[str, int] = {}
    saturated = failed_cases = 0
    with np.errstate(all='ignore'):
        for k in range(n + 1):
            u, wind = inputs(k, dt, a.state)
            a.odometry(odo_a)           # as the engine: the numpy step reuses its rotation
            b.odometry(odo_b)
            integrate = k < n
            a.step(tuple(u), wind, wr_a, ro_a, integrate=integrate)
            b.step(tuple(u), wind, wr_b, ro_b, integrate=integrate)
            saturated += int(ro_a[4].sum())
            for key, x, y in (('state', a.state, b.state),
                              ('rotor_speeds', a.rotor_speeds, b.rotor_speeds),
                              ('wrench', wr_a, wr_b), ('rotors', ro_a, ro_b)):
                d = _unequal(x, y)
                if d:
                    bad[key] = bad.get(key, 0) + d
            assert a.rotation_of_state() is None and b.rotation_of_state() is None
            if integrate:               # the engine's check and parking of failed cases
                fa, ra = a.check()
                fb, rb = b.check()
                assert (fa == fb).all() and ra == rb, k
                for j in np.flatnonzero(fa).tolist():
                    a.reset_case(j)
                    b.reset_case(j)
                    failed_cases += 1
                d = _unequal(a.state, b.state)
                if d:
                    bad['state after check'] = bad.get('state after check', 0) + d
    assert not bad, f'{condition}: unequal 64-bit elements {bad}'
    assert saturated > 100, saturated            # the mixer clamped, high and low
    assert failed_cases > 0                      # the NaN columns failed and were parked


def test_switch(monkeypatch):
    monkeypatch.setenv(kernels.ENV, '0')
    assert not kernels.kernels_enabled() and kernels.plant_kernel() is None
    monkeypatch.setenv(kernels.ENV, 'off')
    assert not kernels.kernels_enabled()
    monkeypatch.setenv(kernels.ENV, '1')
    assert kernels.kernels_enabled()
    monkeypatch.delenv(kernels.ENV)
    assert kernels.kernels_enabled() and kernels.plant_kernel() is not None


def test_the_plant_kernel_module_has_its_kernels():
    from quad_kernels import plant as plant_kernel
    assert len([v for v in vars(plant_kernel).values()
                if isinstance(v, numba.core.registry.CPUDispatcher)]) >= 7


def test_without_numba_the_numpy_path(monkeypatch):
    """numba not importable: ``kernels_enabled()`` is False and BatchPlant steps with numpy."""
    import sys

    import quad_kernels
    monkeypatch.setitem(sys.modules, 'numba', None)       # import numba raises ImportError
    for name in (*kernels.KERNEL_MODULES, 'jit'):
        monkeypatch.delitem(sys.modules, f'quad_kernels.{name}', raising=False)
        monkeypatch.delattr(quad_kernels, name, raising=False)
    kernels.cache_clear()
    try:
        assert not kernels.kernels_enabled()
        plant = BatchPlant(plant_configs([node_parameters('plant', {})] * 2))
        assert plant.kernel_constants is None
        wrench, rotors = np.empty((6, 2)), np.empty((5, 2))
        plant.step(tuple(np.full(2, v) for v in (12.0, 0.0, 0.0, 0.0)), np.zeros((3, 2)),
                   wrench, rotors)
        assert np.isfinite(plant.state).all()
    finally:
        kernels.cache_clear()
