# mpc_no_eso tuned for condition 'drag' at effort budget 3.175x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.289556, 10.0, 0.289556, 50.0, 0.289556]
    q_xy: [70.0, 5.67457, 5.0, 70.0, 3.5466, 3.0]
    q_z: [25.0, 0.577369, 2.0]
    r_attitude: [0.00079338, 0.00079338, 0.00079338]
    r_xy: [4.70351, 4.70351]
    r_z: 0.018782
    rotor_drag_coefficient: 0.000347
