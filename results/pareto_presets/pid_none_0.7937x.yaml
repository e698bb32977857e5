# pid tuned for condition 'none' at effort budget 0.7937x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    pid_gains_attitude: [5.67739, 20.0578, 0.0]
    pid_gains_xy: [0.0274875, 0.287163, 0.000877043]
    pid_gains_z: [0.99491, 6.6342, 0.0337121]
    position_controller: "pid"
