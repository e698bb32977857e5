# mpc_no_eso tuned for condition 'drag' at effort budget 1x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.241531, 10.0, 0.241531, 50.0, 0.241531]
    q_xy: [70.0, 4.63503, 5.0, 70.0, 2.8969, 3.0]
    q_z: [25.0, 1.30031, 2.0]
    r_attitude: [0.000560322, 0.000560322, 0.000560322]
    r_xy: [14.7604, 14.7604]
    r_z: 0.0551616
    rotor_drag_coefficient: 0.000347
