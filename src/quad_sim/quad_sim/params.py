"""Parameters of the plant node beyond the vehicle constants and the lockstep settings."""
from __future__ import annotations

import math

from quad_common.parameters import (
    ParameterError,
    bool_spec,
    float_spec,
    list_spec,
    register_group,
    str_spec,
)

from .sensors import SENSOR_MODEL, SENSORS

PLANT = (
    bool_spec('gyroscopic_enabled', True, 'include the rotor gyroscopic torque Ip (eta x '
              '[0,0,wT])'),
    bool_spec('rotor_aero_enabled', True, 'apply the rotor-level wind model of SPEC section 3'),
    list_spec('drag_coefficients', (0.0, 0.0, 0.0),
              'linear rotor drag D = diag(dx, dy, dz) in base_link, F = -R D R^T (v - v_wind)',
              'N s/m', 0.0, 100.0, 3),
    # SPEC section 11 (beyond the paper); 0 = off, the paper model bit for bit
    float_spec('rotor_drag_coefficient', 0.0, 'rotor drag (H-force) k_d: F_i = -k_d w_i P a_i '
               'at each rotor, a_i its velocity relative to the air in base_link (SPEC section '
               '11; 0 = off)', 'N s/m per rad/s', 0.0, 1.0),
    list_spec('parasitic_drag_coefficients', (0.0, 0.0, 0.0), 'body parasitic drag c_dx, c_dy, '
              'c_dz: F = -diag(c) |a| a at the centre of mass, a = R^T (v - v_wind) (SPEC '
              'section 11)', 'N s^2/m^2', 0.0, 100.0, 3),
    float_spec('motor_time_constant', 0.0, 'first-order motor lag tau_m, dw/dt = (w_cmd - w) / '
               'tau_m, solved exactly per step (SPEC section 11; 0 = instantaneous, the paper)',
               's', 0.0, 10.0),
    float_spec('motor_slew_limit', 0.0, "bound on each rotor's |dw/dt| (0 = none)", 'rad/s^2',
               0.0, 1e7),
    list_spec('initial_position', (0.5, 0.0, 0.5), 'initial position in world (paper: '
              '[0.5, 0, 0.5])', 'm', -1e4, 1e4, 3),
    list_spec('initial_euler', (0.0, 0.0, 0.0), 'initial roll, pitch, yaw', 'rad', -math.pi,
              math.pi, 3),
    float_spec('max_tilt_crash', 1.4, 'tilt beyond which the run is declared diverged', 'rad',
               0.1, math.pi),
    float_spec('crash_speed', 2.0, 'ground-contact speed above which contact is a crash',
               'm/s', 0.0, 1e3),
    bool_spec('wait_for_recorder', False, 'step 0 waits for the recorder to be matched and each '
              'step k for its acknowledgement of step k - MAX_LEAD on record_progress (the '
              'launcher sets it when recording)'),
    str_spec('start_after', '', "comma-separated nodes whose 'ready' on graph_ready step 0 "
             "waits for ('' = every other lockstep node, 'none' = no one; leave out a node "
             "replaced by one of your own that does not announce)"),
    float_spec('real_time_factor', 0.0, 'pace the plant at this multiple of real time (0 = as '
               'fast as possible)', '', 0.0, 1e4),
)


def _check_free_running(values) -> None:
    if values['sync'] == 'free' and not values['real_time_factor'] > 0.0:
        raise ParameterError('real_time_factor', values['real_time_factor'],
                             "a value > 0 with sync: free (the plant's own pace)")

register_group('plant', lambda: (*PLANT, SENSOR_MODEL, *SENSORS.parameter_specs()),
               (_check_free_running,))
