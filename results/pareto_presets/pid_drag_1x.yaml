# pid tuned for condition 'drag' at effort budget 1x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    pid_gains_attitude: [72.3447, 23.793, 0.0]
    pid_gains_xy: [1.93477, 2.60037, 0.305153]
    pid_gains_z: [3.64096, 3.88961, 0.848971]
    position_controller: "pid"
    rotor_drag_coefficient: 0.000347
