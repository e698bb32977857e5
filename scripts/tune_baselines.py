#!/usr/bin/env python3
"""Tune a registered baseline law (pid, se3, indi) under the ESO-MPC's effort budget; no ROS.

The successor of scripts/tune_pid.py (removed), generic over the registered laws: a law is
tuned through its *gain space* (``SPACES``), a map from closed-loop poles to the law's gain
parameters, and everything else (runs, budget, search, outputs) is shared.  The baseline flies
the law in both loops with ``eso_enabled: false`` (no observer compensation).

Method (deterministic, so a re-run gives the same gains bit for bit):

1. Pole placement.  Each law makes each axis a chain of integrators with a polynomial
   feedback, so real poles ``-p1, -p2 (, -p3)`` give its gains through the elementary
   symmetric polynomials (``e1 = sum p``, ``e2 = sum p_i p_j``, ``e3 = p1 p2 p3``):
   * ``pid`` (cascaded PID on the double integrators, as scripts/tune_pid.py):
     position ``kp, kd, ki = e2, e1, e3`` per z and x-y; attitude PD ``kp, kd = e2, e1``.
   * ``se3`` (Lee, Leok, McClamroch 2010, with the integral term): the position loop of an
     axis is ``m s^3 + k_v s^2 + k_x s + k_i``, so ``k_x, k_v, k_i = m e2, m e1, m e3``; the
     attitude loop of an axis ``I s^2 + k_W s + k_R``, so ``k_R, k_W = I e2, I e1`` with the
     axis's inertia (roll, pitch and yaw share the two poles).
   * ``indi`` (Tal and Karaman 2021 outer, Smeur, Chu, de Croon 2016 inner loop): the
     inversion leaves ``s^2 + K_d s + K_p`` per position axis and ``s^2 + K_rate s + K_att``
     per attitude axis, so ``K_p, K_d = e2, e1`` (z, and x-y), ``K_att, K_rate = e2, e1``
     (roll and pitch, and yaw).  The filters keep their defaults (they set the noise
     rejection, which the noise-free tuning runs cannot weigh).
2. A coarse grid over a few pole patterns per law (``GainSpace.grid``).
3. Nelder-Mead (scipy) over the logarithms of the poles from the best feasible grid point,
   restarted once.  Bounds: poles in [0.05, 30] rad/s (``p dt <= 0.3`` at dt = 0.01 s) and
   the x-y poles at most a third of the slowest roll/pitch pole (time-scale separation of the
   cascade; the z loop commands the thrust directly and is not bound by it).

Objective: the mean ``rmse_3d_after_5s`` over three runs of the paper scenario: no wind
(W20 = 0) and W20 = 5 m/s with wind seeds 101 and 102 (not among the study's seeds 1-20).

Budget: the simulation has no noise and no actuator dynamics, so higher gains always track
better.  On each tuning run the law's ``force_effort`` (sum |U1 R e3 - m g e3|^2 dt, the budget
of scripts/tune_pid.py) and ``moment_effort`` (sum |U2| + |U3| + |U4| dt, tests/flights.py)
must not exceed the ESO-MPC's on the same run (``quad_analysis.metrics.budget_efforts``).  A run
that fails or saturates a rotor makes the gain set infeasible (cost 20 m); one over budget costs
10 m plus the relative excess, so that the simplex is pushed back.

Engines (``--engine``): ``batch`` (the default) flies every list of runs long enough for a
batch on each process (the grid: 600 runs, 300 a process) with the batched engine
(``quad_batch``, through ``quad_bringup.flyer``), and the simplex's evaluations (3 runs
each, sequential) one by one, where the scalar loop is faster; ``scalar`` flies every run
through the no-ROS loop.  Both give the same floats, so the same gains.

Outputs of ``run --law LAW``: ``results/tuning/LAW.json`` (every number of the report) and the
params preset ``src/quad_bringup/config/presets/controller_LAW.yaml`` (the law selection, its
tuned gains, and this command line in a comment); then ``docs/baseline_tuning.md`` is rewritten
from every ``results/tuning/*.json`` (``report`` does only that, and rewrites each preset from
its JSON)::

    nice -n 10 .venv/bin/python scripts/tune_baselines.py run --law se3 --jobs 2
    .venv/bin/python scripts/tune_baselines.py report
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from quad_bringup.flyer import Flight, Flyer, add_engine_argument

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / 'results' / 'tuning'
PRESETS = ROOT / 'src' / 'quad_bringup' / 'config' / 'presets'
DOC = ROOT / 'docs' / 'baseline_tuning.md'
#: (W20, seed) of the tuning runs; seeds outside the study's 1-20.
TUNING_CASES = ((0.0, 101), (5.0, 101), (5.0, 102))
MIN_POLE, MAX_POLE = 0.05, 30.0
SEPARATION = 3.0
PENALTY = 10.0
#: Budget multiples for the "RMSE against budget" table (from the grid).
BUDGET_STEPS = (1.0, 1.5, 2.0, 3.0, 5.0, 10.0, math.inf)
EFFORTS = ('force_effort', 'moment_effort')

Poles = tuple[float, ...]


def e1(p: Sequence[float]) -> float:
    return float(sum(p))


def e2(p: Sequence[float]) -> float:
    return float(sum(p[i] * p[j] for i in range(len(p)) for j in range(i + 1, len(p))))


def e3(p: Sequence[float]) -> float:
    return float(p[0] * p[1] * p[2])


@dataclass(frozen=True)
class GainSpace:
    """How a law's gains follow from its poles.

    ``groups``: (name, size) of the pole groups in the pole vector, in order; ``xy`` and
    ``attitude`` (the slowest roll/pitch pole) define the cascade separation.
    ``gains(poles, p)``: the law's gain parameters (name -> list) from the poles and the
    flat scenario parameters (mass, inertia).  ``grid``: the coarse grid's pole vectors.
    """

    law: str
    groups: tuple[tuple[str, int], ...]
    gains: Callable[[Sequence[float], Mapping[str, Any]], dict[str, list[float]]]
    grid: tuple[Poles, ...]
    describe: str
    params: tuple[str, ...] = field(default=())

    def slices(self) -> dict[str, slice]:
        out, i = {}, 0
        for name, size in self.groups:
            out[name] = slice(i, i + size)
            i += size
        return out

    @property
    def size(self) -> int:
        return sum(n for _, n in self.groups)

    def clip(self, poles: Sequence[float]) -> Poles:
        """Poles clipped to the bounds and sorted per group; x-y at most attitude / 3."""
        p = [min(max(float(x), MIN_POLE), MAX_POLE) for x in poles]
        sl = self.slices()
        att = sorted(p[sl['attitude']])
        for name, s in sl.items():
            p[s] = sorted(p[s])
        p[sl['xy']] = sorted(min(x, att[0] / SEPARATION) for x in p[sl['xy']])
        return tuple(p)

    def by_group(self, poles: Sequence[float]) -> list[list]:
        """[[group, [poles]], ...] in the order of ``groups``."""
        return [[name, [float(x) for x in poles[s]]] for name, s in self.slices().items()]


def _pid_gains(p: Sequence[float], _flat) -> dict[str, list[float]]:
    z, xy, att = p[0:3], p[3:6], p[6:8]
    return {'pid_gains_z': [e2(z), e1(z), e3(z)], 'pid_gains_xy': [e2(xy), e1(xy), e3(xy)],
            'pid_gains_attitude': [e2(att), e1(att), 0.0]}


def _se3_gains(p: Sequence[float], flat) -> dict[str, list[float]]:
    z, xy, att = p[0:3], p[3:6], p[6:8]
    m = float(flat['mass'])
    inertia = [float(flat[k]) for k in ('inertia_xx', 'inertia_yy', 'inertia_zz')]
    return {'se3_kx': [m * e2(xy), m * e2(xy), m * e2(z)],
            'se3_kv': [m * e1(xy), m * e1(xy), m * e1(z)],
            'se3_ki': [m * e3(xy), m * e3(xy), m * e3(z)],
            'se3_kr': [i * e2(att) for i in inertia],
            'se3_kw': [i * e1(att) for i in inertia]}


def _indi_gains(p: Sequence[float], _flat) -> dict[str, list[float]]:
    z, xy, att, yaw = p[0:2], p[2:4], p[4:6], p[6:8]
    return {'indi_kp_pos': [e2(xy), e2(xy), e2(z)], 'indi_kd_pos': [e1(xy), e1(xy), e1(z)],
            'indi_k_att': [e2(att), e2(att), e2(yaw)],
            'indi_k_rate': [e1(att), e1(att), e1(yaw)]}


#: z poles (fast, slow, slow) for a third-order loop, (fast, slow) for a second-order one.
GRID_Z_FAST = (0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 25.0)
GRID_Z_SLOW = (0.25, 0.5, 1.0, 2.0)
GRID_XY = (0.5, 1.0, 2.5, 5.0)
GRID_ATT = (15.0, 30.0)


def _third_order_grid() -> tuple[Poles, ...]:
    return tuple((f, s, s, w, w, w, a, a) for a in GRID_ATT for f in GRID_Z_FAST
                 for s in GRID_Z_SLOW for w in GRID_XY if s <= f and w <= a / SEPARATION)


def _indi_grid() -> tuple[Poles, ...]:
    return tuple((s, f, w, w, a, a, a / 2, a / 2) for a in GRID_ATT for f in GRID_Z_FAST
                 for s in GRID_Z_SLOW for w in GRID_XY if s <= f and w <= a / SEPARATION)


SPACES: dict[str, GainSpace] = {
    'pid': GainSpace(
        'pid', (('z', 3), ('xy', 3), ('attitude', 2)), _pid_gains, _third_order_grid(),
        'position PID per axis `s^3 + kd s^2 + kp s + ki` (z; x and y equal), attitude PD '
        '`s^2 + kd s + kp` on the feedback-linearised angles (the three angles equal)',
        ('pid_gains_z', 'pid_gains_xy', 'pid_gains_attitude')),
    'se3': GainSpace(
        'se3', (('z', 3), ('xy', 3), ('attitude', 2)), _se3_gains, _third_order_grid(),
        'position `m s^3 + k_v s^2 + k_x s + k_i` per axis (z; x and y equal), attitude '
        '`I s^2 + k_W s + k_R` per body axis (the three axes share the poles, scaled by '
        'their inertia); `se3_integral_limit` keeps its default',
        ('se3_kx', 'se3_kv', 'se3_ki', 'se3_kr', 'se3_kw')),
    'indi': GainSpace(
        'indi', (('z', 2), ('xy', 2), ('attitude', 2), ('yaw', 2)), _indi_gains, _indi_grid(),
        'outer `s^2 + K_d s + K_p` per position axis (z; x and y equal), inner '
        '`s^2 + K_rate s + K_att` per angle (roll and pitch equal; yaw its own); the grid '
        'puts the yaw poles at half the roll/pitch ones; filters at their defaults',
        ('indi_kp_pos', 'indi_kd_pos', 'indi_k_att', 'indi_k_rate')),
}


def baseline(law: str) -> dict[str, Any]:
    return {'position_controller': law, 'attitude_controller': law, 'eso_enabled': False}


#: A run's summary with every number missing (a run that failed or raised).
EMPTY = {'rmse': None, 'max_error_wind': None, 'saturation': None, 'max_tilt': None,
         'max_rotor_speed': None, 'min_rotor_speed': None, **{k: None for k in EFFORTS}}


def run_params(job) -> dict[str, Any]:
    """The paper scenario's parameters of a tuning run ``(law, gain_set, w20, seed)``;
    ``law`` None = the ESO-MPC defaults.  Raises if the parameters are refused."""
    from quad_bringup import scenario

    law, gain_set, w20, seed = job
    overrides: dict[str, Any] = {'w20': w20, 'seed': seed}
    if law is not None:
        overrides.update(baseline(law), **{k: list(v) for k, v in gain_set})
    return scenario.load([scenario.scenario_path('paper')], overrides)


def run_summary(params: Mapping[str, Any], flight: Flight) -> dict[str, Any]:
    """A tuning run's summary (the ``Flyer``'s, in the worker): the metrics the search
    and the report read, and the budget efforts over the whole run and its first second
    (from the record)."""
    from quad_analysis.metrics import budget_efforts
    from quad_bringup import scenario

    if flight.failure is not None:
        return {**EMPTY, 'failure': flight.failure}
    m, flat = flight.metrics, scenario.flat(params)
    assert flight.record is not None
    return {'failure': None, 'rmse': m['rmse_3d_after_5s'],
            'max_error_wind': m['max_error_wind'], 'saturation': m['saturation_steps'],
            'max_tilt': m['max_tilt'], 'max_rotor_speed': m['max_rotor_speed'],
            'min_rotor_speed': m['min_rotor_speed'], **{k: m[k] for k in EFFORTS},
            **{f'{k}_1s': v
               for k, v in budget_efforts(flight.record, flat, until=1.0).items()}}


def make_flyer(jobs: int, engine: str) -> Flyer:
    """The tuning runs' flyer: ``jobs`` processes, records kept for ``run_summary``."""
    return Flyer(jobs, engine, run_summary, record=True, chunksize=3)


def usable(r) -> bool:
    return (r['failure'] is None and r['rmse'] is not None and math.isfinite(r['rmse'])
            and not r['saturation'])


def excess(runs, budgets) -> float:
    """Sum over runs and effort measures of the relative excess over the budget."""
    return sum(max(0.0, r[k] / b[k] - 1.0) for r, b in zip(runs, budgets) for k in EFFORTS)


def budget_ratio(runs, budgets) -> float:
    """The largest effort / budget over the runs and both measures."""
    return max(r[k] / b[k] for r, b in zip(runs, budgets) for k in EFFORTS)


def binding(runs, budgets) -> list:
    """[measure, W20, seed] of the largest effort / budget."""
    return max(([k, w20, seed, r[k] / b[k]] for (w20, seed), r, b
                in zip(TUNING_CASES, runs, budgets) for k in EFFORTS), key=lambda t: t[3])[:3]


def cost(runs, budgets=None) -> float:
    """Mean RMSE; failure or saturation 2 PENALTY; over budget PENALTY + relative excess."""
    if not all(usable(r) for r in runs):
        return PENALTY * 2.0
    if budgets is not None:
        x = excess(runs, budgets)
        if x > 0.0:
            return PENALTY + x
    return float(np.mean([r['rmse'] for r in runs]))


class Evaluator:
    """Evaluates gain sets on the tuning cases with a cache; each call flies every new run
    at once (``fly``: a ``Flyer``, batched when the list is long enough, e.g. the grid)."""

    def __init__(self, fly: Flyer, law: str | None) -> None:
        self.fly, self.law = fly, law
        self.cache: dict = {}
        self.runs = 0

    @staticmethod
    def key(g):
        return None if g is None else tuple((k, tuple(v)) for k, v in sorted(g.items()))

    def many(self, gain_sets: list, law: str | None = '') -> list[list[dict]]:
        law = self.law if law == '' else law
        keys = [(law, self.key(g)) for g in gain_sets]
        new = [k for k in dict.fromkeys(keys) if k not in self.cache]
        todo = [(lw, k, w20, seed) for lw, k in new for w20, seed in TUNING_CASES]
        results: dict = {}
        params, flown = [], []
        for job in todo:
            try:
                params.append(run_params(job))
                flown.append(job)
            except Exception as exc:  # noqa: BLE001 - a refused gain set is a failure
                results[job] = {**EMPTY, 'failure': f'{type(exc).__name__}: {exc}'}
        results.update(zip(flown, self.fly(params)))
        self.runs += len(todo)
        for lw, k in new:
            self.cache[(lw, k)] = [results[(lw, k, w20, seed)] for w20, seed in TUNING_CASES]
        return [self.cache[k] for k in keys]


def rounded(g: Mapping[str, Sequence[float]], digits: int = 6) -> dict[str, list[float]]:
    return {k: [float(f'{x:.{digits}g}') for x in v] for k, v in g.items()}


def paper_flat() -> dict[str, Any]:
    from quad_bringup import scenario
    return scenario.flat(scenario.load([scenario.scenario_path('paper')]))


def current_gains(space: GainSpace) -> dict[str, list[float]]:
    """The law's gain parameters as the scenario resolves them (its defaults)."""
    flat = paper_flat()
    return {k: [float(x) for x in flat[k]] for k in space.params}


def tune(law: str, jobs: int, maxfev: int, engine: str = 'batch') -> dict[str, Any]:
    """Run the search for one law (``engine``: 'batch' or 'scalar', the same floats);
    returns the JSON-able result."""
    space = SPACES[law]
    flat = paper_flat()

    def gains_of(poles):
        return space.gains(space.clip(poles), flat)

    start = time.perf_counter()
    with make_flyer(jobs, engine) as fly:
        ev = Evaluator(fly, law)
        reference = ev.many([None], law=None)[0]
        budgets = [{k: r[k] for k in EFFORTS} for r in reference]
        grid = list(space.grid)
        grid_runs = ev.many([gains_of(g) for g in grid])
        ranked = sorted(((cost(r, budgets), g, r) for g, r in zip(grid, grid_runs)),
                        key=lambda t: (t[0], t[1]))
        ranked_free = sorted(((cost(r), g, r) for g, r in zip(grid, grid_runs)),
                             key=lambda t: (t[0], t[1]))
        best_cost, best_grid, _ = ranked[0]
        grid_wall = time.perf_counter() - start

        import scipy.optimize

        def objective(logp):
            return cost(ev.many([gains_of(np.exp(logp))])[0], budgets)

        n = space.size
        x = np.log(np.array(best_grid))
        nfev, messages = 0, []
        for _ in range(2):
            simplex = np.array([x] + [x + 0.3 * np.eye(n)[i] for i in range(n)])
            res = scipy.optimize.minimize(objective, x, method='Nelder-Mead',
                                          options={'initial_simplex': simplex, 'xatol': 0.005,
                                                   'fatol': 1e-6, 'maxfev': maxfev})
            nfev += res.nfev
            messages.append(res.message.rstrip('.'))
            x = np.log(np.array(space.clip(np.exp(res.x))))
        poles = space.clip(np.exp(x))
        if objective(x) > best_cost:  # keep the grid point if the simplex did not improve
            poles = space.clip(best_grid)
        chosen = rounded(space.gains(poles, flat))
        chosen_runs = ev.many([chosen])[0]
        if cost(chosen_runs, budgets) >= PENALTY:   # rounding crossed the budget
            chosen = space.gains(poles, flat)
            chosen_runs = ev.many([chosen])[0]
        untuned = current_gains(space)
        untuned_runs = ev.many([untuned])[0]
    wall = time.perf_counter() - start

    ladder = []
    feasible = [(budget_ratio(r, budgets), cost(r), g) for _, g, r in ranked_free
                if cost(r) < PENALTY]
    for k in BUDGET_STEPS:
        within = [(c, g, b) for b, c, g in feasible if b <= k]
        if within:
            c, g, b = min(within, key=lambda t: (t[0], t[1]))
            ladder.append({'budget': None if math.isinf(k) else k, 'poles': list(g),
                           'ratio': b, 'rmse': c})
    free_cost, free_grid, free_runs = ranked_free[0]
    return {
        'law': law, 'describe': space.describe, 'groups': [list(g) for g in space.groups],
        'tuning_cases': [list(c) for c in TUNING_CASES],
        'bounds': [MIN_POLE, MAX_POLE], 'separation': SEPARATION,
        'grid_size': len(grid), 'grid_infeasible': sum(1 for c, _, _ in ranked if c >= PENALTY),
        'grid_failed': sum(1 for c, _, _ in ranked_free if c >= PENALTY),
        'best_grid': {'poles': list(best_grid), 'cost': best_cost},
        'nelder_mead': {'evaluations': nfev, 'messages': messages, 'maxfev': maxfev},
        'chosen': {'poles': list(poles), 'by_group': space.by_group(poles), 'gains': chosen,
                   'cost': cost(chosen_runs, budgets), 'runs': chosen_runs,
                   'budget_ratio': budget_ratio(chosen_runs, budgets),
                   'binding': binding(chosen_runs, budgets)},
        'reference': {'runs': reference, 'cost': cost(reference)},
        'budgets': budgets,
        'untuned': {'gains': untuned, 'runs': untuned_runs, 'cost': cost(untuned_runs),
                    'cost_with_budget': cost(untuned_runs, budgets),
                    'budget_ratio': budget_ratio(untuned_runs, budgets)
                    if all(usable(r) for r in untuned_runs) else None},
        'free_best': {'poles': list(free_grid), 'gains': space.gains(free_grid, flat),
                      'cost': free_cost, 'runs': free_runs,
                      'budget_ratio': budget_ratio(free_runs, budgets)
                      if all(usable(r) for r in free_runs) else None},
        'ladder': ladder,
        'runs': ev.runs, 'wall_time': wall, 'jobs': jobs,
        'grid_wall_time': grid_wall,
    }


def _yaml_list(v: Sequence[float]) -> str:
    return '[' + ', '.join(repr(float(x)) for x in v) + ']'


def preset_text(result: Mapping[str, Any], command: str) -> str:
    law = result['law']
    poles = _pole_text(result)
    lines = [
        f"# Tuned gains of the '{law}' baseline (both loops '{law}', no observer compensation),",
        '# as quad-sweep flies it (quad_bringup.study_grid.CONTROLLER_PRESETS).  Generated;',
        '# re-tune rather than edit.  Tuning command line (deterministic; run under nice -n 10',
        '# here):',
        f'#   {command}',
        '# Method and result: docs/baseline_tuning.md.  Lowest mean RMSE over [5, 40] s on the',
        '# paper scenario, (W20 m/s, wind seed) = '
        + ', '.join(f'({w:g}, {s})' for w, s in TUNING_CASES) + ", with each run's",
        "# force and moment effort at most the ESO-MPC's on the same run; closed-loop poles",
        f'# (rad/s): {poles}.',
        '# Use after a scenario: --params-file paper.yaml',
        f'#   --params-file presets/controller_{law}.yaml',
        '/**:',
        '  ros__parameters:',
        f'    position_controller: {law}',
        f'    attitude_controller: {law}',
        '    eso_enabled: false',
    ]
    for k, v in result['chosen']['gains'].items():
        lines.append(f'    {k}: {_yaml_list(v)}')
    return '\n'.join(lines) + '\n'


# --------------------------------------------------------------------------------------------
# The report (docs/baseline_tuning.md), from the JSON files
# --------------------------------------------------------------------------------------------

def _pole_text(result: Mapping[str, Any]) -> str:
    """The chosen poles per group, in the gain space's order."""
    out, i = [], 0
    poles = result['chosen']['poles']
    for name, size in result['groups']:
        out.append(f'{name} {", ".join(f"{p:.4g}" for p in poles[i:i + size])}')
        i += size
    return '; '.join(out)


def _g(v: Sequence[float]) -> str:
    return '[' + ', '.join(f'{x:.6g}' for x in v) + ']'


def _run_rows(name: str, runs, budgets) -> list[str]:
    out = []
    for (w20, seed), r, b in zip(TUNING_CASES, runs, budgets):
        if r['failure'] is not None:
            out.append(f'| {name} | {w20:g} | {seed} | failed: {r["failure"]} | | | | | | |')
            continue
        force = 100 * r['force_effort'] / b['force_effort']
        out.append(f'| {name} | {w20:g} | {seed} | {r["rmse"]:.4f} | {r["max_error_wind"]:.4f} '
                   f'| {r["force_effort"]:.3f} ({force:.0f} %) | {r["moment_effort"]:.5f} '
                   f'({100 * r["moment_effort"] / b["moment_effort"]:.0f} %) | '
                   f'{r["max_tilt"]:.4f} | {r["min_rotor_speed"]:.0f}-{r["max_rotor_speed"]:.0f} '
                   f'| {r["saturation"]} |')
    return out


def _first_second(results) -> str:
    """What share of each effort the first second (the start below the reference)
    takes on the calm tuning run, for the ESO-MPC and each tuned law."""
    def share(r):
        return tuple(100 * r[f'{k}_1s'] / r[k] for k in EFFORTS)
    rows = [('the ESO-MPC', results[0]['reference']['runs'][0])]
    rows += [(f'`{r["law"]}` tuned', r['chosen']['runs'][0]) for r in results]
    if not all(f'{EFFORTS[0]}_1s' in run for _, run in rows):
        return ''
    w20, seed = results[0]['tuning_cases'][0]
    return (f' On the W20 = {w20:g} m/s run, the first second (the start below the '
            'reference) takes ' + '; '.join(f'{name} {f:.0f} % of the force and {m:.0f} % of '
                                             'the moment effort'
                                             for name, (f, m) in ((n, share(r)) for n, r in rows))
            + '.')


def _budget_label(k: float | None) -> str:
    return 'none' if k is None else f'{k:g}x'


def _mean_rmse(runs) -> float:
    ok = [r['rmse'] for r in runs if r['rmse'] is not None]
    return float(np.mean(ok)) if len(ok) == len(runs) else math.nan


def report(out: Path = DOC) -> Path:
    results = [json.loads(p.read_text()) for p in sorted(RESULTS.glob('*.json'))]
    order = {k: i for i, k in enumerate(SPACES)}
    results.sort(key=lambda r: order.get(r['law'], len(order)))
    if not results:
        raise SystemExit(f'no tuning results in {RESULTS}')
    budgets = results[0]['budgets']
    ref = results[0]['reference']['runs']
    lines = [
        '# Baseline tuning: PID, SE(3) and INDI under the ESO-MPC\'s effort budget',
        '',
        'Generated by `scripts/tune_baselines.py report` from `results/tuning/*.json`, which '
        '`scripts/tune_baselines.py run --law LAW` writes together with the params preset '
        '`src/quad_bringup/config/presets/controller_LAW.yaml` (the law selection, the tuned '
        'gains and the command line). The method is in the script\'s docstring; in short:',
        '',
        '* **Baseline**: the law in both loops, `eso_enabled: false` (no observer '
        'compensation).',
        '* **Gains from poles**: each law makes each axis a chain of integrators, so real '
        'closed-loop poles give its gains (elementary symmetric polynomials of the poles, '
        'scaled by the mass or the inertia where the law is written in forces and moments). '
        'Every candidate is a nominally stable, non-oscillating loop.',
        '* **Search**: a coarse grid of pole patterns, then Nelder-Mead on the logarithms of '
        f'the poles from the best feasible grid point, restarted once. Poles in '
        f'[{results[0]["bounds"][0]:g}, {results[0]["bounds"][1]:g}] rad/s, x-y poles at most '
        f'1/{results[0]["separation"]:g} of the slowest roll/pitch pole. The gains are rounded '
        'to 6 significant digits and re-evaluated.',
        f'* **Objective**: the mean `rmse_3d_after_5s` over {len(results[0]["tuning_cases"])} '
        'runs of the paper scenario, (W20 in m/s, wind seed) = '
        + ', '.join(f'({w:g}, {s})' for w, s in results[0]['tuning_cases'])
        + ' (seeds outside the study\'s, so the study evaluates every baseline out of sample).',
        '* **Budget**: on each tuning run, `force_effort` = sum |U1 R e3 - m g e3|^2 dt (the '
        'net rotor force besides hovering; the former `scripts/tune_pid.py`\'s budget) and '
        '`moment_effort` = sum |U2| + |U3| + |U4| dt must not exceed the ESO-MPC\'s on the same '
        'run (`quad_analysis.metrics.budget_efforts`; ESO-MPC: force '
        + ', '.join(f'{b["force_effort"]:.3f}' for b in budgets) + ' N^2 s, moment '
        + ', '.join(f'{b["moment_effort"]:.5f}' for b in budgets) + ' N m s on the three '
        'runs). A run that fails or saturates a rotor makes the gain set infeasible. Without '
        'noise or actuator dynamics higher gains always track better, so without the budget '
        'every search ends on its bounds (see "Without the budget").' + _first_second(results),
        '',
        f'The ESO-MPC\'s mean RMSE on the tuning runs is {_mean_rmse(ref):.4f} m.',
        '',
        '## Summary',
        '',
        '| law | mean RMSE, tuned (m) | effort used (largest ratio) | mean RMSE, defaults (m) '
        '| defaults\' effort (largest ratio) | runs | wall (s) |',
        '|---|---:|---:|---:|---:|---:|---:|',
    ]
    for r in results:
        u = r['untuned']
        lines.append(f'| `{r["law"]}` | {r["chosen"]["cost"]:.4f} | '
                     f'{r["chosen"]["budget_ratio"]:.2f}x | {_mean_rmse(u["runs"]):.4f} | '
                     + (f'{u["budget_ratio"]:.2f}x' if u['budget_ratio'] is not None else 'failed')
                     + f' | {r["runs"]} | {r["wall_time"]:.0f} |')
    lines += ['', '"Defaults" are the parameter defaults of the law when it was tuned. The '
              '`pid` defaults are the gains of the former `scripts/tune_pid.py` (force budget '
              'only, `docs/pid_tuning.md`); the `se3` and `indi` defaults are hand-set starting '
              'values, and the tuned gains live in the presets.', '']
    head = ('| controller | W20 (m/s) | seed | rmse_3d_after_5s (m) | max_error_wind (m) | '
            'force effort (N^2 s, of budget) | moment effort (N m s, of budget) | max tilt (rad) '
            '| rotor speeds (rad/s) | saturated steps |')
    sep = '|---|---:|---:|---:|---:|---:|---:|---:|---|---:|'
    for r in results:
        law = r['law']
        ch, u, fb = r['chosen'], r['untuned'], r['free_best']
        groups = [g for g, _ in r['groups']]
        pole_text = _pole_text(r)
        bind = ch.get('binding')
        bind_text = (f' The binding constraint is the {bind[0].replace("_", " ")} of the '
                     f'W20 = {bind[1]:g} m/s run (seed {bind[2]}).' if bind else '')
        lines += [
            f'## `{law}`', '',
            f'Gain space: {r["describe"]}.', '',
            f'* Grid: {r["grid_size"]} points, {r["grid_infeasible"]} infeasible under the '
            f'budget; best feasible: poles ({", ".join(groups)}) '
            f'{_g(r["best_grid"]["poles"])} rad/s, mean RMSE {r["best_grid"]["cost"]:.4f} m.',
            f'* Nelder-Mead: {r["nelder_mead"]["evaluations"]} evaluations '
            f'({"; ".join(r["nelder_mead"]["messages"])}).',
            f'* **Chosen**: poles {pole_text} rad/s; mean RMSE {ch["cost"]:.4f} m at '
            f'{ch["budget_ratio"]:.2f}x the budget (largest ratio over the runs and the two '
            f'measures).{bind_text} {r["runs"]} runs, {r["wall_time"]:.0f} s wall on '
            f'{r["jobs"]} processes'
            + (f' (`--engine {r["engine"]}`)' if 'engine' in r else '')
            + (f', of which the reference and the grid {r["grid_wall_time"]:.0f} s'
               if 'grid_wall_time' in r else '') + '.',
            '',
            f'Preset `src/quad_bringup/config/presets/controller_{law}.yaml`:',
            '',
            '| parameter | tuned | default when tuned |',
            '|---|---|---|',
            *(f'| `{k}` | `{_g(v)}` | `{_g(u["gains"][k])}` |' for k, v in ch['gains'].items()),
            '',
            head, sep,
            *_run_rows('ESO-MPC (defaults)', r['reference']['runs'], r['budgets']),
            *_run_rows(f'{law}, tuned', ch['runs'], r['budgets']),
            *_run_rows(f'{law}, defaults', u['runs'], r['budgets']),
            *_run_rows(f'{law}, best grid point without budget', fb['runs'], r['budgets']),
            '',
            '### Without the budget',
            '',
            f'Ranked by the RMSE alone ({r["grid_failed"]} of {r["grid_size"]} grid points fail '
            f'or saturate), the best grid point has poles {_g(fb["poles"])} rad/s, mean RMSE '
            f'{fb["cost"]:.4f} m'
            + (f' at {fb["budget_ratio"]:.1f}x the budget' if fb['budget_ratio'] else '')
            + '. Best grid point within a budget (a multiple of the ESO-MPC\'s efforts, the '
            'largest ratio over the runs and measures):',
            '',
            '| budget | poles (rad/s) | effort used | mean RMSE (m) |',
            '|---|---|---:|---:|',
            *(f'| {_budget_label(s["budget"])} | {_g(s["poles"])} | {s["ratio"]:.2f}x | '
              f'{s["rmse"]:.4f} |' for s in r['ladder']),
            '',
        ]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text('\n'.join(lines))
    return out


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest='command', required=True)
    r = sub.add_parser('run', help='tune one law; write its JSON and preset, then the report')
    r.add_argument('--law', required=True, help=f'one of {", ".join(SPACES)}')
    r.add_argument('--jobs', type=int, default=2, help='worker processes (at most 2 here)')
    add_engine_argument(r, "'batch': the grid (and any evaluation of enough runs) B runs at once "
                             "(quad_batch); 'scalar': every run through the no-ROS loop; the same "
                             'numbers')
    r.add_argument('--maxfev', type=int, default=100,
                   help='Nelder-Mead evaluations per start (two starts)')
    sub.add_parser('report', help='rewrite docs/baseline_tuning.md and the presets from '
                                  'results/tuning/*.json')
    args = ap.parse_args(argv)
    if args.command == 'report':
        for path in sorted(RESULTS.glob('*.json')):
            result = json.loads(path.read_text())
            preset = PRESETS / f'controller_{result["law"]}.yaml'
            preset.write_text(preset_text(result, result['command']))
            print(f'wrote {preset}')
        print(f'wrote {report()}')
        return 0
    from quad_control.laws import ATTITUDE_LAWS, POSITION_LAWS
    if args.law not in SPACES:
        print(f'tune_baselines: no gain space for {args.law!r} (gain spaces: '
              f'{", ".join(SPACES)}; registered laws: {", ".join(POSITION_LAWS.names())}); '
              'add one to SPACES', file=sys.stderr)
        return 2
    if args.law not in POSITION_LAWS or args.law not in ATTITUDE_LAWS:
        print(f'tune_baselines: {args.law!r} is not registered as both a position and an '
              'attitude law', file=sys.stderr)
        return 2
    if args.jobs < 1 or args.maxfev < 1:
        print('tune_baselines: --jobs and --maxfev must be at least 1', file=sys.stderr)
        return 2
    command = ' '.join(['.venv/bin/python', 'scripts/tune_baselines.py',
                        *(argv if argv is not None else sys.argv[1:])])
    result = tune(args.law, args.jobs, args.maxfev, args.engine)
    result['command'] = command
    result['engine'] = args.engine
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f'{args.law}.json').write_text(json.dumps(result, indent=1, sort_keys=True))
    preset = PRESETS / f'controller_{args.law}.yaml'
    preset.write_text(preset_text(result, command))
    print(f'wrote {RESULTS / (args.law + ".json")}, {preset}, {report()}')
    print(json.dumps(result['chosen']['gains']))
    return 0


if __name__ == '__main__':
    sys.exit(main())
