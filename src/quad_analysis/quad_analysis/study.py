"""The study table of a sweep (one row per run), its statistics and its report (docs/study.md).

The runner (``quad_bringup.sweep``, ``quad-sweep run``) writes one JSON part per finished case
and folds them into a parquet table; ``load_table`` reads both, ``report`` turns the table into
docs/study.md with figures.  The study's definitions (named controllers, the sensor and
aerodynamics conditions and the presets they stand for, drag settings, the case key, the
stability bound, the effort measures) live here so that both sides read the same ones.

Statistics of the report (``win_scores``, ``bootstrap_ci``): the paired win rate of a
controller against the ESO-MPC is the mean over paired runs (same condition, same W20, same
seed, so the same turbulence and the same sensor-noise draws) of a score that is 1 where the
controller's metric is lower, 1/2 on a tie and 0 where it is higher; a run that is not stable
loses against a stable one, and two unstable runs tie.  Its confidence interval is a
percentile bootstrap over seeds (Efron and Tibshirani, *An Introduction to the Bootstrap*,
1993, ch. 13): the seeds are resampled with replacement, pairs kept together, within each
W20 when several are pooled (a stratified bootstrap), ``BOOTSTRAP_RESAMPLES`` times from a
generator seeded with ``BOOTSTRAP_SEED``, so the report is reproducible.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

#: Named controllers: overrides applied on top of the scenario.
CONTROLLERS: dict[str, dict[str, Any]] = {
    'eso_mpc': {},
    'mpc_no_eso': {'eso_enabled': False},
    'pid': {'position_controller': 'pid', 'attitude_controller': 'pid', 'eso_enabled': False},
    'se3': {'position_controller': 'se3', 'attitude_controller': 'se3', 'eso_enabled': False},
    'indi': {'position_controller': 'indi', 'attitude_controller': 'indi', 'eso_enabled': False},
}
#: Params presets (files ``<name>.yaml`` in quad_bringup's ``config/presets``) whose values a
#: named controller flies with, under its overrides: the tuned gains of scripts/tune_baselines.py.
CONTROLLER_PRESETS: dict[str, tuple[str, ...]] = {
    'pid': ('controller_pid',),       # equal to the pid defaults (tests/test_baselines.py)
    'se3': ('controller_se3',),
    'indi': ('controller_indi',),
}
#: Labels for the report.
CONTROLLER_LABELS = {'eso_mpc': 'ESO-MPC (paper)', 'mpc_no_eso': 'MPC without ESO',
                     'pid': 'cascaded PID', 'se3': 'geometric SE(3)', 'indi': 'INDI'}
#: ``--sensors`` values: the params presets each stands for ('none' = the exact state).
SENSORS: dict[str, tuple[str, ...]] = {
    'none': (), 'mocap': ('sensor_mocap',), 'vio': ('sensor_vio',),
    'gps_ins': ('sensor_gps_ins',),
}
SENSOR_LABELS = {'none': 'exact state', 'mocap': 'mocap noise', 'vio': 'VIO noise + latency',
                 'gps_ins': 'GNSS/INS noise'}
#: ``--aero`` values: the params presets each stands for ('paper' = the paper's rotor model).
AERO: dict[str, tuple[str, ...]] = {
    'paper': (), 'drag': ('drag',), 'motor': ('motor',), 'drag_motor': ('drag', 'motor'),
}
AERO_LABELS = {'paper': 'paper aerodynamics', 'drag': 'rotor + parasitic drag',
               'motor': '50 ms motors', 'drag_motor': 'drag + 50 ms motors'}
#: ``--drag`` values: linear rotor drag D = diag(dx, dy, dz) in base_link [N s/m].
DRAG = {'off': [0.0, 0.0, 0.0], 'on': [0.1, 0.1, 0.2]}
#: The columns that identify a case (the skip key).  ``preset_values`` holds the values the
#: case's presets set, so a re-tuned or edited preset is a new case.
KEY_COLUMNS = ('scenario', 'controller', 'form', 'drag', 'sensor', 'aero', 'w20', 'seed',
               'overrides', 'preset_values')
#: What a key column is in a table written before it existed.
KEY_DEFAULTS = {'sensor': 'none', 'aero': 'paper', 'preset_values': '{}'}
#: A finished run is 'unstable' if its 3-D RMSE over the last 5 s is at least this [m].
STABLE_BOUND = 0.5
#: Seconds at the end of a run over which ``rmse_3d_last_5s`` is taken.
LAST_WINDOW = 5.0
#: Bootstrap of the paired win rates: resamples, generator seed, two-sided level.
BOOTSTRAP_RESAMPLES = 10000
BOOTSTRAP_SEED = 20190
CI_LEVEL = 0.95
#: The reference controller of the paired comparisons.
REFERENCE = 'eso_mpc'


def canonical_json(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(',', ':'))


def _key_value(row: Mapping[str, Any], name: str) -> Any:
    v = row.get(name)
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return KEY_DEFAULTS.get(name)
    return v


def key_of(row: Mapping[str, Any]) -> tuple:
    g = lambda name: _key_value(row, name)  # noqa: E731
    return (str(g('scenario')), str(g('controller')), str(g('form')), str(g('drag')),
            str(g('sensor')), str(g('aero')), float(g('w20')), int(g('seed')),
            str(g('overrides')), str(g('preset_values')))


def key_hash(key: tuple) -> str:
    return hashlib.sha256(canonical_json(list(key)).encode()).hexdigest()[:20]


# --------------------------------------------------------------------------------------------
# Effort measures (the budgets of scripts/tune_baselines.py)
# --------------------------------------------------------------------------------------------

def budget_efforts(record, p: Mapping[str, Any], until: float = math.inf
                   ) -> dict[str, float | None]:
    """The two effort measures the baselines are tuned against, over the integrated steps
    (zero-order hold: the control of step k acts for one time step, k = 0 .. N - 1):

    * ``force_effort`` = sum_k |U1 R e3 - m g e3|^2 dt (N^2 s): the net force the rotors
      produce besides hovering, with the true thrust axis R e3 (the budget of the former
      scripts/tune_pid.py);
    * ``moment_effort`` = sum_k (|U2| + |U3| + |U4|) dt (N m s), tests/flights.py's.

    ``until``: only the steps that start before this time (s).  ``None`` where the record has
    no control or no state.
    """
    import numpy as np

    from quad_common.records import time_key
    from quad_common.rotations import rotation_matrix_from_quaternion_xyzw

    from .metrics import align, truth_topic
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


# --------------------------------------------------------------------------------------------
# Paired statistics
# --------------------------------------------------------------------------------------------

def pair_score(other: float, other_stable: bool, ref: float, ref_stable: bool) -> float:
    """1 if the other controller did better than the reference on one paired run, 1/2 on a
    tie, 0 if worse; a run that is not stable loses against a stable one (two tie)."""
    if other_stable and ref_stable:
        return 1.0 if other < ref else (0.5 if other == ref else 0.0)
    if other_stable != ref_stable:
        return 1.0 if other_stable else 0.0
    return 0.5


def win_scores(table, controller: str, metric: str = 'rmse_3d_after_5s',
               reference: str = REFERENCE):
    """Paired scores of ``controller`` against ``reference`` in ``table`` (rows of one
    condition): a DataFrame with columns w20, seed, score, one row per (W20, seed) that both
    controllers ran."""
    import pandas as pd

    cols = ['w20', 'seed', 'stable', metric]
    a = table[table.controller == controller][cols]
    b = table[table.controller == reference][cols]
    m = a.merge(b, on=['w20', 'seed'], suffixes=('_o', '_r'))
    scores = [pair_score(r[f'{metric}_o'], bool(r['stable_o']), r[f'{metric}_r'],
                         bool(r['stable_r'])) for r in m.to_dict('records')]
    return pd.DataFrame({'w20': m.w20.to_numpy(float), 'seed': m.seed.to_numpy(int),
                         'score': scores}).sort_values(['w20', 'seed']).reset_index(drop=True)


def bootstrap_ci(scores: Sequence[float], strata: Sequence[Any] | None = None,
                 resamples: int = BOOTSTRAP_RESAMPLES, seed: int = BOOTSTRAP_SEED,
                 level: float = CI_LEVEL) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of ``scores``: resample the scores with
    replacement (within each stratum, keeping its size, when ``strata`` is given) ``resamples``
    times from ``numpy.random.default_rng(seed)``; the interval is the (1 - level) / 2 and
    (1 + level) / 2 quantiles of the resampled means."""
    import numpy as np

    x = np.asarray(scores, float)
    if not len(x):
        return (math.nan, math.nan)
    rng = np.random.default_rng(seed)
    groups = ([np.arange(len(x))] if strata is None else
              [np.flatnonzero(np.asarray(strata) == s) for s in dict.fromkeys(strata)])
    total = np.zeros(resamples)
    for idx in groups:
        draw = rng.integers(0, len(idx), size=(resamples, len(idx)))
        total += x[idx][draw].sum(axis=1)
    means = total / len(x)
    lo, hi = np.quantile(means, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    return float(lo), float(hi)


def win_rate(scores: Sequence[float]) -> float:
    return float(sum(scores) / len(scores)) if len(scores) else math.nan


def stat_values(rows, metric: str):
    """The metric of each run for the quantiles: a run that diverged or raised counts as
    +inf (it did not finish the run), an unstable one with its value."""
    import numpy as np

    v = rows[metric].to_numpy(float, na_value=np.nan)
    finished = rows.status.isin(['ok', 'unstable']).to_numpy()
    v = np.where(finished & np.isfinite(v), v, np.inf)
    return v


def quantile(values, q: float) -> float:
    """``numpy.quantile`` (linear) that keeps +inf: the q-quantile is +inf when more than
    (1 - q) of the values are +inf."""
    import numpy as np

    v = np.sort(np.asarray(values, float))
    if not len(v):
        return math.nan
    pos = q * (len(v) - 1)
    i = int(math.floor(pos))
    j = min(i + 1, len(v) - 1)
    if not math.isfinite(v[j]):
        return math.inf if (pos > i or not math.isfinite(v[i])) else float(v[i])
    return float(v[i] + (pos - i) * (v[j] - v[i]))


# --------------------------------------------------------------------------------------------
# The table: parquet + per-case parts
# --------------------------------------------------------------------------------------------

def parts_dir(out: str | Path) -> Path:
    out = Path(out)
    return out.with_name(out.name + '.parts')


def write_part(out: Path, row: Mapping[str, Any]) -> None:
    d = parts_dir(out)
    d.mkdir(parents=True, exist_ok=True)
    path = d / f'{key_hash(key_of(row))}.json'
    tmp = path.with_suffix('.tmp')
    tmp.write_text(json.dumps(row, sort_keys=True))
    os.replace(tmp, path)


def _read_parts(out: Path) -> list[dict[str, Any]]:
    d = parts_dir(out)
    if not d.is_dir():
        return []
    rows = []
    for p in sorted(d.glob('*.json')):
        try:
            rows.append(json.loads(p.read_text()))
        except (OSError, ValueError):   # a part cut short by a kill: that case is re-run
            continue
    return rows


def load_table(path: str | Path):
    """The table (parquet) plus any parts not yet merged, newest row per key, sorted."""
    import pandas as pd

    path = Path(path)
    frames = []
    if path.exists():
        frames.append(pd.read_parquet(path))
    parts = _read_parts(path)
    if parts:
        frames.append(pd.DataFrame(parts))
    if not frames:
        return pd.DataFrame(columns=list(KEY_COLUMNS))
    df = pd.concat(frames, ignore_index=True) if len(frames) > 1 else frames[0]
    if df.empty:
        return df
    for name, value in KEY_DEFAULTS.items():   # a table written before these axes existed
        if name not in df:
            df[name] = value
        df[name] = df[name].fillna(value)
    df = df.sort_values('finished_at', kind='stable')
    df['_key'] = [key_hash(key_of(r)) for r in df[list(KEY_COLUMNS)].to_dict('records')]
    df = df.drop_duplicates('_key', keep='last').drop(columns='_key')
    df = df.sort_values(list(KEY_COLUMNS), kind='stable').reset_index(drop=True)
    return df


def merge(path: str | Path):
    """Fold the parts into the parquet table (written to a temporary file, then renamed)."""
    path = Path(path)
    parts = sorted(parts_dir(path).glob('*.json')) if parts_dir(path).is_dir() else []
    df = load_table(path)
    if not parts and path.exists():
        return df
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + '.tmp')
    df.to_parquet(tmp, index=False)
    os.replace(tmp, path)
    for p in parts:
        p.unlink(missing_ok=True)
    try:
        parts_dir(path).rmdir()
    except OSError:
        pass
    return df


# --------------------------------------------------------------------------------------------
# The report
# --------------------------------------------------------------------------------------------

#: The metrics the report summarises: (column, label, unit).
RMSE = 'rmse_3d_after_5s'
MAX_WIND = 'max_error_wind'


def _fmt(v: float | None, digits: int = 4) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return '-'
    if math.isinf(v):
        return 'inf'
    return f'{v:.{digits}f}'


def _ordered(values: Iterable[str], order: Iterable[str]) -> list[str]:
    values = list(dict.fromkeys(values))
    known = [v for v in order if v in values]
    return known + sorted(v for v in values if v not in known)


def _label(c: str) -> str:
    return CONTROLLER_LABELS.get(c, c)


def _cond_label(sensor: str, aero: str) -> str:
    return f'{SENSOR_LABELS.get(sensor, sensor)}, {AERO_LABELS.get(aero, aero)}'


def _condition_stats(sub, ctrls: Sequence[str], w20s: Sequence[float]) -> dict:
    """Per (controller, W20): quantiles, stable counts, efforts and the paired win rate
    against the reference; per controller: the win rate pooled over W20 and effort ratios."""
    import numpy as np

    cells: dict = {}
    pooled: dict = {}
    for c in ctrls:
        rows_c = sub[sub.controller == c]
        scores = (win_scores(sub, c) if c != REFERENCE and REFERENCE in ctrls else None)
        for w in w20s:
            rows = rows_c[rows_c.w20 == w]
            if not len(rows):
                continue
            r, e = stat_values(rows, RMSE), stat_values(rows, MAX_WIND)
            cell: dict[str, Any] = {'n': len(rows), 'stable': int(rows.stable.sum()),
                    'rmse_median': quantile(r, 0.5), 'rmse_p90': quantile(r, 0.9),
                    'max_median': quantile(e, 0.5), 'max_p90': quantile(e, 0.9),
                    'force': float(np.nanmedian(rows.force_effort.to_numpy(float)))
                    if 'force_effort' in rows and rows.force_effort.notna().any() else math.nan,
                    'moment': float(np.nanmedian(rows.moment_effort.to_numpy(float)))
                    if 'moment_effort' in rows and rows.moment_effort.notna().any()
                    else math.nan,
                    'control_effort': float(np.nanmedian(rows.control_effort.to_numpy(float)))
                    if rows.control_effort.notna().any() else math.nan}
            if scores is not None:
                s = scores[scores.w20 == w].score.to_numpy()
                cell['pairs'] = len(s)
                cell['rate'] = win_rate(s)
                cell['ci'] = bootstrap_ci(s)
            cells[(c, w)] = cell
        if scores is not None and len(scores):
            ratios = {}
            for col in ('force_effort', 'moment_effort'):
                if col not in sub:
                    continue
                a = rows_c[['w20', 'seed', col]]
                b = sub[sub.controller == REFERENCE][['w20', 'seed', col]]
                m = a.merge(b, on=['w20', 'seed'], suffixes=('_o', '_r'))
                q = (m[f'{col}_o'] / m[f'{col}_r']).to_numpy(float)
                q = q[np.isfinite(q)]
                ratios[col] = float(np.median(q)) if len(q) else math.nan
            pooled[c] = {'pairs': len(scores), 'rate': win_rate(scores.score.to_numpy()),
                         'ci': bootstrap_ci(scores.score.to_numpy(), scores.w20.to_numpy()),
                         **ratios}
    return {'cells': cells, 'pooled': pooled}


def _panel_figure(stats: dict, conds: Sequence[tuple[str, str]], ctrls: Sequence[str],
                  w20s: Sequence[float], which: str, ylabel: str, path: Path,
                  title: str) -> None:
    """One panel per sensor (rows) x aerodynamics (columns) condition: the median (solid)
    and 90th percentile (dashed) of a metric against W20, one colour per controller."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    sensors = _ordered((s for s, _ in conds), SENSORS)
    aeros = _ordered((a for _, a in conds), AERO)
    fig, axes = plt.subplots(len(sensors), len(aeros), figsize=(4.4 * len(aeros) + 0.6,
                                                                 3.0 * len(sensors) + 0.6),
                             sharex=True, sharey=True, squeeze=False)
    colours = plt.rcParams['axes.prop_cycle'].by_key()['color']
    finite = []
    for i, s in enumerate(sensors):
        for j, a in enumerate(aeros):
            ax = axes[i][j]
            cells = stats.get((s, a), {}).get('cells', {})
            for k, c in enumerate(ctrls):
                xs = [w for w in w20s if (c, w) in cells]
                med = [cells[(c, w)][f'{which}_median'] for w in xs]
                p90 = [cells[(c, w)][f'{which}_p90'] for w in xs]
                finite += [v for v in med + p90 if math.isfinite(v) and v > 0]
                colour = colours[k % len(colours)]
                ax.plot(xs, [v if math.isfinite(v) else math.nan for v in med], 'o-',
                        color=colour, label=_label(c), lw=1.6, ms=4)
                ax.plot(xs, [v if math.isfinite(v) else math.nan for v in p90], '--',
                        color=colour, lw=0.9, alpha=0.8)
            ax.set_yscale('log')
            ax.grid(True, which='both', alpha=0.25)
            ax.set_title(_cond_label(s, a), fontsize=9)
            if i == len(sensors) - 1:
                ax.set_xlabel('W20 (m/s)')
            if j == 0:
                ax.set_ylabel(ylabel)
            ax.set_xticks(list(w20s))
    if finite:
        axes[0][0].set_ylim(min(finite) / 1.5, max(finite) * 1.5)
    axes[0][0].legend(fontsize=7, loc='lower right')
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100, metadata={'Software': None})
    plt.close(fig)


def _rate(st: Mapping[str, Any] | None) -> str:
    if not st or 'rate' not in st or not math.isfinite(st['rate']):
        return '-'
    lo, hi = st['ci']
    return f'{st["rate"]:.2f} [{lo:.2f}, {hi:.2f}]'


def _verdict(st: Mapping[str, Any]) -> int:
    """+1: better than the reference with the CI's confidence, -1 worse, 0 undecided."""
    lo, hi = st['ci']
    return 1 if lo > 0.5 else (-1 if hi < 0.5 else 0)


def _paper_w20(w20s: Sequence[float]) -> float:
    """The paper's W20 (10 m/s) if swept, else the largest."""
    return 10.0 if 10.0 in w20s else max(w20s)


def _summary(stats: dict, conds, ctrls, w20s, n_runs: int, seeds: int) -> list[str]:
    """The README paragraphs: computed statements only."""
    out = []
    wp = _paper_w20(w20s)
    base = conds[0]
    cells = stats[base]['cells']
    ranked = sorted((c for c in ctrls if (c, wp) in cells),
                    key=lambda c: cells[(c, wp)]['rmse_median'])
    others = [c for c in ctrls if c != REFERENCE]
    text = (f'The study flies {len(ctrls)} controllers x W20 in '
            f'{{{", ".join(f"{w:g}" for w in w20s)}}} m/s x {len(conds)} sensor and '
            f'aerodynamics conditions x {seeds} seeds ({n_runs} runs of the no-ROS loop, '
            'paired: every controller meets the same turbulence and the same sensor noise). '
            f'In the paper\'s own setting ({_cond_label(*base)}, W20 = {wp:g} m/s) the median '
            'RMSE over [5, 40] s ranks '
            + ' < '.join(f'{_label(c)} {cells[(c, wp)]["rmse_median"]:.3f} m' for c in ranked)
            + '.')
    pooled_all = []
    for c in others:
        s = []
        for cond in conds:
            st = stats[cond]['pooled'].get(c)
            if st:
                s.append(st)
        if s:
            pairs = sum(x['pairs'] for x in s)
            rate = sum(x['rate'] * x['pairs'] for x in s) / pairs
            pooled_all.append(f'{_label(c)} {rate:.2f}')
    if pooled_all:
        text += (' Over all conditions and intensities, the fraction of paired runs in which a '
                 'baseline has the lower RMSE than the ESO-MPC is: ' + ', '.join(pooled_all)
                 + '.')
    out.append(text)

    loses, wins = [], []
    for cond in conds:
        pooled = stats[cond]['pooled']
        better = [c for c in others if c in pooled and _verdict(pooled[c]) > 0]
        if better:
            loses.append(f'{_cond_label(*cond)} (to '
                         + ', '.join(f'{_label(c)}, win rate {_rate(pooled[c])}' for c in better)
                         + ')')
        elif all(c in pooled and _verdict(pooled[c]) < 0 for c in others):
            wins.append(_cond_label(*cond))
    n_best = sum(1 for cond in conds for w in w20s
                 if min((c for c in ctrls if (c, w) in stats[cond]['cells']),
                        key=lambda c: stats[cond]['cells'][(c, w)]['rmse_median'],
                        default=None) == REFERENCE)
    text = (f'The paper\'s ESO-MPC has the lowest median RMSE in {n_best} of '
            f'{len(conds) * len(w20s)} condition x W20 cells. ')
    if loses:
        text += ('It loses (a baseline wins more than half of the paired runs, with 95 % '
                 'bootstrap confidence, pooled over W20) in: ' + '; '.join(loses) + '. ')
    if wins:
        text += ('It beats every baseline with that confidence in: ' + '; '.join(wins) + '. ')
    out.append(text.strip())

    # sensitivity of each controller to noise and drag, at the paper's W20
    sens = []
    for cond in conds[1:]:
        ratios = []
        for c in ctrls:
            a = stats[base]['cells'].get((c, wp))
            b = stats[cond]['cells'].get((c, wp))
            if a and b and math.isfinite(a['rmse_median']) and a['rmse_median'] > 0:
                ratios.append((c, b['rmse_median'] / a['rmse_median']))
        if ratios:
            sens.append(f'{_cond_label(*cond)}: '
                        + ', '.join(f'{_label(c)} {r:.1f}x' if math.isfinite(r) else
                                    f'{_label(c)} diverged' for c, r in ratios))
    if sens:
        out.append(f'Against {_cond_label(*base)}, the median RMSE at W20 = {wp:g} m/s is '
                   'multiplied by: ' + '; '.join(sens) + '.')
    failed = {c: sum(stats[cond]['cells'][(c, w)]['n'] - stats[cond]['cells'][(c, w)]['stable']
                     for cond in conds for w in w20s if (c, w) in stats[cond]['cells'])
              for c in ctrls}
    bad = {c: n for c, n in failed.items() if n}
    out.append('Every run is stable.' if not bad else
               'Runs that are not stable (diverged, or an RMSE over the last 5 s of at least '
               f'{STABLE_BOUND:g} m): ' + ', '.join(f'{_label(c)} {n}' for c, n in bad.items())
               + f' (of {len(conds) * len(w20s) * seeds} each).')
    return out


def _sweep_walls(df) -> str:
    """How long the sweep invocations that computed the table took, from its timestamps: per
    run id, from the start of its first case to the end of its last one."""
    import pandas as pd

    if 'run_id' not in df or 'finished_at' not in df or df.run_id.isna().all():
        return ''
    end = pd.to_datetime(df.finished_at, utc=True, format='ISO8601')
    start = end - pd.to_timedelta(df.case_wall_time.fillna(0.0), unit='s')
    walls = []
    for rid in df.run_id.dropna().unique():
        sel = (df.run_id == rid).to_numpy()
        walls.append((int(sel.sum()), (end[sel].max() - start[sel].min()).total_seconds(),
                      float(df.case_wall_time[sel].sum())))
    n, wall, busy = max(walls, key=lambda t: t[0])
    return (f' The table comes from {len(walls)} sweep invocation(s); the largest ran {n} '
            f'cases in {wall:.0f} s of wall time from its first case\'s start to its last '
            f'case\'s end ({busy / wall:.2f} cases running on average).' if wall > 0 else '')


def report(table_path: str | Path, out_dir: str | Path) -> Path:
    """Write ``<out_dir>/study.md`` and ``<out_dir>/figures/study_*.png`` from a sweep table."""
    df = load_table(table_path)
    out_dir = Path(out_dir)
    fig_dir = out_dir / 'figures'
    if df.empty:
        raise SystemExit(f'{table_path}: no rows')
    df = df.copy()
    if 'base_overrides' not in df:
        df['base_overrides'] = '{}'
    df['base_overrides'] = df['base_overrides'].fillna('{}')
    df['stable'] = df['stable'].fillna(False).astype(bool)
    for col in ('force_effort', 'moment_effort'):
        if col not in df:
            df[col] = math.nan
    ctrls_all = _ordered(df.controller, CONTROLLERS)
    outer_cols = ['scenario', 'form', 'drag', 'base_overrides']
    outer = list(df.groupby(outer_cols, sort=True))
    lines = [
        '# Study: the paper\'s ESO-MPC against four baselines, under sensor noise and drag',
        '',
        f'Generated by `quad-sweep report --table {table_path} --out {out_dir}` from '
        f'{len(df)} runs of the no-ROS closed loop (`quad-sweep run`, one row per run in '
        f'`{table_path}`; the cases took {df["case_wall_time"].sum():.0f} s in all). The '
        '`make study` target runs both commands.' + _sweep_walls(df),
        '',
    ]
    body: list[str] = []
    for gi, (gkey, sub) in enumerate(outer):
        group = dict(zip(outer_cols, gkey))
        suffix = '' if gi == 0 else f'_{gi}'
        conds = [(s, a) for s in _ordered(sub.sensor, SENSORS) for a in _ordered(sub.aero, AERO)
                 if len(sub[(sub.sensor == s) & (sub.aero == a)])]
        ctrls = [c for c in ctrls_all if c in set(sub.controller)]
        w20s = sorted(set(float(w) for w in sub.w20))
        seeds = sorted(set(int(s) for s in sub.seed))
        stats = {cond: _condition_stats(sub[(sub.sensor == cond[0]) & (sub.aero == cond[1])],
                                        ctrls, w20s) for cond in conds}
        base = json.loads(group['base_overrides'])
        head = (f'{group["scenario"]} scenario, Dryden form `{group["form"]}`, linear drag '
                f'`{group["drag"]}`' + (f', overrides `{canonical_json(base)}`' if base else ''))
        if gi == 0:
            lines += ['## Summary (README text)', '',
                      *[p + '\n' for p in _summary(stats, conds, ctrls, w20s, len(sub),
                                                   len(seeds))]]
        body += [f'## {head}', '',
                 f'{len(sub)} runs: {len(ctrls)} controllers x W20 in '
                 f'{{{", ".join(f"{w:g}" for w in w20s)}}} m/s x {len(conds)} conditions x '
                 f'{len(seeds)} seeds ({seeds[0]}-{seeds[-1]}).', '']
        figs = []
        for which, col, ylabel in (('rmse', RMSE, 'RMSE over [5, 40] s (m)'),
                                   ('max', MAX_WIND, 'max error in the wind window (m)')):
            png = fig_dir / f'study_{which}{suffix}.png'
            _panel_figure(stats, conds, ctrls, w20s, which, ylabel, png,
                          f'{col}: median (solid) and 90th percentile (dashed) over '
                          f'{len(seeds)} seeds')
            figs.append(png)
        body += [f'![{p.stem}]({p.relative_to(out_dir).as_posix()})' + '\n' for p in figs]
        # ---- pooled win rates --------------------------------------------------------------
        def pooled_table(cell: Callable[[Any], str]) -> list[str]:
            """A controller x condition table of the pooled stats, the ESO-MPC left out."""
            rows = ['| controller | ' + ' | '.join(_cond_label(*c) for c in conds) + ' |',
                    '|---|' + '---:|' * len(conds)]
            rows += [f'| {_label(c)} | ' + ' | '.join(
                cell(stats[cond]['pooled'].get(c)) for cond in conds) + ' |'
                for c in ctrls if c != REFERENCE]
            return rows

        if REFERENCE in ctrls and len(ctrls) > 1:
            body += ['### Paired win rate against the ESO-MPC, pooled over W20', '',
                     'Fraction of paired runs (same condition, W20 and seed) in which the '
                     'controller has the lower `rmse_3d_after_5s` than the ESO-MPC, with its '
                     f'{100 * CI_LEVEL:g} % bootstrap interval (seeds resampled within each W20, '
                     f'{BOOTSTRAP_RESAMPLES} resamples, generator seed {BOOTSTRAP_SEED}). '
                     'Above 0.5: the controller is better more often than not.', '',
                     ] + pooled_table(_rate)
            body += ['', '### Control effort relative to the ESO-MPC', '',
                     'Median over paired runs of the ratio controller / ESO-MPC of the two '
                     'budget measures the baselines were tuned under (`force_effort` = '
                     'int |U1 R e3 - m g e3|^2 dt, `moment_effort` = int |U2| + |U3| + |U4| dt; '
                     '`docs/baseline_tuning.md`), force / moment.', '',
                     ] + pooled_table(lambda st: f'{_fmt((st or {}).get("force_effort"), 2)} / '
                                                 f'{_fmt((st or {}).get("moment_effort"), 2)}')
            body.append('')
        # ---- per condition -----------------------------------------------------------------
        for cond in conds:
            cells = stats[cond]['cells']
            body += [f'### {_cond_label(*cond)} (sensor `{cond[0]}`, aero `{cond[1]}`)', '',
                     '| controller | W20 (m/s) | stable | RMSE [5, 40] s median / p90 (m) '
                     '| max error in wind median / p90 (m) | win rate vs ESO-MPC [95 % CI] '
                     '| force effort (N^2 s) | moment effort (N m s) | control_effort |',
                     '|---|---:|---:|---:|---:|---:|---:|---:|---:|']
            for c in ctrls:
                for w in w20s:
                    st = cells.get((c, w))
                    if st is None:
                        continue
                    body.append(
                        f'| {_label(c)} | {w:g} | {st["stable"]}/{st["n"]} | '
                        f'{_fmt(st["rmse_median"])} / {_fmt(st["rmse_p90"])} | '
                        f'{_fmt(st["max_median"])} / {_fmt(st["max_p90"])} | '
                        f'{_rate(st) if c != REFERENCE else ""} | {_fmt(st["force"], 3)} | '
                        f'{_fmt(st["moment"], 5)} | {_fmt(st["control_effort"], 3)} |')
            body.append('')
        bad = sub[~sub.stable]
        if len(bad):
            body += ['### Runs that are not stable', '',
                     '| controller | sensor | aero | W20 (m/s) | seed | status | reason |',
                     '|---|---|---|---:|---:|---|---|']
            for r in bad.head(60).to_dict('records'):
                body.append(f'| {_label(r["controller"])} | {r["sensor"]} | {r["aero"]} | '
                            f'{r["w20"]:g} | {r["seed"]} | {r["status"]} | '
                            f'{str(r.get("failure") or "").replace("|", "/")} |')
            if len(bad) > 60:
                body.append(f'| ... | | | | | | {len(bad) - 60} more in the table |')
            body.append('')
    lines += [
        '## Set-up', '',
        'The paper scenario (helix, 40 s, Dryden turbulence in [10, 25) s, zero mean wind) '
        'with the turbulence intensity W20 varied. Each seed is one turbulence realisation '
        'and one sensor-noise stream, the same for every controller (with W20 = 0 and the '
        'exact state every seed gives the same run).', '',
        'Controllers (`quad_analysis.study.CONTROLLERS`): '
        + '; '.join(f'`{c}` = {_label(c)}'
                    + (f', overrides `{canonical_json(CONTROLLERS[c])}`' if CONTROLLERS.get(c)
                       else ', the defaults')
                    + (f', tuned gains from `presets/{", ".join(CONTROLLER_PRESETS[c])}.yaml`'
                       if c in CONTROLLER_PRESETS else '')
                    for c in ctrls_all) + '. '
        'The PID, SE(3) and INDI gains are tuned on the paper scenario for the lowest RMSE '
        'under the ESO-MPC\'s force and moment effort (`docs/pid_tuning.md`, '
        '`docs/baseline_tuning.md`); the ESO-MPC flies the paper\'s Table 2 weights and '
        'observer bandwidths in every condition.', '',
        'Conditions (`quad_analysis.study.SENSORS`, `AERO`; the presets are in '
        '`src/quad_bringup/config/presets/`, each value commented with its source): '
        + '; '.join(f'sensor `{s}` = ' + (' + '.join(f'`{p}.yaml`' for p in SENSORS[s])
                                           or 'the exact state')
                    for s in _ordered(df.sensor, SENSORS) if s in SENSORS) + '; '
        + '; '.join(f'aero `{a}` = ' + (' + '.join(f'`{p}.yaml`' for p in AERO[a])
                                         or "the paper's rotor model")
                    for a in _ordered(df.aero, AERO) if a in AERO) + '.', '',
        f'Metrics: `{RMSE}` = 3-D RMSE of the true position over [5, 40] s; `{MAX_WIND}` = '
        'largest 3-D error in the wind window. Median and p90 (90th percentile) are over the '
        'seeds; a run that diverged counts as infinite, so a p90 of `inf` means more than a '
        f'tenth of the seeds diverged. Stable = finished, and the RMSE over the last '
        f'{LAST_WINDOW:g} s below {STABLE_BOUND:g} m. Paired win rate: the fraction of paired '
        'runs in which the controller has the lower RMSE than the ESO-MPC (ties count 1/2, a '
        'run that is not stable loses against a stable one); its interval is a percentile '
        f'bootstrap over seeds ({BOOTSTRAP_RESAMPLES} resamples, `numpy.random.default_rng('
        f'{BOOTSTRAP_SEED})`, level {CI_LEVEL:g}; stratified by W20 where W20 values are '
        'pooled). `control_effort` = int ||[U1 - m g, U2, U3, U4]||^2 dt (the registered '
        'metric).', '',
        *body,
        '## Caveats', '',
        '* The gains of every baseline were tuned without sensor noise and without drag, and '
        'the ESO-MPC keeps the paper\'s observer bandwidths: no controller is retuned per '
        'condition. `docs/bandwidth_noise.md` shows how much a lower position observer '
        'bandwidth recovers for the ESO-MPC under VIO noise.',
        '* The sensor noise is white at 100 Hz, harsher step to step than a real estimator '
        '(README, "Sensor noise, drag and motor lag"); VIO adds a latency on position and '
        'velocity only.',
        '* W20 sets the turbulence intensity only (sigma_w = 0.1 W20); the mean wind is zero, '
        'as in the paper.',
        '',
    ]
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / 'study.md'
    path.write_text('\n'.join(lines))
    return path
