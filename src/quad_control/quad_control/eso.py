"""Third-order linear extended state observer (LESO), eq 21-22 of Lv, Yang, Chai (2019).

Continuous model ``E' = A E + e2 (b u) - D g + L (y - E1)`` with ``A`` the chain of
integrators, ``L = [3 w0, 3 w0^2, w0^3]`` (bandwidth parameterisation, Gao 2003), so the error
dynamics ``A - L C`` have a triple pole at ``-w0``.  Discretised by forward Euler (default) or
exactly: the model ``E+ = Phi E + Gamma (b u - g)`` (``Phi = exp(A dt)``, zero-order hold on
``b u`` and ``g``, constant disturbance) with the discrete gain that puts the triple pole of
``Phi - Ld C`` at ``exp(-w0 dt)``, the image of ``-w0``.  (Holding ``y`` over the step in the
continuous observer instead would bias E3 by about ``-w0^3 dt^2 / 12`` times the velocity.)
"""
from __future__ import annotations

import math

import numpy as np

from quad_common.parameters import MAX_OBSERVER_BANDWIDTH_STEP
from quad_control.linalg import matmul, solve

#: Bandwidths beyond this w0 dt are refused (``quad_common.parameters``, SPEC section 6).
MAX_BANDWIDTH_STEP = MAX_OBSERVER_BANDWIDTH_STEP


class ObserverError(ValueError):
    """An observer setting that is unstable or outside the validated range."""


class LinearESO:
    """One axis: state [output, its rate, total disturbance]; ``update`` once per step."""

    def __init__(self, bandwidth: float, dt: float, discretisation: str = 'euler',
                 gravity: float = 0.0) -> None:
        if not (bandwidth > 0.0 and dt > 0.0):
            raise ObserverError(f'observer bandwidth {bandwidth} and dt {dt} must be positive')
        if bandwidth * dt > MAX_BANDWIDTH_STEP:
            raise ObserverError(
                f'observer bandwidth {bandwidth:g} rad/s is too high for dt = {dt:g} s: '
                f'w0 dt = {bandwidth * dt:g} > {MAX_BANDWIDTH_STEP} (allowed w0 <= '
                f'{MAX_BANDWIDTH_STEP / dt:g} rad/s)')
        w0 = bandwidth
        gain = np.array([3.0 * w0, 3.0 * w0 ** 2, w0 ** 3])
        a_cl = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
        a_cl[:, 0] -= gain
        if discretisation == 'euler':
            ad = np.eye(3) + dt * a_cl
            gd = dt * np.eye(3)
            gu, gy = gd[:, 1], dt * gain     # E+ = Ad E + Gd (e2 (b u - g) + L y)
        elif discretisation == 'zoh':
            # exact model of the chain of integrators with b u held over the step
            # exp(A dt) of the nilpotent chain is exactly I + A dt + (A dt)^2 / 2
            phi = np.array([[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
            gu = np.array([0.5 * dt * dt, dt, 0.0])
            # Ackermann: Ld = p(Phi) O^-1 e3 with p(z) = (z - exp(-w0 dt))^3,
            # O = [C; C Phi; C Phi^2]
            # (quad_control.linalg, not BLAS: the same gain on every CPU)
            rho = math.exp(-w0 * dt)
            shifted = phi - rho * np.eye(3)
            obs = np.vstack([np.eye(3)[0], phi[0], matmul(phi, phi)[0]])
            gy = matmul(shifted, matmul(shifted, matmul(shifted, solve(
                obs, np.array([0.0, 0.0, 1.0])))))
            ad = phi - np.outer(gy, [1.0, 0.0, 0.0])
        else:
            raise ObserverError(f"unknown observer discretisation {discretisation!r} "
                                "(allowed 'euler', 'zoh')")
        radius = max(abs(np.linalg.eigvals(ad)))
        if radius >= 1.0:
            raise ObserverError(f'observer unstable at bandwidth {bandwidth:g} rad/s, '
                                f'dt = {dt:g} s: spectral radius {radius:.4f} >= 1')
        self.bandwidth = bandwidth
        self.dt = dt
        self.spectral_radius = float(radius)
        self.state_matrix = ad
        # E+ = Ad E + gu (b u - g) + gy y: three vectors and the state matrix
        self.ad = tuple(float(v) for v in ad.ravel())
        self.gu = tuple(float(v) for v in gu)                 # multiplies (b u - g)
        self.gy = tuple(float(v) for v in gy)                 # multiplies y
        self._gravity = float(gravity)
        self.state = (0.0, 0.0, 0.0)

    def reset(self, output: float, rate: float = 0.0, disturbance: float = 0.0) -> None:
        """Start from a measured output and rate (the disturbance estimate from zero)."""
        self.state = (float(output), float(rate), float(disturbance))

    @property
    def disturbance(self) -> float:
        return self.state[2]

    def update(self, y: float, bu: float) -> None:
        """Advance one step with measured output ``y`` and applied input ``b u``."""
        e1, e2, e3 = self.state
        a = self.ad
        drive = bu - self._gravity
        gu, gy = self.gu, self.gy
        self.state = (a[0] * e1 + a[1] * e2 + a[2] * e3 + gu[0] * drive + gy[0] * y,
                      a[3] * e1 + a[4] * e2 + a[5] * e3 + gu[1] * drive + gy[1] * y,
                      a[6] * e1 + a[7] * e2 + a[8] * e3 + gu[2] * drive + gy[2] * y)
