# pid tuned for condition 'none' at effort budget 6.35x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [227.168, 34.2048, 0.0]
    pid_gains_xy: [11.6781, 6.45205, 3.96569]
    pid_gains_z: [85.0264, 32.7789, 49.7601]
    position_controller: "pid"
