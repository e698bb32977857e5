# eso_mpc tuned for condition 'drag' at effort budget 0.315x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 18.0693
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 2.02743
    q_attitude: [10.0, 0.134163, 10.0, 0.134163, 50.0, 0.134163]
    q_xy: [70.0, 106.044, 5.0, 70.0, 66.2777, 3.0]
    q_z: [25.0, 8.05432, 2.0]
    r_attitude: [0.000205623, 0.000205623, 0.000205623]
    r_xy: [12222.7, 12222.7]
    r_z: 13.1109
    rotor_drag_coefficient: 0.000347
