"""The rotor layout and the hover speed, written once (SPEC section 2, the "+" frame).

Rotor i (1..4) sits at ``arm_length`` times ``ROTOR_DIRECTIONS[i - 1]`` from the centre, in
base_link (FLU): rotor 1 at +x, rotor 2 at -y, rotor 3 at -x, rotor 4 at +y; the mixer
(``quad_sim.mixer``, eq 7), the rotor wind model (``quad_sim.aerodynamics``) and the
visualizer's markers follow this order.  No ROS import.
"""
from __future__ import annotations

import math

#: Direction of rotor i (1..4) from the centre in base_link, unit vectors.
ROTOR_DIRECTIONS: tuple[tuple[float, float, float], ...] = (
    (1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
#: Yaw of each arm in base_link (the angle of its direction from +x).
ARM_YAWS = (0.0, -0.5 * math.pi, math.pi, 0.5 * math.pi)


def hover_speed(mass: float, gravity: float, thrust_coefficient: float) -> float:
    """Rotor speed at hover, ``sqrt(m g / (4 lambda))`` (about 238 rad/s with Table 1)."""
    return math.sqrt(mass * gravity / (4.0 * thrust_coefficient))
