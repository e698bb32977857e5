# pid tuned for condition 'drag' at effort budget 0.63x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "pid"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    pid_gains_attitude: [58.2242, 25.4655, 0.0]
    pid_gains_xy: [0.27773, 1.1483, 0.0188681]
    pid_gains_z: [0.213226, 1.30344, 0.00755867]
    position_controller: "pid"
    rotor_drag_coefficient: 0.000347
