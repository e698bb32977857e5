# eso_mpc tuned for condition 'none' at effort budget 2x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 10.034
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 29.876
    q_attitude: [10.0, 0.0301007, 10.0, 0.0301007, 50.0, 0.0301007]
    q_xy: [70.0, 3.71421, 5.0, 70.0, 2.32138, 3.0]
    q_z: [25.0, 1.44771, 2.0]
    r_attitude: [9.69984e-05, 9.69984e-05, 9.69984e-05]
    r_xy: [4.55812, 4.55812]
    r_z: 0.00540789
