"""Linear algebra whose results do not depend on the CPU: the controllers' gain synthesis.

numpy's ``@``, ``linalg.solve`` and ``linalg.eigh`` call OpenBLAS/LAPACK, which picks its
kernels for the CPU it runs on (Haswell, SkylakeX, Zen, ...).  The kernels sum in different
orders and some fuse multiply-adds, so the same gains came out different in their last bits
on an Intel (AVX-512) and an AMD machine, and the seed-1 anchor with them (measured: the
Haswell, Sandybridge, Nehalem and Prescott kernels forced through OPENBLAS_CORETYPE on one
machine gave four different anchors).  A reproducible simulation cannot let
the kernel choose its numbers, so the gains are built here from elementwise numpy operations
only, in a fixed order: each element of each result is the same sequence of IEEE-754
operations on every machine.

Sizes are the MPC horizons (10 in the paper, at most 200).  These run once per distinct
controller and process (``quad_control.mpc`` caches the result), never per step: 6.4 ms for
one MPC at the paper's horizons, 1.7 s at 200 (LAPACK: 0.5 ms and 0.17 s).
"""
from __future__ import annotations

import math

import numpy as np

#: Jacobi sweeps before giving up: cyclic Jacobi converges quadratically, in well under 20
#: sweeps for the matrices here (test_linalg counts them on the MPCs' and random ones)
MAX_SWEEPS = 60


def matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` as a sum of outer products taken in index order (no BLAS)."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    if a.ndim not in (1, 2) or b.ndim not in (1, 2):
        raise ValueError(f'matmul: vectors and matrices only, not {a.shape} and {b.shape}')
    a2 = a.reshape(1, -1) if a.ndim == 1 else a
    b2 = b.reshape(-1, 1) if b.ndim == 1 else b
    if a2.shape[1] != b2.shape[0]:
        raise ValueError(f'matmul: shapes {a.shape} and {b.shape} do not align')
    out = np.zeros((a2.shape[0], b2.shape[1]))
    for k in range(a2.shape[1]):
        out += np.multiply.outer(a2[:, k], b2[k, :])
    if a.ndim == 1:
        out = out[0]
    if b.ndim == 1:
        out = out[..., 0]
    return out


def solve(a: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``x`` with ``a x = y`` (square ``a``, vector ``y``): Gaussian elimination with partial
    pivoting (the first row of largest magnitude), then back substitution."""
    m = np.array(a, float)
    x = np.array(y, float).reshape(-1)
    n = m.shape[0]
    if m.shape != (n, n) or x.shape != (n,):
        raise ValueError(f'solve: a {m.shape} and y {np.shape(y)} do not make a square system')
    for col in range(n):
        pivot = col + int(np.argmax(np.abs(m[col:, col])))
        if m[pivot, col] == 0.0:
            raise np.linalg.LinAlgError('solve: singular matrix')
        if pivot != col:
            m[[col, pivot]] = m[[pivot, col]]
            x[[col, pivot]] = x[[pivot, col]]
        for row in range(col + 1, n):
            factor = m[row, col] / m[col, col]
            m[row, col:] = m[row, col:] - factor * m[col, col:]
            x[row] = x[row] - factor * x[col]
    out = np.zeros(n)
    for row in range(n - 1, -1, -1):
        acc = x[row]
        for k in range(row + 1, n):
            acc = acc - m[row, k] * out[k]
        out[row] = acc / m[row, row]
    return out


def round_robin_pairs(n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """The n - 1 (n even; n if odd) rounds of a cyclic sweep: each pair (p < q) of 0..n-1
    exactly once, the pairs of one round disjoint (the "tournament" ordering of parallel
    Jacobi, Golub and Van Loan 8.5.5), so one round's rotations are applied together."""
    slots = list(range(n + n % 2))               # an odd n gets a bye slot, n
    rounds = []
    for _ in range(len(slots) - 1):
        pairs = [(min(a, b), max(a, b)) for a, b in
                 zip(slots[:len(slots) // 2], reversed(slots[len(slots) // 2:]))
                 if max(a, b) < n]
        if pairs:
            rounds.append((np.array([a for a, _ in pairs]), np.array([b for _, b in pairs])))
        slots = [slots[0], slots[-1], *slots[1:-1]]
    return rounds


def symmetric_eigen(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (ascending) and orthonormal eigenvectors (columns) of a symmetric matrix
    (of its symmetric part ``(a + a^T) / 2``), ``a = V diag(lam) V^T``, by the cyclic Jacobi
    method (Golub and Van Loan, Matrix Computations, 4th ed., section 8.5: the symmetric Schur
    rotation of algorithm 8.5.1, swept in the round-robin order of 8.5.5)."""
    s = np.array(a, float)
    n = s.shape[0]
    if s.shape != (n, n):
        raise ValueError(f'symmetric_eigen: a square matrix, not {s.shape}')
    # a product such as H^T Q H is symmetric only up to rounding: take its symmetric part
    if np.max(np.abs(s - s.T), initial=0.0) > 1e-12 * np.max(np.abs(s), initial=0.0):
        raise ValueError('symmetric_eigen: the matrix is not symmetric')
    s = 0.5 * (s + s.T)
    v = np.eye(n)
    rounds = round_robin_pairs(n)
    off_diagonal = ~np.eye(n, dtype=bool)
    # done when off(S) <= eps |S|_F (Golub and Van Loan 8.5.3): the eigenvalues are then
    # within eps |S|_F of the exact ones (8.1.12), as LAPACK's are
    limit = np.finfo(float).eps * math.sqrt(float(np.sum(s * s)))
    for _ in range(MAX_SWEEPS):
        s = np.triu(s) + np.triu(s, 1).T                # exactly symmetric again
        if math.sqrt(float(np.sum(s[off_diagonal] ** 2))) <= limit:
            break
        for p, q in rounds:
            apq, app, aqq = s[p, q], s[p, p], s[q, q]
            # an element below the last bit of both diagonal entries is dropped, not rotated
            # (the test of Numerical Recipes' jacobi): a rotation would only add rounding
            g = 100.0 * np.abs(apq)
            skip = ((np.abs(app) + g == np.abs(app)) & (np.abs(aqq) + g == np.abs(aqq))
                    | (apq == 0.0))
            h = aqq - app
            tiny_angle = np.abs(h) + g == np.abs(h)     # tau huge: t = 1 / (2 tau)
            safe_apq = np.where(skip, 1.0, apq)
            safe_h = np.where(tiny_angle & ~skip, h, 1.0)
            tau = 0.5 * np.where(tiny_angle, 1.0, h) / safe_apq
            t = np.where(tiny_angle, apq / safe_h,
                         np.copysign(1.0, tau) / (np.abs(tau) + np.sqrt(1.0 + tau * tau)))
            t = np.where(skip, 0.0, t)
            c = 1.0 / np.sqrt(1.0 + t * t)
            sn = t * c
            col_p, col_q = s[:, p], s[:, q]             # fancy indexing: copies
            s[:, p] = c * col_p - sn * col_q
            s[:, q] = sn * col_p + c * col_q
            row_p, row_q = s[p, :], s[q, :]
            s[p, :] = c[:, None] * row_p - sn[:, None] * row_q
            s[q, :] = sn[:, None] * row_p + c[:, None] * row_q
            s[p, q] = s[q, p] = 0.0
            vec_p, vec_q = v[:, p], v[:, q]
            v[:, p] = c * vec_p - sn * vec_q
            v[:, q] = sn * vec_p + c * vec_q
    else:
        raise np.linalg.LinAlgError(f'symmetric_eigen: no convergence in {MAX_SWEEPS} sweeps')
    lam = np.diag(s).copy()
    order = np.argsort(lam, kind='stable')
    return lam[order], v[:, order]
