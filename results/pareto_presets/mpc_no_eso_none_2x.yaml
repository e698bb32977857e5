# mpc_no_eso tuned for condition 'none' at effort budget 2x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.00576881, 10.0, 0.00576881, 50.0, 0.00576881]
    q_xy: [70.0, 3.67712, 5.0, 70.0, 2.2982, 3.0]
    q_z: [25.0, 3.87735, 2.0]
    r_attitude: [0.00148751, 0.00148751, 0.00148751]
    r_xy: [14.7606, 14.7606]
    r_z: 8.50442e-05
