"""Tests of the linear MPC (quad_control.mpc), SPEC.md sections 6 and 7, eq 19-20 / 30-31.

The reference solution is built here from scratch: the predictions are obtained by simulating
the model (unit inputs for H, unit states for P, inputs after Nu held at the last value) and
the cost ``sum_j x_j^T Q x_j + sum_j u_j^T R u_j`` is minimised as the stacked least-squares
problem ``min |[sqrt(Qbar) (P x + H U); sqrt(Rbar) U]|^2`` with ``np.linalg.lstsq``.
"""
import numpy as np
import pytest
from scipy.optimize import lsq_linear

from quad_control.equations import integral_error_model
from quad_control.mpc import ConstrainedMPC, LinearMPC, MPCError, prediction_matrices

DT = 0.01
EPS = np.finfo(float).eps


def simulate(a, bmat, x0, inputs, n2, nu):
    """Stacked states x(k+1..k+N2) from x0 with inputs u_0..u_{Nu-1}, then u_{Nu-1} held."""
    out, x = [], np.asarray(x0, float)
    for j in range(n2):
        x = a @ x + bmat @ inputs[min(j, nu - 1)]
        out.append(x)
    return np.concatenate(out)


def brute_force(a, b0, q, r, n2, nu, x, b):
    """The optimal input sequence by least squares on the stacked cost (see module docstring)."""
    n, m = b0.shape
    bmat = b * b0
    p = np.column_stack([simulate(a, bmat, np.eye(n)[i], np.zeros((nu, m)), n2, nu)
                         for i in range(n)])
    h = np.column_stack([simulate(a, bmat, np.zeros(n), np.eye(nu * m)[i].reshape(nu, m), n2, nu)
                         for i in range(nu * m)])
    sq = np.sqrt(np.tile(np.asarray(q, float), n2))
    sr = np.sqrt(np.tile(np.asarray(r, float), nu))
    lhs = np.vstack([sq[:, None] * h, np.diag(sr)])
    rhs = np.concatenate([-sq * (p @ x), np.zeros(nu * m)])
    return np.linalg.lstsq(lhs, rhs, rcond=None)[0], lhs, rhs


ALT = integral_error_model(DT)
ATT = (np.array([[1.0, DT], [0.0, 1.0]]), np.array([[0.0], [DT]]))

CASES = [  # (model, Q diag, R, N2, Nu, input gains b to try)
    ('altitude', ALT, (25.0, 1.0, 2.0), (0.05,), 10, 10, (0.5, 1.35, 2.0)),
    ('xy', ALT, (70.0, 8.0, 5.0), (20.0,), 10, 10, (5.0, 9.8, 15.0)),
    ('altitude Nu<N2', ALT, (25.0, 1.0, 2.0), (0.05,), 12, 4, (1.35,)),
    ('attitude', ATT, (10.0, 0.5), (1e-3,), 10, 10, (1.0,)),
    ('attitude Table 2 R', ATT, (50.0, 0.5), (0.01,), 10, 3, (1.0,)),
]


@pytest.mark.parametrize('case', CASES, ids=[c[0] for c in CASES])
def test_closed_form_equals_least_squares(case):
    # Tolerance: 1e-9 relative to the largest input. Both are backward-stable solves of a
    # problem whose normal matrix b^2 H0'QH0 + R has condition number < 1e3 here (asserted),
    # so they agree to ~cond * eps ~ 1e-13 (measured 2e-13 at worst). A wrong weight, a
    # missing hold after Nu or an off-by-one in the horizon changes U at O(1e-3) or more.
    _, (a, b0), q, r, n2, nu, gains = case
    mpc = LinearMPC(a, b0, q, r, n2, nu)
    rng = np.random.default_rng(7)
    for b in gains:
        assert np.linalg.cond(b * b * mpc.g + mpc.rbar) < 1e3
        for _ in range(10):
            x = rng.normal(size=a.shape[0])
            expected, _, _ = brute_force(a, b0, q, r, n2, nu, x, b)
            scale = np.abs(expected).max()
            np.testing.assert_allclose(mpc.dense_sequence(x, b), expected, rtol=0,
                                       atol=1e-9 * scale)
            assert abs(mpc.first_move(x, b) - expected[0]) <= 1e-9 * scale
            # the gain form gives the same first move (u0 = -K x)
            assert abs(-(mpc.gain(b) @ x)[0] - expected[0]) <= 1e-9 * scale


def test_two_input_model_dense_sequence():
    # blockdiag x-y model of eq 18 with two inputs: the stacked solve must couple nothing
    # across axes and match the brute force (same 1e-9 relative tolerance as above).
    a1, b1 = ALT
    a = np.block([[a1, np.zeros((3, 3))], [np.zeros((3, 3)), a1]])
    b0 = np.block([[b1, np.zeros((3, 1))], [np.zeros((3, 1)), b1]])
    q, r = (70.0, 8.0, 5.0, 70.0, 5.0, 3.0), (20.0, 20.0)
    mpc = LinearMPC(a, b0, q, r, 10, 10)
    x = np.array([0.1, -0.2, 0.05, -0.3, 0.1, 0.02])
    expected, _, _ = brute_force(a, b0, q, r, 10, 10, x, 9.8)
    got = mpc.dense_sequence(x, 9.8)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
    np.testing.assert_allclose(-(mpc.gain(9.8) @ x), expected[:2], rtol=0,
                               atol=1e-9 * np.abs(expected).max())


def test_prediction_matrices_hold_inputs_after_nu():
    # P x + H U must equal the simulation with u_{Nu-1} held for j >= Nu. Pure sums and
    # products of O(1) numbers over <= 15 steps: 1e-12 absolute is ~1e4 ulp.
    a, b0 = ALT
    n2, nu = 15, 4
    p, h = prediction_matrices(a, b0, n2, nu)
    assert p.shape == (45, 3) and h.shape == (45, 4)
    rng = np.random.default_rng(2)
    for _ in range(10):
        x, u = rng.normal(size=3), rng.normal(size=(nu, 1))
        np.testing.assert_allclose(p @ x + h @ u.ravel(), simulate(a, b0, x, u, n2, nu),
                                   rtol=0, atol=1e-12)
    # the last column carries the held input: its effect keeps growing after step Nu
    assert np.abs(h[-3:, -1]).sum() > np.abs(h[3 * nu - 3:3 * nu, -1]).sum()
    with pytest.raises(ValueError, match='Nu <= N2'):
        prediction_matrices(a, b0, 3, 4)


def _altitude_qp():
    a, b0 = ALT
    mpc = LinearMPC(a, b0, (25.0, 1.0, 2.0), (0.05,), 10, 10)
    return mpc, ConstrainedMPC(mpc, eps=1e-7)


def test_osqp_with_loose_bounds_equals_closed_form():
    # OSQP stops when the dual residual |P U + q + y|_inf <= eps_abs + eps_rel * max(|P U|,
    # |q|, |y|) with eps = 1e-7; with inactive bounds y ~ 0, so |U - U*|_inf is at most about
    # |P^-1|_inf * 1e-7 * (1 + |q|_inf + |P U*|_inf). We assert 10x that bound (ADMM's y is
    # only approximately zero and the primal residual adds a similar term); measured errors
    # are 1e-7 relative, the bound here is ~1e-6 relative.
    mpc, qp = _altitude_qp()
    rng = np.random.default_rng(4)
    for b in (1.35, 0.8):
        big = 2.0 * (b * b * mpc.g + mpc.rbar)
        inv_norm = np.abs(np.linalg.inv(big)).sum(axis=1).max()
        for _ in range(10):
            x = rng.normal(size=3)
            exact = mpc.dense_sequence(x, b)
            q = 2.0 * b * (mpc.f @ x)
            bound = 10 * inv_norm * 1e-7 * (1 + np.abs(q).max() + np.abs(big @ exact).max())
            got = qp.sequence(x, b, -1e3, 1e3)
            assert np.abs(got - exact).max() <= bound
            assert abs(qp.first_move(x, b, -1e3, 1e3) - exact[0]) <= bound
            assert np.abs(exact).max() < 1e2    # the bounds really are inactive


def test_osqp_tight_bound_is_active_and_optimal():
    # Bounds at half the unconstrained first move: the constrained optimum has that move on the
    # bound (OSQP polishes onto the active set, so it sits there to ~1e-12; we allow 1e-6 per
    # the solver's 1e-7 tolerance with margin), and the whole sequence is the bounded
    # least-squares optimum of the same stacked cost (scipy's BVLS, an active-set method
    # independent of OSQP; same 1e-6).
    mpc, qp = _altitude_qp()
    x, b = np.array([0.5, 0.2, 0.1]), 1.35
    free = mpc.dense_sequence(x, b)
    lim = 0.5 * abs(free[0])
    got = qp.sequence(x, b, -lim, lim)
    assert abs(got[0] - np.sign(free[0]) * lim) < 1e-6
    assert np.all(np.abs(got) <= lim + 1e-12)         # clipped to the box in any case
    _, lhs, rhs = brute_force(*ALT, (25.0, 1.0, 2.0), (0.05,), 10, 10, x, b)
    ref = lsq_linear(lhs, rhs, bounds=(-lim, lim), method='bvls', tol=1e-14)
    assert ref.success
    np.testing.assert_allclose(got, ref.x, rtol=0, atol=1e-6)
    assert abs(qp.first_move(x, b, -lim, lim) - got[0]) < 1e-6


def test_osqp_status_is_checked():
    # A solver that stops after one iteration has not solved the QP: the wrapper must raise
    # MPCError naming the status instead of returning the iterate.
    mpc, qp = _altitude_qp()
    qp._solver.update_settings(max_iter=1)
    with pytest.raises(MPCError, match='maximum iterations'):
        qp.sequence(np.array([0.5, 0.2, 0.1]), 1.35, -1e3, 1e3)


def test_positive_input_weights_required():
    a, b0 = ALT
    with pytest.raises(ValueError, match='positive'):
        LinearMPC(a, b0, (25.0, 1.0, 2.0), (0.0,), 10, 10)


@pytest.mark.parametrize('states', [2, 3])
def test_the_unrolled_first_move_is_the_generic_loop_bit_for_bit(states):
    # The hot path drops the generic loop's leading 0.0 + (it only changes -0.0 into +0.0,
    # which the sum cannot tell apart): check that, with signed zeros among the inputs.
    if states == 3:
        a, b0 = integral_error_model(DT)
        mpc = LinearMPC(a, b0, [40.0, 1.0, 5.0], [0.5], 10, 10)
    else:
        mpc = LinearMPC(np.array([[1.0, DT], [0.0, 1.0]]), np.array([[0.0], [DT]]),
                        [80.0, 0.5], [1e-3], 10, 10)
    rng = np.random.default_rng(7)
    values = [0.0, -0.0, 1e-300, -1e-300, 3.5, -2.25]
    for _ in range(2000):
        x = tuple(float(v) if rng.random() < 0.5 else float(rng.choice(values)) * rng.random()
                  for v in rng.normal(size=states))
        for b in (1.0, float(rng.uniform(0.2, 20.0)), 0.0, -0.0):
            got, want = mpc.first_move(x, b), mpc.first_move_reference(x, b)
            assert np.float64(got).tobytes() == np.float64(want).tobytes(), (x, b)


def test_a_second_mpc_with_the_same_model_reuses_the_synthesis_read_only():
    """The factored closed form is made once per distinct model, weights and horizons
    (mpc._synthesis): a second instance has the very same gains, other weights get their own,
    and the shared matrices cannot be written through one instance."""
    from quad_control.mpc import _synthesis
    a, b = integral_error_model(DT)
    first = LinearMPC(a, b, (25.0, 1.0, 2.0), [0.05], 10, 10)
    hits = _synthesis.cache_info().hits
    second = LinearMPC(a, b, (25.0, 1.0, 2.0), [0.05], 10, 10)
    assert _synthesis.cache_info().hits == hits + 1
    assert (second.lam, second.rows) == (first.lam, first.rows) and second.g is first.g
    other = LinearMPC(a, b, (25.0, 1.0, 2.5), [0.05], 10, 10)
    assert (other.lam, other.rows) != (first.lam, first.rows)
    with pytest.raises(ValueError, match='read-only'):
        second.g[0, 0] = 1.0
