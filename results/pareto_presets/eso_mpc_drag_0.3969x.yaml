# eso_mpc tuned for condition 'drag' at effort budget 0.3969x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 14.913
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 2.63626
    q_attitude: [10.0, 0.143199, 10.0, 0.143199, 50.0, 0.143199]
    q_xy: [70.0, 137.927, 5.0, 70.0, 86.2042, 3.0]
    q_z: [25.0, 5.93981, 2.0]
    r_attitude: [0.000248693, 0.000248693, 0.000248693]
    r_xy: [16845.9, 16845.9]
    r_z: 13.6396
    rotor_drag_coefficient: 0.000347
