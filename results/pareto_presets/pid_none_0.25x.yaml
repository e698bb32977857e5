# pid tuned for condition 'none' at effort budget 0.25x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [28.0183, 30.9339, 0.0]
    pid_gains_xy: [0.242155, 0.855896, 0.0226075]
    pid_gains_z: [0.0975771, 0.587329, 0.00412122]
    position_controller: "pid"
