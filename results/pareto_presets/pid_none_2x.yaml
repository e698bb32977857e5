# pid tuned for condition 'none' at effort budget 2x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [127.752, 28.2824, 0.0]
    pid_gains_xy: [4.0446, 3.78491, 0.871554]
    pid_gains_z: [20.4229, 14.064, 7.5018]
    position_controller: "pid"
