# mpc_no_eso tuned for condition 'none' at effort budget 3.175x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.005, 10.0, 0.005, 50.0, 0.005]
    q_xy: [70.0, 5.18426, 5.0, 70.0, 3.24016, 3.0]
    q_z: [25.0, 2.18385, 2.0]
    r_attitude: [0.00180075, 0.00180075, 0.00180075]
    r_xy: [21.0686, 21.0686]
    r_z: 7.57493e-05
