# eso_mpc tuned for condition 'drag' at effort budget 8x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 11.2767
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 31.8346
    q_attitude: [10.0, 0.0442481, 10.0, 0.0442481, 50.0, 0.0442481]
    q_xy: [70.0, 2.84495, 5.0, 70.0, 1.77809, 3.0]
    q_z: [25.0, 1.19678, 2.0]
    r_attitude: [5.59712e-05, 5.59712e-05, 5.59712e-05]
    r_xy: [1.34458, 1.34458]
    r_z: 0.000888757
    rotor_drag_coefficient: 0.000347
