# mpc_no_eso tuned for condition 'none' at effort budget 8x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    eso_enabled: false
    position_controller: "eso_mpc"
    q_attitude: [10.0, 0.0109149, 10.0, 0.0109149, 50.0, 0.0109149]
    q_xy: [70.0, 2.23059, 5.0, 70.0, 1.39412, 3.0]
    q_z: [25.0, 0.666909, 2.0]
    r_attitude: [0.000712095, 0.000712095, 0.000712095]
    r_xy: [8.5721, 8.5721]
    r_z: 5e-05
