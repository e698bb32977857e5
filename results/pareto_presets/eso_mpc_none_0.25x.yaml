# eso_mpc tuned for condition 'none' at effort budget 0.25x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 9.09066
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 4.54951
    q_attitude: [10.0, 8.32476, 10.0, 8.32476, 50.0, 8.32476]
    q_xy: [70.0, 0.0806796, 5.0, 70.0, 0.0504247, 3.0]
    q_z: [25.0, 0.0808284, 2.0]
    r_attitude: [0.0087959, 0.0087959, 0.0087959]
    r_xy: [4291.52, 4291.52]
    r_z: 48.5708
