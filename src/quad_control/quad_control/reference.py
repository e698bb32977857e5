"""Reference trajectories with analytic derivatives (paper section 5 helix by default).

``at(t)`` returns the layout of ``quad_common.layouts.REFERENCE`` without the time:
position, velocity, acceleration (world, m, m/s, m/s^2), yaw, yaw rate.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

ReferenceRow = tuple  # (x, y, z, vx, vy, vz, ax, ay, az, yaw, yaw_rate)


@dataclass(frozen=True)
class ReferenceConfig:
    trajectory: str
    helix_radius: float
    helix_z_mean: float
    helix_z_amplitude: float
    helix_rate: float
    hover_position: tuple[float, float, float]
    step_time: float
    figure8_size: float
    figure8_rate: float

    @classmethod
    def from_params(cls, values: Mapping[str, Any]) -> 'ReferenceConfig':
        return cls(**{k: values[k] for k in cls.__dataclass_fields__})


class Reference:
    """Evaluate the configured trajectory at a time."""

    def __init__(self, config: ReferenceConfig) -> None:
        self.config = config
        self.at = {'helix': self._helix, 'hover': self._hover, 'step': self._step,
                   'figure8': self._figure8}[config.trajectory]

    def _helix(self, t: float) -> ReferenceRow:
        """x = r cos(w t), y = r sin(w t), z = z0 - a cos(w t) (paper: r 0.5, z0 3, a 2, w pi/20)."""
        c = self.config
        w, r, a = c.helix_rate, c.helix_radius, c.helix_z_amplitude
        cw, sw = math.cos(w * t), math.sin(w * t)
        w2 = w * w
        return (r * cw, r * sw, c.helix_z_mean - a * cw,
                -r * w * sw, r * w * cw, a * w * sw,
                -r * w2 * cw, -r * w2 * sw, a * w2 * cw,
                0.0, 0.0)

    def _hover(self, t: float) -> ReferenceRow:
        x, y, z = self.config.hover_position
        return (x, y, z, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def _step(self, t: float) -> ReferenceRow:
        """Hold the helix start (r, 0, z0 - a) until ``step_time``, then ``hover_position``."""
        c = self.config
        if t >= c.step_time:
            return self._hover(t)
        return (c.helix_radius, 0.0, c.helix_z_mean - c.helix_z_amplitude,
                0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def _figure8(self, t: float) -> ReferenceRow:
        """Lemniscate of Gerono around ``hover_position``: x = s sin(w t), y = s sin(2 w t)/2."""
        c = self.config
        x0, y0, z0 = c.hover_position
        s, w = c.figure8_size, c.figure8_rate
        sw, cw = math.sin(w * t), math.cos(w * t)
        s2, c2 = math.sin(2 * w * t), math.cos(2 * w * t)
        return (x0 + s * sw, y0 + 0.5 * s * s2, z0,
                s * w * cw, s * w * c2, 0.0,
                -s * w * w * sw, -2.0 * s * w * w * s2, 0.0,
                0.0, 0.0)
