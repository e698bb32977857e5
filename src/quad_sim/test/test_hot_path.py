"""The hand-unrolled pieces of the plant's hot path that the benchmark keeps
(docs/hot_path.md) give bit for bit what their plain forms give: the RK4 stage and sum
written out per state, the rotor wind effect written out per rotor.  Random inputs with
signed zeros, tiny and huge values mixed in; compared as bytes."""
from __future__ import annotations

import struct

import numpy as np
import pytest

from quad_sim.aerodynamics import rotor_wind_effect, rotor_wind_effect_reference
from quad_sim.plant import rk4_stage, rk4_stage_reference, rk4_sum, rk4_sum_reference

SPECIAL = (0.0, -0.0, 1e-300, -1e-300, 1e300, -2.5, 3.0)


def _floats(rng: np.random.Generator, n: int, scale: float = 10.0) -> tuple[float, ...]:
    return tuple(float(rng.choice(SPECIAL)) if rng.random() < 0.2 else
                 float(rng.normal(scale=scale)) for _ in range(n))


def _bits(values) -> bytes:
    return struct.pack(f'{len(values)}d', *values)


def test_the_written_out_rk4_stage_and_sum_are_the_plain_loops_bit_for_bit():
    rng = np.random.default_rng(3)
    for _ in range(3000):
        s, k1, k2, k3, k4 = (_floats(rng, 13) for _ in range(5))
        c = float(rng.choice((0.005, 0.01, 0.01 / 6.0, -0.0, float(rng.normal()))))
        assert _bits(rk4_stage(s, k1, c)) == _bits(rk4_stage_reference(s, k1, c))
        assert _bits(rk4_sum(s, k1, k2, k3, k4, c)) == _bits(
            rk4_sum_reference(s, k1, k2, k3, k4, c))


@pytest.mark.parametrize('seed', range(3))
def test_the_written_out_rotor_wind_effect_is_the_rotor_loop_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    for _ in range(3000):
        air, rates = _floats(rng, 3), _floats(rng, 3, 3.0)
        thrusts = tuple(abs(v) if rng.random() < 0.8 else v for v in _floats(rng, 4, 2.0))
        w_sq = tuple(abs(v) for v in _floats(rng, 4, 5e4))
        args = (2.0 * 1.225 * 0.01, 1e-6, 7.5e-7, 0.225, air, rates, thrusts, w_sq)
        got, want = rotor_wind_effect(*args), rotor_wind_effect_reference(*args)
        assert _bits(got) == _bits(want), args
