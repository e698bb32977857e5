# eso_mpc tuned for condition 'drag' at effort budget 2x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 7.08676
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 50.0
    q_attitude: [10.0, 0.0518591, 10.0, 0.0518591, 50.0, 0.0518591]
    q_xy: [70.0, 7.0468, 5.0, 70.0, 4.40425, 3.0]
    q_z: [25.0, 1.19834, 2.0]
    r_attitude: [0.000154675, 0.000154675, 0.000154675]
    r_xy: [17.9781, 17.9781]
    r_z: 0.00599117
    rotor_drag_coefficient: 0.000347
