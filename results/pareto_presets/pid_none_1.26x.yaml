# pid tuned for condition 'none' at effort budget 1.26x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [13.998, 7.49701, 0.0]
    pid_gains_xy: [0.839561, 1.59286, 0.146366]
    pid_gains_z: [10.0764, 9.12699, 2.97546]
    position_controller: "pid"
