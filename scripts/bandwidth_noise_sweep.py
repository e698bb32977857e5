#!/usr/bin/env python3
"""Observer bandwidths against sensor noise: where the ESO's bandwidth stops paying.

``run`` flies the paper scenario (no-ROS loop) through each noise preset of
``ros2_ws/config/presets`` (``none`` = the paper's exact state, ``mocap``, ``vio``,
``gps_ins``) on a grid of position x attitude observer bandwidths, 10 seeds per point, plus
the ESO-off baseline per preset and seed, and writes one JSON row per run.  ``report`` reads
that file only and writes the Markdown report and the trade-off figure: every number in them
comes from the data.

    nice -n 10 .venv/bin/python scripts/bandwidth_noise_sweep.py run --jobs 2 \\
        --out results/bandwidth_noise.json
    .venv/bin/python scripts/bandwidth_noise_sweep.py report --data results/bandwidth_noise.json \\
        --out docs/bandwidth_noise.md --figure docs/figures/bandwidth_noise.png

Metric: ``rmse_3d_after_5s`` (3-D RMSE of the true position over [5, 40] s,
``quad_analysis.metrics``).  A run the plant stops (crash, tilt, non-finite state) counts as
failed; a grid point with any failed seed is not eligible as an optimum.  The grid keeps
w0 dt <= 0.5 (SPEC section 6), so 50 rad/s is the largest bandwidth.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from quad_bringup.flyer import Flight, Flyer, add_engine_argument, nice

ROOT = Path(__file__).resolve().parents[1]
NOISES = ('none', 'mocap', 'vio', 'gps_ins')
POSITION_W0 = (2.0, 5.0, 10.0, 20.0, 30.0, 50.0)
ATTITUDE_W0 = (5.0, 10.0, 20.0, 40.0)
SEEDS = tuple(range(1, 11))
DEFAULT = (20.0, 40.0)
METRIC = 'rmse_3d_after_5s'


def _files(noise: str) -> list[Path]:
    from quad_bringup import scenario
    files = [scenario.scenario_path('paper')]
    if noise != 'none':
        files.append(Path(scenario.CONFIG_DIR) / 'presets' / f'sensor_{noise}.yaml')
    return files


def run_params(job: tuple) -> dict[str, Any]:
    """A run's parameters: (noise, position w0 or None for ESO off, attitude w0 or None,
    seed)."""
    from quad_bringup import scenario
    noise, pos_w0, att_w0, seed = job
    over: dict[str, Any] = {'seed': seed}
    if pos_w0 is None:
        over['eso_enabled'] = False
    else:
        over.update(position_eso_bandwidth=pos_w0, attitude_eso_bandwidth=att_w0)
    return scenario.load(_files(noise), over)


def run_summary(params: Mapping[str, Any], flight: Flight) -> dict[str, Any]:  # noqa: ARG001
    """A run's failure, its metrics (``quad_analysis.metrics``; a failed run's over the
    steps it flew) and its wall time."""
    m = flight.metrics
    return {'failure': flight.failure,
            **{k: m.get(k) for k in (METRIC, 'max_error_wind', 'saturation_steps', 'max_tilt')},
            'wall_time': flight.wall_time}


def row(job: tuple, summary: Mapping[str, Any]) -> dict[str, Any]:
    """One JSON row: the job's coordinates, then its summary."""
    noise, pos_w0, att_w0, seed = job
    return {'noise': noise, 'eso': pos_w0 is not None, 'position_w0': pos_w0,
            'attitude_w0': att_w0, 'seed': seed, **summary}


def cmd_run(args) -> None:
    jobs = [(n, p, a, s) for n in NOISES for p in POSITION_W0 for a in ATTITUDE_W0
            for s in SEEDS]
    jobs += [(n, None, None, s) for n in NOISES for s in SEEDS]
    start = time.perf_counter()
    with Flyer(args.jobs, args.engine, run_summary, initializer=nice, chunksize=8) as fly:
        rows = [row(j, r) for j, r in zip(jobs, fly([run_params(j) for j in jobs]))]
    wall = time.perf_counter() - start
    doc = {'command': ' '.join([Path(sys.executable).name, *sys.argv]),
           'jobs': args.jobs, 'engine': args.engine, 'runs': len(rows), 'wall_time': wall,
           'machine': f'{platform.machine()}, {os.cpu_count()} cores, Python '
                      f'{platform.python_version()}',
           'grid': {'noise': NOISES, 'position_w0': POSITION_W0, 'attitude_w0': ATTITUDE_W0,
                    'seeds': SEEDS},
           'rows': rows}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(doc, indent=1) + '\n')
    print(f'{len(rows)} runs in {wall:.0f} s on {args.jobs} processes ({args.engine}) -> '
          f'{args.out}')


# --------------------------------------------------------------------------------------------
# report
# --------------------------------------------------------------------------------------------

def _stats(rows: list[dict]) -> dict:
    ok = [r[METRIC] for r in rows if r['failure'] is None and r[METRIC] is not None]
    return {'n': len(rows), 'failed': len(rows) - len(ok),
            'mean': float(np.mean(ok)) if ok else math.nan,
            'median': float(np.median(ok)) if ok else math.nan,
            'q25': float(np.quantile(ok, 0.25)) if ok else math.nan,
            'q75': float(np.quantile(ok, 0.75)) if ok else math.nan,
            'sat': float(np.mean([r['saturation_steps'] or 0 for r in rows
                                  if r['failure'] is None])) if ok else math.nan}


def _fmt(v: float, digits: int = 4) -> str:
    return 'n/a' if v is None or not math.isfinite(v) else f'{v:.{digits}f}'


def summarise(doc: dict) -> dict:
    grid = doc['grid']
    rows = doc['rows']
    cells: dict = {}
    for r in rows:
        key = (r['noise'], r['position_w0'], r['attitude_w0'])
        cells.setdefault(key, []).append(r)
    stats = {k: _stats(v) for k, v in cells.items()}
    best = {}
    for n in grid['noise']:
        eligible = [(k, s) for k, s in stats.items() if k[0] == n and k[1] is not None
                    and s['failed'] == 0]
        best[n] = min(eligible, key=lambda ks: ks[1]['mean']) if eligible else None
    return {'stats': stats, 'best': best}


def figure(doc: dict, summary: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    grid, stats, best = doc['grid'], summary['stats'], summary['best']
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    colours = dict(zip(grid['noise'], ('k', 'tab:blue', 'tab:orange', 'tab:red')))
    for n in grid['noise']:
        if best[n] is None:
            continue
        (_, p_best, a_best), s_best = best[n]
        c = colours[n]
        for ax, axis_values, fixed, vary in ((axes[0], grid['position_w0'], a_best, 'p'),
                                              (axes[1], grid['attitude_w0'], p_best, 'a')):
            xs, ys, lo, hi = [], [], [], []
            for w in axis_values:
                key = (n, w, fixed) if vary == 'p' else (n, fixed, w)
                s = stats.get(key)
                if s is None or s['failed']:
                    continue
                xs.append(w)
                ys.append(s['mean'])
                lo.append(s['q25'])
                hi.append(s['q75'])
            ax.plot(xs, ys, 'o-', color=c,
                    label=f'{n} (attitude w0 {fixed:g})' if vary == 'p'
                    else f'{n} (position w0 {fixed:g})')
            ax.fill_between(xs, lo, hi, color=c, alpha=0.15, linewidth=0)
            ax.plot([p_best if vary == 'p' else a_best], [s_best['mean']], '*', color=c,
                    markersize=16, markeredgecolor='k')
            off = stats.get((n, None, None))
            if vary == 'p' and off is not None and not off['failed']:
                ax.axhline(off['mean'], color=c, linestyle=':', linewidth=1)
    axes[0].set(xlabel='position observer bandwidth w0 (rad/s)', ylabel='mean RMSE [5, 40] s (m)',
                yscale='log', title='position w0 (dotted: ESO off)')
    axes[1].set(xlabel='attitude observer bandwidth w0 (rad/s)', ylabel='mean RMSE [5, 40] s (m)',
                yscale='log', title='attitude w0 at the best position w0')
    for ax, ticks in ((axes[0], grid['position_w0']), (axes[1], grid['attitude_w0'])):
        ax.set_xscale('log')
        ax.set_xticks(ticks, [f'{t:g}' for t in ticks])
        ax.minorticks_off()
        ax.grid(True, which='both', alpha=0.3)
        ax.legend(fontsize=8)
    names = [n for n in grid['noise'] if best[n] is not None]
    x = np.arange(len(names))
    axes[2].plot(x, [best[n][0][1] for n in names], 's-', label='position w0')
    axes[2].plot(x, [best[n][0][2] for n in names], 'o-', label='attitude w0')
    axes[2].set_xticks(x, names)
    axes[2].set(xlabel='sensor noise preset', ylabel='RMSE-optimal bandwidth (rad/s)',
                title='optimal bandwidths (no failed seed)')
    axes[2].grid(True, alpha=0.3)
    axes[2].legend()
    fig.suptitle('Observer bandwidth trade-off under sensor noise (paper scenario, '
                 f'{len(grid["seeds"])} seeds per point, shaded: interquartile range)')
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100, metadata={'Software': None})
    plt.close(fig)


def cmd_report(args) -> None:
    doc = json.loads(args.data.read_text())
    summary = summarise(doc)
    grid, stats, best = doc['grid'], summary['stats'], summary['best']
    figure(doc, summary, args.figure)
    seeds = grid['seeds']
    try:
        fig_rel = args.figure.resolve().relative_to(args.out.resolve().parent)
    except ValueError:
        fig_rel = args.figure
    lines = ['# Observer bandwidths against sensor noise (paper scenario, no ROS)', '',
             f'Generated by `scripts/bandwidth_noise_sweep.py report` from `{args.data.name}`, '
             f'made by `{doc["command"]}`: {doc["runs"]} runs in {doc["wall_time"]:.0f} s wall '
             f'on {doc["jobs"]} processes'
             + (f', `--engine {doc["engine"]}`' if 'engine' in doc else '')
             + f' ({doc["machine"]}). Paper scenario, seeds '
             f'{seeds[0]}-{seeds[-1]} per point; noise presets from '
             '`ros2_ws/config/presets/sensor_*.yaml` (`none` = exact state). Metric: mean '
             f'`{METRIC}` over the seeds; a point with a failed seed cannot be the optimum.', '',
             f'![trade-off]({fig_rel})', '',
             '## RMSE-optimal bandwidths', '',
             '| noise | best position w0 | best attitude w0 | mean RMSE (m) | IQR (m) | '
             f'default ({DEFAULT[0]:g}, {DEFAULT[1]:g}) mean RMSE | default failed | ESO off mean '
             'RMSE | ESO off failed |', '|---|---:|---:|---:|---:|---:|---:|---:|---:|']
    for n in grid['noise']:
        d = stats.get((n, *DEFAULT))
        off = stats.get((n, None, None))
        if best[n] is None:
            lines.append(f'| {n} | none without failures | | | | {_fmt(d["mean"])} | '
                         f'{d["failed"]}/{d["n"]} | {_fmt(off["mean"])} | '
                         f'{off["failed"]}/{off["n"]} |')
            continue
        (_, p, a), s = best[n]
        lines.append(f'| {n} | {p:g} | {a:g} | {_fmt(s["mean"])} | {_fmt(s["q25"])}-'
                     f'{_fmt(s["q75"])} | {_fmt(d["mean"])} | {d["failed"]}/{d["n"]} | '
                     f'{_fmt(off["mean"])} | {off["failed"]}/{off["n"]} |')
    lines.append('')
    for n in grid['noise']:
        lines += [f'## {n}: mean RMSE (m), failed seeds in brackets', '',
                  '| position w0 \\ attitude w0 | ' + ' | '.join(f'{a:g}' for a in
                                                               grid['attitude_w0']) + ' |',
                  '|---:|' + '---:|' * len(grid['attitude_w0'])]
        for p in grid['position_w0']:
            cells = []
            for a in grid['attitude_w0']:
                s = stats[(n, p, a)]
                mark = '**' if best[n] is not None and best[n][0] == (n, p, a) else ''
                cells.append(f'{mark}{_fmt(s["mean"])}{mark}'
                             + (f' [{s["failed"]}]' if s['failed'] else ''))
            lines.append(f'| {p:g} | ' + ' | '.join(cells) + ' |')
        lines.append('')
    # reading, from the numbers
    lines += ['## Reading', '']
    for n in grid['noise']:
        off = stats[(n, None, None)]
        d = stats[(n, *DEFAULT)]
        if best[n] is None:
            lines.append(f'* `{n}`: every grid point has a failed seed.')
            continue
        (_, p, a), s = best[n]
        ratio = off['mean'] / s['mean']
        lines.append(f'* `{n}`: best position/attitude w0 = {p:g}/{a:g} rad/s, mean RMSE '
                     f'{_fmt(s["mean"])} m; the defaults give {_fmt(d["mean"])} m '
                     f'({d["failed"]} of {d["n"]} seeds failed); ESO off gives '
                     f'{_fmt(off["mean"])} m, so the tuned ESO is {ratio:.1f}x '
                     f'{"better" if ratio > 1 else "worse"} than none.')
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text('\n'.join(lines) + '\n')
    print('\n'.join(lines))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest='cmd', required=True)
    r = sub.add_parser('run', help='fly the grid and write the JSON rows')
    r.add_argument('--jobs', type=int, default=2)
    r.add_argument('--out', type=Path, default=ROOT / 'results' / 'bandwidth_noise.json')
    add_engine_argument(r)
    p = sub.add_parser('report', help='write the report and the figure from the JSON rows')
    p.add_argument('--data', type=Path, default=ROOT / 'results' / 'bandwidth_noise.json')
    p.add_argument('--out', type=Path, default=ROOT / 'docs' / 'bandwidth_noise.md')
    p.add_argument('--figure', type=Path,
                   default=ROOT / 'docs' / 'figures' / 'bandwidth_noise.png')
    args = ap.parse_args()
    if args.cmd == 'run' and args.jobs < 1:
        ap.error('--jobs must be at least 1')
    {'run': cmd_run, 'report': cmd_report}[args.cmd](args)


if __name__ == '__main__':
    main()
