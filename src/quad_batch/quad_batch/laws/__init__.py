"""Batched mirrors of the scalar position and attitude laws (``quad_control.laws``).

A batched class is built from one host-node parameter mapping per case (what the scalar
``cls(params)`` gets; cases may differ in every number, horizons included) and steps B cases
at once: ``step`` takes the scalar step's named tuples with every float replaced by a float64
array of shape (B,) and returns the scalar's named tuple of (B,) arrays, bit for bit the
scalar law's floats: the same IEEE operations in the same order, the scalar's clamps with
their NaN and signed-zero behaviour, and sin, cos, arcsin, arctan2 from ``transcendental``
(the math module's floats on every CPU).  ``update(params_list)`` mirrors ``update``.

A step modifies none of its input arrays and never reuses the arrays it returned; fields the
scalar passes through (the reference yaw, the set-point thrust) are the input arrays
themselves.  The cases of a batch start together (indi: the first step is every case's
first).  ``mpc_solver: osqp`` stays scalar (refused).  Keys are the scalar registry names.
"""
from __future__ import annotations

from quad_control.laws import eso_mpc as _eso_mpc
from quad_control.laws import indi as _indi
from quad_control.laws import pid as _pid
from quad_control.laws import se3 as _se3

from . import eso_mpc, indi, pid, se3

BATCHED_POSITION_LAWS: dict[str, type] = {
    'eso_mpc': eso_mpc.BatchedEsoMpcPositionLaw,
    'pid': pid.BatchedPidPositionLaw,
    'se3': se3.BatchedSE3PositionLaw,
    'indi': indi.BatchedIndiPositionLaw,
}
BATCHED_ATTITUDE_LAWS: dict[str, type] = {
    'eso_mpc': eso_mpc.BatchedEsoMpcAttitudeLaw,
    'pid': pid.BatchedPidAttitudeLaw,
    'se3': se3.BatchedSE3AttitudeLaw,
    'indi': indi.BatchedIndiAttitudeLaw,
}

#: The scalar class each batched law restates.  A batched class flies a name only while the
#: registry holds that class under it: a name registered again with another class (a user's
#: variant of a built-in law) flies per case through the adapter, as its own code says.
MIRRORED_POSITION_LAWS: dict[str, type] = {
    'eso_mpc': _eso_mpc.EsoMpcPositionLaw, 'pid': _pid.PidPositionLaw,
    'se3': _se3.SE3PositionLaw, 'indi': _indi.IndiPositionLaw,
}
MIRRORED_ATTITUDE_LAWS: dict[str, type] = {
    'eso_mpc': _eso_mpc.EsoMpcAttitudeLaw, 'pid': _pid.PidAttitudeLaw,
    'se3': _se3.SE3AttitudeLaw, 'indi': _indi.IndiAttitudeLaw,
}


__all__ = ['BATCHED_ATTITUDE_LAWS', 'BATCHED_POSITION_LAWS', 'MIRRORED_ATTITUDE_LAWS',
           'MIRRORED_POSITION_LAWS']
