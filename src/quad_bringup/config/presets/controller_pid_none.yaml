# pid tuned for condition 'none' at effort budget 1x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [848.194, 58.2731, 0.0]
    pid_gains_xy: [1.12769, 1.84055, 0.229994]
    pid_gains_z: [7.47685, 14.9841, 0.947208]
    position_controller: "pid"
