# mpc_no_eso tuned for condition 'none' at effort budget 2.52x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.00502009, 10.0, 0.00502009, 50.0, 0.00502009]
    q_xy: [70.0, 3.28655, 5.0, 70.0, 2.05409, 3.0]
    q_z: [25.0, 2.95709, 2.0]
    r_attitude: [0.00079431, 0.00079431, 0.00079431]
    r_xy: [14.8624, 14.8624]
    r_z: 5.91013e-05
