"""The position and attitude laws (registries ``POSITION_LAWS``, ``ATTITUDE_LAWS``) and the
parameters of the two controller nodes.

A law implements ``quad_common.interfaces.PositionLaw`` or ``AttitudeLaw``; to add one, write
its module (a class built from the node's parameters, and its parameter specs) and register it
below with one line.  ``position_controller`` and ``attitude_controller`` select them.
"""
from __future__ import annotations

from typing import Any, Mapping

from quad_common.interfaces import AttitudeLaw, PositionLaw
from quad_common.parameters import (
    MAX_OBSERVER_BANDWIDTH_STEP,
    bool_spec,
    check_observer_bandwidth,
    check_ordered,
    float_spec,
    register_group,
    str_spec,
)
from quad_common.registry import Registry

from . import eso_mpc, indi, pid, se3

POSITION_LAWS: Registry[PositionLaw] = Registry('position law', PositionLaw)
ATTITUDE_LAWS: Registry[AttitudeLaw] = Registry('attitude law', AttitudeLaw)

POSITION_LAWS.register('eso_mpc', eso_mpc.EsoMpcPositionLaw, eso_mpc.POSITION_PARAMETERS,
                       "integral error-model MPC with ESO compensation (the paper's)",
                       (eso_mpc.check_position_horizons,))
POSITION_LAWS.register('pid', pid.PidPositionLaw, pid.POSITION_PARAMETERS,
                       'cascaded PID baseline')
POSITION_LAWS.register('se3', se3.SE3PositionLaw, se3.SE3_POSITION_PARAMETERS,
                       'geometric tracking on SE(3), position part (Lee, Leok, McClamroch 2010)')
POSITION_LAWS.register('indi', indi.IndiPositionLaw, indi.INDI_POSITION_PARAMETERS,
                       'incremental thrust-vector outer loop (Tal and Karaman 2021)')
ATTITUDE_LAWS.register('eso_mpc', eso_mpc.EsoMpcAttitudeLaw, eso_mpc.ATTITUDE_PARAMETERS,
                       "feedback linearisation + MPC with ESO compensation (the paper's)",
                       (eso_mpc.check_attitude_horizons,))
ATTITUDE_LAWS.register('pid', pid.PidAttitudeLaw, pid.ATTITUDE_PARAMETERS,
                       'PID per Euler angle baseline')
ATTITUDE_LAWS.register('se3', se3.SE3AttitudeLaw, se3.SE3_ATTITUDE_PARAMETERS,
                       'geometric attitude tracking on SO(3) (Lee, Leok, McClamroch 2010)')
ATTITUDE_LAWS.register('indi', indi.IndiAttitudeLaw, indi.INDI_ATTITUDE_PARAMETERS,
                       'incremental nonlinear dynamic inversion (Smeur, Chu, de Croon 2016)')

ESO_ENABLED = bool_spec('eso_enabled', True, "compensate the observers' disturbance estimates "
                        '(false = baseline)', mutable=True)
ESO_DISCRETISATION = str_spec('eso_discretisation', 'euler', "observer discretisation: 'euler' "
                              "(default) or 'zoh'", ('euler', 'zoh'))

POSITION_CONTROLLER = (
    POSITION_LAWS.selector('position_controller', 'eso_mpc',
                           "position law ('eso_mpc': the paper's)"),
    ESO_ENABLED,
    float_spec('position_eso_bandwidth', 20.0, f'position observer bandwidth w0 (w0 dt <= '
               f'{MAX_OBSERVER_BANDWIDTH_STEP:g})', 'rad/s', 0.1, 1e4),
    ESO_DISCRETISATION,
    float_spec('max_tilt', 0.6, 'limit on the reference roll and pitch', 'rad', 0.01, 1.5),
    float_spec('min_thrust', 0.0, 'lower bound on U1 (OSQP variant and clipping)', 'N', 0.0,
               1e4),
    float_spec('max_thrust', 20.0, 'upper bound on U1 (OSQP variant and clipping)', 'N', 0.0,
               1e4),
)
ATTITUDE_CONTROLLER = (
    ATTITUDE_LAWS.selector('attitude_controller', 'eso_mpc',
                           "attitude law ('eso_mpc': the paper's)"),
    ESO_ENABLED,
    float_spec('attitude_eso_bandwidth', 40.0, f'attitude observer bandwidth w0 (w0 dt <= '
               f'{MAX_OBSERVER_BANDWIDTH_STEP:g})', 'rad/s', 0.1, 1e4),
    ESO_DISCRETISATION,
)


def _position_checks() -> tuple:
    def bandwidth(v: Mapping[str, Any]) -> None:
        check_observer_bandwidth('position_eso_bandwidth', v)

    def thrust(v: Mapping[str, Any]) -> None:
        check_ordered(v, 'min_thrust', 'max_thrust', 'N')
    return (bandwidth, thrust, *POSITION_LAWS.checks())


def _attitude_checks() -> tuple:
    def bandwidth(v: Mapping[str, Any]) -> None:
        check_observer_bandwidth('attitude_eso_bandwidth', v)
    return (bandwidth, *ATTITUDE_LAWS.checks())


register_group('position_controller',
               lambda: (*POSITION_CONTROLLER, *POSITION_LAWS.parameter_specs()),
               _position_checks)
register_group('attitude_controller',
               lambda: (*ATTITUDE_CONTROLLER, *ATTITUDE_LAWS.parameter_specs()),
               _attitude_checks)
