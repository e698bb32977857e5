"""The study table of a sweep (one row per run), its statistics and its report (docs/study.md).

The runner (``quad_bringup.sweep``, ``quad-sweep run``) writes one JSON part per finished case
and folds them into a parquet table; ``load_table`` reads both, ``report`` turns the table into
docs/study.md with figures.  The table's definitions (the case key, the stability bound) live
here so that both sides read the same ones; the grid (named controllers, the sensor and
aerodynamics conditions and the presets they stand for) is the runner's
(``quad_bringup.study_grid``), handed to ``report`` as a ``StudyGrid``.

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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

from .metrics import LAST_WINDOW


@dataclass(frozen=True)
class StudyGrid:
    """What a sweep's rows name, as the layer that runs sweeps defines it
    (``quad_bringup.study_grid.GRID``): the named controllers (overrides and params presets),
    the sensor and aerodynamics conditions (the presets each stands for), the labels the
    report prints, and where the definitions and the presets live (for the report's text).
    The report orders controllers and conditions as the grid lists them; names it does not
    know come after, sorted."""

    controllers: Mapping[str, Mapping[str, Any]]
    controller_presets: Mapping[str, tuple[str, ...]]
    sensors: Mapping[str, tuple[str, ...]]
    aero: Mapping[str, tuple[str, ...]]
    controller_labels: Mapping[str, str] = field(default_factory=dict)
    sensor_labels: Mapping[str, str] = field(default_factory=dict)
    aero_labels: Mapping[str, str] = field(default_factory=dict)
    #: the module that defines the grid, and the folder of its presets
    defined_in: str = ''
    presets_in: str = ''

    def label(self, controller: str) -> str:
        return self.controller_labels.get(controller, controller)

    def condition_label(self, sensor: str, aero: str) -> str:
        return (f'{self.sensor_labels.get(sensor, sensor)}, '
                f'{self.aero_labels.get(aero, aero)}')


#: The columns that identify a case (the skip key).  ``preset_values`` holds the values the
#: case's presets set, so a re-tuned or edited preset is a new case.
KEY_COLUMNS = ('scenario', 'controller', 'form', 'drag', 'sensor', 'aero', 'w20', 'seed',
               'overrides', 'preset_values')
#: What a key column is in a table written before it existed.
KEY_DEFAULTS = {'sensor': 'none', 'aero': 'paper', 'preset_values': '{}'}
#: A finished run is 'unstable' if its 3-D RMSE over the last 5 s is at least this [m].
STABLE_BOUND = 0.5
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


def _paired(scores, pooled: bool) -> dict[str, Any]:
    """The paired comparison in ``scores`` (``win_scores``' rows): number of pairs, win rate
    and its bootstrap interval; ``pooled`` over several W20, the resampling is stratified by
    W20."""
    s = scores.score.to_numpy(float)
    return {'pairs': len(s), 'rate': win_rate(s),
            'ci': bootstrap_ci(s, scores.w20.to_numpy(float) if pooled else None)}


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
                cell.update(_paired(scores[scores.w20 == w], pooled=False))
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
            pooled[c] = {**_paired(scores, pooled=True), **ratios}
    return {'cells': cells, 'pooled': pooled}


def _panel_figure(stats: dict, conds: Sequence[tuple[str, str]], ctrls: Sequence[str],
                  w20s: Sequence[float], which: str, ylabel: str, path: Path,
                  title: str, grid: StudyGrid) -> None:
    """One panel per sensor (rows) x aerodynamics (columns) condition: the median (solid)
    and 90th percentile (dashed) of a metric against W20, one colour per controller."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    sensors = _ordered((s for s, _ in conds), grid.sensors)
    aeros = _ordered((a for _, a in conds), grid.aero)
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
                        color=colour, label=grid.label(c), lw=1.6, ms=4)
                ax.plot(xs, [v if math.isfinite(v) else math.nan for v in p90], '--',
                        color=colour, lw=0.9, alpha=0.8)
            ax.set_yscale('log')
            ax.grid(True, which='both', alpha=0.25)
            ax.set_title(grid.condition_label(s, a), fontsize=9)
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


def _summary(stats: dict, conds, ctrls, w20s, n_runs: int, seeds: int, grid: StudyGrid
             ) -> list[str]:
    """The summary paragraphs: computed statements only."""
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
            f'In the paper\'s own setting ({grid.condition_label(*base)}, W20 = {wp:g} m/s) '
            'the median RMSE over [5, 40] s ranks '
            + ' < '.join(f'{grid.label(c)} {cells[(c, wp)]["rmse_median"]:.3f} m' for c in ranked)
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
            pooled_all.append(f'{grid.label(c)} {rate:.2f}')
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
            loses.append(f'{grid.condition_label(*cond)} (to '
                         + ', '.join(f'{grid.label(c)}, win rate {_rate(pooled[c])}'
                                     for c in better)
                         + ')')
        elif all(c in pooled and _verdict(pooled[c]) < 0 for c in others):
            wins.append(grid.condition_label(*cond))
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
            sens.append(f'{grid.condition_label(*cond)}: '
                        + ', '.join(f'{grid.label(c)} {r:.1f}x' if math.isfinite(r) else
                                    f'{grid.label(c)} diverged' for c, r in ratios))
    if sens:
        out.append(f'Against {grid.condition_label(*base)}, the median RMSE at W20 = {wp:g} m/s is '
                   'multiplied by: ' + '; '.join(sens) + '.')
    failed = {c: sum(stats[cond]['cells'][(c, w)]['n'] - stats[cond]['cells'][(c, w)]['stable']
                     for cond in conds for w in w20s if (c, w) in stats[cond]['cells'])
              for c in ctrls}
    bad = {c: n for c, n in failed.items() if n}
    out.append('Every run is stable.' if not bad else
               'Runs that are not stable (diverged, or an RMSE over the last 5 s of at least '
               f'{STABLE_BOUND:g} m): ' + ', '.join(f'{grid.label(c)} {n}' for c, n in bad.items())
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


#: The reference of the equal-effort comparison: the ESO-MPC tuned like every other law.
TUNED_REFERENCE = 'eso_mpc_tuned'


def _tuned_section(df, grid: StudyGrid) -> list[str]:
    """'All tuned at equal effort': per condition and W20, the law with the lowest median RMSE
    among the ``*_tuned`` controllers and each one's paired win rate against the tuned ESO-MPC
    (pooled over W20: stratified bootstrap).  Empty when the table has no tuned controllers."""
    tuned = [c for c in _ordered(df.controller, grid.controllers) if c.endswith('_tuned')]
    if TUNED_REFERENCE not in tuned or len(tuned) < 2:
        return []
    others = [c for c in tuned if c != TUNED_REFERENCE]
    lines = ['## All tuned at equal effort', '',
             'Every law tuned by the same procedure in each condition, at most the paper '
             'ESO-MPC\'s force and moment effort on the tuning runs (`<law>_tuned`: the presets '
             '`controller_<law>_<condition>.yaml` of `scripts/pareto.py`; method and fronts in '
             '`docs/pareto.md`). Winner = lowest median RMSE over [5, 40] s; win rate = paired '
             f'against {grid.label(TUNED_REFERENCE)} with its 95 % bootstrap interval '
             '(1 = the law always has the lower RMSE).', '',
             '| condition | W20 (m/s) | winner (median RMSE, m) | '
             + ' | '.join(f'{grid.label(c)} win rate' for c in others) + ' |',
             '|---|---|---|' + '---|' * len(others)]
    for s in _ordered(df.sensor, grid.sensors):
        for a in _ordered(df.aero, grid.aero):
            sub = df[(df.sensor == s) & (df.aero == a) & df.controller.isin(tuned)]
            if not len(sub) or TUNED_REFERENCE not in set(sub.controller):
                continue
            w20s = sorted(set(sub.w20))
            for w in [*w20s, None]:
                part = sub if w is None else sub[sub.w20 == w]
                med = {c: quantile(stat_values(part[part.controller == c], RMSE), 0.5)
                       for c in tuned if len(part[part.controller == c])}
                best = min(med, key=lambda c: med[c])
                cells = [_rate(_paired(win_scores(part, c, reference=TUNED_REFERENCE),
                                       pooled=w is None)) for c in others]
                lines.append(f'| {grid.condition_label(s, a)} | '
                             f'{"all" if w is None else f"{w:g}"} | '
                             f'{grid.label(best)} {med[best]:.4f} | ' + ' | '.join(cells) + ' |')
    return [*lines, '']


def report(table_path: str | Path, out_dir: str | Path, grid: StudyGrid) -> Path:
    """Write ``<out_dir>/study.md`` and ``<out_dir>/figures/study_*.png`` from a sweep table
    whose controllers and conditions ``grid`` defines."""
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
    ctrls_all = _ordered(df.controller, grid.controllers)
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
        conds = [(s, a) for s in _ordered(sub.sensor, grid.sensors)
                 for a in _ordered(sub.aero, grid.aero)
                 if len(sub[(sub.sensor == s) & (sub.aero == a)])]
        ctrls = [c for c in ctrls_all if c in set(sub.controller)]
        w20s = sorted(set(float(w) for w in sub.w20))
        seeds = sorted(set(int(s) for s in sub.seed))
        stats = {cond: _condition_stats(sub[(sub.sensor == cond[0]) & (sub.aero == cond[1])],
                                        ctrls, w20s) for cond in conds}
        base = json.loads(group['base_overrides'])
        head = (f'{group["scenario"]} scenario, wind `{group["form"]}`, linear drag '
                f'`{group["drag"]}`' + (f', overrides `{canonical_json(base)}`' if base else ''))
        if gi == 0:
            lines += ['## Summary', '',
                      *[p + '\n' for p in _summary(stats, conds, ctrls, w20s, len(sub),
                                                   len(seeds), grid)]]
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
                          f'{len(seeds)} seeds', grid)
            figs.append(png)
        body += [f'![{p.stem}]({p.relative_to(out_dir).as_posix()})' + '\n' for p in figs]
        # ---- pooled win rates --------------------------------------------------------------
        def pooled_table(cell: Callable[[Any], str]) -> list[str]:
            """A controller x condition table of the pooled stats, the ESO-MPC left out."""
            rows = ['| controller | ' + ' | '.join(grid.condition_label(*c) for c in conds) + ' |',
                    '|---|' + '---:|' * len(conds)]
            rows += [f'| {grid.label(c)} | ' + ' | '.join(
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
            body += [f'### {grid.condition_label(*cond)} (sensor `{cond[0]}`, '
                     f'aero `{cond[1]}`)', '',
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
                        f'| {grid.label(c)} | {w:g} | {st["stable"]}/{st["n"]} | '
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
                body.append(f'| {grid.label(r["controller"])} | {r["sensor"]} | {r["aero"]} | '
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
        f'Controllers (`{grid.defined_in}.CONTROLLERS`): '
        + '; '.join(f'`{c}` = {grid.label(c)}'
                    + (f', overrides `{canonical_json(grid.controllers[c])}`'
                       if grid.controllers.get(c) else ', the defaults')
                    + (f', tuned gains from `presets/'
                       f'{", ".join(grid.controller_presets[c])}.yaml`'
                       if c in grid.controller_presets else '')
                    for c in ctrls_all) + '. '
        'The PID, SE(3) and INDI gains are tuned on the paper scenario for the lowest RMSE '
        'under the ESO-MPC\'s force and moment effort (`docs/pid_tuning.md`, '
        '`docs/baseline_tuning.md`); the ESO-MPC flies the paper\'s Table 2 weights and '
        'observer bandwidths in every condition.', '',
        f'Conditions (`{grid.defined_in}.SENSORS`, `AERO`; the presets are in '
        f'`{grid.presets_in}`, each value commented with its source): '
        + '; '.join(f'sensor `{s}` = ' + (' + '.join(f'`{p}.yaml`' for p in grid.sensors[s])
                                           or 'the exact state')
                    for s in _ordered(df.sensor, grid.sensors) if s in grid.sensors) + '; '
        + '; '.join(f'aero `{a}` = ' + (' + '.join(f'`{p}.yaml`' for p in grid.aero[a])
                                         or "the paper's rotor model")
                    for a in _ordered(df.aero, grid.aero) if a in grid.aero) + '.', '',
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
        *_tuned_section(df, grid),
        '## Caveats', '',
        '* As published, the gains of every baseline were tuned without sensor noise and '
        'without drag, and the ESO-MPC keeps the paper\'s observer bandwidths: none of them is '
        'retuned per condition' + ('; the `_tuned` controllers are (above).'
                                   if _tuned_section(df, grid) else
                                   '. `docs/bandwidth_noise.md` shows how much a lower '
                                   'position observer bandwidth recovers for the ESO-MPC '
                                   'under VIO noise.'),
        '* The sensor noise is white at 100 Hz, harsher step to step than a real estimator '
        '(docs/results.md, "Sensor noise, drag and motor lag"); VIO adds a latency on position and '
        'velocity only.',
        '* W20 sets the turbulence intensity only (sigma_w = 0.1 W20); the mean wind is zero, '
        'as in the paper.',
        '',
    ]
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / 'study.md'
    path.write_text('\n'.join(lines))
    return path
