# eso_mpc tuned for condition 'drag' at effort budget 3.175x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 4.65339
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 39.1582
    q_attitude: [10.0, 0.0279664, 10.0, 0.0279664, 50.0, 0.0279664]
    q_xy: [70.0, 1.58669, 5.0, 70.0, 0.99168, 3.0]
    q_z: [25.0, 1.92989, 2.0]
    r_attitude: [0.000109396, 0.000109396, 0.000109396]
    r_xy: [2.80143, 2.80143]
    r_z: 0.00124488
    rotor_drag_coefficient: 0.000347
