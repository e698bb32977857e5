# pid tuned for condition 'none' at effort budget 3.175x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [64.2503, 19.7076, 0.0]
    pid_gains_xy: [2.30298, 2.89922, 0.284866]
    pid_gains_z: [31.8076, 17.2642, 15.5254]
    position_controller: "pid"
