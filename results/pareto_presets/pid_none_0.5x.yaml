# pid tuned for condition 'none' at effort budget 0.5x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [1.79946, 9.81304, 0.0]
    pid_gains_xy: [0.0116483, 0.186936, 0.000241943]
    pid_gains_z: [0.225669, 2.06694, 0.00632778]
    position_controller: "pid"
