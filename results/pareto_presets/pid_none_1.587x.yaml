# pid tuned for condition 'none' at effort budget 1.587x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [42.5808, 23.384, 0.0]
    pid_gains_xy: [0.565546, 1.42139, 0.0415925]
    pid_gains_z: [14.8445, 11.3051, 5.05266]
    position_controller: "pid"
