"""The batched engine (quad_batch) against the scalar loop (quad_bringup.loop.run), the
reference: every step of every topic, the metrics against quad_analysis's registry, the
independence of a case from its batch, failures, the anchor.

Tolerance: zero.  The batched cores evaluate the scalar expressions in the same order with
numpy's +, -, *, /, sqrt (IEEE, correctly rounded, as Python's floats) and numpy's sin, cos,
tan, asin, acos, atan2, exp, expm1, pow, which on this platform return the same doubles as
``math`` (checked over 10^5 arguments each in ``test_transcendentals_match_math``); so the
trajectories are the same floats and every comparison is ``==``.  Where numpy uses other
implementations of those functions (SVML on AVX-512 builds, up to 4 ulp) the first
differences are ~1e-16 relative and grow through the closed loop; the grid would then
fail with its largest position difference printed (docs/performance.md "Exactness").

Short runs (5 s, turbulence over [1, 4) s) keep the grid (5 controllers x 2 sensors x 2
aerodynamics x 3 seeds = 60 cases, scalar and batched) to about 15 s; one full 40 s paper run
checks the anchor.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from quad_analysis.anchor import PAPER_SEED_1
from quad_analysis.metrics import compute_metrics, flatten
from quad_batch import engine
from quad_bringup import loop, scenario
from quad_bringup.study_grid import AERO, CONTROLLER_PRESETS, CONTROLLERS, SENSORS
from quad_bringup.sweep import preset_values

SHORT = {'duration': 5.0, 'wind_start': 1.0, 'wind_end': 4.0}
SEEDS = (1, 2, 3)


def case_params(controller: str, sensor: str = 'none', aero: str = 'paper', seed: int = 1,
                **extra):
    """Scenario parameters of one study case (as quad-sweep builds them)."""
    presets = preset_values((*SENSORS[sensor], *AERO[aero], *CONTROLLER_PRESETS.get(controller,
                                                                                      ())))
    return scenario.load([scenario.scenario_path('paper')],
                         {**presets, **CONTROLLERS[controller], 'seed': seed, **extra})


def largest_difference(a, b) -> float:
    """Largest |difference| between two records over every topic and step (inf if the
    shapes differ)."""
    worst = 0.0
    for key, rows in a.data.items():
        other = b.data[key]
        if rows.shape != other.shape:
            return math.inf
        if rows.size and not np.array_equal(rows, other, equal_nan=True):
            worst = max(worst, float(np.max(np.abs(rows - other))))
    return worst


def test_transcendentals_match_math():
    """numpy's functions used by the batched cores return math's doubles here (the premise
    of the zero tolerance)."""
    rng = np.random.default_rng(0)
    x = rng.uniform(-3.0, 3.0, 100_000)
    u = np.clip(x / 3.0, -1.0, 1.0)
    pos = np.abs(x) + 1e-3
    for fn, ref, arg in ((np.sin, math.sin, x), (np.cos, math.cos, x), (np.tan, math.tan, x),
                         (np.arcsin, math.asin, u), (np.arccos, math.acos, u),
                         (np.exp, math.exp, x), (np.expm1, math.expm1, x),
                         (np.sqrt, math.sqrt, pos)):
        assert np.array_equal(fn(arg), [ref(v) for v in arg.tolist()]), fn.__name__
    y = rng.uniform(-3.0, 3.0, x.size)
    assert np.array_equal(np.arctan2(y, x), [math.atan2(a, b) for a, b in zip(y, x)])
    assert np.array_equal(pos ** 1.2, [v ** 1.2 for v in pos.tolist()])


@pytest.mark.parametrize('aero', ('paper', 'drag'))
@pytest.mark.parametrize('sensor', ('none', 'vio'))
@pytest.mark.parametrize('controller', ('eso_mpc', 'mpc_no_eso', 'pid', 'se3', 'indi'))
def test_grid_equals_scalar_loop(controller, sensor, aero):
    """Every step of every topic, 3 seeds in one batch: the same floats as the scalar loop
    (largest position difference 0 m, tolerance 0)."""
    cases = [case_params(controller, sensor, aero, s, **SHORT) for s in SEEDS]
    results = engine.run(cases, record=True)
    for params, res in zip(cases, results):
        ref = loop.run(params)
        assert res.error is None
        assert res.failure == ref.meta['run']['failure']
        assert largest_difference(ref, res.record) == 0.0


@pytest.mark.parametrize('extra', (
    {'wind_model': 'dryden_mil'},
    {'wind_model': 'gust', 'mean_wind': [1.0, -0.5, 0.0]},
    {'wind_model': 'dryden_paper', 'mean_wind': [2.0, 1.0, 0.0]},
    {'motor_time_constant': 0.02},
    {'motor_time_constant': 0.02, 'motor_slew_limit': 3000.0},
    {'eso_discretisation': 'zoh'},
    {'gyroscopic_enabled': False, 'rotor_aero_enabled': False,
     'drag_coefficients': [0.1, 0.1, 0.2]},
    {'sensor_model': 'noisy', 'sensor_position_noise': 0.01, 'sensor_latency_steps': 2,
     'sensor_latency_scope': 'all', 'sensor_position_bias': [0.01, 0.0, -0.02]},
), ids=('mil', 'gust', 'mean_wind', 'motor', 'slew', 'zoh', 'no_rotor_aero', 'latency_all'))
def test_other_models_equal_scalar_loop(extra):
    """The models the study grid does not fly: equal too."""
    cases = [case_params('eso_mpc', seed=s, **{**SHORT, **extra}) for s in (1, 2)]
    for params, res in zip(cases, engine.run(cases, record=True)):
        ref = loop.run(params)
        assert res.failure == ref.meta['run']['failure']
        assert largest_difference(ref, res.record) == 0.0


def test_mixed_batch_is_grouped():
    """Cases of different laws, sensors and numbers in one call: grouped automatically,
    results in the callers' order, each equal to its scalar run."""
    cases = [case_params('pid', 'vio', 'drag', 1, **SHORT),
             case_params('eso_mpc', 'none', 'paper', 2, **SHORT, w20=5.0, mass=0.8),
             case_params('pid', 'vio', 'drag', 3, **SHORT, pid_gains_z=[8.0, 15.0, 1.0])]
    assert len(engine.groups(cases)) == 2
    for params, res in zip(cases, engine.run(cases, record=True)):
        assert largest_difference(loop.run(params), res.record) == 0.0


def _expected_metrics(params, rec):
    # the registry holds rmse_3d_last_5s and the two efforts too
    return flatten(compute_metrics(rec, scenario.flat(params)))


#: Keys that are timings (not compared) or the sweep fills in itself.
TIMING = {'wall_time', 'real_time_factor', 'scenario', 'seed', 'parameter_hash'}


@pytest.mark.parametrize('controller,sensor,aero', (('eso_mpc', 'vio', 'drag'),
                                                     ('se3', 'none', 'paper')))
def test_metrics_equal_registry(controller, sensor, aero):
    """The batch's streaming metrics equal quad_analysis's registry values on the scalar
    record, key for key, bit for bit (tolerance 0: the same numpy reductions of the same
    per-row values)."""
    cases = [case_params(controller, sensor, aero, s, **SHORT) for s in (1, 2)]
    for params, res in zip(cases, engine.run(cases)):
        expected = _expected_metrics(params, loop.run(params))
        assert set(expected) - TIMING == set(res.metrics) - TIMING
        for key, value in expected.items():
            if key not in TIMING:
                assert res.metrics[key] == value, key


def test_anchor_through_the_batch():
    """The paper scenario, seed 1, 40 s: the regression anchor, from the batch's metrics."""
    params = case_params('eso_mpc', seed=1)
    (res,) = engine.run([params])
    for key, value in PAPER_SEED_1.items():
        assert res.metrics[key] == value, key


def test_failure_is_the_scalar_loops():
    """A diverging case (the whole VIO row 50 ms late, a tilt limit of 0.2 rad) ends where
    and how the scalar loop ends; its batch mates fly on."""
    bad = case_params('eso_mpc', 'vio', seed=1, **SHORT, sensor_latency_scope='all',
                      max_tilt_crash=0.2)
    good = case_params('eso_mpc', 'vio', seed=2, **SHORT)
    res_bad, res_good = engine.run([bad, good], record=True)
    ref = loop.run(bad)
    assert ref.meta['run']['failure'] is not None
    assert res_bad.failure == ref.meta['run']['failure']
    assert largest_difference(ref, res_bad.record) == 0.0
    expected = _expected_metrics(bad, ref)
    for key in ('rmse_3d', 'max_tilt', 'steps', 'control_effort', 'rmse_3d_last_5s'):
        assert res_bad.metrics[key] == expected[key], key
    assert res_good.failure is None
    assert largest_difference(loop.run(good), res_good.record) == 0.0


def test_case_alone_equals_case_in_a_batch_of_500():
    """Each case keeps its own wind and sensor streams: cases 0, 137 and 499 of a batch of
    500 (every seed different, noisy sensor, turbulence from t = 0) equal each one alone."""
    extra = {'duration': 0.3, 'wind_start': 0.0, 'wind_end': 10.0}
    cases = [case_params('pid', 'vio', 'drag', seed, **extra) for seed in range(500)]
    batch = engine.run(cases, record=True)
    for i in (0, 137, 499):
        (alone,) = engine.run([cases[i]], record=True)
        assert largest_difference(alone.record, batch[i].record) == 0.0
        assert alone.metrics['rmse_3d'] == batch[i].metrics['rmse_3d']
    # and the batch is not trivially uniform: the seeds give different winds
    assert batch[0].record.data['wind_velocity'][-1, 0] != batch[1].record.data[
        'wind_velocity'][-1, 0]


def test_parameter_error_is_per_case():
    """A case the scalar loop refuses (an observer bandwidth too high for dt) is an error of
    that case alone."""
    ok = case_params('pid', seed=1, **SHORT)
    bad = {**ok, 'position_controller': {**ok['position_controller'],
                                         'position_eso_bandwidth': 60.0}}
    with pytest.raises(ValueError):
        loop.run(bad)
    res_ok, res_bad = engine.run([ok, bad])
    assert res_bad.error is not None and 'bandwidth' in res_bad.error
    assert res_ok.error is None and res_ok.metrics['rmse_3d'] > 0.0


def test_osqp_cases_fly_per_case_beside_batched_ones():
    """The OSQP variant has no batched class: its cases fly through the per-case adapter in a
    batch of their own, equal to the scalar loop, and the closed-form cases of the same call
    are unaffected (before, the batched class refused them and the whole call raised)."""
    closed = case_params('eso_mpc', seed=1, duration=1.0, wind_start=0.2, wind_end=0.8)
    osqp = scenario.load([scenario.scenario_path('paper')],
                         {'seed': 2, 'duration': 1.0, 'wind_start': 0.2, 'wind_end': 0.8,
                          'mpc_solver': 'osqp'})
    assert osqp['position_controller']['mpc_solver'] == 'osqp'
    assert osqp['attitude_controller']['mpc_solver'] == 'osqp'
    for mix in (False, True):
        assert len(engine.groups([closed, osqp], mix=mix)) == 2
        for params, res in zip((closed, osqp), engine.run([closed, osqp], record=True, mix=mix)):
            assert res.error is None, res.error
            assert largest_difference(loop.run(params), res.record) == 0.0


def test_a_batch_that_raises_is_an_error_of_its_own_cases(monkeypatch):
    """A batch whose flight raises (here a law class that fails on its first step) makes its
    own cases errors with the exception named; the other batches of the call fly."""
    good = case_params('pid', seed=1, duration=1.0)
    doomed = case_params('se3', seed=2, duration=1.0)

    class Broken:
        def __init__(self, params):
            pass

        def step(self, *args, **kwargs):
            raise RuntimeError('broken law')

    from quad_batch import laws
    monkeypatch.setitem(laws.BATCHED_POSITION_LAWS, 'se3', Broken)
    res_good, res_doomed = engine.run([good, doomed])
    assert res_good.error is None and res_good.metrics['rmse_3d'] > 0.0
    assert res_doomed.error is not None and 'broken law' in res_doomed.error


def test_a_built_in_name_registered_with_a_users_class_flies_that_class(monkeypatch):
    """A user's variant registered under a built-in name (here pid's position law and the
    paper Dryden model) is what both engines fly: the batched twin of the built-in only
    stands in while the registry holds the class it restates (``quad_batch.mirrors``).
    Before, the batch flew the built-in by name and its records differed from the scalar
    loop's.  The entries are swapped in place so that the registries keep their order."""
    import dataclasses

    from quad_control.laws import POSITION_LAWS
    from quad_control.laws import pid as pid_law
    from quad_wind.models import WIND_MODELS, Dryden

    class MyPid(pid_law.PidPositionLaw):
        def step(self, meas, ref, disturbance):
            sp = super().step(meas, ref, disturbance)
            return sp._replace(thrust=sp.thrust * 0.9)

    class MyDryden(Dryden):
        def step(self, t, position, velocity):
            w = super().step(t, position, velocity)
            return w._replace(vx=w.vx + 1.0)

    for registry, name, factory in ((POSITION_LAWS, 'pid', MyPid),
                                    (WIND_MODELS, 'dryden_paper',
                                     lambda p: MyDryden(p, 'paper'))):
        monkeypatch.setitem(registry._entries, name,
                            dataclasses.replace(registry.entry(name), factory=factory))
    cases = [case_params('pid', 'vio', 'drag', s, duration=1.0, wind_start=0.2) for s in (1, 2)]
    cases.append(case_params('eso_mpc', seed=3, duration=1.0, wind_start=0.2))
    for mix in (False, True):
        for params, res in zip(cases, engine.run(cases, record=True, mix=mix)):
            assert largest_difference(loop.run(params), res.record) == 0.0
