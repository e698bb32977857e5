#!/usr/bin/env python3
"""A like-for-like comparison: every law tuned the same way per condition, and the fronts of
RMSE against effort (no ROS).

The procedure, the same for the five laws (``eso_mpc``, ``mpc_no_eso``, ``pid``, ``se3``,
``indi``) and each condition (``CONDITIONS``: exact state, mocap and VIO noise on the paper's
aerodynamics, and the exact state with rotor and parasitic drag):

1. Gain space (``SPACES``): a box in log10 coordinates.
   * ``eso_mpc``: the position and attitude observer bandwidths w0 (2-50 rad/s, w0 dt <= 0.5),
     and for each of the three MPCs (altitude, x-y, attitude) a factor on its input weight R
     and a factor on its velocity (rate) state weights, the other state weights and the
     horizons at Table 2's values: 8 coordinates;
   * ``mpc_no_eso``: the same six weight factors, the observers' compensation off;
   * ``pid``, ``se3``, ``indi``: the closed-loop poles of scripts/tune_baselines.py (0.05-30
     rad/s, the x-y poles at most a third of the slowest roll/pitch pole), 8 coordinates.
2. Search, deterministic (a fixed-seed scrambled Sobol sequence, ``numpy`` generators seeded
   from the law and condition): the law's published gains (the incumbent) and ``--samples``
   Sobol points, each flown on the tuning runs; then ``--rounds`` rounds in which, for every
   budget level, ``--per-round`` Gaussian perturbations (sigma 0.3, then 0.1, 0.03 decades) of
   that budget's best feasible point are flown.  Every flown point serves every budget.
3. Tuning runs: the condition on the paper scenario with (W20 m/s, seed) in ``TUNING_CASES``,
   seeds outside the study's 1-20.  A point's RMSE is the mean ``rmse_3d_after_5s`` over
   them; its effort is the largest ratio, over the runs and the two measures
   (``force_effort``, ``moment_effort``), to the paper's ESO-MPC on the same run; it is
   feasible when every run finishes without a saturated rotor (the reference, the paper
   ESO-MPC, need only finish: under VIO noise it saturates now and then).
4. Budgets (``BUDGETS``): 2^(k/3) for k = -6 .. 9, i.e. 0.25x to 8x the paper ESO-MPC's
   effort, 16 levels.  A budget's point is the feasible point of lowest RMSE with effort at
   most the budget.
5. Evaluation: every chosen point, and the law as published, flies the study's seeds 1-20 at
   W20 = ``EVAL_W20`` m/s in its condition; the effort of a run is relative to the paper
   ESO-MPC on the same seed.  A law's front is the non-dominated set of its points in (mean
   effort, mean RMSE); the RMSE's 95 % interval is a percentile bootstrap over the seeds.

Outputs of ``run``: ``results/pareto.parquet`` (one row per law, condition, budget and seed,
with the gains), ``results/pareto_presets/<law>_<condition>_<budget>.yaml`` (one params file
per point: the condition's presets and the gains, so ``launch.py --no-ros --params FILE
--seed S --set w20=10`` re-flies the row), and for the budget 1x (equal effort) the presets
``src/quad_bringup/config/presets/controller_<law>_<condition>.yaml`` that quad-sweep's
``<law>_tuned`` controllers fly; where a law has no rotor-safe gain set within 1x, its preset is
its point at the smallest budget above (the file's first line names it; docs/pareto.md lists
them).  ``report`` writes docs/pareto.md and
docs/figures/pareto.png from the table::

    nice -n 10 .venv/bin/python scripts/pareto.py run --jobs 2
    .venv/bin/python scripts/pareto.py report
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
import tune_baselines as tb  # noqa: E402  (the baselines' gain spaces, from their poles)

from quad_bringup.flyer import Flight, Flyer, add_engine_argument  # noqa: E402

TABLE = ROOT / 'results' / 'pareto.parquet'
POINT_PRESETS = ROOT / 'results' / 'pareto_presets'
PRESETS = ROOT / 'src' / 'quad_bringup' / 'config' / 'presets'
DOC = ROOT / 'docs' / 'pareto.md'
FIGURE = ROOT / 'docs' / 'figures' / 'pareto.png'

LAWS = ('eso_mpc', 'mpc_no_eso', 'pid', 'se3', 'indi')
#: condition -> (sensor condition, aerodynamics condition) of quad_bringup.study_grid.
CONDITIONS: dict[str, tuple[str, str]] = {
    'none': ('none', 'paper'), 'mocap': ('mocap', 'paper'), 'vio': ('vio', 'paper'),
    'drag': ('none', 'drag'),
}
TUNING_CASES = tb.TUNING_CASES
BUDGETS = tuple(2.0 ** (k / 3.0) for k in range(-6, 10))
EQUAL_EFFORT = 1.0
STUDY_SEEDS = tuple(range(1, 21))
EVAL_W20 = 10.0
SIGMAS = (0.3, 0.1, 0.03)
#: significant digits of every gain flown (the presets hold exactly these values)
DIGITS = 6
SOBOL_SEED = 20190
EFFORTS = ('force_effort', 'moment_effort')


# --------------------------------------------------------------------------------------------
# Gain spaces
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Space:
    """A law's gains as a point of a box in log10 coordinates."""

    law: str
    names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    #: log10 coordinates -> parameter overrides (law selection included)
    overrides_of: Callable[[np.ndarray], dict[str, Any]]
    #: the published gains as coordinates
    incumbent: Callable[[], np.ndarray]
    describe: str

    def clip(self, x: np.ndarray) -> np.ndarray:
        return np.minimum(np.maximum(np.asarray(x, dtype=float), self.lower), self.upper)

    def inside(self, x: Sequence[float]) -> bool:
        return all(lo - 1e-12 <= v <= hi + 1e-12 for v, lo, hi in zip(x, self.lower, self.upper))


def _sig(v: float) -> float:
    return float(f'{float(v):.{DIGITS}g}')


def _paper() -> dict[str, Any]:
    from quad_bringup import scenario
    return scenario.flat(scenario.load([scenario.scenario_path('paper')]))


def _weights(x: Sequence[float], p: Mapping[str, Any]) -> dict[str, Any]:
    """Six factors (10^x): R and the velocity weights of the altitude, x-y, attitude MPCs."""
    rz, vz, rxy, vxy, ratt, vatt = (10.0 ** float(v) for v in x)
    qz = list(p['q_z'])
    qz[1] *= vz
    qxy = list(p['q_xy'])
    qxy[1] *= vxy
    qxy[4] *= vxy
    qatt = list(p['q_attitude'])
    for i in (1, 3, 5):
        qatt[i] *= vatt
    return {'r_z': _sig(p['r_z'] * rz), 'q_z': [_sig(v) for v in qz],
            'r_xy': [_sig(v * rxy) for v in p['r_xy']], 'q_xy': [_sig(v) for v in qxy],
            'r_attitude': [_sig(v * ratt) for v in p['r_attitude']],
            'q_attitude': [_sig(v) for v in qatt]}


WEIGHT_NAMES = ('log10 R_z factor', 'log10 altitude velocity-weight factor', 'log10 R_xy factor',
                'log10 x-y velocity-weight factor', 'log10 R_attitude factor',
                'log10 attitude rate-weight factor')
WEIGHT_BOUNDS = ((-3.0, 3.0), (-2.0, 2.0), (-3.0, 3.0), (-2.0, 2.0), (-3.0, 3.0), (-2.0, 2.0))
W0_BOUNDS = (math.log10(2.0), math.log10(50.0))


def _eso_mpc_space() -> Space:
    p = _paper()

    def overrides(x: np.ndarray) -> dict[str, Any]:
        return {'position_controller': 'eso_mpc', 'attitude_controller': 'eso_mpc',
                'eso_enabled': True, 'position_eso_bandwidth': _sig(10.0 ** x[0]),
                'attitude_eso_bandwidth': _sig(10.0 ** x[1]), **_weights(x[2:], p)}

    def incumbent() -> np.ndarray:
        return np.array([math.log10(p['position_eso_bandwidth']),
                         math.log10(p['attitude_eso_bandwidth']), *[0.0] * 6])
    lo, hi = zip(W0_BOUNDS, W0_BOUNDS, *WEIGHT_BOUNDS)
    return Space('eso_mpc', ('log10 position w0', 'log10 attitude w0', *WEIGHT_NAMES), lo, hi,
                 overrides, incumbent, 'position and attitude observer bandwidths (2-50 rad/s), '
                 'and per MPC (altitude, x-y, attitude) a factor 1e-3..1e3 on R and 1e-2..1e2 '
                 'on the velocity (rate) state weights; horizons and the other state weights '
                 'as Table 2')


def _mpc_no_eso_space() -> Space:
    p = _paper()

    def overrides(x: np.ndarray) -> dict[str, Any]:
        return {'position_controller': 'eso_mpc', 'attitude_controller': 'eso_mpc',
                'eso_enabled': False, **_weights(x, p)}
    lo, hi = zip(*WEIGHT_BOUNDS)
    return Space('mpc_no_eso', WEIGHT_NAMES, lo, hi, overrides, lambda: np.zeros(6),
                 'the ESO-MPC weight factors without the observers\' compensation')


def _pole_space(law: str) -> Space:
    space = tb.SPACES[law]
    flat = _paper()

    def overrides(x: np.ndarray) -> dict[str, Any]:
        gains = space.gains(space.clip(10.0 ** np.asarray(x)), flat)
        return {**tb.baseline(law), **{k: [_sig(v) for v in g] for k, g in gains.items()}}

    def incumbent() -> np.ndarray:
        chosen = json.loads((tb.RESULTS / f'{law}.json').read_text())['chosen']['poles']
        return np.log10(np.array(chosen, dtype=float))
    n = space.size
    names = tuple(f'log10 {g} pole {i + 1}' for g, k in space.groups for i in range(k))
    return Space(law, names, (math.log10(tb.MIN_POLE),) * n, (math.log10(tb.MAX_POLE),) * n,
                 overrides, incumbent, space.describe + ' (scripts/tune_baselines.py)')


def spaces() -> dict[str, Space]:
    return {'eso_mpc': _eso_mpc_space(), 'mpc_no_eso': _mpc_no_eso_space(),
            **{law: _pole_space(law) for law in ('pid', 'se3', 'indi')}}


def published(law: str) -> dict[str, Any]:
    """The law as the study flies it today (the paper's ESO-MPC, the tuned baselines)."""
    from quad_bringup import study_grid, sweep
    return {**sweep.preset_values(study_grid.CONTROLLER_PRESETS.get(law, ())),
            **study_grid.CONTROLLERS[law]}


# --------------------------------------------------------------------------------------------
# Flying points
# --------------------------------------------------------------------------------------------

def condition_values(condition: str) -> dict[str, Any]:
    """The values the condition's presets set (the study grid's sensor and aero presets)."""
    from quad_bringup import study_grid, sweep
    sensor, aero = CONDITIONS[condition]
    return sweep.preset_values((*study_grid.SENSORS[sensor], *study_grid.AERO[aero]))


def case_params(condition: str, overrides: Mapping[str, Any], w20: float, seed: int,
                base: Mapping[str, Any] | None = None) -> dict:
    from quad_bringup import scenario
    values = {**condition_values(condition), **overrides, 'w20': float(w20), 'seed': int(seed),
              **(base or {})}
    return scenario.load([scenario.scenario_path('paper')], values)


def _summary(m: Mapping[str, Any]) -> dict[str, Any]:
    return {k: m.get(k) for k in ('rmse_3d_after_5s', 'max_error_wind', 'saturation_steps',
                                  'force_effort', 'moment_effort', 'max_rotor_speed')}


def run_summary(params: Mapping[str, Any], flight: Flight) -> dict[str, Any]:  # noqa: ARG001
    """A run as the search reads it (``Flyer``'s summary): its failure and six metrics."""
    return {'failure': flight.failure, **_summary(flight.metrics)}


def make_flyer(jobs: int, engine: str) -> Flyer:
    """Flies the cases on ``jobs`` processes (``quad_bringup.flyer``)."""
    return Flyer(jobs, engine, run_summary)


def finished(run: Mapping[str, Any]) -> bool:
    """The run ended normally with finite RMSE and efforts."""
    return run.get('failure') is None and all(
        run.get(k) is not None and math.isfinite(run[k])
        for k in ('rmse_3d_after_5s', *EFFORTS))


def usable(run: Mapping[str, Any]) -> bool:
    return finished(run) and not run.get('saturation_steps')


def effort_ratio(runs: Sequence[Mapping[str, Any]], refs: Sequence[Mapping[str, Any]]) -> float:
    """The largest effort / reference effort over the runs and both measures."""
    return max(r[k] / ref[k] for r, ref in zip(runs, refs) for k in EFFORTS)


@dataclass
class Point:
    x: tuple[float, ...]
    overrides: dict[str, Any]
    runs: list[dict[str, Any]]
    feasible: bool
    rmse: float
    effort: float


def fly_points(space: Space, condition: str, xs: Sequence[np.ndarray], refs, fly: Flyer,
               base: Mapping[str, Any]) -> list[Point]:
    over = [space.overrides_of(space.clip(x)) for x in xs]
    cases = [case_params(condition, o, w20, seed, base) for o in over
             for w20, seed in TUNING_CASES]
    flown = fly(cases)
    k = len(TUNING_CASES)
    out = []
    for i, (x, o) in enumerate(zip(xs, over)):
        runs = flown[i * k:(i + 1) * k]
        ok = all(usable(r) for r in runs)
        out.append(Point(tuple(float(v) for v in space.clip(x)), o, runs, ok,
                         float(np.mean([r['rmse_3d_after_5s'] for r in runs])) if ok else math.inf,
                         effort_ratio(runs, refs) if ok else math.inf))
    return out


def best_within(points: Iterable[Point], budget: float) -> Point | None:
    """The feasible point of lowest RMSE with effort at most ``budget`` (ties: lower effort,
    then the coordinates, so the choice does not depend on the order points were flown)."""
    ok = [p for p in points if p.feasible and p.effort <= budget]
    return min(ok, key=lambda p: (p.rmse, p.effort, p.x)) if ok else None


def tune(law: str, condition: str, fly: Flyer, samples: int, rounds: int, per_round: int,
         base: Mapping[str, Any] | None = None, log=print) -> dict[str, Any]:
    """The search of one law in one condition: its points per budget."""
    from scipy.stats import qmc
    space = spaces()[law]
    base = dict(base or {})
    refs = fly([case_params(condition, published('eso_mpc'), w20, seed, base)
                for w20, seed in TUNING_CASES])
    if not all(finished(r) for r in refs):   # the budget's reference may saturate (VIO does)
        raise RuntimeError(f'the paper ESO-MPC fails a tuning run in condition {condition}')
    lo, hi = np.array(space.lower), np.array(space.upper)
    sobol = qmc.Sobol(len(lo), scramble=True, seed=SOBOL_SEED)
    xs = [space.incumbent(), *(lo + (hi - lo) * u for u in sobol.random(samples))]
    points = fly_points(space, condition, xs, refs, fly, base)
    rng = np.random.default_rng([SOBOL_SEED, LAWS.index(law), list(CONDITIONS).index(condition)])
    for r in range(rounds):
        sigma = SIGMAS[min(r, len(SIGMAS) - 1)]
        new = []
        for b in BUDGETS:
            best = best_within(points, b)
            if best is not None:
                new += [np.array(best.x) + sigma * rng.standard_normal(len(lo))
                        for _ in range(per_round)]
        points += fly_points(space, condition, new, refs, fly, base)
        log(f'{law} / {condition}: round {r + 1}, {len(points)} points flown')
    chosen = {b: best_within(points, b) for b in BUDGETS}
    return {'space': space, 'points': points, 'chosen': chosen, 'refs': refs,
            'incumbent': points[0]}


# --------------------------------------------------------------------------------------------
# Evaluation on the study's seeds, the table, the presets
# --------------------------------------------------------------------------------------------

def budget_label(b: float | None) -> str:
    return 'published' if b is None else f'{b:.4g}x'


def preset_text(law: str, condition: str, budget: float | None, overrides: Mapping[str, Any],
                command: str, base: Mapping[str, Any] | None = None) -> str:
    """A params file: the condition's presets, the law's gains and the run's ``base``
    settings (``--set``), one ``/**`` section."""
    values = {**condition_values(condition), **overrides, **(base or {})}
    lines = [f"# {law} tuned for condition '{condition}' at effort budget "
             f'{budget_label(budget)} of the paper ESO-MPC (scripts/pareto.py; generated, '
             're-tune rather than edit).',
             f'# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py '
             f'--no-ros --params THIS_FILE --seed S --set w20={EVAL_W20:g}',
             f'# Command line: {command}', '/**:', '  ros__parameters:']
    for k, v in sorted(values.items()):
        lines.append(f'    {k}: {json.dumps(v)}')
    return '\n'.join(lines) + '\n'


def evaluate(results: Mapping[tuple[str, str], Mapping[str, Any]], fly: Flyer, command: str,
             point_dir: Path = POINT_PRESETS, seeds: Sequence[int] = STUDY_SEEDS,
             w20: float = EVAL_W20,
             base: Mapping[str, Any] | None = None):
    """Every chosen point and every published law on the study's seeds: the table's rows."""
    import pandas as pd
    rows: list[dict[str, Any]] = []
    point_dir.mkdir(parents=True, exist_ok=True)
    for (law, condition), res in results.items():
        refs = fly([case_params(condition, published('eso_mpc'), w20, s, base) for s in seeds])
        entries: list[tuple[float | None, dict[str, Any], Point | None]] = [
            (None, published(law), None)]
        entries += [(b, p.overrides, p) for b, p in res['chosen'].items() if p is not None]
        flown = fly([case_params(condition, o, w20, s, base) for _, o, _ in entries
                     for s in seeds])
        for j, (b, over, point) in enumerate(entries):
            label = budget_label(b)
            preset = point_dir / f'{law}_{condition}_{label}.yaml'
            preset.write_text(preset_text(law, condition, b, over, command, base))
            for i, s in enumerate(seeds):
                r = flown[j * len(seeds) + i]
                ref = refs[i]
                ok = finished(r)
                rows.append({
                    'law': law, 'condition': condition, 'budget': b, 'budget_label': label,
                    'seed': s, 'w20': w20, 'status': 'ok' if ok else 'failed',
                    'failure': r.get('failure'),
                    'rmse': r.get('rmse_3d_after_5s'), 'max_error_wind': r.get('max_error_wind'),
                    'force_effort': r.get('force_effort'),
                    'moment_effort': r.get('moment_effort'),
                    'saturation_steps': r.get('saturation_steps'),
                    'effort': effort_ratio([r], [ref]) if ok else None,
                    'tuning_rmse': point.rmse if point else res['incumbent'].rmse,
                    'tuning_effort': point.effort if point else res['incumbent'].effort,
                    'coordinates': json.dumps(list(point.x) if point else
                                              list(res['incumbent'].x)),
                    'gains': json.dumps(over, sort_keys=True),
                    'preset': str(preset.relative_to(ROOT) if preset.is_relative_to(ROOT)
                                  else preset)})
    return pd.DataFrame(rows)


def equal_effort_label(table, law: str, condition: str) -> str | None:
    """The budget whose point a ``<law>_tuned`` controller flies in ``condition``: 1x, or, where
    no rotor-safe gain set was found within 1x, the smallest budget above it that has one."""
    g = table[(table.law == law) & (table.condition == condition) & table.budget.notna()]
    above = sorted(set(g.budget[g.budget >= EQUAL_EFFORT]))
    return budget_label(above[0]) if above else None


def write_equal_effort_presets(table, preset_dir: Path = PRESETS) -> list[Path]:
    """``controller_<law>_<condition>.yaml`` for quad-sweep's ``<law>_tuned``: a copy of the
    point preset of ``equal_effort_label`` (its first line names the budget)."""
    out = []
    for (law, condition), _ in table.groupby(['law', 'condition']):
        label = equal_effort_label(table, law, condition)
        if label is None:
            continue
        row = table[(table.law == law) & (table.condition == condition)
                    & (table.budget_label == label)].iloc[0]
        src = Path(row.preset) if Path(row.preset).is_absolute() else ROOT / row.preset
        dst = preset_dir / f'controller_{law}_{condition}.yaml'
        dst.write_text(src.read_text())
        out.append(dst)
    return out


def pareto_front(points: Sequence[tuple[float, float]]) -> list[int]:
    """Indices of the non-dominated (effort, rmse) points: no other point is at most as large
    in both and smaller in one."""
    out = []
    for i, (e, r) in enumerate(points):
        if not any((e2 <= e and r2 <= r) and (e2 < e or r2 < r)
                   for j, (e2, r2) in enumerate(points) if j != i):
            out.append(i)
    return out


def run(args: argparse.Namespace) -> int:
    command = ' '.join(['.venv/bin/python', 'scripts/pareto.py', *sys.argv[1:]])
    fly = make_flyer(args.jobs, args.engine)
    base = _parse_set(args.set)
    start = time.perf_counter()
    try:
        results = {}
        for condition in args.conditions:
            for law in args.laws:
                results[(law, condition)] = tune(law, condition, fly, args.samples, args.rounds,
                                                 args.per_round, base)
        table = evaluate(results, fly, command, args.point_presets,
                         seeds=tuple(range(1, args.seeds + 1)), base=base)
    finally:
        fly.close()
    table['wall_time'] = time.perf_counter() - start
    table['runs'] = fly.runs
    args.out.parent.mkdir(parents=True, exist_ok=True)
    table.to_parquet(args.out, index=False)
    if not base:             # a trial with --set writes no presets for the sweep
        write_equal_effort_presets(table)
    print(f'{fly.runs} runs in {time.perf_counter() - start:.0f} s -> {args.out}')
    return 0


# --------------------------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------------------------

LABELS = {'eso_mpc': 'ESO-MPC', 'mpc_no_eso': 'MPC without ESO', 'pid': 'cascaded PID',
          'se3': 'geometric SE(3)', 'indi': 'INDI'}
CONDITION_LABELS = {'none': 'exact state', 'mocap': 'mocap noise', 'vio': 'VIO noise + latency',
                    'drag': 'exact state, rotor + parasitic drag'}


def points_of(table) -> Any:
    """Per (law, condition, budget label): mean effort and RMSE over the seeds, the RMSE's
    bootstrap interval, the seeds that failed, and whether the point is on the law's front
    (published points are shown, not part of the front)."""
    import pandas as pd

    from quad_analysis.study import bootstrap_ci
    rows = []
    for (law, cond, label), g in table.groupby(['law', 'condition', 'budget_label'], sort=False):
        ok = g[g.status == 'ok']
        lo, hi = bootstrap_ci(ok.rmse.to_numpy(float))
        rows.append({'law': law, 'condition': cond, 'budget_label': label,
                     'budget': g.budget.iloc[0], 'n': len(g),
                     'failed': int((g.status != 'ok').sum()),
                     'saturated': int((g.saturation_steps.fillna(0) > 0).sum()),
                     'effort': float(ok.effort.mean()) if len(ok) else math.nan,
                     'rmse': float(ok.rmse.mean()) if len(ok) else math.nan,
                     'rmse_lo': lo, 'rmse_hi': hi,
                     'tuning_effort': float(g.tuning_effort.iloc[0])})
    pts = pd.DataFrame(rows)
    pts['front'] = False
    for (law, cond), g in pts[pts.budget_label != 'published'].groupby(['law', 'condition']):
        g = g[g.failed == 0]
        idx = pareto_front(list(zip(g.effort, g.rmse)))
        pts.loc[g.index[idx], 'front'] = True
    return pts


def paired_wins(table, condition: str, label: str, law: str, reference: str
                ) -> tuple[float, float, float, int]:
    """Win rate of ``law`` against ``reference`` at one budget, paired by seed: (rate, lo,
    hi, pairs); a failed run loses against one that finished."""
    from quad_analysis.study import bootstrap_ci, pair_score
    sub = table[(table.condition == condition) & (table.budget_label == label)]
    a = sub[sub.law == law].set_index('seed')
    b = sub[sub.law == reference].set_index('seed')
    seeds = sorted(set(a.index) & set(b.index))
    scores = [pair_score(a.rmse[s], a.status[s] == 'ok', b.rmse[s], b.status[s] == 'ok')
              for s in seeds]
    if not scores:
        return math.nan, math.nan, math.nan, 0
    lo, hi = bootstrap_ci(scores)
    return float(np.mean(scores)), lo, hi, len(scores)


def figure(pts, path: Path = FIGURE) -> Path:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter
    conds = [c for c in CONDITIONS if c in set(pts.condition)]
    fig, axes = plt.subplots(1, len(conds), figsize=(4.2 * len(conds), 4.0), squeeze=False)
    colours = dict(zip(LAWS, ('tab:blue', 'tab:gray', 'tab:orange', 'tab:green', 'tab:red')))
    for ax, cond in zip(axes[0], conds):
        for law in LAWS:
            g = pts[(pts.condition == cond) & (pts.law == law)]
            front = g[g.front].sort_values('effort')
            if len(front):
                ax.errorbar(front.effort, front.rmse,
                            yerr=[front.rmse - front.rmse_lo, front.rmse_hi - front.rmse],
                            color=colours[law], marker='o', ms=3, lw=1.2, capsize=2,
                            label=LABELS[law])
            pub = g[g.budget_label == 'published']
            if len(pub):
                ax.plot(pub.effort, pub.rmse, marker='*', ms=10, ls='none',
                        color=colours[law], markeredgecolor='k')
        ax.set_xscale('log')
        ax.set_yscale('log')
        ax.xaxis.set_minor_formatter(NullFormatter())   # decade labels only (no overlap)
        ax.set_title(CONDITION_LABELS.get(cond, cond), fontsize=9)
        ax.set_xlabel('effort / paper ESO-MPC (max of force, moment)')
        ax.grid(True, which='both', alpha=0.3)
    axes[0][0].set_ylabel('RMSE over [5, 40] s (m), mean of seeds')
    axes[0][0].legend(fontsize=7)
    fig.suptitle('Pareto fronts (lines, 95 % bootstrap intervals); stars: as published',
                 fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def report(table_path: Path = TABLE, out: Path = DOC, fig_path: Path = FIGURE) -> Path:
    import pandas as pd
    table = pd.read_parquet(table_path)
    pts = points_of(table)
    figure(pts, fig_path)
    conds = [c for c in CONDITIONS if c in set(table.condition)]
    laws = [law for law in LAWS if law in set(table.law)]
    eq = budget_label(EQUAL_EFFORT)
    lines = ['# Every controller tuned the same way: equal-effort comparison and Pareto fronts',
             '',
             f'Generated by `.venv/bin/python scripts/pareto.py report` from `{table_path.name}` '
             f'({len(table)} evaluation runs; the whole `run` flew {int(table.runs.iloc[0])} '
             f'runs in {table.wall_time.iloc[0]:.0f} s). Method: the docstring of '
             '`scripts/pareto.py`, in short: one search for every law (its published gains, '
             'Sobol points of its gain space, then perturbations of each budget\'s best), on '
             f'tuning runs {", ".join(f"(W20 {w:g}, seed {s})" for w, s in TUNING_CASES)}; '
             'each budget\'s point is the lowest tuning RMSE with effort (the larger of the '
             'force and moment effort ratios to the paper ESO-MPC on the same runs) at most '
             f'the budget and no saturated rotor; then every point flies seeds '
             f'{int(table.seed.min())}-{int(table.seed.max())} at W20 = '
             f'{table.w20.iloc[0]:g} m/s.', '',
             f'![Pareto fronts]({Path("figures") / fig_path.name})', '']
    lines += ['## At equal effort (budget 1x)', '',
              'Mean RMSE over the seeds [95 % bootstrap interval] and mean effort, as published '
              'and tuned at budget 1x; win rate = paired by seed against the tuned ESO-MPC '
              '(1 = the law always has the lower RMSE).', '']
    head = '| law | ' + ' | '.join(CONDITION_LABELS[c] for c in conds) + ' |'
    lines += [head, '|---|' + '---|' * len(conds)]
    for law in laws:
        cells = []
        for cond in conds:
            mine = pts[(pts.law == law) & (pts.condition == cond)]
            pub = mine[mine.budget_label == 'published']
            tun = mine[mine.budget_label == eq]
            cell = ''
            if len(pub):
                r = pub.iloc[0]
                cell += f'published {r.rmse:.4f} (effort {r.effort:.2f})'
            if len(tun):
                r = tun.iloc[0]
                cell += (f'<br>tuned {r.rmse:.4f} [{r.rmse_lo:.4f}, {r.rmse_hi:.4f}] '
                         f'(effort {r.effort:.2f})')
                if law != 'eso_mpc':
                    w, lo, hi, n = paired_wins(table, cond, eq, law, 'eso_mpc')
                    cell += f'<br>win rate {w:.2f} [{lo:.2f}, {hi:.2f}]'
            cells.append(cell or '-')
        lines.append(f'| {LABELS[law]} | ' + ' | '.join(cells) + ' |')
    fallback = [(law, cond, equal_effort_label(table, law, cond)) for law in laws
                for cond in conds if equal_effort_label(table, law, cond) not in (eq,)]
    if fallback:
        lines += ['', 'No rotor-safe gain set within 1x was found for: '
                  + '; '.join(f'{LABELS[law]} under {CONDITION_LABELS[cond]} '
                              + (f'(its `{law}_tuned` preset is its {label} point)' if label
                                 else '(no point at or above 1x either)')
                              for law, cond, label in fallback) + '.']
    lines += ['', '## The winner at each budget', '',
              'The law with the lowest mean RMSE at each budget level (its point: the lowest '
              'tuning RMSE within the budget), per condition.', '',
              '| budget | ' + ' | '.join(CONDITION_LABELS[c] for c in conds) + ' |',
              '|---|' + '---|' * len(conds)]
    for b in BUDGETS:
        label = budget_label(b)
        cells = []
        for cond in conds:
            g = pts[(pts.condition == cond) & (pts.budget_label == label) & (pts.failed == 0)]
            if not len(g):
                cells.append('-')
                continue
            best = g.loc[g.rmse.idxmin()]
            cells.append(f'{LABELS[best.law]} {best.rmse:.4f}')
        lines.append(f'| {label} | ' + ' | '.join(cells) + ' |')
    lines += ['', '## Every point', '',
              'Saturated = evaluation runs in which a rotor saturated at least once (no tuned '
              'point saturates on its tuning runs; the published gains may).', '',
              '| law | condition | budget | tuning effort | effort | RMSE [95 % CI] | failed | '
              'saturated | on the front |', '|---|---|---|---:|---:|---|---:|---:|---|']
    for r in pts.itertuples():
        lines.append(f'| {LABELS[r.law]} | {r.condition} | {r.budget_label} | '
                     f'{r.tuning_effort:.3f} | {r.effort:.3f} | {r.rmse:.4f} [{r.rmse_lo:.4f}, '
                     f'{r.rmse_hi:.4f}] | {r.failed}/{r.n} | {r.saturated}/{r.n} | '
                     f'{"yes" if r.front else ""} |')
    out.write_text('\n'.join(lines) + '\n')
    return out


def _parse_set(items: Sequence[str]) -> dict[str, Any]:
    import yaml
    out = {}
    for item in items:
        k, sep, v = item.partition('=')
        if not sep:
            raise SystemExit(f'pareto: --set expects KEY=VALUE, got {item!r}')
        out[k.strip()] = yaml.safe_load(v)
    return out


def _csv(text: str) -> list[str]:
    return [t.strip() for t in text.split(',') if t.strip()]


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    sub = ap.add_subparsers(dest='command', required=True)
    r = sub.add_parser('run', help='tune, evaluate, write the table and the presets')
    r.add_argument('--laws', type=_csv, default=list(LAWS))
    r.add_argument('--conditions', type=_csv, default=list(CONDITIONS))
    r.add_argument('--samples', type=int, default=256, help='Sobol points (default 256)')
    r.add_argument('--rounds', type=int, default=3, help='refinement rounds (default 3)')
    r.add_argument('--per-round', type=int, default=8,
                   help='perturbations per budget and round (default 8)')
    r.add_argument('--seeds', type=int, default=len(STUDY_SEEDS),
                   help='evaluation seeds 1..N (default the study\'s 20)')
    r.add_argument('--jobs', type=int, default=2)
    add_engine_argument(r)
    r.add_argument('--out', type=Path, default=TABLE)
    r.add_argument('--point-presets', type=Path, default=POINT_PRESETS,
                   help='folder of the per-point params files')
    r.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                   help='a setting of every run, e.g. a shorter duration for a trial (the '
                        'budget-1x presets are then not written into config/presets)')
    sub.add_parser('presets', help="rewrite the <law>_tuned presets from the table")
    rp = sub.add_parser('report', help='docs/pareto.md and docs/figures/pareto.png')
    rp.add_argument('--table', type=Path, default=TABLE)
    rp.add_argument('--out', type=Path, default=DOC)
    rp.add_argument('--figure', type=Path, default=FIGURE)
    args = ap.parse_args(argv)
    if args.command == 'report':
        print(f'wrote {report(args.table, args.out, args.figure)}')
        return 0
    if args.command == 'presets':
        import pandas as pd
        for path in write_equal_effort_presets(pd.read_parquet(TABLE)):
            print(f'wrote {path.relative_to(ROOT)}')
        return 0
    for law in args.laws:
        if law not in LAWS:
            print(f'pareto: unknown law {law!r} (known: {", ".join(LAWS)})', file=sys.stderr)
            return 2
    for c in args.conditions:
        if c not in CONDITIONS:
            print(f'pareto: unknown condition {c!r} (known: {", ".join(CONDITIONS)})',
                  file=sys.stderr)
            return 2
    return run(args)


if __name__ == '__main__':
    sys.exit(main())
