# mpc_no_eso tuned for condition 'none' at effort budget 0.25x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.00553148, 10.0, 0.00553148, 50.0, 0.00553148]
    q_xy: [70.0, 0.10343, 5.0, 70.0, 0.064644, 3.0]
    q_z: [25.0, 11.4672, 2.0]
    r_attitude: [0.0154965, 0.0154965, 0.0154965]
    r_xy: [695.675, 695.675]
    r_z: 2.48676
