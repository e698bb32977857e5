# pid tuned for condition 'none' at effort budget 0.315x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [13.2116, 30.4404, 0.0]
    pid_gains_xy: [0.0495767, 0.389056, 0.00205718]
    pid_gains_z: [0.12031, 0.649418, 0.00513676]
    position_controller: "pid"
