# mpc_no_eso tuned for condition 'drag' at effort budget 1.26x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    parasitic_drag_coefficients: [0.00763, 0.00763, 0.0153]
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.182975, 10.0, 0.182975, 50.0, 0.182975]
    q_xy: [70.0, 6.17376, 5.0, 70.0, 3.8586, 3.0]
    q_z: [25.0, 2.85521, 2.0]
    r_attitude: [0.000635634, 0.000635634, 0.000635634]
    r_xy: [12.1836, 12.1836]
    r_z: 0.0337977
    rotor_drag_coefficient: 0.000347
