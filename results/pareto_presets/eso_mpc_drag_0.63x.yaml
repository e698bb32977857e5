# eso_mpc tuned for condition 'drag' at effort budget 0.63x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 6.88657
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 2.74016
    q_attitude: [10.0, 0.575226, 10.0, 0.575226, 50.0, 0.575226]
    q_xy: [70.0, 498.065, 5.0, 70.0, 311.291, 3.0]
    q_z: [25.0, 8.78147, 2.0]
    r_attitude: [0.000145337, 0.000145337, 0.000145337]
    r_xy: [3137.96, 3137.96]
    r_z: 9.23393
    rotor_drag_coefficient: 0.000347
