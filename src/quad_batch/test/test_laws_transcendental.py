"""quad_batch.laws.transcendental: the math module's floats on every CPU.

Where numpy's sin, cos, arcsin and arctan2 are the C library's (this machine, when
``NUMPY_IS_MATH``) the laws use them; elsewhere the element-by-element fallback.  Both are
checked here against the math module bit for bit, and a closed-loop replay of the laws that
use them most (se3, eso_mpc's position law) is run with the fallback forced.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import test_laws_eso_mpc
import test_laws_se3
from batch_law_runs import assert_bits, compare, fly_all, replay

from quad_batch.laws import transcendental as tx
from quad_batch.laws.eso_mpc import BatchedEsoMpcPositionLaw
from quad_batch.laws.se3 import BatchedSE3AttitudeLaw, BatchedSE3PositionLaw


def _arguments(rng):
    x = np.concatenate([rng.uniform(-7.0, 7.0, 3000), rng.normal(0.0, 1e-3, 500),
                        [0.0, -0.0, math.pi, -math.pi, 1e-300, -1e-300, 700.0]])
    return x, np.clip(x / 7.0, -1.0, 1.0), rng.permutation(x)


@pytest.mark.parametrize('table', ['numpy', 'elementwise'])
def test_functions_are_the_math_module_s(table):
    """Each function the laws use (numpy's where it agreed at import) is math's."""
    funcs = tx.NUMPY_FUNCTIONS if table == 'numpy' else tx.ELEMENTWISE
    x, u, y = _arguments(np.random.default_rng(3))
    for name, args in (('sin', (x,)), ('cos', (x,)), ('tan', (x,)), ('arcsin', (u,)),
                       ('arctan2', (x, y)), ('exp', (x,))):
        if table == 'numpy' and not tx.AGREES[name]:
            continue
        want = np.array([tx.MATH_FUNCTIONS[name](*a) for a in zip(*(v.tolist() for v in args))])
        assert_bits(funcs[name](*args), want, name)


def test_elementwise_shapes_out_and_domain_errors():
    f = tx.ELEMENTWISE
    a = np.arange(6.0).reshape(2, 3)
    out = np.empty((2, 3))
    assert f['sin'](a, out=out) is out
    assert_bits(out, np.array([[math.sin(v) for v in row] for row in a.tolist()]))
    assert_bits(f['arctan2'](a, np.array([1.0, -1.0, 0.5])),
                np.array([[math.atan2(v, w) for v, w in zip(row, (1.0, -1.0, 0.5))]
                          for row in a.tolist()]))
    assert np.isnan(f['sin'](np.array([np.inf, np.nan]))).all()       # math.sin(inf) raises
    assert np.isnan(f['arcsin'](np.array([2.0]))).all()


def test_laws_bit_exact_with_the_fallback(monkeypatch):
    for name, fn in tx.ELEMENTWISE.items():
        monkeypatch.setattr(tx, name, fn)
    se3 = [r for r in fly_all(test_laws_se3.CASES)]
    rep = replay([r for r in se3 if r.position_params['position_controller'] == 'se3'],
                 'position')
    compare(BatchedSE3PositionLaw(rep.params), rep)
    rep = replay([r for r in se3 if r.attitude_params['attitude_controller'] == 'se3'],
                 'attitude')
    compare(BatchedSE3AttitudeLaw(rep.params), rep)
    eso = fly_all(test_laws_eso_mpc.CASES)
    rep = replay([r for r in eso if r.position_params['position_controller'] == 'eso_mpc'],
                 'position')
    compare(BatchedEsoMpcPositionLaw(rep.params), rep)
