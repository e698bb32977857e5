"""Feasibility probe: the numba kernel of benchmarks/numba_plant.py against quad_batch's
numpy ``BatchPlant.step`` (and, for a few cases, the scalar ``quad_sim.plant.Plant``).

Subcommands (each prints JSON lines; keep one running at a time on the shared machine):

* ``exact``   identical inputs to BatchPlant and the kernel over a whole run (40 s, 4001
  steps, B = 1024 by default), varied per-case constants, closed-loop hover commands with
  deterministic pseudo-random perturbations and saturating spikes, a varying wind; the full
  state, rotor speeds, wrench and rotor rows compared bit for bit (the sign of zero
  included; any two NaNs count as equal) at every step; four cases also against the scalar
  plant.  ``--poison`` feeds NaN / inf / -0.0 inputs to a few columns.
* ``speed``   us per case-step, BatchPlant.step against the kernel, interleaved, medians.
* ``parts``   the kernel's fixed cost per call and the numpy plant's ``odometry`` and
  ``check`` (the rest of the plant's cost per engine step).
* ``eso``     a lighter second kernel, the ESO bank update, against ``BatchESOBank.update``
  (bit for bit over a run, then the speed): a data point for the observers.
* ``compile`` first-call time in a fresh process, with an empty numba cache and again with
  the cache the first process wrote (``cache=True``).
* ``checks``  FMA instructions in the kernel's machine code, the LLVM flags, and numba's
  exp / sqrt / copysign against ``math``'s; ``np.exp`` against ``math.exp``.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

#: the plant conditions probed: study presets (quad_bringup.study_grid.AERO) and extras
CONDITIONS = {
    'paper': ((), {}),
    'drag': (('drag',), {}),
    'motor': (('motor',), {}),
    'drag_motor': (('drag', 'motor'), {}),
    'slew': ((), {'motor_time_constant': 0.02, 'motor_slew_limit': 3000.0}),
    'no_rotor_aero': ((), {'gyroscopic_enabled': False, 'rotor_aero_enabled': False,
                           'drag_coefficients': [0.1, 0.1, 0.2]}),
    # every other case with drag: BatchPlant's np.where path (per-case drag terms)
    'mixed_drag': (('drag',), {}),
}


def plant_params(condition: str, b: int, seed: int = 7) -> list[dict]:
    """B plant parameter dicts of ``condition`` with varied per-case constants."""
    from quad_bringup import scenario
    from quad_bringup.sweep import preset_values
    presets, extra = CONDITIONS[condition]
    base = scenario.load([scenario.scenario_path('paper')],
                         {**preset_values(presets), **extra})['plant']
    rng = np.random.default_rng(seed)
    out = []
    for i in range(b):
        p = dict(base)

        def vary(key, rel):
            p[key] = float(base[key]) * float(1.0 + rel * rng.uniform(-1.0, 1.0))
        for key, rel in (('mass', 0.1), ('arm_length', 0.05), ('inertia_xx', 0.1),
                         ('inertia_yy', 0.1), ('inertia_zz', 0.1), ('rotor_inertia', 0.2),
                         ('thrust_coefficient', 0.05), ('torque_coefficient', 0.05),
                         ('wind_torque_coefficient', 0.2), ('air_density', 0.05),
                         ('rotor_area', 0.05), ('max_rotor_speed', 0.05)):
            vary(key, rel)
        if base['rotor_drag_coefficient']:
            vary('rotor_drag_coefficient', 0.2)
            p['parasitic_drag_coefficients'] = tuple(
                float(c) * float(1.0 + 0.2 * rng.uniform(-1, 1))
                for c in base['parasitic_drag_coefficients'])
        if any(base['drag_coefficients']):
            p['drag_coefficients'] = tuple(float(c) * float(1.0 + 0.2 * rng.uniform(-1, 1))
                                           for c in base['drag_coefficients'])
        if base['motor_time_constant']:
            vary('motor_time_constant', 0.2)
        if condition == 'mixed_drag' and i % 2:
            p['rotor_drag_coefficient'] = 0.0 if i % 4 == 1 else p['rotor_drag_coefficient']
            p['parasitic_drag_coefficients'] = ((0.0, 0.0, 0.0) if i % 4 == 1 else
                                                p['parasitic_drag_coefficients'])
        if condition == 'mixed_drag' and i % 4 == 3:
            p['rotor_drag_coefficient'] = 0.0      # parasitic drag only
        p['initial_position'] = tuple(float(x) for x in rng.uniform([-1, -1, 0.5], [1, 1, 2]))
        p['initial_euler'] = tuple(float(x) for x in rng.uniform(-0.2, 0.2, 3))
        out.append(p)
    return out


class Inputs:
    """Closed-loop hover commands (a PD on altitude and on the quaternion's vector part, from
    the reference plant's state) plus deterministic perturbations, rare saturating spikes,
    and a wind: mean per case, gusts, noise.  The same arrays go to both plants."""

    def __init__(self, params: list[dict], seed: int = 11, poison: bool = False) -> None:
        self.poison = poison
        b = len(params)
        self.rng = np.random.default_rng(seed)
        col = lambda k: np.array([float(p[k]) for p in params])  # noqa: E731
        self.m, self.g = col('mass'), col('gravity')
        self.ix, self.iy, self.iz = col('inertia_xx'), col('inertia_yy'), col('inertia_zz')
        self.z_ref = self.rng.uniform(0.8, 2.0, b)
        self.mean = self.rng.uniform(-3.0, 3.0, (3, b)) * np.array([[1.0], [1.0], [0.3]])
        self.freq = self.rng.uniform(0.1, 1.5, (3, b))
        self.phase = self.rng.uniform(0, 2 * np.pi, (3, b))
        self.b = b

    def __call__(self, k: int, dt: float, s: np.ndarray):
        rng, b = self.rng, self.b
        z, vz = s[2], s[5]
        qx, qy, qz, p, q, r = s[7], s[8], s[9], s[10], s[11], s[12]
        u1 = self.m * (self.g + (-4.0 * (z - self.z_ref) - 3.0 * vz))
        u2 = self.ix * (-60.0 * qx - 12.0 * p)
        u3 = self.iy * (-60.0 * qy - 12.0 * q)
        u4 = self.iz * (-8.0 * qz - 4.0 * r)
        noise = rng.standard_normal((4, b))
        u = np.stack([u1 * (1.0 + 0.05 * noise[0]), u2 + 0.02 * noise[1],
                      u3 + 0.02 * noise[2], u4 + 0.005 * noise[3]])
        spike = rng.random(b) < 0.002          # saturate the mixer now and then
        u[0] = np.where(spike, 4.0 * self.m * self.g, u[0])
        low = rng.random(b) < 0.002
        u[0] = np.where(low, -1.0, u[0])
        t = k * dt
        gust = np.sin(self.freq * t + self.phase) * (2.0 if 10.0 <= t < 25.0 else 0.3)
        wind = self.mean + gust + 0.5 * rng.standard_normal((3, b))
        if self.poison and k >= 100:    # non-finite inputs in a few columns (BatchPlant's
            u[:, 3] = np.nan            # semantics: no exception, NaN/inf propagate)
            u[0, 4] = np.inf
            wind[:, 5] = (np.inf, -np.inf, np.nan)
            u[0, 6] = -0.0
            u[1:, 6] = 0.0
        return u, wind


def bit_equal(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Element by element: the same 64 bits (so -0.0 differs from 0.0), or both NaN."""
    return (x.view(np.int64) == y.view(np.int64)) | (np.isnan(x) & np.isnan(y))


def _kernel(args):
    if args.kernel == 'shared':
        import numba_plant_shared
        return numba_plant_shared.step
    return None


def exact(args) -> list[dict]:
    from numba_plant import NumbaPlant

    from quad_batch.plant import BatchPlant, plant_configs
    from quad_sim.plant import Plant
    out = []
    for cond in args.conditions:
        params = plant_params(cond, args.b)
        configs = plant_configs(params)
        bp = BatchPlant(configs)
        nb = NumbaPlant(bp, _kernel(args))
        dt = bp.h
        n = round(args.duration / dt)
        scalar_ids = [0, 1, args.b // 2, args.b - 1]
        scalars = [Plant(configs[i]) for i in scalar_ids]
        inputs = Inputs(params, poison=args.poison)
        b = args.b
        wr_a, ro_a, wr_b, ro_b = (np.empty((6, b)), np.empty((5, b)), np.empty((6, b)),
                                  np.empty((5, b)))
        odo = np.empty((13, b))
        worst = {'state': 0.0, 'rotor_speeds': 0.0, 'wrench': 0.0, 'rotors': 0.0}
        unequal = dict.fromkeys(worst, 0)
        scalar_worst = 0.0
        scalar_unequal = 0
        saturated = 0
        t0 = time.perf_counter()
        with np.errstate(all='ignore'):
            for k in range(n + 1):
                u, wind = inputs(k, dt, bp.state)
                bp.odometry(odo)           # as the engine does (the step reuses its rotation)
                integrate = k < n
                bp.step(tuple(u), wind, wr_a, ro_a, integrate=integrate)
                nb.step(tuple(u), wind, wr_b, ro_b, integrate=integrate)
                saturated += int(ro_a[4].sum())
                for key, x, y in (('state', bp.state, nb.state),
                                  ('rotor_speeds', bp.rotor_speeds, nb.rotor_speeds),
                                  ('wrench', wr_a, wr_b), ('rotors', ro_a, ro_b)):
                    same = bit_equal(x, y)
                    if not same.all():
                        unequal[key] += int(np.sum(~same))
                        worst[key] = max(worst[key], float(np.nanmax(np.abs(x - y))))
                for j, sp in zip(scalar_ids, scalars):
                    ctl, w = tuple(u[:, j].tolist()), tuple(wind[:, j].tolist())
                    rep = sp.step(ctl, w) if integrate else sp.apply(ctl, w)
                    got = np.array([*nb.state[:, j], *nb.rotor_speeds[:, j], *wr_b[:, j],
                                    *ro_b[:, j]])
                    ref = np.array([*sp.state, *sp.rotor_speeds, *rep.wrench_row(),
                                    *rep.rotor_row()])
                    if not bit_equal(got, ref).all():
                        scalar_unequal += int(np.sum(got != ref))
                        scalar_worst = max(scalar_worst, float(np.max(np.abs(got - ref))))
        s = bp.state
        row = {'probe': 'exact', 'kernel': args.kernel, 'condition': cond, 'B': b,
               'poison': args.poison, 'steps': n + 1, 'dt': dt,
               'max_abs_difference': worst, 'unequal_elements': unequal,
               'scalar_cases': scalar_ids, 'scalar_max_abs_difference': scalar_worst,
               'scalar_unequal_elements': scalar_unequal,
               'saturated_case_steps': saturated,
               'final_z_range': [float(s[2].min()), float(s[2].max())],
               'final_speed_max': float(np.sqrt((s[3:6] ** 2).sum(axis=0)).max()),
               'finite': bool(np.isfinite(s).all()),
               'non_finite_cases': int((~np.isfinite(s).all(axis=0)).sum()),
               'wall_s': round(time.perf_counter() - t0, 1)}
        print(json.dumps(row), flush=True)
        out.append(row)
    return out


def speed(args) -> list[dict]:
    from numba_plant import NumbaPlant

    from quad_batch.plant import BatchPlant, plant_configs
    out = []
    block = 200
    for cond in args.conditions:
        for b in args.sizes:
            params = plant_params(cond, b)
            bp = BatchPlant(plant_configs(params))
            nb = NumbaPlant(bp)
            shared = None
            if args.with_shared:
                import numba_plant_shared
                shared = NumbaPlant(bp, numba_plant_shared.step)
            s0, w0 = bp.state.copy(), bp.rotor_speeds.copy()
            inputs = Inputs(params)
            u, wind = inputs(0, bp.h, s0)
            u[0] = inputs.m * inputs.g             # hover, no spikes
            wind = 0.5 * np.tanh(wind)             # a light wind: level for a 2 s block
            control = tuple(u)
            wr, ro = np.empty((6, b)), np.empty((5, b))
            blocks = max(1, round(args.case_steps / (block * b)))
            nb.step(control, wind, wr, ro)         # compiled (or loaded) outside the timing
            if shared is not None:
                shared.step(control, wind, wr, ro)

            def run_numpy():
                total = 0.0
                for _ in range(blocks):
                    bp.state[:] = s0
                    bp.rotor_speeds[:] = w0
                    bp._rotation = None
                    t = time.perf_counter()
                    for _ in range(block):
                        bp.step(control, wind, wr, ro)
                    total += time.perf_counter() - t
                return total

            def run_kernel(p):
                def run():
                    total = 0.0
                    for _ in range(blocks):
                        p.state[:] = s0
                        p.rotor_speeds[:] = w0
                        t = time.perf_counter()
                        for _ in range(block):
                            p.step(control, wind, wr, ro)
                        total += time.perf_counter() - t
                    return total
                return run

            order = [('numpy', run_numpy), ('numba', run_kernel(nb))]
            if shared is not None:
                order.append(('shared', run_kernel(shared)))
            times: dict[str, list[float]] = {name: [] for name, _ in order}
            with np.errstate(all='ignore'):
                for rep in range(args.repeats):
                    for name, fn in (order if rep % 2 == 0 else order[::-1]):
                        times[name].append(fn() / (blocks * block * b) * 1e6)
            final_equal = bool(bit_equal(bp.state, nb.state).all()
                               and (shared is None or bit_equal(bp.state, shared.state).all()))
            med = {k: statistics.median(v) for k, v in times.items()}
            row = {'probe': 'speed', 'condition': cond, 'B': b,
                   'case_steps_per_repeat': blocks * block * b, 'repeats': args.repeats,
                   'numpy_us': round(med['numpy'], 4), 'numba_us': round(med['numba'], 4),
                   'speedup': round(med['numpy'] / med['numba'], 1),
                   'numpy_us_all': [round(x, 4) for x in times['numpy']],
                   'numba_us_all': [round(x, 4) for x in times['numba']],
                   'last_block_states_equal': final_equal,
                   **({'shared_us': round(med['shared'], 4),
                       'shared_us_all': [round(x, 4) for x in times['shared']]}
                      if shared is not None else {}),
                   'load_avg': os.getloadavg()[0]}
            print(json.dumps(row), flush=True)
            out.append(row)
    return out


def parts(args) -> list[dict]:
    """The kernel's fixed cost per call (B = 1: numba's dispatch of 15 arguments) and the
    numpy plant's other per-step parts the engine calls (``odometry``, ``check``), drag."""
    from numba_plant import NumbaPlant

    from quad_batch.plant import BatchPlant, plant_configs
    out = []
    for b in (1, 16, 1024):
        params = plant_params('drag', b)
        bp = BatchPlant(plant_configs(params))
        nb = NumbaPlant(bp)
        inputs = Inputs(params)
        u, wind = inputs(0, bp.h, bp.state)
        u[0] = inputs.m * inputs.g
        wind = 0.5 * np.tanh(wind)
        wr, ro, odo = np.empty((6, b)), np.empty((5, b)), np.empty((13, b))
        ctl = tuple(u)
        nb.step(ctl, wind, wr, ro)
        n = 2000 if b < 1024 else 200
        res: dict[str, list[float]] = {'numba_step': [], 'numpy_step_after_odometry': [],
                                       'numpy_odometry': [], 'numpy_check': []}
        with np.errstate(all='ignore'):
            for _ in range(args.repeats):
                s0, w0 = nb.state.copy(), nb.rotor_speeds.copy()
                t = time.perf_counter()
                for _ in range(n):
                    nb.step(ctl, wind, wr, ro)
                res['numba_step'].append((time.perf_counter() - t) / n * 1e6)
                nb.state[:], nb.rotor_speeds[:] = s0, w0
                bp.state[:], bp.rotor_speeds[:] = s0, w0
                t = time.perf_counter()
                for _ in range(n):
                    bp.odometry(odo)
                res['numpy_odometry'].append((time.perf_counter() - t) / n * 1e6)
                t = time.perf_counter()
                for _ in range(n):
                    bp.check()
                res['numpy_check'].append((time.perf_counter() - t) / n * 1e6)
                total = 0.0
                for _ in range(n):
                    bp.odometry(odo)
                    t = time.perf_counter()
                    bp.step(ctl, wind, wr, ro)
                    total += time.perf_counter() - t
                    bp.state[:], bp.rotor_speeds[:] = s0, w0
                res['numpy_step_after_odometry'].append(total / n * 1e6)
        row = {'probe': 'parts', 'condition': 'drag', 'B': b,
               **{k + '_us_per_call': round(statistics.median(v), 2) for k, v in res.items()},
               **{k + '_us_per_case_step': round(statistics.median(v) / b, 4)
                  for k, v in res.items()},
               'load_avg': os.getloadavg()[0]}
        print(json.dumps(row), flush=True)
        out.append(row)
    return out


def eso(args) -> list[dict]:
    """A second, lighter kernel: the ESO bank update (15 whole-batch (3, B) operations in
    numpy) against ``BatchESOBank.update``, bit for bit over a run, then the speed."""
    from numba_plant import eso_update

    from quad_batch.observers import BatchESOBank
    out = []
    for b in args.sizes:
        rng = np.random.default_rng(3)
        forms = ['euler' if i % 2 else 'zoh' for i in range(b)]
        gravity = np.zeros((3, b))
        gravity[2] = rng.uniform(9.7, 9.9, b)
        bank = BatchESOBank(rng.uniform(5.0, 45.0, b).tolist(), [0.01] * b, forms, gravity)
        start = rng.standard_normal((2, 3, b))
        bank.reset(start[0], start[1])
        E = bank.E.copy()
        steps = round(args.duration / 0.01) + 1
        unequal = 0
        for k in range(steps):
            t = k * 0.01
            y = np.sin(t + start[0]) + 0.01 * rng.standard_normal((3, b))
            bu = gravity + np.cos(2 * t + start[1]) + 0.1 * rng.standard_normal((3, b))
            bank.update(y, bu)
            eso_update(E, bank.ad, bank.gu, bank.gy, bank.gravity, y, bu)
            unequal += int((~bit_equal(bank.E, E)).sum())
        worst = float(np.max(np.abs(bank.E - E)))
        y, bu = np.ascontiguousarray(y), np.ascontiguousarray(bu)
        n = max(20, round(args.case_steps / b))
        times: dict[str, list[float]] = {'numpy': [], 'numba': []}
        for rep in range(args.repeats):
            for name in (('numpy', 'numba') if rep % 2 == 0 else ('numba', 'numpy')):
                t0 = time.perf_counter()
                if name == 'numpy':
                    for _ in range(n):
                        bank.update(y, bu)
                else:
                    for _ in range(n):
                        eso_update(E, bank.ad, bank.gu, bank.gy, bank.gravity, y, bu)
                times[name].append((time.perf_counter() - t0) / (n * b) * 1e6)
        med = {k: statistics.median(v) for k, v in times.items()}
        row = {'probe': 'eso', 'B': b, 'steps_compared': steps, 'unequal_elements': unequal,
               'max_abs_difference': worst, 'numpy_us': round(med['numpy'], 4),
               'numba_us': round(med['numba'], 4),
               'speedup': round(med['numpy'] / med['numba'], 1),
               'load_avg': os.getloadavg()[0]}
        print(json.dumps(row), flush=True)
        out.append(row)
    return out


_FIRST_CALL = r'''
import sys, time, json
t0 = time.perf_counter()
import numba
t1 = time.perf_counter()
sys.path.insert(0, sys.argv[1])
import numpy as np
import numba_plant as m
t2 = time.perf_counter()
b = 8
S = np.zeros((13, b)); S[6] = 1.0; W = np.full((4, b), 238.0)
C = np.ones((b, m.NC)); u = np.ones(b)
wind = np.zeros((3, b)); wr = np.empty((6, b)); ro = np.empty((5, b))
m.step(S, W, u, u, u, u, wind, wr, ro, C, 0.01, False, True, False, True)
t3 = time.perf_counter()
m.step(S, W, u, u, u, u, wind, wr, ro, C, 0.01, True, True, True, True)
t4 = time.perf_counter()
import numba_plant_shared as sh
t5 = time.perf_counter()
sh.step(S, W, u, u, u, u, wind, wr, ro, C, 0.01, False, True, False, True)
t6 = time.perf_counter()
print(json.dumps({'import_numba_s': t1 - t0, 'import_module_s': t2 - t1,
                  'first_call_s': t3 - t2, 'same_signature_other_flags_s': t4 - t3,
                  'shared_import_s': t5 - t4, 'shared_first_call_s': t6 - t5}))
'''


def compile_time(args) -> list[dict]:
    out = []
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, 'NUMBA_CACHE_DIR': cache}
        for label in ('cold (empty cache)', 'cached (second process)', 'cached (third)'):
            t = time.perf_counter()
            res = subprocess.run([sys.executable, '-c', _FIRST_CALL, str(HERE)], env=env,
                                 capture_output=True, text=True, check=True)
            row = {'probe': 'compile', 'run': label, **json.loads(res.stdout),
                   'process_wall_s': time.perf_counter() - t,
                   'cache_files': len(list(Path(cache).rglob('*')))}
            row = {k: (round(v, 3) if isinstance(v, float) else v) for k, v in row.items()}
            print(json.dumps(row), flush=True)
            out.append(row)
    return out


def checks(args) -> list[dict]:
    import re
    # numba does not keep the machine code of a kernel loaded from its cache: compile afresh
    os.environ['NUMBA_CACHE_DIR'] = tempfile.mkdtemp(prefix='numba_probe_checks_')

    import numba
    import numba_plant as m
    from numba import njit
    b = 8
    S = np.zeros((13, b)); S[6] = 1.0                       # noqa: E702
    W = np.full((4, b), 238.0)
    C = np.ones((b, m.NC)); u = np.ones(b)                  # noqa: E702
    wind = np.zeros((3, b)); wr = np.empty((6, b)); ro = np.empty((5, b))  # noqa: E702
    import numba_plant_shared as sh
    out = [{'probe': 'fma', 'cache_dir': os.environ['NUMBA_CACHE_DIR']}]
    for name, kernel in (('fused', m.step), ('shared', sh.step)):
        kernel(S, W, u, u, u, u, wind, wr, ro, C, 0.01, True, True, True, True)
        sig = kernel.signatures[0]
        asm = kernel.inspect_asm(sig)
        llvm = kernel.inspect_llvm(sig)
        fma = re.findall(r'\bv?f(?:n)?m(?:add|sub)\w*', asm)
        flags = sorted(set(re.findall(r'\bf(?:add|sub|mul|div) ((?:fast|contract|reassoc|nnan|'
                                      r'ninf|nsz|arcp|afn)(?: \w+)*) ', llvm)))
        calls = sorted(set(re.findall(r'call \w+ @([\w.]+)\(', llvm))
                       | set(re.findall(r'movabsq\s+\$([A-Za-z_]\w*)', asm)))
        ops = {op: len(re.findall(rf'\b{op}\b', asm))
               for op in ('vmulsd', 'vaddsd', 'vsubsd', 'vdivsd', 'vsqrtsd', 'mulsd', 'addsd',
                          'sqrtsd', 'vmulpd', 'vaddpd')}
        row = {'probe': 'fma', 'kernel': name, 'signature': str(sig)[:80] + '...',
               'cpu': numba.config.CPU_NAME or 'host',
               'fma_instructions': len(fma), 'fma_examples': fma[:5],
               'llvm_fp_fast_math_flags': flags,
               'llvm_fmuladd_intrinsics': llvm.count('llvm.fmuladd') + llvm.count('llvm.fma'),
               'math_calls': [c for c in calls if c.startswith('llvm.') or c in (
                   'exp', 'sqrt', 'copysign', 'pow', 'log')],
               'rhs_calls_not_inlined': len(re.findall(r'call i32 @\w*_rhs', llvm)),
               'scalar_op_counts': ops}
        print(json.dumps(row), flush=True)
        out.append(row)

    @njit
    def nb_exp(x):
        y = np.empty_like(x)
        for i in range(x.size):
            y[i] = math.exp(x[i])
        return y

    @njit
    def nb_sqrt(x):
        y = np.empty_like(x)
        for i in range(x.size):
            y[i] = math.sqrt(x[i])
        return y

    @njit
    def nb_copysign(x, s):
        y = np.empty_like(x)
        for i in range(x.size):
            y[i] = math.copysign(x[i], s[i])
        return y

    rng = np.random.default_rng(0)
    x = np.concatenate([rng.uniform(-10, 10, 200_000), -0.01 / rng.uniform(0.005, 0.1, 50_000),
                        -0.005 / rng.uniform(0.005, 0.1, 50_000)])
    pos = np.abs(x) * 1e3
    ref_exp = np.array([math.exp(v) for v in x.tolist()])
    ref_sqrt = np.array([math.sqrt(v) for v in pos.tolist()])
    sign = rng.standard_normal(x.size)
    ref_cs = np.array([math.copysign(a, s) for a, s in zip(x.tolist(), sign.tolist())])
    row = {'probe': 'libm', 'values': int(x.size),
           'numba_exp_unequal_to_math': int(np.sum(nb_exp(x) != ref_exp)),
           'numpy_exp_unequal_to_math': int(np.sum(np.exp(x) != ref_exp)),
           'numba_sqrt_unequal_to_math': int(np.sum(nb_sqrt(pos) != ref_sqrt)),
           'numba_copysign_unequal_to_math': int(np.sum(nb_copysign(x, sign) != ref_cs)),
           # the external symbol numba's math.exp calls (the process's libm, as CPython's)
           'exp_symbol_called_by_numba': sorted(
               {s for s in re.findall(r'movabsq\s+\$(\w*exp\w*)',
                                      nb_exp.inspect_asm(nb_exp.signatures[0]))
                if not s.startswith('_ZN')}),
           }
    print(json.dumps(row), flush=True)
    out.append(row)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('probe', choices=('exact', 'speed', 'parts', 'eso', 'compile',
                                          'checks'))
    ap.add_argument('--conditions', nargs='+', default=['paper', 'drag'],
                    choices=sorted(CONDITIONS))
    ap.add_argument('--b', type=int, default=1024)
    ap.add_argument('--duration', type=float, default=40.0)
    ap.add_argument('--sizes', type=int, nargs='+', default=[16, 256, 1024, 4096])
    ap.add_argument('--repeats', type=int, default=5)
    ap.add_argument('--case-steps', type=float, default=4e5)
    ap.add_argument('--kernel', choices=('fused', 'shared'), default='fused',
                    help='numba_plant.step (written out) or numba_plant_shared.step (the '
                         'scalar plant functions compiled by numba)')
    ap.add_argument('--with-shared', action='store_true',
                    help='speed: time numba_plant_shared.step as well')
    ap.add_argument('--poison', action='store_true',
                    help='exact: NaN/inf inputs in columns 3-5 from step 100 (scalar cases '
                         'skip them)')
    ap.add_argument('--out', help='append the JSON lines to this file')
    args = ap.parse_args(argv)
    fn = {'exact': exact, 'speed': speed, 'parts': parts, 'eso': eso, 'compile': compile_time,
          'checks': checks}[args.probe]
    rows = fn(args)
    if args.out:
        with open(args.out, 'a') as f:
            for r in rows:
                f.write(json.dumps(r) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
