"""The study's grid: named controllers, sensor and aerodynamics conditions, drag settings.

What ``quad-sweep run`` flies (``--controllers``, ``--sensors``, ``--aero``, ``--drag``) and what
its report labels (``GRID``, handed to ``quad_analysis.study.report``).  Conditions and tuned
controllers stand for params presets in this package's ``config/presets`` (each value there
commented with its source); the presets' values are read when a sweep makes its cases.  To add
a controller, condition or preset: one entry here (and its preset file).
"""
from __future__ import annotations

from typing import Any

from quad_analysis.study import StudyGrid

#: Named controllers: overrides applied on top of the scenario.
CONTROLLERS: dict[str, dict[str, Any]] = {
    'eso_mpc': {},
    'mpc_no_eso': {'eso_enabled': False},
    'pid': {'position_controller': 'pid', 'attitude_controller': 'pid', 'eso_enabled': False},
    'se3': {'position_controller': 'se3', 'attitude_controller': 'se3', 'eso_enabled': False},
    'indi': {'position_controller': 'indi', 'attitude_controller': 'indi', 'eso_enabled': False},
}
#: Params presets (files ``<name>.yaml`` in quad_bringup's ``config/presets``) whose values a
#: named controller flies with, under its overrides: the tuned gains of scripts/tune_baselines.py.
CONTROLLER_PRESETS: dict[str, tuple[str, ...]] = {
    'pid': ('controller_pid',),       # equal to the pid defaults (tests/test_baselines.py)
    'se3': ('controller_se3',),
    'indi': ('controller_indi',),
}
#: Labels for the report.
CONTROLLER_LABELS = {'eso_mpc': 'ESO-MPC (paper)', 'mpc_no_eso': 'MPC without ESO',
                     'pid': 'cascaded PID', 'se3': 'geometric SE(3)', 'indi': 'INDI'}
#: ``--sensors`` values: the params presets each stands for ('none' = the exact state).
SENSORS: dict[str, tuple[str, ...]] = {
    'none': (), 'mocap': ('sensor_mocap',), 'vio': ('sensor_vio',),
    'gps_ins': ('sensor_gps_ins',),
}
SENSOR_LABELS = {'none': 'exact state', 'mocap': 'mocap noise', 'vio': 'VIO noise + latency',
                 'gps_ins': 'GNSS/INS noise'}
#: ``--aero`` values: the params presets each stands for ('paper' = the paper's rotor model).
AERO: dict[str, tuple[str, ...]] = {
    'paper': (), 'drag': ('drag',), 'motor': ('motor',), 'drag_motor': ('drag', 'motor'),
}
AERO_LABELS = {'paper': 'paper aerodynamics', 'drag': 'rotor + parasitic drag',
               'motor': '50 ms motors', 'drag_motor': 'drag + 50 ms motors'}
#: ``--drag`` values: linear rotor drag D = diag(dx, dy, dz) in base_link [N s/m].
DRAG = {'off': [0.0, 0.0, 0.0], 'on': [0.1, 0.1, 0.2]}

#: The laws scripts/pareto.py tunes; ``<law>_tuned`` flies the law with the gains it tuned at
#: the paper ESO-MPC's effort in the case's condition (``controller_<law>_<condition>.yaml``).
TUNED_LAWS = ('eso_mpc', 'mpc_no_eso', 'pid', 'se3', 'indi')
#: (sensor, aero) -> the tuned condition whose preset a ``_tuned`` controller flies there.
#: Sensor noise sets the observer bandwidths, so a noisy condition with drag flies the noise's
#: preset; only the exact state has a drag-tuned one.
TUNED_CONDITION = {('none', 'paper'): 'none', ('mocap', 'paper'): 'mocap',
                   ('vio', 'paper'): 'vio', ('none', 'drag'): 'drag',
                   ('mocap', 'drag'): 'mocap', ('vio', 'drag'): 'vio'}
CONTROLLERS.update({f'{law}_tuned': {} for law in TUNED_LAWS})
CONTROLLER_LABELS.update({'eso_mpc_tuned': 'ESO-MPC, tuned', 'mpc_no_eso_tuned':
                          'MPC without ESO, tuned', 'pid_tuned': 'cascaded PID, tuned',
                          'se3_tuned': 'geometric SE(3), tuned', 'indi_tuned': 'INDI, tuned'})


def controller_presets(controller: str, sensor: str, aero: str) -> tuple[str, ...]:
    """The presets a named controller flies with in a condition (tuned gains)."""
    if controller.endswith('_tuned'):
        condition = TUNED_CONDITION.get((sensor, aero))
        if condition is None:
            raise ValueError(f'{controller}: no tuned preset for sensor {sensor!r} with aero '
                             f'{aero!r} (tuned: {", ".join(map(str, TUNED_CONDITION))})')
        return (f'controller_{controller[:-len("_tuned")]}_{condition}',)
    return CONTROLLER_PRESETS.get(controller, ())


GRID = StudyGrid(CONTROLLERS, {**CONTROLLER_PRESETS, **{
                     f'{law}_tuned': (f'controller_{law}_<condition>',) for law in TUNED_LAWS}},
                 SENSORS, AERO, CONTROLLER_LABELS,
                 SENSOR_LABELS, AERO_LABELS, defined_in='quad_bringup.study_grid',
                 presets_in='src/quad_bringup/config/presets/')
