"""Tests of quad_control.linalg: the BLAS-free gain synthesis.

Each routine is checked against numpy/LAPACK (an independent implementation) within a
rounding tolerance, against exact or analytic results where there are some, and, the reason
the module exists, for giving the same bits whichever OpenBLAS kernel and numpy SIMD level
the process runs with (forced through OPENBLAS_CORETYPE and NPY_DISABLE_CPU_FEATURES).
"""
from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from quad_control import linalg
from quad_control.equations import double_integrator_model, integral_error_model
from quad_control.mpc import LinearMPC

EPS = np.finfo(float).eps
#: kernels any x86-64 CPU of the last decade runs (SSE3, SSE4.2, AVX); the default is the
#: CPU's own (a name OpenBLAS does not know: it says so and runs its own kernel)
KERNELS = ('Prescott', 'Nehalem', 'Sandybridge')
#: numpy's dispatched SIMD levels above its x86-64-v2 baseline (numpy 2.4 names)
NO_SIMD = 'X86_V3 X86_V4 AVX512_ICL AVX512_SPR'


def random_symmetric(rng: np.random.Generator, n: int) -> np.ndarray:
    a = rng.standard_normal((n, n))
    return a + a.T


@pytest.mark.parametrize('shape', [(1, 1, 1), (3, 3, 3), (7, 2, 5), (30, 10, 3), (2, 40, 1)])
def test_matmul_agrees_with_blas_to_rounding(shape):
    """Dot products of length k: within k eps |a| |b| (the standard bound, Higham 3.5)."""
    n, k, m = shape
    rng = np.random.default_rng(sum(shape))
    a, b = rng.standard_normal((n, k)), rng.standard_normal((k, m))
    bound = k * EPS * (np.abs(a) @ np.abs(b))
    assert np.all(np.abs(linalg.matmul(a, b) - a @ b) <= bound)
    assert np.all(np.abs(linalg.matmul(a, b[:, 0]) - a @ b[:, 0]) <= bound[:, 0])


def test_matmul_is_exact_on_small_integers():
    """Products and sums of small integers are exact in binary64: no rounding to hide."""
    rng = np.random.default_rng(3)
    a = rng.integers(-50, 50, (9, 11)).astype(float)
    b = rng.integers(-50, 50, (11, 4)).astype(float)
    assert np.array_equal(linalg.matmul(a, b), a @ b)


def test_matmul_refuses_misaligned_shapes():
    with pytest.raises(ValueError, match='do not align'):
        linalg.matmul(np.ones((2, 3)), np.ones((2, 3)))


def test_solve_agrees_with_lapack_and_refuses_a_singular_matrix():
    rng = np.random.default_rng(4)
    for n in (1, 3, 8, 25):
        a, y = rng.standard_normal((n, n)), rng.standard_normal(n)
        x = linalg.solve(a, y)
        cond = np.linalg.cond(a)
        np.testing.assert_allclose(x, np.linalg.solve(a, y), rtol=0,
                                   atol=100 * n * cond * EPS * np.max(np.abs(x)))
        assert np.max(np.abs(a @ x - y)) <= 100 * n * EPS * np.abs(a).sum() * np.max(np.abs(x))
    with pytest.raises(np.linalg.LinAlgError, match='singular'):
        linalg.solve(np.array([[1.0, 2.0], [2.0, 4.0]]), np.array([1.0, 0.0]))


@pytest.mark.parametrize('n', [1, 2, 3, 4, 7, 10])
def test_round_robin_rounds_cover_every_pair_once_and_are_disjoint(n):
    rounds = linalg.round_robin_pairs(n)
    pairs = [(int(p), int(q)) for ps, qs in rounds for p, q in zip(ps, qs)]
    assert sorted(pairs) == [(p, q) for p in range(n) for q in range(p + 1, n)]
    for ps, qs in rounds:
        assert len({*ps.tolist(), *qs.tolist()}) == 2 * len(ps)
    expected_rounds = 0 if n == 1 else (n - 1 if n % 2 == 0 else n)
    assert len(rounds) == expected_rounds


@pytest.mark.parametrize('n', [1, 2, 5, 20, 60])
def test_symmetric_eigen_decomposes_random_matrices(n):
    """A V = V diag(lam), V^T V = I and LAPACK's eigenvalues, each within a small multiple of
    n eps |A| (a backward-stable method's bound; Jacobi is one: Golub and Van Loan 8.5.4)."""
    a = random_symmetric(np.random.default_rng(n), n)
    lam, v = linalg.symmetric_eigen(a)
    scale = np.linalg.norm(a, 2)
    tol = 10 * n * EPS * scale
    assert np.all(np.diff(lam) >= 0.0)
    assert np.max(np.abs(a @ v - v * lam)) <= tol
    assert np.max(np.abs(v.T @ v - np.eye(n))) <= 10 * n * EPS
    assert np.max(np.abs(lam - np.linalg.eigvalsh(a))) <= tol


def test_symmetric_eigen_gives_the_analytic_spectrum_of_the_second_difference():
    """tridiag(-1, 2, -1) of size n has the eigenvalues 2 - 2 cos(k pi / (n + 1))."""
    n = 24
    a = 2.0 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    lam, _ = linalg.symmetric_eigen(a)
    exact = np.array([2.0 - 2.0 * math.cos(k * math.pi / (n + 1)) for k in range(1, n + 1)])
    assert np.max(np.abs(lam - exact)) <= 20 * n * EPS


def test_symmetric_eigen_converges_in_few_sweeps(monkeypatch):
    """The quadratic convergence the sweep limit relies on: 15 sweeps are enough for the
    paper's MPCs (horizons 10) and for a random 60 x 60 matrix."""
    monkeypatch.setattr(linalg, 'MAX_SWEEPS', 15)
    linalg.symmetric_eigen(random_symmetric(np.random.default_rng(9), 60))
    a, b = integral_error_model(0.01)
    LinearMPC(a, b, (25.0, 1.0, 2.0), [0.05], 10, 10)
    a, b = double_integrator_model(0.01)
    LinearMPC(a, b, (10.0, 0.5), [1e-3], 10, 10)
    monkeypatch.setattr(linalg, 'MAX_SWEEPS', 1)
    with pytest.raises(np.linalg.LinAlgError, match='no convergence'):
        linalg.symmetric_eigen(random_symmetric(np.random.default_rng(9), 20))


def test_symmetric_eigen_refuses_an_asymmetric_matrix():
    with pytest.raises(ValueError, match='not symmetric'):
        linalg.symmetric_eigen(np.array([[1.0, 2.0], [0.0, 1.0]]))


GAINS_SCRIPT = """
import hashlib, struct
from quad_control.equations import double_integrator_model, integral_error_model
from quad_control.eso import LinearESO
from quad_control.mpc import LinearMPC
values = []
a, b = integral_error_model(0.01)
for n2, q, r in ((10, (25.0, 1.0, 2.0), 0.05), (10, (70.0, 8.0, 5.0), 20.0), (40, (1, 2, 3), 7.0)):
    m = LinearMPC(a, b, q, [r], n2, n2 // 2)
    values += [*m.lam, *(v for row in m.rows[0] for v in row)]
    values += list(m.g.ravel()) + list(m.f.ravel())
a, b = double_integrator_model(0.01)
m = LinearMPC(a, b, (10.0, 0.5), [1e-3], 10, 10)
values += [*m.lam, *(v for row in m.rows[0] for v in row)]
for form in ('euler', 'zoh'):
    e = LinearESO(15.0, 0.01, form)
    values += [*e.ad, *e.gu, *e.gy]
print(hashlib.sha256(struct.pack(f'{len(values)}d', *values)).hexdigest())
"""


def gains_hash(**env: str) -> str:
    res = subprocess.run([sys.executable, '-c', GAINS_SCRIPT], env={**os.environ, **env},
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    return res.stdout.strip()


def test_gains_are_the_same_bits_under_every_blas_kernel_and_simd_level():
    """The MPC and observer gains (and G, F) hash the same with the CPU's own OpenBLAS
    kernel, three forced ones, and numpy's SIMD dispatch off.  Before this module the
    seed-1 anchor differed between the Haswell, Sandybridge, Nehalem and Prescott kernels
    (measured on an AMD EPYC), and between an Intel and an AMD machine."""
    reference = gains_hash()
    for kernel in KERNELS:
        assert gains_hash(OPENBLAS_CORETYPE=kernel) == reference, kernel
    assert gains_hash(NPY_DISABLE_CPU_FEATURES=NO_SIMD) == reference
