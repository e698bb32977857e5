# mpc_no_eso tuned for condition 'none' at effort budget 1.587x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 1.53088, 10.0, 1.53088, 50.0, 1.53088]
    q_xy: [70.0, 700.328, 5.0, 70.0, 437.705, 3.0]
    q_z: [25.0, 3.9721, 2.0]
    r_attitude: [0.00205138, 0.00205138, 0.00205138]
    r_xy: [423.01, 423.01]
    r_z: 0.00109614
