# pid tuned for condition 'none' at effort budget 8x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [256.108, 37.2015, 0.0]
    pid_gains_xy: [11.2631, 6.41254, 3.07205]
    pid_gains_z: [105.414, 33.1027, 87.8884]
    position_controller: "pid"
