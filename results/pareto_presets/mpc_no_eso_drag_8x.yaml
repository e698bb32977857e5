# mpc_no_eso tuned for condition 'drag' at effort budget 8x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    q_attitude: [10.0, 1.82903, 10.0, 1.82903, 50.0, 1.82903]
    q_xy: [70.0, 25.9917, 5.0, 70.0, 16.2448, 3.0]
    q_z: [25.0, 0.662459, 2.0]
    r_attitude: [0.000642313, 0.000642313, 0.000642313]
    r_xy: [1.34627, 1.34627]
    r_z: 0.00149051
    rotor_drag_coefficient: 0.000347
