"""Linear MPC of eq 19-20 / 30-31 (Lv, Yang, Chai 2019): prediction matrices, closed form, OSQP.

Cost over the predicted error ``x(k+j)`` and inputs ``u(k+j)``:
``sum_{j=1..N2} x^T Q x + sum_{j=0..Nu-1} u^T R u``, inputs after ``Nu`` held at the last
value.  Stacking ``X = P x(k) + H U`` gives the unconstrained minimiser
``U = -(H^T Qbar H + Rbar)^-1 H^T Qbar P x(k)``; receding horizon applies ``U[0]``.

The position models have a time-varying input gain (``B = b B0`` with ``b = uz/m`` or
``U1/m``).  With ``G = H0^T Qbar H0`` and ``R^-1/2 G R^-1/2 = V diag(l) V^T`` factored once,
``(b^2 G + Rbar)^-1`` is ``R^-1/2 V diag(1 / (b^2 l + 1)) V^T R^-1/2``, so each step's first
move costs a few dozen flops instead of a fresh solve (exactly the same minimiser).

The matrices are built with ``quad_control.linalg`` (no BLAS or LAPACK), so the gains, and
every run, are the same to the last bit on every CPU.
"""
from __future__ import annotations

import functools
from typing import NamedTuple, Sequence

import numpy as np

from quad_control.linalg import matmul, symmetric_eigen


class MPCError(RuntimeError):
    """The constrained solver did not return a usable solution."""


def prediction_matrices(a: np.ndarray, b: np.ndarray, n2: int, nu: int
                        ) -> tuple[np.ndarray, np.ndarray]:
    """``P`` (n2 n x n) and ``H`` (n2 n x nu m) with inputs after ``nu`` held at the last."""
    a = np.atleast_2d(np.asarray(a, float))
    b = np.asarray(b, float).reshape(a.shape[0], -1)
    n, m = b.shape
    if not (1 <= nu <= n2):
        raise ValueError(f'horizons must satisfy 1 <= Nu <= N2 (got N2={n2}, Nu={nu})')
    powers = [np.eye(n)]
    for _ in range(n2):
        powers.append(matmul(a, powers[-1]))
    p = np.vstack(powers[1:])
    powers_b = [matmul(power, b) for power in powers[:n2]]     # A^i B, i = 0..N2-1
    h = np.zeros((n2 * n, nu * m))
    for j in range(1, n2 + 1):          # predicted step k + j
        for i in range(j):              # input u(k + i) acts through A^(j-1-i) B
            col = min(i, nu - 1)
            h[(j - 1) * n:j * n, col * m:(col + 1) * m] += powers_b[j - 1 - i]
    return p, h


class _Key(NamedTuple):
    """What the gains depend on, as bytes (so -0.0 and 0.0 weights stay apart)."""
    a: bytes
    a_shape: tuple[int, ...]
    b0: bytes
    b0_shape: tuple[int, ...]
    q: bytes
    q_shape: tuple[int, ...]
    r: bytes
    n2: int
    nu: int


class _Synthesis(NamedTuple):
    p: np.ndarray
    h0: np.ndarray
    qbar: np.ndarray
    rbar: np.ndarray
    g: np.ndarray
    f: np.ndarray
    lam: tuple[float, ...]
    rows: tuple[tuple[tuple[float, ...], ...], ...]


@functools.lru_cache(maxsize=64)
def _synthesis(key: _Key) -> _Synthesis:
    """The matrices and the factored closed form of one MPC, made once per process for each
    distinct model, weights and horizons (a sweep's cases and a run-time weight change that
    comes back reuse them; the arrays are read-only, so sharing them is safe)."""
    a = np.frombuffer(key.a).reshape(key.a_shape)
    b0 = np.frombuffer(key.b0).reshape(key.b0_shape)
    q_mat = np.frombuffer(key.q).reshape(key.q_shape)
    r_vec = np.frombuffer(key.r)
    n, m = key.b0_shape
    n2, nu = key.n2, key.nu
    p, h0 = prediction_matrices(a, b0, n2, nu)
    qbar = np.kron(np.eye(n2), q_mat)
    rbar = np.diag(np.tile(r_vec, nu))
    h0_q = matmul(h0.T, qbar)
    g = matmul(h0_q, h0)                                     # H0' Qbar H0
    f = matmul(h0_q, p)                                      # H0' Qbar P
    # Factor once: R^-1/2 G R^-1/2 = V diag(lam) V^T
    r_isqrt = np.diag(1.0 / np.sqrt(np.diag(rbar)))
    lam, v = symmetric_eigen(matmul(matmul(r_isqrt, g), r_isqrt))
    left = matmul(r_isqrt, v)                                # (nu m) x (nu m)
    right = matmul(matmul(v.T, r_isqrt), f)                  # (nu m) x n
    # first move, row j of input: u0_j = -b sum_i left[j, i] (right[i] . x) / (b^2 lam_i + 1)
    rows = tuple(tuple(tuple(float(left[j, i] * right[i, k]) for k in range(n))
                       for i in range(nu * m)) for j in range(m))
    for arr in (p, h0, qbar, rbar, g, f):
        arr.setflags(write=False)
    return _Synthesis(p, h0, qbar, rbar, g, f, tuple(float(x) for x in lam), rows)


class LinearMPC:
    """Unconstrained MPC for ``x+ = A x + b B0 u`` with scalar input gain ``b`` (may vary)."""

    def __init__(self, a: np.ndarray, b0: np.ndarray, q: Sequence[float], r: Sequence[float],
                 n2: int, nu: int) -> None:
        self.a = np.atleast_2d(np.asarray(a, float))
        self.b0 = np.asarray(b0, float).reshape(self.a.shape[0], -1)
        n, m = self.b0.shape
        self.n, self.m, self.n2, self.nu = n, m, n2, nu
        q_mat = np.asarray(q, float)
        r_vec = np.asarray(r, float).ravel()
        if q_mat.ndim == 1:
            q_mat = np.diag(q_mat)
        if r_vec.size == 1:
            r_vec = np.full(m, r_vec[0])
        if np.any(r_vec <= 0):
            raise ValueError('input weights must be positive')
        syn = _synthesis(_Key(self.a.tobytes(), self.a.shape, self.b0.tobytes(),
                              self.b0.shape, q_mat.tobytes(), q_mat.shape, r_vec.tobytes(),
                              n2, nu))
        self.p, self.h0, self.qbar, self.rbar, self.g, self.f = (
            syn.p, syn.h0, syn.qbar, syn.rbar, syn.g, syn.f)
        #: the factored closed form: per term its eigenvalue and, per input, the row of the
        #: first move's coefficients (``first_move_reference``)
        self.lam, self.rows = syn.lam, syn.rows
        # (lam_i, c_i0, ..., c_i(n-1)) of the first input, for the unrolled hot path
        self._terms = tuple((lam, *row) for lam, row in zip(self.lam, self.rows[0]))

    def dense_sequence(self, x: Sequence[float], b: float = 1.0) -> np.ndarray:
        """Whole optimal input sequence by an explicit solve (reference implementation)."""
        h = b * self.h0
        lhs = h.T @ self.qbar @ h + self.rbar
        return -np.linalg.solve(lhs, h.T @ self.qbar @ self.p @ np.asarray(x, float))

    def gain(self, b: float = 1.0) -> np.ndarray:
        """Feedback gain ``K`` (m x n) with first move ``u0 = -K x``."""
        out = np.zeros((self.m, self.n))
        for j, rows in enumerate(self.rows):
            for lam, row in zip(self.lam, rows):
                out[j] += b * np.asarray(row) / (b * b * lam + 1.0)
        return out

    def first_move_reference(self, x: Sequence[float], b: float = 1.0) -> float:
        """``first_move`` in its plain form, the generic loop over the terms (any number of
        states): per term ``acc = 0.0; acc += c x`` then ``total += acc / (b^2 lam + 1)``."""
        total = 0.0
        bb = b * b
        for lam, row in zip(self.lam, self.rows[0]):
            acc = 0.0
            for c, xi in zip(row, x):
                acc += c * xi
            total += acc / (bb * lam + 1.0)
        return -b * total

    def first_move(self, x: Sequence[float], b: float = 1.0) -> float:
        """First input of the optimal sequence for a single-input model (hot path).

        For 2 and 3 states the inner product is unrolled, its additions in the order of the
        generic loop, ``((0.0 + c0 x0) + c1 x1) + c2 x2``, less the leading ``0.0 +``: that
        only turns an inner product of -0.0 into +0.0, and adding either to ``total`` gives
        the same float, since ``total`` starts at +0.0 and a round-to-nearest sum is -0.0
        only when both terms are.  So the result is bit for bit the generic loop's
        (``first_move_reference``), which costs 24 % more of the no-ROS loop
        (docs/hot_path.md).
        """
        total = 0.0
        n = len(x)
        bb = b * b
        if n == 3 and self.n == 3:
            x0, x1, x2 = x
            for lam, c0, c1, c2 in self._terms:
                total += (c0 * x0 + c1 * x1 + c2 * x2) / (bb * lam + 1.0)
            return -b * total
        if n == 2 and self.n == 2:
            x0, x1 = x
            for lam, c0, c1 in self._terms:
                total += (c0 * x0 + c1 * x1) / (bb * lam + 1.0)
            return -b * total
        for lam, row in zip(self.lam, self.rows[0]):
            acc = 0.0
            for c, xi in zip(row, x):
                acc += c * xi
            total += acc / (bb * lam + 1.0)
        return -b * total


class ConstrainedMPC:
    """The same QP with box bounds on every input move, solved by OSQP (set up once).

    ``1/2 U^T (2 (b^2 G + Rbar)) U + (2 b F x)^T U`` s.t. ``lower <= U <= upper``; each step
    only the data change (``Px``, ``q``, ``l``, ``u``) and OSQP warm starts from the last.
    """

    def __init__(self, mpc: LinearMPC, eps: float = 1e-7) -> None:
        # OSQP and scipy load only when mpc_solver is 'osqp' (pip: osqp; no rosdep key)
        import osqp
        import scipy.sparse as sparse
        self.mpc = mpc
        size = mpc.nu * mpc.m
        pattern = sparse.csc_matrix(np.triu(np.ones((size, size))))
        # csc data order of an upper-triangular dense pattern: column by column
        rows, cols = pattern.nonzero()
        order = np.lexsort((rows, cols))
        self._p_index = (rows[order], cols[order])
        # G and Rbar at the csc positions: _p_data computes only those entries, element by
        # element the same operations as on the full matrices
        self._g_data = mpc.g[self._p_index]
        self._r_data = mpc.rbar[self._p_index]
        self._last_b: float | None = None
        self._last_p: np.ndarray | None = None
        self._solver = osqp.OSQP()
        p0 = self._p_data(1.0)
        self._solver.setup(sparse.csc_matrix((p0, (self._p_index[0], self._p_index[1])),
                                             shape=(size, size)),
                           np.zeros(size), sparse.identity(size, format='csc'),
                           -np.ones(size), np.ones(size), verbose=False, warm_starting=True,
                           eps_abs=eps, eps_rel=eps, polishing=False, max_iter=20000)
        self.size = size
        self.last_iterations = 0

    def _p_data(self, b: float) -> np.ndarray:
        """Upper-triangular csc data of ``2 (b^2 G + Rbar)`` (reused while ``b`` repeats)."""
        if b != self._last_b or self._last_p is None:
            self._last_p = 2.0 * (b * b * self._g_data + self._r_data)
            self._last_b = b
        return self._last_p

    def _bounds(self, value: Sequence[float] | float) -> np.ndarray:
        if isinstance(value, (float, int)):
            return np.full(self.size, float(value))
        return np.broadcast_to(np.asarray(value, float), (self.size,)).copy()

    def sequence(self, x: Sequence[float], b: float, lower: Sequence[float] | float,
                 upper: Sequence[float] | float) -> np.ndarray:
        """Optimal input sequence within the bounds; raises MPCError unless solved."""
        q = 2.0 * b * matmul(self.mpc.f, np.asarray(x, float))
        lo, hi = self._bounds(lower), self._bounds(upper)
        self._solver.update(Px=self._p_data(b), q=q, l=lo, u=hi)
        res = self._solver.solve(raise_error=False)   # status is checked below
        if res.info.status not in ('solved', 'solved inaccurate'):
            raise MPCError(f'OSQP status {res.info.status!r}')
        self.last_iterations = int(res.info.iter)
        return np.clip(res.x, lo, hi)

    def first_move(self, x: Sequence[float], b: float, lower: float, upper: float) -> float:
        return float(self.sequence(x, b, lower, upper)[0])
