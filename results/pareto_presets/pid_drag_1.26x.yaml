# pid tuned for condition 'drag' at effort budget 1.26x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    pid_gains_attitude: [94.4629, 25.4257, 0.0]
    pid_gains_xy: [3.37481, 3.24672, 1.13446]
    pid_gains_z: [6.50265, 4.83813, 2.29002]
    position_controller: "pid"
    rotor_drag_coefficient: 0.000347
