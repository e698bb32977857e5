# eso_mpc tuned for condition 'drag' at effort budget 1.587x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 7.84881
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 45.5689
    q_attitude: [10.0, 0.125032, 10.0, 0.125032, 50.0, 0.125032]
    q_xy: [70.0, 5.65781, 5.0, 70.0, 3.53613, 3.0]
    q_z: [25.0, 1.10374, 2.0]
    r_attitude: [8.41571e-05, 8.41571e-05, 8.41571e-05]
    r_xy: [21.0628, 21.0628]
    r_z: 0.00964236
    rotor_drag_coefficient: 0.000347
