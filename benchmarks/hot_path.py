#!/usr/bin/env python3
"""What each hand-unrolled piece of the hot path saves, as a share of the no-ROS loop.

The paper scenario (40 s, closed-form MPC) runs in this process with the current code and
with one piece at a time swapped for its plain form (the reference versions the tests hold
equal bit for bit), interleaved, ``--rounds`` times; the fastest loop of each is reported
(on a shared machine the rest is other load).  Every variant must give the same record:
checked on the first round.  Not a test; docs/hot_path.md holds a run.

    .venv/bin/python benchmarks/hot_path.py --rounds 7
"""
from __future__ import annotations

import argparse
import contextlib
import time
from typing import Callable, Iterator

import numpy as np

from quad_bringup import loop, scenario
from quad_common.steps import step_count
from quad_control.mpc import LinearMPC
from quad_sim import aerodynamics, plant


@contextlib.contextmanager
def patched(obj: object, name: str, value: object) -> Iterator[None]:
    old = getattr(obj, name)
    setattr(obj, name, value)
    try:
        yield
    finally:
        setattr(obj, name, old)


def _first_move_generic(self: LinearMPC, x, b: float = 1.0) -> float:
    return self.first_move_reference(x, b)


def _rk4_plain() -> contextlib.ExitStack:
    stack = contextlib.ExitStack()
    stack.enter_context(patched(plant, 'rk4_stage', plant.rk4_stage_reference))
    stack.enter_context(patched(plant, 'rk4_sum', plant.rk4_sum_reference))
    return stack


#: variant name -> a context that swaps one piece for its plain form
VARIANTS: dict[str, Callable[[], contextlib.AbstractContextManager]] = {
    'current': contextlib.nullcontext,
    'plain RK4 stages (rk4_stage, rk4_sum)': _rk4_plain,
    'plain rotor loop (rotor_wind_effect)': lambda: patched(
        plant, 'rotor_wind_effect', aerodynamics.rotor_wind_effect_reference),
    'plain first_move (generic loop)': lambda: patched(LinearMPC, 'first_move',
                                                       _first_move_generic),
}




def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--rounds', type=int, default=7)
    ap.add_argument('--duration', type=float, default=40.0)
    args = ap.parse_args()
    params = scenario.load([scenario.scenario_path('paper')], {'duration': args.duration})
    best: dict[str, float] = {}
    reference = None
    for i in range(args.rounds):
        names = list(VARIANTS)
        names = names[i % len(names):] + names[:i % len(names)]   # rotated order
        for name in names:
            with VARIANTS[name]():
                start = time.perf_counter()
                rec = loop.run(params)
                wall = time.perf_counter() - start
            if i == 0:
                rows = {k: v.tobytes() for k, v in rec.data.items()}
                if reference is None:
                    reference = rows
                assert rows == reference, f'{name}: another record'
            best[name] = min(best.get(name, np.inf), wall)
    base = best['current']
    steps = step_count(args.duration, params['plant']['time_step']) + 1
    print('| variant | fastest loop (s) | per step (us) | plain costs (% of the loop) |')
    print('|---|---|---|---|')
    for name, wall in best.items():
        share = '-' if name == 'current' else f'{100.0 * (wall - base) / base:+.1f} %'
        print(f'| {name} | {wall:.4f} | {1e6 * wall / steps:.1f} | {share} |')


if __name__ == '__main__':
    main()
