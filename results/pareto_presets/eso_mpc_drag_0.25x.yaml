# eso_mpc tuned for condition 'drag' at effort budget 0.25x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 3.81904
    eso_enabled: true
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    position_eso_bandwidth: 4.84396
    q_attitude: [10.0, 2.08355, 10.0, 2.08355, 50.0, 2.08355]
    q_xy: [70.0, 0.2129, 5.0, 70.0, 0.133062, 3.0]
    q_z: [25.0, 0.0475, 2.0]
    r_attitude: [0.0112715, 0.0112715, 0.0112715]
    r_xy: [2829.18, 2829.18]
    r_z: 46.0637
    rotor_drag_coefficient: 0.000347
