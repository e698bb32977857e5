"""Closed-loop flights of the registered laws through the real no-ROS loop, for the tests.

``fly(law, params)`` selects ``law`` for both the position and the attitude controller and
runs ``quad_bringup.loop.run`` (observers running, their compensation off unless asked), so
what is tested is what the graph runs.  ``wind=False`` sets W20 = 0 (no turbulence, no mean
wind).  ``Flight`` holds the record's arrays and the effort measures of
scripts/tune_baselines.py.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from quad_bringup import loop, scenario
from quad_common import graph
from quad_common.rotations import rotation_matrix_from_quaternion_xyzw

ZERO3 = (0.0, 0.0, 0.0)


def paper_params(**overrides: Any) -> dict[str, dict[str, Any]]:
    """Validated per-node parameters of the paper scenario with ``overrides`` (like ``/**``)."""
    return scenario.load([scenario.scenario_path('paper')], overrides)


@dataclass
class Flight:
    """What a run recorded, one row per published step (t = 0 .. N dt)."""

    t: np.ndarray
    position: np.ndarray        # (n, 3) world, true
    reference: np.ndarray       # (n, 3) world
    control: np.ndarray         # (n, 4) U1..U4
    rotor_speeds: np.ndarray    # (n, 4)
    thrust_axis: np.ndarray     # (n, 3) true R e3
    saturated: int              # steps with a clamped rotor
    mass: float
    gravity: float
    dt: float
    failure: str | None = None

    def error(self) -> np.ndarray:
        return np.linalg.norm(self.position - self.reference, axis=1)

    def rmse(self, start: float = 5.0, end: float = np.inf) -> float:
        """3-D position RMSE over ``start <= t <= end``."""
        sel = (self.t >= start - 1e-9) & (self.t <= end + 1e-9)
        return float(np.sqrt(np.mean(self.error()[sel] ** 2)))

    def force_effort(self) -> float:
        """sum_k |U1 - m g| dt over the run (N s)."""
        return float(np.sum(np.abs(self.control[:, 0] - self.mass * self.gravity)) * self.dt)

    def moment_effort(self) -> float:
        """sum_k (|U2| + |U3| + |U4|) dt over the run (N m s)."""
        return float(np.sum(np.abs(self.control[:, 1:])) * self.dt)

    def translational_effort(self) -> float:
        """sum_k |U1 R e3 - m g e3|^2 dt (N^2 s), scripts/tune_baselines.py's force budget."""
        force = self.control[:, :1] * self.thrust_axis
        force[:, 2] -= self.mass * self.gravity
        return float(np.sum(force * force) * self.dt)


def fly(law: str, params: Mapping[str, Mapping[str, Any]], wind: bool = False,
        law_params: Mapping[str, Any] | None = None) -> Flight:
    """Fly ``law`` (a registered name, both loops) on ``params``; Dryden wind if ``wind``."""
    over = {'position_controller': law, 'attitude_controller': law, **(law_params or {})}
    if law != 'eso_mpc':
        over.setdefault('eso_enabled', False)
    if not wind:
        over['w20'] = 0.0
    flat = {**scenario.flat(params), **over}
    p = {node: {**values, **{k: v for k, v in over.items() if k in values}}
         for node, values in params.items()}
    for node in p:   # re-validate the changed values against the node's specs
        p[node] = graph.node_parameters(node, p[node])
    rec = loop.run(p)
    t = rec.stamps['ground_truth']
    q = rec.columns('ground_truth', ('qx', 'qy', 'qz', 'qw'))
    axis = rotation_matrix_from_quaternion_xyzw(q[:, 0], q[:, 1], q[:, 2], q[:, 3])[:, :, 2]
    rotors = rec.columns('rotor_speeds', ('w1', 'w2', 'w3', 'w4'))
    return Flight(t, rec.columns('ground_truth', ('x', 'y', 'z')),
                  rec.columns('reference', ('x', 'y', 'z')),
                  rec.columns('control', ('fz', 'tx', 'ty', 'tz')), rotors, axis,
                  int(np.count_nonzero(rec.column('rotor_speeds', 'saturated'))),
                  flat['mass'], flat['gravity'], flat['time_step'], rec.meta['run']['failure'])
