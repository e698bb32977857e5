#!/usr/bin/env python3
"""ESO on and off on the paper, paper_noisy, paper_drag and realistic scenarios.

Each scenario file of ``ros2_ws/config`` is flown on the no-ROS loop with seeds 1-20, with the
observers' compensation on (the file as it is) and off (``eso_enabled: false``).  Optionally
(``--bandwidths-from``) the realistic scenario is flown once more with the observer
bandwidths the noise sweep found RMSE-optimal for its sensor preset (``vio``).  Prints the
Markdown table the README quotes and writes it, with per-axis detail, to ``--out``; every
number comes from these runs.

    nice -n 10 .venv/bin/python scripts/scenario_table.py --jobs 2 --out docs/scenario_table.md \\
        --bandwidths-from results/bandwidth_noise.json
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from quad_bringup.flyer import Flight, Flyer, add_engine_argument, nice

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ('paper', 'paper_noisy', 'paper_drag', 'realistic')
SEEDS = tuple(range(1, 21))
METRIC = 'rmse_3d_after_5s'


def run_params(job: tuple) -> dict[str, Any]:
    """A run's parameters: (variant, scenario file, ESO on, seed, extra overrides)."""
    from quad_bringup import scenario
    _, name, eso, seed, extra = job
    return scenario.load([scenario.scenario_path(name)],
                         {'seed': seed, 'eso_enabled': eso, **extra})


def run_summary(params: Mapping[str, Any], flight: Flight) -> dict[str, Any]:
    """A run's failure and numbers, from its record (``quad_analysis.metrics``; the true
    disturbance inside the wind window needs the record)."""
    from quad_analysis.metrics import compute_metrics, true_disturbances
    from quad_bringup import scenario
    rec = flight.record
    if rec is None:          # the case raised: no numbers
        return {'failure': flight.failure, METRIC: None, 'max_error_wind': None,
                **{k: None for k in ('rmse_x', 'rmse_y', 'rmse_z', 'saturation_steps', 'obs_x',
                                     'obs_y', 'true_std_x', 'true_std_y')}}
    flat = scenario.flat(params)
    m = compute_metrics(rec, flat)
    keys, acc, _ = true_disturbances(rec, flat)
    window = (keys >= round(flat['wind_start'] * 1e6)) & (keys < round(flat['wind_end'] * 1e6))
    true_std = acc[window].std(axis=0) if window.any() else (math.nan,) * 3
    return {'failure': flight.failure,
            METRIC: m[METRIC], 'max_error_wind': m['max_error_wind'],
            'rmse_x': m['rmse_axis']['x'], 'rmse_y': m['rmse_axis']['y'],
            'rmse_z': m['rmse_axis']['z'], 'saturation_steps': m['saturation_steps'],
            'obs_x': m['observer_rmse_wind']['x'], 'obs_y': m['observer_rmse_wind']['y'],
            'true_std_x': float(true_std[0]), 'true_std_y': float(true_std[1])}


def row(job: tuple, summary: Mapping[str, Any]) -> dict[str, Any]:
    """A run's row: its variant, ESO switch and seed, then its summary."""
    variant, _, eso, seed, _ = job
    return {'variant': variant, 'eso': eso, 'seed': seed, **summary}


def _cause(failure: str) -> str:
    """'vehicle diverged at step 2291 (t = 22.91 s): tilt 1.41 rad beyond ...' -> 'tilt'."""
    cause = failure.split('): ', 1)[-1]
    return 'tilt limit' if cause.startswith('tilt') else cause.split(' at ')[0]


def _q(values, q) -> float:
    return float(np.quantile(values, q)) if len(values) else math.nan


def _f(v: float, d: int = 4) -> str:
    return 'n/a' if not math.isfinite(v) else f'{v:.{d}f}'


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--jobs', type=int, default=2)
    ap.add_argument('--out', type=Path, default=ROOT / 'docs' / 'scenario_table.md')
    ap.add_argument('--bandwidths-from', type=Path, default=None,
                    help='results of scripts/bandwidth_noise_sweep.py run: adds realistic '
                         'with the RMSE-optimal bandwidths of its vio preset')
    add_engine_argument(ap)
    args = ap.parse_args()
    if args.jobs < 1:
        ap.error('--jobs must be at least 1')
    variants = [(s, s, {}) for s in SCENARIOS]
    tuned_note = ''
    if args.bandwidths_from is not None:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        import bandwidth_noise_sweep as sweep
        try:
            doc = json.loads(args.bandwidths_from.read_text())
        except (OSError, ValueError) as exc:
            print(f'scenario_table.py: cannot read {args.bandwidths_from}: {exc}',
                  file=sys.stderr)
            raise SystemExit(2)
        best = sweep.summarise(doc)['best'].get('vio')
        if best is None:
            print('scenario_table.py: the sweep has no failure-free vio point', file=sys.stderr)
            raise SystemExit(2)
        (_, p, a_best), _ = best
        # The sweep flies the paper's instantaneous motors; realistic has tau_m.  Keep the
        # largest attitude bandwidth of the sweep grid, up to the sweep's optimum, whose
        # linearised attitude loop (scripts/attitude_margins.py) is stable at that tau_m in
        # roll, pitch and yaw.
        import attitude_margins as margins

        from quad_bringup import scenario
        tau = scenario.flat(scenario.load([scenario.scenario_path('realistic')]))[
            'motor_time_constant']
        stable = [a for a in doc['grid']['attitude_w0'] if a <= a_best and all(
            (c := margins.critical_tau(q, a)) is None or c > tau for q in margins.AXES.values())]
        if not stable:
            print('scenario_table.py: no attitude bandwidth of the sweep is stable with '
                  f'tau_m = {tau:g} s', file=sys.stderr)
            raise SystemExit(2)
        a = max(stable)
        name = f'realistic, w0 {p:g}/{a:g}'
        variants.append((name, 'realistic', {'position_eso_bandwidth': p,
                                             'attitude_eso_bandwidth': a}))
        tuned_note = (f'`{name}` is `realistic` with retuned observer bandwidths (the paper\'s '
                      f'are 20/40 rad/s): position {p:g} rad/s, the RMSE-optimal value of the '
                      f'noise sweep under the `vio` preset ({args.bandwidths_from.name}); '
                      f'attitude {a:g} rad/s, the largest of the sweep\'s attitude values up to '
                      f'its optimum ({a_best:g}) whose linearised attitude loop '
                      f'(scripts/attitude_margins.py) is stable with the scenario\'s '
                      f'tau_m = {tau * 1e3:g} ms motors. ')
    jobs = [(v, s, eso, seed, extra) for v, s, extra in variants for eso in (True, False)
            for seed in SEEDS]
    start = time.perf_counter()
    with Flyer(args.jobs, args.engine, run_summary, record=True, initializer=nice) as fly:
        rows = [row(j, r) for j, r in zip(jobs, fly([run_params(j) for j in jobs]))]
    wall = time.perf_counter() - start

    def group(variant, eso):
        return [r for r in rows if r['variant'] == variant and r['eso'] == eso]

    def ok(rs, key=METRIC):
        return [r[key] for r in rs if r['failure'] is None and r[key] is not None]

    command = ' '.join(['scripts/scenario_table.py', *sys.argv[1:]])
    head = (f'Generated by `{command}`: {len(rows)} runs (no-ROS loop, `--engine '
            f'{args.engine}`) in {wall:.0f} s on {args.jobs} processes. '
            f'Seeds {SEEDS[0]}-{SEEDS[-1]}; `{METRIC}` = 3-D RMSE of '
            'the true position over [5, 40] s. Median and interquartile range (IQR) over the '
            'seeds that finished; "failed" = runs the plant stopped (crash or tilt). '
            f'{tuned_note}"off/on" = median of the per-seed ratio ESO off / ESO on (seeds '
            'where both finished).')
    table = ['| scenario | ESO | median RMSE (m) | IQR (m) | min-max (m) | median max error in '
             'wind (m) | failed | off/on |', '|---|---|---:|---:|---:|---:|---:|---:|']
    detail = ['| scenario | ESO | median RMSE x (m) | y (m) | z (m) | mean saturated steps | '
              'observer RMSE x / y in wind (m/s^2) | true disturbance std x / y in wind '
              '(m/s^2) |', '|---|---|---:|---:|---:|---:|---:|---:|']
    for v, _, _ in variants:
        on, off = group(v, True), group(v, False)
        by_seed = {r['seed']: r for r in off}
        ratios = [by_seed[r['seed']][METRIC] / r[METRIC] for r in on
                  if r['failure'] is None and by_seed[r['seed']]['failure'] is None]
        for eso, rs in (('on', on), ('off', off)):
            vals = ok(rs)
            ratio = _f(float(np.median(ratios)), 1) + 'x' if (eso == 'on' and ratios) else ''
            table.append(f'| {v} | {eso} | {_f(_q(vals, 0.5))} | {_f(_q(vals, 0.25))}-'
                         f'{_f(_q(vals, 0.75))} | {_f(min(vals) if vals else math.nan)}-'
                         f'{_f(max(vals) if vals else math.nan)} | '
                         f'{_f(_q(ok(rs, "max_error_wind"), 0.5))} | '
                         f'{len(rs) - len(vals)}/{len(rs)} | {ratio} |')
            sat = [r['saturation_steps'] or 0 for r in rs if r['failure'] is None]
            detail.append(f'| {v} | {eso} | {_f(_q(ok(rs, "rmse_x"), 0.5))} | '
                          f'{_f(_q(ok(rs, "rmse_y"), 0.5))} | {_f(_q(ok(rs, "rmse_z"), 0.5))} | '
                          f'{_f(float(np.mean(sat)) if sat else math.nan, 1)} | '
                          f'{_f(_q(ok(rs, "obs_x"), 0.5), 3)} / '
                          f'{_f(_q(ok(rs, "obs_y"), 0.5), 3)} | '
                          f'{_f(_q(ok(rs, "true_std_x"), 0.5), 3)} / '
                          f'{_f(_q(ok(rs, "true_std_y"), 0.5), 3)} |')
    failures = sorted({_cause(r['failure']) for r in rows if r['failure']})
    text = ['# ESO on and off on the noise, drag and realistic scenarios', '', head, '',
            *table, '',
            'Per axis (median RMSE over the run, `rmse_axis`), saturation, and the position '
            "observer's x and y estimates against the true disturbance "
            '(`quad_analysis.metrics.true_disturbances`: wind, rotor drag and parasitic drag) '
            'inside the wind window, medians over the seeds:', '', *detail, '']
    if failures:
        text += ['Failure causes seen: ' + '; '.join(failures) + '.', '']
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text('\n'.join(text) + '\n')
    print('\n'.join(text))


if __name__ == '__main__':
    main()
