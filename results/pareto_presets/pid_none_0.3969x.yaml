# pid tuned for condition 'none' at effort budget 0.3969x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [13.5041, 18.6729, 0.0]
    pid_gains_xy: [0.157722, 0.688644, 0.0120163]
    pid_gains_z: [0.156711, 0.743928, 0.00682063]
    position_controller: "pid"
