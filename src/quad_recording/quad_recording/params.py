"""Parameters of the recorder node."""
from __future__ import annotations

from quad_common.parameters import LOCKSTEP, float_spec, register_group, specs_by_name, str_spec

RECORDER = (
    str_spec('storage', 'mcap', "bag storage plugin: 'mcap' (default) or 'sqlite3'",
             ('mcap', 'sqlite3')),
    str_spec('bag_path', '', "bag folder to create (must not exist; '' = quad_bag_<date>_<time> "
             'in the working directory)'),
    str_spec('topics', '', "comma-separated topic names to record, relative to the node's "
             "namespace or absolute ('' = every topic of the graph and /clock)"),
    str_spec('metadata_json', '', "JSON object of the run's resolved parameters, stored in the "
             "bag as custom data 'quad_eso_mpc.parameters' ('' = none)"),
    str_spec('run_json', '', 'JSON object describing the run (scenario, seed, parameter_hash, '
             "wall_time, ...), stored as custom data 'quad_eso_mpc.run' ('' = none)"),
    # the step grid of the run and the start-up limit (the specs the lockstep nodes declare)
    specs_by_name(LOCKSTEP)['time_step'],
    specs_by_name(LOCKSTEP)['startup_timeout'],
    float_spec('stop_after', 0.0, 'finish (close the bag; the executable exits) once the step '
               'sequence of every recorded step topic reaches this simulated time (0 = record '
               'until shutdown)', 's', 0.0, 1e9),
)

register_group('recorder', RECORDER)
