# eso_mpc tuned for condition 'none' at effort budget 2.52x of the paper ESO-MPC (scripts/pareto.py; generated, re-tune rather than edit).
# Re-fly a row of results/pareto.parquet: .venv/bin/python ros2_ws/launch.py --no-ros --params THIS_FILE --seed S --set w20=10
# Command line: .venv/bin/python scripts/pareto.py run --jobs 2
/**:
  ros__parameters:
    attitude_controller: "eso_mpc"
    attitude_eso_bandwidth: 12.871
    eso_enabled: true
    position_controller: "eso_mpc"
    position_eso_bandwidth: 49.4279
    q_attitude: [10.0, 0.0550535, 10.0, 0.0550535, 50.0, 0.0550535]
    q_xy: [70.0, 3.35196, 5.0, 70.0, 2.09497, 3.0]
    q_z: [25.0, 1.32797, 2.0]
    r_attitude: [0.000236083, 0.000236083, 0.000236083]
    r_xy: [6.81701, 6.81701]
    r_z: 0.00234713
