# eso_mpc tuned for condition 'none' at effort budget 0.3969x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 2.59769
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 8.61738
    q_attitude: [10.0, 0.0248637, 10.0, 0.0248637, 50.0, 0.0248637]
    q_xy: [70.0, 0.279966, 5.0, 70.0, 0.174979, 3.0]
    q_z: [25.0, 0.250981, 2.0]
    r_attitude: [1.02372e-05, 1.02372e-05, 1.02372e-05]
    r_xy: [632.797, 632.797]
    r_z: 45.3975
