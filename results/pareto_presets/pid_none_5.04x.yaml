# pid tuned for condition 'none' at effort budget 5.04x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [256.257, 32.6318, 0.0]
    pid_gains_xy: [16.8078, 8.11122, 2.06073]
    pid_gains_z: [57.4543, 27.6329, 29.7454]
    position_controller: "pid"
