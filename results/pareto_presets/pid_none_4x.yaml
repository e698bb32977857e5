# pid tuned for condition 'none' at effort budget 4x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [367.27, 38.9711, 0.0]
    pid_gains_xy: [15.2193, 8.1186, 1.7684]
    pid_gains_z: [48.8636, 27.2716, 22.4749]
    position_controller: "pid"
