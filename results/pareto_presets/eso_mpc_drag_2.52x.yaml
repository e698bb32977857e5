# eso_mpc tuned for condition 'drag' at effort budget 2.52x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 8.48369
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 21.1903
    q_attitude: [10.0, 0.0249881, 10.0, 0.0249881, 50.0, 0.0249881]
    q_xy: [70.0, 1.46748, 5.0, 70.0, 0.917173, 3.0]
    q_z: [25.0, 1.4752, 2.0]
    r_attitude: [0.000130582, 0.000130582, 0.000130582]
    r_xy: [4.09498, 4.09498]
    r_z: 0.00233302
    rotor_drag_coefficient: 0.000347
