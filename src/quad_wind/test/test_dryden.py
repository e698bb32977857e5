"""Tests of the pure Dryden core (quad_wind.dryden), SPEC.md section 4, paper eq 8-12."""
import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.signal import welch

from quad_common.graph import node_parameters
from quad_common.interfaces import WindModel
from quad_common.parameters import ParameterError
from quad_common.samples import WindSample
from quad_wind.dryden import (
    FEET,
    DrydenConfig,
    DrydenWind,
    _second_order,
    intensities,
    scale_lengths,
)
from quad_wind.models import WIND_MODELS

SQRT3 = math.sqrt(3.0)


def make(form='paper', w20=10.0, mean=(0.0, 0.0, 0.0), start=0.0, end=1e9, vmin=2.0, seed=1,
         dt=0.01):
    return DrydenWind(DrydenConfig(form, w20, mean, start, end, vmin, seed, dt))


def run(wind, n, dt, position, velocity, k0=0):
    """Step k0 .. k0+n-1 at fixed position/velocity; arrays (n, 3) of world wind and u, v, w."""
    step = wind.step
    out = [step(k * dt, position, velocity) for k in range(k0, k0 + n)]
    return np.array([o[0] for o in out]), np.array([o[1] for o in out])


# ---------------------------------------------------------------------------------------------
# Scale lengths and intensities (eq 9), worked by hand.
# Relative tolerance 1e-6: the hand values below are carried to 8+ significant digits, so a
# correct implementation agrees to ~1e-8; any formula slip (exponent, factor 2, feet/metres)
# changes them by far more than 1e-6.

def test_lengths_and_intensities_clamped_at_3m():
    # h = 3 m / 0.3048 = 9.8425 ft < 10 ft, so h = 10 ft.
    # d = 0.177 + 0.000823 * 10 = 0.18523
    # d^1.2 = exp(1.2 ln 0.18523) = exp(1.2 * -1.686157) = exp(-2.023389) = 0.13220674
    # Lu = 10 / 0.13220674 = 75.639110 ft = 23.054801 m; Lv = Lu / 2 = 11.527400 m
    # Lw = 10 / 2 = 5 ft = 1.524 m
    lu, lv, lw = scale_lengths(3.0)
    assert lu == pytest.approx(23.054801, rel=1e-6)
    assert lv == pytest.approx(11.527400, rel=1e-6)
    assert lw == pytest.approx(1.524, rel=1e-6)
    # sigma_w = 0.1 * 10 = 1 m/s; d^0.4 = exp(0.4 * -1.686157) = exp(-0.674463) = 0.50943002
    # sigma_u = sigma_v = 1 / 0.50943002 = 1.9629782 m/s
    su, sv, sw = intensities(3.0, 10.0)
    assert su == pytest.approx(1.9629782, rel=1e-6)
    assert sv == su
    assert sw == pytest.approx(1.0, rel=1e-12)
    # Everything below 10 ft (ground, even negative z) is the 10 ft value.
    assert scale_lengths(-5.0) == scale_lengths(0.0) == scale_lengths(10 * FEET)
    assert scale_lengths(3.0) == scale_lengths(10 * FEET)


def test_lengths_and_intensities_unclamped_and_top_clamp():
    # h = 100 m / 0.3048 = 328.08399 ft (inside [10, 1000] ft)
    # d = 0.177 + 0.000823 * 328.08399 = 0.177 + 0.27001312 = 0.44701312
    # d^1.2 = exp(1.2 ln 0.44701312) = exp(1.2 * -0.805154) = exp(-0.966185) = 0.38052599
    # Lu = 328.08399 / 0.38052599 = 862.18549 ft = 262.79414 m; Lv = 131.39707 m
    # Lw = 328.08399 / 2 ft = 50 m (exactly h / 2)
    lu, lv, lw = scale_lengths(100.0)
    assert lu == pytest.approx(262.79414, rel=1e-6)
    assert lv == pytest.approx(131.39707, rel=1e-6)
    assert lw == pytest.approx(50.0, rel=1e-9)
    # d^0.4 = exp(0.4 * -0.805154) = 0.72464969; sigma_u = 1 / 0.72464969 = 1.3799771 m/s
    su, sv, sw = intensities(100.0, 10.0)
    assert su == pytest.approx(1.3799771, rel=1e-6)
    assert sv == su and sw == pytest.approx(1.0, rel=1e-12)
    # 400 m = 1312 ft clamps to 1000 ft: d = 0.177 + 0.823 = 1, so Lu = 1000 ft = 304.8 m,
    # Lv = Lw = 500 ft = 152.4 m and sigma_u = sigma_v = sigma_w = 0.1 W20 (rel 1e-12: d is 1
    # up to one rounding of 0.177 + 0.823).
    assert scale_lengths(400.0) == pytest.approx((304.8, 152.4, 152.4), rel=1e-12)
    assert intensities(400.0, 7.0) == pytest.approx((0.7, 0.7, 0.7), rel=1e-12)


# ---------------------------------------------------------------------------------------------
# Exactness of the 'mil' v/w discretisation and realisation.

@pytest.mark.parametrize('theta', [1e-4, 1e-2, 0.3, 3.0])
def test_mil_second_order_is_exact_discretisation(theta):
    # Continuous model of the module docstring: A = lam [[-2, 1], [-1, 0]],
    # B = sigma sqrt(lam) [sqrt(3), 1]^T.  Reference: Van Loan's method with scipy's expm.
    # rtol 1e-9 on Phi and Qd, 1e-6 on the small Cholesky entry l22: expm is accurate to
    # ~1e-13 relative here and the closed form to ~1e-15; l22^2 = det(Qd) / q11 is 1e-9..1e-1 of
    # q22, so forming it from the expm entries loses up to ~9 digits.
    sigma, tau = 1.7, 2.5
    dt = theta * tau
    lam = 1.0 / tau
    a = lam * np.array([[-2.0, 1.0], [-1.0, 0.0]])
    b = sigma * math.sqrt(lam) * np.array([[SQRT3], [1.0]])
    m = np.zeros((4, 4))
    m[:2, :2], m[:2, 2:], m[2:, 2:] = -a, b @ b.T, a.T
    e = expm(m * dt)
    phi = e[2:, 2:].T
    qd = phi @ e[:2, 2:]
    f11, f12, f21, f22, l11, l21, l22 = _second_order(sigma, tau, dt)
    np.testing.assert_allclose([[f11, f12], [f21, f22]], phi, rtol=1e-9, atol=1e-15)
    lc = np.array([[l11, 0.0], [l21, l22]])
    np.testing.assert_allclose(lc @ lc.T, qd, rtol=1e-9, atol=1e-15 * sigma ** 2)
    q22_schur = qd[1, 1] - qd[0, 1] ** 2 / qd[0, 0]
    assert l22 ** 2 == pytest.approx(q22_schur, rel=1e-6)
    # Realisation: y = x1 has |H(jw)|^2 = sigma^2 tau (1 + 12 (L w/V)^2) / (1 + 4 (L w/V)^2)^2
    # with tau = 2 L / V, i.e. the one-sided PSD |H|^2 / pi of eq 8 with MIL-HDBK-1797's
    # 2 L / (pi V) factor; and the discrete process (Phi, Qd) has stationary variance sigma^2
    # (discrete Lyapunov solution).  rtol 1e-12 / 1e-9: pure algebra / one linear solve.
    for w in (0.05, 0.4, 3.0):
        h = (np.array([1.0, 0.0]) @ np.linalg.solve(1j * w * np.eye(2) - a, b))[0]
        x = (w * tau / 2.0) ** 2          # (L w / V)^2
        assert abs(h) ** 2 == pytest.approx(sigma ** 2 * tau * (1 + 12 * x) / (1 + 4 * x) ** 2,
                                            rel=1e-12)
    p = np.linalg.solve(np.eye(4) - np.kron(phi, phi), qd.reshape(4)).reshape(2, 2)
    assert p[0, 0] == pytest.approx(sigma ** 2, rel=1e-9)


def test_mil_second_order_tiny_theta_stays_finite():
    # dt / tau down to 1e-9 (dt = 1e-4 s, tau of hours) must not give a NaN or negative l22.
    coef = _second_order(1.0, 1e5, 1e-4)
    assert all(math.isfinite(c) for c in coef) and coef[-1] > 0.0


# ---------------------------------------------------------------------------------------------
# Stationary variance and spectral shape.
#
# Set-up: h clamped at 1000 ft (z = 400 m), where Lu = 304.8 m, Lv = Lw = 152.4 m and
# sigma_u = sigma_v = sigma_w = 1 m/s (W20 = 10), so all three components have comparable
# correlation times and one run serves the three.  dt = 0.1 s and V = 220 m/s (velocity along x,
# no mean wind) keep the sample count manageable through the same code path:
#   'paper': Tu = 304.8 / 220 = 1.3855 s (13.9 dt), Tv = Tw = 2 * 152.4 / (sqrt(3) 220) = 0.800 s;
#   'mil'  : Tu = 1.3855 s; v, w: tau = 2 L / V = 1.3855 s (integral time scale tau / 2).
# N = 300 000 steps = 30 000 s, i.e. > 21 000 Tu and > 37 000 Tv correlation times.
DT = 0.1
V_AIR = 220.0
N = 300_000
BURN = 300          # > 20 Tu: the start from the zero state has decayed below e^-20
NPERSEG = 1024
LU, LV, LW = 304.8, 152.4, 152.4


def _welch_segments(n):
    return (n - NPERSEG) // (NPERSEG // 2) + 1


def _ar1_shape(f, t_c):
    # Exact spectrum of y(k+1) = P y(k) + Q r (eq 12), P = exp(-dt/T): 1 / |1 - P e^{-jwdt}|^2.
    # It equals the continuous Lorentzian of eq 8 (u) aliased at 1/dt.
    p = math.exp(-DT / t_c)
    return 1.0 / (1.0 - 2.0 * p * np.cos(2.0 * np.pi * f * DT) + p * p)


def _eq8_vw_shape(f, length):
    # Eq 8 shape (1 + 12 (L w / V)^2) / (1 + 4 (L w / V)^2)^2, aliased at fs = 1/dt because the
    # exact discretisation samples the continuous process: sum over k of Phi(2 pi |f + k fs|).
    # Truncation at |k| = 4000: the tail of this 1/w^2 sum is ~1/(2 * 4000) = 1.3e-4 of the
    # value near Nyquist, negligible next to the tolerances below.
    k = np.arange(-4000, 4001)[:, None]
    x = (length / V_AIR * 2.0 * np.pi * np.abs(f[None, :] + k / DT)) ** 2
    return ((1.0 + 12.0 * x) / (1.0 + 4.0 * x) ** 2).sum(axis=0)


def _octave_bands():
    lo, out = 1, []
    while lo < NPERSEG // 2:
        hi = min(2 * lo, NPERSEG // 2)
        out.append((lo, hi))
        lo = hi
    return out


@pytest.mark.parametrize('form', ['paper', 'mil'])
def test_stationary_variance_and_psd_shape(form):
    wind = make(form, dt=DT)
    _, uvw = run(wind, N + BURN, DT, (0.0, 0.0, 400.0), (V_AIR, 0.0, 0.0))
    uvw = uvw[BURN:]
    sigma2 = 1.0        # sigma = 0.1 * W20 = 1 m/s for all three at 1000 ft (hand value above)
    if form == 'paper':
        tcs = [LU / V_AIR, 2 * LV / (SQRT3 * V_AIR), 2 * LW / (SQRT3 * V_AIR)]
        # 2 * integral of rho^2 for a first-order process = T
        t_eff = tcs
    else:
        tcs = [LU / V_AIR, 2 * LV / V_AIR, 2 * LW / V_AIR]
        # rho(t) = e^{-t/tau} (1 - t/(2 tau)) for eq 8's v, w: 2 * integral of rho^2 = 5/8 tau
        t_eff = [tcs[0], 0.625 * tcs[1], 0.625 * tcs[2]]
    k_seg = _welch_segments(N)
    # Hann window, 50 % overlap: each Welch bin is ~ chi^2 with nu = 2K / (1 + 2 * 0.1667^2)
    # degrees of freedom (Welch 1967; Percival & Walden 1993), relative std s = sqrt(2 / nu).
    s_bin = math.sqrt((1.0 + 2.0 * 0.1667 ** 2) / k_seg)
    for comp in range(3):
        y = uvw[:, comp]
        # Variance: the sample variance of a correlated Gaussian process has relative std
        # sqrt(2 T_eff / (N dt)) (T_eff = 2 * integral of rho^2): at most 0.0096 here, so the
        # brief's 5 % tolerance is > 5 standard deviations and a wrong Q (e.g. the paper's
        # K = sigma sqrt(L/(pi V)) gain used as a discrete gain) is far outside it.
        s_var = math.sqrt(2.0 * t_eff[comp] / (N * DT))
        assert 5.0 * s_var < 0.05
        var = float(np.mean(y * y))                       # the mean is known to be zero
        assert var == pytest.approx(sigma2, rel=0.05), (form, comp, var)
        # PSD: Welch estimate and analytic shape, both normalised by their sum over the bins
        # strictly between DC and Nyquist (those two are not doubled in a one-sided estimate).
        f, pxx = welch(y, fs=1.0 / DT, window='hann', nperseg=NPERSEG, noverlap=NPERSEG // 2,
                       detrend=False)
        if form == 'mil' and comp > 0:
            ref = _eq8_vw_shape(f, (LV, LW)[comp - 1])
        else:
            ref = _ar1_shape(f, tcs[comp])
        inner = slice(1, NPERSEG // 2)
        ratio = (pxx[inner] / pxx[inner].sum()) / (ref[inner] / ref[inner].sum())
        for lo, hi in _octave_bands():
            m = hi - lo
            # Mean of m adjacent bin ratios: adjacent Hann bins correlate by 4/9 and 1/36 at
            # lags 1 and 2, so its variance is s^2 (1 + 2 (1-1/m) 4/9 + 2 (1-2/m) / 36) / m.
            s_band = s_bin * math.sqrt(
                (1.0 + 2.0 * (1 - 1 / m) * 4 / 9 + 2.0 * max(0.0, 1 - 2 / m) / 36) / m)
            # Tolerance: 5 sigma of the band mean and of the common normalisation (which is a
            # variance estimate, relative std s_var), plus 0.005 for the Hann window's leakage
            # bias, which the exact expectation of this Welch estimate computed from the
            # analytic autocovariances puts below 0.0025 in every band.  The largest band's
            # tolerance is ~0.05 while 'paper' and 'mil' v shapes differ by ~0.15 there, so a
            # wrong shape fails.
            tol = 5.0 * math.hypot(s_band, s_var) + 0.005
            err = float(ratio[lo - 1:hi - 1].mean() - 1.0)
            assert abs(err) < tol, (form, 'uvw'[comp], (lo, hi), err, tol)


@pytest.mark.parametrize('form', ['paper', 'mil'])
def test_step_clamps_altitude(form):
    # step() uses h clamped to [10, 1000] ft: 3 m, 1 m and -2 m (below 10 ft = 3.048 m) give
    # the same sequence bit for bit, as do 400 m and 2000 m (above 1000 ft = 304.8 m); 100 m
    # differs from both.
    def seq(z):
        return run(make(form), 300, 0.01, (0.0, 0.0, z), (0.0, 0.0, 0.0))[1]

    low, high = seq(3.0), seq(400.0)
    assert (seq(1.0) == low).all() and (seq(-2.0) == low).all()
    assert (seq(2000.0) == high).all()
    mid = seq(100.0)
    assert not (mid == low).all() and not (mid == high).all()


# ---------------------------------------------------------------------------------------------
# Window semantics.

@pytest.mark.parametrize('form', ['paper', 'mil'])
def test_window_edges(form):
    # Exact comparisons (==): outside the window and at its first step the output is the mean
    # wind itself, not a rounded sum.
    mean = (1.0, -2.0, 0.5)
    dt = 0.01
    wind = make(form, mean=mean, start=0.5, end=1.0, dt=dt)
    pos, vel = (0.3, 0.2, 3.0), (0.3, 0.0, -0.1)
    world, uvw = run(wind, 150, dt, pos, vel)
    t = np.arange(150) * dt
    before, at_start = t < 0.5, np.isclose(t, 0.5)
    assert at_start.sum() == 1
    inside = (t > 0.5) & (t < 1.0) & ~np.isclose(t, 1.0)
    after = ~before & ~at_start & ~inside
    assert before.sum() == 50 and inside.sum() == 49 and after.sum() == 50
    for mask in (before, at_start, after):
        assert (world[mask] == np.array(mean)).all()
        assert (uvw[mask] == 0.0).all()
    # Strictly inside: every component non-zero at every step, including the one right after
    # the start (the first noise increment).
    assert (uvw[inside] != 0.0).all()
    assert (world[inside] != np.array(mean)).all()


def test_window_bounds_tolerate_time_round_off():
    # A step time within 1 ns below a bound counts as the bound (documented): k * dt or a
    # stamp conversion a few ulp short of wind_start still starts the window on that step.
    wind = make(start=10.0, end=11.0)
    pos, vel = (0.0, 0.0, 3.0), (0.0, 0.0, 0.0)
    assert wind.step(9.99, pos, vel)[1] == (0.0, 0.0, 0.0)
    assert wind.step(10.0 - 1e-12, pos, vel)[1] == (0.0, 0.0, 0.0)   # the start: zero state
    assert all(c != 0.0 for c in wind.step(10.01, pos, vel)[1])      # so this one is active
    assert all(c != 0.0 for c in wind.step(11.0 - 2e-9, pos, vel)[1])
    assert wind.step(11.0 - 1e-12, pos, vel)[1] == (0.0, 0.0, 0.0)   # the end


# ---------------------------------------------------------------------------------------------
# Determinism.

@pytest.mark.parametrize('form', ['paper', 'mil'])
def test_same_seed_same_sequence_and_reset(form):
    # 3000 steps cross two noise blocks (1024 steps each); altitude and speed vary so the
    # coefficients are recomputed.  Exact equality (bit for bit).
    def seq(wind):
        out = []
        for k in range(3000):
            t = k * 0.01
            out.append(wind.step(t, (0.5, 0.0, 3.0 - 2.0 * math.cos(t)),
                                 (3.0 * math.sin(t), 0.0, 1.0)))
        return out

    a, b = make(form, start=1.0, end=25.0, seed=7), make(form, start=1.0, end=25.0, seed=7)
    sa = seq(a)
    assert sa == seq(b)
    assert seq(make(form, start=1.0, end=25.0, seed=8)) != sa
    a.reset()
    assert seq(a) == sa


# ---------------------------------------------------------------------------------------------
# No output jump when the altitude changes abruptly.

@pytest.mark.parametrize('form', ['paper', 'mil'])
def test_no_jump_when_altitude_jumps(form):
    # Paper-like conditions (dt = 0.01, V = V_min = 2 m/s), the altitude switching between 3 m
    # and 300 m every 200 steps after a burn-in of 20 000 steps (> 17 Tu at 3 m).  sigma_u,v
    # falls from 1.963 to 1.006 m/s and every time constant changes at each switch.
    dt, vmin = 0.01, 2.0
    wind = make(form, dt=dt, vmin=vmin)
    k = 0
    rows = []
    for _ in range(20_000):
        rows.append(wind.step(k * dt, (0.0, 0.0, 3.0), (0.0, 0.0, 0.0))[1])
        k += 1
    switches = []
    for j in range(40):
        z = 300.0 if j % 2 == 0 else 3.0
        switches.append(len(rows))
        for _ in range(200):
            rows.append(wind.step(k * dt, (0.0, 0.0, z), (0.0, 0.0, 0.0))[1])
            k += 1
    y = np.array(rows)[19_000:]
    dy = np.abs(np.diff(y, axis=0))
    sw = [s - 19_000 for s in switches]
    sig = {3.0: intensities(3.0, 10.0), 300.0: intensities(300.0, 10.0)}
    for comp in range(3):
        # Bound: 6 x the largest stationary one-step increment std sigma sqrt(2 (1 - rho(dt)))
        # of the two parameter sets (rho(dt) = exp(-dt/T) first order; e^-th (1 - th/2),
        # th = dt/tau, for 'mil' v, w).  The relaxation term (1 - rho)|y| after a switch is
        # smaller than that increment by orders of magnitude here.  Over ~9 000 increments a 6
        # sigma Gaussian excursion has probability < 2e-5.
        bound = 0.0
        for z in (3.0, 300.0):
            lu, lv, lw = scale_lengths(z)
            s = sig[z][comp]
            if form == 'mil' and comp > 0:
                th = dt / (2.0 * (lv, lw)[comp - 1] / vmin)
                rho = math.exp(-th) * (1.0 - th / 2.0)
            else:
                tc = (lu / vmin, 2 * lv / (SQRT3 * vmin), 2 * lw / (SQRT3 * vmin))[comp]
                rho = math.exp(-dt / tc)
            bound = max(bound, 6.0 * s * math.sqrt(2.0 * (1.0 - rho)))
        assert dy[:, comp].max() < bound, (form, 'uvw'[comp], dy[:, comp].max(), bound)
        if comp < 2:
            # Meaningful: re-scaling the state to the new sigma (or restarting it) at a switch
            # would move the output by |y| (1 - 1.006/1.963) or |y|, which exceeds the bound at
            # some switch of this very run.  (sigma_w does not depend on h; for w the bound
            # guards against restarts and realisation changes only.)
            ratio = sig[300.0][comp] / sig[3.0][comp]
            rescale_jump = max(abs(y[s - 1, comp]) * (1.0 - ratio) for s in sw)
            assert rescale_jump > bound


# ---------------------------------------------------------------------------------------------
# Axes and airspeed.

@pytest.mark.parametrize('form', ['paper', 'mil'])
def test_mean_wind_rotation(form):
    # Mean wind along +y: u is along +y, v (to the left of u) along -x, w up.  Exact equality:
    # the rotation uses cos = 0, sin = 1 exactly (from the mean wind components, not atan2).
    mean = (0.0, 3.0, 0.0)
    world, uvw = run(make(form, mean=mean), 300, 0.01, (0.0, 0.0, 3.0), (0.0, 0.0, 0.0))
    u, v, w = uvw[1:].T
    assert (world[1:, 0] == -v).all()
    assert (world[1:, 1] == 3.0 + u).all()
    assert (world[1:, 2] == w).all()
    # Zero mean wind: u along world x.
    world0, uvw0 = run(make(form), 300, 0.01, (0.0, 0.0, 3.0), (0.0, 0.0, 0.0))
    assert (world0 == uvw0).all()
    # Diagonal mean wind: u along (1, 1)/sqrt 2 (rtol 1e-12: one rounding per product).
    world45, uvw45 = run(make(form, mean=(2.0, 2.0, 0.0)), 300, 0.01, (0.0, 0.0, 3.0),
                         (0.0, 0.0, 0.0))
    c = 1.0 / math.sqrt(2.0)
    u, v, w = uvw45.T
    np.testing.assert_allclose(world45[:, 0] - 2.0, c * (u - v), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(world45[:, 1] - 2.0, c * (u + v), rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize('form', ['paper', 'mil'])
def test_airspeed_is_relative_to_mean_wind(form):
    # Drifting with a 5 m/s mean wind along x gives V = V_min: the same turbulence (same seed,
    # same axes) as hovering in still air; hovering in the 5 m/s wind gives V = 5 and differs.
    drift = run(make(form, mean=(5.0, 0.0, 0.0)), 500, 0.01, (0, 0, 3.0), (5.0, 0.0, 0.0))[1]
    still = run(make(form), 500, 0.01, (0, 0, 3.0), (0.0, 0.0, 0.0))[1]
    hover = run(make(form, mean=(5.0, 0.0, 0.0)), 500, 0.01, (0, 0, 3.0), (0.0, 0.0, 0.0))[1]
    assert (drift == still).all()
    assert not (hover == still).all()
    # Below V_min the floor applies: 0.5 m/s and 1.5 m/s both give V = 2 m/s.
    slow = run(make(form), 500, 0.01, (0, 0, 3.0), (0.5, 0.0, 0.0))[1]
    slow2 = run(make(form), 500, 0.01, (0, 0, 3.0), (0.0, 1.5, 0.0))[1]
    assert (slow == still).all() and (slow2 == still).all()


# ---------------------------------------------------------------------------------------------
# Configuration.

def test_from_params_defaults():
    values = node_parameters('wind', {})
    assert values['wind_model'] == 'dryden_paper'
    cfg = DrydenConfig.from_params(values, 'paper')
    assert cfg == DrydenConfig(form='paper', w20=10.0, mean_wind=(0.0, 0.0, 0.0),
                               wind_start=10.0, wind_end=25.0, min_airspeed=2.0, seed=1,
                               time_step=0.01)
    assert isinstance(cfg.mean_wind, tuple) and isinstance(cfg.seed, int)
    # Other keys are ignored; a list mean wind (as ROS gives it) becomes a tuple.
    values.update(mean_wind=[1.0, 2.0, 0.0], use_sim_time=True)
    cfg = DrydenConfig.from_params(values, 'mil')
    assert cfg.mean_wind == (1.0, 2.0, 0.0) and cfg.form == 'mil'
    del values['seed']
    with pytest.raises(KeyError):
        DrydenConfig.from_params(values, 'paper')


def test_registered_models_follow_the_interface():
    """Every registered wind model is a WindModel returning a WindSample of floats."""
    params = node_parameters('wind', {'wind_start': 0.0, 'wind_end': 1.0})
    assert set(WIND_MODELS.names()) >= {'dryden_paper', 'dryden_mil', 'gust'}
    for name in WIND_MODELS.names():
        model = WIND_MODELS.create(name, params)
        assert isinstance(model, WindModel)
        sample = model.step(0.5, (0.0, 0.0, 3.0), (0.3, 0.0, 0.0))
        assert isinstance(sample, WindSample) and all(isinstance(v, float) for v in sample)


def test_gust_is_a_one_cosine_ramp_then_held():
    """MIL-F-8785C 1-cosine shape in time: half the peak at half the rise time, the peak
    after it, exactly the mean wind outside the window."""
    p = node_parameters('wind', {'wind_model': 'gust', 'wind_start': 1.0, 'wind_end': 3.0,
                                 'gust_amplitude': [2.0, 0.0, -4.0], 'gust_rise_time': 0.5,
                                 'mean_wind': [1.0, 0.0, 0.0]})
    gust = WIND_MODELS.create('gust', p)
    at = lambda t: gust.step(t, (0.0, 0.0, 3.0), (0.0, 0.0, 0.0))  # noqa: E731
    assert at(0.99) == WindSample(1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert at(1.0) == WindSample(1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    half = at(1.25)
    assert half.vx == pytest.approx(2.0, abs=1e-12) and half.vz == pytest.approx(-2.0, abs=1e-12)
    assert at(2.0) == WindSample(3.0, 0.0, -4.0, 2.0, 0.0, -4.0)
    assert at(3.0) == WindSample(1.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize('name, value', [('wind_model', 'dryden'), ('time_step', 0.0),
                                         ('min_airspeed', 0.0), ('w20', -1.0),
                                         ('wind_end', 5.0), ('seed', -1),
                                         ('mean_wind', [1.0, 2.0])])
def test_the_wind_node_refuses_invalid_dryden_parameters(name, value):
    """The wind node validates the Dryden parameters once (its specs and cross-checks);
    the config is built from what passed."""
    good = {'wind_start': 10.0, 'wind_end': 25.0}
    DrydenConfig.from_params(node_parameters('wind', good), 'paper')
    with pytest.raises(ParameterError, match=name):
        node_parameters('wind', {**good, name: value})
