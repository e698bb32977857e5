# eso_mpc tuned for condition 'none' at effort budget 0.63x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 3.2998
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 25.0283
    q_attitude: [10.0, 0.143975, 10.0, 0.143975, 50.0, 0.143975]
    q_xy: [70.0, 2.25999, 5.0, 70.0, 1.4125, 3.0]
    q_z: [25.0, 2.16922, 2.0]
    r_attitude: [0.00028613, 0.00028613, 0.00028613]
    r_xy: [116.835, 116.835]
    r_z: 42.1714
