"""Acceptance checks of issue 14: sensor noise in the bag, latency, drag and the observers.

* Noise off, drag 0, motors instantaneous: the paper scenario is bit-identical even when the
  noisy sensor model is selected with every sigma 0 (x + 0.0 + 0.0 n == x in IEEE
  arithmetic; a zero rotation is skipped), so the extension cannot move the anchor.
* ``paper_noisy`` through the in-process graph with a recorder: the measured-minus-true
  errors read back from the bag have the configured standard deviations and zero mean.
  Per component N = 4001 steps.  The sample std of Gaussian noise has a standard error of
  s / sqrt(2 N) = 1.1 % of s, so the 5 % tolerance the issue sets is 4.5 standard errors
  (a false failure has probability < 1e-5 per component); the mean is checked against
  3 standard errors s / sqrt(N) as the issue asks.  The seed is fixed, so the outcome is
  deterministic.
* A latency of d steps shows as a shift of exactly d steps: the first d + 1 published
  measurements are the measurement of step 0, and the measured-minus-true position error is
  smallest (and equal to the configured noise) at a shift of exactly d.
* ``paper_drag``: the position observer's x and y estimates track the true horizontal
  disturbance (``quad_analysis.metrics.true_disturbances``, which includes the drag), and
  compensating them beats not compensating in x and y.
* ``realistic`` (drag, motor lag, VIO noise with latency, the MIL Dryden form, mean wind):
  the graph, the in-process graph and the no-ROS loop give the same records bit for bit.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from launching import assert_same_record
from launching import launch_into as run_launch

from quad_analysis.anchor import PAPER_SEED_1
from quad_analysis.metrics import compute_metrics, true_disturbances
from quad_bringup import launch, loop, scenario
from quad_common.records import time_keys
from quad_recording.bag_reader import read_bag

ANCHOR = PAPER_SEED_1   # the regression anchor (quad_analysis.anchor)


def rotation_vectors(q_true: np.ndarray, q_meas: np.ndarray) -> np.ndarray:
    """theta (n, 3) with q_meas = q_true (x) exp([0, theta] / 2); quaternions x, y, z, w."""
    tx, ty, tz, tw = (q_true[:, i] for i in range(4))
    mx, my, mz, mw = (q_meas[:, i] for i in range(4))
    # conj(q_true) (x) q_meas
    w = tw * mw + tx * mx + ty * my + tz * mz
    x = tw * mx - tx * mw - ty * mz + tz * my
    y = tw * my + tx * mz - ty * mw - tz * mx
    z = tw * mz - tx * my + ty * mx - tz * mw
    sign = np.where(w < 0.0, -1.0, 1.0)
    w, v = w * sign, np.stack([x, y, z], axis=1) * sign[:, None]
    vn = np.linalg.norm(v, axis=1)
    scale = np.where(vn > 0.0, 2.0 * np.arctan2(vn, w) / np.where(vn > 0.0, vn, 1.0), 0.0)
    return v * scale[:, None]


def channel_errors(rec) -> dict[str, np.ndarray]:
    """Measured minus true, per channel (n, 3), at the steps both topics hold."""
    meas, truth = rec.data['odometry'], rec.data['ground_truth']
    assert meas.shape == truth.shape and len(meas) > 0
    f = 'x y z qx qy qz qw vx vy vz wx wy wz'.split()
    col = {name: i for i, name in enumerate(f)}

    def cols(a, names):
        return a[:, [col[n] for n in names]]

    return {'position': cols(meas, 'x y z'.split()) - cols(truth, 'x y z'.split()),
            'velocity': cols(meas, 'vx vy vz'.split()) - cols(truth, 'vx vy vz'.split()),
            'attitude': rotation_vectors(cols(truth, 'qx qy qz qw'.split()),
                                         cols(meas, 'qx qy qz qw'.split())),
            'rates': cols(meas, 'wx wy wz'.split()) - cols(truth, 'wx wy wz'.split())}


# --------------------------------------------------------------------------------------------
# noise off, drag 0: the paper scenario unchanged
# --------------------------------------------------------------------------------------------

def test_noisy_model_with_zero_sigmas_and_zero_drag_is_the_paper_bit_for_bit():
    paper = scenario.load([scenario.scenario_path('paper')])
    zero = scenario.load([scenario.scenario_path('paper')], {
        'sensor_model': 'noisy', 'sensor_position_noise': 0.0, 'sensor_velocity_noise': 0.0,
        'sensor_attitude_noise': 0.0, 'sensor_rate_noise': 0.0, 'sensor_latency_steps': 0,
        'rotor_drag_coefficient': 0.0, 'parasitic_drag_coefficients': [0.0, 0.0, 0.0],
        'motor_time_constant': 0.0, 'motor_slew_limit': 0.0})
    a, b = loop.run(paper), loop.run(zero)
    for topic in a.data:
        assert np.array_equal(a.data[topic], b.data[topic]), topic
    assert np.array_equal(b.data['odometry'], b.data['ground_truth'])
    m = compute_metrics(b, scenario.flat(zero))
    assert {k: m[k] for k in ANCHOR} == ANCHOR


# --------------------------------------------------------------------------------------------
# paper_noisy: the errors in the bag
# --------------------------------------------------------------------------------------------

SIGMA_KEYS = {'position': 'sensor_position_noise', 'velocity': 'sensor_velocity_noise',
              'attitude': 'sensor_attitude_noise', 'rates': 'sensor_rate_noise'}


@pytest.mark.ros
def test_paper_noisy_bag_errors_have_the_configured_statistics(tmp_path, domain_id):
    out = tmp_path / 'run'
    res = run_launch(['--scenario', 'paper_noisy', '--in-process', '--domain-id',
                      str(domain_id)], out, domain_id)
    assert res.returncode == 0, res.stderr
    rec = read_bag(out / 'bag')
    assert rec.meta['completeness']['complete'], rec.meta['completeness']
    params = scenario.flat(scenario.load([scenario.scenario_path('paper_noisy')]))
    errors = channel_errors(rec)
    n = len(errors['position'])
    assert n == 4001
    report = []
    for channel, e in errors.items():
        sigma = params[SIGMA_KEYS[channel]]
        std, mean = e.std(axis=0, ddof=1), e.mean(axis=0)
        report.append(f'{channel}: std/sigma {np.round(std / sigma, 4)}, '
                      f'mean/SE {np.round(mean / (sigma / math.sqrt(n)), 2)}')
        assert np.all(np.abs(std / sigma - 1.0) < 0.05), report[-1]
        assert np.all(np.abs(mean) < 3.0 * sigma / math.sqrt(n)), report[-1]
    print('\n'.join(report))


def _shift_stds(meas: np.ndarray, truth: np.ndarray, shifts) -> np.ndarray:
    """Per shift s: the std (over the steps and the 3 axes) of meas[k] - truth[k - s]."""
    out = []
    top = max(shifts)
    for s in shifts:
        e = meas[top:] - truth[top - s:len(truth) - s]
        out.append(e.std(ddof=1))
    return np.array(out)


@pytest.mark.ros
@pytest.mark.parametrize('latency, scope', [(2, 'all'), (5, 'translation')])
def test_latency_shows_as_a_shift_of_exactly_the_configured_steps(tmp_path, domain_id,
                                                                   latency, scope):
    """20 s of paper_noisy with a latency.  The vehicle moves 1.5 mm a step RMS (up to 3 mm
    at the helix's 0.31 m/s climb rate), against 1 mm of position noise, so a shift one step
    off adds that motion in quadrature: sqrt(1 + 1.5^2) = 1.8 mm (measured 1.80 mm).  The
    test asks for more than 1.5 mm there and for the noise itself, within 5 %, at the
    configured shift (N = 3 x 1993 samples: 0.9 % standard error, so 5 % is 5 of them and
    1.5x more than 50)."""
    out = tmp_path / 'run'
    res = run_launch(['--scenario', 'paper_noisy', '--in-process', '--duration', '20',
                      '--set', f'sensor_latency_steps={latency}',
                      '--set', f'sensor_latency_scope={scope}',
                      '--domain-id', str(domain_id)], out, domain_id)
    assert res.returncode == 0, res.stderr
    rec = read_bag(out / 'bag')
    meas, truth = rec.data['odometry'], rec.data['ground_truth']
    # the first d + 1 published positions are the measurement of step 0, then they move on
    for k in range(1, latency + 1):
        assert np.array_equal(meas[k, :3], meas[0, :3])
    assert not np.array_equal(meas[latency + 1, :3], meas[0, :3])
    sigma = 1.0e-3
    shifts = range(0, 9)
    stds = _shift_stds(meas[:, :3], truth[:, :3], shifts)
    print(f'latency {latency} ({scope}): position error std by shift', np.round(stds, 5))
    assert int(np.argmin(stds)) == latency
    assert abs(stds[latency] / sigma - 1.0) < 0.05
    assert np.all(np.delete(stds, latency) > 1.5 * sigma)
    # attitude: delayed with the position ('all') or current ('translation')
    att = rotation_vectors(truth[: len(truth) - latency, 3:7] if scope == 'all'
                           else truth[latency:, 3:7], meas[latency:, 3:7])
    assert abs(att.std(ddof=1) / 3.4e-3 - 1.0) < 0.05


# --------------------------------------------------------------------------------------------
# paper_drag: the position observer and the horizontal disturbance
# --------------------------------------------------------------------------------------------

def _drag_run(seed: int, eso: bool):
    params = scenario.load([scenario.scenario_path('paper_drag')],
                           {'seed': seed, 'eso_enabled': eso})
    flat = scenario.flat(params)
    rec = loop.run(params)
    assert rec.meta['run']['failure'] is None
    return rec, flat, compute_metrics(rec, flat)


def observer_tracking(rec, flat) -> dict[str, tuple[float, float]]:
    """Inside the wind window: (RMSE of estimate - truth, std of the truth) for x and y."""
    kd, acc, _ = true_disturbances(rec, flat)
    ko = time_keys(rec.stamps['position_observer'])
    common, ia, ib = np.intersect1d(kd, ko, return_indices=True)
    window = (common >= round(flat['wind_start'] * 1e6)) & (common < round(flat['wind_end'] * 1e6))
    out = {}
    for axis, field, col in (('x', 'dx', 0), ('y', 'dy', 1)):
        est = rec.column('position_observer', field)[ib][window]
        true = acc[ia, col][window]
        out[axis] = (float(np.sqrt(np.mean((est - true) ** 2))), float(true.std()))
    return out


@pytest.mark.parametrize('seed', [1, 2, 3])
def test_paper_drag_observer_tracks_the_horizontal_disturbance_and_pays(seed):
    """Tracking: the estimate explains at least 75 % of the true disturbance's variance in the
    wind window (RMSE < 0.5 std; measured about 0.3).  The ESO-on versus ESO-off gap: with the
    estimates compensated the x and y position RMSE over the run is lower than without."""
    rec, flat, on = _drag_run(seed, True)
    _, _, off = _drag_run(seed, False)
    tracking = observer_tracking(rec, flat)
    print(f'seed {seed}: observer (RMSE, true std) {tracking}; rmse x on/off '
          f'{on["rmse_axis"]["x"]:.4f}/{off["rmse_axis"]["x"]:.4f}, y '
          f'{on["rmse_axis"]["y"]:.4f}/{off["rmse_axis"]["y"]:.4f}')
    for axis, (rmse, std) in tracking.items():
        assert std > 0.1, 'the drag must push sideways (true disturbance std > 0.1 m/s^2)'
        assert rmse < 0.5 * std, axis
        assert on['rmse_axis'][axis] < off['rmse_axis'][axis], axis


# --------------------------------------------------------------------------------------------
# realistic: three modes, one trajectory
# --------------------------------------------------------------------------------------------

#: 6 s of the realistic scenario with its turbulence moved into [1, 5) s.
SHORT_REALISTIC = ['--scenario', 'realistic', '--duration', '6', '--set', 'wind_start=1.0',
                   '--set', 'wind_end=5.0']


@pytest.mark.ros
@pytest.mark.slow
def test_realistic_graph_in_process_and_no_ros_are_bit_identical(tmp_path, domain_id):
    records = {}
    for mode in ('no-ros', 'in-process', 'graph'):
        out = tmp_path / mode
        flag = [] if mode == 'graph' else [f'--{mode}']
        res = run_launch([*SHORT_REALISTIC, *flag, '--domain-id', str(domain_id)], out,
                         domain_id)
        assert res.returncode == 0, (mode, res.stderr)
        records[mode] = launch.load_record(out / 'record.npz')
    ref = records['no-ros']
    assert len(ref.stamps['ground_truth']) == 601
    # the scenario is what it says: the measurement differs from the truth
    assert not np.array_equal(ref.data['odometry'], ref.data['ground_truth'])
    for mode in ('in-process', 'graph'):
        assert_same_record(records[mode], ref, mode)


# --------------------------------------------------------------------------------------------
# the scenario files: complete, commented, and equal to the presets they name
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize('name, presets', [
    ('paper_noisy', ['sensor_mocap']), ('paper_drag', ['drag']),
    ('realistic', ['drag', 'motor', 'sensor_vio'])])
def test_scenario_files_are_complete_commented_and_follow_their_presets(name, presets):
    """Each file starts with a comment, sets every key paper.yaml sets, and holds exactly the
    values of the presets it says it adds (so a preset edited later cannot silently leave a
    scenario behind)."""
    path = scenario.scenario_path(name)
    assert path.read_text().startswith('#')
    raw = scenario.raw_values([path])['/**']
    paper = scenario.raw_values([scenario.scenario_path('paper')])['/**']
    assert set(paper) <= set(raw)
    for preset in presets:
        values = scenario.raw_values([Path(scenario.CONFIG_DIR) / 'presets' / f'{preset}.yaml'])
        for key, value in values['/**'].items():
            assert raw[key] == value, (name, preset, key)
    scenario.load([path])   # and it validates
